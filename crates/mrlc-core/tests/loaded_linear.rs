//! The linearisation about the loaded rest (model.md §13) checked against
//! what does not share its code: the exact closed-loop poles against the
//! eigenvalues of a central-difference Jacobian of the full nonlinear model
//! at the loaded equilibrium; the exact kd_min against long runs of the
//! full model; the largest load the actuator holds against the closed form
//! of the clutches' torque at the current limit; and, without a load, the
//! unloaded formulas to the last bit.

use mrlc_core::boundary::{simulated_kd_min, BoundaryOptions, BoundaryOutcome};
use mrlc_core::decide::displaced_from_rest;
use mrlc_core::linear::margins::margins;
use mrlc_core::linear::{Damping, LinearLoop, LinearModel, LinearModelError, RestError};
use mrlc_core::model::equilibrium::{equilibrium, largest_gravity_moment_n_m};
use mrlc_core::model::{DrivenWithStates, Model};
use mrlc_core::numerics::ode::OdeSystem;
use mrlc_core::prediction::{nyquist, predict, NyquistOptions, PredictionOptions};
use mrlc_core::simulate::{simulate, Scenario, SimulationOptions};
use mrlc_core::test_models::paper_with;
use nalgebra::{Complex, DMatrix};
use std::f64::consts::FRAC_PI_2;

mod common;
use common::same_spectrum;

/// The paper preset at (kp, kd) with `settings` applied.
fn model(kp: f64, kd: f64, settings: &[&str]) -> Model {
    paper_with(kp, kd, settings).model().unwrap()
}

/// k_T of the unloaded paper preset, N·m/A (the linear yield law's torque
/// per ampere at rest).
fn unloaded_k_t() -> f64 {
    LinearModel::new(&model(0.5, 0.0, &[]), Damping::Fluid)
        .unwrap()
        .k_t_n_m_per_a
}

/// The full model's rates in y = (θ, θ̇, H_p, x_c…), H_p the powered
/// clutch's field (`powered`: 2 for H1, 3 for H2) and the other field held
/// at 0: near a rest with i_eq ≠ 0 the current keeps its sign, so the
/// unpowered field decays from 0 to 0 and that set is invariant (its own
/// eigenvalue, −λ, is left out).
fn reduced_rates<const N: usize>(system: &DrivenWithStates, powered: usize, y: &[f64]) -> Vec<f64> {
    let mut x = [0.0; N];
    x[0] = y[0];
    x[1] = y[1];
    x[powered] = y[2];
    x[4..].copy_from_slice(&y[3..]);
    let d = system.derivative(0.0, &x);
    let mut out = vec![d[0], d[1], d[powered]];
    out.extend_from_slice(&d[4..]);
    out
}

/// Eigenvalues of the central-difference Jacobian of [`reduced_rates`] at
/// the loaded rest of `model`.
fn jacobian_eigenvalues<const N: usize>(model: &Model) -> Vec<Complex<f64>> {
    let rest = equilibrium(model).unwrap();
    assert!(rest.current_a != 0.0, "a loaded rest: {rest:?}");
    let powered = if rest.current_a > 0.0 { 2 } else { 3 };
    let mut at = vec![rest.position_rad, 0.0, rest.field1_a_m.max(rest.field2_a_m)];
    at.extend_from_slice(&rest.controller_state[..N - 4]);
    let excitation = Default::default();
    let system = DrivenWithStates::new(model, &excitation);
    let n = N - 1;
    let step = |k: usize| {
        if k == 2 {
            1e-6 * model.field_per_ampere()
        } else {
            1e-6
        }
    };
    let rates = |k: usize, sign: f64| {
        let mut y = at.clone();
        y[k] += sign * step(k);
        reduced_rates::<N>(&system, powered, &y)
    };
    let mut j = DMatrix::zeros(n, n);
    for k in 0..n {
        let (fp, fm) = (rates(k, 1.0), rates(k, -1.0));
        for r in 0..n {
            j[(r, k)] = (fp[r] - fm[r]) / (2.0 * step(k));
        }
    }
    j.complex_eigenvalues().iter().copied().collect()
}

#[test]
fn the_exact_poles_under_a_load_are_the_eigenvalues_of_the_full_models_jacobian_at_its_rest() {
    let pid = ["controller.kind=pid", "controller.ki_a_per_rad_s=0.004"];
    let cases: [(&str, Vec<&str>); 8] = [
        ("pd, 0.3 N·m", vec!["load.gravity_moment_n_m=0.3"]),
        ("pd, 0.6 N·m", vec!["load.gravity_moment_n_m=0.6"]),
        (
            "pid, 0.3 N·m",
            [&pid[..], &["load.gravity_moment_n_m=0.3"]].concat(),
        ),
        (
            "pid, 0.6 N·m",
            [&pid[..], &["load.gravity_moment_n_m=0.6"]].concat(),
        ),
        (
            // The clutch 2 side: gravity pulls the other way at θ = 0.
            "pd, θ_0 = −π/2",
            vec![
                "load.gravity_moment_n_m=0.3",
                "load.gravity_offset_rad=-1.5707963267948966",
            ],
        ),
        (
            // The tanh law's slope at H_eq is below ν.
            "pd, tanh yield law",
            vec![
                "fluid.yield_stress.law=tanh",
                "fluid.yield_stress.saturation_pa=2000",
                "load.gravity_moment_n_m=0.3",
            ],
        ),
        (
            "pid, tanh yield law",
            [
                &pid[..],
                &[
                    "fluid.yield_stress.law=tanh",
                    "fluid.yield_stress.saturation_pa=2000",
                    "load.gravity_moment_n_m=0.3",
                ],
            ]
            .concat(),
        ),
        (
            // Resting against a wall with damping, gravity too.
            "pd, wall in contact",
            vec![
                "load.gravity_moment_n_m=0.1",
                "load.wall_position_rad=-0.2",
                "load.wall_stiffness_n_m_per_rad=2",
                "load.wall_damping_n_m_s_per_rad=0.5",
            ],
        ),
    ];
    for (name, settings) in cases {
        let m = model(0.5, 0.06, &settings);
        let linear = LinearLoop::new(&m, Damping::Fluid).unwrap();
        let exact = linear.poles_per_s(1.0);
        let fd = match m.controller().states() {
            0 => jacobian_eigenvalues::<4>(&m),
            1 => jacobian_eigenvalues::<5>(&m),
            s => panic!("{name}: {s} states"),
        };
        // Central differences of step 1e-6 on a smooth field: 1e-6 relative.
        same_spectrum(&exact, &fd, 1e-6).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(!linear.plant().rest.is_origin(), "{name}");
    }
}

#[test]
fn the_torque_slope_at_rest_is_the_yield_laws_and_the_stiffness_gravitys() {
    // Linear yield law: the slope at rest is the unloaded k_T exactly.
    let linear = LinearModel::new(
        &model(0.5, 0.06, &["load.gravity_moment_n_m=0.3"]),
        Damping::Fluid,
    )
    .unwrap();
    assert_eq!(linear.k_t_n_m_per_a, unloaded_k_t());
    // m·cos(θ_eq + θ_0), θ_0 = π/2.
    let theta = linear.rest.position_rad;
    let gravity = 0.3 * (theta + FRAC_PI_2).cos();
    assert!((linear.load_stiffness_n_m_per_rad() - gravity).abs() < 1e-15);
    assert!(gravity > 0.0 && theta < 0.0);
    // tanh law: k_T·(1 − tanh²(ν·H_eq/τ_sat)), H_eq = c·i_eq/λ.
    let tanh = model(
        0.5,
        0.06,
        &[
            "fluid.yield_stress.law=tanh",
            "fluid.yield_stress.saturation_pa=2000",
            "load.gravity_moment_n_m=0.3",
        ],
    );
    let linear = LinearModel::new(&tanh, Damping::Fluid).unwrap();
    let field = tanh.field_per_ampere() * linear.rest.current_a;
    let t = (0.3 * field / 2000.0).tanh();
    let expected = unloaded_k_t() * (1.0 - t * t);
    assert!((linear.k_t_n_m_per_a / expected - 1.0).abs() < 1e-14);
    // About 9 % below at i_eq ≈ 0.48 A.
    assert!(
        expected < 0.95 * unloaded_k_t(),
        "a slope visibly reduced: {expected}"
    );
}

#[test]
fn the_exact_kd_min_under_gravity_is_where_long_runs_from_near_the_rest_change_class() {
    // kp = 0.5, 0.3 N·m: the rest is at θ ≈ −0.88 rad with i ≈ 0.44 A.
    let m = model(0.5, 0.0, &["load.gravity_moment_n_m=0.3"]);
    let exact = LinearLoop::new(&m, Damping::Fluid)
        .unwrap()
        .kd_range()
        .unwrap()
        .kd_min;
    let unloaded = LinearLoop::new(&model(0.5, 0.0, &[]), Damping::Fluid)
        .unwrap()
        .kd_range()
        .unwrap()
        .kd_min;
    assert!(
        exact < 0.97 * unloaded,
        "the load moves kd_min: {exact} vs {unloaded}"
    );
    // From 0.05 rad above the rest the motion stays in the linear regime
    // (the current about 0.44 ± 0.03 A never crosses zero): it decays just
    // above the boundary and grows just below, where the decision shoots
    // for the cycle it grows into.
    let mut options = BoundaryOptions::default();
    options.initial_position_rad = Some(0.05);
    options.tolerance = 2e-5;
    let b = simulated_kd_min(&m, &options).unwrap();
    let BoundaryOutcome::Found {
        oscillating_gain,
        settled_gain,
        ..
    } = b.outcome
    else {
        panic!("{b:?}");
    };
    assert!(
        oscillating_gain < settled_gain && settled_gain - oscillating_gain <= options.tolerance,
        "{b:?}"
    );
    assert!(
        oscillating_gain - options.tolerance <= exact && exact <= settled_gain + options.tolerance,
        "exact {exact} outside the simulated bracket ({oscillating_gain}, {settled_gain})"
    );
}

#[test]
fn a_load_beyond_the_actuator_is_refused_with_the_largest_it_holds() {
    // A PD at kp = 0.5 with a 0.5 A limit: at the limit the clutches hold
    // k_T·0.5 N·m, and the rest is at θ* = −0.5/kp = −1 rad, where gravity
    // takes m·cos(1): m* = k_T·0.5/cos 1.
    let limit = "controller.current_limit_a=0.5";
    let closed_form = unloaded_k_t() * 0.5 / 1f64.cos();
    let at = |m: f64| {
        let g = format!("load.gravity_moment_n_m={m}");
        model(0.5, 0.06, &[limit, &g])
    };
    let largest = largest_gravity_moment_n_m(&at(1.0)).unwrap();
    assert!(
        (largest / closed_form - 1.0).abs() < 1e-12,
        "{largest} vs {closed_form}"
    );
    let refused = LinearModel::new(&at(1.01 * closed_form), Damping::Fluid).unwrap_err();
    let LinearModelError::Rest(RestError::CannotHold {
        key,
        value,
        largest: Some(said),
        ..
    }) = &refused
    else {
        panic!("{refused:?}");
    };
    assert_eq!(*key, "load.gravity_moment_n_m");
    assert_eq!(*value, 1.01 * closed_form);
    assert!((said / closed_form - 1.0).abs() < 1e-12);
    let message = refused.to_string();
    assert!(
        message.contains("load.gravity_moment_n_m")
            && message.contains(&format!("{:.6}", closed_form)),
        "{message}"
    );
    // Just below it the loop holds: the rest needs less than the limit and
    // a long run of the full model comes to it.
    let holds = at(0.99 * closed_form);
    let rest = equilibrium(&holds).unwrap();
    assert!(
        rest.current_a > 0.9 * 0.5 && rest.current_a < 0.5,
        "{rest:?}"
    );
    assert!(LinearLoop::new(&holds, Damping::Fluid).unwrap().stable());
    let (initial_state, controller_state) = displaced_from_rest(&holds, 0.01);
    let scenario = Scenario {
        initial_state,
        controller_state,
        end_s: 400.0,
        ..Scenario::default()
    };
    let x = simulate(&holds, &scenario, &SimulationOptions::default(), |_| {})
        .unwrap()
        .final_state;
    assert!((x[0] - rest.position_rad).abs() < 1e-6, "{x:?} vs {rest:?}");
    // An integrator holds at θ = 0, where gravity takes all of m: m* = k_T·0.5.
    let pid = model(
        0.5,
        0.06,
        &[
            "controller.kind=pid",
            "controller.ki_a_per_rad_s=0.004",
            limit,
            "load.gravity_moment_n_m=1",
        ],
    );
    let largest = largest_gravity_moment_n_m(&pid).unwrap();
    assert!(
        (largest / (unloaded_k_t() * 0.5) - 1.0).abs() < 1e-12,
        "{largest}"
    );
    assert!(matches!(
        margins(&pid, Damping::Fluid),
        Err(e) if e.to_string().contains("load.gravity_moment_n_m = 1 N·m")
    ));
    // Without a limit a PD droops until gravity's lever shortens: no largest.
    assert_eq!(
        largest_gravity_moment_n_m(&model(0.5, 0.06, &["load.gravity_moment_n_m=5"])),
        None
    );
}

#[test]
fn kp_max_under_gravity_takes_each_kps_own_rest() {
    let m = model(0.0, 0.02, &["load.gravity_moment_n_m=0.3"]);
    // kp = 0 holds no load: the bound is scanned over the rests of each kp.
    let kp_max = LinearLoop::kp_max_of(&m, Damping::Fluid).unwrap().unwrap();
    let stable = |kp: f64| {
        LinearLoop::new(&m.with_gains(kp, 0.02).unwrap(), Damping::Fluid)
            .unwrap()
            .stable()
    };
    assert!(
        stable(kp_max * (1.0 - 1e-6)) && !stable(kp_max * (1.0 + 1e-6)),
        "{kp_max}"
    );
    // The loop at one kp, asked at its own kd, gives the same edge.
    let at = LinearLoop::new(&m.with_gains(0.5, 0.02).unwrap(), Damping::Fluid).unwrap();
    assert_eq!(at.kp_max(), Some(kp_max));
}

#[test]
fn a_sampled_pd_under_gravity_is_linearised_about_the_loaded_rest() {
    // As Ts → 0 the sampled loop's exact boundary tends to the continuous
    // one (model.md §11): at 10 µs within 1e-3 of the loaded kd_min, which
    // lies 5 % below the unloaded one.
    let g = "load.gravity_moment_n_m=0.3";
    let kd_min = |settings: &[&str]| {
        LinearLoop::new(&model(0.5, 0.0, settings), Damping::Fluid)
            .unwrap()
            .kd_range()
            .unwrap()
            .kd_min
    };
    let continuous = kd_min(&[g]);
    let sampled = kd_min(&[g, "controller.sample_period_s=0.00001"]);
    assert!(
        (sampled / continuous - 1.0).abs() < 1e-3,
        "{sampled} vs {continuous}"
    );
    assert!(continuous < 0.97 * kd_min(&[]), "{continuous}");
}

#[test]
fn the_harmonic_balance_biases_a_loaded_rest_the_nyquist_diagram_refuses_it_and_a_wall_beyond_the_origin_leaves_both(
) {
    let loaded = model(0.5, 0.01, &["load.gravity_moment_n_m=0.2"]);
    let p = predict(&loaded, &PredictionOptions::default()).unwrap();
    assert!(p.limit_cycle && p.bias.is_some(), "{p:?}");
    let e = nyquist(&loaded, &NyquistOptions::default()).unwrap_err();
    assert!(e.to_string().contains("use predict"), "{e}");
    let away = model(
        0.5,
        0.01,
        &[
            "load.wall_position_rad=0.5",
            "load.wall_stiffness_n_m_per_rad=10",
        ],
    );
    assert!(LinearModel::new(&away, Damping::Fluid)
        .unwrap()
        .rest
        .is_origin());
    assert!(predict(&away, &PredictionOptions::default())
        .unwrap()
        .bias
        .is_none());
    assert!(nyquist(&away, &NyquistOptions::default()).is_ok());
    // A rest on the wall's edge has no linearisation.
    let edge = model(
        0.5,
        0.01,
        &[
            "load.wall_position_rad=0",
            "load.wall_stiffness_n_m_per_rad=10",
        ],
    );
    assert!(matches!(
        LinearModel::new(&edge, Damping::Fluid),
        Err(LinearModelError::Rest(RestError::OnTheWall { .. }))
    ));
}

#[test]
fn without_a_load_the_linearisation_is_the_unloaded_one_to_the_last_bit() {
    let plain = model(0.5, 0.03, &[]);
    let lin = LinearModel::new(&plain, Damping::Fluid).unwrap();
    assert!(lin.rest.is_origin());
    // The unloaded closed forms of model.md §8, written out here.
    let (j, tt, kt, b) = (
        lin.inertia_kg_m2,
        lin.tau_t_s,
        lin.k_t_n_m_per_a,
        lin.b_lin_n_m_s,
    );
    let linear = LinearLoop::new(&plain, Damping::Fluid).unwrap();
    let kd_min = ((j * tt * kt * 0.5 / (j + b * tt) - b) / kt).max(0.0);
    assert_eq!(linear.kd_range().unwrap().kd_min, kd_min);
    assert_eq!(
        linear.kp_max(),
        Some((j + b * tt) * (b + kt * 0.03) / (j * tt * kt))
    );
    assert_eq!(
        lin.characteristic_polynomial(0.5, 0.03, b),
        [j * tt, j + b * tt, b + kt * 0.03, kt * 0.5]
    );
    let s = Complex::new(0.0, 2.0);
    assert_eq!(
        linear.at(2.0),
        Complex::new(0.5, 0.03 * 2.0) * kt / ((s * tt + 1.0) * s * (s * j + b))
    );
    // A wall beyond the motion: the same loop, every answer equal.
    let far = model(
        0.5,
        0.03,
        &[
            "load.wall_position_rad=100",
            "load.wall_stiffness_n_m_per_rad=10",
        ],
    );
    let walled = LinearLoop::new(&far, Damping::Fluid).unwrap();
    assert_eq!(walled.plant(), linear.plant());
    assert_eq!(walled.kd_range(), linear.kd_range());
    assert_eq!(walled.kp_max(), linear.kp_max());
    assert_eq!(walled.poles_per_s(1.0), linear.poles_per_s(1.0));
    assert_eq!(
        margins(&far, Damping::Fluid),
        margins(&plain, Damping::Fluid)
    );
    // And on a sampled loop, the same discrete boundary.
    let rig = ["controller.sample_period_s=0.001"];
    let far_rig = [
        rig[0],
        "load.wall_position_rad=100",
        "load.wall_stiffness_n_m_per_rad=10",
    ];
    let range = |settings: &[&str]| {
        LinearLoop::new(&model(0.5, 0.03, settings), Damping::Fluid)
            .unwrap()
            .kd_range()
    };
    assert_eq!(range(&far_rig), range(&rig));
}
