//! Sweeps over two quantities: the grid of a stability map, its sharding,
//! the parallel evaluation of its points and the comparison of the result
//! with the linear stability boundary.
//!
//! ## Conventions
//!
//! * An axis is `NAME=START:STOP:COUNT`: COUNT values evenly spaced from
//!   START to STOP inclusive. NAME is any numeric [`crate::preset::Key`]:
//!   `kp`, `kd`, a key of the preset TOML (`magnetic.lambda1_per_s`, ...) or
//!   a tied key (`magnetic.time_constant_s`, ...).
//! * Grid order: point `i` has x index `i % nx` and y index `i / nx`, so x
//!   varies fastest (row by row in y).
//! * Shard `K/N` (0 ≤ K < N) holds the points `i` with `i % N == K`:
//!   interleaved, so every shard gets a fair share of the slow regions.
//! * [`evaluate`] returns the results in the order of the indices it was
//!   given, whatever the thread count; each point's result depends only on
//!   the point, never on the schedule.

mod boundary;
mod error;
mod grid;
mod run;

pub use boundary::{compare_with_exact, BoundaryComparison, Region, WrongSide};
pub use error::SweepError;
pub use grid::{Axis, Grid, Shard};
pub use run::{
    check_threads, evaluate, evaluate_line, evaluate_on, evaluate_point, evaluate_preset,
    worker_pool, PointClass, PointOptions, PointResult, MAX_THREADS,
};
