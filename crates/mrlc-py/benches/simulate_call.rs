//! The Rust call behind `mrlc.simulate(p, kp=0.5, kd=0.0, t_end=100.0)`:
//! the same library work the binding does (gains, model, a 100 s run of the
//! paper preset sampled at 100 Hz into columns, the decided summary),
//! without Python. `benches/overhead.py` times the Python call and divides
//! by this (issue 16: within 1.5×).

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use mrlc_core::decide::Run;
use mrlc_core::report::trajectory::TrajectoryColumns;
use mrlc_core::report::{simulation_summary, Provenance};
use mrlc_core::simulate::Sample;
use mrlc_core::{Preset, Scenario, SimulationOptions};

/// The criterion id `benches/overhead.py` reads.
const NAME: &str = "rust_simulate_call";

fn rust_call(preset: &Preset) -> (usize, f64) {
    let preset = preset.with_gains(0.5, 0.0).unwrap();
    let model = preset.model().unwrap();
    let scenario = Scenario {
        end_s: 100.0,
        ..Scenario::default()
    };
    let mut options = SimulationOptions::default();
    options.sample_rate_hz = Some(100.0);
    options.validate().unwrap();
    let mut columns = TrajectoryColumns::with_capacity(model.controller(), 10_001);
    let simulation =
        mrlc_core::simulate(&model, &scenario, &options, |s: &Sample| columns.push(s)).unwrap();
    let run = Run {
        model: &model,
        scenario: &scenario,
        options: &options,
        simulation: &simulation,
    };
    let summary = simulation_summary(Provenance::new(&preset, vec![]), &run);
    (columns.time_s.len(), summary.final_time_s)
}

fn simulate_call(c: &mut Criterion) {
    let preset = Preset::paper();
    c.bench_function(NAME, |b| b.iter(|| rust_call(black_box(&preset))));
}

criterion_group!(benches, simulate_call);
criterion_main!(benches);
