//! Measured data: the limit cycle in a logged trajectory ([`cycle`]) and the
//! magnetic time constant τ_T and gain ratio k_T/J identified from measured
//! cycle frequencies ([`identify`], model.md §7).
//!
//! The library takes samples in memory; reading files is the binary's job.
//! `docs/measurement.md` explains the estimators and their uncertainties.

pub mod cycle;
pub mod identify;

pub use cycle::{measure_cycle, CycleMeasurement, CycleOptions, MeasureError};
pub use identify::{
    identify, paper_fig13, Fig13Comparison, Identification, IdentifyError, IdentifyOptions,
    MeasuredPoint,
};
