//! The linear layer: the loop linearised at its operating point (model.md
//! §5, §8 and §11; under a load, about the loaded rest of §13) — the
//! plant's linear model, the sampled loop's exact discretisation, the exact
//! stability boundaries and the margins. It needs only the loop
//! ([`crate::model`]); nothing here simulates.

pub mod conditions;
pub mod feedback;
pub mod margins;
pub mod plant;
pub mod rest;
pub mod sampled;

pub use crate::model::clock::LoopKind;
pub use feedback::{CriticalDamping, LinearLoop};
pub use margins::{margins, DominantPole, Margins, MarginsError};
pub use plant::{Damping, LinearModel, LinearModelError};
pub use rest::{Rest, RestError};
pub use sampled::{KdRange, SampledLinearLoop};
