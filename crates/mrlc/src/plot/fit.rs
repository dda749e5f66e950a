//! Figures of `mrlc fit` (measured against fitted frequency and amplitude
//! over kp) and `mrlc compare` (a measured cycle beside the exact orbit).

use super::{Chart, Series, SeriesStyle, Stacked};
use mrlc_core::fit::{CycleComparison, PointResult};
use mrlc_core::report::fit_curves::FittedCurve;
use plotters::prelude::SeriesLabelPosition;

/// Frequency (top) and amplitude (bottom) against kp: measured crosses,
/// the fitted orbits at the measured gains as rings, the fitted model's
/// orbit along kp at each measured kd as lines.
pub fn fit_figure(points: &[PointResult], curves: &[FittedCurve]) -> Stacked {
    let mut frequency = Chart::new(
        "Limit-cycle frequency: measured and fitted (exact orbits)",
        "proportional gain kp (A/rad)",
        "frequency (Hz)",
    )
    .legend_at(SeriesLabelPosition::UpperLeft);
    let mut amplitude = Chart::new(
        "Limit-cycle amplitude: measured and fitted",
        "proportional gain kp (A/rad)",
        "amplitude (rad)",
    );
    for (k, c) in curves.iter().enumerate() {
        let label = format!("fitted model, kd = {}", c.kd_a_s_per_rad);
        // Colours 2–5 (0 and 1 mark the points); dashed after the fourth.
        let color = 2 + k % 4;
        let style = if k < 4 {
            SeriesStyle::Line
        } else {
            SeriesStyle::DashedLine
        };
        let f = c
            .points
            .iter()
            .map(|p| (p.kp_a_per_rad, p.frequency_hz))
            .collect();
        let a = c
            .points
            .iter()
            .map(|p| (p.kp_a_per_rad, p.amplitude_rad))
            .collect();
        frequency = frequency.with(Series::new(&label, f, style, color));
        amplitude = amplitude.with(Series::new(&label, a, style, color));
    }
    let measured_f = points
        .iter()
        .map(|p| (p.kp_a_per_rad, p.frequency_hz))
        .collect();
    let fitted_f = points
        .iter()
        .map(|p| (p.kp_a_per_rad, p.fitted_frequency_hz))
        .collect();
    frequency = frequency
        .with(Series::new(
            "measured",
            measured_f,
            SeriesStyle::Crosses(9),
            1,
        ))
        .with(Series::new(
            "fitted orbit at the measured gains",
            fitted_f,
            SeriesStyle::Rings(6),
            0,
        ));
    let measured_a: Vec<(f64, f64)> = points
        .iter()
        .filter_map(|p| Some((p.kp_a_per_rad, p.amplitude_rad?)))
        .collect();
    if !measured_a.is_empty() {
        amplitude = amplitude.with(Series::new(
            "measured",
            measured_a,
            SeriesStyle::Crosses(9),
            1,
        ));
    }
    let fitted_a = points
        .iter()
        .map(|p| (p.kp_a_per_rad, p.fitted_amplitude_rad))
        .collect();
    amplitude = amplitude.with(Series::new(
        "fitted orbit at the measured gains",
        fitted_a,
        SeriesStyle::Rings(6),
        0,
    ));
    Stacked {
        charts: vec![frequency, amplitude],
        side_by_side: false,
    }
}

/// Position (top) and velocity (bottom) over one measured cycle, the
/// orbit aligned in phase.
pub fn compare_figure(c: &CycleComparison, title: &str) -> Stacked {
    let series = |f: &dyn Fn(&mrlc_core::fit::ComparedSample) -> f64| -> Vec<(f64, f64)> {
        c.samples.iter().map(|s| (s.phase, f(s))).collect()
    };
    let position = Chart::new(
        format!(
            "{title}: position (RMS difference {:.3e} rad)",
            c.position_rms_rad
        ),
        "phase of the measured cycle",
        "position θ (rad)",
    )
    .with(Series::new(
        "measured (centre line removed)",
        series(&|s| s.measured_position_rad),
        SeriesStyle::ThinLine,
        0,
    ))
    .with(Series::new(
        "exact orbit, phase-aligned",
        series(&|s| s.model_position_rad),
        SeriesStyle::DashedLine,
        1,
    ));
    let velocity = Chart::new(
        format!(
            "velocity (RMS difference {:.3e} rad/s; measured: line fit over ±{:.1} ms)",
            c.velocity_rms_rad_s,
            1e3 * c.velocity_window_s
        ),
        "phase of the measured cycle",
        "velocity dθ/dt (rad/s)",
    )
    .with(Series::new(
        "measured",
        series(&|s| s.measured_velocity_rad_s),
        SeriesStyle::ThinLine,
        0,
    ))
    .with(Series::new(
        "exact orbit",
        series(&|s| s.model_velocity_rad_s),
        SeriesStyle::DashedLine,
        1,
    ));
    Stacked {
        charts: vec![position, velocity],
        side_by_side: false,
    }
}
