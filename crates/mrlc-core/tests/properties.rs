//! Properties of the parsers and of the preset and measurement entry points
//! that take outside input: whatever the text or number, they answer with a
//! value or an error, never a panic (the fuzz targets of `fuzz/` push the
//! same entry points much further; `docs/fuzzing.md`).
//!
//! Every property runs a fixed number of cases from a fixed seed, so a run
//! is reproducible and the file takes well under a second in release.

use mrlc_core::measure::{measure_cycle, CycleOptions};
use mrlc_core::preset::{Key, Setting, SettingValue, ValueKind, KEYS, PAPER_TOML};
use mrlc_core::sweep::{Axis, PointClass, Shard};
use mrlc_core::Preset;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngSeed};

fn config(cases: u32) -> Config {
    Config {
        cases,
        rng_seed: RngSeed::Fixed(0x6d72_6c63),
        failure_persistence: None,
        ..Config::default()
    }
}

/// Every name a user can give a key, plus near misses.
fn key_name() -> impl Strategy<Value = String> {
    let names: Vec<String> = Key::all()
        .iter()
        .flat_map(|k| [k.name().to_string(), k.path().to_string()])
        .collect();
    prop_oneof![
        prop::sample::select(names.clone()),
        prop::sample::select(names.clone()).prop_map(|n| format!(" {n} ")),
        (prop::sample::select(names), "[a-z._ ]{0,3}").prop_map(|(n, s)| format!("{n}{s}")),
        "[a-z_.]{0,30}",
        any::<String>(),
    ]
}

/// Text that may or may not be a number.
fn number_text() -> impl Strategy<Value = String> {
    prop_oneof![
        any::<f64>().prop_map(|v| v.to_string()),
        any::<i64>().prop_map(|v| v.to_string()),
        any::<u64>().prop_map(|v| v.to_string()),
        prop::sample::select(vec![
            "NaN",
            "nan",
            "inf",
            "-inf",
            "+infinity",
            "1e400",
            "-0",
            "0x10",
            "1_000",
            "",
            " ",
            "1.",
            ".5",
            "1e",
            "--1",
            "٣",
        ])
        .prop_map(str::to_string),
        "[-+0-9.eE ]{0,12}",
        any::<String>(),
    ]
}

/// Any f64, with the awkward ones (NaN, ±inf, huge, tiny, ±0) often.
fn awkward_f64() -> impl Strategy<Value = f64> {
    prop_oneof![
        any::<f64>(),
        prop::sample::select(vec![
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MAX,
            f64::MIN,
            f64::MIN_POSITIVE,
            5e-324,
            1e300,
            -1e300,
            1e15,
            0.0,
            -0.0,
            1.0,
            2.0,
            -1.0,
        ]),
        -10.0..10.0f64,
        0.0..1.0f64,
        (1u32..64).prop_map(f64::from),
    ]
}

/// The paper preset, and one that holds every optional value.
fn base_preset() -> impl Strategy<Value = Preset> {
    let full = Preset::paper()
        .with_settings(&[
            "fluid.yield_stress.law=tanh".parse().unwrap(),
            "fluid.yield_stress.saturation_pa=40000".parse().unwrap(),
            "controller.current_limit_a=2".parse().unwrap(),
        ])
        .unwrap();
    prop::sample::select(vec![Preset::paper(), full])
}

/// The paper preset's TOML, cut, spliced or with a value replaced.
fn mangled_paper() -> impl Strategy<Value = String> {
    let lines = || {
        PAPER_TOML
            .lines()
            .map(str::to_string)
            .collect::<Vec<String>>()
    };
    let n = lines().len();
    prop_oneof![
        // One line replaced by arbitrary text.
        (0..n, any::<String>()).prop_map(move |(i, s)| {
            let mut l = lines();
            l[i] = s;
            l.join("\n")
        }),
        // One value replaced by arbitrary number-like text.
        (0..n, number_text()).prop_map(move |(i, v)| {
            let mut l = lines();
            if let Some((k, _)) = l[i].split_once('=') {
                l[i] = format!("{k}= {v}");
            }
            l.join("\n")
        }),
        // Cut anywhere.
        (0..PAPER_TOML.len()).prop_map(|cut| {
            let cut = (0..=cut)
                .rev()
                .find(|&c| PAPER_TOML.is_char_boundary(c))
                .unwrap();
            PAPER_TOML[..cut].to_string()
        }),
        // A line dropped or doubled.
        (0..n, any::<bool>()).prop_map(move |(i, twice)| {
            let mut l = lines();
            if twice {
                l.insert(i, l[i].clone());
            } else {
                l.remove(i);
            }
            l.join("\n")
        }),
    ]
}

proptest! {
    #![proptest_config(config(256))]

    #[test]
    fn preset_from_arbitrary_text_never_panics(text in any::<String>()) {
        let _ = Preset::from_toml_str(&text);
    }

    #[test]
    fn preset_from_mangled_paper_never_panics_and_round_trips(text in mangled_paper()) {
        if let Ok(preset) = Preset::from_toml_str(&text) {
            prop_assert_eq!(Preset::from_toml_str(&preset.to_toml_string()), Ok(preset.clone()));
            prop_assert!(preset.model().is_ok());
        }
    }

    #[test]
    fn key_parse_never_panics(name in key_name()) {
        if let Ok(key) = name.parse::<Key>() {
            // Every name a key parses from prints to one that parses back.
            prop_assert_eq!(key.name().parse::<Key>(), Ok(key.clone()));
            prop_assert_eq!(key.path().parse::<Key>(), Ok(key));
        }
    }

    #[test]
    fn setting_parse_never_panics(
        name in key_name(),
        sep in prop::sample::select(vec!["=", " = ", "==", ":", ""]),
        value in number_text(),
    ) {
        let text = format!("{name}{sep}{value}");
        if let Ok(setting) = text.parse::<Setting>() {
            let again: Setting = setting.to_string().parse().expect("a setting prints parseably");
            prop_assert_eq!(&again.key, &setting.key);
            match (&again.value, &setting.value) {
                (SettingValue::Number(a), SettingValue::Number(b)) => {
                    prop_assert!(a == b || (a.is_nan() && b.is_nan()), "{} vs {}", a, b);
                }
                (a, b) => prop_assert_eq!(a, b),
            }
            let _ = Preset::paper().with_settings(&[setting]);
        }
    }

    #[test]
    fn axis_parse_never_panics(
        name in key_name(),
        start in number_text(),
        stop in number_text(),
        count in prop_oneof![number_text(), (0usize..10_000).prop_map(|c| c.to_string())],
        whole in any::<String>(),
    ) {
        let _ = Axis::parse(&whole);
        let spec = format!("{name}={start}:{stop}:{count}");
        if let Ok(axis) = Axis::parse(&spec) {
            prop_assert!(axis.count >= 1);
            prop_assert!(axis.start.is_finite() && axis.stop.is_finite());
            prop_assert_eq!(Axis::parse(&axis.spec()), Ok(axis.clone()));
            let _ = axis.step();
            let _ = axis.value(axis.count - 1);
        }
    }

    #[test]
    fn shard_and_class_parse_never_panic(
        k in number_text(),
        n in number_text(),
        whole in any::<String>(),
    ) {
        let _ = Shard::parse(&whole);
        let _ = PointClass::parse(&whole);
        if let Ok(shard) = Shard::parse(&format!("{k}/{n}")) {
            prop_assert!(shard.index < shard.count);
            prop_assert_eq!(Shard::parse(&shard.to_string()), Ok(shard));
            prop_assert!(shard.contains(shard.index));
        }
    }

    #[test]
    fn with_any_value_errors_or_round_trips(
        base in base_preset(),
        key in prop::sample::select(Key::all()),
        value in awkward_f64(),
    ) {
        // The error type is `PresetError` by signature; what matters is that
        // whatever `with` accepts is a preset the TOML reads back unchanged.
        if let Ok(preset) = base.with(&key, value) {
            prop_assert!(preset.validate().is_ok());
            let text = preset.to_toml_string();
            prop_assert_eq!(Preset::from_toml_str(&text), Ok(preset.clone()), "{}", text);
            let exact = match &key {
                Key::Kp | Key::Kd => true,
                Key::Value(info) => info.kind == ValueKind::Real,
                Key::Tied(_) => false,
            };
            if exact {
                prop_assert_eq!(key.get(&preset), Ok(value));
            }
        }
    }

    #[test]
    fn with_every_table_key_accepts_its_own_value(
        base in base_preset(),
        info in prop::sample::select(KEYS.to_vec()),
    ) {
        let key = Key::Value(KEYS.iter().find(|k| k.key == info.key).unwrap());
        // Writing back the value a preset holds changes nothing.
        if let Ok(value) = key.get(&base) {
            prop_assert_eq!(base.with(&key, value), Ok(base.clone()));
        }
    }
}

/// Finite samples: arbitrary, or increasing times with an oscillation, noise
/// and steps, to reach past the input checks into the estimator.
fn samples() -> impl Strategy<Value = (Vec<f64>, Vec<f64>)> {
    let finite = prop::num::f64::NORMAL | prop::num::f64::ZERO | prop::num::f64::SUBNORMAL;
    let arbitrary = (0usize..200, any::<bool>()).prop_flat_map(move |(n, sort)| {
        (
            prop::collection::vec(finite, n),
            prop::collection::vec(finite, n),
        )
            .prop_map(move |(mut time, mut position)| {
                if sort {
                    // Strictly increasing times, arbitrary positions.
                    time.sort_by(f64::total_cmp);
                    time.dedup();
                    position.truncate(time.len());
                }
                (time, position)
            })
    });
    let oscillating = (
        16usize..400,
        prop_oneof![Just(0.01), 1e-6..1.0f64],
        prop_oneof![Just(0.0), -1.0..1.0f64],
        prop_oneof![Just(0.3), 1e-9..10.0f64, Just(0.0)],
        prop_oneof![Just(0.5), 0.001..20.0f64],
        prop_oneof![Just(0.0), 0.0..1.0f64],
        prop_oneof![Just(0.0), 0.0..1e-2f64],
        prop_oneof![Just(0.0), 1e-4..0.5f64],
        any::<u64>(),
    )
        .prop_map(
            |(n, dt, growth, amplitude, hz, jitter, noise, quantum, seed)| {
                // A tiny xorshift: reproducible noise without a dependency.
                let mut s = seed | 1;
                let mut rand = move || {
                    s ^= s << 13;
                    s ^= s >> 7;
                    s ^= s << 17;
                    (s >> 11) as f64 / (1u64 << 53) as f64 - 0.5
                };
                let mut t = 0.0;
                let mut time = Vec::with_capacity(n);
                let mut position = Vec::with_capacity(n);
                for _ in 0..n {
                    t += dt * (1.0 + jitter * rand()).max(1e-3);
                    let a = amplitude * (growth * t / 10.0).exp();
                    let mut x = a * (std::f64::consts::TAU * hz * t).sin() + noise * rand();
                    if quantum > 0.0 {
                        x = (x / quantum).round() * quantum;
                    }
                    time.push(t);
                    position.push(x);
                }
                (time, position)
            },
        );
    prop_oneof![arbitrary, oscillating]
}

fn options() -> impl Strategy<Value = CycleOptions> {
    (
        any::<bool>(),
        0.01..0.99f64,
        1e-4..0.5f64,
        2usize..6,
        prop::option::of(-1.0..5.0f64),
        0.01..0.25f64,
    )
        .prop_map(|(default, h, tol, min_cycles, skip, window)| {
            let mut o = CycleOptions::default();
            if !default {
                o.hysteresis_fraction = h;
                o.steady_tolerance = tol;
                o.steady_floor = tol / 10.0;
                o.min_cycles = min_cycles;
                o.skip_before_s = skip;
                o.peak_window_fraction = window;
            }
            o
        })
}

proptest! {
    #![proptest_config(config(256))]

    #[test]
    fn measure_cycle_never_panics((time, position) in samples(), options in options()) {
        if let Ok(m) = measure_cycle(&time, &position, &options) {
            prop_assert!(m.cycles_used >= options.min_cycles);
            prop_assert!(m.cycles_used <= m.cycles_detected);
            prop_assert_eq!(m.cycles.len(), m.cycles_detected);
        }
        // Unequal lengths are refused, never indexed past.
        if !time.is_empty() {
            prop_assert!(measure_cycle(&time[1..], &position, &options).is_err());
        }
    }
}
