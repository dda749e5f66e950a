//! Claim 8 (conclusion): a faster magnetic circuit (smaller τ_T) widens the
//! stable gain region.

use super::report::ClaimReport;
use super::Output;
use crate::plot::{Chart, Series, SeriesStyle};
use anyhow::Result;
use mrlc_core::report::reproduce::bandwidth::{Bandwidth, BandwidthFormulas};
use mrlc_core::report::reproduce::{Claim, Verdict};
use plotters::prelude::SeriesLabelPosition;
use std::fmt::Write as _;

fn kd(value: Option<f64>) -> String {
    value.map_or("undecided".into(), |k| format!("{k:.5}"))
}

pub fn render(out: &Output, claim: &Claim<Bandwidth>) -> Result<ClaimReport> {
    let data = &claim.findings;
    let rows = &data.rows;
    let csv = out.csv("kd_min_vs_tau_t", rows)?;
    let figure = figure(out, data)?;
    Ok(ClaimReport {
        commands: vec![format!(
            "mrlc bound {} --kp {}   # at Table I's τ_T; edit magnetic.lambda*_per_s in a copy for others",
            out.preset_flag, data.kp_a_per_rad
        )],
        findings: findings(data, claim.verdict),
        figures: vec![figure],
        data: vec![csv],
        summary: format!(
            "simulated kd_min(kp = {}) from {} at τ_T = {} s to {} at {} s",
            data.kp_a_per_rad,
            kd(rows[0].simulated_kd_min_a_s_per_rad),
            rows[0].tau_t_s,
            kd(rows[rows.len() - 1].simulated_kd_min_a_s_per_rad),
            rows[rows.len() - 1].tau_t_s
        ),
        ..ClaimReport::of(claim)
    })
}

/// The formulas on the fine grid of τ_T, the simulations at the table's points.
fn figure(out: &Output, data: &Bandwidth) -> Result<String> {
    let curve = |f: fn(&BandwidthFormulas) -> f64| {
        data.dense
            .iter()
            .map(|d| (d.tau_t_s, f(d)))
            .collect::<Vec<_>>()
    };
    let chart = Chart::new(
        format!(
            "Smallest derivative gain without limit cycle against τ_T (kp = {})",
            data.kp_a_per_rad
        ),
        "magnetic time constant τ_T (s)",
        "kd_min (A·s/rad)",
    )
    .with(Series::new(
        "exact, b_lin = b + 2℘2",
        curve(|d| d.exact_fluid_kd_min_a_s_per_rad),
        SeriesStyle::Line,
        0,
    ))
    .with(Series::new(
        "exact, b_lin = b",
        curve(|d| d.exact_paper_kd_min_a_s_per_rad),
        SeriesStyle::DashedLine,
        2,
    ))
    .with(Series::new(
        "eq. 29 as printed",
        curve(|d| d.eq29_kd_min_a_s_per_rad),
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
    out.figure(&chart, "kd_min_vs_tau_t", (1000, 640))
}

fn findings(data: &Bandwidth, verdict: Verdict) -> String {
    let rows = &data.rows;
    let runs = data.simulations;
    let mut findings = format!(
        "kd_min at kp = {} as τ_T varies, with c scaled with λ so that k_T is unchanged. Simulated: bisection on kd \
         in [{}, {}] to ±1e-4 with the full model ({runs} runs in all).\n\n\
         | τ_T (s) | λ (1/s) | simulated | exact, fluid | exact, b only | eq. 29 |\n|---|---|---|---|---|---|\n",
        data.kp_a_per_rad, data.bracket_a_s_per_rad.0, data.bracket_a_s_per_rad.1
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
    let free = data.no_kd_needed_up_to_tau_t_s;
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
