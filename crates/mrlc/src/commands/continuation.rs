//! `mrlc continue`: follow the periodic orbit in one parameter, write the
//! branch (CSV, JSON) and the bifurcation diagram with brute-force
//! simulation points.

use crate::args::{parse_state, GainArgs, ModelArgs};
use crate::plot::{self, bifurcation};
use crate::table::write_csv;
use anyhow::{bail, Context, Result};
use clap::Args;
use mrlc_core::orbit::{continue_orbit, Branch, BranchPoint, Stability};
use mrlc_core::prediction::{predict, PredictionOptions};
use mrlc_core::preset::Key;
use mrlc_core::request::continuation::default_max_step;
use mrlc_core::request::forms::state_text;
use mrlc_core::request::ContinueRequest;
use mrlc_core::sweep::{evaluate_line, PointClass, PointOptions};
use mrlc_core::{Class, Preset, Scenario};
use serde::Serialize;
use std::path::{Path, PathBuf};

#[derive(Debug, Args)]
pub struct ContinueArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Gains of the base preset (the continued one is overridden along the branch).
    #[command(flatten)]
    pub gains: GainArgs,
    /// Parameter: kp, kd, or any numeric preset key such as magnetic.lambda1_per_s.
    #[arg(long, value_name = "NAME")]
    pub param: String,
    /// Start value (an orbit must exist there; it is found by simulation and shooting).
    #[arg(long, allow_negative_numbers = true)]
    pub from: f64,
    /// End value.
    #[arg(long, allow_negative_numbers = true)]
    pub to: f64,
    /// Folder for branch.csv, branch.json, simulations.csv and bifurcation.{png,svg}.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Parameter values (evenly spaced from --from to --to) checked by brute-force simulation; 0 for none.
    #[arg(long, default_value_t = 8)]
    pub simulations: usize,
    /// Length of each brute-force simulation, s.
    #[arg(long, default_value_t = Scenario::default().end_s, value_name = "S")]
    pub sim_time: f64,
    /// Start θ,θ̇,H1,H2 of each brute-force simulation (the paper's figures: 0.5,0,0,0).
    #[arg(
        long,
        default_value_t = state_text(&Scenario::default().initial_state),
        value_name = "RAD,RAD_S,A_M,A_M",
        allow_hyphen_values = true
    )]
    pub sim_x0: String,
    /// Largest arclength step (the parameter's whole range is 1).
    #[arg(long, default_value_t = default_max_step())]
    pub max_step: f64,
}

/// One brute-force simulation point (a row of `simulations.csv`).
#[derive(Debug, Clone, Serialize)]
pub struct SimulationPoint {
    pub parameter_value: f64,
    pub class: Class,
    pub amplitude_rad: Option<f64>,
    pub period_s: Option<f64>,
    pub frequency_hz: Option<f64>,
}

/// `branch.json`: everything but the per-point data of `branch.csv`.
#[derive(Debug, Serialize)]
struct BranchSummary<'a> {
    preset: &'a str,
    parameter: &'a str,
    from: f64,
    to: f64,
    points: usize,
    end: &'a mrlc_core::orbit::BranchEnd,
    folds: &'a [mrlc_core::orbit::Fold],
    rejected_steps: usize,
    stats: mrlc_core::numerics::ode::Stats,
    simulations: &'a [SimulationPoint],
}

pub fn run(args: &ContinueArgs) -> Result<()> {
    let mut request = ContinueRequest::new(&args.param, args.from, args.to);
    request.kp_a_per_rad = args.gains.kp;
    request.kd_a_s_per_rad = args.gains.kd;
    request.max_step = args.max_step;
    let base = request.preset(&args.model.load()?)?;
    let parameter: Key = request.key().context("--param")?;
    // Refuse an out-of-range value before any work.
    base.with(&parameter, args.from)
        .with_context(|| format!("--param {} --from {}", args.param, args.from))?;
    base.with(&parameter, args.to)
        .with_context(|| format!("--param {} --to {}", args.param, args.to))?;
    if args.from == args.to {
        bail!(
            "--from and --to are equal ({}): nothing to continue",
            args.from
        );
    }
    request
        .validate()
        .context("invalid continuation settings")?;
    let options = request.options();
    let x0 = parse_state("--sim-x0", &args.sim_x0)?;
    let progress = crate::progress::LongRun::start("following the branch");
    let branch =
        continue_orbit(&base, &parameter, args.from, args.to, &options).with_context(|| {
            format!(
                "no periodic orbit to start from at {} = {}",
                parameter.path(),
                args.from
            )
        })?;
    let simulations = brute_force(&base, &parameter, args, x0)?;
    drop(progress);

    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create the output folder {}", args.out.display()))?;
    write_branch_csv(&args.out.join("branch.csv"), &parameter, &branch)?;
    write_simulations_csv(&args.out.join("simulations.csv"), &parameter, &simulations)?;
    let summary = BranchSummary {
        preset: &base.name,
        parameter: parameter.path(),
        from: args.from,
        to: args.to,
        points: branch.points.len(),
        end: &branch.end,
        folds: &branch.folds,
        rejected_steps: branch.rejected_steps,
        stats: branch.stats,
        simulations: &simulations,
    };
    write_json(&args.out.join("branch.json"), &summary)?;
    let figure = bifurcation::diagram(
        &format!("{} ({})", parameter.path(), base.name),
        parameter.column(),
        &branch,
        &bifurcation::simulation_marks(
            simulations
                .iter()
                .map(|s| (s.parameter_value, s.class, s.amplitude_rad, s.frequency_hz)),
        ),
        &[describing_function_prediction(
            &base, &parameter, args.from, args.to,
        )?],
    );
    let written = plot::save(&figure, &args.out, "bifurcation", (1000, 900))?;

    print_summary(&parameter, &branch, &simulations);
    println!(
        "wrote {0}/branch.csv, {0}/branch.json, {0}/simulations.csv",
        args.out.display()
    );
    for path in written {
        println!("wrote {}", path.display());
    }
    branch_outcome(&branch.end)
}

fn write_json(path: &std::path::Path, value: &impl serde::Serialize) -> Result<()> {
    std::fs::write(path, serde_json::to_string_pretty(value)? + "\n")
        .with_context(|| format!("cannot write {}", path.display()))
}

/// The exit status of a continuation: the files are written either way, but
/// a branch that stopped short of `--to` because Newton failed or the point
/// limit was reached is a failure (non-zero exit), so scripts notice.
fn branch_outcome(end: &mrlc_core::orbit::BranchEnd) -> Result<()> {
    use mrlc_core::orbit::BranchEnd::*;
    match end {
        NewtonFailed { .. } | PointLimit => bail!(
            "the branch did not reach --to: {} (the files above hold the part that was followed)",
            describe_end(end)
        ),
        ReachedEnd | ShrankIntoEquilibrium { .. } | TurnedBack { .. } => Ok(()),
    }
}

/// Simulate + classify at evenly spaced parameter values, in grid order.
fn brute_force(
    base: &Preset,
    parameter: &Key,
    args: &ContinueArgs,
    initial_state: [f64; 4],
) -> Result<Vec<SimulationPoint>> {
    let n = args.simulations;
    let values: Vec<f64> = (0..n)
        .map(|k| {
            let f = if n == 1 {
                0.0
            } else {
                k as f64 / (n - 1) as f64
            };
            args.from + f * (args.to - args.from)
        })
        .collect();
    let mut options = PointOptions::default();
    options.scenario = Scenario {
        initial_state,
        end_s: args.sim_time,
        ..Scenario::default()
    };
    options
        .scenario
        .validate()
        .context("invalid brute-force simulation settings")?;
    evaluate_line(base, parameter, &values, &options)
        .into_iter()
        .zip(values)
        .map(|(r, value)| match r.class {
            PointClass::Classified(class) => Ok(SimulationPoint {
                parameter_value: value,
                class,
                amplitude_rad: r.amplitude_rad,
                period_s: r.frequency_hz.map(|f| 1.0 / f),
                frequency_hz: r.frequency_hz,
            }),
            PointClass::Failed => Err(anyhow::anyhow!(
                "the simulation at {} = {value} failed: {}",
                parameter.path(),
                r.reason
            )),
        })
        .collect()
}

/// One row of `branch.csv`.
#[derive(Serialize)]
struct BranchRow {
    parameter_value: f64,
    period_s: f64,
    frequency_hz: f64,
    amplitude_rad: f64,
    position_max_rad: f64,
    position_min_rad: f64,
    velocity_min_rad_s: f64,
    velocity_max_rad_s: f64,
    field1_a_m: f64,
    field2_a_m: f64,
    multiplier1_re: Option<f64>,
    multiplier1_im: Option<f64>,
    multiplier2_re: Option<f64>,
    multiplier2_im: Option<f64>,
    multiplier3_re: Option<f64>,
    multiplier3_im: Option<f64>,
    multiplier4_re: Option<f64>,
    multiplier4_im: Option<f64>,
    max_nontrivial_multiplier_modulus: f64,
    trivial_multiplier_error: f64,
    stable: bool,
    stability: Stability,
    return_residual: f64,
    newton_iterations: usize,
    arclength_step: f64,
}

impl BranchRow {
    fn new(p: &BranchPoint) -> Self {
        let o = &p.orbit;
        let m = |k: usize| o.multipliers.get(k);
        BranchRow {
            parameter_value: p.parameter_value,
            period_s: o.period_s,
            frequency_hz: o.frequency_hz,
            amplitude_rad: o.amplitude_rad,
            position_max_rad: o.position_max_rad,
            position_min_rad: o.position_min_rad,
            velocity_min_rad_s: o.velocity_min_rad_s,
            velocity_max_rad_s: o.velocity_max_rad_s,
            field1_a_m: o.fixed_point.field1_a_m,
            field2_a_m: o.fixed_point.field2_a_m,
            multiplier1_re: m(0).map(|m| m.re),
            multiplier1_im: m(0).map(|m| m.im),
            multiplier2_re: m(1).map(|m| m.re),
            multiplier2_im: m(1).map(|m| m.im),
            multiplier3_re: m(2).map(|m| m.re),
            multiplier3_im: m(2).map(|m| m.im),
            multiplier4_re: m(3).map(|m| m.re),
            multiplier4_im: m(3).map(|m| m.im),
            max_nontrivial_multiplier_modulus: o.max_nontrivial_multiplier_modulus,
            trivial_multiplier_error: o.trivial_multiplier_error,
            stable: o.stable,
            stability: o.stability,
            return_residual: o.return_residual,
            newton_iterations: o.newton.last().map_or(0, |s| s.iteration),
            arclength_step: p.step,
        }
    }
}

fn write_branch_csv(path: &Path, parameter: &Key, branch: &Branch) -> Result<()> {
    let rows: Vec<BranchRow> = branch.points.iter().map(BranchRow::new).collect();
    write_csv(path, &rows, &[("parameter_value", parameter.column())])
}

fn write_simulations_csv(path: &Path, parameter: &Key, points: &[SimulationPoint]) -> Result<()> {
    write_csv(path, points, &[("parameter_value", parameter.column())])
}

fn print_summary(parameter: &Key, branch: &Branch, simulations: &[SimulationPoint]) {
    println!(
        "{} from {} to {}: {} orbits, {} rejected steps, {} integrator steps",
        parameter.path(),
        branch.from,
        branch.to,
        branch.points.len(),
        branch.rejected_steps,
        branch.stats.steps
    );
    println!("end                {}", describe_end(&branch.end));
    for f in &branch.folds {
        println!(
            "fold               at {} = {:.6}: the branch turns back (amplitude {:.4} rad, period {:.4} s); two cycles coexist on one side of it",
            parameter.path(),
            f.parameter_value,
            f.amplitude_rad,
            f.period_s
        );
    }
    println!(
        "{:>14}  {:>12}  {:>12}  {:>13}  {:>10}  stability",
        parameter.column(),
        "period_s",
        "frequency_hz",
        "amplitude_rad",
        "max |μ|"
    );
    for p in &branch.points {
        let o = &p.orbit;
        println!(
            "{:>14.6}  {:>12.6}  {:>12.6}  {:>13.6}  {:>10.3e}  {:?}",
            p.parameter_value,
            o.period_s,
            o.frequency_hz,
            o.amplitude_rad,
            o.max_nontrivial_multiplier_modulus,
            o.stability
        );
    }
    if !simulations.is_empty() {
        println!("brute-force simulations (simulate + classify)");
        for s in simulations {
            println!(
                "{:>14.6}  {:<12}  amplitude {}",
                s.parameter_value,
                s.class,
                s.amplitude_rad
                    .map_or("-".into(), |a| format!("{a:.6} rad"))
            );
        }
    }
}

fn describe_end(end: &mrlc_core::orbit::BranchEnd) -> String {
    use mrlc_core::orbit::BranchEnd::*;
    match end {
        ReachedEnd => "reached the end value".into(),
        ShrankIntoEquilibrium {
            parameter_value,
            amplitude_rad,
        } => format!("the orbit shrank into the equilibrium at {parameter_value:.6} (amplitude {amplitude_rad:.2e} rad)"),
        NewtonFailed {
            parameter_value,
            message,
        } => format!("Newton failed beyond {parameter_value:.6}: {message}"),
        TurnedBack { parameter_value } => {
            format!("the branch turned back past the start value (at {parameter_value:.6})")
        }
        PointLimit => "point limit reached".into(),
    }
}

/// The corrected harmonic-balance prediction (fluid damping, clutch-law
/// roll-off along the cycle; `docs/analysis.md`) along the same parameter
/// range, for the bifurcation diagram. Points without a predicted cycle are
/// left out.
fn describing_function_prediction(
    base: &mrlc_core::Preset,
    parameter: &Key,
    from: f64,
    to: f64,
) -> Result<bifurcation::Prediction> {
    const COUNT: usize = 60;
    let mut amplitude = Vec::new();
    let mut frequency = Vec::new();
    for k in 0..=COUNT {
        let value = from + (to - from) * k as f64 / COUNT as f64;
        let model = base.with(parameter, value)?.model()?;
        let Ok(p) = predict(&model, &PredictionOptions::default()) else {
            continue;
        };
        if let (true, Some(a), Some(f)) = (p.limit_cycle, p.amplitude_rad, p.frequency_hz) {
            amplitude.push((value, a));
            frequency.push((value, f));
        }
    }
    Ok(bifurcation::Prediction {
        label: "describing function (corrected, b + 2℘2)".into(),
        amplitude,
        frequency,
    })
}
