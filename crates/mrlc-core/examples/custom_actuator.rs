//! A non-paper actuator: the paper preset with three output disks, a tanh
//! yield law and a faster magnetic circuit, simulated, predicted, bounded and
//! solved for its periodic orbit.
//!
//! `cargo run --release -p mrlc-core --example custom_actuator`

use mrlc_core::prelude::*;
use mrlc_core::preset::Setting;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let settings = [
        "clutch.output_disks=3",
        "fluid.yield_stress.law=tanh",
        "fluid.yield_stress.saturation_pa=40000",
        "magnetic.time_constant_s=0.08",
    ]
    .map(str::parse::<Setting>)
    .into_iter()
    .collect::<Result<Vec<_>, _>>()?;
    let preset = Preset::paper().with_settings(&settings)?;
    let model = preset.model()?.with_gains(0.8, 0.0)?;
    let (kp, kd) = (model.kp_a_per_rad(), model.kd_a_s_per_rad());
    println!("custom actuator at kp = {kp} A/rad, kd = {kd} A·s/rad");

    let sim = simulate(
        &model,
        &Scenario::default(),
        &SimulationOptions::default(),
        |_| {},
    )?;
    let c = classify(&sim, &ClassifierOptions::default());
    println!("simulated:  {} ({})", c.class, c.reason);
    if let (Some(a), Some(f)) = (c.amplitude_rad, c.frequency_hz) {
        println!("            amplitude {a:.4} rad, frequency {f:.4} Hz");
    }

    match predict(&model, &PredictionOptions::default()) {
        Ok(p) => match (p.amplitude_rad, p.frequency_hz) {
            (Some(a), Some(f)) => println!("predicted:  amplitude {a:.4} rad, frequency {f:.4} Hz"),
            _ => println!("predicted:  no limit cycle ({})", p.reason),
        },
        Err(e) => println!("predicted:  refused: {e}"),
    }

    for (name, method) in [
        ("eq. 29 as printed", Method::PaperEq29),
        ("exact, fluid damping", Method::Exact(Damping::Fluid)),
        ("simulated", Method::Simulated),
    ] {
        match kd_min(&model, method) {
            Ok(kd_min) => println!("kd_min ({name}): {kd_min:.5} A·s/rad"),
            Err(e) => println!("kd_min ({name}): failed: {e}"),
        }
    }

    match find_orbit(&model, &ShootingOptions::default()) {
        Ok(o) => println!(
            "orbit:      period {:.4} s, amplitude {:.4} rad, {}",
            o.period_s,
            o.amplitude_rad,
            if o.stable { "stable" } else { "unstable" }
        ),
        Err(e) => println!("orbit:      failed: {e}"),
    }
    Ok(())
}
