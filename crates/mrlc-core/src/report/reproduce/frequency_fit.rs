//! Claim 7, what the measured frequencies imply for the magnetic circuit:
//! the quasi-linear identification of τ_T and k_T/J from Fig. 13's two
//! points (`mrlc identify --paper`), and λ and c fitted so that the full
//! model's exact periodic orbits have those frequencies (`mrlc fit
//! --paper`); each also applied to this model's own simulated cycles,
//! whose truth is known, to tell which to believe.

use super::context::Context;
use crate::fit::{fit, Fit, FitOptions, FitPoint};
use crate::linear::{Damping, LinearModel};
use crate::measure::{identify, paper_fig13, Fig13Comparison, IdentifyOptions, MeasuredPoint};
use crate::orbit::{find_orbit, ShootingOptions};
use crate::preset::{Key, Preset, Tied};
use crate::report::error::ReportError;
use serde::Serialize;

/// The keys the full model fits.
pub const FREE: [Tied; 2] = [Tied::LambdaPerS, Tied::CPerMS];
/// The gains of the self-checks: Fig. 13's kp, at kd = 0.
const KPS: [f64; 2] = [1.0, 2.0];

/// The quasi-linear relations (model.md §7) on Fig. 13 and on this model's
/// own cycles.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct QuasiLinear {
    /// The relative error assumed per measured frequency (the paper states none).
    pub assumed_frequency_rel_std: f64,
    /// τ_T and k_T/J from Fig. 13, against Table I.
    pub fig13: Fig13Comparison,
    /// The same on this model's simulated cycles at kp = 1 and 2 (absent:
    /// one of them did not cycle).
    pub own: Option<OwnIdentification>,
}

/// The quasi-linear identification of this model's own cycles.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OwnIdentification {
    /// The model's τ_T, s.
    pub true_tau_t_s: f64,
    /// The identified τ_T, s (absent: the identification failed).
    pub tau_t_s: Option<f64>,
    /// Why it failed.
    pub error: Option<String>,
}

/// λ and c fitted to Fig. 13 with exact orbits.
#[derive(Debug, Clone, Serialize)]
pub struct FullModelFit {
    /// The fit (`mrlc fit --paper --free magnetic.lambda_per_s,magnetic.c_per_m_s`).
    pub fit: Fit,
    /// The fitted preset's k_T, N·m/A.
    pub k_t_n_m_per_a: f64,
    /// The preset's J, held, kg·m².
    pub inertia_kg_m2: f64,
    /// The largest relative error of a fitted frequency.
    pub worst_relative_error: f64,
    /// The same fit on this model's own cycles (absent: one of them did not cycle).
    pub self_check: Option<SelfCheck>,
    /// The fitted cycles' peak velocity at kp = 1 and 2 over θ̇_m (absent:
    /// an orbit was not found).
    pub peak_velocity_fractions: Option<(f64, f64)>,
    /// θ̇_m, held, rad/s.
    pub motor_speed_rad_s: f64,
}

/// The full-model fit of this model's own kd = 0 cycles, started from the
/// Fig. 13 values, far from the truth.
#[derive(Debug, Clone, Serialize)]
pub struct SelfCheck {
    /// The model's λ, 1/s.
    pub true_lambda_per_s: f64,
    /// The model's c, 1/(m·s).
    pub true_c_per_m_s: f64,
    /// The fit (absent: it failed).
    pub fit: Option<Fit>,
    /// Why it failed.
    pub error: Option<String>,
}

/// The full model's answer, or why there is none on this preset.
#[derive(Debug, Clone, Serialize)]
pub struct FullModel {
    /// The fit (absent: it failed).
    pub fitted: Option<FullModelFit>,
    /// Why it failed.
    pub error: Option<String>,
}

fn keys() -> Vec<Key> {
    FREE.iter().map(|&t| Key::Tied(t)).collect()
}

/// The quasi-linear identification of Fig. 13 and of this model's own
/// simulated cycles `own` (Hz at kp = 1 and 2).
pub fn quasi_linear(ctx: &Context, own: Option<(f64, f64)>) -> Result<QuasiLinear, ReportError> {
    let options = IdentifyOptions::default();
    let own = own.map(|(f1, f2)| {
        let points: Vec<MeasuredPoint> = KPS
            .iter()
            .zip([f1, f2])
            .map(|(&kp, f)| MeasuredPoint {
                kp_a_per_rad: kp,
                kd_a_s_per_rad: 0.0,
                frequency_hz: f,
                frequency_std_hz: None,
            })
            .collect();
        let (tau_t_s, error) = match identify(&points, &options) {
            Ok(own) => (Some(own.tau_t_s.value), None),
            Err(e) => (None, Some(e.to_string())),
        };
        OwnIdentification {
            true_tau_t_s: ctx.fluid.tau_t_s,
            tau_t_s,
            error,
        }
    });
    Ok(QuasiLinear {
        assumed_frequency_rel_std: options.assumed_frequency_rel_std,
        fig13: paper_fig13(&options)?,
        own,
    })
}

/// The full-model fit to Fig. 13, its self-check on this model's own
/// simulated cycles `own` (Hz at kp = 1 and 2) and the fitted cycles' peaks.
pub fn full_model(ctx: &Context, own: Option<(f64, f64)>) -> Result<FullModel, ReportError> {
    let fitted = match fit(
        &ctx.preset,
        &keys(),
        &FitPoint::paper(),
        &FitOptions::default(),
    ) {
        Ok(f) => f,
        Err(e) => {
            return Ok(FullModel {
                fitted: None,
                error: Some(e.to_string()),
            })
        }
    };
    let worst = fitted
        .points
        .iter()
        .map(|p| (p.fitted_frequency_hz / p.frequency_hz - 1.0).abs())
        .fold(0.0, f64::max);
    let self_check = own.map(|(f1, f2)| {
        let points = [
            FitPoint::frequency(KPS[0], 0.0, f1),
            FitPoint::frequency(KPS[1], 0.0, f2),
        ];
        let (fit, error) = match fit(&fitted.preset, &keys(), &points, &FitOptions::default()) {
            Ok(f) => (Some(f), None),
            Err(e) => (None, Some(e.to_string())),
        };
        SelfCheck {
            true_lambda_per_s: ctx.preset.magnetic.lambda1_per_s,
            true_c_per_m_s: ctx.preset.magnetic.c1_per_m_s,
            fit,
            error,
        }
    });
    Ok(FullModel {
        fitted: Some(FullModelFit {
            k_t_n_m_per_a: k_t(&fitted.preset)?,
            inertia_kg_m2: ctx.fluid.inertia_kg_m2,
            worst_relative_error: worst,
            self_check,
            peak_velocity_fractions: peaks(&fitted.preset),
            motor_speed_rad_s: fitted.preset.motor.speed_rad_s,
            fit: fitted,
        }),
        error: None,
    })
}

/// k_T (N·m/A) of a preset's linearisation.
fn k_t(preset: &Preset) -> Result<f64, ReportError> {
    Ok(LinearModel::new(&preset.model()?, Damping::Fluid)?.k_t_n_m_per_a)
}

/// The peak velocity of `preset`'s orbits at kp = 1 and 2, kd = 0, over θ̇_m.
fn peaks(preset: &Preset) -> Option<(f64, f64)> {
    let peak = |kp: f64| -> Option<f64> {
        let model = preset.with_gains(kp, 0.0).ok()?.model().ok()?;
        let o = find_orbit(&model, &ShootingOptions::default()).ok()?;
        Some(o.velocity_max_rad_s.max(-o.velocity_min_rad_s) / preset.motor.speed_rad_s)
    };
    Some((peak(KPS[0])?, peak(KPS[1])?))
}
