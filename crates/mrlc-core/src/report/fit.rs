//! The fit report: the record of `mrlc fit --json` (and its `fit.json`),
//! and of `mrlc.fit` in Python: the fitted keys of [`crate::fit::fit`] with
//! their uncertainties and, when asked, the plan of the next experiment
//! ([`crate::fit::plan`]), each timed.

use super::provenance::Provenance;
use crate::fit::{
    fit, plan, Candidate, Fit, FitError, FitOptions, FitPoint, PlanOptions, PlannedExperiment,
};
use crate::preset::{Key, Preset};
use crate::validate::check;
use serde::Serialize;
use std::time::Instant;

/// Most measured points of one fit (each costs an orbit per evaluation).
pub const MAX_POINTS: usize = 1000;
/// Most candidates of one plan (each costs 1 + 2·keys orbits).
pub const MAX_CANDIDATES: usize = 1000;

/// Refuses a request too large to run in reasonable time, before any work.
fn check_size(request: &FitRequest) -> Result<(), FitError> {
    let at_most = |field: &str, n: usize, max: usize| {
        check(field, n as f64, n <= max, format!("at most {max}"))
    };
    at_most("points", request.points.len(), MAX_POINTS)?;
    if let Some(p) = &request.plan {
        at_most("plan candidates", p.candidates.len(), MAX_CANDIDATES)?;
    }
    Ok(())
}

/// What to fit, and whether to plan.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct FitRequest {
    /// The keys to fit, in order (real, positive, not the gains).
    pub keys: Vec<Key>,
    /// The measured points (none: plan only, without data).
    pub points: Vec<FitPoint>,
    /// How to fit. Default: [`FitOptions::default`].
    pub options: FitOptions,
    /// Plan the next experiment over these candidates (none: no plan).
    pub plan: Option<PlanRequest>,
}

impl FitRequest {
    /// A fit of `keys` to `points` with the default options, no plan.
    pub fn new(keys: Vec<Key>, points: Vec<FitPoint>) -> FitRequest {
        FitRequest {
            keys,
            points,
            options: FitOptions::default(),
            plan: None,
        }
    }
}

/// Where and how to plan the next cycle.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct PlanRequest {
    /// The gain pairs at which a cycle could be measured.
    pub candidates: Vec<Candidate>,
    /// How to plan; its `fit` options are replaced by the request's.
    pub options: PlanOptions,
}

impl PlanRequest {
    /// Every `kp × kd` pair (A/rad × A·s/rad) as a candidate, default options.
    pub fn grid(kps: &[f64], kds: &[f64]) -> PlanRequest {
        let candidates = kps
            .iter()
            .flat_map(|&kp| {
                kds.iter().map(move |&kd| Candidate {
                    kp_a_per_rad: kp,
                    kd_a_s_per_rad: kd,
                })
            })
            .collect();
        PlanRequest {
            candidates,
            options: PlanOptions::default(),
        }
    }
}

/// `fit --json`: the fit's fields flattened beside the provenance (absent
/// when there were no points), then the plan and the times.
#[derive(Debug, Clone, Serialize)]
pub struct FitReport {
    /// The preset and its settings.
    #[serde(flatten)]
    pub provenance: Provenance,
    /// The fitted keys, in order.
    pub free_keys: Vec<&'static str>,
    /// The fit (none: plan only).
    #[serde(flatten)]
    pub fit: Option<Fit>,
    /// Each candidate's predicted σ (none: not asked for).
    pub plan: Option<Vec<PlannedExperiment>>,
    /// Wall time of the fit, s.
    pub fit_time_s: f64,
    /// Wall time of the plan, s.
    pub plan_time_s: f64,
}

/// Which step of a [`FitRequest`] failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FitReportError {
    /// The fit was refused or failed.
    #[error("the fit failed")]
    Fit(#[source] FitError),
    /// The plan was refused or failed.
    #[error("the plan failed")]
    Plan(#[source] FitError),
}

impl FitReportError {
    /// The fit's or the plan's own error.
    pub fn inner(&self) -> &FitError {
        match self {
            FitReportError::Fit(e) | FitReportError::Plan(e) => e,
        }
    }
}

/// Fits `request.keys` of `base` to `request.points` and, when asked, plans
/// the next cycle at the fitted values (at `base`'s without points).
/// Without points and without a plan: [`FitError::NoPoints`]; more than
/// [`MAX_POINTS`] points or [`MAX_CANDIDATES`] candidates are refused up
/// front.
pub fn fit_report(
    provenance: Provenance,
    base: &Preset,
    request: &FitRequest,
) -> Result<FitReport, FitReportError> {
    if request.points.is_empty() && request.plan.is_none() {
        return Err(FitReportError::Fit(FitError::NoPoints));
    }
    check_size(request).map_err(FitReportError::Fit)?;
    let start = Instant::now();
    let fitted = match request.points.is_empty() {
        true => None,
        false => Some(
            fit(base, &request.keys, &request.points, &request.options)
                .map_err(FitReportError::Fit)?,
        ),
    };
    let fit_time_s = start.elapsed().as_secs_f64();
    let start = Instant::now();
    let planned = match &request.plan {
        None => None,
        Some(p) => {
            let mut options = p.options;
            options.fit = request.options;
            let at = fitted.as_ref().map_or(base, |f| &f.preset);
            let information = fitted.as_ref().map(|f| &f.information);
            let planned = plan(at, &request.keys, information, &p.candidates, &options);
            Some(planned.map_err(FitReportError::Plan)?)
        }
    };
    Ok(FitReport {
        provenance,
        free_keys: request.keys.iter().map(Key::name).collect(),
        fit: fitted,
        plan: planned,
        fit_time_s,
        plan_time_s: start.elapsed().as_secs_f64(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fig13() -> Vec<FitPoint> {
        FitPoint::paper()
    }

    fn keys(names: &[&str]) -> Vec<Key> {
        names.iter().map(|k| k.parse().unwrap()).collect()
    }

    #[test]
    fn the_report_flattens_the_fit_beside_the_plan() {
        let preset = Preset::paper();
        let mut request = FitRequest::new(
            keys(&["magnetic.lambda_per_s", "magnetic.c_per_m_s"]),
            fig13(),
        );
        request.plan = Some(PlanRequest::grid(&[1.5], &[0.0]));
        let report = fit_report(Provenance::new(&preset, vec![]), &preset, &request).unwrap();
        let json = serde_json::to_value(&report).unwrap();
        let object = json.as_object().unwrap();
        for key in ["preset", "free_keys", "parameters", "points", "plan"] {
            assert!(object.contains_key(key), "{key} missing");
        }
        // Fig. 13 both reproduced (λ and c free: an exact fit, mod.rs docs).
        let fit = report.fit.as_ref().unwrap();
        for p in &fit.points {
            assert!((p.fitted_frequency_hz / p.frequency_hz - 1.0).abs() < 1e-6);
        }
        assert_eq!(report.plan.unwrap().len(), 1);
    }

    #[test]
    fn a_plan_without_points_has_no_fit_and_nothing_is_refused() {
        let preset = Preset::paper();
        let mut request = FitRequest::new(keys(&["magnetic.lambda_per_s"]), vec![]);
        let none = fit_report(Provenance::default(), &preset, &request).unwrap_err();
        assert_eq!(none, FitReportError::Fit(FitError::NoPoints));
        request.plan = Some(PlanRequest::grid(&[1.0], &[0.0]));
        let report = fit_report(Provenance::default(), &preset, &request).unwrap();
        let json = serde_json::to_value(&report).unwrap();
        assert!(json.get("parameters").is_none() && json.get("plan").is_some());
    }

    #[test]
    fn too_many_points_or_candidates_are_refused_up_front() {
        let preset = Preset::paper();
        let point = FitPoint::frequency(1.0, 0.0, 1.9);
        let keys = keys(&["magnetic.lambda_per_s"]);
        let mut request = FitRequest::new(keys, vec![point; MAX_POINTS + 1]);
        let start = Instant::now();
        let e = fit_report(Provenance::default(), &preset, &request).unwrap_err();
        assert!(matches!(e.inner(), FitError::OutOfRange(o) if o.field == "points"));
        request.points.truncate(1);
        request.plan = Some(PlanRequest::grid(&vec![1.0; MAX_CANDIDATES + 1], &[0.0]));
        let e = fit_report(Provenance::default(), &preset, &request).unwrap_err();
        assert!(
            matches!(e, FitReportError::Fit(FitError::OutOfRange(ref o)) if o.field == "plan candidates")
        );
        assert!(
            start.elapsed().as_secs_f64() < 1.0,
            "refused before any orbit"
        );
    }
}
