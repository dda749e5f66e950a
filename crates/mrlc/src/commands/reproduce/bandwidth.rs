//! Claim 8 (conclusion): a faster magnetic circuit (smaller τ_T) widens the
//! stable gain region.

use super::report::{ClaimReport, Verdict};
use super::Context;
use crate::plot::{Chart, Series, SeriesStyle};
use anyhow::Result;
use mrlc_core::linear::{conditions, Damping, LinearModel};
use plotters::prelude::SeriesLabelPosition;
use rayon::prelude::*;
use serde::Serialize;
use std::fmt::Write as _;

/// Magnetic time constants, s (the paper's Table I has 1/7.69 = 0.130 s).
const TAU_T_S: [f64; 8] = [0.01, 0.02, 0.04, 0.07, 0.1, 0.13, 0.2, 0.3];
const KP: f64 = 0.5;
/// Bisection bracket on kd, A·s/rad: wide, not taken from the theory.
const BRACKET: (f64, f64) = (0.0, 0.2);

#[derive(Serialize)]
struct Row {
    tau_t_s: f64,
    lambda_per_s: f64,
    simulated_kd_min_a_s_per_rad: Option<f64>,
    simulations: usize,
    exact_fluid_kd_min_a_s_per_rad: f64,
    exact_paper_kd_min_a_s_per_rad: f64,
    eq29_kd_min_a_s_per_rad: f64,
}

/// The preset with τ_T = 1/λ for both circuits, c scaled with λ so that the
/// torque per ampere k_T stays the same (a faster circuit, not a weaker one):
/// the tied key `magnetic.time_constant_s`.
fn with_tau(ctx: &Context, tau_t_s: f64) -> Result<mrlc_core::Preset> {
    let key = mrlc_core::preset::Key::Tied(mrlc_core::preset::Tied::TimeConstantS);
    Ok(ctx.preset.with(&key, tau_t_s)?)
}

fn kd(value: Option<f64>) -> String {
    value.map_or("undecided".into(), |k| format!("{k:.5}"))
}

pub fn claim(ctx: &Context) -> Result<ClaimReport> {
    let data = compute(ctx)?;
    let verdict = verdict(&data);
    render(ctx, &data, verdict)
}

/// The formulas at one τ_T: (τ_T, exact fluid, exact paper, eq. 29).
type Formulas = (f64, f64, f64, f64);

struct BandwidthData {
    /// The table's points, each with its simulated boundary.
    rows: Vec<Row>,
    /// The formulas on a fine grid of τ_T.
    dense: Vec<Formulas>,
}

fn compute(ctx: &Context) -> Result<BandwidthData> {
    let rows: Vec<Row> = TAU_T_S
        .par_iter()
        .map(|&tau| {
            let preset = with_tau(ctx, tau)?;
            let model = preset.model()?;
            let fluid = LinearModel::new(&model, Damping::Fluid)?;
            let paper = LinearModel::new(&model, Damping::Paper)?;
            let simulated = ctx.simulated_kd_min(&preset, KP, BRACKET)?;
            Ok(Row {
                tau_t_s: tau,
                lambda_per_s: 1.0 / tau,
                simulated_kd_min_a_s_per_rad: simulated.kd_min,
                simulations: simulated.simulations,
                exact_fluid_kd_min_a_s_per_rad: conditions::hurwitz_kd_min(&fluid, KP),
                exact_paper_kd_min_a_s_per_rad: conditions::hurwitz_kd_min(&paper, KP),
                eq29_kd_min_a_s_per_rad: conditions::eq29_kd_min(&paper, KP),
            })
        })
        .collect::<Result<_>>()?;
    let mut dense = Vec::new();
    for k in 0..=120 {
        let tau = 0.005 + 0.3 * k as f64 / 120.0;
        let model = with_tau(ctx, tau)?.model()?;
        let fluid = LinearModel::new(&model, Damping::Fluid)?;
        let paper = LinearModel::new(&model, Damping::Paper)?;
        dense.push((
            tau,
            conditions::hurwitz_kd_min(&fluid, KP),
            conditions::hurwitz_kd_min(&paper, KP),
            conditions::eq29_kd_min(&paper, KP),
        ));
    }
    Ok(BandwidthData { rows, dense })
}

/// Judged on the simulated boundary (the full model): it must not fall as
/// τ_T grows, and must grow over the range.
fn verdict(data: &BandwidthData) -> Verdict {
    let rows = &data.rows;
    let simulated: Vec<f64> = rows
        .iter()
        .filter_map(|r| r.simulated_kd_min_a_s_per_rad)
        .collect();
    let increasing = simulated.len() == rows.len()
        && simulated.windows(2).all(|w| w[1] >= w[0])
        && simulated[simulated.len() - 1] > simulated[0];
    if increasing {
        Verdict::Holds
    } else {
        Verdict::DoesNotHold
    }
}

fn render(ctx: &Context, data: &BandwidthData, verdict: Verdict) -> Result<ClaimReport> {
    let rows = &data.rows;
    let csv = ctx.csv("kd_min_vs_tau_t", rows)?;
    let figure = figure(ctx, data)?;
    Ok(ClaimReport {
        number: 8,
        title: "Conclusion: a faster magnetic circuit widens the stable gain region".into(),
        paper: "\"it is required to minimize τ_T … high bandwidth magnetic circuit is essential if the goal is to avoid \
                the occurrence of limit cycles\" (Sec. III-C, V)."
            .into(),
        commands: vec![format!(
            "mrlc bound {} --kp 0.5   # at Table I's τ_T; edit magnetic.lambda*_per_s in a copy for others",
            ctx.preset_flag
        )],
        findings: findings(data, verdict),
        figures: vec![figure],
        data: vec![csv],
        errata: vec!["E2", "E7"],
        verdict,
        summary: format!(
            "simulated kd_min(kp = 0.5) from {} at τ_T = {} s to {} at {} s",
            kd(rows[0].simulated_kd_min_a_s_per_rad),
            rows[0].tau_t_s,
            kd(rows[rows.len() - 1].simulated_kd_min_a_s_per_rad),
            rows[rows.len() - 1].tau_t_s
        ),
    })
}

/// The formulas on the fine grid of τ_T, the simulations at the table's points.
fn figure(ctx: &Context, data: &BandwidthData) -> Result<String> {
    let curve =
        |f: fn(&Formulas) -> f64| data.dense.iter().map(|d| (d.0, f(d))).collect::<Vec<_>>();
    let chart = Chart::new(
        format!("Smallest derivative gain without limit cycle against τ_T (kp = {KP})"),
        "magnetic time constant τ_T (s)",
        "kd_min (A·s/rad)",
    )
    .with(Series::new(
        "exact, b_lin = b + 2℘2",
        curve(|d| d.1),
        SeriesStyle::Line,
        0,
    ))
    .with(Series::new(
        "exact, b_lin = b",
        curve(|d| d.2),
        SeriesStyle::DashedLine,
        2,
    ))
    .with(Series::new(
        "eq. 29 as printed",
        curve(|d| d.3),
        SeriesStyle::DashedLine,
        1,
    ))
    .with(Series::new(
        "simulated (bisection, full model)",
        data.rows
            .iter()
            .filter_map(|r| Some((r.tau_t_s, r.simulated_kd_min_a_s_per_rad?)))
            .collect(),
        SeriesStyle::Points(6),
        3,
    ))
    .legend_at(SeriesLabelPosition::UpperLeft);
    ctx.figure(&chart, "kd_min_vs_tau_t", (1000, 640))
}

fn findings(data: &BandwidthData, verdict: Verdict) -> String {
    let rows = &data.rows;
    let runs: usize = rows.iter().map(|r| r.simulations).sum();
    let mut findings = format!(
        "kd_min at kp = {KP} as τ_T varies, with c scaled with λ so that k_T is unchanged. Simulated: bisection on kd \
         in [{}, {}] to ±1e-4 with the full model ({runs} runs in all).\n\n\
         | τ_T (s) | λ (1/s) | simulated | exact, fluid | exact, b only | eq. 29 |\n|---|---|---|---|---|---|\n",
        BRACKET.0, BRACKET.1
    );
    for r in rows {
        let _ = writeln!(
            findings,
            "| {} | {:.2} | {} | {:.5} | {:.5} | {:.5} |",
            r.tau_t_s,
            r.lambda_per_s,
            kd(r.simulated_kd_min_a_s_per_rad),
            r.exact_fluid_kd_min_a_s_per_rad,
            r.exact_paper_kd_min_a_s_per_rad,
            r.eq29_kd_min_a_s_per_rad
        );
    }
    let free = rows
        .iter()
        .filter(|r| r.simulated_kd_min_a_s_per_rad == Some(0.0))
        .map(|r| r.tau_t_s)
        .reduce(f64::max);
    let _ = write!(
        findings,
        "\nThe simulated kd_min grows with τ_T over the range: **{}**. A faster magnetic circuit needs less \
         derivative gain, so the stable region in (kp, kd) widens.{}",
        if verdict == Verdict::Holds { "yes" } else { "no" },
        free.map_or(String::new(), |t| format!(
            " With the fluid's own damping, up to τ_T = {t} s this kp needs no derivative gain at all."
        )),
    );
    findings
}
