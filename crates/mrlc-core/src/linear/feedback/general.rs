//! The loop closed by a law other than the PD (model.md §12): the same
//! questions as the PD's, answered from the law's realisation instead of
//! the closed forms of §8.
//!
//! Continuous: with C(s) = n_C/d_C (the law's G_e − s·G_v over its common
//! denominator) and the plant P(s) = k_T/((τ_T s + 1)·(J s² + b_lin s + k_load))
//! (k_load = 0 without a load, model.md §13), the closed-loop characteristic
//! polynomial is
//!
//! ```text
//! p(s) = d_C(s)·(τ_T s + 1)·(J s² + b_lin s + k_load) + k·k_T·n_C(s)
//! ```
//!
//! (k the loop-gain factor), stable iff every root has Re < 0 (the roots
//! by the companion matrix's eigenvalues; degree ≤ 3 + 4). Sampled: the
//! law discretised as the preset says and its states appended to the
//! closed-loop matrix M ([`SampledLinearLoop::closed_loop_matrix_of`]),
//! stable iff ρ(M) < 1. Boundaries in one gain are found by a log-spaced
//! scan (eight points a decade over ±6 decades about the PD's boundary)
//! and bisection of each edge, as the sampled PD's are.

use super::{bisect_sign, Form, LinearLoop};
use crate::linear::sampled::{KdRange, SampledLinearLoop};
use crate::model::controller::Law;
use crate::model::realisation::{multiply, padded, roots, LinearController};
use nalgebra::{Complex, DMatrix};

/// Points a decade of the boundary scans.
const PER_DECADE: i32 = 8;
/// Decades scanned each side of the reference.
const DECADES: i32 = 6;

/// ρ(M).
fn spectral_radius(m: &DMatrix<f64>) -> f64 {
    m.complex_eigenvalues()
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max)
}

/// `reference`·10^(k/8) for k over ±6 decades, ascending.
fn log_grid(reference: f64) -> impl Iterator<Item = f64> {
    (-DECADES * PER_DECADE..=DECADES * PER_DECADE)
        .map(move |k| reference * 10f64.powf(f64::from(k) / f64::from(PER_DECADE)))
}

/// The first edge where `stable` changes from `from` along `grid`
/// (starting at `start`), bisected: (last point on the `from` side, edge).
fn first_change(
    stable: &impl Fn(f64) -> bool,
    from: bool,
    start: f64,
    grid: impl Iterator<Item = f64>,
) -> Option<f64> {
    let mut inside = start;
    for x in grid.filter(|&x| x > start) {
        if stable(x) != from {
            let f = |y: f64| if stable(y) == from { -1.0 } else { 1.0 };
            return Some(bisect_sign(f, inside, x));
        }
        inside = x;
    }
    None
}

/// The upper edge of the first stable kp interval of a log-spaced scan
/// about `reference` (1 A/rad when it is not positive and finite); `None`
/// when no kp of the scan is stable, infinite when no edge follows.
pub(super) fn kp_scan(stable: &impl Fn(f64) -> bool, reference: f64) -> Option<f64> {
    let reference = reference_or(reference, 1.0);
    let first = log_grid(reference).find(|&kp| stable(kp))?;
    Some(first_change(stable, true, first, log_grid(reference)).unwrap_or(f64::INFINITY))
}

/// A positive finite reference, or `fallback`.
fn reference_or(value: f64, fallback: f64) -> f64 {
    if value > 0.0 && value.is_finite() {
        value
    } else {
        fallback
    }
}

impl LinearLoop {
    /// The law discretised on the sampled loop of `analysis`; `None` for
    /// the PD (which the sampled analysis closes itself).
    pub(super) fn discrete_law(&self, analysis: &SampledLinearLoop) -> Option<LinearController> {
        let c = &self.controller;
        let discretise = || {
            let ts = analysis.sampled_loop().sample_period_s;
            (!c.is_pd()).then(|| c.linear().discretise(c, ts, c.discretisation))
        };
        match &self.form {
            // The law depends on Ts alone, which every analysis of this loop shares.
            Form::Sampled { discrete, .. } => discrete
                .get_or_init(|| discretise().map(Box::new))
                .as_deref()
                .copied(),
            Form::Continuous => discretise(),
        }
    }

    /// Whether the sampled loop of `analysis` closed by the discrete `law`
    /// is stable: ρ(M) < 1.
    pub(super) fn law_stable_on(analysis: &SampledLinearLoop, law: &LinearController) -> bool {
        spectral_radius(&analysis.closed_loop_matrix_of(law, true)) < 1.0
    }

    /// p(s) with the loop gain scaled by `factor`, highest power first.
    pub fn characteristic_polynomial(&self, factor: f64) -> Vec<f64> {
        let l = &self.plant;
        let (numerator, denominator) = self.controller.polynomials().loop_transfer();
        let k = l.load_stiffness_n_m_per_rad();
        let plant = [
            l.tau_t_s * l.inertia_kg_m2,
            l.tau_t_s * l.b_lin_n_m_s + l.inertia_kg_m2,
            l.b_lin_n_m_s + l.tau_t_s * k,
            k,
        ];
        let mut p = multiply(&denominator, &plant);
        let n = padded(&numerator, p.len());
        for (c, v) in p.iter_mut().zip(n) {
            *c += factor * l.k_t_n_m_per_a * v;
        }
        p
    }

    /// The closed-loop matrix of the sampled loop with the law's gain
    /// scaled by `factor`.
    fn general_matrix(&self, analysis: &SampledLinearLoop, factor: f64) -> DMatrix<f64> {
        let law = self
            .discrete_law(analysis)
            .expect("a law other than the PD");
        analysis.closed_loop_matrix_of(&law.scaled(factor), true)
    }

    pub(super) fn general_stable(&self, factor: f64) -> bool {
        match &self.form {
            Form::Continuous => {
                let p = self.characteristic_polynomial(factor);
                // A vanishing leading coefficient or a root at 0 is not stable.
                p[0] != 0.0
                    && p.last().is_some_and(|c| *c != 0.0)
                    && roots(&p).iter().all(|r| r.re < 0.0)
            }
            Form::Sampled { analysis, .. } => {
                spectral_radius(&self.general_matrix(analysis, factor)) < 1.0
            }
        }
    }

    pub(super) fn general_poles_per_s(&self, factor: f64) -> Vec<Complex<f64>> {
        match &self.form {
            Form::Continuous => roots(&self.characteristic_polynomial(factor)),
            Form::Sampled { analysis, .. } => {
                let ts = analysis.sampled_loop().sample_period_s;
                self.general_matrix(analysis, factor)
                    .complex_eigenvalues()
                    .iter()
                    .filter(|z| z.norm() > 0.0)
                    .map(|z| z.ln() / ts)
                    .collect()
            }
        }
    }

    /// The PD at these gains (the scans' reference), `None` when its rest
    /// is refused.
    fn pd_loop(&self) -> Option<LinearLoop> {
        self.with_controller(crate::model::controller::Controller::pd(
            self.controller.kp_a_per_rad,
            self.controller.kd_a_s_per_rad,
        ))
        .ok()
    }

    /// The stable kd interval at this kp and the law's other values: the
    /// first stable kd of the scan (or 0) and the next edge above it.
    pub(super) fn scanned_kd_range(&self) -> Option<KdRange> {
        let reference = reference_or(
            self.pd_loop()
                .and_then(|l| l.kd_range())
                .map_or(f64::NAN, |r| r.kd_min),
            0.01,
        );
        let stable = |kd: f64| {
            self.with_gains(self.controller.kp_a_per_rad, kd)
                .is_ok_and(|l| l.stable())
        };
        let kd_min = if stable(0.0) {
            0.0
        } else {
            first_change(&stable, false, 0.0, log_grid(reference))?
        };
        let start = if kd_min == 0.0 {
            0.0
        } else {
            kd_min * (1.0 + 1e-9)
        };
        let kd_max =
            first_change(&stable, true, start, log_grid(reference)).unwrap_or(f64::INFINITY);
        Some(KdRange { kd_min, kd_max })
    }

    /// kp_max at this kd and the law's other values: the upper edge of the
    /// first stable kp interval of the scan (an integrator also puts a
    /// lower edge under it); `None` when no kp of the scan is stable.
    pub(super) fn scanned_kp_max(&self) -> Option<f64> {
        let reference = self.pd_loop().and_then(|l| l.kp_max()).unwrap_or(f64::NAN);
        let stable = |kp: f64| {
            self.with_gains(kp, self.controller.kd_a_s_per_rad)
                .is_ok_and(|l| l.stable())
        };
        kp_scan(&stable, reference)
    }

    /// The largest integral gain ki (A/(rad·s)) of a PID that keeps its
    /// loop stable at its kp, kd and filter: `None` when the law is not a
    /// PID or no small ki is stable, infinite when the scan finds no edge.
    pub fn ki_max(&self) -> Option<f64> {
        let Law::Pid(pid) = self.controller.law else {
            return None;
        };
        let with_ki = |ki: f64| {
            let mut c = self.controller;
            c.law = Law::Pid(crate::model::controller::Pid {
                ki_a_per_rad_s: ki,
                ..pid
            });
            self.with_controller(c).is_ok_and(|l| l.stable())
        };
        // The scan is about kp·(the PD loop's slowest pole rate).
        let slowest = self
            .pd_loop()
            .map_or_else(Vec::new, |l| l.poles_per_s(1.0))
            .iter()
            .map(|p| -p.re)
            .filter(|r| *r > 0.0)
            .fold(f64::INFINITY, f64::min);
        let reference = reference_or(self.controller.kp_a_per_rad * slowest, 1.0);
        let mut grid = log_grid(reference);
        let first = grid.next()?;
        if !with_ki(first) {
            return None;
        }
        Some(first_change(&with_ki, true, first, grid).unwrap_or(f64::INFINITY))
    }
}
