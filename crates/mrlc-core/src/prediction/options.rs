//! How to predict: the linear damping, the roll-off nonlinearity and the
//! tolerances of the harmonic balance.

use super::describing::DescribingOptions;
use crate::linear::plant::Damping;
use serde::{Deserialize, Serialize};

/// Which roll-off nonlinearity the prediction uses.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, strum::IntoStaticStr,
)]
#[serde(rename_all = "snake_case")]
#[strum(serialize_all = "snake_case")]
pub enum RollOffModel {
    /// The full clutch torque law ([`super::roll_off::RollOff`]) with the field frozen at its
    /// value at peak velocity: a real describing function, so the frequency
    /// is that of B* alone.
    ClutchLaw,
    /// The full clutch torque law with each clutch's field following the
    /// cycle ([`super::cycle_roll_off`]): complex describing function, so
    /// the roll-off also shifts the frequency (the default: the closest to
    /// simulation, docs/validation.md).
    #[default]
    ClutchLawAlongCycle,
    /// The paper's eqs. 16–17 (the continuous dead zone of E4) with
    /// δ = θ̇_m − θ̇_y and ℘4 = Nπη_r(R2⁴ − R1⁴)/l_f, ℘4 of eq. 6 at zero slip.
    PaperDeadZone,
}

impl RollOffModel {
    /// The serialised name (`clutch_law`, ...), as used in option values and reports.
    pub fn as_str(&self) -> &'static str {
        self.into()
    }
}

/// How to predict.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[non_exhaustive]
pub struct PredictionOptions {
    /// The linear damping b_lin (E2). Default: [`Damping::Fluid`].
    pub damping: Damping,
    /// Default: [`RollOffModel::ClutchLawAlongCycle`].
    pub roll_off: RollOffModel,
    /// Quadrature of the describing function. Default: its default.
    pub describing: DescribingOptions,
    /// Width of the bracket on the velocity amplitude at which the root
    /// search stops, rad/s. Default 1e-8.
    pub amplitude_tolerance_rad_s: f64,
}

impl Default for PredictionOptions {
    fn default() -> Self {
        PredictionOptions {
            damping: Damping::Fluid,
            roll_off: RollOffModel::ClutchLawAlongCycle,
            describing: DescribingOptions::default(),
            amplitude_tolerance_rad_s: 1e-8,
        }
    }
}
