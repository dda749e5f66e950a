//! The measurement report: the cycle measured in a log (`measure --json`).

use crate::measure::{measure_cycle, CycleMeasurement, CycleOptions, MeasureError};
use serde::Serialize;

/// `measure --json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeasurementReport {
    /// Where the samples came from (the log's path, or a front end's name
    /// for samples it holds in memory).
    pub log: String,
    /// Samples in the log.
    pub samples: usize,
    /// The measurement.
    #[serde(flatten)]
    pub measurement: CycleMeasurement,
}

/// Measures the cycle in the samples (`time_s` s, `position_rad` rad) of
/// the log named `log`.
pub fn measurement_report(
    log: String,
    time_s: &[f64],
    position_rad: &[f64],
    options: &CycleOptions,
) -> Result<MeasurementReport, MeasureError> {
    Ok(MeasurementReport {
        log,
        samples: time_s.len(),
        measurement: measure_cycle(time_s, position_rad, options)?,
    })
}
