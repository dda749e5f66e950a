//! Analysis of the loop without simulating it (model.md §5–8, and §11 for
//! the sampled loop).

pub mod bounds;
pub mod conditions;
pub mod cycle_balance;
pub mod cycle_roll_off;
pub mod describing;
pub mod harmonic_balance;
pub mod linear;
pub mod margins;
pub mod nyquist;
pub mod paper_eqs;
pub mod robust;
pub mod roll_off;
pub mod sampled;
pub mod simulated_boundary;
pub mod solve;

pub use bounds::{
    cycle_free, kd_max, kd_min, kd_range, kp_max, simulated_kd_min, simulated_kp_max, BoundError,
    CycleFree, CycleFreeBasis, Method,
};
pub use harmonic_balance::{
    predict, Prediction, PredictionError, PredictionOptions, RollOffModel, Validity,
};
pub use linear::{Damping, LinearModel, LinearModelError};
pub use margins::{margins, DominantPole, LoopTransfer, Margins, MarginsError};
pub use nyquist::{nyquist, NyquistDiagram, NyquistError, NyquistOptions};
pub use robust::{
    robust_bounds, robust_kd_range, RobustBounds, RobustError, RobustOptions, UncertainRange,
    WorstCase,
};
pub use sampled::{KdRange, SampledLinearLoop};
pub use simulated_boundary::{
    BoundaryOptions, BoundaryOutcome, BoundaryStatus, Probe, SearchedGain, SimulatedBoundary,
};
pub use solve::{confirm, solve, Side, SolveError, SolveOptions, Solved};
