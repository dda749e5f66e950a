//! `mrlc.Preset`: a parameter set of the one key vocabulary
//! (`mrlc_core::preset`), with the settings applied to it recorded for the
//! reports' provenance, as the CLI records its `--set` flags.

use crate::errors::OrRaise;
use mrlc_core::preset::{Key, Setting, SettingValue, ValueKind};
use mrlc_core::report::Provenance;
use pyo3::exceptions::{PyFileNotFoundError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyMapping, PyString};

/// A full parameter set: the model's values and the gains. Start from
/// `Preset.paper()`, `Preset.builtin("paper-rig")` or `Preset.load(...)`;
/// change values with `set` (in place) or `with_values` (a copy). Every
/// change is validated at once and recorded in `settings`, which every
/// report names next to the preset (as the CLI's `--set`).
#[pyclass(module = "mrlc", from_py_object)]
#[derive(Clone)]
pub struct Preset {
    pub(crate) preset: mrlc_core::Preset,
    pub(crate) settings: Vec<String>,
}

impl Preset {
    fn of(preset: mrlc_core::Preset) -> Preset {
        Preset {
            preset,
            settings: Vec::new(),
        }
    }

    /// The provenance of `preset` (this preset with other gains, say).
    pub fn provenance(&self, preset: &mrlc_core::Preset) -> Provenance {
        Provenance::new(preset, self.settings.clone())
    }

    /// This preset with kp and kd replaced where given, validated.
    pub fn with_gains(&self, kp: Option<f64>, kd: Option<f64>) -> PyResult<mrlc_core::Preset> {
        let c = &self.preset.controller;
        self.preset
            .with_gains(kp.unwrap_or(c.kp_a_per_rad), kd.unwrap_or(c.kd_a_s_per_rad))
            .or_raise()
    }

    /// The settings of `values` (a mapping or an iterable of pairs), parsed.
    fn parse_settings(values: &Bound<'_, PyAny>) -> PyResult<Vec<Setting>> {
        let pairs = match values.cast::<PyMapping>() {
            Ok(mapping) => mapping.items()?.into_any(),
            Err(_) => values.clone(),
        };
        pairs
            .try_iter()?
            .map(|pair| {
                let (key, value): (String, Bound<'_, PyAny>) = pair?.extract()?;
                setting(&key, &value)
            })
            .collect()
    }

    /// Applies `settings` in order, validated once, recording them.
    fn apply(&self, settings: &[Setting]) -> PyResult<Preset> {
        let preset = self.preset.with_settings(settings).or_raise()?;
        let mut recorded = self.settings.clone();
        recorded.extend(settings.iter().map(ToString::to_string));
        Ok(Preset {
            preset,
            settings: recorded,
        })
    }
}

/// What `Preset.__reduce__` returns: the restoring function and its
/// arguments (the TOML text and the settings).
type Reduced<'py> = (Bound<'py, PyAny>, (String, Vec<String>));

/// One setting from a Python key and value (a number, a word for the
/// yield-stress law, or `None` to leave an optional value out).
fn setting(key: &str, value: &Bound<'_, PyAny>) -> PyResult<Setting> {
    let parsed: Key = key.parse().or_raise()?;
    if value.is_none() {
        return Ok(Setting {
            key: parsed,
            value: SettingValue::Absent,
        });
    }
    if value.is_instance_of::<PyBool>() {
        return Err(PyTypeError::new_err(format!(
            "{key}: a bool is not a preset value (give a number)"
        )));
    }
    if let Ok(text) = value.cast::<PyString>() {
        return format!("{key}={}", text.to_cow()?).parse().or_raise();
    }
    let is_list = matches!(&parsed, Key::Value(info) if info.kind == ValueKind::List);
    if let (true, Ok(numbers)) = (is_list, value.extract::<Vec<f64>>()) {
        // A list of coefficients (controller.numerator, controller.denominator).
        return Ok(Setting {
            key: parsed,
            value: SettingValue::Numbers(numbers),
        });
    }
    let number: f64 = value.extract().map_err(|_| {
        PyTypeError::new_err(format!(
            "{key}: expected a number (a word for a kind or law, a list for coefficients), got {}",
            value
                .get_type()
                .name()
                .map_or("?".into(), |n| n.to_string())
        ))
    })?;
    Ok(Setting {
        key: parsed,
        value: SettingValue::Number(number),
    })
}

#[pymethods]
impl Preset {
    /// The built-in `paper` preset (docs/model.md: every value's source).
    #[staticmethod]
    fn paper() -> Preset {
        Preset::of(mrlc_core::Preset::paper())
    }

    /// A built-in preset by name: `paper` or `paper-rig` (the paper's 1 kHz
    /// rig, a sampled loop; model.md §11).
    #[staticmethod]
    fn builtin(name: &str) -> PyResult<Preset> {
        Ok(Preset::of(mrlc_core::Preset::builtin(name).or_raise()?))
    }

    /// A preset from a TOML file (a `str` path or `os.PathLike`) or from
    /// TOML text (a `str` with a newline or `=`), validated.
    #[staticmethod]
    fn load(source: &Bound<'_, PyAny>) -> PyResult<Preset> {
        let text = match source.cast::<PyString>() {
            Ok(s) if s.to_cow()?.contains(['\n', '=']) => s.to_cow()?.into_owned(),
            _ => {
                let path: std::path::PathBuf = source.extract()?;
                std::fs::read_to_string(&path).map_err(|e| {
                    PyFileNotFoundError::new_err(format!(
                        "cannot read the preset file {}: {e}",
                        path.display()
                    ))
                })?
            }
        };
        Ok(Preset::of(
            mrlc_core::Preset::from_toml_str(&text).or_raise()?,
        ))
    }

    /// The preset's name.
    #[getter]
    fn name(&self) -> &str {
        &self.preset.name
    }

    /// The settings applied since it was loaded, `key=value`, in order.
    #[getter]
    fn settings(&self) -> Vec<String> {
        self.settings.clone()
    }

    /// kp, A/rad.
    #[getter]
    fn kp(&self) -> f64 {
        self.preset.controller.kp_a_per_rad
    }

    /// kd, A·s/rad.
    #[getter]
    fn kd(&self) -> f64 {
        self.preset.controller.kd_a_s_per_rad
    }

    /// The value of `key` (any key of `mrlc.keys()`), in its unit.
    fn get(&self, key: &str) -> PyResult<f64> {
        let key: Key = key.parse().or_raise()?;
        key.get(&self.preset).or_raise()
    }

    /// Sets `key` to `value` in place (validated; on error nothing changes)
    /// and returns this preset, so calls chain.
    fn set<'py>(
        mut slf: PyRefMut<'py, Self>,
        key: &str,
        value: &Bound<'py, PyAny>,
    ) -> PyResult<PyRefMut<'py, Self>> {
        let changed = slf.apply(&[setting(key, value)?])?;
        *slf = changed;
        Ok(slf)
    }

    /// A copy with every value of `values` (a dict, or pairs) applied in
    /// order and validated once, so tied and dependent values may come
    /// together (`{"fluid.yield_stress.law": "tanh",
    /// "fluid.yield_stress.saturation_pa": 50e3}`).
    fn with_values(&self, values: &Bound<'_, PyAny>) -> PyResult<Preset> {
        self.apply(&Preset::parse_settings(values)?)
    }

    /// A copy.
    fn copy(&self) -> Preset {
        self.clone()
    }

    /// The preset as TOML (loadable with `Preset.load`; without the
    /// built-in file's comments).
    fn to_toml(&self) -> String {
        self.preset.to_toml_string()
    }

    /// Pickling: the values as TOML and the settings' record.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Reduced<'py>> {
        let restore = slf.get_type().getattr("_restore")?;
        let this = slf.borrow();
        Ok((restore, (this.to_toml(), this.settings.clone())))
    }

    /// The inverse of `__reduce__`.
    #[staticmethod]
    fn _restore(toml: &str, settings: Vec<String>) -> PyResult<Preset> {
        Ok(Preset {
            preset: mrlc_core::Preset::from_toml_str(toml).or_raise()?,
            settings,
        })
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .extract::<PyRef<'_, Preset>>()
            .is_ok_and(|o| o.preset == self.preset)
    }

    fn __repr__(&self) -> String {
        let mut text = format!(
            "Preset('{}', kp={} A/rad, kd={} A·s/rad",
            self.preset.name,
            self.kp(),
            self.kd()
        );
        if !self.settings.is_empty() {
            text += &format!(", settings={:?}", self.settings);
        }
        text + ")"
    }
}

/// Every key of the one vocabulary: a list of dicts with `key`, `unit`
/// and `meaning` (the rows of `mrlc preset keys`).
#[pyfunction]
pub fn keys(py: Python<'_>) -> PyResult<Vec<Bound<'_, PyDict>>> {
    Key::all()
        .iter()
        .map(|key| {
            let row = PyDict::new(py);
            row.set_item("key", key.name())?;
            row.set_item("unit", key.unit())?;
            row.set_item("meaning", key.description())?;
            Ok(row)
        })
        .collect()
}
