//! Claim 7 (eq. 30, Fig. 13): for kd = 0 the limit-cycle frequency grows
//! about as √kp; measured 1.9048 Hz at kp = 1 and 2.4876 Hz at kp = 2.

use super::report::ClaimReport;
use super::Output;
use crate::plot::{Chart, Series, SeriesStyle, Stacked};
use anyhow::Result;
use mrlc_core::report::reproduce::frequency::{FrequencyGrowth, FrequencyPoint};
use mrlc_core::report::reproduce::frequency_fit::QuasiLinear;
use mrlc_core::report::reproduce::Claim;
use plotters::prelude::SeriesLabelPosition;
use std::fmt::Write as _;

fn pairs(points: &[FrequencyPoint]) -> Vec<(f64, f64)> {
    points
        .iter()
        .map(|p| (p.kp_a_per_rad, p.frequency_hz))
        .collect()
}

pub fn render(out: &Output, claim: &Claim<FrequencyGrowth>) -> Result<ClaimReport> {
    let data = &claim.findings;
    let csv = out.csv("fig13_frequency_vs_kp", &data.rows)?;
    let figure = figure(out, data)?;
    let mut findings = findings(data);
    findings.push_str(&identification(&data.quasi_linear));
    findings.push_str(&super::frequency_fit::full_model(
        &data.full_model,
        &data.quasi_linear,
    ));
    let measured_ratio = data.measured[1].frequency_hz / data.measured[0].frequency_hz;
    Ok(ClaimReport {
        commands: vec![
            format!(
                "mrlc simulate {} --kp 1 --kd 0 --x0 2.5,0,0,0",
                out.preset_flag
            ),
            "mrlc identify --paper".into(),
            "mrlc fit --paper --free magnetic.lambda_per_s,magnetic.c_per_m_s".into(),
        ],
        findings,
        figures: vec![figure],
        data: vec![csv],
        summary: match &data.trend {
            Some(t) => format!(
                "simulated ratio {:.3} vs √2 = 1.414 and measured {measured_ratio:.3}",
                t.ratio
            ),
            None => "no cycle at kp = 1 or 2".into(),
        },
        ..ClaimReport::of(claim)
    })
}

/// The two stacked charts: absolute frequencies, and relative to kp = 1.
fn figure(out: &Output, data: &FrequencyGrowth) -> Result<String> {
    let absolute = Chart::new(
        "Limit-cycle frequency against kp (kd = 0)",
        "proportional gain kp (A/rad)",
        "frequency (Hz)",
    )
    .with(Series::new(
        "simulation (full model)",
        pairs(&data.simulated),
        SeriesStyle::Points(5),
        0,
    ))
    .with(Series::new(
        "eq. 30 with E1: √(kp·k_T/J)/2π",
        pairs(&data.eq30),
        SeriesStyle::DashedLine,
        1,
    ))
    .with(Series::new(
        "corrected prediction (harmonic balance, §7)",
        pairs(&data.corrected),
        SeriesStyle::Line,
        2,
    ))
    .with(Series::new(
        "measured on the paper's robot (Fig. 13)",
        pairs(&data.measured),
        SeriesStyle::Crosses(8),
        3,
    ))
    .legend_at(SeriesLabelPosition::UpperLeft);
    // The claim is about the trend: each curve relative to its value at kp = 1.
    let mut relative = Chart::new(
        "The same, relative to kp = 1",
        "proportional gain kp (A/rad)",
        "f(kp) / f(kp = 1)",
    )
    .with(Series::new(
        "√kp (eq. 30)",
        data.eq30
            .iter()
            .map(|p| (p.kp_a_per_rad, p.kp_a_per_rad.sqrt()))
            .collect(),
        SeriesStyle::DashedLine,
        1,
    ))
    .with(Series::new(
        "measured (Fig. 13)",
        data.measured
            .iter()
            .map(|p| {
                (
                    p.kp_a_per_rad,
                    p.frequency_hz / data.measured[0].frequency_hz,
                )
            })
            .collect(),
        SeriesStyle::Crosses(8),
        3,
    ))
    .legend_at(SeriesLabelPosition::UpperLeft);
    if let Some(f1) = data.at(1.0) {
        relative = relative.with(Series::new(
            "simulation",
            data.simulated
                .iter()
                .map(|p| (p.kp_a_per_rad, p.frequency_hz / f1))
                .collect(),
            SeriesStyle::Points(5),
            0,
        ));
    }
    out.figure(
        &Stacked {
            charts: vec![absolute, relative],
            side_by_side: false,
        },
        "fig13_frequency_vs_kp",
        (1000, 1000),
    )
}

/// The sweep's table, then the trend against √kp and the measured points.
fn findings(data: &FrequencyGrowth) -> String {
    let mut findings = String::from(
        "Simulated from θ = 2.5 rad (near the cycle, so cycles close to the boundary settle within 300 s):\n\n\
         | kp (A/rad) | class | simulated f (Hz) | corrected prediction f (Hz) | eq. 30 f (Hz) | amplitude (rad) |\n|---|---|---|---|---|---|\n",
    );
    for r in &data.rows {
        let _ = writeln!(
            findings,
            "| {} | {} | {} | {} | {:.4} | {} |",
            r.kp_a_per_rad,
            r.class,
            r.simulated_frequency_hz
                .map_or("-".into(), |f| format!("{f:.4}")),
            r.corrected_frequency_hz
                .map_or("-".into(), |f| format!("{f:.4}")),
            r.eq30_frequency_hz,
            r.simulated_amplitude_rad
                .map_or("-".into(), |a| format!("{a:.3}")),
        );
    }
    let Some(t) = &data.trend else {
        findings.push_str("\nkp = 1 or kp = 2 did not settle to a limit cycle in the simulation.");
        return findings;
    };
    let measured_ratio = data.measured[1].frequency_hz / data.measured[0].frequency_hz;
    let (ratio, exponent, f1, f2) = (
        t.ratio,
        t.exponent,
        t.frequency_at_kp1_hz,
        t.frequency_at_kp2_hz,
    );
    let _ = write!(
        findings,
        "\nFrequency ratio f(kp = 2)/f(kp = 1): simulation {ratio:.4} (f ∝ kp^{exponent:.3}), eq. 30 √2 = {:.4}, \
         measured {measured_ratio:.4} (kp^{:.3}). The preset's absolute frequencies ({f1:.3} and {f2:.3} Hz) \
         are far below the robot's (1.9048 and 2.4876 Hz): the preset's coil gain c and the link inertia are \
         assumed or taken from Table I, not identified on that robot (see the identification below).",
        2f64.sqrt(),
        measured_ratio.ln() / 2f64.ln(),
    );
    let _ = write!(
        findings,
        "\n\nCriteria: the √kp trend holds if the exponent is within {} of 0.5 (here {}); the measured values \
         hold if both simulated frequencies are within {:.0} % of them (here {}).",
        data.exponent_tolerance,
        if t.trend { "yes" } else { "no" },
        100.0 * data.value_tolerance,
        if t.values { "yes" } else { "no" },
    );
    findings
}

/// What τ_T the measured frequencies imply under the corrected relations
/// (model.md §7), and how well the same fit recovers the preset's own τ_T
/// from its simulated frequencies.
fn identification(q: &QuasiLinear) -> String {
    let fig13 = &q.fig13;
    let id = &fig13.identification;
    let mut md = format!(
        "\n\n**What the measured frequencies imply (identification).** Fitting the corrected relations \
         (ω² = k_T·kp/(J + B·τ_T) = (B + k_T·kd)/(J·τ_T), B eliminated) exactly to the two Fig. 13 points gives \
         τ_T = {:.4} s (λ = {:.1} 1/s; interval {:.4}–{:.4} s for an assumed {:.0} % error per frequency, the paper \
         states none) and k_T/J = {:.1} 1/(A·s²). Table I's λ = {} 1/s means τ_T = {:.4} s: the measured \
         frequencies imply a magnetic circuit {:.1}× faster than Table I's. With Table I's τ_T and the kp = 1 point, \
         the relations predict {:.3} Hz at kp = 2 (√kp predicts {:.3} Hz; measured 2.4876 Hz).",
        id.tau_t_s.value,
        id.lambda_per_s.value,
        id.tau_t_s.low,
        id.tau_t_s.high,
        100.0 * q.assumed_frequency_rel_std,
        id.k_t_over_j.value,
        fig13.table1_lambda_per_s,
        fig13.table1_tau_t_s,
        1.0 / fig13.tau_t_ratio_to_table1,
        fig13.table1_predicted_second_frequency_hz,
        fig13.sqrt_law_second_frequency_hz,
    );
    // The same fit on this model's own simulated cycles, whose τ_T is known.
    if let Some(own) = &q.own {
        let truth = own.true_tau_t_s;
        match (own.tau_t_s, &own.error) {
            (Some(tau), _) => md.push_str(&format!(
                " The same fit applied to this model's simulated cycles at kp = 1 and 2 (true τ_T = {truth:.4} s) returns \
                 τ_T = {tau:.4} s ({:+.0} %): at kd = 0 the cycles reach deep into the roll-off, where the quasi-linear \
                 relations are not accurate, so the τ_T read off Fig. 13 is an indication, not a measurement \
                 (`docs/measurement.md`).",
                100.0 * (tau / truth - 1.0)
            )),
            (None, e) => md.push_str(&format!(
                " The same fit on this model's simulated cycles at kp = 1 and 2 (true τ_T = {truth:.4} s) fails: {}. \
                 The τ_T read off Fig. 13 is therefore an indication, not a measurement.",
                e.as_deref().unwrap_or("")
            )),
        }
    }
    md
}
