//! `mrlc describe`: describing functions N(A) of the roll-off at given
//! amplitudes, all in units of the roll-off threshold δ — the two closed
//! forms of E4 (N per unit slope) against their numerical projections, and
//! the clutch-law roll-off (N in N·m·s, A also in rad/s). `--out DIR` writes
//! the N(A) curves and the Nyquist/−1/N(A) diagram of the loop as CSV and
//! figures.

use crate::args::{parse_numbers, GainArgs, ModelArgs};
use crate::output::outln;
use anyhow::{bail, Result};
use clap::Args;
use mrlc_core::prediction::describing::{
    describing_function, ContinuousDeadZone, DescribingOptions, SwitchedGain,
};
use mrlc_core::prediction::harmonic_balance::predict;
use mrlc_core::prediction::options::PredictionOptions;
use mrlc_core::prediction::roll_off::{RollOff, RollOffShape};
use mrlc_core::prediction::{nyquist, NyquistDiagram, NyquistOptions};
use mrlc_core::validate::check;
use mrlc_core::Model;
use serde::Serialize;
use std::path::{Path, PathBuf};

#[derive(Debug, Args)]
pub struct DescribeArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub gains: GainArgs,
    /// Amplitudes in units of the roll-off threshold δ (A/δ, each in (0, 1e6]),
    /// for every describing function; the clutch law's are also printed in rad/s.
    #[arg(
        long,
        default_value = "1.2,2,5",
        value_name = "A,A,...",
        allow_hyphen_values = true
    )]
    pub amplitudes: String,
    /// Yield stress of the driving clutch for the clutch roll-off, Pa
    /// (default: the field at peak velocity of the predicted cycle with
    /// fluid damping at the preset's gains).
    #[arg(long, value_name = "PA")]
    pub yield_stress: Option<f64>,
    /// Gauss–Legendre nodes per smooth piece (the value uses twice as many).
    #[arg(long, default_value_t = 12)]
    pub nodes: usize,
    /// Write N(A) curves (describing_functions.csv and figure) and the
    /// loop's Nyquist diagram with the −1/N(A) locus (nyquist.csv,
    /// locus.csv, nyquist.json and figure) to DIR.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Resolution of the figures' PNG, dots per inch (96 = the default size).
    #[arg(long, default_value_t = 96, value_parser = clap::value_parser!(u32).range(48..=600))]
    pub dpi: u32,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
}

/// Largest amplitude accepted (in δ, or rad/s): a million times the
/// threshold, or a million rad/s, is far past any physical swing, N(A) is
/// its large-amplitude asymptote to all printed digits long before, and
/// the numerical projection loses digits beyond (at 1e308 its products
/// overflow and it returns −0 against the closed form's −1).
const AMPLITUDE_MAX: f64 = 1e6;

#[derive(Debug, Serialize)]
pub struct ClosedFormRow {
    /// A/δ.
    pub amplitude_over_threshold: f64,
    /// N/k from the closed form.
    pub closed_form: f64,
    /// N/k by numerical projection.
    pub numerical: f64,
    pub numerical_error_estimate: f64,
}

#[derive(Debug, Serialize)]
pub struct RollOffRow {
    /// A/δ.
    pub amplitude_over_threshold: f64,
    pub amplitude_rad_s: f64,
    pub describing_n_m_s: f64,
    pub error_estimate_n_m_s: f64,
}

#[derive(Debug, Serialize)]
pub struct DescribeReport {
    pub preset: String,
    /// The --set values applied to the preset, `key=value`.
    pub settings: Vec<String>,
    /// E4: ψ = −k(x − δ·sgn x) above δ, the describing function of eqs. 16–17.
    pub continuous_dead_zone: Vec<ClosedFormRow>,
    /// E4: ψ = −k·x above δ, eq. 14 as printed.
    pub switched_gain: Vec<ClosedFormRow>,
    pub clutch_roll_off: Vec<RollOffRow>,
    pub clutch_roll_off_shape: RollOffShape,
    /// Where τ_y came from.
    pub yield_stress_source: String,
}

pub fn run(args: &DescribeArgs) -> Result<()> {
    let preset = args.gains.apply(&args.model.load()?)?;
    let model = preset.model()?;
    let (amplitudes, options) = inputs(args)?;
    let (tau_y, source) = yield_stress(args, &model)?;
    let a = &model.actuator();
    let roll_off = RollOff {
        clutch: *a.clutch(),
        motor_speed_rad_s: a.motor_speed_rad_s(),
        gear_ratio: a.gear_ratio(),
        yield_stress_pa: tau_y,
    };
    let (dz, sg): (Vec<_>, Vec<_>) = amplitudes
        .iter()
        .map(|&x| closed_forms(x, &options))
        .unzip();
    let report = DescribeReport {
        preset: preset.name.clone(),
        settings: args.model.settings_text(),
        continuous_dead_zone: dz,
        switched_gain: sg,
        clutch_roll_off: amplitudes
            .iter()
            .map(|&x| {
                let amp = x * unit_rad_s(&roll_off);
                let n = describing_function(&roll_off, amp, &options);
                RollOffRow {
                    amplitude_over_threshold: x,
                    amplitude_rad_s: amp,
                    describing_n_m_s: n.gain,
                    error_estimate_n_m_s: n.error_estimate,
                }
            })
            .collect(),
        clutch_roll_off_shape: roll_off.shape(),
        yield_stress_source: source,
    };
    if args.json {
        outln!("{}", serde_json::to_string_pretty(&report)?)?;
    } else {
        print_report(&report)?;
    }
    if let Some(dir) = &args.out {
        let mut written = write_curves(dir, &roll_off, &options, args.dpi)?;
        written.extend(write_nyquist(dir, &model, args.dpi)?);
        if !args.json {
            for path in written {
                outln!("wrote {}", path.display())?;
            }
        }
    }
    Ok(())
}

/// The amplitude unit of the clutch law, rad/s: its threshold δ, or θ̇_m/G
/// when the roll-off starts at zero speed (δ = 0).
fn unit_rad_s(roll_off: &RollOff) -> f64 {
    let delta = roll_off.shape().threshold_rad_s;
    if delta > 0.0 {
        delta
    } else {
        roll_off.motor_speed_rad_s / roll_off.gear_ratio
    }
}

/// One row of describing_functions.csv.
#[derive(Debug, Serialize)]
struct CurveRow {
    amplitude_over_threshold: f64,
    amplitude_rad_s: f64,
    continuous_dead_zone_per_slope: f64,
    switched_gain_per_slope: f64,
    clutch_roll_off_n_m_s: f64,
}

/// N(A) from A = δ to 10δ: CSV and a two-panel figure sharing its x range.
fn write_curves(
    dir: &Path,
    roll_off: &RollOff,
    options: &DescribingOptions,
    dpi: u32,
) -> Result<Vec<PathBuf>> {
    use crate::plot::nyquist::{describing_chart, Curve};
    std::fs::create_dir_all(dir)?;
    let rows: Vec<CurveRow> = (0..=300)
        .map(|i| {
            let x = 1.0 + 9.0 * i as f64 / 300.0;
            let (dz, sg) = closed_forms(x, options);
            let amp = x * unit_rad_s(roll_off);
            CurveRow {
                amplitude_over_threshold: x,
                amplitude_rad_s: amp,
                continuous_dead_zone_per_slope: dz.closed_form,
                switched_gain_per_slope: sg.closed_form,
                clutch_roll_off_n_m_s: describing_function(roll_off, amp, options).gain,
            }
        })
        .collect();
    let csv = dir.join("describing_functions.csv");
    crate::table::write_csv(&csv, &rows, &[])?;
    let curve = |label: &str, f: fn(&CurveRow) -> f64| Curve {
        label: label.into(),
        points: rows
            .iter()
            .map(|r| (r.amplitude_over_threshold, f(r)))
            .collect(),
    };
    let mut top = describing_chart(
        vec![
            curve("continuous dead zone (eqs. 16–17)", |r| {
                r.continuous_dead_zone_per_slope
            }),
            curve("switched gain (eq. 14 as printed)", |r| {
                r.switched_gain_per_slope
            }),
        ],
        "N(A) per unit slope",
        "closed forms of E4",
    )
    .legend_at(plotters::prelude::SeriesLabelPosition::UpperRight);
    let mut bottom = describing_chart(
        vec![curve("clutch law", |r| r.clutch_roll_off_n_m_s)],
        "N(A) (N·m·s)",
        &format!(
            "clutch-law roll-off, τ_y = {} Pa",
            crate::number::sig(roll_off.yield_stress_pa, 4)
        ),
    );
    top.x_range = Some((1.0, 10.0));
    bottom.x_range = top.x_range;
    let figure = crate::plot::Stacked {
        charts: vec![top, bottom],
        side_by_side: false,
    };
    let mut written = vec![csv];
    written.extend(crate::plot::save_dpi(
        &figure,
        dir,
        "describing_functions",
        (900, 800),
        dpi,
    )?);
    Ok(written)
}

/// The Nyquist diagram at the model's gains: CSV of both curves, the JSON
/// record and the figure.
fn write_nyquist(dir: &Path, model: &Model, dpi: u32) -> Result<Vec<PathBuf>> {
    let d: NyquistDiagram = nyquist(model, &NyquistOptions::default())?;
    let loop_csv = dir.join("nyquist.csv");
    crate::table::write_csv(&loop_csv, &d.loop_points, &[])?;
    let locus_csv = dir.join("locus.csv");
    crate::table::write_csv(&locus_csv, &d.locus, &[])?;
    let json = dir.join("nyquist.json");
    std::fs::write(&json, serde_json::to_string_pretty(&d)?)?;
    let title = format!(
        "Nyquist and −1/N(A), kp = {} A/rad, kd = {} A·s/rad",
        crate::number::short(d.kp_a_per_rad, 4),
        crate::number::short(d.kd_a_s_per_rad, 4)
    );
    let chart = crate::plot::nyquist::nyquist_chart(&d, &title);
    let mut written = vec![loop_csv, locus_csv, json];
    written.extend(crate::plot::save_dpi(
        &chart,
        dir,
        "nyquist",
        (900, 760),
        dpi,
    )?);
    Ok(written)
}

/// The amplitudes and the quadrature options, checked.
fn inputs(args: &DescribeArgs) -> Result<(Vec<f64>, DescribingOptions)> {
    let amplitudes = parse_numbers("--amplitudes", &args.amplitudes)?;
    for &a in &amplitudes {
        check(
            "--amplitudes",
            a,
            a > 0.0 && a <= AMPLITUDE_MAX,
            format!("> 0 and <= {AMPLITUDE_MAX:e}"),
        )?;
    }
    if args.nodes == 0 || args.nodes > 200 {
        bail!("--nodes = {} is out of range: allowed 1..=200", args.nodes);
    }
    let mut options = DescribingOptions::default();
    options.nodes_per_piece = args.nodes;
    Ok((amplitudes, options))
}

/// τ_y of the driving clutch, given or from the predicted cycle, and where
/// it came from.
fn yield_stress(args: &DescribeArgs, model: &Model) -> Result<(f64, String)> {
    match args.yield_stress {
        Some(t) if t >= 0.0 && t.is_finite() => Ok((t, "given (--yield-stress)".to_string())),
        Some(t) => bail!("--yield-stress = {t} is out of range: allowed >= 0 Pa and finite"),
        None => {
            let (kp, kd) = (model.kp_a_per_rad(), model.kd_a_s_per_rad());
            let p = predict(model, &PredictionOptions::default())?;
            match p.roll_off {
                Some(r) => Ok((
                    r.yield_stress_pa,
                    format!("field at peak velocity of the predicted cycle (fluid damping, kp = {kp}, kd = {kd})"),
                )),
                None if p.bias.is_some() => bail!("about a loaded rest the prediction is the biased balance, which has no single roll-off field to take τ_y from (kp = {kp}, kd = {kd}); give --yield-stress PA"),
                None => bail!("no limit cycle is predicted at kp = {kp}, kd = {kd}; give --yield-stress PA"),
            }
        }
    }
}

/// Both closed forms of E4 at A/δ = x, per unit slope, against their
/// numerical projections.
fn closed_forms(x: f64, options: &DescribingOptions) -> (ClosedFormRow, ClosedFormRow) {
    let dz = ContinuousDeadZone {
        threshold: 1.0,
        slope: 1.0,
    };
    let sg = SwitchedGain {
        threshold: 1.0,
        slope: 1.0,
    };
    let n1 = describing_function(&dz, x, options);
    let n2 = describing_function(&sg, x, options);
    (
        ClosedFormRow {
            amplitude_over_threshold: x,
            closed_form: dz.closed_form(x),
            numerical: n1.gain,
            numerical_error_estimate: n1.error_estimate,
        },
        ClosedFormRow {
            amplitude_over_threshold: x,
            closed_form: sg.closed_form(x),
            numerical: n2.gain,
            numerical_error_estimate: n2.error_estimate,
        },
    )
}

fn print_report(r: &DescribeReport) -> Result<()> {
    outln!("preset {}", r.preset)?;
    outln!("closed forms of E4, N/k against A/δ (closed form | numerical, error)")?;
    outln!(
        "  A/δ        continuous dead zone (eqs. 16–17)          switched gain (eq. 14 as printed)"
    )?;
    for (d, s) in r.continuous_dead_zone.iter().zip(&r.switched_gain) {
        outln!(
            "  {:<10} {:<+12.8} | {:<+12.8} ±{:<8.1e}   {:<+12.8} | {:<+12.8} ±{:.1e}",
            d.amplitude_over_threshold,
            d.closed_form,
            d.numerical,
            d.numerical_error_estimate,
            s.closed_form,
            s.numerical,
            s.numerical_error_estimate
        )?;
    }
    let s = &r.clutch_roll_off_shape;
    outln!()?;
    outln!(
        "clutch-law roll-off: τ_y = {:.1} Pa ({}), θ̇_y = {:.4} rad/s, δ = {:.4} rad/s",
        s.yield_stress_pa,
        r.yield_stress_source,
        s.yield_slip_rad_s,
        s.threshold_rad_s
    )?;
    outln!("  A/δ        A (rad/s)    N(A) (N·m·s)     error (N·m·s)")?;
    for row in &r.clutch_roll_off {
        outln!(
            "  {:<10} {:<12.6} {:<+16.8e} {:.1e}",
            row.amplitude_over_threshold,
            row.amplitude_rad_s,
            row.describing_n_m_s,
            row.error_estimate_n_m_s
        )?;
    }
    Ok(())
}
