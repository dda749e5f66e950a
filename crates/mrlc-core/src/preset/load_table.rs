//! The preset's `[load]` table (model.md §13): gravity, Coulomb friction
//! with stiction, and a one-sided wall, every key optional, the table
//! absent by default (the unloaded link of §4).
//!
//! ```toml
//! [load]
//! gravity_moment_n_m = 0.5            # m·g·l_c ≥ 0
//! gravity_offset_rad = 1.5707963      # θ_0 (absent: π/2, a horizontal arm at θ = 0)
//! wall_position_rad = 0.8             # θ_w: the link presses into it beyond
//! wall_stiffness_n_m_per_rad = 200.0  # k_w > 0 (needed with a wall)
//! wall_damping_n_m_s_per_rad = 1.0    # b_w ≥ 0 (absent: 0)
//! coulomb_friction_n_m = 0.03         # F_c ≥ 0
//! stiction_n_m = 0.05                 # F_s ≥ F_c (absent: F_c)
//! stribeck_velocity_rad_s = 0.01      # v_s > 0 (absent: F_c as soon as it slides)
//! ```

use crate::model::load::{Friction, Gravity, Load, Wall};
use crate::validate::{check, non_negative, positive, OutOfRange};
use serde::{Deserialize, Serialize};

/// The `[load]` table as written (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadTable {
    /// m·g·l_c, N·m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gravity_moment_n_m: Option<f64>,
    /// θ_0, rad.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gravity_offset_rad: Option<f64>,
    /// θ_w, rad.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wall_position_rad: Option<f64>,
    /// k_w, N·m/rad.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wall_stiffness_n_m_per_rad: Option<f64>,
    /// b_w, N·m·s/rad.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wall_damping_n_m_s_per_rad: Option<f64>,
    /// F_c, N·m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub coulomb_friction_n_m: Option<f64>,
    /// F_s, N·m.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stiction_n_m: Option<f64>,
    /// v_s, rad/s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stribeck_velocity_rad_s: Option<f64>,
}

/// θ_0 without one: a horizontal arm at θ = 0 (the largest gravity torque).
pub const DEFAULT_GRAVITY_OFFSET_RAD: f64 = std::f64::consts::FRAC_PI_2;

/// The largest gravity moment accepted, N·m (a bound against overflow; far
/// beyond any clutch's torque).
const MAX_MOMENT_N_M: f64 = 1e6;

impl LoadTable {
    /// Whether the table declares nothing (for serialisation).
    pub fn is_empty(&self) -> bool {
        *self == LoadTable::default()
    }

    /// The model's loads, validated: each value names its key when refused.
    pub fn load(&self) -> Result<Load, OutOfRange> {
        Ok(Load {
            gravity: self.gravity()?,
            wall: self.wall()?,
            friction: self.friction()?,
        })
    }

    fn friction(&self) -> Result<Option<Friction>, OutOfRange> {
        let Some(coulomb) = self.coulomb_friction_n_m else {
            for (key, value) in [
                ("load.stiction_n_m", self.stiction_n_m),
                ("load.stribeck_velocity_rad_s", self.stribeck_velocity_rad_s),
            ] {
                if let Some(v) = value {
                    return Err(needs(key, v, "load.coulomb_friction_n_m"));
                }
            }
            return Ok(None);
        };
        let coulomb = non_negative("load.coulomb_friction_n_m", coulomb, "N·m")?;
        check(
            "load.coulomb_friction_n_m",
            coulomb,
            coulomb <= MAX_MOMENT_N_M,
            format!("<= {MAX_MOMENT_N_M} N·m"),
        )?;
        let stiction = self.stiction_n_m.unwrap_or(coulomb);
        check(
            "load.stiction_n_m",
            stiction,
            stiction >= coulomb && stiction <= MAX_MOMENT_N_M,
            format!(">= load.coulomb_friction_n_m ({coulomb} N·m) and <= {MAX_MOMENT_N_M} N·m"),
        )?;
        let stribeck = match self.stribeck_velocity_rad_s {
            Some(v) => Some(positive("load.stribeck_velocity_rad_s", v, "rad/s")?),
            None => None,
        };
        Ok(Some(Friction {
            coulomb_n_m: coulomb,
            stiction_n_m: stiction,
            stribeck_velocity_rad_s: stribeck,
        }))
    }

    fn gravity(&self) -> Result<Option<Gravity>, OutOfRange> {
        let Some(moment) = self.gravity_moment_n_m else {
            if let Some(offset) = self.gravity_offset_rad {
                return Err(needs(
                    "load.gravity_offset_rad",
                    offset,
                    "load.gravity_moment_n_m",
                ));
            }
            return Ok(None);
        };
        let moment = non_negative("load.gravity_moment_n_m", moment, "N·m")?;
        check(
            "load.gravity_moment_n_m",
            moment,
            moment <= MAX_MOMENT_N_M,
            format!("<= {MAX_MOMENT_N_M} N·m"),
        )?;
        let offset = self
            .gravity_offset_rad
            .unwrap_or(DEFAULT_GRAVITY_OFFSET_RAD);
        check(
            "load.gravity_offset_rad",
            offset,
            offset.is_finite(),
            "finite, rad",
        )?;
        Ok(Some(Gravity {
            moment_n_m: moment,
            offset_rad: offset,
        }))
    }

    fn wall(&self) -> Result<Option<Wall>, OutOfRange> {
        let Some(position) = self.wall_position_rad else {
            for (key, value) in [
                (
                    "load.wall_stiffness_n_m_per_rad",
                    self.wall_stiffness_n_m_per_rad,
                ),
                (
                    "load.wall_damping_n_m_s_per_rad",
                    self.wall_damping_n_m_s_per_rad,
                ),
            ] {
                if let Some(v) = value {
                    return Err(needs(key, v, "load.wall_position_rad"));
                }
            }
            return Ok(None);
        };
        check(
            "load.wall_position_rad",
            position,
            position.is_finite(),
            "finite, rad",
        )?;
        let stiffness = self.wall_stiffness_n_m_per_rad.ok_or_else(|| {
            needs(
                "load.wall_position_rad",
                position,
                "load.wall_stiffness_n_m_per_rad",
            )
        })?;
        let stiffness = positive("load.wall_stiffness_n_m_per_rad", stiffness, "N·m/rad")?;
        let damping = non_negative(
            "load.wall_damping_n_m_s_per_rad",
            self.wall_damping_n_m_s_per_rad.unwrap_or(0.0),
            "N·m·s/rad",
        )?;
        Ok(Some(Wall {
            position_rad: position,
            stiffness_n_m_per_rad: stiffness,
            damping_n_m_s_per_rad: damping,
        }))
    }
}

/// `key` = `value` given without `other`, which it needs.
fn needs(key: &str, value: f64, other: &str) -> OutOfRange {
    OutOfRange {
        field: key.to_string(),
        value,
        allowed: format!("only with {other} set"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_empty_table_is_no_load() {
        assert!(LoadTable::default().load().unwrap().is_none());
    }

    #[test]
    fn each_bad_value_is_refused_by_its_key() {
        let refused = |t: LoadTable| t.load().unwrap_err().field;
        let gravity = |moment: f64| LoadTable {
            gravity_moment_n_m: Some(moment),
            ..LoadTable::default()
        };
        assert_eq!(refused(gravity(-0.1)), "load.gravity_moment_n_m");
        assert_eq!(refused(gravity(f64::NAN)), "load.gravity_moment_n_m");
        assert_eq!(refused(gravity(f64::INFINITY)), "load.gravity_moment_n_m");
        let offset_alone = LoadTable {
            gravity_offset_rad: Some(0.3),
            ..LoadTable::default()
        };
        assert_eq!(refused(offset_alone), "load.gravity_offset_rad");
        let wall = |stiffness: Option<f64>, damping: Option<f64>| LoadTable {
            wall_position_rad: Some(0.5),
            wall_stiffness_n_m_per_rad: stiffness,
            wall_damping_n_m_s_per_rad: damping,
            ..LoadTable::default()
        };
        assert_eq!(
            refused(wall(Some(f64::NAN), None)),
            "load.wall_stiffness_n_m_per_rad"
        );
        assert_eq!(
            refused(wall(Some(0.0), None)),
            "load.wall_stiffness_n_m_per_rad"
        );
        assert_eq!(refused(wall(None, None)), "load.wall_position_rad");
        assert_eq!(
            refused(wall(Some(100.0), Some(-1.0))),
            "load.wall_damping_n_m_s_per_rad"
        );
        let stiffness_alone = LoadTable {
            wall_stiffness_n_m_per_rad: Some(100.0),
            ..LoadTable::default()
        };
        assert_eq!(refused(stiffness_alone), "load.wall_stiffness_n_m_per_rad");
    }

    #[test]
    fn each_bad_friction_value_is_refused_by_its_key() {
        let refused = |t: LoadTable| t.load().unwrap_err().field;
        let friction = |coulomb: f64, stiction: Option<f64>, stribeck: Option<f64>| LoadTable {
            coulomb_friction_n_m: Some(coulomb),
            stiction_n_m: stiction,
            stribeck_velocity_rad_s: stribeck,
            ..LoadTable::default()
        };
        assert_eq!(
            refused(friction(-0.01, None, None)),
            "load.coulomb_friction_n_m"
        );
        assert_eq!(
            refused(friction(f64::NAN, None, None)),
            "load.coulomb_friction_n_m"
        );
        // Stiction below Coulomb friction, or negative, or NaN.
        assert_eq!(
            refused(friction(0.05, Some(0.03), None)),
            "load.stiction_n_m"
        );
        assert_eq!(
            refused(friction(0.0, Some(-0.1), None)),
            "load.stiction_n_m"
        );
        assert_eq!(
            refused(friction(0.0, Some(f64::NAN), None)),
            "load.stiction_n_m"
        );
        assert_eq!(
            refused(friction(0.03, Some(0.05), Some(0.0))),
            "load.stribeck_velocity_rad_s"
        );
        assert_eq!(
            refused(friction(0.03, Some(0.05), Some(-1.0))),
            "load.stribeck_velocity_rad_s"
        );
        let stiction_alone = LoadTable {
            stiction_n_m: Some(0.05),
            ..LoadTable::default()
        };
        assert_eq!(refused(stiction_alone), "load.stiction_n_m");
        let f = friction(0.03, None, None).load().unwrap().friction.unwrap();
        assert_eq!(f.stiction_n_m, 0.03);
    }

    #[test]
    fn gravity_defaults_to_a_horizontal_arm_at_zero() {
        let g = LoadTable {
            gravity_moment_n_m: Some(0.5),
            ..LoadTable::default()
        }
        .load()
        .unwrap()
        .gravity
        .unwrap();
        assert_eq!(g.torque_n_m(0.0), 0.5);
        assert!(g.stiffness_n_m_per_rad(0.0).abs() < 1e-16);
    }
}
