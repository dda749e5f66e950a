//! The biased (dual-input) harmonic balance about a loaded rest
//! (prediction/biased.rs, model.md §13) against the exact orbits by
//! shooting (independent: the full model, no harmonic truncation), at
//! kp = 0.5 A/rad below the loaded kd_min (docs/analysis.md has the table):
//!
//! ```sh
//! cargo test --release -p mrlc-core --test biased_prediction -- --nocapture
//! ```
//!
//! Targets: those the unloaded prediction is held to against simulation
//! (docs/validation.md: frequency within 5 %, amplitude within 15 %; the
//! unloaded default meets them on its whole grid, at kp = 0.5 within
//! 0.4 % and 1.9 %).

use mrlc_core::model::Model;
use mrlc_core::orbit::{find_orbit, ShootingOptions};
use mrlc_core::prediction::{predict, Prediction, PredictionOptions, Validity};
use mrlc_core::report::orbit::orbit_waveform;
use mrlc_core::test_models::paper_with;
use std::f64::consts::PI;

const KDS: [f64; 4] = [0.005, 0.01, 0.015, 0.02];

fn model(moment: f64, kd: f64) -> Model {
    let setting = format!("load.gravity_moment_n_m={moment}");
    paper_with(0.5, kd, &[&setting]).model().unwrap()
}

/// The exact orbit's period (s), half peak-to-peak (rad), time mean (rad)
/// and first harmonic (rad) of θ.
fn orbit(model: &Model) -> (f64, f64, f64, f64) {
    let o = find_orbit(model, &ShootingOptions::default()).unwrap();
    assert!(o.stable, "{o:?}");
    let rows = orbit_waveform(model, &o).unwrap();
    let w = 2.0 * PI / o.period_s;
    let (mut mean, mut s, mut c) = (0.0, 0.0, 0.0);
    for p in rows.windows(2) {
        let dt = p[1].time_s - p[0].time_s;
        let f = |r: &mrlc_core::report::orbit::WaveformRow| {
            let th = r.position_rad;
            [th, th * (w * r.time_s).sin(), th * (w * r.time_s).cos()]
        };
        let (a, b) = (f(&p[0]), f(&p[1]));
        mean += 0.5 * (a[0] + b[0]) * dt;
        s += 0.5 * (a[1] + b[1]) * dt;
        c += 0.5 * (a[2] + b[2]) * dt;
    }
    let first = 2.0 * s.hypot(c) / o.period_s;
    (o.period_s, o.amplitude_rad, mean / o.period_s, first)
}

/// (period error, amplitude error) in %, and the mean's error in % of X.
fn errors(p: &Prediction, (period, half_pp, mean, _): (f64, f64, f64, f64)) -> (f64, f64, f64) {
    let predicted_period = 2.0 * PI / p.frequency_rad_s.unwrap();
    let x = p.amplitude_rad.unwrap();
    let theta_m = p.bias.as_ref().unwrap().mean_position_rad;
    (
        100.0 * (predicted_period / period - 1.0),
        100.0 * (x / half_pp - 1.0),
        100.0 * (theta_m - mean) / x,
    )
}

#[test]
fn under_a_light_load_the_biased_balance_follows_the_exact_orbits() {
    println!("| m·g·l_c (N·m) | kd (A·s/rad) | T orbit (s) | X orbit (rad) | mean orbit (rad) | T predicted | X predicted | θ_m predicted | T error (%) | X error (%) | mean error (% of X) | 2nd harmonic ratio | flags |");
    println!("|---|---|---|---|---|---|---|---|---|---|---|---|---|");
    for moment in [0.05, 0.1, 0.2, 0.3] {
        for kd in KDS {
            let m = model(moment, kd);
            let o = orbit(&m);
            let p = predict(&m, &PredictionOptions::default()).unwrap();
            assert!(p.limit_cycle && p.stable == Some(true), "{p:?}");
            let b = p.bias.as_ref().unwrap();
            let (et, ex, em) = errors(&p, o);
            let flags: Vec<&str> = p.validity.iter().map(Validity::as_str).collect();
            println!(
                "| {moment} | {kd} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {et:+.1} | {ex:+.1} | {em:+.1} | {:.3} | {} |",
                o.0,
                o.1,
                o.2,
                2.0 * PI / p.frequency_rad_s.unwrap(),
                p.amplitude_rad.unwrap(),
                b.mean_position_rad,
                b.second_harmonic_ratio,
                if flags.is_empty() { "-".into() } else { flags.join(", ") }
            );
            if p.confident {
                // Within the unloaded prediction's targets, and the mean
                // within 5 % of the amplitude.
                assert!(
                    et.abs() < 5.0 && ex.abs() < 15.0 && em.abs() < 5.0,
                    "{moment}, {kd}: {et} {ex} {em}"
                );
            } else {
                // The flag is raised where the first harmonic misses a
                // target: the orbit's second harmonic is what moves it.
                assert!(p.validity.contains(&Validity::SecondHarmonicLarge), "{p:?}");
                assert!(
                    et.abs() > 5.0 || ex.abs() > 15.0,
                    "{moment}, {kd}: {et} {ex}"
                );
            }
            // The light loads are inside the balance's ground.
            assert_eq!(p.confident, moment <= 0.1, "{moment}, {kd}: {p:?}");
        }
    }
}

#[test]
fn at_a_vanishing_load_the_biased_balance_is_the_unbiased_one() {
    let options = PredictionOptions::default();
    for kd in [0.0, 0.01, 0.02] {
        let unbiased = predict(&model(0.0, kd), &options).unwrap();
        let biased = predict(&model(1e-9, kd), &options).unwrap();
        assert!(unbiased.bias.is_none());
        let b = biased.bias.as_ref().expect("a loaded rest");
        let rel = |x: Option<f64>, y: Option<f64>| (x.unwrap() / y.unwrap() - 1.0).abs();
        assert!(
            rel(biased.frequency_rad_s, unbiased.frequency_rad_s) < 1e-7,
            "{biased:?} vs {unbiased:?}"
        );
        assert!(
            rel(biased.amplitude_rad, unbiased.amplitude_rad) < 1e-7,
            "{biased:?} vs {unbiased:?}"
        );
        assert!(b.mean_position_rad.abs() < 1e-6, "{b:?}");
        assert_eq!(biased.stable, unbiased.stable);
    }
}

#[test]
fn an_integrator_solves_for_the_mean_current_and_holds_the_mean_at_the_reference() {
    let m = paper_with(
        0.5,
        0.01,
        &[
            "controller.kind=pid",
            "controller.ki_a_per_rad_s=0.2",
            "load.gravity_moment_n_m=0.05",
        ],
    )
    .model()
    .unwrap();
    let p = predict(&m, &PredictionOptions::default()).unwrap();
    let b = p.bias.as_ref().unwrap();
    assert_eq!(b.solved_for, "mean_current_a");
    assert_eq!(b.mean_position_rad, 0.0);
    assert!(b.current_crosses_zero, "{b:?}");
    assert!(b.residual < 1e-10, "{b:?}");
}

#[test]
fn a_frozen_field_roll_off_is_refused_about_a_loaded_rest_naming_the_option() {
    let mut options = PredictionOptions::default();
    options.roll_off = mrlc_core::prediction::RollOffModel::ClutchLaw;
    let e = predict(&model(0.2, 0.01), &options).unwrap_err();
    let text = e.to_string();
    assert!(
        text.contains("roll_off = clutch_law") && text.contains("clutch_law_along_cycle"),
        "{text}"
    );
    // Unloaded, it is taken as before.
    assert!(predict(&model(0.0, 0.01), &options).is_ok());
}

#[test]
fn friction_and_a_reached_wall_are_flagged() {
    let friction = paper_with(
        0.5,
        0.01,
        &[
            "load.gravity_moment_n_m=0.1",
            "load.coulomb_friction_n_m=0.01",
            "load.stiction_n_m=0.01",
        ],
    )
    .model()
    .unwrap();
    let p = predict(&friction, &PredictionOptions::default()).unwrap();
    assert!(p.validity.contains(&Validity::FrictionLeftOut), "{p:?}");
    assert!(!p.confident);
    assert!(p
        .bias
        .unwrap()
        .left_out
        .iter()
        .any(|s| s.contains("friction")));
    let wall = paper_with(
        0.5,
        0.01,
        &[
            "load.gravity_moment_n_m=0.1",
            "load.wall_position_rad=1.5",
            "load.wall_stiffness_n_m_per_rad=5",
        ],
    )
    .model()
    .unwrap();
    let p = predict(&wall, &PredictionOptions::default()).unwrap();
    assert!(p.validity.contains(&Validity::WallReached), "{p:?}");
}
