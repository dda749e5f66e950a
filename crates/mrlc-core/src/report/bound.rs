//! The bound report: the gain bound for no limit cycle by every method
//! (eq. 29 as printed, the exact boundary with each damping, and bisection
//! with the full model), side by side (model.md §8, §11, E7).

use super::{Provenance, ReportError};
use crate::analysis::{
    cycle_free, kd_min, kp_max, simulated_kd_min, simulated_kp_max, BoundaryOptions, CycleFree,
    Damping, Method, SimulatedBoundary,
};
use crate::{Model, Preset};
use serde::Serialize;

/// The paper's reported kd_min at kp = 0.5 (Sec. IV-A, Fig. 12), A·s/rad.
pub const PAPER_KD_MIN: f64 = 0.025;
/// The kp of that report, A/rad.
pub const PAPER_KD_MIN_KP: f64 = 0.5;
/// Relative difference within which a method "gives" the paper's 0.025.
pub const E7_TOLERANCE: f64 = 0.05;

/// What to bound.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct BoundRequest {
    /// kp, A/rad: report kd_min at this kp (default: the preset's kp).
    pub kp_a_per_rad: Option<f64>,
    /// kd, A·s/rad: report kp_max at this kd instead (when `kp_a_per_rad`
    /// is `None`).
    pub kd_a_s_per_rad: Option<f64>,
    /// Find the boundary by simulation too, with these options.
    pub simulated: Option<BoundaryOptions>,
}

impl Default for BoundRequest {
    /// kd_min at the preset's kp, simulated with the default options.
    fn default() -> Self {
        BoundRequest {
            kp_a_per_rad: None,
            kd_a_s_per_rad: None,
            simulated: Some(BoundaryOptions::default()),
        }
    }
}

/// One bound by every method.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Methods {
    /// Eq. 29 as printed, with b_lin = b (the paper's τ_l = J/b).
    pub paper_eq29: f64,
    /// The exact boundary with the paper's damping.
    pub exact_paper_damping: f64,
    /// The exact boundary with the fluid's damping (the loop as configured).
    pub exact_fluid_damping: f64,
    /// Bisection with the full model, if asked for.
    pub simulated: Option<SimulatedBoundary>,
    /// The stricter of the exact (fluid damping) and the simulated boundary.
    pub cycle_free: CycleFree,
}

/// E7: whether one method gives the paper's kd_min = 0.025.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct E7Row {
    /// The method's key in [`Methods`].
    pub method: &'static str,
    /// Its kd_min, A·s/rad (None when the simulated boundary found none).
    pub kd_min_a_s_per_rad: Option<f64>,
    /// kd_min / 0.025 − 1.
    pub relative_to_0_025: Option<f64>,
    /// Within 5 % of 0.025.
    pub gives_0_025: Option<bool>,
}

/// `bound --json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BoundReport {
    /// The preset and its settings.
    #[serde(flatten)]
    pub provenance: Provenance,
    /// Which exact boundary `exact_*` is: `continuous_hurwitz` (§8), or
    /// `sampled_discrete` (the sampled loop's eigenvalues, §11).
    pub exact_boundary: &'static str,
    /// kp, A/rad (when kd_min is reported).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kp_a_per_rad: Option<f64>,
    /// kd, A·s/rad (when kp_max is reported).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kd_a_s_per_rad: Option<f64>,
    /// kd_min, A·s/rad.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kd_min: Option<Methods>,
    /// kp_max, A/rad.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kp_max: Option<Methods>,
    /// E7, at kp = 0.5 only: which method gives the paper's kd_min = 0.025
    /// (within 5 %).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub e7: Vec<E7Row>,
}

/// Bounds the gains of `preset` as `request` asks.
pub fn bound_report(
    provenance: Provenance,
    preset: &Preset,
    request: &BoundRequest,
) -> Result<BoundReport, ReportError> {
    let simulated = request.simulated.as_ref();
    let mut report = BoundReport {
        provenance,
        exact_boundary: match preset.sampled_loop()? {
            Some(_) => "sampled_discrete",
            None => "continuous_hurwitz",
        },
        kp_a_per_rad: None,
        kd_a_s_per_rad: None,
        kd_min: None,
        kp_max: None,
        e7: Vec::new(),
    };
    match (request.kp_a_per_rad, request.kd_a_s_per_rad) {
        (None, Some(kd)) => {
            let model = preset.model()?.with_gains(0.0, kd)?;
            report.kd_a_s_per_rad = Some(kd);
            report.kp_max = Some(kp_max_methods(&model, simulated)?);
        }
        (kp, _) => {
            let kp = kp.unwrap_or(preset.controller.kp_a_per_rad);
            let model = preset.model()?.with_gains(kp, 0.0)?;
            report.kp_a_per_rad = Some(kp);
            let methods = kd_min_methods(&model, simulated)?;
            if kp == PAPER_KD_MIN_KP {
                report.e7 = e7_rows(&methods);
            }
            report.kd_min = Some(methods);
        }
    }
    Ok(report)
}

/// kp_max at the model's kd by every method; simulated only with options.
fn kp_max_methods(
    model: &Model,
    simulated: Option<&BoundaryOptions>,
) -> Result<Methods, ReportError> {
    let exact = kp_max(model, Method::Exact(Damping::Fluid))?;
    let simulated = simulated
        .map(|options| simulated_kp_max(model, options))
        .transpose()?;
    Ok(Methods {
        paper_eq29: kp_max(model, Method::PaperEq29)?,
        exact_paper_damping: kp_max(model, Method::Exact(Damping::Paper))?,
        exact_fluid_damping: exact,
        cycle_free: cycle_free(exact, simulated.as_ref(), false),
        simulated,
    })
}

/// kd_min at the model's kp by every method; simulated only with options.
fn kd_min_methods(
    model: &Model,
    simulated: Option<&BoundaryOptions>,
) -> Result<Methods, ReportError> {
    let exact = kd_min(model, Method::Exact(Damping::Fluid))?;
    let simulated = simulated
        .map(|options| simulated_kd_min(model, options))
        .transpose()?;
    Ok(Methods {
        paper_eq29: kd_min(model, Method::PaperEq29)?,
        exact_paper_damping: kd_min(model, Method::Exact(Damping::Paper))?,
        exact_fluid_damping: exact,
        cycle_free: cycle_free(exact, simulated.as_ref(), true),
        simulated,
    })
}

/// E7's rows: each method against the paper's 0.025.
fn e7_rows(m: &Methods) -> Vec<E7Row> {
    let row = |method, v: Option<f64>| {
        let rel = v.map(|v| v / PAPER_KD_MIN - 1.0);
        E7Row {
            method,
            kd_min_a_s_per_rad: v,
            relative_to_0_025: rel,
            gives_0_025: rel.map(|r| r.abs() <= E7_TOLERANCE),
        }
    };
    vec![
        row("paper_eq29", Some(m.paper_eq29)),
        row("exact_paper_damping", Some(m.exact_paper_damping)),
        row("exact_fluid_damping", Some(m.exact_fluid_damping)),
        row("simulated", m.simulated.as_ref().and_then(|s| s.gain())),
    ]
}
