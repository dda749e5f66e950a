//! The exact linear analysis of the sampled loop (model.md §11): the
//! continuous plant of §5 discretised exactly under a zero-order hold with
//! a delay, closed by the sampled PD law, and judged by the spectral radius
//! of the closed-loop matrix.
//!
//! Plant, with x = (θ, θ̇, T_y) and, when the driver lags, the actual coil
//! current i_a as a fourth state:
//!
//! ```text
//! θ̇ = θ̇,  J·θ̈ = −k_load·θ − b_lin·θ̇ + T_y,  Ṫ_y = −λ·T_y + k_T·λ·i_a
//! di_a/dt = 2π·f_drv·(u − i_a)        (no lag: i_a = u)
//! ```
//!
//! Delay d = m·Ts + δ (m ≥ 0 whole samples, 0 ≤ δ < Ts). The command i_k
//! computed at t_k is held on [t_k + d, t_{k+1} + d), so over [t_k, t_{k+1})
//! the plant sees i_{k−m−1} until t_k + δ and i_{k−m} after it:
//!
//! ```text
//! x_{k+1} = Φ·x_k + Γ1·i_{k−m−1} + Γ0·i_{k−m}
//! Φ = e^{A·Ts},  Γ0 = ∫_0^{Ts−δ} e^{As} ds B,  Γ1 = e^{A(Ts−δ)} ∫_0^δ e^{As} ds B
//! ```
//!
//! Φ and Γ come from the exponential of the augmented matrix
//! F = [[A, B], [0, 0]]: e^{F·h} = [[e^{A·h}, ∫_0^h e^{As} ds B], [0, 1]].
//! With δ = 0 one exponential, e^{F·Ts}, gives both Φ and Γ0 (Γ1 = 0);
//! with δ > 0 the sample splits at t_k + δ and the same augmented matrix is
//! exponentiated over each part, e^{F·Ts} = e^{F·(Ts−δ)}·e^{F·δ}.
//!
//! Controller (reference 0; quantisation and the current limit ignored, as
//! in any linearisation):
//!
//! ```text
//! v_k = θ̇(t_k)  |  (θ_k − θ_{k−1})/Ts
//! v̄_k = a·v̄_{k−1} + (1 − a)·v_k     (a = SampledLoop::filter_pole(); no filter: v̄ = v)
//! i_k = −kp·θ_k − kd·v̄_k
//! ```
//!
//! The closed loop's state is x̃_k = (x_k, θ_{k−1} if differenced,
//! v̄_{k−1} if filtered, i_{k−1} … i_{k−H}) with H = m + [δ > 0] commands in
//! flight, and x̃_{k+1} = M·x̃_k. The origin is stable iff ρ(M) < 1. kp = 0
//! leaves the position free (an eigenvalue 1): never stable, as in §8.
//! Under a load (model.md §13) every state is measured from the loaded rest
//! (θ_eq, T_y = τ_load(θ_eq), the commands i_eq) and the plant carries the
//! rest's k_T and k_load, so the same M judges the rest's stability.
//!
//! ```
//! use mrlc_core::linear::sampled::SampledLinearLoop;
//! use mrlc_core::prelude::*;
//!
//! let mut preset = Preset::paper();
//! preset.controller.sample_period_s = Some(0.001);
//! let model = preset.model()?;
//! let analysis = SampledLinearLoop::from_model(&model, Damping::Fluid)?.expect("sampled");
//! let range = analysis.kd_range(0.5).expect("a stable kd exists");
//! // Continuous exact kd_min at kp = 0.5 is 0.023845 (model.md §8); the
//! // 1 kHz hold raises it by about 1 % (docs/analysis.md).
//! assert!(range.kd_min > 0.023845 && range.kd_min < 1.02 * 0.023845);
//! assert!(range.kd_max > 1.0 && analysis.stable(0.5, 0.05));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use super::plant::{Damping, LinearModel, LinearModelError};
use crate::model::clock::{SampledLoop, VelocitySource};
use crate::model::controller::Controller;
use crate::model::realisation::LinearController;
use crate::model::Model;
use crate::numerics::roots::{bisect, Tolerance};
use nalgebra::{Complex, DMatrix, DVector};
use std::f64::consts::PI;

/// The exact discretisation of the plant over one sample (model.md §11).
#[derive(Debug, Clone, PartialEq)]
pub struct Discretisation {
    /// Φ = e^{A·Ts}, the plant's state transition over one sample.
    pub phi: DMatrix<f64>,
    /// Γ0: the effect of the command that starts at t_k + δ.
    pub gamma0: DVector<f64>,
    /// Γ1: the effect of the command still held on [t_k, t_k + δ) (zero when δ = 0).
    pub gamma1: DVector<f64>,
}

/// The continuous plant ẋ = A·x + B·u of the linear model, with the
/// driver's lag as a fourth state when it has one (x and u measured from
/// the rest the model is taken about, model.md §13).
pub fn continuous_plant(
    lin: &LinearModel,
    driver_bandwidth_hz: Option<f64>,
) -> (DMatrix<f64>, DVector<f64>) {
    let lambda = 1.0 / lin.tau_t_s;
    let n = if driver_bandwidth_hz.is_some() { 4 } else { 3 };
    let mut a = DMatrix::zeros(n, n);
    let mut b = DVector::zeros(n);
    a[(0, 1)] = 1.0;
    let stiffness = lin.load_stiffness_n_m_per_rad();
    if stiffness != 0.0 {
        a[(1, 0)] = -stiffness / lin.inertia_kg_m2;
    }
    a[(1, 1)] = -lin.b_lin_n_m_s / lin.inertia_kg_m2;
    a[(1, 2)] = 1.0 / lin.inertia_kg_m2;
    a[(2, 2)] = -lambda;
    match driver_bandwidth_hz {
        Some(f) => {
            let w = 2.0 * PI * f;
            a[(2, 3)] = lin.k_t_n_m_per_a * lambda;
            a[(3, 3)] = -w;
            b[3] = w;
        }
        None => b[2] = lin.k_t_n_m_per_a * lambda,
    }
    (a, b)
}

/// e^{A·h} and ∫_0^h e^{As} ds B from one exponential of [[A, B], [0, 0]]·h.
fn hold(a: &DMatrix<f64>, b: &DVector<f64>, h: f64) -> (DMatrix<f64>, DVector<f64>) {
    let n = a.nrows();
    let mut f = DMatrix::zeros(n + 1, n + 1);
    f.view_mut((0, 0), (n, n)).copy_from(&(a * h));
    f.view_mut((0, n), (n, 1)).copy_from(&(b * h));
    let e = f.exp();
    (
        e.view((0, 0), (n, n)).into_owned(),
        e.view((0, n), (n, 1)).column(0).into_owned(),
    )
}

/// The stable kd interval at one kp: ρ(M) < 1 for kd_min < kd < kd_max.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KdRange {
    /// Lower edge, A·s/rad (0 when kd = 0 is already stable).
    pub kd_min: f64,
    /// Upper edge, A·s/rad: too much derivative gain destabilises a sampled
    /// loop (infinite only if no such edge was found below the scan's end).
    pub kd_max: f64,
}

/// The linear sampled loop of one model (model.md §11).
#[derive(Debug, Clone, PartialEq)]
pub struct SampledLinearLoop {
    lin: LinearModel,
    sampled: SampledLoop,
    discretisation: Discretisation,
    whole_samples: usize,
}

/// Relative width at which the boundary bisections stop.
const BISECTION_RELATIVE_TOLERANCE: f64 = 1e-10;
/// Log-spaced scan points per decade of gain when bracketing an edge.
const SCAN_POINTS_PER_DECADE: usize = 24;
/// The scans cover this many decades below and above the reference gain.
const SCAN_DECADES: i32 = 6;

impl SampledLinearLoop {
    /// The analysis of `lin` sampled as `sampled` says.
    pub fn new(lin: &LinearModel, sampled: &SampledLoop) -> Self {
        let ts = sampled.sample_period_s;
        let (a, b) = continuous_plant(lin, sampled.driver_bandwidth_hz);
        // m whole samples and a fraction δ; the tolerance keeps d = 2·Ts
        // from reading as 1.999…·Ts.
        let ratio = sampled.delay_s / ts;
        let mut m = ratio.floor();
        if ratio - m > 1.0 - 1e-9 {
            m += 1.0;
        }
        let delta = (sampled.delay_s - m * ts).max(0.0);
        let delta = if delta < 1e-12 * ts { 0.0 } else { delta };
        let discretisation = if delta == 0.0 {
            let (phi, gamma0) = hold(&a, &b, ts);
            let gamma1 = DVector::zeros(b.len());
            Discretisation {
                phi,
                gamma0,
                gamma1,
            }
        } else {
            let (e_rest, gamma0) = hold(&a, &b, ts - delta);
            let (e_delta, g_delta) = hold(&a, &b, delta);
            Discretisation {
                phi: &e_rest * e_delta,
                gamma0,
                gamma1: e_rest * g_delta,
            }
        };
        SampledLinearLoop {
            lin: *lin,
            sampled: *sampled,
            discretisation,
            whole_samples: m as usize,
        }
    }

    /// The analysis of `model` with the chosen damping; `None` when its
    /// loop is continuous.
    pub fn from_model(model: &Model, damping: Damping) -> Result<Option<Self>, LinearModelError> {
        let Some(sampled) = model.clock().sampled() else {
            return Ok(None);
        };
        Ok(Some(Self::new(&LinearModel::new(model, damping)?, sampled)))
    }

    /// The plant's exact discretisation.
    pub fn discretisation(&self) -> &Discretisation {
        &self.discretisation
    }

    /// The linear model it discretises.
    pub fn linear_model(&self) -> &LinearModel {
        &self.lin
    }

    /// The sampled loop it analyses.
    pub fn sampled_loop(&self) -> &SampledLoop {
        &self.sampled
    }

    /// Commands in flight kept as states: m + 1 when δ > 0, else m.
    pub fn commands_in_flight(&self) -> usize {
        self.whole_samples + usize::from(self.discretisation.gamma1.iter().any(|&g| g != 0.0))
    }

    /// The closed-loop matrix M of x̃_{k+1} = M·x̃_k at gains kp (A/rad) and
    /// kd (A·s/rad) of the PD. State order: plant (θ, θ̇, T_y[, i_a]),
    /// θ_{k−1} if the velocity is differenced, v̄_{k−1} if filtered, then
    /// i_{k−1} … i_{k−H}.
    pub fn closed_loop_matrix(&self, kp: f64, kd: f64) -> DMatrix<f64> {
        self.closed_loop_matrix_of(&Controller::pd(kp, kd).linear(), true)
    }

    /// M with the discrete law `law` (model.md §12): its states follow the
    /// commands in flight. Without `command` the law's output is cut (M0 of
    /// the rank-one split M = M0 + b·cᵀ at the command).
    pub fn closed_loop_matrix_of(&self, law: &LinearController, command_on: bool) -> DMatrix<f64> {
        let d = &self.discretisation;
        let n = d.phi.nrows();
        let differenced = self.sampled.velocity == VelocitySource::Difference;
        let filtered = self.sampled.velocity_filter_hz.is_some();
        let theta_prev = n;
        let vbar_prev = n + usize::from(differenced);
        let first_command = vbar_prev + usize::from(filtered);
        let h = self.commands_in_flight();
        let first_state = first_command + h;
        let size = first_state + law.states();
        let ts = self.sampled.sample_period_s;
        let a = self.sampled.filter_pole();

        // v_k, v̄_k and i_k as rows over x̃_k.
        let mut velocity = DVector::<f64>::zeros(size);
        if differenced {
            velocity[0] = 1.0 / ts;
            velocity[theta_prev] = -1.0 / ts;
        } else {
            velocity[1] = 1.0;
        }
        let mut filtered_velocity = velocity * (1.0 - a);
        if filtered {
            filtered_velocity[vbar_prev] += a;
        }
        // i_k = C·x_c + D_e·(−θ_k) + D_v·v̄_k.
        let mut command = &filtered_velocity * law.d_v;
        command[0] -= law.d_e;
        for j in 0..law.states() {
            command[first_state + j] += law.c[j];
        }
        if !command_on {
            command.fill(0.0);
        }

        let mut m = DMatrix::<f64>::zeros(size, size);
        m.view_mut((0, 0), (n, n)).copy_from(&d.phi);
        let m_whole = self.whole_samples;
        // Γ0 multiplies i_{k−m} (i_k itself when m = 0), Γ1 i_{k−m−1}.
        let mut add_input = |gamma: &DVector<f64>, age: usize| {
            for r in 0..n {
                if age == 0 {
                    for c in 0..size {
                        m[(r, c)] += gamma[r] * command[c];
                    }
                } else {
                    m[(r, first_command + age - 1)] += gamma[r];
                }
            }
        };
        add_input(&d.gamma0, m_whole);
        if h > m_whole {
            add_input(&d.gamma1, m_whole + 1);
        }
        if differenced {
            m[(theta_prev, 0)] = 1.0;
        }
        if filtered {
            m.row_mut(vbar_prev)
                .copy_from(&filtered_velocity.transpose());
        }
        if h > 0 {
            m.row_mut(first_command).copy_from(&command.transpose());
            for j in 1..h {
                m[(first_command + j, first_command + j - 1)] = 1.0;
            }
        }
        // x_c,{k+1} = A·x_c + B_e·(−θ_k) + B_v·v̄_k.
        for r in 0..law.states() {
            let row = first_state + r;
            for j in 0..law.states() {
                m[(row, first_state + j)] = law.a[r][j];
            }
            m[(row, 0)] -= law.b_e[r];
            for c in 0..size {
                m[(row, c)] += law.b_v[r] * filtered_velocity[c];
            }
        }
        m
    }

    /// ρ(M), the largest eigenvalue modulus of the closed loop.
    pub fn spectral_radius(&self, kp: f64, kd: f64) -> f64 {
        self.closed_loop_matrix(kp, kd)
            .complex_eigenvalues()
            .iter()
            .map(|z| z.norm())
            .fold(0.0, f64::max)
    }

    /// Whether the origin is stable: ρ(M) < 1.
    pub fn stable(&self, kp: f64, kd: f64) -> bool {
        self.spectral_radius(kp, kd) < 1.0
    }

    /// The stable kd interval at `kp` (the first one above kd = 0), `None`
    /// when no kd is stable. Bracketed by a log-spaced scan about the
    /// continuous boundary, then each edge bisected on ρ − 1.
    pub fn kd_range(&self, kp: f64) -> Option<KdRange> {
        let stable = |kd: f64| self.stable(kp, kd);
        let reference = self.kd_reference(kp);
        let scan = log_scan(reference);
        let (lo, first) = if stable(0.0) {
            (None, 0.0)
        } else {
            let i = scan.iter().position(|&kd| stable(kd))?;
            (Some(if i == 0 { 0.0 } else { scan[i - 1] }), scan[i])
        };
        let kd_min = match lo {
            Some(lo) => bisect_edge(lo, first, |kd| !stable(kd)),
            None => 0.0,
        };
        let above = scan.iter().copied().filter(|&kd| kd > first);
        let mut last_stable = first;
        let mut kd_max = f64::INFINITY;
        for kd in above {
            if stable(kd) {
                last_stable = kd;
            } else {
                kd_max = bisect_edge(last_stable, kd, stable);
                break;
            }
        }
        Some(KdRange { kd_min, kd_max })
    }

    /// kp_max at `kd`: the loop is stable for 0 < kp < kp_max; `None` when
    /// no small kp is stable (kd outside the range that damps the velocity
    /// loop). Infinite if no edge was found below the scan's end.
    pub fn kp_max(&self, kd: f64) -> Option<f64> {
        let stable = |kp: f64| self.stable(kp, kd);
        let continuous = super::conditions::hurwitz_kp_max(&self.lin, kd);
        let reference = if continuous > 0.0 && continuous.is_finite() {
            continuous
        } else {
            1.0
        };
        let scan = log_scan(reference);
        let first = scan.iter().position(|&kp| stable(kp))?;
        let mut last_stable = scan[first];
        for &kp in &scan[first + 1..] {
            if stable(kp) {
                last_stable = kp;
            } else {
                return Some(bisect_edge(last_stable, kp, stable));
            }
        }
        Some(f64::INFINITY)
    }

    /// The scale about which the kd scan is centred: the continuous
    /// boundary, or the derivative gain J/(k_T·Ts) at which one sample's
    /// velocity feedback is of order one when that boundary is 0.
    fn kd_reference(&self, kp: f64) -> f64 {
        let continuous = super::conditions::hurwitz_kd_min(&self.lin, kp);
        if continuous > 0.0 {
            continuous
        } else {
            self.lin.inertia_kg_m2 / (self.lin.k_t_n_m_per_a * self.sampled.sample_period_s) * 1e-3
        }
    }
}

/// Gains log-spaced over ±[`SCAN_DECADES`] decades about `reference`, ascending.
fn log_scan(reference: f64) -> Vec<f64> {
    let points = 2 * SCAN_DECADES as usize * SCAN_POINTS_PER_DECADE;
    (0..=points)
        .map(|i| {
            let exponent = -SCAN_DECADES as f64 + i as f64 / SCAN_POINTS_PER_DECADE as f64;
            reference * 10f64.powf(exponent)
        })
        .collect()
}

/// The edge between `a` (where `at_a` holds) and `b` (where it does not),
/// bisected to [`BISECTION_RELATIVE_TOLERANCE`]; returns the midpoint.
fn bisect_edge(a: f64, b: f64, at_a: impl Fn(f64) -> bool) -> f64 {
    let tolerance = Tolerance::Relative(BISECTION_RELATIVE_TOLERANCE);
    bisect(at_a, a, b, tolerance, 200).value
}

/// The sampled PD's complex gain C(jω), A/rad, on a cycle θ = Im(X·e^{jωt})
/// whose current is i = −Im(C·X·e^{jωt}) (zero-order hold H, delay d,
/// velocity D, filter F, driver lag L):
///
/// ```text
/// C(jω) = [kp + kd·D(jω)·F(jω)]·H(jω)·e^{−jωd}·L(jω)
/// H = (1 − e^{−jωTs})/(jωTs) = e^{−jωTs/2}·sin(ωTs/2)/(ωTs/2)
/// D = jω (velocity "model")  or  (1 − e^{−jωTs})/Ts = jω·H ("difference")
/// F = (1 − a)/(1 − a·e^{−jωTs}), a = e^{−2π·f_c·Ts}  (1 without a filter)
/// L = 1/(1 + jω/(2π·f_drv))                         (1 without a lag)
/// ```
///
/// the usual describing-function view of a sampler and hold (the first
/// harmonic of the held staircase; the sampling's aliases and the clocking
/// of the cycle are ignored). Encoder quantisation and the current limit
/// are not in C.
pub fn controller_response(s: &SampledLoop, kp: f64, kd: f64, omega: f64) -> Complex<f64> {
    let [hold, velocity, filter, delay, driver] = sampled_elements_at(s, omega);
    (kp + kd * velocity * filter) * hold * delay * driver
}

/// [`controller_response`] of a discrete law (model.md §12): G_e(z) and
/// G_v(z) at z = e^{jωTs} in place of kp and −kd:
/// C = [G_e − G_v·D·F]·H·e^{−jωd}·L.
pub fn law_response(s: &SampledLoop, law: &LinearController, omega: f64) -> Complex<f64> {
    let [hold, velocity, filter, delay, driver] = sampled_elements_at(s, omega);
    let (g_e, g_v) = law.transfer_at(Complex::from_polar(1.0, omega * s.sample_period_s));
    (g_e - g_v * velocity * filter) * hold * delay * driver
}

/// H, D, F, e^{−jωd} and L of [`controller_response`] at ω.
fn sampled_elements_at(s: &SampledLoop, omega: f64) -> [Complex<f64>; 5] {
    let ts = s.sample_period_s;
    let half = 0.5 * omega * ts;
    // The hold in its cancellation-free form: 1 − e^{−2jx} = 2j·sin x·e^{−jx}.
    let sinc = if half == 0.0 { 1.0 } else { half.sin() / half };
    let hold = Complex::from_polar(sinc, -half);
    let jw = Complex::new(0.0, omega);
    let velocity = match s.velocity {
        VelocitySource::Model => jw,
        VelocitySource::Difference => jw * hold,
    };
    let a = s.filter_pole();
    let filter =
        Complex::new(1.0 - a, 0.0) / (Complex::new(1.0, 0.0) - Complex::from_polar(a, -omega * ts));
    let delay = Complex::from_polar(1.0, -omega * s.delay_s);
    let driver = s.driver_bandwidth_hz.map_or(Complex::new(1.0, 0.0), |f| {
        Complex::new(1.0, 0.0) / Complex::new(1.0, omega / (2.0 * PI * f))
    });
    [hold, velocity, filter, delay, driver]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::preset::Preset;

    use crate::model::clock::Driver;

    fn analysis(
        delay_s: f64,
        velocity: VelocitySource,
        filter_hz: Option<f64>,
        driver_hz: Option<f64>,
    ) -> SampledLinearLoop {
        let mut preset = Preset::paper();
        preset.controller.sample_period_s = Some(0.001);
        preset.controller.delay_s = Some(delay_s);
        preset.controller.velocity = velocity;
        preset.controller.velocity_filter_hz = filter_hz;
        preset.driver = driver_hz.map(|bandwidth_hz| Driver { bandwidth_hz });
        SampledLinearLoop::from_model(&preset.model().unwrap(), Damping::Fluid)
            .unwrap()
            .unwrap()
    }

    #[test]
    fn state_counts_follow_delay_velocity_filter_and_driver() {
        let a = analysis(0.0, VelocitySource::Model, None, None);
        assert_eq!(a.closed_loop_matrix(0.5, 0.03).nrows(), 3);
        let a = analysis(0.0025, VelocitySource::Difference, Some(100.0), Some(500.0));
        assert_eq!(a.commands_in_flight(), 3);
        assert_eq!(a.closed_loop_matrix(0.5, 0.03).nrows(), 4 + 1 + 1 + 3);
        let a = analysis(0.002, VelocitySource::Model, None, None);
        assert_eq!(a.commands_in_flight(), 2);
    }

    #[test]
    fn the_split_sample_composes_to_the_whole_one() {
        // e^{F·Ts} = e^{F·(Ts−δ)}·e^{F·δ}: Γ0 + Γ1 is the undelayed Γ.
        let whole = analysis(0.0, VelocitySource::Model, None, None);
        let split = analysis(0.0003, VelocitySource::Model, None, None);
        let (w, s) = (whole.discretisation(), split.discretisation());
        assert!((&w.phi - &s.phi).norm() < 1e-12 * w.phi.norm());
        let sum = &s.gamma0 + &s.gamma1;
        assert!((&w.gamma0 - sum).norm() < 1e-12 * w.gamma0.norm());
    }
}
