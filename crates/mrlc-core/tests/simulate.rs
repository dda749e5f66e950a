//! The simulator's bookkeeping: sampling grid, breakpoints, divergence.

use mrlc_core::model::excitation::{CurrentPulse, Excitation};
use mrlc_core::model::reference::{Reference, ReferenceStep};
use mrlc_core::simulate::{Sample, Termination};
use mrlc_core::{classify, Class, ClassifierOptions, Scenario, SimulationOptions};

use mrlc_core::test_models::paper as model;

#[test]
fn samples_lie_on_the_grid_and_match_the_end_state() {
    let scenario = Scenario {
        end_s: 7.3,
        ..Scenario::default()
    };
    let options = {
        let mut o = SimulationOptions::default();
        o.sample_rate_hz = Some(10.0);
        o
    };
    let mut samples: Vec<Sample> = Vec::new();
    let sim =
        mrlc_core::simulate(&model(0.5, 0.0), &scenario, &options, |s| samples.push(*s)).unwrap();
    assert_eq!(samples.len(), 74, "0, 0.1, …, 7.3 s");
    for (k, s) in samples.iter().enumerate() {
        assert!(
            (s.time_s - k as f64 / 10.0).abs() < 1e-12,
            "{k}: {}",
            s.time_s
        );
    }
    let last = samples.last().unwrap();
    assert_eq!(last.position_rad, sim.final_state[0]);
}

#[test]
fn a_current_pulse_and_a_reference_step_are_integrated_across_their_edges() {
    let excitation = Excitation {
        reference: Some(Reference::Step(ReferenceStep {
            time_s: 1.0,
            position_rad: 0.3,
        })),
        current_pulse: Some(CurrentPulse {
            start_s: 2.0,
            end_s: 4.0,
            current_a: 0.1,
        }),
    };
    let scenario = Scenario {
        initial_state: [0.0; 4],
        end_s: 200.0,
        excitation,
        ..Scenario::default()
    };
    let options = {
        let mut o = SimulationOptions::default();
        o.sample_rate_hz = Some(100.0);
        o
    };
    let mut samples: Vec<Sample> = Vec::new();
    let sim =
        mrlc_core::simulate(&model(0.1, 0.0), &scenario, &options, |s| samples.push(*s)).unwrap();
    // The current jumps by the pulse exactly at its edges.
    let at = |t: f64| {
        samples
            .iter()
            .find(|s| (s.time_s - t).abs() < 1e-9)
            .unwrap()
    };
    let before = at(1.99).current_a;
    let during = at(2.0).current_a;
    assert!((during - before - 0.1).abs() < 0.01, "{before} → {during}");
    // kp = 0.1 settles at the new reference.
    let c = classify(&sim, &ClassifierOptions::default());
    assert_eq!(c.class, Class::Converged, "{}", c.reason);
    assert!(
        (sim.final_state[0] - 0.3).abs() < 1e-3,
        "{}",
        sim.final_state[0]
    );
}

#[test]
fn passing_the_position_bound_ends_the_run_as_diverged_with_its_time() {
    let options = {
        let mut o = SimulationOptions::default();
        o.position_bound_rad = 1.0;
        o
    };
    let sim =
        mrlc_core::simulate(&model(0.5, 0.0), &Scenario::default(), &options, |_| {}).unwrap();
    let Termination::PositionBound { time_s, .. } = sim.termination else {
        panic!("{:?}", sim.termination)
    };
    assert!(time_s > 1.0 && time_s < 300.0);
    let c = classify(&sim, &ClassifierOptions::default());
    assert_eq!(c.class, Class::Diverged);
    assert!(c.reason.contains("passed the bound"), "{}", c.reason);
}

#[test]
fn a_tracking_runs_samples_carry_the_reference_and_its_error_and_a_steps_do_not() {
    use mrlc_core::model::reference::Sine;
    let sine = Sine {
        offset_rad: 0.1,
        amplitude_rad: 0.2,
        frequency_hz: 0.3,
        phase_rad: 0.4,
    };
    let run = |reference: Reference| {
        let scenario = Scenario {
            end_s: 5.0,
            excitation: Excitation {
                reference: Some(reference),
                current_pulse: None,
            },
            ..Scenario::default()
        };
        let mut options = SimulationOptions::default();
        options.sample_rate_hz = Some(20.0);
        let mut samples: Vec<Sample> = Vec::new();
        mrlc_core::simulate(&model(0.5, 0.05), &scenario, &options, |s| samples.push(*s)).unwrap();
        samples
    };
    let samples = run(Reference::Sine(sine));
    assert_eq!(samples.len(), 101);
    for s in &samples {
        let expected = 0.1 + 0.2 * (2.0 * std::f64::consts::PI * 0.3 * s.time_s + 0.4).sin();
        let r = s.reference_rad.unwrap();
        assert!((r - expected).abs() < 1e-15, "{}: {r}", s.time_s);
        assert_eq!(s.tracking_error_rad, Some(r - s.position_rad));
    }
    let step = run(Reference::Step(ReferenceStep {
        time_s: 1.0,
        position_rad: 0.3,
    }));
    assert!(step
        .iter()
        .all(|s| s.reference_rad.is_none() && s.tracking_error_rad.is_none()));
}
