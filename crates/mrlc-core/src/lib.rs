#![warn(missing_docs)]

//! # mrlc-core
//!
//! Models and analysis of antagonistically coupled magneto-rheological (MR)
//! clutch actuators (A-DASA) in a PD position loop, after "Study of Limit
//! Cycle in Antagonistically Coupled Magneto-Rheological Actuators". Pure
//! computation: no terminal, file or plotting code, so any front end can use
//! it.
//!
//! ## Conventions
//!
//! * SI units throughout; every field name carries its unit (`_rad`,
//!   `_rad_s`, `_a_m`, `_n_m`, ...).
//! * θ_l is the link angle, positive in the direction in which clutch 1
//!   (input at +θ̇_m) drives it; a positive current powers clutch 1.
//! * Slip = input speed − output speed; a clutch's torque has the sign of its
//!   slip.
//! * Equation numbers in doc comments are the paper's. Where the paper is
//!   wrong, the doc comment says which erratum of `docs/model.md` applies.
//!
//! ## Layout
//!
//! | layer | modules |
//! |---|---|
//! | physics | [`fluid`] (eqs. 1–2), [`clutch`] (eqs. 3–6), [`actuator`] (eq. 7), [`magnetic`] and [`controller`] (eqs. 8–9), [`model`] (the closed loop) |
//! | parameters | [`preset`] |
//! | numerics | [`ode`] (Dormand–Prince 5(4), RK4), [`roots`], [`quadrature`] |
//! | simulation | [`simulate`], [`classify`], [`sweep`] (maps over two quantities) |
//! | analysis | [`analysis`] (linear model, describing functions, harmonic balance, conditions, simulated boundary), [`orbit`] (shooting, Floquet multipliers, continuation) |
//! | identification | [`fit`] (the full model's exact orbits fitted to measured cycles, experiment planning, a log against the orbit) |
//! | measured data | [`measure`] (cycles in encoder logs, identification of τ_T and k_T/J) |
//! | reports | [`report`] (the serialisable record of each front-end command: CLI `--json`, Python, web API) |

pub mod actuator;
pub mod analysis;
pub mod classify;
pub mod clutch;
pub mod controller;
pub mod decide;
pub mod fit;
pub mod fluid;
pub mod magnetic;
pub mod measure;
pub mod model;
pub mod ode;
pub mod orbit;
pub mod preset;
pub mod quadrature;
pub mod report;
pub mod roots;
pub mod sampled;
pub mod simulate;
pub mod sweep;
pub mod validate;

/// The entry points a user needs, in one import: `use mrlc_core::prelude::*;`.
pub mod prelude {
    pub use crate::analysis::{
        kd_min, kp_max, predict, simulated_kd_min, simulated_kp_max, BoundaryOptions, Damping,
        LinearModel, Method, Prediction, PredictionOptions, RollOffModel,
    };
    pub use crate::classify::{classify, Class, Classification, ClassifierOptions};
    pub use crate::fit::{fit, Fit, FitOptions, FitPoint};
    pub use crate::measure::{measure_cycle, CycleMeasurement, CycleOptions};
    pub use crate::model::{Model, State};
    pub use crate::orbit::{
        continue_orbit, find_orbit, Branch, ContinuationOptions, PeriodicOrbit, ShootingOptions,
    };
    pub use crate::preset::{Preset, PresetError};
    pub use crate::simulate::{simulate, Scenario, Simulation, SimulationError, SimulationOptions};
    pub use crate::validate::OutOfRange;
}

pub use classify::{classify, Class, Classification, ClassifierOptions};
pub use model::{Model, State};
pub use preset::{Preset, PresetError};
pub use simulate::{simulate, Scenario, Simulation, SimulationError, SimulationOptions};
