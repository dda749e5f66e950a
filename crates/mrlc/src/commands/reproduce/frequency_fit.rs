//! Claim 7, the full model's side: λ and c fitted so that the exact
//! periodic orbits have Fig. 13's two frequencies (`mrlc fit --paper`),
//! beside the quasi-linear identification (`mrlc identify --paper`), what
//! each implies for the magnetic circuit, and which to believe.

use mrlc_core::fit::Fit;
use mrlc_core::measure::TABLE1_LAMBDA_PER_S;
use mrlc_core::report::reproduce::frequency_fit::{
    FullModel, FullModelFit, QuasiLinear, SelfCheck, FREE,
};
use std::fmt::Write as _;

/// The free keys as `--free` takes them.
fn free() -> String {
    FREE.map(|t| t.name()).join(",")
}

/// The full-model fit to Fig. 13 and the self-check on this model's own
/// simulated kd = 0 cycles, as report markdown.
pub fn full_model(full: &FullModel, quasi: &QuasiLinear) -> String {
    let Some(fitted) = &full.fitted else {
        return format!(
            "\n\n**The full model's answer (exact orbits).** Not available on this preset: {}.",
            full.error.as_deref().unwrap_or("")
        );
    };
    let mut md = fig13_paragraph(fitted, quasi);
    if let Some(check) = &fitted.self_check {
        md.push_str(&self_check(check));
    }
    md.push_str(&verdict_paragraph(fitted));
    md
}

fn fig13_paragraph(full: &FullModelFit, quasi: &QuasiLinear) -> String {
    let id = &quasi.fig13.identification;
    let fitted: &Fit = &full.fit;
    let (lambda, c) = (&fitted.parameters.0[0], &fitted.parameters.0[1]);
    let j = full.inertia_kg_m2;
    let k_t_full = full.k_t_n_m_per_a;
    let worst = full.worst_relative_error;
    let mut md = format!(
        "\n\n**The full model's answer (exact orbits, `mrlc fit --paper --free {}`).** Fitting λ and c \
         (θ̇_m and every other value held) so that the model's exact periodic orbits at kp = 1 and 2 have the \
         measured frequencies reproduces both to {worst:.1e} (relative; {} Levenberg–Marquardt iterations). \
         Side by side, with an assumed 1 % per frequency (the paper states none):\n\n\
         | | quasi-linear relations (`identify`, §7) | full model (`fit`, exact orbits) |\n|---|---|---|\n",
        free(),
        fitted.iterations,
    );
    let tau = |v: f64| 1.0 / v;
    let _ = writeln!(
        md,
        "| τ_T = 1/λ | {:.4} s (95 %: {:.4}–{:.4}) | {:.5} s (95 %: {:.5}–{:.5}) |",
        id.tau_t_s.value,
        id.tau_t_s.low,
        id.tau_t_s.high,
        tau(lambda.value),
        tau(lambda.ci95[1]),
        tau(lambda.ci95[0]),
    );
    let _ = writeln!(
        md,
        "| λ | {:.1} 1/s ({:.1}× Table I's {TABLE1_LAMBDA_PER_S}) | {:.1} 1/s ({:.1}× Table I's) |",
        id.lambda_per_s.value,
        id.lambda_per_s.value / TABLE1_LAMBDA_PER_S,
        lambda.value,
        lambda.value / TABLE1_LAMBDA_PER_S,
    );
    let _ = writeln!(
        md,
        "| k_T | {:.2} N·m/A (k_T/J = {:.1} 1/(A·s²), J = {j:.4} kg·m²) | {:.2} N·m/A (c = {:.4e} 1/(m·s), {:.0}× the preset's) |",
        id.k_t_over_j.value * j,
        id.k_t_over_j.value,
        k_t_full,
        c.value,
        c.value / c.initial,
    );
    let _ = writeln!(
        md,
        "| λ–c (or τ_T–k_T/J) correlation | {:+.3} | {:+.4} |",
        id.correlation, fitted.correlations[0][1]
    );
    md
}

/// The same two fits on this model's own kd = 0 cycles, whose λ and c are
/// known; the full-model fit starts from the Fig. 13 values, far from them.
fn self_check(check: &SelfCheck) -> String {
    let mut md = String::from("\n**Which to believe.** ");
    match (&check.fit, &check.error) {
        (Some(own), _) => {
            let (l, c) = (own.parameters.0[0].value, own.parameters.0[1].value);
            let (true_l, true_c) = (check.true_lambda_per_s, check.true_c_per_m_s);
            let _ = write!(
                md,
                "Applied to this model's own simulated kd = 0 cycles at kp = 1 and 2 (true λ = {} 1/s, c = {:.4e}), \
                 started from the Fig. 13 values above, the full-model fit returns λ = {l:.5} 1/s ({:+.1e}) and \
                 c = {c:.6e} ({:+.1e}), while the quasi-linear relations on the same cycles are off by the amount \
                 stated above. ",
                true_l,
                true_c,
                l / true_l - 1.0,
                c / true_c - 1.0,
            );
        }
        (None, e) => {
            let _ = write!(
                md,
                "The full-model fit on this model's own simulated cycles failed ({}). ",
                e.as_deref().unwrap_or("")
            );
        }
    }
    md
}

fn verdict_paragraph(full: &FullModelFit) -> String {
    let fitted = &full.fit;
    let peaks = match full.peak_velocity_fractions {
        Some((a, b)) => format!(
            " (the fitted cycles peak at {:.0} % and {:.0} % of θ̇_m; the relations reduce the clutch law along \
             such a cycle to one effective damping B, and the check above shows what that costs)",
            100.0 * a,
            100.0 * b
        ),
        None => String::new(),
    };
    format!(
        "So believe the full model's τ_T over the quasi-linear one: it uses the same model that the report checks \
         everywhere else, and its answer on cycles whose truth is known is right, while the relations' is not at \
         kd = 0{peaks}. Read it as *conditional*: it holds the preset's assumed values (θ̇_m = {} rad/s, J, ν, \
         η), which two frequencies cannot free as well (three free keys from two values is refused), its interval \
         rests on an assumed 1 % error, λ and c are correlated {:+.3}, and with 0 degrees of freedom nothing in \
         the data tests the model. What it implies for the magnetic circuit: a circuit far faster than Table I's \
         (τ_T ≈ {:.1} ms instead of 130 ms) with a much larger torque per ampere than the preset's assumed c \
         gives; the quasi-linear reading (τ_T ≈ 48 ms) understates the speed. To settle it on the rig, measure \
         cycles the plan (`mrlc fit --plan`) rates most informative and fit λ and c with their own uncertainties \
         (`mrlc fit --log KP,KD,FILE ...`).",
        full.motor_speed_rad_s,
        fitted.correlations[0][1],
        1e3 / fitted.parameters.0[0].value,
    )
}
