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
mod grid;
mod run;

pub use boundary::{
    compare_with_exact, compare_with_hurwitz, BoundaryComparison, Region, WrongSide,
};
pub use grid::{Axis, Grid, Shard};
pub use run::{
    check_threads, evaluate, evaluate_line, evaluate_on, evaluate_point, evaluate_preset,
    worker_pool, PointClass, PointOptions, PointResult, MAX_THREADS,
};

use crate::preset::PresetError;

/// Why a sweep was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SweepError {
    #[error(
        "bad grid spec `{spec}`: {reason} (expected NAME=START:STOP:COUNT, e.g. kp=0:1.2:121)"
    )]
    /// An axis spec that is not NAME=START:STOP:COUNT.
    BadSpec {
        /// The spec as given.
        spec: String,
        /// Why it was refused.
        reason: String,
    },
    // The preset error is part of the message, not a `source` (hence not
    // named `source`), so that error chains do not print it twice.
    #[error("axis `{name}`: {error}")]
    /// An axis names no preset quantity.
    Axis {
        /// The axis name as given.
        name: String,
        /// The preset's error.
        error: PresetError,
    },
    #[error("both axes sweep `{0}`; choose two different quantities")]
    /// Both axes sweep the same quantity (its name).
    SameQuantity(String),
    #[error("the point {name_x} = {x}, {name_y} = {y} is not a valid preset: {error}")]
    /// A grid point is not a valid preset.
    Point {
        /// Quantity of the x axis.
        name_x: String,
        /// x value.
        x: f64,
        /// Quantity of the y axis.
        name_y: String,
        /// y value.
        y: f64,
        /// The preset's error.
        error: PresetError,
    },
    #[error("the grid has {points} points; at most {max} are allowed")]
    /// The grid is too large.
    TooManyPoints {
        /// Points asked for.
        points: u128,
        /// The limit.
        max: usize,
    },
    #[error("bad shard `{spec}`: {reason} (expected K/N with 0 <= K < N, e.g. 0/4)")]
    /// A shard spec that is not K/N with 0 ≤ K < N.
    BadShard {
        /// The spec as given.
        spec: String,
        /// Why it was refused.
        reason: String,
    },
    #[error(transparent)]
    /// An option out of its range (the thread count).
    OutOfRange(#[from] crate::validate::OutOfRange),
    #[error("cannot start {threads} worker threads: {reason}")]
    /// The worker thread pool could not be built.
    ThreadPool {
        /// Threads asked for.
        threads: usize,
        /// The pool's error.
        reason: String,
    },
}
