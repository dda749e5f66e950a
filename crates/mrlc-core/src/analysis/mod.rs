//! Analysis of the loop without simulating it (model.md §5–8).

pub mod conditions;
pub mod cycle_balance;
pub mod cycle_roll_off;
pub mod describing;
pub mod harmonic_balance;
pub mod linear;
pub mod paper_eqs;
pub mod roll_off;
pub mod simulated_boundary;

pub use linear::{Damping, LinearModel};
