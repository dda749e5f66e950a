//! Loads on the link (model.md §13: gravity, a one-sided wall), checked
//! against what does not share their code: the loaded equilibrium against
//! the rest a long simulation of the full model comes to, and against the
//! closed form of the linear yield law (T = k_T·i at rest); a load beyond
//! the clutches' reach refused with the torque they can hold; a run that
//! creeps to its steady error classified as settled; no load leaves the
//! paper preset's run as it was, bit for bit.

use mrlc_core::classify::{classify, Class, ClassifierOptions};
use mrlc_core::decide::{decide, DecideOptions, DecidedBy, Run};
use mrlc_core::linear::{Damping, LinearModel};
use mrlc_core::model::equilibrium::{equilibrium, held_torque_n_m, EquilibriumError};
use mrlc_core::model::Model;
use mrlc_core::simulate::{simulate, Scenario, Simulation, SimulationOptions};
use mrlc_core::test_models::paper_with as preset;

fn run(model: &Model, end_s: f64) -> Simulation {
    let scenario = Scenario {
        initial_state: [0.3, 0.0, 0.0, 0.0],
        end_s,
        ..Scenario::default()
    };
    let mut options = SimulationOptions::default();
    options.rtol = 1e-10;
    options.atol = 1e-12;
    simulate(model, &scenario, &options, |_| {}).unwrap()
}

/// k_T·i of the linear yield law: the clutches' torque at rest per ampere
/// (the unloaded linearisation's gain, LinearModel).
fn k_t(kp: f64, kd: f64) -> f64 {
    let model = preset(kp, kd, &[]).model().unwrap();
    LinearModel::new(&model, Damping::Fluid)
        .unwrap()
        .k_t_n_m_per_a
}

#[test]
fn a_pd_holds_gravity_with_the_steady_error_a_long_run_comes_to() {
    let (kp, kd) = (0.5, 0.06);
    for moment in ["0.05", "0.2"] {
        let g = format!("load.gravity_moment_n_m={moment}");
        let model = preset(kp, kd, &[&g]).model().unwrap();
        let rest = equilibrium(&model).unwrap();
        let m: f64 = moment.parse().unwrap();
        // A horizontal arm at θ = 0 (θ_0 = π/2): τ_g = m·cos θ, held below 0.
        assert!(rest.position_rad < 0.0);
        assert!((rest.load_torque_n_m - m * rest.position_rad.cos()).abs() < 1e-15);
        // The closed form of the linear yield law: k_T·kp·(−θ) = m·cos θ.
        let closed = k_t(kp, kd) * kp * -rest.position_rad - m * rest.position_rad.cos();
        assert!(
            closed.abs() < 1e-12 * m,
            "closed form off by {closed:e} N·m"
        );
        // The full model comes to rest there.
        let sim = run(&model, 400.0);
        let x = sim.final_state;
        assert!(
            (x[0] - rest.position_rad).abs() < 1e-7 && x[1].abs() < 1e-7,
            "moment {moment}: run ends at {x:?}, equilibrium {rest:?}"
        );
        assert!(
            (x[2] / rest.field1_a_m - 1.0).abs() < 1e-6,
            "{x:?} {rest:?}"
        );
        let c = classify(&sim, &ClassifierOptions::default());
        assert_eq!(c.class, Class::Converged, "moment {moment}: {c:?}");
    }
}

#[test]
fn a_heavily_damped_pd_under_gravity_settles_at_its_steady_error_by_the_run_alone() {
    // kd = 1: the motion creeps to θ_eq ≈ −0.88 rad with a few turning
    // points; the classifier measures its offset from the rest, not from
    // the reference, and needs no longer run.
    let m = preset(0.5, 1.0, &["load.gravity_moment_n_m=0.3"])
        .model()
        .unwrap();
    let scenario = Scenario::default();
    let options = SimulationOptions::default();
    let simulation = simulate(&m, &scenario, &options, |_| {}).unwrap();
    let run = Run {
        model: &m,
        scenario: &scenario,
        options: &options,
        simulation: &simulation,
    };
    let d = decide(
        &run,
        &ClassifierOptions::default(),
        &DecideOptions::default(),
    );
    assert_eq!(d.classification.class, Class::Converged, "{d:?}");
    assert_eq!(d.decided_by, DecidedBy::Simulation, "{d:?}");
}

#[test]
fn a_pid_holds_gravity_at_zero_error_with_its_integrator_at_i_over_ki() {
    let ki = 0.005;
    let k = format!("controller.ki_a_per_rad_s={ki}");
    let model = preset(
        0.5,
        0.06,
        &["controller.kind=pid", &k, "load.gravity_moment_n_m=0.2"],
    )
    .model()
    .unwrap();
    let rest = equilibrium(&model).unwrap();
    assert_eq!(rest.position_rad, 0.0);
    assert!((held_torque_n_m(&model, rest.current_a) - 0.2).abs() < 1e-14);
    assert!((rest.current_a / (0.2 / k_t(0.5, 0.06)) - 1.0).abs() < 1e-12);
    assert!((rest.controller_state[0] - rest.current_a / ki).abs() < 1e-12);
    let sim = run(&model, 3000.0);
    assert!(sim.final_state[0].abs() < 1e-6, "{:?}", sim.final_state);
    let z = sim.final_controller_state[0];
    assert!(
        (z / rest.controller_state[0] - 1.0).abs() < 1e-5,
        "z = {z}, rest {rest:?}"
    );
}

#[test]
fn a_wall_the_link_rests_against_is_where_the_run_stops() {
    // The wall at −0.1 rad: the link at 0 presses 0.1 rad into it.
    let model = preset(
        0.5,
        0.06,
        &[
            "load.wall_position_rad=-0.1",
            "load.wall_stiffness_n_m_per_rad=2.0",
        ],
    )
    .model()
    .unwrap();
    let rest = equilibrium(&model).unwrap();
    assert!(
        rest.position_rad > -0.1 && rest.position_rad < 0.0,
        "{rest:?}"
    );
    // Closed form: k_T·kp·(−θ) = k_w·(θ + 0.1), the clutches pushing back.
    let k = k_t(0.5, 0.06) * 0.5;
    let expected = -2.0 * 0.1 / (2.0 + k);
    assert!(
        (rest.position_rad - expected).abs() < 1e-12,
        "{rest:?} vs {expected}"
    );
    let x = run(&model, 400.0).final_state;
    assert!((x[0] - rest.position_rad).abs() < 1e-7, "{x:?} {rest:?}");
}

#[test]
fn a_load_beyond_the_clutches_is_refused_with_what_they_can_hold() {
    let model = preset(
        0.5,
        0.06,
        &[
            "controller.current_limit_a=0.5",
            "load.gravity_moment_n_m=5.0",
        ],
    )
    .model()
    .unwrap();
    let largest = held_torque_n_m(&model, 0.5);
    assert!((largest / (k_t(0.5, 0.06) * 0.5) - 1.0).abs() < 1e-12);
    match equilibrium(&model) {
        Err(EquilibriumError::CannotHold { largest_n_m, .. }) => {
            assert!((largest_n_m / largest - 1.0).abs() < 1e-12, "{largest_n_m}")
        }
        other => panic!("{other:?}"),
    }
    let pid = preset(
        0.5,
        0.06,
        &[
            "controller.kind=pid",
            "controller.ki_a_per_rad_s=0.05",
            "controller.current_limit_a=0.5",
            "load.gravity_moment_n_m=5.0",
        ],
    )
    .model()
    .unwrap();
    assert!(matches!(
        equilibrium(&pid),
        Err(EquilibriumError::CannotHold { .. })
    ));
}

#[test]
fn without_a_load_the_run_is_bit_for_bit_the_unloaded_one() {
    // A wall far beyond the motion adds nothing but its test per step.
    let plain = preset(0.5, 0.0, &[]).model().unwrap();
    let far = preset(
        0.5,
        0.0,
        &[
            "load.wall_position_rad=100",
            "load.wall_stiffness_n_m_per_rad=10",
        ],
    )
    .model()
    .unwrap();
    let a = run(&plain, 60.0);
    let b = run(&far, 60.0);
    assert_eq!(a.final_state, b.final_state);
    assert_eq!(a.stats, b.stats);
    assert!(equilibrium(&plain).unwrap().position_rad == 0.0);
}

/// A C(z) rests where its static gain C(1) says: 0.5·z/(z − 0.5) has
/// C(1) = 1, so it holds the load where a PD with kp = 1 does.
#[test]
fn a_discrete_laws_rest_follows_its_gain_at_z_equal_to_one() {
    let tf = preset(
        0.0,
        0.0,
        &[
            "controller.sample_period_s=0.001",
            "controller.kind=transfer_function",
            "controller.domain=z",
            "controller.numerator=0.5,0",
            "controller.denominator=1,-0.5",
            "load.gravity_moment_n_m=0.2",
        ],
    )
    .model()
    .unwrap();
    let pd = preset(1.0, 0.0, &["load.gravity_moment_n_m=0.2"])
        .model()
        .unwrap();
    let (a, b) = (equilibrium(&tf).unwrap(), equilibrium(&pd).unwrap());
    assert!(
        (a.position_rad - b.position_rad).abs() < 1e-13,
        "{a:?} {b:?}"
    );
    // Its state at rest: x = 0.5·x + e gives x = 2·e.
    assert!(
        (a.controller_state[0] - 2.0 * -a.position_rad).abs() < 1e-12,
        "{a:?}"
    );
}
