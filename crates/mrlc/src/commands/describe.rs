//! `mrlc describe`: describing functions N(A) of the roll-off at given
//! amplitudes — the two closed forms of E4 (amplitude in units of δ, N per
//! unit slope) against their numerical projections, and the clutch-law
//! roll-off (amplitude in rad/s, N in N·m·s).

use crate::args::{parse_numbers, GainArgs, ModelArgs};
use crate::output::outln;
use anyhow::{bail, Result};
use clap::Args;
use mrlc_core::analysis::describing::{
    describing_function, ContinuousDeadZone, DescribingOptions, SwitchedGain,
};
use mrlc_core::analysis::harmonic_balance::{predict, PredictionOptions};
use mrlc_core::analysis::roll_off::{RollOff, RollOffShape};
use mrlc_core::validate::check;
use mrlc_core::Model;
use serde::Serialize;

#[derive(Debug, Args)]
pub struct DescribeArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub gains: GainArgs,
    /// Amplitudes, each in (0, 1e6]: A/δ for the closed forms, rad/s for the clutch roll-off.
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
            .map(|&amp| {
                let n = describing_function(&roll_off, amp, &options);
                RollOffRow {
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
    Ok(())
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
    outln!("  A (rad/s)  N(A) (N·m·s)     error (N·m·s)")?;
    for row in &r.clutch_roll_off {
        outln!(
            "  {:<10} {:<+16.8e} {:.1e}",
            row.amplitude_rad_s,
            row.describing_n_m_s,
            row.error_estimate_n_m_s
        )?;
    }
    Ok(())
}
