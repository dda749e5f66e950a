//! The free loop together with its variational equations, as one ODE of
//! N·(N + 2) components integrated by [`crate::numerics::ode::dopri5`]
//! (N = 4 plant states plus the controller's, model.md §12):
//!
//! ```text
//! ẋ = f(x)                      x: N components
//! Φ̇ = ∂f/∂x(x)·Φ,   Φ(0) = I    Φ: N×N, column j at N + N·j
//! ẇ = ∂f/∂x(x)·w + ∂f/∂s(x)     w = ∂x/∂s: N components at N + N², w(0) = 0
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
//! tolerance too. At the kinks of f (i = 0, clutch yield boundaries, the
//! current limit and the anti-windup's switch) the exact ∂f/∂x jumps; the
//! central difference blends the two sides over a window of ε, which
//! changes ∫∂f/∂x dt only at second order in ε. The vector field is
//! continuous, so the saltation matrix at every switching surface is the
//! identity and no jump of Φ is needed. (Clamping anti-windup is the
//! exception: its integrator rate jumps to 0 where the command saturates;
//! the orbit is still found, its multipliers then carry the blending
//! error, first order in ε.)

use crate::model::excitation::Excitation;
use crate::model::{DrivenWithStates, Model};
use crate::numerics::ode::{OdeSystem, Tolerances};

/// The free system: no reference, no pulse.
pub const FREE: Excitation = Excitation {
    reference: None,
    current_pulse: None,
};

/// The free loop of a model as an ODE in N states: [`FreePd`] for a law
/// without states (N = 4), [`DrivenWithStates`] otherwise.
pub trait FreeLoop<'a, const N: usize>: OdeSystem<N> + Copy {
    /// The free loop of `model`.
    fn of(model: &'a Model) -> Self;
}

/// The free loop of a law without states: the model's right-hand side with
/// [`FREE`] a constant, as the PD's shooting always had it (a
/// [`crate::model::Driven`] holds its excitation by reference, so its
/// reference and pulse would be tested at every evaluation).
#[derive(Debug, Clone, Copy)]
pub struct FreePd<'a>(pub &'a Model);

impl OdeSystem<4> for FreePd<'_> {
    #[inline]
    fn derivative(&self, _time_s: f64, x: &[f64; 4]) -> [f64; 4] {
        self.0.derivative(&FREE, 0.0, x)
    }
}

impl<'a> FreeLoop<'a, 4> for FreePd<'a> {
    fn of(model: &'a Model) -> Self {
        FreePd(model)
    }
}

impl<'a, const N: usize> FreeLoop<'a, N> for DrivenWithStates<'a> {
    fn of(model: &'a Model) -> Self {
        DrivenWithStates::new(model, &FREE)
    }
}

/// The free loop at two nearby values of the scaled parameter, for ∂f/∂s.
#[derive(Debug, Clone, Copy)]
pub struct ParameterProbe<'a> {
    /// The model at the upper parameter value.
    pub upper: &'a Model,
    /// The model at the lower parameter value.
    pub lower: &'a Model,
    /// s(upper) − s(lower), scaled parameter units.
    pub span: f64,
}

/// The augmented ODE of the free loop `S` in N states; A = N·(N + 2).
#[derive(Debug, Clone, Copy)]
pub struct Variational<S, const N: usize, const A: usize> {
    /// The flow that is differentiated.
    pub system: S,
    /// With the loop at two nearby parameter values (upper, lower, their
    /// span), also ∂x/∂s (for continuation); `None` for ∂x/∂x0 only.
    pub parameter: Option<(S, S, f64)>,
    /// Scaled units of the state (see [`super::state_scale`]).
    pub scale: [f64; N],
    /// Probe length of the directional differences, scaled units.
    pub fd_step: f64,
}

impl<'a, S: FreeLoop<'a, N>, const N: usize, const A: usize> Variational<S, N, A> {
    /// A is N·(N + 2): checked when the type is used.
    const SIZE: () = assert!(A == N * (N + 2), "A must be N·(N + 2)");

    /// Offset of column j of Φ.
    #[inline]
    pub const fn column(j: usize) -> usize {
        N + N * j
    }

    /// Offset of w = ∂x/∂s.
    pub const PARAMETER_COLUMN: usize = N + N * N;

    /// The variational system of `model`'s free loop, with ∂x/∂s from
    /// `probe` when given.
    pub fn new(
        model: &'a Model,
        probe: Option<ParameterProbe<'a>>,
        scale: [f64; N],
        fd_step: f64,
    ) -> Self {
        #[allow(clippy::let_unit_value)]
        let () = Self::SIZE;
        Variational {
            system: S::of(model),
            parameter: probe.map(|p| (S::of(p.upper), S::of(p.lower), p.span)),
            scale,
            fd_step,
        }
    }

    /// ∂f/∂x(x)·v by a central difference.
    #[inline]
    fn directional(&self, x: &[f64; N], v: &[f64]) -> [f64; N] {
        let norm = (0..N).fold(0.0_f64, |m, k| m.max(v[k].abs() / self.scale[k]));
        if norm == 0.0 {
            return [0.0; N];
        }
        let eps = self.fd_step / norm;
        let mut plus = *x;
        let mut minus = *x;
        for k in 0..N {
            plus[k] += eps * v[k];
            minus[k] -= eps * v[k];
        }
        let (fp, fm) = (
            self.system.derivative(0.0, &plus),
            self.system.derivative(0.0, &minus),
        );
        std::array::from_fn(|k| (fp[k] - fm[k]) / (2.0 * eps))
    }

    /// The augmented initial state at x: Φ = I, w = 0.
    pub fn initial(x: &[f64; N]) -> [f64; A] {
        let mut z = [0.0; A];
        z[..N].copy_from_slice(x);
        for j in 0..N {
            z[Self::column(j) + j] = 1.0;
        }
        z
    }

    /// Tolerances for the augmented state: `atol` scaled units for x, the
    /// matching ratio for each entry of Φ (row unit per column unit), and
    /// scaled units per unit of s for w.
    pub fn tolerances(&self, rtol: f64, atol: f64, max_steps: u64) -> Tolerances<A> {
        let mut a = [0.0; A];
        for k in 0..N {
            a[k] = atol * self.scale[k];
            for j in 0..N {
                a[Self::column(j) + k] = atol * self.scale[k] / self.scale[j];
            }
            a[Self::PARAMETER_COLUMN + k] = atol * self.scale[k];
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

impl<'a, S: FreeLoop<'a, N>, const N: usize, const A: usize> OdeSystem<A> for Variational<S, N, A> {
    fn derivative(&self, _time_s: f64, z: &[f64; A]) -> [f64; A] {
        let x: [f64; N] = std::array::from_fn(|k| z[k]);
        let mut out = [0.0; A];
        out[..N].copy_from_slice(&self.system.derivative(0.0, &x));
        for j in 0..N {
            let o = Self::column(j);
            out[o..o + N].copy_from_slice(&self.directional(&x, &z[o..o + N]));
        }
        if let Some((upper, lower, span)) = &self.parameter {
            let o = Self::PARAMETER_COLUMN;
            let jw = self.directional(&x, &z[o..o + N]);
            let (fu, fl) = (upper.derivative(0.0, &x), lower.derivative(0.0, &x));
            for k in 0..N {
                out[o + k] = jw[k] + (fu[k] - fl[k]) / span;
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
    /// flow itself (each perturbed run integrated separately), for the loop
    /// `S` of `model` from x0.
    fn check_monodromy<'a, S: FreeLoop<'a, N>, const N: usize, const A: usize>(
        model: &'a Model,
        x0: [f64; N],
    ) {
        let scale: [f64; N] = std::array::from_fn(|k| super::super::state_scale(model)[k]);
        let system = Variational::<S, N, A>::new(model, None, scale, 1e-6);
        let t_end = 1.5;
        let tol = system.tolerances(1e-11, 1e-12, 1_000_000);
        let mut stats = Stats::default();
        let out = dopri5::integrate(
            &system,
            0.0,
            Variational::<S, N, A>::initial(&x0),
            t_end,
            &tol,
            &mut stats,
            |_| ControlFlow::Continue(()),
        )
        .unwrap();
        let base = S::of(model);
        let base_tol = Tolerances {
            rtol: 1e-12,
            atol: scale.map(|s| 1e-13 * s),
            ..Tolerances::default()
        };
        let flow = |x: [f64; N]| {
            let mut s = Stats::default();
            dopri5::integrate(&base, 0.0, x, t_end, &base_tol, &mut s, |_| {
                ControlFlow::Continue(())
            })
            .unwrap()
            .state
        };
        for j in 0..N {
            let h = 1e-4 * scale[j];
            let (mut up, mut down) = (x0, x0);
            up[j] += h;
            down[j] -= h;
            let (xu, xd) = (flow(up), flow(down));
            for k in 0..N {
                let fd = (xu[k] - xd[k]) / (2.0 * h) * scale[j] / scale[k];
                let var = out.state[Variational::<S, N, A>::column(j) + k] * scale[j] / scale[k];
                assert!(
                    (fd - var).abs() < 1e-5,
                    "Φ[{k}][{j}]: variational {var}, differences {fd}"
                );
            }
        }
    }

    #[test]
    fn monodromy_columns_match_differences_of_the_flow() {
        let model = Preset::paper().model().unwrap();
        check_monodromy::<FreePd, 4, 24>(&model, [1.2, 0.3, 2000.0, 500.0]);
    }

    /// The same with a filtered PID's two states (integrator and filter).
    #[test]
    fn monodromy_columns_match_differences_of_the_flow_with_controller_states() {
        let model = crate::test_models::paper_with(
            0.5,
            0.03,
            &[
                "controller.kind=pid",
                "controller.ki_a_per_rad_s=0.02",
                "controller.derivative_filter_s=0.01",
            ],
        )
        .model()
        .unwrap();
        assert_eq!(model.controller().states(), 2);
        check_monodromy::<DrivenWithStates, 6, 48>(&model, [1.2, 0.3, 2000.0, 500.0, 0.4, -0.2]);
    }
}
