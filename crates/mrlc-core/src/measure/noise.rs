//! The noise floor of a log: its random noise, estimated from the samples,
//! and its quantisation step (an encoder count, or the last printed
//! decimal), given or recognised from the samples (`docs/measurement.md` §2,
//! step 2).

use super::signal::quantile;

/// The noise of a log.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct NoiseFloor {
    /// The random noise, one σ, rad (0 when the samples hold none).
    pub random_rad: f64,
    /// The quantisation step q, rad (0 when the log is not quantised).
    pub quantum_rad: f64,
}

impl NoiseFloor {
    /// The noise floor, one σ, rad: the larger of the random noise and the
    /// quantisation's q/√12.
    pub(crate) fn rad(&self) -> f64 {
        self.random_rad.max(self.quantisation_std_rad())
    }

    /// q/√12, the standard deviation of a rounding error spread evenly over
    /// one step, rad.
    pub(crate) fn quantisation_std_rad(&self) -> f64 {
        self.quantum_rad / 12f64.sqrt()
    }

    /// Whether the random noise dithers the quantisation (σ ≥ q/2): its
    /// rounding errors are then independent from sample to sample and
    /// average out like the noise; without it a cycle's extremes are rounded
    /// the same way every cycle.
    pub(crate) fn dithered(&self) -> bool {
        self.random_rad >= 0.5 * self.quantum_rad
    }
}

/// The noise floor of `y(t)`; `quantum_rad` is the step when the caller
/// knows it (an encoder's counts per revolution), else it is recognised
/// from the samples ([`quantisation_step`], [`level_step`]).
///
/// Random noise: each sample's deviation r from the cubic through its two
/// neighbours on each side (Lagrange weights wₖ) has variance
/// (1 + Σwₖ²)·σ² for white noise, while a smooth signal contributes only
/// its fourth derivative times the spacing⁴; σ = 1.4826·median(|r|/√(1 + Σwₖ²)).
/// Corners and steps are rare enough not to move the median. The
/// quantisation's q/√12 can hide from r on a slow signal, whose samples
/// mostly repeat; [`NoiseFloor::rad`] is the larger of the two.
pub(crate) fn noise_floor(t: &[f64], y: &[f64], quantum_rad: Option<f64>) -> NoiseFloor {
    let deviations: Vec<f64> = (2..y.len().saturating_sub(2))
        .map(|i| {
            let nodes = [i - 2, i - 1, i + 1, i + 2];
            let mut predicted = 0.0;
            let mut weights_sq = 0.0;
            for &k in &nodes {
                let w: f64 = nodes
                    .iter()
                    .filter(|&&m| m != k)
                    .map(|&m| (t[i] - t[m]) / (t[k] - t[m]))
                    .product();
                predicted += w * y[k];
                weights_sq += w * w;
            }
            (y[i] - predicted).abs() / (1.0 + weights_sq).sqrt()
        })
        .collect();
    let random_rad = if deviations.is_empty() {
        0.0
    } else {
        1.4826 * quantile(&deviations, 0.5)
    };
    let quantum_rad = quantum_rad.unwrap_or_else(|| match quantisation_step(y) {
        0.0 => level_step(y),
        step => step,
    });
    NoiseFloor {
        random_rad,
        quantum_rad,
    }
}

/// Largest quantisation step recognised from the changes, as a fraction of
/// the signal's range.
const MAX_STEP_OF_RANGE: f64 = 0.05;

/// The step of a quantised signal (an encoder count), rad: the smallest
/// non-zero change between consecutive samples, if at least 90 % of the
/// changes are whole multiples of it and it is at most 5 % of the range; 0
/// for a signal that is not quantised.
pub(crate) fn quantisation_step(raw: &[f64]) -> f64 {
    let changes: Vec<f64> = raw
        .windows(2)
        .map(|w| (w[1] - w[0]).abs())
        .filter(|&d| d > 0.0)
        .collect();
    let step = changes.iter().copied().fold(f64::INFINITY, f64::min);
    let (high, low) = raw
        .iter()
        .fold((f64::MIN, f64::MAX), |(h, l), &v| (h.max(v), l.min(v)));
    // An encoder resolves a swing in many counts; a square wave's one jump
    // is not a quantum.
    if changes.is_empty() || !step.is_finite() || step > MAX_STEP_OF_RANGE * (high - low) {
        return 0.0;
    }
    let whole = changes
        .iter()
        .filter(|&&d| ((d / step) - (d / step).round()).abs() <= 0.01)
        .count();
    if whole as f64 >= 0.9 * changes.len() as f64 {
        step
    } else {
        0.0
    }
}

/// Fewest distinct levels for [`level_step`] to call a signal quantised (a
/// two-level square wave is not).
const MIN_LEVELS: usize = 3;

/// The step of a signal that takes only values on a lattice, rad: the
/// smallest gap between its distinct levels, if there are at least three
/// and every gap is a whole multiple of it (to 0.1 % of the step, plus the
/// rounding of the values); 0 otherwise. It recognises the encoder count of
/// a cycle only a few counts tall, whose changes are a large share of its
/// range ([`quantisation_step`] does not look there).
pub(crate) fn level_step(raw: &[f64]) -> f64 {
    let mut levels = raw.to_vec();
    levels.sort_by(f64::total_cmp);
    levels.dedup();
    if levels.len() < MIN_LEVELS {
        return 0.0;
    }
    let gaps: Vec<f64> = levels.windows(2).map(|w| w[1] - w[0]).collect();
    let step = gaps.iter().copied().fold(f64::INFINITY, f64::min);
    let largest = levels[0].abs().max(levels[levels.len() - 1].abs());
    let slack = 1e-3 * step + 8.0 * f64::EPSILON * largest;
    let on_lattice = gaps
        .iter()
        .all(|&g| (g - step * (g / step).round()).abs() <= slack);
    if step > 0.0 && on_lattice {
        step
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn levels_on_a_lattice_give_its_step_and_two_levels_do_not() {
        let q = 2.0 * std::f64::consts::PI / 4096.0;
        let staircase: Vec<f64> = [0, 1, 2, 1, 0, -1, -2, -1, 0, 2]
            .iter()
            .map(|&k| k as f64 * q)
            .collect();
        assert!((level_step(&staircase) / q - 1.0).abs() < 1e-12);
        // A missing level is still on the lattice.
        assert!((level_step(&[0.0, 2.0 * q, 3.0 * q]) / q - 1.0).abs() < 1e-12);
        assert_eq!(level_step(&[-1.0, 1.0, 1.0, -1.0]), 0.0);
        assert_eq!(level_step(&[0.0, 1.0, 2.5]), 0.0);
        let t: Vec<f64> = (0..100).map(|i| i as f64).collect();
        let sine: Vec<f64> = t.iter().map(|t| (0.1 * t).sin()).collect();
        assert_eq!(level_step(&sine), 0.0);
    }

    #[test]
    fn a_given_quantum_is_kept_and_an_undithered_one_is_said_so() {
        let t: Vec<f64> = (0..200).map(|i| i as f64 * 1e-3).collect();
        let q = 1e-3;
        let y: Vec<f64> = t
            .iter()
            .map(|&t| ((2.5e-3 * (2.0 * std::f64::consts::PI * t).sin()) / q).round() * q)
            .collect();
        let found = noise_floor(&t, &y, None);
        assert!((found.quantum_rad / q - 1.0).abs() < 1e-9, "{found:?}");
        assert!(!found.dithered());
        assert!((found.rad() - q / 12f64.sqrt()).abs() < 1e-15);
        let given = noise_floor(&t, &y, Some(0.5 * q));
        assert_eq!(given.quantum_rad, 0.5 * q);
    }
}
