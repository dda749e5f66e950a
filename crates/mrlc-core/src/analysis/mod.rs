//! Analysis of the loop without simulating it (model.md §5–8).

pub mod conditions;
pub mod linear;

pub use linear::{Damping, LinearModel};
