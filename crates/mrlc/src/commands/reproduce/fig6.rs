//! Claim 1 (Fig. 6): the torque–velocity curve of each clutch, with the
//! roll-off near the motor speed.

use super::report::{ClaimReport, Verdict};
use super::Context;
use crate::plot::{Chart, Series, SeriesStyle, Stacked};
use anyhow::Result;
use plotters::prelude::SeriesLabelPosition;
use serde::Serialize;
use std::fmt::Write as _;

/// Fields at which the curves are drawn, A/m: the range the paper preset's
/// limit cycles visit (≈ 0.5–1.2 A of current, c/λ ≈ 4 550 A/m per A).
const FIELDS_A_M: [f64; 3] = [2_000.0, 5_000.0, 10_000.0];

#[derive(Serialize)]
struct Row {
    velocity_rad_s: f64,
    field_a_m: f64,
    torque1_n_m: f64,
    torque2_n_m: f64,
    pair_torque_n_m: f64,
}

pub fn claim(ctx: &Context) -> Result<ClaimReport> {
    let data = compute(ctx);
    let verdict = verdict(&data);
    render(ctx, &data, verdict)
}

/// One field's three curves against the link velocity.
struct Curves {
    field_a_m: f64,
    clutch1: Vec<(f64, f64)>,
    clutch2: Vec<(f64, f64)>,
    pair: Vec<(f64, f64)>,
}

/// One field's roll-off: where it starts and whether it reaches zero.
struct RollOff {
    field_a_m: f64,
    yield_slip: f64,
    at_rest: f64,
    start: f64,
    at_motor: f64,
    /// Falls monotonically to exactly zero at θ̇_m, from a positive torque at rest.
    rolls_off: bool,
}

struct Fig6Data {
    motor: f64,
    rows: Vec<Row>,
    curves: Vec<Curves>,
    roll_offs: Vec<RollOff>,
    /// The pair's torque with no field.
    damping: Vec<(f64, f64)>,
    /// The pair's damping with no field, N·m·s (negative).
    no_field: f64,
}

fn compute(ctx: &Context) -> Fig6Data {
    let actuator = &ctx.model.actuator();
    let motor = actuator.motor_speed_rad_s();
    let count = 801;
    let velocities: Vec<f64> = (0..count)
        .map(|k| -1.4 * motor + 2.8 * motor * k as f64 / (count - 1) as f64)
        .collect();
    let mut rows = Vec::new();
    let mut curves = Vec::new();
    for &h in &FIELDS_A_M {
        let mut c = Curves {
            field_a_m: h,
            clutch1: Vec::new(),
            clutch2: Vec::new(),
            pair: Vec::new(),
        };
        for &v in &velocities {
            let alone1 = actuator.torque(h, 0.0, v);
            let alone2 = actuator.torque(0.0, h, v);
            rows.push(Row {
                velocity_rad_s: v,
                field_a_m: h,
                torque1_n_m: alone1.clutch1_n_m,
                torque2_n_m: alone2.clutch2_n_m,
                pair_torque_n_m: alone1.total_n_m(),
            });
            c.clutch1.push((v, alone1.clutch1_n_m));
            c.clutch2.push((v, alone2.clutch2_n_m));
            c.pair.push((v, alone1.total_n_m()));
        }
        curves.push(c);
    }
    let roll_offs = FIELDS_A_M.iter().map(|&h| roll_off(ctx, h)).collect();
    Fig6Data {
        motor,
        rows,
        curves,
        roll_offs,
        damping: velocities
            .iter()
            .map(|&v| (v, ctx.model.actuator().torque(0.0, 0.0, v).total_n_m()))
            .collect(),
        no_field: -2.0
            * actuator.gear_ratio()
            * actuator.gear_ratio()
            * actuator.clutch().p2_n_m_s(),
    }
}

fn roll_off(ctx: &Context, h: f64) -> RollOff {
    let actuator = &ctx.model.actuator();
    let motor = actuator.motor_speed_rad_s();
    let tau_y = actuator.clutch().fluid().yield_stress.yield_stress_pa(h);
    let yield_slip = actuator.clutch().yield_slip_rad_s(tau_y);
    let at_rest = actuator.torque(h, 0.0, 0.0).clutch1_n_m;
    let at_motor = actuator.torque(h, 0.0, motor).clutch1_n_m;
    // Roll-off: from θ̇_m − θ̇_y to θ̇_m the driving torque falls monotonically to zero.
    let start = motor - yield_slip;
    let falling = (0..=200)
        .map(|j| start + yield_slip * j as f64 / 200.0)
        .map(|v| actuator.torque(h, 0.0, v).clutch1_n_m);
    let monotone = falling.collect::<Vec<_>>().windows(2).all(|w| w[1] <= w[0]);
    RollOff {
        field_a_m: h,
        yield_slip,
        at_rest,
        start,
        at_motor,
        rolls_off: monotone && at_motor == 0.0 && at_rest > 0.0,
    }
}

fn verdict(data: &Fig6Data) -> Verdict {
    if data.roll_offs.iter().all(|r| r.rolls_off) {
        Verdict::Holds
    } else {
        Verdict::DoesNotHold
    }
}

fn render(ctx: &Context, data: &Fig6Data, verdict: Verdict) -> Result<ClaimReport> {
    let figure = figure(ctx, data)?;
    let csv = ctx.csv("fig06_torque_velocity", &data.rows)?;
    let mut findings = String::from(
        "Torque of each clutch against the link velocity, from the full law of eqs. 5–6 (η = 0.28 Pa·s, \
         where the paper's Fig. 6 neglects η), at three fields:\n\n\
         | H (A/m) | θ̇_y (rad/s) | T1 at θ̇_l = 0 (N·m) | roll-off starts at θ̇_l (rad/s) | T1 at θ̇_l = θ̇_m (N·m) |\n|---|---|---|---|---|\n",
    );
    for r in &data.roll_offs {
        let _ = writeln!(
            findings,
            "| {} | {:.4} | {:.4} | {:.4} | {:.1} |",
            r.field_a_m, r.yield_slip, r.at_rest, r.start, r.at_motor
        );
    }
    let _ = write!(
        findings,
        "\nThe driving clutch's torque falls to exactly zero at θ̇_l = θ̇_m (its slip vanishes) after a pre-yield \
         stretch of width θ̇_y, which grows with the field (θ̇_y ∝ τ_y). With no field the pair is a damper of \
         {:.5} N·m·s (−2℘2, E2). Roll-off to zero, monotone over the pre-yield stretch, at every field: **{}**.",
        -data.no_field,
        if verdict == Verdict::Holds { "yes" } else { "no" }
    );
    Ok(ClaimReport {
        number: 1,
        title: "Fig. 6: torque–velocity curve of each clutch, with roll-off near θ̇_m".into(),
        paper: "\"a roll-off phenomenon occurs in the operation of the actuator for |θ̇_ri| < θ̇_y, when the output \
                torque of the actuator decreases in absolute value\" so that \"|θ̇_l| ≤ θ̇_m\" (Sec. II-B, Fig. 6)."
            .into(),
        commands: vec![format!("mrlc reproduce {}   # this section: figures/fig06_torque_velocity.png", ctx.preset_flag)],
        findings,
        figures: vec![figure],
        data: vec![csv],
        errata: vec!["E2 (the fluid's viscous torque, neglected in the paper's figure, is kept here)"],
        verdict,
        summary: "driving torque rolls off to 0 at θ̇_m over a pre-yield stretch θ̇_y(H)".into(),
    })
}

/// Each clutch alone, then the pair, with θ̇_m marked.
fn figure(ctx: &Context, data: &Fig6Data) -> Result<String> {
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
    for (k, c) in data.curves.iter().enumerate() {
        let h = c.field_a_m;
        each = each
            .with(Series::new(
                format!("T1, H1 = {h} A/m"),
                c.clutch1.clone(),
                SeriesStyle::Line,
                k,
            ))
            .with(Series::new(
                format!("T2, H2 = {h} A/m"),
                c.clutch2.clone(),
                SeriesStyle::DashedLine,
                k,
            ));
        pair = pair.with(Series::new(
            format!("H1 = {h} A/m, H2 = 0"),
            c.pair.clone(),
            SeriesStyle::Line,
            k,
        ));
    }
    pair = pair.with(Series::new(
        "no field: −2℘2·θ̇_l",
        data.damping.clone(),
        SeriesStyle::DashedLine,
        5,
    ));
    let motor = data.motor;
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
    ctx.figure(
        &Stacked {
            charts: vec![marker(each), marker(pair)],
            side_by_side: false,
        },
        "fig06_torque_velocity",
        (1000, 1100),
    )
}
