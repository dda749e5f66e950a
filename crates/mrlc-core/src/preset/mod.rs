//! Presets: the complete parameter set of a model as TOML, validated where it
//! enters. The built-in `paper` preset (model.md §9) is embedded from
//! `presets/paper.toml`, each value's source beside it.

mod controller_table;
mod key;
mod load_table;
mod parameters;
mod tree;

pub use controller_table::AntiWindupKind;
pub use key::{Key, KeyInfo, Setting, SettingValue, Tied, ValueKind, KEYS};
pub use load_table::{LoadTable, DEFAULT_GRAVITY_OFFSET_RAD};
pub use parameters::{
    annotated_values, AnnotatedValue, Link, Preset, PresetError, BUILTIN, PAPER_RIG_TOML,
    PAPER_TOML,
};
