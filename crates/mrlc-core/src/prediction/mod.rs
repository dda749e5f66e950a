//! The prediction layer: limit cycles predicted without simulating them —
//! describing functions of the roll-off (model.md §6), harmonic balance
//! (§7), the Nyquist diagram with −1/N(A), and the paper's eqs. 24–27 as
//! printed. Built on the linear layer ([`crate::linear`]).

pub mod biased;
pub(crate) mod biased_balance;
pub(crate) mod biased_cycle;
pub mod biased_field;
pub mod cycle_balance;
pub mod cycle_roll_off;
pub mod describing;
pub mod harmonic_balance;
pub mod hunting;
pub mod nyquist;
pub mod options;
pub mod paper_eqs;
pub mod roll_off;
pub mod stick_slip;
pub mod validity;

pub use biased::Bias;
pub use harmonic_balance::{predict, Prediction, PredictionError, Validity};
pub use nyquist::{nyquist, NyquistDiagram, NyquistError, NyquistOptions};
pub use options::{PredictionOptions, RollOffModel};
