//! The assumed waveform of a stick–slip cycle and its harmonics (model.md
//! §13): the link stands stuck at ±a and slides between the two along a
//! half cosine, the motion of the link on the loop's proportional spring
//! under a nearly constant push (the balance of [`super::hunting`]).
//!
//! In the phase φ = ω·t, with the slide lasting d ≤ π of each half period
//! (the stuck fraction is 1 − d/π), the first half period is
//!
//! ```text
//! θ(φ) = −a·cos(π·φ/d)   on [0, d)     (slide from −a to +a)
//! θ(φ) = +a              on [d, π)     (stuck)
//! ```
//!
//! and θ(φ + π) = −θ(φ): only odd harmonics. With the convention of
//! [`crate::linear::LinearLoop::controller_at`], θ = Σ_k Im(X_k·e^{jkφ}),
//! X_k = (2j/π)·∫₀^π θ·e^{−jkφ} dφ, in closed form below. The waveform is
//! continuous with a continuous slope, so X_k falls as 1/k³.

use nalgebra::Complex;
use std::f64::consts::PI;

/// The stick–slide waveform of unit amplitude (a = 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StickSlide {
    /// d: the slide's share of a half period, in phase, rad (0, π].
    pub slide_phase_rad: f64,
}

impl StickSlide {
    /// θ(φ)/a.
    pub fn position(&self, phi: f64) -> f64 {
        let d = self.slide_phase_rad;
        let p = phi.rem_euclid(2.0 * PI);
        let (half, sign) = if p < PI { (p, 1.0) } else { (p - PI, -1.0) };
        let x = if half < d {
            -(PI * half / d).cos()
        } else {
            1.0
        };
        sign * x
    }

    /// dθ/dφ / a on the slide [0, d).
    pub fn slope(&self, phi: f64) -> f64 {
        let q = PI / self.slide_phase_rad;
        q * (q * phi).sin()
    }

    /// X_k/a for odd k (0 for even k).
    pub fn harmonic(&self, k: usize) -> Complex<f64> {
        if k % 2 == 0 {
            return Complex::new(0.0, 0.0);
        }
        let (d, kf) = (self.slide_phase_rad, k as f64);
        let q = PI / d;
        // E(α) = ∫₀^d e^{jαφ} dφ.
        let e = |alpha: f64| {
            if (alpha * d).abs() < 1e-9 {
                Complex::new(d, 0.0)
            } else {
                (Complex::from_polar(1.0, alpha * d) - 1.0) / Complex::new(0.0, alpha)
            }
        };
        // ∫₀^d cos(qφ)·e^{−jkφ} dφ = ½·(E(q − k) + E(−q − k)).
        let slide = -0.5 * (e(q - kf) + e(-q - kf));
        // ∫_d^π e^{−jkφ} dφ.
        let stuck = (Complex::from_polar(1.0, -kf * d) - Complex::from_polar(1.0, -kf * PI))
            / Complex::new(0.0, kf);
        Complex::new(0.0, 2.0 / PI) * (slide + stuck)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_closed_form_harmonics_match_a_sampled_projection() {
        // The naive projection of θ(φ) on 10⁵ points against the closed
        // form, to 1e-8 (midpoint rule on a piecewise-smooth integrand).
        for d in [0.3, 1.2, PI] {
            let w = StickSlide { slide_phase_rad: d };
            for k in [1, 3, 5, 9] {
                let n = 100_000;
                let dp = 2.0 * PI / n as f64;
                let sum: Complex<f64> = (0..n)
                    .map(|i| {
                        let p = (i as f64 + 0.5) * dp;
                        w.position(p) * Complex::from_polar(1.0, -(k as f64) * p)
                    })
                    .sum();
                let want = Complex::new(0.0, 1.0 / PI) * sum * dp;
                let got = w.harmonic(k);
                assert!((got - want).norm() < 1e-8, "d {d} k {k}: {got} vs {want}");
            }
        }
    }

    #[test]
    fn the_series_rebuilds_the_waveform() {
        // 400 odd harmonics rebuild θ to 1e-6 (the tail falls as 1/k³).
        let w = StickSlide {
            slide_phase_rad: 0.8,
        };
        for p in [0.1, 0.5, 1.0, 2.5, 4.0] {
            let sum: f64 = (1..800)
                .step_by(2)
                .map(|k| (w.harmonic(k) * Complex::from_polar(1.0, k as f64 * p)).im)
                .sum();
            assert!((sum - w.position(p)).abs() < 1e-6, "φ {p}: {sum}");
        }
    }
}
