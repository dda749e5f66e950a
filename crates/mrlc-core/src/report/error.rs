//! Why a report could not be made: every analysis's refusal in one type.

use crate::boundary::{BoundError, RobustError, SolveError};
use crate::linear::{LinearModelError, MarginsError};
use crate::measure::IdentifyError;
use crate::orbit::OrbitError;
use crate::prediction::hunting::HuntingError;
use crate::prediction::{NyquistError, PredictionError};
use crate::preset::PresetError;
use crate::simulate::SimulationError;
use crate::sweep::SweepError;
use crate::validate::OutOfRange;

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
    /// The stick–slip prediction failed.
    #[error(transparent)]
    Hunting(#[from] HuntingError),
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
    /// The Nyquist diagram cannot be drawn (the linear model does not apply).
    #[error("the linear analysis does not apply: {0}")]
    Nyquist(NyquistError),
    /// A sweep (a map) was refused or failed (boxed: the error is large).
    #[error(transparent)]
    Sweep(Box<SweepError>),
    /// The quasi-linear identification failed.
    #[error(transparent)]
    Identify(#[from] IdentifyError),
    /// The report is laid out in kp and kd, which the law does not use.
    #[error("{report} is laid out in kp and kd, and a transfer_function takes its gains from its coefficients: use bound (its margins), predict, orbit, continue or simulate for it")]
    NeedsGains {
        /// The report refused.
        report: &'static str,
    },
    /// A design's reference is a step, which has no tracking report.
    #[error("reference: a step has no tracking report, and its response is what the margins and the simulated map already judge; give the design a ramp, sine or table to check its gains on")]
    StepReference,
    /// The design's tracking run gave no report.
    #[error("the tracking check of the design's gains: {why}")]
    TrackingRun {
        /// Why.
        why: String,
    },
    /// A claim of the reproduction could not be checked.
    #[error("checking {claim}: {error}")]
    Claim {
        /// The claim's short name.
        claim: &'static str,
        /// Why.
        error: Box<ReportError>,
    },
}

// Not `#[from]`, which would also make the inner error the source: the
// message already carries it, and a chained display (`{:#}`) would print
// it twice.
impl From<LinearModelError> for ReportError {
    fn from(e: LinearModelError) -> Self {
        ReportError::Linear(e)
    }
}

impl From<NyquistError> for ReportError {
    fn from(e: NyquistError) -> Self {
        ReportError::Nyquist(e)
    }
}

impl From<SweepError> for ReportError {
    fn from(e: SweepError) -> Self {
        ReportError::Sweep(Box::new(e))
    }
}
