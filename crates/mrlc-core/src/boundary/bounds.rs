//! The gain bounds for no limit cycle, by every method (model.md §8, E7):
//! the front door to [`crate::linear::conditions`] (closed forms) and
//! [`super::simulated_boundary`] (bisection with the full model).
//!
//! Every function reads the held gain from the [`Model`]: [`kd_min`] is the
//! bound on kd at the model's kp, [`kp_max`] the bound on kp at the model's
//! kd.
//!
//! The exact boundary is the linearised loop's ([`LinearLoop`]): the
//! Routh–Hurwitz one of a continuous loop, the discrete one (ρ(M) = 1,
//! model.md §11) of a sampled loop, whose stable kd range is an interval
//! with an upper edge too ([`kd_max`]).
//!
//! ```
//! use mrlc_core::prelude::*;
//!
//! let model = Preset::paper().model()?.with_gains(0.5, 0.0)?;
//! let eq29 = kd_min(&model, Method::PaperEq29)?;
//! let exact = kd_min(&model, Method::Exact(Damping::Fluid))?;
//! // E7: eq. 29 as printed is about 2.7 times the exact boundary.
//! assert!(eq29 > 2.5 * exact && exact > 0.0238 && exact < 0.0239);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use super::simulated_boundary::{search, BoundaryOptions, BoundaryStatus, SimulatedBoundary};
use crate::linear::conditions::{eq29_kd_min, eq29_kp_max};
use crate::linear::feedback::LinearLoop;
use crate::linear::plant::{Damping, LinearModel, LinearModelError};
use crate::model::Model;
use crate::simulate::SimulationError;
use serde::Serialize;

/// How a bound is computed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Method {
    /// The paper's eq. 29 as printed, with b_lin = b (its τ_l = J/b): the
    /// continuous loop's formula, whether or not the model's loop is sampled.
    PaperEq29,
    /// The exact boundary of the linear model with this damping (E2): the
    /// Routh–Hurwitz closed form for a continuous loop, the discrete
    /// boundary ρ(M) = 1 ([`crate::linear::sampled`]) for a sampled one.
    Exact(Damping),
    /// Bisection with the full nonlinear model and the classifier, with
    /// [`BoundaryOptions::default`] (its bracket from the exact boundary).
    /// For the whole record use [`simulated_kd_min`] / [`simulated_kp_max`].
    Simulated,
}

/// Why a bound could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BoundError {
    /// The linear analysis does not apply (unequal circuits).
    #[error(transparent)]
    Linear(#[from] LinearModelError),
    /// A probe could not be simulated.
    #[error(transparent)]
    Simulation(#[from] SimulationError),
    /// No gain of the scanned range is stable (a sampled loop, or a law other
    /// than the PD).
    #[error(
        "no {searched} makes the linearised loop stable at {held} = {value} (over the whole scan)"
    )]
    NoStableGain {
        /// The gain searched (`kd` or `kp`).
        searched: &'static str,
        /// The gain held (`kp` or `kd`).
        held: &'static str,
        /// Its value, A/rad or A·s/rad.
        value: f64,
    },
    /// The simulated search ended without a boundary.
    #[error(
        "the simulated search ended without a boundary ({status:?}, {simulations} simulations)"
    )]
    NotFound {
        /// How it ended.
        status: BoundaryStatus,
        /// Simulations run.
        simulations: usize,
    },
}

/// kd_min at the model's kp, A·s/rad: no limit cycle for kd ≥ kd_min.
pub fn kd_min(model: &Model, method: Method) -> Result<f64, BoundError> {
    let kp = model.kp_a_per_rad();
    match method {
        Method::PaperEq29 => Ok(eq29_kd_min(&LinearModel::new(model, Damping::Paper)?, kp)),
        Method::Exact(damping) => Ok(kd_range(model, damping)?.0),
        Method::Simulated => value(simulated_kd_min(model, &BoundaryOptions::default())?),
    }
}

/// The stable kd range (kd_min, kd_max) at the model's kp by the exact
/// linear analysis with `damping`, A·s/rad, both edges from one analysis
/// (a sampled loop's pair costs one scan; kd_max is ∞ for a continuous
/// loop).
pub fn kd_range(model: &Model, damping: Damping) -> Result<(f64, f64), BoundError> {
    LinearLoop::new(model, damping)?
        .kd_range()
        .map(|range| (range.kd_min, range.kd_max))
        .ok_or(no_stable_kd(model.kp_a_per_rad()))
}

/// The upper edge of the stable kd range at the model's kp by the exact
/// linear analysis with `damping`, A·s/rad: a sampled loop is unstable
/// again above it; a continuous one has none (infinite).
pub fn kd_max(model: &Model, damping: Damping) -> Result<f64, BoundError> {
    Ok(kd_range(model, damping)?.1)
}

fn no_stable_kd(kp: f64) -> BoundError {
    BoundError::NoStableGain {
        searched: "kd",
        held: "kp",
        value: kp,
    }
}

/// kp_max at the model's kd, A/rad: no limit cycle for kp ≤ kp_max.
pub fn kp_max(model: &Model, method: Method) -> Result<f64, BoundError> {
    let kd = model.kd_a_s_per_rad();
    match method {
        Method::PaperEq29 => Ok(eq29_kp_max(&LinearModel::new(model, Damping::Paper)?, kd)),
        Method::Exact(damping) => {
            LinearLoop::new(model, damping)?
                .kp_max()
                .ok_or(BoundError::NoStableGain {
                    searched: "kp",
                    held: "kd",
                    value: kd,
                })
        }
        Method::Simulated => value(simulated_kp_max(model, &BoundaryOptions::default())?),
    }
}

/// kd_min at the model's kp by simulation, with the whole search record.
pub fn simulated_kd_min(
    model: &Model,
    options: &BoundaryOptions,
) -> Result<SimulatedBoundary, SimulationError> {
    search(model, true, options)
}

/// kp_max at the model's kd by simulation, with the whole search record.
pub fn simulated_kp_max(
    model: &Model,
    options: &BoundaryOptions,
) -> Result<SimulatedBoundary, SimulationError> {
    search(model, false, options)
}

/// What a cycle-free bound rests on.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CycleFreeBasis {
    /// The exact boundary of the origin's linearisation (fluid damping).
    ExactFluidDamping,
    /// The simulated boundary, stricter than the exact one: a stable cycle
    /// coexists with the stable origin beyond the exact boundary (a fold of
    /// the cycle branch), and runs from a large deflection reach it.
    Simulated,
}

/// The bound that keeps the loop free of cycles from any start: the
/// stricter of the exact and the simulated boundary, and which it is.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CycleFree {
    /// The bound, in the gain's unit (kd_min: A·s/rad, kp_max: A/rad).
    pub value: f64,
    /// Which boundary it is.
    pub by: CycleFreeBasis,
    /// One sentence saying why.
    pub note: String,
}

/// The cycle-free kd_min (`kd = true`, no cycle for kd ≥ it) or kp_max
/// (no cycle for kp ≤ it) from the exact boundary and, when given, the
/// simulated one: the simulated boundary counts only where a gain beyond
/// the exact boundary still oscillated.
pub fn cycle_free(exact: f64, simulated: Option<&SimulatedBoundary>, kd: bool) -> CycleFree {
    let beyond = |oscillating: f64| {
        if kd {
            oscillating > exact
        } else {
            oscillating < exact
        }
    };
    match simulated.map(|s| s.outcome.sides()) {
        Some((Some(oscillating), Some(settled))) if beyond(oscillating) => CycleFree {
            value: settled,
            by: CycleFreeBasis::Simulated,
            note: format!(
                "a gain beyond the exact boundary ({exact:.6}) still oscillates ({oscillating:.6}): a stable cycle coexists with the stable origin, so the cycle-free bound is the simulated one, {settled:.6}"
            ),
        },
        Some(_) => CycleFree {
            value: exact,
            by: CycleFreeBasis::ExactFluidDamping,
            note: "the simulated boundary agrees with the exact one (no cycle beyond it from a large deflection)".into(),
        },
        None => CycleFree {
            value: exact,
            by: CycleFreeBasis::ExactFluidDamping,
            note: "the exact boundary of the origin's linearisation; not checked by simulation for coexisting cycles".into(),
        },
    }
}

fn value(boundary: SimulatedBoundary) -> Result<f64, BoundError> {
    boundary.gain().ok_or(BoundError::NotFound {
        status: boundary.outcome.status(),
        simulations: boundary.simulations,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linear::conditions::hurwitz_kd_min;
    use crate::preset::Preset;

    #[test]
    fn each_method_reads_the_held_gain_from_the_model() {
        let model = Preset::paper().model().unwrap();
        let lin = LinearModel::new(&model, Damping::Fluid).unwrap();
        for kp in [0.3, 0.5, 1.0] {
            let m = model.with_gains(kp, 0.0).unwrap();
            assert_eq!(
                kd_min(&m, Method::Exact(Damping::Fluid)).unwrap(),
                hurwitz_kd_min(&lin, kp)
            );
        }
        let m = model.with_gains(0.0, 0.02).unwrap();
        assert_eq!(
            kp_max(&m, Method::PaperEq29).unwrap(),
            eq29_kp_max(&LinearModel::new(&m, Damping::Paper).unwrap(), 0.02)
        );
    }

    #[test]
    fn the_cycle_free_bound_is_the_stricter_of_exact_and_simulated() {
        use crate::boundary::simulated_boundary::{BoundaryOutcome, SearchedGain};
        let boundary = |oscillating_gain: f64, settled_gain: f64| SimulatedBoundary {
            searched: SearchedGain::Kd { kp_a_per_rad: 0.5 },
            outcome: BoundaryOutcome::Found {
                gain: 0.5 * (oscillating_gain + settled_gain),
                oscillating_gain,
                settled_gain,
            },
            tolerance: 1e-4,
            simulations: 10,
            probes: Vec::new(),
        };
        // Bracketing the exact kd_min: the exact one stands.
        let c = cycle_free(0.0238, Some(&boundary(0.0237, 0.0239)), true);
        assert_eq!((c.value, c.by), (0.0238, CycleFreeBasis::ExactFluidDamping));
        // Oscillating beyond it (a cycle coexisting with the stable origin):
        // the settled end of the simulated bracket.
        let c = cycle_free(0.0238, Some(&boundary(0.0300, 0.0301)), true);
        assert_eq!((c.value, c.by), (0.0301, CycleFreeBasis::Simulated));
        // kp_max: beyond means below.
        let c = cycle_free(0.31, Some(&boundary(0.30, 0.29)), false);
        assert_eq!((c.value, c.by), (0.29, CycleFreeBasis::Simulated));
        let c = cycle_free(0.31, None, false);
        assert_eq!(c.by, CycleFreeBasis::ExactFluidDamping);
    }

    #[test]
    fn the_simulated_bound_brackets_itself_from_the_exact_one() {
        // Reference: the exact boundary with fluid damping (model.md §8);
        // the simulated one lies within the bisection tolerance plus 0.5 %.
        let model = Preset::paper()
            .model()
            .unwrap()
            .with_gains(0.5, 0.0)
            .unwrap();
        let exact = kd_min(&model, Method::Exact(Damping::Fluid)).unwrap();
        let simulated = kd_min(&model, Method::Simulated).unwrap();
        assert!(
            (simulated - exact).abs() < 1e-4 + 0.005 * exact,
            "{simulated} vs {exact}"
        );
    }
}
