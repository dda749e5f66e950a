//! Claim 1 (Fig. 6): the torque–velocity curve of each clutch, with the
//! roll-off near the motor speed.

use super::claim::{Claim, Statement, Verdict};
use super::context::Context;
use serde::Serialize;

/// Fields at which the curves are drawn, A/m: the range the paper preset's
/// limit cycles visit (≈ 0.5–1.2 A of current, c/λ ≈ 4 550 A/m per A).
pub const FIELDS_A_M: [f64; 3] = [2_000.0, 5_000.0, 10_000.0];
/// Velocities of each curve, over ±1.4 θ̇_m.
const VELOCITIES: usize = 801;
/// Points of the pre-yield stretch checked for a monotone fall.
const ROLL_OFF_POINTS: usize = 200;

const STATEMENT: Statement = Statement {
    number: 1,
    title: "Fig. 6: torque–velocity curve of each clutch, with roll-off near θ̇_m",
    paper: "\"a roll-off phenomenon occurs in the operation of the actuator for |θ̇_ri| < θ̇_y, when the output \
            torque of the actuator decreases in absolute value\" so that \"|θ̇_l| ≤ θ̇_m\" (Sec. II-B, Fig. 6).",
    errata: &["E2 (the fluid's viscous torque, neglected in the paper's figure, is kept here)"],
};

/// One velocity of one field's curves (a row of `fig06_torque_velocity.csv`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TorqueRow {
    /// The link velocity, rad/s.
    pub velocity_rad_s: f64,
    /// The powered clutch's field, A/m.
    pub field_a_m: f64,
    /// Clutch 1 alone powered at the field (the other unpowered), N·m.
    pub torque1_n_m: f64,
    /// Clutch 2 alone powered at the field, N·m.
    pub torque2_n_m: f64,
    /// The pair with clutch 1 powered, N·m.
    pub pair_torque_n_m: f64,
}

/// The pair's torque with no field at one velocity.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct NoFieldRow {
    /// The link velocity, rad/s.
    pub velocity_rad_s: f64,
    /// T1 + T2 with H1 = H2 = 0, N·m.
    pub torque_n_m: f64,
}

/// One field's roll-off: where it starts and whether it reaches zero.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RollOff {
    /// The field, A/m.
    pub field_a_m: f64,
    /// θ̇_y, the slip below which the driving clutch is pre-yield, rad/s.
    pub yield_slip_rad_s: f64,
    /// T1 at θ̇_l = 0, N·m.
    pub torque_at_rest_n_m: f64,
    /// θ̇_m − θ̇_y, where the roll-off starts, rad/s.
    pub roll_off_start_rad_s: f64,
    /// T1 at θ̇_l = θ̇_m, N·m (the paper: 0).
    pub torque_at_motor_speed_n_m: f64,
    /// Falls monotonically to exactly zero at θ̇_m, from a positive torque at rest.
    pub rolls_off: bool,
}

/// The torque–velocity curves and each field's roll-off.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TorqueVelocity {
    /// θ̇_m, rad/s.
    pub motor_speed_rad_s: f64,
    /// Every field's curves, field by field ([`FIELDS_A_M`]).
    pub rows: Vec<TorqueRow>,
    /// The pair's torque with no field.
    pub no_field: Vec<NoFieldRow>,
    /// The pair's damping with no field, −2G²℘2, N·m·s (negative).
    pub no_field_damping_n_m_s: f64,
    /// Each field's roll-off.
    pub roll_offs: Vec<RollOff>,
}

/// Holds when every field's driving torque rolls off to zero at θ̇_m.
pub fn claim(ctx: &Context) -> Claim<TorqueVelocity> {
    let data = compute(ctx);
    let verdict = Verdict::of(data.roll_offs.iter().all(|r| r.rolls_off));
    STATEMENT.judged(verdict, data)
}

fn compute(ctx: &Context) -> TorqueVelocity {
    let actuator = &ctx.model.actuator();
    let motor = actuator.motor_speed_rad_s();
    let velocities: Vec<f64> = (0..VELOCITIES)
        .map(|k| -1.4 * motor + 2.8 * motor * k as f64 / (VELOCITIES - 1) as f64)
        .collect();
    let mut rows = Vec::new();
    for &h in &FIELDS_A_M {
        for &v in &velocities {
            let alone1 = actuator.torque(h, 0.0, v);
            let alone2 = actuator.torque(0.0, h, v);
            rows.push(TorqueRow {
                velocity_rad_s: v,
                field_a_m: h,
                torque1_n_m: alone1.clutch1_n_m,
                torque2_n_m: alone2.clutch2_n_m,
                pair_torque_n_m: alone1.total_n_m(),
            });
        }
    }
    let gear = actuator.gear_ratio();
    TorqueVelocity {
        motor_speed_rad_s: motor,
        rows,
        no_field: velocities
            .iter()
            .map(|&v| NoFieldRow {
                velocity_rad_s: v,
                torque_n_m: actuator.torque(0.0, 0.0, v).total_n_m(),
            })
            .collect(),
        no_field_damping_n_m_s: -2.0 * gear * gear * actuator.clutch().p2_n_m_s(),
        roll_offs: FIELDS_A_M.iter().map(|&h| roll_off(ctx, h)).collect(),
    }
}

fn roll_off(ctx: &Context, h: f64) -> RollOff {
    let actuator = &ctx.model.actuator();
    let motor = actuator.motor_speed_rad_s();
    let tau_y = actuator.clutch().fluid().yield_stress.yield_stress_pa(h);
    let yield_slip = actuator.clutch().yield_slip_rad_s(tau_y);
    let at_rest = actuator.torque(h, 0.0, 0.0).clutch1_n_m;
    let at_motor = actuator.torque(h, 0.0, motor).clutch1_n_m;
    // Roll-off: from θ̇_m − θ̇_y to θ̇_m the driving torque falls monotonically to zero.
    let start = motor - yield_slip;
    let falling: Vec<f64> = (0..=ROLL_OFF_POINTS)
        .map(|j| start + yield_slip * j as f64 / ROLL_OFF_POINTS as f64)
        .map(|v| actuator.torque(h, 0.0, v).clutch1_n_m)
        .collect();
    let monotone = falling.windows(2).all(|w| w[1] <= w[0]);
    RollOff {
        field_a_m: h,
        yield_slip_rad_s: yield_slip,
        torque_at_rest_n_m: at_rest,
        roll_off_start_rad_s: start,
        torque_at_motor_speed_n_m: at_motor,
        rolls_off: monotone && at_motor == 0.0 && at_rest > 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::preset::Preset;

    #[test]
    fn the_driving_torque_rolls_off_to_zero_at_the_motor_speed() {
        let ctx = Context::new(&Preset::paper()).unwrap();
        let c = claim(&ctx);
        let d = &c.findings;
        assert_eq!(d.rows.len(), FIELDS_A_M.len() * VELOCITIES);
        // The paper (Sec. II-B): |θ̇_l| ≤ θ̇_m, the torque vanishes at θ̇_m.
        for r in &d.roll_offs {
            assert_eq!(r.torque_at_motor_speed_n_m, 0.0);
            assert!(r.torque_at_rest_n_m > 0.0 && r.rolls_off);
        }
        assert_eq!(c.verdict, Verdict::Holds);
        // With no field the pair is the damper −2℘2 (E2): the slope of the
        // no-field curve near rest.
        let near = d.no_field.iter().find(|r| r.velocity_rad_s > 0.0).unwrap();
        let slope = near.torque_n_m / near.velocity_rad_s;
        assert!(
            (slope / d.no_field_damping_n_m_s - 1.0).abs() < 1e-9,
            "{slope}"
        );
    }
}
