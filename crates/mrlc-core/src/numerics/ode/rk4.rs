//! The classic fourth-order Runge–Kutta method with a fixed step: slow and
//! obviously correct, the reference that checks the adaptive integrator.

use super::{Flow, IntegrationError, OdeSystem, Stats, Step};

/// Integrates from (t0, x0) to t_end with steps of at most `step_s` (the
/// last one shortened to land on t_end). Steps carry a cubic Hermite
/// interpolant.
pub fn integrate<const N: usize, S: OdeSystem<N>>(
    system: &S,
    t0: f64,
    x0: [f64; N],
    t_end: f64,
    step_s: f64,
    stats: &mut Stats,
    mut observer: impl FnMut(&Step<N>) -> Flow,
) -> Result<([f64; N], bool), IntegrationError> {
    let count = ((t_end - t0) / step_s).ceil().max(1.0) as u64;
    let h = (t_end - t0) / count as f64;
    let mut x = x0;
    let mut f0 = system.derivative(t0, &x);
    stats.rhs_evaluations += 1;
    for n in 0..count {
        let t = t0 + n as f64 * h;
        let at = |c: f64, k: &[f64; N]| {
            let mut y = x;
            for i in 0..N {
                y[i] += c * h * k[i];
            }
            y
        };
        let k2 = system.derivative(t + 0.5 * h, &at(0.5, &f0));
        let k3 = system.derivative(t + 0.5 * h, &at(0.5, &k2));
        let k4 = system.derivative(t + h, &at(1.0, &k3));
        let mut x_new = x;
        for i in 0..N {
            x_new[i] += h / 6.0 * (f0[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
        }
        let t_new = if n + 1 == count { t_end } else { t + h };
        let f1 = system.derivative(t_new, &x_new);
        stats.rhs_evaluations += 4;
        stats.steps += 1;
        if !x_new.iter().all(|v| v.is_finite()) {
            return Err(IntegrationError::NonFinite { time_s: t_new });
        }
        let step = Step::hermite(t, h, x, x_new, &f0, &f1);
        x = x_new;
        f0 = f1;
        if observer(&step).is_break() {
            return Ok((x, true));
        }
    }
    Ok((x, false))
}
