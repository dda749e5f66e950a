//! The harmonic balance of the sampled loop (model.md §11, docs/analysis.md):
//! the controller's fundamental C(jω) with the hold, the delay, the
//! differencing, the filter and the driver lag in the along-cycle balance.
//!
//! The checks are (a) the limit Ts → 0, (b) the characteristic equation at
//! the predicted cycle with C(jω) and N(A, ω) recomputed here from their
//! definitions, (c) the direction a pure phase lag must move the cycle, and
//! (d) long simulations of the sampled loop itself.

use mrlc_core::linear::LinearLoop;
use mrlc_core::model::clock::{Driver, Encoder, VelocitySource};
use mrlc_core::prediction::cycle_roll_off::{CycleField, CycleRollOff};
use mrlc_core::prediction::describing::{DescribingOptions, DescribingRules};
use mrlc_core::prediction::Validity;
use mrlc_core::prelude::*;
use nalgebra::Complex;
use std::f64::consts::PI;

/// The paper preset at (kp, kd) with a sampled controller.
fn sampled(kp: f64, kd: f64, ts: f64, delay: f64) -> Preset {
    let mut p = Preset::paper();
    p.controller.kp_a_per_rad = kp;
    p.controller.kd_a_s_per_rad = kd;
    p.controller.sample_period_s = Some(ts);
    p.controller.delay_s = Some(delay);
    p
}

fn predicted(preset: &Preset) -> Prediction {
    predict(&preset.model().unwrap(), &PredictionOptions::default()).unwrap()
}

fn cycle(p: &Prediction) -> (f64, f64) {
    assert!(p.limit_cycle, "{p:?}");
    (p.frequency_hz.unwrap(), p.amplitude_rad.unwrap())
}

/// C(jω) written from model.md §11 term by term, in the direct (cancelling)
/// form of the hold, independent of the library's.
fn controller_gain(preset: &Preset, omega: f64) -> Complex<f64> {
    let c = &preset.controller;
    let ts = c.sample_period_s.unwrap();
    let j = Complex::new(0.0, 1.0);
    let z = (-j * omega * ts).exp();
    let one = Complex::new(1.0, 0.0);
    let hold = (one - z) / (j * omega * ts);
    let velocity = match c.velocity {
        VelocitySource::Model => j * omega,
        VelocitySource::Difference => (one - z) / ts,
    };
    let filter = c.velocity_filter_hz.map_or(one, |f| {
        let a = (-2.0 * PI * f * ts).exp();
        (1.0 - a) / (one - a * z)
    });
    let delay = (-j * omega * c.delay_s.unwrap_or(0.0)).exp();
    let driver = preset.driver.map_or(one, |d| {
        one / (one + j * omega / (2.0 * PI * d.bandwidth_hz))
    });
    (c.kp_a_per_rad + c.kd_a_s_per_rad * velocity * filter) * hold * delay * driver
}

#[test]
fn a_vanishing_sample_period_gives_the_continuous_prediction() {
    // Ts = 10 µs, d = 0: the hold's lag ωTs/2 is 6e-6 rad at 0.2 Hz.
    // Tolerance 1e-3 relative, as the issue asks.
    for (kp, kd) in [(0.5, 0.0), (0.5, 0.01), (1.0, 0.02)] {
        let continuous = {
            let mut p = Preset::paper();
            p.controller.kp_a_per_rad = kp;
            p.controller.kd_a_s_per_rad = kd;
            predicted(&p)
        };
        let s = predicted(&sampled(kp, kd, 1e-5, 0.0));
        let ((f0, a0), (f1, a1)) = (cycle(&continuous), cycle(&s));
        assert!(
            (f1 / f0 - 1.0).abs() < 1e-3,
            "kp {kp} kd {kd}: {f1} vs {f0} Hz"
        );
        assert!(
            (a1 / a0 - 1.0).abs() < 1e-3,
            "kp {kp} kd {kd}: {a1} vs {a0} rad"
        );
        assert_eq!(s.stable, continuous.stable);
        assert_eq!(s.validity, continuous.validity);
        assert_eq!(s.hurwitz_stable, continuous.hurwitz_stable);
    }
}

/// The complex characteristic function (jωJ + B)·jω·(jωτ_T + 1) + k_T·C(jω)
/// at (A, ω), B = b_lin − N(A, ω) with N from the field of the current
/// phasor of the test's own C(jω).
fn characteristic(preset: &Preset, a: f64, w: f64) -> Complex<f64> {
    characteristic_with_damping(preset, a, w).0
}

/// The characteristic function at (A, ω) and the damping B in it.
fn characteristic_with_damping(preset: &Preset, a: f64, w: f64) -> (Complex<f64>, Complex<f64>) {
    let model = preset.model().unwrap();
    let c = controller_gain(preset, w);
    let lin = LinearModel::new(&model, Damping::Fluid).unwrap();
    let (re, im) = CycleRollOff {
        model: &model,
        field: CycleField::from_current_phasor(&model, c.norm(), c.arg(), a / w, w),
        velocity_amplitude_rad_s: a,
    }
    .describing(&DescribingRules::new(&DescribingOptions::default()));
    let b = Complex::new(lin.b_lin_n_m_s - re.gain, -im.gain);
    let s = Complex::new(0.0, w);
    let (j, tt, kt) = (lin.inertia_kg_m2, lin.tau_t_s, lin.k_t_n_m_per_a);
    ((s * j + b) * s * (s * tt + 1.0) + kt * c, b)
}

/// Bisection of f on [lo, hi] (which must bracket a sign change) to 60 halvings.
fn bisect(mut f: impl FnMut(f64) -> f64, mut lo: f64, mut hi: f64) -> f64 {
    let f_lo = f(lo);
    assert!((f_lo < 0.0) != (f(hi) < 0.0), "no bracket on [{lo}, {hi}]");
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if (f(mid) < 0.0) == (f_lo < 0.0) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

#[test]
fn nested_bisection_finds_the_same_sampled_cycle() {
    // Brute force against Newton: for each ω the imaginary part (where the
    // damping B_r·ω acts) is bisected in A, and the real part (where J·ω²
    // acts) at that A(ω) is bisected in ω, over ±20 % and ±5 % of the
    // prediction (one root there). Tolerance 1e-7 relative.
    for preset in [
        sampled(0.5, 0.0, 0.005, 0.005),
        sampled(0.5, 0.01, 0.01, 0.01),
    ] {
        let p = predicted(&preset);
        let (a0, w0) = (
            p.velocity_amplitude_rad_s.unwrap(),
            p.frequency_rad_s.unwrap(),
        );
        let amplitude_at =
            |w: f64| bisect(|a| characteristic(&preset, a, w).im, 0.8 * a0, 1.2 * a0);
        let w = bisect(
            |w| characteristic(&preset, amplitude_at(w), w).re,
            0.95 * w0,
            1.05 * w0,
        );
        let a = amplitude_at(w);
        assert!((w / w0 - 1.0).abs() < 1e-7, "ω {w} vs {w0}");
        assert!((a / a0 - 1.0).abs() < 1e-7, "A {a} vs {a0}");
    }
}

/// |(jωJ + B)·jω·(jωτ_T + 1) + k_T·C(jω)| / (k_T·kp) at the predicted cycle,
/// with N(A, ω) recomputed from the field of the current phasor of the
/// test's own C(jω).
fn relative_residual(preset: &Preset) -> f64 {
    let model = preset.model().unwrap();
    let p = predicted(preset);
    assert!(p.limit_cycle, "{p:?}");
    let (a, w) = (
        p.velocity_amplitude_rad_s.unwrap(),
        p.frequency_rad_s.unwrap(),
    );
    let (residual, b) = characteristic_with_damping(preset, a, w);
    assert!((b.re - p.critical_damping_n_m_s.unwrap()).abs() < 1e-12);
    assert!((b.im - p.quadrature_damping_n_m_s).abs() < 1e-12);
    let kt = LinearModel::new(&model, Damping::Fluid)
        .unwrap()
        .k_t_n_m_per_a;
    residual.norm() / (kt * preset.controller.kp_a_per_rad)
}

#[test]
fn the_sampled_cycle_solves_the_characteristic_equation_with_its_own_gain() {
    // Ts = 5 ms, d = Ts, both velocity sources, with and without filter and
    // driver lag. The test's C uses (1 − e^{−jωTs})/(jωTs) directly (it
    // loses ~1e-14 to cancellation at ωTs ~ 6e-3); tolerance 1e-8 relative.
    let mut cases = vec![
        sampled(0.5, 0.0, 0.005, 0.005),
        sampled(0.5, 0.01, 0.005, 0.005),
    ];
    let mut full = sampled(1.0, 0.02, 0.005, 0.005);
    full.controller.velocity = VelocitySource::Difference;
    full.controller.velocity_filter_hz = Some(20.0);
    full.driver = Some(Driver { bandwidth_hz: 50.0 });
    cases.push(full);
    for preset in &cases {
        let r = relative_residual(preset);
        assert!(r < 1e-8, "{:?}: residual {r}", preset.controller);
    }
    // The library's C agrees with the test's.
    let model = cases[2].model().unwrap();
    for w in [0.3, 1.3, 10.0, 300.0] {
        let library = LinearLoop::new(&model, Damping::Fluid)
            .unwrap()
            .controller_at(w);
        let c = controller_gain(&cases[2], w);
        assert!((library - c).norm() < 1e-10 * c.norm(), "ω {w}");
    }
}

#[test]
fn delay_lowers_the_frequency_and_raises_the_amplitude() {
    // A pure phase lag −ωd moves the balance to where the loop's own phase
    // makes up for it: lower ω; and B* grows, so the roll-off must reach
    // further (larger A). Monotone over 0..4 ms at Ts = 1 ms.
    for kd in [0.0, 0.01] {
        let mut last: Option<(f64, f64)> = None;
        for k in 0..5 {
            let p = predicted(&sampled(0.5, kd, 0.001, 0.001 * k as f64));
            let (f, a) = cycle(&p);
            if let Some((f0, a0)) = last {
                assert!(
                    f < f0 && a > a0,
                    "kd {kd}, d = {k} ms: {f} Hz {a} rad after {f0} {a0}"
                );
            }
            last = Some((f, a));
        }
    }
}

#[test]
fn quantisation_and_a_coarse_hold_are_flagged() {
    let mut p = sampled(0.5, 0.0, 0.001, 0.0);
    p.encoder = Some(Encoder {
        counts_per_rev: 4096,
    });
    let out = predicted(&p);
    assert!(out.limit_cycle);
    assert_eq!(out.validity, vec![Validity::QuantizationIgnored]);
    assert!(!out.confident);
    // Ts = 0.5 s: 1/(10·Ts) = 0.2 Hz, the cycle's own frequency.
    let out = predicted(&sampled(2.0, 0.0, 0.5, 0.0));
    assert!(
        out.validity.contains(&Validity::HoldApproximationPoor),
        "{out:?}"
    );
}

/// The table of docs/validation.md's sampled section (run with
/// `--ignored --nocapture`).
#[test]
#[ignore]
fn print_sampled_predictions() {
    for kd in [0.0, 0.01] {
        for ts_ms in [0.0, 1.0, 5.0, 10.0] {
            for delayed in [false, true] {
                if ts_ms == 0.0 && delayed {
                    continue;
                }
                let preset = if ts_ms == 0.0 {
                    let mut p = Preset::paper();
                    p.controller.kd_a_s_per_rad = kd;
                    p
                } else {
                    let ts = ts_ms * 1e-3;
                    sampled(0.5, kd, ts, if delayed { ts } else { 0.0 })
                };
                let p = predicted(&preset);
                println!(
                    "| {kd} | {ts_ms} | {} | {:.4} | {:.4} | {:?} |",
                    if delayed { ts_ms } else { 0.0 },
                    p.frequency_hz.unwrap_or(f64::NAN),
                    p.amplitude_rad.unwrap_or(f64::NAN),
                    p.validity
                );
            }
        }
    }
}

/// (d) Against 400 s simulations of the sampled loop (kp = 0.5, kd = 0,
/// d = Ts, model velocity): the prediction moves the cycle the way sampling
/// does (larger and slower) and by 45–70 % of the simulated shift from the
/// continuous cycle, and its error stays within what it is in the
/// continuous loop plus that shortfall. Measured (docs/validation.md): at
/// Ts = d = 20 ms the simulated cycle grows by 0.080 rad and slows by
/// 2.2 mHz, the predicted one by 0.043 rad and 1.3 mHz.
#[test]
fn the_prediction_follows_the_simulated_sampled_cycle() {
    let simulated = |preset: &Preset| {
        let scenario = Scenario {
            end_s: 400.0,
            ..Scenario::default()
        };
        let model = preset.model().unwrap();
        let sim = simulate(&model, &scenario, &SimulationOptions::default(), |_| {}).unwrap();
        let c = classify(&sim, &ClassifierOptions::default());
        assert_eq!(c.class, Class::LimitCycle);
        (c.amplitude_rad.unwrap(), c.frequency_hz.unwrap())
    };
    let continuous = Preset::paper().with_gains(0.5, 0.0).unwrap();
    let (a_sim0, f_sim0) = simulated(&continuous);
    let (f_pred0, a_pred0) = cycle(&predicted(&continuous));
    for ts in [0.005, 0.01, 0.02] {
        let p = sampled(0.5, 0.0, ts, ts);
        let (a_sim, f_sim) = simulated(&p);
        let (f_pred, a_pred) = cycle(&predicted(&p));
        let amplitude_share = (a_pred - a_pred0) / (a_sim - a_sim0);
        let frequency_share = (f_pred - f_pred0) / (f_sim - f_sim0);
        assert!(
            a_sim > a_sim0 && f_sim < f_sim0,
            "Ts = {ts}: sampling grows and slows the cycle"
        );
        for (what, share) in [
            ("amplitude", amplitude_share),
            ("frequency", frequency_share),
        ] {
            assert!(
                (0.45..=0.7).contains(&share),
                "Ts = {ts}: the prediction has {share:.2} of the simulated {what} shift"
            );
        }
    }
}
