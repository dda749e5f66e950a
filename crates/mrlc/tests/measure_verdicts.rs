//! Issue 26, item 1 (hostile suite): what `mrlc measure` says of a log it
//! should not take for a limit cycle, or must qualify. One table, one row a
//! finding of the issue, each a log built here (fixed seeds) and written as
//! `mrlc simulate --log` writes one (6-decimal time, 9-decimal angle); and
//! `fit --log` and `compare`, which take the same decision.

use mrlc_core::measure::waveforms::{Sampling, Shape, Waveform};
use rand::rngs::StdRng;
use rand::{RngExt, SeedableRng};
use serde_json::Value;
use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::Path;

mod common;
use common::mrlc;

fn write_log(path: &Path, t: &[f64], x: &[f64]) {
    let mut text = String::from("time_s,position_rad\n");
    for (t, x) in t.iter().zip(x) {
        writeln!(text, "{t:.6},{x:.9}").unwrap();
    }
    std::fs::write(path, text).unwrap();
}

fn normal(rng: &mut StdRng) -> f64 {
    let u1 = 1.0 - rng.random::<f64>();
    let u2 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
}

fn times(duration_s: f64, rate_hz: f64) -> Vec<f64> {
    (0..(duration_s * rate_hz) as usize)
        .map(|i| i as f64 / rate_hz)
        .collect()
}

fn f(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("no number `{key}` in {v}"))
}

/// What a row expects of `mrlc measure --json`.
enum Expect {
    /// Exit 0, `verdict: no_cycle`, and no frequency.
    NoCycle,
    /// Refused, the message naming all of these.
    Refused(&'static [&'static str]),
    /// A cycle of this class at this frequency (within 2σ) and amplitude
    /// (within 1σ, the log's printed decimals aside), with these warnings.
    Cycle {
        class: &'static str,
        frequency_hz: f64,
        amplitude_rad: Option<f64>,
        warnings: &'static [&'static str],
    },
}

/// A row: its name, its samples, extra flags, and what is expected.
struct Row {
    name: &'static str,
    log: (Vec<f64>, Vec<f64>),
    flags: &'static [&'static str],
    expect: Expect,
}

fn rows() -> Vec<Row> {
    let mut rng = StdRng::seed_from_u64(2026);
    let t = times(20.0, 1000.0);
    let noise: Vec<f64> = t.iter().map(|_| normal(&mut rng)).collect();
    let noisy_sine = |sigma: f64, rng: &mut StdRng| -> Vec<f64> {
        t.iter()
            .map(|&t| (2.0 * PI * t + 0.3).sin() + sigma * normal(rng))
            .collect()
    };
    let sine_at = |rate: f64| {
        let t = times(40.0, rate);
        let x = t.iter().map(|&t| (2.0 * PI * t + 0.3).sin()).collect();
        (t, x)
    };
    let q = 2.0 * PI / 4096.0;
    let counts: Vec<f64> = t
        .iter()
        .map(|&t| (3.3 * (2.0 * PI * 1.3 * t + 0.1).sin()).round() * q)
        .collect();
    let modulated: Vec<f64> = t
        .iter()
        .map(|&t| (1.0 + 0.3 * (2.0 * PI * 0.1 * t).sin()) * (2.0 * PI * t).sin())
        .collect();
    let shape = |shape: Shape| {
        let w = Waveform::new(shape, 1.0, 1.37, &Sampling::default());
        (w.time_s, w.position_rad)
    };
    let dwell = Shape::Dwelling {
        level: 0.2475,
        dwell_fraction: 0.1,
    };
    let cycle = |class, frequency_hz, amplitude_rad, warnings| Expect::Cycle {
        class,
        frequency_hz,
        amplitude_rad,
        warnings,
    };
    vec![
        Row {
            name: "white noise (reported as a cycle at 171–303 Hz)",
            log: (t.clone(), noise),
            flags: &[],
            expect: Expect::NoCycle,
        },
        Row {
            name: "sine with noise σ = 0.2·A (reported at 34–222 Hz)",
            log: (t.clone(), noisy_sine(0.2, &mut rng)),
            flags: &[],
            expect: cycle("limit_cycle", 1.0, Some(1.0), &[]),
        },
        Row {
            name: "sine with noise σ = 0.5·A",
            log: (t.clone(), noisy_sine(0.5, &mut rng)),
            flags: &[],
            expect: cycle("limit_cycle", 1.0, Some(1.0), &[]),
        },
        Row {
            name: "1 Hz logged at 2.5 Hz (amplitude 0 ± 5.3)",
            log: sine_at(2.5),
            flags: &[],
            expect: Expect::Refused(&["2.50 samples per period", "min_samples_per_period = 8"]),
        },
        Row {
            name: "1 Hz logged at 4.1 Hz (\"decaying\" at 0.56)",
            log: sine_at(4.1),
            flags: &[],
            expect: Expect::Refused(&["samples per period", "log faster"]),
        },
        Row {
            name: "1 Hz logged at 12 Hz: measured, with a warning",
            log: sine_at(12.0),
            flags: &[],
            expect: cycle("limit_cycle", 1.0, Some(1.0), &["few_samples_per_period"]),
        },
        Row {
            name: "3.3 counts (−21.5 % at σ ≈ 1e-19)",
            log: (t.clone(), counts),
            flags: &["--counts-per-rev", "4096"],
            expect: cycle("limit_cycle", 1.3, Some(3.3 * q), &["few_counts"]),
        },
        Row {
            name: "amplitude modulated by 30 % (\"steady\")",
            log: (t.clone(), modulated),
            flags: &[],
            expect: cycle("unsteady", 1.0, None, &[]),
        },
        Row {
            name: "square wave of 30 % duty (2σ did not cover its frequency)",
            log: shape(Shape::Rectangle { duty: 0.3 }),
            flags: &[],
            expect: cycle("limit_cycle", 1.37, Some(1.0), &[]),
        },
        Row {
            name: "pulse train of 5 % duty (refused as no oscillation)",
            log: shape(Shape::Rectangle { duty: 0.05 }),
            flags: &[],
            expect: cycle("limit_cycle", 1.37, Some(1.0), &[]),
        },
        Row {
            name: "dwell inside the Schmitt band",
            log: shape(dwell),
            flags: &[],
            expect: cycle("limit_cycle", 1.37, Some(1.0), &[]),
        },
    ]
}

fn check(dir: &Path, k: usize, row: &Row) {
    let name = format!("row{k}.csv");
    write_log(&dir.join(&name), &row.log.0, &row.log.1);
    let mut args = vec!["measure", &name, "--json"];
    args.extend_from_slice(row.flags);
    let out = mrlc(dir, &args);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{}: {stderr}", row.name);
    let json = || -> Value {
        assert!(out.status.success(), "{}: {stderr}", row.name);
        serde_json::from_slice(&out.stdout).unwrap()
    };
    match &row.expect {
        Expect::NoCycle => {
            let m = json();
            assert_eq!(m["verdict"], "no_cycle", "{}: {m}", row.name);
            assert!(m.get("frequency_hz").is_none(), "{}: {m}", row.name);
            let d = &m["detection"];
            assert!(
                f(d, "false_alarm_probability") > f(d, "false_alarm_rate"),
                "{d}"
            );
            assert!(f(d, "snr_db") < 0.0, "{d}");
        }
        Expect::Refused(needles) => {
            assert!(!out.status.success(), "{}: accepted", row.name);
            for needle in *needles {
                assert!(
                    stderr.contains(needle),
                    "{}: `{needle}` not in {stderr}",
                    row.name
                );
            }
        }
        Expect::Cycle {
            class,
            frequency_hz,
            amplitude_rad,
            warnings,
        } => {
            let m = json();
            assert_eq!(m["verdict"], "cycle", "{}: {m}", row.name);
            assert_eq!(m["class"], *class, "{}: {}", row.name, m["reason"]);
            let error = (f(&m, "frequency_hz") - frequency_hz).abs();
            assert!(
                error <= 2.0 * f(&m, "frequency_std_hz"),
                "{}: {m}",
                row.name
            );
            if let Some(a) = amplitude_rad {
                let error = (f(&m, "amplitude_rad") - a).abs();
                assert!(
                    error <= f(&m, "amplitude_std_rad") + 1e-8,
                    "{}: {m}",
                    row.name
                );
            }
            let kinds: Vec<&str> = m["warnings"]
                .as_array()
                .unwrap()
                .iter()
                .map(|w| w["kind"].as_str().unwrap())
                .collect();
            assert_eq!(kinds, *warnings, "{}", row.name);
        }
    }
}

#[test]
fn issue_26_logs_are_decided_refused_or_qualified() {
    let dir = tempfile::tempdir().unwrap();
    for (k, row) in rows().iter().enumerate() {
        check(dir.path(), k, row);
    }
}

/// Issue 26: `fit --log` and `compare` take `measure`'s decision, so a
/// noise log can no longer be fitted or compared.
#[test]
fn fit_and_compare_refuse_a_log_without_a_cycle() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let mut rng = StdRng::seed_from_u64(3);
    let t = times(20.0, 1000.0);
    let noise: Vec<f64> = t.iter().map(|_| 0.1 * normal(&mut rng)).collect();
    write_log(&d.join("noise.csv"), &t, &noise);
    for args in [
        &[
            "fit",
            "--free",
            "magnetic.lambda_per_s",
            "--log",
            "0.5,0,noise.csv",
        ][..],
        &["compare", "noise.csv", "--kp", "0.5", "--kd", "0"][..],
    ] {
        let out = mrlc(d, args);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} accepted a noise log");
        assert!(stderr.contains("no cycle"), "{args:?}: {stderr}");
        assert!(stderr.contains("false-alarm rate"), "{args:?}: {stderr}");
    }
}
