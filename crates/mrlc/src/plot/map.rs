//! The stability map figure: one cell per grid point coloured by class,
//! limit cycles shaded by amplitude, and — when the axes are the gains — the
//! exact Hurwitz boundary and the paper's eq. 29 boundary drawn over it,
//! each for both linear dampings (model.md E2).

use super::{drawing_error, Figure, FONT_FAMILY};
use anyhow::{ensure, Result};
use mrlc_core::classify::Class;
use mrlc_core::linear::conditions::{eq29_kd_min, eq29_kp_max, hurwitz_kd_min, hurwitz_kp_max};
use mrlc_core::linear::LinearLoop;
use mrlc_core::linear::{Damping, LinearModel};
use mrlc_core::preset::Key;
use mrlc_core::sweep::{Axis, Grid, PointClass, PointResult};
use plotters::coord::Shift;
use plotters::prelude::*;

const CONVERGED: RGBColor = RGBColor(198, 219, 239);
const CYCLE_SMALL: RGBColor = RGBColor(253, 208, 162);
const CYCLE_LARGE: RGBColor = RGBColor(165, 15, 21);
const DIVERGED: RGBColor = RGBColor(30, 30, 30);
const UNDETERMINED: RGBColor = RGBColor(160, 160, 160);
const NEUTRAL: RGBColor = RGBColor(199, 233, 192);
/// A few encoder counts of chatter: near the converged blue, but violet.
const QUANTIZATION_CYCLE: RGBColor = RGBColor(158, 154, 200);
const FAILED: RGBColor = RGBColor(200, 60, 200);

/// A boundary in (x, y) axis coordinates.
#[derive(Debug, Clone)]
pub struct BoundaryLine {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub dashed: bool,
    pub color: RGBColor,
}

#[derive(Debug, Clone)]
pub struct MapFigure {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    /// Cell edges along x and y (one more than the values).
    pub x_edges: Vec<f64>,
    pub y_edges: Vec<f64>,
    /// (class, amplitude) per point, in grid order (x fastest).
    pub cells: Vec<(PointClass, Option<f64>)>,
    /// Range of the limit cycles' amplitudes, rad (the shading spans it).
    pub amplitude_range_rad: (f64, f64),
    pub lines: Vec<BoundaryLine>,
    /// The region free of cycles over a whole box of uncertain values, as
    /// (x, lower y, upper y) columns (empty: none drawn), shaded over the cells.
    pub robust_region: Vec<(f64, f64, f64)>,
}

/// Edges halfway between values, the outer ones half a step beyond.
fn edges(axis: &Axis) -> Vec<f64> {
    let v = axis.values();
    if v.len() == 1 {
        let half = if v[0] != 0.0 { 0.05 * v[0].abs() } else { 0.5 };
        return vec![v[0] - half, v[0] + half];
    }
    let mut e = vec![v[0] - 0.5 * (v[1] - v[0])];
    e.extend(v.windows(2).map(|w| 0.5 * (w[0] + w[1])));
    e.push(v[v.len() - 1] + 0.5 * (v[v.len() - 1] - v[v.len() - 2]));
    e
}

/// The part of the straight boundary kd = kd_min(kp) inside the kp and kd
/// ranges, clipped with its inverse kp_max(kd), as (kp, kd) points.
fn clipped(
    kd_min: impl Fn(f64) -> f64,
    kp_max: impl Fn(f64) -> f64,
    kp: (f64, f64),
    kd: (f64, f64),
) -> Vec<(f64, f64)> {
    let a = kp.0.max(kp_max(kd.0));
    let b = kp.1.min(kp_max(kd.1));
    if a < b {
        vec![(a, kd_min(a)), (b, kd_min(b))]
    } else {
        Vec::new()
    }
}

/// The Hurwitz and eq. 29 boundaries for a (kp, kd) grid (either order).
pub fn boundaries(grid: &Grid) -> Vec<BoundaryLine> {
    let kp_on_x = match (&grid.x.quantity, &grid.y.quantity) {
        (Key::Kp, Key::Kd) => true,
        (Key::Kd, Key::Kp) => false,
        _ => return Vec::new(),
    };
    let Ok(model) = grid.base.model() else {
        return Vec::new();
    };
    let (kp_axis, kd_axis) = if kp_on_x {
        (&grid.x, &grid.y)
    } else {
        (&grid.y, &grid.x)
    };
    let (kp_e, kd_e) = (edges(kp_axis), edges(kd_axis));
    let kp = (kp_e[0].max(0.0), kp_e[kp_e.len() - 1]);
    let kd = (kd_e[0].max(0.0), kd_e[kd_e.len() - 1]);
    // A loaded PD's rest moves with kp (model.md §13): no closed form.
    let at_origin = LinearModel::new(&model, Damping::Fluid).is_ok_and(|l| l.rest.is_origin());
    if !model.controller().is_pd() || !at_origin {
        return law_boundaries(&model, kp, kd, kp_on_x);
    }
    let mut lines = Vec::new();
    for (damping, dashed) in [(Damping::Fluid, false), (Damping::Paper, true)] {
        let Ok(lin) = LinearModel::new(&model, damping) else {
            continue;
        };
        let which = match damping {
            Damping::Fluid => "b_lin = b + 2℘2",
            Damping::Paper => "b_lin = b",
        };
        let hurwitz = clipped(
            |p| hurwitz_kd_min(&lin, p),
            |d| hurwitz_kp_max(&lin, d),
            kp,
            kd,
        );
        let eq29 = clipped(|p| eq29_kd_min(&lin, p), |d| eq29_kp_max(&lin, d), kp, kd);
        for (name, points, color) in [
            ("exact Hurwitz", hurwitz, BLACK),
            ("paper eq. 29", eq29, RGBColor(31, 119, 180)),
        ] {
            let points = points
                .into_iter()
                .map(|(p, d)| if kp_on_x { (p, d) } else { (d, p) })
                .collect();
            lines.push(BoundaryLine {
                label: format!("{name}, {which}"),
                points,
                dashed,
                color,
            });
        }
    }
    lines
}

/// The exact boundary kd_min(kp) of a law other than the PD (model.md §12),
/// or of a loaded PD (§13: each kp about its own rest), each damping's,
/// sampled at 49 kp across the axis from the linear layer (the closed forms
/// and eq. 29 are the unloaded PD's, so they are not drawn).
fn law_boundaries(
    model: &mrlc_core::Model,
    kp: (f64, f64),
    kd: (f64, f64),
    kp_on_x: bool,
) -> Vec<BoundaryLine> {
    let kind = model.controller().kind().as_str();
    let about = if model.plant().load.is_none() {
        ""
    } else {
        ", loaded"
    };
    let mut lines = Vec::new();
    for (damping, dashed, which) in [
        (Damping::Fluid, false, "b_lin = b + 2℘2"),
        (Damping::Paper, true, "b_lin = b"),
    ] {
        let at = |p: f64| {
            let m = model.with_gains(p, model.kd_a_s_per_rad()).ok()?;
            LinearLoop::new(&m, damping).ok()?.kd_range()
        };
        let points: Vec<(f64, f64)> = (0..=48)
            .map(|k| kp.0 + (kp.1 - kp.0) * f64::from(k) / 48.0)
            .filter(|&p| p > 0.0)
            .filter_map(|p| {
                let range = at(p)?;
                (range.kd_min >= kd.0 && range.kd_min <= kd.1).then_some((p, range.kd_min))
            })
            .map(|(p, d)| if kp_on_x { (p, d) } else { (d, p) })
            .collect();
        // A loop the linear analysis refuses outright has no line.
        if points.is_empty() && LinearLoop::new(model, damping).is_err() {
            continue;
        }
        lines.push(BoundaryLine {
            label: format!("exact boundary ({kind}{about}), {which}"),
            points,
            dashed,
            color: BLACK,
        });
    }
    lines
}

impl MapFigure {
    pub fn new(grid: &Grid, results: &[PointResult]) -> MapFigure {
        let cells: Vec<_> = results.iter().map(|r| (r.class, r.amplitude_rad)).collect();
        let amplitude_range_rad = results
            .iter()
            .filter(|r| r.class == PointClass::Classified(Class::LimitCycle))
            .filter_map(|r| r.amplitude_rad)
            .fold((f64::INFINITY, 0.0), |(lo, hi), a| (a.min(lo), a.max(hi)));
        MapFigure {
            title: format!("{}: stability map", grid.base.name),
            x_label: super::axis_label(&grid.x.quantity),
            y_label: super::axis_label(&grid.y.quantity),
            x_edges: edges(&grid.x),
            y_edges: edges(&grid.y),
            cells,
            amplitude_range_rad,
            lines: boundaries(grid),
            robust_region: Vec::new(),
        }
    }

    /// The same figure with the region that is free of cycles over a box
    /// shaded: `columns` are (kp, kd_min, kd_max) on a (kp, kd) map.
    pub fn with_robust_region(mut self, columns: Vec<(f64, f64, f64)>, what: &str) -> Self {
        let (y0, y1) = (self.y_edges[0], self.y_edges[self.y_edges.len() - 1]);
        let clipped: Vec<(f64, f64, f64)> = columns
            .into_iter()
            .map(|(x, lo, hi)| (x, lo.clamp(y0, y1), hi.clamp(y0, y1)))
            .collect();
        self.title = format!("{} (shaded: cycle-free over {what})", self.title);
        self.lines.push(BoundaryLine {
            label: "cycle-free over the whole box".into(),
            points: clipped
                .iter()
                .filter(|c| c.1 < y1)
                .map(|&(x, lo, _)| (x, lo))
                .collect(),
            dashed: false,
            color: RGBColor(0, 140, 70),
        });
        self.robust_region = clipped;
        self
    }

    fn color(&self, class: PointClass, amplitude: Option<f64>) -> RGBColor {
        match class {
            PointClass::Classified(Class::Converged) => CONVERGED,
            PointClass::Classified(Class::LimitCycle) => {
                let (lo, hi) = self.amplitude_range_rad;
                let t = match amplitude {
                    Some(a) if hi > lo => ((a - lo) / (hi - lo)).clamp(0.0, 1.0),
                    _ => 1.0,
                };
                let mix = |a: u8, b: u8| (a as f64 + t * (b as f64 - a as f64)).round() as u8;
                RGBColor(
                    mix(CYCLE_SMALL.0, CYCLE_LARGE.0),
                    mix(CYCLE_SMALL.1, CYCLE_LARGE.1),
                    mix(CYCLE_SMALL.2, CYCLE_LARGE.2),
                )
            }
            PointClass::Classified(Class::Diverged) => DIVERGED,
            PointClass::Classified(Class::Undetermined) => UNDETERMINED,
            PointClass::Classified(Class::Neutral) => NEUTRAL,
            PointClass::Classified(Class::QuantizationCycle) => QUANTIZATION_CYCLE,
            PointClass::Failed => FAILED,
        }
    }

    /// The amplitude colour bar of the limit cycles, from legend row `y`;
    /// returns the row after it.
    fn draw_colour_bar<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        y: i32,
    ) -> Result<i32> {
        const STEPS: i32 = 60;
        const HEIGHT: i32 = 150;
        let font = (FONT_FAMILY, 15).into_font();
        let (lo, hi) = self.amplitude_range_rad;
        area.draw(&Text::new(
            "limit cycle, amplitude (rad)",
            (10, y - 2),
            font.clone(),
        ))
        .map_err(drawing_error)?;
        let top = y + 22;
        for k in 0..STEPS {
            let t = 1.0 - (k as f64 + 0.5) / STEPS as f64;
            let amplitude = lo + t * (hi - lo);
            let color = self.color(PointClass::Classified(Class::LimitCycle), Some(amplitude));
            let y0 = top + k * HEIGHT / STEPS;
            let y1 = top + (k + 1) * HEIGHT / STEPS;
            area.draw(&Rectangle::new([(10, y0), (34, y1)], color.filled()))
                .map_err(drawing_error)?;
        }
        area.draw(&Rectangle::new(
            [(10, top), (34, top + HEIGHT)],
            BLACK.stroke_width(1),
        ))
        .map_err(drawing_error)?;
        for (fraction, value) in [(0.0, hi), (0.5, 0.5 * (lo + hi)), (1.0, lo)] {
            let ty = top + (fraction * HEIGHT as f64) as i32;
            area.draw(&PathElement::new(vec![(34, ty), (40, ty)], BLACK))
                .map_err(drawing_error)?;
            area.draw(&Text::new(
                format!("{value:.3}"),
                (44, ty - 8),
                font.clone(),
            ))
            .map_err(drawing_error)?;
        }
        Ok(top + HEIGHT + 30)
    }

    fn draw_legend<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()> {
        let font = (FONT_FAMILY, 15).into_font();
        let y = std::cell::Cell::new(60);
        let entry = |area: &DrawingArea<DB, Shift>,
                     swatch: &dyn Fn(i32) -> Result<()>,
                     text: String|
         -> Result<()> {
            swatch(y.get())?;
            area.draw(&Text::new(text, (44, y.get() - 2), font.clone()))
                .map_err(drawing_error)?;
            y.set(y.get() + 26);
            Ok(())
        };
        let boxed = |color: RGBColor| {
            move |y: i32| -> Result<()> {
                area.draw(&Rectangle::new([(10, y - 8), (34, y + 8)], color.filled()))
                    .map_err(drawing_error)
            }
        };
        let present = |c: PointClass| self.cells.iter().any(|(k, _)| *k == c);
        entry(area, &boxed(CONVERGED), "converged".into())?;
        if present(PointClass::Classified(Class::LimitCycle)) {
            y.set(self.draw_colour_bar(area, y.get())?);
        }
        for (class, color) in [
            (PointClass::Classified(Class::Diverged), DIVERGED),
            (PointClass::Classified(Class::Undetermined), UNDETERMINED),
            (PointClass::Classified(Class::Neutral), NEUTRAL),
            (
                PointClass::Classified(Class::QuantizationCycle),
                QUANTIZATION_CYCLE,
            ),
            (PointClass::Failed, FAILED),
        ] {
            if present(class) {
                entry(area, &boxed(color), class.as_str().replace('_', " "))?;
            }
        }
        // Only what is drawn: a boundary outside the map has no points.
        for line in self
            .lines
            .iter()
            .filter(|l| !l.label.is_empty() && l.points.len() >= 2)
        {
            let (color, dashed) = (line.color, line.dashed);
            let swatch = move |y: i32| -> Result<()> {
                let segments: Vec<(i32, i32)> = if dashed {
                    vec![(10, 17), (22, 29)]
                } else {
                    vec![(10, 34)]
                };
                for (a, b) in segments {
                    area.draw(&PathElement::new(
                        vec![(a, y), (b, y)],
                        color.stroke_width(2),
                    ))
                    .map_err(drawing_error)?;
                }
                Ok(())
            };
            entry(area, &swatch, line.label.clone())?;
        }
        Ok(())
    }
}

impl Figure for MapFigure {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()> {
        let nx = self.x_edges.len() - 1;
        ensure!(
            self.cells.len() == nx * (self.y_edges.len() - 1),
            "the map has {} cells for a {}-column grid",
            self.cells.len(),
            nx
        );
        let width = area.dim_in_pixel().0;
        let (plot_area, legend_area) = area.split_horizontally(width.saturating_sub(300));
        let (x0, x1) = (self.x_edges[0], self.x_edges[nx]);
        let (y0, y1) = (self.y_edges[0], self.y_edges[self.y_edges.len() - 1]);
        let mut chart = ChartBuilder::on(&plot_area)
            .caption(&self.title, (FONT_FAMILY, 24))
            .margin(12)
            .x_label_area_size(48)
            .y_label_area_size(78)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(drawing_error)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .axis_desc_style((FONT_FAMILY, 18))
            .label_style((FONT_FAMILY, 15))
            .draw()
            .map_err(drawing_error)?;
        chart
            .draw_series(self.cells.iter().enumerate().map(|(i, &(class, amp))| {
                let (ix, iy) = (i % nx, i / nx);
                Rectangle::new(
                    [
                        (self.x_edges[ix], self.y_edges[iy]),
                        (self.x_edges[ix + 1], self.y_edges[iy + 1]),
                    ],
                    self.color(class, amp).filled(),
                )
            }))
            .map_err(drawing_error)?;
        if self.robust_region.len() >= 2 {
            let mut outline: Vec<(f64, f64)> = self
                .robust_region
                .iter()
                .map(|&(x, lo, _)| (x, lo))
                .collect();
            outline.extend(self.robust_region.iter().rev().map(|&(x, _, hi)| (x, hi)));
            chart
                .draw_series(std::iter::once(Polygon::new(
                    outline,
                    RGBColor(0, 140, 70).mix(0.28).filled(),
                )))
                .map_err(drawing_error)?;
        }
        for line in &self.lines {
            let style = line.color.stroke_width(3);
            let points = line.points.iter().copied();
            if line.dashed {
                chart
                    .draw_series(DashedLineSeries::new(points, 10, 6, style))
                    .map_err(drawing_error)?;
            } else {
                chart
                    .draw_series(LineSeries::new(points, style))
                    .map_err(drawing_error)?;
            }
        }
        self.draw_legend(&legend_area)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mrlc_core::Preset;

    fn grid(x: &str, y: &str) -> Grid {
        Grid::new(
            Preset::paper(),
            Axis::parse(x).unwrap(),
            Axis::parse(y).unwrap(),
        )
        .unwrap()
    }

    #[test]
    fn boundaries_lie_on_their_curves_inside_the_map() {
        let g = grid("kp=0:1.2:13", "kd=0:0.05:11");
        let lin = LinearModel::new(&g.base.model().unwrap(), Damping::Fluid).unwrap();
        let lines = boundaries(&g);
        assert_eq!(lines.len(), 4);
        let hurwitz = &lines[0];
        assert!(hurwitz.label.contains("Hurwitz") && !hurwitz.dashed);
        for &(kp, kd) in &hurwitz.points {
            approx::assert_relative_eq!(kd, hurwitz_kd_min(&lin, kp), max_relative = 1e-9);
            assert!((-0.05..=1.25).contains(&kp) && (0.0..=0.0525 + 1e-12).contains(&kd));
        }
        // It leaves through the top edge (half a step above kd = 0.05).
        approx::assert_relative_eq!(hurwitz.points[1].1, 0.0525, max_relative = 1e-9);
        // Swapped axes swap the coordinates.
        let swapped = boundaries(&grid("kd=0:0.05:11", "kp=0:1.2:13"));
        let flipped: Vec<_> = swapped[0].points.iter().map(|&(a, b)| (b, a)).collect();
        assert_eq!(flipped, hurwitz.points);
        assert!(boundaries(&grid("kp=0:1:3", "magnetic.lambda1_per_s=5:9:3")).is_empty());
    }
}
