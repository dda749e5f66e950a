//! `bound` at an operating point (margins, sides, both gain bounds; no
//! simulation) and a robust bound over a two-key box — issue 15's budgets:
//! ≤ 10 ms and ≤ 1 s.

use criterion::{criterion_group, criterion_main, Criterion};
use mrlc_core::boundary::robust::{robust_bounds, RobustOptions, UncertainRange};
use mrlc_core::preset::Preset;
use mrlc_core::report::{bound_report, BoundRequest, Provenance};
use std::hint::black_box;

fn request() -> BoundRequest {
    let mut r = BoundRequest::default();
    r.kp_a_per_rad = Some(0.5);
    r.kd_a_s_per_rad = Some(0.03);
    r.simulated = None;
    r
}

fn operating_point(c: &mut Criterion) {
    for name in ["paper", "paper-rig"] {
        let preset = Preset::builtin(name).unwrap();
        let request = request();
        c.bench_function(&format!("bound_margins_{name}"), |b| {
            b.iter(|| bound_report(Provenance::default(), black_box(&preset), &request).unwrap())
        });
    }
}

fn robust_box(c: &mut Criterion) {
    let ranges: Vec<UncertainRange> = [
        "fluid.viscosity_pa_s=0.1:0.3",
        "link.link_inertia_kg_m2=0.1:0.2",
    ]
    .iter()
    .map(|t| t.parse().unwrap())
    .collect();
    let mut group = c.benchmark_group("robust");
    group.sample_size(10);
    for name in ["paper", "paper-rig"] {
        let preset = Preset::builtin(name)
            .unwrap()
            .with_gains(0.5, 0.03)
            .unwrap();
        group.bench_function(format!("two_key_box_{name}"), |b| {
            b.iter(|| {
                robust_bounds(black_box(&preset), &ranges, None, &RobustOptions::default()).unwrap()
            })
        });
        let key = "magnetic.time_constant_s".parse().unwrap();
        group.bench_function(format!("two_key_box_with_solve_{name}"), |b| {
            b.iter(|| {
                robust_bounds(
                    black_box(&preset),
                    &ranges,
                    Some(&key),
                    &RobustOptions::default(),
                )
                .unwrap()
            })
        });
    }
    group.finish();
}

criterion_group!(benches, operating_point, robust_box);
criterion_main!(benches);
