//! Claim 7 (eq. 30, Fig. 13): for kd = 0 the limit-cycle frequency grows
//! about as √kp; measured 1.9048 Hz at kp = 1 and 2.4876 Hz at kp = 2.

use super::claim::{Claim, Statement, Verdict};
use super::context::Context;
use super::frequency_fit::{full_model, quasi_linear, FullModel, QuasiLinear};
use crate::classify::Class;
use crate::measure::FIG13_POINTS;
use crate::prediction::harmonic_balance::predict;
use crate::prediction::options::PredictionOptions;
use crate::prediction::paper_eqs::eq30_frequency_hz;
use crate::report::error::ReportError;
use rayon::prelude::*;
use serde::Serialize;

/// The proportional gains simulated at kd = 0, A/rad.
pub const KP_SWEEP: [f64; 12] = [0.35, 0.4, 0.5, 0.6, 0.75, 0.9, 1.0, 1.2, 1.4, 1.6, 1.8, 2.0];
/// Start near the cycle so that even kp close to the boundary settles in the run.
pub const START_RAD: f64 = 2.5;
/// Length of the runs, s.
pub const RUN_S: f64 = 300.0;
/// The trend holds if the exponent of f ∝ kp^n is within this of ½.
pub const EXPONENT_TOLERANCE: f64 = 0.1;
/// The values hold if both simulated frequencies are within this
/// (relative) of the measured ones.
pub const VALUE_TOLERANCE: f64 = 0.1;
/// Points of the corrected prediction's curve over kp 0.3–2.05.
const CORRECTED_POINTS: usize = 41;
/// Points of eq. 30's curve over the same range.
const EQ30_POINTS: usize = 101;

const STATEMENT: Statement = Statement {
    number: 7,
    title: "Eq. 30, Fig. 13: for kd = 0 the frequency grows about as √kp",
    paper: "\"the frequency of the limit cycle is expected to grow proportionally with the root square of kp. The \
            limit cycle frequencies for kp = 1 and kp = 2 were f = 1.9048 Hz and f = 2.4876 Hz … approximately √2 \
            times\" (Sec. IV-B, eq. 30).",
    errata: &["E1 (k_l = 1/b, so eq. 30 is √(kp·k_T/J))"],
};

/// One kp of the sweep (a row of `fig13_frequency_vs_kp.csv`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FrequencyRow {
    /// kp, A/rad (kd = 0).
    pub kp_a_per_rad: f64,
    /// The run's class.
    pub class: String,
    /// The simulated cycle's frequency, Hz.
    pub simulated_frequency_hz: Option<f64>,
    /// Its amplitude, rad.
    pub simulated_amplitude_rad: Option<f64>,
    /// Eq. 30 with E1, √(kp·k_T/J)/2π, Hz.
    pub eq30_frequency_hz: f64,
    /// The corrected harmonic balance, Hz, when it predicts a cycle.
    pub corrected_frequency_hz: Option<f64>,
}

/// A frequency at one kp.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FrequencyPoint {
    /// kp, A/rad (kd = 0).
    pub kp_a_per_rad: f64,
    /// Hz.
    pub frequency_hz: f64,
}

/// The simulated trend between kp = 1 and kp = 2, and the two criteria.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Trend {
    /// The simulated frequency at kp = 1, Hz.
    pub frequency_at_kp1_hz: f64,
    /// At kp = 2, Hz.
    pub frequency_at_kp2_hz: f64,
    /// f(2)/f(1).
    pub ratio: f64,
    /// n of f ∝ kp^n.
    pub exponent: f64,
    /// The exponent is within [`EXPONENT_TOLERANCE`] of ½.
    pub trend: bool,
    /// Both frequencies are within [`VALUE_TOLERANCE`] of the measured ones.
    pub values: bool,
}

/// The frequency against kp: simulated, predicted, measured.
#[derive(Debug, Clone, Serialize)]
pub struct FrequencyGrowth {
    /// The paper's measured frequencies (Fig. 13).
    pub measured: Vec<FrequencyPoint>,
    /// The sweep.
    pub rows: Vec<FrequencyRow>,
    /// The runs of the sweep that settled to a cycle.
    pub simulated: Vec<FrequencyPoint>,
    /// The corrected prediction on a fine grid, where it predicts a cycle.
    pub corrected: Vec<FrequencyPoint>,
    /// Eq. 30 on a fine grid.
    pub eq30: Vec<FrequencyPoint>,
    /// See [`EXPONENT_TOLERANCE`].
    pub exponent_tolerance: f64,
    /// See [`VALUE_TOLERANCE`].
    pub value_tolerance: f64,
    /// Absent when kp = 1 or kp = 2 did not settle to a cycle.
    pub trend: Option<Trend>,
    /// What the measured frequencies imply under the corrected relations.
    pub quasi_linear: QuasiLinear,
    /// What they imply for the full model.
    pub full_model: FullModel,
}

impl FrequencyGrowth {
    /// The simulated frequency at this kp of the sweep, if it cycled.
    pub fn at(&self, kp: f64) -> Option<f64> {
        at(&self.simulated, kp)
    }
}

fn at(points: &[FrequencyPoint], kp: f64) -> Option<f64> {
    points
        .iter()
        .find(|p| p.kp_a_per_rad == kp)
        .map(|p| p.frequency_hz)
}

/// Holds when the simulated trend is √kp and both values are the measured
/// ones; with a different value when only the trend holds.
pub fn claim(ctx: &Context) -> Result<Claim<FrequencyGrowth>, ReportError> {
    let rows: Vec<FrequencyRow> = KP_SWEEP
        .par_iter()
        .map(|&kp| {
            let c = ctx
                .simulate_from(kp, 0.0, [START_RAD, 0.0, 0.0, 0.0], RUN_S, None)?
                .classification;
            let cycle = c.class == Class::LimitCycle;
            Ok(FrequencyRow {
                kp_a_per_rad: kp,
                class: c.class.to_string(),
                simulated_frequency_hz: c.frequency_hz.filter(|_| cycle),
                simulated_amplitude_rad: c.amplitude_rad.filter(|_| cycle),
                eq30_frequency_hz: eq30_frequency_hz(&ctx.fluid, kp),
                corrected_frequency_hz: corrected_hz(ctx, kp),
            })
        })
        .collect::<Result<_, ReportError>>()?;
    let simulated: Vec<FrequencyPoint> = rows
        .iter()
        .filter_map(|r| point(r.kp_a_per_rad, r.simulated_frequency_hz))
        .collect();
    let curve = |n: usize, f: &dyn Fn(f64) -> Option<f64>| -> Vec<FrequencyPoint> {
        (0..n)
            .map(|k| 0.3 + 1.75 * k as f64 / (n - 1) as f64)
            .filter_map(|kp| point(kp, f(kp)))
            .collect()
    };
    let own = at(&simulated, 1.0).zip(at(&simulated, 2.0));
    let trend = own.map(|(f1, f2)| trend(f1, f2));
    let verdict = match trend {
        Some(Trend {
            trend: true,
            values: true,
            ..
        }) => Verdict::Holds,
        Some(Trend { trend: true, .. }) => Verdict::HoldsWithADifferentValue,
        _ => Verdict::DoesNotHold,
    };
    let findings = FrequencyGrowth {
        measured: FIG13_POINTS
            .iter()
            .map(|p| FrequencyPoint {
                kp_a_per_rad: p.kp_a_per_rad,
                frequency_hz: p.frequency_hz,
            })
            .collect(),
        rows,
        corrected: curve(CORRECTED_POINTS, &|kp| corrected_hz(ctx, kp)),
        eq30: curve(EQ30_POINTS, &|kp| Some(eq30_frequency_hz(&ctx.fluid, kp))),
        simulated,
        exponent_tolerance: EXPONENT_TOLERANCE,
        value_tolerance: VALUE_TOLERANCE,
        trend,
        quasi_linear: quasi_linear(ctx, own)?,
        full_model: full_model(ctx, own)?,
    };
    Ok(STATEMENT.judged(verdict, findings))
}

fn point(kp: f64, frequency_hz: Option<f64>) -> Option<FrequencyPoint> {
    Some(FrequencyPoint {
        kp_a_per_rad: kp,
        frequency_hz: frequency_hz?,
    })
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

/// The trend from the simulated frequencies at kp = 1 and 2, judged
/// against √kp and the measured values.
fn trend(f1: f64, f2: f64) -> Trend {
    let ratio = f2 / f1;
    let exponent = ratio.ln() / 2f64.ln();
    let measured = [FIG13_POINTS[0].frequency_hz, FIG13_POINTS[1].frequency_hz];
    Trend {
        frequency_at_kp1_hz: f1,
        frequency_at_kp2_hz: f2,
        ratio,
        exponent,
        trend: (exponent - 0.5).abs() <= EXPONENT_TOLERANCE,
        values: [(f1, measured[0]), (f2, measured[1])]
            .iter()
            .all(|(f, m)| (f / m - 1.0).abs() <= VALUE_TOLERANCE),
    }
}
