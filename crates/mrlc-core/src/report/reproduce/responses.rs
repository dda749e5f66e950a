//! Claims 2–4 (Figs. 10–12): the simulated responses at the paper's gains,
//! and the derivative gain that removes the limit cycle.

use super::claim::{Claim, Statement, Verdict};
use super::context::{Context, SimulatedCase, SimulatedKdMin};
use crate::classify::Class;
use crate::linear::conditions;
use crate::report::bound::PAPER_KD_MIN;
use crate::report::error::ReportError;
use serde::Serialize;

/// Length of the paper-case runs, s: ≥ 25 periods of the slowest case.
pub const RUN_S: f64 = 300.0;
/// Sampling of the report's trajectories, Hz (≈ 100 samples per period).
pub const SAMPLE_HZ: f64 = 20.0;
/// The kp of Fig. 12 and of the paper's kd_min, A/rad (Sec. IV-A).
const FIG12_KP: f64 = 0.5;
/// Fig. 12's two derivative gains, A·s/rad: the simulated boundary is
/// searched between them.
pub const FIG12_KD: (f64, f64) = (0.01, 0.026);
/// Relative distance from the paper's 0.025 within which the simulated
/// kd_min "holds" the paper's value.
pub const KD_MIN_TOLERANCE: f64 = 0.01;

/// One paper case and the class the paper reports for it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SingleCase {
    /// The class the paper's figure shows.
    pub expected_class: Class,
    /// The run (sampled at [`SAMPLE_HZ`] for the figures).
    pub case: SimulatedCase,
}

/// Claim 2 (Fig. 10): kp = 0.1, kd = 0 settles.
pub fn fig10(ctx: &Context) -> Result<Claim<SingleCase>, ReportError> {
    single_case(
        ctx,
        Statement {
            number: 2,
            title: "Fig. 10: kp = 0.1, kd = 0 shows no limit cycle",
            paper: "\"Fig. 10 shows the simulation results for kp = 0.1 and kd = 0. As observed, no limit cycle was occurred.\"",
            errata: &[],
        },
        (0.1, 0.0),
        Class::Converged,
    )
}

/// Claim 3 (Fig. 11): kp = 0.5, kd = 0 ends in a limit cycle.
pub fn fig11(ctx: &Context) -> Result<Claim<SingleCase>, ReportError> {
    single_case(
        ctx,
        Statement {
            number: 3,
            title: "Fig. 11: kp = 0.5, kd = 0 ends in a limit cycle",
            paper: "\"Fig. 11 shows the results for kp = 0.5 and kd = 0 when a limit cycle occurs in the response.\"",
            errata: &[],
        },
        (0.5, 0.0),
        Class::LimitCycle,
    )
}

fn single_case(
    ctx: &Context,
    statement: Statement,
    (kp, kd): (f64, f64),
    expected_class: Class,
) -> Result<Claim<SingleCase>, ReportError> {
    let case = ctx.simulate(kp, kd, RUN_S, Some(SAMPLE_HZ))?;
    let verdict = Verdict::of(case.classification.class == expected_class);
    Ok(statement.judged(
        verdict,
        SingleCase {
            expected_class,
            case,
        },
    ))
}

/// Fig. 12's two runs and kd_min at kp = 0.5 by every method.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DerivativeGain {
    /// kd = 0.01: the paper shows a cycle.
    pub below: SimulatedCase,
    /// kd = 0.026: the paper shows it settle.
    pub above: SimulatedCase,
    /// The paper's kd_min, A·s/rad (Sec. IV-A).
    pub paper_kd_min_a_s_per_rad: f64,
    /// Eq. 29 as printed (τ_l = J/b), A·s/rad.
    pub eq29_kd_min_a_s_per_rad: f64,
    /// The exact Routh–Hurwitz boundary with b_lin = b, A·s/rad.
    pub exact_paper_kd_min_a_s_per_rad: f64,
    /// The exact boundary with b_lin = b + 2℘2, A·s/rad.
    pub exact_fluid_kd_min_a_s_per_rad: f64,
    /// Bisection with the full model between Fig. 12's two gains.
    pub simulated: SimulatedKdMin,
    /// The bisection's bracket, A·s/rad.
    pub bracket_a_s_per_rad: (f64, f64),
    /// See [`KD_MIN_TOLERANCE`].
    pub tolerance: f64,
    /// kd = 0.01 cycles and kd = 0.026 settles.
    pub cases_hold: bool,
    /// The model's boundary (simulated, else exact) is between the two.
    pub bracketed: bool,
    /// The simulated kd_min is within the tolerance of 0.025.
    pub reported_value: bool,
}

/// Claim 4 (Fig. 12): kd = 0.01 cycles, kd = 0.026 settles, kd_min = 0.025.
pub fn fig12(ctx: &Context) -> Result<Claim<DerivativeGain>, ReportError> {
    let kp = FIG12_KP;
    let below = ctx.simulate(kp, FIG12_KD.0, RUN_S, Some(SAMPLE_HZ))?;
    let above = ctx.simulate(kp, FIG12_KD.1, RUN_S, Some(SAMPLE_HZ))?;
    let cases_hold = below.classification.class == Class::LimitCycle
        && above.classification.class == Class::Converged;
    let exact_fluid = conditions::hurwitz_kd_min(&ctx.fluid, kp);
    let simulated = ctx.simulated_kd_min(&ctx.preset, kp, FIG12_KD)?;
    // The simulations bracket the boundary; the model's own boundary is the
    // exact one with the fluid damping (for small velocities the full model
    // is exactly that linear model).
    let boundary = simulated.kd_min_a_s_per_rad.unwrap_or(exact_fluid);
    let bracketed = boundary > FIG12_KD.0 && boundary < FIG12_KD.1;
    let reported_value = simulated
        .kd_min_a_s_per_rad
        .is_some_and(|k| (k / PAPER_KD_MIN - 1.0).abs() < KD_MIN_TOLERANCE);
    let verdict = match (cases_hold && bracketed, reported_value) {
        (true, true) => Verdict::Holds,
        (true, false) => Verdict::HoldsWithADifferentValue,
        _ => Verdict::DoesNotHold,
    };
    let findings = DerivativeGain {
        below,
        above,
        paper_kd_min_a_s_per_rad: PAPER_KD_MIN,
        eq29_kd_min_a_s_per_rad: conditions::eq29_kd_min(&ctx.paper, kp),
        exact_paper_kd_min_a_s_per_rad: conditions::hurwitz_kd_min(&ctx.paper, kp),
        exact_fluid_kd_min_a_s_per_rad: exact_fluid,
        simulated,
        bracket_a_s_per_rad: FIG12_KD,
        tolerance: KD_MIN_TOLERANCE,
        cases_hold,
        bracketed,
        reported_value,
    };
    Ok(Statement {
        number: 4,
        title: "Fig. 12: kd = 0.01 cycles, kd = 0.026 settles; kd_min = 0.025",
        paper: "\"The calculated value of k_d for the current system is k_d = 0.025 … Fig. 12 compares the results for \
                kd = 0.01 (kd < k_d) and kd = 0.026 … limit cycle oscillations can be avoided by applying kd ≥ k_d.\"",
        errata: &["E2 (damping of the linearisation)", "E7 (eq. 29 does not give 0.025)"],
    }
    .judged(verdict, findings))
}
