//! The paper's limit-cycle equations 24–27 as printed, for comparison with
//! the corrected prediction of [`super::harmonic_balance`] (model.md §7).
//!
//! Printed: α = τ_l + τ_T·β, β = 1 + k_l·Ψ(A) (eq. 21);
//! ω² = kp·β/(kp·τ_l·τ_T − kd·α) (eq. 24); the quartic Σ pₖβᵏ = 0 (eq. 25)
//! with the two "acceptable" roots of eq. 26,
//!
//! ```text
//! β₁ = kp·τ_l/kd
//! β₂ = (√(τ_l² − 2τ_l·k_T·k_l·τ_T·kd + k_T²k_l²τ_T²kd² + 4k_T·k_l·τ_T²·τ_l·kp) − τ_l − k_T·k_l·τ_T·kd)/(2τ_T)
//! ```
//!
//! and Ψ(A) = (β − 1)/k_l (eq. 27). Evaluated with k_l = 1/b_lin (E1: the
//! printed k_l = 1/J makes eq. 26 dimensionally inconsistent).
//!
//! * E6: β₁ does not satisfy p(jω) = 0; eq. 24 gives it ω² = −kp²/kd² < 0.
//!   It is reported, flagged, never used as a prediction.
//! * E5: with β = B/b_lin, β₂ is exactly B*/b_lin of the corrected balance.
//!   As printed, eq. 27 gives Ψ = (β − 1)/k_l > 0 for β > 1 while eq. 16's
//!   Ψ ≤ 0, so eq. 16 has no amplitude for it.

use crate::linear::plant::LinearModel;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Which root of eq. 26.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum PaperRoot {
    /// β = kp·τ_l/kd (eq. 26, first line).
    KpTauLOverKd,
    /// The square-root root (eq. 26, second and third lines).
    SquareRoot,
}

/// One root of eq. 26 carried through eqs. 24 and 27.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PaperBeta {
    /// Which root of eq. 26 this is.
    pub root: PaperRoot,
    /// β, dimensionless.
    pub beta: f64,
    /// ω² of eq. 24, rad²/s² (negative: no real frequency).
    pub omega_squared_rad2_s2: f64,
    /// √ω²/2π when ω² > 0, Hz.
    pub frequency_hz: Option<f64>,
    /// Ψ = (β − 1)/k_l of eq. 27, N·m·s.
    pub psi_n_m_s: f64,
    /// |Σ pₖβᵏ| / Σ|pₖβᵏ| with eq. 25's printed coefficients (0 for a root).
    pub quartic_relative_residual: f64,
    /// |p(jω)| / Σ|terms| with B = β·b_lin (E5) at eq. 24's ω; `None`
    /// without a real ω.
    pub p_jw_relative_residual: Option<f64>,
    /// p(jω) = 0 holds (residual below 1e-9) — false for β₁ (E6).
    pub satisfies_p_jw: bool,
    /// Eq. 16 (Ψ ≤ 0) has an amplitude for eq. 27's Ψ — false whenever β > 1 (E5).
    pub eq16_amplitude_exists: bool,
}

/// The paper's eqs. 24–27 for one gain pair.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PaperPrediction {
    /// k_l used, 1/(N·m·s) (E1: 1/b_lin).
    pub k_l: f64,
    /// p0..p4 of eq. 25 as printed.
    pub quartic: [f64; 5],
    /// The roots of eq. 26 that exist (β₁ needs kd > 0).
    pub roots: Vec<PaperBeta>,
    /// Which errata (E5, E6) apply to these roots, in one sentence.
    pub note: String,
}

/// Eq. 25's coefficients p0..p4 as printed.
/// Eq. 30 with E1 (k_l = 1/b_lin): ω ≈ √(kp·k_T·k_l/τ_l) = √(kp·k_T/J), in
/// Hz: the undamped natural frequency, an approximation of the cycle's.
pub fn eq30_frequency_hz(lin: &LinearModel, kp: f64) -> f64 {
    (kp * lin.k_t_n_m_per_a / lin.inertia_kg_m2).sqrt() / (2.0 * std::f64::consts::PI)
}

/// The coefficients of eq. 25 as printed.
pub fn eq25_quartic(lin: &LinearModel, kp: f64, kd: f64) -> [f64; 5] {
    let (kt, kl, tl, tt) = (lin.k_t_n_m_per_a, lin.k_l, lin.tau_l_s, lin.tau_t_s);
    let ktl = kt * kl;
    [
        ktl * kp * tl.powi(3) * (kp * tt - kd).powi(2),
        tl * tl
            * (kp * tt - kd)
            * (ktl * tt * tt * kp * kp - kp * tl + ktl * kd * kd - 3.0 * kp * ktl * tt * kd),
        tl * (kd - kp * tt)
            * (2.0 * kp * tl * tt + 2.0 * kp * ktl * tt * tt * kd
                - kd * tl
                - 2.0 * ktl * kd * kd * tt),
        tt * (kp * tt - kd) * (ktl * kd * kd * tt + 2.0 * kd * tl - kp * tl * tt),
        tt * tt * kd * (kt * tt - kd),
    ]
}

/// The paper's eqs. 24–27 evaluated as printed (with E1's k_l = 1/b_lin).
pub fn paper_prediction(lin: &LinearModel, kp: f64, kd: f64) -> PaperPrediction {
    let (kt, kl, tl, tt) = (lin.k_t_n_m_per_a, lin.k_l, lin.tau_l_s, lin.tau_t_s);
    let ktl = kt * kl;
    let quartic = eq25_quartic(lin, kp, kd);
    let mut betas = Vec::new();
    if kd > 0.0 {
        betas.push((PaperRoot::KpTauLOverKd, kp * tl / kd));
    }
    let discriminant = tl * tl - 2.0 * tl * ktl * tt * kd
        + (ktl * tt * kd).powi(2)
        + 4.0 * ktl * tt * tt * tl * kp;
    betas.push((
        PaperRoot::SquareRoot,
        (discriminant.sqrt() - tl - ktl * tt * kd) / (2.0 * tt),
    ));
    let roots = betas
        .into_iter()
        .map(|(root, beta)| {
            let alpha = tl + tt * beta;
            let omega_squared = kp * beta / (kp * tl * tt - kd * alpha);
            let terms: Vec<f64> = (0..5).map(|k| quartic[k] * beta.powi(k as i32)).collect();
            let scale: f64 = terms.iter().map(|t| t.abs()).sum();
            let quartic_relative_residual = terms.iter().sum::<f64>().abs() / scale;
            let p_jw = (omega_squared > 0.0).then(|| {
                let w = omega_squared.sqrt();
                let b = beta * lin.b_lin_n_m_s;
                let [a3, a2, a1, a0] = lin.characteristic_polynomial(kp, kd, b);
                let (re, im) = (a0 - a2 * w * w, a1 * w - a3 * w.powi(3));
                re.hypot(im) / (a0 + a2 * w * w + a1 * w + a3 * w.powi(3))
            });
            let psi = (beta - 1.0) / kl;
            PaperBeta {
                root,
                beta,
                omega_squared_rad2_s2: omega_squared,
                frequency_hz: (omega_squared > 0.0).then(|| omega_squared.sqrt() / (2.0 * PI)),
                psi_n_m_s: psi,
                quartic_relative_residual,
                p_jw_relative_residual: p_jw,
                satisfies_p_jw: p_jw.is_some_and(|r| r < 1e-9),
                eq16_amplitude_exists: psi <= 0.0,
            }
        })
        .collect();
    PaperPrediction {
        k_l: kl,
        quartic,
        roots,
        note: "the paper's eqs. 24–27 as printed, with k_l = 1/b_lin (E1); β = kp·τ_l/kd does not satisfy p(jω) = 0 (E6); eq. 27 gives Ψ > 0 where eq. 16 allows only Ψ ≤ 0 (E5)".into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linear::conditions::critical_damping_n_m_s;
    use crate::linear::Damping;
    use crate::preset::Preset;

    fn lin(d: Damping) -> LinearModel {
        LinearModel::new(&Preset::paper().model().unwrap(), d).unwrap()
    }

    #[test]
    fn square_root_root_is_the_corrected_critical_damping() {
        for d in [Damping::Paper, Damping::Fluid] {
            let l = lin(d);
            for (kp, kd) in [(0.5, 0.0), (0.5, 0.01), (2.0, 0.03)] {
                let p = paper_prediction(&l, kp, kd);
                let r = p
                    .roots
                    .iter()
                    .find(|r| r.root == PaperRoot::SquareRoot)
                    .unwrap();
                let b = critical_damping_n_m_s(&l, kp, kd).unwrap();
                assert!((r.beta * l.b_lin_n_m_s / b - 1.0).abs() < 1e-10);
                assert!(r.satisfies_p_jw, "{r:?}");
                assert!(!r.eq16_amplitude_exists, "E5: {r:?}");
            }
        }
    }

    #[test]
    fn kp_tau_l_over_kd_has_no_real_frequency_e6() {
        let p = paper_prediction(&lin(Damping::Fluid), 0.5, 0.01);
        let r = p
            .roots
            .iter()
            .find(|r| r.root == PaperRoot::KpTauLOverKd)
            .unwrap();
        // Eq. 24 at β = kp·τ_l/kd reduces to ω² = −kp²/kd².
        assert!((r.omega_squared_rad2_s2 / -(0.5f64 / 0.01).powi(2) - 1.0).abs() < 1e-9);
        assert!(!r.satisfies_p_jw && r.frequency_hz.is_none());
    }
}
