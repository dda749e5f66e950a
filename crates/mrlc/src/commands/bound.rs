//! `mrlc bound`: the gain bound for no limit cycle by every method
//! (eq. 29 as printed, the exact Routh–Hurwitz boundary with each damping,
//! and bisection with the full model), side by side (model.md §8, E7).

use crate::args::ModelArgs;
use anyhow::Result;
use clap::Args;
use mrlc_core::analysis::{
    cycle_free, kd_min, kp_max, simulated_kd_min, simulated_kp_max, BoundaryOptions, CycleFree,
    Damping, Method, SimulatedBoundary,
};
use mrlc_core::Model;
use serde::Serialize;

/// The paper's reported kd_min at kp = 0.5 (Sec. IV-A, Fig. 12).
const PAPER_KD_MIN: f64 = 0.025;
const PAPER_KD_MIN_KP: f64 = 0.5;
/// Relative difference within which a method "gives" the paper's 0.025.
const E7_TOLERANCE: f64 = 0.05;

#[derive(Debug, Args)]
pub struct BoundArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// kp, A/rad: report kd_min at this kp (default: the preset's kp).
    #[arg(
        long,
        value_name = "A_PER_RAD",
        allow_negative_numbers = true,
        conflicts_with = "kd"
    )]
    pub kp: Option<f64>,
    /// kd, A·s/rad: report kp_max at this kd instead.
    #[arg(long, value_name = "A_S_PER_RAD", allow_negative_numbers = true)]
    pub kd: Option<f64>,
    /// Find the boundary by simulation too (the default).
    #[arg(long, overrides_with = "no_simulated")]
    pub simulated: bool,
    /// Skip the simulated boundary.
    #[arg(long)]
    pub no_simulated: bool,
    /// Bisection tolerance on the gain (A·s/rad for kd, A/rad for kp).
    #[arg(long, default_value_t = 1e-4)]
    pub tolerance: f64,
    /// Length of each probe run, s (doubled for an undetermined run, up to --max-t-end).
    #[arg(long, default_value_t = 200.0, value_name = "S")]
    pub t_end: f64,
    /// Longest probe run, s.
    #[arg(long, default_value_t = 1600.0, value_name = "S")]
    pub max_t_end: f64,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Serialize)]
pub struct Methods {
    /// Eq. 29 as printed, with b_lin = b (the paper's τ_l = J/b).
    pub paper_eq29: f64,
    pub exact_paper_damping: f64,
    pub exact_fluid_damping: f64,
    pub simulated: Option<SimulatedBoundary>,
    /// The stricter of the exact (fluid damping) and the simulated boundary.
    pub cycle_free: CycleFree,
}

#[derive(Debug, Serialize)]
pub struct E7Row {
    pub method: &'static str,
    pub kd_min_a_s_per_rad: Option<f64>,
    pub relative_to_0_025: Option<f64>,
    pub gives_0_025: Option<bool>,
}

#[derive(Debug, Serialize)]
pub struct BoundReport {
    pub preset: String,
    /// The --set values applied to the preset, `key=value`.
    pub settings: Vec<String>,
    /// Which exact boundary `exact_*` is: `continuous_hurwitz` (§8), or
    /// `sampled_discrete` (the sampled loop's eigenvalues, §11).
    pub exact_boundary: &'static str,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kp_a_per_rad: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kd_a_s_per_rad: Option<f64>,
    /// kd_min, A·s/rad (with --kp or by default).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kd_min: Option<Methods>,
    /// kp_max, A/rad (with --kd).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub kp_max: Option<Methods>,
    /// E7, at kp = 0.5 only: which method gives the paper's kd_min = 0.025
    /// (within 5 %).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub e7: Vec<E7Row>,
}

pub fn run(args: &BoundArgs) -> Result<()> {
    let preset = args.model.load()?;
    let options = boundary_options(args);
    let simulate = !args.no_simulated;
    let mut report = BoundReport {
        preset: preset.name.clone(),
        settings: args.model.settings_text(),
        exact_boundary: match preset.sampled_loop()? {
            Some(_) => "sampled_discrete",
            None => "continuous_hurwitz",
        },
        kp_a_per_rad: None,
        kd_a_s_per_rad: None,
        kd_min: None,
        kp_max: None,
        e7: Vec::new(),
    };
    if let Some(kd) = args.kd {
        let model = preset.model()?.with_gains(0.0, kd)?;
        report.kd_a_s_per_rad = Some(kd);
        report.kp_max = Some(kp_max_methods(&model, simulate.then_some(&options))?);
    } else {
        let kp = args.kp.unwrap_or(preset.controller.kp_a_per_rad);
        let model = preset.model()?.with_gains(kp, 0.0)?;
        report.kp_a_per_rad = Some(kp);
        let methods = kd_min_methods(&model, simulate.then_some(&options))?;
        if kp == PAPER_KD_MIN_KP {
            report.e7 = e7_rows(&methods);
        }
        report.kd_min = Some(methods);
    }
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_report(&report);
    }
    Ok(())
}

/// The bisection's tolerance and probe lengths from the flags.
fn boundary_options(args: &BoundArgs) -> BoundaryOptions {
    let mut options = BoundaryOptions::default();
    options.tolerance = args.tolerance;
    options.scenario.end_s = args.t_end;
    options.max_end_s = args.max_t_end;
    options
}

/// kp_max at the model's kd by every method; simulated only with `simulate`.
fn kp_max_methods(model: &Model, simulate: Option<&BoundaryOptions>) -> Result<Methods> {
    let exact = kp_max(model, Method::Exact(Damping::Fluid))?;
    let simulated = simulate
        .map(|options| simulated_kp_max(model, options))
        .transpose()?;
    Ok(Methods {
        paper_eq29: kp_max(model, Method::PaperEq29)?,
        exact_paper_damping: kp_max(model, Method::Exact(Damping::Paper))?,
        exact_fluid_damping: exact,
        cycle_free: cycle_free(exact, simulated.as_ref(), false),
        simulated,
    })
}

/// kd_min at the model's kp by every method; simulated only with `simulate`.
fn kd_min_methods(model: &Model, simulate: Option<&BoundaryOptions>) -> Result<Methods> {
    let exact = kd_min(model, Method::Exact(Damping::Fluid))?;
    let simulated = simulate
        .map(|options| simulated_kd_min(model, options))
        .transpose()?;
    Ok(Methods {
        paper_eq29: kd_min(model, Method::PaperEq29)?,
        exact_paper_damping: kd_min(model, Method::Exact(Damping::Paper))?,
        exact_fluid_damping: exact,
        cycle_free: cycle_free(exact, simulated.as_ref(), true),
        simulated,
    })
}

fn e7_rows(m: &Methods) -> Vec<E7Row> {
    let row = |method, v: Option<f64>| {
        let rel = v.map(|v| v / PAPER_KD_MIN - 1.0);
        E7Row {
            method,
            kd_min_a_s_per_rad: v,
            relative_to_0_025: rel,
            gives_0_025: rel.map(|r| r.abs() <= E7_TOLERANCE),
        }
    };
    vec![
        row("paper_eq29", Some(m.paper_eq29)),
        row("exact_paper_damping", Some(m.exact_paper_damping)),
        row("exact_fluid_damping", Some(m.exact_fluid_damping)),
        row("simulated", m.simulated.as_ref().and_then(|s| s.gain())),
    ]
}

fn print_methods(name: &str, unit: &str, m: &Methods) {
    println!("{name} by method");
    println!(
        "  eq. 29 as printed (b_lin = b)        {:.6} {unit}",
        m.paper_eq29
    );
    println!(
        "  exact, paper damping (b)             {:.6} {unit}",
        m.exact_paper_damping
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
    println!("preset {}", r.preset);
    if r.exact_boundary == "sampled_discrete" {
        println!("sampled loop: the exact boundaries are the discrete closed loop's (spectral radius 1, model.md §11)");
    }
    if let (Some(kp), Some(m)) = (r.kp_a_per_rad, &r.kd_min) {
        println!("no limit cycle for kd ≥ kd_min at kp = {kp} A/rad");
        print_methods("kd_min", "A·s/rad", m);
    }
    if let (Some(kd), Some(m)) = (r.kd_a_s_per_rad, &r.kp_max) {
        println!("no limit cycle for kp ≤ kp_max at kd = {kd} A·s/rad");
        print_methods("kp_max", "A/rad", m);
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
