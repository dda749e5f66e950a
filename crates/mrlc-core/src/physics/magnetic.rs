//! Magnetic circuits of the two clutches (paper eq. 8, first two lines).

use serde::{Deserialize, Serialize};

/// First-order field dynamics Ḣ_k = −λ_k·H_k + c_k·u_k, u_k ≥ 0 the current
/// magnitude routed to clutch k.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MagneticCircuit {
    /// λ1: field decay rate of clutch 1, 1/s (τ_T = 1/λ). Paper: 7.69 (Table I).
    pub lambda1_per_s: f64,
    /// λ2: field decay rate of clutch 2, 1/s. Paper: 7.69 (Table I).
    pub lambda2_per_s: f64,
    /// c1: coil gain of clutch 1, (A/m) per (A·s) = 1/(m·s). Paper preset:
    /// 3.5e4 (assumed; Table I's 0.5 has no usable unit).
    pub c1_per_m_s: f64,
    /// c2: coil gain of clutch 2, 1/(m·s). Paper preset: 3.5e4 (assumed).
    pub c2_per_m_s: f64,
}

impl MagneticCircuit {
    /// (Ḣ1, Ḣ2), A/(m·s), for fields H1, H2 and commanded current i (eq. 8),
    /// with the switching S of eq. 9: only clutch 1 is powered when i ≥ 0,
    /// only clutch 2 when i < 0.
    #[inline]
    pub fn field_rates_a_m_s(
        &self,
        field1_a_m: f64,
        field2_a_m: f64,
        current_a: f64,
    ) -> (f64, f64) {
        let (u1, u2) = if current_a >= 0.0 {
            (current_a, 0.0)
        } else {
            (0.0, -current_a)
        };
        (
            -self.lambda1_per_s * field1_a_m + self.c1_per_m_s * u1,
            -self.lambda2_per_s * field2_a_m + self.c2_per_m_s * u2,
        )
    }
}
