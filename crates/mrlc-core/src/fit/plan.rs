//! Experiment planning: for each candidate gain pair, the standard
//! deviation each free key would have after one more measured cycle there.
//!
//! With F₀ the information the data already carry (JᵀJ of the weighted
//! Jacobian, in ln-values; zero without data) and g the gradient of the
//! candidate's orbit frequency in ln-values (central differences of orbits),
//! one more cycle measured with relative error s adds g·gᵀ/(s·f)²:
//!
//! ```text
//! σ(ln vₖ) = √((F₀ + g·gᵀ/(s·f)²)⁻¹)ₖₖ
//! ```
//!
//! (amplitude likewise, when a relative amplitude error is given). A key
//! the new information still leaves undetermined has no σ (`None`).

use super::problem::{orbit_at, FreeKeys};
use super::{FitError, FitOptions};
use crate::preset::{Key, Preset};
use crate::validate::{check, finite};
use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;
use serde::Serialize;

/// A gain pair at which a cycle could be measured.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Candidate {
    /// kp, A/rad.
    pub kp_a_per_rad: f64,
    /// kd, A·s/rad.
    pub kd_a_s_per_rad: f64,
}

/// How to plan.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct PlanOptions {
    /// Relative standard deviation of the new cycle's frequency. Default 1e-3.
    pub frequency_rel_std: f64,
    /// Relative standard deviation of its amplitude, if it is measured too.
    /// Default none (frequency only).
    pub amplitude_rel_std: Option<f64>,
    /// Shooting and difference step. Default: [`FitOptions::default`].
    pub fit: FitOptions,
}

impl Default for PlanOptions {
    fn default() -> Self {
        PlanOptions {
            frequency_rel_std: 1e-3,
            amplitude_rel_std: None,
            fit: FitOptions::default(),
        }
    }
}

/// One key's predicted standard deviation.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlannedStd {
    /// The key.
    pub key: String,
    /// Its unit.
    pub unit: String,
    /// Its current value, in `unit`.
    pub value: f64,
    /// σ after the new cycle, in `unit` (none: still undetermined).
    pub std: Option<f64>,
    /// The same relative to the value.
    pub rel_std: Option<f64>,
    /// σ relative to the value with the data alone (none: undetermined).
    pub current_rel_std: Option<f64>,
    /// σ relative to the value after the new cycle if this key alone were
    /// free (the others held): 1/√Fₖₖ. Defined even where the keys together
    /// are not yet determined, e.g. planning the first cycle.
    pub alone_rel_std: Option<f64>,
}

/// The prediction for one candidate.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PlannedExperiment {
    /// The gains.
    #[serde(flatten)]
    pub candidate: Candidate,
    /// The model's orbit frequency there, Hz (none: no cycle).
    pub frequency_hz: Option<f64>,
    /// Its amplitude, rad.
    pub amplitude_rad: Option<f64>,
    /// Why there is no cycle to measure, if there is none.
    pub no_cycle: Option<String>,
    /// Each key's predicted σ (empty without a cycle).
    pub keys: Vec<PlannedStd>,
    /// The largest predicted relative σ over the keys (none: some key stays
    /// undetermined, or no cycle).
    pub worst_rel_std: Option<f64>,
}

/// The predicted σ of each of `keys` of `preset` after one more cycle at
/// each candidate, given the data's information `information` (JᵀJ in
/// ln-values of these keys, e.g. [`super::Fit::information`]; none: no data).
pub fn plan(
    preset: &Preset,
    keys: &[Key],
    information: Option<&DMatrix<f64>>,
    candidates: &[Candidate],
    options: &PlanOptions,
) -> Result<Vec<PlannedExperiment>, FitError> {
    options.fit.validate()?;
    let rel = options.frequency_rel_std;
    check(
        "frequency_rel_std",
        rel,
        rel > 0.0 && rel < 1.0,
        "in (0, 1)",
    )?;
    if let Some(a) = options.amplitude_rel_std {
        check("amplitude_rel_std", a, a > 0.0 && a < 1.0, "in (0, 1)")?;
    }
    for c in candidates {
        finite("kp_a_per_rad", c.kp_a_per_rad)?;
        finite("kd_a_s_per_rad", c.kd_a_s_per_rad)?;
    }
    let free = FreeKeys::new(preset, keys)?;
    let n = keys.len();
    let f0 = match information {
        Some(m) if m.nrows() == n && m.ncols() == n => m.clone(),
        Some(_) => {
            return Err(FitError::NotIdentifiable {
                reason: "the information matrix does not match the free keys".into(),
            })
        }
        None => DMatrix::zeros(n, n),
    };
    let current = ln_stds(&f0, options.fit.rank_tolerance);
    candidates
        .par_iter()
        .map(|c| one(&free, &f0, &current, *c, options))
        .collect()
}

/// The prediction at one candidate.
fn one(
    free: &FreeKeys,
    f0: &DMatrix<f64>,
    current: &[Option<f64>],
    c: Candidate,
    options: &PlanOptions,
) -> Result<PlannedExperiment, FitError> {
    let u = free.initial();
    let (kp, kd) = (c.kp_a_per_rad, c.kd_a_s_per_rad);
    let fit = &options.fit;
    let base = match orbit_at(free.base(), kp, kd, None, fit) {
        Ok(o) => o,
        Err(e) => {
            return Ok(PlannedExperiment {
                candidate: c,
                frequency_hz: None,
                amplitude_rad: None,
                no_cycle: Some(e.to_string()),
                keys: Vec::new(),
                worst_rel_std: None,
            })
        }
    };
    let h = fit.difference_step;
    let (mut gf, mut ga) = (DVector::zeros(u.len()), DVector::zeros(u.len()));
    for k in 0..u.len() {
        let at = |sign: f64| -> Result<(f64, f64), FitError> {
            let mut v = u.clone();
            v[k] += sign * h;
            let o = orbit_at(&free.preset(&v)?, kp, kd, Some(&base.warm), fit)?.orbit;
            Ok((o.frequency_hz, o.amplitude_rad))
        };
        let (plus, minus) = (at(1.0)?, at(-1.0)?);
        gf[k] = (plus.0 - minus.0) / (2.0 * h);
        ga[k] = (plus.1 - minus.1) / (2.0 * h);
    }
    let (f, a) = (base.orbit.frequency_hz, base.orbit.amplitude_rad);
    let mut information = f0 + &gf * gf.transpose() / (options.frequency_rel_std * f).powi(2);
    if let Some(rel) = options.amplitude_rel_std {
        information += &ga * ga.transpose() / (rel * a).powi(2);
    }
    let after = ln_stds(&information, fit.rank_tolerance);
    let keys: Vec<PlannedStd> = free
        .keys()
        .iter()
        .enumerate()
        .map(|(k, key)| {
            let value = u[k].exp();
            PlannedStd {
                key: key.name().to_string(),
                unit: key.unit().to_string(),
                value,
                std: after[k].map(|s| s * value),
                rel_std: after[k],
                current_rel_std: current[k],
                alone_rel_std: (information[(k, k)] > 0.0)
                    .then(|| information[(k, k)].sqrt().recip()),
            }
        })
        .collect();
    let worst_rel_std = keys
        .iter()
        .map(|k| k.rel_std)
        .collect::<Option<Vec<f64>>>()
        .map(|v| v.into_iter().fold(0.0, f64::max));
    Ok(PlannedExperiment {
        candidate: c,
        frequency_hz: Some(f),
        amplitude_rad: Some(a),
        no_cycle: None,
        keys,
        worst_rel_std,
    })
}

/// √diag(F⁻¹), each `None` when F is singular (the smallest eigenvalue
/// below `rank_tolerance`² of the largest: σ ratios above 1/rank_tolerance).
fn ln_stds(information: &DMatrix<f64>, rank_tolerance: f64) -> Vec<Option<f64>> {
    let n = information.nrows();
    let eigen = information.clone().symmetric_eigen();
    let largest = eigen.eigenvalues.max();
    let smallest = eigen.eigenvalues.min();
    let regular = largest > 0.0 && smallest > rank_tolerance * rank_tolerance * largest;
    if !regular {
        return vec![None; n];
    }
    match information.clone().cholesky() {
        Some(c) => {
            let inv = c.inverse();
            (0..n).map(|k| Some(inv[(k, k)].sqrt())).collect()
        }
        None => vec![None; n],
    }
}
