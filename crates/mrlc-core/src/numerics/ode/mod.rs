//! Explicit Runge–Kutta integration of small autonomous-or-not systems
//! `ẋ = f(t, x)` with a fixed-size state `[f64; N]`.
//!
//! [`dopri5`] is the adaptive Dormand–Prince 5(4) pair with Hairer's
//! fourth-order dense output; [`rk4`] is the classic fixed-step method, the
//! slow and obviously correct reference; [`bs32`] is one Bogacki–Shampine
//! 3(2) step, for the sampled loop's short segments between events. Both hand every accepted step to a
//! caller's observer as a [`Step`], which interpolates inside the step, so
//! sampling at any rate and locating section crossings cost no extra
//! right-hand-side evaluations. Why this is written here rather than taken
//! from a crate: `docs/decisions/0001-integrator.md`.

pub mod bs32;
pub mod dopri5;
pub mod rk4;

use std::ops::ControlFlow;

/// A system of N first-order equations.
pub trait OdeSystem<const N: usize> {
    /// f(t, x).
    fn derivative(&self, time_s: f64, state: &[f64; N]) -> [f64; N];
}

/// Work done by an integration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub struct Stats {
    /// Accepted steps.
    pub steps: u64,
    /// Steps tried and rejected by the error control.
    pub rejected_steps: u64,
    /// Evaluations of the right-hand side f.
    pub rhs_evaluations: u64,
    /// Of the accepted steps, those taken by exact propagation, with no
    /// right-hand side to evaluate and no error to control (the sampled
    /// loop's post-yield segments; 0 elsewhere).
    #[serde(default)]
    pub exact_steps: u64,
}

impl std::ops::AddAssign for Stats {
    fn add_assign(&mut self, other: Stats) {
        self.steps += other.steps;
        self.rejected_steps += other.rejected_steps;
        self.rhs_evaluations += other.rhs_evaluations;
        self.exact_steps += other.exact_steps;
    }
}

/// Why an integration could not reach its end time.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IntegrationError {
    #[error("step size collapsed to {step_s:.3e} s at t = {time_s} s (the solution is not smooth enough for the tolerances, or it blows up)")]
    /// The step size fell below its floor.
    StepSizeTooSmall {
        /// Time reached, s.
        time_s: f64,
        /// The rejected step size, s.
        step_s: f64,
    },
    #[error("gave up at t = {time_s} s after {max_steps} steps (raise the step limit or loosen the tolerances)")]
    /// The step limit was reached.
    TooManySteps {
        /// Time reached, s.
        time_s: f64,
        /// The step limit.
        max_steps: u64,
    },
    #[error("the state became non-finite (NaN or infinite) at t = {time_s} s")]
    /// The state became NaN or infinite.
    NonFinite {
        /// Time of the step that produced it, s.
        time_s: f64,
    },
}

/// One accepted step from `t0` to `t0 + h`, with its continuous extension
///
/// ```text
/// x(t0 + θh) = r1 + θ(r2 + (1−θ)(r3 + θ(r4 + (1−θ)·r5)))
/// ```
///
/// (Hairer, Nørsett & Wanner, *Solving ODEs I*, II.6). With r5 = 0 this is
/// the cubic Hermite interpolant of the end values and slopes.
#[derive(Debug, Clone, Copy)]
pub struct Step<const N: usize> {
    /// Start of the step, s.
    pub t0: f64,
    /// Step size, s.
    pub h: f64,
    /// State at `t0`.
    pub x0: [f64; N],
    /// State at `t0 + h`.
    pub x1: [f64; N],
    coefficients: [[f64; N]; 4],
}

impl<const N: usize> Step<N> {
    /// Builds a step from its ends and the extension coefficients r2..r5.
    pub fn new(t0: f64, h: f64, x0: [f64; N], x1: [f64; N], coefficients: [[f64; N]; 4]) -> Self {
        Step {
            t0,
            h,
            x0,
            x1,
            coefficients,
        }
    }

    /// Cubic Hermite step from end values and end slopes f0, f1.
    pub fn hermite(
        t0: f64,
        h: f64,
        x0: [f64; N],
        x1: [f64; N],
        f0: &[f64; N],
        f1: &[f64; N],
    ) -> Self {
        Step::new(t0, h, x0, x1, hermite_coefficients(h, &x0, &x1, f0, f1))
    }

    /// End of the step, `t0 + h`, s.
    pub fn t1(&self) -> f64 {
        self.t0 + self.h
    }

    /// The interpolated state at `time_s` (meant for t0 ≤ t ≤ t0 + h).
    #[inline]
    pub fn state_at(&self, time_s: f64) -> [f64; N] {
        let theta = (time_s - self.t0) / self.h;
        let mut out = [0.0; N];
        for (k, value) in out.iter_mut().enumerate() {
            *value = self.component_at_fraction(k, theta);
        }
        out
    }

    /// Component k interpolated at fraction θ = (t − t0)/h of the step.
    #[inline]
    pub fn component_at_fraction(&self, k: usize, theta: f64) -> f64 {
        let [r2, r3, r4, r5] = &self.coefficients;
        let theta1 = 1.0 - theta;
        self.x0[k] + theta * (r2[k] + theta1 * (r3[k] + theta * (r4[k] + theta1 * r5[k])))
    }

    /// First time in (t0, t0 + h] where `g(x(t))` crosses zero in the given
    /// direction (`rising`: from negative to non-negative), located on the
    /// dense output to `time_tolerance_s`; checks only the end values' signs.
    pub fn crossing(
        &self,
        g: impl Fn(&[f64; N]) -> f64,
        rising: bool,
        time_tolerance_s: f64,
    ) -> Option<f64> {
        let (g0, g1) = (g(&self.x0), g(&self.x1));
        let crosses = if rising {
            g0 < 0.0 && g1 >= 0.0
        } else {
            g0 > 0.0 && g1 <= 0.0
        };
        if !crosses {
            return None;
        }
        let f = |t: f64| g(&self.state_at(t));
        Some(
            crate::numerics::roots::find_root(f, self.t0, self.t1(), g0, g1, time_tolerance_s)
                .value,
        )
    }
}

/// The first three coefficients of the continuous extension (see [`Step`])
/// of the cubic Hermite interpolant with end slopes f0, f1; the fourth,
/// zero for a cubic, carries a higher-order method's correction.
pub(crate) fn hermite_coefficients<const N: usize>(
    h: f64,
    x0: &[f64; N],
    x1: &[f64; N],
    f0: &[f64; N],
    f1: &[f64; N],
) -> [[f64; N]; 4] {
    let mut c = [[0.0; N]; 4];
    for k in 0..N {
        let diff = x1[k] - x0[k];
        let r3 = h * f0[k] - diff;
        c[0][k] = diff;
        c[1][k] = r3;
        c[2][k] = diff - h * f1[k] - r3;
    }
    c
}

/// The RMS over components of `v` scaled by atol + rtol·max(|x0|, |x1|):
/// an error estimate's size against the tolerances (≤ 1 accepts a step).
#[inline]
pub(crate) fn scaled_rms<const N: usize>(
    v: &[f64; N],
    x0: &[f64; N],
    x1: &[f64; N],
    tol: &Tolerances<N>,
) -> f64 {
    scaled_mean_square(v, x0, x1, tol).sqrt()
}

/// The square of [`scaled_rms`] (≤ 1 accepts a step; no square root).
#[inline]
pub(crate) fn scaled_mean_square<const N: usize>(
    v: &[f64; N],
    x0: &[f64; N],
    x1: &[f64; N],
    tol: &Tolerances<N>,
) -> f64 {
    let mut sum = 0.0;
    for k in 0..N {
        let scale = tol.atol[k] + tol.rtol * x0[k].abs().max(x1[k].abs());
        let r = v[k] / scale;
        sum += r * r;
    }
    sum / N as f64
}

/// Tolerances and limits of the adaptive integrator.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tolerances<const N: usize> {
    /// Relative tolerance per component (default 1e-8).
    pub rtol: f64,
    /// Absolute tolerance of each component, in its own unit (default 1e-10).
    pub atol: [f64; N],
    /// Largest step, s (default: unbounded).
    pub max_step_s: f64,
    /// Accepted-step limit per call (default 10 000 000).
    pub max_steps: u64,
    /// First step to try, s; `None` (the default) picks one from the
    /// problem (Hairer's heuristic, one extra evaluation).
    pub initial_step_s: Option<f64>,
}

impl<const N: usize> Default for Tolerances<N> {
    fn default() -> Self {
        Tolerances {
            rtol: 1e-8,
            atol: [1e-10; N],
            max_step_s: f64::INFINITY,
            max_steps: 10_000_000,
            initial_step_s: None,
        }
    }
}

/// Observer verdict after each step: go on, or stop here.
pub type Flow = ControlFlow<()>;
