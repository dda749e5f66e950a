//! Analysis of the loop without simulating it (model.md §5–8).

pub mod conditions;
pub mod describing;
pub mod harmonic_balance;
pub mod linear;
pub mod roll_off;

pub use linear::{Damping, LinearModel};
