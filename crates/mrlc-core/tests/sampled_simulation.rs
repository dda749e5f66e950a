//! The rig's sampled loop in the simulator (model.md §11): the continuous
//! path untouched, the limit Ts → 0, the integrator's stops at every event,
//! commands in flight, the driver's lag and quantisation cycles.

use mrlc_core::model::clock::{Driver, Encoder, VelocitySource};
use mrlc_core::model::excitation::CurrentPulse;
use mrlc_core::orbit::{find_orbit, OrbitError, ShootingOptions};
use mrlc_core::simulate::{simulate_observed, Sample};
use mrlc_core::{classify, Class, ClassifierOptions, Preset, Scenario, SimulationOptions};

fn paper(kp: f64, kd: f64) -> Preset {
    Preset::paper().with_gains(kp, kd).unwrap()
}

/// The paper preset with a sampled controller of period `ts` and nothing
/// else (model velocity, no delay, exact position, instant driver).
fn sampled(kp: f64, kd: f64, ts: f64) -> Preset {
    let mut p = paper(kp, kd);
    p.controller.sample_period_s = Some(ts);
    p
}

fn run(
    preset: &Preset,
    scenario: &Scenario,
    rate_hz: Option<f64>,
) -> (mrlc_core::Simulation, Vec<Sample>) {
    let mut options = SimulationOptions::default();
    options.sample_rate_hz = rate_hz;
    let mut samples = Vec::new();
    let sim = mrlc_core::simulate(&preset.model().unwrap(), scenario, &options, |s| {
        samples.push(*s)
    })
    .unwrap();
    (sim, samples)
}

/// The continuous path is bit for bit what it was before the sampled loop
/// existed: the values are `mrlc simulate --kp 0.5 --kd 0 --json` (and with
/// `--pulse 2,4,0.1 --x0 0,0,0,0`) of commit 05abea9, printed in shortest
/// round-trip form, compared exactly.
#[test]
fn continuous_path_is_bit_for_bit_unchanged() {
    let (sim, samples) = run(&paper(0.5, 0.0), &Scenario::default(), Some(10.0));
    let c = classify(&sim, &ClassifierOptions::default());
    assert_eq!(c.class, Class::LimitCycle);
    assert_eq!(c.amplitude_rad, Some(2.4486965732994226));
    assert_eq!(c.period_s, Some(5.075050313839275));
    assert_eq!(c.amplitude_counts, None);
    assert_eq!(sim.final_state[0], 1.1134589531578618);
    assert_eq!(sim.final_state[1], -2.750202250335139);
    assert_eq!(
        (
            sim.stats.steps,
            sim.stats.rejected_steps,
            sim.stats.rhs_evaluations
        ),
        (12855, 1395, 85502)
    );
    assert_eq!(sim.quantum_rad, None);
    assert!(samples.iter().all(|s| s.commanded_current_a == s.current_a));

    let pulse = Scenario {
        initial_state: [0.0; 4],
        excitation: mrlc_core::model::excitation::Excitation {
            current_pulse: Some(CurrentPulse {
                start_s: 2.0,
                end_s: 4.0,
                current_a: 0.1,
            }),
            ..Default::default()
        },
        ..Scenario::default()
    };
    let (sim, _) = run(&paper(0.5, 0.0), &pulse, None);
    let c = classify(&sim, &ClassifierOptions::default());
    assert_eq!(c.amplitude_rad, Some(2.44869663329989));
    assert_eq!(sim.final_state[0], -1.3419183006622775);
    assert_eq!(sim.final_state[1], -2.504652388720257);
    assert_eq!(sim.stats.rhs_evaluations, 86200);
}

/// Ts → 0 tends to the continuous loop: the kd = 0 cycle's amplitude and
/// frequency at Ts = 1e-4 s agree with the continuous run's to 1e-3 (a
/// zero-order hold adds a lag of about Ts/2, here 1e-5 of the period).
#[test]
fn small_sample_period_tends_to_the_continuous_loop() {
    let scenario = Scenario {
        end_s: 60.0,
        ..Scenario::default()
    };
    let (continuous, _) = run(&paper(0.5, 0.0), &scenario, None);
    let (clocked, _) = run(&sampled(0.5, 0.0, 1e-4), &scenario, None);
    let options = ClassifierOptions::default();
    let (a, b) = (
        classify(&continuous, &options),
        classify(&clocked, &options),
    );
    let (a_amp, b_amp) = (a.amplitude_rad.unwrap(), b.amplitude_rad.unwrap());
    let (a_f, b_f) = (a.frequency_hz.unwrap(), b.frequency_hz.unwrap());
    assert!((a_amp - b_amp).abs() < 1e-3 * a_amp, "{a_amp} vs {b_amp}");
    assert!((a_f - b_f).abs() < 1e-3 * a_f, "{a_f} vs {b_f}");
    // Not the same run, though: the clock is felt.
    assert_ne!(continuous.final_state, clocked.final_state);
}

/// Every accepted step lies between two consecutive events: no step
/// crosses a sample instant k·Ts or an application instant k·Ts + d.
#[test]
fn the_integrator_never_steps_across_an_event() {
    let ts = 1e-3;
    let d = 0.37e-3;
    let mut p = sampled(0.5, 0.01, ts);
    p.controller.delay_s = Some(d);
    let scenario = Scenario {
        end_s: 2.0,
        ..Scenario::default()
    };
    let mut steps = Vec::new();
    simulate_observed(
        &p.model().unwrap(),
        &scenario,
        &SimulationOptions::default(),
        |_| {},
        |s| steps.push((s.t0, s.t1())),
    )
    .unwrap();
    let tolerance = 1e-12;
    let mut covered = 0.0;
    for &(t0, t1) in &steps {
        assert!((t0 - covered).abs() < tolerance, "gap at {t0}");
        covered = t1;
        for offset in [0.0, d] {
            // The first event strictly after t0.
            let k = ((t0 - offset) / ts + 1e-6).floor() + 1.0;
            let event = k * ts + offset;
            assert!(
                t1 <= event + tolerance,
                "step [{t0}, {t1}] crosses the event at {event}"
            );
        }
    }
    assert!((covered - 2.0).abs() < tolerance);
    // At least one stop per event: two per sample.
    assert!(steps.len() >= 2 * 2000, "{} steps", steps.len());
}

/// A delay of several samples: the command of sample k reaches the driver
/// at k·Ts + d, so with d = 3·Ts the commanded current of a sample is the
/// controller's output three samples earlier.
#[test]
fn a_delay_of_several_samples_holds_commands_in_flight() {
    let ts = 1e-3;
    let mut p = sampled(0.5, 0.0, ts);
    p.controller.delay_s = Some(3.0 * ts);
    let scenario = Scenario {
        end_s: 0.5,
        ..Scenario::default()
    };
    let (_, samples) = run(&p, &scenario, Some(1000.0));
    // Before the first command arrives the driver is commanded nothing.
    for s in &samples[..3] {
        assert_eq!(s.commanded_current_a, 0.0, "t = {}", s.time_s);
    }
    // Afterwards: i_{k−3} = kp·(0 − θ_{k−3}) (no encoder, kd = 0).
    for k in 3..samples.len() {
        let expected = -0.5 * samples[k - 3].position_rad;
        assert!(
            (samples[k].commanded_current_a - expected).abs() < 1e-12,
            "k = {k}: {} vs {expected}",
            samples[k].commanded_current_a
        );
        assert_eq!(samples[k].current_a, samples[k].commanded_current_a);
    }
    // A longer delay destabilises the loop more: the cycle grows.
    let long = Scenario {
        end_s: 100.0,
        ..Scenario::default()
    };
    let amplitude = |delay: f64| {
        let mut p = sampled(0.5, 0.0, ts);
        p.controller.delay_s = Some(delay);
        let (sim, _) = run(&p, &long, None);
        classify(&sim, &ClassifierOptions::default())
            .amplitude_rad
            .unwrap()
    };
    assert!(amplitude(20.0 * ts) > amplitude(0.0));
}

/// The driver's current follows the held command with the first-order lag
/// i(t) = i_cmd + (i0 − i_cmd)·e^{−2π·f·(t − t0)}; with Ts long against
/// 1/(2π·f) it nearly reaches each command, and its samples are exactly the
/// closed form from the previous one.
#[test]
fn the_driver_lags_the_command() {
    let ts = 0.01;
    let f = 20.0;
    let mut p = sampled(0.5, 0.0, ts);
    p.driver = Some(Driver { bandwidth_hz: f });
    let scenario = Scenario {
        end_s: 1.0,
        ..Scenario::default()
    };
    // Four samples per controller period, the first on the sample instant.
    let (_, samples) = run(&p, &scenario, Some(400.0));
    let decay = (-2.0 * std::f64::consts::PI * f * 0.0025).exp();
    for w in samples.windows(2) {
        let (a, b) = (w[0], w[1]);
        // Both inside one hold (the command does not change between them).
        if a.commanded_current_a == b.commanded_current_a {
            let expected = b.commanded_current_a + (a.current_a - b.commanded_current_a) * decay;
            assert!(
                (b.current_a - expected).abs() < 1e-12,
                "t = {}: {} vs {expected}",
                b.time_s,
                b.current_a
            );
        }
    }
    // The current is continuous across a new command, unlike the command.
    let jumps = samples
        .windows(2)
        .filter(|w| w[0].commanded_current_a != w[1].commanded_current_a)
        .count();
    assert!(jumps >= 90, "{jumps}");
    assert!(samples.iter().any(|s| s.current_a != s.commanded_current_a));
    // Without a driver lag the current is the command.
    let (_, instant) = run(&sampled(0.5, 0.0, ts), &scenario, Some(400.0));
    assert!(instant.iter().all(|s| s.current_a == s.commanded_current_a));
}

/// A coarse encoder makes a loop that is stable on paper (kd above kd_min:
/// the continuous loop converges) chatter by a few counts: a quantisation
/// cycle, reported with its amplitude in counts, not a roll-off cycle.
#[test]
fn a_coarse_encoder_makes_a_quantisation_cycle() {
    let (kp, kd) = (0.5, 0.1);
    let scenario = Scenario {
        end_s: 60.0,
        ..Scenario::default()
    };
    let (continuous, _) = run(&paper(kp, kd), &scenario, None);
    assert_eq!(
        classify(&continuous, &ClassifierOptions::default()).class,
        Class::Converged
    );
    // The paper-rig loop (1 kHz, one sample of delay, differenced velocity
    // filtered at 100 Hz, 500 Hz driver) with a 256-count encoder.
    let mut p = Preset::builtin("paper-rig")
        .unwrap()
        .with_gains(kp, kd)
        .unwrap();
    assert_eq!(p.controller.velocity, VelocitySource::Difference);
    p.encoder = Some(Encoder {
        counts_per_rev: 256,
    });
    let (sim, _) = run(&p, &scenario, None);
    let q = 2.0 * std::f64::consts::PI / 256.0;
    assert_eq!(sim.quantum_rad, Some(q));
    let c = classify(&sim, &ClassifierOptions::default());
    assert_eq!(c.class, Class::QuantizationCycle, "{c:?}");
    let counts = c.amplitude_counts.unwrap();
    assert!(counts > 0.0 && counts <= 5.0, "{counts}");
    assert!((c.amplitude_rad.unwrap() / q - counts).abs() < 1e-12);
    assert_eq!(
        serde_json::to_value(c.class).unwrap(),
        serde_json::json!("quantization_cycle")
    );
}

/// The paper-rig preset runs (1 kHz, 8000 counts, one sample of delay,
/// differenced and filtered velocity, 500 Hz driver) and still shows the
/// kd = 0 roll-off cycle of the paper, far above the encoder's resolution.
#[test]
fn paper_rig_preset_shows_the_roll_off_cycle() {
    let rig = Preset::builtin("paper-rig").unwrap();
    let scenario = Scenario {
        end_s: 100.0,
        ..Scenario::default()
    };
    let (sim, _) = run(&rig, &scenario, None);
    let c = classify(&sim, &ClassifierOptions::default());
    assert_eq!(c.class, Class::LimitCycle, "{c:?}");
    assert!((c.amplitude_rad.unwrap() - 2.449).abs() < 0.05, "{c:?}");
    assert!(c.amplitude_counts.unwrap() > 1000.0);
}

/// Shooting refuses a sampled loop, naming controller.sample_period_s.
#[test]
fn orbit_refuses_a_sampled_loop() {
    let rig = Preset::builtin("paper-rig").unwrap().model().unwrap();
    let err = find_orbit(&rig, &ShootingOptions::default()).unwrap_err();
    assert!(matches!(err, OrbitError::SampledLoop { .. }), "{err}");
    let text = err.to_string();
    assert!(text.contains("controller.sample_period_s"), "{text}");
    assert!(text.contains("multiple of Ts"), "{text}");
}
