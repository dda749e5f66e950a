//! The describing-function picture (docs/analysis.md, "Nyquist and
//! −1/N(A)"): the Nyquist curve of the linear part seen by the roll-off and
//! the −1/N(A) locus of the roll-off, whose intersections are the predicted
//! limit cycles — python-control's `describing_function_plot`, for this
//! loop's velocity-dependent nonlinearity.
//!
//! The roll-off is a damping torque φ(θ̇) = −ψ(θ̇) on the link (E5); with
//! its describing function N(A) = b(A) − b_lin ≥ 0 (an added damping,
//! N·m·s) the loop is
//!
//! ```text
//! θ̇ = −H(s)·φ(θ̇),   H(s) = s / (s·(J s + b_lin) + k_T·C(s)/(τ_T s + 1))
//! ```
//!
//! (H: link velocity per roll-off torque, rad/(N·m·s); C(s) = kp + kd·s, or
//! the sampled controller's fundamental C(jω) of
//! [`super::cycle_balance::ControllerGain`]), and a cycle of velocity
//! amplitude A at ω needs 1 + N(A)·H(jω) = 0: H(jω) = −1/N(A).
//!
//! N here is real (the clutch law with its field frozen at the cycle's peak
//! velocity, [`RollOffModel::ClutchLaw`], or the paper's dead zone): the
//! locus lies on the negative real axis and meets H where H is real and
//! negative, at the phase crossovers ω_k. The field — and so the locus —
//! depends on the cycle's frequency: each intersection is solved with the
//! field of a cycle at its own ω_k, and the locus drawn is the one at the
//! first crossover. An intersection is a stable cycle (Loeb) when the
//! linear loop with damping b_lin + N(A) is unstable just below A and
//! stable just above.
//!
//! ```
//! use mrlc_core::prediction::nyquist::{nyquist, NyquistOptions};
//! use mrlc_core::prelude::*;
//!
//! let model = Preset::paper().model()?.with_gains(0.5, 0.0)?;
//! let d = nyquist(&model, &NyquistOptions::default())?;
//! let cycle = &d.intersections[0];
//! // The frozen-field harmonic balance's cycle (docs/validation.md: 0.197 Hz simulated).
//! assert!(cycle.stable && (cycle.frequency_hz / 0.197 - 1.0).abs() < 0.05);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use super::describing::{DescribingOptions, DescribingRules};
use super::options::RollOffModel;
use super::roll_off::{LoadedRest, RollOff};
use crate::linear::feedback::LinearLoop;
use crate::linear::plant::{Damping, LinearModelError};
use crate::model::Model;
use crate::numerics::roots::find_root;
use nalgebra::Complex;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// What to draw.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct NyquistOptions {
    /// The linear damping b_lin. Default: [`Damping::Fluid`].
    pub damping: Damping,
    /// The roll-off's describing function: [`RollOffModel::ClutchLaw`]
    /// (default) or [`RollOffModel::PaperDeadZone`] (the along-cycle model is
    /// complex and frequency-dependent, so it has no single locus; it is
    /// drawn as the clutch law).
    pub roll_off: RollOffModel,
    /// Points of the Nyquist curve. Default 600.
    pub loop_points: usize,
    /// Points of the −1/N(A) locus. Default 200.
    pub locus_points: usize,
}

impl Default for NyquistOptions {
    fn default() -> Self {
        NyquistOptions {
            damping: Damping::Fluid,
            roll_off: RollOffModel::ClutchLaw,
            loop_points: 600,
            locus_points: 200,
        }
    }
}

/// A point of the Nyquist curve H(jω).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LoopPoint {
    /// ω, rad/s.
    pub frequency_rad_s: f64,
    /// Re H, rad/(N·m·s).
    pub real_rad_per_n_m_s: f64,
    /// Im H, rad/(N·m·s).
    pub imag_rad_per_n_m_s: f64,
}

/// A point of the −1/N(A) locus.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct LocusPoint {
    /// Velocity amplitude A, rad/s.
    pub velocity_amplitude_rad_s: f64,
    /// N(A): the roll-off's added damping, N·m·s.
    pub describing_damping_n_m_s: f64,
    /// Re(−1/N), rad/(N·m·s).
    pub real_rad_per_n_m_s: f64,
    /// Im(−1/N) (0: N is real), rad/(N·m·s).
    pub imag_rad_per_n_m_s: f64,
}

/// An intersection of H(jω) with −1/N(A): a predicted limit cycle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Intersection {
    /// Velocity amplitude A, rad/s.
    pub velocity_amplitude_rad_s: f64,
    /// Position amplitude A/ω, rad.
    pub position_amplitude_rad: f64,
    /// ω, rad/s.
    pub frequency_rad_s: f64,
    /// ω/2π, Hz.
    pub frequency_hz: f64,
    /// The point, rad/(N·m·s) (on the negative real axis).
    pub real_rad_per_n_m_s: f64,
    /// N(A) there, N·m·s.
    pub describing_damping_n_m_s: f64,
    /// Loeb: the cycle attracts (the loop is unstable just inside it, stable just outside).
    pub stable: bool,
}

/// The whole picture.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NyquistDiagram {
    /// kp, A/rad.
    pub kp_a_per_rad: f64,
    /// kd, A·s/rad.
    pub kd_a_s_per_rad: f64,
    /// The linear damping.
    pub damping: Damping,
    /// The roll-off model of the locus.
    pub roll_off_model: RollOffModel,
    /// H(jω), ω ascending.
    pub loop_points: Vec<LoopPoint>,
    /// The locus, A ascending (where N(A) > 0).
    pub locus: Vec<LocusPoint>,
    /// The frequency whose cycle's field the locus is drawn with, Hz.
    pub locus_frequency_hz: Option<f64>,
    /// Every intersection, A ascending within each crossover.
    pub intersections: Vec<Intersection>,
}

/// Why there is no diagram.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum NyquistError {
    /// The linear model does not apply.
    #[error(transparent)]
    Linear(#[from] LinearModelError),
    /// The loop rests under a load (model.md §13).
    #[error(transparent)]
    Loaded(#[from] LoadedRest),
}

/// The loop seen by the roll-off.
struct RollOffLoop<'a> {
    model: &'a Model,
    linear: LinearLoop,
    rules: DescribingRules,
    kind: RollOffModel,
}

impl RollOffLoop<'_> {
    /// H(jω), rad/(N·m·s).
    fn h(&self, omega: f64) -> Complex<f64> {
        let l = self.linear.plant();
        let s = Complex::new(0.0, omega);
        let c = self.linear.controller_at(omega);
        s / (s * (s * l.inertia_kg_m2 + l.b_lin_n_m_s)
            + c * l.k_t_n_m_per_a / (s * l.tau_t_s + 1.0))
    }

    /// N(A) ≥ 0 on a cycle at ω, N·m·s: −(the roll-off's describing function).
    fn describing(&self, amplitude: f64, omega: f64) -> f64 {
        let r = RollOff::on_cycle(self.model, &self.linear, amplitude, omega);
        -self.kind.frozen(&self.rules).describe(&r, amplitude).gain
    }

    /// Whether the quasi-linear loop with damping b_lin + n is stable.
    fn stable_with(&self, n: f64) -> bool {
        let b = self.linear.plant().b_lin_n_m_s + n;
        self.linear.with_damping(b).stable()
    }
}

/// The Nyquist curve, the −1/N(A) locus and their intersections for `model`
/// at its gains (see the module docs).
pub fn nyquist(model: &Model, options: &NyquistOptions) -> Result<NyquistDiagram, NyquistError> {
    let linear = LinearLoop::new(model, options.damping)?;
    LoadedRest::refuse(&linear)?;
    let kind = match options.roll_off {
        RollOffModel::PaperDeadZone => RollOffModel::PaperDeadZone,
        _ => RollOffModel::ClutchLaw,
    };
    let system = RollOffLoop {
        model,
        linear,
        rules: DescribingRules::new(&DescribingOptions::default()),
        kind,
    };
    let frequencies = frequencies_rad_s(&system, options.loop_points.clamp(16, 100_000));
    // A lightly damped loop sweeps its whole circle in a narrow band of ω:
    // refine where neighbouring points are far apart on the plane.
    let drawn = refine(&frequencies, |w| system.h(w), |h| *h, 8 * frequencies.len());
    let loop_points: Vec<LoopPoint> = drawn
        .iter()
        .map(|&(w, h)| LoopPoint {
            frequency_rad_s: w,
            real_rad_per_n_m_s: h.re,
            imag_rad_per_n_m_s: h.im,
        })
        .collect();
    let crossovers = phase_crossovers(&system, &frequencies);
    let speed = model.actuator().link_speed_limit_rad_s();
    let amplitudes: Vec<f64> = (0..options.locus_points.clamp(16, 100_000))
        .map(|i| speed * (0.02 + 3.98 * i as f64 / (options.locus_points.max(16) - 1) as f64))
        .collect();
    let locus = crossovers.first().map_or_else(Vec::new, |&w| {
        let on_plane = |&n: &f64| Complex::new(if n > 0.0 { -1.0 / n } else { f64::NAN }, 0.0);
        let describing = |a: f64| system.describing(a, w);
        refine(&amplitudes, describing, on_plane, 8 * amplitudes.len())
            .into_iter()
            .filter(|&(_, n)| n > 0.0)
            .map(|(a, n)| LocusPoint {
                velocity_amplitude_rad_s: a,
                describing_damping_n_m_s: n,
                real_rad_per_n_m_s: -1.0 / n,
                imag_rad_per_n_m_s: 0.0,
            })
            .collect()
    });
    let intersections = crossovers
        .iter()
        .flat_map(|&w| intersections_at(&system, w, &amplitudes))
        .collect();
    Ok(NyquistDiagram {
        kp_a_per_rad: model.kp_a_per_rad(),
        kd_a_s_per_rad: model.kd_a_s_per_rad(),
        damping: options.damping,
        roll_off_model: kind,
        loop_points,
        locus,
        locus_frequency_hz: crossovers.first().map(|w| w / (2.0 * PI)),
        intersections,
    })
}

/// `xs` with midpoints inserted (in order) wherever the images of two
/// neighbours on the plane (`plane` of their values under `f`) are more
/// than 1 % of the finite images' extent apart, until none is or
/// `max_points` are reached; each x with its value, so that nothing drawn
/// is evaluated twice. Non-finite images next to finite ones are refined
/// too (the locus runs off to −∞).
fn refine<T: Copy>(
    xs: &[f64],
    f: impl Fn(f64) -> T,
    plane: impl Fn(&T) -> Complex<f64>,
    max_points: usize,
) -> Vec<(f64, T)> {
    let image = |x: f64| {
        let value = f(x);
        (x, value, plane(&value))
    };
    let mut points: Vec<(f64, T, Complex<f64>)> = xs.iter().map(|&x| image(x)).collect();
    let finite = |z: &Complex<f64>| z.re.is_finite() && z.im.is_finite();
    let extent = points
        .iter()
        .filter(|p| finite(&p.2))
        .map(|p| p.2.norm())
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);
    for _ in 0..12 {
        let mut out = Vec::with_capacity(2 * points.len());
        let mut added = false;
        for pair in points.windows(2) {
            out.push(pair[0]);
            let (a, b) = (pair[0], pair[1]);
            let far = match (finite(&a.2), finite(&b.2)) {
                (true, true) => (a.2 - b.2).norm() > 0.01 * extent,
                (false, false) => false,
                _ => true,
            };
            if far && out.len() + points.len() < max_points && (b.0 - a.0).abs() > 1e-12 * b.0.abs()
            {
                out.push(image(0.5 * (a.0 + b.0)));
                added = true;
            }
        }
        out.extend(points.last().copied());
        points = out;
        if !added {
            break;
        }
    }
    points.into_iter().map(|(x, value, _)| (x, value)).collect()
}

/// Log-spaced ω over four decades either side of the loop's natural
/// frequency (below the Nyquist frequency when sampled), rad/s.
fn frequencies_rad_s(system: &RollOffLoop, n: usize) -> Vec<f64> {
    let l = system.linear.plant();
    let kp = system.linear.kp_a_per_rad();
    let natural = (l.k_t_n_m_per_a * kp.max(1e-12) / l.inertia_kg_m2).sqrt();
    let lo = natural * 1e-3;
    let mut hi = natural * 1e3;
    if let Some(nyquist) = system.linear.nyquist_rad_s() {
        hi = hi.min(nyquist * (1.0 - 1e-9));
    }
    (0..n)
        .map(|i| lo * (hi / lo).powf(i as f64 / (n - 1) as f64))
        .collect()
}

/// The ω where Im H changes sign with Re H < 0, refined, rad/s.
fn phase_crossovers(system: &RollOffLoop, frequencies: &[f64]) -> Vec<f64> {
    let im = |w: f64| system.h(w).im;
    frequencies
        .windows(2)
        .filter_map(|w| {
            let (fa, fb) = (im(w[0]), im(w[1]));
            ((fa > 0.0) != (fb > 0.0))
                .then(|| find_root(im, w[0], w[1], fa, fb, 1e-13 * w[1]).value)
        })
        .filter(|&w| system.h(w).re < 0.0)
        .collect()
}

/// The amplitudes where N(A) = −1/Re H(jω) at one crossover.
fn intersections_at(system: &RollOffLoop, omega: f64, amplitudes: &[f64]) -> Vec<Intersection> {
    let h = system.h(omega).re;
    let target = -1.0 / h;
    let excess = |a: f64| system.describing(a, omega) - target;
    let values: Vec<f64> = amplitudes.iter().map(|&a| excess(a)).collect();
    let mut out = Vec::new();
    for k in 1..amplitudes.len() {
        let (fa, fb) = (values[k - 1], values[k]);
        if (fa > 0.0) == (fb > 0.0) {
            continue;
        }
        let a = find_root(excess, amplitudes[k - 1], amplitudes[k], fa, fb, 1e-10).value;
        let da = 1e-4 * a;
        let stable = !system.stable_with(system.describing(a - da, omega))
            && system.stable_with(system.describing(a + da, omega));
        out.push(Intersection {
            velocity_amplitude_rad_s: a,
            position_amplitude_rad: a / omega,
            frequency_rad_s: omega,
            frequency_hz: omega / (2.0 * PI),
            real_rad_per_n_m_s: h,
            describing_damping_n_m_s: target,
            stable,
        });
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::prediction::harmonic_balance::predict;
    use crate::prediction::options::PredictionOptions;
    use approx::assert_relative_eq;

    use crate::test_models::paper as model;

    #[test]
    fn the_intersection_is_the_frozen_field_harmonic_balance() {
        // Independent path: predict() with the frozen-field clutch law solves
        // B(A) = B* from the characteristic polynomial; here N(A) = −1/H(jω).
        for (kp, kd) in [(0.5, 0.0), (1.0, 0.01)] {
            let m = model(kp, kd);
            let d = nyquist(&m, &NyquistOptions::default()).unwrap();
            let o = PredictionOptions {
                roll_off: RollOffModel::ClutchLaw,
                ..PredictionOptions::default()
            };
            let p = predict(&m, &o).unwrap();
            let i = d
                .intersections
                .iter()
                .find(|i| i.stable)
                .expect("a stable cycle");
            assert_relative_eq!(
                i.frequency_rad_s,
                p.frequency_rad_s.unwrap(),
                max_relative = 1e-9
            );
            assert_relative_eq!(
                i.velocity_amplitude_rad_s,
                p.velocity_amplitude_rad_s.unwrap(),
                max_relative = 1e-6
            );
            assert_relative_eq!(
                i.describing_damping_n_m_s + p.b_lin_n_m_s,
                p.critical_damping_n_m_s.unwrap(),
                max_relative = 1e-9
            );
        }
    }

    #[test]
    fn a_stable_loop_has_no_intersection() {
        let d = nyquist(&model(0.5, 0.05), &NyquistOptions::default()).unwrap();
        assert!(d.intersections.is_empty(), "{:?}", d.intersections);
        assert!(!d.loop_points.is_empty());
    }
}
