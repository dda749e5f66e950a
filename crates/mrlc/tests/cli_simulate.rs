//! `mrlc simulate` through the real binary: the paper's simulated cases
//! (Figs. 10–12), the files it writes, and its answers to bad input.

use serde_json::Value;
use std::path::Path;
use std::process::{Command, Output};

fn mrlc(args: &[&str], dir: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_mrlc"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("mrlc runs")
}

fn summary(kp: &str, kd: &str) -> Value {
    let dir = tempfile::tempdir().unwrap();
    let out = mrlc(
        &[
            "simulate", "--preset", "paper", "--kp", kp, "--kd", kd, "--t-end", "300", "--json",
        ],
        dir.path(),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("--json prints JSON")
}

fn class(kp: &str, kd: &str) -> String {
    summary(kp, kd)["class"].as_str().unwrap().to_string()
}

#[test]
fn fig10_kp_0_1_converges() {
    assert_eq!(class("0.1", "0"), "converged");
}

#[test]
fn fig11_kp_0_5_kd_0_is_a_limit_cycle() {
    let s = summary("0.5", "0");
    assert_eq!(s["class"], "limit_cycle");
    let f = s["frequency_hz"].as_f64().unwrap();
    let p = s["period_s"].as_f64().unwrap();
    assert!((f * p - 1.0).abs() < 1e-12);
    assert!(s["amplitude_rad"].as_f64().unwrap() > 0.5);
    assert!((s["growth_per_period"].as_f64().unwrap() - 1.0).abs() < 1e-3);
    for key in ["steps", "rejected_steps", "rhs_evaluations"] {
        assert!(s["stats"][key].as_u64().unwrap() > 0, "{key}");
    }
    // The continuous loop has no exact segments.
    assert_eq!(s["stats"]["exact_steps"], 0);
}

#[test]
fn fig12_kd_0_01_cycles_and_kd_0_026_settles() {
    assert_eq!(class("0.5", "0.01"), "limit_cycle");
    assert_eq!(class("0.5", "0.026"), "converged");
}

#[test]
fn writes_trajectory_and_summary() {
    let dir = tempfile::tempdir().unwrap();
    let out = mrlc(
        &[
            "simulate",
            "--kp",
            "0.5",
            "--kd",
            "0",
            "--t-end",
            "10",
            "--sample-rate",
            "50",
            "--out",
            "run",
        ],
        dir.path(),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(dir.path().join("run/trajectory.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "time_s,position_rad,velocity_rad_s,field1_a_m,field2_a_m,current_a,commanded_current_a,torque1_n_m,torque2_n_m"
    );
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 501, "0 to 10 s at 50 Hz, both ends included");
    assert!(rows[0].starts_with("0.0,0.5,0.0,0.0,0.0,"), "{}", rows[0]);
    assert!(rows[500].starts_with("10.0,"), "{}", rows[500]);
    let s: Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("run/summary.json")).unwrap(),
    )
    .unwrap();
    for key in [
        "class",
        "amplitude_rad",
        "period_s",
        "frequency_hz",
        "growth_per_period",
        "stats",
    ] {
        assert!(s.get(key).is_some(), "summary.json lacks {key}");
    }
}

fn refused(args: &[&str], dir: &Path) -> String {
    let out = mrlc(args, dir);
    assert!(!out.status.success(), "accepted {args:?}");
    String::from_utf8_lossy(&out.stderr).to_string()
}

#[test]
fn bad_input_is_refused_with_field_value_and_range() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let e = refused(&["simulate", "--kp", "nan"], d);
    assert!(
        e.contains("controller.kp_a_per_rad = NaN") && e.contains("A/rad"),
        "{e}"
    );
    let e = refused(&["simulate", "--kd", "-0.1"], d);
    assert!(e.contains("controller.kd_a_s_per_rad = -0.1"), "{e}");
    let e = refused(&["simulate", "--t-end", "-5"], d);
    assert!(e.contains("end_s = -5"), "{e}");
    let e = refused(&["simulate", "--x0", "0.5,0"], d);
    assert!(e.contains("--x0 takes 4"), "{e}");
    let e = refused(&["simulate", "--rtol", "2"], d);
    assert!(e.contains("rtol = 2") && e.contains("(0, 1)"), "{e}");
    let e = refused(&["simulate", "--preset", "nope"], d);
    assert!(e.contains("unknown preset `nope`"), "{e}");

    let text = mrlc_core::preset::PAPER_TOML.replace(
        "shaft_inertia_kg_m2 = 3.7e-3",
        "shaft_inertia_kg_m2 = -3.7e-3",
    );
    std::fs::write(d.join("bad.toml"), text).unwrap();
    let e = refused(&["simulate", "--config", "bad.toml"], d);
    assert!(
        e.contains("link.shaft_inertia_kg_m2 = -0.0037")
            && e.contains("kg·m²")
            && e.contains("bad.toml"),
        "{e}"
    );
    let e = refused(&["simulate", "--config", "missing.toml"], d);
    assert!(e.contains("missing.toml"), "{e}");
}

/// Friction's bad values (issue 24's list), each named by its key with the
/// value and what is allowed.
#[test]
fn bad_friction_is_refused_by_its_key() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let friction = |settings: &[&str]| {
        let mut args = vec!["simulate", "--t-end", "1"];
        for s in settings {
            args.extend(["--set", s]);
        }
        refused(&args, d)
    };
    let e = friction(&["load.coulomb_friction_n_m=0.05", "load.stiction_n_m=0.03"]);
    assert!(
        e.contains("load.stiction_n_m = 0.03") && e.contains(">= load.coulomb_friction_n_m"),
        "{e}"
    );
    let e = friction(&["load.coulomb_friction_n_m=-0.01"]);
    assert!(e.contains("load.coulomb_friction_n_m = -0.01"), "{e}");
    let e = friction(&[
        "load.coulomb_friction_n_m=0.01",
        "load.stribeck_velocity_rad_s=0",
    ]);
    assert!(
        e.contains("load.stribeck_velocity_rad_s = 0") && e.contains("> 0"),
        "{e}"
    );
    let e = friction(&["load.stiction_n_m=0.05"]);
    assert!(
        e.contains("load.stiction_n_m") && e.contains("load.coulomb_friction_n_m"),
        "{e}"
    );
    let e = friction(&[
        "load.wall_position_rad=0.5",
        "load.wall_stiffness_n_m_per_rad=nan",
    ]);
    assert!(e.contains("load.wall_stiffness_n_m_per_rad = NaN"), "{e}");
}

/// `KEY=none` on the command line: the paper-rig without its rig is the
/// paper's continuous loop; `preset keys` marks what can be left out.
#[test]
fn none_leaves_the_rig_out_and_preset_keys_says_which_keys_may() {
    let dir = tempfile::tempdir().unwrap();
    let json = |extra: &[&str]| {
        let mut args = vec!["simulate", "--t-end", "20", "--json"];
        args.extend(extra);
        let out = mrlc(&args, dir.path());
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice::<serde_json::Value>(&out.stdout).unwrap()
    };
    let rig = [
        "--preset",
        "paper-rig",
        "--set",
        "controller.sample_period_s=none",
        "--set",
        "controller.delay_s=none",
        "--set",
        "controller.velocity=none",
        "--set",
        "controller.velocity_filter_hz=none",
        "--set",
        "encoder.counts_per_rev=none",
        "--set",
        "driver.bandwidth_hz=none",
    ];
    let (stripped, paper) = (json(&rig), json(&[]));
    for key in ["final_position_rad", "final_velocity_rad_s", "stats"] {
        assert_eq!(stripped[key], paper[key], "{key}");
    }
    let out = mrlc(&["preset", "keys"], dir.path());
    let text = String::from_utf8(out.stdout).unwrap();
    let line = |key: &str| {
        text.lines()
            .find(|l| l.starts_with(key))
            .unwrap()
            .to_string()
    };
    assert!(line("driver.bandwidth_hz").ends_with("KEY=none leaves it out"));
    assert!(!line("magnetic.lambda1_per_s").contains("none"));
}

#[test]
fn preset_show_prints_a_loadable_preset_with_sources() {
    let dir = tempfile::tempdir().unwrap();
    let out = mrlc(&["preset", "show", "paper"], dir.path());
    assert!(out.status.success());
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("Table I") && text.contains("assumed"));
    std::fs::write(
        dir.path().join("copy.toml"),
        text.replace("speed_rad_s = 3.0", "speed_rad_s = 4.0"),
    )
    .unwrap();
    let out = mrlc(
        &[
            "simulate",
            "--config",
            "copy.toml",
            "--t-end",
            "5",
            "--json",
        ],
        dir.path(),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

fn json(args: &[&str]) -> Value {
    let dir = tempfile::tempdir().unwrap();
    let out = mrlc(args, dir.path());
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("--json prints JSON")
}

#[test]
fn set_applies_after_the_preset_and_is_recorded() {
    // --set kp=… is the same run as --kp …; a tied key is the same run as
    // the config file that spells out the values it ties.
    let by_flag = json(&["simulate", "--kp", "0.8", "--t-end", "60", "--json"]);
    let by_set = json(&["simulate", "--set", "kp=0.8", "--t-end", "60", "--json"]);
    assert_eq!(by_flag["amplitude_rad"], by_set["amplitude_rad"]);
    assert_eq!(by_set["settings"][0], "kp=0.8");

    let dir = tempfile::tempdir().unwrap();
    let paper = mrlc_core::Preset::paper();
    let tied = paper
        .with(&"magnetic.time_constant_s".parse().unwrap(), 0.05)
        .unwrap();
    let config = dir.path().join("fast.toml");
    std::fs::write(&config, tied.to_toml_string()).unwrap();
    let by_config = json(&[
        "simulate",
        "--config",
        config.to_str().unwrap(),
        "--t-end",
        "60",
        "--json",
    ]);
    let by_tied = json(&[
        "simulate",
        "--set",
        "magnetic.time_constant_s=0.05",
        "--t-end",
        "60",
        "--json",
    ]);
    assert_eq!(by_config["period_s"], by_tied["period_s"]);
    assert_ne!(by_tied["period_s"], by_set["period_s"]);

    let dir = tempfile::tempdir().unwrap();
    for (set, needle) in [
        ("magnetic.lambda_x=3", "not a key of the preset"),
        ("kp=-3", "controller.kp_a_per_rad = -3 is out of range"),
        ("kp", "expected KEY=VALUE"),
        ("clutch.output_disks=2.5", "a whole number"),
    ] {
        let out = mrlc(&["predict", "--set", set], dir.path());
        assert!(!out.status.success(), "{set}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "{set}: {err}");
    }
}
