//! Exact periodic orbits of the free closed loop (θ_ref = 0, no pulse):
//! shooting on a Poincaré return map, Floquet multipliers, and continuation
//! of the orbit in one parameter. Method and the handling of the nonsmooth
//! points: `docs/orbits.md`.
//!
//! | module | what |
//! |---|---|
//! | [`section`] | the section Σ = {θ̇ = 0 falling, θ > 0} and one revolution from Σ back to Σ |
//! | [`variational`] | the loop with its variational equations, integrated together |
//! | [`shooting`] | Newton on the return map: [`find_orbit`], [`refine_orbit`] |
//! | [`floquet`] | monodromy eigenvalues and the stability they imply |
//! | [`continuation`] | pseudo-arclength continuation in a gain or any preset value |
//!
//! Coordinates: every norm and tolerance of this module is in *scaled
//! units*, θ in rad, θ̇ in rad/s, the fields in equivalent amperes
//! (H divided by c1/λ1, the steady field per ampere) and a controller's
//! states (model.md §12; one more dimension each, e.g. a PID's
//! integrator) in the amperes they command (x_k·|C_k|), so one number
//! means the same for every component.

pub mod continuation;
pub mod floquet;
pub mod section;
pub mod shooting;
pub mod sticking;
pub mod variational;

#[cfg(test)]
mod tests;

pub use continuation::{
    continue_orbit, folds, Branch, BranchEnd, BranchPoint, ContinuationOptions, Fold,
};
pub use floquet::{Floquet, Multiplier, Stability};
pub use shooting::{
    find_orbit, refine_orbit, NamedState, NewtonStep, PeriodicOrbit, SectionPoint, ShootingOptions,
};

use crate::model::Model;
use crate::numerics::ode::IntegrationError;
use crate::preset::PresetError;
use crate::validate::OutOfRange;

pub(crate) use crate::validate::check;

/// Weight of each state component in scaled units: 1 rad, 1 rad/s, the
/// field of one steady ampere (A/m), and for each controller state the
/// value that commands one ampere through its output row, 1/|C_k| (1
/// where C_k = 0: a state that reaches the output only through others).
pub(crate) fn state_scale(model: &Model) -> Vec<f64> {
    let field = model.field_per_ampere();
    let law = model.controller().linear();
    let controller = law.c[..law.states()].iter().map(|c| {
        let w = 1.0 / c.abs();
        if w.is_finite() {
            w
        } else {
            1.0
        }
    });
    [1.0, 1.0, field, field]
        .into_iter()
        .chain(controller)
        .collect()
}

/// Why no periodic orbit could be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OrbitError {
    #[error(transparent)]
    /// An option is out of range.
    OutOfRange(#[from] OutOfRange),
    #[error("the warm-up simulation ({duration_s} s) ends without oscillation: {reason}; the loop probably settles to rest (no limit cycle to start from)")]
    /// The warm-up simulation does not oscillate (no cycle to start from).
    NoOscillation {
        /// Length of the warm-up, s.
        duration_s: f64,
        /// The classifier's reason.
        reason: String,
    },
    #[error("the trajectory from θ = {position_rad:.6} rad did not return to the section θ̇ = 0 (falling, θ > 0) within {max_time_s} s")]
    /// A trajectory did not come back to the section Σ in time.
    NoReturn {
        /// θ the trajectory started from, rad.
        position_rad: f64,
        /// The return time limit, s.
        max_time_s: f64,
    },
    #[error("the return map's Jacobian is singular at Newton iteration {iteration} (a multiplier equals 1: fold or degenerate centre)")]
    /// The return map's Jacobian is singular (a multiplier equals 1).
    SingularJacobian {
        /// Newton iteration, from 0.
        iteration: usize,
    },
    #[error("Newton did not converge in {iterations} iterations: {reason} (residual {residual:.3e} in scaled units, tolerance {tolerance:.1e})")]
    /// Newton did not converge.
    NotConverged {
        /// Iterations made.
        iterations: usize,
        /// Last residual, scaled units.
        residual: f64,
        /// Tolerance asked for, scaled units.
        tolerance: f64,
        /// Why it stopped.
        reason: &'static str,
    },
    #[error("the orbit shrank into the equilibrium (amplitude {amplitude_rad:.3e} rad)")]
    /// The orbit shrank into the equilibrium.
    ShrankIntoEquilibrium {
        /// The last amplitude, rad.
        amplitude_rad: f64,
    },
    #[error("the monodromy matrix's eigenvalues did not converge")]
    /// The monodromy matrix's eigenvalues did not converge.
    Eigenvalues,
    #[error("the integration failed: {0}")]
    /// An integration failed.
    Integration(IntegrationError),
    #[error(transparent)]
    /// The model's preset was refused (e.g. a continued parameter out of range).
    Preset(#[from] PresetError),
    #[error("controller.sample_period_s = {sample_period_s} s: a clocked loop has no exact periodic orbit unless its period is a multiple of Ts; use simulate/map")]
    /// The model's controller is sampled (model.md §11): the loop is not
    /// autonomous, so shooting and continuation do not apply.
    SampledLoop {
        /// Ts, s.
        sample_period_s: f64,
    },
    #[error("the link has friction (load.coulomb_friction_n_m = {coulomb_n_m} N·m): its orbits stick and slip, a sliding mode the shooting's variational equations do not follow; simulate the loop instead")]
    /// The link has Coulomb friction: its flow switches modes by events,
    /// which the shooting does not follow.
    Friction {
        /// F_c, N·m.
        coulomb_n_m: f64,
    },
    #[error("no friction cycle: the link stays stuck at θ = {position_rad:.6e} rad (error {error_rad:.3e} rad) from t = {since_s:.3} s to {until_s:.0} s, the longest the stick map follows{}", if *for_good { " (it holds for good)" } else { "; an integrator winding on that error would slip it only later" })]
    /// The link sticks and does not slip again within the longest run the
    /// stick map follows.
    StaysStuck {
        /// θ of the stick, rad.
        position_rad: f64,
        /// θ_ref − θ there, rad.
        error_rad: f64,
        /// When it stuck, s.
        since_s: f64,
        /// Still stuck then, s.
        until_s: f64,
        /// Whether the stick holds for good (the loop's steady torque held
        /// still is inside ±F_s).
        for_good: bool,
    },
    #[error("no friction cycle: {reason}")]
    /// The stick map of a sticking link has no fixed point to find.
    NoSticking {
        /// Why.
        reason: String,
    },
}

// Not `#[from]`, which would also make the inner error the source: the
// message already carries it, and a chained display (`{:#}`) would print
// it twice.
impl From<IntegrationError> for OrbitError {
    fn from(e: IntegrationError) -> Self {
        OrbitError::Integration(e)
    }
}

/// Refuses a sampled loop (model.md §11), whose cycles are not exact
/// periodic orbits of an autonomous system, and a link with friction
/// (§13), whose sliding mode the variational equations do not follow.
pub(crate) fn refuse_unsupported(model: &Model) -> Result<(), OrbitError> {
    if let Some(f) = model.plant().load.friction {
        return Err(OrbitError::Friction {
            coulomb_n_m: f.coulomb_n_m,
        });
    }
    match model.clock().sample_period_s() {
        Some(sample_period_s) => Err(OrbitError::SampledLoop { sample_period_s }),
        None => Ok(()),
    }
}
