//! A line-and-marker chart with axis labels, legend and optional log axes —
//! the one chart type most figures need.

use super::{drawing_error, px, Figure, FONT_FAMILY, PALETTE};
use anyhow::{ensure, Result};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

/// How a series is drawn.
#[allow(dead_code)] // Marker styles are for the figures of `mrlc reproduce`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SeriesStyle {
    Line,
    /// A one-pixel line, for dense trajectories.
    ThinLine,
    DashedLine,
    /// Filled circles of this radius (px).
    Points(u32),
    /// Hollow circles of this radius (px), for marking a few special points.
    Rings(u32),
    /// Crosses of this size (px).
    Crosses(u32),
}

/// One series of (x, y) points with its legend label.
#[derive(Debug, Clone)]
pub struct Series {
    pub label: String,
    pub points: Vec<(f64, f64)>,
    pub style: SeriesStyle,
    /// Index into the palette.
    pub color: usize,
}

impl Series {
    pub fn new(
        label: impl Into<String>,
        points: Vec<(f64, f64)>,
        style: SeriesStyle,
        color: usize,
    ) -> Self {
        Series {
            label: label.into(),
            points,
            style,
            color,
        }
    }
}

/// A shaded stretch of the x axis over the whole height of the chart (a
/// stuck interval of the link), drawn under the series.
#[derive(Debug, Clone, PartialEq)]
pub struct Band {
    /// Where it starts and ends on the x axis.
    pub from: f64,
    pub to: f64,
}

/// The bands of a chart and their one legend entry.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Bands {
    pub label: String,
    pub bands: Vec<Band>,
}

/// The shade of a band: light enough that the series over it read.
const BAND_COLOR: RGBColor = RGBColor(255, 214, 150);

/// A titled 2-D chart.
#[derive(Debug, Clone)]
pub struct Chart {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
    /// Axis ranges; `None` fits the data with a 5 % margin.
    pub x_range: Option<(f64, f64)>,
    pub y_range: Option<(f64, f64)>,
    pub legend: bool,
    /// Where the legend goes. Default: upper right.
    pub legend_position: SeriesLabelPosition,
    /// Shaded stretches of the x axis (none by default).
    pub bands: Bands,
}

impl Chart {
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Chart {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series: Vec::new(),
            x_range: None,
            y_range: None,
            legend: true,
            legend_position: SeriesLabelPosition::UpperRight,
            bands: Bands::default(),
        }
    }

    /// The same chart with these shaded stretches of its x axis.
    pub fn with_bands(mut self, bands: Bands) -> Self {
        self.bands = bands;
        self
    }

    /// The same chart with its legend elsewhere.
    pub fn legend_at(mut self, position: SeriesLabelPosition) -> Self {
        self.legend_position = position;
        self
    }

    pub fn with(mut self, series: Series) -> Self {
        self.series.push(series);
        self
    }

    fn fitted(&self, axis: impl Fn(&(f64, f64)) -> f64, fixed: Option<(f64, f64)>) -> (f64, f64) {
        if let Some(r) = fixed {
            return r;
        }
        let values = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(&axis))
            .filter(|v| v.is_finite());
        let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
        if !lo.is_finite() {
            return (0.0, 1.0);
        }
        let span = if hi > lo { hi - lo } else { lo.abs().max(1.0) };
        (lo - 0.05 * span, hi + 0.05 * span)
    }
}

/// Largest magnitude an axis may reach. Far beyond any physical value here,
/// and far enough below f64::MAX that the plotting library's tick search
/// (which steps through the range) always ends.
const AXIS_LIMIT: f64 = 1e100;

/// Whether an axis over `lo..hi` can be laid out: finite ends within
/// ±[`AXIS_LIMIT`] and a span wider than rounding at that magnitude.
fn drawable(lo: f64, hi: f64) -> bool {
    let magnitude = lo.abs().max(hi.abs());
    lo.is_finite()
        && hi.is_finite()
        && magnitude <= AXIS_LIMIT
        && hi - lo > 1e-12 * magnitude
        && hi > lo
}

/// The chart's coordinates once built.
type Plot<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

impl Figure for Chart {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()> {
        let mut chart = self.frame(area)?;
        self.draw_bands(&mut chart)?;
        for s in &self.series {
            self.draw_series(&mut chart, s)?;
        }
        let bands_labelled = !self.bands.label.is_empty() && !self.bands.bands.is_empty();
        if self.legend && (bands_labelled || self.series.iter().any(|s| !s.label.is_empty())) {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(180, 180, 180))
                .label_font((FONT_FAMILY, px(15)))
                .position(self.legend_position.clone())
                .draw()
                .map_err(drawing_error)?;
        }
        Ok(())
    }
}

impl Chart {
    /// Caption, axes and mesh, fitted to the data unless ranges are fixed.
    fn frame<'a, DB: DrawingBackend>(
        &self,
        area: &'a DrawingArea<DB, Shift>,
    ) -> Result<Plot<'a, DB>> {
        let (x0, x1) = self.fitted(|p| p.0, self.x_range);
        let (y0, y1) = self.fitted(|p| p.1, self.y_range);
        for (axis, lo, hi) in [("x", x0, x1), ("y", y0, y1)] {
            ensure!(
                drawable(lo, hi),
                "cannot draw figure `{}`: its {axis} axis would run from {lo:e} to {hi:e}, \
                 an empty, non-finite or absurd range (values beyond ±{:e} are not drawn)",
                self.title,
                AXIS_LIMIT
            );
        }
        let mut chart = ChartBuilder::on(area)
            .caption(&self.title, (FONT_FAMILY, px(24)))
            .margin(px(12))
            .x_label_area_size(px(48))
            .y_label_area_size(px(78))
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(drawing_error)?;
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .axis_desc_style((FONT_FAMILY, px(18)))
            .label_style((FONT_FAMILY, px(15)))
            .x_label_formatter(&|v| tick(*v))
            .y_label_formatter(&|v| tick(*v))
            .light_line_style(TRANSPARENT)
            .bold_line_style(RGBColor(225, 225, 225))
            .draw()
            .map_err(drawing_error)?;
        Ok(chart)
    }

    /// The bands, clipped to the x axis, over the whole y axis, with one
    /// legend entry.
    fn draw_bands<'a, DB: DrawingBackend + 'a>(&self, chart: &mut Plot<'a, DB>) -> Result<()> {
        let (x0, x1) = self.fitted(|p| p.0, self.x_range);
        let (y0, y1) = self.fitted(|p| p.1, self.y_range);
        let shown: Vec<(f64, f64)> = self
            .bands
            .bands
            .iter()
            .map(|b| (b.from.max(x0), b.to.min(x1)))
            .filter(|(a, b)| a < b)
            .collect();
        if shown.is_empty() {
            return Ok(());
        }
        let drawn = chart
            .draw_series(
                shown
                    .iter()
                    .map(|&(a, b)| Rectangle::new([(a, y0), (b, y1)], BAND_COLOR.filled())),
            )
            .map_err(drawing_error)?;
        if self.legend && !self.bands.label.is_empty() {
            drawn.label(self.bands.label.clone()).legend(|(x, y)| {
                Rectangle::new([(x, y - 5), (x + 22, y + 5)], BAND_COLOR.filled())
            });
        }
        Ok(())
    }

    /// One series in its style, with its legend entry if it has a label.
    fn draw_series<'a, DB: DrawingBackend + 'a>(
        &self,
        chart: &mut Plot<'a, DB>,
        s: &Series,
    ) -> Result<()> {
        let color = PALETTE[s.color % PALETTE.len()];
        let points = s
            .points
            .iter()
            .copied()
            .filter(|(x, y)| x.is_finite() && y.is_finite());
        let drawn = match s.style {
            SeriesStyle::Line => chart
                .draw_series(LineSeries::new(points, color.stroke_width(px(2))))
                .map_err(drawing_error)?,
            SeriesStyle::ThinLine => chart
                .draw_series(LineSeries::new(points, color.stroke_width(px(1))))
                .map_err(drawing_error)?,
            SeriesStyle::DashedLine => chart
                .draw_series(DashedLineSeries::new(
                    points,
                    px(8),
                    px(5),
                    color.stroke_width(px(2)),
                ))
                .map_err(drawing_error)?,
            SeriesStyle::Points(r) => chart
                .draw_series(points.map(|p| Circle::new(p, px(r), color.filled())))
                .map_err(drawing_error)?,
            SeriesStyle::Rings(r) => chart
                .draw_series(points.map(|p| Circle::new(p, px(r), color.stroke_width(px(2)))))
                .map_err(drawing_error)?,
            SeriesStyle::Crosses(r) => chart
                .draw_series(points.map(|p| Cross::new(p, px(r), color.stroke_width(px(2)))))
                .map_err(drawing_error)?,
        };
        // The legend lists only what is drawn: a line needs two finite
        // points, a marker one.
        let finite = s
            .points
            .iter()
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .count();
        let needed = match s.style {
            SeriesStyle::Line | SeriesStyle::ThinLine | SeriesStyle::DashedLine => 2,
            _ => 1,
        };
        if self.legend && !s.label.is_empty() && finite >= needed {
            let style = s.style;
            drawn
                .label(s.label.clone())
                .legend(move |at| legend_mark::<DB>(style, color, at));
        }
        Ok(())
    }
}

/// A tick label: the shortest of a few significant digits that tells
/// neighbouring ticks apart, never "-0" (a tick at −1e-17 is 0).
pub fn tick(v: f64) -> String {
    if v.abs() < 1e-12 {
        return "0".into();
    }
    let text = if v.abs() >= 1e5 || v.abs() < 1e-3 {
        format!("{v:.2e}")
    } else {
        let s = format!("{v:.6}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    };
    if text == "-0" {
        "0".into()
    } else {
        text
    }
}

/// The legend's sample of a series: a short line or one marker.
fn legend_mark<DB: DrawingBackend>(
    style: SeriesStyle,
    color: RGBColor,
    (x, y): (i32, i32),
) -> DynElement<'static, DB, (i32, i32)> {
    match style {
        SeriesStyle::Line | SeriesStyle::ThinLine => {
            PathElement::new(vec![(x, y), (x + 22, y)], color.stroke_width(2)).into_dyn()
        }
        // Two dashes, so a dashed series reads as dashed in the legend too.
        SeriesStyle::DashedLine => plotters::element::DashedPathElement::new(
            vec![(x, y), (x + 22, y)],
            7,
            5,
            color.stroke_width(2),
        )
        .into_dyn(),
        SeriesStyle::Rings(_) => Circle::new((x + 11, y), 5, color.stroke_width(2)).into_dyn(),
        SeriesStyle::Crosses(_) => Cross::new((x + 11, y), 5, color.stroke_width(2)).into_dyn(),
        SeriesStyle::Points(_) => Circle::new((x + 11, y), 5, color.filled()).into_dyn(),
    }
}

/// Gives every chart the x range that fits all of them (unless one is fixed),
/// so stacked panels over the same quantity line up.
pub fn share_x_range(charts: &mut [Chart]) {
    let fixed = charts.iter().find_map(|c| c.x_range);
    let range = fixed.unwrap_or_else(|| {
        let all = Chart {
            series: charts.iter().flat_map(|c| c.series.clone()).collect(),
            ..Chart::new("", "", "")
        };
        all.fitted(|p| p.0, None)
    });
    for c in charts.iter_mut() {
        c.x_range = Some(range);
    }
}

/// Charts stacked vertically (or side by side) in one figure.
#[derive(Debug, Clone)]
pub struct Stacked {
    pub charts: Vec<Chart>,
    pub side_by_side: bool,
}

impl Figure for Stacked {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<()> {
        let n = self.charts.len().max(1);
        let areas = if self.side_by_side {
            area.split_evenly((1, n))
        } else {
            area.split_evenly((n, 1))
        };
        for (chart, sub) in self.charts.iter().zip(areas.iter()) {
            chart.draw(sub)?;
        }
        Ok(())
    }
}
