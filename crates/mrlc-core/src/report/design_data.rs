//! The data behind the design report's figures: the simulated stability
//! map around the operating point (with the region free of cycles over a
//! box), kd_min against the magnetic time constant, and one period of the
//! cycle beyond the boundary with a run that reaches it.

use super::bound::OperatingPoint;
use super::error::ReportError;
use super::orbit::{orbit_waveform, WaveformRow};
use crate::boundary::robust::UncertainRange;
use crate::boundary::{kd_min, robust_kd_range, Method, RobustOptions};
use crate::decide::rolling_start_rad;
use crate::linear::Damping;
use crate::orbit::PeriodicOrbit;
use crate::preset::{Key, Preset, Tied};
use crate::simulate::{simulate, Sample, Scenario, SimulationOptions};
use crate::sweep::{evaluate, Axis, Grid, PointOptions, PointResult};
use crate::Model;
use serde::Serialize;

/// Columns of the robust region over kp.
const ROBUST_COLUMNS: usize = 120;
/// Points of the τ_T sweep, over 10^±0.7 of the actuator's τ_T.
const TIME_CONSTANTS: usize = 61;

/// One point of the design's map (a row of `stability_map.csv`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StabilityMapRow {
    /// kp, A/rad.
    pub kp_a_per_rad: f64,
    /// kd, A·s/rad.
    pub kd_a_s_per_rad: f64,
    /// The point's class.
    pub class: &'static str,
    /// The cycle's amplitude, rad.
    pub amplitude_rad: Option<f64>,
}

/// The exact kd range free of cycles over the whole box at one kp.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RobustColumn {
    /// kp, A/rad.
    pub kp_a_per_rad: f64,
    /// The largest kd_min over the box, A·s/rad.
    pub kd_min_a_s_per_rad: f64,
    /// The smallest kd_max over the box, A·s/rad (∞, serialised as null,
    /// for a continuous loop).
    pub kd_max_a_s_per_rad: f64,
}

/// A simulated map over kp and kd around the operating point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StabilityMap {
    /// The kp axis, `kp=START:STOP:COUNT`: up to twice the larger of kp
    /// and kp_max (kp_max capped at four times kp).
    pub x_axis: String,
    /// The kd axis, `kd=0:STOP:COUNT`: up to twice the larger of kd and
    /// kd_min.
    pub y_axis: String,
    /// Points per axis.
    pub map_points: usize,
    /// The operating kp, A/rad.
    pub kp_a_per_rad: f64,
    /// The operating kd, A·s/rad.
    pub kd_a_s_per_rad: f64,
    /// The largest kp of the map, A/rad.
    pub kp_top_a_per_rad: f64,
    /// The largest kd of the map, A·s/rad.
    pub kd_top_a_s_per_rad: f64,
    /// Every point, x fastest.
    pub rows: Vec<StabilityMapRow>,
    /// With a box of uncertain values: the kd range free of cycles over it
    /// along kp, where there is one.
    pub robust_region: Option<Vec<RobustColumn>>,
    /// The grid, for drawing.
    #[serde(skip)]
    pub grid: Grid,
    /// The points' results, in grid order, for drawing.
    #[serde(skip)]
    pub results: Vec<PointResult>,
}

/// kd_min at one τ_T (a row of `kd_min_vs_time_constant.csv`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TimeConstantRow {
    /// τ_T with k_T held, s.
    pub time_constant_s: f64,
    /// The exact kd_min with the fluid's damping, A·s/rad.
    pub kd_min_fluid_damping_a_s_per_rad: f64,
    /// The exact kd_min with the paper's damping, A·s/rad.
    pub kd_min_paper_damping_a_s_per_rad: f64,
}

/// kd_min at the operating kp against τ_T (c scaled with λ, k_T held).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TimeConstantSweep {
    /// The operating kp, A/rad.
    pub kp_a_per_rad: f64,
    /// The operating kd, A·s/rad.
    pub kd_a_s_per_rad: f64,
    /// The actuator's τ_T, s.
    pub time_constant_s: f64,
    /// kd_min from 10^−0.7 to 10^0.7 times it.
    pub rows: Vec<TimeConstantRow>,
}

/// The cycle beyond the boundary, sampled.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CycleRun {
    /// One period of the exact orbit (`orbit_waveform.csv`).
    pub waveform: Vec<WaveformRow>,
    /// A run into the cycle for 8 periods at 100 samples a period, from a
    /// deflection at which the clutch rolls off on the first swing
    /// (`cycle_trajectory.csv`).
    pub trajectory: Vec<Sample>,
}

/// The simulated map around `op`, `n` points per axis (each a run of
/// 100 s from θ = 0.5 rad), with the region free of cycles over the box of
/// `ranges` (none: no region).
pub fn stability_map(
    preset: &Preset,
    op: &OperatingPoint,
    n: usize,
    ranges: &[UncertainRange],
) -> Result<StabilityMap, ReportError> {
    let (kp, kd) = (op.margins.kp_a_per_rad, op.margins.kd_a_s_per_rad);
    let (kd_min, kp_max) = op.gain_bounds("the stability map")?;
    let kp_hi = 2.0 * kp.max(kp_max.min(4.0 * kp.max(1e-6)));
    let kd_hi = 2.0 * kd.max(kd_min).max(1e-4);
    let x = Axis::parse(&format!("kp={}:{}:{n}", kp_hi / n as f64, kp_hi))?;
    let y = Axis::parse(&format!("kd=0:{kd_hi}:{n}"))?;
    let grid = Grid::new(preset.clone(), x, y)?;
    let indices: Vec<usize> = (0..grid.len()).collect();
    let results = evaluate(&grid, &indices, &PointOptions::default(), None, |_, _| {})?;
    let rows = indices
        .iter()
        .zip(&results)
        .map(|(&i, r)| {
            let (kp, kd) = grid.point(i);
            StabilityMapRow {
                kp_a_per_rad: kp,
                kd_a_s_per_rad: kd,
                class: r.class.as_str(),
                amplitude_rad: r.amplitude_rad,
            }
        })
        .collect();
    let robust_region = if ranges.is_empty() {
        None
    } else {
        let kps: Vec<f64> = (1..=ROBUST_COLUMNS)
            .map(|i| kp_hi * i as f64 / ROBUST_COLUMNS as f64)
            .collect();
        let region = robust_kd_range(preset, ranges, &kps, &RobustOptions::default())?;
        let columns = kps.iter().zip(&region).filter_map(|(&k, r)| {
            r.map(|(lo, hi)| RobustColumn {
                kp_a_per_rad: k,
                kd_min_a_s_per_rad: lo,
                kd_max_a_s_per_rad: hi,
            })
        });
        Some(columns.collect())
    };
    Ok(StabilityMap {
        x_axis: grid.x.spec(),
        y_axis: grid.y.spec(),
        map_points: n,
        kp_a_per_rad: kp,
        kd_a_s_per_rad: kd,
        kp_top_a_per_rad: kp_hi,
        kd_top_a_s_per_rad: kd_hi,
        rows,
        robust_region,
        grid,
        results,
    })
}

/// kd_min at the preset's kp against τ_T (k_T held), exact with each
/// damping.
pub fn kd_min_against_time_constant(preset: &Preset) -> Result<TimeConstantSweep, ReportError> {
    let key = Key::Tied(Tied::TimeConstantS);
    let tau0 = key.get(preset)?;
    let (kp, kd) = (
        preset.controller.kp_a_per_rad,
        preset.controller.kd_a_s_per_rad,
    );
    let last = (TIME_CONSTANTS - 1) as f64;
    let rows = (0..TIME_CONSTANTS)
        .map(|i| {
            let tau = tau0 * 10f64.powf(-0.7 + 1.4 * i as f64 / last);
            let model = preset.with(&key, tau)?.model()?.with_gains(kp, 0.0)?;
            Ok(TimeConstantRow {
                time_constant_s: tau,
                kd_min_fluid_damping_a_s_per_rad: kd_min(&model, Method::Exact(Damping::Fluid))?,
                kd_min_paper_damping_a_s_per_rad: kd_min(&model, Method::Exact(Damping::Paper))?,
            })
        })
        .collect::<Result<_, ReportError>>()?;
    Ok(TimeConstantSweep {
        kp_a_per_rad: kp,
        kd_a_s_per_rad: kd,
        time_constant_s: tau0,
        rows,
    })
}

/// One period of `orbit` and a run of `model` into it: 8 periods at 100
/// samples a period from the rolling start (at most 3 amplitudes).
pub fn cycle_run(model: &Model, orbit: &PeriodicOrbit) -> Result<CycleRun, ReportError> {
    let waveform = orbit_waveform(model, orbit)?;
    let mut scenario = Scenario::default();
    scenario.initial_state[0] = rolling_start_rad(model).min(3.0 * orbit.amplitude_rad);
    scenario.end_s = 8.0 * orbit.period_s;
    let options = SimulationOptions {
        sample_rate_hz: Some(100.0 / orbit.period_s),
        ..SimulationOptions::default()
    };
    let mut trajectory: Vec<Sample> = Vec::new();
    simulate(model, &scenario, &options, |s: &Sample| trajectory.push(*s))?;
    Ok(CycleRun {
        waveform,
        trajectory,
    })
}
