//! The one vocabulary of preset values: every place that names a value of a
//! preset (map axes, continuation parameters, `--set`, fits, ranges) parses
//! a [`Key`] here, reads it with [`Key::get`] and writes it with
//! [`Preset::with`] or [`Preset::with_settings`].
//!
//! A key is one of
//! * the gains' aliases `kp` (`controller.kp_a_per_rad`) and `kd`
//!   (`controller.kd_a_s_per_rad`);
//! * any value of the preset TOML by its full key (`section.name`, see
//!   [`KEYS`]), including the optional ones (`controller.current_limit_a`,
//!   `fluid.yield_stress.saturation_pa` of the tanh law);
//! * a **tied key** that sets several values the way a designer thinks of
//!   them ([`Tied`]).
//!
//! ```
//! use mrlc_core::preset::{Key, Preset};
//!
//! let tau: Key = "magnetic.time_constant_s".parse()?;
//! let paper = Preset::paper();
//! let faster = paper.with(&tau, 0.05)?;
//! assert_eq!(faster.magnetic.lambda1_per_s, 20.0);
//! assert_eq!(faster.magnetic.lambda2_per_s, 20.0);
//! // c scaled with λ: the same torque per ampere (k_T ∝ c/λ).
//! let ratio = |p: &Preset| p.magnetic.c1_per_m_s / p.magnetic.lambda1_per_s;
//! assert!((ratio(&faster) / ratio(&paper) - 1.0).abs() < 1e-12);
//! # Ok::<(), mrlc_core::PresetError>(())
//! ```

use super::parameters::{Preset, PresetError};
use crate::validate::{check, positive};
use std::fmt;
use std::str::FromStr;

/// What kind of value a preset key holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ValueKind {
    /// A real number.
    Real,
    /// A whole number (a count).
    Count,
    /// A word (the yield-stress law's name, the controller's kind).
    Text,
    /// A list of real numbers (a transfer function's coefficients), as
    /// `a,b,c` on the command line.
    List,
}

/// A value of the preset TOML: its full key, unit and meaning.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct KeyInfo {
    /// Full TOML key, `section.name`.
    pub key: &'static str,
    /// What the value holds.
    pub kind: ValueKind,
    /// The unit, in words ("" for dimensionless values and words).
    pub unit: &'static str,
    /// What the value means.
    pub meaning: &'static str,
    /// Whether a preset may leave it out (`KEY=none` removes it).
    pub optional: bool,
}

const fn info(key: &'static str, unit: &'static str, meaning: &'static str) -> KeyInfo {
    KeyInfo {
        key,
        kind: ValueKind::Real,
        unit,
        meaning,
        optional: false,
    }
}

/// An optional word.
const fn text(key: &'static str, meaning: &'static str) -> KeyInfo {
    KeyInfo {
        key,
        kind: ValueKind::Text,
        unit: "",
        meaning,
        optional: true,
    }
}

/// The same key, one a preset may leave out.
const fn optional(info: KeyInfo) -> KeyInfo {
    KeyInfo {
        optional: true,
        ..info
    }
}

/// Every value a preset can hold, in file order (a test holds this table
/// against the `paper` preset's TOML).
pub const KEYS: &[KeyInfo] = &[
    KeyInfo {
        key: "clutch.output_disks",
        kind: ValueKind::Count,
        unit: "",
        meaning: "N, output disks per clutch",
        optional: false,
    },
    info(
        "clutch.inner_radius_m",
        "m",
        "R1, inner radius of the fluid annulus",
    ),
    info(
        "clutch.outer_radius_m",
        "m",
        "R2, outer radius of the fluid annulus",
    ),
    info("clutch.gap_m", "m", "l_f, fluid gap"),
    info("fluid.viscosity_pa_s", "Pa·s", "η, post-yield viscosity"),
    info(
        "fluid.pre_yield_viscosity_pa_s",
        "Pa·s",
        "η_r, pre-yield viscosity",
    ),
    KeyInfo {
        key: "fluid.yield_stress.law",
        kind: ValueKind::Text,
        unit: "",
        meaning: "yield-stress law: linear or tanh",
        optional: false,
    },
    info(
        "fluid.yield_stress.slope_pa_per_a_m",
        "Pa/(A/m)",
        "ν, yield stress per field at H = 0",
    ),
    optional(info(
        "fluid.yield_stress.saturation_pa",
        "Pa",
        "τ_sat, the tanh law's saturation (tanh only)",
    )),
    info(
        "magnetic.lambda1_per_s",
        "1/s",
        "λ1, field decay rate of clutch 1",
    ),
    info(
        "magnetic.lambda2_per_s",
        "1/s",
        "λ2, field decay rate of clutch 2",
    ),
    info(
        "magnetic.c1_per_m_s",
        "1/(m·s)",
        "c1, coil gain of clutch 1",
    ),
    info(
        "magnetic.c2_per_m_s",
        "1/(m·s)",
        "c2, coil gain of clutch 2",
    ),
    info(
        "link.shaft_inertia_kg_m2",
        "kg·m²",
        "inertia of the actuator shaft",
    ),
    info("link.link_inertia_kg_m2", "kg·m²", "inertia of the link"),
    info(
        "link.viscous_friction_n_m_s",
        "N·m·s",
        "b, viscous friction of the link",
    ),
    info("link.gear_ratio", "", "G, clutch speed per link speed"),
    info(
        "motor.speed_rad_s",
        "rad/s",
        "θ̇_m, speed of each clutch input",
    ),
    text(
        "controller.kind",
        "the control law: pd, pid, lead_lag or transfer_function (absent: pd)",
    ),
    info("controller.kp_a_per_rad", "A/rad", "kp, proportional gain"),
    info(
        "controller.kd_a_s_per_rad",
        "A·s/rad",
        "kd, derivative gain",
    ),
    optional(info(
        "controller.ki_a_per_rad_s",
        "A/(rad·s)",
        "ki, integral gain (pid)",
    )),
    optional(info(
        "controller.setpoint_weight",
        "",
        "b_sp, the proportional term's set-point weight in [0, 1] (pid; absent: 1)",
    )),
    optional(info(
        "controller.derivative_filter_s",
        "s",
        "T_f, the derivative filter's time constant (pid; absent: none)",
    )),
    optional(info(
        "controller.derivative_filter_n",
        "",
        "N, the derivative filter as T_f = kd/(kp·N) (pid; instead of T_f)",
    )),
    text(
        "controller.anti_windup",
        "a pid's anti-windup: none, back_calculation or clamping (absent: none)",
    ),
    optional(info(
        "controller.tracking_time_s",
        "s",
        "T_t, the back-calculation's tracking time (pid)",
    )),
    optional(info(
        "controller.lead_gain",
        "",
        "k_c, the lead–lag network's gain (lead_lag; absent: 1)",
    )),
    optional(info(
        "controller.lead_zero_s",
        "s",
        "T_z, the lead–lag's zero time constant (lead_lag)",
    )),
    optional(info(
        "controller.lead_pole_s",
        "s",
        "T_p, the lead–lag's pole time constant (lead_lag)",
    )),
    KeyInfo {
        key: "controller.numerator",
        kind: ValueKind::List,
        unit: "",
        meaning: "C's numerator, highest power first (transfer_function)",
        optional: true,
    },
    KeyInfo {
        key: "controller.denominator",
        kind: ValueKind::List,
        unit: "",
        meaning: "C's denominator, highest power first (transfer_function)",
        optional: true,
    },
    text(
        "controller.domain",
        "whether the transfer function is C(s) (s) or C(z) (z; sampled loops) (absent: s)",
    ),
    text(
        "controller.discretisation",
        "how a continuous law is discretised on a sampled loop: tustin, zoh or matched (absent: tustin)",
    ),
    text(
        "controller.unstable_poles",
        "refuse or allow a controller pole in the right half-plane (absent: refuse)",
    ),
    optional(info(
        "controller.current_limit_a",
        "A",
        "largest current magnitude (absent: none)",
    )),
    optional(info(
        "controller.sample_period_s",
        "s",
        "Ts, the controller's sample period (absent: continuous)",
    )),
    optional(info(
        "controller.delay_s",
        "s",
        "d, computation and transport delay of a sampled controller (absent: 0)",
    )),
    KeyInfo {
        key: "controller.velocity",
        kind: ValueKind::Text,
        unit: "",
        meaning: "a sampled controller's velocity: model or difference (absent: model)",
        optional: true,
    },
    optional(info(
        "controller.velocity_filter_hz",
        "Hz",
        "f_c, low-pass on a sampled controller's velocity (absent: none)",
    )),
    KeyInfo {
        key: "encoder.counts_per_rev",
        kind: ValueKind::Count,
        unit: "",
        meaning: "encoder counts per revolution (absent: exact position)",
        optional: true,
    },
    optional(info(
        "driver.bandwidth_hz",
        "Hz",
        "f_drv, first-order lag of the coil current (absent: none)",
    )),
    optional(info(
        "load.gravity_moment_n_m",
        "N·m",
        "m·g·l_c, the gravity load's largest torque (model.md §13; absent: no gravity)",
    )),
    optional(info(
        "load.gravity_offset_rad",
        "rad",
        "θ_0, the angle of θ = 0 from hanging down (absent: π/2, a horizontal arm at θ = 0)",
    )),
    optional(info(
        "load.wall_position_rad",
        "rad",
        "θ_w, a one-sided wall the link presses into beyond it (absent: no wall)",
    )),
    optional(info(
        "load.wall_stiffness_n_m_per_rad",
        "N·m/rad",
        "k_w, the wall's stiffness (needed with a wall)",
    )),
    optional(info(
        "load.wall_damping_n_m_s_per_rad",
        "N·m·s/rad",
        "b_w, the wall's damping in contact (absent: 0)",
    )),
    optional(info(
        "load.coulomb_friction_n_m",
        "N·m",
        "F_c, Coulomb friction on the link while it slides (absent: no friction but b)",
    )),
    optional(info(
        "load.stiction_n_m",
        "N·m",
        "F_s ≥ F_c, the largest torque the stuck link resists (absent: F_c)",
    )),
    optional(info(
        "load.stribeck_velocity_rad_s",
        "rad/s",
        "v_s, the Stribeck speed over which friction falls from F_s to F_c (absent: at once)",
    )),
];

/// A key that sets several values at once.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Tied {
    /// `magnetic.lambda_per_s`, 1/s: λ1 = λ2 = the value (c unchanged, so
    /// k_T ∝ c/λ changes with it).
    LambdaPerS,
    /// `magnetic.c_per_m_s`, 1/(m·s): c1 = c2 = the value.
    CPerMS,
    /// `magnetic.time_constant_s`, s: τ_T, λ1 = λ2 = 1/τ_T with c1, c2
    /// scaled so that each clutch's k_T ∝ c/λ is unchanged ("a faster
    /// magnetic circuit, same torque per amp").
    TimeConstantS,
}

impl Tied {
    /// Every tied key.
    pub const ALL: [Tied; 3] = [Tied::LambdaPerS, Tied::CPerMS, Tied::TimeConstantS];

    /// Its name.
    pub fn name(&self) -> &'static str {
        match self {
            Tied::LambdaPerS => "magnetic.lambda_per_s",
            Tied::CPerMS => "magnetic.c_per_m_s",
            Tied::TimeConstantS => "magnetic.time_constant_s",
        }
    }

    /// Its unit.
    pub fn unit(&self) -> &'static str {
        match self {
            Tied::LambdaPerS => "1/s",
            Tied::CPerMS => "1/(m·s)",
            Tied::TimeConstantS => "s",
        }
    }

    /// What it sets, in words.
    pub fn meaning(&self) -> &'static str {
        match self {
            Tied::LambdaPerS => "λ1 = λ2 = value",
            Tied::CPerMS => "c1 = c2 = value",
            Tied::TimeConstantS => "τ_T: λ1 = λ2 = 1/value, c scaled so k_T is unchanged",
        }
    }

    /// Its value in `preset`: defined only where the two clutches agree.
    fn get(&self, preset: &Preset) -> Result<f64, PresetError> {
        let m = &preset.magnetic;
        let (a, b) = match self {
            Tied::LambdaPerS | Tied::TimeConstantS => (m.lambda1_per_s, m.lambda2_per_s),
            Tied::CPerMS => (m.c1_per_m_s, m.c2_per_m_s),
        };
        if a != b {
            return Err(PresetError::UntiedValues {
                key: self.name().to_string(),
                first: a,
                second: b,
            });
        }
        Ok(match self {
            Tied::TimeConstantS => 1.0 / a,
            _ => a,
        })
    }

    /// Sets the values it ties in `preset` (not yet validated).
    fn set(&self, preset: &mut Preset, value: f64) -> Result<(), PresetError> {
        let m = &mut preset.magnetic;
        match self {
            Tied::LambdaPerS => (m.lambda1_per_s, m.lambda2_per_s) = (value, value),
            Tied::CPerMS => (m.c1_per_m_s, m.c2_per_m_s) = (value, value),
            Tied::TimeConstantS => {
                let lambda = 1.0 / positive(self.name(), value, "s")?;
                m.c1_per_m_s *= lambda / m.lambda1_per_s;
                m.c2_per_m_s *= lambda / m.lambda2_per_s;
                (m.lambda1_per_s, m.lambda2_per_s) = (lambda, lambda);
            }
        }
        Ok(())
    }
}

/// The name of one preset value (see the module docs).
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Key {
    /// kp, A/rad (`controller.kp_a_per_rad`).
    Kp,
    /// kd, A·s/rad (`controller.kd_a_s_per_rad`).
    Kd,
    /// Any other value of the preset TOML, by its entry in [`KEYS`].
    Value(&'static KeyInfo),
    /// A tied key.
    Tied(Tied),
}

impl Key {
    /// The name as specs and messages use it: `kp`, `kd`, or the full key.
    pub fn name(&self) -> &'static str {
        match self {
            Key::Kp => "kp",
            Key::Kd => "kd",
            Key::Value(info) => info.key,
            Key::Tied(t) => t.name(),
        }
    }

    /// The full key: the aliases' TOML keys (`controller.kp_a_per_rad`),
    /// otherwise the name.
    pub fn path(&self) -> &'static str {
        match self {
            Key::Kp => "controller.kp_a_per_rad",
            Key::Kd => "controller.kd_a_s_per_rad",
            other => other.name(),
        }
    }

    /// The column name in tables: the quantity with its unit
    /// (`kp_a_per_rad`, `kd_a_s_per_rad`, or the full key, which carries its
    /// unit already).
    pub fn column(&self) -> &'static str {
        match self {
            Key::Kp => "kp_a_per_rad",
            Key::Kd => "kd_a_s_per_rad",
            other => other.name(),
        }
    }

    /// What the key means, as `mrlc preset keys` and `mrlc.keys()` list
    /// it: the value's meaning, whether it is a word, and whether
    /// `KEY=none` may leave it out.
    pub fn description(&self) -> String {
        match self {
            Key::Kp | Key::Kd => format!("alias of {}", self.path()),
            Key::Tied(t) => format!("tied: {}", t.meaning()),
            Key::Value(info) => {
                let word = match info.kind {
                    ValueKind::Text => " (a word)",
                    ValueKind::List => " (a list: a,b,c)",
                    _ => "",
                };
                let optional = if info.optional {
                    "; KEY=none leaves it out"
                } else {
                    ""
                };
                format!("{}{word}{optional}", info.meaning)
            }
        }
    }

    /// The unit in words ("" for dimensionless values).
    pub fn unit(&self) -> &'static str {
        match self {
            Key::Kp => "A/rad",
            Key::Kd => "A·s/rad",
            Key::Value(info) => info.unit,
            Key::Tied(t) => t.unit(),
        }
    }

    /// Whether this key is one of the two gains.
    pub fn is_gain(&self) -> bool {
        matches!(self, Key::Kp | Key::Kd)
    }

    /// The value in `preset`. Refused for the law's name (not a number), for
    /// an optional value the preset does not hold, and for a tied key whose
    /// two values differ.
    pub fn get(&self, preset: &Preset) -> Result<f64, PresetError> {
        match self {
            Key::Kp => Ok(preset.controller.kp_a_per_rad),
            Key::Kd => Ok(preset.controller.kd_a_s_per_rad),
            Key::Tied(t) => t.get(preset),
            Key::Value(info) => {
                let tree = preset.tree()?;
                match super::tree::leaf(&tree, info.key) {
                    Some(toml::Value::Float(v)) => Ok(*v),
                    Some(toml::Value::Integer(v)) => Ok(*v as f64),
                    Some(_) => Err(PresetError::NotNumeric {
                        key: info.key.to_string(),
                    }),
                    None => Err(PresetError::Absent {
                        key: info.key.to_string(),
                    }),
                }
            }
        }
    }

    /// Every key a user can name, for listings: the aliases, the tied keys,
    /// then [`KEYS`].
    pub fn all() -> Vec<Key> {
        let mut keys = vec![Key::Kp, Key::Kd];
        keys.extend(Tied::ALL.map(Key::Tied));
        keys.extend(KEYS.iter().map(Key::Value));
        keys
    }
}

impl FromStr for Key {
    type Err = PresetError;

    fn from_str(name: &str) -> Result<Key, PresetError> {
        let name = name.trim();
        match name {
            "kp" | "controller.kp_a_per_rad" => return Ok(Key::Kp),
            "kd" | "controller.kd_a_s_per_rad" => return Ok(Key::Kd),
            _ => {}
        }
        if let Some(t) = Tied::ALL.into_iter().find(|t| t.name() == name) {
            return Ok(Key::Tied(t));
        }
        KEYS.iter()
            .find(|info| info.key == name)
            .map(Key::Value)
            .ok_or_else(|| PresetError::UnknownKey {
                key: name.to_string(),
            })
    }
}

impl fmt::Display for Key {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// One `KEY=VALUE` assignment, as `--set` takes it.
#[derive(Debug, Clone, PartialEq)]
pub struct Setting {
    /// The key.
    pub key: Key,
    /// The value: a number, or a word for [`ValueKind::Text`] keys.
    pub value: SettingValue,
}

/// The value of a [`Setting`].
#[derive(Debug, Clone, PartialEq)]
pub enum SettingValue {
    /// A number (every key but the law's name).
    Number(f64),
    /// A word (the law's name).
    Text(String),
    /// A list of numbers (a transfer function's coefficients).
    Numbers(Vec<f64>),
    /// `none`: leave an optional value out (the sampled loop's elements,
    /// the current limit, the tanh law's saturation).
    Absent,
}

impl FromStr for Setting {
    type Err = PresetError;

    fn from_str(text: &str) -> Result<Setting, PresetError> {
        let bad = |reason: &str| PresetError::BadSetting {
            text: text.to_string(),
            reason: reason.to_string(),
        };
        let (key, value) = text
            .split_once('=')
            .ok_or_else(|| bad("expected KEY=VALUE"))?;
        let key: Key = key.parse()?;
        let value = value.trim();
        if value == "none" {
            return Ok(Setting {
                key,
                value: SettingValue::Absent,
            });
        }
        let value = match key {
            Key::Value(KeyInfo {
                kind: ValueKind::Text,
                ..
            }) => SettingValue::Text(value.to_string()),
            Key::Value(KeyInfo {
                kind: ValueKind::List,
                ..
            }) => SettingValue::Numbers(
                value
                    .split(',')
                    .map(|x| x.trim().parse())
                    .collect::<Result<_, _>>()
                    .map_err(|_| bad("the value is not a list of numbers (a,b,c)"))?,
            ),
            _ => SettingValue::Number(
                value
                    .parse()
                    .map_err(|_| bad("the value is not a number"))?,
            ),
        };
        Ok(Setting { key, value })
    }
}

impl fmt::Display for Setting {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.value {
            SettingValue::Number(v) => {
                write!(f, "{}={}", self.key, crate::validate::number(*v))
            }
            SettingValue::Text(t) => write!(f, "{}={t}", self.key),
            SettingValue::Numbers(v) => {
                let list: Vec<String> = v.iter().map(|x| crate::validate::number(*x)).collect();
                write!(f, "{}={}", self.key, list.join(","))
            }
            SettingValue::Absent => write!(f, "{}=none", self.key),
        }
    }
}

impl Preset {
    /// The same preset with `key` set to `value`, validated.
    ///
    /// ```
    /// use mrlc_core::preset::{Key, Preset};
    ///
    /// let p = Preset::paper().with(&"magnetic.lambda_per_s".parse()?, 20.0)?;
    /// assert_eq!((p.magnetic.lambda1_per_s, p.magnetic.lambda2_per_s), (20.0, 20.0));
    /// let err = Preset::paper().with(&Key::Kd, -1.0).unwrap_err();
    /// assert!(err.to_string().contains("controller.kd_a_s_per_rad = -1"));
    /// # Ok::<(), mrlc_core::PresetError>(())
    /// ```
    pub fn with(&self, key: &Key, value: f64) -> Result<Preset, PresetError> {
        self.with_settings(&[Setting {
            key: key.clone(),
            value: SettingValue::Number(value),
        }])
    }

    /// The same preset with every setting applied in order, validated once
    /// at the end. Consecutive values of the TOML are applied together, so
    /// `fluid.yield_stress.law=tanh` may come just before the
    /// `fluid.yield_stress.saturation_pa` it needs.
    pub fn with_settings(&self, settings: &[Setting]) -> Result<Preset, PresetError> {
        let mut preset = self.clone();
        let mut pending: Option<toml::Table> = None;
        for setting in settings {
            match &setting.key {
                Key::Value(info) => {
                    let tree = match &mut pending {
                        Some(tree) => tree,
                        None => pending.insert(preset.tree()?),
                    };
                    match setting.value {
                        SettingValue::Absent => {
                            removable(info, setting)?;
                            super::tree::remove_leaf(tree, info.key);
                        }
                        _ => {
                            super::tree::set_leaf(tree, info.key, leaf_value(info, &setting.value)?)
                        }
                    }
                }
                key => {
                    if let Some(tree) = pending.take() {
                        preset = Preset::from_tree_unvalidated(tree)?;
                    }
                    if setting.value == SettingValue::Absent {
                        return Err(cannot_leave_out(key.name(), setting));
                    }
                    let value = number(key, &setting.value)?;
                    match key {
                        Key::Kp => preset.controller.kp_a_per_rad = value,
                        Key::Kd => preset.controller.kd_a_s_per_rad = value,
                        Key::Tied(t) => t.set(&mut preset, value)?,
                        Key::Value(_) => unreachable!("handled above"),
                    }
                }
            }
        }
        if let Some(tree) = pending {
            preset = Preset::from_tree_unvalidated(tree)?;
        }
        preset.validate()?;
        Ok(preset)
    }
}

fn number(key: &Key, value: &SettingValue) -> Result<f64, PresetError> {
    match value {
        SettingValue::Number(x) => Ok(*x),
        SettingValue::Text(_) | SettingValue::Numbers(_) | SettingValue::Absent => {
            Err(PresetError::NotNumeric {
                key: key.name().to_string(),
            })
        }
    }
}

/// Refuses `KEY=none` for a value every preset needs.
fn removable(info: &KeyInfo, setting: &Setting) -> Result<(), PresetError> {
    if info.optional {
        return Ok(());
    }
    Err(cannot_leave_out(info.key, setting))
}

fn cannot_leave_out(key: &str, setting: &Setting) -> PresetError {
    PresetError::BadSetting {
        text: setting.to_string(),
        reason: format!(
            "{key} cannot be left out (`none` removes only the optional values: {})",
            KEYS.iter()
                .filter(|k| k.optional)
                .map(|k| k.key)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// The TOML value a setting writes at a key of [`KEYS`].
fn leaf_value(info: &'static KeyInfo, value: &SettingValue) -> Result<toml::Value, PresetError> {
    let key = Key::Value(info);
    Ok(match (info.kind, value) {
        (ValueKind::Text, SettingValue::Text(t)) => toml::Value::String(t.clone()),
        (ValueKind::List, SettingValue::Numbers(v)) => {
            toml::Value::Array(v.iter().map(|x| toml::Value::Float(*x)).collect())
        }
        (ValueKind::Count, v) => {
            let x = number(&key, v)?;
            check(
                info.key,
                x,
                x.fract() == 0.0 && x.abs() < 1e15,
                "a whole number",
            )?;
            toml::Value::Integer(x as i64)
        }
        (_, v) => toml::Value::Float(number(&key, v)?),
    })
}
