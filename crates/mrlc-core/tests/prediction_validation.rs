//! Predicted against simulated limit cycles over kp ∈ [0.35, 2] A/rad,
//! kd ∈ [0, 0.03] A·s/rad, paper preset. Prints the table of
//! docs/validation.md:
//!
//! ```sh
//! cargo test --release -p mrlc-core --test prediction_validation -- --nocapture
//! ```
//!
//! The reference is the full nonlinear model (Dormand–Prince, rtol 1e-8,
//! 400 s from θ = 0.5 rad) classified by `classify`: its frequency is the
//! mean over the last three periods, its amplitude half the peak-to-peak of
//! θ over the last period. Targets (docs/validation.md): frequency within 5 %,
//! amplitude within 15 %, and the same verdict (cycle or not).

use mrlc_core::linear::{Damping, LinearModel};
use mrlc_core::prediction::harmonic_balance::{predict, Prediction};
use mrlc_core::prediction::options::{PredictionOptions, RollOffModel};
use mrlc_core::{
    classify, Class, Classification, ClassifierOptions, Preset, Scenario, SimulationOptions,
};

const KP: [f64; 6] = [0.35, 0.5, 0.75, 1.0, 1.5, 2.0];
const KD: [f64; 4] = [0.0, 0.01, 0.02, 0.03];

/// The methods compared, in table order.
const METHODS: [(&str, Damping, RollOffModel); 4] = [
    (
        "fluid, clutch law along cycle (default)",
        Damping::Fluid,
        RollOffModel::ClutchLawAlongCycle,
    ),
    (
        "fluid, clutch law, frozen field",
        Damping::Fluid,
        RollOffModel::ClutchLaw,
    ),
    (
        "fluid, paper dead zone (eqs. 16–17)",
        Damping::Fluid,
        RollOffModel::PaperDeadZone,
    ),
    (
        "paper damping b, clutch law along cycle",
        Damping::Paper,
        RollOffModel::ClutchLawAlongCycle,
    ),
];

struct Point {
    kp: f64,
    kd: f64,
    simulated: Classification,
    predictions: Vec<Prediction>,
    eq30_frequency_hz: f64,
}

fn points() -> Vec<Point> {
    let preset = Preset::paper();
    let scenario = Scenario {
        end_s: 400.0,
        ..Scenario::default()
    };
    let mut out = Vec::new();
    for kp in KP {
        for kd in KD {
            let model = preset.with_gains(kp, kd).unwrap().model().unwrap();
            let sim = mrlc_core::simulate(&model, &scenario, &SimulationOptions::default(), |_| {})
                .unwrap();
            let simulated = classify(&sim, &ClassifierOptions::default());
            let predictions = METHODS
                .iter()
                .map(|&(_, damping, roll_off)| {
                    let mut options = PredictionOptions::default();
                    options.damping = damping;
                    options.roll_off = roll_off;
                    predict(&model, &options).unwrap()
                })
                .collect();
            let lin = LinearModel::new(&model, Damping::Paper).unwrap();
            let eq30 = mrlc_core::prediction::paper_eqs::eq30_frequency_hz(&lin, kp);
            out.push(Point {
                kp,
                kd,
                simulated,
                predictions,
                eq30_frequency_hz: eq30,
            });
        }
    }
    out
}

fn relative(predicted: Option<f64>, simulated: Option<f64>) -> Option<f64> {
    Some(predicted? / simulated? - 1.0)
}

fn cell(p: &Prediction, sim: &Classification) -> String {
    let cycle = sim.class == Class::LimitCycle;
    match (p.limit_cycle, cycle) {
        (true, true) => format!(
            "{:+.1} / {:+.1}",
            100.0 * relative(p.frequency_hz, sim.frequency_hz).unwrap(),
            100.0 * relative(p.amplitude_rad, sim.amplitude_rad).unwrap()
        ),
        (false, false) => "none ✓".into(),
        (true, false) => "cycle ✗".into(),
        (false, true) => "none ✗".into(),
    }
}

fn print_table(points: &[Point]) {
    println!(
        "| kp (A/rad) | kd (A·s/rad) | simulated | f_sim (Hz) | A_sim (rad) | {} | eq. 30 f |",
        METHODS.map(|m| m.0).join(" | ")
    );
    println!("|---|---|---|---|---|{}---|", "---|".repeat(METHODS.len()));
    for p in points {
        let s = &p.simulated;
        let cycle = s.class == Class::LimitCycle;
        let num = |v: Option<f64>, d: usize| match (cycle, v) {
            (true, Some(v)) => format!("{v:.d$}"),
            _ => "-".into(),
        };
        let cells: Vec<String> = p.predictions.iter().map(|pr| cell(pr, s)).collect();
        let eq30 = if cycle {
            format!(
                "{:+.1}",
                100.0 * relative(Some(p.eq30_frequency_hz), s.frequency_hz).unwrap()
            )
        } else {
            "-".into()
        };
        println!(
            "| {} | {} | {} | {} | {} | {} | {} |",
            p.kp,
            p.kd,
            s.class,
            num(s.frequency_hz, 4),
            num(s.amplitude_rad, 3),
            cells.join(" | "),
            eq30
        );
    }
    println!();
    println!("Cells: frequency error / amplitude error in % of the simulated value; `none ✓` both agree there is no cycle; ✗ the verdicts disagree.");
    println!();
    println!(
        "| method | verdicts wrong | largest frequency error (%) | largest amplitude error (%) |"
    );
    println!("|---|---|---|---|");
    for (m, (name, _, _)) in METHODS.iter().enumerate() {
        let (wrong, f, a) = summary(points, m);
        println!(
            "| {name} | {wrong} of {} | {:.2} | {:.2} |",
            points.len(),
            100.0 * f,
            100.0 * a
        );
    }
}

/// (wrong verdicts, max |frequency error|, max |amplitude error|) of method m.
fn summary(points: &[Point], m: usize) -> (usize, f64, f64) {
    let (mut wrong, mut f, mut a) = (0, 0.0f64, 0.0f64);
    for p in points {
        let pr = &p.predictions[m];
        let cycle = p.simulated.class == Class::LimitCycle;
        if pr.limit_cycle != cycle {
            wrong += 1;
        } else if cycle {
            f = f.max(
                relative(pr.frequency_hz, p.simulated.frequency_hz)
                    .unwrap()
                    .abs(),
            );
            a = a.max(
                relative(pr.amplitude_rad, p.simulated.amplitude_rad)
                    .unwrap()
                    .abs(),
            );
        }
    }
    (wrong, f, a)
}

#[test]
fn predictions_against_simulation_over_the_gain_grid() {
    let points = points();
    print_table(&points);
    // Every simulated run is decided (the grid avoids the boundary itself).
    for p in &points {
        assert!(
            matches!(p.simulated.class, Class::LimitCycle | Class::Converged),
            "kp {} kd {}: {:?}",
            p.kp,
            p.kd,
            p.simulated
        );
    }
    // The default method meets the issue's targets on the whole grid.
    let (wrong, f, a) = summary(&points, 0);
    assert_eq!(wrong, 0, "verdicts of the default prediction");
    assert!(f < 0.05, "frequency error {f}");
    assert!(a < 0.15, "amplitude error {a}");
    // The frozen-field roll-off has no quadrature part, so its frequency is
    // B*'s alone; it misses the 5 % target at kp = 2 (why it is not the default).
    let (_, f_frozen, _) = summary(&points, 1);
    assert!(f_frozen > 0.05, "frozen-field frequency error {f_frozen}");
    // E2: without the fluid's damping 2℘2 the verdict is wrong where the
    // simulation settles (kp = 0.35, kd ≥ 0.01; kp = 0.5, kd = 0.03).
    let (wrong_paper, _, _) = summary(&points, 3);
    assert!(
        wrong_paper >= 4,
        "paper damping verdicts wrong: {wrong_paper}"
    );
}
