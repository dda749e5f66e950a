//! Pseudo-arclength continuation of the periodic orbit in one parameter.
//!
//! The parameter p runs from `from` to `to` through the scaled parameter
//! s = (p − from)/(to − from) ∈ [0, 1]. Unknowns z = (y, s), y the orbit's
//! point on Σ in scaled units (N − 1 of them: the plant's and the
//! controller's states but θ̇). Along the branch F(z) = P(y; s) − y = 0, and
//! each new point solves, by Newton from the tangent predictor z₀ + Δσ·t₀,
//!
//! ```text
//! [DP − I   ∂P/∂s] Δz = −[F(z)                ]
//! [      t₀ᵀ     ]       [t₀ᵀ(z − z₀) − Δσ    ]
//! ```
//!
//! The tangent t solves [DP − I, ∂P/∂s; t₀ᵀ] t = (0, …, 0, 1), normalised,
//! so it keeps its orientation through folds. ∂P/∂s comes from the
//! variational equations with a parameter column ([`super::variational`]),
//! fed by the model at s ± `parameter_probe` (one-sided where a side is
//! outside the preset's allowed range, e.g. kd < 0).
//!
//! Step control: Δσ grows by 1.5 after a Newton solve of at most three
//! iterations and halves after a failure (a corrector that does not
//! converge, or lands further from the prediction than Δσ); below `min_step` the branch ends
//! with the failure. The branch also ends when the orbit shrinks into the
//! equilibrium (amplitude below `min_amplitude_rad`), turns back past the
//! start, or reaches `to`, where a last Newton solve with s = 1 lands on the
//! end value exactly.

use super::floquet::Multiplier;
use super::shooting::{
    evaluate, find_orbit, orbit_from, unscale, Evaluation, NewtonStep, PeriodicOrbit,
    ShootingOptions,
};
use super::variational::ParameterProbe;
use super::{check, OrbitError};
use crate::model::{Model, POSITION};
use crate::numerics::ode::Stats;
use crate::preset::{Key, Preset, PresetError};
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// How to follow the branch.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct ContinuationOptions {
    /// First arclength step, in scaled units (the parameter's whole range
    /// is 1). Default 0.05.
    pub initial_step: f64,
    /// Smallest step before the branch is declared ended. Default 1e-4.
    pub min_step: f64,
    /// Largest step. Default 0.1.
    pub max_step: f64,
    /// Newton iterations per point at most. Default 8.
    pub max_newton_iterations: usize,
    /// Points at most. Default 1000.
    pub max_points: usize,
    /// Amplitude below which the orbit has shrunk into the equilibrium,
    /// rad. Default 1e-3.
    pub min_amplitude_rad: f64,
    /// Probe of the parameter for ∂f/∂s, scaled parameter units. Default 1e-5.
    pub parameter_probe: f64,
    /// Shooting settings (tolerances, warm-up of the first point).
    pub shooting: ShootingOptions,
}

impl Default for ContinuationOptions {
    fn default() -> Self {
        ContinuationOptions {
            initial_step: 0.05,
            min_step: 1e-4,
            max_step: 0.1,
            max_newton_iterations: 8,
            max_points: 1000,
            min_amplitude_rad: 1e-3,
            parameter_probe: 1e-5,
            shooting: ShootingOptions::default(),
        }
    }
}

impl ContinuationOptions {
    /// Checks every option's range (the shooting options included).
    pub fn validate(&self) -> Result<(), OrbitError> {
        self.shooting.validate()?;
        check("min_step", self.min_step, self.min_step > 0.0, "> 0")?;
        check(
            "max_step",
            self.max_step,
            self.max_step >= self.min_step && self.max_step.is_finite(),
            ">= min_step and finite",
        )?;
        check(
            "initial_step",
            self.initial_step,
            self.initial_step >= self.min_step && self.initial_step <= self.max_step,
            "in [min_step, max_step]",
        )?;
        check(
            "parameter_probe",
            self.parameter_probe,
            self.parameter_probe > 0.0 && self.parameter_probe < 0.1,
            "in (0, 0.1)",
        )?;
        check(
            "min_amplitude_rad",
            self.min_amplitude_rad,
            self.min_amplitude_rad >= 0.0,
            ">= 0 rad",
        )?;
        Ok(())
    }
}

/// One computed orbit of the branch (a row of `branch.csv`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BranchPoint {
    /// Value of the parameter, in its own unit.
    pub parameter_value: f64,
    /// The orbit (multipliers, range, fixed point, Newton history of this point).
    pub orbit: PeriodicOrbit,
    /// Arclength step that led here, scaled units (0 for the first point).
    pub step: f64,
}

/// Why the branch ends.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "reason", rename_all = "snake_case")]
pub enum BranchEnd {
    /// Reached the end value.
    ReachedEnd,
    /// The orbit shrank into the equilibrium near this parameter value.
    ShrankIntoEquilibrium {
        /// Parameter value at the last point, in its own unit.
        parameter_value: f64,
        /// The orbit's amplitude there, rad.
        amplitude_rad: f64,
    },
    /// Newton failed even with the smallest step, beyond the last point.
    NewtonFailed {
        /// Parameter value Newton failed at, in its own unit.
        parameter_value: f64,
        /// Newton's error.
        message: String,
    },
    /// The branch turned back past the start value (a fold).
    TurnedBack {
        /// Parameter value where the branch turned back, in its own unit.
        parameter_value: f64,
    },
    /// The point limit was reached.
    PointLimit,
}

/// A followed branch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Branch {
    /// The preset key continued in.
    pub parameter: String,
    /// Start value of the parameter, in its own unit.
    pub from: f64,
    /// End value asked for, in its own unit.
    pub to: f64,
    /// Points in the order followed.
    pub points: Vec<BranchPoint>,
    /// Why the branch ends.
    pub end: BranchEnd,
    /// Failed corrector attempts (each followed by a smaller step).
    pub rejected_steps: usize,
    /// Integration work of the whole continuation.
    pub stats: Stats,
    /// Turning points of the branch in the parameter (folds).
    pub folds: Vec<Fold>,
}

/// A fold: the branch turns back in the parameter. Between a fold and the
/// branch's other end two cycles coexist (typically a stable and an
/// unstable one), so the cycle-free side of the parameter ends at the fold,
/// not where the cycle is born from the equilibrium.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Fold {
    /// The extreme parameter value reached, in its own unit (the middle of
    /// the three points around the turn).
    pub parameter_value: f64,
    /// Amplitude of the orbit there, rad.
    pub amplitude_rad: f64,
    /// Period of the orbit there, s.
    pub period_s: f64,
}

/// The folds of a branch followed over a parameter range of width `span`:
/// the interior points where the parameter's increments change sign, both
/// increments larger than 1e-7·span (the corrector's zig-zag in the last
/// digits, where an orbit shrinks into the equilibrium, is not a fold).
pub fn folds(points: &[BranchPoint], span: f64) -> Vec<Fold> {
    let tiny = 1e-7 * span.abs();
    points
        .windows(3)
        .filter(|w| {
            let before = w[1].parameter_value - w[0].parameter_value;
            let after = w[2].parameter_value - w[1].parameter_value;
            before * after < 0.0 && before.abs().min(after.abs()) > tiny
        })
        .map(|w| Fold {
            parameter_value: w[1].parameter_value,
            amplitude_rad: w[1].orbit.amplitude_rad,
            period_s: w[1].orbit.period_s,
        })
        .collect()
}

impl Branch {
    /// The multipliers of each point, for tables.
    pub fn multipliers(&self) -> impl Iterator<Item = &[Multiplier]> {
        self.points.iter().map(|p| p.orbit.multipliers.as_slice())
    }
}

/// The models a corrector needs at one scaled parameter value.
struct Models {
    model: Model,
    upper: Model,
    lower: Model,
    span: f64,
}

struct Continuer<'a> {
    base: &'a Preset,
    parameter: &'a Key,
    from: f64,
    to: f64,
    options: &'a ContinuationOptions,
    stats: Stats,
}

impl Continuer<'_> {
    fn value(&self, s: f64) -> f64 {
        self.from + s * (self.to - self.from)
    }

    fn model(&self, s: f64) -> Result<Model, PresetError> {
        self.base.with(self.parameter, self.value(s))?.model()
    }

    fn models(&self, s: f64) -> Result<Models, OrbitError> {
        let model = self.model(s)?;
        let h = self.options.parameter_probe;
        let (upper, su) = match self.model(s + h) {
            Ok(m) => (m, s + h),
            Err(_) => (model, s),
        };
        let (lower, sl) = match self.model(s - h) {
            Ok(m) => (m, s - h),
            Err(_) => (model, s),
        };
        check(
            "parameter",
            self.value(s),
            su > sl,
            "a value with a valid neighbourhood",
        )?;
        Ok(Models {
            model,
            upper,
            lower,
            span: su - sl,
        })
    }

    fn evaluate(&mut self, z: &DVector<f64>) -> Result<(Evaluation, Model), OrbitError> {
        let m = self.models(scaled_parameter(z))?;
        let probe = ParameterProbe {
            upper: &m.upper,
            lower: &m.lower,
            span: m.span,
        };
        let e = evaluate(
            &m.model,
            Some(probe),
            &z.rows(0, z.len() - 1).into_owned(),
            &self.options.shooting,
            &mut self.stats,
        )?;
        Ok((e, m.model))
    }

    /// The bordered matrix [DP − I, ∂P/∂s; rowᵀ].
    fn bordered(e: &Evaluation, row: &DVector<f64>) -> DMatrix<f64> {
        let m = e.residual.len();
        DMatrix::from_fn(m + 1, m + 1, |r, c| match (r, c) {
            (r, c) if r == m => row[c],
            (r, c) if c == m => e.parameter_derivative[r],
            (r, c) => e.jacobian[(r, c)] - if r == c { 1.0 } else { 0.0 },
        })
    }

    fn tangent(e: &Evaluation, previous: &DVector<f64>) -> Option<DVector<f64>> {
        let t = Self::bordered(e, previous)
            .lu()
            .solve(&unit_parameter(previous.len()))?;
        let n = t.norm();
        (n.is_finite() && n > 0.0).then(|| t / n)
    }

    /// Newton on F(z) = 0 with the extra equation rowᵀ·z = target.
    fn correct(
        &mut self,
        mut z: DVector<f64>,
        row: &DVector<f64>,
        target: f64,
    ) -> Result<(Evaluation, Model, usize, DVector<f64>), OrbitError> {
        let tolerance = self.options.shooting.residual_tolerance;
        for iteration in 0..=self.options.max_newton_iterations {
            let (e, model) = self.evaluate(&z)?;
            let residual = e.residual_norm();
            let constraint = row.dot(&z) - target;
            if residual <= tolerance && constraint.abs() <= 1e-12 {
                return Ok((e, model, iteration, z));
            }
            if iteration == self.options.max_newton_iterations {
                return Err(OrbitError::NotConverged {
                    iterations: iteration,
                    residual,
                    tolerance,
                    reason: "iteration limit of the corrector reached",
                });
            }
            let m = e.residual.len();
            let rhs = DVector::from_fn(
                m + 1,
                |r, _| {
                    if r == m {
                        -constraint
                    } else {
                        -e.residual[r]
                    }
                },
            );
            let d = Self::bordered(&e, row)
                .lu()
                .solve(&rhs)
                .ok_or(OrbitError::SingularJacobian { iteration })?;
            z += d;
        }
        unreachable!("the corrector returns")
    }

    fn point(
        &self,
        e: &Evaluation,
        model: &Model,
        s: f64,
        iterations: usize,
        step: f64,
    ) -> Result<BranchPoint, OrbitError> {
        let mut orbit = orbit_from(model, e, Vec::new(), Stats::default())?;
        orbit.newton = vec![NewtonStep {
            iteration: iterations,
            residual: e.residual_norm(),
            position_rad: unscale(model, &e.point)[POSITION],
            return_time_s: e.revolution.time_s,
            step_fraction: 0.0,
        }];
        Ok(BranchPoint {
            parameter_value: self.value(s),
            orbit,
            step,
        })
    }
}

/// Follows the periodic orbit of `base` with `parameter` from `from` to
/// `to`. The first orbit is found by [`find_orbit`] (warm-up simulation and
/// shooting) at `from`; failing there is an error, any later failure ends
/// the branch and says why.
///
/// # Example
///
/// A few points of the kp branch from 0.5 A/rad (kd = 0): the period
/// shortens as kp grows (eq. 30: f ∝ √kp).
///
/// ```
/// use mrlc_core::prelude::*;
/// use mrlc_core::preset::Key;
///
/// let kp: Key = "kp".parse()?;
/// let mut options = ContinuationOptions::default();
/// options.max_points = 3;
/// let branch = continue_orbit(&Preset::paper(), &kp, 0.5, 0.6, &options)?;
/// assert_eq!(branch.points.len(), 3);
/// assert!((branch.points[0].orbit.period_s - 5.075).abs() < 1e-3);
/// assert!(branch.points.windows(2).all(|w| {
///     w[1].parameter_value > w[0].parameter_value && w[1].orbit.period_s < w[0].orbit.period_s
/// }));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn continue_orbit(
    base: &Preset,
    parameter: &Key,
    from: f64,
    to: f64,
    options: &ContinuationOptions,
) -> Result<Branch, OrbitError> {
    options.validate()?;
    check("from", from, from.is_finite(), "finite")?;
    check("to", to, to.is_finite() && to != from, "finite and != from")?;
    super::refuse_unsupported(&base.model()?)?;
    let mut c = Continuer {
        base,
        parameter,
        from,
        to,
        options,
        stats: Stats::default(),
    };
    let (first, mut z0, mut t0) = c.start()?;
    let mut points = vec![first];
    let mut step = options.initial_step;
    let mut rejected_steps = 0;
    let end = loop {
        if points.len() >= options.max_points {
            break BranchEnd::PointLimit;
        }
        let Corrected {
            point,
            iterations,
            z,
            tangent: t,
        } = match c.advance(&z0, &t0, step) {
            Ok(found) => found,
            Err(error) => {
                rejected_steps += 1;
                step *= 0.5;
                if step < options.min_step {
                    break BranchEnd::NewtonFailed {
                        parameter_value: c.value(scaled_parameter(&z0)),
                        message: error.to_string(),
                    };
                }
                continue;
            }
        };
        if scaled_parameter(&z) > 1.0 {
            break c.land_on_end(&z0, &z, step, &mut points);
        }
        let amplitude_rad = point.orbit.amplitude_rad;
        let parameter_value = point.parameter_value;
        points.push(point);
        if amplitude_rad < options.min_amplitude_rad {
            break BranchEnd::ShrankIntoEquilibrium {
                parameter_value,
                amplitude_rad,
            };
        }
        if scaled_parameter(&z) < 0.0 && scaled_parameter(&t) < 0.0 {
            break BranchEnd::TurnedBack { parameter_value };
        }
        z0 = z;
        t0 = t;
        if iterations <= 3 {
            step = (step * 1.5).min(options.max_step);
        }
    };
    Ok(Branch {
        parameter: parameter.path().to_string(),
        from,
        to,
        folds: folds(&points, to - from),
        points,
        end,
        rejected_steps,
        stats: c.stats,
    })
}

/// A corrected point of the branch and where the next step starts.
struct Corrected {
    point: BranchPoint,
    /// Corrector iterations it took.
    iterations: usize,
    /// Its (scaled fixed point, s).
    z: DVector<f64>,
    /// The unit tangent there.
    tangent: DVector<f64>,
}

/// s, the last component of z = (y, s).
fn scaled_parameter(z: &DVector<f64>) -> f64 {
    z[z.len() - 1]
}

/// (0, …, 0, 1) of length n: the row that fixes s.
fn unit_parameter(n: usize) -> DVector<f64> {
    DVector::from_fn(n, |r, _| if r + 1 == n { 1.0 } else { 0.0 })
}

impl Continuer<'_> {
    /// The first orbit (warm-up and shooting at `from`), its z and the
    /// tangent there.
    fn start(&mut self) -> Result<(BranchPoint, DVector<f64>, DVector<f64>), OrbitError> {
        let start_model = self.model(0.0)?;
        let first: PeriodicOrbit = find_orbit(&start_model, &self.options.shooting)?;
        self.stats += first.stats;
        let y0 = super::shooting::scale(&start_model, &first.fixed_point.state());
        let z0 = y0.push(0.0);
        let (e0, _) = self.evaluate(&z0)?;
        let t0 = Continuer::tangent(&e0, &unit_parameter(z0.len()))
            .ok_or(OrbitError::SingularJacobian { iteration: 0 })?;
        let first = BranchPoint {
            parameter_value: self.from,
            orbit: first,
            step: 0.0,
        };
        Ok((first, z0, t0))
    }

    /// Predictor along the tangent `t0` from `z0` by `step`, then the
    /// pseudo-arclength corrector.
    fn advance(
        &mut self,
        z0: &DVector<f64>,
        t0: &DVector<f64>,
        step: f64,
    ) -> Result<Corrected, OrbitError> {
        let predicted = z0 + step * t0;
        let target = t0.dot(&predicted);
        let (e, model, n, z) = self.correct(predicted.clone(), t0, target)?;
        // The corrector moves on the hyperplane t₀ᵀ(z − z₀) = Δσ, which is
        // unbounded: near the equilibrium, where every y = 0 is a fixed point
        // of P, it can slide far along the parameter (a vertical branch's
        // hyperplane is nearly parallel to the s-axis). A point further from
        // the prediction than the step itself is not the continuation of the
        // branch.
        let moved = (&z - &predicted).norm();
        if moved > step {
            return Err(OrbitError::NotConverged {
                iterations: n,
                residual: moved,
                tolerance: step,
                reason: "the corrector moved further than the step from the prediction",
            });
        }
        let tangent =
            Continuer::tangent(&e, t0).ok_or(OrbitError::SingularJacobian { iteration: n })?;
        let point = self.point(&e, &model, scaled_parameter(&z), n, step)?;
        Ok(Corrected {
            point,
            iterations: n,
            z,
            tangent,
        })
    }

    /// Past the end value: land on s = 1 from the chord between z0 and z.
    fn land_on_end(
        &mut self,
        z0: &DVector<f64>,
        z: &DVector<f64>,
        step: f64,
        points: &mut Vec<BranchPoint>,
    ) -> BranchEnd {
        let fraction = (1.0 - scaled_parameter(z0)) / (scaled_parameter(z) - scaled_parameter(z0));
        let guess = z0 + fraction * (z - z0);
        let landed = self
            .correct(guess, &unit_parameter(z.len()), 1.0)
            .and_then(|(e, model, n, _)| self.point(&e, &model, 1.0, n, step * fraction));
        match landed {
            Ok(p) => {
                points.push(p);
                BranchEnd::ReachedEnd
            }
            Err(error) => BranchEnd::NewtonFailed {
                parameter_value: self.to,
                message: error.to_string(),
            },
        }
    }
}
