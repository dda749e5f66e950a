//! The map benchmark of docs/map.md: a 100 × 100 (kp, kd) map of 100 s runs of the
//! paper preset (kp 0:1.2, kd 0:0.05), every point simulated and classified,
//! on one worker thread per core. Target: ≤ 15 s on the 2-core build
//! machine. Each iteration takes seconds, so the sample is small and flat.
//!
//! `cargo bench -p mrlc-core --bench map`

use criterion::{criterion_group, criterion_main, Criterion, SamplingMode};
use mrlc_core::sweep::{evaluate, Axis, Grid, PointOptions};
use mrlc_core::Preset;
use std::hint::black_box;
use std::time::Duration;

fn grid(nx: usize, ny: usize) -> Grid {
    Grid::new(
        Preset::paper(),
        Axis::parse(&format!("kp=0:1.2:{nx}")).unwrap(),
        Axis::parse(&format!("kd=0:0.05:{ny}")).unwrap(),
    )
    .unwrap()
}

fn bench(c: &mut Criterion) {
    let options = PointOptions::default();
    let mut group = c.benchmark_group("map");
    group
        .sampling_mode(SamplingMode::Flat)
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(60));
    for (nx, ny) in [(10, 10), (100, 100)] {
        let g = grid(nx, ny);
        let indices: Vec<usize> = (0..g.len()).collect();
        group.bench_function(format!("{nx}x{ny}_points_100s"), |b| {
            b.iter(|| {
                black_box(evaluate(&g, &indices, &options, None, |_, _| {}).unwrap());
            })
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
