//! One request per command: what a front end asks the library for, as
//! one serde struct with a documented `Default` (the one place each
//! default lives), a `validate` that refuses out-of-range values with the
//! library's `OutOfRange` (field, value, allowed), and its conversion to
//! the library's options. The CLI's flags, the Python keywords and the
//! web API's query all build these, so their names and defaults cannot
//! drift apart. Every request comes with a [`PresetChoice`] (the preset
//! and its settings); a field's serialised name carries its unit
//! (`t_end_s`), and the front ends' spellings are aliases (`t_end`, `kp`).

pub mod bound;
pub mod continuation;
pub mod design;
pub mod forms;
mod gains;
pub mod map;
pub mod names;
pub mod nyquist;
pub mod orbit;
pub mod predict;
pub mod preset;
mod ranges;
pub mod reference;
pub mod simulate;

pub use bound::BoundRequest;
pub use continuation::ContinueRequest;
pub use design::DesignRequest;
pub use forms::{AxisSpec, RangeSpec};
pub use gains::at_gains;
pub use map::MapRequest;
pub use nyquist::NyquistRequest;
pub use orbit::OrbitRequest;
pub use predict::PredictRequest;
pub use preset::PresetChoice;
pub use ranges::uncertain_ranges;
pub use simulate::SimulateRequest;

#[cfg(test)]
mod tests;
