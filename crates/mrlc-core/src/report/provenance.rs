//! Where a report's numbers come from: the preset and what was set on it.

use crate::preset::Preset;
use serde::{Deserialize, Serialize};

/// Which preset a report is of: its name and the `key=value` settings
/// applied on top of it (the CLI's `--set`, in order).
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Provenance {
    /// The preset's name.
    pub preset: String,
    /// The settings applied to it, `key=value`.
    pub settings: Vec<String>,
}

impl Provenance {
    /// The provenance of `preset` with `settings` applied.
    pub fn new(preset: &Preset, settings: Vec<String>) -> Provenance {
        Provenance {
            preset: preset.name.clone(),
            settings,
        }
    }
}
