//! Shooting and continuation on the paper preset (docs/orbits.md quotes the
//! figures): `mrlc orbit --kp 0.5 --kd 0` (warm-up + Newton), Newton alone
//! from a warm-up guess, the same for a PID (ki = 0.0146 A/(rad·s), 1.5 ×
//! its ki_max at kp 0.5, kd 0.03: the integrator is a fifth state), and the
//! continuation of kp from 0.35 to 2 (kd 0).

use criterion::{criterion_group, criterion_main, Criterion};
use mrlc_core::numerics::ode::Stats;
use mrlc_core::orbit::shooting::warmup_guess;
use mrlc_core::orbit::{
    continue_orbit, find_orbit, refine_orbit, ContinuationOptions, ShootingOptions,
};
use mrlc_core::preset::Key;
use mrlc_core::test_models::{paper_cycle, paper_with};
use mrlc_core::Preset;
use std::hint::black_box;
use std::time::Duration;

fn orbit(c: &mut Criterion) {
    let model = paper_cycle().model();
    let options = ShootingOptions::default();
    c.bench_function("find_orbit kp 0.5 kd 0 (warm-up + shooting)", |b| {
        b.iter(|| find_orbit(black_box(&model), &options).unwrap())
    });
    let guess = warmup_guess(&model, &options, &mut Stats::default()).unwrap();
    c.bench_function("refine_orbit kp 0.5 kd 0 (shooting only)", |b| {
        b.iter(|| refine_orbit(black_box(&model), &guess, &options).unwrap())
    });
    let pid = paper_with(
        0.5,
        0.03,
        &["controller.kind=pid", "controller.ki_a_per_rad_s=0.0146"],
    )
    .model()
    .unwrap();
    c.bench_function(
        "find_orbit pid kp 0.5 kd 0.03 ki 0.0146 (warm-up + shooting)",
        |b| b.iter(|| find_orbit(black_box(&pid), &options).unwrap()),
    );
}

fn continuation(c: &mut Criterion) {
    let preset = Preset::paper().with_gains(0.35, 0.0).unwrap();
    let mut group = c.benchmark_group("continuation");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(15));
    group.bench_function("kp 0.35 to 2, kd 0", |b| {
        b.iter(|| {
            continue_orbit(
                black_box(&preset),
                &Key::Kp,
                0.35,
                2.0,
                &ContinuationOptions::default(),
            )
            .unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, orbit, continuation);
criterion_main!(benches);
