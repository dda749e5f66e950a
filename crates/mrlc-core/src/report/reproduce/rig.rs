//! Claim 9 (Sec. IV): the experiments ran the PD loop on a 1 kHz sampled
//! controller; the paper's analysis is of the continuous loop. How far does
//! sampling (and a computation delay) move kd_min at kp = 0.5?

use super::claim::{Claim, Statement, Verdict};
use super::context::Context;
use crate::boundary::{kd_min, Method};
use crate::linear::Damping;
use crate::preset::{Preset, Setting};
use crate::report::error::ReportError;
use rayon::prelude::*;
use serde::Serialize;

/// The proportional gain, A/rad.
pub const KP: f64 = 0.5;
/// Sample periods of the table, s (the paper's rig: 1 ms).
pub const SAMPLE_PERIODS_S: [f64; 7] = [1e-4, 5e-4, 1e-3, 2e-3, 5e-3, 1e-2, 2e-2];
/// Sample periods at and above which the boundary is also simulated, s
/// (shorter ones need 10⁶ controller samples per probe).
pub const SIMULATED_FROM_S: f64 = 1e-3;
/// The paper's rig samples at 1 kHz (Sec. IV).
pub const RIG_PERIOD_S: f64 = 1e-3;
/// Relative change of kd_min within which the continuous analysis holds
/// for the rig.
pub const TOLERANCE: f64 = 0.05;
/// Points of the exact curves over Ts 0.25–20 ms.
const DENSE_POINTS: usize = 80;
/// The longest sample period of the curves, s.
const DENSE_MAX_S: f64 = 0.02;

const STATEMENT: Statement = Statement {
    number: 9,
    title: "The rig: the continuous analysis applies to the 1 kHz sampled controller",
    paper: "The experiments ran the PD loop on a dSPACE board at 1 kHz with encoders and current amplifiers \
            (Sec. IV); the analysis (Sec. III) is of the continuous loop.",
    errata: &["E7"],
};

/// kd_min of the sampled loop at one sample period and delay (a row of
/// `kd_min_vs_sample_period.csv`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SampledRow {
    /// Ts, s.
    pub sample_period_s: f64,
    /// d, s (0 or Ts).
    pub delay_s: f64,
    /// The exact kd_min of the discrete closed loop (fluid damping), A·s/rad.
    pub exact_kd_min_a_s_per_rad: f64,
    /// Bisection with the full model and the sampled controller, A·s/rad
    /// (Ts ≥ [`SIMULATED_FROM_S`] only).
    pub simulated_kd_min_a_s_per_rad: Option<f64>,
    /// Runs of the bisection.
    pub simulations: usize,
    /// The exact kd_min over the continuous loop's − 1.
    pub relative_to_continuous: f64,
}

/// The exact kd_min at one sample period, with and without a delay.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SampledCurvePoint {
    /// Ts, s.
    pub sample_period_s: f64,
    /// With d = 0, A·s/rad.
    pub no_delay_kd_min_a_s_per_rad: f64,
    /// With d = Ts, A·s/rad.
    pub one_sample_delay_kd_min_a_s_per_rad: f64,
}

/// kd_min at kp = 0.5 against the sample period.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SampledRig {
    /// kp, A/rad.
    pub kp_a_per_rad: f64,
    /// The continuous loop's exact kd_min, A·s/rad.
    pub continuous_kd_min_a_s_per_rad: f64,
    /// Every sample period of [`SAMPLE_PERIODS_S`], without and with a
    /// one-sample delay.
    pub rows: Vec<SampledRow>,
    /// The exact curves on a fine grid of Ts.
    pub dense: Vec<SampledCurvePoint>,
    /// See [`RIG_PERIOD_S`].
    pub rig_period_s: f64,
    /// See [`SIMULATED_FROM_S`].
    pub simulated_from_s: f64,
    /// See [`TOLERANCE`].
    pub tolerance: f64,
}

/// The preset with the controller sampled every `ts` after a delay `d`.
fn sampled(preset: &Preset, ts: f64, d: f64) -> Result<Preset, ReportError> {
    let settings: Vec<Setting> = [
        format!("controller.sample_period_s={ts}"),
        format!("controller.delay_s={d}"),
    ]
    .iter()
    .map(|s| s.parse())
    .collect::<Result<_, _>>()?;
    Ok(preset.with_settings(&settings)?)
}

fn exact(preset: &Preset) -> Result<f64, ReportError> {
    let model = preset.model()?.with_gains(KP, 0.0)?;
    Ok(kd_min(&model, Method::Exact(Damping::Fluid))?)
}

/// Holds when the 1 kHz loop's exact kd_min (with and without a
/// one-sample delay) is within [`TOLERANCE`] of the continuous one; holds
/// with a different value otherwise.
pub fn claim(ctx: &Context) -> Result<Claim<SampledRig>, ReportError> {
    let continuous = exact(&ctx.preset)?;
    let cases: Vec<(f64, f64)> = SAMPLE_PERIODS_S
        .iter()
        .flat_map(|&ts| [(ts, 0.0), (ts, ts)])
        .collect();
    let rows = cases
        .par_iter()
        .map(|&(ts, d)| row(ctx, continuous, ts, d))
        .collect::<Result<Vec<_>, ReportError>>()?;
    let dense = (1..=DENSE_POINTS)
        .map(|k| {
            let ts = DENSE_MAX_S * k as f64 / DENSE_POINTS as f64;
            Ok(SampledCurvePoint {
                sample_period_s: ts,
                no_delay_kd_min_a_s_per_rad: exact(&sampled(&ctx.preset, ts, 0.0)?)?,
                one_sample_delay_kd_min_a_s_per_rad: exact(&sampled(&ctx.preset, ts, ts)?)?,
            })
        })
        .collect::<Result<Vec<_>, ReportError>>()?;
    let holds = rows
        .iter()
        .filter(|r| r.sample_period_s == RIG_PERIOD_S)
        .all(|r| r.relative_to_continuous.abs() <= TOLERANCE);
    let verdict = match holds {
        true => Verdict::Holds,
        false => Verdict::HoldsWithADifferentValue,
    };
    let findings = SampledRig {
        kp_a_per_rad: KP,
        continuous_kd_min_a_s_per_rad: continuous,
        rows,
        dense,
        rig_period_s: RIG_PERIOD_S,
        simulated_from_s: SIMULATED_FROM_S,
        tolerance: TOLERANCE,
    };
    Ok(STATEMENT.judged(verdict, findings))
}

fn row(ctx: &Context, continuous: f64, ts: f64, d: f64) -> Result<SampledRow, ReportError> {
    let preset = sampled(&ctx.preset, ts, d)?;
    let exact_kd = exact(&preset)?;
    let simulated = if ts >= SIMULATED_FROM_S {
        let bracket = (0.5 * exact_kd, 2.0 * exact_kd);
        Some(ctx.simulated_kd_min(&preset, KP, bracket)?)
    } else {
        None
    };
    Ok(SampledRow {
        sample_period_s: ts,
        delay_s: d,
        exact_kd_min_a_s_per_rad: exact_kd,
        simulated_kd_min_a_s_per_rad: simulated.as_ref().and_then(|s| s.kd_min_a_s_per_rad),
        simulations: simulated.map_or(0, |s| s.simulations),
        relative_to_continuous: exact_kd / continuous - 1.0,
    })
}
