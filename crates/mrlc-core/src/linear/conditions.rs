//! Conditions for no limit cycle (paper eqs. 28–29; model.md §8): the
//! paper's sufficient conditions as printed, and the exact Routh–Hurwitz
//! boundary of the linear model, each solved for kd_min(kp) and kp_max(kd).
//!
//! E7: the paper reports kd_min = 0.025 at kp = 0.5; its own eq. 29 with
//! Table I does not give that number. Reports show every method side by side.

use super::plant::LinearModel;

/// Eq. 28 as printed: kd ≥ kp·τ_l·τ_T/(τ_l + τ_T·β), for a given β.
pub fn eq28_kd_min(lin: &LinearModel, kp: f64, beta: f64) -> f64 {
    kp * lin.tau_l_s * lin.tau_t_s / (lin.tau_l_s + lin.tau_t_s * beta)
}

/// Eq. 29 as printed (eq. 28 at β = 1): kp ≤ kd·(τ_l + τ_T)/(τ_l·τ_T).
pub fn eq29_kp_max(lin: &LinearModel, kd: f64) -> f64 {
    kd * (lin.tau_l_s + lin.tau_t_s) / (lin.tau_l_s * lin.tau_t_s)
}

/// Eq. 29 solved for kd: kd ≥ kp·τ_l·τ_T/(τ_l + τ_T).
pub fn eq29_kd_min(lin: &LinearModel, kp: f64) -> f64 {
    kp * lin.tau_l_s * lin.tau_t_s / (lin.tau_l_s + lin.tau_t_s)
}

/// The exact boundary with B = b_lin solved for kd:
/// kd_min = (J·τ_T·k_T·kp/(J + b_lin·τ_T) − b_lin)/k_T, floored at 0
/// (below it every kd ≥ 0 is stable).
pub fn hurwitz_kd_min(lin: &LinearModel, kp: f64) -> f64 {
    let (j, tt, kt, b) = (
        lin.inertia_kg_m2,
        lin.tau_t_s,
        lin.k_t_n_m_per_a,
        lin.b_lin_n_m_s,
    );
    ((j * tt * kt * kp / (j + b * tt) - b) / kt).max(0.0)
}

/// The exact boundary solved for kp: kp_max = (J + b_lin·τ_T)(b_lin + k_T·kd)/(J·τ_T·k_T).
pub fn hurwitz_kp_max(lin: &LinearModel, kd: f64) -> f64 {
    let (j, tt, kt, b) = (
        lin.inertia_kg_m2,
        lin.tau_t_s,
        lin.k_t_n_m_per_a,
        lin.b_lin_n_m_s,
    );
    (j + b * tt) * (b + kt * kd) / (j * tt * kt)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linear::Damping;
    use crate::preset::Preset;
    use approx::assert_relative_eq;

    fn lin(damping: Damping) -> LinearModel {
        LinearModel::new(&Preset::paper().model().unwrap(), damping).unwrap()
    }

    #[test]
    fn each_boundary_solved_both_ways_is_consistent() {
        for damping in [Damping::Paper, Damping::Fluid] {
            let l = lin(damping);
            let kd = hurwitz_kd_min(&l, 0.5);
            assert_relative_eq!(hurwitz_kp_max(&l, kd), 0.5, max_relative = 1e-12);
            assert!(!l.hurwitz_stable(0.5, kd * 0.99) && l.hurwitz_stable(0.5, kd * 1.01));
            assert_relative_eq!(
                eq29_kp_max(&l, eq29_kd_min(&l, 0.5)),
                0.5,
                max_relative = 1e-12
            );
            assert_relative_eq!(
                eq28_kd_min(&l, 0.5, 1.0),
                eq29_kd_min(&l, 0.5),
                max_relative = 1e-15
            );
        }
    }

    #[test]
    fn eq29_with_table_one_is_not_the_reported_0_025() {
        // E7: τ_T = 1/7.69 s, τ_l = J/b ≫ τ_T, so eq. 29 gives kd_min ≈ kp·τ_T ≈ 0.065.
        let kd = eq29_kd_min(&lin(Damping::Paper), 0.5);
        assert!((kd - 0.065).abs() < 0.001, "{kd}");
    }
}
