//! Claim 7 (eq. 30, Fig. 13): for kd = 0 the limit-cycle frequency grows
//! about as √kp; measured 1.9048 Hz at kp = 1 and 2.4876 Hz at kp = 2.

use super::report::{ClaimReport, Verdict};
use super::Context;
use crate::plot::{Chart, Series, SeriesStyle, Stacked};
use anyhow::Result;
use mrlc_core::measure::{identify, paper_fig13, IdentifyOptions, MeasuredPoint, FIG13_POINTS};
use mrlc_core::prediction::harmonic_balance::predict;
use mrlc_core::prediction::options::PredictionOptions;
use mrlc_core::Class;
use plotters::prelude::SeriesLabelPosition;
use rayon::prelude::*;
use serde::Serialize;
use std::fmt::Write as _;

/// The paper's measured limit-cycle frequencies, (kp A/rad, Hz) (Fig. 13),
/// read from [`FIG13_POINTS`].
pub const MEASURED: [(f64, f64); 2] = [
    (FIG13_POINTS[0].kp_a_per_rad, FIG13_POINTS[0].frequency_hz),
    (FIG13_POINTS[1].kp_a_per_rad, FIG13_POINTS[1].frequency_hz),
];
const KP_SWEEP: [f64; 12] = [0.35, 0.4, 0.5, 0.6, 0.75, 0.9, 1.0, 1.2, 1.4, 1.6, 1.8, 2.0];
/// Start near the cycle so that even kp close to the boundary settles in the run.
const START_RAD: f64 = 2.5;
const RUN_S: f64 = 300.0;

#[derive(Serialize)]
struct Row {
    kp_a_per_rad: f64,
    class: String,
    simulated_frequency_hz: Option<f64>,
    simulated_amplitude_rad: Option<f64>,
    eq30_frequency_hz: f64,
    corrected_frequency_hz: Option<f64>,
}

/// The corrected harmonic-balance frequency (fluid damping, clutch-law
/// roll-off along the cycle), when it predicts a cycle.
fn corrected_hz(ctx: &Context, kp: f64) -> Option<f64> {
    let p = predict(
        &ctx.model.with_gains(kp, 0.0).ok()?,
        &PredictionOptions::default(),
    )
    .ok()?;
    p.frequency_hz.filter(|_| p.limit_cycle)
}

/// Eq. 30 with E1 (k_l = 1/b): ω = √(kp·k_T·k_l/τ_l) = √(kp·k_T/J).
pub fn eq30_hz(ctx: &Context, kp: f64) -> f64 {
    mrlc_core::prediction::paper_eqs::eq30_frequency_hz(&ctx.fluid, kp)
}

pub fn claim(ctx: &Context) -> Result<ClaimReport> {
    let data = compute(ctx)?;
    let decision = decide(&data);
    render(ctx, &data, &decision)
}

/// The numbers behind the claim: the simulated sweep and the corrected
/// prediction's curve.
struct FrequencyData {
    rows: Vec<Row>,
    /// (kp, simulated frequency) of the runs that settled to a cycle.
    simulated: Vec<(f64, f64)>,
    /// (kp, corrected prediction) on a fine grid, where it predicts a cycle.
    corrected: Vec<(f64, f64)>,
}

impl FrequencyData {
    /// The simulated frequency at this kp of the sweep, if it cycled.
    fn at(&self, kp: f64) -> Option<f64> {
        self.simulated.iter().find(|p| p.0 == kp).map(|p| p.1)
    }
}

/// The simulated trend between kp = 1 and kp = 2, and the two criteria.
struct Trend {
    f1: f64,
    f2: f64,
    ratio: f64,
    exponent: f64,
    /// The exponent is within 0.1 of ½.
    trend: bool,
    /// Both frequencies are within 10 % of the measured ones.
    values: bool,
}

struct Decision {
    /// `None` when kp = 1 or kp = 2 did not settle to a cycle.
    trend: Option<Trend>,
    verdict: Verdict,
}

fn compute(ctx: &Context) -> Result<FrequencyData> {
    let rows: Vec<Row> = KP_SWEEP
        .par_iter()
        .map(|&kp| {
            let c = ctx
                .simulate_from(kp, 0.0, [START_RAD, 0.0, 0.0, 0.0], RUN_S, None)?
                .class;
            let cycle = c.class == Class::LimitCycle;
            Ok(Row {
                kp_a_per_rad: kp,
                class: c.class.to_string(),
                simulated_frequency_hz: c.frequency_hz.filter(|_| cycle),
                simulated_amplitude_rad: c.amplitude_rad.filter(|_| cycle),
                eq30_frequency_hz: eq30_hz(ctx, kp),
                corrected_frequency_hz: corrected_hz(ctx, kp),
            })
        })
        .collect::<Result<_>>()?;
    let simulated = rows
        .iter()
        .filter_map(|r| Some((r.kp_a_per_rad, r.simulated_frequency_hz?)))
        .collect();
    let corrected = (0..=40)
        .map(|k| 0.3 + 1.75 * k as f64 / 40.0)
        .filter_map(|kp| Some((kp, corrected_hz(ctx, kp)?)))
        .collect();
    Ok(FrequencyData {
        rows,
        simulated,
        corrected,
    })
}

fn decide(data: &FrequencyData) -> Decision {
    let (Some(f1), Some(f2)) = (data.at(1.0), data.at(2.0)) else {
        return Decision {
            trend: None,
            verdict: Verdict::DoesNotHold,
        };
    };
    let ratio = f2 / f1;
    let exponent = ratio.ln() / 2f64.ln();
    // The trend holds if the exponent is within 0.1 of ½; the values
    // hold if both frequencies are within 10 % of the measured ones.
    let trend = (exponent - 0.5).abs() <= 0.1;
    let values = [(f1, MEASURED[0].1), (f2, MEASURED[1].1)]
        .iter()
        .all(|(f, m)| (f / m - 1.0).abs() <= 0.1);
    let verdict = match (trend, values) {
        (true, true) => Verdict::Holds,
        (true, false) => Verdict::HoldsWithDifferentValue,
        _ => Verdict::DoesNotHold,
    };
    Decision {
        trend: Some(Trend {
            f1,
            f2,
            ratio,
            exponent,
            trend,
            values,
        }),
        verdict,
    }
}

fn render(ctx: &Context, data: &FrequencyData, decision: &Decision) -> Result<ClaimReport> {
    let csv = ctx.csv("fig13_frequency_vs_kp", &data.rows)?;
    let figure = figure(ctx, data)?;
    let mut findings = findings(data, decision);
    findings.push_str(&identification(ctx, data.at(1.0), data.at(2.0))?);
    findings.push_str(&super::frequency_fit::full_model(
        ctx,
        data.at(1.0),
        data.at(2.0),
    )?);
    let measured_ratio = MEASURED[1].1 / MEASURED[0].1;
    Ok(ClaimReport {
        number: 7,
        title: "Eq. 30, Fig. 13: for kd = 0 the frequency grows about as √kp".into(),
        paper: "\"the frequency of the limit cycle is expected to grow proportionally with the root square of kp. The \
                limit cycle frequencies for kp = 1 and kp = 2 were f = 1.9048 Hz and f = 2.4876 Hz … approximately √2 \
                times\" (Sec. IV-B, eq. 30)."
            .into(),
        commands: vec![
            format!("mrlc simulate {} --kp 1 --kd 0 --x0 2.5,0,0,0", ctx.preset_flag),
            "mrlc identify --paper".into(),
            "mrlc fit --paper --free magnetic.lambda_per_s,magnetic.c_per_m_s".into(),
        ],
        findings,
        figures: vec![figure],
        data: vec![csv],
        errata: vec!["E1 (k_l = 1/b, so eq. 30 is √(kp·k_T/J))"],
        verdict: decision.verdict,
        summary: match &decision.trend {
            Some(t) => format!(
                "simulated ratio {:.3} vs √2 = 1.414 and measured {measured_ratio:.3}",
                t.ratio
            ),
            None => "no cycle at kp = 1 or 2".into(),
        },
    })
}

/// The two stacked charts: absolute frequencies, and relative to kp = 1.
fn figure(ctx: &Context, data: &FrequencyData) -> Result<String> {
    let fine = || (0..=100).map(|k| 0.3 + 1.75 * k as f64 / 100.0);
    let absolute = Chart::new(
        "Limit-cycle frequency against kp (kd = 0)",
        "proportional gain kp (A/rad)",
        "frequency (Hz)",
    )
    .with(Series::new(
        "simulation (full model)",
        data.simulated.clone(),
        SeriesStyle::Points(5),
        0,
    ))
    .with(Series::new(
        "eq. 30 with E1: √(kp·k_T/J)/2π",
        fine().map(|kp| (kp, eq30_hz(ctx, kp))).collect(),
        SeriesStyle::DashedLine,
        1,
    ))
    .with(Series::new(
        "corrected prediction (harmonic balance, §7)",
        data.corrected.clone(),
        SeriesStyle::Line,
        2,
    ))
    .with(Series::new(
        "measured on the paper's robot (Fig. 13)",
        MEASURED.to_vec(),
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
        fine().map(|kp| (kp, kp.sqrt())).collect(),
        SeriesStyle::DashedLine,
        1,
    ))
    .with(Series::new(
        "measured (Fig. 13)",
        MEASURED
            .iter()
            .map(|&(kp, f)| (kp, f / MEASURED[0].1))
            .collect(),
        SeriesStyle::Crosses(8),
        3,
    ))
    .legend_at(SeriesLabelPosition::UpperLeft);
    if let Some(f1) = data.at(1.0) {
        relative = relative.with(Series::new(
            "simulation",
            data.simulated.iter().map(|&(kp, f)| (kp, f / f1)).collect(),
            SeriesStyle::Points(5),
            0,
        ));
    }
    ctx.figure(
        &Stacked {
            charts: vec![absolute, relative],
            side_by_side: false,
        },
        "fig13_frequency_vs_kp",
        (1000, 1000),
    )
}

/// The sweep's table, then the trend against √kp and the measured points.
fn findings(data: &FrequencyData, decision: &Decision) -> String {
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
    let Some(t) = &decision.trend else {
        findings.push_str("\nkp = 1 or kp = 2 did not settle to a limit cycle in the simulation.");
        return findings;
    };
    let measured_ratio = MEASURED[1].1 / MEASURED[0].1;
    let (ratio, exponent, f1, f2) = (t.ratio, t.exponent, t.f1, t.f2);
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
        "\n\nCriteria: the √kp trend holds if the exponent is within 0.1 of 0.5 (here {}); the measured values \
         hold if both simulated frequencies are within 10 % of them (here {}).",
        if t.trend { "yes" } else { "no" },
        if t.values { "yes" } else { "no" },
    );
    findings
}

/// What τ_T the measured frequencies imply under the corrected relations
/// (model.md §7), and how well the same fit recovers the preset's own τ_T
/// from its simulated frequencies.
fn identification(ctx: &Context, f1: Option<f64>, f2: Option<f64>) -> Result<String> {
    let options = IdentifyOptions::default();
    let fig13 = paper_fig13(&options)?;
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
        100.0 * options.assumed_frequency_rel_std,
        id.k_t_over_j.value,
        fig13.table1_lambda_per_s,
        fig13.table1_tau_t_s,
        1.0 / fig13.tau_t_ratio_to_table1,
        fig13.table1_predicted_second_frequency_hz,
        fig13.sqrt_law_second_frequency_hz,
    );
    // The same fit on this model's own simulated cycles, whose τ_T is known.
    if let (Some(f1), Some(f2)) = (f1, f2) {
        let points = [1.0, 2.0]
            .iter()
            .zip([f1, f2])
            .map(|(&kp, f)| MeasuredPoint {
                kp_a_per_rad: kp,
                kd_a_s_per_rad: 0.0,
                frequency_hz: f,
                frequency_std_hz: None,
            });
        let points: Vec<MeasuredPoint> = points.collect();
        let truth = ctx.fluid.tau_t_s;
        match identify(&points, &options) {
            Ok(own) => md.push_str(&format!(
                " The same fit applied to this model's simulated cycles at kp = 1 and 2 (true τ_T = {truth:.4} s) returns \
                 τ_T = {:.4} s ({:+.0} %): at kd = 0 the cycles reach deep into the roll-off, where the quasi-linear \
                 relations are not accurate, so the τ_T read off Fig. 13 is an indication, not a measurement \
                 (`docs/measurement.md`).",
                own.tau_t_s.value,
                100.0 * (own.tau_t_s.value / truth - 1.0)
            )),
            Err(e) => md.push_str(&format!(
                " The same fit on this model's simulated cycles at kp = 1 and 2 (true τ_T = {truth:.4} s) fails: {e}. \
                 The τ_T read off Fig. 13 is therefore an indication, not a measurement."
            )),
        }
    }
    Ok(md)
}
