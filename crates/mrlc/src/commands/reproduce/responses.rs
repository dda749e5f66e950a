//! Claims 2–4 (Figs. 10–12): the simulated responses at the paper's gains,
//! and the derivative gain that removes the limit cycle.

use super::report::ClaimReport;
use super::Output;
use crate::plot::trajectory;
use anyhow::Result;
use mrlc_core::report::reproduce::responses::{DerivativeGain, SingleCase, RUN_S};
use mrlc_core::report::reproduce::{Claim, SimulatedCase};
use mrlc_core::Class;
use std::fmt::Write as _;

/// Writes one paper case's figures and trajectory.
fn case_files(out: &Output, case: &SimulatedCase, stem: &str) -> Result<(Vec<String>, String)> {
    let (kp, kd) = (case.kp_a_per_rad, case.kd_a_s_per_rad);
    let title = format!("kp = {kp}, kd = {kd}");
    let figures = vec![
        out.figure(
            &trajectory::time_response(&case.trajectory, &title),
            &format!("{stem}_time_response"),
            (1000, 700),
        )?,
        out.figure(
            &trajectory::phase_portrait(&case.trajectory, &title),
            &format!("{stem}_phase_portrait"),
            (800, 700),
        )?,
    ];
    let data = out.csv(&format!("{stem}_trajectory"), &case.trajectory)?;
    Ok((figures, data))
}

fn command(out: &Output, case: &SimulatedCase) -> String {
    format!(
        "mrlc simulate {} --kp {} --kd {} --t-end {RUN_S}",
        out.preset_flag, case.kp_a_per_rad, case.kd_a_s_per_rad
    )
}

/// One line on a run's class and cycle.
fn describe(case: &SimulatedCase) -> String {
    let c = &case.classification;
    let cycle = match (c.class, c.amplitude_rad, c.frequency_hz) {
        (Class::LimitCycle, Some(a), Some(f)) => {
            format!(", amplitude {a:.4} rad, frequency {f:.4} Hz")
        }
        _ => String::new(),
    };
    format!(
        "kp = {}, kd = {}: **{}**{cycle} (growth {} per period; {} steps, {} RHS evaluations). {}",
        case.kp_a_per_rad,
        case.kd_a_s_per_rad,
        c.class,
        c.growth_per_period
            .map_or("-".into(), |g| format!("{g:.6}")),
        case.stats.steps,
        case.stats.rhs_evaluations,
        c.reason
    )
}

/// Claim 2's section (Fig. 10).
pub fn fig10(out: &Output, claim: &Claim<SingleCase>) -> Result<ClaimReport> {
    single_case(out, claim, "fig10")
}

/// Claim 3's section (Fig. 11).
pub fn fig11(out: &Output, claim: &Claim<SingleCase>) -> Result<ClaimReport> {
    single_case(out, claim, "fig11")
}

fn single_case(out: &Output, claim: &Claim<SingleCase>, stem: &str) -> Result<ClaimReport> {
    let case = &claim.findings.case;
    let (figures, data) = case_files(out, case, stem)?;
    let c = &case.classification;
    let summary = match (c.class, c.amplitude_rad, c.frequency_hz) {
        (Class::LimitCycle, Some(a), Some(f)) => format!("{}, {a:.3} rad at {f:.4} Hz", c.class),
        _ => c.class.to_string(),
    };
    Ok(ClaimReport {
        commands: vec![command(out, case)],
        findings: describe(case),
        figures,
        data: vec![data],
        summary,
        ..ClaimReport::of(claim)
    })
}

/// Claim 4's section (Fig. 12 and kd_min).
pub fn fig12(out: &Output, claim: &Claim<DerivativeGain>) -> Result<ClaimReport> {
    let g = &claim.findings;
    let (mut figures, below_data) = case_files(out, &g.below, "fig12a")?;
    let (above_figures, above_data) = case_files(out, &g.above, "fig12b")?;
    figures.extend(above_figures);
    let paper = g.paper_kd_min_a_s_per_rad;
    let (eq29, exact_paper, exact_fluid) = (
        g.eq29_kd_min_a_s_per_rad,
        g.exact_paper_kd_min_a_s_per_rad,
        g.exact_fluid_kd_min_a_s_per_rad,
    );
    let simulated = &g.simulated;
    let simulated_text = simulated
        .kd_min_a_s_per_rad
        .map_or(format!("undecided ({:?})", simulated.status), |k| {
            format!("{k:.5}")
        });
    let mut findings = format!("{}\n\n{}\n\n", describe(&g.below), describe(&g.above));
    let _ = write!(
        findings,
        "kd_min at kp = 0.5 by each method (the paper reports {paper}):\n\n\
         | method | kd_min (A·s/rad) | vs 0.025 |\n|---|---|---|\n\
         | eq. 29 as printed (τ_l = J/b) | {eq29:.5} | {:+.1} % |\n\
         | exact Routh–Hurwitz, b_lin = b | {exact_paper:.5} | {:+.1} % |\n\
         | exact Routh–Hurwitz, b_lin = b + 2℘2 | {exact_fluid:.5} | {:+.1} % |\n\
         | simulated: bisection in [{}, {}] to ±{:.0e}, {} runs of the full model | {simulated_text} | {} |\n",
        100.0 * (eq29 / paper - 1.0),
        100.0 * (exact_paper / paper - 1.0),
        100.0 * (exact_fluid / paper - 1.0),
        g.bracket_a_s_per_rad.0,
        g.bracket_a_s_per_rad.1,
        simulated.tolerance,
        simulated.simulations,
        simulated
            .kd_min_a_s_per_rad
            .map_or("–".into(), |k| format!("{:+.1} %", 100.0 * (k / paper - 1.0))),
    );
    let _ = write!(
        findings,
        "\nThe simulations put the boundary between 0.01 and 0.026, as the paper's do. Eq. 29 with Table I gives \
         {eq29:.4}, not 0.025 (E7): it would call kd = 0.026 unsafe. The model's boundary by simulation is \
         {simulated_text}, and the exact one with the fluid damping that the full model has about zero velocity is \
         {exact_fluid:.5}: for small velocities the full model is exactly that linear model, so the two agree, and \
         neither is 0.025 (it would be within {:.0} % for the verdict *holds*).",
        100.0 * g.tolerance,
    );
    Ok(ClaimReport {
        commands: vec![command(out, &g.below), command(out, &g.above)],
        findings,
        figures,
        data: vec![below_data, above_data],
        summary: format!(
            "{} {}, {} {}; kd_min = {simulated_text} (simulated), {exact_fluid:.4} (exact), eq. 29 gives {eq29:.4}",
            g.below.kd_a_s_per_rad,
            g.below.classification.class,
            g.above.kd_a_s_per_rad,
            g.above.classification.class
        ),
        ..ClaimReport::of(claim)
    })
}
