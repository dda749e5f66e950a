//! The design's tracking check (docs/design.md): the operating point's
//! gains run on the reference the design is for, from rest, and the run's
//! tracking report (docs/references.md) — an independent check of the
//! gains by simulation, beside the margins of the loop linearised about
//! rest.

use super::error::ReportError;
use super::simulation::{InitialState, StuckSummary};
use crate::model::reference::Reference;
use crate::request::DesignRequest;
use crate::simulate::{Sample, Termination};
use crate::tracking::{TrackingError, TrackingReport, TrackingSamples};
use crate::Preset;
use serde::Serialize;

/// The tracking run of the design's gains and what it shows.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DesignTracking {
    /// kp of the run, A/rad (the operating point's).
    pub kp_a_per_rad: f64,
    /// kd of the run, A·s/rad.
    pub kd_a_s_per_rad: f64,
    /// The reference tracked, in its structured form.
    pub reference: Reference,
    /// The run's initial state (rest).
    pub initial_state: InitialState,
    /// The run's end, s.
    pub t_end_s: f64,
    /// The rate of the samples the report reads, Hz.
    pub sample_rate_hz: f64,
    /// How the link stuck by friction, if it did.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub stuck: Option<StuckSummary>,
    /// The tracking report (docs/references.md).
    pub report: TrackingReport,
}

/// Refuses, before anything is computed, a reference the check cannot
/// read: a step (no tracking report), a sine at or above a sampled
/// loop's Nyquist frequency, a settling time past the run's end.
pub fn check_reference(preset: &Preset, request: &DesignRequest) -> Result<(), ReportError> {
    let Some(run) = request.tracking_request(0.0, 0.0) else {
        return Ok(());
    };
    if run.reference.as_ref().is_some_and(Reference::is_step) {
        return Err(ReportError::StepReference);
    }
    run.scenario().validate_for(&preset.model()?)?;
    run.tracking_options()?;
    Ok(())
}

/// The tracking check at `preset`'s gains (`None` without a reference).
pub fn tracking_check(
    preset: &Preset,
    request: &DesignRequest,
) -> Result<Option<DesignTracking>, ReportError> {
    let (kp, kd) = (
        preset.controller.kp_a_per_rad,
        preset.controller.kd_a_s_per_rad,
    );
    let (Some(reference), Some(run)) =
        (request.reference.clone(), request.tracking_request(kp, kd))
    else {
        return Ok(None);
    };
    let model = run.preset(preset)?.model()?;
    let scenario = run.scenario();
    scenario.validate_for(&model)?;
    let options = run.options(Some(run.sample_rate_hz(&model)));
    options.validate()?;
    let mut tracked = TrackingSamples::default();
    let sim = crate::simulate(&model, &scenario, &options, |s: &Sample| tracked.push(s))?;
    if sim.termination != Termination::Completed {
        return Err(ReportError::TrackingRun {
            why: format!(
                "the run stopped at t = {} s ({:?})",
                sim.final_time_s, sim.termination
            ),
        });
    }
    let report = tracked
        .report(&scenario.excitation, &run.tracking_options()?)
        .ok_or_else(|| ReportError::TrackingRun {
            why: "the run kept no samples".into(),
        })?
        .map_err(|e| match e {
            TrackingError::OutOfRange(o) => ReportError::OutOfRange(o),
            other => ReportError::TrackingRun {
                why: other.to_string(),
            },
        })?;
    let x0 = scenario.initial_state;
    Ok(Some(DesignTracking {
        kp_a_per_rad: kp,
        kd_a_s_per_rad: kd,
        reference,
        initial_state: InitialState {
            position_rad: x0[0],
            velocity_rad_s: x0[1],
            field1_a_m: x0[2],
            field2_a_m: x0[3],
        },
        t_end_s: scenario.end_s,
        sample_rate_hz: options.sample_rate_hz.unwrap_or_default(),
        stuck: StuckSummary::of(&sim.stuck),
        report,
    }))
}
