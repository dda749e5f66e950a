//! `mrlc predict`: the linear model, Hurwitz stability and both limit-cycle
//! predictions (corrected, and the paper's eqs. 24–27 as printed); with
//! friction, the stick–slip (hunting) prediction next to them.

use super::analysis_args::AnalysisArgs;
use crate::args::{GainArgs, ModelArgs};
use anyhow::Result;
use clap::Args;
use mrlc_core::linear::LinearModel;
use mrlc_core::prediction::biased::{Bias, SECOND_HARMONIC_LIMIT};
use mrlc_core::prediction::harmonic_balance::{Prediction, Validity};
use mrlc_core::prediction::hunting::{HuntingPrediction, HuntingValidity};
use mrlc_core::prediction::paper_eqs::{PaperPrediction, PaperRoot};
use mrlc_core::report::{prediction_report, PredictionReport};
use mrlc_core::request::PredictRequest;

#[derive(Debug, Args)]
pub struct PredictArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub gains: GainArgs,
    #[command(flatten)]
    pub analysis: AnalysisArgs,
    /// Leave out the paper's eqs. 24–27 as printed and eq. 30 (a designer's
    /// view: the corrected prediction only).
    #[arg(long)]
    pub no_paper: bool,
    /// Print the report as JSON.
    #[arg(long)]
    pub json: bool,
}

pub fn run(args: &PredictArgs) -> Result<()> {
    let mut request = PredictRequest::default();
    request.kp_a_per_rad = args.gains.kp;
    request.kd_a_s_per_rad = args.gains.kd;
    request.damping = args.analysis.damping.into();
    request.roll_off = args.analysis.roll_off.into();
    let preset = request.preset(&args.model.load()?)?;
    let model = preset.model()?;
    let report = prediction_report(args.model.provenance(&preset), &model, &request.options())?;
    if args.json {
        let mut value = serde_json::to_value(&report)?;
        if let (true, Some(map)) = (args.no_paper, value.as_object_mut()) {
            map.remove("paper");
            map.remove("eq30_frequency_hz");
        }
        println!("{}", serde_json::to_string_pretty(&value)?);
    } else {
        print_report(&report, !args.no_paper);
    }
    Ok(())
}

fn opt(v: Option<f64>, digits: usize, unit: &str) -> String {
    v.map_or("-".into(), |v| format!("{v:.digits$} {unit}"))
}

fn print_report(r: &PredictionReport, paper: bool) {
    println!(
        "preset {}  kp = {} A/rad  kd = {} A·s/rad",
        r.provenance.preset, r.kp_a_per_rad, r.kd_a_s_per_rad
    );
    println!("damping {}: {}", r.damping.as_str(), r.damping_meaning);
    println!();
    print_linear(&r.linear, r.hurwitz_stable);
    println!();
    print_corrected(&r.corrected);
    for note in &r.left_out {
        println!("  leaves out {note}");
    }
    if let Some(h) = &r.hunting {
        println!();
        print_hunting(h);
    }
    if paper && r.paper.is_none() {
        println!();
        println!(
            "paper's eqs. 24–27 and eq. 30: the paper's unloaded PD only, not shown for this controller or load"
        );
    }
    if let (true, Some(p)) = (paper, &r.paper) {
        println!();
        print_paper(p);
        println!();
        println!("eq. 30 approximation: f ≈ {:.5} Hz", r.eq30_frequency_hz);
    }
}

fn print_linear(l: &LinearModel, hurwitz_stable: bool) {
    println!("linear model (eqs. 18–19, E1–E2)");
    println!("  k_T    {:.6} N·m/A", l.k_t_n_m_per_a);
    println!("  τ_T    {:.6} s", l.tau_t_s);
    println!("  J      {:.6} kg·m²", l.inertia_kg_m2);
    println!("  b_lin  {:.6e} N·m·s", l.b_lin_n_m_s);
    println!("  k_l    {:.6} rad/(N·m·s)", l.k_l);
    println!("  τ_l    {:.6} s", l.tau_l_s);
    println!(
        "  Hurwitz (B = b_lin): {}",
        if hurwitz_stable { "stable" } else { "unstable" }
    );
}

fn print_corrected(c: &Prediction) {
    match &c.bias {
        None => println!(
            "corrected harmonic balance (§7; roll-off: {})",
            c.roll_off_model.as_str()
        ),
        Some(_) => println!(
            "biased (dual-input) harmonic balance about the loaded rest (§13; roll-off: {})",
            c.roll_off_model.as_str()
        ),
    }
    println!(
        "  limit cycle         {}",
        if c.limit_cycle { "yes" } else { "no" }
    );
    println!(
        "  B* (in phase)       {}",
        opt(c.critical_damping_n_m_s, 6, "N·m·s")
    );
    println!(
        "  B_i (quadrature)    {:.6} N·m·s",
        c.quadrature_damping_n_m_s
    );
    println!("  frequency           {}", opt(c.frequency_hz, 5, "Hz"));
    println!(
        "  velocity amplitude  {}",
        opt(c.velocity_amplitude_rad_s, 4, "rad/s")
    );
    println!("  position amplitude  {}", opt(c.amplitude_rad, 4, "rad"));
    println!(
        "  stable (Loeb)       {}",
        c.stable.map_or("-", |s| if s { "yes" } else { "no" })
    );
    if let Some(ro) = &c.roll_off {
        println!(
            "  roll-off            τ_y = {:.1} Pa, θ̇_y = {:.4} rad/s, δ = {:.4} rad/s",
            ro.yield_stress_pa, ro.yield_slip_rad_s, ro.threshold_rad_s
        );
    }
    if let Some(b) = &c.bias {
        print_bias(b);
    }
    println!("  {}", c.reason);
    if c.limit_cycle {
        let flags: Vec<&str> = c.validity.iter().map(Validity::as_str).collect();
        if flags.is_empty() {
            println!("  within the analysis' assumptions (confident)");
        } else {
            println!(
                "  NOT confident, outside the analysis' assumptions: {}",
                flags.join(", ")
            );
        }
    }
}

fn print_hunting(h: &HuntingPrediction) {
    println!(
        "stick–slip cycle (hunting; F_c = {} N·m, F_s = {} N·m, stick–slide waveform balance)",
        h.coulomb_friction_n_m, h.stiction_n_m
    );
    println!(
        "  hunting             {}",
        if h.hunting { "yes" } else { "no" }
    );
    if let Some(c) = &h.cycle {
        println!("  period              {:.4} s", c.period_s);
        println!("  frequency           {:.5} Hz", c.frequency_hz);
        println!(
            "  amplitude           {:.4} rad (half the distance between the sticks)",
            c.amplitude_rad
        );
        println!(
            "  stuck               {:.1} % of the period",
            100.0 * c.stuck_fraction
        );
        println!("  peak velocity       {:.4} rad/s", c.peak_velocity_rad_s);
        println!("  stability           not given by the balance (mrlc orbit's stick map says)");
    }
    println!("  {}", h.reason);
    let flags: Vec<&str> = h.validity.iter().map(HuntingValidity::as_str).collect();
    match (h.hunting, flags.is_empty()) {
        (true, true) => println!("  within the balance's assumptions"),
        (_, false) => println!(
            "  NOT confident, outside the balance's assumptions: {}",
            flags.join(", ")
        ),
        (false, true) => {}
    }
}

fn print_bias(b: &Bias) {
    println!(
        "  loaded rest         θ_eq = {:.4} rad, i_eq = {:.4} A",
        b.rest_position_rad, b.rest_current_a
    );
    println!(
        "  mean (θ_m, i_m)     {:.4} rad, {:.4} A (solved for {})",
        b.mean_position_rad, b.mean_current_a, b.solved_for
    );
    println!(
        "  position range      {:.4} to {:.4} rad",
        b.position_min_rad, b.position_max_rad
    );
    println!(
        "  current range       {:.4} to {:.4} A ({})",
        b.current_min_a,
        b.current_max_a,
        if b.current_crosses_zero {
            "crosses zero: both clutches powered in turn"
        } else {
            "one sign: one clutch powered"
        }
    );
    println!(
        "  2nd harmonic        |F₂|/(4Jω²X) = {:.4} (flagged above {})",
        b.second_harmonic_ratio, SECOND_HARMONIC_LIMIT
    );
    println!("  left out            {}", b.left_out.join("; "));
}

fn print_paper(paper: &PaperPrediction) {
    println!("paper's eqs. 24–27 as printed (k_l = 1/b_lin by E1)");
    println!("  root of eq. 26         β            f (eq. 24)     Ψ (eq. 27)       eq. 25 residual  p(jω) = 0");
    for root in &paper.roots {
        let name = match root.root {
            PaperRoot::KpTauLOverKd => "β = kp·τ_l/kd",
            PaperRoot::SquareRoot => "square root",
        };
        println!(
            "  {:<22} {:<12.5} {:<14} {:<16} {:<16.1e} {}",
            name,
            root.beta,
            root.frequency_hz
                .map_or("ω² < 0".into(), |f| format!("{f:.5} Hz")),
            format!("{:.4e} N·m·s", root.psi_n_m_s),
            root.quartic_relative_residual,
            if root.satisfies_p_jw {
                "yes"
            } else {
                "NO (E6: not a prediction)"
            }
        );
    }
    println!("  {}", paper.note);
}
