//! The bound report: the gain bound for no limit cycle by every method
//! (eq. 29 as printed, the exact boundary with each damping, and bisection
//! with the full model), side by side (model.md §8, §11, E7).
//!
//! With both gains given it is the report of an operating point: kd_min at
//! its kp and kp_max at its kd, the margins of the linearised loop
//! ([`crate::linear::margins`]) and which side of every boundary the point
//! is on. A request may also solve for the boundary value of any key
//! ([`crate::boundary::solve`]) and bound everything over a box of uncertain
//! values ([`crate::boundary::robust`]).
//!
//! Under a load (model.md §13) every exact answer is the loop's linearised
//! about its loaded rest, which the report states ([`LinearisedAbout`]).

use super::error::ReportError;
use super::provenance::Provenance;
use crate::boundary::robust::{robust_bounds, RobustBounds, RobustOptions};
use crate::boundary::solve::{confirm, solve, SolveOptions, Solved};
use crate::boundary::BoundError;
use crate::boundary::{
    cycle_free, kd_max, kd_min, kp_max, simulated_kd_min, simulated_kp_max, BoundaryOptions,
    CycleFree, Method, SimulatedBoundary,
};
use crate::linear::{margins, Damping, LinearLoop, LinearModel, Margins};
use crate::model::controller::Law;
use crate::preset::Key;
use crate::request::BoundRequest;
use crate::{Model, Preset};
use serde::Serialize;

/// The paper's reported kd_min at kp = 0.5 (Sec. IV-A, Fig. 12), A·s/rad.
pub const PAPER_KD_MIN: f64 = 0.025;
/// The kp of that report, A/rad.
pub const PAPER_KD_MIN_KP: f64 = 0.5;
/// Relative difference within which a method "gives" the paper's 0.025.
pub const E7_TOLERANCE: f64 = 0.05;

/// Which side of one boundary the operating point is on.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BoundarySide {
    /// `kd_min`, `kp_max` or `kd_max` (a sampled loop's upper kd edge).
    pub boundary: &'static str,
    /// The method's key in [`Methods`] (`exact_fluid_damping`, ...).
    pub method: &'static str,
    /// The boundary, A·s/rad (kd_min and kd_max rows).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kd_a_s_per_rad: Option<f64>,
    /// The boundary, A/rad (kp_max rows).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kp_a_per_rad: Option<f64>,
    /// The boundary, A/(rad·s) (ki_max rows, a PID).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ki_a_per_rad_s: Option<f64>,
    /// `cycle_free` or `cycle`: the side the operating point is on.
    pub side: &'static str,
    /// How far inside the cycle-free side (> 0) or outside (< 0), relative
    /// to the boundary: kd/kd_min − 1, 1 − kp/kp_max, 1 − kd/kd_max (absent
    /// when the boundary is 0: every kd ≥ 0 is on its cycle-free side).
    pub relative_margin: Option<f64>,
}

/// The report of an operating point (both gains given).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OperatingPoint {
    /// ki_max of a PID at this kp and kd, exact, A/(rad·s) (absent for
    /// another law).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ki_max_a_per_rad_s: Option<f64>,
    /// kp_max at this kd, exact (the damping of `margins`), A/rad; absent
    /// for a law without kp and kd (a transfer function).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kp_max_a_per_rad: Option<f64>,
    /// kd_min at this kp, exact, A·s/rad; absent for a law without kp and kd.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kd_min_a_s_per_rad: Option<f64>,
    /// The sampled loop's upper kd edge at this kp, A·s/rad (absent:
    /// continuous, none).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kd_max_a_s_per_rad: Option<f64>,
    /// The point is on the cycle-free side of every exact boundary (and of
    /// the simulated ones, when simulated).
    pub cycle_free: bool,
    /// The margins of the linearised loop.
    pub margins: Margins,
    /// Which side of every boundary the point is on.
    pub sides: Vec<BoundarySide>,
}

/// One bound by every method.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Methods {
    /// Eq. 29 as printed, with b_lin = b (the paper's τ_l = J/b); a PD
    /// formula, absent (null) for another law.
    pub paper_eq29: Option<f64>,
    /// The exact boundary with the paper's damping (null when no gain is
    /// stable with it).
    pub exact_paper_damping: Option<f64>,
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

/// The loaded rest the exact answers are linearised about (model.md §13),
/// at one kp: a PD holds its load with a steady error, so its rest moves
/// with kp (kd_min at a kp is that kp's; kp_max is found over the rests of
/// each kp, and this is the rest at kp_max).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LinearisedAbout {
    /// The kp of this rest, A/rad.
    pub kp_a_per_rad: f64,
    /// θ_eq, rad.
    pub position_rad: f64,
    /// i_eq, A: the current that holds the load.
    pub current_a: f64,
    /// H_eq, the powered clutch's field, A/m.
    pub field_a_m: f64,
    /// k_T there, the torque slope G·℘1·τ_y'(H_eq)·c/λ, N·m/A.
    pub torque_slope_n_m_per_a: f64,
    /// The load's torque there, N·m.
    pub load_torque_n_m: f64,
    /// k_load = dτ_load/dθ there, N·m/rad.
    pub load_stiffness_n_m_per_rad: f64,
    /// The wall's damping in contact there, N·m·s/rad (in b_lin).
    pub load_damping_n_m_s_per_rad: f64,
    /// The rest moves with kp: a law with a finite static gain holding a
    /// load that acts at θ = 0 (an integrator rests at θ = 0 at any kp).
    pub moves_with_kp: bool,
}

impl LinearisedAbout {
    /// The rest of `model` at its gains; `None` without a load, or at the
    /// unloaded origin (a load that does not act at rest).
    pub fn of(model: &Model) -> Result<Option<Self>, ReportError> {
        if model.plant().load.is_none() {
            return Ok(None);
        }
        let lin = LinearModel::new(model, Damping::Fluid)?;
        let rest = lin.rest;
        if rest.is_origin() {
            return Ok(None);
        }
        Ok(Some(LinearisedAbout {
            kp_a_per_rad: model.kp_a_per_rad(),
            position_rad: rest.position_rad,
            current_a: rest.current_a,
            field_a_m: rest.field_a_m,
            torque_slope_n_m_per_a: lin.k_t_n_m_per_a,
            load_torque_n_m: rest.load_torque_n_m,
            load_stiffness_n_m_per_rad: rest.load_stiffness_n_m_per_rad,
            load_damping_n_m_s_per_rad: rest.load_damping_n_m_s_per_rad,
            // An integrator rests at θ = 0 whatever its gains.
            moves_with_kp: rest.position_rad != 0.0,
        }))
    }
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
    /// The loaded rest the exact answers are linearised about (absent
    /// without a load acting at rest).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub linearised_about: Option<LinearisedAbout>,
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
    /// The operating point's margins and sides (both gains given).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub operating_point: Option<OperatingPoint>,
    /// The solved key's boundary value.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub solved: Option<Solved>,
    /// The worst cases over the box of uncertain values.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub robust: Option<RobustBounds>,
    /// What of the model the linear analysis leaves out, in words (empty:
    /// nothing).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub left_out: Vec<String>,
}

/// What of `preset`'s model the linear analysis leaves out.
fn left_out(preset: &Preset) -> Result<Vec<String>, ReportError> {
    let model = preset.model()?;
    Ok(model
        .plant()
        .load
        .friction
        .map(|f| {
            format!(
                "friction (load.coulomb_friction_n_m = {} N·m, load.stiction_n_m = {} N·m): a stuck link has no linearisation, so these bounds are the frictionless loop's; friction's own cycles are simulate's and orbit's (docs/loads.md)",
                f.coulomb_n_m, f.stiction_n_m
            )
        })
        .into_iter()
        .collect())
}

/// Bounds the gains of `preset` as `request` asks.
pub fn bound_report(
    provenance: Provenance,
    preset: &Preset,
    request: &BoundRequest,
) -> Result<BoundReport, ReportError> {
    request.validate()?;
    let mut report = BoundReport {
        provenance,
        exact_boundary: super::map_stream::boundary_kind(preset)?,
        linearised_about: None,
        kp_a_per_rad: None,
        kd_a_s_per_rad: None,
        kd_min: None,
        kp_max: None,
        e7: Vec::new(),
        operating_point: None,
        solved: None,
        robust: None,
        left_out: left_out(preset)?,
    };
    bound_gains(&mut report, preset, request)?;
    let at_gains = preset.with_gains(
        request
            .kp_a_per_rad
            .unwrap_or(preset.controller.kp_a_per_rad),
        request
            .kd_a_s_per_rad
            .unwrap_or(preset.controller.kd_a_s_per_rad),
    )?;
    let solve_key = request.solve_key()?;
    if let Some(key) = &solve_key {
        report.solved = Some(solve_report(&at_gains, key, request)?);
    }
    let ranges = request.uncertain_ranges()?;
    if !ranges.is_empty() {
        let options = RobustOptions {
            damping: request.damping,
            ..RobustOptions::default()
        };
        report.robust = Some(robust_bounds(
            &at_gains,
            &ranges,
            solve_key.as_ref(),
            &options,
        )?);
    }
    Ok(report)
}

/// The gain bounds `request` asks for (kd_min at kp, kp_max at kd, or both
/// with the operating point's margins), into `report`.
fn bound_gains(
    report: &mut BoundReport,
    preset: &Preset,
    request: &BoundRequest,
) -> Result<(), ReportError> {
    let boundary = request.boundary_options();
    let simulated = boundary.as_ref();
    let uses_gains = preset.model()?.controller().uses_gains();
    match (request.kp_a_per_rad, request.kd_a_s_per_rad) {
        // A transfer function takes its gains from its coefficients: the
        // law as given is the operating point, and kd_min / kp_max do not
        // apply (kp = kd = 0 is all its preset allows).
        _ if !uses_gains => {
            let model = preset.model()?;
            report.linearised_about = LinearisedAbout::of(&model)?;
            report.operating_point = Some(law_operating_point(&model, request.damping)?);
        }
        (Some(kp), Some(kd)) => {
            let model = preset.model()?.with_gains(kp, kd)?;
            report.linearised_about = LinearisedAbout::of(&model)?;
            report.kp_a_per_rad = Some(kp);
            report.kd_a_s_per_rad = Some(kd);
            let at_kp = kd_min_methods(&model, simulated)?;
            let at_kd = kp_max_methods(&model, simulated)?;
            report.operating_point =
                Some(operating_point(&model, request.damping, &at_kp, &at_kd)?);
            report.kd_min = Some(at_kp);
            report.kp_max = Some(at_kd);
        }
        (None, Some(kd)) => {
            let model = preset.model()?.with_gains(0.0, kd)?;
            report.kd_a_s_per_rad = Some(kd);
            let methods = kp_max_methods(&model, simulated)?;
            // The rest at the edge (a PD's rest moves with kp).
            let edge = methods.exact_fluid_damping;
            if edge.is_finite() && !model.plant().load.is_none() {
                report.linearised_about = LinearisedAbout::of(&model.with_gains(edge, kd)?)?;
            }
            report.kp_max = Some(methods);
        }
        (kp, _) => {
            let kp = kp.unwrap_or(preset.controller.kp_a_per_rad);
            let model = preset.model()?.with_gains(kp, 0.0)?;
            report.linearised_about = LinearisedAbout::of(&model)?;
            report.kp_a_per_rad = Some(kp);
            let methods = kd_min_methods(&model, simulated)?;
            // E7 is the paper's unloaded claim.
            if kp == PAPER_KD_MIN_KP && report.linearised_about.is_none() {
                report.e7 = e7_rows(&methods);
            }
            report.kd_min = Some(methods);
        }
    }
    Ok(())
}

/// The solved boundary of `key` with the request's damping, confirmed by
/// simulation if the request asks (`confirm`).
pub fn solve_report(
    preset: &Preset,
    key: &Key,
    request: &BoundRequest,
) -> Result<Solved, ReportError> {
    let options = SolveOptions {
        damping: request.damping,
        ..SolveOptions::default()
    };
    let mut solved = solve(preset, key, &options)?;
    if let Some(point) = &request.confirm_options() {
        solved.confirmation = Some(confirm(
            preset,
            key,
            &solved,
            request.confirm_distance,
            point,
        ));
    }
    Ok(solved)
}

impl OperatingPoint {
    /// kd_min at this kp and kp_max at this kd (exact), for a report laid
    /// out in them (`report` names it); refused for a law without kp and kd.
    pub fn gain_bounds(&self, report: &'static str) -> Result<(f64, f64), ReportError> {
        match (self.kd_min_a_s_per_rad, self.kp_max_a_per_rad) {
            (Some(kd_min), Some(kp_max)) => Ok((kd_min, kp_max)),
            _ => Err(ReportError::NeedsGains { report }),
        }
    }
}

/// The margins of a law without kp and kd (a transfer function): its own
/// stability is the only boundary.
fn law_operating_point(model: &Model, damping: Damping) -> Result<OperatingPoint, ReportError> {
    let margins = margins(model, damping)?;
    Ok(OperatingPoint {
        ki_max_a_per_rad_s: None,
        kp_max_a_per_rad: None,
        kd_min_a_s_per_rad: None,
        kd_max_a_s_per_rad: None,
        cycle_free: margins.stable,
        margins,
        sides: Vec::new(),
    })
}

/// The margins of `model` and its side of every boundary in `at_kp`
/// (kd_min) and `at_kd` (kp_max).
fn operating_point(
    model: &Model,
    damping: Damping,
    at_kp: &Methods,
    at_kd: &Methods,
) -> Result<OperatingPoint, ReportError> {
    let (kp, kd) = (model.kp_a_per_rad(), model.kd_a_s_per_rad());
    let margins = margins(model, damping)?;
    // The exact bounds with this damping are already in the methods.
    let (kd_min_exact, kp_max_exact) = match damping {
        Damping::Fluid => (at_kp.exact_fluid_damping, at_kd.exact_fluid_damping),
        Damping::Paper => (
            kd_min(model, Method::Exact(damping))?,
            kp_max(model, Method::Exact(damping))?,
        ),
    };
    let ki_max = match model.controller().law {
        Law::Pid(_) => LinearLoop::new(model, damping)?.ki_max(),
        _ => None,
    };
    let kd_max_exact = Some(kd_max(model, damping)?).filter(|v| v.is_finite());
    let mut sides = Vec::new();
    for (method, kd_bound, kp_bound) in method_rows(at_kp, at_kd) {
        if let Some(v) = kd_bound {
            let margin = (v > 0.0).then(|| kd / v - 1.0);
            sides.push(side("kd_min", method, Some(v), None, margin));
        }
        if let Some(v) = kp_bound {
            sides.push(side("kp_max", method, None, Some(v), Some(1.0 - kp / v)));
        }
    }
    if let Some(v) = kd_max_exact {
        sides.push(side("kd_max", "exact", Some(v), None, Some(1.0 - kd / v)));
    }
    if let (Some(v), Law::Pid(pid)) = (ki_max, model.controller().law) {
        let ki = pid.ki_a_per_rad_s;
        sides.push(BoundarySide {
            ki_a_per_rad_s: Some(v),
            ..side("ki_max", "exact", None, None, Some(1.0 - ki / v))
        });
    }
    let cycle_free = margins.stable
        && sides
            .iter()
            .filter(|s| s.method != "paper_eq29" && s.method != "exact_paper_damping")
            .all(|s| s.side == "cycle_free");
    Ok(OperatingPoint {
        ki_max_a_per_rad_s: ki_max,
        kp_max_a_per_rad: Some(kp_max_exact),
        kd_min_a_s_per_rad: Some(kd_min_exact),
        kd_max_a_s_per_rad: kd_max_exact,
        cycle_free,
        margins,
        sides,
    })
}

/// (method, kd_min, kp_max) of each method of the two bounds.
fn method_rows(at_kp: &Methods, at_kd: &Methods) -> Vec<(&'static str, Option<f64>, Option<f64>)> {
    let simulated = |m: &Methods| m.simulated.as_ref().and_then(|s| s.gain());
    vec![
        ("paper_eq29", at_kp.paper_eq29, at_kd.paper_eq29),
        (
            "exact_paper_damping",
            at_kp.exact_paper_damping,
            at_kd.exact_paper_damping,
        ),
        (
            "exact_fluid_damping",
            Some(at_kp.exact_fluid_damping),
            Some(at_kd.exact_fluid_damping),
        ),
        ("simulated", simulated(at_kp), simulated(at_kd)),
        (
            "cycle_free",
            Some(at_kp.cycle_free.value),
            Some(at_kd.cycle_free.value),
        ),
    ]
}

fn side(
    boundary: &'static str,
    method: &'static str,
    kd: Option<f64>,
    kp: Option<f64>,
    relative_margin: Option<f64>,
) -> BoundarySide {
    BoundarySide {
        boundary,
        method,
        kd_a_s_per_rad: kd,
        kp_a_per_rad: kp,
        ki_a_per_rad_s: None,
        side: if relative_margin.is_none_or(|m| m > 0.0) {
            "cycle_free"
        } else {
            "cycle"
        },
        relative_margin,
    }
}

/// A PD formula of the paper's (eq. 29): `None` for another law.
fn paper_only(
    model: &Model,
    bound: impl FnOnce() -> Result<f64, BoundError>,
) -> Result<Option<f64>, ReportError> {
    if !model.controller().is_pd() {
        return Ok(None);
    }
    Ok(Some(bound()?))
}

/// A bound that may not exist (no stable gain with the paper's damping):
/// `None` then.
fn unless_none_stable(bound: Result<f64, BoundError>) -> Result<Option<f64>, ReportError> {
    match bound {
        Ok(v) => Ok(Some(v)),
        Err(BoundError::NoStableGain { .. }) => Ok(None),
        Err(e) => Err(e.into()),
    }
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
        paper_eq29: paper_only(model, || kp_max(model, Method::PaperEq29))?,
        exact_paper_damping: unless_none_stable(kp_max(model, Method::Exact(Damping::Paper)))?,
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
        paper_eq29: paper_only(model, || kd_min(model, Method::PaperEq29))?,
        exact_paper_damping: unless_none_stable(kd_min(model, Method::Exact(Damping::Paper)))?,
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
        row("paper_eq29", m.paper_eq29),
        row("exact_paper_damping", m.exact_paper_damping),
        row("exact_fluid_damping", Some(m.exact_fluid_damping)),
        row("simulated", m.simulated.as_ref().and_then(|s| s.gain())),
    ]
}
