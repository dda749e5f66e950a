//! Measured data: the limit cycle in a logged trajectory ([`cycle`]), the
//! magnetic time constant τ_T and gain ratio k_T/J identified from measured
//! cycle frequencies ([`identify`], model.md §7), and the paper's Fig. 13
//! measurement under those relations ([`fig13`]); [`waveforms`] is a
//! catalogue of cycle shapes with known answers that checks the first.
//!
//! The library takes samples in memory; reading files is the binary's job.
//! `docs/measurement.md` explains the estimators and their uncertainties.

pub mod cycle;
mod events;
pub mod fig13;
pub mod identify;
mod signal;
pub mod waveforms;

pub use cycle::{
    measure_cycle, CycleClass, CycleMeasurement, CycleOptions, CycleRecord, MeasureError,
};
pub use fig13::{paper_fig13, Fig13Comparison, FIG13_POINTS, TABLE1_LAMBDA_PER_S};
pub use identify::{identify, Identification, IdentifyError, IdentifyOptions, MeasuredPoint};
