//! The free loop together with its variational equations, as one ODE of
//! 24 components integrated by [`crate::numerics::ode::dopri5`]:
//!
//! ```text
//! ẋ = f(x)                      x: 4 components
//! Φ̇ = ∂f/∂x(x)·Φ,   Φ(0) = I    Φ: 4×4, column j at 4 + 4j
//! ẇ = ∂f/∂x(x)·w + ∂f/∂s(x)     w = ∂x/∂s: 4 components at 20, w(0) = 0
//! ```
//!
//! s is the (scaled) continuation parameter; without one, w stays 0.
//!
//! The products ∂f/∂x·v are central differences of f along v,
//! (f(x + εv) − f(x − εv))/(2ε), with ε = `fd_step` divided by the scaled
//! max-norm of v, so the probe moves the state by `fd_step` scaled units.
//! Integrating them with the state under one error control (a) makes the
//! step sequence the same for x and Φ, so Φ is the derivative of the very
//! flow that is integrated, and (b) lets the error control hold Φ to the
//! tolerance too. At the kinks of f (i = 0, clutch yield boundaries) the
//! exact ∂f/∂x jumps; the central difference blends the two sides over a
//! window of ε, which changes ∫∂f/∂x dt only at second order in ε. The
//! vector field is continuous, so the saltation matrix at every switching
//! surface is the identity and no jump of Φ is needed.

use crate::model::excitation::Excitation;
use crate::model::{Model, State};
use crate::numerics::ode::{OdeSystem, Tolerances};

/// Components of the augmented state.
pub const AUGMENTED: usize = 24;
/// The augmented state (x, Φ by columns, w).
pub type Augmented = [f64; AUGMENTED];

/// Offset of column j of Φ.
#[inline]
pub const fn column(j: usize) -> usize {
    4 + 4 * j
}
/// Offset of w = ∂x/∂s.
pub const PARAMETER_COLUMN: usize = 20;

/// The free system: no reference step, no pulse.
pub const FREE: Excitation = Excitation {
    reference_step: None,
    current_pulse: None,
};

/// The model at two nearby values of the scaled parameter, for ∂f/∂s.
#[derive(Debug, Clone, Copy)]
pub struct ParameterProbe<'a> {
    /// The model at the upper parameter value.
    pub upper: &'a Model,
    /// The model at the lower parameter value.
    pub lower: &'a Model,
    /// s(upper) − s(lower), scaled parameter units.
    pub span: f64,
}

/// The augmented ODE.
#[derive(Debug, Clone, Copy)]
pub struct Variational<'a> {
    /// The model whose flow is differentiated.
    pub model: &'a Model,
    /// With a parameter probe, also ∂x/∂s (for continuation); `None` for ∂x/∂x0 only.
    pub parameter: Option<ParameterProbe<'a>>,
    /// Scaled units of the state (see [`super::state_scale`]).
    pub scale: State,
    /// Probe length of the directional differences, scaled units.
    pub fd_step: f64,
}

impl Variational<'_> {
    #[inline]
    fn f(model: &Model, x: &State) -> State {
        model.derivative(&FREE, 0.0, x)
    }

    /// ∂f/∂x(x)·v by a central difference.
    #[inline]
    fn directional(&self, x: &State, v: &[f64]) -> State {
        let norm = (0..4).fold(0.0_f64, |m, k| m.max(v[k].abs() / self.scale[k]));
        if norm == 0.0 {
            return [0.0; 4];
        }
        let eps = self.fd_step / norm;
        let mut plus = *x;
        let mut minus = *x;
        for k in 0..4 {
            plus[k] += eps * v[k];
            minus[k] -= eps * v[k];
        }
        let (fp, fm) = (Self::f(self.model, &plus), Self::f(self.model, &minus));
        std::array::from_fn(|k| (fp[k] - fm[k]) / (2.0 * eps))
    }

    /// The augmented initial state at x: Φ = I, w = 0.
    pub fn initial(x: &State) -> Augmented {
        let mut z = [0.0; AUGMENTED];
        z[..4].copy_from_slice(x);
        for j in 0..4 {
            z[column(j) + j] = 1.0;
        }
        z
    }

    /// Tolerances for the augmented state: `atol` scaled units for x, the
    /// matching ratio for each entry of Φ (row unit per column unit), and
    /// scaled units per unit of s for w.
    pub fn tolerances(&self, rtol: f64, atol: f64, max_steps: u64) -> Tolerances<AUGMENTED> {
        let mut a = [0.0; AUGMENTED];
        for k in 0..4 {
            a[k] = atol * self.scale[k];
            for j in 0..4 {
                a[column(j) + k] = atol * self.scale[k] / self.scale[j];
            }
            a[PARAMETER_COLUMN + k] = atol * self.scale[k];
        }
        Tolerances {
            rtol,
            atol: a,
            max_step_s: f64::INFINITY,
            max_steps,
            initial_step_s: None,
        }
    }
}

impl OdeSystem<AUGMENTED> for Variational<'_> {
    fn derivative(&self, _time_s: f64, z: &Augmented) -> Augmented {
        let x: State = [z[0], z[1], z[2], z[3]];
        let mut out = [0.0; AUGMENTED];
        out[..4].copy_from_slice(&Self::f(self.model, &x));
        for j in 0..4 {
            let o = column(j);
            out[o..o + 4].copy_from_slice(&self.directional(&x, &z[o..o + 4]));
        }
        if let Some(p) = &self.parameter {
            let o = PARAMETER_COLUMN;
            let jw = self.directional(&x, &z[o..o + 4]);
            let (fu, fl) = (Self::f(p.upper, &x), Self::f(p.lower, &x));
            for k in 0..4 {
                out[o + k] = jw[k] + (fu[k] - fl[k]) / p.span;
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::numerics::ode::{dopri5, Stats};
    use crate::preset::Preset;
    use std::ops::ControlFlow;

    /// Φ from the variational equations against central differences of the
    /// flow itself (each perturbed run integrated separately).
    #[test]
    fn monodromy_columns_match_differences_of_the_flow() {
        let model = Preset::paper().model().unwrap();
        let scale = super::super::state_scale(&model);
        let system = Variational {
            model: &model,
            parameter: None,
            scale,
            fd_step: 1e-6,
        };
        let x0 = [1.2, 0.3, 2000.0, 500.0];
        let t_end = 1.5;
        let tol = system.tolerances(1e-11, 1e-12, 1_000_000);
        let mut stats = Stats::default();
        let out = dopri5::integrate(
            &system,
            0.0,
            Variational::initial(&x0),
            t_end,
            &tol,
            &mut stats,
            |_| ControlFlow::Continue(()),
        )
        .unwrap();
        let base = crate::model::Driven {
            model: &model,
            excitation: &FREE,
        };
        let base_tol = Tolerances {
            rtol: 1e-12,
            atol: [1e-13, 1e-13, 1e-13 * scale[2], 1e-13 * scale[3]],
            ..Tolerances::default()
        };
        let flow = |x: State| {
            let mut s = Stats::default();
            dopri5::integrate(&base, 0.0, x, t_end, &base_tol, &mut s, |_| {
                ControlFlow::Continue(())
            })
            .unwrap()
            .state
        };
        for j in 0..4 {
            let h = 1e-4 * scale[j];
            let (mut up, mut down) = (x0, x0);
            up[j] += h;
            down[j] -= h;
            let (xu, xd) = (flow(up), flow(down));
            for k in 0..4 {
                let fd = (xu[k] - xd[k]) / (2.0 * h) * scale[j] / scale[k];
                let var = out.state[column(j) + k] * scale[j] / scale[k];
                assert!(
                    (fd - var).abs() < 1e-5,
                    "Φ[{k}][{j}]: variational {var}, differences {fd}"
                );
            }
        }
    }
}
