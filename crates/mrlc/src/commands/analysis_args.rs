//! Options shared by `mrlc predict`, `mrlc bound` and `mrlc describe`.

use clap::{Args, ValueEnum};
use mrlc_core::linear::Damping;
use mrlc_core::prediction::options::RollOffModel;
use mrlc_core::request::PredictRequest;

/// The linear damping of the analysis (model.md E2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum DampingArg {
    /// b_lin = b, the paper's (fluid viscosity neglected).
    Paper,
    /// b_lin = b + 2℘2, the model's linearisation (default).
    Fluid,
}

impl From<Damping> for DampingArg {
    fn from(d: Damping) -> DampingArg {
        match d {
            Damping::Paper => DampingArg::Paper,
            Damping::Fluid => DampingArg::Fluid,
        }
    }
}

impl From<DampingArg> for Damping {
    fn from(d: DampingArg) -> Damping {
        match d {
            DampingArg::Paper => Damping::Paper,
            DampingArg::Fluid => Damping::Fluid,
        }
    }
}

/// The roll-off nonlinearity of the prediction.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum RollOffArg {
    /// The full clutch torque law with the fields following the cycle (default).
    ClutchLawAlongCycle,
    /// The full clutch torque law with the field frozen at peak velocity.
    ClutchLaw,
    /// The paper's eqs. 16–17 (continuous dead zone, ℘4 at zero slip).
    PaperDeadZone,
}

impl From<RollOffModel> for RollOffArg {
    fn from(r: RollOffModel) -> RollOffArg {
        match r {
            RollOffModel::ClutchLawAlongCycle => RollOffArg::ClutchLawAlongCycle,
            RollOffModel::ClutchLaw => RollOffArg::ClutchLaw,
            RollOffModel::PaperDeadZone => RollOffArg::PaperDeadZone,
        }
    }
}

impl From<RollOffArg> for RollOffModel {
    fn from(r: RollOffArg) -> RollOffModel {
        match r {
            RollOffArg::ClutchLawAlongCycle => RollOffModel::ClutchLawAlongCycle,
            RollOffArg::ClutchLaw => RollOffModel::ClutchLaw,
            RollOffArg::PaperDeadZone => RollOffModel::PaperDeadZone,
        }
    }
}

#[derive(Debug, Clone, Args)]
pub struct AnalysisArgs {
    /// Linear damping: paper (b) or fluid (b + 2℘2).
    #[arg(long, value_enum, default_value_t = PredictRequest::default().damping.into())]
    pub damping: DampingArg,
    /// Roll-off nonlinearity used for the amplitude.
    #[arg(long, value_enum, default_value_t = PredictRequest::default().roll_off.into())]
    pub roll_off: RollOffArg,
}
