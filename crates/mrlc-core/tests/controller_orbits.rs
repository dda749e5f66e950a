//! Exact orbits of loops whose controller carries states (model.md §12: a
//! PID's integrator and derivative filter, a lead–lag's state, each one
//! more dimension of the shooting), checked against what does not share
//! the shooting's code: a plain simulation started on the fixed point, the
//! exact linear boundary where the continued branch must shrink into the
//! equilibrium, and the general harmonic balance, which must come within
//! docs/validation.md's targets (frequency 5 %, amplitude 15 %) of the
//! exact orbit. The table of the last:
//!
//! ```sh
//! cargo test --release -p mrlc-core --test controller_orbits -- --nocapture
//! ```

use mrlc_core::linear::{Damping, LinearLoop};
use mrlc_core::orbit::{
    continue_orbit, find_orbit, BranchEnd, ContinuationOptions, OrbitError, PeriodicOrbit,
    ShootingOptions,
};
use mrlc_core::prediction::{predict, PredictionOptions};
use mrlc_core::preset::{Key, Preset};
use mrlc_core::simulate::{simulate, SimulationOptions};
use mrlc_core::test_models::paper_with;
use mrlc_core::Model;

/// The paper preset at (kp, kd) with `settings` applied.
fn preset(kp: f64, kd: f64, settings: &[String]) -> Preset {
    let settings: Vec<&str> = settings.iter().map(String::as_str).collect();
    paper_with(kp, kd, &settings)
}

fn pid(ki: f64, extra: &[&str]) -> Vec<String> {
    let mut s = vec![
        "controller.kind=pid".to_string(),
        format!("controller.ki_a_per_rad_s={ki}"),
    ];
    s.extend(extra.iter().map(|e| e.to_string()));
    s
}

/// The exact ki_max of a PID at (kp, kd) (the linear layer's).
fn ki_max(kp: f64, kd: f64) -> f64 {
    let model = preset(kp, kd, &pid(0.01, &[])).model().unwrap();
    LinearLoop::new(&model, Damping::Fluid)
        .unwrap()
        .ki_max()
        .unwrap()
}

/// Largest difference between the state after one simulated period from
/// the orbit's fixed point and the fixed point, each component relative to
/// its size along the orbit.
fn closure_error(model: &Model, orbit: &PeriodicOrbit) -> f64 {
    let mut options = SimulationOptions::default();
    options.rtol = 1e-11;
    options.atol = 1e-12;
    options.sample_rate_hz = Some(1.0);
    let sim = simulate(model, &orbit.scenario(), &options, |_| {}).unwrap();
    let start = orbit.fixed_point.state();
    let mut end = sim.final_state.to_vec();
    end.extend_from_slice(&sim.final_controller_state[..start.len() - 4]);
    let size = |k: usize| match k {
        1 => orbit.velocity_max_rad_s,
        _ => start[k].abs().max(1e-3),
    };
    (0..start.len())
        .map(|k| (end[k] - start[k]).abs() / size(k))
        .fold(0.0, f64::max)
}

#[test]
fn a_pid_cycle_is_an_exact_orbit_that_a_plain_simulation_retraces() {
    let ki = 1.5 * ki_max(0.5, 0.03);
    let cases: [(&str, Vec<String>, usize); 3] = [
        ("pid", pid(ki, &[]), 1),
        (
            "pid with filter and back-calculation",
            pid(
                ki,
                &[
                    "controller.derivative_filter_s=0.02",
                    "controller.current_limit_a=1.5",
                    "controller.anti_windup=back_calculation",
                    "controller.tracking_time_s=0.5",
                ],
            ),
            2,
        ),
        (
            "lead-lag",
            vec![
                "controller.kind=lead_lag".into(),
                "controller.lead_gain=1.0".into(),
                "controller.lead_zero_s=0.05".into(),
                "controller.lead_pole_s=0.2".into(),
            ],
            1,
        ),
    ];
    for (name, settings, states) in cases {
        let kd = if name == "lead-lag" { 0.0 } else { 0.03 };
        let model = preset(0.5, kd, &settings).model().unwrap();
        assert_eq!(model.controller().states(), states, "{name}");
        let orbit = find_orbit(&model, &ShootingOptions::default())
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(orbit.multipliers.len(), 4 + states, "{name}");
        assert_eq!(orbit.fixed_point.controller_state.len(), states, "{name}");
        assert!(
            orbit.trivial_multiplier_error < 1e-7,
            "{name}: trivial multiplier off 1 by {:.1e}",
            orbit.trivial_multiplier_error
        );
        // DP's eigenvalues are the monodromy's non-trivial multipliers.
        let largest_dp = orbit.return_map_multipliers[0].modulus();
        assert!(
            (largest_dp - orbit.max_nontrivial_multiplier_modulus).abs() < 1e-6,
            "{name}: DP {largest_dp}, monodromy {}",
            orbit.max_nontrivial_multiplier_modulus
        );
        let closure = closure_error(&model, &orbit);
        assert!(closure < 1e-6, "{name}: one period misses by {closure:.1e}");
    }
}

#[test]
fn the_pid_branch_in_ki_shrinks_into_the_equilibrium_at_the_exact_ki_max() {
    let edge = ki_max(0.5, 0.03);
    let base = preset(0.5, 0.03, &pid(1.5 * edge, &[]));
    let key: Key = "controller.ki_a_per_rad_s".parse().unwrap();
    // ki moves the loop at the cycle's frequency far less than kp does, so
    // the last tiny orbits fix ki poorly: with the default residual
    // tolerance (1e-9) the branch ends 1.2e-5 above the edge, with 1e-10
    // 3.3e-6, with 1e-11 1.2e-9 (measured; the orbits of amplitude ≥ 2.5e-3
    // rad sit within 5e-6, 2e-11 and 2e-11).
    let mut options = ContinuationOptions::default();
    options.shooting.residual_tolerance = 1e-11;
    options.shooting.rtol = 1e-12;
    let branch = continue_orbit(&base, &key, 1.5 * edge, 0.9 * edge, &options).unwrap();
    match branch.end {
        BranchEnd::ShrankIntoEquilibrium {
            parameter_value, ..
        } => assert!(
            (parameter_value / edge - 1.0).abs() < 1e-8,
            "shrank at ki = {parameter_value}, exact ki_max {edge}"
        ),
        other => panic!("the branch ended otherwise: {other:?}"),
    }
    // Every point of the branch lies between the start and the edge.
    for p in &branch.points {
        assert!(
            p.parameter_value <= 1.5 * edge * (1.0 + 1e-12)
                && p.parameter_value >= edge * (1.0 - 1e-6),
            "a branch point at ki = {}",
            p.parameter_value
        );
    }
}

#[test]
fn the_general_harmonic_balance_comes_within_the_targets_of_the_exact_pid_orbits() {
    for (kp, kd) in [(0.5, 0.03), (1.0, 0.12)] {
        let edge = ki_max(kp, kd);
        for factor in [1.2, 1.5, 2.0, 3.0] {
            let model = preset(kp, kd, &pid(factor * edge, &[])).model().unwrap();
            let orbit = find_orbit(&model, &ShootingOptions::default()).unwrap();
            let p = predict(&model, &PredictionOptions::default()).unwrap();
            assert!(p.limit_cycle, "kp {kp} kd {kd} ki {factor}·ki_max: {p:?}");
            let df = p.frequency_hz.unwrap() / orbit.frequency_hz - 1.0;
            let da = p.amplitude_rad.unwrap() / orbit.amplitude_rad - 1.0;
            println!(
                "kp {kp} kd {kd} ki {factor}·ki_max: orbit {:.5} Hz {:.4} rad, \
                 harmonic balance {df:+.4} / {da:+.4}",
                orbit.frequency_hz, orbit.amplitude_rad
            );
            assert!(
                df.abs() < 0.05 && da.abs() < 0.15,
                "kp {kp} kd {kd} ki {factor}·ki_max: frequency {df:+.3}, amplitude {da:+.3}"
            );
        }
        // Below the edge neither finds a cycle: the warm-up settles, or
        // Newton follows the decaying motion into the equilibrium.
        let model = preset(kp, kd, &pid(0.8 * edge, &[])).model().unwrap();
        assert!(
            !predict(&model, &PredictionOptions::default())
                .unwrap()
                .limit_cycle
        );
        let orbit = find_orbit(&model, &ShootingOptions::default());
        assert!(
            matches!(
                orbit,
                Err(OrbitError::NoOscillation { .. } | OrbitError::ShrankIntoEquilibrium { .. })
            ),
            "kp {kp} kd {kd} ki 0.8·ki_max: {orbit:?}"
        );
    }
}

/// `decide` confirms a short PID run's verdict by the exact orbit, shot from
/// the run's end with the controller's state it ended in.
#[test]
fn decide_shoots_a_pid_runs_orbit_from_its_end() {
    use mrlc_core::classify::{Class, ClassifierOptions};
    use mrlc_core::decide::{decide, DecideOptions, DecidedBy, Run};
    use mrlc_core::simulate::Scenario;
    let model = preset(0.5, 0.03, &pid(1.5 * ki_max(0.5, 0.03), &[]))
        .model()
        .unwrap();
    let orbit = find_orbit(&model, &ShootingOptions::default()).unwrap();
    let scenario = Scenario {
        end_s: 40.0,
        ..Scenario::default()
    };
    let options = SimulationOptions::default();
    let simulation = simulate(&model, &scenario, &options, |_| {}).unwrap();
    assert_ne!(simulation.final_controller_state[0], 0.0);
    let run = Run {
        model: &model,
        scenario: &scenario,
        options: &options,
        simulation: &simulation,
    };
    let d = decide(
        &run,
        &ClassifierOptions::default(),
        &DecideOptions::default(),
    );
    assert_eq!(d.classification.class, Class::LimitCycle, "{d:?}");
    assert_eq!(d.decided_by, DecidedBy::Orbit, "{d:?}");
    let amplitude = d.classification.amplitude_rad.unwrap();
    assert!(
        (amplitude / orbit.amplitude_rad - 1.0).abs() < 1e-8,
        "{amplitude}"
    );
}
