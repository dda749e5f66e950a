//! The describing-function figures: the Nyquist curve of the loop seen by
//! the roll-off with the −1/N(A) locus and its intersections, and N(A)
//! curves.

use super::{Chart, Series, SeriesStyle};
use mrlc_core::prediction::NyquistDiagram;
use plotters::prelude::SeriesLabelPosition;

/// H(jω) with the −1/N(A) locus; each intersection is its own legend entry
/// with amplitude, frequency and stability.
pub fn nyquist_chart(d: &NyquistDiagram, title: &str) -> Chart {
    let curve: Vec<(f64, f64)> = d
        .loop_points
        .iter()
        .map(|p| (p.real_rad_per_n_m_s, p.imag_rad_per_n_m_s))
        .collect();
    let mirror: Vec<(f64, f64)> = curve.iter().map(|&(x, y)| (x, -y)).collect();
    let (xmin, xmax, ymax) = curve
        .iter()
        .fold((0.0f64, 0.0f64, 0.0f64), |(a, b, c), &(x, y)| {
            (a.min(x), b.max(x), c.max(y.abs()))
        });
    let lowest_cross = d
        .intersections
        .iter()
        .map(|i| i.real_rad_per_n_m_s)
        .fold(xmin, f64::min);
    let x_lo = 1.25 * lowest_cross.min(xmin) - 0.05 * (xmax - xmin);
    let x_hi = xmax + 0.1 * (xmax - xmin).max(1e-300);
    let locus: Vec<(f64, f64)> = d
        .locus
        .iter()
        .map(|p| (p.real_rad_per_n_m_s, p.imag_rad_per_n_m_s))
        .filter(|&(x, _)| x >= x_lo)
        .collect();
    let mut chart = Chart::new(
        title,
        "real part of H (rad per N·m·s)",
        "imaginary part of H (rad per N·m·s)",
    )
    .with(Series::new("H(jω), ω > 0", curve, SeriesStyle::Line, 0))
    .with(Series::new(
        "H(jω), ω < 0",
        mirror,
        SeriesStyle::DashedLine,
        5,
    ));
    if !locus.is_empty() {
        let label = match d.locus_frequency_hz {
            Some(f) => format!("−1/N(A), field of a cycle at {} Hz", sig(f, 3)),
            None => "−1/N(A)".into(),
        };
        chart = chart.with(Series::new(label, locus, SeriesStyle::Line, 1));
    }
    for (k, i) in d.intersections.iter().enumerate() {
        let label = format!(
            "cycle: A = {} rad/s ({} rad), {} Hz, {}",
            sig(i.velocity_amplitude_rad_s, 3),
            sig(i.position_amplitude_rad, 3),
            sig(i.frequency_hz, 3),
            if i.stable { "stable" } else { "unstable" }
        );
        let style = if i.stable {
            SeriesStyle::Points(6)
        } else {
            SeriesStyle::Rings(7)
        };
        chart = chart.with(Series::new(
            label,
            vec![(i.real_rad_per_n_m_s, 0.0)],
            style,
            2 + k % 3,
        ));
    }
    chart.x_range = Some((x_lo, x_hi));
    chart.y_range = Some((-1.1 * ymax.max(1e-300), 1.1 * ymax.max(1e-300)));
    chart.legend_at(SeriesLabelPosition::LowerRight)
}

/// One N(A) curve for [`describing_chart`].
pub struct Curve {
    pub label: String,
    pub points: Vec<(f64, f64)>,
}

/// N(A) curves against A/δ.
pub fn describing_chart(curves: Vec<Curve>, y_label: &str, title: &str) -> Chart {
    let mut chart = Chart::new(
        title,
        "amplitude A in units of the roll-off threshold δ",
        y_label,
    );
    let styles = [
        SeriesStyle::Line,
        SeriesStyle::DashedLine,
        SeriesStyle::Line,
    ];
    for (k, c) in curves.into_iter().enumerate() {
        chart = chart.with(Series::new(c.label, c.points, styles[k % styles.len()], k));
    }
    chart.legend_at(SeriesLabelPosition::LowerRight)
}

use crate::number::sig;
