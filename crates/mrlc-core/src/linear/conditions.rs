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

/// The exact boundary with B = b_lin solved for kd (the load's stiffness
/// k_load at the rest included, model.md §13):
/// kd_min = (J·τ_T·(k_T·kp + k_load)/(J + b_lin·τ_T) − b_lin − k_load·τ_T)/k_T,
/// floored at 0 (below it every kd ≥ 0 is stable).
pub fn hurwitz_kd_min(lin: &LinearModel, kp: f64) -> f64 {
    let (j, tt, kt, b) = (
        lin.inertia_kg_m2,
        lin.tau_t_s,
        lin.k_t_n_m_per_a,
        lin.b_lin_n_m_s,
    );
    let k = lin.load_stiffness_n_m_per_rad();
    (((j * tt * kt * kp + j * tt * k) / (j + b * tt) - b - k * tt) / kt).max(0.0)
}

/// The exact boundary solved for kp at this rest:
/// kp_max = ((J + b_lin·τ_T)(b_lin + k_load·τ_T + k_T·kd) − J·τ_T·k_load)/(J·τ_T·k_T).
/// (A rest that moves with kp, a PD's under a load, needs each kp's own
/// rest: [`crate::linear::LinearLoop::kp_max`].)
pub fn hurwitz_kp_max(lin: &LinearModel, kd: f64) -> f64 {
    let (j, tt, kt, b) = (
        lin.inertia_kg_m2,
        lin.tau_t_s,
        lin.k_t_n_m_per_a,
        lin.b_lin_n_m_s,
    );
    let k = lin.load_stiffness_n_m_per_rad();
    ((j + b * tt) * (b + k * tt + kt * kd) - j * tt * k) / (j * tt * kt)
}

/// B*: the positive root of
/// τ_T·B² + (J + τ_T·k_T·kd + τ_T²·k_load)·B + J·k_T·(kd − τ_T·kp), N·m·s
/// (k_load cancels from the constant term); `None` when kd ≥ τ_T·kp (both
/// roots ≤ 0).
pub fn critical_damping_n_m_s(lin: &LinearModel, kp: f64, kd: f64) -> Option<f64> {
    let (j, tt, kt) = (lin.inertia_kg_m2, lin.tau_t_s, lin.k_t_n_m_per_a);
    let k = lin.load_stiffness_n_m_per_rad();
    let (a, b, c) = (tt, j + tt * kt * kd + tt * tt * k, j * kt * (kd - tt * kp));
    // c < 0 ⇔ one positive root; written as −2c/(b + √D) to avoid cancelling.
    (c < 0.0).then(|| -2.0 * c / (b + (b * b - 4.0 * a * c).sqrt()))
}

/// ω at damping B, from the imaginary part of p(jω) = 0:
/// ω² = (B + k_load·τ_T + k_T·kd)/(J·τ_T).
pub fn frequency_at_damping_rad_s(lin: &LinearModel, kd: f64, damping_n_m_s: f64) -> f64 {
    let k = lin.load_stiffness_n_m_per_rad();
    ((damping_n_m_s + k * lin.tau_t_s + lin.k_t_n_m_per_a * kd) / (lin.inertia_kg_m2 * lin.tau_t_s))
        .sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linear::plant::LinearModel;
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

    #[test]
    fn critical_damping_puts_a_root_of_p_on_the_imaginary_axis() {
        let lin = LinearModel::new(&Preset::paper().model().unwrap(), Damping::Fluid).unwrap();
        for (kp, kd) in [(0.5, 0.0), (0.5, 0.01), (2.0, 0.03)] {
            let b = critical_damping_n_m_s(&lin, kp, kd).unwrap();
            let w = frequency_at_damping_rad_s(&lin, kd, b);
            let [a3, a2, a1, a0] = lin.characteristic_polynomial(kp, kd, b);
            // p(jω) = (a0 − a2ω²) + j(a1ω − a3ω³), both parts zero.
            assert!((a0 - a2 * w * w).abs() < 1e-12 * a0, "real part");
            assert!(
                (a1 * w - a3 * w.powi(3)).abs() < 1e-12 * a1 * w,
                "imaginary part"
            );
        }
        assert!(critical_damping_n_m_s(&lin, 0.5, 0.5 * lin.tau_t_s).is_none());
    }

    #[test]
    fn critical_damping_exceeds_b_lin_exactly_when_hurwitz_fails() {
        let model = Preset::paper().model().unwrap();
        for damping in [Damping::Paper, Damping::Fluid] {
            let lin = LinearModel::new(&model, damping).unwrap();
            for kp in [0.1, 0.35, 0.5, 1.0, 2.0] {
                for kd in [0.0, 0.005, 0.01, 0.02, 0.03, 0.06] {
                    let above =
                        critical_damping_n_m_s(&lin, kp, kd).is_some_and(|b| b > lin.b_lin_n_m_s);
                    assert_eq!(above, !lin.hurwitz_stable(kp, kd), "kp {kp} kd {kd}");
                }
            }
        }
    }
}
