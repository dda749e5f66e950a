//! Identification with the full model: fit chosen preset values so that the
//! model's exact periodic orbits ([`crate::orbit`]) match measured limit
//! cycles (frequency, and amplitude where measured).
//!
//! | module | what |
//! |---|---|
//! | [`problem`] | free keys in log-parameters, warm-started orbits, residuals, Jacobian |
//! | `lm` | Levenberg–Marquardt (`docs/decisions/0003-levenberg-marquardt.md`) |
//! | `uncertainty` | singular values, covariance, intervals, correlations |
//! | [`plan`] | which gains to measure next: each key's predicted σ from one more cycle |
//! | [`compare`] | a measured cycle against the exact orbit, phase-aligned |
//!
//! Method (`docs/fit.md`): with u = ln v for the free values v, minimise
//! Σᵢ ((mᵢ(u) − yᵢ)/σᵢ)², mᵢ an orbit's frequency or amplitude at point i's
//! gains, yᵢ ± σᵢ the measured value. Each orbit is Newton-refined from the
//! last accepted iterate's fixed point (scaled to equivalent amperes), and
//! found from a warm-up simulation only when that fails. The Jacobian is a
//! central difference of orbits in u. The covariance of u is (JᵀJ)⁻¹, scaled
//! like `identify`'s (docs/measurement.md §3); each value's standard deviation
//! is v·σ_u (first order) and its 95 % interval exp(u ± q·σ_u), so intervals
//! stay positive.
//!
//! ```
//! use mrlc_core::fit::{fit, FitOptions, FitPoint};
//! use mrlc_core::preset::{Key, Preset};
//!
//! // Fig. 13: kp = 1 → 1.9048 Hz, kp = 2 → 2.4876 Hz (kd = 0).
//! let points = [(1.0, 1.9048), (2.0, 2.4876)].map(|(kp, f)| FitPoint::frequency(kp, 0.0, f));
//! let keys: Vec<Key> = vec!["magnetic.lambda_per_s".parse()?, "magnetic.c_per_m_s".parse()?];
//! let result = fit(&Preset::paper(), &keys, &points, &FitOptions::default())?;
//! assert!(result.converged);
//! for p in &result.points {
//!     assert!((p.fitted_frequency_hz / p.frequency_hz - 1.0).abs() < 1e-6);
//! }
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

pub mod compare;

pub mod plan;
pub mod problem;
mod uncertainty;

#[cfg(test)]
mod tests;

pub use crate::numerics::lm::Termination;
pub use compare::{compare_cycle, CompareOptions, ComparedSample, CycleComparison};
pub use plan::{plan, Candidate, PlanOptions, PlannedExperiment, PlannedStd};
pub use problem::FreeKeys;

use crate::measure::identify::UncertaintySource;
use crate::orbit::{OrbitError, ShootingOptions};
use crate::preset::{Key, Preset, PresetError};
use crate::validate::{check, positive, OutOfRange};
use nalgebra::{DMatrix, DVector};
use problem::{Datum, OrbitFit};
use serde::ser::{SerializeMap, Serializer};
use serde::Serialize;

/// One measured limit cycle: the gains it was measured at and what was
/// measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FitPoint {
    /// Where the point comes from (a file, "Fig. 13", ...), for messages.
    pub label: String,
    /// kp of the measurement, A/rad.
    pub kp_a_per_rad: f64,
    /// kd of the measurement, A·s/rad.
    pub kd_a_s_per_rad: f64,
    /// Measured cycle frequency, Hz.
    pub frequency_hz: f64,
    /// Its standard deviation, Hz (none: [`FitOptions::assumed_frequency_rel_std`]).
    pub frequency_std_hz: Option<f64>,
    /// Measured amplitude (half peak-to-peak), rad, if any.
    pub amplitude_rad: Option<f64>,
    /// Its standard deviation, rad (none: [`FitOptions::assumed_amplitude_rel_std`]).
    pub amplitude_std_rad: Option<f64>,
}

impl FitPoint {
    /// A point with a frequency only, no stated uncertainty.
    pub fn frequency(kp_a_per_rad: f64, kd_a_s_per_rad: f64, frequency_hz: f64) -> FitPoint {
        FitPoint {
            label: format!("kp = {kp_a_per_rad}, kd = {kd_a_s_per_rad}"),
            kp_a_per_rad,
            kd_a_s_per_rad,
            frequency_hz,
            frequency_std_hz: None,
            amplitude_rad: None,
            amplitude_std_rad: None,
        }
    }

    /// Fig. 13's two points (kd = 0), without uncertainty (the paper
    /// states none).
    pub fn paper() -> Vec<FitPoint> {
        crate::measure::FIG13_POINTS
            .iter()
            .map(|p| {
                let mut point =
                    FitPoint::frequency(p.kp_a_per_rad, p.kd_a_s_per_rad, p.frequency_hz);
                point.label = format!("Fig. 13, kp = {}", p.kp_a_per_rad);
                point
            })
            .collect()
    }

    /// The point a measured cycle gives at (kp, kd): its frequency and
    /// amplitude, with their standard deviations where they are positive.
    pub fn measured(
        label: String,
        (kp_a_per_rad, kd_a_s_per_rad): (f64, f64),
        m: &crate::measure::CycleMeasurement,
    ) -> FitPoint {
        FitPoint {
            label,
            kp_a_per_rad,
            kd_a_s_per_rad,
            frequency_hz: m.frequency_hz,
            frequency_std_hz: Some(m.frequency_std_hz).filter(|s| *s > 0.0),
            amplitude_rad: Some(m.amplitude_rad),
            amplitude_std_rad: Some(m.amplitude_std_rad).filter(|s| *s > 0.0),
        }
    }

    fn validate(&self) -> Result<(), OutOfRange> {
        positive("frequency_hz", self.frequency_hz, "Hz")?;
        check(
            "kp_a_per_rad",
            self.kp_a_per_rad,
            self.kp_a_per_rad.is_finite(),
            "finite",
        )?;
        check(
            "kd_a_s_per_rad",
            self.kd_a_s_per_rad,
            self.kd_a_s_per_rad.is_finite(),
            "finite",
        )?;
        let optional = [
            ("frequency_std_hz", self.frequency_std_hz, "Hz"),
            ("amplitude_rad", self.amplitude_rad, "rad"),
            ("amplitude_std_rad", self.amplitude_std_rad, "rad"),
        ];
        for (field, value, unit) in optional {
            if let Some(v) = value {
                positive(field, v, unit)?;
            }
        }
        Ok(())
    }
}

/// How to fit.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct FitOptions {
    /// Shooting inside the fit. Default: [`ShootingOptions::default`].
    pub shooting: ShootingOptions,
    /// Relative σ of a frequency given without one. Default 0.01 (as `identify`).
    pub assumed_frequency_rel_std: f64,
    /// Relative σ of an amplitude given without one. Default 0.01.
    pub assumed_amplitude_rel_std: f64,
    /// Fit the measured amplitudes too (where a point has one). Default true.
    pub use_amplitudes: bool,
    /// Levenberg–Marquardt iterations at most. Default 60.
    pub max_iterations: usize,
    /// Stop when a step moves no log-parameter by more than this. Default
    /// 1e-8 (Gauss–Newton's last steps shrink quadratically on an exact fit,
    /// so the frequencies are then right to ~1e-10; finite-difference noise
    /// makes smaller steps wander).
    pub step_tolerance: f64,
    /// Stop when an accepted step lowers the cost by less than this
    /// fraction. Default 1e-10.
    pub cost_tolerance: f64,
    /// Largest change of one log-parameter per iteration. Default 1 (a
    /// factor e).
    pub max_log_step: f64,
    /// Step of the central differences, in log-parameters. Default 1e-4
    /// (orbit frequencies are accurate to ~1e-11 relative, `docs/orbits.md`,
    /// so the difference noise is ~1e-7 and the truncation ~1e-8).
    pub difference_step: f64,
    /// Refuse when the smallest singular value of the weighted Jacobian is
    /// below this fraction of the largest. Default 1e-6 (finite-difference
    /// noise puts an exactly dependent key near 1e-7).
    pub rank_tolerance: f64,
    /// Warn when a key's σ in ln-value exceeds this (a factor e^x either
    /// way). Default 0.25.
    pub weak_ln_std: f64,
}

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            shooting: ShootingOptions::default(),
            assumed_frequency_rel_std: 0.01,
            assumed_amplitude_rel_std: 0.01,
            use_amplitudes: true,
            max_iterations: 60,
            step_tolerance: 1e-8,
            cost_tolerance: 1e-10,
            max_log_step: 1.0,
            difference_step: 1e-4,
            rank_tolerance: 1e-6,
            weak_ln_std: 0.25,
        }
    }
}

impl FitOptions {
    /// Checks every option's range.
    pub fn validate(&self) -> Result<(), FitError> {
        self.shooting.validate()?;
        let open = |field: &str, v: f64, hi: f64| {
            check(field, v, v > 0.0 && v < hi, format!("in (0, {hi})"))
        };
        open(
            "assumed_frequency_rel_std",
            self.assumed_frequency_rel_std,
            1.0,
        )?;
        open(
            "assumed_amplitude_rel_std",
            self.assumed_amplitude_rel_std,
            1.0,
        )?;
        open("step_tolerance", self.step_tolerance, 1.0)?;
        check(
            "cost_tolerance",
            self.cost_tolerance,
            (0.0..1.0).contains(&self.cost_tolerance),
            "in [0, 1)",
        )?;
        open("max_log_step", self.max_log_step, 10.0)?;
        open("difference_step", self.difference_step, 0.1)?;
        open("rank_tolerance", self.rank_tolerance, 1.0)?;
        positive("weak_ln_std", self.weak_ln_std, "")?;
        crate::validate::at_least("max_iterations", self.max_iterations, 1)?;
        Ok(())
    }
}

/// Why a fit was refused or failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FitError {
    #[error(transparent)]
    /// A point or an option is out of range.
    OutOfRange(#[from] OutOfRange),
    #[error(transparent)]
    /// A preset value was refused (a fitted value out of the preset's range).
    Preset(#[from] PresetError),
    #[error(transparent)]
    /// Shooting failed for a reason other than a missing cycle.
    Orbit(#[from] OrbitError),
    #[error("no measured points")]
    /// No points to fit.
    NoPoints,
    #[error("no free keys: name at least one (--free KEY)")]
    /// No keys to fit.
    NoFreeKeys,
    #[error("--free {key}: {reason}")]
    /// A free key that cannot be fitted.
    BadFreeKey {
        /// The key.
        key: String,
        /// Why.
        reason: String,
    },
    #[error("point {index} ({label}; kp = {kp_a_per_rad}, kd = {kd_a_s_per_rad}): the model has no limit cycle there: {reason}")]
    /// The model has no cycle at a measured point (at the starting values).
    NoCycle {
        /// 1-based index of the point.
        index: usize,
        /// Its label.
        label: String,
        /// kp, A/rad.
        kp_a_per_rad: f64,
        /// kd, A·s/rad.
        kd_a_s_per_rad: f64,
        /// What shooting said.
        reason: String,
    },
    #[error("the data cannot determine the free keys: {reason}")]
    /// The data do not determine the free keys.
    NotIdentifiable {
        /// Which keys and why.
        reason: String,
    },
    #[error("the comparison failed: {reason}")]
    /// A measured cycle could not be compared with the orbit.
    Compare {
        /// Why.
        reason: String,
    },
}

impl FitError {
    /// The error of a point whose orbit could not be found.
    pub(crate) fn no_cycle(i: usize, p: &FitPoint, e: OrbitError) -> FitError {
        match e {
            OrbitError::SampledLoop { .. }
            | OrbitError::Friction { .. }
            | OrbitError::Preset(_)
            | OrbitError::OutOfRange(_) => FitError::Orbit(e),
            e => FitError::NoCycle {
                index: i + 1,
                label: p.label.clone(),
                kp_a_per_rad: p.kp_a_per_rad,
                kd_a_s_per_rad: p.kd_a_s_per_rad,
                reason: e.to_string(),
            },
        }
    }
}

/// One fitted key.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FittedParameter {
    /// The key (`mrlc preset keys`).
    #[serde(skip)]
    pub key: String,
    /// Its unit, in words.
    pub unit: String,
    /// The fitted value, in `unit`.
    pub value: f64,
    /// One standard deviation, in `unit` (first order: value·σ of ln value).
    pub std: f64,
    /// The 95 % interval exp(ln value ± q·σ), in `unit`.
    pub ci95: [f64; 2],
    /// Standard deviation of ln value.
    pub ln_std: f64,
    /// The value the fit started from, in `unit`.
    pub initial: f64,
}

/// The fitted keys, serialised as a map from key to estimate, in the order
/// the keys were given.
#[derive(Debug, Clone, PartialEq)]
pub struct Parameters(pub Vec<FittedParameter>);

impl Serialize for Parameters {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut map = s.serialize_map(Some(self.0.len()))?;
        for p in &self.0 {
            map.serialize_entry(&p.key, p)?;
        }
        map.end()
    }
}

/// The fit at one measured point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PointResult {
    /// Where the point came from.
    pub label: String,
    /// kp, A/rad.
    pub kp_a_per_rad: f64,
    /// kd, A·s/rad.
    pub kd_a_s_per_rad: f64,
    /// Measured frequency, Hz.
    pub frequency_hz: f64,
    /// Its σ as used (given or assumed), Hz.
    pub frequency_std_hz: f64,
    /// The fitted model's orbit frequency, Hz.
    pub fitted_frequency_hz: f64,
    /// Fitted − measured, Hz.
    pub frequency_residual_hz: f64,
    /// The same in units of σ.
    pub frequency_residual_std: f64,
    /// Measured amplitude, rad (when the point has one).
    pub amplitude_rad: Option<f64>,
    /// Its σ as used, rad (when fitted).
    pub amplitude_std_rad: Option<f64>,
    /// The fitted model's orbit amplitude, rad.
    pub fitted_amplitude_rad: f64,
    /// Fitted − measured, rad (when the point has an amplitude).
    pub amplitude_residual_rad: Option<f64>,
    /// Whether the amplitude entered the fit.
    pub amplitude_fitted: bool,
    /// Whether the fitted orbit is stable (Floquet).
    pub stable: bool,
    /// Largest non-trivial Floquet multiplier modulus of the fitted orbit.
    pub max_nontrivial_multiplier_modulus: f64,
}

/// The result of [`fit`].
#[derive(Debug, Clone, Serialize)]
pub struct Fit {
    /// Each free key's estimate.
    pub parameters: Parameters,
    /// Whether Levenberg–Marquardt reached a minimum.
    pub converged: bool,
    /// Why it stopped.
    pub termination: Termination,
    /// Σ ((model − measured)/σ)² at the fitted values (χ²).
    pub cost: f64,
    /// Measured values used − free keys.
    pub degrees_of_freedom: usize,
    /// The factor applied to (JᵀJ)⁻¹.
    pub covariance_scale: f64,
    /// Where the uncertainties came from.
    pub uncertainty_source: UncertaintySource,
    /// Half-width of the 95 % interval in σ of ln value (1.96 or Student's t).
    pub interval_quantile: f64,
    /// Correlations of the ln-values, in key order.
    pub correlations: Vec<Vec<f64>>,
    /// Singular values of the weighted Jacobian at the fitted values, largest first.
    pub singular_values: Vec<f64>,
    /// Each point's fit.
    pub points: Vec<PointResult>,
    /// Levenberg–Marquardt iterations.
    pub iterations: usize,
    /// Plain-language warnings (weakly determined keys, strong correlations,
    /// unstable orbits, no convergence).
    pub warnings: Vec<String>,
    /// The preset with the fitted values.
    #[serde(skip)]
    pub preset: Preset,
    /// The free keys, in order.
    #[serde(skip)]
    pub keys: Vec<Key>,
    /// JᵀJ of the weighted Jacobian at the fitted values, divided by the
    /// covariance scale: the information the data carry, for [`plan`].
    #[serde(skip)]
    pub information: DMatrix<f64>,
}

/// The measured values of the points, each with the σ used.
fn data(points: &[FitPoint], options: &FitOptions) -> (Vec<Datum>, bool) {
    let mut all_given = true;
    let mut data = Vec::new();
    for (i, p) in points.iter().enumerate() {
        all_given &= p.frequency_std_hz.is_some();
        data.push(Datum {
            point: i,
            amplitude: false,
            value: p.frequency_hz,
            std: p
                .frequency_std_hz
                .unwrap_or(options.assumed_frequency_rel_std * p.frequency_hz),
        });
        if let (Some(a), true) = (p.amplitude_rad, options.use_amplitudes) {
            all_given &= p.amplitude_std_rad.is_some();
            data.push(Datum {
                point: i,
                amplitude: true,
                value: a,
                std: p
                    .amplitude_std_rad
                    .unwrap_or(options.assumed_amplitude_rel_std * a),
            });
        }
    }
    (data, all_given)
}

/// Fits `keys` of `base` to the measured `points` (see the module docs).
///
/// Refused before any iteration: no points or keys, a key that cannot be
/// fitted, a point where the model at the starting values has no cycle,
/// more keys than measured values, or keys the data cannot tell apart.
pub fn fit(
    base: &Preset,
    keys: &[Key],
    points: &[FitPoint],
    options: &FitOptions,
) -> Result<Fit, FitError> {
    options.validate()?;
    if points.is_empty() {
        return Err(FitError::NoPoints);
    }
    for p in points {
        p.validate()?;
    }
    let free = FreeKeys::new(base, keys)?;
    let (data, all_given) = data(points, options);
    let problem = OrbitFit {
        free: &free,
        points,
        data,
        options,
    };
    let u0 = free.initial();
    let eval0 = crate::numerics::lm::Problem::evaluate(&problem, &u0, None)?;
    let j0 = crate::numerics::lm::Problem::jacobian(&problem, &u0, &eval0)?;
    uncertainty::check_identifiable(keys, problem.data.len(), &j0, options)?;
    let settings = crate::numerics::lm::Settings {
        max_iterations: options.max_iterations,
        step_tolerance: options.step_tolerance,
        cost_tolerance: options.cost_tolerance,
        max_step: options.max_log_step,
    };
    let solution = crate::numerics::lm::minimise(&problem, u0.clone(), eval0, j0, &settings)?;
    report(&problem, &u0, solution, all_given)
}

/// The fit's report from the solution.
fn report(
    problem: &OrbitFit<'_>,
    u0: &DVector<f64>,
    s: crate::numerics::lm::Solution<problem::Eval>,
    all_given: bool,
) -> Result<Fit, FitError> {
    let keys = problem.free.keys();
    let singular_values =
        uncertainty::check_identifiable(keys, problem.data.len(), &s.jacobian, problem.options)?;
    let cost = s.eval.residuals.norm_squared();
    let cov = uncertainty::covariance(&s.jacobian, cost, all_given)?;
    let parameters: Vec<FittedParameter> = keys
        .iter()
        .enumerate()
        .map(|(k, key)| {
            let (u, ln_std) = (s.u[k], cov.matrix[(k, k)].sqrt());
            FittedParameter {
                key: key.name().to_string(),
                unit: key.unit().to_string(),
                value: u.exp(),
                std: u.exp() * ln_std,
                ci95: [
                    (u - cov.quantile * ln_std).exp(),
                    (u + cov.quantile * ln_std).exp(),
                ],
                ln_std,
                initial: u0[k].exp(),
            }
        })
        .collect();
    let points = point_results(problem, &s.eval);
    let correlations = uncertainty::correlations(&cov.matrix);
    let warnings = warnings(
        problem,
        &parameters,
        &correlations,
        &points,
        s.termination,
        cost,
    );
    Ok(Fit {
        parameters: Parameters(parameters),
        converged: s.termination.converged(),
        termination: s.termination,
        cost,
        degrees_of_freedom: problem.data.len() - keys.len(),
        covariance_scale: cov.scale,
        uncertainty_source: cov.source,
        interval_quantile: cov.quantile,
        correlations,
        singular_values,
        points,
        iterations: s.iterations,
        warnings,
        preset: problem.free.preset(&s.u)?,
        keys: keys.to_vec(),
        information: s.jacobian.transpose() * &s.jacobian / cov.scale,
    })
}

fn point_results(problem: &OrbitFit<'_>, eval: &problem::Eval) -> Vec<PointResult> {
    let std_of = |i: usize, amplitude: bool| {
        problem
            .data
            .iter()
            .find(|d| d.point == i && d.amplitude == amplitude)
            .map(|d| d.std)
    };
    problem
        .points
        .iter()
        .zip(&eval.orbits)
        .enumerate()
        .map(|(i, (p, o))| {
            let o = &o.orbit;
            let f_std = std_of(i, false).unwrap_or(f64::NAN);
            let a_std = std_of(i, true);
            PointResult {
                label: p.label.clone(),
                kp_a_per_rad: p.kp_a_per_rad,
                kd_a_s_per_rad: p.kd_a_s_per_rad,
                frequency_hz: p.frequency_hz,
                frequency_std_hz: f_std,
                fitted_frequency_hz: o.frequency_hz,
                frequency_residual_hz: o.frequency_hz - p.frequency_hz,
                frequency_residual_std: (o.frequency_hz - p.frequency_hz) / f_std,
                amplitude_rad: p.amplitude_rad,
                amplitude_std_rad: a_std,
                fitted_amplitude_rad: o.amplitude_rad,
                amplitude_residual_rad: p.amplitude_rad.map(|a| o.amplitude_rad - a),
                amplitude_fitted: a_std.is_some(),
                stable: o.stable,
                max_nontrivial_multiplier_modulus: o.max_nontrivial_multiplier_modulus,
            }
        })
        .collect()
}

fn warnings(
    problem: &OrbitFit<'_>,
    parameters: &[FittedParameter],
    correlations: &[Vec<f64>],
    points: &[PointResult],
    termination: Termination,
    cost: f64,
) -> Vec<String> {
    let mut out = Vec::new();
    if !termination.converged() {
        out.push(format!(
            "Levenberg–Marquardt did not converge ({termination:?}): the values are the last accepted iterate"
        ));
    }
    let dof = problem.data.len().saturating_sub(parameters.len());
    if dof > 0 && cost / dof as f64 > 4.0 {
        out.push(format!(
            "the fitted model misses the data by more than their σ (χ²/dof = {:.3}): a model error, \
             underestimated uncertainties, or a secondary minimum (start elsewhere, e.g. from `mrlc identify`'s \
             estimate); the intervals are scaled up by √(χ²/dof) when every σ was given",
            cost / dof as f64
        ));
    }
    for p in parameters {
        if p.ln_std > problem.options.weak_ln_std {
            out.push(format!(
                "{} is poorly determined by these data: its 95 % interval {:.4e}..{:.4e} {} spans a factor {:.1}",
                p.key,
                p.ci95[0],
                p.ci95[1],
                p.unit,
                p.ci95[1] / p.ci95[0]
            ));
        }
    }
    for (a, row) in correlations.iter().enumerate() {
        for (b, &r) in row.iter().enumerate().skip(a + 1) {
            if r.abs() > 0.99 {
                out.push(format!(
                    "{} and {} are correlated {r:+.4}: the data determine a combination of them much better than each",
                    parameters[a].key, parameters[b].key
                ));
            }
        }
    }
    for (i, p) in points.iter().enumerate() {
        if !p.stable {
            out.push(format!(
                "point {} ({}): the fitted orbit is not stable (multiplier modulus {:.4}), so the rig could not show it",
                i + 1,
                p.label,
                p.max_nontrivial_multiplier_modulus
            ));
        }
    }
    out
}
