//! Bracketed scalar root finding: every root the core finds comes from
//! here, and says whether it converged.
//!
//! * [`find_root`]: a root of a continuous function in a sign-changing
//!   bracket (Illinois variant of regula falsi).
//! * [`bisect`]: the edge of a predicate (a stability test, a class) in a
//!   bracket whose ends disagree, by bisection.
//!
//! Both return a [`Root`]: the value, the iterations spent and whether the
//! bracket reached the tolerance within the iteration limit. Written here
//! because the needs are a bracketed root of a cheap function on a step of
//! the integrator and a bisection of a boolean test; see
//! `docs/decisions/0001-integrator.md`.

/// A root found in a bracket.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Root {
    /// The root (for [`bisect`], the midpoint of the last bracket).
    pub value: f64,
    /// Function or predicate evaluations spent.
    pub iterations: u32,
    /// The bracket reached the tolerance (or the function vanished)
    /// within the iteration limit.
    pub converged: bool,
}

/// The most iterations [`find_root`] spends.
pub const FIND_ROOT_MAX_ITERATIONS: u32 = 200;

/// A root of `f` in [a, b] given f(a) = fa and f(b) = fb of opposite signs
/// (or one of them zero), to an interval width of `tolerance`.
///
/// Illinois: regula falsi that halves the retained end's value whenever the
/// same end is kept twice, so convergence stays superlinear on convex pieces.
/// Returns the end with the smaller |f| when the bracket is narrow enough.
pub fn find_root(
    mut f: impl FnMut(f64) -> f64,
    mut a: f64,
    mut b: f64,
    mut fa: f64,
    mut fb: f64,
    tolerance: f64,
) -> Root {
    let exact = |value, iterations| Root {
        value,
        iterations,
        converged: true,
    };
    if fa == 0.0 {
        return exact(a, 0);
    }
    if fb == 0.0 {
        return exact(b, 0);
    }
    let mut side = 0i8;
    let mut iterations = 0;
    let mut converged = false;
    while iterations < FIND_ROOT_MAX_ITERATIONS {
        if (b - a).abs() <= tolerance {
            converged = true;
            break;
        }
        let mut c = (a * fb - b * fa) / (fb - fa);
        if !(c > a.min(b) && c < a.max(b)) {
            c = 0.5 * (a + b);
        }
        let fc = f(c);
        iterations += 1;
        if fc == 0.0 {
            return exact(c, iterations);
        }
        if (fc > 0.0) == (fb > 0.0) {
            b = c;
            fb = fc;
            if side == -1 {
                fa *= 0.5;
            }
            side = -1;
        } else {
            a = c;
            fa = fc;
            if side == 1 {
                fb *= 0.5;
            }
            side = 1;
        }
    }
    converged |= (b - a).abs() <= tolerance;
    Root {
        value: if fa.abs() < fb.abs() { a } else { b },
        iterations,
        converged,
    }
}

/// When a bisection stops.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Tolerance {
    /// The bracket is at most this wide.
    Absolute(f64),
    /// The bracket is at most this fraction of its larger end's magnitude.
    Relative(f64),
}

impl Tolerance {
    fn reached(&self, a: f64, b: f64) -> bool {
        match *self {
            Tolerance::Absolute(width) => (b - a).abs() <= width,
            Tolerance::Relative(fraction) => (b - a).abs() <= fraction * a.abs().max(b.abs()),
        }
    }
}

/// The edge of `holds` between `a` (where it holds) and `b` (where it does
/// not), by bisection until the bracket meets `tolerance` or `max_iterations`
/// evaluations are spent; the value is the last bracket's midpoint.
///
/// ```
/// use mrlc_core::numerics::roots::{bisect, Tolerance};
///
/// let edge = bisect(|x| x * x < 2.0, 0.0, 2.0, Tolerance::Relative(1e-12), 100);
/// assert!(edge.converged && (edge.value - 2f64.sqrt()).abs() < 1e-11);
/// ```
pub fn bisect(
    mut holds: impl FnMut(f64) -> bool,
    a: f64,
    b: f64,
    tolerance: Tolerance,
    max_iterations: u32,
) -> Root {
    match bisect_or_stop(|x| Some(holds(x)), a, b, tolerance, max_iterations) {
        Ok((root, _)) => root,
        Err(_) => unreachable!("a predicate that always answers never stops the bisection"),
    }
}

/// The bracket a bisection ended in: `holds` where the predicate held,
/// `fails` where it did not.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bracket {
    /// The end where the predicate holds.
    pub holds: f64,
    /// The end where it does not.
    pub fails: f64,
}

/// [`bisect`] with a predicate that may not answer (`None`, e.g. a run
/// that cannot be classified): the bisection stops there and returns the
/// bracket it had reached as the error. On success the last bracket comes
/// with the root.
pub fn bisect_or_stop(
    mut holds: impl FnMut(f64) -> Option<bool>,
    mut a: f64,
    mut b: f64,
    tolerance: Tolerance,
    max_iterations: u32,
) -> Result<(Root, Bracket), Bracket> {
    let mut iterations = 0;
    while !tolerance.reached(a, b) {
        if iterations == max_iterations {
            let root = Root {
                value: 0.5 * (a + b),
                iterations,
                converged: false,
            };
            return Ok((root, Bracket { holds: a, fails: b }));
        }
        let mid = 0.5 * (a + b);
        iterations += 1;
        match holds(mid) {
            Some(true) => a = mid,
            Some(false) => b = mid,
            None => return Err(Bracket { holds: a, fails: b }),
        }
    }
    let root = Root {
        value: 0.5 * (a + b),
        iterations,
        converged: true,
    };
    Ok((root, Bracket { holds: a, fails: b }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_roots_of_smooth_and_kinked_functions() {
        let r = find_root(|x| x * x - 2.0, 0.0, 2.0, -2.0, 2.0, 1e-14);
        assert!(r.converged);
        approx::assert_relative_eq!(r.value, 2f64.sqrt(), max_relative = 1e-13);
        let kink = |x: f64| if x < 0.3 { x - 0.3 } else { 10.0 * (x - 0.3) };
        let r = find_root(kink, 0.0, 1.0, kink(0.0), kink(1.0), 1e-13);
        approx::assert_abs_diff_eq!(r.value, 0.3, epsilon = 1e-12);
        let r = find_root(|x: f64| x.cos(), 0.0, 3.0, 1.0, 3f64.cos(), 1e-15);
        approx::assert_abs_diff_eq!(r.value, std::f64::consts::FRAC_PI_2, epsilon = 1e-14);
    }

    #[test]
    fn a_root_reports_its_work() {
        let r = find_root(|x| x * x * x - 2.0, 0.0, 2.0, -2.0, 6.0, 1e-12);
        assert!(
            r.converged && r.iterations > 3 && r.iterations < 60,
            "{r:?}"
        );
        // A zero at an end needs no evaluation.
        let r = find_root(|x| x, 0.0, 1.0, 0.0, 1.0, 1e-3);
        assert_eq!((r.value, r.iterations, r.converged), (0.0, 0, true));
    }

    #[test]
    fn bisection_reaches_either_tolerance_or_says_it_did_not() {
        let r = bisect(|x| x < 0.25, 0.0, 1.0, Tolerance::Absolute(1e-6), 100);
        assert!(r.converged && (r.value - 0.25).abs() < 1e-6);
        assert_eq!(r.iterations, 20);
        let r = bisect(|x| x < 0.25, 0.0, 1.0, Tolerance::Absolute(1e-6), 5);
        assert!(!r.converged && r.iterations == 5);
        // The edge of a decreasing predicate: `a` is where it holds.
        let r = bisect(|x| x > 3.0, 10.0, 0.0, Tolerance::Relative(1e-10), 200);
        assert!(r.converged && (r.value - 3.0).abs() < 1e-9);
        // A predicate that cannot answer stops it with the bracket it had.
        let stopped = bisect_or_stop(
            |x| (x <= 0.3 || x >= 0.45).then_some(x < 0.4),
            0.0,
            1.0,
            Tolerance::Absolute(1e-9),
            100,
        );
        let bracket = Bracket {
            holds: 0.25,
            fails: 0.5,
        };
        assert_eq!(stopped, Err(bracket));
    }
}
