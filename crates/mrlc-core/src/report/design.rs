//! The design report (`mrlc design`, docs/design.md): for any actuator at
//! its gains, the bound report of the operating point (margins, sides,
//! the slowest cycle-free τ_T, robust bounds over a box), the cycle that
//! appears beyond the boundary (exact orbit and harmonic balance), and the
//! data of every figure ([`super::design_data`]). Compute and decide here;
//! a front end renders the record.

use super::bound::{bound_report, solve_report, BoundReport, OperatingPoint};
use super::design_data::{
    cycle_run, kd_min_against_time_constant, stability_map, CycleRun, StabilityMap,
    TimeConstantSweep,
};
use super::design_tracking::{check_reference, tracking_check, DesignTracking};
use super::error::ReportError;
use super::provenance::Provenance;
use crate::linear::plant::LinearModelError;
use crate::linear::rest::Rest;
use crate::orbit::{find_orbit, PeriodicOrbit, ShootingOptions};
use crate::prediction::{
    nyquist, predict, NyquistDiagram, NyquistOptions, Prediction, PredictionOptions,
};
use crate::preset::{Key, LoadTable, Preset, Tied};
use crate::request::{BoundRequest, DesignRequest};
use crate::Model;
use serde::Serialize;

/// The cycle that appears beyond the boundary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OutsideCycle {
    /// kp of the cycle's gains, A/rad.
    pub kp_a_per_rad: f64,
    /// kd of the cycle's gains, A·s/rad.
    pub kd_a_s_per_rad: f64,
    /// Why these gains, in words.
    pub why: String,
    /// The exact orbit by shooting, if one was found.
    pub orbit: Option<PeriodicOrbit>,
    /// Why there is no orbit, if none was found.
    pub orbit_error: Option<String>,
    /// The corrected harmonic balance at these gains.
    pub prediction: Prediction,
    /// One period of the orbit and a run into it (absent: no orbit).
    pub run: Option<CycleRun>,
}

/// The design report: every number and curve of `mrlc design`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DesignReport {
    /// The bound report of the operating point, with τ_T solved and
    /// confirmed and the robust bounds (`data/design.json`).
    pub bound: BoundReport,
    /// Why τ_T could not be solved for (no boundary in the scanned range).
    pub solve_note: Option<String>,
    /// The controller is sampled (the exact boundaries are the discrete
    /// loop's).
    pub sampled: bool,
    /// The cycle beyond the boundary.
    pub outside: OutsideCycle,
    /// The simulated map around the operating point (`stability_map.csv`).
    pub stability_map: StabilityMap,
    /// kd_min at the operating kp against τ_T (`kd_min_vs_time_constant.csv`).
    pub kd_min_vs_time_constant: TimeConstantSweep,
    /// Nyquist and −1/N(A) at the cycle's gains (`nyquist_cycle.json`;
    /// absent about a loaded rest, see [`DesignLoad::nyquist_note`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nyquist_cycle: Option<NyquistDiagram>,
    /// The same at the operating point (`nyquist_operating_point.json`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nyquist_operating_point: Option<NyquistDiagram>,
    /// The load the design is for (the preset's `[load]`; absent: none).
    #[serde(skip_serializing_if = "LoadTable::is_empty")]
    pub load: LoadTable,
    /// The loaded rest the design is linearised about, when a load acts
    /// there (absent: the origin).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub loaded_rest: Option<DesignLoad>,
    /// The tracking check of the operating point's gains on the request's
    /// reference (`data/tracking.json`; absent without a reference).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tracking: Option<DesignTracking>,
}

/// The load a design is made under (model.md §13): every exact bound is
/// the loop's linearised about the operating point's loaded rest, the
/// cycle's prediction is the biased balance, and the Nyquist diagrams
/// (the unloaded roll-off's −1/N(A)) are left out.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DesignLoad {
    /// m·g·l_c, N·m (absent: no gravity).
    pub gravity_moment_n_m: Option<f64>,
    /// θ_0, rad (absent: no gravity).
    pub gravity_offset_rad: Option<f64>,
    /// θ_w, rad (absent: no wall).
    pub wall_position_rad: Option<f64>,
    /// F_c, N·m (absent: no friction; friction is left out of the linear
    /// analysis and of the prediction).
    pub friction_coulomb_n_m: Option<f64>,
    /// The operating point's loaded rest.
    pub rest: Rest,
    /// Why the Nyquist diagrams are absent.
    pub nyquist_note: String,
}

impl DesignLoad {
    /// The load of `model`, if one acts at its rest.
    fn of(model: &Model) -> Result<Option<Self>, ReportError> {
        let rest = Rest::of(model).map_err(LinearModelError::from)?;
        if rest.is_origin() {
            return Ok(None);
        }
        let load = &model.plant().load;
        Ok(Some(DesignLoad {
            gravity_moment_n_m: load.gravity.map(|g| g.moment_n_m),
            gravity_offset_rad: load.gravity.map(|g| g.offset_rad),
            wall_position_rad: load.wall.map(|w| w.position_rad),
            friction_coulomb_n_m: load.friction.map(|f| f.coulomb_n_m),
            rest,
            nyquist_note: "the Nyquist diagram's −1/N(A) is the unloaded roll-off's describing function; about a loaded rest the cycle's prediction is the biased (dual-input) harmonic balance, which has no single locus to draw".into(),
        }))
    }
}

/// The design report of `preset` at the request's gains (default: its own).
///
/// ```
/// use mrlc_core::prelude::*;
/// use mrlc_core::report::{design_report, DesignRequest, Provenance};
///
/// let preset = Preset::paper().with_gains(0.5, 0.03)?;
/// let mut request = DesignRequest::default();
/// request.map_points = 4;
/// let design = design_report(Provenance::new(&preset, vec![]), &preset, &request)?;
/// // Above the exact kd_min (0.0238 A·s/rad at kp = 0.5): no cycle; the
/// // report shows the one at half that kd.
/// assert!(design.bound.operating_point.unwrap().cycle_free);
/// assert!(design.outside.orbit.is_some());
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn design_report(
    provenance: Provenance,
    preset: &Preset,
    request: &DesignRequest,
) -> Result<DesignReport, ReportError> {
    request.validate()?;
    let preset = &request.preset(preset)?;
    if !preset.model()?.controller().uses_gains() {
        return Err(ReportError::NeedsGains { report: "design" });
    }
    check_reference(preset, request)?;
    let ranges = request.uncertain_ranges()?;
    let (kp, kd) = (
        preset.controller.kp_a_per_rad,
        preset.controller.kd_a_s_per_rad,
    );
    let bound_request = BoundRequest {
        kp_a_per_rad: Some(kp),
        kd_a_s_per_rad: Some(kd),
        simulated: Some(false),
        ranges: request.ranges.clone(),
        ..BoundRequest::default()
    };
    let mut bound = bound_report(provenance, preset, &bound_request)?;
    let key = Key::Tied(Tied::TimeConstantS);
    let mut solve_note = None;
    // The request's default confirms the solved value by simulation.
    match solve_report(preset, &key, &bound_request) {
        Ok(s) => bound.solved = Some(s),
        Err(e) => solve_note = Some(e.to_string()),
    }
    let op = bound
        .operating_point
        .as_ref()
        .expect("a bound report at both gains has an operating point");
    let (outside, outside_model) = outside(preset, op)?;
    let stability_map = stability_map(preset, op, request.map_points, &ranges)?;
    let kd_min_vs_time_constant = kd_min_against_time_constant(preset)?;
    let load = DesignLoad::of(&preset.model()?)?;
    let (nyquist_cycle, nyquist_operating_point) = if load.is_some() {
        (None, None)
    } else {
        (
            Some(nyquist(&outside_model, &NyquistOptions::default())?),
            Some(nyquist(&preset.model()?, &NyquistOptions::default())?),
        )
    };
    let tracking = tracking_check(preset, request)?;
    Ok(DesignReport {
        bound,
        solve_note,
        sampled: preset.clock().is_ok_and(|c| c.sample_period_s().is_some()),
        outside,
        stability_map,
        kd_min_vs_time_constant,
        nyquist_cycle,
        nyquist_operating_point,
        load: preset.load,
        loaded_rest: load,
        tracking,
    })
}

/// The gains whose cycle the report shows: the operating point itself when
/// it is on the cycle side, else kd halved below kd_min at this kp (or kp
/// raised half as much again above kp_max when kd_min is 0).
/// Returns the cycle and the model at its gains.
fn outside(preset: &Preset, op: &OperatingPoint) -> Result<(OutsideCycle, Model), ReportError> {
    let (kd_min, kp_max) = op.gain_bounds("design")?;
    let (kp, kd) = (
        preset.controller.kp_a_per_rad,
        preset.controller.kd_a_s_per_rad,
    );
    let (gains, why) = if !op.margins.stable {
        (
            (kp, kd),
            "the operating point itself: it is on the cycle side".to_string(),
        )
    } else if kd_min > 0.0 {
        (
            (kp, 0.5 * kd_min),
            format!("kd halved below kd_min = {kd_min:.6} A·s/rad at this kp"),
        )
    } else {
        (
            (1.5 * kp_max, kd),
            format!("kp at 1.5 × kp_max = {kp_max:.6} A/rad at this kd"),
        )
    };
    let model = preset.model()?.with_gains(gains.0, gains.1)?;
    let (orbit, orbit_error) = match find_orbit(&model, &ShootingOptions::default()) {
        Ok(o) => (Some(o), None),
        Err(e) => (None, Some(e.to_string())),
    };
    let run = orbit
        .as_ref()
        .map(|orbit| cycle_run(&model, orbit))
        .transpose()?;
    let cycle = OutsideCycle {
        kp_a_per_rad: gains.0,
        kd_a_s_per_rad: gains.1,
        why,
        orbit,
        orbit_error,
        prediction: predict(&model, &PredictionOptions::default())?,
        run,
    };
    Ok((cycle, model))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::boundary::{kd_min, Method};
    use crate::linear::Damping;
    use crate::sweep::PointClass;

    #[test]
    fn a_map_size_outside_its_range_is_refused_by_name() {
        for n in [2, 61] {
            let request = DesignRequest {
                map_points: n,
                ..DesignRequest::default()
            };
            let e = request.validate().unwrap_err();
            assert_eq!((e.field.as_str(), e.value), ("map_points", n as f64));
        }
        assert!(DesignRequest::default().validate().is_ok());
    }

    #[test]
    fn the_design_of_a_stable_point_shows_the_cycle_below_its_kd_min() {
        let preset = Preset::paper().with_gains(0.5, 0.03).unwrap();
        let request = DesignRequest {
            map_points: 3,
            ..DesignRequest::default()
        };
        let d = design_report(Provenance::new(&preset, vec![]), &preset, &request).unwrap();
        let op = d.bound.operating_point.as_ref().unwrap();
        // kd = 0.03 is above the exact kd_min at kp = 0.5 (0.0238, `mrlc bound --kp 0.5`).
        let exact = kd_min(&preset.model().unwrap(), Method::Exact(Damping::Fluid)).unwrap();
        assert_eq!(op.kd_min_a_s_per_rad, Some(exact));
        assert!(op.cycle_free);
        assert_eq!(d.outside.kd_a_s_per_rad, 0.5 * exact);
        let orbit = d.outside.orbit.as_ref().expect("a cycle below kd_min");
        let run = d.outside.run.as_ref().unwrap();
        let last = run.waveform.last().unwrap();
        assert!(
            (last.time_s / orbit.period_s - 1.0).abs() < 1e-9,
            "one period"
        );
        // The run winds onto the orbit: its last swing has the orbit's amplitude (2 %).
        let tail = &run.trajectory[run.trajectory.len() - 100..];
        let peak = tail
            .iter()
            .map(|s| s.position_rad.abs())
            .fold(0.0, f64::max);
        assert!((peak / orbit.amplitude_rad - 1.0).abs() < 0.02, "{peak}");
        // The map: every point simulated, kd = 0 at the largest kp cycles.
        let m = &d.stability_map;
        assert_eq!(m.rows.len(), 9);
        assert_eq!(
            m.results[2].class,
            PointClass::Classified(crate::Class::LimitCycle)
        );
        // τ_T sweep: the middle row is this actuator's τ_T, its kd_min the exact one.
        let middle = &d.kd_min_vs_time_constant.rows[30];
        assert!(
            (middle.time_constant_s / d.kd_min_vs_time_constant.time_constant_s - 1.0).abs()
                < 1e-12
        );
        assert!((middle.kd_min_fluid_damping_a_s_per_rad / exact - 1.0).abs() < 1e-9);
        assert!(d.solve_note.is_none() && d.bound.solved.is_some());
    }
}
