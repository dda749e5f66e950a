//! Levenberg–Marquardt for a small weighted least-squares problem
//! (`docs/decisions/0003-levenberg-marquardt.md`): minimise Σ rᵢ(u)² over
//! u ∈ ℝⁿ, with the residuals already divided by their standard deviations.
//!
//! The damping is Marquardt's (a multiple μ of diag(JᵀJ), so the step does
//! not depend on the units of u) with Nielsen's update: after an accepted
//! step with gain ratio ρ, μ ← μ·max(1/3, 1 − (2ρ − 1)³); after a rejected
//! one, μ ← μ·ν, ν ← 2ν. A trial point where the problem cannot be
//! evaluated (here: a model with no cycle at some point) is a rejected step.

use nalgebra::{DMatrix, DVector};

/// A least-squares problem: residuals and their Jacobian in u.
pub trait Problem {
    /// Whatever one evaluation produces (residuals and any state worth
    /// reusing, such as warm starts).
    type Eval;
    /// The error of a failed evaluation.
    type Error;
    /// Evaluates at `u`, reusing `from` (the last accepted evaluation).
    fn evaluate(
        &self,
        u: &DVector<f64>,
        from: Option<&Self::Eval>,
    ) -> Result<Self::Eval, Self::Error>;
    /// The weighted residuals of an evaluation.
    fn residuals(eval: &Self::Eval) -> &DVector<f64>;
    /// ∂r/∂u at `u`, whose evaluation is `at`.
    fn jacobian(&self, u: &DVector<f64>, at: &Self::Eval) -> Result<DMatrix<f64>, Self::Error>;
}

/// Settings of the iteration.
#[derive(Debug, Clone, Copy)]
pub struct Settings {
    /// The most iterations (accepted or rejected steps).
    pub max_iterations: usize,
    /// Stop when the largest component of a proposed or an accepted step is
    /// below this.
    pub step_tolerance: f64,
    /// Stop when an accepted step lowers the cost by less than this fraction.
    pub cost_tolerance: f64,
    /// Largest step component (in u) of one iteration.
    pub max_step: f64,
}

/// Why the iteration stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Termination {
    /// The residuals vanish (to rounding): an exact fit.
    ZeroResidual,
    /// The step became smaller than the step tolerance.
    SmallStep,
    /// An accepted step lowered the cost by less than the cost tolerance.
    SmallDecrease,
    /// The iteration limit was reached.
    IterationLimit,
    /// No step lowered the cost, however strongly damped.
    NoDecrease,
}

impl Termination {
    /// Whether the iteration reached a minimum.
    pub fn converged(&self) -> bool {
        matches!(
            self,
            Termination::ZeroResidual | Termination::SmallStep | Termination::SmallDecrease
        )
    }
}

/// The result: the last accepted point, its evaluation and Jacobian.
pub struct Solution<E> {
    /// The last accepted point.
    pub u: DVector<f64>,
    /// Its evaluation.
    pub eval: E,
    /// ∂r/∂u there.
    pub jacobian: DMatrix<f64>,
    /// Iterations spent.
    pub iterations: usize,
    /// Why the iteration stopped (its `converged()` says whether it did).
    pub termination: Termination,
}

/// Minimises Σ r(u)² from `u0`, whose evaluation and Jacobian the caller
/// made (to check them first). An error evaluating a trial point only
/// rejects that step; one computing a Jacobian at an accepted point is
/// returned.
pub fn minimise<P: Problem>(
    problem: &P,
    u0: DVector<f64>,
    eval0: P::Eval,
    jacobian0: DMatrix<f64>,
    settings: &Settings,
) -> Result<Solution<P::Eval>, P::Error> {
    let (mut u, mut eval, mut jacobian) = (u0, eval0, jacobian0);
    let mut cost = P::residuals(&eval).norm_squared();
    // Marquardt's scaling makes μ dimensionless: μ = 1e-3 starts close to
    // Gauss–Newton.
    let mut mu = 1e-3;
    let mut nu = 2.0;
    for iteration in 0..settings.max_iterations {
        if cost <= 1e-24 * P::residuals(&eval).len() as f64 {
            return Ok(done(
                u,
                eval,
                jacobian,
                iteration,
                Termination::ZeroResidual,
            ));
        }
        let Some(step) = damped_step(&jacobian, P::residuals(&eval), mu, settings.max_step) else {
            return Ok(done(u, eval, jacobian, iteration, Termination::NoDecrease));
        };
        // A small step of a strongly damped iteration (after rejections) is
        // not a minimum; one of a nearly Gauss–Newton iteration is.
        if step.amax() < settings.step_tolerance && mu <= 1.0 {
            return Ok(done(u, eval, jacobian, iteration, Termination::SmallStep));
        }
        let trial_u = &u + &step;
        let trial = problem
            .evaluate(&trial_u, Some(&eval))
            .ok()
            .map(|e| (P::residuals(&e).norm_squared(), e))
            .filter(|(c, _)| c.is_finite() && *c < cost);
        let Some((trial_cost, trial)) = trial else {
            mu *= nu;
            nu *= 2.0;
            if mu > 1e20 {
                return Ok(done(u, eval, jacobian, iteration, Termination::NoDecrease));
            }
            continue;
        };
        let predicted = predicted_decrease(&jacobian, P::residuals(&eval), &step);
        let rho = (cost - trial_cost) / predicted.max(f64::MIN_POSITIVE);
        mu *= (1.0 - (2.0 * rho - 1.0).powi(3)).max(1.0 / 3.0);
        nu = 2.0;
        let decrease = (cost - trial_cost) / cost;
        (u, eval, cost) = (trial_u, trial, trial_cost);
        let small = step.amax() < settings.step_tolerance;
        jacobian = problem.jacobian(&u, &eval)?;
        if small {
            return Ok(done(
                u,
                eval,
                jacobian,
                iteration + 1,
                Termination::SmallStep,
            ));
        }
        if decrease < settings.cost_tolerance {
            return Ok(done(
                u,
                eval,
                jacobian,
                iteration + 1,
                Termination::SmallDecrease,
            ));
        }
    }
    let n = settings.max_iterations;
    Ok(done(u, eval, jacobian, n, Termination::IterationLimit))
}

fn done<E>(
    u: DVector<f64>,
    eval: E,
    jacobian: DMatrix<f64>,
    iterations: usize,
    termination: Termination,
) -> Solution<E> {
    Solution {
        u,
        eval,
        jacobian,
        iterations,
        termination,
    }
}

/// Solves (JᵀJ + μ·D)δ = −Jᵀr, D = diag(JᵀJ) (floored so that a column of
/// zeros still gets damped), and caps the largest component at `max_step`.
fn damped_step(j: &DMatrix<f64>, r: &DVector<f64>, mu: f64, max_step: f64) -> Option<DVector<f64>> {
    let jtj = j.transpose() * j;
    let floor = 1e-12 * jtj.diagonal().max().max(f64::MIN_POSITIVE);
    let mut a = jtj.clone();
    for k in 0..a.nrows() {
        a[(k, k)] += mu * jtj[(k, k)].max(floor);
    }
    let g = j.transpose() * r;
    let step = a.cholesky()?.solve(&(-g));
    if !step.iter().all(|v| v.is_finite()) {
        return None;
    }
    let largest = step.amax();
    Some(if largest > max_step {
        step * (max_step / largest)
    } else {
        step
    })
}

/// The decrease of Σr² the linearised model predicts for `step`.
fn predicted_decrease(j: &DMatrix<f64>, r: &DVector<f64>, step: &DVector<f64>) -> f64 {
    r.norm_squared() - (r + j * step).norm_squared()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rosenbrock's function as least squares, r = (10(u₂ − u₁²), 1 − u₁):
    /// the classic test of Moré, Garbow & Hillstrom (1981), problem 1, from
    /// (−1.2, 1); minimum 0 at (1, 1).
    struct Rosenbrock;

    impl Problem for Rosenbrock {
        type Eval = DVector<f64>;
        type Error = ();
        fn evaluate(&self, u: &DVector<f64>, _: Option<&DVector<f64>>) -> Result<DVector<f64>, ()> {
            Ok(DVector::from_vec(vec![
                10.0 * (u[1] - u[0] * u[0]),
                1.0 - u[0],
            ]))
        }
        fn residuals(eval: &DVector<f64>) -> &DVector<f64> {
            eval
        }
        fn jacobian(&self, u: &DVector<f64>, _: &DVector<f64>) -> Result<DMatrix<f64>, ()> {
            Ok(DMatrix::from_row_slice(
                2,
                2,
                &[-20.0 * u[0], 10.0, -1.0, 0.0],
            ))
        }
    }

    fn start<P: Problem<Error = ()>>(p: &P, u0: Vec<f64>, s: &Settings) -> Solution<P::Eval> {
        let u0 = DVector::from_vec(u0);
        let e = p.evaluate(&u0, None).unwrap();
        let j = p.jacobian(&u0, &e).unwrap();
        minimise(p, u0, e, j, s).unwrap()
    }

    fn settings() -> Settings {
        Settings {
            max_iterations: 200,
            step_tolerance: 1e-14,
            cost_tolerance: 0.0,
            max_step: 10.0,
        }
    }

    #[test]
    fn rosenbrock_converges_to_its_minimum() {
        let s = start(&Rosenbrock, vec![-1.2, 1.0], &settings());
        assert!(s.termination.converged(), "{:?}", s.termination);
        assert!(
            (s.u[0] - 1.0).abs() < 1e-10 && (s.u[1] - 1.0).abs() < 1e-10,
            "{}",
            s.u
        );
    }

    /// A line fitted to three points that do not lie on one: the minimum has
    /// a non-zero residual, and the normal equations give it in closed form.
    struct Line;

    impl Problem for Line {
        type Eval = DVector<f64>;
        type Error = ();
        fn evaluate(&self, u: &DVector<f64>, _: Option<&DVector<f64>>) -> Result<DVector<f64>, ()> {
            let data = [(0.0, 1.0), (1.0, 2.5), (2.0, 3.0)];
            Ok(DVector::from_iterator(
                3,
                data.iter().map(|(x, y)| u[0] + u[1] * x - y),
            ))
        }
        fn residuals(eval: &DVector<f64>) -> &DVector<f64> {
            eval
        }
        fn jacobian(&self, _: &DVector<f64>, _: &DVector<f64>) -> Result<DMatrix<f64>, ()> {
            Ok(DMatrix::from_row_slice(
                3,
                2,
                &[1.0, 0.0, 1.0, 1.0, 1.0, 2.0],
            ))
        }
    }

    #[test]
    fn a_linear_fit_matches_the_normal_equations() {
        let mut s = settings();
        s.cost_tolerance = 1e-15;
        let fit = start(&Line, vec![0.0, 0.0], &s);
        // Normal equations: slope = Sxy/Sxx = 2/2 = 1, intercept = ȳ − x̄ = 13/6 − 1.
        assert!((fit.u[1] - 1.0).abs() < 1e-9, "{}", fit.u);
        assert!((fit.u[0] - (13.0 / 6.0 - 1.0)).abs() < 1e-9, "{}", fit.u);
        assert!(fit.termination.converged());
    }
}
