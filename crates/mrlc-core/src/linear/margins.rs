//! Stability margins of the linearised loop at an operating point
//! (docs/analysis.md, "Margins"): gain margin, phase margin, delay margin,
//! crossover frequencies, closed-loop bandwidth and the dominant closed-loop
//! poles, for the continuous loop of model.md §8 and the sampled loop of
//! §11.
//!
//! Everything is read from the loop transfer L and the stability test of
//! [`LinearLoop`], which breaks the loop at the current command (so that
//! scaling the loop gain by k scales kp and kd together) and answers for
//! the continuous and the sampled loop alike.
//!
//! * **Gain margin**: the factor k on the whole loop gain at which the loop
//!   reaches its stability boundary — exactly, from the Routh–Hurwitz
//!   closed form k* = (J + b_lin·τ_T)·b_lin / (k_T·(J·τ_T·kp − (J + b_lin·τ_T)·kd))
//!   for the continuous loop, by bisection on ρ(M(k·kp, k·kd)) = 1 for the
//!   sampled one. Below 1 (negative dB) when the point is unstable: the
//!   factor by which the gains must shrink.
//! * **Phase margin**: 180° + arg L at the gain crossover |L| = 1 (the lowest
//!   crossover's when there are several).
//! * **Delay margin**: the extra transport delay the loop tolerates. For the
//!   continuous loop exactly min over crossovers of PM/ω_c; for the sampled
//!   loop by bisection on the delay of the exact discretisation (the delay
//!   enters the hold, so it is not e^{−jωΔ} on L(z)).
//! * **Dominant poles**: the closed-loop pole of largest real part (the
//!   discrete eigenvalue of largest modulus, mapped by s = ln z / Ts), with
//!   its damping ratio ζ = −Re s/|s| (MATLAB's `damp` convention: 1 for a
//!   real stable pole, negative for an unstable one).
//!
//! ```
//! use mrlc_core::linear::margins::margins;
//! use mrlc_core::prelude::*;
//!
//! let model = Preset::paper().model()?.with_gains(0.5, 0.03)?;
//! let m = margins(&model, Damping::Fluid)?;
//! // kd = 0.03 is above the exact kd_min 0.023845 (model.md §8): stable.
//! assert!(m.stable && m.gain_margin_factor.unwrap() > 1.0);
//! assert!(m.phase_margin_deg.unwrap() > 0.0 && m.delay_margin_s.unwrap() > 0.0);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use super::feedback::LinearLoop;
use super::plant::{Damping, LinearModelError};
use crate::model::controller::ControllerKind;
use crate::model::Model;
use crate::numerics::roots::find_root;
use nalgebra::Complex;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Log-spaced frequencies per decade of the crossover scans.
const POINTS_PER_DECADE: usize = 60;
/// Decades scanned below and above the loop's reference frequency.
const DECADES_BELOW: f64 = 4.0;
/// See [`DECADES_BELOW`].
const DECADES_ABOVE: f64 = 4.0;

/// Why margins cannot be computed at an operating point.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum MarginsError {
    /// The linear analysis does not apply (unequal circuits).
    #[error(transparent)]
    Linear(#[from] LinearModelError),
    /// kp = 0 leaves the position uncontrolled: the loop is neutral and has
    /// no margins.
    #[error("kp = 0 A/rad leaves the position uncontrolled (a free integrator, neutral): margins need kp > 0; allowed kp > 0 A/rad")]
    NoProportionalGain,
}

/// The frequencies of the crossover scans, ascending, rad/s: log-spaced
/// about the loop's reference frequency (its undamped frequency
/// √(k_T·kp/J), or 1/τ_T if larger), below the Nyquist frequency π/Ts when
/// sampled.
pub fn scan_frequencies_rad_s(linear: &LinearLoop) -> Vec<f64> {
    let l = linear.plant();
    let reference = (l.k_t_n_m_per_a * linear.kp_a_per_rad() / l.inertia_kg_m2)
        .sqrt()
        .max(1.0 / l.tau_t_s);
    let lo = reference * 10f64.powf(-DECADES_BELOW);
    let mut hi = reference * 10f64.powf(DECADES_ABOVE);
    if let Some(nyquist) = linear.nyquist_rad_s() {
        hi = hi.min(nyquist * (1.0 - 1e-9));
    }
    let decades = (hi / lo).log10().max(0.0);
    let n = ((decades * POINTS_PER_DECADE as f64).ceil() as usize).max(2);
    (0..=n)
        .map(|i| lo * (hi / lo).powf(i as f64 / n as f64))
        .collect()
}

/// The dominant closed-loop pole and its damping.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DominantPole {
    /// Re s, 1/s (negative: decaying).
    pub real_per_s: f64,
    /// Im s ≥ 0, rad/s (0: a real pole).
    pub imag_rad_s: f64,
    /// |s|, rad/s.
    pub natural_frequency_rad_s: f64,
    /// ζ = −Re s/|s| (1 for a real stable pole; negative when unstable).
    pub damping_ratio: f64,
}

/// The margins of the linearised loop at one operating point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Margins {
    /// The linear damping b_lin used (model.md E2).
    pub damping: Damping,
    /// What that damping is, in words.
    pub damping_meaning: String,
    /// `continuous` (L(jω), model.md §8) or `sampled` (L(e^{jωTs}), §11).
    pub loop_kind: String,
    /// The controller family (`pid`, `lead_lag`, `transfer_function`;
    /// absent for the PD).
    #[serde(skip_serializing_if = "str::is_empty", default)]
    pub controller_kind: String,
    /// kp, A/rad.
    pub kp_a_per_rad: f64,
    /// kd, A·s/rad.
    pub kd_a_s_per_rad: f64,
    /// The linearised loop is stable at these gains.
    pub stable: bool,
    /// Factor on the whole loop gain (kp and kd together) that reaches the
    /// stability boundary (> 1 when stable, < 1 when not); `None`: no
    /// factor does (infinite gain margin).
    pub gain_margin_factor: Option<f64>,
    /// 20·log10 of it, dB.
    pub gain_margin_db: Option<f64>,
    /// Where L crosses the negative real axis (the gain margin's frequency), Hz.
    pub phase_crossover_hz: Option<f64>,
    /// 180° + arg L at the lowest gain crossover, degrees (negative: unstable).
    pub phase_margin_deg: Option<f64>,
    /// |L| = 1 there, Hz.
    pub gain_crossover_hz: Option<f64>,
    /// Extra transport delay the loop tolerates before it loses stability,
    /// s; `None` when unstable already (or no crossover).
    pub delay_margin_s: Option<f64>,
    /// Closed-loop bandwidth: the first frequency where |L/(1 + L)| (the
    /// position's response to its reference) falls below −3 dB, Hz.
    pub bandwidth_hz: Option<f64>,
    /// The dominant closed-loop pole.
    pub dominant_pole: DominantPole,
}

/// The margins of `model`'s loop at its gains, linearised with `damping`.
pub fn margins(model: &Model, damping: Damping) -> Result<Margins, MarginsError> {
    if !model.controller().has_position_feedback() {
        return Err(MarginsError::NoProportionalGain);
    }
    Ok(margins_of(&LinearLoop::new(model, damping)?))
}

/// The margins of one linearised loop (kp > 0).
pub fn margins_of(transfer: &LinearLoop) -> Margins {
    let damping = transfer.plant().damping;
    let frequencies = scan_frequencies_rad_s(transfer);
    let values: Vec<Complex<f64>> = frequencies.iter().map(|&w| transfer.at(w)).collect();
    let stable = transfer.stable();
    let gain_margin = transfer.gain_margin_factor(stable);
    let phase_crossover = crossings(transfer, &frequencies, &values, |l| l.im, |l| l.re < 0.0);
    let gain_crossovers = crossings(transfer, &frequencies, &values, |l| l.norm().ln(), |_| true);
    let phase_margins: Vec<(f64, f64)> = gain_crossovers
        .iter()
        .map(|&w| (w, wrap_degrees(180.0 + transfer.at(w).arg().to_degrees())))
        .collect();
    let delay_margin = if stable {
        transfer.delay_margin_s(&phase_margins)
    } else {
        None
    };
    let gm = gain_margin.filter(|k| k.is_finite());
    Margins {
        damping,
        damping_meaning: damping.describe().to_string(),
        loop_kind: transfer.kind().as_str().into(),
        controller_kind: match transfer.controller().kind() {
            ControllerKind::Pd => String::new(),
            kind => kind.as_str().into(),
        },
        kp_a_per_rad: transfer.kp_a_per_rad(),
        kd_a_s_per_rad: transfer.kd_a_s_per_rad(),
        stable,
        gain_margin_factor: gm,
        gain_margin_db: gm.map(|k| 20.0 * k.log10()),
        phase_crossover_hz: phase_crossover.first().map(|w| w / (2.0 * PI)),
        phase_margin_deg: phase_margins.first().map(|p| p.1),
        gain_crossover_hz: phase_margins.first().map(|p| p.0 / (2.0 * PI)),
        delay_margin_s: delay_margin,
        bandwidth_hz: bandwidth_rad_s(transfer, &frequencies, &values).map(|w| w / (2.0 * PI)),
        dominant_pole: dominant_pole(transfer),
    }
}

/// An angle in degrees wrapped into (−180°, 180°].
fn wrap_degrees(angle: f64) -> f64 {
    let mut a = angle % 360.0;
    if a > 180.0 {
        a -= 360.0;
    }
    if a <= -180.0 {
        a += 360.0;
    }
    a
}

/// The frequencies (rad/s, ascending) where `g(L)` changes sign on the scan
/// and `keep(L)` holds there, each refined by bracketed root finding.
fn crossings(
    transfer: &LinearLoop,
    frequencies: &[f64],
    values: &[Complex<f64>],
    g: impl Fn(Complex<f64>) -> f64,
    keep: impl Fn(Complex<f64>) -> bool,
) -> Vec<f64> {
    let mut out = Vec::new();
    for k in 1..frequencies.len() {
        let (ga, gb) = (g(values[k - 1]), g(values[k]));
        if !(ga.is_finite() && gb.is_finite()) || (ga > 0.0) == (gb > 0.0) {
            continue;
        }
        let (a, b) = (frequencies[k - 1].ln(), frequencies[k].ln());
        let root = find_root(|x| g(transfer.at(x.exp())), a, b, ga, gb, 1e-13)
            .value
            .exp();
        if keep(transfer.at(root)) {
            out.push(root);
        }
    }
    out
}

/// The first frequency at which |L/(1 + L)| falls below 1/√2, rad/s.
fn bandwidth_rad_s(
    transfer: &LinearLoop,
    frequencies: &[f64],
    values: &[Complex<f64>],
) -> Option<f64> {
    let g = |l: Complex<f64>| (l / (l + 1.0)).norm() - std::f64::consts::FRAC_1_SQRT_2;
    (1..frequencies.len()).find_map(|k| {
        let (ga, gb) = (g(values[k - 1]), g(values[k]));
        (ga > 0.0 && gb <= 0.0).then(|| {
            let (a, b) = (frequencies[k - 1].ln(), frequencies[k].ln());
            find_root(|x| g(transfer.at(x.exp())), a, b, ga, gb, 1e-13)
                .value
                .exp()
        })
    })
}

/// The closed-loop pole of largest real part.
fn dominant_pole(transfer: &LinearLoop) -> DominantPole {
    let pole = transfer
        .poles_per_s(1.0)
        .into_iter()
        .max_by(|a, b| a.re.total_cmp(&b.re))
        .unwrap_or_default();
    let norm = pole.norm();
    DominantPole {
        real_per_s: pole.re,
        imag_rad_s: pole.im.abs(),
        natural_frequency_rad_s: norm,
        damping_ratio: if norm > 0.0 { -pole.re / norm } else { 0.0 },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linear::conditions::hurwitz_kd_min;
    use crate::linear::plant::LinearModel;
    use crate::linear::sampled::SampledLinearLoop;
    use approx::assert_relative_eq;

    use crate::test_models::{paper, paper_rig as rig};

    #[test]
    fn the_gain_margin_is_the_factor_that_reaches_the_exact_boundary() {
        // Reference: the Routh–Hurwitz boundary (model.md §8) — scaling kp and
        // kd by k* must put the point on kd_min(k*·kp) = k*·kd.
        let model = paper(0.5, 0.03);
        let m = margins(&model, Damping::Fluid).unwrap();
        let k = m.gain_margin_factor.unwrap();
        let lin = LinearModel::new(&model, Damping::Fluid).unwrap();
        assert_relative_eq!(
            hurwitz_kd_min(&lin, k * 0.5),
            k * 0.03,
            max_relative = 1e-10
        );
        // Independent: −1/Re L at the phase crossover (Nyquist), to 1e-8.
        let transfer = LinearLoop::new(&model, Damping::Fluid).unwrap();
        let w = 2.0 * PI * m.phase_crossover_hz.unwrap();
        assert_relative_eq!(-1.0 / transfer.at(w).re, k, max_relative = 1e-8);
        assert_relative_eq!(
            m.gain_margin_db.unwrap(),
            20.0 * k.log10(),
            max_relative = 1e-12
        );
    }

    #[test]
    fn an_unstable_point_has_a_gain_margin_below_one_and_a_negative_phase_margin() {
        let m = margins(&paper(0.5, 0.0), Damping::Fluid).unwrap();
        assert!(!m.stable);
        assert!(m.gain_margin_factor.unwrap() < 1.0 && m.gain_margin_db.unwrap() < 0.0);
        assert!(m.phase_margin_deg.unwrap() < 0.0);
        assert!(m.delay_margin_s.is_none());
        assert!(m.dominant_pole.real_per_s > 0.0 && m.dominant_pole.damping_ratio < 0.0);
    }

    #[test]
    fn the_delay_margin_destabilises_the_loop_with_that_delay() {
        // Independent check: the loop with a delay Δ is stable iff
        // 1 + L(jω)e^{−jωΔ} has no encirclement; at Δ = PM/ω_c the delayed
        // L passes through −1 at the crossover.
        let model = paper(0.5, 0.04);
        let m = margins(&model, Damping::Fluid).unwrap();
        let transfer = LinearLoop::new(&model, Damping::Fluid).unwrap();
        let w = 2.0 * PI * m.gain_crossover_hz.unwrap();
        let delayed = transfer.at(w) * Complex::from_polar(1.0, -w * m.delay_margin_s.unwrap());
        assert!((delayed + 1.0).norm() < 1e-9, "{delayed}");
    }

    #[test]
    fn dominant_poles_are_the_roots_of_the_characteristic_polynomial() {
        let model = paper(0.5, 0.03);
        let transfer = LinearLoop::new(&model, Damping::Fluid).unwrap();
        let lin = transfer.plant();
        let [a3, a2, a1, a0] = lin.characteristic_polynomial(0.5, 0.03, lin.b_lin_n_m_s);
        for s in transfer.poles_per_s(1.0) {
            let p = s * s * s * a3 + s * s * a2 + s * a1 + a0;
            assert!(p.norm() < 1e-9 * a0, "p({s}) = {p}");
        }
    }

    #[test]
    fn sampled_margins_tend_to_the_continuous_ones_and_the_gain_margin_is_exact() {
        let rig = rig(0.5, 0.03);
        let sampled = margins(&rig, Damping::Fluid).unwrap();
        let continuous = margins(&paper(0.5, 0.03), Damping::Fluid).unwrap();
        assert_eq!(sampled.loop_kind, "sampled");
        let k = sampled.gain_margin_factor.unwrap();
        let analysis = SampledLinearLoop::from_model(&rig, Damping::Fluid)
            .unwrap()
            .unwrap();
        assert!(analysis.stable(0.5 * k * (1.0 - 1e-9), 0.03 * k * (1.0 - 1e-9)));
        assert!(!analysis.stable(0.5 * k * (1.0 + 1e-9), 0.03 * k * (1.0 + 1e-9)));
        // 1 kHz and the rig's delay cost a few per cent of the continuous
        // margins (docs/analysis.md), never add to them.
        let kc = continuous.gain_margin_factor.unwrap();
        assert!(k < kc && k > 0.8 * kc, "{k} vs {kc}");
        assert!(sampled.delay_margin_s.unwrap() < continuous.delay_margin_s.unwrap());
    }

    #[test]
    fn kp_zero_is_refused_by_name() {
        assert_eq!(
            margins(&paper(0.0, 0.03), Damping::Fluid),
            Err(MarginsError::NoProportionalGain)
        );
    }
}
