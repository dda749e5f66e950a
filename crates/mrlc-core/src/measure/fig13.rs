//! The paper's Fig. 13 measurement under the corrected relations (model.md
//! §7, §10 claim 7): what τ_T its two measured frequencies imply, against
//! Table I's λ. `docs/measurement.md` §4 discusses the result.

use super::identify::{
    identify, predicted_frequency_hz, Identification, IdentifyError, IdentifyOptions, MeasuredPoint,
};
use serde::Serialize;
use std::f64::consts::PI;

/// Table I's magnetic decay rate λ, 1/s.
pub const TABLE1_LAMBDA_PER_S: f64 = 7.69;

/// The two measured points of Fig. 13 (kd = 0; the paper states no
/// uncertainty).
pub const FIG13_POINTS: [MeasuredPoint; 2] = [
    MeasuredPoint {
        kp_a_per_rad: 1.0,
        kd_a_s_per_rad: 0.0,
        frequency_hz: 1.9048,
        frequency_std_hz: None,
    },
    MeasuredPoint {
        kp_a_per_rad: 2.0,
        kd_a_s_per_rad: 0.0,
        frequency_hz: 2.4876,
        frequency_std_hz: None,
    },
];

/// The paper's Fig. 13 points under the corrected relations, against
/// Table I's λ.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Fig13Comparison {
    #[serde(flatten)]
    /// The identification from the Fig. 13 points.
    pub identification: Identification,
    /// λ of Table I, 1/s.
    pub table1_lambda_per_s: f64,
    /// 1/λ of Table I, s.
    pub table1_tau_t_s: f64,
    /// Identified τ_T over Table I's 1/λ.
    pub tau_t_ratio_to_table1: f64,
    /// f(kp = 2) that the corrected relations predict with Table I's τ_T and
    /// the a that fits the kp = 1 point exactly, Hz (measured: 2.4876).
    pub table1_predicted_second_frequency_hz: f64,
    /// f(kp = 2) under eq. 30 from the kp = 1 point (√2 × 1.9048), Hz.
    pub sqrt_law_second_frequency_hz: f64,
}

/// Runs [`identify`] on [`FIG13_POINTS`] and compares with Table I.
pub fn paper_fig13(options: &IdentifyOptions) -> Result<Fig13Comparison, IdentifyError> {
    let identification = identify(&FIG13_POINTS, options)?;
    let [p1, p2] = FIG13_POINTS;
    let tau1 = 1.0 / TABLE1_LAMBDA_PER_S;
    let w1 = (2.0 * PI * p1.frequency_hz).powi(2);
    let a1 = w1 * (1.0 + w1 * tau1 * tau1) / p1.kp_a_per_rad;
    Ok(Fig13Comparison {
        tau_t_ratio_to_table1: identification.tau_t_s.value / tau1,
        identification,
        table1_lambda_per_s: TABLE1_LAMBDA_PER_S,
        table1_tau_t_s: tau1,
        table1_predicted_second_frequency_hz: predicted_frequency_hz(
            a1,
            tau1,
            p2.kp_a_per_rad,
            p2.kd_a_s_per_rad,
        ),
        sqrt_law_second_frequency_hz: p1.frequency_hz * (p2.kp_a_per_rad / p1.kp_a_per_rad).sqrt(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn kd_zero_exact_solve_matches_the_closed_form() {
        // kd = 0: a·kp = ω²(1 + ω²τ²) is linear in (a, τ²), so
        // τ² = (ω2² − rω1²)/(rω1⁴ − ω2⁴), r = kp2/kp1.
        let cmp = paper_fig13(&IdentifyOptions::default()).unwrap();
        let (w1, w2) = (
            (2.0 * PI * 1.9048f64).powi(2),
            (2.0 * PI * 2.4876f64).powi(2),
        );
        let tau = ((w2 - 2.0 * w1) / (2.0 * w1 * w1 - w2 * w2)).sqrt();
        let id = &cmp.identification;
        assert!((id.tau_t_s.value / tau - 1.0).abs() < 1e-9, "{id:?}");
        let a = w1 * (1.0 + w1 * tau * tau);
        assert!((id.k_t_over_j.value / a - 1.0).abs() < 1e-9);
        assert!(id.tau_t_s.low < tau && tau < id.tau_t_s.high);
    }
}
