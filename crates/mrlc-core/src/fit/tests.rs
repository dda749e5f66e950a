use super::*;
use crate::orbit::find_orbit;

fn keys(names: &[&str]) -> Vec<Key> {
    names.iter().map(|n| n.parse().unwrap()).collect()
}

fn fig13() -> Vec<FitPoint> {
    FitPoint::paper()
}

/// The actuator of the validation: the paper preset with λ = 25 1/s and c
/// scaled to hold k_T (the tied key magnetic.time_constant_s = 0.04 s).
fn truth() -> Preset {
    Preset::paper()
        .with(&"magnetic.time_constant_s".parse().unwrap(), 0.04)
        .unwrap()
}

/// Exact orbit frequencies and amplitudes of `preset` at these gains.
fn exact_points(preset: &Preset, gains: &[(f64, f64)], with_amplitude: bool) -> Vec<FitPoint> {
    gains
        .iter()
        .map(|&(kp, kd)| {
            let model = preset.with_gains(kp, kd).unwrap().model().unwrap();
            let o = find_orbit(&model, &ShootingOptions::default()).unwrap();
            let mut p = FitPoint::frequency(kp, kd, o.frequency_hz);
            p.frequency_std_hz = Some(1e-6 * o.frequency_hz);
            if with_amplitude {
                p.amplitude_rad = Some(o.amplitude_rad);
                p.amplitude_std_rad = Some(1e-5 * o.amplitude_rad);
            }
            p
        })
        .collect()
}

/// Issue 14: fitting λ and c (θ̇_m fixed) to Fig. 13's two frequencies
/// reproduces both to 1e-6 (two equations, two unknowns: an exact solve).
#[test]
fn fig13_fit_of_lambda_and_c_reproduces_both_frequencies_to_1e_6() {
    let names = ["magnetic.lambda_per_s", "magnetic.c_per_m_s"];
    let fit = fit(
        &Preset::paper(),
        &keys(&names),
        &fig13(),
        &FitOptions::default(),
    )
    .unwrap();
    assert!(fit.converged, "{:?}", fit.termination);
    for p in &fit.points {
        let rel = p.fitted_frequency_hz / p.frequency_hz - 1.0;
        assert!(rel.abs() < 1e-6, "{}: {rel:e}", p.label);
    }
    assert_eq!(fit.degrees_of_freedom, 0);
    let lambda = &fit.parameters.0[0];
    assert!(lambda.ci95[0] < lambda.value && lambda.value < lambda.ci95[1]);
    // The fitted preset really has these frequencies (independent shooting).
    let model = fit.preset.with_gains(2.0, 0.0).unwrap().model().unwrap();
    let o = find_orbit(&model, &ShootingOptions::default()).unwrap();
    assert!((o.frequency_hz / 2.4876 - 1.0).abs() < 1e-6);
}

/// Each fitted value within 1e-6 of the truth, and its 95 % interval
/// covering it.
fn recovered(fit: &Fit, expected: [f64; 2]) {
    for (p, t) in fit.parameters.0.iter().zip(expected) {
        assert!(
            (p.value / t - 1.0).abs() < 1e-6,
            "{}: {} vs {t}",
            p.key,
            p.value
        );
        assert!(
            p.ci95[0] <= t && t <= p.ci95[1],
            "{}: {:?} vs {t}",
            p.key,
            p.ci95
        );
    }
}

/// Exact orbits of the λ = 25 1/s actuator at gains with kd > 0, fitted
/// from the paper preset's λ = 7.69 and c: the truth comes back to 1e-6
/// and the 95 % intervals cover it.
#[test]
fn exact_orbit_data_recover_lambda_and_c_of_a_faster_circuit() {
    let truth = truth();
    let gains = [(1.5, 0.0), (2.0, 0.02), (3.0, 0.04), (4.0, 0.1)];
    let points = exact_points(&truth, &gains, false);
    let names = ["magnetic.lambda_per_s", "magnetic.c_per_m_s"];
    let fit = fit(
        &Preset::paper(),
        &keys(&names),
        &points,
        &FitOptions::default(),
    )
    .unwrap();
    assert!(fit.converged, "{:?}", fit.termination);
    let expected = [truth.magnetic.lambda1_per_s, truth.magnetic.c1_per_m_s];
    recovered(&fit, expected);
}

/// Three free keys from two frequencies: refused before any iteration.
#[test]
fn three_keys_from_two_frequencies_are_refused() {
    let names = [
        "magnetic.lambda_per_s",
        "magnetic.c_per_m_s",
        "motor.speed_rad_s",
    ];
    let err = fit(
        &Preset::paper(),
        &keys(&names),
        &fig13(),
        &FitOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(err, FitError::NotIdentifiable { .. }), "{err}");
    assert!(
        err.to_string()
            .contains("3 free keys from 2 measured values"),
        "{err}"
    );
}

/// λ, c and τ_T are dependent: set in that order, τ_T fixes λ = 1/τ_T and
/// scales c by λ/λ_set, so λ_set and c_set moving together by the same
/// factor change nothing. Refused by the singular values, naming that
/// combination.
#[test]
fn dependent_keys_are_refused_by_their_singular_values() {
    let names = [
        "magnetic.lambda_per_s",
        "magnetic.c_per_m_s",
        "magnetic.time_constant_s",
    ];
    let gains = [(1.5, 0.0), (3.0, 0.04), (2.0, 0.0)];
    let points = exact_points(&truth(), &gains, false);
    let err = fit(
        &Preset::paper(),
        &keys(&names),
        &points,
        &FitOptions::default(),
    )
    .unwrap_err();
    let text = err.to_string();
    assert!(matches!(err, FitError::NotIdentifiable { .. }), "{text}");
    let combination = "magnetic.lambda_per_s (+0.71) magnetic.c_per_m_s (+0.71)";
    let opposite = "magnetic.lambda_per_s (-0.71) magnetic.c_per_m_s (-0.71)";
    assert!(
        text.contains(combination) || text.contains(opposite),
        "{text}"
    );
}

#[test]
fn gains_counts_duplicates_and_zero_values_cannot_be_free() {
    let paper = Preset::paper();
    let o = FitOptions::default();
    for names in [
        vec!["kp"],
        vec!["clutch.output_disks"],
        vec!["magnetic.lambda_per_s", "magnetic.lambda_per_s"],
    ] {
        let err = fit(&paper, &keys(&names), &fig13(), &o).unwrap_err();
        assert!(
            matches!(err, FitError::BadFreeKey { .. }),
            "{names:?}: {err}"
        );
    }
    let no_friction = paper
        .with(&"link.viscous_friction_n_m_s".parse().unwrap(), 0.0)
        .unwrap();
    let err = fit(
        &no_friction,
        &keys(&["link.viscous_friction_n_m_s"]),
        &fig13(),
        &o,
    );
    assert!(matches!(err, Err(FitError::BadFreeKey { .. })), "{err:?}");
}

/// kp = 0.1, kd = 0 settles on the paper preset (Fig. 10): no cycle there.
#[test]
fn a_point_without_a_cycle_in_the_model_is_named() {
    let mut points = fig13();
    points.push(FitPoint::frequency(0.1, 0.0, 0.1));
    let err = fit(
        &Preset::paper(),
        &keys(&["magnetic.lambda_per_s"]),
        &points,
        &FitOptions::default(),
    )
    .unwrap_err();
    assert!(matches!(err, FitError::NoCycle { index: 3, .. }), "{err}");
}

/// The plan's predicted σ against an actual fit with that cycle added: at
/// the truth, with exact data (χ² ≈ 0, so no scaling), the fit's covariance
/// is (F₀ + g·gᵀ/σ²)⁻¹, what the plan computes from F₀ and one gradient.
#[test]
fn the_planned_std_is_the_std_of_the_fit_with_that_cycle_added() {
    let truth = truth();
    let names = keys(&["magnetic.time_constant_s", "magnetic.c_per_m_s"]);
    let points = exact_points(&truth, &[(1.5, 0.0), (2.0, 0.0)], false);
    let fitted = fit(&truth, &names, &points, &FitOptions::default()).unwrap();
    let candidates = [(3.0, 0.0), (3.0, 0.04)].map(|(kp, kd)| Candidate {
        kp_a_per_rad: kp,
        kd_a_s_per_rad: kd,
    });
    let o = PlanOptions {
        frequency_rel_std: 1e-6, // as exact_points states
        ..PlanOptions::default()
    };
    let planned = plan(&truth, &names, Some(&fitted.information), &candidates, &o).unwrap();
    for (c, p) in candidates.iter().zip(&planned) {
        let mut more = points.clone();
        more.extend(exact_points(
            &truth,
            &[(c.kp_a_per_rad, c.kd_a_s_per_rad)],
            false,
        ));
        let actual = fit(&truth, &names, &more, &FitOptions::default()).unwrap();
        for (k, key) in p.keys.iter().enumerate() {
            let (predicted, got) = (key.rel_std.unwrap(), actual.parameters.0[k].ln_std);
            assert!(
                (predicted / got - 1.0).abs() < 1e-3,
                "{c:?} {}: {predicted} vs {got}",
                key.key
            );
            assert!(predicted <= key.current_rel_std.unwrap());
        }
    }
}

/// Issue 14, item 5: where the quasi-linear relations hold, `identify` and
/// the full-model fit agree. docs/measurement.md §4: on the shaft-only rig
/// (no link, J = 3.7e-3 kg·m²) at kp = 1.02·kp_max(kd) for kd over a
/// decade, `identify` is 0.09 % off τ_T. Here the data are exact orbit
/// frequencies (σ 1e-6 relative); the fit, started from `identify`'s
/// estimate, recovers the truth, and `identify` lands within 1 % of it.
#[test]
fn identify_and_the_full_fit_agree_just_past_the_hurwitz_boundary() {
    use crate::linear::{Damping, LinearModel};
    use crate::measure::{identify, IdentifyOptions, MeasuredPoint};
    let rig = Preset::paper()
        .with(&"link.link_inertia_kg_m2".parse().unwrap(), 0.0)
        .unwrap();
    let lin = LinearModel::new(&rig.model().unwrap(), Damping::Fluid).unwrap();
    let (j, b, tau, kt) = (
        lin.inertia_kg_m2,
        lin.b_lin_n_m_s,
        lin.tau_t_s,
        lin.k_t_n_m_per_a,
    );
    // model.md §8: the exact Hurwitz boundary solved for kp.
    let kp_max = |kd: f64| (j + b * tau) * (b + kt * kd) / (j * tau * kt);
    let gains: Vec<(f64, f64)> = [0.02, 0.05, 0.1, 0.2]
        .iter()
        .map(|&kd| (1.02 * kp_max(kd), kd))
        .collect();
    let points = exact_points(&rig, &gains, false);
    let measured: Vec<MeasuredPoint> = points
        .iter()
        .map(|p| MeasuredPoint {
            kp_a_per_rad: p.kp_a_per_rad,
            kd_a_s_per_rad: p.kd_a_s_per_rad,
            frequency_hz: p.frequency_hz,
            frequency_std_hz: None,
        })
        .collect();
    let quasi = identify(&measured, &IdentifyOptions::default()).unwrap();
    let names = keys(&["magnetic.time_constant_s", "magnetic.c_per_m_s"]);
    // The quick quasi-linear estimate starts the full fit.
    let start = rig.with(&names[0], quasi.tau_t_s.value).unwrap();
    let full = fit(&start, &names, &points, &FitOptions::default()).unwrap();
    let tau_full = full.parameters.0[0].value;
    assert!(
        (tau_full / tau - 1.0).abs() < 1e-6,
        "full fit τ_T {tau_full} vs {tau}"
    );
    let tau_quasi = quasi.tau_t_s.value;
    assert!(
        (tau_quasi / tau_full - 1.0).abs() < 0.01,
        "identify {tau_quasi} vs fit {tau_full}"
    );
    // Started far off (τ_T = 0.2 s) the fit can end in a secondary minimum
    // of the narrow λ–c valley (seen when written: τ_T = 0.1364 s, χ² = 230
    // for 2 degrees of freedom at σ = 1e-6 relative); it must then say so.
    let far = rig.with(&names[0], 0.2).unwrap();
    let from_far = fit(&far, &names, &points, &FitOptions::default()).unwrap();
    let recovered = (from_far.parameters.0[0].value / tau - 1.0).abs() < 1e-6;
    let warned = from_far.warnings.iter().any(|w| w.contains("χ²/dof"));
    assert!(recovered || warned, "{:?}", from_far.warnings);
}

/// The same with a PID (ki = 0.05 A/(rad·s), model.md §12) on both the
/// truth and the fitted preset: each point's exact orbit carries the
/// integrator as a fifth state, and its warm start keeps it.
#[test]
fn exact_orbit_data_of_a_pid_loop_recover_lambda_and_c() {
    let settings: Vec<crate::preset::Setting> =
        ["controller.kind=pid", "controller.ki_a_per_rad_s=0.05"]
            .iter()
            .map(|s| s.parse().unwrap())
            .collect();
    let truth = truth().with_settings(&settings).unwrap();
    let base = Preset::paper().with_settings(&settings).unwrap();
    let gains = [(1.5, 0.0), (2.0, 0.02), (3.0, 0.04), (4.0, 0.1)];
    let points = exact_points(&truth, &gains, false);
    let names = ["magnetic.lambda_per_s", "magnetic.c_per_m_s"];
    let fit = fit(&base, &keys(&names), &points, &FitOptions::default()).unwrap();
    assert!(fit.converged, "{:?}", fit.termination);
    let expected = [truth.magnetic.lambda1_per_s, truth.magnetic.c1_per_m_s];
    recovered(&fit, expected);
}
