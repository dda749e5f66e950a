//! The bifurcation diagram of a continued branch: orbit amplitude and
//! frequency against the parameter, stable parts solid and unstable parts
//! dashed, with brute-force simulation points and any number of extra
//! prediction series (e.g. the describing function) overlaid.

use super::{Chart, Series, SeriesStyle, Stacked};
use mrlc_core::orbit::{Branch, Stability};
use mrlc_core::Class;

/// A brute-force simulation result at one parameter value.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimulationMark {
    pub parameter_value: f64,
    /// Settled cycle (limit cycle) values; `None` otherwise.
    pub amplitude_rad: Option<f64>,
    pub frequency_hz: Option<f64>,
    /// The run converged to rest (drawn at zero amplitude).
    pub settles: bool,
}

/// Marks from (value, class, amplitude, frequency) of classified runs.
pub fn simulation_marks(
    runs: impl Iterator<Item = (f64, Class, Option<f64>, Option<f64>)>,
) -> Vec<SimulationMark> {
    runs.map(|(parameter_value, class, amplitude, frequency)| {
        let cycle = class == Class::LimitCycle;
        SimulationMark {
            parameter_value,
            amplitude_rad: amplitude.filter(|_| cycle),
            frequency_hz: frequency.filter(|_| cycle),
            settles: class == Class::Converged,
        }
    })
    .collect()
}

/// An extra prediction to overlay, e.g. the describing-function amplitude
/// and frequency against the parameter. Empty vectors draw nothing.
#[derive(Debug, Clone, Default)]
pub struct Prediction {
    pub label: String,
    pub amplitude: Vec<(f64, f64)>,
    pub frequency: Vec<(f64, f64)>,
}

/// Runs of the branch with one stability each, as (stability, points); runs
/// share their boundary point so the curve has no gap.
fn runs<K: Copy + PartialEq>(values: &[(f64, f64, K)]) -> Vec<(K, Vec<(f64, f64)>)> {
    let mut out: Vec<(K, Vec<(f64, f64)>)> = Vec::new();
    for &(x, y, stable) in values {
        match out.last_mut() {
            Some((s, points)) if *s == stable => points.push((x, y)),
            Some((_, points)) => {
                let joint = *points.last().expect("runs are never empty");
                out.push((stable, vec![joint, (x, y)]));
            }
            None => out.push((stable, vec![(x, y)])),
        }
    }
    out
}

fn panel(
    title: String,
    parameter_label: &str,
    y_label: &str,
    branch: Vec<(f64, f64, Stability)>,
    simulations: Vec<(f64, f64)>,
    settled: Vec<(f64, f64)>,
    predictions: Vec<(&str, Vec<(f64, f64)>)>,
) -> Chart {
    let mut chart = Chart::new(title, parameter_label, y_label);
    let mut named = Vec::new();
    for (stability, points) in runs(&branch) {
        let (label, style, color) = match stability {
            Stability::Stable => ("orbit (shooting), stable", SeriesStyle::Line, 0),
            Stability::Unstable => ("orbit (shooting), unstable", SeriesStyle::DashedLine, 4),
            Stability::Neutral => (
                "orbit (shooting), neutral |μ| = 1",
                SeriesStyle::DashedLine,
                5,
            ),
        };
        let first = !named.contains(&stability);
        named.push(stability);
        chart = chart.with(Series::new(
            if first { label } else { "" },
            points,
            style,
            color,
        ));
    }
    for (k, (label, points)) in predictions.into_iter().enumerate() {
        if !points.is_empty() {
            chart = chart.with(Series::new(label, points, SeriesStyle::DashedLine, 2 + k));
        }
    }
    if !simulations.is_empty() {
        chart = chart.with(Series::new(
            "simulation: limit cycle",
            simulations,
            SeriesStyle::Crosses(7),
            1,
        ));
    }
    if !settled.is_empty() {
        chart = chart.with(Series::new(
            "simulation: settles",
            settled,
            SeriesStyle::Rings(6),
            3,
        ));
    }
    chart.y_range = Some(headroom(&chart));
    chart
}

/// The data's y range with room above it for the legend (upper right).
fn headroom(chart: &Chart) -> (f64, f64) {
    let (lo, hi) = chart
        .series
        .iter()
        .flat_map(|s| s.points.iter().map(|p| p.1))
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let span = if hi > lo { hi - lo } else { lo.abs().max(1.0) };
    (lo - 0.05 * span, hi + 0.45 * span)
}

/// Amplitude (top) and frequency (bottom) against the parameter.
pub fn diagram(
    title: &str,
    parameter_label: &str,
    branch: &Branch,
    simulations: &[SimulationMark],
    predictions: &[Prediction],
) -> Stacked {
    let along =
        |f: &dyn Fn(&mrlc_core::orbit::PeriodicOrbit) -> f64| -> Vec<(f64, f64, Stability)> {
            branch
                .points
                .iter()
                .map(|p| (p.parameter_value, f(&p.orbit), p.orbit.stability))
                .collect()
        };
    let marks = |f: &dyn Fn(&SimulationMark) -> Option<f64>| -> Vec<(f64, f64)> {
        simulations
            .iter()
            .filter_map(|s| f(s).map(|v| (s.parameter_value, v)))
            .collect()
    };
    let settled: Vec<(f64, f64)> = simulations
        .iter()
        .filter(|s| s.settles)
        .map(|s| (s.parameter_value, 0.0))
        .collect();
    let amplitude = panel(
        format!("Limit-cycle amplitude against {title}"),
        parameter_label,
        "amplitude of θ (rad)",
        along(&|o| o.amplitude_rad),
        marks(&|s| s.amplitude_rad),
        settled,
        predictions
            .iter()
            .map(|p| (p.label.as_str(), p.amplitude.clone()))
            .collect(),
    );
    let frequency = panel(
        format!("Limit-cycle frequency against {title}"),
        parameter_label,
        "frequency (Hz)",
        along(&|o| o.frequency_hz),
        marks(&|s| s.frequency_hz),
        Vec::new(),
        predictions
            .iter()
            .map(|p| (p.label.as_str(), p.frequency.clone()))
            .collect(),
    );
    let mut charts = vec![amplitude, frequency];
    super::chart::share_x_range(&mut charts);
    Stacked {
        charts,
        side_by_side: false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stability_runs_share_their_boundary_points() {
        let r = runs(&[
            (0.0, 1.0, true),
            (1.0, 2.0, true),
            (2.0, 3.0, false),
            (3.0, 4.0, true),
        ]);
        assert_eq!(r.len(), 3);
        assert_eq!(r[1], (false, vec![(1.0, 2.0), (2.0, 3.0)]));
        assert_eq!(r[2], (true, vec![(2.0, 3.0), (3.0, 4.0)]));
    }
}
