//! Claim 1 (Fig. 6): the torque–velocity curve of each clutch, with the
//! roll-off near the motor speed.

use super::report::ClaimReport;
use super::Output;
use crate::plot::{Chart, Series, SeriesStyle, Stacked};
use anyhow::Result;
use mrlc_core::report::reproduce::fig6::{TorqueRow, TorqueVelocity, FIELDS_A_M};
use mrlc_core::report::reproduce::{Claim, Verdict};
use plotters::prelude::SeriesLabelPosition;
use std::fmt::Write as _;

pub fn render(out: &Output, claim: &Claim<TorqueVelocity>) -> Result<ClaimReport> {
    let data = &claim.findings;
    let figure = figure(out, data)?;
    let csv = out.csv("fig06_torque_velocity", &data.rows)?;
    let mut findings = String::from(
        "Torque of each clutch against the link velocity, from the full law of eqs. 5–6 (η = 0.28 Pa·s, \
         where the paper's Fig. 6 neglects η), at three fields:\n\n\
         | H (A/m) | θ̇_y (rad/s) | T1 at θ̇_l = 0 (N·m) | roll-off starts at θ̇_l (rad/s) | T1 at θ̇_l = θ̇_m (N·m) |\n|---|---|---|---|---|\n",
    );
    for r in &data.roll_offs {
        let _ = writeln!(
            findings,
            "| {} | {:.4} | {:.4} | {:.4} | {:.1} |",
            r.field_a_m,
            r.yield_slip_rad_s,
            r.torque_at_rest_n_m,
            r.roll_off_start_rad_s,
            r.torque_at_motor_speed_n_m
        );
    }
    let _ = write!(
        findings,
        "\nThe driving clutch's torque falls to exactly zero at θ̇_l = θ̇_m (its slip vanishes) after a pre-yield \
         stretch of width θ̇_y, which grows with the field (θ̇_y ∝ τ_y). With no field the pair is a damper of \
         {:.5} N·m·s (−2℘2, E2). Roll-off to zero, monotone over the pre-yield stretch, at every field: **{}**.",
        -data.no_field_damping_n_m_s,
        if claim.verdict == Verdict::Holds { "yes" } else { "no" }
    );
    Ok(ClaimReport {
        commands: vec![format!(
            "mrlc reproduce {}   # this section: figures/fig06_torque_velocity.png",
            out.preset_flag
        )],
        findings,
        figures: vec![figure],
        data: vec![csv],
        summary: "driving torque rolls off to 0 at θ̇_m over a pre-yield stretch θ̇_y(H)".into(),
        ..ClaimReport::of(claim)
    })
}

/// Each clutch alone, then the pair, with θ̇_m marked.
fn figure(out: &Output, data: &TorqueVelocity) -> Result<String> {
    let mut each = Chart::new(
        "Each clutch alone (the other unpowered)",
        "link velocity dθ/dt (rad/s)",
        "torque on the link (N·m)",
    );
    let mut pair = Chart::new(
        "The pair, clutch 1 powered",
        "link velocity dθ/dt (rad/s)",
        "T1 + T2 (N·m)",
    );
    for (k, &h) in FIELDS_A_M.iter().enumerate() {
        let rows = data.rows.iter().filter(|r| r.field_a_m == h);
        let curve = |f: fn(&TorqueRow) -> f64| -> Vec<(f64, f64)> {
            rows.clone().map(|r| (r.velocity_rad_s, f(r))).collect()
        };
        each = each
            .with(Series::new(
                format!("T1, H1 = {h} A/m"),
                curve(|r| r.torque1_n_m),
                SeriesStyle::Line,
                k,
            ))
            .with(Series::new(
                format!("T2, H2 = {h} A/m"),
                curve(|r| r.torque2_n_m),
                SeriesStyle::DashedLine,
                k,
            ));
        pair = pair.with(Series::new(
            format!("H1 = {h} A/m, H2 = 0"),
            curve(|r| r.pair_torque_n_m),
            SeriesStyle::Line,
            k,
        ));
    }
    pair = pair.with(Series::new(
        "no field: −2℘2·θ̇_l",
        data.no_field
            .iter()
            .map(|r| (r.velocity_rad_s, r.torque_n_m))
            .collect(),
        SeriesStyle::DashedLine,
        5,
    ));
    let motor = data.motor_speed_rad_s;
    let peak = data
        .rows
        .iter()
        .map(|r| r.torque1_n_m.abs().max(r.torque2_n_m.abs()))
        .fold(0.0, f64::max);
    let marker = |chart: Chart| {
        chart
            .with(Series::new(
                format!("θ̇_m = {motor} rad/s"),
                vec![(motor, -peak), (motor, peak)],
                SeriesStyle::DashedLine,
                4,
            ))
            .legend_at(SeriesLabelPosition::LowerLeft)
    };
    out.figure(
        &Stacked {
            charts: vec![marker(each), marker(pair)],
            side_by_side: false,
        },
        "fig06_torque_velocity",
        (1000, 1100),
    )
}
