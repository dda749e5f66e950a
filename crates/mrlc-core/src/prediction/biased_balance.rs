//! The biased (dual-input) harmonic balance about a loaded rest (model.md
//! §13, docs/analysis.md): the cycle θ = θ_m + X·sin ωt, its current
//! i = i_m − X·|C(jω)|·sin(ωt + arg C(jω)) with i_m = C(0)·(θ_ref − θ_m)
//! for a law with a finite static gain (the PD: kp), or θ_m = θ_ref and
//! i_m unknown for a law with an integrator (its mean error is zero).
//! The link's equation J·θ̈ = F ([`super::biased_cycle`]) is balanced in
//! its mean and first harmonic:
//!
//! ```text
//! ⟨F⟩ = 0,   (1/π)∫F·sin φ dφ + J·X·ω² = 0,   (1/π)∫F·cos φ dφ = 0
//! ```
//!
//! three real equations in (θ_m or i_m, X, ω), solved by Newton's method
//! with a finite-difference Jacobian from the unloaded prediction's (X, ω)
//! at the rest's θ_eq (or i_eq), and, if that fails, by continuation in
//! the gravity moment from the unloaded cycle.
//!
//! Stability (the energy form of Loeb's test): R_c·X is the work per cycle
//! the first harmonic does on the link; holding the mean and sine
//! balances (θ_m, ω adjusted), the cycle is stable when R_c falls as X
//! grows, dR_c/dX < 0, taken from the Jacobian.

use super::biased_cycle::{BiasedCycle, Harmonics};
use super::describing::DescribingRules;
use crate::linear::feedback::LinearLoop;
use crate::model::Model;
use nalgebra::{Matrix3, Vector3};

/// What the mean balance solves for.
#[derive(Debug, Clone, Copy)]
pub(crate) enum MeanUnknown {
    /// θ_m, with i_m = C(0)·(0 − θ_m) (C(0) in A/rad).
    Position { static_gain_a_per_rad: f64 },
    /// i_m, with θ_m = 0 (an integrator).
    Current,
}

/// The balance's residuals for one model.
pub(crate) struct Balance<'a> {
    pub model: &'a Model,
    pub linear: &'a LinearLoop,
    pub rules: &'a DescribingRules,
    pub mean: MeanUnknown,
    /// See [`BiasedCycle::added_damping_n_m_s`].
    pub added_damping_n_m_s: f64,
    /// Torque the residuals are relative to, N·m/rad.
    pub scale: f64,
}

/// A solved biased cycle.
#[derive(Debug, Clone, Copy)]
pub(crate) struct BiasedSolution {
    /// θ_m, rad.
    pub mean_position_rad: f64,
    /// i_m, A.
    pub mean_current_a: f64,
    /// X, rad.
    pub amplitude_rad: f64,
    /// ω, rad/s.
    pub omega: f64,
    /// The harmonics at the solution.
    pub harmonics: Harmonics,
    /// The largest peak field over the cycle, A/m.
    pub max_field_a_m: f64,
    /// |C(jω)|·X, A.
    pub swing_a: f64,
    /// dR_c/dX with the other two balances held (scaled; < 0: stable).
    pub energy_slope: f64,
    /// The relative residual at the solution.
    pub residual: f64,
}

impl Balance<'_> {
    /// The same balance for another model (the same controller).
    pub fn with_model<'b>(&'b self, model: &'b Model) -> Balance<'b> {
        Balance {
            model,
            linear: self.linear,
            rules: self.rules,
            mean: self.mean,
            added_damping_n_m_s: self.added_damping_n_m_s,
            scale: self.scale,
        }
    }

    /// (θ_m, i_m) of the unknown u.
    fn means(&self, u: f64) -> (f64, f64) {
        match self.mean {
            MeanUnknown::Position {
                static_gain_a_per_rad,
            } => (u, -static_gain_a_per_rad * u),
            MeanUnknown::Current => (0.0, u),
        }
    }

    /// The cycle at x = (u, X, ω).
    pub fn cycle(&self, x: &Vector3<f64>) -> BiasedCycle<'_> {
        let (theta_m, i_m) = self.means(x[0]);
        BiasedCycle {
            model: self.model,
            mean_position_rad: theta_m,
            mean_current_a: i_m,
            amplitude_rad: x[1],
            omega: x[2],
            controller: self.linear.controller_at(x[2]),
            added_damping_n_m_s: self.added_damping_n_m_s,
        }
    }

    /// The scaled residuals (mean, sine, cosine) at x, with the harmonics.
    pub fn residual(&self, x: &Vector3<f64>) -> (Vector3<f64>, Harmonics) {
        let h = self.cycle(x).harmonics(self.rules);
        let inertia = self.model.inertia_kg_m2();
        let r = Vector3::new(
            h.mean_n_m,
            h.sin_n_m + inertia * x[1] * x[2] * x[2],
            h.cos_n_m,
        ) / self.scale;
        (r, h)
    }

    /// The size of a step in u that counts as small: X in rad, |C|·X in A.
    fn mean_scale(&self, x: &Vector3<f64>) -> f64 {
        match self.mean {
            MeanUnknown::Position { .. } => x[1].max(x[0].abs()),
            MeanUnknown::Current => (self.linear.controller_at(x[2]).norm() * x[1]).max(x[0].abs()),
        }
    }

    fn steps(&self, x: &Vector3<f64>) -> Vector3<f64> {
        Vector3::new(1e-7 * self.mean_scale(x), 1e-7 * x[1], 1e-7 * x[2])
    }

    /// The forward-difference Jacobian at x.
    fn jacobian(&self, x: &Vector3<f64>, r: &Vector3<f64>) -> Matrix3<f64> {
        let h = self.steps(x);
        let mut m = Matrix3::zeros();
        for k in 0..3 {
            let mut xk = *x;
            xk[k] += h[k];
            m.set_column(k, &((self.residual(&xk).0 - r) / h[k]));
        }
        m
    }

    /// Damped Newton from `start`; `None` when it does not converge.
    pub fn solve(&self, start: Vector3<f64>) -> Option<BiasedSolution> {
        let mut x = start;
        let mut r = self.residual(&x).0;
        for _ in 0..40 {
            let m = self.jacobian(&x, &r);
            let dx = m.lu().solve(&-r)?;
            let norm = r.norm();
            let accepted = (0..=10).find_map(|k| {
                let t = 0.5f64.powi(k);
                let x1 = x + t * dx;
                let (r1, h1) = (x1[1] > 0.0 && x1[2] > 0.0).then(|| self.residual(&x1))?;
                (r1.norm() < norm || norm < 1e-13).then_some((t, x1, r1, h1))
            });
            let (t, x1, r1, h1) = accepted?;
            let scales = self.steps(&x) / 1e-7;
            let small = (0..3).all(|k| dx[k].abs() <= 1e-10 * scales[k]);
            (x, r) = (x1, r1);
            if (t == 1.0 && small) || r.norm() < 1e-13 {
                return Some(self.solution(x, r, h1));
            }
        }
        None
    }

    /// The solution at x, with the energy test from a fresh Jacobian.
    fn solution(&self, x: Vector3<f64>, r: Vector3<f64>, h: Harmonics) -> BiasedSolution {
        let m = self.jacobian(&x, &r);
        // Hold rows 0–1 (mean, sine) by moving u and ω with X.
        let sub = nalgebra::Matrix2::new(m[(0, 0)], m[(0, 2)], m[(1, 0)], m[(1, 2)]);
        let energy_slope = match sub
            .lu()
            .solve(&nalgebra::Vector2::new(-m[(0, 1)], -m[(1, 1)]))
        {
            Some(d) => m[(2, 1)] + m[(2, 0)] * d[0] + m[(2, 2)] * d[1],
            None => f64::NAN,
        };
        let cycle = self.cycle(&x);
        BiasedSolution {
            mean_position_rad: cycle.mean_position_rad,
            mean_current_a: cycle.mean_current_a,
            amplitude_rad: x[1],
            omega: x[2],
            harmonics: h,
            max_field_a_m: cycle.max_field_a_m(),
            swing_a: cycle.controller.norm() * x[1],
            energy_slope,
            residual: r.norm(),
        }
    }

    /// The unknown u of a solution.
    pub fn unknown_of(&self, s: &BiasedSolution) -> f64 {
        match self.mean {
            MeanUnknown::Position { .. } => s.mean_position_rad,
            MeanUnknown::Current => s.mean_current_a,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linear::plant::Damping;
    use crate::test_models::paper_with;

    #[test]
    fn a_vanishing_cycle_balances_its_mean_at_the_loaded_rest() {
        // At X → 0 the mean balance is the rest's k_T-free statement
        // T(C(0)·(−θ)) = τ_g(θ), solved independently by equilibrium():
        // the residual there is O(X²).
        let model = paper_with(0.5, 0.01, &["load.gravity_moment_n_m=0.3"])
            .model()
            .unwrap();
        let linear = LinearLoop::new(&model, Damping::Fluid).unwrap();
        let rules = DescribingRules::new(&Default::default());
        let b = Balance {
            model: &model,
            linear: &linear,
            rules: &rules,
            mean: MeanUnknown::Position {
                static_gain_a_per_rad: 0.5,
            },
            added_damping_n_m_s: 0.0,
            scale: 1.0,
        };
        let rest = linear.plant().rest;
        let (r, h) = b.residual(&Vector3::new(rest.position_rad, 1e-4, 1.3));
        assert!(
            r[0].abs() < 1e-8 * rest.load_torque_n_m,
            "{r:?} {h:?} {rest:?}"
        );
        // Off the rest the mean is out of balance by the loop's static
        // stiffness k_T·kp + k_load.
        let d = 1e-3;
        let (r1, _) = b.residual(&Vector3::new(rest.position_rad + d, 1e-4, 1.3));
        let stiffness = linear.plant().k_t_n_m_per_a * 0.5 + rest.load_stiffness_n_m_per_rad;
        assert!(
            (r1[0] / d + stiffness).abs() < 1e-2 * stiffness,
            "{} vs {stiffness}",
            r1[0] / d
        );
    }
}
