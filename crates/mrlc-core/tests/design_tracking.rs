//! The design's tracking check (docs/design.md) against checks that do
//! not share the simulator's code: the linear loop's closed-form error on
//! a slow sine, the clutches' static balance on a ramp (with Coulomb
//! friction added to what the powered clutch holds), the paper preset's
//! known limit cycle; and its refusals.

use mrlc_core::linear::{Damping, LinearLoop};
use mrlc_core::model::reference::{Ramp, Reference, ReferenceStep, Sine};
use mrlc_core::report::design_tracking::{check_reference, tracking_check};
use mrlc_core::report::{design_report, DesignRequest, Provenance, ReportError};
use mrlc_core::test_models::{paper_cycle, paper_with};
use mrlc_core::tracking::TrackingClass;
use mrlc_core::{Model, Preset};
use nalgebra::Complex;
use std::f64::consts::PI;

fn request(reference: Reference, t_end_s: f64) -> DesignRequest {
    let mut request = DesignRequest::default();
    request.reference = Some(reference);
    request.tracking_t_end_s = t_end_s;
    request
}

const SLOW_SINE: Sine = Sine {
    offset_rad: 0.0,
    amplitude_rad: 0.1,
    frequency_hz: 0.05,
    phase_rad: 0.0,
};

#[test]
fn a_slow_sine_is_checked_against_the_linear_loops_error() {
    let preset = paper_with(0.5, 0.1, &[]);
    let check = tracking_check(&preset, &request(Reference::Sine(SLOW_SINE), 400.0))
        .unwrap()
        .unwrap();
    let r = &check.report;
    assert_eq!(r.class, TrackingClass::Tracking, "{}", r.reason);
    // |E| = A/|1 + L(jω)| of the loop linearised with fluid damping, which
    // the paper's linear yield law makes exact here (tests/references.rs).
    let linear = LinearLoop::new(&preset.model().unwrap(), Damping::Fluid).unwrap();
    let l = linear.at(2.0 * PI * SLOW_SINE.frequency_hz);
    let predicted = (Complex::new(0.0, -SLOW_SINE.amplitude_rad) / (l + 1.0)).norm();
    // Measured: peak 7.067783e-3 rad against 7.0678e-3 (the 100 Hz grid
    // misses the crest by < 1e-4 of it); rms·√2 meets it to 2e-5.
    assert!(
        (r.peak_error_rad / predicted - 1.0).abs() < 1e-3,
        "{} against {predicted}",
        r.peak_error_rad
    );
    assert!((r.rms_error_rad * 2f64.sqrt() / predicted - 1.0).abs() < 1e-3);
    assert_eq!((check.kp_a_per_rad, check.kd_a_s_per_rad), (0.5, 0.1));
    assert_eq!(check.initial_state.position_rad, 0.0, "from rest");
}

/// The steady error of a PD on a ramp of `rate` from the static balance:
/// at θ̇ = rate the powered clutch's steady field H = c·i/λ holds the
/// link's viscous friction b·rate and the Coulomb friction `coulomb` against
/// the pair's drag, and i = kp·e (two evaluations: the torque is linear
/// in i with the linear yield law).
fn ramp_error(model: &Model, rate: f64, coulomb: f64) -> f64 {
    let m = model.magnetic();
    let field = |i: f64| m.c1_per_m_s / m.lambda1_per_s * i;
    let torque = |i: f64| {
        model
            .plant()
            .torque(&[0.0, rate, field(i), 0.0])
            .total_n_m()
    };
    let (at_zero, slope) = (torque(0.0), torque(1.0) - torque(0.0));
    (model.viscous_friction_n_m_s() * rate + coulomb - at_zero) / slope / model.kp_a_per_rad()
}

#[test]
fn a_ramp_under_coulomb_friction_lags_by_the_static_balance() {
    let ramp = Reference::Ramp(Ramp {
        rate_rad_s: 0.1,
        start_s: 0.0,
        end_s: 1e4,
    });
    for coulomb in [0.0, 0.005] {
        let preset = if coulomb > 0.0 {
            paper_with(0.5, 0.1, &["load.coulomb_friction_n_m=0.005"])
        } else {
            paper_with(0.5, 0.1, &[])
        };
        let check = tracking_check(&preset, &request(ramp.clone(), 400.0))
            .unwrap()
            .unwrap();
        let expected = ramp_error(&preset.model().unwrap(), 0.1, coulomb);
        // Measured: 8.020953e-3 rad without friction (1.4e-10 off the
        // balance), 3.133012e-2 rad with F_c = 5 mN·m, F_c/(k_T·kp) more
        // (6.5e-11 off): held to 1e-8.
        let r = &check.report;
        assert!(
            (r.mean_error_rad / expected - 1.0).abs() < 1e-8,
            "F_c {coulomb}: {} against {expected}",
            r.mean_error_rad
        );
        assert_eq!(r.class, TrackingClass::Tracking, "{}", r.reason);
        // From rest the link sticks until the error's current beats F_c.
        assert_eq!(check.stuck.is_some(), coulomb > 0.0);
    }
}

#[test]
fn the_known_cycle_rides_on_the_check_of_gains_on_the_cycle_side() {
    let cycle = paper_cycle();
    let sine = Sine {
        frequency_hz: 0.0437,
        ..SLOW_SINE
    };
    let check = tracking_check(&cycle.preset, &request(Reference::Sine(sine), 600.0))
        .unwrap()
        .unwrap();
    let r = &check.report;
    assert_eq!(r.class, TrackingClass::TrackingWithCycle, "{}", r.reason);
    // The free cycle: 2.449 rad at 0.197 Hz (Fig. 11, test_models).
    let (amplitude, tolerance) = cycle.known.amplitude_rad.unwrap();
    assert!((r.cycle_amplitude_rad.unwrap() / amplitude - 1.0).abs() < tolerance);
    let (frequency, tolerance) = cycle.known.frequency_hz.unwrap();
    assert!((r.cycle_frequency_hz.unwrap() / frequency - 1.0).abs() < tolerance);
}

#[test]
fn a_step_a_sine_above_nyquist_and_a_late_settling_are_refused_by_name() {
    let preset = paper_with(0.5, 0.1, &[]);
    let step = Reference::Step(ReferenceStep {
        time_s: 1.0,
        position_rad: 0.1,
    });
    assert!(matches!(
        check_reference(&preset, &request(step, 300.0)),
        Err(ReportError::StepReference)
    ));
    let sampled = paper_with(0.5, 0.1, &["controller.sample_period_s=0.001"]);
    let fast = Reference::Sine(Sine {
        frequency_hz: 600.0,
        ..SLOW_SINE
    });
    let e = check_reference(&sampled, &request(fast, 300.0)).unwrap_err();
    assert!(e.to_string().contains("frequency_hz = 600"), "{e}");
    let mut late = request(Reference::Sine(SLOW_SINE), 300.0);
    late.settling_s = Some(300.0);
    let e = late.validate().unwrap_err();
    assert_eq!((e.field.as_str(), e.value), ("settling_s", 300.0));
    let mut alone = DesignRequest::default();
    alone.settling_s = Some(10.0);
    assert_eq!(alone.validate().unwrap_err().field, "settling_s");
    let mut short = request(Reference::Sine(SLOW_SINE), f64::NAN);
    short.settling_s = None;
    assert_eq!(short.validate().unwrap_err().field, "tracking_t_end_s");
}

fn design_json(preset: &Preset, request: &DesignRequest) -> serde_json::Value {
    let mut request = request.clone();
    request.map_points = 3;
    let design = design_report(Provenance::new(preset, vec![]), preset, &request).unwrap();
    serde_json::to_value(&design).unwrap()
}

#[test]
fn the_design_states_its_load_and_reference_and_nothing_without() {
    let plain = design_json(&paper_with(0.5, 0.1, &[]), &DesignRequest::default());
    assert!(plain.get("load").is_none() && plain.get("tracking").is_none());
    let loaded = paper_with(0.5, 0.1, &["load.coulomb_friction_n_m=0.005"]);
    let json = design_json(&loaded, &request(Reference::Sine(SLOW_SINE), 400.0));
    assert_eq!(json["load"]["coulomb_friction_n_m"], 0.005);
    let tracking = &json["tracking"];
    assert_eq!(tracking["reference"]["sine"]["frequency_hz"], 0.05);
    assert!(tracking["report"]["rms_error_rad"].as_f64().unwrap() > 0.0);
    assert_eq!(tracking["t_end_s"], 400.0);
}
