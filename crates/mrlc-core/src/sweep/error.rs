//! Why a sweep was refused.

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
