//! The boundary by simulation (issue 3): bisection with the full model.

use mrlc_core::analysis::conditions::{hurwitz_kd_min, hurwitz_kp_max};
use mrlc_core::analysis::simulated_boundary::{
    simulated_boundary, BoundaryOptions, BoundaryStatus, SearchedGain,
};
use mrlc_core::analysis::{Damping, LinearModel};
use mrlc_core::{Class, Preset};

#[test]
fn kp_max_brackets_the_exact_fluid_boundary() {
    // Below the roll-off T = T_y − 2℘2·θ̇ exactly, so the full model's
    // boundary is the linear one with b + 2℘2 (to the bisection tolerance).
    let model = Preset::paper().model().unwrap();
    let lin = LinearModel::new(&model, Damping::Fluid).unwrap();
    let exact = hurwitz_kp_max(&lin, 0.02);
    let options = BoundaryOptions::with_bracket(0.5 * exact, 2.0 * exact);
    let b = simulated_boundary(
        &model,
        SearchedGain::Kp {
            kd_a_s_per_rad: 0.02,
        },
        &options,
    )
    .unwrap();
    assert_eq!(b.status, BoundaryStatus::Found, "{b:?}");
    let (settled, oscillating) = (b.settled_gain.unwrap(), b.oscillating_gain.unwrap());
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
    let b = simulated_boundary(
        &model,
        SearchedGain::Kd { kp_a_per_rad: 0.1 },
        &BoundaryOptions::with_bracket(0.0, 0.01),
    )
    .unwrap();
    assert_eq!(b.status, BoundaryStatus::SettledAtZero, "{b:?}");
    assert_eq!(b.gain, Some(0.0));
}

#[test]
fn too_short_runs_from_a_small_start_are_reported_undetermined_not_guessed() {
    // From θ = 0.5 rad just below kd_min the motion grows too slowly to reach
    // the cycle in 100 s: the probe must come back undetermined.
    let model = Preset::paper().model().unwrap();
    let mut options = BoundaryOptions::with_bracket(0.0236, 0.0240);
    options.initial_position_rad = Some(0.5);
    options.scenario.end_s = 100.0;
    options.max_end_s = 100.0;
    let b = simulated_boundary(&model, SearchedGain::Kd { kp_a_per_rad: 0.5 }, &options).unwrap();
    assert_eq!(b.status, BoundaryStatus::Undetermined, "{b:?}");
    assert!(b.gain.is_none());
    assert!(b.probes.iter().any(|p| p.class == Class::Undetermined));
}

#[test]
fn issue3_slow_linear_decay_just_above_the_boundary_is_converged_not_a_cycle() {
    // Found while building issue 3: kp = 1, kd = 0.08794 is above the exact
    // boundary 0.08779 (the origin is stable), and from θ = 0.5 rad over
    // 200 s the amplitude changes by less than 1e-3 per period, which a
    // classifier with a tolerance on |g − 1| alone reads as a settled cycle.
    // The classifier recognises the pure exponential instead.
    use mrlc_core::{classify, ClassifierOptions, Scenario, SimulationOptions};
    let model = Preset::paper().model().unwrap().with_gains(1.0, 0.08794);
    let lin = LinearModel::new(&model, Damping::Fluid).unwrap();
    assert!(lin.hurwitz_stable(1.0, 0.08794));
    let scenario = Scenario {
        end_s: 200.0,
        ..Scenario::default()
    };
    let sim =
        mrlc_core::simulate(&model, &scenario, &SimulationOptions::default(), |_| {}).unwrap();
    let c = classify(&sim, &ClassifierOptions::default());
    assert_eq!(c.class, Class::Converged, "{c:?}");
    assert!(c.growth_per_period.unwrap() > 0.999, "{c:?}");
}
