//! Claim 5 (eqs. 24–27): the predicted frequency and amplitude of the limit
//! cycle — the paper's formulas as printed, the corrected harmonic balance,
//! and the exact periodic orbit, each against the simulation.

use super::report::{ClaimReport, Verdict};
use super::Context;
use crate::plot::{Chart, Series, SeriesStyle};
use anyhow::Result;
use mrlc_core::orbit::{find_orbit, ShootingOptions};
use mrlc_core::prediction::describing::{describing_function, paper_psi_s, DescribingOptions};
use mrlc_core::prediction::harmonic_balance::{predict, Prediction};
use mrlc_core::prediction::options::{PredictionOptions, RollOffModel};
use mrlc_core::prediction::paper_eqs::{paper_prediction, PaperRoot};
use mrlc_core::prediction::roll_off::{RollOff, RollOffShape};
use mrlc_core::Class;
use plotters::prelude::SeriesLabelPosition;
use rayon::prelude::*;
use serde::Serialize;
use std::fmt::Write as _;

const CASES: [(f64, f64); 4] = [(0.5, 0.0), (0.5, 0.01), (1.0, 0.0), (2.0, 0.0)];
/// The targets for a useful prediction (issue 3).
const FREQUENCY_TARGET: f64 = 0.05;
const AMPLITUDE_TARGET: f64 = 0.15;

#[derive(Serialize)]
struct Row {
    kp_a_per_rad: f64,
    kd_a_s_per_rad: f64,
    simulated_class: String,
    simulated_frequency_hz: Option<f64>,
    simulated_amplitude_rad: Option<f64>,
    orbit_frequency_hz: Option<f64>,
    orbit_amplitude_rad: Option<f64>,
    orbit_max_multiplier_modulus: Option<f64>,
    corrected_frequency_hz: Option<f64>,
    corrected_amplitude_rad: Option<f64>,
    corrected_stable: Option<bool>,
    dead_zone_frequency_hz: Option<f64>,
    dead_zone_amplitude_rad: Option<f64>,
    paper_eq24_frequency_hz: Option<f64>,
    paper_eq27_amplitude_exists: bool,
}

fn relative(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    Some(a? / b? - 1.0)
}

fn pct(x: Option<f64>) -> String {
    x.map_or("–".into(), |x| format!("{:+.1} %", 100.0 * x))
}

fn num(x: Option<f64>, digits: usize) -> String {
    x.map_or("–".into(), |x| format!("{x:.digits$}"))
}

pub fn claim(ctx: &Context) -> Result<ClaimReport> {
    let rows = compute(ctx)?;
    let decision = decide(&rows);
    render(ctx, &rows, &decision)
}

/// Every case simulated, as an orbit, and predicted three ways.
fn compute(ctx: &Context) -> Result<Vec<Row>> {
    CASES
        .par_iter()
        .map(|&(kp, kd)| case(ctx, kp, kd))
        .collect::<Result<_>>()
}

fn case(ctx: &Context, kp: f64, kd: f64) -> Result<Row> {
    let sim = ctx.simulate(kp, kd, super::responses::RUN_S, None)?;
    let cycle = sim.class.class == Class::LimitCycle;
    let model = ctx.preset.with_gains(kp, kd)?.model()?;
    let orbit = find_orbit(&model, &ShootingOptions::default()).ok();
    let corrected = corrected_prediction(ctx, kp, kd, RollOffModel::ClutchLawAlongCycle)?;
    let dead_zone = corrected_prediction(ctx, kp, kd, RollOffModel::PaperDeadZone)?;
    let paper = paper_prediction(&ctx.paper, kp, kd);
    let square_root = paper.roots.iter().find(|r| r.root == PaperRoot::SquareRoot);
    Ok(Row {
        kp_a_per_rad: kp,
        kd_a_s_per_rad: kd,
        simulated_class: sim.class.class.to_string(),
        simulated_frequency_hz: sim.class.frequency_hz.filter(|_| cycle),
        simulated_amplitude_rad: sim.class.amplitude_rad.filter(|_| cycle),
        orbit_frequency_hz: orbit.as_ref().map(|o| o.frequency_hz),
        orbit_amplitude_rad: orbit.as_ref().map(|o| o.amplitude_rad),
        orbit_max_multiplier_modulus: orbit.as_ref().map(|o| o.max_nontrivial_multiplier_modulus),
        corrected_frequency_hz: corrected.frequency_hz.filter(|_| corrected.limit_cycle),
        corrected_amplitude_rad: corrected.amplitude_rad.filter(|_| corrected.limit_cycle),
        corrected_stable: corrected.stable,
        dead_zone_frequency_hz: dead_zone.frequency_hz.filter(|_| dead_zone.limit_cycle),
        dead_zone_amplitude_rad: dead_zone.amplitude_rad.filter(|_| dead_zone.limit_cycle),
        paper_eq24_frequency_hz: square_root.and_then(|r| r.frequency_hz),
        paper_eq27_amplitude_exists: square_root.is_some_and(|r| r.eq16_amplitude_exists),
    })
}

/// The three judgements against the simulation.
struct Decision {
    /// The corrected prediction is within the targets at every case.
    corrected_ok: bool,
    /// Every simulated cycle is an orbit with its multipliers inside the unit circle.
    orbits_stable: bool,
    verdict: Verdict,
}

fn decide(rows: &[Row]) -> Decision {
    let mut corrected_ok = true;
    let mut printed_ok = true;
    for r in rows {
        let ef = relative(r.corrected_frequency_hz, r.simulated_frequency_hz);
        let ea = relative(r.corrected_amplitude_rad, r.simulated_amplitude_rad);
        corrected_ok &= ef.is_some_and(|e| e.abs() <= FREQUENCY_TARGET)
            && ea.is_some_and(|e| e.abs() <= AMPLITUDE_TARGET);
        let pf = relative(r.paper_eq24_frequency_hz, r.simulated_frequency_hz);
        printed_ok &=
            pf.is_some_and(|e| e.abs() <= FREQUENCY_TARGET) && r.paper_eq27_amplitude_exists;
    }
    let orbits_stable = rows
        .iter()
        .filter(|r| r.simulated_class == Class::LimitCycle.as_str())
        .all(|r| r.orbit_max_multiplier_modulus.is_some_and(|m| m < 1.0));
    // The claim is about the equations as printed.
    Decision {
        corrected_ok,
        orbits_stable,
        verdict: match (printed_ok, corrected_ok) {
            (true, _) => Verdict::Holds,
            _ => Verdict::DoesNotHold,
        },
    }
}

fn render(ctx: &Context, rows: &[Row], decision: &Decision) -> Result<ClaimReport> {
    let data = ctx.csv("eq24_27_predictions", rows)?;
    let figure = describing_figure(ctx)?;
    Ok(ClaimReport {
        number: 5,
        title: "Eqs. 24–27: predicted frequency and amplitude of the limit cycle".into(),
        paper: "\"the frequency and amplitude of the resultant limit cycle were analytically derived as functions of \
                the system parameters\": ω from eq. 24, β from eqs. 25–26, Ψ(A) from eq. 27 (Sec. III-B)."
            .into(),
        commands: vec![
            format!("mrlc predict {} --kp 0.5 --kd 0", ctx.preset_flag),
            format!("mrlc orbit {} --kp 0.5 --kd 0", ctx.preset_flag),
        ],
        findings: findings(ctx, rows, decision),
        figures: vec![figure],
        data: vec![data],
        errata: vec!["E1", "E2", "E3", "E4", "E5", "E6"],
        verdict: decision.verdict,
        summary: format!(
            "as printed: no amplitude (E5), spurious root (E6); corrected: within 5 % / 15 % of simulation: {}",
            if decision.corrected_ok { "yes" } else { "no" }
        ),
    })
}

fn findings(ctx: &Context, rows: &[Row], decision: &Decision) -> String {
    let mut findings = String::from(
        "Limit cycles at four gain pairs: simulated (300 s, classifier), the exact periodic orbit (shooting, \
         `docs/orbits.md`), the corrected harmonic balance of model.md §7 with the fluid damping and the roll-off \
         taken from the full clutch law along the cycle (`docs/analysis.md`), the same with the paper's dead-zone \
         roll-off (eqs. 16–17), and the paper's eqs. 24–27 as printed (paper damping b, E1 applied). Errors are \
         against the simulation.\n\n\
         | kp | kd | simulated f (Hz) / A (rad) | orbit f / A | corrected f / A (error) | dead zone f / A (error) | eq. 24 f (error); eq. 27 A |\n\
         |---|---|---|---|---|---|---|\n",
    );
    for r in rows {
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
    let paper = paper_prediction(&ctx.paper, 0.5, 0.01);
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
        100.0 * FREQUENCY_TARGET,
        100.0 * AMPLITUDE_TARGET,
        if decision.corrected_ok { "yes" } else { "no" },
        num(rows.iter().filter_map(|r| r.orbit_max_multiplier_modulus).reduce(f64::max), 4),
        if decision.orbits_stable { "yes" } else { "no" },
    );
    findings
}

/// The corrected harmonic balance (fluid damping) with a given roll-off model.
fn corrected_prediction(
    ctx: &Context,
    kp: f64,
    kd: f64,
    roll_off: RollOffModel,
) -> Result<Prediction> {
    let options = {
        let mut o = PredictionOptions::default();
        o.roll_off = roll_off;
        o
    };
    Ok(predict(&ctx.model.with_gains(kp, kd)?, &options)?)
}

/// B(A) = b_lin − N(A) against the velocity amplitude, with B* and the
/// predicted cycle, at kp = 0.5, kd = 0.
fn describing_figure(ctx: &Context) -> Result<String> {
    let (kp, kd) = (0.5, 0.0);
    let prediction = corrected_prediction(ctx, kp, kd, RollOffModel::ClutchLawAlongCycle)?;
    let frozen = corrected_prediction(ctx, kp, kd, RollOffModel::ClutchLaw)?;
    let actuator = &ctx.model.actuator();
    let b_lin = ctx.fluid.b_lin_n_m_s;
    let motor = actuator.motor_speed_rad_s() / actuator.gear_ratio();
    let amplitudes: Vec<f64> = (1..=300)
        .map(|k| 0.5 * motor + 1.5 * motor * k as f64 / 300.0)
        .collect();
    let mut chart = Chart::new(
        format!("Describing-function balance, kp = {kp}, kd = {kd} (b_lin = b + 2℘2)"),
        "velocity amplitude A (rad/s)",
        "effective damping B(A) (N·m·s)",
    )
    .legend_at(SeriesLabelPosition::UpperLeft);
    if let Some(shape) = &frozen.roll_off {
        chart = with_roll_off(ctx, chart, shape, &amplitudes);
    }
    if let Some(b_star) = prediction.critical_damping_n_m_s {
        chart = with_balance(chart, &prediction, b_star, &amplitudes);
    }
    chart.y_range = Some((
        0.0,
        4.0 * prediction
            .critical_damping_n_m_s
            .unwrap_or(b_lin)
            .max(b_lin),
    ));
    ctx.figure(&chart, "eq20_describing_function", (1000, 640))
}

/// B(A) with the clutch-law roll-off (field frozen at the peak velocity)
/// and with the paper's dead zone.
fn with_roll_off(ctx: &Context, chart: Chart, shape: &RollOffShape, amplitudes: &[f64]) -> Chart {
    let actuator = &ctx.model.actuator();
    let b_lin = ctx.fluid.b_lin_n_m_s;
    let options = DescribingOptions::default();
    let roll_off = RollOff {
        clutch: *actuator.clutch(),
        motor_speed_rad_s: actuator.motor_speed_rad_s(),
        gear_ratio: actuator.gear_ratio(),
        yield_stress_pa: shape.yield_stress_pa,
    };
    let curve = amplitudes
        .iter()
        .map(|&a| (a, b_lin - describing_function(&roll_off, a, &options).gain))
        .collect();
    // The paper's ψ (eq. 14) with its δ = θ̇_m − θ̇_y and the pre-yield slope as ℘4.
    let delta = shape.threshold_rad_s;
    let p4 =
        actuator.clutch().pre_yield_slope_n_m_s() * actuator.gear_ratio() * actuator.gear_ratio();
    let dead_zone = amplitudes
        .iter()
        .map(|&a| {
            (
                a,
                if a <= delta {
                    b_lin
                } else {
                    b_lin + p4 * (1.0 - paper_psi_s(a / delta))
                },
            )
        })
        .collect();
    chart
        .with(Series::new(
            format!(
                "clutch-law roll-off, field frozen at peak velocity (τ_y = {:.0} Pa)",
                shape.yield_stress_pa
            ),
            curve,
            SeriesStyle::Line,
            0,
        ))
        .with(Series::new(
            "paper's dead zone, eqs. 16–17 (E5 sign)",
            dead_zone,
            SeriesStyle::DashedLine,
            3,
        ))
}

/// The critical damping B* across the range and the predicted cycle on it.
fn with_balance(chart: Chart, prediction: &Prediction, b_star: f64, amplitudes: &[f64]) -> Chart {
    let chart = chart.with(Series::new(
        format!("B* = {b_star:.4} N·m·s (p(jω) = 0)"),
        vec![
            (amplitudes[0], b_star),
            (amplitudes[amplitudes.len() - 1], b_star),
        ],
        SeriesStyle::DashedLine,
        1,
    ));
    match prediction.velocity_amplitude_rad_s {
        Some(a) => chart.with(Series::new(
            format!("predicted cycle (field along the cycle): A = {a:.3} rad/s"),
            vec![(a, b_star)],
            SeriesStyle::Rings(8),
            1,
        )),
        None => chart,
    }
}
