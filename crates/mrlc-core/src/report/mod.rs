//! Serialisable reports, one per front-end command (`simulate`, `bound`,
//! `predict`, `orbit`): the records the CLI prints with `--json`, the Python
//! module returns as dicts and the web API answers with. Built here, once,
//! so that the three front ends never drift apart in their keys.

pub mod bound;
pub mod fit;
pub mod map;
pub mod map_stream;
pub mod measure;
pub mod orbit;
pub mod prediction;
pub mod simulation;
pub mod trajectory;

pub use bound::{
    bound_report, solve_report, BoundReport, BoundRequest, BoundarySide, E7Row, Methods,
    OperatingPoint,
};
pub use orbit::{orbit_report, OrbitReport};
pub use prediction::{prediction_report, PredictionReport};
pub use simulation::{simulation_summary, InitialState, SimulationSummary};

use crate::analysis::{
    BoundError, LinearModelError, MarginsError, PredictionError, RobustError, SolveError,
};
use crate::orbit::OrbitError;
use crate::preset::{Preset, PresetError};
use crate::simulate::SimulationError;
use crate::validate::OutOfRange;
use serde::{Deserialize, Serialize};

/// Which preset a report is of: its name and the `key=value` settings
/// applied on top of it (the CLI's `--set`, in order).
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Provenance {
    /// The preset's name.
    pub preset: String,
    /// The settings applied to it, `key=value`.
    pub settings: Vec<String>,
}

impl Provenance {
    /// The provenance of `preset` with `settings` applied.
    pub fn new(preset: &Preset, settings: Vec<String>) -> Provenance {
        Provenance {
            preset: preset.name.clone(),
            settings,
        }
    }
}

/// Why a report could not be built.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ReportError {
    /// The preset is invalid.
    #[error(transparent)]
    Preset(#[from] PresetError),
    /// A value is out of range.
    #[error(transparent)]
    OutOfRange(#[from] OutOfRange),
    /// A gain bound failed.
    #[error(transparent)]
    Bound(#[from] BoundError),
    /// The linear analysis does not apply.
    #[error("the linear analysis does not apply: {0}")]
    Linear(LinearModelError),
    /// The harmonic-balance prediction failed.
    #[error(transparent)]
    Prediction(#[from] PredictionError),
    /// No periodic orbit was found.
    #[error(transparent)]
    Orbit(#[from] OrbitError),
    /// A simulation failed.
    #[error(transparent)]
    Simulation(#[from] SimulationError),
    /// The margins at the operating point cannot be computed.
    #[error(transparent)]
    Margins(#[from] MarginsError),
    /// The key cannot be solved for.
    #[error(transparent)]
    Solve(#[from] SolveError),
    /// The robust bound was refused.
    #[error(transparent)]
    Robust(#[from] RobustError),
}

// Not `#[from]`, which would also make the inner error the source: the
// message already carries it, and a chained display (`{:#}`) would print
// it twice.
impl From<LinearModelError> for ReportError {
    fn from(e: LinearModelError) -> Self {
        ReportError::Linear(e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::{kd_min, Damping, Method};

    #[test]
    fn the_bound_report_carries_the_librarys_exact_kd_min() {
        let preset = Preset::paper();
        let request = BoundRequest {
            kp_a_per_rad: Some(0.3),
            simulated: None,
            ..BoundRequest::default()
        };
        let report = bound_report(Provenance::new(&preset, vec![]), &preset, &request).unwrap();
        let model = preset.model().unwrap().with_gains(0.3, 0.0).unwrap();
        let exact = kd_min(&model, Method::Exact(Damping::Fluid)).unwrap();
        assert_eq!(report.kd_min.unwrap().exact_fluid_damping, exact);
        assert!(report.e7.is_empty(), "E7 is only at kp = 0.5");
    }
}
