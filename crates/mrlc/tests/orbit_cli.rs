//! `mrlc orbit` and `mrlc continue` run as the real binary.

use std::process::Command;

fn mrlc(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_mrlc"))
        .args(args)
        .output()
        .expect("the binary runs")
}

/// The JSON keys; values against the measured facts of the paper
/// preset (COMMON facts, rtol 1e-8 simulation: 0.19704 Hz, 2.4487 rad, to
/// the 5 digits quoted).
#[test]
fn orbit_json_has_period_amplitude_multipliers_and_stability() {
    let out = mrlc(&[
        "orbit", "--preset", "paper", "--kp", "0.5", "--kd", "0", "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let period = v["period_s"].as_f64().unwrap();
    let amplitude = v["amplitude_rad"].as_f64().unwrap();
    assert!((1.0 / period - 0.19704).abs() < 5e-6, "{period}");
    assert!((amplitude - 2.4487).abs() < 5e-5, "{amplitude}");
    assert_eq!(v["stable"], serde_json::Value::Bool(true));
    let multipliers = v["multipliers"].as_array().unwrap();
    assert_eq!(multipliers.len(), 4);
    let nearest_one = multipliers
        .iter()
        .map(|m| (m["re"].as_f64().unwrap() - 1.0).hypot(m["im"].as_f64().unwrap()))
        .fold(f64::INFINITY, f64::min);
    assert!(nearest_one < 1e-6, "{nearest_one}");
    assert!(!v["newton"].as_array().unwrap().is_empty());
}

#[test]
fn orbit_prints_a_human_readable_report_by_default() {
    let out = mrlc(&["orbit", "--kp", "0.5", "--kd", "0.01"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    for needle in [
        "period",
        "amplitude",
        "Floquet multipliers",
        "stable",
        "Newton",
    ] {
        assert!(text.contains(needle), "{needle} missing in\n{text}");
    }
}

/// Where the loop settles (paper Fig. 12, kd ≥ 0.026) there is no orbit:
/// a clear message and a non-zero exit.
#[test]
fn orbit_fails_clearly_where_the_loop_settles() {
    let out = mrlc(&["orbit", "--kp", "0.5", "--kd", "0.03"]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("no periodic orbit"), "{err}");
}

#[test]
fn bad_input_is_refused() {
    let out = mrlc(&["orbit", "--rtol", "2"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("rtol"));
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let out = mrlc(&[
        "continue",
        "--param",
        "magnetic.lambda_1",
        "--from",
        "1",
        "--to",
        "2",
        "--out",
        d,
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("magnetic.lambda_1"));
    let out = mrlc(&[
        "continue", "--param", "kd", "--from", "-1", "--to", "0.01", "--out", d,
    ]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("kd_a_s_per_rad"));
}

/// The continuation: the branch CSV has unit-carrying columns and
/// reaches kp = 2; the brute-force points agree with the branch at the same
/// parameter (the first and last simulation values are the branch's ends;
/// 300 s runs at rtol 1e-8, so 1e-5 relative).
#[test]
fn continue_writes_the_branch_and_the_bifurcation_figure() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path().to_str().unwrap();
    let out = mrlc(&[
        "continue",
        "--preset",
        "paper",
        "--param",
        "kp",
        "--from",
        "0.35",
        "--to",
        "2",
        "--kd",
        "0",
        "--out",
        d,
        "--simulations",
        "3",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    for file in [
        "branch.csv",
        "branch.json",
        "simulations.csv",
        "bifurcation.png",
        "bifurcation.svg",
    ] {
        let meta = std::fs::metadata(dir.path().join(file)).unwrap();
        assert!(meta.len() > 100, "{file} is nearly empty");
    }
    let mut reader = csv::Reader::from_path(dir.path().join("branch.csv")).unwrap();
    let header = reader.headers().unwrap().clone();
    for column in [
        "kp_a_per_rad",
        "period_s",
        "amplitude_rad",
        "frequency_hz",
        "multiplier1_re",
        "multiplier4_im",
        "stable",
    ] {
        assert!(
            header.iter().any(|h| h == column),
            "{column} missing: {header:?}"
        );
    }
    let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.unwrap()).collect();
    assert!(rows.len() >= 10);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let value = |row: &csv::StringRecord, name: &str| row[col(name)].parse::<f64>().unwrap();
    let (first, last) = (&rows[0], rows.last().unwrap());
    assert_eq!(value(first, "kp_a_per_rad"), 0.35);
    assert_eq!(value(last, "kp_a_per_rad"), 2.0);

    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("branch.json")).unwrap())
            .unwrap();
    assert_eq!(summary["end"]["reason"], "reached_end");
    let sims = summary["simulations"].as_array().unwrap();
    assert_eq!(sims.len(), 3);
    for (sim, row) in [(&sims[0], first), (&sims[2], last)] {
        assert_eq!(sim["class"], "limit_cycle");
        let a = sim["amplitude_rad"].as_f64().unwrap();
        let b = value(row, "amplitude_rad");
        assert!((a - b).abs() < 1e-5 * b, "simulated {a}, branch {b}");
    }
}

/// The flags build the library's `OrbitRequest`: the CLI's record is the
/// library's orbit report for the same request (non-default options).
#[test]
fn orbit_flags_are_the_librarys_request() {
    use mrlc_core::report::{orbit_report, Provenance};
    use mrlc_core::request::OrbitRequest;
    let out = mrlc(&[
        "orbit",
        "--kp",
        "0.6",
        "--kd",
        "0",
        "--rtol",
        "1e-10",
        "--warmup-x0",
        "2.5,0,0,0",
        "--warmup-time",
        "50",
        "--json",
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let cli: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let request: OrbitRequest = serde_json::from_value(serde_json::json!({
        "kp": 0.6, "kd": 0.0, "rtol": 1e-10, "warmup_x0": [2.5, 0, 0, 0], "warmup_time": 50
    }))
    .unwrap();
    let preset = request.preset(&mrlc_core::Preset::paper()).unwrap();
    let provenance = Provenance::new(&preset, vec![]);
    let report = orbit_report(provenance, &preset.model().unwrap(), &request.options()).unwrap();
    assert_eq!(cli, serde_json::to_value(report).unwrap());
    assert_eq!(cli["rtol"], 1e-10);
}

/// A link with friction: `orbit` finds its hunting cycle on the stick map,
/// and a plain long simulation settles to the same amplitude and period.
#[test]
fn orbit_of_a_sticking_link_is_the_cycle_a_long_run_settles_to() {
    let settings = [
        "--set",
        "controller.kind=pid",
        "--set",
        "controller.ki_a_per_rad_s=0.2",
        "--set",
        "load.coulomb_friction_n_m=0.03",
        "--set",
        "load.stiction_n_m=0.05",
    ];
    let json = |args: &[&str]| -> serde_json::Value {
        let out = mrlc(args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        serde_json::from_slice(&out.stdout).unwrap()
    };
    let orbit = json(
        &[
            &["orbit", "--kp", "0.5", "--kd", "0.03", "--json"],
            &settings[..],
        ]
        .concat(),
    );
    assert_eq!(orbit["method"], "stick_map");
    assert_eq!(orbit["stable"], serde_json::Value::Bool(true));
    let run = json(
        &[
            &[
                "simulate", "--kp", "0.5", "--kd", "0.03", "--t-end", "300", "--rtol", "1e-10",
                "--atol", "1e-12", "--json",
            ],
            &settings[..],
        ]
        .concat(),
    );
    for key in ["amplitude_rad", "period_s"] {
        let (a, b) = (orbit[key].as_f64().unwrap(), run[key].as_f64().unwrap());
        assert!(
            ((a - b) / b).abs() < 1e-6,
            "{key}: orbit {a}, simulation {b}"
        );
    }
}
