//! The boundary layer: the answers that need the full model simulated —
//! the gain bounds by every method (eq. 29, exact, simulated), a boundary
//! found by simulation, any preset value solved for a boundary, and the
//! worst case over a box of uncertain values. It sits above simulation,
//! classification and sweeps ([`crate::simulate`], [`crate::decide`],
//! [`crate::sweep`]).

pub mod bounds;
pub mod robust;
pub mod simulated_boundary;
pub mod solve;

pub use bounds::{
    cycle_free, kd_max, kd_min, kd_range, kp_max, simulated_kd_min, simulated_kp_max, BoundError,
    CycleFree, CycleFreeBasis, Method,
};
pub use robust::{
    robust_bounds, robust_kd_range, RobustBounds, RobustError, RobustOptions, UncertainRange,
    WorstCase,
};
pub use simulated_boundary::{
    BoundaryOptions, BoundaryOutcome, BoundaryStatus, Probe, SearchedGain, SimulatedBoundary,
};
pub use solve::{confirm, solve, Side, SolveError, SolveOptions, Solved};
