//! `mrlc fit`, `mrlc fit --plan` and `mrlc compare` run as a user would, on
//! synthetic rig logs of an actuator whose values are known (issue 14):
//! the paper preset with λ = 25 1/s and c scaled to hold k_T
//! (`magnetic.time_constant_s = 0.04`), logged by `mrlc simulate --log` with
//! 4096-count encoder quantisation and 0.5 mrad noise.

use mrlc_core::Preset;
use std::path::Path;
use std::process::Output;

mod common;
use common::{json, mrlc};

const TRUTH: &str = "magnetic.time_constant_s=0.04";
/// Gains with a cycle for λ = 25 1/s (kp_max(kd = 0) = 1.008 A/rad there),
/// kd over the range the plan covers.
const GAINS: [(f64, f64); 6] = [
    (1.5, 0.0),
    (2.0, 0.02),
    (3.0, 0.04),
    (4.0, 0.05),
    (4.0, 0.1),
    (2.0, 0.0),
];

fn refused(out: &Output, needle: &str) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "expected a refusal, got success");
    assert!(stderr.contains(needle), "stderr lacks `{needle}`: {stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
}

fn truth() -> Preset {
    Preset::paper()
        .with_settings(&[TRUTH.parse().unwrap()])
        .unwrap()
}

/// Writes log{i}.csv for each gain pair (seed i), 100 s at 1 kHz.
fn write_logs(dir: &Path) -> Vec<String> {
    GAINS
        .iter()
        .enumerate()
        .map(|(i, (kp, kd))| {
            let (kp_s, kd_s, seed) = (kp.to_string(), kd.to_string(), i.to_string());
            let log = format!("log{i}.csv");
            let args = [
                "simulate",
                "--set",
                TRUTH,
                "--kp",
                &kp_s,
                "--kd",
                &kd_s,
                "--t-end",
                "100",
                "--log",
                &log,
                "--encoder-counts",
                "4096",
                "--noise-rad",
                "5e-4",
                "--seed",
                &seed,
                "--json",
            ];
            json(&mrlc(dir, &args));
            format!("{kp},{kd},{log}")
        })
        .collect()
}

/// Issue 14, validation: six synthetic logs, λ and c free from the paper
/// preset's 7.69 1/s and 3.5e4: recovered within 1 %, every 95 % interval
/// covers the truth, and the calibrated preset written by --out has the
/// measured cycle.
#[test]
fn six_synthetic_logs_recover_lambda_and_c_within_one_percent_and_cover_the_truth() {
    let dir = tempfile::tempdir().unwrap();
    let specs = write_logs(dir.path());
    let mut args = vec!["fit", "--free", "magnetic.lambda_per_s,magnetic.c_per_m_s"];
    for s in &specs {
        args.extend(["--log", s]);
    }
    args.extend(["--json", "--out", "calibrated"]);
    let report = json(&mrlc(dir.path(), &args));
    assert_eq!(report["converged"], true, "{report}");
    let t = truth();
    for (key, truth) in [
        ("magnetic.lambda_per_s", t.magnetic.lambda1_per_s),
        ("magnetic.c_per_m_s", t.magnetic.c1_per_m_s),
    ] {
        let p = &report["parameters"][key];
        let value = p["value"].as_f64().unwrap();
        let (lo, hi) = (
            p["ci95"][0].as_f64().unwrap(),
            p["ci95"][1].as_f64().unwrap(),
        );
        assert!(
            (value / truth - 1.0).abs() < 0.01,
            "{key}: {value} vs {truth}"
        );
        assert!(
            lo <= truth && truth <= hi,
            "{key}: [{lo}, {hi}] misses {truth}"
        );
        assert!(p["std"].as_f64().unwrap() > 0.0);
    }
    assert_eq!(report["points"].as_array().unwrap().len(), 6);
    assert!(report["points"][0]["amplitude_fitted"].as_bool().unwrap());
    let toml = std::fs::read_to_string(dir.path().join("calibrated/calibrated.toml")).unwrap();
    assert!(toml.contains("fitted by mrlc fit"), "{toml}");
    let calibrated = Preset::from_toml_str(&toml).unwrap();
    let lambda = report["parameters"]["magnetic.lambda_per_s"]["value"]
        .as_f64()
        .unwrap();
    assert!((calibrated.magnetic.lambda1_per_s / lambda - 1.0).abs() < 1e-12);
    // The calibrated preset's own orbit at the third log's gains against
    // the measured frequency (independent shooting, its σ is ~1e-6 relative).
    let orbit = json(&mrlc(
        dir.path(),
        &[
            "orbit",
            "--config",
            "calibrated/calibrated.toml",
            "--kp",
            "3",
            "--kd",
            "0.04",
            "--json",
        ],
    ));
    let measured = report["points"][2]["frequency_hz"].as_f64().unwrap();
    let f = orbit["frequency_hz"].as_f64().unwrap();
    assert!((f / measured - 1.0).abs() < 1e-5, "{f} vs {measured}");
    for file in ["fit.json", "points.csv", "fit.png", "fit.svg"] {
        assert!(dir.path().join("calibrated").join(file).exists(), "{file}");
    }

    // The same log against the exact orbit of the truth: the RMS position
    // difference is the log's own noise (0.5 mrad noise and 1.53 mrad
    // counts, whose rounding adds q/√12 = 0.44 mrad: 0.67 mrad together).
    let cmp = json(&mrlc(
        dir.path(),
        &[
            "compare", "log2.csv", "--kp", "3", "--kd", "0.04", "--set", TRUTH, "--json", "--out",
            "cmp",
        ],
    ));
    let rms = cmp["position_rms_rad"].as_f64().unwrap();
    assert!(rms > 5e-4 && rms < 9e-4, "position RMS {rms}");
    assert!(
        cmp["frequency_difference_rel"].as_f64().unwrap().abs() < 1e-5,
        "{cmp}"
    );
    assert!(dir.path().join("cmp/compare.png").exists());
}

/// Fig. 13 with λ and c free: both frequencies to 1e-6 (two values, two
/// keys: an exact solve); the JSON has the shape.
#[test]
fn fig13_fit_of_lambda_and_c_has_the_json_shape_and_hits_both_frequencies() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "fit",
        "--paper",
        "--free",
        "magnetic.lambda_per_s,magnetic.c_per_m_s",
        "--json",
    ];
    let report = json(&mrlc(dir.path(), &args));
    assert_eq!(report["converged"], true);
    assert!(report["cost"].as_f64().unwrap() < 1e-8);
    let lambda = &report["parameters"]["magnetic.lambda_per_s"];
    for field in ["value", "std"] {
        assert!(lambda[field].as_f64().unwrap() > 0.0, "{field}");
    }
    assert_eq!(lambda["ci95"].as_array().unwrap().len(), 2);
    for p in report["points"].as_array().unwrap() {
        let (f, fit) = (
            p["frequency_hz"].as_f64().unwrap(),
            p["fitted_frequency_hz"].as_f64().unwrap(),
        );
        assert!((fit / f - 1.0).abs() < 1e-6, "{fit} vs {f}");
    }
}

#[test]
fn the_plan_runs_without_data_and_names_candidates_without_a_cycle() {
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "fit",
        "--plan",
        "--free",
        "magnetic.time_constant_s",
        "--set",
        TRUTH,
        "--plan-kp",
        "0.5,2",
        "--plan-kd",
        "0,0.02",
        "--json",
    ];
    let report = json(&mrlc(dir.path(), &args));
    let plan = report["plan"].as_array().unwrap();
    assert_eq!(plan.len(), 4);
    // kp = 0.5 < kp_max = 1.008 at kd = 0: no cycle to measure.
    assert!(plan[0]["no_cycle"].is_string(), "{}", plan[0]);
    // kp = 2, kd = 0, frequency to 0.1 %: τ_T (k_T held) to only about
    // 2.7 % (measured when written): the cycle's frequency is set mostly by
    // the roll-off at the motor speed, its elasticity to τ_T is ~0.04. The
    // bounds hold that it is determined, and ten times worse than the
    // frequency.
    let rel = plan[2]["keys"][0]["rel_std"].as_f64().unwrap();
    assert!(rel > 0.01 && rel < 0.1, "{rel}");
}

#[test]
fn bad_keys_and_flags_are_refused_by_name_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let lambda_c = "magnetic.lambda_per_s,magnetic.c_per_m_s";
    refused(
        &mrlc(d, &["fit", "--paper", "--free", "magnetic.bogus"]),
        "magnetic.bogus",
    );
    refused(
        &mrlc(d, &["fit", "--paper", "--free", "kp"]),
        "set by each measured point",
    );
    let three = "magnetic.lambda_per_s,magnetic.c_per_m_s,motor.speed_rad_s";
    refused(
        &mrlc(d, &["fit", "--paper", "--free", three, "--out", "no"]),
        "3 free keys from 2 measured values",
    );
    refused(
        &mrlc(d, &["fit", "--log", "x,0,log.csv", "--free", lambda_c]),
        "`x` is not a number",
    );
    refused(
        &mrlc(d, &["fit", "--log", "1,0", "--free", lambda_c]),
        "KP,KD,FILE",
    );
    refused(
        &mrlc(d, &["fit", "--log", "1,0,missing.csv", "--free", lambda_c]),
        "missing.csv",
    );
    refused(&mrlc(d, &["fit", "--free", lambda_c]), "no measured points");
    assert!(
        !d.join("no").exists(),
        "a refused fit wrote its --out folder"
    );
}

#[test]
fn logs_and_points_without_a_cycle_are_refused_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let lambda_c = "magnetic.lambda_per_s,magnetic.c_per_m_s";
    // kp = 0.1 settles on the paper preset (Fig. 10): its log has no cycle.
    json(&mrlc(
        d,
        &[
            "simulate", "--kp", "0.1", "--kd", "0", "--t-end", "60", "--log", "rest.csv", "--json",
        ],
    ));
    refused(
        &mrlc(
            d,
            &[
                "fit",
                "--log",
                "0.1,0,rest.csv",
                "--free",
                lambda_c,
                "--out",
                "no",
            ],
        ),
        "rest.csv",
    );
    std::fs::write(
        d.join("points.csv"),
        "kp_a_per_rad,kd_a_s_per_rad,frequency_hz\n1,0,1.9\n0.1,0,0.5\n",
    )
    .unwrap();
    refused(
        &mrlc(
            d,
            &[
                "fit",
                "--points",
                "points.csv",
                "--free",
                "magnetic.lambda_per_s",
                "--out",
                "no",
            ],
        ),
        "point 2 (points.csv row 2; kp = 0.1, kd = 0): the model has no limit cycle",
    );
    std::fs::write(
        d.join("bad.csv"),
        "kp_a_per_rad,kd_a_s_per_rad,frequency_hz\n1,0,abc\n",
    )
    .unwrap();
    refused(
        &mrlc(d, &["fit", "--points", "bad.csv", "--free", lambda_c]),
        "bad.csv",
    );
    refused(
        &mrlc(d, &["compare", "rest.csv", "--kp", "0.1", "--kd", "0"]),
        "rest.csv",
    );
    assert!(
        !d.join("no").exists(),
        "a refused fit wrote its --out folder"
    );
}
