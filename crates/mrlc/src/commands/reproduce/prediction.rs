//! Claim 5 (eqs. 24–27): the predicted frequency and amplitude of the limit
//! cycle — the paper's formulas as printed, the corrected harmonic balance,
//! and the exact periodic orbit, each against the simulation.

use super::report::ClaimReport;
use super::Output;
use crate::plot::{Chart, Series, SeriesStyle};
use anyhow::Result;
use mrlc_core::prediction::paper_eqs::PaperRoot;
use mrlc_core::report::reproduce::prediction::{
    relative, Balance, CyclePrediction, DampingPoint, RollOffCurves,
};
use mrlc_core::report::reproduce::Claim;
use plotters::prelude::SeriesLabelPosition;
use std::fmt::Write as _;

fn pct(x: Option<f64>) -> String {
    x.map_or("–".into(), |x| format!("{:+.1} %", 100.0 * x))
}

fn num(x: Option<f64>, digits: usize) -> String {
    x.map_or("–".into(), |x| format!("{x:.digits$}"))
}

pub fn render(out: &Output, claim: &Claim<CyclePrediction>) -> Result<ClaimReport> {
    let p = &claim.findings;
    let data = out.csv("eq24_27_predictions", &p.rows)?;
    let figure = describing_figure(out, &p.balance)?;
    Ok(ClaimReport {
        commands: vec![
            format!("mrlc predict {} --kp 0.5 --kd 0", out.preset_flag),
            format!("mrlc orbit {} --kp 0.5 --kd 0", out.preset_flag),
        ],
        findings: findings(p),
        figures: vec![figure],
        data: vec![data],
        summary: format!(
            "as printed: no amplitude (E5), spurious root (E6); corrected: within {:.0} % / {:.0} % of simulation: {}",
            100.0 * p.frequency_target,
            100.0 * p.amplitude_target,
            if p.corrected_ok { "yes" } else { "no" }
        ),
        ..ClaimReport::of(claim)
    })
}

fn findings(p: &CyclePrediction) -> String {
    let mut findings = String::from(
        "Limit cycles at four gain pairs: simulated (300 s, classifier), the exact periodic orbit (shooting, \
         `docs/orbits.md`), the corrected harmonic balance of model.md §7 with the fluid damping and the roll-off \
         taken from the full clutch law along the cycle (`docs/analysis.md`), the same with the paper's dead-zone \
         roll-off (eqs. 16–17), and the paper's eqs. 24–27 as printed (paper damping b, E1 applied). Errors are \
         against the simulation.\n\n\
         | kp | kd | simulated f (Hz) / A (rad) | orbit f / A | corrected f / A (error) | dead zone f / A (error) | eq. 24 f (error); eq. 27 A |\n\
         |---|---|---|---|---|---|---|\n",
    );
    for r in &p.rows {
        let _ =
            writeln!(
            findings,
            "| {} | {} | {} / {} | {} / {} | {} / {} ({}, {}) | {} / {} ({}, {}) | {} ({}); {} |",
            r.kp_a_per_rad,
            r.kd_a_s_per_rad,
            num(r.simulated_frequency_hz, 4),
            num(r.simulated_amplitude_rad, 3),
            num(r.orbit_frequency_hz, 4),
            num(r.orbit_amplitude_rad, 3),
            num(r.corrected_frequency_hz, 4),
            num(r.corrected_amplitude_rad, 3),
            pct(relative(r.corrected_frequency_hz, r.simulated_frequency_hz)),
            pct(relative(r.corrected_amplitude_rad, r.simulated_amplitude_rad)),
            num(r.dead_zone_frequency_hz, 4),
            num(r.dead_zone_amplitude_rad, 3),
            pct(relative(r.dead_zone_frequency_hz, r.simulated_frequency_hz)),
            pct(relative(r.dead_zone_amplitude_rad, r.simulated_amplitude_rad)),
            num(r.paper_eq24_frequency_hz, 4),
            pct(relative(r.paper_eq24_frequency_hz, r.simulated_frequency_hz)),
            if r.paper_eq27_amplitude_exists { "exists" } else { "none (Ψ > 0, E5)" },
        );
    }
    let paper = &p.paper;
    let _ = write!(
        findings,
        "\nAs printed, the equations do not predict the cycle: eq. 27 gives Ψ = (β − 1)/k_l > 0 while eq. 16 allows \
         only Ψ ≤ 0, so no amplitude exists (E5); the root β = kp·τ_l/kd of eq. 26 gives ω² = {:.3e} rad²/s² in eq. 24 \
         at kp = 0.5, kd = 0.01 (E6); and the printed quartic (25) is not satisfied by either printed root (relative \
         residuals {}), which points to a typo in its coefficients. Corrected (E1, E2, E5 and the harmonic balance of \
         §7), the prediction is within {:.0} % in frequency and {:.0} % in amplitude of the simulation at every case \
         here: **{}** (the full grid, kp 0.35–2, kd 0–0.03, is in `docs/validation.md`). Every simulated cycle is \
         also an exact periodic orbit with its non-trivial Floquet multipliers inside the unit circle (largest \
         modulus {}): **{}**.",
        paper.roots.iter().find(|r| r.root == PaperRoot::KpTauLOverKd).map_or(f64::NAN, |r| r.omega_squared_rad2_s2),
        paper.roots.iter().map(|r| format!("{:.1e}", r.quartic_relative_residual)).collect::<Vec<_>>().join(" and "),
        100.0 * p.frequency_target,
        100.0 * p.amplitude_target,
        if p.corrected_ok { "yes" } else { "no" },
        num(p.rows.iter().filter_map(|r| r.orbit_max_multiplier_modulus).reduce(f64::max), 4),
        if p.orbits_stable { "yes" } else { "no" },
    );
    findings
}

/// B(A) = b_lin − N(A) against the velocity amplitude, with B* and the
/// predicted cycle.
fn describing_figure(out: &Output, b: &Balance) -> Result<String> {
    let (kp, kd) = (b.kp_a_per_rad, b.kd_a_s_per_rad);
    let mut chart = Chart::new(
        format!("Describing-function balance, kp = {kp}, kd = {kd} (b_lin = b + 2℘2)"),
        "velocity amplitude A (rad/s)",
        "effective damping B(A) (N·m·s)",
    )
    .legend_at(SeriesLabelPosition::UpperLeft);
    if let Some(curves) = &b.roll_off {
        chart = with_roll_off(chart, curves);
    }
    if let Some(b_star) = b.critical_damping_n_m_s {
        chart = with_balance(chart, b, b_star);
    }
    let b_lin = b.b_lin_n_m_s;
    chart.y_range = Some((
        0.0,
        4.0 * b.critical_damping_n_m_s.unwrap_or(b_lin).max(b_lin),
    ));
    out.figure(&chart, "eq20_describing_function", (1000, 640))
}

/// B(A) with the clutch-law roll-off (field frozen at the peak velocity)
/// and with the paper's dead zone.
fn with_roll_off(chart: Chart, curves: &RollOffCurves) -> Chart {
    let points = |c: &[DampingPoint]| {
        c.iter()
            .map(|p| (p.velocity_amplitude_rad_s, p.damping_n_m_s))
            .collect()
    };
    chart
        .with(Series::new(
            format!(
                "clutch-law roll-off, field frozen at peak velocity (τ_y = {:.0} Pa)",
                curves.yield_stress_pa
            ),
            points(&curves.clutch_law),
            SeriesStyle::Line,
            0,
        ))
        .with(Series::new(
            "paper's dead zone, eqs. 16–17 (E5 sign)",
            points(&curves.dead_zone),
            SeriesStyle::DashedLine,
            3,
        ))
}

/// The critical damping B* across the range and the predicted cycle on it.
fn with_balance(chart: Chart, b: &Balance, b_star: f64) -> Chart {
    let (first, last) = b.amplitude_range_rad_s;
    let chart = chart.with(Series::new(
        format!("B* = {b_star:.4} N·m·s (p(jω) = 0)"),
        vec![(first, b_star), (last, b_star)],
        SeriesStyle::DashedLine,
        1,
    ));
    match b.velocity_amplitude_rad_s {
        Some(a) => chart.with(Series::new(
            format!("predicted cycle (field along the cycle): A = {a:.3} rad/s"),
            vec![(a, b_star)],
            SeriesStyle::Rings(8),
            1,
        )),
        None => chart,
    }
}
