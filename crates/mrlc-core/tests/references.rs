//! Tracking references (model.md §13, docs/references.md) against checks
//! that do not share the simulator's code: the closed-form steady state of
//! the linear loop, the static balance of the clutches on a ramp, the
//! paper preset's known limit cycle, and one reference built two ways.

use mrlc_core::linear::{Damping, LinearLoop};
use mrlc_core::model::excitation::Excitation;
use mrlc_core::model::reference::{Ramp, Reference, Sine};
use mrlc_core::model::reference_table::{Interpolation, ReferenceTable};
use mrlc_core::simulate::Sample;
use mrlc_core::test_models::{paper, paper_cycle, paper_with};
use mrlc_core::tracking::{track, TrackingClass, TrackingOptions, TrackingReport};
use mrlc_core::{Model, Scenario, SimulationOptions};
use nalgebra::Complex;
use std::f64::consts::PI;

/// The samples of a run of `model` following `reference` from rest at
/// `x0` for `end_s`, at 100 Hz, with relative tolerance `rtol`.
fn run(model: &Model, reference: Reference, x0: f64, end_s: f64, rtol: f64) -> Vec<Sample> {
    let scenario = Scenario {
        initial_state: [x0, 0.0, 0.0, 0.0],
        end_s,
        excitation: Excitation {
            reference: Some(reference),
            current_pulse: None,
        },
        ..Scenario::default()
    };
    let mut options = SimulationOptions::default();
    options.sample_rate_hz = Some(100.0);
    options.rtol = rtol;
    options.atol = 1e-3 * rtol;
    let mut samples = Vec::new();
    mrlc_core::simulate(model, &scenario, &options, |s| samples.push(*s)).unwrap();
    samples
}

fn report(samples: &[Sample], reference: &Reference) -> TrackingReport {
    let column = |f: fn(&Sample) -> f64| samples.iter().map(f).collect::<Vec<f64>>();
    track(
        &column(|s| s.time_s),
        &column(|s| s.reference_rad.unwrap()),
        &column(|s| s.position_rad),
        reference,
        &TrackingOptions::default(),
    )
    .unwrap()
}

/// The complex amplitude Ê of the error's line at `frequency_hz`
/// (e ≈ Re{Ê·e^{jωt}}), projected over the samples from `from_s` on,
/// which must span whole periods.
fn phasor(samples: &[Sample], frequency_hz: f64, from_s: f64) -> Complex<f64> {
    let omega = 2.0 * PI * frequency_hz;
    // The last sample closes the last period: it is the first one's again.
    let kept: Vec<&Sample> = samples.iter().filter(|s| s.time_s >= from_s).collect();
    let kept = &kept[..kept.len() - 1];
    let sum: Complex<f64> = kept
        .iter()
        .map(|s| s.tracking_error_rad.unwrap() * Complex::from_polar(1.0, -omega * s.time_s))
        .sum();
    sum * (2.0 / kept.len() as f64)
}

/// A slow small sine: 0.05 Hz, 0.1 rad (θ̇_ref at most 0.031 rad/s, far
/// from the motor's 3 rad/s, so both clutches stay in their post-yield
/// range).
const SLOW_SINE: Sine = Sine {
    offset_rad: 0.0,
    amplitude_rad: 0.1,
    frequency_hz: 0.05,
    phase_rad: 0.0,
};

/// E/R = 1/(1 + L(jω)) with the derivative on v − θ̇_ref (fluid damping).
fn predicted_error(model: &Model, sine: &Sine) -> Complex<f64> {
    let linear = LinearLoop::new(model, Damping::Fluid).unwrap();
    let l = linear.at(2.0 * PI * sine.frequency_hz);
    // θ_ref = A·sin ωt = Re{−jA·e^{jωt}}.
    Complex::new(0.0, -sine.amplitude_rad) / (l + 1.0)
}

#[test]
fn a_pd_tracking_a_slow_sine_has_the_linear_loops_steady_error() {
    // With the paper preset's linear yield law and slips that keep their
    // signs, the loop is exactly linear (fields: d(H1 − H2)/dt =
    // −λ(H1 − H2) + c·i; torque G·℘1·ν·(H1 − H2) − 2G²℘2·θ̇), so the
    // simulation must reproduce the closed form to its integration error.
    let model = paper(0.5, 0.1);
    let reference = Reference::Sine(SLOW_SINE);
    let predicted = predicted_error(&model, &SLOW_SINE);
    let error_at = |rtol| {
        let samples = run(&model, reference.clone(), 0.0, 300.0, rtol);
        // From 200 s: five whole periods, the transient long gone.
        phasor(&samples, SLOW_SINE.frequency_hz, 200.0)
    };
    let (coarse, fine) = (error_at(1e-8), error_at(1e-11));
    // Measured: |Ê| = 7.0678e-3 rad (|S| = 0.07068 at 0.05 Hz); rtol 1e-8
    // and 1e-11 agree to 4e-10 of |Ê|, and rtol 1e-11 meets the closed
    // form to 2e-12: held to 1e-8 and 1e-10.
    assert!(
        (coarse - fine).norm() < 1e-8 * fine.norm(),
        "{coarse} {fine}"
    );
    assert!(
        (fine - predicted).norm() < 1e-10 * predicted.norm(),
        "simulated {fine} (|{}|), linear {predicted} (|{}|)",
        fine.norm(),
        predicted.norm()
    );
    // And the report reads it as tracking, its peak the line's amplitude.
    let r = report(
        &run(&model, reference.clone(), 0.0, 400.0, 1e-8),
        &reference,
    );
    assert_eq!(r.class, TrackingClass::Tracking, "{}", r.reason);
    assert!((r.peak_error_rad / predicted.norm() - 1.0).abs() < 1e-3);
}

#[test]
fn with_a_saturating_yield_law_the_linear_prediction_holds_to_its_curvature() {
    // tanh(x) = x − x³/3 + …: the loop is linear but for the yield law's
    // cubic term, whose share of the torque goes as the field squared, so
    // the steady error's line leaves the linear prediction by an amount
    // that falls four times when the amplitude halves. With τ_sat = 100 Pa
    // measured: 6.2e-4 of |Ê| at 0.1 rad, 1.55e-4 at 0.05 rad, a ratio of
    // 4.004.
    let preset = paper_with(
        0.5,
        0.1,
        &[
            "fluid.yield_stress.law=tanh",
            "fluid.yield_stress.saturation_pa=100",
        ],
    );
    let model = preset.model().unwrap();
    let deviation = |amplitude_rad: f64| {
        let sine = Sine {
            amplitude_rad,
            ..SLOW_SINE
        };
        let samples = run(&model, Reference::Sine(sine), 0.0, 300.0, 1e-9);
        let predicted = predicted_error(&model, &sine);
        (phasor(&samples, sine.frequency_hz, 200.0) - predicted).norm() / predicted.norm()
    };
    let (full, half) = (deviation(0.1), deviation(0.05));
    assert!(full < 2e-3, "{full}");
    assert!((full / half - 4.0).abs() < 0.1, "{full} {half}");
}

/// The steady error of a PD (kd·(θ̇_ref − θ̇), so kd drops out) on a ramp
/// of `rate`, from the clutches' static balance: at θ̇ = rate the powered
/// clutch's steady field H1 = c·i/λ must hold the link's friction b·rate
/// against the pair's viscous drag, and i = kp·e. The plant's torque is
/// linear in i (the linear yield law), so two evaluations give it.
fn ramp_error_from_the_balance(model: &Model, rate: f64) -> f64 {
    let m = model.magnetic();
    let field = |i: f64| m.c1_per_m_s / m.lambda1_per_s * i;
    let torque = |i: f64| {
        model
            .plant()
            .torque(&[0.0, rate, field(i), 0.0])
            .total_n_m()
    };
    let (at_zero, slope) = (torque(0.0), torque(1.0) - torque(0.0));
    let current = (model.viscous_friction_n_m_s() * rate - at_zero) / slope;
    current / model.kp_a_per_rad()
}

#[test]
fn a_ramps_steady_error_is_the_static_balance_for_a_pd_and_zero_for_a_pid() {
    // A ramp that outlasts the runs (holding, it would be a step).
    let ramp = Reference::Ramp(Ramp {
        rate_rad_s: 0.1,
        start_s: 0.0,
        end_s: 1e4,
    });
    // kd = 0 (kp = 0.1, Fig. 10's stable loop) and kd = 0.1: the same
    // steady error, θ̇_ref feeding kd. Derivative on the measurement would
    // add kd·rate/kp = 0.02 rad to the second.
    for (kp, kd, end_s) in [(0.1, 0.0, 1200.0), (0.5, 0.1, 400.0)] {
        let model = paper(kp, kd);
        let samples = run(&model, ramp.clone(), 0.0, end_s, 1e-9);
        let r = report(&samples, &ramp);
        let expected = ramp_error_from_the_balance(&model, 0.1);
        // Measured: 0.0401048 rad (kp 0.1) and 0.0080210 rad (kp 0.5), both
        // the balance's to 4e-12 (the linear model's b_lin·r/(k_T·kp)
        // agrees with it to 1e-15: the loop is exactly linear here).
        assert!(
            (r.mean_error_rad / expected - 1.0).abs() < 1e-9,
            "kp {kp} kd {kd}: {} against {expected}",
            r.mean_error_rad
        );
        assert!(r.peak_error_rad - r.mean_error_rad.abs() < 1e-9 * expected);
        assert_eq!(r.class, TrackingClass::Tracking, "{}", r.reason);
    }
    let pid = paper_with(
        0.5,
        0.1,
        &["controller.kind=pid", "controller.ki_a_per_rad_s=0.05"],
    )
    .model()
    .unwrap();
    // Type 2: no steady error at all. Measured: a peak of 4.4e-11 rad over
    // the last 300 s (atol 1e-13).
    let r = report(&run(&pid, ramp.clone(), 0.0, 600.0, 1e-10), &ramp);
    assert!(r.peak_error_rad < 1e-9, "{r:?}");
}

#[test]
fn the_known_limit_cycle_rides_on_a_slow_sine_and_a_well_damped_gain_has_none() {
    // 0.0437 Hz puts the cycle's 0.197 Hz halfway between the sine's 4th
    // and 5th harmonics; 600 s from the catalogue's start (0.5 rad).
    let sine = Reference::Sine(Sine {
        frequency_hz: 0.0437,
        ..SLOW_SINE
    });
    let cycle = paper_cycle();
    let r = report(&run(&cycle.model(), sine.clone(), 0.5, 600.0, 1e-8), &sine);
    assert_eq!(r.class, TrackingClass::TrackingWithCycle, "{}", r.reason);
    let (amplitude, amplitude_tolerance) = cycle.known.amplitude_rad.unwrap();
    let (frequency, frequency_tolerance) = cycle.known.frequency_hz.unwrap();
    // Measured: 2.44880 rad, 0.197031 Hz (the free cycle: 2.449, 0.197;
    // its line's amplitude, the fundamental, 2.4377 rad), held to the
    // catalogue's tolerances of the free cycle.
    let a = r.cycle_amplitude_rad.unwrap();
    let f = r.cycle_frequency_hz.unwrap();
    assert!((a / amplitude - 1.0).abs() < amplitude_tolerance, "{a}");
    assert!((f / frequency - 1.0).abs() < frequency_tolerance, "{f}");
    // kd = 0.1, four times kd_min (0.0238): the cycle is gone.
    let r = report(
        &run(&paper(0.5, 0.1), sine.clone(), 0.5, 600.0, 1e-8),
        &sine,
    );
    assert_eq!(r.class, TrackingClass::Tracking, "{}", r.reason);
}

#[test]
fn the_paper_cycle_locks_to_a_sine_near_its_frequency_or_twice_it() {
    // The free cycle is at 0.197 Hz (kp 0.5, kd 0). A 1 rad sine at
    // 0.394 Hz pulls it onto half its frequency, exactly; a 0.5 rad sine at
    // 0.19 Hz onto its own, with a line 5.8 times the reference's (no line
    // of its own: told by size). Measured: the error repeats to 4e-5 and
    // 2e-5 of its rms.
    let model = paper_cycle().model();
    let sine = |amplitude_rad, frequency_hz| {
        Reference::Sine(Sine {
            amplitude_rad,
            frequency_hz,
            ..SLOW_SINE
        })
    };
    let half = sine(1.0, 0.394);
    let r = report(&run(&model, half.clone(), 0.5, 600.0, 1e-8), &half);
    assert_eq!(r.class, TrackingClass::Entrained, "{}", r.reason);
    assert_eq!((r.locked_harmonic, r.locked_periods), (Some(1), Some(2)));
    assert!(
        (r.cycle_frequency_hz.unwrap() - 0.197).abs() < 1e-5,
        "{r:?}"
    );
    let same = sine(0.5, 0.19);
    let r = report(&run(&model, same.clone(), 0.5, 600.0, 1e-8), &same);
    assert_eq!(r.class, TrackingClass::Entrained, "{}", r.reason);
    assert_eq!((r.locked_harmonic, r.locked_periods), (Some(1), Some(1)));
    assert!(r.cycle_line_amplitude_rad.unwrap() > 3.0 * 0.5, "{r:?}");
}

#[test]
fn a_two_knot_linear_table_is_the_ramp_bit_for_bit() {
    let ramp = Reference::Ramp(Ramp {
        rate_rad_s: 0.1,
        start_s: 0.0,
        end_s: 10.0,
    });
    let table = ReferenceTable::new(&[0.0, 10.0], &[0.0, 1.0], Interpolation::Linear).unwrap();
    let model = paper(0.5, 0.05);
    let a = run(&model, ramp, 0.0, 30.0, 1e-8);
    let b = run(&model, Reference::Table(table), 0.0, 30.0, 1e-8);
    assert_eq!(a, b);
}

#[test]
fn a_cubic_table_of_the_sine_is_tracked_like_the_sine() {
    // The sine sampled every 0.25 s (80 knots a period): the monotone
    // cubic's error is O(h³) of the sine, (ω·h)³ ≈ 5e-4 before the
    // constants of the three-point slopes, and the tracking error's line
    // follows it. Measured: 1.7e-6 of the line.
    let sine = SLOW_SINE;
    let t: Vec<f64> = (0..=1200).map(|k| k as f64 * 0.25).collect();
    let y: Vec<f64> = t
        .iter()
        .map(|&t| sine.amplitude_rad * (2.0 * PI * sine.frequency_hz * t).sin())
        .collect();
    let table = ReferenceTable::new(&t, &y, Interpolation::Cubic).unwrap();
    let model = paper(0.5, 0.1);
    let by_table = run(&model, Reference::Table(table), 0.0, 300.0, 1e-9);
    let by_sine = run(&model, Reference::Sine(sine), 0.0, 300.0, 1e-9);
    let (a, b) = (
        phasor(&by_table, sine.frequency_hz, 200.0),
        phasor(&by_sine, sine.frequency_hz, 200.0),
    );
    assert!((a - b).norm() < 1e-5 * b.norm(), "{a} {b}");
}

#[test]
fn a_sampled_controller_reads_the_reference_and_its_rate_at_its_samples() {
    // Ts = 1 ms, no delay, the model's velocity: at each sample instant
    // (every 100 Hz sample is one) the command is kp·(θ_ref − θ) +
    // kd·(θ̇_ref − θ̇) of that instant.
    let (kp, kd) = (0.5, 0.1);
    let model = paper_with(kp, kd, &["controller.sample_period_s=0.001"])
        .model()
        .unwrap();
    let samples = run(&model, Reference::Sine(SLOW_SINE), 0.0, 40.0, 1e-9);
    let omega = 2.0 * PI * SLOW_SINE.frequency_hz;
    for s in &samples[1..] {
        let rate = SLOW_SINE.amplitude_rad * omega * (omega * s.time_s).cos();
        let expected = kp * s.tracking_error_rad.unwrap() + kd * (rate - s.velocity_rad_s);
        assert!(
            (s.commanded_current_a - expected).abs() < 1e-12,
            "t = {}: {} against {expected}",
            s.time_s,
            s.commanded_current_a
        );
    }
    // The hold's half-sample lag, ω·Ts/2, is 5e-4 rad of L's phase at the
    // loop's crossover (about 1 rad/s) and moves S at 0.05 Hz by the same
    // order. Measured: 1.7e-4 of the continuous loop's line.
    let samples = run(&model, Reference::Sine(SLOW_SINE), 0.0, 300.0, 1e-9);
    let predicted = predicted_error(&paper(kp, kd), &SLOW_SINE);
    let e = phasor(&samples, SLOW_SINE.frequency_hz, 200.0);
    assert!(
        (e - predicted).norm() < 1e-3 * predicted.norm(),
        "{e} {predicted}"
    );
}

#[test]
fn a_sine_at_the_sampled_controllers_nyquist_frequency_is_refused() {
    let model = paper_with(0.5, 0.1, &["controller.sample_period_s=0.001"])
        .model()
        .unwrap();
    let scenario = Scenario {
        excitation: Excitation {
            reference: Some(Reference::Sine(Sine {
                frequency_hz: 500.0,
                ..SLOW_SINE
            })),
            current_pulse: None,
        },
        ..Scenario::default()
    };
    let e = mrlc_core::simulate(&model, &scenario, &SimulationOptions::default(), |_| {})
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with("sine frequency_hz = 500 is out of range: allowed < 500 Hz"),
        "{e}"
    );
}
