//! `mrlc orbit`: the exact periodic orbit by shooting, its Floquet
//! multipliers and stability.

use crate::args::{parse_state, GainArgs, ModelArgs};
use crate::plot::{Chart, Series, SeriesStyle, Stacked};
use anyhow::{Context, Result};
use clap::Args;
use mrlc_core::orbit::{PeriodicOrbit, Stability};
use mrlc_core::report::orbit::{orbit_waveform, WaveformRow};
use mrlc_core::report::{orbit_report, OrbitReport};
use mrlc_core::request::OrbitRequest;
use mrlc_core::Model;
use std::path::{Path, PathBuf};

#[derive(Debug, Args)]
pub struct OrbitArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub gains: GainArgs,
    /// Relative tolerance of the integrations inside shooting.
    #[arg(long, default_value_t = OrbitRequest::default().rtol)]
    pub rtol: f64,
    /// Start θ,θ̇,H1,H2 (rad, rad/s, A/m, A/m) of the warm-up simulation that gives the first guess (default: 3,0,0,0 for the shooting, from where the roll-off cycle is reached; 0.5,0,0,0, the simulator's, for a link with friction's stick map).
    #[arg(long, value_name = "RAD,RAD_S,A_M,A_M", allow_hyphen_values = true)]
    pub warmup_x0: Option<String>,
    /// Length of the warm-up simulation, s.
    #[arg(long, default_value_t = OrbitRequest::default().warmup_duration_s, value_name = "S")]
    pub warmup_time: f64,
    /// Write the one-period waveform (orbit_waveform.csv, with the fields
    /// also as the clutch torque they hold, N·m) and its figure to DIR.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Print the result as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

/// The waveform's figure: position and velocity, current, and the fields as
/// torque beside the clutch torques, over the same time axis.
pub fn waveform_figure(rows: &[WaveformRow], title: &str) -> Stacked {
    let s = |f: fn(&WaveformRow) -> f64| rows.iter().map(|r| (r.time_s, f(r))).collect::<Vec<_>>();
    let mut charts = vec![
        Chart::new(
            format!("{title}: position and velocity"),
            "time in the period t (s)",
            "θ (rad), dθ/dt (rad/s)",
        )
        .with(Series::new(
            "position θ (rad)",
            s(|r| r.position_rad),
            SeriesStyle::Line,
            0,
        ))
        .with(Series::new(
            "velocity dθ/dt (rad/s)",
            s(|r| r.velocity_rad_s),
            SeriesStyle::DashedLine,
            1,
        )),
        Chart::new(
            format!("{title}: coil current"),
            "time in the period t (s)",
            "current i (A)",
        )
        .with(Series::new("", s(|r| r.current_a), SeriesStyle::Line, 0)),
        Chart::new(
            format!("{title}: torques"),
            "time in the period t (s)",
            "torque (N·m)",
        )
        .with(Series::new(
            "field 1 as torque G·℘1·τ_y(H1)",
            s(|r| r.field1_torque_n_m),
            SeriesStyle::DashedLine,
            0,
        ))
        .with(Series::new(
            "field 2 as torque",
            s(|r| -r.field2_torque_n_m),
            SeriesStyle::DashedLine,
            1,
        ))
        .with(Series::new(
            "clutch 1 torque T1",
            s(|r| r.torque1_n_m),
            SeriesStyle::Line,
            0,
        ))
        .with(Series::new(
            "clutch 2 torque T2",
            s(|r| r.torque2_n_m),
            SeriesStyle::Line,
            1,
        )),
    ];
    crate::plot::chart::share_x_range(&mut charts);
    Stacked {
        charts,
        side_by_side: false,
    }
}

/// Writes orbit_waveform.csv and the figure into `dir`.
pub fn write_waveform(
    dir: &Path,
    model: &Model,
    orbit: &PeriodicOrbit,
    title: &str,
) -> Result<Vec<PathBuf>> {
    let rows = orbit_waveform(model, orbit).context("cannot integrate one period of the orbit")?;
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let csv = dir.join("orbit_waveform.csv");
    crate::table::write_csv(&csv, &rows, &[])?;
    let mut written = vec![csv];
    written.extend(crate::plot::save(
        &waveform_figure(&rows, title),
        dir,
        "orbit_waveform",
        (1000, 1000),
    )?);
    Ok(written)
}

impl OrbitArgs {
    /// The request the flags make.
    pub fn request(&self) -> Result<OrbitRequest> {
        let mut request = OrbitRequest::default();
        request.kp_a_per_rad = self.gains.kp;
        request.kd_a_s_per_rad = self.gains.kd;
        request.rtol = self.rtol;
        if let Some(x0) = &self.warmup_x0 {
            request.warmup_initial_state = parse_state("--warmup-x0", x0)?;
        }
        request.warmup_duration_s = self.warmup_time;
        Ok(request)
    }
}

/// The JSON report.
pub fn run(args: &OrbitArgs) -> Result<()> {
    let base = args.model.load()?;
    let request = args.request()?;
    let preset = request.preset(&base)?;
    let model = preset.model()?;
    request.validate()?;
    if model.plant().load.friction.is_some() && model.clock().sample_period_s().is_none() {
        return run_sticking(args, &preset, &model);
    }
    let options = request.options();
    let report =
        orbit_report(args.model.provenance(&preset), &model, &options).with_context(|| {
            format!(
                "no periodic orbit found for kp = {} A/rad, kd = {} A·s/rad",
                preset.controller.kp_a_per_rad, preset.controller.kd_a_s_per_rad
            )
        })?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_report(&report);
    }
    if let Some(dir) = &args.out {
        let title = format!(
            "orbit at kp = {} A/rad, kd = {} A·s/rad",
            crate::number::short(report.kp_a_per_rad, 4),
            crate::number::short(report.kd_a_s_per_rad, 4)
        );
        let written = write_waveform(dir, &model, &report.orbit, &title)?;
        std::fs::write(
            dir.join("orbit.json"),
            serde_json::to_string_pretty(&report)? + "\n",
        )?;
        if !args.json {
            for path in written {
                println!("wrote {}", path.display());
            }
            println!("wrote {}", dir.join("orbit.json").display());
        }
    }
    Ok(())
}

/// A link with friction: its cycle is the fixed point of the stick map
/// (`orbit::sticking`), not a shooting's.
fn run_sticking(
    args: &OrbitArgs,
    preset: &mrlc_core::Preset,
    model: &mrlc_core::Model,
) -> Result<()> {
    let mut options = mrlc_core::orbit::sticking::StickingOptions {
        rtol: args.rtol,
        warmup_s: args.warmup_time,
        ..Default::default()
    };
    if let Some(x0) = &args.warmup_x0 {
        options.warmup_initial_state = parse_state("--warmup-x0", x0)?;
    }
    let orbit = mrlc_core::orbit::sticking::find_sticking_orbit(model, &options)
        .context("no friction cycle found")?;
    // The shooting report's layout: the provenance and the orbit's keys at
    // the top.
    let mut report = serde_json::to_value(args.model.provenance(preset))?;
    let serde_json::Value::Object(keys) = serde_json::to_value(&orbit)? else {
        unreachable!("an orbit serialises to an object")
    };
    report["kp_a_per_rad"] = model.kp_a_per_rad().into();
    report["kd_a_s_per_rad"] = model.kd_a_s_per_rad().into();
    report["method"] = "stick_map".into();
    report["rtol"] = options.rtol.into();
    for (key, value) in keys {
        report[key] = value;
    }
    let json = serde_json::to_string_pretty(&report)?;
    if args.json {
        println!("{json}");
    } else {
        println!(
            "preset {}  kp = {} A/rad  kd = {} A·s/rad  (stick map, rtol {:.0e})",
            preset.name,
            model.kp_a_per_rad(),
            model.kd_a_s_per_rad(),
            options.rtol
        );
        println!("period             {:.9} s", orbit.period_s);
        println!("amplitude          {:.9} rad", orbit.amplitude_rad);
        println!(
            "sticks             {} per period, at θ = {:.9} and {:.9} rad; stuck {:.1} % of the period",
            orbit.sticks_per_period,
            orbit.upper_stick_rad,
            orbit.lower_stick_rad,
            100.0 * orbit.stuck_fraction
        );
        println!("multipliers of DP");
        for m in &orbit.multipliers {
            println!("  {:+.6e} {:+.6e}j   |μ| = {:.6e}", m.re, m.im, m.modulus());
        }
        println!(
            "stability          {}; residual {:.2e} after {} Newton iterations",
            if orbit.stable { "stable" } else { "unstable" },
            orbit.residual,
            orbit.iterations
        );
    }
    if let Some(dir) = &args.out {
        std::fs::create_dir_all(dir)?;
        std::fs::write(dir.join("orbit.json"), json + "\n")?;
        if !args.json {
            println!("wrote {}", dir.join("orbit.json").display());
        }
    }
    Ok(())
}

fn print_report(r: &OrbitReport) {
    let o = &r.orbit;
    println!(
        "preset {}  kp = {} A/rad  kd = {} A·s/rad  (shooting, rtol {:.0e})",
        r.provenance.preset, r.kp_a_per_rad, r.kd_a_s_per_rad, r.rtol
    );
    println!("period             {:.9} s", o.period_s);
    println!("frequency          {:.9} Hz", o.frequency_hz);
    println!("amplitude          {:.9} rad", o.amplitude_rad);
    println!(
        "position range     [{:.6}, {:.6}] rad",
        o.position_min_rad, o.position_max_rad
    );
    println!(
        "velocity range     [{:.6}, {:.6}] rad/s",
        o.velocity_min_rad_s, o.velocity_max_rad_s
    );
    let p = &o.fixed_point;
    println!(
        "fixed point on Σ   θ = {:.9} rad, θ̇ = 0, H1 = {:.6} A/m, H2 = {:.6} A/m",
        p.position_rad, p.field1_a_m, p.field2_a_m
    );
    for state in &p.controller_state {
        println!("  controller state {} = {:.9}", state.name, state.value);
    }
    println!("Floquet multipliers");
    for m in &o.multipliers {
        println!("  {:+.6e} {:+.6e}j   |μ| = {:.6e}", m.re, m.im, m.modulus());
    }
    println!(
        "stability          {} (largest non-trivial |μ| = {:.3e}; trivial multiplier off 1 by {:.1e})",
        match o.stability {
            Stability::Stable => "stable",
            Stability::Unstable => "unstable",
            Stability::Neutral => "neutral (a multiplier on the unit circle)",
        },
        o.max_nontrivial_multiplier_modulus,
        o.trivial_multiplier_error
    );
    println!("Newton             iteration  residual   θ on Σ (rad)      return time (s)");
    for s in &o.newton {
        println!(
            "                   {:>9}  {:.2e}   {:.12}  {:.12}",
            s.iteration, s.residual, s.position_rad, s.return_time_s
        );
    }
    println!(
        "integrator         {} steps, {} rejected, {} right-hand-side evaluations (warm-up included)",
        o.stats.steps, o.stats.rejected_steps, o.stats.rhs_evaluations
    );
}
