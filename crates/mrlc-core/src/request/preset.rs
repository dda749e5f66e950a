//! Which preset a request is about: a name and the settings applied on
//! top of it, in order (the CLI's `--preset`/`--set`, the API's
//! `preset=`/`set=`). Every request of a front end comes with one.

use crate::preset::{PresetError, Setting};
use crate::Preset;
use serde::{Deserialize, Serialize};

/// A preset by name and the `KEY=VALUE` settings on top of it.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
#[non_exhaustive]
pub struct PresetChoice {
    /// A built-in preset (`paper`, `paper-rig`), or a name the front end
    /// knows (an uploaded preset's id). Default: none, the front end's
    /// own start (the CLI's and Python's `paper`, the server's start preset).
    pub preset: Option<String>,
    /// `KEY=VALUE` settings (any key of `mrlc preset keys`; `KEY=none`
    /// leaves an optional value out), applied in order after the preset
    /// and recorded in every report. Default: none.
    #[serde(rename = "set", alias = "settings")]
    pub settings: Vec<String>,
}

impl PresetChoice {
    /// The settings, parsed (the key checked against the vocabulary).
    pub fn parsed_settings(&self) -> Result<Vec<Setting>, PresetError> {
        self.settings.iter().map(|s| s.parse()).collect()
    }

    /// `base` with `base_settings` (those it already carries) and then
    /// these settings applied in order, validated once; with every setting
    /// applied, `key=value`, for the report's provenance.
    pub fn apply(
        &self,
        base: &Preset,
        base_settings: &[Setting],
    ) -> Result<(Preset, Vec<String>), PresetError> {
        let mut settings = base_settings.to_vec();
        settings.extend(self.parsed_settings()?);
        let preset = base.with_settings(&settings)?;
        Ok((preset, settings.iter().map(ToString::to_string).collect()))
    }
}
