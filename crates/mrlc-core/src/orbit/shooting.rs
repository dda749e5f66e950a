//! Shooting: Newton's method on the Poincaré return map P of the section Σ
//! (see [`super::section`]).
//!
//! With y the N − 1 coordinates on Σ in scaled units (N = 4 plant states
//! plus the controller's), the orbit is a fixed point P(y) = y. Each iteration integrates one revolution together with the
//! variational equations ([`super::variational`]), which gives P(y), the
//! return time T and the monodromy Φ = ∂x(T)/∂x(0) at fixed time. The
//! Jacobian of P follows by projecting Φ along the flow onto Σ (g = θ̇):
//!
//! ```text
//! DP = (I − f(x(T))·e_θ̇ᵀ / f_θ̇(x(T))) · Φ        restricted to (θ, H1, H2, x_c…)
//! ```
//!
//! and the Newton step solves (DP − I)·Δ = −(P(y) − y). A step that does not
//! lower max |P(y) − y| is halved (up to eight times). Iteration stops when
//! max |P(y) − y| ≤ `residual_tolerance`; the last evaluation, made at the
//! accepted point, supplies the period, the range of the motion and the
//! monodromy matrix for the multipliers.

use super::floquet::{eigenvalues, floquet, Multiplier, Stability};
use super::section::{
    falling_crossing, free_components, revolve, section_coordinates, state_on_section, Revolution,
};
use super::variational::{FreeLoop, FreePd, ParameterProbe, Variational};
use super::{check, state_scale, OrbitError};
use crate::model::controller::{ControllerState, MAX_CONTROLLER_STATES};
use crate::model::{DrivenWithStates, Model, State, FIELD1, FIELD2, POSITION, VELOCITY};
use crate::numerics::ode::{dopri5, Stats, Tolerances};
use crate::simulate::Scenario;
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};
use std::ops::ControlFlow;

/// How to shoot.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct ShootingOptions {
    /// Relative tolerance of the integrations inside shooting. Default 1e-11
    /// (finite-difference Jacobians need the flow far more accurately than a
    /// plot does; `docs/orbits.md`).
    pub rtol: f64,
    /// Absolute tolerance, scaled units (rad, rad/s, equivalent A). Default 1e-12.
    pub atol: f64,
    /// Probe length of the directional differences in the variational
    /// equations, scaled units. Default 1e-7 (measured best; `docs/orbits.md`).
    pub fd_step: f64,
    /// Newton stops when max |P(y) − y| is at most this, scaled units.
    /// Default 1e-9.
    pub residual_tolerance: f64,
    /// Newton iterations at most. Default 20.
    pub max_iterations: usize,
    /// Longest revolution integrated before giving up, s. Default 100.
    pub max_return_time_s: f64,
    /// Start of the warm-up simulation that provides the first guess.
    /// Default (3 rad, 0, 0, 0): outside the paper's cycles, which attract
    /// from outside within a few periods (the motion saturates at the motor
    /// speed), whereas from inside the growth is slow near the stability
    /// boundary, and an iterate in the linear region is pulled by Newton to
    /// the equilibrium, the linear map's only fixed point.
    pub warmup_initial_state: State,
    /// The controller's states at the start of the warm-up (model.md §12;
    /// those beyond its number are unused). Default 0.
    pub warmup_controller_state: ControllerState,
    /// Length of the warm-up simulation, s. Default 60.
    pub warmup_duration_s: f64,
    /// Relative tolerance of the warm-up. Default 1e-8.
    pub warmup_rtol: f64,
    /// θ on Σ below which the orbit counts as shrunk into the equilibrium,
    /// rad. Default 1e-4.
    pub min_amplitude_rad: f64,
    /// Accepted-step limit per integration. Default 1 000 000.
    pub max_steps: u64,
}

impl Default for ShootingOptions {
    fn default() -> Self {
        ShootingOptions {
            rtol: 1e-11,
            atol: 1e-12,
            fd_step: 1e-7,
            residual_tolerance: 1e-9,
            max_iterations: 20,
            max_return_time_s: 100.0,
            warmup_initial_state: [3.0, 0.0, 0.0, 0.0],
            warmup_controller_state: [0.0; MAX_CONTROLLER_STATES],
            warmup_duration_s: 60.0,
            warmup_rtol: 1e-8,
            min_amplitude_rad: 1e-4,
            max_steps: 1_000_000,
        }
    }
}

impl ShootingOptions {
    /// Checks every option's range.
    pub fn validate(&self) -> Result<(), OrbitError> {
        check(
            "rtol",
            self.rtol,
            self.rtol > 0.0 && self.rtol < 1e-3,
            "in (0, 1e-3)",
        )?;
        check(
            "atol",
            self.atol,
            self.atol > 0.0 && self.atol.is_finite(),
            "> 0",
        )?;
        check(
            "fd_step",
            self.fd_step,
            self.fd_step > 0.0 && self.fd_step < 1.0,
            "in (0, 1)",
        )?;
        check(
            "residual_tolerance",
            self.residual_tolerance,
            self.residual_tolerance > 0.0 && self.residual_tolerance.is_finite(),
            "> 0",
        )?;
        check(
            "max_return_time_s",
            self.max_return_time_s,
            self.max_return_time_s > 0.0 && self.max_return_time_s.is_finite(),
            "> 0 s",
        )?;
        check(
            "warmup_duration_s",
            self.warmup_duration_s,
            self.warmup_duration_s > 0.0 && self.warmup_duration_s.is_finite(),
            "> 0 s",
        )?;
        check(
            "warmup_rtol",
            self.warmup_rtol,
            self.warmup_rtol > 0.0 && self.warmup_rtol < 1.0,
            "in (0, 1)",
        )?;
        check(
            "min_amplitude_rad",
            self.min_amplitude_rad,
            self.min_amplitude_rad >= 0.0,
            ">= 0 rad",
        )?;
        for v in self.warmup_initial_state {
            check("warmup_initial_state", v, v.is_finite(), "finite")?;
        }
        for v in self.warmup_controller_state {
            check("warmup_controller_state", v, v.is_finite(), "finite")?;
        }
        Ok(())
    }
}

/// One Newton iteration, as reported.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct NewtonStep {
    /// Iteration number, from 0.
    pub iteration: usize,
    /// max |P(y) − y| at the iterate, scaled units.
    pub residual: f64,
    /// θ of the iterate on Σ, rad.
    pub position_rad: f64,
    /// Return time from the iterate, s.
    pub return_time_s: f64,
    /// Fraction of the Newton step taken to reach the next iterate (1 = full;
    /// 0 on the last row).
    pub step_fraction: f64,
}

/// The fixed point on Σ.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SectionPoint {
    /// θ, rad.
    pub position_rad: f64,
    /// H1, A/m.
    pub field1_a_m: f64,
    /// H2, A/m.
    pub field2_a_m: f64,
    /// The controller's states, in its order, each with its name and unit
    /// (model.md §12; none for a PD).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub controller_state: Vec<NamedState>,
}

/// One controller state on Σ.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NamedState {
    /// The state's name with its unit (a trajectory column's name, e.g.
    /// `integral_rad_s`).
    pub name: String,
    /// Its value, in the unit its name gives.
    pub value: f64,
}

impl SectionPoint {
    /// The full state (θ, θ̇ = 0, H1, H2, x_c…).
    pub fn state(&self) -> Vec<f64> {
        let mut x = vec![self.position_rad, 0.0, self.field1_a_m, self.field2_a_m];
        x.extend(self.controller_state.iter().map(|s| s.value));
        x
    }
}

/// A periodic orbit found by shooting.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PeriodicOrbit {
    /// The orbit's point on Σ (θ̇ = 0 there).
    pub fixed_point: SectionPoint,
    /// T, s.
    pub period_s: f64,
    /// 1/T, Hz.
    pub frequency_hz: f64,
    /// Half the peak-to-peak of θ, rad.
    pub amplitude_rad: f64,
    /// Largest θ along the orbit, rad.
    pub position_max_rad: f64,
    /// Smallest θ along the orbit, rad.
    pub position_min_rad: f64,
    /// Smallest θ̇ along the orbit, rad/s.
    pub velocity_min_rad_s: f64,
    /// Largest θ̇ along the orbit, rad/s.
    pub velocity_max_rad_s: f64,
    /// Floquet multipliers (monodromy eigenvalues), by decreasing modulus.
    pub multipliers: Vec<Multiplier>,
    /// |μ − 1| of the multiplier nearest 1 (the flow direction).
    pub trivial_multiplier_error: f64,
    /// Largest |μ| of the others.
    pub max_nontrivial_multiplier_modulus: f64,
    /// Non-trivial multipliers all inside the unit circle (`stability` is `stable`).
    pub stable: bool,
    /// Stable, unstable, or neutral (largest non-trivial |μ| within
    /// [`super::floquet::NEUTRAL_BAND`] of 1).
    pub stability: Stability,
    /// Eigenvalues of the return map's Jacobian DP (should equal the
    /// non-trivial multipliers).
    pub return_map_multipliers: Vec<Multiplier>,
    /// max |P(y*) − y*| at the solution, scaled units.
    pub return_residual: f64,
    /// Monodromy matrix ∂x(T)/∂x(0), rows, SI units (N × N: the plant's
    /// four states, then the controller's).
    pub monodromy: Vec<Vec<f64>>,
    /// Newton's iterations, in order.
    pub newton: Vec<NewtonStep>,
    /// Integration work, warm-up included.
    pub stats: Stats,
}

impl PeriodicOrbit {
    /// One period of the orbit from its fixed point, as a simulation
    /// scenario (the controller's states included).
    pub fn scenario(&self) -> Scenario {
        let x = self.fixed_point.state();
        let mut scenario = Scenario {
            initial_state: [x[0], x[1], x[2], x[3]],
            end_s: self.period_s,
            ..Scenario::default()
        };
        scenario.controller_state[..x.len() - 4].copy_from_slice(&x[4..]);
        scenario
    }
}

/// P, DP and ∂P/∂s at one point of Σ, in N − 1 coordinates.
#[derive(Debug, Clone)]
pub(crate) struct Evaluation {
    /// y on Σ, scaled units.
    pub point: DVector<f64>,
    /// P(y) − y, scaled units.
    pub residual: DVector<f64>,
    /// DP in scaled units.
    pub jacobian: DMatrix<f64>,
    /// ∂P/∂s in scaled units (zero without a parameter probe).
    pub parameter_derivative: DVector<f64>,
    /// ∂x(T)/∂x(0), SI units, N × N.
    pub monodromy: DMatrix<f64>,
    pub revolution: Revolution,
}

impl Evaluation {
    pub fn residual_norm(&self) -> f64 {
        self.residual.amax()
    }
}

/// Unscaled state on Σ from scaled coordinates.
pub(crate) fn unscale(model: &Model, y: &DVector<f64>) -> Vec<f64> {
    let w = state_scale(model);
    let coords: Vec<f64> = free_components(w.len())
        .zip(y.iter())
        .map(|(k, v)| v * w[k])
        .collect();
    state_on_section(&coords)
}

/// Scaled coordinates on Σ of a full state.
pub(crate) fn scale(model: &Model, x: &[f64]) -> DVector<f64> {
    let w = state_scale(model);
    let y = section_coordinates(x);
    DVector::from_iterator(
        y.len(),
        free_components(x.len()).zip(y).map(|(k, v)| v / w[k]),
    )
}

/// Runs `$run::<S, N, A>($args…)` with the free loop of `$model`'s
/// controller: N = 4 plus its states, A = N·(N + 2).
macro_rules! by_states {
    ($model:expr, $run:ident ( $($args:expr),* $(,)? )) => {
        match $model.controller().states() {
            0 => $run::<FreePd, 4, 24>($($args),*),
            1 => $run::<DrivenWithStates, 5, 35>($($args),*),
            2 => $run::<DrivenWithStates, 6, 48>($($args),*),
            3 => $run::<DrivenWithStates, 7, 63>($($args),*),
            _ => $run::<DrivenWithStates, 8, 80>($($args),*),
        }
    };
}

/// One revolution with its variational equations from the point y of Σ.
pub(crate) fn evaluate(
    model: &Model,
    probe: Option<ParameterProbe<'_>>,
    y: &DVector<f64>,
    options: &ShootingOptions,
    stats: &mut Stats,
) -> Result<Evaluation, OrbitError> {
    by_states!(model, evaluate_in(model, probe, y, options, stats))
}

fn evaluate_in<'a, S: FreeLoop<'a, N>, const N: usize, const A: usize>(
    model: &'a Model,
    probe: Option<ParameterProbe<'a>>,
    y: &DVector<f64>,
    options: &ShootingOptions,
    stats: &mut Stats,
) -> Result<Evaluation, OrbitError> {
    let w = state_scale(model);
    let system =
        Variational::<S, N, A>::new(model, probe, std::array::from_fn(|k| w[k]), options.fd_step);
    let x0 = unscale(model, y);
    let tolerances = system.tolerances(options.rtol, options.atol, options.max_steps);
    let revolution = revolve(
        &system,
        Variational::<S, N, A>::initial(&std::array::from_fn(|k| x0[k])),
        &tolerances,
        options.max_return_time_s,
        stats,
    )?;
    let z = &revolution.state;
    let x_t: [f64; N] = std::array::from_fn(|k| z[k]);
    let f_t = system.system.derivative(0.0, &x_t);
    let monodromy = DMatrix::from_fn(N, N, |k, j| z[Variational::<S, N, A>::column(j) + k]);
    let dx_ds = &z[Variational::<S, N, A>::PARAMETER_COLUMN..];
    // Projection along the flow onto Σ: the return time moves with the start.
    let along = |k: usize, d_velocity: f64| f_t[k] * d_velocity / f_t[VELOCITY];
    let free: Vec<usize> = free_components(N).collect();
    let jacobian = DMatrix::from_fn(N - 1, N - 1, |r, c| {
        let (kr, kc) = (free[r], free[c]);
        (monodromy[(kr, kc)] - along(kr, monodromy[(VELOCITY, kc)])) * w[kc] / w[kr]
    });
    let parameter_derivative = DVector::from_fn(N - 1, |r, _| {
        let kr = free[r];
        (dx_ds[kr] - along(kr, dx_ds[VELOCITY])) / w[kr]
    });
    let residual = DVector::from_fn(N - 1, |r, _| (x_t[free[r]] - x0[free[r]]) / w[free[r]]);
    let finite = jacobian
        .iter()
        .chain(parameter_derivative.iter())
        .all(|v| v.is_finite());
    if !finite {
        return Err(OrbitError::NotConverged {
            iterations: 0,
            residual: f64::NAN,
            tolerance: options.residual_tolerance,
            reason: "the return to Σ is tangential (θ̈ = 0 at θ̇ = 0)",
        });
    }
    Ok(Evaluation {
        point: y.clone(),
        residual,
        jacobian,
        parameter_derivative,
        monodromy,
        revolution,
    })
}

/// Solves (DP − I)·Δ = −r.
pub(crate) fn newton_direction(e: &Evaluation) -> Option<DVector<f64>> {
    let n = e.residual.len();
    let a = &e.jacobian - DMatrix::identity(n, n);
    let d = a.lu().solve(&(-&e.residual))?;
    d.iter().all(|v| v.is_finite()).then_some(d)
}

/// The last point of Σ crossed by a warm-up simulation from the options'
/// initial state (the plant's and the controller's): the first guess of
/// [`find_orbit`], the full state (θ, 0, H1, H2, x_c…).
pub fn warmup_guess(
    model: &Model,
    options: &ShootingOptions,
    stats: &mut Stats,
) -> Result<Vec<f64>, OrbitError> {
    options.validate()?;
    super::refuse_unsupported(model)?;
    by_states!(model, warmup_in(model, options, stats))
}

fn warmup_in<'a, S: FreeLoop<'a, N>, const N: usize, const A: usize>(
    model: &'a Model,
    options: &ShootingOptions,
    stats: &mut Stats,
) -> Result<Vec<f64>, OrbitError> {
    let system = S::of(model);
    let w = state_scale(model);
    let atol = 1e-2 * options.warmup_rtol;
    let tolerances = Tolerances {
        rtol: options.warmup_rtol,
        atol: std::array::from_fn(|k| atol * w[k]),
        max_step_s: f64::INFINITY,
        max_steps: 10 * options.max_steps,
        initial_step_s: None,
    };
    let mut x0 = [0.0; N];
    x0[..4].copy_from_slice(&options.warmup_initial_state);
    x0[4..].copy_from_slice(&options.warmup_controller_state[..N - 4]);
    let mut last: Option<[f64; N]> = None;
    let mut crossings = 0usize;
    dopri5::integrate(
        &system,
        0.0,
        x0,
        options.warmup_duration_s,
        &tolerances,
        stats,
        |step| {
            if let Some(t) = falling_crossing(step) {
                let mut x = step.state_at(t);
                x[VELOCITY] = 0.0;
                last = Some(x);
                crossings += 1;
            }
            ControlFlow::Continue(())
        },
    )?;
    let duration_s = options.warmup_duration_s;
    match last {
        None => Err(OrbitError::NoOscillation {
            duration_s,
            reason: "θ never turns at a positive maximum".into(),
        }),
        Some(x) if x[POSITION] < options.min_amplitude_rad.max(1e-9) => {
            Err(OrbitError::NoOscillation {
                duration_s,
                reason: format!("the last maximum of θ is {:.3e} rad", x[POSITION]),
            })
        }
        Some(_) if crossings < 3 => Err(OrbitError::NoOscillation {
            duration_s,
            reason: format!("only {crossings} maxima of θ"),
        }),
        Some(x) => Ok(x.to_vec()),
    }
}

/// The periodic orbit of `model`, started from a warm-up simulation.
///
/// # Example
///
/// At kp = 0.5 A/rad, kd = 0 the paper preset's cycle has a period of about
/// 5.075 s (docs: the simulated cycle's 0.197 Hz) and is stable:
///
/// ```
/// use mrlc_core::prelude::*;
///
/// let model = Preset::paper().model()?.with_gains(0.5, 0.0)?;
/// let orbit = find_orbit(&model, &ShootingOptions::default())?;
/// assert!((orbit.period_s - 5.075).abs() < 1e-3);
/// assert!((orbit.amplitude_rad - 2.449).abs() < 1e-3);
/// assert!(orbit.stable);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn find_orbit(model: &Model, options: &ShootingOptions) -> Result<PeriodicOrbit, OrbitError> {
    let mut stats = Stats::default();
    let guess = warmup_guess(model, options, &mut stats)?;
    let mut orbit = refine_orbit(model, &guess, options)?;
    orbit.stats += stats;
    Ok(orbit)
}

/// The periodic orbit through (or near) `start`; its velocity is ignored
/// (the start is put on Σ). `start` is the plant's four states, or the
/// full state with the controller's after them; given four, the
/// controller's states start at 0.
pub fn refine_orbit(
    model: &Model,
    start: &[f64],
    options: &ShootingOptions,
) -> Result<PeriodicOrbit, OrbitError> {
    options.validate()?;
    super::refuse_unsupported(model)?;
    let n = state_scale(model).len();
    check(
        "start (number of states)",
        start.len() as f64,
        start.len() == 4 || start.len() == n,
        format!("4 or {n} (the plant's and the controller's)"),
    )?;
    let mut x = start.to_vec();
    x.resize(n, 0.0);
    let mut stats = Stats::default();
    let mut history = Vec::new();
    let mut e = evaluate(model, None, &scale(model, &x), options, &mut stats)?;
    for iteration in 0.. {
        let residual = e.residual_norm();
        let mut row = NewtonStep {
            iteration,
            residual,
            position_rad: e.point[0],
            return_time_s: e.revolution.time_s,
            step_fraction: 0.0,
        };
        if e.point[0] < options.min_amplitude_rad {
            return Err(OrbitError::ShrankIntoEquilibrium {
                amplitude_rad: e.point[0],
            });
        }
        if residual <= options.residual_tolerance {
            history.push(row);
            return orbit_from(model, &e, history, stats);
        }
        let fail = |reason| OrbitError::NotConverged {
            iterations: iteration,
            residual,
            tolerance: options.residual_tolerance,
            reason,
        };
        if iteration >= options.max_iterations {
            return Err(fail("iteration limit reached"));
        }
        let delta = newton_direction(&e).ok_or(OrbitError::SingularJacobian { iteration })?;
        let mut fraction = 1.0;
        let mut next = None;
        for _ in 0..9 {
            let y = &e.point + fraction * &delta;
            if let Ok(trial) = evaluate(model, None, &y, options, &mut stats) {
                if trial.residual_norm() < residual {
                    next = Some(trial);
                    break;
                }
            }
            fraction *= 0.5;
        }
        row.step_fraction = fraction;
        history.push(row);
        e = next.ok_or_else(|| fail("no decrease of the residual along the Newton direction"))?;
    }
    unreachable!("the Newton loop returns")
}

/// The reported orbit from the evaluation at its fixed point.
pub(crate) fn orbit_from(
    model: &Model,
    e: &Evaluation,
    newton: Vec<NewtonStep>,
    stats: Stats,
) -> Result<PeriodicOrbit, OrbitError> {
    let x = unscale(model, &e.point);
    let f = floquet(&e.monodromy)?;
    let rev = &e.revolution;
    let controller_state = model
        .controller()
        .state_names()
        .into_iter()
        .zip(&x[4..])
        .map(|(name, &value)| NamedState {
            name: name.to_string(),
            value,
        })
        .collect();
    Ok(PeriodicOrbit {
        fixed_point: SectionPoint {
            position_rad: x[POSITION],
            field1_a_m: x[FIELD1],
            field2_a_m: x[FIELD2],
            controller_state,
        },
        period_s: rev.time_s,
        frequency_hz: 1.0 / rev.time_s,
        amplitude_rad: 0.5 * (x[POSITION] - rev.position_min_rad),
        position_max_rad: x[POSITION],
        position_min_rad: rev.position_min_rad,
        velocity_min_rad_s: rev.velocity_min_rad_s,
        velocity_max_rad_s: rev.velocity_max_rad_s,
        multipliers: f.multipliers,
        trivial_multiplier_error: f.trivial_multiplier_error,
        max_nontrivial_multiplier_modulus: f.max_nontrivial_modulus,
        stable: f.stability == Stability::Stable,
        stability: f.stability,
        return_map_multipliers: eigenvalues(&e.jacobian)?,
        return_residual: e.residual_norm(),
        monodromy: e
            .monodromy
            .row_iter()
            .map(|r| r.iter().copied().collect())
            .collect(),
        newton,
        stats,
    })
}
