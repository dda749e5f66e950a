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

pub use boundary::{compare_with_hurwitz, BoundaryComparison, Region, WrongSide};
pub use grid::{Axis, Grid, Shard};
pub use run::{evaluate, evaluate_point, PointClass, PointOptions, PointResult};

use crate::preset::PresetError;

/// Why a sweep was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SweepError {
    #[error(
        "bad grid spec `{spec}`: {reason} (expected NAME=START:STOP:COUNT, e.g. kp=0:1.2:121)"
    )]
    BadSpec { spec: String, reason: String },
    // The preset error is part of the message, not a `source` (hence not
    // named `source`), so that error chains do not print it twice.
    #[error("axis `{name}`: {error}")]
    Axis { name: String, error: PresetError },
    #[error("both axes sweep `{0}`; choose two different quantities")]
    SameQuantity(String),
    #[error("the point {name_x} = {x}, {name_y} = {y} is not a valid preset: {error}")]
    Point {
        name_x: String,
        x: f64,
        name_y: String,
        y: f64,
        error: PresetError,
    },
    #[error("the grid has {points} points; at most {max} are allowed")]
    TooManyPoints { points: u128, max: usize },
    #[error("bad shard `{spec}`: {reason} (expected K/N with 0 <= K < N, e.g. 0/4)")]
    BadShard { spec: String, reason: String },
    #[error("cannot start {threads} worker threads: {reason}")]
    ThreadPool { threads: usize, reason: String },
}
