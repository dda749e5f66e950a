//! Bracketed scalar root finding (Illinois variant of regula falsi).
//!
//! Written here because the only need is a bracketed root of a cheap,
//! continuous function on a step of the integrator; see
//! `docs/decisions/0001-integrator.md`.

/// A root of `f` in [a, b] given f(a) = fa and f(b) = fb of opposite signs
/// (or one of them zero), to an interval width of `tolerance`.
///
/// Illinois: regula falsi that halves the retained end's value whenever the
/// same end is kept twice, so convergence stays superlinear on convex pieces.
pub fn find_root(
    mut f: impl FnMut(f64) -> f64,
    mut a: f64,
    mut b: f64,
    mut fa: f64,
    mut fb: f64,
    tolerance: f64,
) -> f64 {
    if fa == 0.0 {
        return a;
    }
    if fb == 0.0 {
        return b;
    }
    let mut side = 0i8;
    for _ in 0..200 {
        if (b - a).abs() <= tolerance {
            break;
        }
        let mut c = (a * fb - b * fa) / (fb - fa);
        if !(c > a.min(b) && c < a.max(b)) {
            c = 0.5 * (a + b);
        }
        let fc = f(c);
        if fc == 0.0 {
            return c;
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
    if fa.abs() < fb.abs() {
        a
    } else {
        b
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_roots_of_smooth_and_kinked_functions() {
        let r = find_root(|x| x * x - 2.0, 0.0, 2.0, -2.0, 2.0, 1e-14);
        approx::assert_relative_eq!(r, 2f64.sqrt(), max_relative = 1e-13);
        let kink = |x: f64| if x < 0.3 { x - 0.3 } else { 10.0 * (x - 0.3) };
        let r = find_root(kink, 0.0, 1.0, kink(0.0), kink(1.0), 1e-13);
        approx::assert_abs_diff_eq!(r, 0.3, epsilon = 1e-12);
        let r = find_root(|x: f64| x.cos(), 0.0, 3.0, 1.0, 3f64.cos(), 1e-15);
        approx::assert_abs_diff_eq!(r, std::f64::consts::FRAC_PI_2, epsilon = 1e-14);
    }
}
