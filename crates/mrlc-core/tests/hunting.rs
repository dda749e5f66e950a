//! The stick–slip (hunting) prediction of `prediction::hunting`, checked
//! against what does not share its code: the exact friction cycle, the
//! fixed point of the stick map (`orbit::sticking`, event-driven
//! simulation and Newton). The tolerances are the balance's measured errors
//! (docs/loads.md, "Predicting the stick–slip cycle"), rounded up: the
//! assumed half-cosine slide is the method's only approximation, and its
//! error is what is tested, not hidden.

use mrlc_core::linear::Damping;
use mrlc_core::model::Model;
use mrlc_core::orbit::sticking::{find_sticking_orbit, StickingOptions, StickingOrbit};
use mrlc_core::prediction::hunting::{
    predict_hunting, HuntingCycle, HuntingError, HuntingValidity,
};
use mrlc_core::test_models::paper_with as preset;

/// The paper's actuator with a PID at (kp, kd, ki), friction (F_c, F_s) and
/// a gravity moment (0: none).
fn model(kp: f64, kd: f64, ki: f64, friction: (f64, f64), gravity: f64) -> Model {
    let mut set = vec![
        "controller.kind=pid".to_string(),
        format!("controller.ki_a_per_rad_s={ki}"),
        format!("load.coulomb_friction_n_m={}", friction.0),
        format!("load.stiction_n_m={}", friction.1),
    ];
    if gravity > 0.0 {
        set.push(format!("load.gravity_moment_n_m={gravity}"));
    }
    let set: Vec<&str> = set.iter().map(String::as_str).collect();
    preset(kp, kd, &set).model().unwrap()
}

fn orbit(model: &Model) -> StickingOrbit {
    let options = StickingOptions {
        warmup_s: 2000.0,
        ..StickingOptions::default()
    };
    find_sticking_orbit(model, &options).unwrap()
}

fn relative(predicted: f64, exact: f64) -> f64 {
    (predicted - exact) / exact
}

fn predicted(model: &Model) -> HuntingCycle {
    let p = predict_hunting(model, Damping::Fluid).unwrap();
    assert!(p.hunting && p.integral_action, "{p:?}");
    p.cycle.unwrap()
}

#[test]
fn the_paper_example_is_within_the_measured_error_of_its_orbit() {
    // Issue 24's example: measured period +12.1 %, amplitude −10.1 %;
    // held to 15 % each.
    let m = model(0.5, 0.03, 0.2, (0.03, 0.05), 0.0);
    let (c, o) = (predicted(&m), orbit(&m));
    assert!(
        relative(c.period_s, o.period_s).abs() < 0.15,
        "{c:?} vs {o:?}"
    );
    assert!(
        relative(c.amplitude_rad, o.amplitude_rad).abs() < 0.15,
        "{c:?} vs {o:?}"
    );
    assert!(c.stuck_fraction > 0.5 && o.stuck_fraction > 0.5);
    // The frictionless PID loop at kd = 0.03 is unstable, and it says so.
    let p = predict_hunting(&m, Damping::Fluid).unwrap();
    assert!(p.validity.contains(&HuntingValidity::LoopUnstable), "{p:?}");
    assert!(!p.confident);
}

#[test]
fn the_loaded_example_is_within_the_measured_error_of_its_orbit() {
    // Issue 24's worked example under gravity 0.5 N·m, kd = 0.2, ki = 0.2
    // (simulated ≈ 22.6 s, 0.086 rad): measured period −5.9 %, amplitude
    // +5.4 %; held to 10 % each, and confident (no flag).
    let m = model(0.5, 0.2, 0.2, (0.03, 0.05), 0.5);
    let (c, o) = (predicted(&m), orbit(&m));
    assert!(
        relative(c.period_s, o.period_s).abs() < 0.10,
        "{c:?} vs {o:?}"
    );
    assert!(
        relative(c.amplitude_rad, o.amplitude_rad).abs() < 0.10,
        "{c:?} vs {o:?}"
    );
    let p = predict_hunting(&m, Damping::Fluid).unwrap();
    assert!(p.confident, "{p:?}");
}

#[test]
fn a_loaded_cycle_stuck_most_of_its_period_is_flagged_where_the_balance_misses() {
    // The worked example at ki = 0.05: the stick map's cycle (117.5 s) sticks
    // 96 % of it, its two sticks unalike (0.041 and −0.097 rad); the
    // symmetric waveform's period is 25 % short. The flag says so.
    let m = model(0.5, 0.2, 0.05, (0.03, 0.05), 0.5);
    let p = predict_hunting(&m, Damping::Fluid).unwrap();
    assert!(
        p.validity.contains(&HuntingValidity::LoadedLongSticks),
        "{p:?}"
    );
    assert!(!p.confident);
    let (c, o) = (p.cycle.unwrap(), orbit(&m));
    assert!(
        relative(c.period_s, o.period_s).abs() > 0.15,
        "{c:?} vs {o:?}"
    );
}

#[test]
fn a_pd_with_friction_predicts_no_hunting_and_says_why() {
    let m = preset(
        0.5,
        0.03,
        &["load.coulomb_friction_n_m=0.03", "load.stiction_n_m=0.05"],
    )
    .model()
    .unwrap();
    let p = predict_hunting(&m, Damping::Fluid).unwrap();
    assert!(
        !p.hunting && !p.integral_action && p.cycle.is_none(),
        "{p:?}"
    );
    assert!(p.reason.contains("no integral action"), "{}", p.reason);
}

#[test]
fn pure_coulomb_friction_predicts_no_hunting_and_a_sliver_of_stiction_does() {
    // F_s = F_c: no stick–slide waveform balances (the stick map finds no
    // cycle either: the link settles). F_s = 1.033·F_c: the balance is 3 %
    // from the stick map's cycle (measured −3.0 % period, +3.1 %
    // amplitude; held to 5 %).
    let none = predict_hunting(&model(0.5, 0.2, 0.2, (0.03, 0.03), 0.0), Damping::Fluid).unwrap();
    assert!(!none.hunting && none.integral_action, "{none:?}");
    let m = model(0.5, 0.2, 0.2, (0.03, 0.031), 0.0);
    let (c, o) = (predicted(&m), orbit(&m));
    assert!(
        relative(c.period_s, o.period_s).abs() < 0.05,
        "{c:?} vs {o:?}"
    );
    assert!(
        relative(c.amplitude_rad, o.amplitude_rad).abs() < 0.05,
        "{c:?} vs {o:?}"
    );
}

#[test]
fn a_loop_in_its_roll_off_cycle_finds_no_stick_slip_balance() {
    // kd = 0.03, ki = 0.5: the frictionless loop is unstable and the stick
    // map's warm-up finds the roll-off's cycle (1 stick in 2000 s); the
    // balance finds none, and says the loop is unstable.
    let p = predict_hunting(&model(0.5, 0.03, 0.5, (0.03, 0.05), 0.0), Damping::Fluid).unwrap();
    assert!(!p.hunting, "{p:?}");
    assert_eq!(p.validity, vec![HuntingValidity::LoopUnstable]);
}

#[test]
fn without_friction_there_is_nothing_to_hunt_with() {
    let m = preset(
        0.5,
        0.03,
        &["controller.kind=pid", "controller.ki_a_per_rad_s=0.2"],
    )
    .model()
    .unwrap();
    let e = predict_hunting(&m, Damping::Fluid).unwrap_err();
    assert_eq!(e, HuntingError::NoFriction);
    assert!(e.to_string().contains("load.coulomb_friction_n_m"));
}

#[test]
fn the_report_carries_the_hunting_prediction_and_says_the_roll_off_leaves_friction_out() {
    use mrlc_core::prediction::PredictionOptions;
    use mrlc_core::report::{prediction_report, Provenance};
    let with = preset(
        0.5,
        0.03,
        &[
            "controller.kind=pid",
            "controller.ki_a_per_rad_s=0.2",
            "load.coulomb_friction_n_m=0.03",
            "load.stiction_n_m=0.05",
        ],
    );
    let without = preset(
        0.5,
        0.03,
        &["controller.kind=pid", "controller.ki_a_per_rad_s=0.2"],
    );
    let report = |p: &mrlc_core::preset::Preset| {
        let m = p.model().unwrap();
        let r = prediction_report(
            Provenance::new(p, vec![]),
            &m,
            &PredictionOptions::default(),
        )
        .unwrap();
        serde_json::to_value(&r).unwrap()
    };
    let (a, b) = (report(&with), report(&without));
    assert!(a["left_out"][0]
        .as_str()
        .unwrap()
        .contains("load.coulomb_friction_n_m = 0.03"));
    assert!(
        a["hunting"]["cycle"]["period_s"].as_f64().unwrap() > 0.0,
        "{a}"
    );
    assert!(a["hunting"]["cycle"]["stuck_fraction"].as_f64().is_some());
    // Without friction the report is as before: neither key.
    assert!(
        b.get("left_out").is_none() && b.get("hunting").is_none(),
        "{b}"
    );
}

/// (kp, kd, ki, (F_c, F_s), gravity moment).
type Case = (f64, f64, f64, (f64, f64), f64);

/// The table of docs/loads.md: `cargo test --release -p mrlc-core --test
/// hunting -- --ignored --nocapture`.
#[test]
#[ignore]
fn table_against_the_stick_map() {
    let cases: [Case; 14] = [
        (0.5, 0.2, 0.2, (0.03, 0.03), 0.0),
        (0.5, 0.2, 0.2, (0.03, 0.031), 0.0),
        (0.5, 0.03, 0.05, (0.03, 0.05), 0.0),
        (0.5, 0.03, 0.1, (0.03, 0.05), 0.0),
        (0.5, 0.03, 0.2, (0.03, 0.05), 0.0),
        (0.5, 0.03, 0.5, (0.03, 0.05), 0.0),
        (0.5, 0.03, 0.2, (0.03, 0.035), 0.0),
        (0.5, 0.03, 0.2, (0.03, 0.08), 0.0),
        (0.5, 0.2, 0.2, (0.03, 0.035), 0.0),
        (0.5, 0.2, 0.2, (0.03, 0.05), 0.0),
        (0.5, 0.2, 0.2, (0.03, 0.08), 0.0),
        (0.5, 0.2, 0.02, (0.03, 0.05), 0.5),
        (0.5, 0.2, 0.05, (0.03, 0.05), 0.5),
        (0.5, 0.2, 0.2, (0.03, 0.05), 0.5),
    ];
    println!("| kd | ki | F_c | F_s | gravity | T orbit s | T balance s | error | A orbit rad | A balance rad | error | stuck orbit | stuck balance | flags |");
    for (kp, kd, ki, friction, gravity) in cases {
        let m = model(kp, kd, ki, friction, gravity);
        let p = predict_hunting(&m, Damping::Fluid).unwrap();
        let flags: Vec<&str> = p.validity.iter().map(HuntingValidity::as_str).collect();
        let options = StickingOptions {
            warmup_s: 2000.0,
            ..StickingOptions::default()
        };
        let o = find_sticking_orbit(&m, &options);
        let row = match (&p.cycle, &o) {
            (Some(c), Ok(o)) => format!(
                "{:.3} | {:.3} | {:+.1} % | {:.4} | {:.4} | {:+.1} % | {:.3} | {:.3}",
                o.period_s,
                c.period_s,
                100.0 * relative(c.period_s, o.period_s),
                o.amplitude_rad,
                c.amplitude_rad,
                100.0 * relative(c.amplitude_rad, o.amplitude_rad),
                o.stuck_fraction,
                c.stuck_fraction
            ),
            (Some(c), Err(e)) => format!(
                "no orbit ({e}) | {:.3} | | | {:.4} | | | {:.3}",
                c.period_s, c.amplitude_rad, c.stuck_fraction
            ),
            (None, _) => format!("{:?} | none: {}", o.map(|o| o.period_s), p.reason),
        };
        println!(
            "| {kd} | {ki} | {} | {} | {gravity} | {row} | {} |",
            friction.0,
            friction.1,
            flags.join(", ")
        );
    }
}
