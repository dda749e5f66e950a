//! The prediction report: the linear model, Hurwitz stability and both
//! limit-cycle predictions (corrected, and the paper's eqs. 24–27 as
//! printed); with friction on the link, the stick–slip cycle's prediction
//! next to them, and what the roll-off's balance leaves out.

use super::error::ReportError;
use super::provenance::Provenance;
use crate::linear::{Damping, LinearModel};
use crate::prediction::harmonic_balance::{predict, Prediction};
use crate::prediction::hunting::{predict_hunting, HuntingPrediction};
use crate::prediction::options::PredictionOptions;
use crate::prediction::paper_eqs::{eq30_frequency_hz, paper_prediction, PaperPrediction};
use crate::Model;
use serde::{Deserialize, Serialize};

/// `predict --json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PredictionReport {
    /// The preset and its settings.
    #[serde(flatten)]
    pub provenance: Provenance,
    /// kp, A/rad.
    pub kp_a_per_rad: f64,
    /// kd, A·s/rad.
    pub kd_a_s_per_rad: f64,
    /// The damping of the linear model.
    pub damping: Damping,
    /// What that damping is, in words.
    pub damping_meaning: String,
    /// The linear model (eqs. 18–19).
    pub linear: LinearModel,
    /// Whether the linear loop is Hurwitz stable.
    pub hurwitz_stable: bool,
    /// The corrected harmonic balance (model.md §7); about a loaded rest
    /// the biased balance (§13), with its mean in `corrected.bias`.
    pub corrected: Prediction,
    /// The paper's eqs. 24–27 as printed: an unloaded PD's, absent for
    /// another law or about a loaded rest.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub paper: Option<PaperPrediction>,
    /// Eq. 30's frequency approximation, Hz.
    pub eq30_frequency_hz: f64,
    /// What of the model the corrected balance leaves out, in words
    /// (empty: nothing).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub left_out: Vec<String>,
    /// The stick–slip cycle (hunting) with friction on the link.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hunting: Option<HuntingPrediction>,
}

/// Predicts the cycle of `model` (at its gains) with `options`.
pub fn prediction_report(
    provenance: Provenance,
    model: &Model,
    options: &PredictionOptions,
) -> Result<PredictionReport, ReportError> {
    let (kp, kd) = (model.kp_a_per_rad(), model.kd_a_s_per_rad());
    let linear = LinearModel::new(model, options.damping)?;
    let corrected = predict(model, options)?;
    Ok(PredictionReport {
        provenance,
        kp_a_per_rad: kp,
        kd_a_s_per_rad: kd,
        damping: options.damping,
        damping_meaning: options.damping.describe().to_string(),
        hurwitz_stable: corrected.hurwitz_stable,
        eq30_frequency_hz: eq30_frequency_hz(&linear, kp),
        // The paper's eqs. 24–27 are the unloaded PD's; about a loaded rest
        // the corrected prediction is the biased balance alone.
        paper: (model.controller().is_pd() && linear.rest.is_origin())
            .then(|| paper_prediction(&linear, kp, kd)),
        linear,
        corrected,
        left_out: left_out(model),
        hunting: match model.plant().load.friction {
            Some(_) => Some(predict_hunting(model, options.damping)?),
            None => None,
        },
    })
}

/// What the corrected (roll-off) balance leaves out of `model`.
fn left_out(model: &Model) -> Vec<String> {
    model
        .plant()
        .load
        .friction
        .map(|f| {
            format!(
                "friction (load.coulomb_friction_n_m = {} N·m, load.stiction_n_m = {} N·m): the roll-off's balance is the frictionless loop's; friction's own cycle is the hunting prediction's (docs/loads.md)",
                f.coulomb_n_m, f.stiction_n_m
            )
        })
        .into_iter()
        .collect()
}
