//! The Poincaré section and one revolution of the loop from it back to it.
//!
//! Σ = {θ̇ = 0, θ̇ falling, θ > 0}: the maxima of θ on the positive side.
//! A point of Σ has N − 1 free coordinates y = (θ, H1, H2, x_c…): every
//! state but θ̇. Crossings are
//! located on the integrator's dense output ([`Step::crossing`]), so the
//! section costs no extra right-hand-side evaluations and its accuracy is
//! that of the interpolant (fourth order, within the tolerance).
//!
//! A return counts only after the trajectory has passed a minimum of θ
//! (θ̇ rising through 0): the start lies on Σ itself, and a poor Newton
//! iterate with θ̈ > 0 must not "return" after a fraction of a swing.

use super::OrbitError;
use crate::model::{POSITION, VELOCITY};
use crate::numerics::ode::{dopri5, OdeSystem, Stats, Step, Tolerances};
use std::ops::ControlFlow;

/// The state components that are free on Σ, of a state of `n` components.
pub fn free_components(n: usize) -> impl Iterator<Item = usize> {
    (0..n).filter(|&k| k != VELOCITY)
}

/// Sub-step samples of θ̇ per accepted step, for the velocity range.
const VELOCITY_SAMPLES: usize = 16;

/// Time tolerance of a located crossing, s.
const CROSSING_TOLERANCE_S: f64 = 1e-13;

/// The state on Σ with coordinates y (θ̇ = 0 inserted).
pub fn state_on_section(y: &[f64]) -> Vec<f64> {
    let mut x = vec![0.0; y.len() + 1];
    for (c, k) in free_components(x.len()).enumerate() {
        x[k] = y[c];
    }
    x
}

/// The coordinates on Σ of a state (θ̇ dropped).
pub fn section_coordinates(x: &[f64]) -> Vec<f64> {
    free_components(x.len()).map(|k| x[k]).collect()
}

/// One revolution from Σ back to Σ.
#[derive(Debug, Clone)]
pub struct Revolution {
    /// Return time (the period when the start is a fixed point), s.
    pub time_s: f64,
    /// The (augmented) state at the return.
    pub state: Vec<f64>,
    /// θ at the minimum passed on the way, rad.
    pub position_min_rad: f64,
    /// Smallest θ̇ over the revolution, rad/s (sampled on the dense output).
    pub velocity_min_rad_s: f64,
    /// Largest θ̇ over the revolution, rad/s (sampled on the dense output).
    pub velocity_max_rad_s: f64,
}

/// Falling crossing of θ̇ = 0 inside `step` with θ > 0, if any.
pub fn falling_crossing<const N: usize>(step: &Step<N>) -> Option<f64> {
    let t = step.crossing(|x| x[VELOCITY], false, CROSSING_TOLERANCE_S)?;
    (step.state_at(t)[POSITION] > 0.0).then_some(t)
}

/// Integrates `system` from z0 (whose first components are the loop's
/// state, on Σ) until it returns to Σ, or fails after `max_time_s`.
pub fn revolve<const N: usize, S: OdeSystem<N>>(
    system: &S,
    z0: [f64; N],
    tolerances: &Tolerances<N>,
    max_time_s: f64,
    stats: &mut Stats,
) -> Result<Revolution, OrbitError> {
    let mut passed_minimum = false;
    let mut position_min = f64::INFINITY;
    let (mut v_min, mut v_max) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut arrival: Option<(f64, [f64; N])> = None;
    dopri5::integrate(system, 0.0, z0, max_time_s, tolerances, stats, |step| {
        for n in 1..=VELOCITY_SAMPLES {
            let v = step.component_at_fraction(VELOCITY, n as f64 / VELOCITY_SAMPLES as f64);
            v_min = v_min.min(v);
            v_max = v_max.max(v);
        }
        if let Some(t) = step.crossing(|x| x[VELOCITY], true, CROSSING_TOLERANCE_S) {
            passed_minimum = true;
            position_min = position_min.min(step.state_at(t)[POSITION]);
        }
        if passed_minimum {
            if let Some(t) = falling_crossing(step) {
                arrival = Some((t, step.state_at(t)));
                return ControlFlow::Break(());
            }
        }
        ControlFlow::Continue(())
    })?;
    match arrival {
        Some((time_s, state)) => Ok(Revolution {
            time_s,
            state: state.to_vec(),
            position_min_rad: position_min,
            velocity_min_rad_s: v_min,
            velocity_max_rad_s: v_max,
        }),
        None => Err(OrbitError::NoReturn {
            position_rad: z0[POSITION],
            max_time_s,
        }),
    }
}
