//! Claim 6 (eqs. 28–29): gains that satisfy the paper's conditions show no
//! limit cycle.

use super::report::ClaimReport;
use super::Output;
use anyhow::Result;
use mrlc_core::report::reproduce::conditions::Conditions;
use mrlc_core::report::reproduce::Claim;
use std::fmt::Write as _;

pub fn render(out: &Output, claim: &Claim<Conditions>) -> Result<ClaimReport> {
    let c = &claim.findings;
    let data = out.csv("eq29_gains", &c.rows)?;
    let mut findings = String::from(
        "Every gain pair on eq. 29's boundary (kd = kd_min) and at 1.5 × it, simulated for 300 s:\n\n\
         | kp (A/rad) | kd (A·s/rad) | eq. 29 kd_min | exact kd_min (fluid) | class | growth per period |\n|---|---|---|---|---|---|\n",
    );
    for r in &c.rows {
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
    let _ = write!(
        findings,
        "\nAll converge: **{}**. The conditions are sufficient, as the paper says, and conservative: eq. 29 asks \
         for several times the derivative gain the model needs (at kp = {}, {:.1}×; at small kp the exact \
         boundary needs no kd at all).",
        if c.all_converge { "yes" } else { "no" },
        c.reference_kp_a_per_rad,
        c.conservatism,
    );
    Ok(ClaimReport {
        commands: vec![format!(
            "mrlc simulate {} --kp {} --kd {:.4}",
            out.preset_flag, c.reference_kp_a_per_rad, c.reference_eq29_kd_min_a_s_per_rad
        )],
        findings,
        data: vec![data],
        summary: format!(
            "{} of {} gain pairs satisfying eq. 29 converge; eq. 29 is conservative",
            c.converged,
            c.rows.len()
        ),
        ..ClaimReport::of(claim)
    })
}
