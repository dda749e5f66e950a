//! `mrlc plot` of a tracking run and of a run that stuck by friction: the
//! reference over θ, the tracking-error panel, the sticks of stuck.csv
//! shaded on the position panel; a run with neither keeps its two panels.

mod common;

use common::mrlc;
use std::path::Path;

/// Simulates `args` into `dir/run`, then plots it with `plot` (extra
/// flags); returns the time response's SVG and the PNG's height, px.
fn plotted(dir: &Path, args: &[&str], plot: &[&str]) -> (String, u32) {
    let mut run = vec!["simulate", "--out", "run"];
    run.extend_from_slice(args);
    let out = mrlc(dir, &run);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut draw = vec!["plot", "run"];
    draw.extend_from_slice(plot);
    let out = mrlc(dir, &draw);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let svg = std::fs::read_to_string(dir.join("run/time_response.svg")).unwrap();
    let png = std::fs::read(dir.join("run/time_response.png")).unwrap();
    // The IHDR chunk: width at bytes 16..20, height at 20..24.
    let height = u32::from_be_bytes(png[20..24].try_into().unwrap());
    (svg, height)
}

#[test]
fn a_sine_run_gets_its_reference_and_a_tracking_error_panel() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "--kp",
        "0.5",
        "--kd",
        "0.1",
        "--t-end",
        "40",
        "--reference",
        "sine:0,0.1,0.05",
    ];
    let (svg, height) = plotted(dir.path(), &args, &[]);
    assert!(svg.contains("reference θ_ref"), "the reference over θ");
    assert!(svg.contains("tracking error"), "the error's panel");
    assert!(!svg.contains("stuck (friction)"));
    // Three panels of 310 px and the 140 px frame.
    assert_eq!(height, 140 + 3 * 310);
    // Asked for, the panels are the ones listed.
    let (svg, height) = plotted(dir.path(), &args, &["--signals", "position"]);
    assert!(!svg.contains("tracking error") && height == 140 + 310);
}

#[test]
fn a_run_that_stuck_has_its_sticks_shaded_and_a_plain_run_has_none() {
    let dir = tempfile::tempdir().unwrap();
    let friction = [
        "--kp",
        "0.5",
        "--kd",
        "0.1",
        "--t-end",
        "20",
        "--set",
        "load.coulomb_friction_n_m=0.03",
    ];
    let (svg, height) = plotted(dir.path(), &friction, &[]);
    assert!(dir.path().join("run/stuck.csv").exists());
    assert!(svg.contains("stuck (friction)"));
    assert!(!svg.contains("tracking error") && !svg.contains("reference θ_ref"));
    assert_eq!(height, 140 + 2 * 310);
    let plain = tempfile::tempdir().unwrap();
    let (svg, height) = plotted(
        plain.path(),
        &["--kp", "0.5", "--kd", "0.1", "--t-end", "20"],
        &[],
    );
    assert!(!plain.path().join("run/stuck.csv").exists());
    assert!(!svg.contains("stuck") && !svg.contains("tracking error"));
    assert_eq!(height, 140 + 2 * 310);
}

#[test]
fn a_missing_error_column_and_a_bad_stuck_row_are_refused_by_name() {
    let dir = tempfile::tempdir().unwrap();
    let out = mrlc(dir.path(), &["simulate", "--t-end", "5", "--out", "run"]);
    assert!(out.status.success());
    let out = mrlc(
        dir.path(),
        &["plot", "run", "--signals", "position,tracking-error"],
    );
    let message = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{message}");
    assert!(
        message.contains("no tracking_error_rad column"),
        "{message}"
    );
    let stuck = "start_s,end_s,position_rad,until_end,holds,from_direction,field1_a_m,field2_a_m\n\
                 2,1,0,false,false,0,0,0\n";
    std::fs::write(dir.path().join("run/stuck.csv"), stuck).unwrap();
    let out = mrlc(dir.path(), &["plot", "run"]);
    let message = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{message}");
    assert!(
        message.contains("line 2: start_s = 2 and end_s = 1"),
        "{message}"
    );
    assert!(!message.contains("panicked"));
}
