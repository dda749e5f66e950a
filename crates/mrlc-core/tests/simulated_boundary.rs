//! The boundary by simulation: bisection with the full model.

use mrlc_core::boundary::BoundaryOutcome;
use mrlc_core::boundary::SimulatedBoundary;
use mrlc_core::linear::conditions::{hurwitz_kd_min, hurwitz_kp_max};
use mrlc_core::prelude::*;

/// The (oscillating, settled) ends of a found boundary's final bracket.
fn found(b: &SimulatedBoundary) -> (f64, f64) {
    match b.outcome {
        BoundaryOutcome::Found {
            oscillating_gain,
            settled_gain,
            ..
        } => (oscillating_gain, settled_gain),
        _ => panic!("{b:?}"),
    }
}

#[test]
fn kp_max_brackets_the_exact_fluid_boundary() {
    // Below the roll-off T = T_y − 2℘2·θ̇ exactly, so the full model's
    // boundary is the linear one with b + 2℘2 (to the bisection tolerance).
    let model = Preset::paper().model().unwrap();
    let lin = LinearModel::new(&model, Damping::Fluid).unwrap();
    let exact = hurwitz_kp_max(&lin, 0.02);
    let options = BoundaryOptions::default();
    let b = simulated_kp_max(&model.with_gains(0.0, 0.02).unwrap(), &options).unwrap();
    let (oscillating, settled) = found(&b);
    assert!(settled < oscillating && oscillating - settled <= options.tolerance);
    assert!(
        settled - options.tolerance <= exact && exact <= oscillating + options.tolerance,
        "{b:?} vs {exact}"
    );
    assert_eq!(
        b.simulations,
        b.probes.len(),
        "no probe needed a longer run"
    );
}

#[test]
fn a_gain_that_settles_at_zero_kd_reports_kd_min_zero() {
    let model = Preset::paper().model().unwrap();
    let lin = LinearModel::new(&model, Damping::Fluid).unwrap();
    assert_eq!(hurwitz_kd_min(&lin, 0.1), 0.0);
    let b = simulated_kd_min(
        &model.with_gains(0.1, 0.0).unwrap(),
        &BoundaryOptions::default(),
    )
    .unwrap();
    assert_eq!(b.outcome, BoundaryOutcome::SettledAtZero, "{b:?}");
    assert_eq!(b.gain(), Some(0.0));
}

#[test]
fn too_short_runs_from_a_small_start_are_decided_by_orbits_not_guessed() {
    // From θ = 0.5 rad just below kd_min the motion grows too slowly to reach
    // the cycle in 100 s: the run alone is undetermined (growing
    // exponentially). The decision shoots for the cycle from a large
    // deflection and finds it stable, so the search still brackets the exact
    // boundary (model.md §8, fluid damping) to its tolerance.
    use mrlc_core::decide::DecidedBy;
    let model = Preset::paper()
        .model()
        .unwrap()
        .with_gains(0.5, 0.0)
        .unwrap();
    let mut options = BoundaryOptions::default();
    options.bracket = Some((0.0236, 0.0240));
    options.initial_position_rad = Some(0.5);
    options.scenario.end_s = 100.0;
    options.max_end_s = 100.0;
    let b = simulated_kd_min(&model, &options).unwrap();
    let exact = kd_min(&model, Method::Exact(Damping::Fluid)).unwrap();
    let (oscillating_gain, settled_gain) = found(&b);
    assert!(
        oscillating_gain <= exact && exact <= settled_gain,
        "{b:?} vs {exact}"
    );
    assert!(
        b.probes
            .iter()
            .any(|p| p.decided_by == DecidedBy::Orbit && p.class == Class::LimitCycle),
        "{b:?}"
    );
    assert!(b.probes.iter().all(|p| p.class != Class::Undetermined));
}

#[test]
fn slow_linear_decay_just_above_the_boundary_is_converged_not_a_cycle() {
    // Found while building the describing-function analysis: kp = 1, kd = 0.08794 is above the exact
    // boundary 0.08779 (the origin is stable), and from θ = 0.5 rad over
    // 200 s the amplitude changes by less than 1e-3 per period, which a
    // classifier with a tolerance on |g − 1| alone reads as a settled cycle.
    // The classifier recognises the pure exponential instead.
    let model = Preset::paper()
        .model()
        .unwrap()
        .with_gains(1.0, 0.08794)
        .unwrap();
    let lin = LinearModel::new(&model, Damping::Fluid).unwrap();
    assert!(lin.hurwitz_stable(1.0, 0.08794));
    let scenario = Scenario {
        end_s: 200.0,
        ..Scenario::default()
    };
    let sim = simulate(&model, &scenario, &SimulationOptions::default(), |_| {}).unwrap();
    let c = classify(&sim, &ClassifierOptions::default());
    assert_eq!(c.class, Class::Converged, "{c:?}");
    assert!(c.growth_per_period.unwrap() > 0.999, "{c:?}");
}

#[test]
fn a_saturating_law_slow_decay_is_not_read_as_a_cycle() {
    // With a tanh yield law (τ_sat = 3000 Pa, so the cycle's field saturates)
    // runs just above the exact boundary decay slowly at an amplitude-
    // dependent rate, which Aitken's extrapolation read as "approaching a
    // cycle": the simulated kd_min came out 3.5 % above the exact one
    // (0.02467 against 0.02384). Decided by orbits, it brackets the exact
    // boundary (the origin's linearisation uses the law's slope at H = 0).
    let preset = Preset::paper()
        .with_settings(&[
            "fluid.yield_stress.law=tanh".parse().unwrap(),
            "fluid.yield_stress.saturation_pa=3000".parse().unwrap(),
        ])
        .unwrap();
    let model = preset.model().unwrap().with_gains(0.5, 0.0).unwrap();
    let exact = kd_min(&model, Method::Exact(Damping::Fluid)).unwrap();
    let b = simulated_kd_min(&model, &BoundaryOptions::default()).unwrap();
    let (oscillating_gain, settled_gain) = found(&b);
    assert!(
        oscillating_gain <= exact && exact <= settled_gain,
        "{b:?} vs {exact}"
    );
}
