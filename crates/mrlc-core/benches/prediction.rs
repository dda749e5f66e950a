//! How long a limit-cycle prediction takes, against one simulation of the
//! same gains (the brute-force path it replaces).

use criterion::{criterion_group, criterion_main, Criterion};
use mrlc_core::linear::{Damping, LinearModel};
use mrlc_core::prediction::harmonic_balance::predict;
use mrlc_core::prediction::options::{PredictionOptions, RollOffModel};
use mrlc_core::prediction::paper_eqs::paper_prediction;
use mrlc_core::test_models::paper;
use mrlc_core::{Scenario, SimulationOptions};
use std::hint::black_box;

fn prediction(c: &mut Criterion) {
    let model = paper(0.5, 0.01);
    let mut group = c.benchmark_group("predict kp=0.5 kd=0.01");
    for roll_off in [
        RollOffModel::ClutchLawAlongCycle,
        RollOffModel::ClutchLaw,
        RollOffModel::PaperDeadZone,
    ] {
        let options = {
            let mut o = PredictionOptions::default();
            o.roll_off = roll_off;
            o
        };
        group.bench_function(roll_off.as_str(), |b| {
            b.iter(|| predict(black_box(&model), &options).unwrap())
        });
    }
    let lin = LinearModel::new(&model, Damping::Fluid).unwrap();
    group.bench_function("paper_eqs_24_27", |b| {
        b.iter(|| paper_prediction(black_box(&lin), 0.5, 0.01))
    });
    group.sample_size(20);
    group.bench_function("simulate_100_s_for_comparison", |b| {
        let m = model;
        let scenario = Scenario {
            end_s: 100.0,
            ..Scenario::default()
        };
        b.iter(|| {
            mrlc_core::simulate(&m, &scenario, &SimulationOptions::default(), |_| {}).unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, prediction);
criterion_main!(benches);
