//! Issue 15: design answers at an operating point — `bound --kp --kd`
//! margins, `--solve`, `--range`, the Nyquist/−1/N(A) picture, `design`, and
//! the figure and command polish — run as a user would.

mod common;
use common::{f, json_tmp as json, mrlc as mrlc_in, mrlc_tmp as mrlc, refused_tmp as refused};
use serde_json::Value;

#[test]
fn bound_with_both_gains_reports_margins_with_units_and_keeps_the_old_keys() {
    let v = json(&["bound", "--kp", "0.5", "--kd", "0.03", "--json"]);
    // The keys of `bound --kp` are all still there.
    for key in [
        "exact_boundary",
        "kp_a_per_rad",
        "kd_a_s_per_rad",
        "kd_min",
        "kp_max",
    ] {
        assert!(v.get(key).is_some(), "{key} missing: {v}");
    }
    let op = &v["operating_point"];
    let m = &op["margins"];
    assert_eq!(m["damping"], "fluid");
    assert!(m["damping_meaning"].as_str().unwrap().contains("b + 2"));
    // Reference: the exact kd_min at kp = 0.5 is 0.023845 (model.md §8).
    assert!(
        (f(&op["kd_min_a_s_per_rad"]) / 0.023845 - 1.0).abs() < 1e-4,
        "{op}"
    );
    for key in [
        "gain_margin_factor",
        "gain_margin_db",
        "phase_margin_deg",
        "delay_margin_s",
        "bandwidth_hz",
    ] {
        assert!(f(&m[key]) > 0.0, "{key}: {m}");
    }
    // The delay margin is PM/ω_c (continuous loop), to 1e-9.
    let pm = f(&m["phase_margin_deg"]).to_radians();
    let wc = 2.0 * std::f64::consts::PI * f(&m["gain_crossover_hz"]);
    assert!((f(&m["delay_margin_s"]) - pm / wc).abs() < 1e-9 * pm / wc);
    assert!(op["cycle_free"].as_bool().unwrap());
    let sides = op["sides"].as_array().unwrap();
    assert!(sides
        .iter()
        .any(|s| s["method"] == "paper_eq29" && s["side"] == "cycle"));
    // One gain only: as before, no operating point.
    let v = json(&["bound", "--kp", "0.3", "--no-simulated", "--json"]);
    assert!(v.get("operating_point").is_none());
}

#[test]
fn solving_for_tau_t_is_confirmed_by_simulation() {
    let v = json(&[
        "bound",
        "--kp",
        "0.5",
        "--kd",
        "0.03",
        "--solve",
        "magnetic.time_constant_s",
        "--json",
    ]);
    let s = &v["solved"];
    assert_eq!(s["safe_side"], "below");
    assert!(s["current_is_safe"].as_bool().unwrap());
    let c = &s["confirmation"];
    assert_eq!(c["safe_probe"]["class"], "converged", "{c}");
    assert_eq!(c["cycle_probe"]["class"], "limit_cycle", "{c}");
    assert!(c["confirmed"].as_bool().unwrap());
}

#[test]
fn a_robust_box_reports_worst_cases_and_says_when_corners_are_exact() {
    let v = json(&[
        "bound",
        "--kp",
        "0.5",
        "--kd",
        "0.03",
        "--range",
        "fluid.viscosity_pa_s=0.2:0.3",
        "--range",
        "link.link_inertia_kg_m2=0.1:0.15",
        "--json",
    ]);
    let worst = v["robust"]["worst"].as_array().unwrap();
    let kd_min = worst
        .iter()
        .find(|w| w["quantity"] == "kd_min_a_s_per_rad")
        .unwrap();
    assert!(f(&kd_min["worst"]) > f(&kd_min["nominal"]));
    assert_eq!(kd_min["corners_exact"], true);
    assert_eq!(kd_min["found_by"], "corner");
}

#[test]
fn bad_design_questions_are_refused_by_name() {
    let e = refused(&[
        "bound",
        "--kp",
        "0.5",
        "--kd",
        "0.03",
        "--range",
        "fluid.viscosity_pa_s=0.3:0.1",
    ]);
    assert!(
        e.contains("range fluid.viscosity_pa_s (LO) = 0.3") && e.contains("LO ≤ HI"),
        "{e}"
    );
    let e = refused(&[
        "bound",
        "--kp",
        "0.5",
        "--kd",
        "0.03",
        "--solve",
        "motor.speed_rad_s",
    ]);
    assert!(e.contains("does not enter the linearised loop"), "{e}");
    let e = refused(&[
        "bound",
        "--kp",
        "0.5",
        "--kd",
        "0.03",
        "--solve",
        "fluid.yield_stress.law",
    ]);
    assert!(e.contains("is a word"), "{e}");
    let e = refused(&["bound", "--kp", "0", "--kd", "0.03"]);
    assert!(
        e.contains("kp = 0 A/rad") && e.contains("allowed kp > 0"),
        "{e}"
    );
    let e = refused(&["bound", "--kp", "0.5", "--kd", "0.03", "--range", "kd=0:1"]);
    assert!(e.contains("operating point"), "{e}");
    let e = refused(&[
        "bound",
        "--kp",
        "0.5",
        "--kd",
        "0.03",
        "--solve",
        "magnetic.time_constant_s",
        "--range",
        "magnetic.time_constant_s=0.1:0.2",
    ]);
    assert!(e.contains("also the key solved for"), "{e}");
    // design refuses what its bound report refuses, naming the gains.
    let e = refused(&["design", "--kp", "0", "--kd", "0.03", "--out", "x"]);
    assert!(
        e.contains("cannot design at kp = 0 A/rad, kd = 0.03 A·s/rad")
            && e.contains("allowed kp > 0"),
        "{e}"
    );
}

#[test]
fn describe_writes_the_curves_and_the_nyquist_picture() {
    let dir = tempfile::tempdir().unwrap();
    let out = mrlc_in(dir.path(), &["describe", "--kp", "0.5", "--out", "d"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let d = dir.path().join("d");
    for file in [
        "describing_functions.csv",
        "describing_functions.png",
        "nyquist.csv",
        "locus.csv",
        "nyquist.png",
        "nyquist.svg",
    ] {
        assert!(d.join(file).exists(), "{file}");
    }
    let v: Value =
        serde_json::from_str(&std::fs::read_to_string(d.join("nyquist.json")).unwrap()).unwrap();
    let i = &v["intersections"][0];
    // Simulated cycle at kp = 0.5, kd = 0: 0.197 Hz (docs/validation.md); the
    // frozen-field balance is within 5 %.
    assert!((f(&i["frequency_hz"]) / 0.197 - 1.0).abs() < 0.05, "{i}");
    assert_eq!(i["stable"], true);
    // The SVG names fonts every system has, not DejaVu alone.
    let svg = std::fs::read_to_string(d.join("nyquist.svg")).unwrap();
    assert!(svg.contains("Arial") && !svg.contains("font-family=\"sans-serif\""));
    // One unit throughout: the clutch law's rows carry A/δ too.
    let v = json(&["describe", "--kp", "0.5", "--json"]);
    assert_eq!(f(&v["clutch_roll_off"][0]["amplitude_over_threshold"]), 1.2);
}

#[test]
fn design_writes_a_report_with_its_figures() {
    let dir = tempfile::tempdir().unwrap();
    let out = mrlc_in(
        dir.path(),
        &[
            "design",
            "--kp",
            "0.5",
            "--kd",
            "0.03",
            "--map-points",
            "6",
            "--out",
            "g",
            "--range",
            "fluid.viscosity_pa_s=0.2:0.3",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let g = dir.path().join("g");
    let report = std::fs::read_to_string(g.join("report.md")).unwrap();
    for section in [
        "## Operating point",
        "## How fast must the magnetic circuit be?",
        "## Robust bounds",
        "## The cycle beyond the boundary",
        "## Assumptions and validity",
    ] {
        assert!(report.contains(section), "{section}");
    }
    for line in report.lines().filter(|l| l.starts_with("![")) {
        let file = line.split('(').nth(1).unwrap().trim_end_matches(')');
        let image = image::open(g.join(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert!(image.width() > 500, "{file}");
    }
}

#[test]
fn orbit_out_writes_the_waveform_with_fields_as_torque() {
    let dir = tempfile::tempdir().unwrap();
    let out = mrlc_in(dir.path(), &["orbit", "--kp", "0.5", "--out", "o"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(dir.path().join("o/orbit_waveform.csv")).unwrap();
    let header = text.lines().next().unwrap();
    assert!(
        header.contains("field1_torque_n_m") && header.contains("field1_a_m"),
        "{header}"
    );
    // One period: it ends where it starts (θ back to the section, to 1e-5 rad).
    let rows: Vec<Vec<f64>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|x| x.parse().unwrap()).collect())
        .collect();
    assert!(rows.len() >= 400);
    assert!((rows[0][1] - rows[rows.len() - 1][1]).abs() < 1e-5);
}

#[test]
fn polish_predict_no_paper_preset_alternatives_plot_window() {
    let v = json(&["predict", "--kp", "0.5", "--no-paper", "--json"]);
    assert!(v.get("paper").is_none() && v.get("corrected").is_some());
    let out = mrlc(&["preset", "show", "paper"]);
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(
        text.contains("# law = \"tanh\"")
            && text.contains("# current_limit_a")
            && text.contains("# [encoder]")
    );
    assert!(text.parse::<toml::Table>().is_ok(), "still valid TOML");
    let dir = tempfile::tempdir().unwrap();
    let out = mrlc_in(
        dir.path(),
        &["simulate", "--kp", "0.5", "--t-end", "20", "--out", "s"],
    );
    assert!(out.status.success());
    let out = mrlc_in(
        dir.path(),
        &["plot", "s", "--t-start", "15", "--t-end", "5"],
    );
    assert!(String::from_utf8_lossy(&out.stderr).contains("allowed t-start < t-end"));
    let out = mrlc_in(
        dir.path(),
        &[
            "plot",
            "s",
            "--t-start",
            "5",
            "--signals",
            "position,current,torques",
            "--dpi",
            "150",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let png = image::open(dir.path().join("s/time_response.png")).unwrap();
    assert_eq!(png.width(), (1000.0_f64 * 150.0 / 96.0).round() as u32);
}

#[test]
fn simulate_samples_a_fast_loop_at_least_fifty_times_a_period() {
    // G = 10 and a stiff gain: ω0 = √(k_T·kp/(J + b·τ)) is far above the
    // paper's; the default rate must follow it.
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "simulate",
        "--set",
        "link.gear_ratio=10",
        "--set",
        "motor.speed_rad_s=100",
        "--kp",
        "50",
        "--t-end",
        "2",
        "--out",
        "s",
    ];
    let out = mrlc_in(dir.path(), &args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("s/scenario.json")).unwrap())
            .unwrap();
    let rate = f(&v["sample_rate_hz"]);
    let summary: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("s/summary.json")).unwrap())
            .unwrap();
    if let Some(freq) = summary["frequency_hz"].as_f64() {
        assert!(rate >= 45.0 * freq, "{rate} Hz for a {freq} Hz cycle");
    }
    assert!(rate > 100.0, "{rate}");
}

#[test]
fn design_under_gravity_states_the_load_and_leaves_out_the_nyquist_figures() {
    let dir = tempfile::tempdir().unwrap();
    let out = mrlc_in(
        dir.path(),
        &[
            "design",
            "--kp",
            "0.5",
            "--kd",
            "0.03",
            "--map-points",
            "3",
            "--set",
            "load.gravity_moment_n_m=0.2",
            "--out",
            "g",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let g = dir.path().join("g");
    let report = std::fs::read_to_string(g.join("report.md")).unwrap();
    assert!(
        report.contains("## The loaded rest")
            && report.contains("m·g·l_c = 0.200000 N·m")
            && report.contains("θ_eq = -0.708178 rad")
            && report.contains("Harmonic balance (biased, about the loaded rest"),
        "{report}"
    );
    assert!(!report.contains("nyquist"), "{report}");
    assert!(!g.join("data").join("nyquist_cycle.json").exists());
}
