//! The tracking report on synthetic runs whose answer is known by
//! construction: θ = θ_ref − e(t) with e built from chosen lines.

use super::*;
use crate::model::reference::{Ramp, Reference, Sine};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use std::f64::consts::PI;

/// A slow sine: 0.0437 Hz, 0.1 rad.
const SINE: Sine = Sine {
    offset_rad: 0.0,
    amplitude_rad: 0.1,
    frequency_hz: 0.0437,
    phase_rad: 0.0,
};

/// 600 s at 100 Hz of the sine tracked with error `e(t)`.
fn run(e: impl Fn(f64) -> f64) -> TrackingReport {
    run_over(600.0, Reference::Sine(SINE), e)
}

fn run_over(end_s: f64, reference: Reference, e: impl Fn(f64) -> f64) -> TrackingReport {
    let t: Vec<f64> = (0..=(end_s * 100.0) as usize)
        .map(|k| k as f64 * 0.01)
        .collect();
    let r: Vec<f64> = t.iter().map(|&t| reference.at(t).position_rad).collect();
    let x: Vec<f64> = t.iter().zip(&r).map(|(&t, r)| r - e(t)).collect();
    track(&t, &r, &x, &reference, &TrackingOptions::default()).unwrap()
}

fn w(f: f64) -> f64 {
    2.0 * PI * f
}

#[test]
fn a_sines_error_and_its_harmonics_are_tracking_with_its_rms_and_peak() {
    // The loop's lag and a nonlinearity's odd and even harmonics.
    let f = SINE.frequency_hz;
    let e = |t: f64| {
        0.01 * (w(f) * t + 0.3).sin()
            + 1e-3 * (w(3.0 * f) * t).sin()
            + 2e-4 * (w(2.0 * f) * t).cos()
    };
    let r = run(e);
    assert_eq!(r.class, TrackingClass::Tracking, "{}", r.reason);
    assert_eq!(r.cycle_frequency_hz, None);
    // RMS of three sines over the 300 s read: √(Σ a²/2), to the window's
    // partial period.
    let rms = ((0.01f64.powi(2) + 1e-6 + 4e-8) / 2.0).sqrt();
    assert!(
        (r.rms_error_rad / rms - 1.0).abs() < 5e-3,
        "{}",
        r.rms_error_rad
    );
    let peak = (30_000..=60_000)
        .map(|k| e(k as f64 * 0.01).abs())
        .fold(0.0, f64::max);
    assert!(
        (r.peak_error_rad - peak).abs() < 1e-15,
        "{} {peak}",
        r.peak_error_rad
    );
    assert_eq!((r.settling_s, r.reference_frequency_hz), (300.0, Some(f)));
}

#[test]
fn a_line_the_reference_does_not_have_is_a_cycle_with_its_frequency_and_amplitude() {
    let f = SINE.frequency_hz;
    let e = |t: f64| 0.01 * (w(f) * t).sin() + 0.3 * (w(0.1973) * t + 1.0).sin();
    let r = run(e);
    assert_eq!(r.class, TrackingClass::TrackingWithCycle, "{}", r.reason);
    let frequency = r.cycle_frequency_hz.unwrap();
    assert!((frequency - 0.1973).abs() < 1e-5, "{frequency}");
    assert!((r.cycle_line_amplitude_rad.unwrap() - 0.3).abs() < 1e-3);
    // The cycle's swing, the reference's part taken out.
    assert!((r.cycle_amplitude_rad.unwrap() - 0.3).abs() < 3e-3, "{r:?}");
}

#[test]
fn a_cycle_at_three_halves_of_the_reference_is_entrained_two_periods_long() {
    let f = SINE.frequency_hz;
    let e = |t: f64| 0.01 * (w(f) * t).sin() + 0.2 * (w(1.5 * f) * t).sin().powi(3);
    let r = run(e);
    assert_eq!(r.class, TrackingClass::Entrained, "{}", r.reason);
    assert_eq!((r.locked_periods, r.locked_harmonic), (Some(2), Some(3)));
    assert!((r.cycle_frequency_hz.unwrap() - 1.5 * f).abs() < 1e-5);
}

#[test]
fn a_decaying_transient_is_no_cycle() {
    let f = SINE.frequency_hz;
    // e^{−t/150}: the amplitude falls to e^{−1} across the 300 s read.
    let e = |t: f64| 0.01 * (w(f) * t).sin() + 0.5 * (-t / 150.0).exp() * (w(0.33) * t).sin();
    let r = run(e);
    assert_eq!(r.class, TrackingClass::Tracking, "{}", r.reason);
    assert!(r.reason.contains("a transient"), "{}", r.reason);
}

#[test]
fn a_cycle_locked_at_the_references_own_frequency_is_told_by_its_size() {
    let f = SINE.frequency_hz;
    // Five times the reference's amplitude at f_ref: entrained 1:1; half
    // of it (a loop with |S| = 0.5 there): tracking.
    let big = run(|t| 0.5 * (w(f) * t).sin());
    assert_eq!(big.class, TrackingClass::Entrained, "{}", big.reason);
    assert_eq!(
        (big.locked_periods, big.locked_harmonic),
        (Some(1), Some(1))
    );
    let small = run(|t| 0.05 * (w(f) * t).sin());
    assert_eq!(small.class, TrackingClass::Tracking, "{}", small.reason);
}

#[test]
fn too_few_periods_of_the_reference_are_undetermined() {
    // 150 s read of a 0.0437 Hz sine: 6.6 periods, under 8.
    let r = run_over(300.0, Reference::Sine(SINE), |t| {
        0.3 * (w(0.1973) * t).sin()
    });
    assert_eq!(r.class, TrackingClass::Undetermined, "{}", r.reason);
    assert!(r.reason.contains("run longer"), "{}", r.reason);
}

#[test]
fn a_ramps_steady_error_is_its_mean_and_a_line_on_it_a_cycle() {
    let ramp = Reference::Ramp(Ramp {
        rate_rad_s: 0.1,
        start_s: 0.0,
        end_s: 1000.0,
    });
    let r = run_over(400.0, ramp.clone(), |_| 0.008);
    assert_eq!(r.class, TrackingClass::Tracking, "{}", r.reason);
    assert!((r.mean_error_rad - 0.008).abs() < 1e-12);
    assert_eq!(r.reference_frequency_hz, None);
    let r = run_over(400.0, ramp, |t| 0.008 + 1e-3 * (w(0.2) * t).sin());
    assert_eq!(r.class, TrackingClass::TrackingWithCycle, "{}", r.reason);
    assert!((r.cycle_frequency_hz.unwrap() - 0.2).abs() < 1e-5);
}

#[test]
fn the_threshold_is_the_noise_floors_a_line_above_it_is_found_and_one_below_is_not() {
    // Gaussian noise of 1e-3 rad on the error (seed fixed): over 30 000
    // samples a line of 2e-4 rad stands well above the floor around it, a
    // line of 1e-5 rad does not.
    let mut rng = StdRng::seed_from_u64(24);
    let noise: Vec<f64> = (0..=60_000)
        .map(|_| {
            // Box–Muller.
            let (u, v): (f64, f64) = (rng.random(), rng.random());
            1e-3 * (-2.0 * (1.0 - u).ln()).sqrt() * (2.0 * PI * v).cos()
        })
        .collect();
    let f = SINE.frequency_hz;
    let with = |a: f64| {
        let noise = noise.clone();
        run(move |t| {
            0.01 * (w(f) * t).sin()
                + a * (w(0.1973) * t).sin()
                + noise[(t * 100.0).round() as usize]
        })
    };
    let quiet = with(0.0);
    assert_eq!(quiet.class, TrackingClass::Tracking, "{}", quiet.reason);
    let seen = with(2e-4);
    assert_eq!(
        seen.class,
        TrackingClass::TrackingWithCycle,
        "{}",
        seen.reason
    );
    assert!((seen.cycle_frequency_hz.unwrap() - 0.1973).abs() < 1e-3);
    let unseen = with(1e-5);
    assert_eq!(unseen.class, TrackingClass::Tracking, "{}", unseen.reason);
}

#[test]
fn samples_that_cannot_be_read_are_refused() {
    let t = [0.0, 1.0, 3.0];
    let e = track(
        &t,
        &t,
        &t,
        &Reference::Sine(SINE),
        &TrackingOptions::default(),
    )
    .unwrap_err();
    assert!(e.to_string().contains("interval at t = 0 s is 1 s"), "{e}");
    let t: Vec<f64> = (0..100).map(|k| k as f64).collect();
    let options = TrackingOptions {
        settling_s: Some(200.0),
        ..TrackingOptions::default()
    };
    let e = track(&t, &t, &t, &Reference::Sine(SINE), &options).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("settling_s = 200 is out of range"),
        "{e}"
    );
}
