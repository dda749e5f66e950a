//! The free loop at rest under its load (model.md §13): θ̇ = 0, the
//! fields steady (only the powered clutch holds one, H = c·|i|/λ), the
//! clutches' torque at zero link speed equal to the load's, and the
//! controller at rest.
//!
//! A law with a finite static gain C(0) (the PD: kp; a lead–lag in series:
//! k_c·kp) rests with a steady error: θ_eq solves
//! T(sat(C(0)·(θ_ref − θ))) = τ_load(θ), searched outward from θ_ref, the
//! rest nearest the reference (a pendulum has others); a rest at the
//! current limit is refused (the load's balance against the limit's torque,
//! the arm drooping, is not regulation). A law with an
//! integrator (a PID with ki > 0) rests at θ_eq = θ_ref with the current
//! that holds the load there, and its state where C·x gives that current
//! (z_eq = i_eq/ki). The free loop regulates to θ_ref = 0.

use super::controller::{ControllerState, Domain, MAX_CONTROLLER_STATES};
use super::realisation::LinearController;
use super::Model;
use crate::numerics::roots::{bisect, Tolerance};
use nalgebra::{DMatrix, DVector};
use serde::Serialize;

/// The loop at rest.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Equilibrium {
    /// θ_eq, rad.
    pub position_rad: f64,
    /// i_eq, A (after the limit).
    pub current_a: f64,
    /// H1 there, A/m.
    pub field1_a_m: f64,
    /// H2 there, A/m.
    pub field2_a_m: f64,
    /// The load's torque there, N·m (the clutches hold the same).
    pub load_torque_n_m: f64,
    /// The controller's states at rest (zero beyond its number).
    #[serde(skip)]
    pub controller_state: ControllerState,
}

/// Why the loop has no rest under its load.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EquilibriumError {
    /// The load is more than the clutches hold.
    #[error("the load takes {load_n_m:.6} N·m at θ = {position_rad:.6} rad, more than the clutches hold at rest: at most {largest_n_m:.6} N·m ({limited_by})")]
    CannotHold {
        /// The load's torque where it was compared, N·m.
        load_n_m: f64,
        /// θ there, rad.
        position_rad: f64,
        /// The largest torque the clutches hold at rest, N·m.
        largest_n_m: f64,
        /// What limits it.
        limited_by: &'static str,
    },
}

/// The steady fields (H1, H2) of coil current i, A/m.
pub fn steady_fields_a_m(model: &Model, current_a: f64) -> (f64, f64) {
    let m = model.magnetic();
    (
        m.c1_per_m_s * current_a.max(0.0) / m.lambda1_per_s,
        m.c2_per_m_s * (-current_a).max(0.0) / m.lambda2_per_s,
    )
}

/// The clutches' torque on the link at rest with steady fields of i, N·m.
pub fn held_torque_n_m(model: &Model, current_a: f64) -> f64 {
    let (h1, h2) = steady_fields_a_m(model, current_a);
    model.actuator().torque(h1, h2, 0.0).total_n_m()
}

/// Largest current searched for a law without a limit, A.
const UNLIMITED_A: f64 = 1e6;
/// Points of the outward scan for a steady error over |θ| ≤ π.
const SCAN_POINTS: usize = 2048;

/// The free loop's rest under its load (see the module docs).
pub fn equilibrium(model: &Model) -> Result<Equilibrium, EquilibriumError> {
    let law = model.controller().linear();
    let load = |theta: f64| model.plant().load.torque_n_m(theta, 0.0);
    let (position_rad, current_a) = match static_gain(&law) {
        Some(gain) => steady_error(model, gain, &load)?,
        None => (0.0, holding_current(model, load(0.0))?),
    };
    let (field1_a_m, field2_a_m) = steady_fields_a_m(model, current_a);
    Ok(Equilibrium {
        position_rad,
        current_a,
        field1_a_m,
        field2_a_m,
        load_torque_n_m: load(position_rad),
        controller_state: rest_state(&law, -position_rad, current_a),
    })
}

/// C(0) = D_e − C·M⁻¹·B_e (C(z = 1) for a discrete law), or `None` for a
/// law with an integrator (M singular).
pub(crate) fn static_gain(law: &LinearController) -> Option<f64> {
    let n = law.states();
    if n == 0 {
        return Some(law.d_e);
    }
    let (a, b, c) = matrices(law);
    let x = a.lu().solve(&b)?;
    Some(law.d_e - c.dot(&x))
}

/// (M, B_e, C) with M·x + B_e·e = 0 at rest: M = A for a continuous law,
/// A − I for a discrete one (x = A·x + B_e·e).
fn matrices(law: &LinearController) -> (DMatrix<f64>, DVector<f64>, DVector<f64>) {
    let n = law.states();
    let discrete = if law.domain == Domain::Z { 1.0 } else { 0.0 };
    (
        DMatrix::from_fn(n, n, |r, k| {
            law.a[r][k] - if r == k { discrete } else { 0.0 }
        }),
        DVector::from_fn(n, |r, _| law.b_e[r]),
        DVector::from_fn(n, |r, _| law.c[r]),
    )
}

/// The controller's states at rest with error e and output i: M·x = −B_e·e,
/// and for an integrating law the null direction of M scaled so that the
/// output is i.
fn rest_state(law: &LinearController, error_rad: f64, current_a: f64) -> ControllerState {
    let n = law.states();
    let mut out = [0.0; MAX_CONTROLLER_STATES];
    if n == 0 {
        return out;
    }
    let (a, b, c) = matrices(law);
    let x = match a.clone().lu().solve(&(-error_rad * &b)) {
        Some(x) => x,
        None => {
            // e = 0 at an integrating law's rest: x spans M's null space.
            let svd = a.svd(false, true);
            let v_t = svd.v_t.expect("asked for V^T");
            let (k, _) = svd.singular_values.argmin();
            let null = v_t.row(k).transpose();
            let through = c.dot(&null);
            null * (current_a / through)
        }
    };
    out[..n].copy_from_slice(x.as_slice());
    out
}

/// θ_eq of a law with static gain `gain` (see the module docs): scanned
/// outward from 0 in the direction its current holds the load, then
/// bisected.
fn steady_error(
    model: &Model,
    gain: f64,
    load: &impl Fn(f64) -> f64,
) -> Result<(f64, f64), EquilibriumError> {
    let controller = model.controller();
    let current = |theta: f64| controller.saturate(gain * -theta);
    let imbalance = |theta: f64| held_torque_n_m(model, current(theta)) - load(theta);
    let at_zero = imbalance(0.0);
    if at_zero == 0.0 {
        return Ok((0.0, 0.0));
    }
    // The current must take the load's sign (−at_zero's), so θ = −i/C(0) has
    // at_zero's sign times the gain's.
    let direction = at_zero.signum() * gain.signum();
    let step = std::f64::consts::PI / SCAN_POINTS as f64;
    let mut inner = 0.0;
    for k in 1..=SCAN_POINTS {
        let outer = direction * step * k as f64;
        if imbalance(outer).signum() != at_zero.signum() {
            let same = |theta: f64| imbalance(theta).signum() == at_zero.signum();
            // The bisection takes its bracket in either order.
            let edge = bisect(same, inner, outer, Tolerance::Absolute(1e-14), 200).value;
            let i = current(edge);
            // A rest at the current limit is the load's balance against
            // the limit's torque, not regulation: the loop has lost it.
            if let Some(limit) = controller.current_limit_a {
                if i.abs() >= limit {
                    return Err(EquilibriumError::CannotHold {
                        load_n_m: load(edge),
                        position_rad: edge,
                        largest_n_m: held_torque_n_m(model, limit).abs(),
                        limited_by: "the current limit",
                    });
                }
            }
            return Ok((edge, i));
        }
        inner = outer;
    }
    let end = direction * std::f64::consts::PI;
    let (largest_a, limited_by) = match controller.current_limit_a {
        Some(limit) => (
            limit.min(gain.abs() * std::f64::consts::PI),
            "the current limit, or the error at |θ| = π",
        ),
        None => (
            gain.abs() * std::f64::consts::PI,
            "the current at an error of π rad",
        ),
    };
    Err(EquilibriumError::CannotHold {
        load_n_m: load(end),
        position_rad: end,
        largest_n_m: held_torque_n_m(model, largest_a),
        limited_by,
    })
}

/// The largest gravity moment m·g·l_c (N·m) the loop holds at rest: the
/// moment whose rest needs the current limit I exactly. There the clutches
/// hold T(I) (k_T·I for the linear yield law) and the rest is at
/// θ* = −I/C(0) for a law with a finite static gain (θ* = 0 with an
/// integrator), so
///
/// ```text
/// m* = (T(I) − τ_wall(θ*)) / sin(θ* + θ_0)
/// ```
///
/// (with the current's sign, the load's at θ = 0). Below m* the rest needs
/// less than the limit wherever the load's torque falls as the arm droops
/// (gravity within a quarter turn of the horizontal). `None` without
/// gravity, or when no moment brings the rest to the limit: a law with a
/// finite static gain and no limit droops until gravity's lever shortens
/// (any moment is held), as it does when θ* lies past the hanging arm. An
/// integrating law without a limit is bounded by the yield stress's
/// saturation (the current [`equilibrium`] searches up to).
pub fn largest_gravity_moment_n_m(model: &Model) -> Option<f64> {
    let load = &model.plant().load;
    let gravity = load.gravity?;
    let at_zero = load.torque_n_m(0.0, 0.0);
    if at_zero == 0.0 {
        return None;
    }
    let direction = at_zero.signum();
    let limit = model.controller().current_limit_a;
    let current_a = direction * limit.unwrap_or(UNLIMITED_A);
    let position_rad = match static_gain(&model.controller().linear()) {
        Some(gain) if gain != 0.0 && limit.is_some() => -current_a / gain,
        Some(_) => return None,
        None => 0.0,
    };
    let held = held_torque_n_m(model, current_a)
        - load.wall.map_or(0.0, |w| w.torque_n_m(position_rad, 0.0));
    let lever = (position_rad + gravity.offset_rad).sin();
    let moment = held / lever;
    (lever * direction > 0.0 && moment > 0.0).then_some(moment)
}

/// The current that holds `torque` at rest (an integrating law), within
/// the current limit.
fn holding_current(model: &Model, torque: f64) -> Result<f64, EquilibriumError> {
    if torque == 0.0 {
        return Ok(0.0);
    }
    let sign = torque.signum();
    let (largest_a, limited_by) = match model.controller().current_limit_a {
        Some(limit) => (limit, "the current limit"),
        None => (UNLIMITED_A, "the yield stress's saturation"),
    };
    let largest_n_m = held_torque_n_m(model, sign * largest_a);
    if largest_n_m.abs() < torque.abs() {
        return Err(EquilibriumError::CannotHold {
            load_n_m: torque,
            position_rad: 0.0,
            largest_n_m: largest_n_m.abs(),
            limited_by,
        });
    }
    let below = |i: f64| held_torque_n_m(model, sign * i).abs() < torque.abs();
    let i = bisect(below, 0.0, largest_a, Tolerance::Relative(1e-15), 400).value;
    Ok(sign * i)
}

/// The current the loop settles to while the link is held still at
/// error e = θ_ref − θ ≠ 0 (a stick, model.md §13): C(0)·e within the
/// limit for a law with a static gain; an integrating law winds up to the
/// limit, or without bound (`None`) when there is none.
pub fn held_still_current_a(model: &Model, error_rad: f64) -> Option<f64> {
    let controller = model.controller();
    match static_gain(&controller.linear()) {
        Some(gain) => Some(controller.saturate(gain * error_rad)),
        None => controller
            .current_limit_a
            .map(|limit| limit.copysign(error_rad)),
    }
}
