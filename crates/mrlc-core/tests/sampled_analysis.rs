//! The exact linear analysis of the sampled loop (model.md §11) against
//! the continuous boundary it tends to (Ts → 0) and against a brute-force
//! simulation of the same linear sampled loop (RK4 at Ts/200).

use mrlc_core::boundary::{kd_max, kd_min, kp_max, Method};
use mrlc_core::linear::conditions::{hurwitz_kd_min, hurwitz_kp_max};
use mrlc_core::linear::sampled::{continuous_plant, SampledLinearLoop};
use mrlc_core::linear::{Damping, LinearModel};
use mrlc_core::model::clock::{Driver, VelocitySource};
use mrlc_core::{Model, Preset};

/// The continuous exact kd_min at kp = 0.5, fluid damping (model.md §8;
/// the bounds doctest pins it to 0.0238…0.0239).
const CONTINUOUS_KD_MIN: f64 = 0.023845;

#[derive(Clone, Copy)]
struct Rig {
    ts: f64,
    delay_samples: f64,
    velocity: VelocitySource,
    filter_hz: Option<f64>,
    driver_hz: Option<f64>,
}

impl Rig {
    fn plain(ts: f64) -> Rig {
        Rig {
            ts,
            delay_samples: 0.0,
            velocity: VelocitySource::Model,
            filter_hz: None,
            driver_hz: None,
        }
    }

    fn model(&self, kp: f64, kd: f64) -> Model {
        // The `--set` vocabulary does not hold these keys yet: set the
        // preset's fields directly.
        let mut preset = Preset::paper().with_gains(kp, kd).unwrap();
        preset.controller.sample_period_s = Some(self.ts);
        preset.controller.delay_s = Some(self.delay_samples * self.ts);
        preset.controller.velocity = self.velocity;
        preset.controller.velocity_filter_hz = self.filter_hz;
        preset.driver = self.driver_hz.map(|bandwidth_hz| Driver { bandwidth_hz });
        preset.model().unwrap()
    }

    fn analysis(&self) -> SampledLinearLoop {
        SampledLinearLoop::from_model(&self.model(0.5, 0.0), Damping::Fluid)
            .unwrap()
            .unwrap()
    }
}

#[test]
fn the_discrete_boundary_tends_to_the_continuous_one_as_ts_shrinks() {
    // Reference: §8's closed form. The discrete kd_min moves by O(Ts) (the
    // hold and the delay act as a lag of about Ts/2 + d), so the error must
    // shrink with Ts and be below 2 % of kd_min at Ts = 1e-5 s.
    let model = Preset::paper()
        .model()
        .unwrap()
        .with_gains(0.5, 0.0)
        .unwrap();
    let exact_continuous = kd_min(&model, Method::Exact(Damping::Fluid)).unwrap();
    // Eq. 29 stays the paper's continuous formula on a sampled model.
    assert_eq!(
        kd_min(&Rig::plain(0.001).model(0.5, 0.0), Method::PaperEq29).unwrap(),
        kd_min(&model, Method::PaperEq29).unwrap()
    );
    assert!((exact_continuous - CONTINUOUS_KD_MIN).abs() < 1e-6);
    let variants = [
        (0.0, VelocitySource::Model, None),
        (1.0, VelocitySource::Model, None),
        (0.5, VelocitySource::Difference, None),
        (0.0, VelocitySource::Difference, Some(0.05)),
    ];
    for (delay_samples, velocity, filter_fraction_of_rate) in variants {
        let mut errors = Vec::new();
        for ts in [1e-3, 1e-4, 1e-5] {
            let rig = Rig {
                ts,
                delay_samples,
                velocity,
                // A filter at a fixed fraction of the sample rate, so it
                // vanishes with Ts too.
                filter_hz: filter_fraction_of_rate.map(|f: f64| f / ts),
                driver_hz: None,
            };
            let kd = kd_min(&rig.model(0.5, 0.0), Method::Exact(Damping::Fluid)).unwrap();
            errors.push((kd - exact_continuous).abs());
        }
        assert!(
            errors[0] > errors[1] && errors[1] > errors[2],
            "{delay_samples} {velocity:?} {filter_fraction_of_rate:?}: {errors:?}"
        );
        assert!(
            errors[2] < 0.02 * exact_continuous,
            "{delay_samples} {velocity:?} {filter_fraction_of_rate:?}: {errors:?}"
        );
    }
}

/// The brute-force check: the linear plant ẋ = A·x + B·u integrated by RK4
/// at Ts/200, the PD law evaluated at the sample instants, its commands
/// delayed by d and held. Returns θ at each sample instant.
fn simulate_linear_sampled_loop(rig: &Rig, kp: f64, kd: f64, samples: usize) -> Vec<f64> {
    const SUBSTEPS: usize = 200;
    let model = rig.model(kp, kd);
    let lin = LinearModel::new(&model, Damping::Fluid).unwrap();
    let (a, b) = continuous_plant(&lin, rig.driver_hz);
    let n = b.len();
    let h = rig.ts / SUBSTEPS as f64;
    let whole = rig.delay_samples.floor() as usize;
    let fraction_steps = ((rig.delay_samples - whole as f64) * SUBSTEPS as f64).round() as usize;
    let pole = model.clock().sampled().unwrap().filter_pole();
    let rhs = |x: &[f64], u: f64| -> Vec<f64> {
        (0..n)
            .map(|r| (0..n).map(|c| a[(r, c)] * x[c]).sum::<f64>() + b[r] * u)
            .collect()
    };
    let mut x = vec![0.0_f64; n];
    x[0] = 0.01;
    let mut theta_prev = x[0];
    let mut vbar = 0.0;
    // commands[j] = i_j; before the first sample the held command is 0.
    let mut commands: Vec<f64> = Vec::with_capacity(samples);
    let mut out = Vec::with_capacity(samples);
    for k in 0..samples {
        out.push(x[0]);
        let v = match rig.velocity {
            VelocitySource::Model => x[1],
            VelocitySource::Difference => (x[0] - theta_prev) / rig.ts,
        };
        theta_prev = x[0];
        vbar = if rig.filter_hz.is_some() {
            pole * vbar + (1.0 - pole) * v
        } else {
            v
        };
        commands.push(-kp * x[0] - kd * vbar);
        let command = |age: usize| k.checked_sub(age).map_or(0.0, |j| commands[j]);
        for s in 0..SUBSTEPS {
            let u = if s < fraction_steps {
                command(whole + 1)
            } else {
                command(whole)
            };
            let k1 = rhs(&x, u);
            let x2: Vec<f64> = (0..n).map(|i| x[i] + 0.5 * h * k1[i]).collect();
            let k2 = rhs(&x2, u);
            let x3: Vec<f64> = (0..n).map(|i| x[i] + 0.5 * h * k2[i]).collect();
            let k3 = rhs(&x3, u);
            let x4: Vec<f64> = (0..n).map(|i| x[i] + h * k3[i]).collect();
            let k4 = rhs(&x4, u);
            for i in 0..n {
                x[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
    }
    out
}

/// ln growth per sample of the oscillation: the least-squares slope of
/// ln(peak) against time over the local maxima of θ after `skip` samples
/// (each peak refined by a parabola through three samples). For
/// e^{σt}·cos(ωt + φ) the maxima are equally spaced and grow by e^{σπ/ω}
/// per half-period, whatever the phase, so the slope is σ·Ts exactly.
fn peak_growth_per_sample(theta: &[f64], skip: usize) -> f64 {
    let peaks: Vec<(f64, f64)> = (skip.max(1)..theta.len() - 1)
        .filter(|&k| theta[k] > theta[k - 1] && theta[k] >= theta[k + 1] && theta[k] > 0.0)
        .map(|k| {
            let (l, c, r) = (theta[k - 1], theta[k], theta[k + 1]);
            let curvature = l - 2.0 * c + r;
            let offset = if curvature < 0.0 {
                0.5 * (l - r) / curvature
            } else {
                0.0
            };
            let value = c - 0.25 * (l - r) * offset;
            (k as f64 + offset, value.ln())
        })
        .collect();
    assert!(peaks.len() >= 5, "only {} peaks", peaks.len());
    let n = peaks.len() as f64;
    let (mt, my) = (
        peaks.iter().map(|p| p.0).sum::<f64>() / n,
        peaks.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let sxy: f64 = peaks.iter().map(|p| (p.0 - mt) * (p.1 - my)).sum();
    let sxx: f64 = peaks.iter().map(|p| (p.0 - mt) * (p.0 - mt)).sum();
    sxy / sxx
}

#[test]
fn the_spectral_radius_is_the_growth_of_a_brute_force_simulation_across_the_boundary() {
    // Independent check: RK4 at Ts/200 of the plant with the sampled PD law.
    // The growth per sample of the simulated oscillation's peaks matches
    // ln ρ(M) to 1e-5 of |ln ρ| (found: 1e-9), with kd 1 % and 10 % below
    // and above the discrete kd_min (growth and decay).
    let ts = 0.005;
    let rigs = [
        Rig::plain(ts),
        Rig {
            ts,
            delay_samples: 0.5,
            velocity: VelocitySource::Difference,
            filter_hz: Some(20.0),
            driver_hz: Some(50.0),
        },
        Rig {
            ts,
            delay_samples: 2.5,
            velocity: VelocitySource::Model,
            filter_hz: None,
            driver_hz: None,
        },
    ];
    let kp = 0.5;
    for rig in rigs {
        let analysis = rig.analysis();
        let boundary = analysis.kd_range(kp).unwrap().kd_min;
        for factor in [0.9, 0.99, 1.01, 1.1] {
            let kd = boundary * factor;
            let expected = analysis.spectral_radius(kp, kd).ln();
            // 60 s: some 12 periods of the ≈ 5 s oscillation; the fast
            // modes are gone after 3 s.
            let theta = simulate_linear_sampled_loop(&rig, kp, kd, 12_000);
            let measured = peak_growth_per_sample(&theta, 600);
            assert!(
                (measured - expected).abs() < 1e-5 * expected.abs(),
                "d = {}·Ts, kd = {kd}: measured {measured:e} per sample, ln ρ = {expected:e}",
                rig.delay_samples
            );
            assert_eq!(measured > 0.0, factor < 1.0, "kd = {kd}: {measured:e}");
        }
    }
}

#[test]
fn too_much_kd_destabilises_as_the_spectral_radius_says() {
    // The upper edge against the same brute-force run: 20 % above kd_max
    // the fast (sample-to-sample) mode grows and, by the end of 10 000
    // samples, dominates the slow one the start excites; the peak |θ| over
    // the last 2000 samples grows per sample by ln ρ(M) to 1 % of it. 5 % below
    // kd_max the run does not grow.
    for rig in [
        Rig::plain(0.005),
        Rig {
            delay_samples: 1.0,
            ..Rig::plain(0.005)
        },
    ] {
        let analysis = rig.analysis();
        let kd_max = analysis.kd_range(0.5).unwrap().kd_max;
        let kd = 1.2 * kd_max;
        let expected = analysis.spectral_radius(0.5, kd).ln();
        let theta = simulate_linear_sampled_loop(&rig, 0.5, kd, 10_000);
        // Peaks of |θ| over two 200-sample windows 2000 samples apart (the
        // fast mode is a pair near the Nyquist angle: |θ| beats).
        let n = theta.len();
        let peak = |w: &[f64]| w.iter().fold(0.0_f64, |m, t| m.max(t.abs()));
        let measured = (peak(&theta[n - 200..]) / peak(&theta[n - 2200..n - 2000])).ln() / 2000.0;
        assert!(
            expected > 0.0 && (measured - expected).abs() < 1e-2 * expected,
            "d = {}·Ts: measured {measured:e}, ln ρ = {expected:e}",
            rig.delay_samples
        );
        let theta = simulate_linear_sampled_loop(&rig, 0.5, 0.95 * kd_max, 3_000);
        let late = theta[2_000..].iter().fold(0.0_f64, |m, t| m.max(t.abs()));
        assert!(late < theta[0].abs(), "{late}");
    }
}

#[test]
fn a_delay_of_several_samples_narrows_the_stable_range() {
    // d = 2.5·Ts keeps three commands in flight; its kd range lies inside
    // the undelayed one (more lag: more kd needed, less kd tolerated).
    let ts = 0.005;
    let prompt = Rig::plain(ts).analysis();
    let delayed = Rig {
        delay_samples: 2.5,
        ..Rig::plain(ts)
    }
    .analysis();
    assert_eq!(delayed.commands_in_flight(), 3);
    let (p, d) = (
        prompt.kd_range(0.5).unwrap(),
        delayed.kd_range(0.5).unwrap(),
    );
    assert!(d.kd_min > p.kd_min && d.kd_max < p.kd_max, "{p:?} {d:?}");
    assert!(d.kd_max.is_finite());
    // kp_max at a kd inside both ranges: smaller with the delay.
    let kd = 0.05;
    assert!(delayed.kp_max(kd).unwrap() < prompt.kp_max(kd).unwrap());
    // The bounds' front door gives the same numbers.
    let model = Rig {
        delay_samples: 2.5,
        ..Rig::plain(ts)
    }
    .model(0.5, kd);
    assert_eq!(
        kd_min(&model, Method::Exact(Damping::Fluid)).unwrap(),
        d.kd_min
    );
    assert_eq!(kd_max(&model, Damping::Fluid).unwrap(), d.kd_max);
    assert_eq!(
        kp_max(&model, Method::Exact(Damping::Fluid)).unwrap(),
        delayed.kp_max(kd).unwrap()
    );
    // Just inside and outside the edges.
    assert!(delayed.stable(0.5, d.kd_min * 1.001) && !delayed.stable(0.5, d.kd_min * 0.999));
    assert!(delayed.stable(0.5, d.kd_max * 0.999) && !delayed.stable(0.5, d.kd_max * 1.001));
}

#[test]
fn continuous_models_keep_the_closed_forms_bit_for_bit() {
    let model = Preset::paper().model().unwrap();
    assert!(model.clock().sampled().is_none());
    for damping in [Damping::Paper, Damping::Fluid] {
        let lin = LinearModel::new(&model, damping).unwrap();
        for (kp, kd) in [(0.3, 0.01), (0.5, 0.02), (1.0, 0.08)] {
            let m = model.with_gains(kp, kd).unwrap();
            assert_eq!(
                kd_min(&m, Method::Exact(damping)).unwrap(),
                hurwitz_kd_min(&lin, kp)
            );
            assert_eq!(
                kp_max(&m, Method::Exact(damping)).unwrap(),
                hurwitz_kp_max(&lin, kd)
            );
            assert_eq!(kd_max(&m, damping).unwrap(), f64::INFINITY);
        }
    }
    assert!(SampledLinearLoop::from_model(&model, Damping::Fluid)
        .unwrap()
        .is_none());
}

#[test]
#[ignore = "prints the table of docs/analysis.md (cargo test -- --ignored --nocapture)"]
fn print_the_kd_min_table() {
    println!("| Ts (ms) | d | kd_min | kd_max |");
    for ts_ms in [0.1, 1.0, 5.0, 20.0] {
        for delay_samples in [0.0, 1.0] {
            let rig = Rig {
                delay_samples,
                ..Rig::plain(ts_ms * 1e-3)
            };
            let r = rig.analysis().kd_range(0.5).unwrap();
            println!(
                "| {ts_ms} | {} | {:.6} | {:.4} |",
                if delay_samples == 0.0 { "0" } else { "Ts" },
                r.kd_min,
                r.kd_max
            );
        }
    }
}
