//! The integrators against problems with known solutions, their orders of
//! accuracy, and the adaptive integrator against the fixed-step RK4
//! reference on the paper's limit cycle.

use mrlc_core::numerics::ode::{dopri5, rk4, OdeSystem, Stats, Step, Tolerances};
use mrlc_core::simulate::Method;
use mrlc_core::{classify, ClassifierOptions, Preset, Scenario, SimulationOptions};
use std::ops::ControlFlow;

/// x'' = −x with x(0) = 1, x'(0) = 0: x = cos t.
struct Harmonic;
impl OdeSystem<2> for Harmonic {
    fn derivative(&self, _t: f64, x: &[f64; 2]) -> [f64; 2] {
        [x[1], -x[0]]
    }
}

/// y' = −2t·y, y(0) = 1: y = exp(−t²) (non-autonomous).
struct Gaussian;
impl OdeSystem<1> for Gaussian {
    fn derivative(&self, t: f64, y: &[f64; 1]) -> [f64; 1] {
        [-2.0 * t * y[0]]
    }
}

/// Tolerances so loose that every step is accepted: the step stays fixed.
fn fixed<const N: usize>(h: f64) -> Tolerances<N> {
    Tolerances {
        rtol: 1e9,
        atol: [1e9; N],
        max_step_s: h,
        max_steps: u64::MAX,
        initial_step_s: Some(h),
    }
}

/// (error at the end, largest error of the dense output at step midpoints).
fn dopri_errors(h: f64) -> (f64, f64) {
    let mut stats = Stats::default();
    let mut dense_error: f64 = 0.0;
    let out = dopri5::integrate(
        &Harmonic,
        0.0,
        [1.0, 0.0],
        10.0,
        &fixed(h),
        &mut stats,
        |s: &Step<2>| {
            let t = s.t0 + 0.5 * s.h;
            dense_error = dense_error.max((s.state_at(t)[0] - t.cos()).abs());
            ControlFlow::Continue(())
        },
    )
    .unwrap();
    ((out.state[0] - 10f64.cos()).abs(), dense_error)
}

fn rk4_errors(h: f64) -> (f64, f64) {
    let mut stats = Stats::default();
    let mut dense_error: f64 = 0.0;
    let (x, _) = rk4::integrate(
        &Harmonic,
        0.0,
        [1.0, 0.0],
        10.0,
        h,
        &mut stats,
        |s: &Step<2>| {
            let t = s.t0 + 0.5 * s.h;
            dense_error = dense_error.max((s.state_at(t)[0] - t.cos()).abs());
            ControlFlow::Continue(())
        },
    )
    .unwrap();
    ((x[0] - 10f64.cos()).abs(), dense_error)
}

#[test]
fn dormand_prince_is_fifth_order_with_accurate_dense_output() {
    let (e1, d1) = dopri_errors(0.1);
    let (e2, d2) = dopri_errors(0.05);
    let order = (e1 / e2).log2();
    let dense_order = (d1 / d2).log2();
    assert!((4.6..5.6).contains(&order), "observed order {order}");
    // Hairer's continuous extension is of order 4 (local error O(h⁵)).
    assert!(
        dense_order > 3.8,
        "observed dense-output order {dense_order}"
    );
}

#[test]
fn rk4_is_fourth_order_and_its_hermite_interpolant_too() {
    let (e1, d1) = rk4_errors(0.1);
    let (e2, d2) = rk4_errors(0.05);
    assert!(
        ((e1 / e2).log2() - 4.0).abs() < 0.3,
        "order {}",
        (e1 / e2).log2()
    );
    assert!((d1 / d2).log2() > 3.7, "dense order {}", (d1 / d2).log2());
}

#[test]
fn adaptive_run_meets_its_tolerance_on_a_non_autonomous_problem() {
    for rtol in [1e-6, 1e-9, 1e-12] {
        let tol = Tolerances {
            rtol,
            atol: [rtol * 1e-3],
            ..Tolerances::default()
        };
        let mut stats = Stats::default();
        let mut worst: f64 = 0.0;
        dopri5::integrate(
            &Gaussian,
            0.0,
            [1.0],
            3.0,
            &tol,
            &mut stats,
            |s: &Step<1>| {
                for k in 1..=4 {
                    let t = s.t0 + s.h * f64::from(k) / 4.0;
                    worst = worst.max((s.state_at(t)[0] - (-t * t).exp()).abs());
                }
                ControlFlow::Continue(())
            },
        )
        .unwrap();
        // Global error stays within a small multiple of the requested tolerance.
        assert!(worst < 50.0 * rtol, "rtol {rtol}: worst error {worst}");
        assert_eq!(
            stats.rhs_evaluations,
            2 + 6 * (stats.steps + stats.rejected_steps)
        );
    }
}

#[test]
fn step_collapse_is_reported_with_its_time() {
    /// y' = y², y(0) = 1 blows up at t = 1.
    struct BlowUp;
    impl OdeSystem<1> for BlowUp {
        fn derivative(&self, _t: f64, y: &[f64; 1]) -> [f64; 1] {
            [y[0] * y[0]]
        }
    }
    let mut stats = Stats::default();
    let err = dopri5::integrate(
        &BlowUp,
        0.0,
        [1.0],
        2.0,
        &Tolerances::default(),
        &mut stats,
        |_| ControlFlow::Continue(()),
    )
    .unwrap_err();
    let text = err.to_string();
    let time = match err {
        mrlc_core::numerics::ode::IntegrationError::StepSizeTooSmall { time_s, .. }
        | mrlc_core::numerics::ode::IntegrationError::NonFinite { time_s } => time_s,
        other => panic!("unexpected {other:?}"),
    };
    assert!((time - 1.0).abs() < 1e-3, "{text}");
}

/// Amplitude and frequency of the kp = 0.5, kd = 0 limit cycle (Fig. 11).
fn paper_cycle(options: SimulationOptions) -> (f64, f64) {
    let model = Preset::paper()
        .with_gains(0.5, 0.0)
        .unwrap()
        .model()
        .unwrap();
    let sim = mrlc_core::simulate(&model, &Scenario::default(), &options, |_| {}).unwrap();
    let c = classify(&sim, &ClassifierOptions::default());
    assert_eq!(c.class, mrlc_core::Class::LimitCycle, "{c:?}");
    (c.amplitude_rad.unwrap(), c.frequency_hz.unwrap())
}

#[test]
fn limit_cycle_is_independent_of_the_integrator() {
    let loose = paper_cycle({
        let mut o = SimulationOptions::default();
        o.rtol = 1e-6;
        o.atol = 1e-8;
        o
    });
    let tight = paper_cycle({
        let mut o = SimulationOptions::default();
        o.rtol = 1e-10;
        o.atol = 1e-12;
        o
    });
    let reference = paper_cycle({
        let mut o = SimulationOptions::default();
        o.method = Method::Rk4 { step_s: 2e-3 };
        o
    });
    let relative = |a: f64, b: f64| ((a - b) / b).abs();
    // Issue 2: better than 0.1 % between rtol 1e-6 and 1e-10, and with RK4.
    for (name, (a, f)) in [("rtol 1e-6", loose), ("rk4 2 ms", reference)] {
        assert!(
            relative(a, tight.0) < 1e-3,
            "{name}: amplitude {a} vs {}",
            tight.0
        );
        assert!(
            relative(f, tight.1) < 1e-3,
            "{name}: frequency {f} vs {}",
            tight.1
        );
    }
    eprintln!("amplitude/frequency: rtol 1e-6 {loose:?}, rtol 1e-10 {tight:?}, rk4 {reference:?}");
}
