//! Speed of one simulation (targets: a 100 s run in ≤ 2 ms, the sampled
//! loop within 10× of it; docs/simulation.md): a 100 s run of the paper preset at
//! kp = 0.5, kd = 0 (the Fig. 11 limit cycle) at rtol 1e-8; beside it the
//! same 100 s on the `paper-rig` preset, the sampled loop of model.md §11 at
//! Ts = 1 ms (10⁵ samples, each a stop of the integrator).

use criterion::{black_box, criterion_group, criterion_main, Criterion};
use mrlc_core::test_models::{self, paper_cycle};
use mrlc_core::{classify, ClassifierOptions, Scenario, SimulationOptions};

fn paper_limit_cycle(c: &mut Criterion) {
    let model = paper_cycle().model();
    let scenario = Scenario {
        end_s: 100.0,
        ..Scenario::default()
    };
    let options = {
        let mut o = SimulationOptions::default();
        o.rtol = 1e-8;
        o
    };
    let sim = mrlc_core::simulate(&model, &scenario, &options, |_| {}).unwrap();
    eprintln!("work per run: {:?}", sim.stats);
    c.bench_function("simulate paper kp=0.5 kd=0 100 s rtol=1e-8", |b| {
        b.iter(|| {
            let sim = mrlc_core::simulate(black_box(&model), &scenario, &options, |_| {}).unwrap();
            classify(&sim, &ClassifierOptions::default())
        })
    });
}

fn paper_rig(c: &mut Criterion) {
    let model = test_models::paper_rig(0.5, 0.0);
    let scenario = Scenario {
        end_s: 100.0,
        ..Scenario::default()
    };
    let sim =
        mrlc_core::simulate(&model, &scenario, &SimulationOptions::default(), |_| {}).unwrap();
    eprintln!("work per sampled run: {:?}", sim.stats);
    c.bench_function("simulate paper-rig 100 s Ts=1ms", |b| {
        b.iter(|| {
            let sim = mrlc_core::simulate(
                black_box(&model),
                &scenario,
                &SimulationOptions::default(),
                |_| {},
            )
            .unwrap();
            classify(&sim, &ClassifierOptions::default())
        })
    });
}

/// Issue 23's budget: a 100 s PID run within 1.2× the PD run at the same
/// gains (kp = 0.5, kd = 0.06, which settle; ki = 0.01 < ki_max = 0.057).
fn pid_beside_pd(c: &mut Criterion) {
    let scenario = Scenario {
        end_s: 100.0,
        ..Scenario::default()
    };
    let options = SimulationOptions::default();
    let pd = test_models::paper(0.5, 0.06);
    let settings: Vec<mrlc_core::preset::Setting> =
        ["controller.kind=pid", "controller.ki_a_per_rad_s=0.01"]
            .iter()
            .map(|s| s.parse().unwrap())
            .collect();
    let pid = mrlc_core::Preset::paper()
        .with_gains(0.5, 0.06)
        .unwrap()
        .with_settings(&settings)
        .unwrap()
        .model()
        .unwrap();
    let mut group = c.benchmark_group("simulate 100 s kp=0.5 kd=0.06");
    for (name, model) in [("pd", pd), ("pid ki=0.01", pid)] {
        let sim = mrlc_core::simulate(&model, &scenario, &options, |_| {}).unwrap();
        eprintln!("work per {name} run: {:?}", sim.stats);
        group.bench_function(name, |b| {
            b.iter(|| mrlc_core::simulate(black_box(&model), &scenario, &options, |_| {}).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, paper_limit_cycle, paper_rig, pid_beside_pd);
criterion_main!(benches);
