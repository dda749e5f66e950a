//! Claim 8 (conclusion): a faster magnetic circuit (smaller τ_T) widens the
//! stable gain region.

use super::claim::{Claim, Statement, Verdict};
use super::context::Context;
use crate::linear::{conditions, Damping, LinearModel};
use crate::preset::{Key, Preset, Tied};
use crate::report::error::ReportError;
use rayon::prelude::*;
use serde::Serialize;

/// Magnetic time constants, s (the paper's Table I has 1/7.69 = 0.130 s).
pub const TAU_T_S: [f64; 8] = [0.01, 0.02, 0.04, 0.07, 0.1, 0.13, 0.2, 0.3];
/// The proportional gain, A/rad.
pub const KP: f64 = 0.5;
/// Bisection bracket on kd, A·s/rad: wide, not taken from the theory.
pub const BRACKET: (f64, f64) = (0.0, 0.2);
/// Points of the formulas' curves over τ_T 0.005–0.305 s.
const DENSE_POINTS: usize = 121;

const STATEMENT: Statement = Statement {
    number: 8,
    title: "Conclusion: a faster magnetic circuit widens the stable gain region",
    paper: "\"it is required to minimize τ_T … high bandwidth magnetic circuit is essential if the goal is to avoid \
            the occurrence of limit cycles\" (Sec. III-C, V).",
    errata: &["E2", "E7"],
};

/// kd_min at one τ_T by every method (a row of `kd_min_vs_tau_t.csv`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BandwidthRow {
    /// τ_T, s.
    pub tau_t_s: f64,
    /// λ = 1/τ_T, 1/s.
    pub lambda_per_s: f64,
    /// Bisection with the full model, A·s/rad (absent: undecided).
    pub simulated_kd_min_a_s_per_rad: Option<f64>,
    /// Runs of the bisection.
    pub simulations: usize,
    /// The exact boundary with b_lin = b + 2℘2, A·s/rad.
    pub exact_fluid_kd_min_a_s_per_rad: f64,
    /// The exact boundary with b_lin = b, A·s/rad.
    pub exact_paper_kd_min_a_s_per_rad: f64,
    /// Eq. 29 as printed, A·s/rad.
    pub eq29_kd_min_a_s_per_rad: f64,
}

/// The formulas at one τ_T.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BandwidthFormulas {
    /// τ_T, s.
    pub tau_t_s: f64,
    /// The exact kd_min with b_lin = b + 2℘2, A·s/rad.
    pub exact_fluid_kd_min_a_s_per_rad: f64,
    /// The exact kd_min with b_lin = b, A·s/rad.
    pub exact_paper_kd_min_a_s_per_rad: f64,
    /// Eq. 29 as printed, A·s/rad.
    pub eq29_kd_min_a_s_per_rad: f64,
}

/// kd_min at kp = 0.5 against τ_T.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Bandwidth {
    /// kp, A/rad.
    pub kp_a_per_rad: f64,
    /// The bisection's bracket, A·s/rad.
    pub bracket_a_s_per_rad: (f64, f64),
    /// The table's points ([`TAU_T_S`]), each with its simulated boundary.
    pub rows: Vec<BandwidthRow>,
    /// The formulas on a fine grid of τ_T.
    pub dense: Vec<BandwidthFormulas>,
    /// Runs of the full model in all.
    pub simulations: usize,
    /// The simulated kd_min does not fall as τ_T grows, and grows over the
    /// range (the claim).
    pub increasing: bool,
    /// The largest τ_T of the table at which kp = 0.5 needs no kd, s.
    pub no_kd_needed_up_to_tau_t_s: Option<f64>,
}

/// The preset with τ_T = 1/λ for both circuits, c scaled with λ so that the
/// torque per ampere k_T stays the same (a faster circuit, not a weaker one):
/// the tied key `magnetic.time_constant_s`.
fn with_tau(ctx: &Context, tau_t_s: f64) -> Result<Preset, ReportError> {
    Ok(ctx.preset.with(&Key::Tied(Tied::TimeConstantS), tau_t_s)?)
}

/// Judged on the simulated boundary (the full model): holds when it does
/// not fall as τ_T grows and grows over the range.
pub fn claim(ctx: &Context) -> Result<Claim<Bandwidth>, ReportError> {
    let rows: Vec<BandwidthRow> = TAU_T_S
        .par_iter()
        .map(|&tau| row(ctx, tau))
        .collect::<Result<_, ReportError>>()?;
    let last = (DENSE_POINTS - 1) as f64;
    let dense = (0..DENSE_POINTS)
        .map(|k| formulas(ctx, 0.005 + 0.3 * k as f64 / last))
        .collect::<Result<_, ReportError>>()?;
    let simulated: Vec<f64> = rows
        .iter()
        .filter_map(|r| r.simulated_kd_min_a_s_per_rad)
        .collect();
    let increasing = simulated.len() == rows.len()
        && simulated.windows(2).all(|w| w[1] >= w[0])
        && simulated[simulated.len() - 1] > simulated[0];
    let findings = Bandwidth {
        kp_a_per_rad: KP,
        bracket_a_s_per_rad: BRACKET,
        simulations: rows.iter().map(|r| r.simulations).sum(),
        increasing,
        no_kd_needed_up_to_tau_t_s: rows
            .iter()
            .filter(|r| r.simulated_kd_min_a_s_per_rad == Some(0.0))
            .map(|r| r.tau_t_s)
            .reduce(f64::max),
        rows,
        dense,
    };
    Ok(STATEMENT.judged(Verdict::of(increasing), findings))
}

fn row(ctx: &Context, tau: f64) -> Result<BandwidthRow, ReportError> {
    let preset = with_tau(ctx, tau)?;
    let model = preset.model()?;
    let fluid = LinearModel::new(&model, Damping::Fluid)?;
    let paper = LinearModel::new(&model, Damping::Paper)?;
    let simulated = ctx.simulated_kd_min(&preset, KP, BRACKET)?;
    Ok(BandwidthRow {
        tau_t_s: tau,
        lambda_per_s: 1.0 / tau,
        simulated_kd_min_a_s_per_rad: simulated.kd_min_a_s_per_rad,
        simulations: simulated.simulations,
        exact_fluid_kd_min_a_s_per_rad: conditions::hurwitz_kd_min(&fluid, KP),
        exact_paper_kd_min_a_s_per_rad: conditions::hurwitz_kd_min(&paper, KP),
        eq29_kd_min_a_s_per_rad: conditions::eq29_kd_min(&paper, KP),
    })
}

fn formulas(ctx: &Context, tau: f64) -> Result<BandwidthFormulas, ReportError> {
    let model = with_tau(ctx, tau)?.model()?;
    let fluid = LinearModel::new(&model, Damping::Fluid)?;
    let paper = LinearModel::new(&model, Damping::Paper)?;
    Ok(BandwidthFormulas {
        tau_t_s: tau,
        exact_fluid_kd_min_a_s_per_rad: conditions::hurwitz_kd_min(&fluid, KP),
        exact_paper_kd_min_a_s_per_rad: conditions::hurwitz_kd_min(&paper, KP),
        eq29_kd_min_a_s_per_rad: conditions::eq29_kd_min(&paper, KP),
    })
}
