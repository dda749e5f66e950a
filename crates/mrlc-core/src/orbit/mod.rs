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
//! units*, θ in rad, θ̇ in rad/s and the fields in equivalent amperes
//! (H divided by c1/λ1, the steady field per ampere), so one number means
//! the same for every component.

pub mod continuation;
pub mod floquet;
pub mod section;
pub mod shooting;
pub mod variational;

#[cfg(test)]
mod tests;

pub use continuation::{continue_orbit, Branch, BranchEnd, BranchPoint, ContinuationOptions};
pub use floquet::{Floquet, Multiplier, Stability};
pub use shooting::{find_orbit, refine_orbit, NewtonStep, PeriodicOrbit, ShootingOptions};

use crate::model::Model;
use crate::ode::IntegrationError;
use crate::preset::PresetError;
use crate::validate::OutOfRange;

pub(crate) use crate::validate::check;

/// Weight of each state component in scaled units: 1 rad, 1 rad/s and the
/// field of one steady ampere, A/m.
pub(crate) fn state_scale(model: &Model) -> [f64; 4] {
    let field = model.field_per_ampere();
    [1.0, 1.0, field, field]
}

/// Why no periodic orbit could be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum OrbitError {
    #[error(transparent)]
    OutOfRange(#[from] OutOfRange),
    #[error("the warm-up simulation ({duration_s} s) ends without oscillation: {reason}; the loop probably settles to rest (no limit cycle to start from)")]
    NoOscillation { duration_s: f64, reason: String },
    #[error("the trajectory from θ = {position_rad:.6} rad did not return to the section θ̇ = 0 (falling, θ > 0) within {max_time_s} s")]
    NoReturn { position_rad: f64, max_time_s: f64 },
    #[error("the return map's Jacobian is singular at Newton iteration {iteration} (a multiplier equals 1: fold or degenerate centre)")]
    SingularJacobian { iteration: usize },
    #[error("Newton did not converge in {iterations} iterations: {reason} (residual {residual:.3e} in scaled units, tolerance {tolerance:.1e})")]
    NotConverged {
        iterations: usize,
        residual: f64,
        tolerance: f64,
        reason: &'static str,
    },
    #[error("the orbit shrank into the equilibrium (amplitude {amplitude_rad:.3e} rad)")]
    ShrankIntoEquilibrium { amplitude_rad: f64 },
    #[error("the monodromy matrix's eigenvalues did not converge")]
    Eigenvalues,
    #[error("the integration failed: {0}")]
    Integration(#[from] IntegrationError),
    #[error(transparent)]
    Preset(#[from] PresetError),
}
