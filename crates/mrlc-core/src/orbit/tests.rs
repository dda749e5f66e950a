//! Checks of shooting and continuation against independent computations:
//! long simulations (the brute-force path), the exact Hurwitz boundary of
//! the linear model, and the orbit's own consistency (trivial multiplier,
//! return-map multipliers against the monodromy's).

use super::*;
use crate::classify::{classify, Class, ClassifierOptions};
use crate::linear::conditions::hurwitz_kp_max;
use crate::linear::{Damping, LinearModel};
use crate::preset::{Key, Preset};
use crate::simulate::{simulate, Scenario, SimulationOptions};

use crate::test_models::paper;

fn relative(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// The acceptance check: the shooting orbit is the settled cycle of a
/// long simulation (600 s from the paper's initial state, rtol 1e-11; the
/// classifier averages the last 3 periods), period and amplitude within
/// 1e-6 relative; and the orbit returns to itself to the integrator
/// tolerance (residual ≤ 1e-9 scaled units, the Newton stopping test, at
/// rtol 1e-11).
#[test]
fn orbit_matches_the_settled_cycle_of_a_long_simulation() {
    for (kp, kd) in [(0.5, 0.0), (0.5, 0.01)] {
        let model = paper(kp, kd);
        let orbit = find_orbit(&model, &ShootingOptions::default()).unwrap();
        let options = SimulationOptions {
            rtol: 1e-11,
            atol: 1e-12,
            ..SimulationOptions::default()
        };
        let scenario = Scenario {
            end_s: 600.0,
            ..Scenario::default()
        };
        let sim = simulate(&model, &scenario, &options, |_| {}).unwrap();
        let c = classify(&sim, &ClassifierOptions::default());
        assert_eq!(c.class, Class::LimitCycle, "{c:?}");
        let (period, amplitude) = (c.period_s.unwrap(), c.amplitude_rad.unwrap());
        eprintln!(
            "kp {kp} kd {kd}: period {} s (simulation {period}, rel {:.1e}), amplitude {} rad (simulation {amplitude}, rel {:.1e}), residual {:.1e}, |μ−1| {:.1e}",
            orbit.period_s,
            relative(orbit.period_s, period),
            orbit.amplitude_rad,
            relative(orbit.amplitude_rad, amplitude),
            orbit.return_residual,
            orbit.trivial_multiplier_error
        );
        assert!(
            relative(orbit.period_s, period) < 1e-6,
            "kd {kd}: period {} vs simulated {period}",
            orbit.period_s
        );
        assert!(
            relative(orbit.amplitude_rad, amplitude) < 1e-6,
            "kd {kd}: amplitude {} vs simulated {amplitude}",
            orbit.amplitude_rad
        );
        assert!(orbit.return_residual <= 1e-9, "{}", orbit.return_residual);
        // The orbit is symmetric (θ, θ̇, H1, H2) → (−θ, −θ̇, H2, H1).
        assert!(relative(-orbit.position_min_rad, orbit.position_max_rad) < 1e-8);
        assert!(relative(-orbit.velocity_min_rad_s, orbit.velocity_max_rad_s) < 1e-6);
    }
}

/// Paper Figs. 11–12 (kp 0.5 with kd 0 and 0.01) are stable limit cycles:
/// one multiplier is 1 within 1e-6 (the flow direction), the others are
/// inside the unit circle, and they agree with the return map's.
#[test]
fn multipliers_of_the_papers_limit_cycles() {
    for (kp, kd) in [(0.5, 0.0), (0.5, 0.01)] {
        let orbit = find_orbit(&paper(kp, kd), &ShootingOptions::default()).unwrap();
        assert!(
            orbit.trivial_multiplier_error < 1e-6,
            "kd {kd}: |μ − 1| = {}",
            orbit.trivial_multiplier_error
        );
        assert!(orbit.stable);
        assert!(orbit.max_nontrivial_multiplier_modulus < 1.0);
        let mut nontrivial: Vec<f64> = orbit
            .multipliers
            .iter()
            .filter(|m| m.distance_to_one() > 1e-3)
            .map(|m| m.modulus())
            .collect();
        assert_eq!(nontrivial.len(), 3);
        nontrivial.sort_by(|a, b| b.total_cmp(a));
        // The dominant one is well conditioned; the two tiny ones are at the
        // level of the integration error.
        let dominant = orbit.return_map_multipliers[0].modulus();
        assert!(
            relative(nontrivial[0], dominant) < 1e-5,
            "{nontrivial:?} vs {dominant}"
        );
    }
}

/// A settled cycle is the attractor: the dominant multiplier predicts how
/// fast a simulation's amplitude error shrinks, so a simulation started on
/// the orbit stays on it for 20 periods to within 1e-8 of the amplitude.
#[test]
fn a_simulation_started_on_the_orbit_stays_on_it() {
    let model = paper(0.5, 0.0);
    let orbit = find_orbit(&model, &ShootingOptions::default()).unwrap();
    let p = orbit.fixed_point;
    let scenario = Scenario {
        initial_state: [p.position_rad, 0.0, p.field1_a_m, p.field2_a_m],
        end_s: 20.0 * orbit.period_s + 1.0,
        ..Scenario::default()
    };
    let options = SimulationOptions {
        rtol: 1e-11,
        atol: 1e-12,
        ..SimulationOptions::default()
    };
    let sim = simulate(&model, &scenario, &options, |_| {}).unwrap();
    let maxima: Vec<_> = sim.extrema.iter().filter(|e| e.maximum).collect();
    assert!(maxima.len() >= 20);
    for (n, m) in maxima.iter().enumerate() {
        assert!(
            relative(m.position_rad, p.position_rad) < 1e-8,
            "maximum {n}: {m:?}"
        );
        let expected = (n + 1) as f64 * orbit.period_s;
        assert!(
            (m.time_s - expected).abs() < 1e-7 * expected,
            "maximum {n}: {m:?}"
        );
    }
}

/// No cycle where the paper's Fig. 12 (kd = 0.026) settles: the warm-up
/// decays and shooting says so with a typed error.
#[test]
fn no_orbit_where_the_loop_settles() {
    let err = find_orbit(&paper(0.5, 0.03), &ShootingOptions::default()).unwrap_err();
    assert!(
        matches!(
            err,
            OrbitError::NoOscillation { .. } | OrbitError::ShrankIntoEquilibrium { .. }
        ),
        "{err}"
    );
}

#[test]
fn bad_options_are_refused_with_their_field() {
    let options = ShootingOptions {
        rtol: -1.0,
        ..ShootingOptions::default()
    };
    match find_orbit(&paper(0.5, 0.0), &options) {
        Err(OrbitError::OutOfRange(e)) => assert_eq!(e.field, "rtol"),
        other => panic!("{other:?}"),
    }
}

/// Continuation in kp from 0.35 to 2 (kd 0) reaches the end; each point is a
/// converged, stable orbit and the end point equals a direct shooting at
/// kp = 2 (within 1e-8 relative).
#[test]
fn continuation_in_kp_reaches_the_end_and_matches_direct_shooting() {
    let branch = continue_orbit(
        &Preset::paper().with_gains(0.35, 0.0).unwrap(),
        &Key::Kp,
        0.35,
        2.0,
        &ContinuationOptions::default(),
    )
    .unwrap();
    assert_eq!(branch.end, BranchEnd::ReachedEnd);
    let last = branch.points.last().unwrap();
    assert_eq!(last.parameter_value, 2.0);
    let values: Vec<f64> = branch.points.iter().map(|p| p.parameter_value).collect();
    assert!(values.windows(2).all(|w| w[1] > w[0]), "{values:?}");
    for p in &branch.points {
        assert!(p.orbit.return_residual <= 1e-9);
        assert!(
            p.orbit.trivial_multiplier_error < 1e-6,
            "{}",
            p.parameter_value
        );
        assert!(p.orbit.stable, "{}", p.parameter_value);
    }
    let direct = find_orbit(&paper(2.0, 0.0), &ShootingOptions::default()).unwrap();
    assert!(relative(last.orbit.period_s, direct.period_s) < 1e-8);
    assert!(relative(last.orbit.amplitude_rad, direct.amplitude_rad) < 1e-8);
}

/// Downwards from kp = 0.35 the branch ends at the loss of stability of the
/// equilibrium: the system is exactly linear while the velocity stays below
/// the roll-off, so at the Hurwitz boundary kp_max (fluid damping) a family
/// of linear-centre orbits of every small amplitude exists, and the branch
/// runs down it into the equilibrium. Its parameter is the exact
/// Routh–Hurwitz kp_max of `analysis::conditions` (independent code) to 1e-6.
#[test]
fn continuation_down_in_kp_shrinks_into_the_equilibrium_at_the_hurwitz_boundary() {
    let branch = continue_orbit(
        &Preset::paper().with_gains(0.35, 0.0).unwrap(),
        &Key::Kp,
        0.35,
        0.2,
        &ContinuationOptions::default(),
    )
    .unwrap();
    let linear = LinearModel::new(&paper(0.35, 0.0), Damping::Fluid).unwrap();
    let kp_max = hurwitz_kp_max(&linear, 0.0);
    match branch.end {
        BranchEnd::ShrankIntoEquilibrium {
            parameter_value, ..
        } => assert!(
            relative(parameter_value, kp_max) < 1e-6,
            "branch ends at {parameter_value}, Hurwitz kp_max {kp_max}"
        ),
        other => panic!("{other:?}"),
    }
}

#[test]
fn folds_are_where_the_parameter_turns_back() {
    // A synthetic branch 0 → 1 → 2 → 1.5 → 1: one fold at 2.
    let model = Preset::paper()
        .model()
        .unwrap()
        .with_gains(0.5, 0.0)
        .unwrap();
    let orbit = find_orbit(&model, &ShootingOptions::default()).unwrap();
    let point = |v: f64| BranchPoint {
        parameter_value: v,
        orbit: orbit.clone(),
        step: 0.1,
    };
    let points: Vec<BranchPoint> = [0.0, 1.0, 2.0, 1.5, 1.0].map(point).into();
    let f = folds(&points, 2.0);
    assert_eq!(f.len(), 1);
    assert_eq!(f[0].parameter_value, 2.0);
    assert!(folds(&points[..3], 2.0).is_empty());
    // A zig-zag in the last digits is not a fold.
    let zigzag: Vec<BranchPoint> = [1.0, 1.0 + 1e-12, 1.0].map(point).into();
    assert!(folds(&zigzag, 2.0).is_empty());
}
