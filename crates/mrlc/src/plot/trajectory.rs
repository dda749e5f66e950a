//! Figures of one run: time response and phase portrait (the paper's
//! Figs. 10–12), with a choice of signals.

use super::{Band, Bands, Chart, Series, SeriesStyle, Stacked};
use mrlc_core::simulate::Sample;

/// A signal of a run that a panel can show.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Signal {
    /// θ, rad (with the reference θ_ref overlaid when known).
    Position,
    /// dθ/dt, rad/s.
    Velocity,
    /// The coil current i (and the commanded one of a sampled loop), A.
    Current,
    /// The two clutches' fields H1, H2, A/m.
    Fields,
    /// The two clutches' torques on the link and their sum, N·m.
    Torques,
    /// The tracking error θ_ref − θ of a ramp, sine or table, rad.
    TrackingError,
}

/// What a run adds to its panels: the reference θ_ref (at a time) on the
/// position panel, and the stretches the link stood stuck by friction
/// (start, end in s) shaded there.
#[derive(Clone, Copy, Default)]
pub struct Overlays<'a> {
    pub reference: Option<&'a dyn Fn(f64) -> f64>,
    pub stuck_s: &'a [(f64, f64)],
}

/// θ and θ̇ against time, stacked.
pub fn time_response(samples: &[Sample], title: &str) -> Stacked {
    signals_response(
        samples,
        title,
        &[Signal::Position, Signal::Velocity],
        Overlays::default(),
    )
}

/// One panel per signal against time, every panel over the same time range,
/// the overlays on the position panel.
pub fn signals_response(
    samples: &[Sample],
    title: &str,
    signals: &[Signal],
    overlays: Overlays,
) -> Stacked {
    let mut charts: Vec<Chart> = signals
        .iter()
        .map(|&signal| match signal {
            Signal::Position => position_panel(samples, title, overlays),
            _ => panel(samples, title, signal),
        })
        .collect();
    super::chart::share_x_range(&mut charts);
    Stacked {
        charts,
        side_by_side: false,
    }
}

/// θ against time, with the reference dashed over it and the sticks shaded.
fn position_panel(samples: &[Sample], title: &str, overlays: Overlays) -> Chart {
    let series = |f: &dyn Fn(&Sample) -> f64| -> Vec<(f64, f64)> {
        samples.iter().map(|s| (s.time_s, f(s))).collect()
    };
    let mut chart = Chart::new(
        format!("{title}: angular position"),
        "time t (s)",
        "position θ (rad)",
    )
    .with(Series::new(
        "",
        series(&|s| s.position_rad),
        SeriesStyle::ThinLine,
        0,
    ));
    if let Some(r) = overlays.reference {
        chart = chart.with(Series::new(
            "reference θ_ref",
            series(&|s| r(s.time_s)),
            SeriesStyle::DashedLine,
            1,
        ));
    }
    if !overlays.stuck_s.is_empty() {
        chart = chart.with_bands(Bands {
            label: "stuck (friction)".into(),
            bands: overlays
                .stuck_s
                .iter()
                .map(|&(from, to)| Band { from, to })
                .collect(),
        });
    }
    chart
}

/// One signal's panel (the position's is [`position_panel`]).
fn panel(samples: &[Sample], title: &str, signal: Signal) -> Chart {
    let series = |f: &dyn Fn(&Sample) -> f64| -> Vec<(f64, f64)> {
        samples.iter().map(|s| (s.time_s, f(s))).collect()
    };
    let line = |label: &str, f: &dyn Fn(&Sample) -> f64, color: usize| {
        Series::new(label, series(f), SeriesStyle::ThinLine, color)
    };
    let (name, y_label) = match signal {
        Signal::Position => ("angular position", "position θ (rad)"),
        Signal::Velocity => ("angular velocity", "velocity dθ/dt (rad/s)"),
        Signal::Current => ("coil current", "current i (A)"),
        Signal::Fields => ("magnetic fields", "field H (A/m)"),
        Signal::Torques => ("clutch torques on the link", "torque (N·m)"),
        Signal::TrackingError => ("tracking error", "error θ_ref − θ (rad)"),
    };
    let chart = Chart::new(format!("{title}: {name}"), "time t (s)", y_label);
    match signal {
        Signal::Position => chart.with(line("", &|s| s.position_rad, 0)),
        Signal::TrackingError => {
            chart.with(line("", &|s| s.tracking_error_rad.unwrap_or(f64::NAN), 2))
        }
        Signal::Velocity => chart.with(line("", &|s| s.velocity_rad_s, 1)),
        Signal::Current => {
            let chart = chart.with(line("current i", &|s| s.current_a, 0));
            if samples.iter().any(|s| s.commanded_current_a != s.current_a) {
                chart.with(Series::new(
                    "commanded",
                    series(&|s| s.commanded_current_a),
                    SeriesStyle::DashedLine,
                    3,
                ))
            } else {
                chart
            }
        }
        Signal::Fields => chart
            .with(line("H1 (clutch 1)", &|s| s.field1_a_m, 0))
            .with(line("H2 (clutch 2)", &|s| s.field2_a_m, 1)),
        Signal::Torques => chart
            .with(line("T1 (clutch 1)", &|s| s.torque1_n_m, 0))
            .with(line("T2 (clutch 2)", &|s| s.torque2_n_m, 1))
            .with(line("T1 + T2", &|s| s.torque1_n_m + s.torque2_n_m, 5)),
    }
}

/// θ̇ against θ with the initial state marked by a circle.
pub fn phase_portrait(samples: &[Sample], title: &str) -> Chart {
    let path = samples
        .iter()
        .map(|s| (s.position_rad, s.velocity_rad_s))
        .collect();
    let mut chart = Chart::new(
        format!("{title}: phase portrait"),
        "position θ (rad)",
        "velocity dθ/dt (rad/s)",
    )
    .with(Series::new("trajectory", path, SeriesStyle::ThinLine, 0));
    if let Some(first) = samples.first() {
        chart = chart.with(Series::new(
            "initial state",
            vec![(first.position_rad, first.velocity_rad_s)],
            SeriesStyle::Rings(8),
            1,
        ));
    }
    chart
}
