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
//! Layers, bottom first; a file imports only from the floors below its own
//! or from its own module (`tests/layers.rs` keeps it so;
//! docs/architecture.md says where new code goes):
//!
//! | floor | modules |
//! |---|---|
//! | 0 numerics | [`numerics`] (integrators, root finding, quadrature), [`validate`] (the refusal vocabulary) |
//! | 1 physics, data | [`physics`] (fluid eqs. 1–2, clutch eqs. 3–6, actuator eq. 7, magnetic circuits eq. 8), [`measure`] (cycles in encoder logs) |
//! | 2 the loop | [`model`] (plant, controller and clock: the closed loop of eqs. 8–9 and model.md §11) |
//! | 3 parameters | [`preset`] (presets as TOML, the one key vocabulary) |
//! | 4 linear, simulation | [`linear`] (linearisation, exact boundaries, margins), [`simulate`] (integration) |
//! | 5 prediction, classification, orbits | [`prediction`] (describing functions, harmonic balance, Nyquist), [`classify`], [`tracking`] (a run's tracking of a reference), [`orbit`] |
//! | 6 decisions | [`decide`] (a run's class decided by orbits or the linearisation) |
//! | 7 sweeps | [`sweep`] (maps over two quantities) |
//! | 8 boundaries, identification | [`boundary`] (bounds by every method, simulated boundaries, solve, robust), [`fit`] |
//! | 9 requests | [`request`] (what each front-end command asks for: one serde struct per command, its defaults, validation and options) |
//! | 10 reports | [`report`] (the record of each front-end command: CLI `--json`, Python, web API) |
//! | 11 catalogue | [`test_models`] (models with known answers for tests, benches and examples) |

pub mod boundary;
pub mod classify;
pub mod decide;
pub mod fit;
pub mod linear;
pub mod measure;
pub mod model;
pub mod numerics;
pub mod orbit;
pub mod physics;
pub mod prediction;
pub mod preset;
pub mod report;
pub mod request;
pub mod simulate;
pub mod sweep;
pub mod test_models;
pub mod tracking;
pub mod validate;

/// The entry points a user needs, in one import: `use mrlc_core::prelude::*;`.
pub mod prelude {
    pub use crate::boundary::{
        kd_min, kp_max, simulated_kd_min, simulated_kp_max, BoundaryOptions, Method,
    };
    pub use crate::classify::{
        classify, classify_clocked, Class, Classification, ClassifierOptions, Sampling,
    };
    pub use crate::fit::{fit, Fit, FitOptions, FitPoint};
    pub use crate::linear::{Damping, LinearModel};
    pub use crate::measure::{measure_cycle, CycleMeasurement, CycleOptions};
    pub use crate::model::{Model, State};
    pub use crate::orbit::{
        continue_orbit, find_orbit, Branch, ContinuationOptions, PeriodicOrbit, ShootingOptions,
    };
    pub use crate::prediction::{predict, Prediction, PredictionOptions, RollOffModel};
    pub use crate::preset::{Preset, PresetError};
    pub use crate::simulate::{simulate, Scenario, Simulation, SimulationError, SimulationOptions};
    pub use crate::validate::OutOfRange;
}

pub use classify::{classify, Class, Classification, ClassifierOptions};
pub use model::{Model, State};
pub use preset::{Preset, PresetError};
pub use simulate::{simulate, Scenario, Simulation, SimulationError, SimulationOptions};
