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

/// The general path beside the PD's closed forms (issue 23): `bound` at
/// the same operating point with a PID (ki = 0.005 < ki_max) and a
/// lead–lag in front of the PD.
fn other_laws(c: &mut Criterion) {
    let laws: [(&str, &[&str]); 2] = [
        (
            "pid",
            &["controller.kind=pid", "controller.ki_a_per_rad_s=0.005"],
        ),
        (
            "lead_lag",
            &[
                "controller.kind=lead_lag",
                "controller.lead_zero_s=0.8",
                "controller.lead_pole_s=0.1",
            ],
        ),
    ];
    for (name, settings) in laws {
        let settings: Vec<mrlc_core::preset::Setting> =
            settings.iter().map(|s| s.parse().unwrap()).collect();
        let preset = Preset::paper().with_settings(&settings).unwrap();
        let request = request();
        c.bench_function(&format!("bound_margins_paper_{name}"), |b| {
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

criterion_group!(benches, operating_point, other_laws, robust_box);
criterion_main!(benches);
