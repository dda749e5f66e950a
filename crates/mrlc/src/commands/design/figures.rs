//! The design report's figures and the data behind them.

use super::{Design, DesignArgs};
use crate::number::short;
use crate::plot::map::{BoundaryLine, MapFigure};
use crate::plot::{self, Chart, Series, SeriesStyle};
use anyhow::{Context, Result};
use mrlc_core::boundary::{kd_min, robust_kd_range, Method, RobustOptions};
use mrlc_core::linear::Damping;
use mrlc_core::prediction::{nyquist, NyquistOptions};
use mrlc_core::preset::Key;
use mrlc_core::simulate::Sample;
use mrlc_core::sweep::{evaluate, Axis, Grid, PointOptions};
use mrlc_core::{Scenario, SimulationOptions};
use plotters::prelude::RGBColor;
use std::path::Path;

/// One figure of the report.
pub struct FigureRef {
    /// Path relative to the report, PNG.
    pub file: String,
    pub caption: String,
}

pub fn draw(design: &Design, args: &DesignArgs) -> Result<Vec<FigureRef>> {
    let dir = args.out.join("figures");
    let data = args.out.join("data");
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    std::fs::create_dir_all(&data).with_context(|| format!("cannot create {}", data.display()))?;
    let mut out = vec![
        stability_map(design, args, &dir, &data)?,
        kd_min_against_tau(design, &dir, &data)?,
    ];
    out.extend(cycle(design, &dir, &data)?);
    out.extend(nyquist_figures(design, &dir, &data)?);
    Ok(out)
}

fn figure(file: &str, caption: String) -> FigureRef {
    FigureRef {
        file: format!("figures/{file}.png"),
        caption,
    }
}

/// A simulated map over kp and kd around the operating point, with the exact
/// boundaries, the point and (with --range) the robust region.
fn stability_map(design: &Design, args: &DesignArgs, dir: &Path, data: &Path) -> Result<FigureRef> {
    let op = design
        .bound
        .operating_point
        .as_ref()
        .context("no operating point")?;
    let (kp, kd) = (op.margins.kp_a_per_rad, op.margins.kd_a_s_per_rad);
    let kp_hi = 2.0 * kp.max(op.kp_max_a_per_rad.min(4.0 * kp.max(1e-6)));
    let kd_hi = 2.0 * kd.max(op.kd_min_a_s_per_rad).max(1e-4);
    let n = args.map_points as usize;
    let x = Axis::parse(&format!("kp={}:{}:{n}", kp_hi / n as f64, kp_hi))?;
    let y = Axis::parse(&format!("kd=0:{kd_hi}:{n}"))?;
    let grid = Grid::new(design.preset.clone(), x, y)?;
    let indices: Vec<usize> = (0..grid.len()).collect();
    let results = evaluate(&grid, &indices, &PointOptions::default(), None, |_, _| {})?;
    let rows: Vec<MapRow> = indices
        .iter()
        .zip(&results)
        .map(|(&i, r)| {
            let (kp, kd) = grid.point(i);
            MapRow {
                kp_a_per_rad: kp,
                kd_a_s_per_rad: kd,
                class: r.class.as_str(),
                amplitude_rad: r.amplitude_rad,
            }
        })
        .collect();
    crate::table::write_csv(&data.join("stability_map.csv"), &rows, &[])?;
    let mut map = MapFigure::new(&grid, &results);
    map.title = format!("{}: stability map", design.preset.name);
    if !args.ranges.is_empty() {
        let kps: Vec<f64> = (1..=120).map(|i| kp_hi * i as f64 / 120.0).collect();
        let region = robust_kd_range(
            &design.preset,
            &args.ranges,
            &kps,
            &RobustOptions::default(),
        )?;
        let columns = kps
            .iter()
            .zip(&region)
            .filter_map(|(&k, r)| r.map(|(lo, hi)| (k, lo, hi)))
            .collect();
        map = map.with_robust_region(columns, "the box");
    }
    let (dx, dy) = (0.03 * kp_hi, 0.03 * kd_hi);
    for points in [
        vec![(kp - dx, kd), (kp + dx, kd)],
        vec![(kp, kd - dy), (kp, kd + dy)],
    ] {
        map.lines.push(BoundaryLine {
            label: if points[0].1 == kd {
                format!("operating point ({}, {})", short(kp, 4), short(kd, 4))
            } else {
                String::new()
            },
            points,
            dashed: false,
            color: RGBColor(120, 0, 160),
        });
    }
    plot::save(&map, dir, "stability_map", (1100, 760))?;
    Ok(figure(
        "stability_map",
        format!("Simulated classes over kp and kd ({n}×{n} runs of 100 s from θ = 0.5 rad) with the exact boundaries of both dampings, eq. 29, and the operating point (violet cross){}.", if args.ranges.is_empty() { "" } else { "; shaded green: free of cycles over the whole --range box" }),
    ))
}

#[derive(serde::Serialize)]
struct MapRow {
    kp_a_per_rad: f64,
    kd_a_s_per_rad: f64,
    class: &'static str,
    amplitude_rad: Option<f64>,
}

#[derive(serde::Serialize)]
struct TauRow {
    time_constant_s: f64,
    kd_min_fluid_damping_a_s_per_rad: f64,
    kd_min_paper_damping_a_s_per_rad: f64,
}

/// kd_min at the operating kp against τ_T (k_T held), with the point's kd.
fn kd_min_against_tau(design: &Design, dir: &Path, data: &Path) -> Result<FigureRef> {
    let key: Key = "magnetic.time_constant_s".parse()?;
    let tau0 = key.get(&design.preset)?;
    let (kp, kd) = (
        design.preset.controller.kp_a_per_rad,
        design.preset.controller.kd_a_s_per_rad,
    );
    let mut rows = Vec::new();
    for i in 0..=60 {
        let tau = tau0 * 10f64.powf(-0.7 + 1.4 * i as f64 / 60.0);
        let model = design
            .preset
            .with(&key, tau)?
            .model()?
            .with_gains(kp, 0.0)?;
        rows.push(TauRow {
            time_constant_s: tau,
            kd_min_fluid_damping_a_s_per_rad: kd_min(&model, Method::Exact(Damping::Fluid))?,
            kd_min_paper_damping_a_s_per_rad: kd_min(&model, Method::Exact(Damping::Paper))?,
        });
    }
    crate::table::write_csv(&data.join("kd_min_vs_time_constant.csv"), &rows, &[])?;
    let pts = |f: fn(&TauRow) -> f64| {
        rows.iter()
            .map(|r| (r.time_constant_s, f(r)))
            .collect::<Vec<_>>()
    };
    let mut chart = Chart::new(
        format!(
            "kd_min against the magnetic time constant at kp = {} A/rad",
            short(kp, 4)
        ),
        "magnetic time constant τ_T, k_T held (s)",
        "kd_min (A·s/rad)",
    )
    .with(Series::new(
        "exact, fluid damping b + 2℘2",
        pts(|r| r.kd_min_fluid_damping_a_s_per_rad),
        SeriesStyle::Line,
        0,
    ))
    .with(Series::new(
        "exact, paper damping b",
        pts(|r| r.kd_min_paper_damping_a_s_per_rad),
        SeriesStyle::DashedLine,
        5,
    ))
    .with(Series::new(
        "operating kd",
        vec![
            (rows[0].time_constant_s, kd),
            (rows[60].time_constant_s, kd),
        ],
        SeriesStyle::DashedLine,
        4,
    ))
    .with(Series::new(
        format!("this actuator, τ_T = {} s", short(tau0, 4)),
        vec![(tau0, kd)],
        SeriesStyle::Points(6),
        1,
    ));
    if let Some(s) = &design.bound.solved {
        chart = chart.with(Series::new(
            format!("slowest cycle-free τ_T = {} s", short(s.boundary_value, 4)),
            vec![(s.boundary_value, kd)],
            SeriesStyle::Rings(8),
            2,
        ));
    }
    chart = chart.legend_at(plotters::prelude::SeriesLabelPosition::UpperLeft);
    plot::save(&chart, dir, "kd_min_vs_time_constant", (1000, 700))?;
    Ok(figure(
        "kd_min_vs_time_constant",
        "kd_min at the operating kp against τ_T (c scaled with λ so k_T is held): a faster magnetic circuit needs less derivative gain. The point is cycle-free where the operating kd lies above the solid curve.".into(),
    ))
}

/// The cycle outside the boundary: its exact one-period waveform and a run
/// that reaches it (time response and phase portrait).
fn cycle(design: &Design, dir: &Path, data: &Path) -> Result<Vec<FigureRef>> {
    let o = &design.outside;
    let Some(orbit) = &o.orbit else {
        return Ok(Vec::new());
    };
    let title = format!(
        "cycle at kp = {} A/rad, kd = {} A·s/rad",
        short(o.gains.0, 4),
        short(o.gains.1, 4)
    );
    let written = crate::commands::orbit::write_waveform(dir, &o.model, orbit, &title)?;
    if let Some(csv) = written.first() {
        std::fs::rename(csv, data.join("orbit_waveform.csv"))?;
    }
    let mut scenario = Scenario::default();
    scenario.initial_state[0] =
        mrlc_core::decide::rolling_start_rad(&o.model).min(3.0 * orbit.amplitude_rad);
    scenario.end_s = 8.0 * orbit.period_s;
    let mut options = SimulationOptions::default();
    options.sample_rate_hz = Some(100.0 / orbit.period_s);
    let mut samples: Vec<Sample> = Vec::new();
    mrlc_core::simulate(&o.model, &scenario, &options, |s: &Sample| samples.push(*s))?;
    crate::table::write_csv(&data.join("cycle_trajectory.csv"), &samples, &[])?;
    use crate::plot::trajectory::{phase_portrait, signals_response, Signal};
    let signals = [Signal::Position, Signal::Current, Signal::Torques];
    plot::save(
        &signals_response(&samples, &title, &signals, None),
        dir,
        "cycle_time_response",
        (1000, 1000),
    )?;
    plot::save(
        &phase_portrait(&samples, &title),
        dir,
        "cycle_phase_portrait",
        (800, 700),
    )?;
    Ok(vec![
        figure("orbit_waveform", format!("One period of the exact orbit (shooting) at {}: position and velocity, coil current, and each clutch's field as the torque it holds beside the clutch torques.", o.why)),
        figure("cycle_time_response", "A run into that cycle from a deflection at which the clutch rolls off on the first swing: position, current and clutch torques.".into()),
        figure("cycle_phase_portrait", "The same run in the phase plane: it winds onto the closed orbit.".into()),
    ])
}

/// The Nyquist curve with the −1/N(A) locus at the cycle's gains and at the
/// operating point.
fn nyquist_figures(design: &Design, dir: &Path, data: &Path) -> Result<Vec<FigureRef>> {
    let o = &design.outside;
    let op_model = design.preset.model()?;
    let mut out = Vec::new();
    for (model, stem, what) in [
        (&o.model, "nyquist_cycle", "the cycle's gains"),
        (&op_model, "nyquist_operating_point", "the operating point"),
    ] {
        let d = nyquist(model, &NyquistOptions::default())?;
        std::fs::write(
            data.join(format!("{stem}.json")),
            serde_json::to_string_pretty(&d)?,
        )?;
        let title = format!(
            "Nyquist and −1/N(A) at {what} (kp = {}, kd = {})",
            short(d.kp_a_per_rad, 4),
            short(d.kd_a_s_per_rad, 4)
        );
        plot::save(
            &crate::plot::nyquist::nyquist_chart(&d, &title),
            dir,
            stem,
            (900, 760),
        )?;
        let n = d.intersections.len();
        out.push(figure(stem, format!("H(jω), the loop seen by the roll-off, and the −1/N(A) locus of the clutch-law roll-off at {what}: {}.", if n == 0 { "no intersection, no cycle predicted".to_string() } else { format!("{n} intersection(s), each a predicted cycle with its amplitude, frequency and stability") })));
    }
    Ok(out)
}
