//! The design report's figures and the data behind them.

use crate::number::short;
use crate::plot::map::{BoundaryLine, MapFigure};
use crate::plot::{self, Chart, Series, SeriesStyle};
use anyhow::{Context, Result};
use mrlc_core::report::design_data::TimeConstantRow;
use mrlc_core::report::DesignReport;
use plotters::prelude::RGBColor;
use std::path::Path;

/// One figure of the report.
pub struct FigureRef {
    /// Path relative to the report, PNG.
    pub file: String,
    pub caption: String,
}

/// Draws every figure into `out/figures` and writes the data behind them
/// into `out/data`.
pub fn write(design: &DesignReport, out: &Path) -> Result<Vec<FigureRef>> {
    let dir = out.join("figures");
    let data = out.join("data");
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    std::fs::create_dir_all(&data).with_context(|| format!("cannot create {}", data.display()))?;
    let mut figures = vec![
        stability_map(design, &dir, &data)?,
        kd_min_against_tau(design, &dir, &data)?,
    ];
    figures.extend(cycle(design, &dir, &data)?);
    figures.extend(nyquist_figures(design, &dir, &data)?);
    Ok(figures)
}

fn figure(file: &str, caption: String) -> FigureRef {
    FigureRef {
        file: format!("figures/{file}.png"),
        caption,
    }
}

/// The simulated map with the exact boundaries, the point and (with a
/// box) the robust region.
fn stability_map(design: &DesignReport, dir: &Path, data: &Path) -> Result<FigureRef> {
    let m = &design.stability_map;
    crate::table::write_csv(&data.join("stability_map.csv"), &m.rows, &[])?;
    let mut map = MapFigure::new(&m.grid, &m.results);
    map.title = format!("{}: stability map", design.bound.provenance.preset);
    if let Some(region) = &m.robust_region {
        let columns = region
            .iter()
            .map(|c| (c.kp_a_per_rad, c.kd_min_a_s_per_rad, c.kd_max_a_s_per_rad))
            .collect();
        map = map.with_robust_region(columns, "the box");
    }
    let (kp, kd) = (m.kp_a_per_rad, m.kd_a_s_per_rad);
    let (dx, dy) = (0.03 * m.kp_top_a_per_rad, 0.03 * m.kd_top_a_s_per_rad);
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
    let n = m.map_points;
    Ok(figure(
        "stability_map",
        format!("Simulated classes over kp and kd ({n}×{n} runs of 100 s from θ = 0.5 rad) with the exact boundaries of both dampings, eq. 29, and the operating point (violet cross){}.", if m.robust_region.is_none() { "" } else { "; shaded green: free of cycles over the whole --range box" }),
    ))
}

/// kd_min at the operating kp against τ_T (k_T held), with the point's kd.
fn kd_min_against_tau(design: &DesignReport, dir: &Path, data: &Path) -> Result<FigureRef> {
    let sweep = &design.kd_min_vs_time_constant;
    let rows = &sweep.rows;
    let (kp, kd, tau0) = (
        sweep.kp_a_per_rad,
        sweep.kd_a_s_per_rad,
        sweep.time_constant_s,
    );
    crate::table::write_csv(&data.join("kd_min_vs_time_constant.csv"), rows, &[])?;
    let pts = |f: fn(&TimeConstantRow) -> f64| {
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
            (rows[rows.len() - 1].time_constant_s, kd),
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
fn cycle(design: &DesignReport, dir: &Path, data: &Path) -> Result<Vec<FigureRef>> {
    let o = &design.outside;
    let Some(run) = &o.run else {
        return Ok(Vec::new());
    };
    let title = format!(
        "cycle at kp = {} A/rad, kd = {} A·s/rad",
        short(o.kp_a_per_rad, 4),
        short(o.kd_a_s_per_rad, 4)
    );
    crate::table::write_csv(&data.join("orbit_waveform.csv"), &run.waveform, &[])?;
    plot::save(
        &crate::commands::orbit::waveform_figure(&run.waveform, &title),
        dir,
        "orbit_waveform",
        (1000, 1000),
    )?;
    let samples = &run.trajectory;
    crate::table::write_csv(&data.join("cycle_trajectory.csv"), samples, &[])?;
    use crate::plot::trajectory::{phase_portrait, signals_response, Signal};
    let signals = [Signal::Position, Signal::Current, Signal::Torques];
    plot::save(
        &signals_response(samples, &title, &signals, Default::default()),
        dir,
        "cycle_time_response",
        (1000, 1000),
    )?;
    plot::save(
        &phase_portrait(samples, &title),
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
fn nyquist_figures(design: &DesignReport, dir: &Path, data: &Path) -> Result<Vec<FigureRef>> {
    let mut out = Vec::new();
    for (d, stem, what) in [
        (&design.nyquist_cycle, "nyquist_cycle", "the cycle's gains"),
        (
            &design.nyquist_operating_point,
            "nyquist_operating_point",
            "the operating point",
        ),
    ] {
        // Absent about a loaded rest (the report says why).
        let Some(d) = d else { continue };
        std::fs::write(
            data.join(format!("{stem}.json")),
            serde_json::to_string_pretty(d)?,
        )?;
        let title = format!(
            "Nyquist and −1/N(A) at {what} (kp = {}, kd = {})",
            short(d.kp_a_per_rad, 4),
            short(d.kd_a_s_per_rad, 4)
        );
        plot::save(
            &crate::plot::nyquist::nyquist_chart(d, &title),
            dir,
            stem,
            (900, 760),
        )?;
        let n = d.intersections.len();
        out.push(figure(stem, format!("H(jω), the loop seen by the roll-off, and the −1/N(A) locus of the clutch-law roll-off at {what}: {}.", if n == 0 { "no intersection, no cycle predicted".to_string() } else { format!("{n} intersection(s), each a predicted cycle with its amplitude, frequency and stability") })));
    }
    Ok(out)
}
