//! Actuators other than the paper's: the simulator, the exact orbit, the
//! exact boundary, the decided classification and the prediction checked
//! against each other and against checks computed here.
//!
//! Independent references, per variant:
//! * the origin's stability from the eigenvalues of a central-difference
//!   Jacobian of the full right-hand side (`Model::derivative`) in the
//!   coordinates (θ, θ̇, D = H1 − H2), in which the loop is smooth at the
//!   origin for identical circuits (H1 = max(D, 0), H2 = max(−D, 0));
//!   it must change sign across the exact kd_min (model.md §8);
//! * the exact orbit against a simulation started on it (period and
//!   amplitude to 1e-6);
//! * the decided class of 200 s runs 5 % either side of the exact kd_min.
//!
//! `cargo test --release -p mrlc-core --test variants -- --nocapture`
//! prints the prediction table of docs/validation.md.

use mrlc_core::decide::{decide, DecideOptions, Run};
use mrlc_core::prediction::Validity;
use mrlc_core::prelude::*;
use mrlc_core::test_models::{variants, Variant};
use nalgebra::Matrix3;

/// The actuators of the catalogue ([`variants`]), each checked at
/// kp = 2·kp_max(kd = 0), where the origin is unstable at kd = 0 and
/// kd_min > 0.
fn preset(settings: &'static [&'static str]) -> Preset {
    Variant { name: "", settings }.preset()
}

/// The variant's model at kp = 2·kp_max(kd = 0), kd = 0.
fn model_at_twice_kp_max(settings: &'static [&'static str]) -> Model {
    let model = preset(settings)
        .model()
        .unwrap()
        .with_gains(0.0, 0.0)
        .unwrap();
    let kp = 2.0 * kp_max(&model, Method::Exact(Damping::Fluid)).unwrap();
    model.with_gains(kp, 0.0).unwrap()
}

/// The largest real part of the eigenvalues of the central-difference
/// Jacobian of the full right-hand side in (θ, θ̇, H1 − H2) at the origin.
fn origin_growth_rate(model: &Model) -> f64 {
    let scale = [1e-6, 1e-6, 1e-6 * model.field_per_ampere()];
    let f = |y: [f64; 3]| {
        let x = [y[0], y[1], y[2].max(0.0), (-y[2]).max(0.0)];
        let dx = model.derivative(&Default::default(), 0.0, &x);
        [dx[0], dx[1], dx[2] - dx[3]]
    };
    let mut j = Matrix3::zeros();
    for c in 0..3 {
        let (mut up, mut down) = ([0.0; 3], [0.0; 3]);
        up[c] = scale[c];
        down[c] = -scale[c];
        let (fu, fd) = (f(up), f(down));
        for r in 0..3 {
            j[(r, c)] = (fu[r] - fd[r]) / (2.0 * scale[c]);
        }
    }
    j.complex_eigenvalues()
        .iter()
        .map(|e| e.re)
        .fold(f64::NEG_INFINITY, f64::max)
}

/// Shooting whose warm-up starts outside the cycle (the actuators differ in
/// their cycles' sizes by an order of magnitude).
fn outside(model: &Model) -> ShootingOptions {
    let mut o = ShootingOptions::default();
    o.warmup_initial_state = [mrlc_core::decide::rolling_start_rad(model), 0.0, 0.0, 0.0];
    o.warmup_duration_s = 120.0;
    o
}

fn decided_class(model: &Model) -> Class {
    let scenario = Scenario {
        end_s: 200.0,
        ..Scenario::default()
    };
    let options = SimulationOptions::default();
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
    .classification
    .class
}

#[test]
fn exact_boundary_matches_the_jacobian_and_the_decided_runs() {
    for &Variant { name, settings } in variants() {
        let model = model_at_twice_kp_max(settings);
        let kp = model.kp_a_per_rad();
        let kd = kd_min(&model, Method::Exact(Damping::Fluid)).unwrap();
        assert!(kd > 0.0, "{name}: kd_min {kd}");
        let below = model.with_gains(kp, 0.95 * kd).unwrap();
        let above = model.with_gains(kp, 1.05 * kd).unwrap();
        assert!(
            origin_growth_rate(&below) > 0.0,
            "{name}: unstable below kd_min"
        );
        assert!(
            origin_growth_rate(&above) < 0.0,
            "{name}: stable above kd_min"
        );
        assert_eq!(
            decided_class(&below),
            Class::LimitCycle,
            "{name} at 0.95·kd_min"
        );
        assert_eq!(
            decided_class(&above),
            Class::Converged,
            "{name} at 1.05·kd_min"
        );
    }
}

#[test]
fn exact_orbits_are_what_a_simulation_started_on_them_does() {
    for &Variant { name, settings } in variants() {
        let model = model_at_twice_kp_max(settings);
        let orbit = find_orbit(&model, &outside(&model)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(orbit.stable, "{name}: {:?}", orbit.multipliers);
        let p = &orbit.fixed_point;
        let scenario = Scenario {
            initial_state: [p.position_rad, 0.0, p.field1_a_m, p.field2_a_m],
            end_s: 12.0 * orbit.period_s,
            ..Scenario::default()
        };
        let mut options = SimulationOptions::default();
        options.rtol = 1e-11;
        options.atol = 1e-12;
        let sim = simulate(&model, &scenario, &options, |_| {}).unwrap();
        let c = classify(&sim, &ClassifierOptions::default());
        let rel = |a: f64, b: f64| (a / b - 1.0).abs();
        assert!(
            rel(c.period_s.unwrap(), orbit.period_s) < 1e-6,
            "{name}: {c:?} vs {orbit:?}"
        );
        assert!(
            rel(c.amplitude_rad.unwrap(), orbit.amplitude_rad) < 1e-6,
            "{name}"
        );
    }
}

#[test]
fn predictions_are_within_the_targets_or_say_why_not() {
    // Targets (docs/validation.md): 5 % in frequency, 15 % in amplitude
    // against the exact orbit, or a validity flag.
    println!("| variant | kp (A/rad) | kd (A·s/rad) | f orbit (Hz) | f predicted | error | A orbit (rad) | A predicted | error | flags |");
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for &Variant { name, settings } in variants() {
        for kd_fraction in [0.0, 0.6] {
            let model = model_at_twice_kp_max(settings);
            let kp = model.kp_a_per_rad();
            let kd = kd_fraction * kd_min(&model, Method::Exact(Damping::Fluid)).unwrap();
            let model = model.with_gains(kp, kd).unwrap();
            let orbit = find_orbit(&model, &outside(&model)).unwrap();
            let p = predict(&model, &PredictionOptions::default()).unwrap();
            assert!(p.limit_cycle, "{name}: {}", p.reason);
            let f_err = p.frequency_hz.unwrap() / orbit.frequency_hz - 1.0;
            let a_err = p.amplitude_rad.unwrap() / orbit.amplitude_rad - 1.0;
            let flags: Vec<String> = p.validity.iter().map(|v| format!("{v:?}")).collect();
            println!(
                "| {name} | {kp:.4} | {kd:.4} | {:.4} | {:.4} | {:+.1} % | {:.4} | {:.4} | {:+.1} % | {} |",
                orbit.frequency_hz,
                p.frequency_hz.unwrap(),
                100.0 * f_err,
                orbit.amplitude_rad,
                p.amplitude_rad.unwrap(),
                100.0 * a_err,
                flags.join(", ")
            );
            let within = f_err.abs() <= 0.05 && a_err.abs() <= 0.15;
            assert!(
                within || !p.validity.is_empty(),
                "{name}: f {f_err:+.3}, A {a_err:+.3}, no flag"
            );
            assert_eq!(p.confident, p.validity.is_empty());
            assert!(!p.validity.contains(&Validity::FrozenFieldFallback) || !p.confident);
        }
    }
}

#[test]
fn unequal_circuits_simulate_and_orbit_but_the_linear_analysis_refuses() {
    let model = preset(&["magnetic.lambda2_per_s=12"])
        .model()
        .unwrap()
        .with_gains(0.5, 0.0)
        .unwrap();
    let e = predict(&model, &PredictionOptions::default()).unwrap_err();
    assert!(e.to_string().contains("identical magnetic circuits"), "{e}");
    let orbit = find_orbit(&model, &ShootingOptions::default()).unwrap();
    assert!(orbit.stable && orbit.amplitude_rad > 0.5);
    assert_eq!(decided_class(&model), Class::LimitCycle);
}
