//! The cycle detection's false-alarm and miss rates, measured on fixed-seed
//! logs (issue 26, item 1; `docs/measurement.md`, "Detection"): white
//! Gaussian noise, noisy sines, and undersampled sines.
//!
//! Each log is 20 s at 1 kHz unless said otherwise (the paper's rig logs at
//! 1 kHz), its noise drawn by Box–Muller from `StdRng::seed_from_u64`.

use mrlc_core::measure::{
    examine_log, CycleClass, CycleOptions, MeasureError, Verdict, WarningKind,
};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use std::f64::consts::PI;

fn normal(rng: &mut StdRng) -> f64 {
    let u1 = 1.0 - rng.random::<f64>();
    let u2 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
}

fn times(samples: usize, rate_hz: f64) -> Vec<f64> {
    (0..samples).map(|i| i as f64 / rate_hz).collect()
}

/// At most this many of `n` Bernoulli(`p`) trials succeed but with a
/// chance of about 10⁻³: np + 3·√(np(1 − p)) + 1 (normal approximation,
/// one above for the discreteness).
fn binomial_allowance(n: usize, p: f64) -> f64 {
    let n = n as f64;
    n * p + 3.0 * (n * p * (1.0 - p)).sqrt() + 1.0
}

/// 200 logs of white Gaussian noise. At the default false-alarm rate
/// (10⁻³) none may be a cycle but by the binomial allowance; and the
/// detection's p-value (its `false_alarm_probability`) must be at most
/// uniform: at each level α, at most 200·α of the logs (plus the allowance)
/// have p ≤ α. Measured (seed 26): 0 false alarms at 10⁻³; p ≤ 0.01 in
/// 0, ≤ 0.05 in 8, ≤ 0.1 in 13, ≤ 0.25 in 42, ≤ 0.5 in 95 of 200.
#[test]
fn false_alarms_on_white_noise_are_within_the_stated_rate() {
    let mut rng = StdRng::seed_from_u64(26);
    let t = times(20_000, 1000.0);
    let n = 200;
    let (mut false_alarms, mut p_values) = (0, Vec::new());
    for _ in 0..n {
        let x: Vec<f64> = t.iter().map(|_| normal(&mut rng)).collect();
        let p = match examine_log(&t, &x, &CycleOptions::default()).unwrap() {
            Verdict::NoCycle(d) => d.false_alarm_probability,
            Verdict::Cycle(m) => {
                false_alarms += 1;
                m.detection.false_alarm_probability
            }
        };
        p_values.push(p);
    }
    let rate = CycleOptions::default().false_alarm_rate;
    assert!(
        false_alarms as f64 <= binomial_allowance(n, rate),
        "{false_alarms} false alarms in {n} noise logs at a stated rate of {rate}"
    );
    for alpha in [0.01, 0.05, 0.1, 0.25, 0.5] {
        let below = p_values.iter().filter(|&&p| p <= alpha).count();
        eprintln!("p <= {alpha}: {below} of {n}");
        assert!(
            below as f64 <= binomial_allowance(n, alpha),
            "{below} of {n} noise logs have p <= {alpha}"
        );
    }
    eprintln!("false alarms at {rate}: {false_alarms} of {n}");
}

/// Issue 26: a sine with noise of σ ≥ 0.2·A was reported at 34–222 Hz in
/// 19 of 23 logs. Over 20 s (20 and 27 periods), at 1 and 1.37 Hz and a
/// random phase, 25 logs each at σ = 0.2·A and 0.5·A: every one is a
/// detected, steady cycle (miss rate 0) whose frequency and amplitude lie
/// within twice their stated uncertainties of the truth. Measured (seed 7):
/// the largest frequency error 1.91σ, the largest amplitude error 0.23σ.
#[test]
fn noisy_sines_are_detected_at_their_frequency_within_two_sigma() {
    let mut rng = StdRng::seed_from_u64(7);
    let t = times(20_000, 1000.0);
    let (mut worst_f, mut worst_a) = (0.0f64, 0.0f64);
    for sigma in [0.2, 0.5] {
        for frequency in [1.0, 1.37] {
            for _ in 0..25 {
                let phase = 2.0 * PI * rng.random::<f64>();
                let x: Vec<f64> = t
                    .iter()
                    .map(|&t| (2.0 * PI * frequency * t + phase).sin() + sigma * normal(&mut rng))
                    .collect();
                let case = format!("σ = {sigma}, {frequency} Hz, phase {phase:.3}");
                let verdict = examine_log(&t, &x, &CycleOptions::default()).unwrap();
                let Verdict::Cycle(m) = verdict else {
                    panic!("{case}: missed: {verdict:?}")
                };
                assert_eq!(m.class, CycleClass::LimitCycle, "{case}: {}", m.reason);
                let f_sigmas = (m.frequency_hz - frequency).abs() / m.frequency_std_hz;
                let a_sigmas = (m.amplitude_rad - 1.0).abs() / m.amplitude_std_rad;
                assert!(
                    f_sigmas <= 2.0,
                    "{case}: {} ± {} Hz",
                    m.frequency_hz,
                    m.frequency_std_hz
                );
                assert!(
                    a_sigmas <= 2.0,
                    "{case}: {} ± {} rad",
                    m.amplitude_rad,
                    m.amplitude_std_rad
                );
                (worst_f, worst_a) = (worst_f.max(f_sigmas), worst_a.max(a_sigmas));
            }
        }
    }
    eprintln!("largest errors: frequency {worst_f:.2} σ, amplitude {worst_a:.2} σ");
}

/// Issue 26: a 1 Hz cycle logged at 2.5 Hz or 4.1 Hz was a cycle of
/// amplitude 0 ± 5.3, or "decaying". Every undersampled log, clean or with
/// noise of σ = 0.2·A, is detected (never "no cycle": the line is there)
/// and refused below 8 samples per period; at 8.5 to 16 it is measured,
/// with a warning, its frequency within 2σ.
#[test]
fn undersampled_logs_are_detected_and_refused_below_eight_samples_per_period() {
    let mut rng = StdRng::seed_from_u64(41);
    for sigma in [0.0, 0.2] {
        for rate in [2.5, 3.0, 4.1, 5.0, 6.0, 7.5, 8.5, 10.0, 16.0] {
            let t = times((60.0 * rate) as usize, rate);
            let x: Vec<f64> = t
                .iter()
                .map(|&t| (2.0 * PI * t + 0.3).sin() + sigma * normal(&mut rng))
                .collect();
            let case = format!("σ = {sigma}, {rate} Hz");
            match examine_log(&t, &x, &CycleOptions::default()) {
                Err(MeasureError::Undersampled {
                    samples_per_period, ..
                }) => assert!(
                    rate < 8.0 && (samples_per_period - rate).abs() < 0.2,
                    "{case}"
                ),
                Ok(Verdict::Cycle(m)) => {
                    assert!(rate > 8.0, "{case}: measured: {}", m.reason);
                    let few = m
                        .warnings
                        .iter()
                        .any(|w| w.kind == WarningKind::FewSamplesPerPeriod);
                    assert!(few, "{case}: {:?}", m.warnings);
                    assert!(
                        (m.frequency_hz - 1.0).abs() <= 2.0 * m.frequency_std_hz,
                        "{case}"
                    );
                }
                other => panic!("{case}: {other:?}"),
            }
        }
    }
}
