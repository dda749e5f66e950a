//! Describing functions of odd static nonlinearities (paper eqs. 15–17;
//! model.md §6, errata E3–E4).
//!
//! For an odd single-valued ψ driven by A·sin φ the describing function is the
//! first-harmonic gain
//!
//! ```text
//! N(A) = (1/(πA)) ∫₀^{2π} ψ(A sin φ)·sin φ dφ = (4/(πA)) ∫₀^{π/2} ψ(A sin φ)·sin φ dφ
//! ```
//!
//! (E3: the paper's eq. 15 omits the sin φ factor; this is the integral to
//! use). [`describing_function`] evaluates it numerically for any
//! [`OddNonlinearity`]: the quarter period is split at φₖ = asin(bₖ/A) for
//! every breakpoint bₖ < A, so each piece is smooth and Gauss–Legendre
//! converges geometrically (one rule across a kink would lose most of its
//! digits). The stated error is the difference between the n-point and the
//! 2n-point composite rules, the latter being the value returned.
//!
//! Two closed forms (E4) check it: [`ContinuousDeadZone`], the describing
//! function that the paper's eqs. 16–17 actually give, and [`SwitchedGain`],
//! ψ exactly as printed in eq. 14.

use crate::numerics::quadrature::GaussLegendre;
use serde::{Deserialize, Serialize};
use std::f64::consts::{FRAC_PI_2, PI};
use std::sync::OnceLock;

/// An odd static nonlinearity y = ψ(x), ψ(−x) = −ψ(x).
pub trait OddNonlinearity {
    /// ψ(x) for x ≥ 0 (the odd extension is implied).
    fn output(&self, input: f64) -> f64;
    /// The inputs x > 0 where ψ has a kink or a jump, in any order.
    fn breakpoints(&self) -> Vec<f64>;
}

/// How to evaluate a describing function numerically.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct DescribingOptions {
    /// Gauss–Legendre nodes per smooth piece of the quarter period in the
    /// coarse rule; the returned value uses twice as many. Default 8.
    pub nodes_per_piece: usize,
}

impl Default for DescribingOptions {
    fn default() -> Self {
        DescribingOptions { nodes_per_piece: 8 }
    }
}

/// A describing-function value and its numerical error.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DescribingValue {
    /// N(A), in the nonlinearity's output unit per input unit.
    pub gain: f64,
    /// |N(2n nodes) − N(n nodes)|: an upper estimate of the error of `gain`.
    pub error_estimate: f64,
}

/// A pair of Gauss–Legendre rules (n and 2n nodes), built once.
#[derive(Debug, Clone)]
pub struct DescribingRules {
    coarse: GaussLegendre,
    fine: GaussLegendre,
}

impl DescribingRules {
    /// The coarse and fine Gauss–Legendre rules the options ask for (the
    /// default pair is built once and shared).
    pub fn new(options: &DescribingOptions) -> Self {
        // Building a rule costs tens of microseconds (Newton on Pₙ), more
        // than a whole prediction otherwise; the default pair is built once.
        static DEFAULT: OnceLock<DescribingRules> = OnceLock::new();
        let n = options.nodes_per_piece.max(1);
        let build = || DescribingRules {
            coarse: GaussLegendre::new(n),
            fine: GaussLegendre::new(2 * n),
        };
        if n == DescribingOptions::default().nodes_per_piece {
            DEFAULT.get_or_init(build).clone()
        } else {
            build()
        }
    }

    /// The (n-point, 2n-point) rules.
    pub fn pair(&self) -> (&GaussLegendre, &GaussLegendre) {
        (&self.coarse, &self.fine)
    }

    /// N(A) of `nonlinearity` at amplitude `amplitude` (> 0; N(0) is taken
    /// as the limit of small amplitude, evaluated at a tiny A).
    pub fn evaluate(&self, nonlinearity: &impl OddNonlinearity, amplitude: f64) -> DescribingValue {
        let a = amplitude.abs().max(f64::MIN_POSITIVE.sqrt());
        let mut cuts: Vec<f64> = nonlinearity
            .breakpoints()
            .into_iter()
            .filter(|&b| b > 0.0 && b < a)
            .map(|b| (b / a).asin())
            .collect();
        cuts.push(0.0);
        cuts.push(FRAC_PI_2);
        cuts.sort_by(f64::total_cmp);
        cuts.dedup();
        let integrand = |phi: f64| nonlinearity.output(a * phi.sin()) * phi.sin();
        let quarter = |rule: &GaussLegendre| {
            cuts.windows(2)
                .map(|w| rule.integrate(integrand, w[0], w[1]))
                .sum::<f64>()
        };
        let scale = 4.0 / (PI * a);
        let coarse = scale * quarter(&self.coarse);
        let fine = scale * quarter(&self.fine);
        DescribingValue {
            gain: fine,
            error_estimate: (fine - coarse).abs(),
        }
    }
}

/// N(A) by numerical first-harmonic projection (rules built per call; build
/// a [`DescribingRules`] once for repeated use).
pub fn describing_function(
    nonlinearity: &impl OddNonlinearity,
    amplitude: f64,
    options: &DescribingOptions,
) -> DescribingValue {
    DescribingRules::new(options).evaluate(nonlinearity, amplitude)
}

/// Ψs(x) of the paper's eq. 17: (2/π)(asin(1/x) + (1/x)·cos(asin(1/x))),
/// for x = A/δ ≥ 1 (1 at x = 1, → 0 as x → ∞).
pub fn paper_psi_s(x: f64) -> f64 {
    let theta0 = (1.0 / x).clamp(-1.0, 1.0).asin();
    (2.0 / PI) * (theta0 + theta0.sin() * theta0.cos())
}

/// The continuous dead zone ψ(x) = −k·(x − δ·sgn x) for |x| > δ, 0 otherwise
/// (E4: the nonlinearity whose describing function eqs. 16–17 give).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ContinuousDeadZone {
    /// δ, input units (the paper: θ̇_m − θ̇_y, rad/s).
    pub threshold: f64,
    /// k (the paper: ℘4, N·m·s).
    pub slope: f64,
}

impl ContinuousDeadZone {
    /// −k·[1 − (2/π)(θ0 + sin θ0 cos θ0)], θ0 = asin(δ/A), for A > δ; 0
    /// otherwise (eqs. 16–17).
    pub fn closed_form(&self, amplitude: f64) -> f64 {
        if amplitude <= self.threshold {
            return 0.0;
        }
        -self.slope * (1.0 - paper_psi_s(amplitude / self.threshold))
    }
}

impl OddNonlinearity for ContinuousDeadZone {
    fn output(&self, input: f64) -> f64 {
        if input > self.threshold {
            -self.slope * (input - self.threshold)
        } else {
            0.0
        }
    }
    fn breakpoints(&self) -> Vec<f64> {
        vec![self.threshold]
    }
}

/// ψ exactly as printed in eq. 14: 0 for |x| ≤ δ, −k·x otherwise (a gain
/// switched on above δ, with a jump at δ).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SwitchedGain {
    /// δ, input units.
    pub threshold: f64,
    /// k, output per input unit.
    pub slope: f64,
}

impl SwitchedGain {
    /// −k·[1 − (2/π)(θ0 − sin θ0 cos θ0)], θ0 = asin(δ/A), for A > δ; 0
    /// otherwise (E4).
    pub fn closed_form(&self, amplitude: f64) -> f64 {
        if amplitude <= self.threshold {
            return 0.0;
        }
        let theta0 = (self.threshold / amplitude).asin();
        -self.slope * (1.0 - (2.0 / PI) * (theta0 - theta0.sin() * theta0.cos()))
    }
}

impl OddNonlinearity for SwitchedGain {
    fn output(&self, input: f64) -> f64 {
        if input > self.threshold {
            -self.slope * input
        } else {
            0.0
        }
    }
    fn breakpoints(&self) -> Vec<f64> {
        vec![self.threshold]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// A linear gain k·x has N(A) = k exactly.
    struct Gain(f64);
    impl OddNonlinearity for Gain {
        fn output(&self, x: f64) -> f64 {
            self.0 * x
        }
        fn breakpoints(&self) -> Vec<f64> {
            Vec::new()
        }
    }

    /// An ideal relay of height h has N(A) = 4h/(πA) (a jump at 0⁺ only).
    struct Relay(f64);
    impl OddNonlinearity for Relay {
        fn output(&self, x: f64) -> f64 {
            if x > 0.0 {
                self.0
            } else {
                0.0
            }
        }
        fn breakpoints(&self) -> Vec<f64> {
            Vec::new()
        }
    }

    #[test]
    fn linear_gain_and_relay_have_their_textbook_values() {
        let o = DescribingOptions::default();
        let n = describing_function(&Gain(-0.7), 2.5, &o);
        assert!((n.gain + 0.7).abs() < 1e-14, "{n:?}");
        let n = describing_function(&Relay(2.0), 3.0, &o);
        assert!((n.gain - 8.0 / (3.0 * PI)).abs() < 1e-14, "{n:?}");
    }

    #[test]
    fn psi_s_is_one_at_the_threshold_and_vanishes_far_above_it() {
        assert!((paper_psi_s(1.0) - 1.0).abs() < 1e-15);
        assert!(paper_psi_s(1e6) < 1e-5);
    }

    #[test]
    fn a_single_rule_across_the_kink_is_much_worse_than_the_split_rule() {
        // Why the split matters: the same 24 nodes over [0, π/2] without the
        // cut at asin(δ/A) lose digits on the kink.
        let dz = ContinuousDeadZone {
            threshold: 1.0,
            slope: 1.0,
        };
        let a = 1.7;
        let exact = dz.closed_form(a);
        let split = describing_function(&dz, a, &DescribingOptions::default()).gain;
        let rule = GaussLegendre::new(24);
        let unsplit =
            4.0 / (PI * a) * rule.integrate(|p| dz.output(a * p.sin()) * p.sin(), 0.0, FRAC_PI_2);
        assert!(
            (split - exact).abs() < 1e-14,
            "split error {}",
            split - exact
        );
        assert!(
            (unsplit - exact).abs() > 1e-6,
            "unsplit error {}",
            unsplit - exact
        );
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, rng_seed: proptest::test_runner::RngSeed::Fixed(0x4446), ..ProptestConfig::default() })]

        /// E4: the numerical describing function holds against each closed
        /// form to 1e-12 relative to the slope, and its stated error bounds
        /// the true error.
        #[test]
        fn numerical_matches_both_closed_forms(
            threshold in 0.05..5.0f64,
            ratio in 0.2..50.0f64,
            slope in 1e-3..10.0f64,
        ) {
            let a = threshold * ratio;
            let o = DescribingOptions::default();
            let dz = ContinuousDeadZone { threshold, slope };
            let n = describing_function(&dz, a, &o);
            let exact = dz.closed_form(a);
            prop_assert!((n.gain - exact).abs() <= 1e-12 * slope, "dead zone {} vs {}", n.gain, exact);
            prop_assert!((n.gain - exact).abs() <= n.error_estimate.max(1e-14 * slope));
            let sg = SwitchedGain { threshold, slope };
            let n = describing_function(&sg, a, &o);
            let exact = sg.closed_form(a);
            prop_assert!((n.gain - exact).abs() <= 1e-12 * slope, "switched {} vs {}", n.gain, exact);
        }
    }
}
