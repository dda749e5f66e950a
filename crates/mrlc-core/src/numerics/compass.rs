//! Compass search (a derivative-free pattern search; Kolda, Lewis &
//! Torczon, SIAM Review 45, 2003): the largest value of a function over a
//! box, from a starting point. It steps ±h along each coordinate, keeps
//! the first better point, and halves every h when none is better; it stops
//! when every h is below a fraction of its side, or when the budget of
//! evaluations is spent. Why it is written here:
//! `docs/decisions/0005-robust-search.md`.

/// Where and how a compass search stops.
#[derive(Debug, Clone, PartialEq)]
pub struct CompassOptions {
    /// The box's lower corner.
    pub lows: Vec<f64>,
    /// The box's upper corner (each ≥ its low).
    pub highs: Vec<f64>,
    /// The first step along each coordinate.
    pub steps: Vec<f64>,
    /// The search has converged when every step is at most this fraction
    /// of its side.
    pub step_fraction: f64,
    /// The most evaluations.
    pub budget: usize,
}

/// The best point a compass search found.
#[derive(Debug, Clone, PartialEq)]
pub struct CompassResult {
    /// The point.
    pub point: Vec<f64>,
    /// The value there.
    pub value: f64,
    /// Evaluations spent (the start's not counted).
    pub evaluations: usize,
    /// Every step fell below its fraction of the side before the budget ran out.
    pub converged: bool,
}

/// The largest value of `f` over the box from `start` (where `f` is
/// `value`); a point where `f` cannot be evaluated (`None`) is passed over.
pub fn compass_maximise(
    mut f: impl FnMut(&[f64]) -> Option<f64>,
    start: Vec<f64>,
    value: f64,
    options: &CompassOptions,
) -> CompassResult {
    let (lows, highs) = (&options.lows, &options.highs);
    let mut h = options.steps.clone();
    let (mut point, mut best, mut used) = (start, value, 0);
    let coarse = |h: &[f64]| {
        h.iter()
            .zip(lows.iter().zip(highs))
            .any(|(s, (l, hi))| *s > options.step_fraction * (hi - l))
    };
    while used < options.budget && coarse(&h) {
        let mut moved = false;
        'axes: for d in 0..point.len() {
            for sign in [1.0, -1.0] {
                let mut trial = point.clone();
                trial[d] = (trial[d] + sign * h[d]).clamp(lows[d], highs[d]);
                if trial[d] == point[d] || used >= options.budget {
                    continue;
                }
                used += 1;
                let Some(v) = f(&trial) else {
                    continue;
                };
                if v > best {
                    (point, best, moved) = (trial, v, true);
                    break 'axes;
                }
            }
        }
        if !moved {
            h.iter_mut().for_each(|s| *s *= 0.5);
        }
    }
    CompassResult {
        converged: !coarse(&h),
        point,
        value: best,
        evaluations: used,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn options(budget: usize) -> CompassOptions {
        CompassOptions {
            lows: vec![-2.0, -2.0],
            highs: vec![2.0, 2.0],
            steps: vec![0.5, 0.5],
            step_fraction: 1e-6,
            budget,
        }
    }

    #[test]
    fn climbs_to_an_interior_maximum_and_to_a_corner() {
        // −(x − 0.3)² − (y + 1.1)², maximum 0 at (0.3, −1.1).
        let f = |p: &[f64]| Some(-(p[0] - 0.3).powi(2) - (p[1] + 1.1).powi(2));
        let r = compass_maximise(f, vec![0.0, 0.0], f(&[0.0, 0.0]).unwrap(), &options(10_000));
        assert!(r.converged);
        assert!((r.point[0] - 0.3).abs() < 1e-5 && (r.point[1] + 1.1).abs() < 1e-5);
        // A plane rises to the corner (2, 2).
        let g = |p: &[f64]| Some(p[0] + p[1]);
        let r = compass_maximise(g, vec![0.0, 0.0], 0.0, &options(10_000));
        assert_eq!(r.point, vec![2.0, 2.0]);
    }

    #[test]
    fn the_budget_is_kept_and_unevaluable_points_are_passed_over() {
        let f = |p: &[f64]| (p[0] < 1.0).then(|| p[0] + p[1]);
        let r = compass_maximise(f, vec![0.0, 0.0], 0.0, &options(7));
        assert_eq!(r.evaluations, 7);
        assert!(!r.converged);
        assert!(r.point[0] < 1.0);
    }
}
