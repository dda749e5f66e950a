//! `mrlc measure` on logs built in the test from the core's waveform
//! catalogue (`mrlc_core::measure::waveforms`): the hostile tester's issue,
//! one regression test per finding, and the reader's formats and limits.

use mrlc_core::measure::waveforms::{cycle_shapes, Sampling, Shape, Waveform};
use serde_json::Value;
use std::fmt::Write as _;
use std::path::Path;

mod common;
use common::{json, mrlc};

fn fails_with(dir: &Path, args: &[&str], needle: &str) {
    let out = mrlc(dir, args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} should fail");
    assert!(err.contains(needle), "{args:?}: `{needle}` not in: {err}");
}

/// The waveform as `mrlc simulate --log` writes a log (6-decimal time, 9-decimal angle).
fn write_log(path: &Path, w: &Waveform, header: Option<&str>, delimiter: char) {
    let mut text = String::new();
    if let Some(h) = header {
        text.push_str(h);
        text.push('\n');
    }
    for (t, x) in w.time_s.iter().zip(&w.position_rad) {
        writeln!(text, "{t:.6}{delimiter}{x:.9}").unwrap();
    }
    std::fs::write(path, text).unwrap();
}

fn measure_json(dir: &Path, name: &str, extra: &[&str]) -> Value {
    let mut args = vec!["measure", name, "--json"];
    args.extend_from_slice(extra);
    json(&mrlc(dir, &args))
}

fn f(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("no number `{key}` in {v}"))
}

/// Issue (hostile tester): trapezoid +8.1 %, triangle −4.7 %, clipped sine
/// +3.1 % (each "± 0.000000"), a dwell negative. Every rig cycle shape now
/// within 0.5 % and within its own stated uncertainty (+1e-8 for the log's
/// 9 printed decimals).
#[test]
fn cycle_shapes_measure_within_half_a_percent_and_their_uncertainty() {
    let dir = tempfile::tempdir().unwrap();
    for (k, shape) in cycle_shapes().into_iter().enumerate() {
        let w = Waveform::new(shape, 1.0, 1.0, &Sampling::default());
        let name = format!("shape{k}.csv");
        write_log(
            &dir.path().join(&name),
            &w,
            Some("time_s,position_rad"),
            ',',
        );
        let m = measure_json(dir.path(), &name, &[]);
        let (a, a_std) = (f(&m, "amplitude_rad"), f(&m, "amplitude_std_rad"));
        assert_eq!(m["class"], "limit_cycle", "{shape:?}: {m}");
        assert!(a > 0.0 && (a - 1.0).abs() < 5e-3, "{shape:?}: {a}");
        assert!((a - 1.0).abs() <= a_std + 1e-8, "{shape:?}: {a} ± {a_std}");
        assert!((f(&m, "frequency_hz") - 1.0).abs() < 1e-6, "{shape:?}: {m}");
    }
}

/// Issue (hostile tester): a ±1 rad, 1 Hz wave resting at ±0.2475 rad for
/// 0.1 s each half-period, densely sampled, panicked with `index out of
/// bounds` in measure/signal.rs.
#[test]
fn dwell_inside_the_schmitt_band_does_not_panic() {
    let dir = tempfile::tempdir().unwrap();
    let shape = Shape::Dwelling {
        level: 0.2475,
        dwell_fraction: 0.1,
    };
    for (k, phase) in [0.0, 0.25, 0.6].into_iter().enumerate() {
        let sampling = Sampling {
            rate_hz: 20_000.0,
            duration_s: 6.0,
            phase,
        };
        let w = Waveform::new(shape, 1.0, 1.0, &sampling);
        let name = format!("dwell{k}.csv");
        write_log(
            &dir.path().join(&name),
            &w,
            Some("time_s,position_rad"),
            ',',
        );
        let out = mrlc(dir.path(), &["measure", &name, "--json"]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!stderr.contains("panicked"), "{stderr}");
        let a = f(&json(&out), "amplitude_rad");
        assert!(a > 0.0 && (a - 1.0).abs() < 5e-3, "phase {phase}: {a}");
    }
}

/// Issue (hostile tester): a square wave was refused as "no oscillation"
/// (its median is one of its levels).
#[test]
fn square_wave_is_measured() {
    let dir = tempfile::tempdir().unwrap();
    let w = Waveform::new(Shape::Square, 0.5, 2.0, &Sampling::default());
    write_log(
        &dir.path().join("sq.csv"),
        &w,
        Some("time_s,position_rad"),
        ',',
    );
    let m = measure_json(dir.path(), "sq.csv", &[]);
    assert!((f(&m, "amplitude_rad") - 0.5).abs() < 1e-6, "{m}");
    assert!((f(&m, "frequency_hz") - 2.0).abs() < 1e-5, "{m}");
}

/// Issue (hostile tester): a decaying log was an error ("log longer"); it is
/// a result with its class and growth per period.
#[test]
fn decaying_and_growing_logs_report_class_and_growth() {
    let dir = tempfile::tempdir().unwrap();
    for (growth, class) in [(0.96, "decaying"), (1.02, "growing")] {
        let w = Waveform::growing(Shape::Sine, 0.3, 1.5, growth, &Sampling::default());
        let name = format!("trend{growth}.csv");
        write_log(
            &dir.path().join(&name),
            &w,
            Some("time_s,position_rad"),
            ',',
        );
        let m = measure_json(dir.path(), &name, &[]);
        assert_eq!(m["class"], class, "{m}");
        assert!(
            (f(&m, "growth_per_period") / growth - 1.0).abs() < 1e-3,
            "{m}"
        );
        assert!(f(&m, "growth_per_period_std") >= 0.0);
        assert!((f(&m, "frequency_hz") - 1.5).abs() < 1e-3, "{m}");
    }
}

/// Issue (hostile tester): `measure /dev/zero` grew memory without bound.
/// A source with no line breaks is refused at its first line's limit, and a
/// file over --max-bytes before it is read.
#[test]
fn unbounded_and_oversized_inputs_are_refused_naming_the_line() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    if Path::new("/dev/zero").exists() {
        fails_with(d, &["measure", "/dev/zero"], "line 1 is longer than 64 KiB");
    }
    std::fs::write(d.join("long.csv"), vec![b'1'; 70 << 10]).unwrap();
    fails_with(d, &["measure", "long.csv"], "line 1 is longer than 64 KiB");
    let w = Waveform::new(Shape::Sine, 1.0, 1.0, &Sampling::default());
    write_log(&d.join("ok.csv"), &w, Some("time_s,position_rad"), ',');
    fails_with(
        d,
        &["measure", "ok.csv", "--max-bytes", "1000"],
        "larger than --max-bytes 1000",
    );
}

/// Issue (hostile tester): `simulate --log-rate 1e7` wrote 6-decimal time
/// stamps with duplicates. The log writer now prints enough digits (its own
/// test in tests/hardening.rs); here a log with stamps rounded to 1e-6 s at
/// 10 MHz, as it was, is refused naming the line and the problem.
#[test]
fn repeated_time_stamps_are_refused_naming_the_line_and_the_cause() {
    let dir = tempfile::tempdir().unwrap();
    let mut text = String::from("time_s,position_rad\n");
    for k in 0..2000 {
        let t = k as f64 * 1e-7;
        text.push_str(&format!(
            "{t:.6},{:.9}\n",
            (2.0 * std::f64::consts::PI * t).sin()
        ));
    }
    std::fs::write(dir.path().join("fast.csv"), text).unwrap();
    // Line 2 holds t = 0.000000, line 3 the same rounded stamp.
    fails_with(dir.path(), &["measure", "fast.csv"], "line 3: time");
    fails_with(
        dir.path(),
        &["measure", "fast.csv"],
        "too coarse for the sampling rate",
    );
}

#[test]
fn tab_semicolon_whitespace_and_headerless_logs_are_read() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let w = Waveform::new(Shape::Sine, 0.4, 1.25, &Sampling::default());
    write_log(&d.join("tab.tsv"), &w, Some("time_s\tposition_rad"), '\t');
    write_log(&d.join("semi.csv"), &w, Some("time_s;position_rad"), ';');
    write_log(&d.join("space.txt"), &w, None, ' ');
    write_log(&d.join("bare.csv"), &w, None, ',');
    let reference = measure_json(d, "tab.tsv", &[]);
    for (name, extra) in [
        ("semi.csv", &[][..]),
        ("space.txt", &[][..]),
        (
            "bare.csv",
            &["--time-column", "1", "--position-column", "2"][..],
        ),
        (
            "tab.tsv",
            &["--position-column", "2", "--delimiter", "tab"][..],
        ),
    ] {
        let m = measure_json(d, name, extra);
        assert_eq!(m["frequency_hz"], reference["frequency_hz"], "{name}");
        assert_eq!(m["amplitude_rad"], reference["amplitude_rad"], "{name}");
    }
    assert!((f(&reference, "amplitude_rad") - 0.4).abs() < 1e-4);
    fails_with(
        d,
        &["measure", "bare.csv", "--time-column", "time_s"],
        "no header row",
    );
    fails_with(
        d,
        &["measure", "bare.csv", "--position-column", "3"],
        "no column 3",
    );
    fails_with(
        d,
        &["measure", "bare.csv", "--time-column", "0"],
        "--time-column = 0 is out of range",
    );
}

#[test]
fn json_reports_class_and_uncertainty_keys_with_units() {
    let dir = tempfile::tempdir().unwrap();
    let w = Waveform::new(Shape::Triangle, 0.7, 1.0, &Sampling::default());
    write_log(
        &dir.path().join("tri.csv"),
        &w,
        Some("time_s,position_rad"),
        ',',
    );
    let m = measure_json(dir.path(), "tri.csv", &[]);
    for key in [
        "log",
        "samples",
        "class",
        "frequency_hz",
        "frequency_std_hz",
        "period_s",
        "period_std_s",
        "amplitude_rad",
        "amplitude_std_rad",
        "amplitude_spread_rad",
        "amplitude_resolution_rad",
        "amplitude_sampled_rad",
        "noise_rad",
        "growth_per_period",
        "growth_per_period_std",
        "cycles_used",
        "cycles",
    ] {
        assert!(!m[key].is_null(), "no `{key}` in {m}");
    }
}
