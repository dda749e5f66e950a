//! Measured data: whether a logged trajectory holds a limit cycle and, if
//! it does, the cycle ([`cycle`], with its detection in [`detect`] and its
//! records in [`record`]), the magnetic time constant τ_T and gain ratio
//! k_T/J identified from measured cycle frequencies ([`identify`], model.md
//! §7), and the paper's Fig. 13 measurement under those relations
//! ([`fig13`]); [`waveforms`] is a catalogue of cycle shapes with known
//! answers that checks the first.
//!
//! The library takes samples in memory; reading files is the binary's job.
//! `docs/measurement.md` explains the estimators and their uncertainties.

mod centre;
pub mod cycle;
pub mod detect;
mod events;
pub mod fig13;
pub mod identify;
mod noise;
pub mod record;
mod select;
mod signal;
pub mod waveforms;

pub use cycle::{examine_log, measure_cycle, validate_samples};
pub use detect::Detection;
pub use fig13::{paper_fig13, Fig13Comparison, FIG13_POINTS, TABLE1_LAMBDA_PER_S};
pub use identify::{identify, Identification, IdentifyError, IdentifyOptions, MeasuredPoint};
pub use record::{
    CycleClass, CycleMeasurement, CycleOptions, CycleRecord, MeasureError, Stationarity, Verdict,
    Warning, WarningKind,
};
