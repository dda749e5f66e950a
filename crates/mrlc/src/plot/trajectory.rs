//! Figures of one run: time response and phase portrait (the paper's
//! Figs. 10–12).

use super::{Chart, Series, SeriesStyle, Stacked};
use mrlc_core::simulate::Sample;

/// θ and θ̇ against time, stacked.
pub fn time_response(samples: &[Sample], title: &str) -> Stacked {
    let position = samples.iter().map(|s| (s.time_s, s.position_rad)).collect();
    let velocity = samples
        .iter()
        .map(|s| (s.time_s, s.velocity_rad_s))
        .collect();
    Stacked {
        charts: vec![
            Chart::new(
                format!("{title}: angular position"),
                "time t (s)",
                "position θ (rad)",
            )
            .with(Series::new("", position, SeriesStyle::ThinLine, 0)),
            Chart::new(
                format!("{title}: angular velocity"),
                "time t (s)",
                "velocity dθ/dt (rad/s)",
            )
            .with(Series::new("", velocity, SeriesStyle::ThinLine, 1)),
        ],
        side_by_side: false,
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
