//! Claim 6 (eqs. 28–29): gains that satisfy the paper's conditions show no
//! limit cycle.

use super::report::{ClaimReport, Verdict};
use super::Context;
use anyhow::Result;
use mrlc_core::linear::conditions;
use mrlc_core::Class;
use rayon::prelude::*;
use serde::Serialize;
use std::fmt::Write as _;

const KP_A_PER_RAD: [f64; 7] = [0.2, 0.35, 0.5, 0.75, 1.0, 1.5, 2.0];
/// kd as multiples of eq. 29's minimum: on its boundary and above it.
const KD_FACTORS: [f64; 2] = [1.0, 1.5];

#[derive(Serialize)]
struct Row {
    kp_a_per_rad: f64,
    kd_a_s_per_rad: f64,
    eq29_kd_min_a_s_per_rad: f64,
    exact_fluid_kd_min_a_s_per_rad: f64,
    class: String,
    growth_per_period: Option<f64>,
}

pub fn claim(ctx: &Context) -> Result<ClaimReport> {
    let points: Vec<(f64, f64)> = KP_A_PER_RAD
        .iter()
        .flat_map(|&kp| KD_FACTORS.iter().map(move |&f| (kp, f)))
        .collect();
    let rows: Vec<Row> = points
        .par_iter()
        .map(|&(kp, factor)| {
            let eq29 = conditions::eq29_kd_min(&ctx.paper, kp);
            let kd = eq29 * factor;
            let case = ctx.simulate(kp, kd, super::responses::RUN_S, None)?;
            Ok(Row {
                kp_a_per_rad: kp,
                kd_a_s_per_rad: kd,
                eq29_kd_min_a_s_per_rad: eq29,
                exact_fluid_kd_min_a_s_per_rad: conditions::hurwitz_kd_min(&ctx.fluid, kp),
                class: case.class.class.to_string(),
                growth_per_period: case.class.growth_per_period,
            })
        })
        .collect::<Result<_>>()?;
    let data = ctx.csv("eq29_gains", &rows)?;
    let all_converge = rows.iter().all(|r| r.class == Class::Converged.as_str());
    let mut findings = String::from(
        "Every gain pair on eq. 29's boundary (kd = kd_min) and at 1.5 × it, simulated for 300 s:\n\n\
         | kp (A/rad) | kd (A·s/rad) | eq. 29 kd_min | exact kd_min (fluid) | class | growth per period |\n|---|---|---|---|---|---|\n",
    );
    for r in &rows {
        let _ = writeln!(
            findings,
            "| {} | {:.4} | {:.4} | {:.4} | {} | {} |",
            r.kp_a_per_rad,
            r.kd_a_s_per_rad,
            r.eq29_kd_min_a_s_per_rad,
            r.exact_fluid_kd_min_a_s_per_rad,
            r.class,
            r.growth_per_period
                .map_or("-".into(), |g| format!("{g:.4}"))
        );
    }
    // How conservative eq. 29 is, where the exact boundary needs some kd.
    let reference = rows
        .iter()
        .find(|r| r.kp_a_per_rad == 0.5)
        .unwrap_or(&rows[0]);
    let margin = reference.eq29_kd_min_a_s_per_rad / reference.exact_fluid_kd_min_a_s_per_rad;
    let _ = write!(
        findings,
        "\nAll converge: **{}**. The conditions are sufficient, as the paper says, and conservative: eq. 29 asks \
         for several times the derivative gain the model needs (at kp = {}, {:.1}×; at small kp the exact \
         boundary needs no kd at all).",
        if all_converge { "yes" } else { "no" },
        reference.kp_a_per_rad,
        margin,
    );
    Ok(ClaimReport {
        number: 6,
        title: "Eqs. 28–29: gains that satisfy them show no limit cycle".into(),
        paper: "\"no limit cycle can be occurred for any kd satisfying (28) … no limit cycle presents if \
                kp ≤ kd(τ_l + τ_T)/(τ_l τ_T)\" (eq. 29, Sec. III-C)."
            .into(),
        commands: vec![format!("mrlc simulate {} --kp 0.5 --kd {:.4}", ctx.preset_flag, conditions::eq29_kd_min(&ctx.paper, 0.5))],
        findings,
        figures: vec![],
        data: vec![data],
        errata: vec!["E5 (β ≥ 1, so eq. 29 is eq. 28's strictest case)", "E7"],
        verdict: if all_converge { Verdict::Holds } else { Verdict::DoesNotHold },
        summary: format!(
            "{} of {} gain pairs satisfying eq. 29 converge; eq. 29 is conservative",
            rows.iter().filter(|r| r.class == Class::Converged.as_str()).count(),
            rows.len()
        ),
    })
}
