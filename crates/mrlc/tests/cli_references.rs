//! `mrlc simulate --reference` through the real binary: the tracking
//! report it prints and writes, the columns trajectory.csv gains, and its
//! answers to bad references (docs/references.md).

mod common;

use common::{f, json, mrlc};
use serde_json::Value;
use std::path::Path;

/// The error message of a refused run in `dir` (exit code 1, no panic).
fn refused(dir: &Path, args: &[&str]) -> String {
    let out = mrlc(dir, args);
    let message = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(1), "{args:?}: {message}");
    assert!(!message.contains("panicked"), "{args:?}: {message}");
    message
}

/// trajectory.csv's header and rows.
fn trajectory(dir: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(String::from).collect();
    let rows = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    (header, rows)
}

#[test]
fn a_sine_run_writes_its_reference_and_error_and_reports_them() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "simulate",
        "--kp",
        "0.5",
        "--kd",
        "0.1",
        "--x0",
        "0,0,0,0",
        "--t-end",
        "400",
        "--reference",
        "sine:0,0.1,0.05",
        "--out",
        "run",
        "--json",
    ];
    let summary = json(&mrlc(dir.path(), &args));
    let tracking = &summary["tracking"];
    assert_eq!(tracking["class"], "tracking", "{tracking}");
    assert_eq!(tracking["reference"], "sine");
    assert_eq!(f(&tracking["settling_s"]), 200.0);
    assert_eq!(f(&tracking["reference_frequency_hz"]), 0.05);
    // The free loop's classes do not apply to a driven loop.
    assert_eq!(summary["class"], "undetermined");
    assert_eq!(summary["decided_by"], "undecided");
    // Every row's error is its reference less its position, and the
    // report's RMS and peak are the rows' from 200 s on.
    let (header, rows) = trajectory(&dir.path().join("run"));
    let column = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (t, x, r, e) = (
        column("time_s"),
        column("position_rad"),
        column("reference_rad"),
        column("tracking_error_rad"),
    );
    assert_eq!((r, e), (9, 10), "{header:?}");
    for row in &rows {
        assert_eq!(row[e], row[r] - row[x]);
        let expected = 0.1 * (2.0 * std::f64::consts::PI * 0.05 * row[t]).sin();
        assert!((row[r] - expected).abs() < 1e-15);
    }
    let settled: Vec<f64> = rows
        .iter()
        .filter(|w| w[t] >= 200.0)
        .map(|w| w[e])
        .collect();
    let rms = (settled.iter().map(|v| v * v).sum::<f64>() / settled.len() as f64).sqrt();
    let peak = settled.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!((f(&tracking["rms_error_rad"]) / rms - 1.0).abs() < 1e-12);
    assert_eq!(f(&tracking["peak_error_rad"]), peak);
    // summary.json is the printed JSON; scenario.json names the sine.
    let written: Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("run/summary.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(written, summary);
    let scenario: Value = serde_json::from_str(
        &std::fs::read_to_string(dir.path().join("run/scenario.json")).unwrap(),
    )
    .unwrap();
    assert_eq!(f(&scenario["reference"]["sine"]["frequency_hz"]), 0.05);
}

#[test]
fn the_text_report_names_the_cycle_riding_on_the_tracking() {
    let dir = tempfile::tempdir().unwrap();
    let out = mrlc(
        dir.path(),
        &[
            "simulate",
            "--kp",
            "0.5",
            "--kd",
            "0",
            "--t-end",
            "600",
            "--reference",
            "sine:0,0.1,0.0437",
        ],
    );
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains(
            "tracking           tracking_with_cycle (sine reference, read from 300 s for 300 s)"
        ),
        "{text}"
    );
    assert!(text.contains("cycle              0.197"), "{text}");
}

#[test]
fn a_step_run_keeps_its_nine_columns_and_has_no_tracking_report() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "simulate", "--t-end", "5", "--step", "1,0.3", "--out", "run", "--json",
    ];
    let summary = json(&mrlc(dir.path(), &args));
    assert!(summary.get("tracking").is_none(), "{summary}");
    let (header, _) = trajectory(&dir.path().join("run"));
    assert_eq!(header.len(), 9, "{header:?}");
}

#[test]
fn a_cubic_table_from_a_csv_is_tracked() {
    let dir = tempfile::tempdir().unwrap();
    let mut csv = String::from("# a slow sine, every 0.25 s\ntime_s,position_rad\n");
    for k in 0..=1600 {
        let t = k as f64 * 0.25;
        csv += &format!(
            "{t},{}\n",
            0.1 * (2.0 * std::f64::consts::PI * 0.05 * t).sin()
        );
    }
    std::fs::write(dir.path().join("ref.csv"), csv).unwrap();
    let summary = json(&mrlc(
        dir.path(),
        &[
            "simulate",
            "--kd",
            "0.1",
            "--x0",
            "0,0,0,0",
            "--t-end",
            "400",
            "--reference",
            "table:ref.csv,cubic",
            "--json",
        ],
    ));
    let tracking = &summary["tracking"];
    assert_eq!(tracking["class"], "tracking", "{tracking}");
    assert_eq!(tracking["reference"], "table");
    // The table's own line is the sine's frequency.
    let f_ref = f(&tracking["reference_frequency_hz"]);
    assert!((f_ref - 0.05).abs() < 1e-5, "{f_ref}");
}

#[test]
fn bad_tables_are_refused_by_their_line_and_value() {
    let dir = tempfile::tempdir().unwrap();
    let cases = [
        (
            "time_s,position_rad\n0,0\n2,1\n1.5,0\n",
            "line 4: time_s = 1.5 is not after the previous row's 2: times must increase",
        ),
        (
            "time_s,position_rad\n0,0\n1,NaN\n",
            "line 3: position_rad = NaN is out of range: allowed finite",
        ),
        (
            "time_s,position_rad\n0,0\n",
            "has 1 row(s): it needs at least 2",
        ),
        (
            "time_s,angle_rad\n0,0\n1,1\n",
            "line 1: no column `position_rad` (columns: time_s, angle_rad)",
        ),
        ("", "the reference table is empty"),
        (
            "time_s,position_rad\n0,0\n1,one\n",
            "line 3: position_rad = `one` is not a number",
        ),
    ];
    for (k, (contents, expected)) in cases.iter().enumerate() {
        let name = format!("bad{k}.csv");
        std::fs::write(dir.path().join(&name), contents).unwrap();
        let reference = format!("table:{name}");
        let message = refused(
            dir.path(),
            &["simulate", "--t-end", "10", "--reference", &reference],
        );
        assert!(
            message.contains(&format!("reference table {name}: ")) && message.contains(expected),
            "{contents:?}: {message}"
        );
        // Said once, not repeated by the error's chain.
        assert_eq!(message.matches(expected).count(), 1, "{message}");
    }
    let message = refused(dir.path(), &["simulate", "--reference", "table:absent.csv"]);
    assert!(
        message.contains("cannot read the reference table absent.csv"),
        "{message}"
    );
}

#[test]
fn bad_references_are_refused_by_their_key_value_and_range() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&[&str], &str); 9] = [
        (
            &["--reference", "sine:0,0.1,-1"],
            "sine frequency_hz = -1 is out of range: allowed > 0 Hz and finite",
        ),
        (
            &["--reference", "sine:0,0.1,inf"],
            "sine frequency_hz = inf is out of range: allowed > 0 Hz and finite",
        ),
        (
            &["--reference", "sine:0,-0.1,1"],
            "sine amplitude_rad = -0.1 is out of range: allowed >= 0 rad and finite",
        ),
        (
            &["--reference", "ramp:nan,0,1"],
            "ramp rate_rad_s = NaN is out of range: allowed finite",
        ),
        (
            &["--reference", "ramp:0.1,2,1"],
            "ramp end_s = 1 is out of range: allowed >= ramp start_s = 2 and finite",
        ),
        (
            &["--preset", "paper-rig", "--reference", "sine:0,0.1,600"],
            "sine frequency_hz = 600 is out of range: allowed < 500 Hz, the Nyquist frequency of the controller sampled every 0.001 s",
        ),
        (
            &["--reference", "sine:0,0.1"],
            "sine takes OFFSET_RAD,AMPLITUDE_RAD,FREQUENCY_HZ[,PHASE_RAD], got 2 value(s)",
        ),
        (
            &["--reference", "square:1,2"],
            "`square` is not a kind of reference",
        ),
        (
            &["--reference", "sine:0,0.1,1", "--settling", "10"],
            "settling_s = 10 is out of range: allowed < t_end_s = 10 s and finite",
        ),
    ];
    for (extra, expected) in cases {
        let mut args = vec!["simulate", "--t-end", "10"];
        args.extend(extra);
        let message = refused(dir.path(), &args);
        assert!(message.contains(expected), "{extra:?}: {message}");
    }
    // One reference a run.
    let out = mrlc(
        dir.path(),
        &["simulate", "--step", "1,0.3", "--reference", "ramp:0.1,0,1"],
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("cannot be used with"));
}
