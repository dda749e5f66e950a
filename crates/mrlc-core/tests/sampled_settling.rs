//! Issue 26, item 6: the settled cycles of a sampled loop are decided. A
//! clocked loop's cycle is read at a different phase of the clock every
//! period, so its amplitude jitters from period to period (here up to
//! 4e-5 rad, 2e-5 of the amplitude) by far more than the classifier's
//! integration-noise test allows (1e-5 of the amplitude over two periods);
//! the clock's own test (`classify_clocked`, rule 5) decides them, and
//! still leaves a slowly growing run open.

use mrlc_core::boundary::{kd_min, Method};
use mrlc_core::classify::{Class, ClassifierOptions, Sampling};
use mrlc_core::decide::{decide, DecideOptions, DecidedBy, Run};
use mrlc_core::linear::Damping;
use mrlc_core::preset::Setting;
use mrlc_core::{Model, Preset, Scenario, SimulationOptions};

/// The paper-rig preset with `settings`, sampled at `ts` with a delay of
/// `delay_samples` samples (the velocity filter at 0.2/Ts, inside the
/// Nyquist frequency the preset's 100 Hz passes at Ts = 5 ms).
fn rig(settings: &[&str], ts: f64, delay_samples: f64) -> Preset {
    let clock = [
        format!("controller.sample_period_s={ts}"),
        format!("controller.delay_s={}", delay_samples * ts),
        format!("controller.velocity_filter_hz={}", 0.2 / ts),
    ];
    let all: Vec<Setting> = settings
        .iter()
        .map(|s| s.to_string())
        .chain(clock)
        .map(|s| s.parse().unwrap())
        .collect();
    Preset::builtin("paper-rig")
        .unwrap()
        .with_settings(&all)
        .unwrap()
}

fn decided(model: &Model, end_s: f64) -> mrlc_core::decide::Decided {
    let scenario = Scenario {
        end_s,
        ..Scenario::default()
    };
    let options = SimulationOptions::default();
    let simulation = mrlc_core::simulate(model, &scenario, &options, |_| {}).unwrap();
    let run = Run {
        model,
        scenario: &scenario,
        options: &options,
        simulation: &simulation,
    };
    decide(
        &run,
        &ClassifierOptions::default(),
        &DecideOptions::default(),
    )
}

/// The variants: the paper-rig (Fig. 11's link), the shaft alone
/// (link inertia 0, cycles near 1.1–1.3 Hz) and a faster circuit (τ_T =
/// 0.05 s).
const VARIANTS: [&[&str]; 3] = [
    &[],
    &["link.link_inertia_kg_m2=0"],
    &["magnetic.time_constant_s=0.05"],
];

/// 24 settled cycles: the three variants at Ts = 5 and 10 ms, with and
/// without one sample of delay, at kp = 1 and 2 (kd = 0), run 250 s. Before
/// this test 15 were `undetermined` and 2 `limit_cycle` only by Aitken's
/// extrapolation (`decided_by: undecided`); now all 24 are limit cycles
/// decided by the run, their jitter within the clock's bound. Against a run
/// twice as long (the reference) the last period's amplitude lies within
/// the two runs' jitter (measured: at most 7e-5 of it apart) and the
/// frequency within 1e-4 (measured: 5e-5).
#[test]
fn settled_sampled_cycles_are_decided_on_the_clock() {
    for settings in VARIANTS {
        for ts in [0.005, 0.01] {
            for delay in [0.0, 1.0] {
                for kp in [1.0, 2.0] {
                    let preset = rig(settings, ts, delay).with_gains(kp, 0.0).unwrap();
                    let model = preset.model().unwrap();
                    let case = format!("{settings:?} Ts = {ts}, delay {delay}, kp = {kp}");
                    let d = decided(&model, 250.0);
                    let c = &d.classification;
                    assert_eq!(c.class, Class::LimitCycle, "{case}: {}", c.reason);
                    assert_eq!(d.decided_by, DecidedBy::Simulation, "{case}: {}", c.reason);
                    assert!(!c.extrapolated, "{case}");
                    let reference = decided(&model, 500.0).classification;
                    // A run settled by rule 1 moved by at most 1e-5 of its
                    // amplitude a period over two periods.
                    let noise = ClassifierOptions::default().noise_fraction;
                    let jitter = |c: &mrlc_core::Classification| {
                        c.amplitude_jitter_rad
                            .unwrap_or(2.0 * noise * c.amplitude_rad.unwrap())
                    };
                    let (a, a_ref) = (c.amplitude_rad.unwrap(), reference.amplitude_rad.unwrap());
                    assert!(
                        (a - a_ref).abs() <= jitter(c) + jitter(&reference) + 1e-9,
                        "{case}: {a} vs {a_ref}"
                    );
                    let (f, f_ref) = (c.frequency_hz.unwrap(), reference.frequency_hz.unwrap());
                    assert!((f / f_ref - 1.0).abs() < 1e-4, "{case}: {f} vs {f_ref} Hz");
                    if let Some(j) = c.amplitude_jitter_rad {
                        let s = model.clock().sampled().unwrap();
                        let clock = Sampling {
                            sample_period_s: s.sample_period_s,
                            quantum_rad: s.quantum_rad,
                        };
                        let omega = 2.0 * std::f64::consts::PI * f;
                        assert!(j <= clock.jitter_bound_rad(a, omega), "{case}: {j}");
                        assert!(c.reason.starts_with("settled on the clock"), "{case}");
                    }
                }
            }
        }
    }
}

/// The clock's test does not take a slow growth for a settled cycle: at
/// 0.3 % below the sampled loop's exact kd_min the motion grows by 0.05–0.07 %
/// a period from θ = 0.5 rad, and stays open (undetermined, or an
/// extrapolated cycle the run does not decide), as it was.
#[test]
fn a_slowly_growing_sampled_run_is_not_settled_on_the_clock() {
    for ts in [0.005, 0.01] {
        for delay in [0.0, 1.0] {
            let preset = rig(&[], ts, delay).with_gains(0.5, 0.0).unwrap();
            let boundary = kd_min(&preset.model().unwrap(), Method::Exact(Damping::Fluid)).unwrap();
            let kd = 0.997 * boundary;
            let model = preset.with_gains(0.5, kd).unwrap().model().unwrap();
            for end_s in [100.0, 300.0] {
                let d = decided(&model, end_s);
                let c = &d.classification;
                let case = format!("Ts = {ts}, delay {delay}, {end_s} s");
                assert_eq!(d.decided_by, DecidedBy::Undecided, "{case}: {}", c.reason);
                assert_eq!(c.amplitude_jitter_rad, None, "{case}");
                assert!(c.growth_per_period.unwrap() > 1.0004, "{case}: {c:?}");
            }
        }
    }
}
