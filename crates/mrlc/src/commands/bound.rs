//! `mrlc bound`: the gain bound for no limit cycle by every method
//! (eq. 29 as printed, the exact Routh–Hurwitz boundary with each damping,
//! and bisection with the full model), side by side (model.md §8, E7); with
//! both gains the margins of that operating point; `--solve KEY` the
//! boundary value of any key; `--range KEY=LO:HI` the worst case over a box
//! (docs/analysis.md).

use super::analysis_args::DampingArg;
use crate::args::ModelArgs;
use anyhow::Result;
use clap::Args;
use mrlc_core::boundary::robust::UncertainRange;
use mrlc_core::boundary::SimulatedBoundary;
use mrlc_core::preset::Key;
use mrlc_core::report::{bound_report, BoundReport, Methods};
use mrlc_core::request::{BoundRequest, RangeSpec};

#[derive(Debug, Args)]
pub struct BoundArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// kp, A/rad: report kd_min at this kp (default: the preset's kp); with
    /// --kd too, the margins of the operating point (kp, kd).
    #[arg(long, value_name = "A_PER_RAD", allow_negative_numbers = true)]
    pub kp: Option<f64>,
    /// kd, A·s/rad: report kp_max at this kd instead; with --kp, the margins.
    #[arg(long, value_name = "A_S_PER_RAD", allow_negative_numbers = true)]
    pub kd: Option<f64>,
    /// Find the boundary by simulation too (the default for one gain; with
    /// both gains only when asked, as it takes seconds).
    #[arg(long, overrides_with = "no_simulated")]
    pub simulated: bool,
    /// Skip the simulated boundary.
    #[arg(long)]
    pub no_simulated: bool,
    /// Bisection tolerance on the gain (A·s/rad for kd, A/rad for kp).
    #[arg(long, default_value_t = BoundRequest::default().tolerance)]
    pub tolerance: f64,
    /// Length of each probe run, s (doubled for an undetermined run, up to --max-t-end).
    #[arg(long, default_value_t = BoundRequest::default().t_end_s, value_name = "S")]
    pub t_end: f64,
    /// Longest probe run, s.
    #[arg(long, default_value_t = BoundRequest::default().max_t_end_s, value_name = "S")]
    pub max_t_end: f64,
    /// Linear damping of the margins, the solved value and the robust bounds.
    #[arg(long, value_enum, default_value_t = BoundRequest::default().damping.into())]
    pub damping: DampingArg,
    /// Solve for the boundary value of this key at the gains (any numeric
    /// key of `mrlc preset keys`, e.g. magnetic.time_constant_s), with the
    /// side that is free of cycles, confirmed by simulating either side.
    #[arg(long, value_name = "KEY", value_parser = parse_key)]
    pub solve: Option<Key>,
    /// Skip the simulations that confirm a solved value.
    #[arg(long)]
    pub no_confirm: bool,
    /// An uncertain value KEY=LO:HI (repeatable, up to 4): report the worst
    /// case of kd_min, kp_max, the margins (and the solved value) over the box.
    #[arg(long = "range", value_name = "KEY=LO:HI", value_parser = parse_range)]
    pub ranges: Vec<UncertainRange>,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
}

fn parse_key(text: &str) -> Result<Key, mrlc_core::PresetError> {
    text.parse()
}

fn parse_range(text: &str) -> Result<UncertainRange, mrlc_core::boundary::RobustError> {
    text.parse()
}

pub fn run(args: &BoundArgs) -> Result<()> {
    let preset = args.model.load()?;
    let request = request(args);
    let progress = crate::progress::LongRun::start("bounding");
    let report = bound_report(args.model.provenance(&preset), &preset, &request)?;
    drop(progress);
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_report(&report);
    }
    Ok(())
}

/// The request the flags make: `--simulated`/`--no-simulated` override the
/// request's rule (simulated for one gain, not for both).
fn request(args: &BoundArgs) -> BoundRequest {
    let mut request = BoundRequest::default();
    request.kp_a_per_rad = args.kp;
    request.kd_a_s_per_rad = args.kd;
    request.simulated = if args.no_simulated {
        Some(false)
    } else {
        args.simulated.then_some(true)
    };
    request.tolerance = args.tolerance;
    request.t_end_s = args.t_end;
    request.max_t_end_s = args.max_t_end;
    request.damping = args.damping.into();
    request.solve = args.solve.as_ref().map(|k| k.name().to_string());
    request.confirm = !args.no_confirm;
    request.ranges = args.ranges.iter().map(RangeSpec::from).collect();
    request
}

fn print_methods(name: &str, unit: &str, m: &Methods) {
    println!("{name} by method");
    let value = |v: Option<f64>, none: &str| match v {
        Some(v) => format!("{v:.6} {unit}"),
        None => none.to_string(),
    };
    println!(
        "  eq. 29 as printed (b_lin = b)        {}",
        value(m.paper_eq29, "(the paper's PD only)")
    );
    println!(
        "  exact, paper damping (b)             {}",
        value(m.exact_paper_damping, "(no stable gain)")
    );
    println!(
        "  exact, fluid damping (b+2℘2)         {:.6} {unit}",
        m.exact_fluid_damping
    );
    match &m.simulated {
        None => println!("  simulated                            (skipped)"),
        Some(s) => print_simulated(unit, s),
    }
    println!(
        "  cycle-free bound                     {:.6} {unit}  [{}]",
        m.cycle_free.value, m.cycle_free.note
    );
}

/// The simulated boundary: the gain, the bracket and the probes.
fn print_simulated(unit: &str, s: &SimulatedBoundary) {
    let status = s.outcome.status().as_str();
    let (oscillating, settled) = s.outcome.sides();
    match (s.gain(), oscillating, settled) {
        (Some(g), Some(o), Some(st)) => println!(
            "  simulated (full model, bisection)    {g:.6} {unit}  [{status}: oscillates at {o:.6}, settles at {st:.6}; tolerance {:.1e}]",
            s.tolerance
        ),
        (Some(g), _, _) => println!("  simulated (full model, bisection)    {g:.6} {unit}  [{status}]"),
        _ => println!("  simulated (full model, bisection)    undetermined  [{status}]"),
    }
    let undetermined = s
        .probes
        .iter()
        .filter(|p| p.class == mrlc_core::Class::Undetermined)
        .map(|p| format!("{:.6}", p.gain))
        .collect::<Vec<_>>();
    if !undetermined.is_empty() {
        println!("    undetermined probes at {}", undetermined.join(", "));
    }
    println!("    {} simulations run", s.simulations);
}

fn print_report(r: &BoundReport) {
    println!("preset {}", r.provenance.preset);
    if r.exact_boundary == "sampled_discrete" {
        println!("sampled loop: the exact boundaries are the discrete closed loop's (spectral radius 1, model.md §11)");
    }
    if let Some(rest) = &r.linearised_about {
        super::bound_print::linearised_about(rest);
    }
    if let (Some(kp), Some(m)) = (r.kp_a_per_rad, &r.kd_min) {
        println!("no limit cycle for kd ≥ kd_min at kp = {kp} A/rad");
        print_methods("kd_min", "A·s/rad", m);
    }
    if let (Some(kd), Some(m)) = (r.kd_a_s_per_rad, &r.kp_max) {
        println!("no limit cycle for kp ≤ kp_max at kd = {kd} A·s/rad");
        print_methods("kp_max", "A/rad", m);
    }
    if let Some(op) = &r.operating_point {
        super::bound_print::operating_point(op);
    }
    if let Some(s) = &r.solved {
        super::bound_print::solved(s);
    }
    if let Some(b) = &r.robust {
        super::bound_print::robust(b);
    }
    for left_out in &r.left_out {
        println!("left out: {left_out}");
    }
    if !r.e7.is_empty() {
        println!();
        println!("E7: the paper reports kd_min = 0.025 A·s/rad at kp = 0.5 (within ±5 % counts as giving it)");
        for row in &r.e7 {
            match (
                row.kd_min_a_s_per_rad,
                row.relative_to_0_025,
                row.gives_0_025,
            ) {
                (Some(v), Some(rel), Some(ok)) => println!(
                    "  {:<22} {v:.6}  {:+6.1} %  {}",
                    row.method,
                    100.0 * rel,
                    if ok {
                        "gives 0.025"
                    } else {
                        "does NOT give 0.025"
                    }
                ),
                _ => println!("  {:<22} -", row.method),
            }
        }
    }
}
