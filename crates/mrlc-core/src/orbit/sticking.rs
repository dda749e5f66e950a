//! The exact periodic orbit of a loop whose link sticks and slips (model.md
//! §13): a friction cycle ("hunting") as a fixed point of its stick map.
//!
//! The shooting of [`super::shooting`] integrates variational equations
//! along a smooth flow; a sticking link's flow switches modes at events, so
//! its orbits are found on another section instead: the instant the link
//! sticks after sliding in the positive direction. There θ̇ = 0, and the
//! state is z = (θ, H1, H2, x_c…). The stick map P takes z to the state at
//! the next such stick, by the event-driven simulation ([`crate::simulate`],
//! every stick and slip located to the integrator's tolerance); a cycle is
//! a fixed point P(z) = z, found by Newton's method on P(z) − z with a
//! forward-difference Jacobian (each column one simulation of a period).
//! The eigenvalues of DP at the fixed point are the cycle's multipliers
//! (one per component of z, none of them the trivial 1 a section through a
//! smooth flow removes: the section is an event, not a hyperplane); inside
//! the unit circle, the cycle attracts.

use super::floquet::{eigenvalues, Multiplier};
use super::{check, state_scale, OrbitError};
use crate::model::controller::{ControllerState, MAX_CONTROLLER_STATES};
use crate::model::{Model, State};
use crate::simulate::{
    simulate, Scenario, Simulation, SimulationError, SimulationOptions, StuckInterval,
};
use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};

/// How the stick map's fixed point is sought.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StickingOptions {
    /// The simulation's relative tolerance. Default 1e-10.
    pub rtol: f64,
    /// The warm-up run whose last stick starts Newton, s. Default 400.
    pub warmup_s: f64,
    /// Where the warm-up starts: θ, θ̇, H1, H2 (rad, rad/s, A/m, A/m).
    /// Default the simulator's (0.5 rad, at rest, no field).
    pub warmup_initial_state: State,
    /// The controller's states there. Default zero.
    pub warmup_controller_state: ControllerState,
    /// |P(z) − z| in scaled units (1 rad, the field of 1 A) that counts as
    /// a fixed point. Default 1e-8.
    pub tolerance: f64,
    /// Newton iterations at most. Default 12.
    pub max_iterations: usize,
}

impl Default for StickingOptions {
    fn default() -> Self {
        StickingOptions {
            rtol: 1e-10,
            warmup_s: 400.0,
            warmup_initial_state: Scenario::default().initial_state,
            warmup_controller_state: [0.0; MAX_CONTROLLER_STATES],
            tolerance: 1e-8,
            max_iterations: 12,
        }
    }
}

/// A friction cycle: the fixed point of the stick map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StickingOrbit {
    /// The period, s.
    pub period_s: f64,
    /// Half the distance between the highest and the lowest stick, rad.
    pub amplitude_rad: f64,
    /// θ of the stick after the positive slide (the fixed point), rad.
    pub upper_stick_rad: f64,
    /// θ of the lowest stick of the period, rad.
    pub lower_stick_rad: f64,
    /// Sticks per period.
    pub sticks_per_period: usize,
    /// The fraction of the period the link stands stuck.
    pub stuck_fraction: f64,
    /// H1 and H2 at the fixed point, A/m.
    pub fields_a_m: [f64; 2],
    /// The controller's states at the fixed point.
    pub controller_state: Vec<f64>,
    /// The eigenvalues of DP at the fixed point.
    pub multipliers: Vec<Multiplier>,
    /// All multipliers inside the unit circle.
    pub stable: bool,
    /// |P(z) − z| at the fixed point, scaled units.
    pub residual: f64,
    /// Newton iterations taken.
    pub iterations: usize,
}

/// The stick map from z: where and when the link next sticks after a
/// positive slide, and the sticks on the way.
struct Return {
    z: DVector<f64>,
    period_s: f64,
    sticks: Vec<StuckInterval>,
}

/// The friction cycle of `model` (see the module docs).
pub fn find_sticking_orbit(
    model: &Model,
    options: &StickingOptions,
) -> Result<StickingOrbit, OrbitError> {
    check(
        "rtol",
        options.rtol,
        options.rtol > 0.0 && options.rtol < 1e-3,
        "in (0, 1e-3)",
    )?;
    check(
        "warmup_s",
        options.warmup_s,
        options.warmup_s > 0.0 && options.warmup_s <= 1e6,
        "in (0, 1e6] s",
    )?;
    if model.plant().load.friction.is_none() || model.clock().sample_period_s().is_some() {
        return Err(OrbitError::NoSticking {
            reason: "the stick map needs a continuous loop whose link has friction (load.coulomb_friction_n_m)".into(),
        });
    }
    let (mut z, period_guess_s) = warm_up(model, options)?;
    let scale = section_scale(model);
    let horizon_s = 4.0 * period_guess_s;
    for iteration in 0..options.max_iterations {
        let at = stick_map(model, options, &z, horizon_s)?;
        let residual = &at.z - &z;
        let size = scaled_norm(&residual, &scale);
        let jacobian = map_jacobian(model, options, (&z, &at.z), &scale, horizon_s)?;
        if size <= options.tolerance {
            return Ok(orbit(&z, at, &jacobian, (size, iteration)));
        }
        let step = (DMatrix::identity(z.len(), z.len()) - &jacobian)
            .lu()
            .solve(&residual)
            .ok_or(OrbitError::SingularJacobian { iteration })?;
        z += step;
    }
    Err(OrbitError::NoSticking {
        reason: format!(
            "Newton on the stick map did not converge in {} iterations",
            options.max_iterations
        ),
    })
}

/// The last positive stick of a warm-up run, and the period between its
/// last two.
fn warm_up(model: &Model, options: &StickingOptions) -> Result<(DVector<f64>, f64), OrbitError> {
    let scenario = Scenario {
        initial_state: options.warmup_initial_state,
        controller_state: options.warmup_controller_state,
        end_s: options.warmup_s,
        ..Scenario::default()
    };
    let sim = run_past_sticks(model, scenario, options, |sim| {
        upper_sticks(sim).count() >= 2
    })?;
    let upper: Vec<&StuckInterval> = upper_sticks(&sim).collect();
    let [.., before, last] = upper[..] else {
        stays_stuck(&sim)?;
        return Err(OrbitError::NoSticking {
            reason: format!(
                "the warm-up ({:.0} s) sticks after a positive slide fewer than twice ({} sticks in all, {} turning points){}",
                sim.final_time_s,
                sim.stuck.len(),
                sim.extrema.len(),
                end_of_run(&sim).unwrap_or_else(|| "; it may need a longer warm-up".into())
            ),
        });
    };
    Ok((section_point(model, last), last.start_s - before.start_s))
}

/// The sticks that end a positive slide.
fn upper_sticks(sim: &Simulation) -> impl Iterator<Item = &StuckInterval> {
    sim.stuck.iter().filter(|s| s.from_direction > 0)
}

/// The longest a stick map's run is followed through a long stick, s.
const LONGEST_RUN_S: f64 = 1e6;

/// A run of `scenario` that, while it has not `found` what it looks for
/// and ends stuck in a stick that would slip later (an integrator winding
/// up on a small error), is run again four times longer, up to
/// [`LONGEST_RUN_S`]: a slow integrator's stick may outlast any fixed
/// horizon, and it is the stick's slip that decides the next stick.
fn run_past_sticks(
    model: &Model,
    mut scenario: Scenario,
    options: &StickingOptions,
    found: impl Fn(&Simulation) -> bool,
) -> Result<Simulation, OrbitError> {
    loop {
        let sim = run(model, &scenario, options)?;
        let stuck_to_slip = sim.stuck.last().is_some_and(|s| s.until_end && !s.holds);
        if found(&sim) || !stuck_to_slip || scenario.end_s >= LONGEST_RUN_S {
            return Ok(sim);
        }
        scenario.end_s = (4.0 * scenario.end_s).min(LONGEST_RUN_S);
    }
}

/// A run that found nothing and ends in a stick that lasts the longest run
/// the stick map follows: the link stays where it stuck.
fn stays_stuck(sim: &Simulation) -> Result<(), OrbitError> {
    match sim.stuck.last() {
        Some(last) if last.until_end && (last.holds || sim.final_time_s >= LONGEST_RUN_S) => {
            Err(OrbitError::StaysStuck {
                position_rad: last.position_rad,
                error_rad: sim.final_reference_rad - last.position_rad,
                since_s: last.start_s,
                until_s: sim.final_time_s,
                for_good: last.holds,
            })
        }
        _ => Ok(()),
    }
}

/// How a run that found nothing ended, when it ended in a stick that would
/// slip later ([`stays_stuck`] has taken one that holds or lasts).
fn end_of_run(sim: &Simulation) -> Option<String> {
    let last = sim.stuck.last().filter(|s| s.until_end)?;
    Some(format!(
        "; stuck at θ = {:.6e} rad from t = {:.3} s to the run's end at {:.0} s, and it would slip later",
        last.position_rad, last.start_s, sim.final_time_s
    ))
}

/// z of a stick: (θ, H1, H2, x_c…).
fn section_point(model: &Model, stick: &StuckInterval) -> DVector<f64> {
    let states = model.controller().states();
    let mut z = vec![stick.position_rad, stick.field1_a_m, stick.field2_a_m];
    z.extend_from_slice(&stick.controller_state[..states]);
    DVector::from_vec(z)
}

/// The weight of each component of z (the shooting's, without θ̇).
fn section_scale(model: &Model) -> Vec<f64> {
    let mut scale = state_scale(model);
    scale.remove(1);
    scale
}

fn scaled_norm(v: &DVector<f64>, scale: &[f64]) -> f64 {
    v.iter()
        .zip(scale)
        .map(|(x, s)| (x / s).abs())
        .fold(0.0, f64::max)
}

/// A run of the stick map's, its failure as the orbit's.
fn run(
    model: &Model,
    scenario: &Scenario,
    options: &StickingOptions,
) -> Result<Simulation, OrbitError> {
    simulate(model, scenario, &simulation_options(options), |_| {}).map_err(|e| match e {
        SimulationError::OutOfRange(o) => OrbitError::OutOfRange(o),
        SimulationError::Integration(i) => OrbitError::Integration(i),
        e @ SimulationError::Chattering { .. } => OrbitError::NoSticking {
            reason: e.to_string(),
        },
    })
}

fn simulation_options(options: &StickingOptions) -> SimulationOptions {
    SimulationOptions {
        rtol: options.rtol,
        atol: options.rtol * 1e-2,
        ..SimulationOptions::default()
    }
}

/// P(z): the state at the first stick after a positive slide, from the
/// link stuck at z.
fn stick_map(
    model: &Model,
    options: &StickingOptions,
    z: &DVector<f64>,
    horizon_s: f64,
) -> Result<Return, OrbitError> {
    let mut controller_state = [0.0; MAX_CONTROLLER_STATES];
    controller_state[..z.len() - 3].copy_from_slice(&z.as_slice()[3..]);
    let scenario = Scenario {
        initial_state: [z[0], 0.0, z[1], z[2]],
        start_s: 0.0,
        end_s: horizon_s,
        controller_state,
        ..Scenario::default()
    };
    let sim = run_past_sticks(model, scenario, options, |sim| {
        upper_sticks(sim).next().is_some()
    })?;
    let next = sim.stuck.iter().position(|s| s.from_direction > 0);
    let Some(next) = next else {
        stays_stuck(&sim)?;
        return Err(OrbitError::NoSticking {
            reason: format!(
                "stuck at θ = {:.6} rad, the link did not stick again after a positive slide within {:.3} s{}",
                z[0],
                sim.final_time_s,
                end_of_run(&sim).unwrap_or_default()
            ),
        });
    };
    let stick = sim.stuck[next];
    Ok(Return {
        z: section_point(model, &stick),
        period_s: stick.start_s,
        sticks: sim.stuck[..next].to_vec(),
    })
}

/// DP at z by forward differences (P(z) given), one step of 1e-6 scaled
/// units per component.
fn map_jacobian(
    model: &Model,
    options: &StickingOptions,
    (z, p): (&DVector<f64>, &DVector<f64>),
    scale: &[f64],
    horizon_s: f64,
) -> Result<DMatrix<f64>, OrbitError> {
    let n = z.len();
    let mut jacobian = DMatrix::zeros(n, n);
    for k in 0..n {
        let h = 1e-6 * scale[k];
        let mut probe = z.clone();
        probe[k] += h;
        let moved = stick_map(model, options, &probe, horizon_s)?.z;
        jacobian.set_column(k, &((moved - p) / h));
    }
    Ok(jacobian)
}

/// The orbit at the fixed point z.
fn orbit(
    z: &DVector<f64>,
    at: Return,
    jacobian: &DMatrix<f64>,
    (residual, iterations): (f64, usize),
) -> StickingOrbit {
    let multipliers = eigenvalues(jacobian).unwrap_or_default();
    let stable = !multipliers.is_empty() && multipliers.iter().all(|m| m.modulus() < 1.0);
    let lower = at
        .sticks
        .iter()
        .map(|s| s.position_rad)
        .fold(z[0], f64::min);
    let stuck_s: f64 = at.sticks.iter().map(StuckInterval::duration_s).sum();
    StickingOrbit {
        period_s: at.period_s,
        amplitude_rad: 0.5 * (z[0] - lower),
        upper_stick_rad: z[0],
        lower_stick_rad: lower,
        sticks_per_period: at.sticks.len(),
        stuck_fraction: stuck_s / at.period_s,
        fields_a_m: [z[1], z[2]],
        controller_state: z.as_slice()[3..].to_vec(),
        multipliers,
        stable,
        residual,
        iterations,
    }
}
