//! Claim 9 (Sec. IV): the experiments ran the PD loop on a 1 kHz sampled
//! controller; the paper's analysis is of the continuous loop. How far does
//! sampling (and a computation delay) move kd_min at kp = 0.5?

use super::report::ClaimReport;
use super::Output;
use crate::plot::{Chart, Series, SeriesStyle};
use anyhow::Result;
use mrlc_core::report::reproduce::rig::{SampledRig, SampledRow};
use mrlc_core::report::reproduce::{Claim, Verdict};
use plotters::prelude::SeriesLabelPosition;
use std::fmt::Write as _;

pub fn render(out: &Output, claim: &Claim<SampledRig>) -> Result<ClaimReport> {
    let data = &claim.findings;
    let csv = out.csv("kd_min_vs_sample_period", &data.rows)?;
    let figure = figure(out, data)?;
    let rig: Vec<&SampledRow> = data
        .rows
        .iter()
        .filter(|r| r.sample_period_s == data.rig_period_s)
        .collect();
    Ok(ClaimReport {
        commands: vec![format!(
            "mrlc bound {} --kp {} --set controller.sample_period_s={} --set controller.delay_s={}",
            out.preset_flag, data.kp_a_per_rad, data.rig_period_s, data.rig_period_s
        )],
        findings: findings(data, claim.verdict),
        figures: vec![figure],
        data: vec![csv],
        summary: format!(
            "exact kd_min(kp = {}) at 1 kHz: {:.5} (d = 0), {:.5} (d = Ts) against {:.5} continuous",
            data.kp_a_per_rad,
            rig.first().map_or(f64::NAN, |r| r.exact_kd_min_a_s_per_rad),
            rig.last().map_or(f64::NAN, |r| r.exact_kd_min_a_s_per_rad),
            data.continuous_kd_min_a_s_per_rad
        ),
        ..ClaimReport::of(claim)
    })
}

fn figure(out: &Output, data: &SampledRig) -> Result<String> {
    let ms = |s: f64| 1e3 * s;
    let continuous = data.continuous_kd_min_a_s_per_rad;
    let simulated = |delayed: bool| -> Vec<(f64, f64)> {
        data.rows
            .iter()
            .filter(|r| (r.delay_s > 0.0) == delayed)
            .filter_map(|r| Some((ms(r.sample_period_s), r.simulated_kd_min_a_s_per_rad?)))
            .collect()
    };
    let chart = Chart::new(
        format!(
            "Smallest derivative gain without limit cycle against the sample period (kp = {})",
            data.kp_a_per_rad
        ),
        "sample period Ts (ms)",
        "kd_min (A·s/rad)",
    )
    .with(Series::new(
        "exact, sampled, d = 0",
        data.dense
            .iter()
            .map(|d| (ms(d.sample_period_s), d.no_delay_kd_min_a_s_per_rad))
            .collect(),
        SeriesStyle::Line,
        0,
    ))
    .with(Series::new(
        "exact, sampled, d = Ts",
        data.dense
            .iter()
            .map(|d| (ms(d.sample_period_s), d.one_sample_delay_kd_min_a_s_per_rad))
            .collect(),
        SeriesStyle::DashedLine,
        1,
    ))
    .with(Series::new(
        "exact, continuous",
        vec![(0.0, continuous), (20.0, continuous)],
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
    out.figure(&chart, "kd_min_vs_sample_period", (1000, 640))
}

fn findings(data: &SampledRig, verdict: Verdict) -> String {
    let mut out = format!(
        "kd_min at kp = {} for the loop sampled every Ts with a zero-order hold and a delay d (model.md §11): exact \
         by the eigenvalues of the discrete closed loop (fluid damping), and by simulation of the full model with the \
         sampled controller (bisection, ±1e-4) for Ts ≥ {} ms. The continuous loop's exact kd_min is {:.5} A·s/rad.\n\n\
         | Ts (ms) | d (ms) | exact | simulated | exact vs continuous |\n|---|---|---|---|---|\n",
        data.kp_a_per_rad,
        1e3 * data.simulated_from_s,
        data.continuous_kd_min_a_s_per_rad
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
            100.0 * data.tolerance
        )
    } else {
        format!(
            "At the rig's 1 kHz the sampled loop's exact kd_min differs from the continuous one by more than {:.0} %: \
             the continuous analysis does not carry over to the rig as it stands.",
            100.0 * data.tolerance
        )
    };
    let _ = write!(out, "\n{explanation}");
    out
}
