//! Dormand–Prince 5(4) with FSAL, PI step-size control and Hairer's
//! fourth-order continuous extension (the scheme of Hairer's DOPRI5).
//!
//! Coefficients: J. R. Dormand & P. J. Prince, "A family of embedded
//! Runge–Kutta formulae", J. Comp. Appl. Math. 6 (1980); dense output and
//! step control: Hairer, Nørsett & Wanner, *Solving ODEs I*, 2nd ed., II.4–II.6.

use super::{scaled_rms, Flow, IntegrationError, OdeSystem, Stats, Step, Tolerances};

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
// Fifth- minus fourth-order weights: the local error estimate.
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
// Continuous extension.
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

// Step-size controller (Hairer's defaults): safety factor, bounds on the
// change per step, and the PI exponents.
const SAFETY: f64 = 0.9;
const MIN_FACTOR: f64 = 0.2;
const MAX_FACTOR: f64 = 10.0;
const BETA: f64 = 0.04;
const EXPONENT: f64 = 0.2 - BETA * 0.75;

/// Where an integration stopped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome<const N: usize> {
    /// Time reached, s.
    pub time_s: f64,
    /// State there.
    pub state: [f64; N],
    /// True when the observer asked to stop before `t_end`.
    pub stopped_by_observer: bool,
    /// Last accepted step size, s (a good first step for a continuation).
    pub last_step_s: f64,
}

#[inline]
fn axpy<const N: usize>(x: &[f64; N], h: f64, terms: &[(f64, &[f64; N])]) -> [f64; N] {
    let mut out = *x;
    for (k, o) in out.iter_mut().enumerate() {
        let mut sum = 0.0;
        for (a, v) in terms {
            sum += a * v[k];
        }
        *o += h * sum;
    }
    out
}

/// Hairer's starting-step heuristic (one extra evaluation).
fn initial_step<const N: usize, S: OdeSystem<N>>(
    system: &S,
    t0: f64,
    x0: &[f64; N],
    f0: &[f64; N],
    span: f64,
    tol: &Tolerances<N>,
    stats: &mut Stats,
) -> f64 {
    let d0 = scaled_rms(x0, x0, x0, tol);
    let d1 = scaled_rms(f0, x0, x0, tol);
    let h0 = if d0 < 1e-5 || d1 < 1e-5 {
        1e-6
    } else {
        0.01 * d0 / d1
    };
    let h0 = h0.min(span).min(tol.max_step_s);
    let x1 = axpy(x0, h0, &[(1.0, f0)]);
    let f1 = system.derivative(t0 + h0, &x1);
    stats.rhs_evaluations += 1;
    let mut diff = [0.0; N];
    for k in 0..N {
        diff[k] = f1[k] - f0[k];
    }
    let d2 = scaled_rms(&diff, x0, x0, tol) / h0;
    let h1 = if d1.max(d2) <= 1e-15 {
        (h0 * 1e-3).max(1e-6)
    } else {
        (0.01 / d1.max(d2)).powf(0.2)
    };
    (100.0 * h0).min(h1).min(span).min(tol.max_step_s)
}

/// One trial step of size h from (t, x): the seven stages and the
/// fifth-order solution (FSAL: k7 is the derivative at the new point).
struct Trial<const N: usize> {
    t_new: f64,
    x_new: [f64; N],
    k1: [f64; N],
    k3: [f64; N],
    k4: [f64; N],
    k5: [f64; N],
    k6: [f64; N],
    k7: [f64; N],
}

impl<const N: usize> Trial<N> {
    /// The stages from k1 = f(t, x); `t_new` is t + h, or `t_end` exactly on
    /// the last step. Six evaluations of the right-hand side.
    #[inline]
    fn new<S: OdeSystem<N>>(
        system: &S,
        t: f64,
        x: &[f64; N],
        k1: [f64; N],
        h: f64,
        t_new: f64,
    ) -> Self {
        let k2 = system.derivative(t + C2 * h, &axpy(x, h, &[(A21, &k1)]));
        let k3 = system.derivative(t + C3 * h, &axpy(x, h, &[(A31, &k1), (A32, &k2)]));
        let k4 = system.derivative(
            t + C4 * h,
            &axpy(x, h, &[(A41, &k1), (A42, &k2), (A43, &k3)]),
        );
        let k5 = system.derivative(
            t + C5 * h,
            &axpy(x, h, &[(A51, &k1), (A52, &k2), (A53, &k3), (A54, &k4)]),
        );
        let k6 = system.derivative(
            t_new,
            &axpy(
                x,
                h,
                &[(A61, &k1), (A62, &k2), (A63, &k3), (A64, &k4), (A65, &k5)],
            ),
        );
        let x_new = axpy(
            x,
            h,
            &[(A71, &k1), (A73, &k3), (A74, &k4), (A75, &k5), (A76, &k6)],
        );
        let k7 = system.derivative(t_new, &x_new);
        Trial {
            t_new,
            x_new,
            k1,
            k3,
            k4,
            k5,
            k6,
            k7,
        }
    }

    /// The local error estimate: fifth- minus fourth-order solution.
    #[inline]
    fn error(&self, h: f64) -> [f64; N] {
        let Trial {
            k1,
            k3,
            k4,
            k5,
            k6,
            k7,
            ..
        } = self;
        let mut error = [0.0; N];
        for k in 0..N {
            error[k] =
                h * (E1 * k1[k] + E3 * k3[k] + E4 * k4[k] + E5 * k5[k] + E6 * k6[k] + E7 * k7[k]);
        }
        error
    }

    /// The coefficients of the continuous extension from x (see [`Step`]).
    #[inline]
    fn dense_coefficients(&self, x: &[f64; N], h: f64) -> [[f64; N]; 4] {
        let Trial {
            x_new,
            k1,
            k3,
            k4,
            k5,
            k6,
            k7,
            ..
        } = self;
        let mut coefficients = super::hermite_coefficients(h, x, x_new, k1, k7);
        for k in 0..N {
            coefficients[3][k] =
                h * (D1 * k1[k] + D3 * k3[k] + D4 * k4[k] + D5 * k5[k] + D6 * k6[k] + D7 * k7[k]);
        }
        coefficients
    }
}

/// Integrates from (t0, x0) to t_end (> t0), calling `observer` after every
/// accepted step.
pub fn integrate<const N: usize, S: OdeSystem<N>>(
    system: &S,
    t0: f64,
    x0: [f64; N],
    t_end: f64,
    tol: &Tolerances<N>,
    stats: &mut Stats,
    mut observer: impl FnMut(&Step<N>) -> Flow,
) -> Result<Outcome<N>, IntegrationError> {
    let (mut t, mut x) = (t0, x0);
    let (mut k1, mut h) = start(system, t0, &x0, t_end, tol, stats)?;
    let mut control = StepControl::new();
    let mut accepted_here = 0u64;
    let mut last_step = h;

    while t < t_end {
        let min_step = check_progress(t, h, accepted_here, tol.max_steps)?;
        // Land exactly on t_end; stretch a step by up to 1 % rather than leave a sliver.
        let last = t + 1.01 * h >= t_end;
        if last {
            h = t_end - t;
        }

        let trial = Trial::new(system, t, &x, k1, h, if last { t_end } else { t + h });
        stats.rhs_evaluations += 6;
        let Trial {
            t_new, x_new, k7, ..
        } = trial;
        let err = scaled_rms(&trial.error(h), &x, &x_new, tol);
        if !err.is_finite() {
            // A non-finite trial is treated as a failed step; a collapse to the
            // minimum step then reports it.
            if !x_new.iter().all(|v| v.is_finite()) && h <= min_step * 2.0 {
                return Err(IntegrationError::NonFinite { time_s: t });
            }
            stats.rejected_steps += 1;
            h = control.failed(h);
            continue;
        }
        if err > 1.0 {
            stats.rejected_steps += 1;
            h = control.rejected(h, err);
            continue;
        }

        let step = Step::new(t, h, x, x_new, trial.dense_coefficients(&x, h));
        stats.steps += 1;
        accepted_here += 1;
        last_step = h;
        t = t_new;
        x = x_new;
        k1 = k7;
        if !x.iter().all(|v| v.is_finite()) {
            return Err(IntegrationError::NonFinite { time_s: t });
        }
        if observer(&step).is_break() {
            return Ok(Outcome {
                time_s: t,
                state: x,
                stopped_by_observer: true,
                last_step_s: last_step,
            });
        }
        h = control.accepted(h, err, tol.max_step_s);
    }
    Ok(Outcome {
        time_s: t,
        state: x,
        stopped_by_observer: false,
        last_step_s: last_step,
    })
}

/// f(t0, x0) and the first step size, s; refused when either is not finite.
fn start<const N: usize, S: OdeSystem<N>>(
    system: &S,
    t0: f64,
    x0: &[f64; N],
    t_end: f64,
    tol: &Tolerances<N>,
    stats: &mut Stats,
) -> Result<([f64; N], f64), IntegrationError> {
    let k1 = system.derivative(t0, x0);
    stats.rhs_evaluations += 1;
    if !x0.iter().chain(k1.iter()).all(|v| v.is_finite()) {
        return Err(IntegrationError::NonFinite { time_s: t0 });
    }
    let span = t_end - t0;
    let h = match tol.initial_step_s {
        Some(h) if h > 0.0 => h.min(span).min(tol.max_step_s),
        _ => initial_step(system, t0, x0, &k1, span, tol, stats),
    };
    Ok((k1, h))
}

/// Refuses to go on past the step limit or with a step below the floor at
/// t; returns that floor, s.
pub(crate) fn check_progress(
    t: f64,
    h: f64,
    accepted: u64,
    max_steps: u64,
) -> Result<f64, IntegrationError> {
    if accepted >= max_steps {
        return Err(IntegrationError::TooManySteps {
            time_s: t,
            max_steps,
        });
    }
    let min_step = 16.0 * f64::EPSILON * t.abs().max(1.0);
    if h < min_step {
        return Err(IntegrationError::StepSizeTooSmall {
            time_s: t,
            step_s: h,
        });
    }
    Ok(min_step)
}

/// Hairer's PI step-size controller.
struct StepControl {
    /// ln of the last accepted error norm (Hairer's facold).
    ln_previous_error: f64,
    /// Whether the last trial was rejected (then the step may not grow).
    last_rejected: bool,
}

impl StepControl {
    fn new() -> Self {
        StepControl {
            ln_previous_error: 1e-4_f64.ln(),
            last_rejected: false,
        }
    }

    /// The step after accepting one of size `h` with error norm `err` ≤ 1.
    #[inline]
    fn accepted(&mut self, h: f64, err: f64, max_step_s: f64) -> f64 {
        // err^EXPONENT / previous^BETA from one ln and one exp: two powf
        // calls per step were a tenth of the run time.
        let ln_err = err.max(f64::MIN_POSITIVE).ln();
        let factor = ((EXPONENT * ln_err - BETA * self.ln_previous_error).exp() / SAFETY)
            .clamp(1.0 / MAX_FACTOR, 1.0 / MIN_FACTOR);
        self.ln_previous_error = ln_err.max(1e-4_f64.ln());
        let mut h_new = (h / factor).min(max_step_s);
        if self.last_rejected {
            h_new = h_new.min(h);
        }
        self.last_rejected = false;
        h_new
    }

    /// The step after rejecting one of size `h` with error norm `err` > 1.
    #[inline]
    fn rejected(&mut self, h: f64, err: f64) -> f64 {
        let fac11 = (EXPONENT * err.max(f64::MIN_POSITIVE).ln()).exp();
        self.last_rejected = true;
        h / (fac11 / SAFETY).min(1.0 / MIN_FACTOR)
    }

    /// The step after a trial whose error is not finite.
    #[inline]
    fn failed(&mut self, h: f64) -> f64 {
        self.last_rejected = true;
        h * MIN_FACTOR
    }
}
