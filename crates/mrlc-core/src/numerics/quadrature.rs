//! Gauss–Legendre quadrature on an interval.
//!
//! Used where an integrand is smooth on each piece: callers split the interval
//! at the integrand's kinks (a rule across a kink loses most of its digits).

/// Nodes and weights of the n-point Gauss–Legendre rule on [−1, 1].
#[derive(Debug, Clone)]
pub struct GaussLegendre {
    /// Nodes in [−1, 1], increasing.
    pub nodes: Vec<f64>,
    /// Weights, summing to 2.
    pub weights: Vec<f64>,
}

impl GaussLegendre {
    /// The n-point rule (exact for polynomials of degree ≤ 2n − 1), from
    /// Newton's method on the Legendre polynomial Pₙ started at the
    /// Chebyshev-like estimate cos(π(k − 1/4)/(n + 1/2)).
    pub fn new(n: usize) -> Self {
        assert!(n >= 1, "a Gauss–Legendre rule needs at least one node");
        let mut nodes = vec![0.0; n];
        let mut weights = vec![0.0; n];
        let nf = n as f64;
        for k in 0..n.div_ceil(2) {
            let mut x = (std::f64::consts::PI * (k as f64 + 0.75) / (nf + 0.5)).cos();
            let mut derivative = 0.0;
            for _ in 0..100 {
                let (p, dp) = legendre_with_derivative(n, x);
                derivative = dp;
                let dx = p / dp;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            let (_, dp) = legendre_with_derivative(n, x);
            if dp != 0.0 {
                derivative = dp;
            }
            let w = 2.0 / ((1.0 - x * x) * derivative * derivative);
            nodes[k] = -x;
            nodes[n - 1 - k] = x;
            weights[k] = w;
            weights[n - 1 - k] = w;
        }
        GaussLegendre { nodes, weights }
    }

    /// ∫ₐᵇ f(x) dx.
    pub fn integrate(&self, mut f: impl FnMut(f64) -> f64, a: f64, b: f64) -> f64 {
        let half = 0.5 * (b - a);
        let mid = 0.5 * (a + b);
        half * self
            .nodes
            .iter()
            .zip(&self.weights)
            .map(|(x, w)| w * f(mid + half * x))
            .sum::<f64>()
    }
}

/// Pₙ(x) and Pₙ'(x) by the three-term recurrence.
fn legendre_with_derivative(n: usize, x: f64) -> (f64, f64) {
    let (mut p0, mut p1) = (1.0, x);
    for k in 2..=n {
        let kf = k as f64;
        let p2 = ((2.0 * kf - 1.0) * x * p1 - (kf - 1.0) * p0) / kf;
        p0 = p1;
        p1 = p2;
    }
    if n == 0 {
        return (1.0, 0.0);
    }
    let nf = n as f64;
    (p1, nf * (x * p1 - p0) / (x * x - 1.0))
}

/// ∫ₐᵇ f(x) dx with an n-point Gauss–Legendre rule (rule built per call).
pub fn gauss_legendre(f: impl FnMut(f64) -> f64, a: f64, b: f64, n: usize) -> f64 {
    GaussLegendre::new(n).integrate(f, a, b)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_for_polynomials_up_to_degree_2n_minus_1() {
        for n in 1..=12 {
            let rule = GaussLegendre::new(n);
            let degree = 2 * n as i32 - 1;
            let integral = rule.integrate(|x| x.powi(degree) + x.powi(degree - 1), 0.0, 2.0);
            let exact = 2f64.powi(degree + 1) / f64::from(degree + 1)
                + 2f64.powi(degree) / f64::from(degree);
            approx::assert_relative_eq!(integral, exact, max_relative = 1e-13);
            approx::assert_relative_eq!(
                rule.weights.iter().sum::<f64>(),
                2.0,
                max_relative = 1e-14
            );
        }
    }

    #[test]
    fn converges_on_a_smooth_function() {
        let value = gauss_legendre(f64::sin, 0.0, std::f64::consts::PI, 20);
        approx::assert_relative_eq!(value, 2.0, max_relative = 1e-14);
    }
}
