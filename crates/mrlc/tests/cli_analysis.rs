//! `mrlc predict`, `mrlc bound` and `mrlc describe` run as a user would
//! (docs/analysis.md).

mod common;
use common::{f, json_tmp as json, mrlc_tmp as mrlc, refused_tmp as refused};

#[test]
fn predict_json_has_the_keys_of_the_issue_and_names_the_damping() {
    let v = json(&[
        "predict", "--preset", "paper", "--kp", "0.5", "--kd", "0", "--json",
    ]);
    assert_eq!(v["hurwitz_stable"], false);
    assert_eq!(v["damping"], "fluid");
    let c = &v["corrected"];
    assert_eq!(c["limit_cycle"], true);
    assert_eq!(c["stable"], true);
    // Simulated with the full model (`mrlc simulate --kp 0.5 --kd 0 --t-end 300`, rtol 1e-8): 0.19704 Hz,
    // 2.4487 rad; the issue's targets are 5 % and 15 %.
    assert!((f(&c["frequency_hz"]) / 0.19704 - 1.0).abs() < 0.05, "{c}");
    assert!((f(&c["amplitude_rad"]) / 2.4487 - 1.0).abs() < 0.15, "{c}");
    let roots = v["paper"]["roots"].as_array().unwrap();
    assert_eq!(roots.len(), 1, "kd = 0 has no root kp·τ_l/kd");
    let v = json(&[
        "predict",
        "--kp",
        "0.5",
        "--kd",
        "0.01",
        "--damping",
        "paper",
        "--json",
    ]);
    assert_eq!(v["damping"], "paper");
    let spurious = v["paper"]["roots"]
        .as_array()
        .unwrap()
        .iter()
        .find(|r| r["root"] == "kp_tau_l_over_kd")
        .unwrap()
        .clone();
    assert_eq!(spurious["satisfies_p_jw"], false, "E6: {spurious}");
}

#[test]
fn predict_prints_a_table_with_units() {
    let out = mrlc(&["predict", "--kp", "0.5", "--kd", "0.01"]);
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    for needle in [
        "damping fluid",
        "N·m/A",
        "Hz",
        "rad/s",
        "E6",
        "limit cycle         yes",
    ] {
        assert!(text.contains(needle), "missing `{needle}` in\n{text}");
    }
}

#[test]
fn bound_reproduces_the_simulated_boundary_and_answers_e7() {
    let v = json(&["bound", "--preset", "paper", "--kp", "0.5", "--json"]);
    let k = &v["kd_min"];
    let sim = &k["simulated"];
    assert_eq!(sim["status"], "found");
    let (osc, settled) = (f(&sim["oscillating_gain"]), f(&sim["settled_gain"]));
    // Fig. 12 / model.md §9: kd = 0.01 cycles and kd = 0.026 settles.
    assert!(0.01 < osc && osc < settled && settled < 0.026, "{sim}");
    assert!(settled - osc <= f(&sim["tolerance"]));
    // Below the roll-off the model is exactly linear with b + 2℘2, so the
    // simulated boundary brackets the exact fluid-damping one (to 2 tolerances).
    let exact = f(&k["exact_fluid_damping"]);
    assert!(osc - 1e-4 <= exact && exact <= settled + 1e-4, "{k}");
    assert!(sim["simulations"].as_u64().unwrap() >= 3);
    // E7: eq. 29 does not give 0.025.
    let e7 = v["e7"].as_array().unwrap();
    let row = |m: &str| e7.iter().find(|r| r["method"] == m).unwrap().clone();
    assert_eq!(row("paper_eq29")["gives_0_025"], false);
    assert_eq!(row("exact_paper_damping")["gives_0_025"], false);
    assert_eq!(row("exact_fluid_damping")["gives_0_025"], true);
    let out = mrlc(&["bound", "--kp", "0.5"]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("does NOT give 0.025") && text.contains("simulations run"),
        "{text}"
    );
}

#[test]
fn bound_with_kd_gives_kp_max() {
    let v = json(&["bound", "--kd", "0.01", "--no-simulated", "--json"]);
    let k = &v["kp_max"];
    for key in ["paper_eq29", "exact_paper_damping", "exact_fluid_damping"] {
        assert!(f(&k[key]) > 0.0, "{key}: {k}");
    }
    assert!(k["simulated"].is_null());
    assert!(v.get("kd_min").is_none());
}

#[test]
fn describe_holds_numerical_against_closed_forms() {
    let v = json(&[
        "describe",
        "--preset",
        "paper",
        "--amplitudes",
        "0.5,2,5",
        "--json",
    ]);
    for form in ["continuous_dead_zone", "switched_gain"] {
        let rows = v[form].as_array().unwrap();
        assert_eq!(rows.len(), 3);
        for r in rows {
            assert!(
                (f(&r["closed_form"]) - f(&r["numerical"])).abs() < 1e-12,
                "{r}"
            );
        }
    }
    let roll = v["clutch_roll_off"].as_array().unwrap();
    // Issue 15: every amplitude is in units of the threshold δ.
    assert_eq!(f(&roll[0]["describing_n_m_s"]), 0.0, "0.5 δ is below δ");
    assert!(f(&roll[2]["describing_n_m_s"]) < 0.0, "5 δ rolls off");
    let delta = f(&v["clutch_roll_off_shape"]["threshold_rad_s"]);
    assert!((f(&roll[1]["amplitude_rad_s"]) - 2.0 * delta).abs() < 1e-12 * delta);
}

#[test]
fn bad_input_fails_with_a_message_naming_it() {
    for (args, needle) in [
        (vec!["predict", "--kp", "-1"], "kp"),
        (vec!["describe", "--amplitudes", "1,x"], "--amplitudes"),
        (vec!["describe", "--amplitudes", "1,-2"], "--amplitudes"),
        (vec!["bound", "--kd", "-0.1"], "kd = -0.1 is out of range"),
        (
            vec!["bound", "--tolerance", "0"],
            "tolerance = 0 is out of range",
        ),
        (vec!["predict", "--damping", "viscous"], "viscous"),
    ] {
        let out = mrlc(&args);
        assert!(!out.status.success(), "{args:?} succeeded");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

#[test]
fn bound_under_gravity_states_the_rest_it_linearised_about() {
    let gravity = "load.gravity_moment_n_m=0.5";
    let v = json(&["bound", "--set", gravity, "--no-simulated", "--json"]);
    let rest = &v["linearised_about"];
    let (theta, current) = (f(&rest["position_rad"]), f(&rest["current_a"]));
    let slope = f(&rest["torque_slope_n_m_per_a"]);
    // The PD at kp = 0.5 holds it with i = kp·(−θ), and with the linear
    // yield law k_T·i balances gravity's 0.5·cos θ (θ_0 = π/2).
    assert!(
        theta < 0.0 && (current - 0.5 * -theta).abs() < 1e-12,
        "{rest}"
    );
    assert!((slope * current - 0.5 * theta.cos()).abs() < 1e-9, "{rest}");
    let stiffness = f(&rest["load_stiffness_n_m_per_rad"]);
    assert!((stiffness - 0.5 * -theta.sin()).abs() < 1e-12, "{rest}");
    assert_eq!(rest["moves_with_kp"], true);
    // The unloaded kd_min is 0.023845 (model.md §8); gravity's stiffness
    // lowers it here. E7, the paper's unloaded claim, is not answered.
    let exact = f(&v["kd_min"]["exact_fluid_damping"]);
    assert!(exact > 0.0 && exact < 0.0235, "{v}");
    assert!(v.get("e7").is_none());
    let out = mrlc(&["bound", "--set", gravity, "--no-simulated"]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("linearised about the loaded rest") && text.contains("θ_eq"),
        "{text}"
    );
    // Without a load nothing is said about a rest.
    let v = json(&["bound", "--no-simulated", "--json"]);
    assert!(v.get("linearised_about").is_none());
    // Beyond what the 0.5 A limit holds: refused with the largest moment,
    // k_T·0.5/cos(0.5/kp) (the rest at the limit droops to θ = −1 rad).
    let message = refused(&[
        "bound",
        "--set",
        gravity,
        "--set",
        "controller.current_limit_a=0.5",
        "--no-simulated",
    ]);
    let largest = format!("{:.6}", slope * 0.5 / 1f64.cos());
    assert!(
        message.contains("load.gravity_moment_n_m = 0.5 N·m") && message.contains(&largest),
        "{message}"
    );
}

#[test]
fn predict_under_gravity_is_the_biased_balance_with_its_mean() {
    let light = "load.gravity_moment_n_m=0.1";
    let v = json(&["predict", "--kd", "0.01", "--set", light, "--json"]);
    let c = &v["corrected"];
    let b = &c["bias"];
    assert_eq!(c["limit_cycle"], true);
    assert_eq!(b["solved_for"], "mean_position_rad");
    let (theta_m, i_m) = (f(&b["mean_position_rad"]), f(&b["mean_current_a"]));
    // A PD's mean current is kp·(0 − θ_m), kp = 0.5 the preset's.
    assert!((i_m + 0.5 * theta_m).abs() < 1e-15, "{b}");
    for key in [
        "rest_position_rad",
        "rest_current_a",
        "position_min_rad",
        "position_max_rad",
        "current_min_a",
        "current_max_a",
        "second_harmonic_ratio",
    ] {
        assert!(b[key].is_f64(), "{key}: {b}");
    }
    assert_eq!(b["current_crosses_zero"], true);
    // Exact orbit (`mrlc orbit --kd 0.01 --set load.gravity_moment_n_m=0.1`):
    // period 4.99424 s, half peak-to-peak 2.30536 rad; the unloaded
    // prediction's targets are 5 % and 15 % (docs/validation.md).
    assert!((2.0 * std::f64::consts::PI / f(&c["frequency_rad_s"]) / 4.99424 - 1.0).abs() < 0.05);
    assert!((f(&c["amplitude_rad"]) / 2.30536 - 1.0).abs() < 0.15);
    assert_eq!(c["confident"], true);
    // The paper's unloaded eqs. 24–27 are not shown about a loaded rest.
    assert!(v.get("paper").is_none(), "{v}");
    // Unloaded, no bias key.
    let v = json(&["predict", "--kd", "0.01", "--json"]);
    assert!(v["corrected"].get("bias").is_none());
    // The text says which balance it is; a heavier load is flagged.
    let out = mrlc(&[
        "predict",
        "--kd",
        "0.01",
        "--set",
        "load.gravity_moment_n_m=0.2",
    ]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("biased (dual-input) harmonic balance about the loaded rest")
            && text.contains("mean (θ_m, i_m)")
            && text.contains("second_harmonic_large"),
        "{text}"
    );
    let message = refused(&["predict", "--set", light, "--roll-off", "clutch-law"]);
    assert!(message.contains("roll_off = clutch_law"), "{message}");
    let message = refused(&["describe", "--kd", "0.01", "--set", light, "--out", "x"]);
    assert!(message.contains("give --yield-stress"), "{message}");
}
