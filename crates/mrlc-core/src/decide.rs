//! A classification that decides: the classifier's verdict on a run,
//! confirmed or settled by the exact machinery where the run alone does not
//! decide (docs/simulation.md, "How a verdict is decided").
//!
//! [`crate::classify`] reads a run's turning points. Its verdict is final
//! when the run shows it directly: a cycle whose amplitude no longer changes,
//! a decay that is a pure exponential (the linear regime), a decay to rest,
//! a run past the position bound. Two kinds of verdict are not final:
//!
//! * **extrapolated** ones (Aitken's Δ², which assumes a geometric approach;
//!   with a saturating yield law the rate depends on the amplitude and a slow
//!   decay can be read as "approaching a cycle");
//! * **undetermined** ones (too few oscillations, exponential growth cut off
//!   by the end of the run, no consistent trend).
//!
//! For these [`decide`] shoots for a periodic orbit ([`crate::orbit`]): from
//! the run's end state, and, if the motion grows, from a large deflection
//! ([`crate::decide::rolling_start_rad`], from where the cycles
//! of this loop are reached in a few periods). A
//! converged orbit whose non-trivial Floquet multipliers lie inside the unit
//! circle is a `limit_cycle` with its exact amplitude and period. No orbit,
//! a decaying envelope and an origin that is stable by the exact linear
//! analysis is `converged`. A run with too few oscillations is continued
//! (up to [`DecideOptions::max_extension_factor`] times its length) and
//! classified again. kp = 0 has a verdict of its own, [`Class::Neutral`]:
//! without position feedback the link comes to rest wherever its motion
//! dies out. What none of this decides stays `undetermined`, with the reason.

use crate::classify::{
    classify_about, classify_clocked_about, Class, Classification, ClassifierOptions, Sampling,
};
use crate::linear::{Damping, LinearLoop, LinearModel};
use crate::model::controller::ControllerState;
use crate::model::equilibrium::equilibrium;
use crate::model::{Model, State};
use crate::orbit::sticking::{find_sticking_orbit, StickingOptions};
use crate::orbit::{find_orbit, OrbitError, PeriodicOrbit, ShootingOptions, Stability};
use crate::simulate::{simulate, Scenario, Simulation, SimulationOptions, Termination};
use serde::{Deserialize, Serialize};

/// How a verdict was reached.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, strum::IntoStaticStr)]
#[serde(rename_all = "snake_case")]
#[strum(serialize_all = "snake_case")]
pub enum DecidedBy {
    /// The run shows it (settled amplitude, pure exponential, rest, bound).
    Simulation,
    /// The run continued from its end until it showed it.
    Extension,
    /// An exact periodic orbit (shooting), or its absence together with the
    /// exact linear stability of the origin.
    Orbit,
    /// The loop's structure: kp = 0 has no position feedback.
    Structure,
    /// The exact linearisation of a sampled loop (which has no exact
    /// periodic orbits to shoot for).
    Linearisation,
    /// Nothing decided.
    Undecided,
}

impl DecidedBy {
    /// Every way, in the order summaries list them.
    pub const ALL: [DecidedBy; 6] = [
        DecidedBy::Simulation,
        DecidedBy::Extension,
        DecidedBy::Orbit,
        DecidedBy::Structure,
        DecidedBy::Linearisation,
        DecidedBy::Undecided,
    ];

    /// The serialised name.
    pub fn as_str(&self) -> &'static str {
        self.into()
    }

    /// The inverse of [`DecidedBy::as_str`].
    pub fn parse(text: &str) -> Option<DecidedBy> {
        DecidedBy::ALL.into_iter().find(|d| d.as_str() == text)
    }
}

/// How to decide.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct DecideOptions {
    /// Shooting settings of the confirming orbits (the warm-up start and
    /// length are set per attempt). Default: [`ShootingOptions::default`]
    /// with at most [`ORBIT_STEPS`] steps per integration, the work budget
    /// of one point's orbit search.
    pub shooting: ShootingOptions,
    /// A run with too few oscillations is continued up to this many times
    /// its length in all. Default 8.
    pub max_extension_factor: f64,
}

/// Steps per integration of a confirming orbit search at most (the
/// warm-up ten times as many): the paper's cycle at kp 0.5, kd 0 takes
/// 5 058 in all, warm-up included, a PID's at kp 0.5, kd 0.03, ki 0.012
/// 6 264. A slow, huge motion (a PID without kp: a 46 s cycle tens of
/// radians wide) took 35 s of shooting per point without the budget (the
/// explorer's 25 × 21 PID map 6 min 13 s); with it the point is left
/// undecided in 0.1 s and the map takes 1.7 s, every class unchanged.
pub const ORBIT_STEPS: u64 = 20_000;

impl Default for DecideOptions {
    fn default() -> Self {
        DecideOptions {
            shooting: ShootingOptions {
                max_steps: ORBIT_STEPS,
                ..ShootingOptions::default()
            },
            max_extension_factor: 8.0,
        }
    }
}

/// A run to decide: the model, what was simulated, and the record.
#[derive(Debug, Clone, Copy)]
pub struct Run<'a> {
    /// The model simulated.
    pub model: &'a Model,
    /// The scenario simulated (needed to continue the run).
    pub scenario: &'a Scenario,
    /// The integration settings (needed to continue the run).
    pub options: &'a SimulationOptions,
    /// The record of the run.
    pub simulation: &'a Simulation,
}

/// A decided verdict.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Decided {
    /// The verdict, with the exact amplitude and period when an orbit
    /// decided it.
    #[serde(flatten)]
    pub classification: Classification,
    /// How it was decided.
    pub decided_by: DecidedBy,
}

/// Classifies `run` and decides what the run alone leaves open (see the
/// module docs).
///
/// ```
/// use mrlc_core::decide::{decide, DecideOptions, DecidedBy, Run};
/// use mrlc_core::prelude::*;
///
/// // kp = 0.5, kd = 0.02 is below kd_min = 0.0238: the origin is unstable
/// // and a 30 s run from 0.5 rad ends while the motion still grows.
/// let model = Preset::paper().model()?.with_gains(0.5, 0.02)?;
/// let scenario = Scenario { end_s: 30.0, ..Scenario::default() };
/// let options = SimulationOptions::default();
/// let simulation = simulate(&model, &scenario, &options, |_| {})?;
/// assert_ne!(classify(&simulation, &ClassifierOptions::default()).class, Class::LimitCycle);
/// let run = Run { model: &model, scenario: &scenario, options: &options, simulation: &simulation };
/// let d = decide(&run, &ClassifierOptions::default(), &DecideOptions::default());
/// assert_eq!(d.classification.class, Class::LimitCycle);
/// assert_eq!(d.decided_by, DecidedBy::Orbit);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn decide(run: &Run, classifier: &ClassifierOptions, options: &DecideOptions) -> Decided {
    let c = classify_run(run.model, run.simulation, classifier);
    if let Some(d) = still_driven(run, &c) {
        return d;
    }
    if !run.model.controller().has_position_feedback() {
        return neutral(c);
    }
    if is_final(&c) {
        return decided(c, DecidedBy::Simulation);
    }
    if c.class == Class::Undetermined && c.growth_per_period.is_none() {
        // Too few oscillations: continue the run, then confirm what it says.
        let (scenario, simulation) = extended(run, classifier, options);
        let longer = Run {
            scenario: &scenario,
            simulation: &simulation,
            ..*run
        };
        let c = classify_run(run.model, &simulation, classifier);
        let note = format!(" (the run continued to {:.0} s)", simulation.final_time_s);
        let mut d = if is_final(&c) {
            decided(c, DecidedBy::Extension)
        } else {
            by_orbit(&longer, &c, options).unwrap_or_else(|| decided(c, DecidedBy::Undecided))
        };
        d.classification.reason.push_str(&note);
        return d;
    }
    by_orbit(run, &c, options).unwrap_or_else(|| decided(c, DecidedBy::Undecided))
}

/// A run whose reference still moves at its end (a sine; a ramp or a
/// table not yet holding) is driven: the classes of the free loop, and the
/// orbits and longer runs that decide them, do not apply to it; its
/// tracking report ([`crate::tracking`]) reads it instead.
fn still_driven(run: &Run, c: &Classification) -> Option<Decided> {
    let reference = run.scenario.excitation.tracked()?;
    let end = run.simulation.final_time_s;
    if c.class == Class::Diverged || reference.holds_from_s().is_some_and(|t| t < end) {
        return None;
    }
    let mut c = c.clone();
    c.class = Class::Undetermined;
    c.extrapolated = false;
    c.reason = format!(
        "the {} reference still moves at the run's end, so the free loop's classes do not apply (see the tracking report); the turning points of θ said: {}",
        reference.kind(),
        c.reason
    );
    Some(decided(c, DecidedBy::Undecided))
}

/// The classifier's verdict on a run of `model`, about where the loop
/// rests ([`resting_position_rad`]): on its clock for a sampled loop
/// ([`classify_clocked_about`]).
fn classify_run(model: &Model, sim: &Simulation, classifier: &ClassifierOptions) -> Classification {
    let rest = resting_position_rad(model, sim);
    match model.clock().sampled() {
        Some(sampled) => {
            let clock = Sampling {
                sample_period_s: sampled.sample_period_s,
                quantum_rad: sampled.quantum_rad,
            };
            classify_clocked_about(sim, &clock, rest, classifier)
        }
        None => classify_about(sim, rest, classifier),
    }
}

/// Where a run of `model` comes to rest, rad: the reference it ends at,
/// or, for the free loop under a load (θ_ref = 0), its loaded rest
/// (model.md §13: a PD holds the load with a steady error).
fn resting_position_rad(model: &Model, sim: &Simulation) -> f64 {
    if model.plant().load.is_none() || sim.final_reference_rad != 0.0 {
        return sim.final_reference_rad;
    }
    equilibrium(model).map_or(sim.final_reference_rad, |r| r.position_rad)
}

/// The state `deflection_rad` above the free loop's rest, with the
/// controller's states there: under a load (model.md §13) the loaded rest
/// with its steady fields; otherwise, or when the load is refused, the
/// origin (θ = deflection, the rest zero).
pub fn displaced_from_rest(model: &Model, deflection_rad: f64) -> (State, ControllerState) {
    let origin = ([deflection_rad, 0.0, 0.0, 0.0], ControllerState::default());
    if model.plant().load.is_none() {
        return origin;
    }
    equilibrium(model).map_or(origin, |r| {
        let state = [
            r.position_rad + deflection_rad,
            0.0,
            r.field1_a_m,
            r.field2_a_m,
        ];
        (state, r.controller_state)
    })
}

/// Whether the classifier's verdict stands on the run alone.
fn is_final(c: &Classification) -> bool {
    match c.class {
        Class::Diverged | Class::Neutral | Class::QuantizationCycle => true,
        Class::LimitCycle | Class::Converged => !c.extrapolated,
        Class::Undetermined => false,
    }
}

fn decided(classification: Classification, decided_by: DecidedBy) -> Decided {
    let decided_by = if classification.class == Class::Undetermined {
        DecidedBy::Undecided
    } else {
        decided_by
    };
    Decided {
        classification,
        decided_by,
    }
}

fn neutral(mut c: Classification) -> Decided {
    c.class = Class::Neutral;
    c.extrapolated = false;
    c.reason = "kp = 0: no position feedback, so the link comes to rest wherever its motion dies out (no equilibrium to converge to, no cycle)".into();
    decided(c, DecidedBy::Structure)
}

/// Whether the origin is stable by the exact linear analysis (fluid
/// damping): Routh–Hurwitz for a continuous loop, ρ(M) < 1 for a sampled
/// one (model.md §11); `None` when it does not apply (unequal circuits).
fn origin_stable(model: &Model) -> Option<bool> {
    Some(LinearLoop::new(model, Damping::Fluid).ok()?.stable())
}

/// The verdict an orbit search gives, if any.
fn by_orbit(run: &Run, c: &Classification, options: &DecideOptions) -> Option<Decided> {
    if run.model.plant().load.friction.is_some() {
        return by_stick_map(run, c);
    }
    let growth = c.growth_per_period;
    if run.model.clock().sample_period_s().is_some() {
        // A clocked loop has no exact periodic orbit to shoot for: only the
        // exact discrete linearisation can settle a decaying run.
        return match growth {
            Some(g) if g < 1.0 && origin_stable(run.model) == Some(true) => {
                let mut d = rest(
                    c,
                    format!("decaying ({g:.6} per period) and the sampled loop's origin is stable by its exact discrete linearisation (spectral radius < 1)"),
                );
                d.decided_by = DecidedBy::Linearisation;
                Some(d)
            }
            _ => None,
        };
    }
    let period = c.period_s.unwrap_or(10.0).clamp(0.01, 1e4);
    let mut shooting = options.shooting;
    shooting.warmup_initial_state = run.simulation.final_state;
    shooting.warmup_controller_state = run.simulation.final_controller_state;
    shooting.warmup_duration_s = 4.0 * period;
    shooting.max_return_time_s = shooting.max_return_time_s.max(4.0 * period);
    let from_end = find_orbit(run.model, &shooting);
    if let Ok(orbit) = &from_end {
        match orbit.stability {
            Stability::Stable => return Some(cycle(c, orbit, "the run's end")),
            _ if growth.is_some_and(|g| g < 1.0)
                && c.amplitude_rad.is_some_and(|a| a < orbit.amplitude_rad) =>
            {
                return Some(rest(
                    c,
                    format!(
                        "decaying ({:.6} per period) inside an unstable cycle of amplitude {:.4} rad (exact orbit)",
                        growth.unwrap_or(f64::NAN),
                        orbit.amplitude_rad
                    ),
                ))
            }
            _ => {}
        }
    }
    match growth {
        Some(g) if g < 1.0 && from_end.is_err() => match origin_stable(run.model) {
            Some(true) => Some(rest(
                c,
                format!("decaying ({g:.6} per period), no periodic orbit near the run's end (shooting did not converge) and the origin is stable by the exact linear analysis"),
            )),
            _ => None,
        },
        Some(g) if g > 1.0 => {
            let mut large = shooting;
            (large.warmup_initial_state, large.warmup_controller_state) =
                displaced_from_rest(run.model, rolling_start_rad(run.model));
            large.warmup_duration_s = options.shooting.warmup_duration_s.max(20.0 * period);
            match find_orbit(run.model, &large) {
                Ok(orbit) if orbit.stability == Stability::Stable => {
                    Some(cycle(c, &orbit, "a large deflection"))
                }
                _ => None,
            }
        }
        _ => None,
    }
}

/// The verdict of the stick map (a link with friction, model.md §13: the
/// shooting and the linear analysis leave friction out) from the run's
/// end: a stable friction cycle, or a link that stays stuck for the
/// longest the stick map follows. Only about a reference of zero, the
/// stick map's.
fn by_stick_map(run: &Run, c: &Classification) -> Option<Decided> {
    if run.simulation.final_reference_rad != 0.0 {
        return None;
    }
    let period = c.period_s.unwrap_or(10.0).clamp(0.01, 1e4);
    let options = StickingOptions {
        warmup_s: 4.0 * period,
        warmup_initial_state: run.simulation.final_state,
        warmup_controller_state: run.simulation.final_controller_state,
        ..StickingOptions::default()
    };
    match find_sticking_orbit(run.model, &options) {
        Ok(orbit) if orbit.stable => {
            let mut out = c.clone();
            out.class = Class::LimitCycle;
            out.extrapolated = false;
            out.amplitude_rad = Some(orbit.amplitude_rad);
            out.period_s = Some(orbit.period_s);
            out.frequency_hz = Some(1.0 / orbit.period_s);
            out.extrapolated_amplitude_rad = Some(orbit.amplitude_rad);
            out.reason = format!(
                "an exact stable friction cycle (the stick map's fixed point, from the run's end): amplitude {:.4} rad, period {:.4} s, stuck {:.1} % of it; the run said: {}",
                orbit.amplitude_rad,
                orbit.period_s,
                100.0 * orbit.stuck_fraction,
                c.reason
            );
            Some(decided(out, DecidedBy::Orbit))
        }
        Err(OrbitError::StaysStuck {
            position_rad,
            error_rad,
            since_s,
            until_s,
            ..
        }) => Some(rest(
            c,
            format!(
                "stuck by friction at θ = {position_rad:.6e} rad (error {error_rad:.3e} rad) from t = {since_s:.3} s of the stick map's run from the run's end, and still stuck at {until_s:.0} s, the longest it follows; the run said: {}",
                c.reason
            ),
        )),
        _ => None,
    }
}

/// A limit cycle with the orbit's exact amplitude and period.
fn cycle(c: &Classification, orbit: &PeriodicOrbit, start: &str) -> Decided {
    let mut out = c.clone();
    out.class = Class::LimitCycle;
    out.extrapolated = false;
    out.amplitude_rad = Some(orbit.amplitude_rad);
    out.period_s = Some(orbit.period_s);
    out.frequency_hz = Some(orbit.frequency_hz);
    out.extrapolated_amplitude_rad = Some(orbit.amplitude_rad);
    out.reason = format!(
        "an exact stable periodic orbit (shooting from {start}): amplitude {:.4} rad, period {:.4} s, largest non-trivial |μ| {:.4}; the run said: {}",
        orbit.amplitude_rad, orbit.period_s, orbit.max_nontrivial_multiplier_modulus, c.reason
    );
    decided(out, DecidedBy::Orbit)
}

/// Converged to rest, for `why`.
fn rest(c: &Classification, why: String) -> Decided {
    let mut out = c.clone();
    out.class = Class::Converged;
    out.extrapolated = false;
    out.amplitude_rad = Some(0.0);
    out.extrapolated_amplitude_rad = Some(0.0);
    out.reason = why;
    decided(out, DecidedBy::Orbit)
}

/// A run with too few oscillations continued from its end, doubling its
/// length up to the allowed factor, until the classifier has enough
/// oscillations to read (or the run stops early).
fn extended(
    run: &Run,
    classifier: &ClassifierOptions,
    options: &DecideOptions,
) -> (Scenario, Simulation) {
    let start = run.scenario.start_s;
    let limit = start + options.max_extension_factor * (run.scenario.end_s - start);
    let mut record = run.simulation.clone();
    let mut scenario = run.scenario.clone();
    while record.final_time_s < limit && record.termination == Termination::Completed {
        let mut next = scenario.clone();
        next.start_s = record.final_time_s;
        next.end_s = (2.0 * record.final_time_s - start).min(limit);
        next.initial_state = record.final_state;
        next.controller_state = record.final_controller_state;
        let Ok(more) = simulate(run.model, &next, run.options, |_| {}) else {
            break;
        };
        record.append(more);
        scenario.end_s = next.end_s;
        if classify_run(run.model, &record, classifier)
            .growth_per_period
            .is_some()
        {
            break;
        }
    }
    (scenario, record)
}
/// A deflection from which the driving clutch rolls off on the first swing,
/// rad: θ0 = 1.5·(θ̇_m/G)/ω0 with ω0 = √((k_T·kp + k_load)/(J + b_lin·τ_T))
/// (fluid damping, about the loaded rest under a load; with unequal
/// circuits, or a load refused, the unloaded k_T and τ_T averaged over the
/// two). From
/// there the cycles of this loop are reached from outside in a few periods,
/// where from inside the growth can be slow near the stability boundary.
pub fn rolling_start_rad(model: &Model) -> f64 {
    let a = model.actuator();
    let kp = model.kp_a_per_rad();
    let omega = match LinearModel::new(model, Damping::Fluid) {
        Ok(l) => l.natural_frequency_rad_s(kp),
        Err(_) => {
            let m = model.magnetic();
            let g = a.gear_ratio();
            let nu = a.clutch().fluid().yield_stress.slope_at_zero_pa_per_a_m();
            let gain = 0.5 * (m.c1_per_m_s / m.lambda1_per_s + m.c2_per_m_s / m.lambda2_per_s);
            let k_t = g * a.clutch().p1_m3() * nu * gain;
            let tau = 0.5 * (1.0 / m.lambda1_per_s + 1.0 / m.lambda2_per_s);
            let b = model.viscous_friction_n_m_s() + 2.0 * g * g * a.clutch().p2_n_m_s();
            (k_t * kp / (model.inertia_kg_m2() + b * tau)).sqrt()
        }
    };
    if omega > 0.0 && omega.is_finite() {
        1.5 * a.link_speed_limit_rad_s() / omega
    } else {
        Scenario::default().initial_state[0]
    }
}
