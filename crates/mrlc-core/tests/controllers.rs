//! The controller families of model.md §12 checked against what does not
//! share their code: the linear layer's closed-loop poles against the
//! eigenvalues of a finite-difference Jacobian of the full nonlinear model
//! (with the controller's states) at the equilibrium; the exact ki_max and
//! a lead network's stability against simulations of the full model; and a
//! PID without integral or filter against the PD it reduces to.

use mrlc_core::classify::{classify, Class, ClassifierOptions};
use mrlc_core::linear::{Damping, LinearLoop};
use mrlc_core::model::controller::MAX_CONTROLLER_STATES;
use mrlc_core::model::{DrivenWithStates, Model};
use mrlc_core::numerics::ode::OdeSystem;
use mrlc_core::preset::{Preset, Setting};
use mrlc_core::simulate::{simulate, Scenario, SimulationOptions};
use mrlc_core::test_models::paper_with;
use nalgebra::{Complex, DMatrix};

mod common;
use common::same_spectrum;

/// The paper preset at (kp, kd) with `settings` applied.
fn model(kp: f64, kd: f64, settings: &[&str]) -> Model {
    paper_with(kp, kd, settings).model().unwrap()
}

/// The full model's right-hand side in the coordinates where it is smooth
/// about the equilibrium: y = (θ, θ̇, ΔH = H1 − H2, x_c…). ΔH obeys
/// −λ·ΔH + c·i exactly and a linear yield law makes the torque a function
/// of ΔH (model.md §5), so any split of ΔH into the two fields gives the
/// same rates.
fn reduced_rates<const N: usize>(system: &DrivenWithStates, y: &[f64]) -> Vec<f64> {
    let mut x = [0.0; N];
    x[0] = y[0];
    x[1] = y[1];
    x[2] = y[2].max(0.0);
    x[3] = (-y[2]).max(0.0);
    x[4..].copy_from_slice(&y[3..]);
    let d = system.derivative(0.0, &x);
    let mut out = vec![d[0], d[1], d[2] - d[3]];
    out.extend_from_slice(&d[4..]);
    out
}

/// Eigenvalues of the central-difference Jacobian of [`reduced_rates`] at
/// the origin.
fn jacobian_eigenvalues<const N: usize>(model: &Model) -> Vec<Complex<f64>> {
    let excitation = Default::default();
    let system = DrivenWithStates::new(model, &excitation);
    let n = N - 1;
    let scale = |k: usize| {
        if k == 2 {
            1e-6 * model.field_per_ampere()
        } else {
            1e-6
        }
    };
    let mut j = DMatrix::zeros(n, n);
    for k in 0..n {
        let mut plus = vec![0.0; n];
        let mut minus = vec![0.0; n];
        plus[k] = scale(k);
        minus[k] = -scale(k);
        let (fp, fm) = (
            reduced_rates::<N>(&system, &plus),
            reduced_rates::<N>(&system, &minus),
        );
        for r in 0..n {
            j[(r, k)] = (fp[r] - fm[r]) / (2.0 * scale(k));
        }
    }
    j.complex_eigenvalues().iter().copied().collect()
}

#[test]
fn the_exact_poles_of_every_family_are_the_eigenvalues_of_the_full_models_jacobian() {
    let families: [(&str, &[&str]); 5] = [
        (
            "pid",
            &["controller.kind=pid", "controller.ki_a_per_rad_s=0.004"],
        ),
        (
            "pid with filter",
            &[
                "controller.kind=pid",
                "controller.ki_a_per_rad_s=0.004",
                "controller.derivative_filter_s=0.02",
            ],
        ),
        (
            "lead_lag",
            &[
                "controller.kind=lead_lag",
                "controller.lead_gain=1.2",
                "controller.lead_zero_s=0.8",
                "controller.lead_pole_s=0.1",
            ],
        ),
        (
            "transfer_function",
            &[
                "controller.kind=transfer_function",
                "controller.kp_a_per_rad=0",
                "controller.kd_a_s_per_rad=0",
                "controller.numerator=0.03,0.5,0.002",
                "controller.denominator=0.01,1.0,0.0",
            ],
        ),
        (
            "transfer_function of order 3",
            &[
                "controller.kind=transfer_function",
                "controller.kp_a_per_rad=0",
                "controller.kd_a_s_per_rad=0",
                "controller.numerator=0.0006,0.06,0.5",
                "controller.denominator=0.0001,0.03,1.1,1.0",
            ],
        ),
    ];
    for (name, settings) in families {
        let m = model(0.5, 0.03, settings);
        let exact = LinearLoop::new(&m, Damping::Fluid)
            .unwrap()
            .poles_per_s(1.0);
        let states = m.controller().states();
        assert!((1..=MAX_CONTROLLER_STATES).contains(&states), "{name}");
        let fd = match states {
            1 => jacobian_eigenvalues::<5>(&m),
            2 => jacobian_eigenvalues::<6>(&m),
            3 => jacobian_eigenvalues::<7>(&m),
            _ => jacobian_eigenvalues::<8>(&m),
        };
        // Central differences of step 1e-6 on a smooth field: 1e-6 relative.
        same_spectrum(&exact, &fd, 1e-6).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
}

fn class_of(m: &Model, end_s: f64) -> Class {
    let scenario = Scenario {
        end_s,
        ..Scenario::default()
    };
    let sim = simulate(m, &scenario, &SimulationOptions::default(), |_| {}).unwrap();
    classify(&sim, &ClassifierOptions::default()).class
}

#[test]
fn the_integrator_makes_the_loop_cycle_beyond_the_exact_ki_max_and_not_below_it() {
    // kp = 0.5, kd = 0.06: the PD settles (kd_min = 0.0238).
    let pid = |ki: f64| {
        let ki = format!("controller.ki_a_per_rad_s={ki}");
        model(0.5, 0.06, &["controller.kind=pid", &ki])
    };
    let pd = model(0.5, 0.06, &[]);
    assert_eq!(class_of(&pd, 300.0), Class::Converged);
    let ki_max = LinearLoop::new(&pid(0.01), Damping::Fluid)
        .unwrap()
        .ki_max()
        .unwrap();
    assert!(ki_max > 0.0 && ki_max.is_finite(), "{ki_max}");
    // The boundary: stable just below, unstable just above.
    let at = |ki: f64| LinearLoop::new(&pid(ki), Damping::Fluid).unwrap().stable();
    assert!(at(ki_max * (1.0 - 1e-6)) && !at(ki_max * (1.0 + 1e-6)));
    // The full model agrees on either side.
    assert_eq!(class_of(&pid(0.5 * ki_max), 600.0), Class::Converged);
    assert_eq!(class_of(&pid(1.5 * ki_max), 600.0), Class::LimitCycle);
}

#[test]
fn a_lead_network_removes_the_pds_cycle() {
    // kd = 0.01 < kd_min = 0.0238 at kp = 0.5: the PD cycles.
    let pd = model(0.5, 0.01, &[]);
    assert!(!LinearLoop::new(&pd, Damping::Fluid).unwrap().stable());
    assert_eq!(class_of(&pd, 300.0), Class::LimitCycle);
    // A lead of 1.2·(0.8 s + 1)/(0.1 s + 1) in front buys the phase.
    let lead = model(
        0.5,
        0.01,
        &[
            "controller.kind=lead_lag",
            "controller.lead_gain=1.2",
            "controller.lead_zero_s=0.8",
            "controller.lead_pole_s=0.1",
        ],
    );
    assert!(LinearLoop::new(&lead, Damping::Fluid).unwrap().stable());
    assert_eq!(class_of(&lead, 300.0), Class::Converged);
}

#[test]
fn a_pid_without_integral_or_filter_runs_as_the_pd_to_rounding() {
    let pd = model(0.5, 0.03, &[]);
    let pid = model(
        0.5,
        0.03,
        &["controller.kind=pid", "controller.ki_a_per_rad_s=0"],
    );
    let mut options = SimulationOptions::default();
    options.sample_rate_hz = Some(10.0);
    let run = |m: &Model| {
        let mut samples = Vec::new();
        simulate(m, &Scenario::default(), &options, |s| samples.push(*s)).unwrap();
        samples
    };
    let (a, b) = (run(&pd), run(&pid));
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert!(
            (x.position_rad - y.position_rad).abs() <= 1e-12,
            "{x:?} {y:?}"
        );
        assert!((x.current_a - y.current_a).abs() <= 1e-12, "{x:?} {y:?}");
    }
}

/// The refusal of `settings` on the paper preset, as text.
fn refusal(settings: &[&str]) -> String {
    let settings: Vec<Setting> = settings.iter().map(|s| s.parse().unwrap()).collect();
    match Preset::paper()
        .with_settings(&settings)
        .and_then(|p| p.model())
    {
        Ok(_) => panic!("{settings:?} was accepted"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn a_bad_controller_is_refused_with_its_key_and_what_is_allowed() {
    let tf = |n: &str, d: &str| {
        [
            "controller.kind=transfer_function".to_string(),
            "controller.kp_a_per_rad=0".into(),
            "controller.kd_a_s_per_rad=0".into(),
            format!("controller.numerator={n}"),
            format!("controller.denominator={d}"),
        ]
    };
    let cases: Vec<(Vec<String>, &str)> = vec![
        // Improper: the numerator longer than the denominator.
        (tf("1,2,3", "1,1").to_vec(), "controller.numerator"),
        (tf("1", "0,1").to_vec(), "controller.denominator"),
        (tf("NaN", "1,1").to_vec(), "controller.numerator"),
        (tf("1", "1,inf").to_vec(), "controller.denominator"),
        // An unstable controller pole (s = +1) without the flag.
        (tf("1", "1,-1").to_vec(), "controller.unstable_poles"),
        // A pole at s = −1e308: far too stiff to integrate.
        (tf("1", "1,1e308,1e308").to_vec(), "controller.denominator"),
        (
            vec![
                "controller.kind=pid".into(),
                "controller.anti_windup=back_calculation".into(),
                "controller.current_limit_a=1".into(),
                "controller.tracking_time_s=0".into(),
            ],
            "controller.tracking_time_s",
        ),
        (
            vec![
                "controller.kind=lead_lag".into(),
                "controller.lead_zero_s=0.5".into(),
                "controller.lead_pole_s=0".into(),
            ],
            "controller.lead_pole_s",
        ),
        // A C(z) on a continuous loop.
        (
            {
                let mut v = tf("1", "1,-0.5").to_vec();
                v.push("controller.domain=z".into());
                v
            },
            "controller.domain",
        ),
        // A family's key with another kind.
        (
            vec!["controller.ki_a_per_rad_s=0.1".into()],
            "controller.ki_a_per_rad_s",
        ),
    ];
    for (settings, key) in cases {
        let settings: Vec<&str> = settings.iter().map(String::as_str).collect();
        let text = refusal(&settings);
        assert!(text.contains(key), "{settings:?}: {text}");
    }
}

#[test]
fn the_sampled_pids_exact_ki_max_tends_to_the_continuous_one_as_the_sample_period_shrinks() {
    let settings = ["controller.kind=pid", "controller.ki_a_per_rad_s=0.01"];
    let continuous = LinearLoop::new(&model(0.5, 0.06, &settings), Damping::Fluid)
        .unwrap()
        .ki_max()
        .unwrap();
    let mut errors = Vec::new();
    for ts in [1e-2, 1e-3, 1e-4] {
        let period = format!("controller.sample_period_s={ts}");
        let m = model(0.5, 0.06, &[settings[0], settings[1], &period]);
        let sampled = LinearLoop::new(&m, Damping::Fluid)
            .unwrap()
            .ki_max()
            .unwrap();
        errors.push((sampled / continuous - 1.0).abs());
    }
    // A hold costs phase ∝ ω·Ts/2: the gap shrinks about tenfold a decade.
    assert!(errors[0] > errors[1] && errors[1] > errors[2], "{errors:?}");
    assert!(errors[2] < 1e-3, "{errors:?}");
    assert!(errors[1] / errors[2] > 5.0, "{errors:?}");
}

#[test]
fn the_sampled_pids_boundary_is_where_the_sampled_simulation_starts_to_cycle() {
    let period = "controller.sample_period_s=0.005";
    let pid = |ki: f64| {
        let ki = format!("controller.ki_a_per_rad_s={ki}");
        model(0.5, 0.06, &["controller.kind=pid", &ki, period])
    };
    let ki_max = LinearLoop::new(&pid(0.01), Damping::Fluid)
        .unwrap()
        .ki_max()
        .unwrap();
    assert_eq!(class_of(&pid(0.5 * ki_max), 600.0), Class::Converged);
    assert_eq!(class_of(&pid(1.5 * ki_max), 600.0), Class::LimitCycle);
}

/// A transfer function takes its gains from its coefficients: `bound`
/// reports its own stability and margins and no kd_min / kp_max (they would
/// scan gains the law does not use), and `design`, laid out in kp and kd,
/// refuses it by name.
#[test]
fn a_transfer_functions_bound_is_its_own_stability_and_design_refuses_it() {
    use mrlc_core::report::{bound_report, design_report, Provenance, ReportError};
    use mrlc_core::request::{BoundRequest, DesignRequest};
    for (numerator, stable) in [("0.0006,0.06,0.5", false), ("0.0006,0.06,0.05", true)] {
        let settings: Vec<Setting> = [
            "controller.kp_a_per_rad=0",
            "controller.kd_a_s_per_rad=0",
            "controller.kind=transfer_function",
            &format!("controller.numerator={numerator}"),
            "controller.denominator=0.0001,0.03,1.1,1.0",
        ]
        .iter()
        .map(|s| s.parse().unwrap())
        .collect();
        let preset = Preset::paper().with_settings(&settings).unwrap();
        let model = preset.model().unwrap();
        let report = bound_report(
            Provenance::new(&preset, vec![]),
            &preset,
            &BoundRequest::default(),
        )
        .unwrap();
        assert!(report.kd_min.is_none() && report.kp_max.is_none());
        let op = report.operating_point.expect("the law as given");
        assert_eq!(op.kd_min_a_s_per_rad, None);
        assert_eq!(op.kp_max_a_per_rad, None);
        assert!(op.sides.is_empty());
        // Its verdict is the law's own exact stability.
        let exact = LinearLoop::new(&model, Damping::Fluid).unwrap().stable();
        assert_eq!(exact, stable, "numerator {numerator}");
        assert_eq!((op.margins.stable, op.cycle_free), (stable, stable));
        let refused = design_report(
            Provenance::new(&preset, vec![]),
            &preset,
            &DesignRequest::default(),
        )
        .unwrap_err();
        assert!(
            matches!(refused, ReportError::NeedsGains { report: "design" }),
            "{refused}"
        );
    }
}
