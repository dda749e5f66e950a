//! Predicted against simulated limit cycles over kp ∈ [0.35, 2], kd ∈ [0, 0.03]
//! (issue 3). Run with `--nocapture` to print the table of docs/validation.md.

use mrlc_core::analysis::harmonic_balance::{predict, PredictionOptions, RollOffModel};
use mrlc_core::analysis::Damping;
use mrlc_core::{classify, Class, ClassifierOptions, Preset, Scenario, SimulationOptions};

#[test]
fn grid() {
    let preset = Preset::paper();
    for kp in [0.35, 0.5, 0.75, 1.0, 1.5, 2.0] {
        for kd in [0.0, 0.01, 0.02, 0.03] {
            let model = preset.with_gains(kp, kd).unwrap().model().unwrap();
            let sim = mrlc_core::simulate(
                &model,
                &Scenario {
                    end_s: 400.0,
                    ..Scenario::default()
                },
                &SimulationOptions::default(),
                |_| {},
            )
            .unwrap();
            let c = classify(&sim, &ClassifierOptions::default());
            let mut line = format!(
                "{kp} {kd} sim {} f {:?} a {:?} |",
                c.class, c.frequency_hz, c.amplitude_rad
            );
            for (d, r) in [
                (Damping::Fluid, RollOffModel::ClutchLaw),
                (Damping::Fluid, RollOffModel::PaperDeadZone),
                (Damping::Paper, RollOffModel::ClutchLaw),
            ] {
                let p = predict(
                    &model,
                    d,
                    kp,
                    kd,
                    &PredictionOptions {
                        roll_off: r,
                        ..Default::default()
                    },
                )
                .unwrap();
                if c.class == Class::LimitCycle && p.limit_cycle {
                    line += &format!(
                        " {:+.3}% {:+.3}% |",
                        100.0 * (p.frequency_hz.unwrap() / c.frequency_hz.unwrap() - 1.0),
                        100.0 * (p.amplitude_rad.unwrap() / c.amplitude_rad.unwrap() - 1.0)
                    );
                } else {
                    line += &format!(" lc={} |", p.limit_cycle);
                }
            }
            println!("{line}");
        }
    }
}
