//! The boundary value of any preset key at an operating point
//! (docs/analysis.md, "Solving for a value"): the value of one key of the
//! vocabulary ([`Key`]: `magnetic.time_constant_s`, `fluid.viscosity_pa_s`,
//! `link.link_inertia_kg_m2`, `kd`, ...) at which the linearised loop at the
//! preset's gains reaches its exact stability boundary, and which side of it
//! is free of cycles.
//!
//! The boundary is where the stability abscissa α changes sign: the largest
//! real part of the closed-loop poles (the roots of p(s) of model.md §8, or
//! ln ρ(M)/Ts for the sampled loop of §11). α is scanned over the key's
//! values (log-spaced over ±[`SolveOptions::decades`] about the current
//! value; whole numbers for a count), every sign change is bracketed and
//! refined, and the crossing nearest the current value is the answer.
//! [`confirm`] then simulates the full model on either side.
//!
//! ```
//! use mrlc_core::boundary::solve::{solve, SolveOptions, Side};
//! use mrlc_core::prelude::*;
//!
//! // The slowest magnetic circuit (τ_T, k_T held) that keeps kp = 0.5,
//! // kd = 0.03 free of cycles.
//! let preset = Preset::paper().with_gains(0.5, 0.03)?;
//! let s = solve(&preset, &"magnetic.time_constant_s".parse()?, &SolveOptions::default())?;
//! assert_eq!(s.safe_side, Side::Below);
//! assert!(s.current_is_safe && s.boundary_value > 0.13);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use crate::classify::Class;
use crate::decide::rolling_start_rad;
use crate::linear::feedback::LinearLoop;
use crate::linear::margins::MarginsError;
use crate::linear::plant::Damping;
use crate::numerics::roots::find_root;
use crate::preset::{Key, KeyInfo, Preset, PresetError, ValueKind};
use crate::sweep::{evaluate_preset, PointClass, PointOptions};
use serde::{Deserialize, Serialize};

/// How to solve.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct SolveOptions {
    /// The linear damping b_lin. Default: [`Damping::Fluid`].
    pub damping: Damping,
    /// Decades scanned below and above the current value (or `center`).
    /// Default 3.
    pub decades: f64,
    /// Scan points per decade. Default 24.
    pub points_per_decade: usize,
    /// Centre of the scan instead of the current value (a robust search
    /// passes the nominal boundary to scan a narrow band). Default `None`.
    pub center: Option<f64>,
    /// The largest whole number scanned for a count key. Default 128.
    pub max_count: u32,
}

impl Default for SolveOptions {
    fn default() -> Self {
        SolveOptions {
            damping: Damping::Fluid,
            decades: 3.0,
            points_per_decade: 24,
            center: None,
            max_count: 128,
        }
    }
}

/// Which side of a boundary value is free of cycles.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Side {
    /// Values below the boundary are stable.
    Below,
    /// Values above the boundary are stable.
    Above,
}

/// One boundary crossing of the scan.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Crossing {
    /// The key's value at the boundary, in the key's unit (for a count: the
    /// last stable whole number).
    pub value: f64,
    /// The side that is stable.
    pub safe_side: Side,
}

/// The solved boundary of one key.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Solved {
    /// The key solved for.
    pub key: String,
    /// Its unit.
    pub unit: String,
    /// The linear damping used.
    pub damping: Damping,
    /// The key's value in the preset.
    pub current_value: f64,
    /// The boundary nearest the current value, in the key's unit.
    pub boundary_value: f64,
    /// Which side of it is free of cycles.
    pub safe_side: Side,
    /// Whether the current value is on that side (the operating point is
    /// stable).
    pub current_is_safe: bool,
    /// Every crossing the scan found, ascending.
    pub crossings: Vec<Crossing>,
    /// The scanned range, in the key's unit.
    pub scan_low: f64,
    /// See `scan_low`.
    pub scan_high: f64,
    /// How it was found.
    pub method: String,
    /// The simulations on either side, when [`confirm`] was run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub confirmation: Option<Confirmation>,
}

/// Why a key cannot be solved for.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum SolveError {
    /// The preset refused the key or a value.
    #[error(transparent)]
    Preset(#[from] PresetError),
    /// The margins' analysis does not apply.
    #[error(transparent)]
    Margins(#[from] MarginsError),
    /// A word-valued key (the yield law's name).
    #[error("cannot solve for `{key}`: it is a word, not a number")]
    NotNumeric {
        /// The key.
        key: String,
    },
    /// The key does not enter the linearised loop (θ̇_m, the current limit,
    /// the encoder, the tanh law's saturation): no value of it moves the
    /// boundary.
    #[error("cannot solve for `{key}`: it does not enter the linearised loop (the exact boundary is the same for every value of it; it only shapes the cycle beyond the boundary)")]
    NotInLinearLoop {
        /// The key.
        key: String,
    },
    /// No boundary within the scanned range.
    #[error("no stability boundary for `{key}` between {low} and {high} {unit}: the operating point is {state} over the whole range")]
    NoBoundary {
        /// The key.
        key: String,
        /// Scan low end.
        low: f64,
        /// Scan high end.
        high: f64,
        /// Unit.
        unit: String,
        /// `stable` or `unstable`.
        state: String,
    },
}

/// The stability abscissa of `preset`'s linearised loop at its gains, 1/s:
/// < 0 stable, > 0 unstable.
pub fn stability_abscissa_per_s(preset: &Preset, damping: Damping) -> Result<f64, SolveError> {
    let model = preset.model()?;
    if !model.controller().has_position_feedback() {
        return Err(MarginsError::NoProportionalGain.into());
    }
    Ok(LinearLoop::new(&model, damping)
        .map_err(MarginsError::from)?
        .poles_per_s(1.0)
        .iter()
        .map(|p| p.re)
        .fold(f64::NEG_INFINITY, f64::max))
}

/// Solves for the boundary value of `key` at `preset`'s gains.
pub fn solve(preset: &Preset, key: &Key, options: &SolveOptions) -> Result<Solved, SolveError> {
    let is_count = match key {
        Key::Value(KeyInfo {
            kind: ValueKind::Text,
            ..
        }) => {
            return Err(SolveError::NotNumeric {
                key: key.name().into(),
            })
        }
        Key::Value(KeyInfo {
            kind: ValueKind::Count,
            ..
        }) => true,
        _ => false,
    };
    let current = key.get(preset)?;
    // The operating point itself must be analysable.
    stability_abscissa_per_s(preset, options.damping)?;
    let values = scan_values(current, is_count, options);
    let alpha = |v: f64| {
        preset
            .with(key, v)
            .ok()
            .and_then(|p| stability_abscissa_per_s(&p, options.damping).ok())
    };
    let scanned: Vec<(f64, f64)> = values
        .iter()
        .filter_map(|&v| alpha(v).map(|a| (v, a)))
        .collect();
    let (low, high) = (values[0], values[values.len() - 1]);
    if scanned.len() >= 2 {
        let first = scanned[0].1;
        if scanned
            .iter()
            .all(|&(_, a)| (a - first).abs() <= 1e-12 * first.abs().max(1e-300))
        {
            return Err(SolveError::NotInLinearLoop {
                key: key.name().into(),
            });
        }
    }
    let crossings = refine_crossings(&scanned, is_count, |v| alpha(v).unwrap_or(f64::NAN));
    let reference = options.center.unwrap_or(current);
    let nearest = crossings
        .iter()
        .min_by(|a, b| distance(a.value, reference).total_cmp(&distance(b.value, reference)));
    let Some(&nearest) = nearest else {
        let stable = scanned.first().is_some_and(|&(_, a)| a < 0.0);
        return Err(SolveError::NoBoundary {
            key: key.name().into(),
            low,
            high,
            unit: key.unit().into(),
            state: if stable { "stable" } else { "unstable" }.into(),
        });
    };
    let current_is_safe = stability_abscissa_per_s(preset, options.damping)? < 0.0;
    Ok(Solved {
        key: key.name().into(),
        unit: key.unit().into(),
        damping: options.damping,
        current_value: current,
        boundary_value: nearest.value,
        safe_side: nearest.safe_side,
        current_is_safe,
        crossings,
        scan_low: low,
        scan_high: high,
        method: if is_count {
            "exact: the sign of the stability abscissa at every whole number of the scan"
        } else {
            "exact: the stability abscissa of the linearised loop (largest real part of its poles) scanned and its sign change refined"
        }
        .into(),
        confirmation: None,
    })
}

/// How far apart two values are: in decades, or absolutely when one is 0.
fn distance(value: f64, reference: f64) -> f64 {
    if value > 0.0 && reference > 0.0 {
        (value / reference).ln().abs()
    } else {
        (value - reference).abs() + 1e6
    }
}

/// The values scanned: whole numbers 1..=max for a count, otherwise
/// log-spaced about the centre (from 10⁻⁶ to 10³ when it is 0, with 0 first).
fn scan_values(current: f64, is_count: bool, options: &SolveOptions) -> Vec<f64> {
    if is_count {
        return (1..=options.max_count.max(2)).map(f64::from).collect();
    }
    let center = options.center.unwrap_or(current);
    let (lo, hi, zero) = if center > 0.0 && center.is_finite() {
        let f = 10f64.powf(options.decades);
        (center / f, center * f, false)
    } else {
        (1e-6, 1e3, true)
    };
    let n = ((hi / lo).log10() * options.points_per_decade.max(2) as f64).ceil() as usize;
    let mut values: Vec<f64> = (0..=n)
        .map(|i| lo * (hi / lo).powf(i as f64 / n as f64))
        .collect();
    if zero {
        values.insert(0, 0.0);
    }
    values
}

/// The sign changes of α over the scan, refined (reals) or taken at the
/// last stable whole number (counts).
fn refine_crossings(
    scanned: &[(f64, f64)],
    is_count: bool,
    alpha: impl Fn(f64) -> f64,
) -> Vec<Crossing> {
    let mut out = Vec::new();
    for w in scanned.windows(2) {
        let ((va, aa), (vb, ab)) = (w[0], w[1]);
        if (aa < 0.0) == (ab < 0.0) {
            continue;
        }
        let safe_side = if aa < 0.0 { Side::Below } else { Side::Above };
        let value = if is_count {
            if aa < 0.0 {
                va
            } else {
                vb
            }
        } else {
            find_root(&alpha, va, vb, aa, ab, 1e-12 * vb.abs().max(1e-300)).value
        };
        out.push(Crossing { value, safe_side });
    }
    out
}

/// One simulation of the confirmation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ConfirmationProbe {
    /// The key's value simulated.
    pub value: f64,
    /// The decided class (`converged`, `limit_cycle`, ...).
    pub class: String,
    /// How it was decided.
    pub decided_by: String,
    /// The cycle's amplitude, rad, if one was found.
    pub amplitude_rad: Option<f64>,
}

/// The boundary checked by simulating the full model on either side.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Confirmation {
    /// The relative distance of the probes from the boundary.
    pub distance_relative: f64,
    /// The run on the safe side (should settle).
    pub safe_probe: ConfirmationProbe,
    /// The run on the other side (should oscillate).
    pub cycle_probe: ConfirmationProbe,
    /// Both runs agree with the exact boundary.
    pub confirmed: bool,
    /// One sentence saying what the runs showed.
    pub note: String,
}

/// Simulates `preset` with `key` at `distance_relative` either side of the
/// solved boundary (the adjacent whole numbers for a count), each from a
/// deflection at which the clutch rolls off on the first swing
/// ([`rolling_start_rad`]), and says whether the runs agree.
pub fn confirm(
    preset: &Preset,
    key: &Key,
    solved: &Solved,
    distance_relative: f64,
    options: &PointOptions,
) -> Confirmation {
    let v = solved.boundary_value;
    let is_count = matches!(
        key,
        Key::Value(KeyInfo {
            kind: ValueKind::Count,
            ..
        })
    );
    let (below, above) = if is_count {
        match solved.safe_side {
            Side::Below => (v, v + 1.0),
            Side::Above => (v - 1.0, v),
        }
    } else {
        (v * (1.0 - distance_relative), v * (1.0 + distance_relative))
    };
    let (safe, cycle) = match solved.safe_side {
        Side::Below => (below, above),
        Side::Above => (above, below),
    };
    let (safe_probe, cycle_probe) = rayon::join(
        || probe(preset, key, safe, options),
        || probe(preset, key, cycle, options),
    );
    let settles = safe_probe.class == Class::Converged.as_str();
    let oscillates = cycle_probe.class == Class::LimitCycle.as_str()
        || cycle_probe.class == Class::Diverged.as_str();
    let note = match (settles, oscillates) {
        (true, true) => "the full model settles on the safe side and oscillates on the other, as the exact boundary says".to_string(),
        (false, _) => format!(
            "the full model does not settle on the exact safe side ({}): a cycle coexists with the stable origin there (a fold of the cycle branch), or the run could not decide; the cycle-free value lies further inside",
            safe_probe.class
        ),
        (true, false) => format!(
            "the full model settles on both sides ({} beyond the boundary): the linear instability there is too slow to show in the run",
            cycle_probe.class
        ),
    };
    Confirmation {
        distance_relative,
        safe_probe,
        cycle_probe,
        confirmed: settles && oscillates,
        note,
    }
}

fn probe(preset: &Preset, key: &Key, value: f64, options: &PointOptions) -> ConfirmationProbe {
    let refused = |reason: String| ConfirmationProbe {
        value,
        class: PointClass::Failed.as_str().into(),
        decided_by: reason,
        amplitude_rad: None,
    };
    let Ok(p) = preset.with(key, value) else {
        return refused("the preset refuses this value".into());
    };
    let Ok(model) = p.model() else {
        return refused("the preset refuses this value".into());
    };
    let mut options = options.clone();
    options.scenario.initial_state[0] = rolling_start_rad(&model);
    let r = evaluate_preset(&p, &options);
    ConfirmationProbe {
        value,
        class: r.class.as_str().into(),
        decided_by: r.decided_by.as_str().into(),
        amplitude_rad: r.amplitude_rad,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linear::conditions::hurwitz_kd_min;
    use crate::linear::LinearModel;
    use approx::assert_relative_eq;

    fn paper(kp: f64, kd: f64) -> Preset {
        Preset::paper().with_gains(kp, kd).unwrap()
    }

    #[test]
    fn solving_for_kd_gives_the_exact_kd_min() {
        // Reference: the Routh–Hurwitz kd_min of model.md §8, to 1e-9.
        let preset = paper(0.5, 0.03);
        let s = solve(&preset, &Key::Kd, &SolveOptions::default()).unwrap();
        let lin = LinearModel::new(&preset.model().unwrap(), Damping::Fluid).unwrap();
        assert_relative_eq!(
            s.boundary_value,
            hurwitz_kd_min(&lin, 0.5),
            max_relative = 1e-9
        );
        assert_eq!(s.safe_side, Side::Above);
        assert!(s.current_is_safe);
    }

    #[test]
    fn the_slowest_magnetic_circuit_matches_the_closed_form() {
        // Routh with k_T held is linear in τ_T:
        // τ_max = J(b + k_T kd)/(J k_T kp − b(b + k_T kd)).
        let preset = paper(0.5, 0.03);
        let key: Key = "magnetic.time_constant_s".parse().unwrap();
        let s = solve(&preset, &key, &SolveOptions::default()).unwrap();
        let l = LinearModel::new(&preset.model().unwrap(), Damping::Fluid).unwrap();
        let (j, kt, b) = (l.inertia_kg_m2, l.k_t_n_m_per_a, l.b_lin_n_m_s);
        let tau_max = j * (b + kt * 0.03) / (j * kt * 0.5 - b * (b + kt * 0.03));
        assert_relative_eq!(s.boundary_value, tau_max, max_relative = 1e-9);
        assert_eq!(s.safe_side, Side::Below);
    }

    #[test]
    fn keys_outside_the_linear_loop_and_words_are_refused_by_name() {
        let preset = paper(0.5, 0.03);
        let e = solve(
            &preset,
            &"motor.speed_rad_s".parse().unwrap(),
            &SolveOptions::default(),
        );
        assert!(
            matches!(e, Err(SolveError::NotInLinearLoop { .. })),
            "{e:?}"
        );
        let e = solve(
            &preset,
            &"fluid.yield_stress.law".parse().unwrap(),
            &SolveOptions::default(),
        );
        assert!(matches!(e, Err(SolveError::NotNumeric { .. })), "{e:?}");
    }

    #[test]
    fn a_count_is_solved_over_whole_numbers() {
        // More disks: more k_T (∝ N) and more fluid damping; the boundary is
        // the last stable whole number, and the next one is unstable.
        let preset = paper(0.5, 0.02);
        let key: Key = "clutch.output_disks".parse().unwrap();
        let s = solve(&preset, &key, &SolveOptions::default()).unwrap();
        let v = s.boundary_value;
        assert_eq!(v.fract(), 0.0);
        let other = match s.safe_side {
            Side::Below => v + 1.0,
            Side::Above => v - 1.0,
        };
        let stable = |n: f64| {
            stability_abscissa_per_s(&preset.with(&key, n).unwrap(), Damping::Fluid).unwrap() < 0.0
        };
        assert!(stable(v) && !stable(other));
    }
}
