//! The sampled loop's closed-form fields (the default) against the
//! four-state integration by Dormand–Prince (`FieldPropagation::Integrated`),
//! an independent path through the same loop. Converged (rtol 1e-12) the
//! two agree to 1e-8 on every element of §11 (driver lag or none, a delay
//! that is and is not a multiple of Ts, differenced and filtered velocity,
//! the tanh law, a current that changes sign inside a segment), both where
//! the closed form's segments are exact (post-yield, linear law) and where
//! they are integrated; at the default tolerance the closed form's error is
//! bounded against that converged reference.

use mrlc_core::model::clock::Driver;
use mrlc_core::numerics::ode::Stats;
use mrlc_core::physics::fluid::YieldStressLaw;
use mrlc_core::simulate::{FieldPropagation, Sample};
use mrlc_core::{Preset, Scenario, SimulationOptions};

fn rig(kp: f64, kd: f64) -> Preset {
    let mut p = Preset::builtin("paper-rig")
        .unwrap()
        .with_gains(kp, kd)
        .unwrap();
    // No encoder: a quantised measurement flips a count on a difference of
    // 1e-12 rad, after which two correct runs part ways.
    p.encoder = None;
    p
}

fn run(preset: &Preset, method: (FieldPropagation, f64), end_s: f64) -> Vec<Sample> {
    run_at(preset, method, end_s, 1000.0).0
}

fn run_at(
    preset: &Preset,
    (fields, rtol): (FieldPropagation, f64),
    end_s: f64,
    rate_hz: f64,
) -> (Vec<Sample>, Stats) {
    let mut options = SimulationOptions::default();
    options.rtol = rtol;
    options.atol = 1e-2 * rtol;
    options.sampled_fields = fields;
    // At 1 kHz on the sample instants: both paths stop there, so neither
    // interpolates.
    options.sample_rate_hz = Some(rate_hz);
    let scenario = Scenario {
        end_s,
        ..Scenario::default()
    };
    let mut samples = Vec::new();
    let sim = mrlc_core::simulate(&preset.model().unwrap(), &scenario, &options, |s| {
        samples.push(*s)
    })
    .unwrap();
    (samples, sim.stats)
}

/// Largest differences over the run: position (rad), velocity (rad/s),
/// field relative to the largest field, current (A).
fn differences(a: &[Sample], b: &[Sample]) -> [f64; 4] {
    assert_eq!(a.len(), b.len());
    let field_scale = a
        .iter()
        .map(|s| s.field1_a_m.abs().max(s.field2_a_m.abs()))
        .fold(0.0, f64::max);
    let mut d = [0.0f64; 4];
    for (x, y) in a.iter().zip(b) {
        assert_eq!(x.time_s, y.time_s);
        d[0] = d[0].max((x.position_rad - y.position_rad).abs());
        d[1] = d[1].max((x.velocity_rad_s - y.velocity_rad_s).abs());
        d[2] = d[2]
            .max((x.field1_a_m - y.field1_a_m).abs() / field_scale)
            .max((x.field2_a_m - y.field2_a_m).abs() / field_scale);
        d[3] = d[3].max((x.current_a - y.current_a).abs());
    }
    d
}

/// Checks the converged closed form against the converged four-state
/// integration; returns the closed form's work (how many of its segments
/// were exact).
fn check(name: &str, preset: &Preset, end_s: f64) -> Stats {
    let (closed, stats) = run_at(preset, (FieldPropagation::ClosedForm, 1e-12), end_s, 1000.0);
    let integrated = run(preset, (FieldPropagation::Integrated, 1e-12), end_s);
    let [position, velocity, field, current] = differences(&closed, &integrated);
    // Each converged run is within a few 1e-9 of the limit over 20 s (the
    // paper-rig at rtol 1e-12 and 1e-13: 4e-9 rad apart); a wrong field,
    // current or event would show at 1e-4 or more.
    assert!(
        position < 1e-8 && velocity < 1e-8 && field < 1e-8 && current < 1e-8,
        "{name}: Δθ {position:.2e} rad, Δθ̇ {velocity:.2e} rad/s, ΔH {field:.2e} rel, Δi {current:.2e} A"
    );
    // The run is not trivial: the current changes sign (so segments are
    // split at its zero) and the link moves.
    let signs = closed
        .windows(2)
        .filter(|w| w[0].current_a * w[1].current_a < 0.0)
        .count();
    assert!(signs > 2, "{name}: the current changed sign {signs} times");
    stats
}

/// The share of a 1 kHz run's segments that were exact.
fn exact_share(stats: &Stats, end_s: f64) -> f64 {
    stats.exact_steps as f64 / (1000.0 * end_s)
}

#[test]
fn the_paper_rig_without_its_encoder() {
    let stats = check("paper-rig", &rig(0.5, 0.0), 20.0);
    // Its first 20 s are post-yield throughout: nearly every segment exact.
    assert!(exact_share(&stats, 20.0) > 0.99, "{stats:?}");
}

/// Over 100 s the cycle grows until the driving clutch is partly pre-yield
/// near the cycle's fastest point: the closed form's segments are then
/// exact and integrated in turn, and it still agrees with the four-state
/// integration.
#[test]
fn the_grown_cycle_leaves_the_post_yield_regime_and_returns() {
    let stats = check("paper-rig, 100 s", &rig(0.5, 0.0), 100.0);
    let share = exact_share(&stats, 100.0);
    assert!(
        (0.5..0.95).contains(&share),
        "exact share {share}: {stats:?}"
    );
}

#[test]
fn a_delay_that_is_not_a_multiple_of_the_period() {
    let mut p = rig(0.5, 0.01);
    p.controller.delay_s = Some(0.00037);
    check("delay 0.37 ms", &p, 20.0);
}

#[test]
fn no_driver_lag_and_the_model_velocity() {
    let mut p = rig(0.5, 0.0);
    p.driver = None;
    p.controller.velocity = mrlc_core::model::clock::VelocitySource::Model;
    p.controller.velocity_filter_hz = None;
    check("no driver", &p, 20.0);
    // Between the sample instants the trajectory is the steps' dense
    // output: the fields' slopes at a step's start must be those of the
    // command just applied (regression: the previous command's were used
    // without a driver lag: 2e-7 of the largest field off between samples).
    let between = |fields| run_at(&p, (fields, 1e-12), 5.0, 1234.5).0;
    let [.., field, _] = differences(
        &between(FieldPropagation::ClosedForm),
        &between(FieldPropagation::Integrated),
    );
    assert!(
        field < 1e-8,
        "no driver, between samples: ΔH {field:.2e} rel"
    );
}

#[test]
fn a_driver_as_slow_as_the_magnetic_circuit() {
    let mut p = rig(0.5, 0.0);
    // 2π·f_drv = λ: the lag factor's removable singularity.
    p.driver = Some(Driver {
        bandwidth_hz: p.magnetic.lambda1_per_s / (2.0 * std::f64::consts::PI),
    });
    check("f_drv = λ/2π", &p, 20.0);
}

#[test]
fn the_tanh_law_at_a_slow_rate() {
    let mut p = rig(0.5, 0.0);
    p.fluid.yield_stress = YieldStressLaw::Tanh {
        slope_pa_per_a_m: 0.3,
        saturation_pa: 600.0,
    };
    p.controller.sample_period_s = Some(0.005);
    p.controller.delay_s = Some(0.005);
    p.controller.velocity_filter_hz = Some(50.0);
    let stats = check("tanh, 200 Hz", &p, 20.0);
    // The tanh law is nowhere affine in H: no exact segment.
    assert_eq!(stats.exact_steps, 0);
}

/// At the default tolerance (rtol 1e-8) the closed form's 20 s run of the
/// paper-rig is within 1e-8 rad of the converged one (measured: 5.7e-10
/// rad, about the converged reference's own error; the four-state
/// integration's is 1.3e-7): its segments there are exact, and the few it
/// integrates are single third-order steps of 1 ms.
#[test]
fn the_default_tolerance_keeps_the_closed_form_within_a_fraction_of_a_count() {
    let p = rig(0.5, 0.0);
    let fast = run(&p, (FieldPropagation::ClosedForm, 1e-8), 20.0);
    let converged = run(&p, (FieldPropagation::Integrated, 1e-12), 20.0);
    let [position, velocity, ..] = differences(&fast, &converged);
    assert!(
        position < 1e-8 && velocity < 1e-8,
        "Δθ {position:.2e} rad, Δθ̇ {velocity:.2e} rad/s"
    );
}
