//! Claim 9 (Sec. IV): the experiments ran the PD loop on a 1 kHz sampled
//! controller; the paper's analysis is of the continuous loop. How far does
//! sampling (and a computation delay) move kd_min at kp = 0.5?

use super::report::{ClaimReport, Verdict};
use super::Context;
use crate::plot::{Chart, Series, SeriesStyle};
use anyhow::Result;
use mrlc_core::boundary::{kd_min, Method};
use mrlc_core::linear::Damping;
use mrlc_core::preset::Setting;
use mrlc_core::Preset;
use plotters::prelude::SeriesLabelPosition;
use rayon::prelude::*;
use serde::Serialize;
use std::fmt::Write as _;

const KP: f64 = 0.5;
/// Sample periods of the table, s (the paper's rig: 1 ms).
const SAMPLE_PERIODS_S: [f64; 7] = [1e-4, 5e-4, 1e-3, 2e-3, 5e-3, 1e-2, 2e-2];
/// Sample periods at and above which the boundary is also simulated, s
/// (shorter ones need 10⁶ controller samples per probe).
const SIMULATED_FROM_S: f64 = 1e-3;
/// The paper's rig samples at 1 kHz (Sec. IV).
const RIG_PERIOD_S: f64 = 1e-3;
/// Relative change of kd_min within which the continuous analysis holds
/// for the rig.
const TOLERANCE: f64 = 0.05;

#[derive(Serialize)]
struct Row {
    sample_period_s: f64,
    delay_s: f64,
    exact_kd_min_a_s_per_rad: f64,
    simulated_kd_min_a_s_per_rad: Option<f64>,
    simulations: usize,
    relative_to_continuous: f64,
}

struct RigData {
    continuous: f64,
    rows: Vec<Row>,
    /// (Ts, exact kd_min with d = 0, with d = Ts) on a fine grid.
    dense: Vec<(f64, f64, f64)>,
}

/// The preset with the controller sampled every `ts` after a delay `d`.
fn sampled(preset: &Preset, ts: f64, d: f64) -> Result<Preset> {
    let settings: Vec<Setting> = [
        format!("controller.sample_period_s={ts}"),
        format!("controller.delay_s={d}"),
    ]
    .iter()
    .map(|s| s.parse())
    .collect::<Result<_, _>>()?;
    Ok(preset.with_settings(&settings)?)
}

fn exact(preset: &Preset) -> Result<f64> {
    let model = preset.model()?.with_gains(KP, 0.0)?;
    Ok(kd_min(&model, Method::Exact(Damping::Fluid))?)
}

pub fn claim(ctx: &Context) -> Result<ClaimReport> {
    let data = compute(ctx)?;
    let verdict = verdict(&data);
    render(ctx, &data, verdict)
}

fn compute(ctx: &Context) -> Result<RigData> {
    let continuous = exact(&ctx.preset)?;
    let cases: Vec<(f64, f64)> = SAMPLE_PERIODS_S
        .iter()
        .flat_map(|&ts| [(ts, 0.0), (ts, ts)])
        .collect();
    let rows = cases
        .par_iter()
        .map(|&(ts, d)| {
            let preset = sampled(&ctx.preset, ts, d)?;
            let exact_kd = exact(&preset)?;
            let simulated = if ts >= SIMULATED_FROM_S {
                let b = (0.5 * exact_kd, 2.0 * exact_kd);
                Some(ctx.simulated_kd_min(&preset, KP, b)?)
            } else {
                None
            };
            Ok(Row {
                sample_period_s: ts,
                delay_s: d,
                exact_kd_min_a_s_per_rad: exact_kd,
                simulated_kd_min_a_s_per_rad: simulated.as_ref().and_then(|s| s.kd_min),
                simulations: simulated.map_or(0, |s| s.simulations),
                relative_to_continuous: exact_kd / continuous - 1.0,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let dense = (1..=80)
        .map(|k| {
            let ts = 0.02 * k as f64 / 80.0;
            Ok((
                ts,
                exact(&sampled(&ctx.preset, ts, 0.0)?)?,
                exact(&sampled(&ctx.preset, ts, ts)?)?,
            ))
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(RigData {
        continuous,
        rows,
        dense,
    })
}

/// The continuous analysis holds for the rig when the 1 kHz loop's exact
/// kd_min (with and without a one-sample delay) is within 5 % of it.
fn verdict(data: &RigData) -> Verdict {
    let rig = data
        .rows
        .iter()
        .filter(|r| r.sample_period_s == RIG_PERIOD_S);
    if rig
        .into_iter()
        .all(|r| r.relative_to_continuous.abs() <= TOLERANCE)
    {
        Verdict::Holds
    } else {
        Verdict::HoldsWithDifferentValue
    }
}

fn render(ctx: &Context, data: &RigData, verdict: Verdict) -> Result<ClaimReport> {
    let csv = ctx.csv("kd_min_vs_sample_period", &data.rows)?;
    let figure = figure(ctx, data)?;
    let rig: Vec<&Row> = data
        .rows
        .iter()
        .filter(|r| r.sample_period_s == RIG_PERIOD_S)
        .collect();
    Ok(ClaimReport {
        number: 9,
        title: "The rig: the continuous analysis applies to the 1 kHz sampled controller".into(),
        paper: "The experiments ran the PD loop on a dSPACE board at 1 kHz with encoders and current amplifiers \
                (Sec. IV); the analysis (Sec. III) is of the continuous loop."
            .into(),
        commands: vec![format!(
            "mrlc bound {} --kp 0.5 --set controller.sample_period_s=0.001 --set controller.delay_s=0.001",
            ctx.preset_flag
        )],
        findings: findings(data, verdict),
        figures: vec![figure],
        data: vec![csv],
        errata: vec!["E7"],
        verdict,
        summary: format!(
            "exact kd_min(kp = 0.5) at 1 kHz: {:.5} (d = 0), {:.5} (d = Ts) against {:.5} continuous",
            rig.first().map_or(f64::NAN, |r| r.exact_kd_min_a_s_per_rad),
            rig.last().map_or(f64::NAN, |r| r.exact_kd_min_a_s_per_rad),
            data.continuous
        ),
    })
}

fn figure(ctx: &Context, data: &RigData) -> Result<String> {
    let ms = |s: f64| 1e3 * s;
    let simulated = |delayed: bool| -> Vec<(f64, f64)> {
        data.rows
            .iter()
            .filter(|r| (r.delay_s > 0.0) == delayed)
            .filter_map(|r| Some((ms(r.sample_period_s), r.simulated_kd_min_a_s_per_rad?)))
            .collect()
    };
    let chart = Chart::new(
        format!(
            "Smallest derivative gain without limit cycle against the sample period (kp = {KP})"
        ),
        "sample period Ts (ms)",
        "kd_min (A·s/rad)",
    )
    .with(Series::new(
        "exact, sampled, d = 0",
        data.dense.iter().map(|d| (ms(d.0), d.1)).collect(),
        SeriesStyle::Line,
        0,
    ))
    .with(Series::new(
        "exact, sampled, d = Ts",
        data.dense.iter().map(|d| (ms(d.0), d.2)).collect(),
        SeriesStyle::DashedLine,
        1,
    ))
    .with(Series::new(
        "exact, continuous",
        vec![(0.0, data.continuous), (20.0, data.continuous)],
        SeriesStyle::DashedLine,
        2,
    ))
    .with(Series::new(
        "simulated, d = 0",
        simulated(false),
        SeriesStyle::Points(6),
        0,
    ))
    .with(Series::new(
        "simulated, d = Ts",
        simulated(true),
        SeriesStyle::Points(6),
        1,
    ))
    .legend_at(SeriesLabelPosition::UpperLeft);
    ctx.figure(&chart, "kd_min_vs_sample_period", (1000, 640))
}

fn findings(data: &RigData, verdict: Verdict) -> String {
    let mut out = format!(
        "kd_min at kp = {KP} for the loop sampled every Ts with a zero-order hold and a delay d (model.md §11): exact \
         by the eigenvalues of the discrete closed loop (fluid damping), and by simulation of the full model with the \
         sampled controller (bisection, ±1e-4) for Ts ≥ {} ms. The continuous loop's exact kd_min is {:.5} A·s/rad.\n\n\
         | Ts (ms) | d (ms) | exact | simulated | exact vs continuous |\n|---|---|---|---|---|\n",
        1e3 * SIMULATED_FROM_S,
        data.continuous
    );
    for r in &data.rows {
        let _ = writeln!(
            out,
            "| {} | {} | {:.5} | {} | {:+.2} % |",
            1e3 * r.sample_period_s,
            1e3 * r.delay_s,
            r.exact_kd_min_a_s_per_rad,
            r.simulated_kd_min_a_s_per_rad
                .map_or("-".into(), |k| format!("{k:.5}")),
            100.0 * r.relative_to_continuous
        );
    }
    let explanation = if verdict == Verdict::Holds {
        format!(
            "At the rig's 1 kHz the sampled loop's exact kd_min is within {:.0} % of the continuous one, with and \
             without a one-sample delay: the hold and the delay add a phase lag of about ω·(Ts/2 + d), a few \
             thousandths of a radian at the cycle's 0.2 Hz, so the paper's conclusions, drawn for the continuous \
             loop, apply to its rig; the table shows how much slower a controller must be before sampling matters.",
            100.0 * TOLERANCE
        )
    } else {
        format!(
            "At the rig's 1 kHz the sampled loop's exact kd_min differs from the continuous one by more than {:.0} %: \
             the continuous analysis does not carry over to the rig as it stands.",
            100.0 * TOLERANCE
        )
    };
    let _ = write!(out, "\n{explanation}");
    out
}
