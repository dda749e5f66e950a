//! The rest the linear model is taken about (model.md §13): the origin
//! without a load; under one, the free loop's loaded rest
//! ([`crate::model::equilibrium`]).
//!
//! At a rest with current i_eq ≠ 0 only the powered clutch holds a field,
//! H_eq = c·|i_eq|/λ, and the switch S and |i| are smooth nearby, so small
//! motions see
//!
//! ```text
//! torque slope  k_T = G·℘1·τ_y'(H_eq)·c/λ        (the old k_T at i_eq = 0)
//! damping       b_lin = b + 2G²℘2 (fluid) or b, plus the wall's b_w in contact
//! stiffness     k_load = dτ_load/dθ at θ_eq = m·g·l_c·cos(θ_eq + θ_0) (+ k_w in contact)
//! ```
//!
//! and the link's response to torque is 1/(J s² + b_lin s + k_load). What
//! this does not cover is refused ([`RestError`]): a load the actuator
//! cannot hold, a powered clutch partly pre-yield at rest (its torque is
//! not ℘1·τ_y + ℘2·slip there), a rest on the wall's edge. The linearisation
//! holds for small motion about the rest: a cycle whose current swings past
//! zero switches clutches and is outside its ground.

use crate::model::equilibrium::{equilibrium, largest_gravity_moment_n_m, EquilibriumError};
use crate::model::Model;
use serde::{Deserialize, Serialize};

/// The rest a linear model is taken about. All zeros (the default): the
/// origin of the unloaded loop.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Rest {
    /// θ_eq, rad.
    pub position_rad: f64,
    /// i_eq, A: the current that holds the load there.
    pub current_a: f64,
    /// H_eq = c·|i_eq|/λ, the powered clutch's field, A/m.
    pub field_a_m: f64,
    /// The load's torque there, N·m (the clutches hold the same).
    pub load_torque_n_m: f64,
    /// k_load = dτ_load/dθ there, N·m/rad.
    pub load_stiffness_n_m_per_rad: f64,
    /// dτ_load/dθ̇ there (the wall's damping in contact), N·m·s/rad.
    pub load_damping_n_m_s_per_rad: f64,
}

/// Why the loop cannot be linearised about its loaded rest.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RestError {
    /// The load is more than the actuator holds at rest.
    #[error("{key} = {value} {unit} is more than the actuator holds at rest{}", largest_text(.largest, *.held_torque_n_m, .limited_by, .unit))]
    CannotHold {
        /// The preset key of the load refused: `load.gravity_moment_n_m`,
        /// or `load.wall_position_rad` for a wall alone.
        key: &'static str,
        /// Its unit.
        unit: &'static str,
        /// Its value.
        value: f64,
        /// The largest value of the key the actuator holds at rest
        /// ([`largest_gravity_moment_n_m`]); `None` for a wall, or when no
        /// value brings the rest to the limit.
        largest: Option<f64>,
        /// The largest torque the clutches hold at rest, N·m.
        held_torque_n_m: f64,
        /// What limits it.
        limited_by: &'static str,
    },
    /// The powered clutch's disk is partly pre-yield at rest.
    #[error("at the loaded rest (θ = {position_rad:.6} rad, i = {current_a:.6} A) the powered clutch's yield slip θ̇_y = {yield_slip_rad_s:.4} rad/s reaches its slip θ̇_m = {slip_rad_s:.4} rad/s: part of its disk is pre-yield, and the linearisation about the loaded rest (model.md §13) assumes it post-yield")]
    PreYield {
        /// θ_eq, rad.
        position_rad: f64,
        /// i_eq, A.
        current_a: f64,
        /// θ̇_y at H_eq, rad/s.
        yield_slip_rad_s: f64,
        /// The powered clutch's slip at rest, rad/s.
        slip_rad_s: f64,
    },
    /// The rest is on the wall's edge, where the contact switches.
    #[error("the loop rests on the wall's edge (θ = θ_w = {position_rad} rad), where the one-sided contact has no linearisation")]
    OnTheWall {
        /// θ_eq = θ_w, rad.
        position_rad: f64,
    },
}

fn largest_text(largest: &Option<f64>, held: f64, limited_by: &str, unit: &str) -> String {
    match largest {
        Some(v) => format!(
            ": the largest it holds is {v:.6} {unit} (limited by {limited_by}, where the clutches hold {held:.6} N·m)"
        ),
        None => format!(" (the clutches hold at most {held:.6} N·m there, limited by {limited_by})"),
    }
}

impl Rest {
    /// Whether this is the unloaded origin (no load acts at rest).
    pub fn is_origin(&self) -> bool {
        *self == Rest::default()
    }

    /// The rest `model` is linearised about: the origin without a load,
    /// the loaded rest otherwise (see the module docs).
    pub fn of(model: &Model) -> Result<Self, RestError> {
        let load = &model.plant().load;
        if load.is_none() {
            return Ok(Rest::default());
        }
        let rest = equilibrium(model).map_err(|e| cannot_hold(model, e))?;
        let position_rad = rest.position_rad;
        if load.wall.is_some_and(|w| w.position_rad == position_rad) {
            return Err(RestError::OnTheWall { position_rad });
        }
        let field_a_m = rest.field1_a_m.max(rest.field2_a_m);
        let a = model.actuator();
        let yield_stress = a.clutch().fluid().yield_stress.yield_stress_pa(field_a_m);
        let yield_slip_rad_s = a.clutch().yield_slip_rad_s(yield_stress);
        let slip_rad_s = a.motor_speed_rad_s();
        if rest.current_a != 0.0 && yield_slip_rad_s >= slip_rad_s {
            return Err(RestError::PreYield {
                position_rad,
                current_a: rest.current_a,
                yield_slip_rad_s,
                slip_rad_s,
            });
        }
        Ok(Rest {
            position_rad,
            current_a: rest.current_a,
            field_a_m,
            load_torque_n_m: rest.load_torque_n_m,
            load_stiffness_n_m_per_rad: load.stiffness_n_m_per_rad(position_rad),
            load_damping_n_m_s_per_rad: load.damping_n_m_s_per_rad(position_rad),
        })
    }
}

/// The refusal of a load beyond the actuator, named by its preset key.
fn cannot_hold(model: &Model, error: EquilibriumError) -> RestError {
    let EquilibriumError::CannotHold {
        largest_n_m,
        limited_by,
        ..
    } = error;
    let load = &model.plant().load;
    let (key, unit, value, largest) = match (load.gravity, load.wall) {
        (Some(g), _) => (
            "load.gravity_moment_n_m",
            "N·m",
            g.moment_n_m,
            largest_gravity_moment_n_m(model),
        ),
        (None, Some(w)) => ("load.wall_position_rad", "rad", w.position_rad, None),
        (None, None) => unreachable!("a rest is searched only under a load"),
    };
    RestError::CannotHold {
        key,
        unit,
        value,
        largest,
        held_torque_n_m: largest_n_m,
        limited_by,
    }
}
