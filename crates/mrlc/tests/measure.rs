//! `mrlc simulate --log`, `mrlc measure` and `mrlc identify` on simulated
//! rig logs whose truth is known (docs/measurement.md).

use mrlc_core::linear::{Damping, LinearModel};
use mrlc_core::Preset;
use serde_json::Value;
use std::path::Path;

mod common;
use common::{json, mrlc};

/// The paper preset with the link removed (shaft inertia only, J = 3.7e-3
/// kg·m²): its cycles are in the 1–2.5 Hz range of the paper's Fig. 13 rig.
fn rig_preset(lambda: f64) -> Preset {
    Preset::paper()
        .with_settings(&[
            "link.link_inertia_kg_m2=0".parse().unwrap(),
            format!("magnetic.lambda_per_s={lambda}").parse().unwrap(),
        ])
        .unwrap()
}

/// Simulates with a rig log, returns (summary, measurement).
fn simulate_and_measure(
    dir: &Path,
    config: &str,
    kp: f64,
    kd: f64,
    extra: &[&str],
) -> (Value, Value) {
    let log = format!("log_{kp}_{kd}.csv");
    let (kp_s, kd_s) = (kp.to_string(), kd.to_string());
    let mut args = vec![
        "simulate", "--config", config, "--kp", &kp_s, "--kd", &kd_s, "--json", "--log", &log,
    ];
    args.extend_from_slice(extra);
    let summary = json(&mrlc(dir, &args));
    let measured = json(&mrlc(dir, &["measure", &log, "--json"]));
    (summary, measured)
}

#[test]
fn measure_recovers_the_simulated_frequency_within_half_a_percent() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("paper.toml"),
        Preset::paper().to_toml_string(),
    )
    .unwrap();
    std::fs::write(
        dir.path().join("rig.toml"),
        rig_preset(7.69).to_toml_string(),
    )
    .unwrap();
    // (config, kp, kd, extra flags): the paper's Fig. 11 case from θ = 0.5 rad,
    // and the rig started from rest by the paper's 100 mA pulse (2–4 s), with
    // a 4096-count encoder and 1 mrad of noise.
    let cases: [(&str, f64, f64, &[&str]); 2] = [
        (
            "paper.toml",
            0.5,
            0.0,
            &[
                "--t-end",
                "120",
                "--encoder-counts",
                "4096",
                "--noise-rad",
                "1e-3",
            ],
        ),
        (
            "rig.toml",
            1.0,
            0.0,
            &[
                "--t-end",
                "40",
                "--x0",
                "0,0,0,0",
                "--pulse",
                "2,4,0.1",
                "--encoder-counts",
                "4096",
                "--noise-rad",
                "1e-3",
                "--seed",
                "7",
            ],
        ),
    ];
    for (config, kp, kd, extra) in cases {
        let (summary, measured) = simulate_and_measure(dir.path(), config, kp, kd, extra);
        assert_eq!(summary["class"], "limit_cycle", "{summary}");
        let f_sim = summary["frequency_hz"].as_f64().unwrap();
        let f = measured["frequency_hz"].as_f64().unwrap();
        let f_std = measured["frequency_std_hz"].as_f64().unwrap();
        // Issue 7: within 0.5 % of the simulation's own classifier.
        assert!(
            (f / f_sim - 1.0).abs() < 5e-3,
            "{config} kp {kp}: {f} vs {f_sim}"
        );
        // The stated uncertainty must be honest: the classifier's value within 5 σ
        // or within the logger's time resolution relative to the run (1e-5).
        assert!(
            (f - f_sim).abs() < (5.0 * f_std).max(1e-5 * f_sim),
            "{config} kp {kp}: {f} ± {f_std} vs {f_sim}"
        );
        let a_sim = summary["amplitude_rad"].as_f64().unwrap();
        let a = measured["amplitude_rad"].as_f64().unwrap();
        assert!(
            (a / a_sim - 1.0).abs() < 5e-3,
            "{config} kp {kp}: {a} vs {a_sim}"
        );
    }
}

/// Gains at `factor` × the exact Hurwitz kp_max for each kd (model.md §8):
/// just past the boundary, where the cycle's harmonic balance is closest to
/// the quasi-linear relations.
fn near_boundary_gains(preset: &Preset, kds: &[f64], factor: f64) -> Vec<(f64, f64)> {
    let lin = LinearModel::new(&preset.model().unwrap(), Damping::Fluid).unwrap();
    let (j, tau, kt, b) = (
        lin.inertia_kg_m2,
        lin.tau_t_s,
        lin.k_t_n_m_per_a,
        lin.b_lin_n_m_s,
    );
    kds.iter()
        .map(|&kd| (factor * (j + b * tau) * (b + kt * kd) / (j * tau * kt), kd))
        .collect()
}

fn identify_tau_from_simulated_logs(lambda: f64) -> (f64, Value) {
    let dir = tempfile::tempdir().unwrap();
    let preset = rig_preset(lambda);
    std::fs::write(dir.path().join("rig.toml"), preset.to_toml_string()).unwrap();
    let mut rows = String::from("kp_a_per_rad,kd_a_s_per_rad,frequency_hz,frequency_std_hz\n");
    for (kp, kd) in near_boundary_gains(&preset, &[0.02, 0.05, 0.1, 0.2], 1.02) {
        let (summary, measured) = simulate_and_measure(
            dir.path(),
            "rig.toml",
            kp,
            kd,
            &[
                "--t-end",
                "100",
                "--encoder-counts",
                "4096",
                "--noise-rad",
                "5e-4",
            ],
        );
        assert_eq!(
            summary["class"], "limit_cycle",
            "kp {kp} kd {kd}: {summary}"
        );
        rows += &format!(
            "{kp},{kd},{},{}\n",
            measured["frequency_hz"], measured["frequency_std_hz"]
        );
    }
    std::fs::write(dir.path().join("points.csv"), rows).unwrap();
    let id = json(&mrlc(
        dir.path(),
        &["identify", "--points", "points.csv", "--json"],
    ));
    (id["tau_t_s"]["value"].as_f64().unwrap(), id)
}

#[test]
fn identify_recovers_tau_t_within_five_percent_at_table1_lambda() {
    // Table I: λ = 7.69 1/s.
    let (tau, id) = identify_tau_from_simulated_logs(7.69);
    let truth = 1.0 / 7.69;
    assert!(
        (tau / truth - 1.0).abs() < 0.05,
        "τ_T = {tau} s vs {truth} s: {id}"
    );
    let (low, high) = (
        id["tau_t_s"]["low"].as_f64().unwrap(),
        id["tau_t_s"]["high"].as_f64().unwrap(),
    );
    assert!(
        low < truth && truth < high,
        "interval {low}..{high} misses {truth}"
    );
    assert!(id["k_t_over_j"]["value"].as_f64().unwrap() > 0.0);
}

#[test]
fn identify_recovers_tau_t_within_five_percent_for_a_faster_circuit() {
    let (tau, id) = identify_tau_from_simulated_logs(15.0);
    let truth = 1.0 / 15.0;
    assert!(
        (tau / truth - 1.0).abs() < 0.05,
        "τ_T = {tau} s vs {truth} s: {id}"
    );
}

#[test]
fn identify_paper_reports_tau_and_gain_with_intervals() {
    let dir = tempfile::tempdir().unwrap();
    let id = json(&mrlc(dir.path(), &["identify", "--paper", "--json"]));
    for key in ["tau_t_s", "k_t_over_j"] {
        let (v, lo, hi) = (
            id[key]["value"].as_f64().unwrap(),
            id[key]["low"].as_f64().unwrap(),
            id[key]["high"].as_f64().unwrap(),
        );
        assert!(lo < v && v < hi, "{key}: {v} not inside {lo}..{hi}");
    }
    // Closed form for kd = 0 (identify.rs docs): τ² = (ω2² − 2ω1²)/(2ω1⁴ − ω2⁴).
    let w1 = (2.0 * std::f64::consts::PI * 1.9048f64).powi(2);
    let w2 = (2.0 * std::f64::consts::PI * 2.4876f64).powi(2);
    let tau = ((w2 - 2.0 * w1) / (2.0 * w1 * w1 - w2 * w2)).sqrt();
    assert!((id["tau_t_s"]["value"].as_f64().unwrap() / tau - 1.0).abs() < 1e-9);
    assert_eq!(id["table1_lambda_per_s"], 7.69);
    // Points on the command line give the same answer.
    let cli = json(&mrlc(
        dir.path(),
        &[
            "identify",
            "--point",
            "1,0,1.9048",
            "--point",
            "2,0,2.4876",
            "--json",
        ],
    ));
    assert_eq!(cli["tau_t_s"], id["tau_t_s"]);
}

fn fails_with(dir: &Path, args: &[&str], needle: &str) {
    let out = mrlc(dir, args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{args:?} should fail");
    assert!(err.contains(needle), "{args:?}: `{needle}` not in: {err}");
}

#[test]
fn malformed_logs_are_refused_naming_the_line_or_reason() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(
        d.join("back.csv"),
        "time_s,position_rad\n0,0\n0.001,0.1\n0.0005,0.2\n",
    )
    .unwrap();
    fails_with(d, &["measure", "back.csv"], "line 4: time");
    std::fs::write(d.join("nan.csv"), "time_s,position_rad\n0,0\n0.001,NaN\n").unwrap();
    fails_with(d, &["measure", "nan.csv"], "line 3: position_rad is NaN");
    std::fs::write(d.join("text.csv"), "time_s,position_rad\n0,0\n0.001,abc\n").unwrap();
    fails_with(
        d,
        &["measure", "text.csv"],
        "line 3: position_rad `abc` is not a number",
    );
    fails_with(
        d,
        &["measure", "back.csv", "--position-column", "angle"],
        "no column `angle`",
    );
    let few: String = std::iter::once("time_s,position_rad\n".to_string())
        .chain((0..2500).map(|i| {
            let t = i as f64 * 1e-3;
            format!("{t},{}\n", (2.0 * std::f64::consts::PI * t).sin())
        }))
        .collect();
    std::fs::write(d.join("few.csv"), few).unwrap();
    fails_with(d, &["measure", "few.csv"], "cannot measure a limit cycle");
    fails_with(d, &["measure", "missing.csv"], "cannot read the log");
    fails_with(
        d,
        &["measure", "few.csv", "--position-unit", "counts"],
        "--counts-per-rev",
    );
    fails_with(d, &["identify", "--point", "1,0"], "--point takes");
    fails_with(d, &["identify", "--point", "1,0,1.9"], "at least 2");
}

#[test]
fn log_units_are_converted() {
    // The same sine in ms and degrees measures as in s and rad.
    let dir = tempfile::tempdir().unwrap();
    let rows: String = std::iter::once("t_ms,angle_deg\n".to_string())
        .chain((0..20_000).map(|i| {
            let t = i as f64 * 1e-3;
            format!(
                "{},{}\n",
                t * 1e3,
                10.0 * (2.0 * std::f64::consts::PI * 1.5 * t).sin()
            )
        }))
        .collect();
    std::fs::write(dir.path().join("deg.csv"), rows).unwrap();
    let m = json(&mrlc(
        dir.path(),
        &[
            "measure",
            "deg.csv",
            "--time-column",
            "t_ms",
            "--position-column",
            "angle_deg",
            "--time-unit",
            "ms",
            "--position-unit",
            "deg",
            "--json",
        ],
    ));
    assert!(
        (m["frequency_hz"].as_f64().unwrap() / 1.5 - 1.0).abs() < 1e-6,
        "{m}"
    );
    let a = m["amplitude_rad"].as_f64().unwrap();
    assert!((a / 10f64.to_radians() - 1.0).abs() < 1e-3, "{m}");
}

#[test]
fn rig_log_is_quantised_and_deterministic() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for name in ["a.csv", "b.csv"] {
        let out = mrlc(
            d,
            &[
                "simulate",
                "--t-end",
                "2",
                "--log",
                name,
                "--encoder-counts",
                "1000",
                "--noise-rad",
                "1e-3",
                "--seed",
                "3",
            ],
        );
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    let a = std::fs::read_to_string(d.join("a.csv")).unwrap();
    assert_eq!(a, std::fs::read_to_string(d.join("b.csv")).unwrap());
    let q = 2.0 * std::f64::consts::PI / 1000.0;
    let lines: Vec<&str> = a.lines().collect();
    assert_eq!(lines[0], "time_s,position_rad");
    assert_eq!(lines.len(), 1 + 2001, "1 kHz over 2 s, both ends");
    for line in &lines[1..] {
        let x: f64 = line.split(',').nth(1).unwrap().parse().unwrap();
        assert!(
            ((x / q) - (x / q).round()).abs() < 1e-6,
            "{x} is not a whole count"
        );
    }
}

#[test]
fn identify_recovers_tau_t_within_five_percent_for_a_slower_circuit() {
    let (tau, id) = identify_tau_from_simulated_logs(4.0);
    let truth = 1.0 / 4.0;
    assert!(
        (tau / truth - 1.0).abs() < 0.05,
        "τ_T = {tau} s vs {truth} s: {id}"
    );
}

/// A finding, pinned so that a change shows (docs/measurement.md §4): at
/// kd = 0 and the gains of Fig. 13, the full model's cycles lie far from the
/// quasi-linear relations, which then return nearly twice the true τ_T.
#[test]
fn kd_zero_cycles_of_the_full_model_overstate_tau_t() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("paper.toml"),
        Preset::paper().to_toml_string(),
    )
    .unwrap();
    let mut args = vec!["identify".to_string()];
    for kp in [1.0, 2.0] {
        let (_, measured) =
            simulate_and_measure(dir.path(), "paper.toml", kp, 0.0, &["--t-end", "150"]);
        args.push("--point".into());
        args.push(format!("{kp},0,{}", measured["frequency_hz"]));
    }
    args.push("--json".into());
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let id = json(&mrlc(dir.path(), &args));
    let ratio = id["tau_t_s"]["value"].as_f64().unwrap() * 7.69;
    // Measured: 1.935 (τ_T = 0.2516 s against 1/7.69 s).
    assert!(ratio > 1.8 && ratio < 2.1, "τ_T / (1/λ) = {ratio}: {id}");
}
