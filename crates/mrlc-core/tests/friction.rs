//! Coulomb friction with stiction (model.md §13), simulated as a sliding
//! mode by events, checked against what does not share its code: the
//! closed form of a link coasting to a stop against Coulomb and viscous
//! friction, the break-away time of a stuck link under the closed-form
//! rise of the field (a ramped torque), the stick condition at every stick
//! and slip of a hunting cycle, a finer tolerance, and the work a stuck
//! run costs against a moving one.

use mrlc_core::classify::{classify, Class, ClassifierOptions};
use mrlc_core::model::Model;
use mrlc_core::simulate::{simulate, Scenario, Simulation, SimulationOptions};
use mrlc_core::test_models::paper_with as preset;

fn options(rtol: f64) -> SimulationOptions {
    let mut options = SimulationOptions::default();
    options.rtol = rtol;
    options.atol = rtol * 1e-2;
    options
}

fn run(model: &Model, initial_state: [f64; 4], end_s: f64, rtol: f64) -> Simulation {
    let scenario = Scenario {
        initial_state,
        end_s,
        ..Scenario::default()
    };
    simulate(model, &scenario, &options(rtol), |_| {}).unwrap()
}

/// The torque on the stuck link other than friction's at state x.
fn torque_at_rest(model: &Model, x: &[f64; 4]) -> f64 {
    model.plant().torque_at_rest_n_m(x)
}

const PID_HUNTING: [&str; 4] = [
    "controller.kind=pid",
    "controller.ki_a_per_rad_s=0.2",
    "load.coulomb_friction_n_m=0.03",
    "load.stiction_n_m=0.05",
];

#[test]
fn a_coasting_link_stops_where_the_closed_form_says() {
    // No feedback and no field: J·θ̈ = −B·θ̇ − F_c while θ̇ > 0, with
    // B = b + 2G²℘2 (the clutches' viscous drag at zero field), so
    // θ̇(t) = (v0 + F_c/B)·e^{−Bt/J} − F_c/B stops at
    // t* = (J/B)·ln(1 + B·v0/F_c).
    let (f_c, v0) = (0.01, 1.0);
    let model = preset(
        0.0,
        0.0,
        &["load.coulomb_friction_n_m=0.01", "load.stiction_n_m=0.02"],
    )
    .model()
    .unwrap();
    let a = model.actuator();
    let g = a.gear_ratio();
    let b = model.viscous_friction_n_m_s() + 2.0 * g * g * a.clutch().p2_n_m_s();
    let j = model.inertia_kg_m2();
    let t_stop = j / b * (1.0 + b * v0 / f_c).ln();
    let theta_stop = j / b * (v0 + f_c / b) * (1.0 - (-b * t_stop / j).exp()) - f_c / b * t_stop;
    let sim = run(&model, [0.0, v0, 0.0, 0.0], 3.0 * t_stop, 1e-10);
    assert_eq!(sim.stuck.len(), 1, "{:?}", sim.stuck);
    let stick = sim.stuck[0];
    assert!(
        ((stick.start_s - t_stop) / t_stop).abs() < 1e-8,
        "stopped at {} s, closed form {t_stop} s",
        stick.start_s
    );
    assert!(
        ((stick.position_rad - theta_stop) / theta_stop).abs() < 1e-8,
        "stopped at {} rad, closed form {theta_stop} rad",
        stick.position_rad
    );
    // No torque is left to break it loose: it stays, exactly.
    assert!(stick.until_end && stick.holds);
    assert_eq!(sim.final_state[0], stick.position_rad);
    assert_eq!(sim.final_state[1], 0.0);
    // A turn is a reversal; coasting to a stop is none.
    assert!(sim.extrema.is_empty());
}

#[test]
fn a_sampled_loop_coasts_to_the_same_closed_form_stop() {
    // As above, clocked at 1 kHz: the sampled loop switches friction's mode
    // inside its segments between samples.
    let (f_c, v0) = (0.01, 1.0);
    let model = preset(
        0.0,
        0.0,
        &[
            "controller.sample_period_s=0.001",
            "load.coulomb_friction_n_m=0.01",
            "load.stiction_n_m=0.02",
        ],
    )
    .model()
    .unwrap();
    let a = model.actuator();
    let b = model.viscous_friction_n_m_s() + 2.0 * a.gear_ratio().powi(2) * a.clutch().p2_n_m_s();
    let j = model.inertia_kg_m2();
    let t_stop = j / b * (1.0 + b * v0 / f_c).ln();
    let sim = run(&model, [0.0, v0, 0.0, 0.0], 3.0 * t_stop, 1e-10);
    assert_eq!(sim.stuck.len(), 1, "{:?}", sim.stuck);
    assert!(((sim.stuck[0].start_s - t_stop) / t_stop).abs() < 1e-8);
    assert!(sim.stuck[0].holds);
}

#[test]
fn a_stuck_link_breaks_away_when_the_rising_torque_reaches_stiction() {
    // Stuck at θ0 with kd = 0, the PD's current −kp·θ0 is constant, so the
    // powered clutch's field rises in closed form,
    // H2(t) = c·|i|/λ·(1 − e^{−λt}), and the torque with it; the link
    // breaks away when that torque reaches F_s.
    let (kp, theta0) = (0.5, 0.5);
    let unloaded = preset(kp, 0.0, &[]).model().unwrap();
    let m = *unloaded.magnetic();
    let h_final = m.c2_per_m_s * kp * theta0 / m.lambda2_per_s;
    let torque = |t: f64| {
        let h2 = h_final * (1.0 - (-m.lambda2_per_s * t).exp());
        unloaded.actuator().torque(0.0, h2, 0.0).total_n_m().abs()
    };
    let f_s = 0.6 * torque(1e3);
    // The closed form's break-away time, by bisection.
    let (mut lo, mut hi) = (0.0, 10.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if torque(mid) < f_s {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let t_break = 0.5 * (lo + hi);
    let stiction = format!("load.stiction_n_m={f_s}");
    let model = preset(kp, 0.0, &["load.coulomb_friction_n_m=0.0", &stiction])
        .model()
        .unwrap();
    let sim = run(&model, [theta0, 0.0, 0.0, 0.0], t_break + 0.5, 1e-10);
    let first = sim.stuck[0];
    assert_eq!(first.start_s, 0.0);
    assert_eq!(first.position_rad, theta0);
    assert!(
        ((first.end_s - t_break) / t_break).abs() < 1e-7,
        "broke away at {} s, closed form {t_break} s",
        first.end_s
    );
    // Toward the reference, as the torque pushes.
    assert!(sim.final_state[0] < theta0);
}

#[test]
fn every_stick_and_slip_of_a_hunting_cycle_meets_the_stick_condition() {
    let model = preset(0.5, 0.03, &PID_HUNTING).model().unwrap();
    let sim = run(&model, [0.5, 0.0, 0.0, 0.0], 60.0, 1e-10);
    assert!(sim.stuck.len() >= 6, "{} sticks", sim.stuck.len());
    let f_s = 0.05;
    for stick in sim.stuck.iter().skip(1).filter(|s| !s.until_end).take(4) {
        // The run stopped at the stick's start and at its end: inside ±F_s
        // as it sticks, on F_s as it slips.
        let at = |t: f64| run(&model, [0.5, 0.0, 0.0, 0.0], t, 1e-10).final_state;
        let start = at(stick.start_s + 1e-9);
        assert_eq!(start[1], 0.0, "stuck at {} s", stick.start_s);
        assert!(torque_at_rest(&model, &start).abs() <= f_s);
        let end = at(stick.end_s);
        let slip = torque_at_rest(&model, &end).abs();
        assert!(
            (slip - f_s).abs() < 1e-7,
            "slips at |τ| = {slip} N·m, F_s = {f_s}"
        );
    }
}

#[test]
fn the_hunting_cycle_is_the_same_at_a_finer_tolerance() {
    let model = preset(0.5, 0.03, &PID_HUNTING).model().unwrap();
    let c = |rtol: f64| {
        let sim = run(&model, [0.5, 0.0, 0.0, 0.0], 150.0, rtol);
        (classify(&sim, &ClassifierOptions::default()), sim)
    };
    let ((coarse, sim), (fine, _)) = (c(1e-8), c(1e-11));
    assert_eq!(coarse.class, Class::LimitCycle, "{}", coarse.reason);
    assert_eq!(fine.class, Class::LimitCycle, "{}", fine.reason);
    let (a, b) = (coarse.amplitude_rad.unwrap(), fine.amplitude_rad.unwrap());
    assert!(((a - b) / b).abs() < 1e-6, "amplitude {a} vs {b} rad");
    let (p, q) = (coarse.period_s.unwrap(), fine.period_s.unwrap());
    assert!(((p - q) / q).abs() < 1e-6, "period {p} vs {q} s");
    // Two sticks per period, one at each end of the swing.
    let last_stuck: Vec<_> = sim.stuck.iter().rev().take(4).collect();
    for pair in last_stuck.windows(2) {
        assert!((pair[0].position_rad + pair[1].position_rad).abs() < 1e-4 * a);
    }
}

#[test]
fn a_pd_sticks_for_good_inside_its_dead_band() {
    let (kp, f_s) = (0.5, 0.05);
    let model = preset(
        kp,
        0.03,
        &["load.coulomb_friction_n_m=0.03", "load.stiction_n_m=0.05"],
    )
    .model()
    .unwrap();
    let sim = run(&model, [0.5, 0.0, 0.0, 0.0], 60.0, 1e-10);
    let last = sim.stuck.last().unwrap();
    assert!(last.until_end && last.holds);
    // The analytic stick condition: the torque of the steady current
    // kp·(0 − θ) at rest is inside ±F_s.
    let steady = preset(kp, 0.0, &[]).model().unwrap();
    let theta = last.position_rad;
    let held = mrlc_core::model::equilibrium::held_torque_n_m(&steady, -kp * theta);
    assert!(held.abs() <= f_s, "{held} N·m at θ = {theta} rad");
    let c = classify(&sim, &ClassifierOptions::default());
    assert_eq!(c.class, Class::Converged, "{}", c.reason);
}

#[test]
fn a_stuck_link_costs_fewer_steps_than_a_moving_one() {
    let moving = preset(0.5, 0.03, &[]).model().unwrap();
    let stuck = preset(
        0.5,
        0.03,
        &["load.coulomb_friction_n_m=1", "load.stiction_n_m=1"],
    )
    .model()
    .unwrap();
    let x0 = [0.5, 0.0, 0.0, 0.0];
    let (m, s) = (run(&moving, x0, 300.0, 1e-8), run(&stuck, x0, 300.0, 1e-8));
    assert_eq!(s.stuck.len(), 1);
    assert!(s.stuck[0].holds);
    assert!(
        s.stats.steps < m.stats.steps,
        "stuck {} steps, moving {}",
        s.stats.steps,
        m.stats.steps
    );
}

#[test]
fn the_hunting_cycle_is_a_fixed_point_of_the_stick_map() {
    use mrlc_core::orbit::sticking::{find_sticking_orbit, StickingOptions};
    let model = preset(0.5, 0.03, &PID_HUNTING).model().unwrap();
    let orbit = find_sticking_orbit(&model, &StickingOptions::default()).unwrap();
    assert!(orbit.residual <= 1e-8, "residual {}", orbit.residual);
    assert!(orbit.stable, "{:?}", orbit.multipliers);
    // One stick at each end of the swing.
    assert_eq!(orbit.sticks_per_period, 2, "{orbit:?}");
    // Newton from a start far from settled (a 30 s warm-up) finds the same.
    let short = StickingOptions {
        warmup_s: 30.0,
        ..StickingOptions::default()
    };
    let newton = find_sticking_orbit(&model, &short).unwrap();
    assert!(newton.iterations >= 1, "{newton:?}");
    assert!((newton.upper_stick_rad - orbit.upper_stick_rad).abs() < 1e-8);
    assert!((newton.period_s - orbit.period_s).abs() < 1e-7 * orbit.period_s);
    // Started on the fixed point, ten periods later the link sticks at the
    // same place and time, by the simulation alone.
    let mut controller_state = [0.0; 4];
    controller_state[0] = orbit.controller_state[0];
    let scenario = Scenario {
        initial_state: [
            orbit.upper_stick_rad,
            0.0,
            orbit.fields_a_m[0],
            orbit.fields_a_m[1],
        ],
        end_s: 10.5 * orbit.period_s,
        controller_state,
        ..Scenario::default()
    };
    let sim = simulate(&model, &scenario, &options(1e-11), |_| {}).unwrap();
    let upper: Vec<_> = sim.stuck.iter().filter(|s| s.from_direction > 0).collect();
    let tenth = upper[9];
    assert!((tenth.start_s - 10.0 * orbit.period_s).abs() < 1e-6 * orbit.period_s);
    assert!((tenth.position_rad - orbit.upper_stick_rad).abs() < 1e-7 * orbit.amplitude_rad);
    // And a long run from elsewhere settles to it.
    let c = classify(
        &run(&model, [0.5, 0.0, 0.0, 0.0], 300.0, 1e-10),
        &ClassifierOptions::default(),
    );
    let (a, p) = (c.amplitude_rad.unwrap(), c.period_s.unwrap());
    assert!(
        ((a - orbit.amplitude_rad) / a).abs() < 1e-6,
        "{a} vs {}",
        orbit.amplitude_rad
    );
    assert!(
        ((p - orbit.period_s) / p).abs() < 1e-6,
        "{p} vs {}",
        orbit.period_s
    );
}

#[test]
fn the_linear_bounds_say_they_leave_friction_out() {
    use mrlc_core::report::{bound_report, Provenance};
    use mrlc_core::request::BoundRequest;
    let with = preset(
        0.5,
        0.03,
        &["load.coulomb_friction_n_m=0.03", "load.stiction_n_m=0.05"],
    );
    let without = preset(0.5, 0.03, &[]);
    let report = |p: &mrlc_core::preset::Preset| {
        bound_report(Provenance::new(p, vec![]), p, &BoundRequest::default()).unwrap()
    };
    let (a, b) = (report(&with), report(&without));
    assert_eq!(a.left_out.len(), 1);
    assert!(
        a.left_out[0].contains("load.coulomb_friction_n_m = 0.03"),
        "{:?}",
        a.left_out
    );
    assert!(b.left_out.is_empty());
    // The frictionless loop's exact bounds, as they say.
    let (a, b) = (a.kd_min.unwrap(), b.kd_min.unwrap());
    assert_eq!(a.exact_fluid_damping, b.exact_fluid_damping);
    assert_eq!(a.exact_paper_damping, b.exact_paper_damping);
}

/// The worked example (docs/design.md): a horizontal arm with a
/// 0.5 N·m gravity moment, F_c 0.03 and F_s 0.05 N·m, a PID at kp 0.5 and
/// kd 0.2 with integral gain `ki`.
fn gravity_and_stiction(ki: f64) -> Model {
    let k = format!("controller.ki_a_per_rad_s={ki}");
    preset(
        0.5,
        0.2,
        &[
            "controller.kind=pid",
            &k,
            "load.gravity_moment_n_m=0.5",
            "load.coulomb_friction_n_m=0.03",
            "load.stiction_n_m=0.05",
        ],
    )
    .model()
    .unwrap()
}

fn decided(model: &Model, end_s: f64) -> mrlc_core::decide::Decided {
    use mrlc_core::decide::{decide, DecideOptions, Run};
    let scenario = Scenario {
        end_s,
        ..Scenario::default()
    };
    let options = options(1e-8);
    let simulation = simulate(model, &scenario, &options, |_| {}).unwrap();
    let run = Run {
        model,
        scenario: &scenario,
        options: &options,
        simulation: &simulation,
    };
    decide(
        &run,
        &ClassifierOptions::default(),
        &DecideOptions::default(),
    )
}

#[test]
fn a_run_still_approaching_its_friction_cycle_is_decided_by_the_stick_map() {
    use mrlc_core::decide::DecidedBy;
    use mrlc_core::orbit::sticking::{find_sticking_orbit, StickingOptions};
    // At ki 0.03 the hunting cycle sticks 98 % of its 299 s period; ten
    // periods in, the swings still shrink towards it. The shooting and the
    // linear analysis leave friction out (they called this run converged);
    // the stick map, from the run's end, finds the cycle.
    let model = gravity_and_stiction(0.03);
    let d = decided(&model, 3000.0);
    assert_eq!(d.classification.class, Class::LimitCycle, "{d:?}");
    assert_eq!(d.decided_by, DecidedBy::Orbit, "{d:?}");
    assert!(d.classification.reason.contains("stick map"), "{d:?}");
    // The same fixed point from a warm-up of its own (another start, 600 s).
    let options = StickingOptions {
        warmup_s: 600.0,
        warmup_initial_state: [-0.5, 0.0, 0.0, 0.0],
        ..StickingOptions::default()
    };
    let orbit = find_sticking_orbit(&model, &options).unwrap();
    let period = d.classification.period_s.unwrap();
    assert!(
        (period - orbit.period_s).abs() < 1e-6 * orbit.period_s,
        "{period} against {} s",
        orbit.period_s
    );
    let amplitude = d.classification.amplitude_rad.unwrap();
    assert!(
        (amplitude - orbit.amplitude_rad).abs() < 1e-7,
        "{amplitude}"
    );
}

#[test]
fn a_pid_that_slides_into_its_reference_stays_there_for_the_stick_maps_horizon() {
    use mrlc_core::orbit::sticking::{find_sticking_orbit, StickingOptions};
    use mrlc_core::orbit::OrbitError;
    // At ki 0.1 the step from 0.5 rad ends in a slide whose velocity decays
    // without reversing: the integrator carries gravity and F_c, so the
    // sliding loop's rest is at zero error, and the link sticks there to
    // the integrator's tolerance. The turning points are too few to say;
    // the stick map follows the stick to 1e6 s and calls it at rest.
    let model = gravity_and_stiction(0.1);
    let d = decided(&model, 300.0);
    assert_eq!(d.classification.class, Class::Converged, "{d:?}");
    assert!(
        d.classification.reason.contains("stuck by friction"),
        "{d:?}"
    );
    let options = StickingOptions {
        warmup_s: 600.0,
        ..StickingOptions::default()
    };
    match find_sticking_orbit(&model, &options) {
        Err(OrbitError::StaysStuck {
            error_rad, until_s, ..
        }) => {
            assert!(error_rad.abs() < 1e-7, "error {error_rad} rad");
            assert!(until_s >= 1e6, "{until_s} s");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn without_stiction_a_pid_creeps_into_its_reference_and_stays() {
    // F_s = F_c: while the link slides, the integrator carries gravity and
    // F_c, so the slide creeps into zero error and ends with the torque at
    // rest on F_s to rounding, the edge of the stick region. The link
    // sticks there (it chattered between sticking and sliding before) and
    // does not hunt: hunting needs F_s > F_c.
    let k = "controller.ki_a_per_rad_s=0.1";
    let model = preset(
        0.5,
        0.2,
        &[
            "controller.kind=pid",
            k,
            "load.gravity_moment_n_m=0.5",
            "load.coulomb_friction_n_m=0.03",
        ],
    )
    .model()
    .unwrap();
    let d = decided(&model, 3000.0);
    assert_eq!(d.classification.class, Class::Converged, "{d:?}");
    let sim = run(&model, [0.5, 0.0, 0.0, 0.0], 3000.0, 1e-8);
    let last = sim.stuck.last().unwrap();
    assert!(last.until_end, "{last:?}");
    assert!(last.position_rad.abs() < 1e-5, "{last:?}");
    // It stuck on the edge, the integrator carrying F_c, and has since wound
    // back inside ±F_s on the error that is left (θ > 0 at the stick).
    let torque = torque_at_rest(&model, &sim.final_state).abs();
    assert!(torque <= 0.03 && torque > 0.029, "{torque}");
}
