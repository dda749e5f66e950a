//! The measurement report: what a log holds (`measure --json`): the
//! verdict, with the measured cycle or the detection that found none.

use crate::measure::{
    examine_log, CycleMeasurement, CycleOptions, Detection, MeasureError, Verdict,
};
use serde::Serialize;

/// `measure --json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeasurementReport {
    /// Where the samples came from (the log's path, or a front end's name
    /// for samples it holds in memory).
    pub log: String,
    /// Samples in the log.
    pub samples: usize,
    /// The verdict (`verdict`: `cycle` or `no_cycle`) and what goes with it.
    #[serde(flatten)]
    pub verdict: ReportVerdict,
}

/// The verdict of a report.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "verdict", rename_all = "snake_case")]
pub enum ReportVerdict {
    /// A cycle: its measurement, whose `detection` found it.
    Cycle(Box<CycleMeasurement>),
    /// No cycle: why, and the detection.
    NoCycle {
        /// Why, in one sentence.
        reason: String,
        /// The test that found no cycle.
        detection: Box<Detection>,
    },
}

impl MeasurementReport {
    /// The measured cycle, if the log holds one.
    pub fn measurement(&self) -> Option<&CycleMeasurement> {
        match &self.verdict {
            ReportVerdict::Cycle(m) => Some(m),
            ReportVerdict::NoCycle { .. } => None,
        }
    }
}

/// Examines the samples (`time_s` s, `position_rad` rad) of the log named
/// `log`: a cycle or none; refused when they cannot be measured.
pub fn measurement_report(
    log: String,
    time_s: &[f64],
    position_rad: &[f64],
    options: &CycleOptions,
) -> Result<MeasurementReport, MeasureError> {
    let verdict = match examine_log(time_s, position_rad, options)? {
        Verdict::Cycle(m) => ReportVerdict::Cycle(m),
        Verdict::NoCycle(detection) => ReportVerdict::NoCycle {
            reason: detection.no_cycle_reason(),
            detection,
        },
    };
    Ok(MeasurementReport {
        log,
        samples: time_s.len(),
        verdict,
    })
}
