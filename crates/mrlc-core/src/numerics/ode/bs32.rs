//! One step of the Bogacki–Shampine 3(2) pair (Bogacki & Shampine 1989,
//! the pair of MATLAB's `ode23`), first stage given (first same as last).
//!
//! The sampled loop's segments between events are far shorter than the
//! step the link's motion needs (1 ms against about 25 ms at rtol 1e-8 on
//! the paper's loop), so a third-order step per segment meets the
//! tolerances with three evaluations where Dormand–Prince spends six; the
//! caller controls the step (one per segment, or the segment split evenly).
//! Why this is written here: `docs/decisions/0004-sampled-segments.md`.

/// The result of one step from (t, x) over h.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bs32Step<const N: usize> {
    /// The third-order solution at t + h.
    pub x1: [f64; N],
    /// f(t + h, x1): the next step's first stage.
    pub f1: [f64; N],
    /// Third- minus second-order solution: the local error estimate.
    pub error: [f64; N],
}

/// The stages' offsets in the step, as fractions of h: stage i (1, 2, 3)
/// is evaluated at t + NODES[i]·h.
pub const NODES: [f64; 4] = [0.0, 0.5, 0.75, 1.0];

/// One Bogacki–Shampine step from x with f0 = f(t, x), over h: three
/// evaluations `f(i, y)`, i = 1, 2, 3, of the right-hand side at
/// t + [`NODES`]`[i]`·h (the caller knows its nodes' times, so it can
/// evaluate time-dependent inputs there once per step length).
#[inline]
pub fn step<const N: usize>(
    mut f: impl FnMut(usize, &[f64; N]) -> [f64; N],
    x: &[f64; N],
    f0: &[f64; N],
    h: f64,
) -> Bs32Step<N> {
    let stage = |c: f64, k: &[f64; N]| {
        let mut y = *x;
        for (yi, ki) in y.iter_mut().zip(k) {
            *yi += c * h * ki;
        }
        y
    };
    let k2 = f(1, &stage(NODES[1], f0));
    let k3 = f(2, &stage(NODES[2], &k2));
    let mut x1 = *x;
    for i in 0..N {
        x1[i] += h * (2.0 / 9.0 * f0[i] + 1.0 / 3.0 * k2[i] + 4.0 / 9.0 * k3[i]);
    }
    let f1 = f(3, &x1);
    let mut error = [0.0; N];
    for i in 0..N {
        error[i] =
            h * (-5.0 / 72.0 * f0[i] + 1.0 / 12.0 * k2[i] + 1.0 / 9.0 * k3[i] - 1.0 / 8.0 * f1[i]);
    }
    Bs32Step { x1, f1, error }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn decay(_node: usize, x: &[f64; 1]) -> [f64; 1] {
        [-x[0]]
    }

    /// Third order: halving h divides the local error of x' = −x by about
    /// 2⁴ = 16; the estimate (second order) by about 2³ = 8.
    #[test]
    fn local_errors_have_the_pairs_orders() {
        let local = |h: f64| {
            let s = step(decay, &[1.0], &[-1.0], h);
            ((s.x1[0] - (-h).exp()).abs(), s.error[0].abs())
        };
        let (e1, d1) = local(0.02);
        let (e2, d2) = local(0.01);
        assert!((e1 / e2 - 16.0).abs() < 0.5, "error ratio {}", e1 / e2);
        assert!((d1 / d2 - 8.0).abs() < 0.3, "estimate ratio {}", d1 / d2);
        let s = step(decay, &[1.0], &[-1.0], 0.01);
        assert_eq!(s.f1[0], -s.x1[0], "the last stage is f(t + h, x1)");
    }
}
