//! The sampled loop between events with the fields in closed form.
//!
//! Between two events the coil current is the driver's lagged approach to
//! the held command, i(τ) = i_cmd + (i0 − i_cmd)·e^{−rτ} (r = 2π·f_drv; no
//! driver: i = i_cmd), so each field obeys a linear equation with a known
//! input, Ḣ = −λH + c·u(τ), u = |i| routed to the clutch of its sign. While
//! i keeps its sign (a segment is split where it crosses zero) that
//! equation has the exact solution
//!
//! ```text
//! H(τ) = H0·e^{−λτ} + c·a·(1 − e^{−λτ})/λ + c·b·(e^{−rτ} − e^{−λτ})/(λ − r)
//! ```
//!
//! with u = a + b·e^{−rτ}. Only the link's (θ, θ̇) is integrated, by one
//! Bogacki–Shampine 3(2) step per segment (split evenly when the error
//! control asks), the fields at the stages' times taken from the closed
//! form. The link's right-hand side depends on the fields and θ̇ only, not
//! on the current, so it is continuous across every event and each step's
//! last stage is the next one's first. Why: docs/decisions/0004.
//!
//! A segment over which the whole loop is linear (both clutches post-yield,
//! the linear yield law) is not integrated at all but propagated exactly
//! (`post_yield.rs`, decision 0006); the Bogacki–Shampine step takes the
//! rest.

use super::held::Held;
use super::post_yield::PostYield;
use super::record::{Sample, SimulationError};
use super::recorder::Recorder;
use crate::model::load::Load;
use crate::model::{Model, State, FIELD1, FIELD2, POSITION, VELOCITY};
use crate::numerics::ode::bs32::{self, NODES};
use crate::numerics::ode::dopri5::check_progress;
use crate::numerics::ode::{scaled_mean_square, IntegrationError, Stats, Step, Tolerances};
use crate::physics::actuator::Actuator;

/// One field's propagation factors at an offset τ into a span.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Factors {
    /// e^{−λτ}.
    decay: f64,
    /// (1 − e^{−λτ})/λ, s.
    gain_s: f64,
    /// (e^{−rτ} − e^{−λτ})/(λ − r), s (0 without a driver lag).
    lag_s: f64,
}

impl Factors {
    fn new(lambda_per_s: f64, rate_per_s: f64, tau_s: f64) -> Factors {
        let lag_s = if rate_per_s.is_finite() {
            // Symmetric in λ and r; this form neither overflows nor cancels.
            let slow = lambda_per_s.min(rate_per_s);
            let z = -(lambda_per_s - rate_per_s).abs() * tau_s;
            let phi1 = if z.abs() < 1e-9 {
                1.0 + 0.5 * z
            } else {
                z.exp_m1() / z
            };
            (-slow * tau_s).exp() * tau_s * phi1
        } else {
            0.0
        };
        Factors {
            decay: (-lambda_per_s * tau_s).exp(),
            gain_s: -(-lambda_per_s * tau_s).exp_m1() / lambda_per_s,
            lag_s,
        }
    }
}

/// The factors of both fields at the three stage offsets of a step of
/// length h, and e^{−rh}.
#[derive(Debug, Clone, Copy, PartialEq)]
struct StepFactors {
    step_s: f64,
    /// [stage 1..3][field].
    stages: [[Factors; 2]; 3],
    /// e^{−r·h} (0 without a driver lag).
    driver_decay: f64,
}

impl StepFactors {
    fn new(step_s: f64, lambda_per_s: [f64; 2], rate_per_s: f64) -> StepFactors {
        let mut stages = [[Factors::default(); 2]; 3];
        for (i, stage) in stages.iter_mut().enumerate() {
            for (j, f) in stage.iter_mut().enumerate() {
                *f = Factors::new(lambda_per_s[j], rate_per_s, NODES[i + 1] * step_s);
            }
        }
        StepFactors {
            step_s,
            stages,
            driver_decay: (-rate_per_s * step_s).exp(),
        }
    }
}

/// The fields over one step in which the current keeps its sign.
#[derive(Debug, Clone, Copy, PartialEq)]
struct FieldSpan {
    /// H at the step's start, A/m.
    start_a_m: [f64; 2],
    /// c·a: the steady part of c·u, A/(m·s).
    steady_a_m_s: [f64; 2],
    /// c·b: the part decaying as e^{−rτ}, A/(m·s).
    lagging_a_m_s: [f64; 2],
    lambda_per_s: [f64; 2],
}

impl FieldSpan {
    /// The span from t over h, where the current starts at `start_a` (its
    /// sign taken at the middle when it differs from the command's).
    fn new(
        model: &Model,
        held: &Held,
        (t, h): (f64, f64),
        (start_a, start_a_m): (f64, [f64; 2]),
    ) -> FieldSpan {
        let m = model.magnetic();
        let coil = if coil_positive(held, (t, h), start_a) {
            [1.0, 0.0]
        } else {
            [0.0, -1.0]
        };
        let gain = [m.c1_per_m_s * coil[0], m.c2_per_m_s * coil[1]];
        let lagging = start_a - held.command_a;
        FieldSpan {
            start_a_m,
            steady_a_m_s: [gain[0] * held.command_a, gain[1] * held.command_a],
            lagging_a_m_s: [gain[0] * lagging, gain[1] * lagging],
            lambda_per_s: [m.lambda1_per_s, m.lambda2_per_s],
        }
    }

    #[inline]
    fn at(&self, f: &[Factors; 2]) -> [f64; 2] {
        let field = |j: usize| {
            self.start_a_m[j] * f[j].decay
                + self.steady_a_m_s[j] * f[j].gain_s
                + self.lagging_a_m_s[j] * f[j].lag_s
        };
        [field(0), field(1)]
    }

    /// Ḣ at fields H where the driver's lag has decayed to `driver_decay`.
    #[inline]
    fn rates(&self, fields: [f64; 2], driver_decay: f64) -> [f64; 2] {
        let rate = |j: usize| {
            let lag = if self.lagging_a_m_s[j] == 0.0 {
                0.0
            } else {
                self.lagging_a_m_s[j] * driver_decay
            };
            -self.lambda_per_s[j] * fields[j] + self.steady_a_m_s[j] + lag
        };
        [rate(0), rate(1)]
    }
}

/// Whether the current drives clutch 1 over the step from t over h, where
/// it starts at `start_a` (its sign taken at the middle when it differs
/// from the command's).
#[inline]
fn coil_positive(held: &Held, (t, h): (f64, f64), start_a: f64) -> bool {
    if start_a * held.command_a >= 0.0 {
        start_a + held.command_a >= 0.0
    } else {
        held.current_at(t + 0.5 * h) >= 0.0
    }
}

/// The link's mechanics: θ̈ from the fields and θ̇ (the mechanical half of
/// [`crate::model::Plant::derivative`], which does not depend on the current).
#[derive(Debug, Clone, Copy)]
struct Link {
    actuator: Actuator,
    friction_n_m_s: f64,
    /// The loads on the link (model.md §13).
    load: Load,
    /// 1/J, 1/(kg·m²): a multiplication where a division would lie on the
    /// chain of dependent operations that sets a segment's latency.
    inverse_inertia_per_kg_m2: f64,
}

impl Link {
    fn new(model: &Model) -> Link {
        Link {
            actuator: *model.actuator(),
            friction_n_m_s: model.viscous_friction_n_m_s(),
            load: model.plant().load,
            inverse_inertia_per_kg_m2: 1.0 / model.inertia_kg_m2(),
        }
    }

    /// (θ̇, θ̈) at fields H and link state (θ, θ̇).
    #[inline]
    fn rates(&self, fields: [f64; 2], link: &[f64; 2]) -> [f64; 2] {
        let torque = self.actuator.torque(fields[0], fields[1], link[1]);
        [
            link[1],
            (torque.total_n_m()
                - self.friction_n_m_s * link[1]
                - self.load.torque_n_m(link[0], link[1]))
                * self.inverse_inertia_per_kg_m2,
        ]
    }
}

/// A step size's error-control factor from the square of its error norm
/// (third order).
///
/// A step that passed grows by 0.9·err^(−1/4) (three hardware square roots
/// of err²; the third-order exponent −1/3 would need a software cube root
/// on every segment, and the milder growth costs nothing when, as usual,
/// one step spans a segment); a failed one shrinks by 0.9·err^(−1/3).
#[inline]
fn step_factor(err_squared: f64) -> f64 {
    if err_squared <= 1.0 {
        (0.9 / err_squared.sqrt().sqrt().sqrt()).min(5.0)
    } else {
        (0.9 / err_squared.sqrt().cbrt()).max(0.2)
    }
}

/// The link's integrator across a sampled loop's segments.
pub(super) struct LinkIntegrator {
    link: Link,
    /// The exact propagation of post-yield segments (linear yield law).
    post_yield: Option<PostYield>,
    tolerances: Tolerances<2>,
    rate_per_s: f64,
    /// The step the error control would take next, s.
    preferred_step_s: f64,
    /// The factors of the last two step lengths (a delay that is not a
    /// multiple of Ts alternates two).
    cache: [Option<StepFactors>; 2],
    /// f of the link at the current (t, x): the next step's first stage.
    slope: Option<[f64; 2]>,
}

/// An accepted trial step: its end state and the slopes at both ends.
struct Trial {
    /// The state at the step's end.
    x1: State,
    /// ẋ at the start and at the end (the fields' exact).
    f0: State,
    f1: State,
    /// The link's slope at the end: the next step's first stage.
    link_slope: [f64; 2],
    /// The driver's current at the end, A.
    current_end_a: f64,
}

impl LinkIntegrator {
    /// An integrator of `model`'s link with the position/velocity
    /// tolerances of `tolerances` for a driver of lag rate `rate_per_s`
    /// (infinite: no driver lag).
    pub(super) fn new(
        model: &Model,
        tolerances: &Tolerances<4>,
        rate_per_s: f64,
    ) -> LinkIntegrator {
        LinkIntegrator {
            link: Link::new(model),
            post_yield: PostYield::new(model, rate_per_s),
            tolerances: Tolerances {
                rtol: tolerances.rtol,
                atol: [tolerances.atol[POSITION], tolerances.atol[VELOCITY]],
                max_step_s: f64::INFINITY,
                max_steps: tolerances.max_steps,
                initial_step_s: None,
            },
            rate_per_s,
            preferred_step_s: f64::INFINITY,
            cache: [None; 2],
            slope: None,
        }
    }

    /// Integrates from (t, x), where the driver's current is `current_a`,
    /// to `end` with the current `held`, handing each step to the
    /// recorder; returns the state reached, whether the recorder stopped
    /// the run, and the current there.
    pub(super) fn segment<S: FnMut(&Sample)>(
        &mut self,
        model: &Model,
        held: &Held,
        (t, x, current_a): (f64, State, f64),
        end: f64,
        stats: &mut Stats,
        recorder: &mut Recorder<'_, S>,
    ) -> Result<(State, bool, f64), SimulationError> {
        // Without a driver lag the current is the command from the instant
        // it is applied (the one carried in was the previous command's).
        let current_a = if held.rate_per_s.is_finite() {
            current_a
        } else {
            held.command_a
        };
        match current_zero_s(held, t, end) {
            Some(zero) => {
                let out = self.span(model, held, (t, x, current_a), zero, stats, recorder)?;
                if out.1 {
                    return Ok(out);
                }
                // The zero, exactly, for the sign of what follows.
                self.span(model, held, (zero, out.0, 0.0), end, stats, recorder)
            }
            // A piece split at a zero is new in length each time: a
            // matrix exponential for it would cost more than its steps.
            None => match self.exact_segment(held, (t, x, current_a), end, stats, recorder) {
                Some(out) => Ok(out),
                None => self.span(model, held, (t, x, current_a), end, stats, recorder),
            },
        }
    }

    /// The segment in one exact step, if the loop is post-yield at both
    /// its ends (`None`: integrate it).
    #[inline]
    fn exact_segment<S: FnMut(&Sample)>(
        &mut self,
        held: &Held,
        (t, x, current_a): (f64, State, f64),
        end: f64,
        stats: &mut Stats,
        recorder: &mut Recorder<'_, S>,
    ) -> Option<(State, bool, f64)> {
        let h = end - t;
        let coil = coil_positive(held, (t, h), current_a);
        let step = self
            .post_yield
            .as_mut()?
            .step(&x, (current_a, held.command_a, coil), h)?;
        stats.steps += 1;
        stats.exact_steps += 1;
        self.slope = Some([step.f1[POSITION], step.f1[VELOCITY]]);
        let dense = Step::hermite(t, h, x, step.x1, &step.f0, &step.f1);
        let stopped = recorder.observe(&dense).is_break();
        Some((step.x1, stopped, step.current_end_a))
    }

    /// Integrates over a span in which the current keeps its sign, in
    /// equal steps no longer than the error control prefers.
    fn span<S: FnMut(&Sample)>(
        &mut self,
        model: &Model,
        held: &Held,
        (mut t, mut x, mut current_a): (f64, State, f64),
        end: f64,
        stats: &mut Stats,
        recorder: &mut Recorder<'_, S>,
    ) -> Result<(State, bool, f64), SimulationError> {
        while t < end {
            let remaining = end - t;
            // A branch, not arithmetic, for the usual single piece: the
            // next step need not wait for this one's error norm.
            let (pieces, h) = if remaining <= self.preferred_step_s * (1.0 + 1e-9) {
                (1.0, remaining)
            } else {
                let pieces = (remaining / self.preferred_step_s - 1e-9).ceil().max(1.0);
                (pieces, remaining / pieces)
            };
            check_progress(t, h, stats.steps, self.tolerances.max_steps)?;
            let Some(trial) = self.trial(model, held, (t, &x, current_a), h, stats)? else {
                continue;
            };
            let t1 = if pieces == 1.0 { end } else { t + h };
            let step = Step::hermite(t, t1 - t, x, trial.x1, &trial.f0, &trial.f1);
            stats.steps += 1;
            (t, x, current_a) = (t1, trial.x1, trial.current_end_a);
            self.slope = Some(trial.link_slope);
            if recorder.observe(&step).is_break() {
                return Ok((x, true, current_a));
            }
        }
        Ok((x, false, current_a))
    }

    /// One trial step of length h from (t, x): the step if the error
    /// control accepts it, `None` (and a shorter preferred step) if not.
    #[inline]
    fn trial(
        &mut self,
        model: &Model,
        held: &Held,
        (t, x, current_a): (f64, &State, f64),
        h: f64,
        stats: &mut Stats,
    ) -> Result<Option<Trial>, SimulationError> {
        let fields0 = [x[FIELD1], x[FIELD2]];
        let span = FieldSpan::new(model, held, (t, h), (current_a, fields0));
        let slot = self.factor_slot(model, h);
        let factors = self.cache[slot].as_ref().expect("filled by factor_slot");
        let stage_fields = [
            span.at(&factors.stages[0]),
            span.at(&factors.stages[1]),
            span.at(&factors.stages[2]),
        ];
        let link0 = [x[POSITION], x[VELOCITY]];
        let f0 = match self.slope {
            Some(f) => f,
            None => {
                stats.rhs_evaluations += 1;
                self.link.rates(fields0, &link0)
            }
        };
        self.slope = Some(f0);
        let s = bs32::step(
            |i, y| self.link.rates(stage_fields[i - 1], y),
            &link0,
            &f0,
            h,
        );
        stats.rhs_evaluations += 3;
        let err_squared = scaled_mean_square(&s.error, &link0, &s.x1, &self.tolerances);
        let fields1 = stage_fields[2];
        let x1 = [s.x1[0], s.x1[1], fields1[0], fields1[1]];
        if err_squared.is_nan() || err_squared > 1.0 {
            stats.rejected_steps += 1;
            if !x1.iter().all(|v| v.is_finite()) && h <= 32.0 * f64::EPSILON * t.abs().max(1.0) {
                return Err(IntegrationError::NonFinite { time_s: t }.into());
            }
            self.preferred_step_s = h * if err_squared.is_finite() {
                step_factor(err_squared)
            } else {
                0.2
            };
            return Ok(None);
        }
        self.preferred_step_s = h * step_factor(err_squared);
        if !x1.iter().all(|v| v.is_finite()) {
            return Err(IntegrationError::NonFinite { time_s: t }.into());
        }
        let (r0, r1) = (
            span.rates(fields0, 1.0),
            span.rates(fields1, factors.driver_decay),
        );
        Ok(Some(Trial {
            x1,
            f0: [f0[0], f0[1], r0[0], r0[1]],
            f1: [s.f1[0], s.f1[1], r1[0], r1[1]],
            link_slope: s.f1,
            current_end_a: held.command_a + (current_a - held.command_a) * factors.driver_decay,
        }))
    }

    /// The cache slot of the propagation factors of a step of length h:
    /// kept for the last two lengths, computed otherwise. Lengths within
    /// 1e-9 relative match (segments of one length differ in their last
    /// bits, the clock's times being rounded): the fields then differ from
    /// the exact ones by at most 1e-9·λh relative (about 1e-11 at 1 kHz),
    /// far below any tolerance.
    fn factor_slot(&mut self, model: &Model, h: f64) -> usize {
        for (slot, f) in self.cache.iter().enumerate() {
            if f.is_some_and(|f| (f.step_s - h).abs() <= 1e-9 * h) {
                return slot;
            }
        }
        let m = model.magnetic();
        let f = StepFactors::new(h, [m.lambda1_per_s, m.lambda2_per_s], self.rate_per_s);
        self.cache = [Some(f), self.cache[0]];
        0
    }
}

/// Where the driver's current crosses zero strictly inside (t, end), s, if
/// it does (at most once: it approaches the command monotonically).
fn current_zero_s(held: &Held, t: f64, end: f64) -> Option<f64> {
    // The current runs monotonically from start_a to the command: no zero
    // between two values of one sign.
    if !held.rate_per_s.is_finite() || held.start_a * held.command_a >= 0.0 {
        return None;
    }
    let (start, command) = (held.current_at(t), held.command_a);
    if start * command >= 0.0 {
        return None;
    }
    let zero = t + ((start - command) / -command).ln() / held.rate_per_s;
    let margin = 1e-9 * (end - t);
    (zero > t + margin && zero < end - margin).then_some(zero)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// H(τ) of Ḣ = −λH + c·(a + b·e^{−rτ}) by classical RK4 at 10⁴ steps:
    /// the slow, obviously correct check of the closed form.
    fn rk4_field(lambda: f64, rate: f64, (h0, ca, cb): (f64, f64, f64), tau: f64) -> f64 {
        let f = |s: f64, h: f64| {
            let lag = if rate.is_finite() {
                cb * (-rate * s).exp()
            } else {
                0.0
            };
            -lambda * h + ca + lag
        };
        let n = 10_000;
        let dt = tau / n as f64;
        let mut h = h0;
        for i in 0..n {
            let s = i as f64 * dt;
            let k1 = f(s, h);
            let k2 = f(s + 0.5 * dt, h + 0.5 * dt * k1);
            let k3 = f(s + 0.5 * dt, h + 0.5 * dt * k2);
            let k4 = f(s + dt, h + dt * k3);
            h += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        }
        h
    }

    #[test]
    fn the_closed_form_fields_match_a_fine_integration() {
        // (λ, r): the paper with a 500 Hz driver, λ = r exactly (the
        // removable singularity), a fast circuit behind a slow driver, and
        // no driver lag.
        let cases = [
            (7.69, 2.0 * std::f64::consts::PI * 500.0),
            (40.0, 40.0),
            (4000.0, 30.0),
            (7.69, f64::INFINITY),
        ];
        let (h0, ca, cb) = (800.0, 3.5e4 * 0.3, 3.5e4 * -0.2);
        for (lambda, rate) in cases {
            let cb = if rate.is_finite() { cb } else { 0.0 };
            for tau in [1e-4, 1e-3, 2e-2] {
                let f = Factors::new(lambda, rate, tau);
                let closed = h0 * f.decay + ca * f.gain_s + cb * f.lag_s;
                let fine = rk4_field(lambda, rate, (h0, ca, cb), tau);
                assert!(
                    (closed - fine).abs() <= 1e-10 * fine.abs().max(1.0),
                    "λ = {lambda}, r = {rate}, τ = {tau}: {closed} vs {fine}"
                );
            }
        }
    }

    #[test]
    fn the_lag_factor_is_continuous_through_lambda_equal_to_r() {
        let tau = 1e-3;
        let at = Factors::new(50.0, 50.0, tau).lag_s;
        // τ·e^{−λτ} at λ = r.
        assert!((at - tau * (-50.0 * tau).exp()).abs() < 1e-15);
        for eps in [1e-6, 1e-9, 1e-12] {
            let near = Factors::new(50.0, 50.0 * (1.0 + eps), tau).lag_s;
            assert!((near - at).abs() <= 1e-6 * at, "ε = {eps}: {near} vs {at}");
        }
    }
}
