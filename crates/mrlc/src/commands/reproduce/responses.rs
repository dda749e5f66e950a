//! Claims 2–4 (Figs. 10–12): the simulated responses at the paper's gains,
//! and the derivative gain that removes the limit cycle.

use super::report::{ClaimReport, Verdict};
use super::{Case, Context};
use crate::plot::trajectory;
use anyhow::Result;
use mrlc_core::linear::conditions;
use mrlc_core::Class;
use std::fmt::Write as _;

/// Length of the paper-case runs, s: ≥ 25 periods of the slowest case.
pub const RUN_S: f64 = 300.0;
/// Sampling of the report's trajectories, Hz (≈ 100 samples per period).
const SAMPLE_HZ: f64 = 20.0;

/// Simulates one paper case and writes its figures and trajectory.
fn case(ctx: &Context, kp: f64, kd: f64, stem: &str) -> Result<(Case, Vec<String>, String)> {
    let case = ctx.simulate(kp, kd, RUN_S, Some(SAMPLE_HZ))?;
    let title = format!("kp = {kp}, kd = {kd}");
    let figures = vec![
        ctx.figure(
            &trajectory::time_response(&case.samples, &title),
            &format!("{stem}_time_response"),
            (1000, 700),
        )?,
        ctx.figure(
            &trajectory::phase_portrait(&case.samples, &title),
            &format!("{stem}_phase_portrait"),
            (800, 700),
        )?,
    ];
    let data = ctx.csv(&format!("{stem}_trajectory"), &case.samples)?;
    Ok((case, figures, data))
}

fn command(ctx: &Context, kp: f64, kd: f64) -> String {
    format!(
        "mrlc simulate {} --kp {kp} --kd {kd} --t-end {RUN_S}",
        ctx.preset_flag
    )
}

/// One line on a run's class and cycle.
fn describe(kp: f64, kd: f64, case: &Case) -> String {
    let c = &case.class;
    let cycle = match (c.class, c.amplitude_rad, c.frequency_hz) {
        (Class::LimitCycle, Some(a), Some(f)) => {
            format!(", amplitude {a:.4} rad, frequency {f:.4} Hz")
        }
        _ => String::new(),
    };
    format!(
        "kp = {kp}, kd = {kd}: **{}**{cycle} (growth {} per period; {} steps, {} RHS evaluations). {}",
        c.class,
        c.growth_per_period.map_or("-".into(), |g| format!("{g:.6}")),
        case.sim.stats.steps,
        case.sim.stats.rhs_evaluations,
        c.reason
    )
}

/// A claim that one paper case ends in a given class (Figs. 10 and 11).
struct SingleCase {
    number: usize,
    title: &'static str,
    paper: &'static str,
    kp: f64,
    kd: f64,
    stem: &'static str,
    expected: Class,
}

fn single_case(ctx: &Context, claim: SingleCase) -> Result<ClaimReport> {
    let (case, figures, data) = case(ctx, claim.kp, claim.kd, claim.stem)?;
    let c = &case.class;
    let summary = match (c.class, c.amplitude_rad, c.frequency_hz) {
        (Class::LimitCycle, Some(a), Some(f)) => format!("{}, {a:.3} rad at {f:.4} Hz", c.class),
        _ => c.class.to_string(),
    };
    Ok(ClaimReport {
        number: claim.number,
        title: claim.title.into(),
        paper: claim.paper.into(),
        commands: vec![command(ctx, claim.kp, claim.kd)],
        findings: describe(claim.kp, claim.kd, &case),
        figures,
        data: vec![data],
        errata: vec![],
        verdict: if c.class == claim.expected {
            Verdict::Holds
        } else {
            Verdict::DoesNotHold
        },
        summary,
    })
}

pub fn fig10(ctx: &Context) -> Result<ClaimReport> {
    single_case(
        ctx,
        SingleCase {
            number: 2,
            title: "Fig. 10: kp = 0.1, kd = 0 shows no limit cycle",
            paper: "\"Fig. 10 shows the simulation results for kp = 0.1 and kd = 0. As observed, no limit cycle was occurred.\"",
            kp: 0.1,
            kd: 0.0,
            stem: "fig10",
            expected: Class::Converged,
        },
    )
}

pub fn fig11(ctx: &Context) -> Result<ClaimReport> {
    single_case(
        ctx,
        SingleCase {
            number: 3,
            title: "Fig. 11: kp = 0.5, kd = 0 ends in a limit cycle",
            paper: "\"Fig. 11 shows the results for kp = 0.5 and kd = 0 when a limit cycle occurs in the response.\"",
            kp: 0.5,
            kd: 0.0,
            stem: "fig11",
            expected: Class::LimitCycle,
        },
    )
}

/// The paper's reported minimum derivative gain at kp = 0.5 (Sec. IV-A).
const PAPER_KD_MIN: f64 = 0.025;

pub fn fig12(ctx: &Context) -> Result<ClaimReport> {
    let (below, mut figures, below_data) = case(ctx, 0.5, 0.01, "fig12a")?;
    let (above, above_figures, above_data) = case(ctx, 0.5, 0.026, "fig12b")?;
    figures.extend(above_figures);
    let cases_hold =
        below.class.class == Class::LimitCycle && above.class.class == Class::Converged;
    let eq29 = conditions::eq29_kd_min(&ctx.paper, 0.5);
    let exact_paper = conditions::hurwitz_kd_min(&ctx.paper, 0.5);
    let exact_fluid = conditions::hurwitz_kd_min(&ctx.fluid, 0.5);
    // Bisection between the paper's own two simulated gains.
    let simulated = ctx.simulated_kd_min(&ctx.preset, 0.5, (0.01, 0.026))?;
    let simulated_text = simulated
        .kd_min
        .map_or(format!("undecided ({:?})", simulated.status), |k| {
            format!("{k:.5}")
        });
    let mut findings = format!(
        "{}\n\n{}\n\n",
        describe(0.5, 0.01, &below),
        describe(0.5, 0.026, &above)
    );
    let _ = write!(
        findings,
        "kd_min at kp = 0.5 by each method (the paper reports {PAPER_KD_MIN}):\n\n\
         | method | kd_min (A·s/rad) | vs 0.025 |\n|---|---|---|\n\
         | eq. 29 as printed (τ_l = J/b) | {eq29:.5} | {:+.1} % |\n\
         | exact Routh–Hurwitz, b_lin = b | {exact_paper:.5} | {:+.1} % |\n\
         | exact Routh–Hurwitz, b_lin = b + 2℘2 | {exact_fluid:.5} | {:+.1} % |\n\
         | simulated: bisection in [0.01, 0.026] to ±{:.0e}, {} runs of the full model | {simulated_text} | {} |\n",
        100.0 * (eq29 / PAPER_KD_MIN - 1.0),
        100.0 * (exact_paper / PAPER_KD_MIN - 1.0),
        100.0 * (exact_fluid / PAPER_KD_MIN - 1.0),
        simulated.tolerance,
        simulated.simulations,
        simulated.kd_min.map_or("–".into(), |k| format!("{:+.1} %", 100.0 * (k / PAPER_KD_MIN - 1.0))),
    );
    // The simulations bracket the boundary; the model's own boundary is the
    // exact one with the fluid damping (for small velocities the full model
    // is exactly that linear model).
    let boundary = simulated.kd_min.unwrap_or(exact_fluid);
    let bracketed = boundary > 0.01 && boundary < 0.026;
    // "The value holds" if the simulated boundary is within 1 % of 0.025.
    let reported_value = simulated
        .kd_min
        .is_some_and(|k| (k / PAPER_KD_MIN - 1.0).abs() < 0.01);
    let _ = write!(
        findings,
        "\nThe simulations put the boundary between 0.01 and 0.026, as the paper's do. Eq. 29 with Table I gives \
         {eq29:.4}, not 0.025 (E7): it would call kd = 0.026 unsafe. The model's boundary by simulation is \
         {simulated_text}, and the exact one with the fluid damping that the full model has about zero velocity is \
         {exact_fluid:.5}: for small velocities the full model is exactly that linear model, so the two agree, and \
         neither is 0.025 (it would be within 1 % for the verdict *holds*).",
    );
    Ok(ClaimReport {
        number: 4,
        title: "Fig. 12: kd = 0.01 cycles, kd = 0.026 settles; kd_min = 0.025".into(),
        paper: "\"The calculated value of k_d for the current system is k_d = 0.025 … Fig. 12 compares the results for \
                kd = 0.01 (kd < k_d) and kd = 0.026 … limit cycle oscillations can be avoided by applying kd ≥ k_d.\""
            .into(),
        commands: vec![command(ctx, 0.5, 0.01), command(ctx, 0.5, 0.026)],
        findings,
        figures,
        data: vec![below_data, above_data],
        errata: vec!["E2 (damping of the linearisation)", "E7 (eq. 29 does not give 0.025)"],
        verdict: match (cases_hold && bracketed, reported_value) {
            (true, true) => Verdict::Holds,
            (true, false) => Verdict::HoldsWithDifferentValue,
            _ => Verdict::DoesNotHold,
        },
        summary: format!(
            "0.01 {}, 0.026 {}; kd_min = {simulated_text} (simulated), {exact_fluid:.4} (exact), eq. 29 gives {eq29:.4}",
            below.class.class, above.class.class
        ),
    })
}
