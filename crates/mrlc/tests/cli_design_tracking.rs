//! `mrlc design --reference`: the load and reference the report is for,
//! the tracking check of its gains (report.md, data/tracking.json, the
//! same run as `simulate --reference` from rest), and its refusals.

mod common;

use common::{f, json, mrlc};
use serde_json::Value;
use std::path::Path;

/// Runs `design --map-points 3 --out d` with `args` in `dir`; report.md.
fn design(dir: &Path, args: &[&str]) -> String {
    let mut all = vec!["design", "--map-points", "3", "--out", "d"];
    all.extend_from_slice(args);
    let out = mrlc(dir, &all);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::read_to_string(dir.join("d/report.md")).unwrap()
}

#[test]
fn the_tracking_check_is_simulates_run_from_rest() {
    let dir = tempfile::tempdir().unwrap();
    let gains = ["--kp", "0.5", "--kd", "0.1"];
    let sine = ["--reference", "sine:0,0.1,0.05", "--tracking-t-end", "400"];
    let report = design(dir.path(), &[&gains[..], &sine[..]].concat());
    let text = std::fs::read_to_string(dir.path().join("d/data/tracking.json")).unwrap();
    let tracking: Value = serde_json::from_str(&text).unwrap();
    let mut run = vec!["simulate", "--x0", "0,0,0,0", "--t-end", "400", "--json"];
    run.extend_from_slice(&gains);
    run.extend_from_slice(&sine[..2]);
    let simulated = json(&mrlc(dir.path(), &run));
    assert_eq!(tracking["report"], simulated["tracking"]);
    assert_eq!(tracking["report"]["class"], "tracking");
    assert_eq!(f(&tracking["kd_a_s_per_rad"]), 0.1);
    assert!(report.contains("## Designed for"));
    assert!(report.contains("- Load: none"));
    assert!(report.contains("sine of 0.1 rad at 0.05 Hz"));
    assert!(report.contains("## Tracking check"));
    assert!(report.contains("**Verdict: tracking.**"));
    // design.json is the bound report, as without a reference.
    let bound: Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("d/data/design.json")).unwrap(),
    )
    .unwrap();
    assert!(bound.get("tracking").is_none() && bound.get("kd_min").is_some());
}

#[test]
fn without_a_load_or_reference_the_report_is_as_before_and_a_load_is_stated() {
    let dir = tempfile::tempdir().unwrap();
    let report = design(dir.path(), &["--kp", "0.5", "--kd", "0.1"]);
    assert!(!report.contains("Designed for") && !report.contains("Tracking check"));
    assert!(!dir.path().join("d/data/tracking.json").exists());
    let report = design(
        dir.path(),
        &[
            "--kp",
            "0.5",
            "--kd",
            "0.1",
            "--set",
            "load.coulomb_friction_n_m=0.005",
        ],
    );
    assert!(
        report.contains("- Load: `load.coulomb_friction_n_m` = 0.005."),
        "{report}"
    );
    assert!(report.contains("Left out of the linear analysis: friction"));
    // A wall beyond the motion (it starts at 0.5 rad and stays within ±0.5).
    let wall = [
        "--set",
        "load.wall_position_rad=2",
        "--set",
        "load.wall_stiffness_n_m_per_rad=100",
    ];
    let report = design(
        dir.path(),
        &[&["--kp", "0.5", "--kd", "0.1"][..], &wall[..]].concat(),
    );
    assert!(report.contains("`load.wall_position_rad` = 2"), "{report}");
}

#[test]
fn bad_references_are_refused_clearly_and_a_gravity_load_is_designed_about_its_rest() {
    let dir = tempfile::tempdir().unwrap();
    for (args, words) in [
        (
            vec!["--reference", "step:1,0.1"],
            "a step has no tracking report",
        ),
        (
            vec!["--settling", "10"],
            "settling_s = 10 is out of range: allowed only with a reference",
        ),
        (
            vec!["--reference", "sine:0,0.1,nan"],
            "sine frequency_hz = NaN is out of range",
        ),
        (
            vec!["--reference", "sine:0,0.1,0.05", "--settling", "300"],
            "settling_s = 300 is out of range: allowed < tracking_t_end_s = 300 s",
        ),
        (
            vec![
                "--reference",
                "sine:0,0.1,600",
                "--set",
                "controller.sample_period_s=0.001",
            ],
            "allowed < 500 Hz, the Nyquist frequency",
        ),
    ] {
        let mut all = vec!["design", "--map-points", "3", "--out", "d"];
        all.extend_from_slice(&args);
        let out = mrlc(dir.path(), &all);
        let message = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{args:?}: {message}");
        assert!(message.contains(words), "{args:?}: {message}");
        assert!(!message.contains("panicked"));
    }
    // A gravity load is designed for about its loaded rest (the biased
    // balance), and the report says so.
    let out = mrlc(
        dir.path(),
        &[
            "design",
            "--map-points",
            "3",
            "--out",
            "g",
            "--reference",
            "sine:0,0.1,0.05",
            "--set",
            "load.gravity_moment_n_m=0.5",
        ],
    );
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let report = std::fs::read_to_string(dir.path().join("g/report.md")).unwrap();
    assert!(report.contains("## The loaded rest"), "{report}");
    assert!(report.contains("## Tracking check"), "{report}");
}
