//! Claim 6 (eqs. 28–29): gains that satisfy the paper's conditions show no
//! limit cycle.

use super::claim::{Claim, Statement, Verdict};
use super::context::Context;
use super::responses::RUN_S;
use crate::classify::Class;
use crate::linear::conditions;
use crate::report::error::ReportError;
use rayon::prelude::*;
use serde::Serialize;

/// The proportional gains checked, A/rad.
pub const KP_A_PER_RAD: [f64; 7] = [0.2, 0.35, 0.5, 0.75, 1.0, 1.5, 2.0];
/// kd as multiples of eq. 29's minimum: on its boundary and above it.
pub const KD_FACTORS: [f64; 2] = [1.0, 1.5];
/// The kp at which eq. 29's conservatism is stated, A/rad.
const REFERENCE_KP: f64 = 0.5;

const STATEMENT: Statement = Statement {
    number: 6,
    title: "Eqs. 28–29: gains that satisfy them show no limit cycle",
    paper:
        "\"no limit cycle can be occurred for any kd satisfying (28) … no limit cycle presents if \
            kp ≤ kd(τ_l + τ_T)/(τ_l τ_T)\" (eq. 29, Sec. III-C).",
    errata: &["E5 (β ≥ 1, so eq. 29 is eq. 28's strictest case)", "E7"],
};

/// One gain pair satisfying eq. 29, simulated (a row of `eq29_gains.csv`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConditionRow {
    /// kp, A/rad.
    pub kp_a_per_rad: f64,
    /// kd, A·s/rad: a multiple of eq. 29's kd_min.
    pub kd_a_s_per_rad: f64,
    /// Eq. 29's kd_min (b_lin = b), A·s/rad.
    pub eq29_kd_min_a_s_per_rad: f64,
    /// The exact kd_min with the fluid's damping, A·s/rad.
    pub exact_fluid_kd_min_a_s_per_rad: f64,
    /// The run's class (300 s).
    pub class: String,
    /// The run's growth per period.
    pub growth_per_period: Option<f64>,
}

/// The gain pairs and how conservative eq. 29 is.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Conditions {
    /// Every kp × factor pair.
    pub rows: Vec<ConditionRow>,
    /// Every pair converges (the claim).
    pub all_converge: bool,
    /// Pairs that converge.
    pub converged: usize,
    /// The row the conservatism is stated at (kp = 0.5, on eq. 29's boundary).
    pub reference_kp_a_per_rad: f64,
    /// Eq. 29's kd_min there, A·s/rad.
    pub reference_eq29_kd_min_a_s_per_rad: f64,
    /// Eq. 29's kd_min over the exact one there.
    pub conservatism: f64,
}

/// Holds when every pair that satisfies eq. 29 converges.
pub fn claim(ctx: &Context) -> Result<Claim<Conditions>, ReportError> {
    let points: Vec<(f64, f64)> = KP_A_PER_RAD
        .iter()
        .flat_map(|&kp| KD_FACTORS.iter().map(move |&f| (kp, f)))
        .collect();
    let rows: Vec<ConditionRow> = points
        .par_iter()
        .map(|&(kp, factor)| {
            let eq29 = conditions::eq29_kd_min(&ctx.paper, kp);
            let kd = eq29 * factor;
            let class = ctx.simulate(kp, kd, RUN_S, None)?.classification;
            Ok(ConditionRow {
                kp_a_per_rad: kp,
                kd_a_s_per_rad: kd,
                eq29_kd_min_a_s_per_rad: eq29,
                exact_fluid_kd_min_a_s_per_rad: conditions::hurwitz_kd_min(&ctx.fluid, kp),
                class: class.class.to_string(),
                growth_per_period: class.growth_per_period,
            })
        })
        .collect::<Result<_, ReportError>>()?;
    let converged = rows
        .iter()
        .filter(|r| r.class == Class::Converged.as_str())
        .count();
    // How conservative eq. 29 is, where the exact boundary needs some kd.
    let reference = rows
        .iter()
        .find(|r| r.kp_a_per_rad == REFERENCE_KP)
        .unwrap_or(&rows[0]);
    let findings = Conditions {
        all_converge: converged == rows.len(),
        converged,
        reference_kp_a_per_rad: reference.kp_a_per_rad,
        reference_eq29_kd_min_a_s_per_rad: reference.eq29_kd_min_a_s_per_rad,
        conservatism: reference.eq29_kd_min_a_s_per_rad / reference.exact_fluid_kd_min_a_s_per_rad,
        rows,
    };
    Ok(STATEMENT.judged(Verdict::of(findings.all_converge), findings))
}
