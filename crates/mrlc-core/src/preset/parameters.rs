//! The preset: every value of a model, as TOML with each value's source,
//! validated where it enters, and the model built from it.

use super::controller_table::ControllerTable;
use super::load_table::LoadTable;
use crate::model::clock::{Clock, Driver, Encoder};
use crate::model::{Model, Plant, MAX_GAIN};
use crate::physics::actuator::{Actuator, Motor};
use crate::physics::clutch::{Clutch, ClutchGeometry};
use crate::physics::fluid::{FluidModel, YieldStressLaw};
use crate::physics::magnetic::MagneticCircuit;
use crate::validate::{at_most, check, non_negative, positive, OutOfRange};
use serde::{Deserialize, Serialize};

/// Text of the built-in `paper` preset.
pub const PAPER_TOML: &str = include_str!("../../presets/paper.toml");

/// Text of the built-in `paper-rig` preset: `paper` plus the rig's sampled
/// loop (model.md §11).
pub const PAPER_RIG_TOML: &str = include_str!("../../presets/paper-rig.toml");

/// Names of the built-in presets.
pub const BUILTIN: &[&str] = &["paper", "paper-rig"];

/// A `key = value  # note` line of a preset file: the value as written and
/// the note beside it (the source of the value, in the built-in presets).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AnnotatedValue {
    /// Full TOML key, e.g. `clutch.inner_radius_m`.
    pub key: String,
    /// The value as written in the file.
    pub value: String,
    /// The comment after the value, without the `#`.
    pub note: String,
}

/// The `key = value  # note` lines of a preset's TOML text, in file order,
/// with their section prefixes: the provenance table of a preset.
pub fn annotated_values(text: &str) -> Vec<AnnotatedValue> {
    let mut section = String::new();
    let mut out = Vec::new();
    for line in text.lines() {
        let line = line.trim();
        if let Some(name) = line.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
            section = name.trim().to_string();
            continue;
        }
        if line.starts_with('#') || !line.contains('=') {
            continue;
        }
        let (assignment, note) = match line.split_once(" #") {
            Some((a, n)) => (a, n.trim().to_string()),
            None => (line, String::new()),
        };
        let Some((key, value)) = assignment.split_once('=') else {
            continue;
        };
        let key = key.trim();
        out.push(AnnotatedValue {
            key: if section.is_empty() {
                key.to_string()
            } else {
                format!("{section}.{key}")
            },
            value: value.trim().to_string(),
            note,
        });
    }
    out
}

/// The link and what it adds to the actuator.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Link {
    /// Inertia of the actuator's output shaft, kg·m². Paper: 3.7e-3 (Table I).
    pub shaft_inertia_kg_m2: f64,
    /// Inertia of the robot link, kg·m². Paper: 0.13 (Sec. IV).
    pub link_inertia_kg_m2: f64,
    /// b: viscous friction, N·m·s. Paper: 0.4e-3 (Table I).
    pub viscous_friction_n_m_s: f64,
    /// G: clutch speed per link speed. Paper: 1.
    pub gear_ratio: f64,
}

/// A full parameter set (see `presets/paper.toml` for every field's meaning).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Preset {
    /// Name of the parameter set (`paper` for the built-in one).
    pub name: String,
    /// Clutch geometry (eqs. 3–6).
    pub clutch: ClutchGeometry,
    /// MR fluid (eqs. 1–2).
    pub fluid: FluidModel,
    /// Magnetic circuits (eq. 9).
    pub magnetic: MagneticCircuit,
    /// Link: inertia and viscous damping (eq. 7).
    pub link: Link,
    /// Input motor: speed and gear ratio.
    pub motor: Motor,
    /// PD gains and current limits (eq. 8).
    pub controller: ControllerTable,
    /// The position encoder of a sampled loop (absent: exact position).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub encoder: Option<Encoder>,
    /// The current driver of a sampled loop (absent: instantaneous).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub driver: Option<Driver>,
    /// What loads the link besides b (model.md §13; absent: nothing).
    #[serde(default, skip_serializing_if = "LoadTable::is_empty")]
    pub load: LoadTable,
}

/// Why a preset was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PresetError {
    #[error("unknown preset `{0}` (built in: paper, paper-rig)")]
    /// No built-in preset of this name.
    Unknown(String),
    #[error("invalid preset: {0}")]
    /// The TOML does not parse into a preset.
    Parse(String),
    #[error(transparent)]
    /// A value is out of range.
    OutOfRange(#[from] OutOfRange),
    #[error("`{key}` is not a key of the preset (keys look like `magnetic.lambda1_per_s`; `mrlc preset keys` lists them all)")]
    /// Not a key of the preset.
    UnknownKey {
        /// The key as given.
        key: String,
    },
    #[error("`{key}` is not a number")]
    /// The key names a value that is not a number.
    NotNumeric {
        /// The key as given.
        key: String,
    },
    #[error("the preset has no `{key}` (an optional value not set)")]
    /// The key names an optional value that is not set.
    Absent {
        /// The key as given.
        key: String,
    },
    #[error("`{key}` ties two values that differ here ({first} and {second}); set it, or read them one by one")]
    /// A tied key (e.g. `magnetic.lambda_per_s`) whose values differ.
    UntiedValues {
        /// The tied key.
        key: String,
        /// Its first value.
        first: f64,
        /// Its second value.
        second: f64,
    },
    #[error("bad setting `{text}`: {reason} (expected KEY=VALUE, e.g. magnetic.lambda_per_s=20)")]
    /// A setting that is not KEY=VALUE with a numeric or known value.
    BadSetting {
        /// The setting as given.
        text: String,
        /// Why it was refused.
        reason: String,
    },
}

impl Preset {
    /// The built-in `paper` preset.
    pub fn paper() -> Preset {
        Preset::from_toml_str(PAPER_TOML).expect("the embedded paper preset is valid")
    }

    /// A built-in preset by name.
    pub fn builtin(name: &str) -> Result<Preset, PresetError> {
        Preset::from_toml_str(Preset::builtin_text(name)?)
    }

    /// The TOML text of a built-in preset.
    pub fn builtin_text(name: &str) -> Result<&'static str, PresetError> {
        match name {
            "paper" => Ok(PAPER_TOML),
            "paper-rig" => Ok(PAPER_RIG_TOML),
            other => Err(PresetError::Unknown(other.to_string())),
        }
    }

    /// Parses and validates a preset.
    ///
    /// ```
    /// use mrlc_core::Preset;
    ///
    /// let text = Preset::builtin_text("paper")?;
    /// assert_eq!(Preset::from_toml_str(text)?, Preset::paper());
    /// let negative = text.replace("link_inertia_kg_m2 = ", "link_inertia_kg_m2 = -");
    /// assert!(Preset::from_toml_str(&negative).is_err());
    /// assert!(Preset::from_toml_str("name = 'x'").is_err());
    /// # Ok::<(), mrlc_core::PresetError>(())
    /// ```
    pub fn from_toml_str(text: &str) -> Result<Preset, PresetError> {
        let preset: Preset = toml::from_str(text).map_err(|e| PresetError::Parse(e.to_string()))?;
        preset.validate()?;
        Ok(preset)
    }

    /// The preset as TOML (without the comments of the built-in file).
    pub fn to_toml_string(&self) -> String {
        toml::to_string(self).expect("a preset always serialises")
    }

    /// Checks every value against its physical range.
    pub fn validate(&self) -> Result<(), PresetError> {
        self.check_clutch_and_fluid()?;
        self.check_circuit_link_and_controller()?;
        self.load.load()?;
        self.clock()?;
        self.check_upper_bounds()
    }

    /// The clutch geometry and the fluid.
    fn check_clutch_and_fluid(&self) -> Result<(), PresetError> {
        let c = &self.clutch;
        crate::validate::at_least("clutch.output_disks", c.output_disks as usize, 1)?;
        positive("clutch.inner_radius_m", c.inner_radius_m, "m")?;
        check(
            "clutch.outer_radius_m",
            c.outer_radius_m,
            c.outer_radius_m > c.inner_radius_m && c.outer_radius_m.is_finite(),
            format!(
                "> clutch.inner_radius_m = {} m and finite",
                c.inner_radius_m
            ),
        )?;
        positive("clutch.gap_m", c.gap_m, "m")?;

        let f = &self.fluid;
        non_negative("fluid.viscosity_pa_s", f.viscosity_pa_s, "Pa·s")?;
        // η_r = ∞ (Bingham) makes the clutch torque jump at zero slip, and
        // the link then sticks at θ̇_m/G (a sliding mode the integrator
        // cannot step through): refused, a large finite η_r models it.
        check(
            "fluid.pre_yield_viscosity_pa_s",
            f.pre_yield_viscosity_pa_s,
            f.pre_yield_viscosity_pa_s > f.viscosity_pa_s && f.pre_yield_viscosity_pa_s.is_finite(),
            format!(
                "> fluid.viscosity_pa_s = {} Pa·s and finite (the Bingham limit inf is not simulated: the torque jumps at zero slip; use a large finite value such as 1000·η)",
                f.viscosity_pa_s
            ),
        )?;
        match f.yield_stress {
            YieldStressLaw::Linear { slope_pa_per_a_m } => {
                non_negative(
                    "fluid.yield_stress.slope_pa_per_a_m",
                    slope_pa_per_a_m,
                    "Pa/(A/m)",
                )?;
            }
            YieldStressLaw::Tanh {
                slope_pa_per_a_m,
                saturation_pa,
            } => {
                non_negative(
                    "fluid.yield_stress.slope_pa_per_a_m",
                    slope_pa_per_a_m,
                    "Pa/(A/m)",
                )?;
                positive("fluid.yield_stress.saturation_pa", saturation_pa, "Pa")?;
            }
        }
        Ok(())
    }

    /// The magnetic circuits, the link, the motor and the controller.
    fn check_circuit_link_and_controller(&self) -> Result<(), PresetError> {
        let m = &self.magnetic;
        positive("magnetic.lambda1_per_s", m.lambda1_per_s, "1/s")?;
        positive("magnetic.lambda2_per_s", m.lambda2_per_s, "1/s")?;
        positive("magnetic.c1_per_m_s", m.c1_per_m_s, "1/(m·s)")?;
        positive("magnetic.c2_per_m_s", m.c2_per_m_s, "1/(m·s)")?;

        let l = &self.link;
        non_negative("link.shaft_inertia_kg_m2", l.shaft_inertia_kg_m2, "kg·m²")?;
        non_negative("link.link_inertia_kg_m2", l.link_inertia_kg_m2, "kg·m²")?;
        let total = l.shaft_inertia_kg_m2 + l.link_inertia_kg_m2;
        check(
            "link.shaft_inertia_kg_m2 + link.link_inertia_kg_m2",
            total,
            total > 0.0,
            "> 0 kg·m²",
        )?;
        non_negative(
            "link.viscous_friction_n_m_s",
            l.viscous_friction_n_m_s,
            "N·m·s",
        )?;
        positive("link.gear_ratio", l.gear_ratio, "")?;

        positive("motor.speed_rad_s", self.motor.speed_rad_s, "rad/s")?;

        self.controller.controller()?;
        Ok(())
    }

    /// Upper bounds far beyond any actuator, where floating point would
    /// break (a motor at 1e300 rad/s made the two clutch torques cancel to
    /// zero, kp = 1e154 overflowed kp² in the prediction).
    fn check_upper_bounds(&self) -> Result<(), PresetError> {
        let (c, f, m, l, k) = (
            &self.clutch,
            &self.fluid,
            &self.magnetic,
            &self.link,
            &self.controller,
        );
        let mut bounds: Vec<(&str, f64, f64, &str)> = vec![
            ("clutch.output_disks", f64::from(c.output_disks), 1e3, ""),
            ("clutch.outer_radius_m", c.outer_radius_m, 10.0, "m"),
            ("clutch.gap_m", c.gap_m, 0.1, "m"),
            ("fluid.viscosity_pa_s", f.viscosity_pa_s, 1e6, "Pa·s"),
            (
                "fluid.pre_yield_viscosity_pa_s",
                f.pre_yield_viscosity_pa_s,
                1e9,
                "Pa·s",
            ),
            (
                "fluid.yield_stress.slope_pa_per_a_m",
                f.yield_stress.slope_at_zero_pa_per_a_m(),
                1e3,
                "Pa/(A/m)",
            ),
            ("magnetic.lambda1_per_s", m.lambda1_per_s, 1e6, "1/s"),
            ("magnetic.lambda2_per_s", m.lambda2_per_s, 1e6, "1/s"),
            ("magnetic.c1_per_m_s", m.c1_per_m_s, 1e12, "1/(m·s)"),
            ("magnetic.c2_per_m_s", m.c2_per_m_s, 1e12, "1/(m·s)"),
            (
                "link.shaft_inertia_kg_m2",
                l.shaft_inertia_kg_m2,
                1e6,
                "kg·m²",
            ),
            (
                "link.link_inertia_kg_m2",
                l.link_inertia_kg_m2,
                1e6,
                "kg·m²",
            ),
            (
                "link.viscous_friction_n_m_s",
                l.viscous_friction_n_m_s,
                1e6,
                "N·m·s",
            ),
            ("link.gear_ratio", l.gear_ratio, 1e4, ""),
            ("motor.speed_rad_s", self.motor.speed_rad_s, 1e5, "rad/s"),
            ("controller.kp_a_per_rad", k.kp_a_per_rad, MAX_GAIN, "A/rad"),
            (
                "controller.kd_a_s_per_rad",
                k.kd_a_s_per_rad,
                MAX_GAIN,
                "A·s/rad",
            ),
        ];
        if let YieldStressLaw::Tanh { saturation_pa, .. } = f.yield_stress {
            bounds.push(("fluid.yield_stress.saturation_pa", saturation_pa, 1e7, "Pa"));
        }
        if let Some(limit) = k.current_limit_a {
            bounds.push(("controller.current_limit_a", limit, 1e6, "A"));
        }
        for (field, value, max, unit) in bounds {
            at_most(field, value, max, unit)?;
        }
        check(
            "link.gear_ratio",
            l.gear_ratio,
            l.gear_ratio >= 1e-4,
            ">= 1e-4 (a physical bound)",
        )?;
        Ok(())
    }

    /// The same preset with other gains, validated.
    pub fn with_gains(
        &self,
        kp_a_per_rad: f64,
        kd_a_s_per_rad: f64,
    ) -> Result<Preset, PresetError> {
        let mut p = self.clone();
        p.controller.kp_a_per_rad = kp_a_per_rad;
        p.controller.kd_a_s_per_rad = kd_a_s_per_rad;
        p.validate()?;
        Ok(p)
    }

    /// The preset as a TOML table.
    pub(super) fn tree(&self) -> Result<toml::Table, PresetError> {
        toml::Table::try_from(self).map_err(|e| PresetError::Parse(e.to_string()))
    }

    /// The preset a TOML table describes, not yet validated.
    pub(super) fn from_tree_unvalidated(tree: toml::Table) -> Result<Preset, PresetError> {
        tree.try_into()
            .map_err(|e: toml::de::Error| PresetError::Parse(e.to_string()))
    }

    /// How this preset's loop is clocked: continuous, or sampled with the
    /// elements of its `[controller]`, `[encoder]` and `[driver]` tables.
    pub fn clock(&self) -> Result<Clock, PresetError> {
        Ok(Clock::new(
            &self.controller.sampled_elements(self.encoder, self.driver),
        )?)
    }

    /// The closed-loop model of this preset.
    pub fn model(&self) -> Result<Model, PresetError> {
        self.validate()?;
        let plant = Plant {
            actuator: Actuator::new(
                Clutch::new(self.clutch, self.fluid),
                self.motor.speed_rad_s,
                self.link.gear_ratio,
            ),
            magnetic: self.magnetic,
            inertia_kg_m2: self.link.shaft_inertia_kg_m2 + self.link.link_inertia_kg_m2,
            viscous_friction_n_m_s: self.link.viscous_friction_n_m_s,
            load: self.load.load()?,
        };
        let controller = self.controller.controller()?;
        Ok(Model::new(plant, controller, self.clock()?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::preset::{Key, Setting, ValueKind, KEYS};

    fn edited(from: &str, to: &str) -> Result<Preset, PresetError> {
        assert!(PAPER_TOML.contains(from), "{from}");
        Preset::from_toml_str(&PAPER_TOML.replacen(from, to, 1))
    }

    fn refused_field(result: Result<Preset, PresetError>) -> String {
        match result {
            Err(PresetError::OutOfRange(OutOfRange { field, .. })) => field,
            other => panic!("expected an out-of-range error, got {other:?}"),
        }
    }

    #[test]
    fn paper_preset_round_trips_through_toml() {
        let p = Preset::paper();
        assert_eq!(Preset::from_toml_str(&p.to_toml_string()).unwrap(), p);
        approx::assert_relative_eq!(
            p.model().unwrap().inertia_kg_m2(),
            0.1337,
            max_relative = 1e-12
        );
    }

    #[test]
    fn out_of_range_values_name_their_field() {
        assert_eq!(
            refused_field(edited(
                "shaft_inertia_kg_m2 = 3.7e-3",
                "shaft_inertia_kg_m2 = -1.0"
            )),
            "link.shaft_inertia_kg_m2"
        );
        assert_eq!(
            refused_field(edited("outer_radius_m = 0.0504", "outer_radius_m = 0.04")),
            "clutch.outer_radius_m"
        );
        assert_eq!(
            refused_field(edited(
                "pre_yield_viscosity_pa_s = 28.0",
                "pre_yield_viscosity_pa_s = 0.1"
            )),
            "fluid.pre_yield_viscosity_pa_s"
        );
        assert_eq!(
            refused_field(edited("lambda1_per_s = 7.69", "lambda1_per_s = nan")),
            "magnetic.lambda1_per_s"
        );
        assert_eq!(
            refused_field(edited("speed_rad_s = 3.0", "speed_rad_s = 0.0")),
            "motor.speed_rad_s"
        );
    }

    #[test]
    fn unknown_keys_and_bad_types_are_refused() {
        let err = edited("gap_m = 0.0005", "gap_m = 0.0005\ngap_mm = 0.5").unwrap_err();
        assert!(err.to_string().contains("gap_mm"), "{err}");
        let err = edited("law = \"linear\"", "law = \"cubic\"").unwrap_err();
        assert!(err.to_string().contains("cubic"), "{err}");
    }

    #[test]
    fn every_paper_value_has_its_source_beside_it() {
        let values = annotated_values(PAPER_TOML);
        let numeric = values.iter().filter(|v| v.key != "name").count();
        assert_eq!(numeric, 19, "{values:#?}");
        for v in values.iter().filter(|v| v.key != "name") {
            assert!(!v.note.is_empty(), "{} has no source", v.key);
            // Each documented key is a real, numeric (or law) key of the preset.
            if v.key != "fluid.yield_stress.law" {
                let number: f64 = v.value.parse().unwrap_or_else(|_| panic!("{}", v.key));
                let key: Key = v.key.parse().unwrap();
                Preset::paper().with(&key, number).unwrap();
            }
        }
        let r1 = values
            .iter()
            .find(|v| v.key == "clutch.inner_radius_m")
            .unwrap();
        assert!(r1.note.contains("Table I"));
    }

    #[test]
    fn values_where_floating_point_breaks_are_refused() {
        // Found by a hostile tester: θ̇_m = 1e300 was accepted and the two
        // clutch torques cancelled (the link never moved); kp = 1.35e154
        // overflowed kp² and the prediction looped forever.
        for (key, value) in [
            ("motor.speed_rad_s", 1e300),
            ("kp", 1.35e154),
            ("kd", 1e200),
            ("link.gear_ratio", 1e-9),
            ("clutch.gap_m", 5.0),
        ] {
            let err = Preset::paper()
                .with(&key.parse().unwrap(), value)
                .unwrap_err();
            assert!(err.to_string().contains("physical bound"), "{key}: {err}");
        }
    }

    #[test]
    fn every_paper_rig_value_has_its_source_beside_it() {
        let rig = Preset::builtin("paper-rig").unwrap();
        assert_eq!(rig.name, "paper-rig");
        let sampled = *rig.model().unwrap().clock().sampled().unwrap();
        assert_eq!(sampled.sample_period_s, 0.001);
        assert_eq!(
            sampled.velocity,
            crate::model::clock::VelocitySource::Difference
        );
        let values = annotated_values(PAPER_RIG_TOML);
        let numeric = values.iter().filter(|v| v.key != "name").count();
        assert_eq!(numeric, 19 + 6, "{values:#?}");
        for v in values.iter().filter(|v| v.key != "name") {
            assert!(!v.note.is_empty(), "{} has no source", v.key);
            if v.key != "fluid.yield_stress.law" && v.key != "controller.velocity" {
                let number: f64 = v.value.parse().unwrap_or_else(|_| panic!("{}", v.key));
                let key: Key = v.key.parse().unwrap();
                rig.with(&key, number).unwrap();
            }
        }
        // Every value the paper does not give is marked as assumed.
        for key in [
            "controller.delay_s",
            "controller.velocity",
            "controller.velocity_filter_hz",
            "encoder.counts_per_rev",
            "driver.bandwidth_hz",
        ] {
            let v = values.iter().find(|v| v.key == key).unwrap();
            assert!(v.note.contains("assumed"), "{key}: {}", v.note);
        }
        // The same actuator as `paper`, only the loop differs.
        let paper: Vec<_> = annotated_values(PAPER_TOML)
            .into_iter()
            .filter(|v| v.key != "name")
            .collect();
        for v in &paper {
            assert!(values.contains(v), "{} differs from paper", v.key);
        }
        for name in BUILTIN {
            Preset::builtin(name).unwrap();
        }
    }

    #[test]
    fn bingham_fluid_is_refused_naming_the_field() {
        // η_r = ∞ once ran 10⁷ steps and gave up (the link sticks at motor
        // speed); it is refused up front, and 1000·η is accepted.
        assert_eq!(
            refused_field(edited(
                "pre_yield_viscosity_pa_s = 28.0",
                "pre_yield_viscosity_pa_s = inf",
            )),
            "fluid.pre_yield_viscosity_pa_s"
        );
        let err = edited(
            "pre_yield_viscosity_pa_s = 28.0",
            "pre_yield_viscosity_pa_s = inf",
        )
        .unwrap_err();
        assert!(err.to_string().contains("Bingham"), "{err}");
        edited(
            "pre_yield_viscosity_pa_s = 28.0",
            "pre_yield_viscosity_pa_s = 280.0",
        )
        .unwrap();
    }

    fn key(name: &str) -> Key {
        name.parse().unwrap()
    }

    #[test]
    fn values_are_replaced_by_key() {
        let p = Preset::paper()
            .with(&key("magnetic.lambda1_per_s"), 20.0)
            .unwrap();
        assert_eq!(p.magnetic.lambda1_per_s, 20.0);
        assert_eq!(p.magnetic.lambda2_per_s, 7.69);
        let p = Preset::paper()
            .with(&key("clutch.output_disks"), 3.0)
            .unwrap();
        assert_eq!(p.clutch.output_disks, 3);
        assert!(matches!(
            Preset::paper().with(&key("clutch.output_disks"), 2.5),
            Err(PresetError::OutOfRange(_))
        ));
        assert!(matches!(
            "magnetic.lambda_1".parse::<Key>(),
            Err(PresetError::UnknownKey { .. })
        ));
        assert!(matches!(
            Preset::paper().with(&key("link.gear_ratio"), -1.0),
            Err(PresetError::OutOfRange(_))
        ));
        assert!(matches!(
            "name".parse::<Key>(),
            Err(PresetError::UnknownKey { .. })
        ));
        assert_eq!(key("kp"), key("controller.kp_a_per_rad"));
        assert_eq!(key("kd").column(), "kd_a_s_per_rad");
    }

    #[test]
    fn every_key_of_the_table_is_a_value_of_the_paper_preset_or_optional() {
        // The table of keys against the embedded TOML: every leaf of the
        // file is in the table, and every table entry but the optional ones
        // is in the file.
        let optional = [
            "fluid.yield_stress.saturation_pa",
            "controller.current_limit_a",
            "controller.sample_period_s",
            "controller.delay_s",
            "controller.velocity",
            "controller.velocity_filter_hz",
            "encoder.counts_per_rev",
            "driver.bandwidth_hz",
            // The controller families of model.md §12 (absent: the PD).
            "controller.kind",
            "controller.ki_a_per_rad_s",
            "controller.setpoint_weight",
            "controller.derivative_filter_s",
            "controller.derivative_filter_n",
            "controller.anti_windup",
            "controller.tracking_time_s",
            "controller.lead_gain",
            "controller.lead_zero_s",
            "controller.lead_pole_s",
            "controller.numerator",
            "controller.denominator",
            "controller.domain",
            "controller.discretisation",
            "controller.unstable_poles",
            "load.gravity_moment_n_m",
            "load.gravity_offset_rad",
            "load.wall_position_rad",
            "load.wall_stiffness_n_m_per_rad",
            "load.wall_damping_n_m_s_per_rad",
            "load.coulomb_friction_n_m",
            "load.stiction_n_m",
            "load.stribeck_velocity_rad_s",
        ];
        let in_file: Vec<String> = annotated_values(PAPER_TOML)
            .into_iter()
            .map(|v| v.key)
            .filter(|k| k != "name")
            .collect();
        let in_table: Vec<&str> = KEYS.iter().map(|k| k.key).collect();
        for k in &in_file {
            assert!(in_table.contains(&k.as_str()), "{k} missing from KEYS");
        }
        for k in &in_table {
            assert!(
                in_file.iter().any(|f| f == k) || optional.contains(k),
                "{k}"
            );
        }
        let paper = Preset::paper();
        for info in KEYS.iter().filter(|k| k.kind != ValueKind::Text) {
            match Key::Value(info).get(&paper) {
                Ok(v) => assert!(v.is_finite()),
                Err(PresetError::Absent { .. }) => assert!(optional.contains(&info.key)),
                Err(e) => panic!("{}: {e}", info.key),
            }
        }
    }

    #[test]
    fn tied_keys_set_both_clutches() {
        let paper = Preset::paper();
        let p = paper.with(&key("magnetic.c_per_m_s"), 2e4).unwrap();
        assert_eq!((p.magnetic.c1_per_m_s, p.magnetic.c2_per_m_s), (2e4, 2e4));
        let tau = key("magnetic.time_constant_s");
        let p = paper.with(&tau, 0.04).unwrap();
        approx::assert_relative_eq!(tau.get(&p).unwrap(), 0.04, max_relative = 1e-15);
        approx::assert_relative_eq!(p.magnetic.lambda1_per_s, 25.0, max_relative = 1e-15);
        // k_T = G·℘1·ν·c/λ is held: the linear model's k_T is unchanged.
        let k_t = |p: &Preset| {
            let m = p.model().unwrap();
            crate::linear::LinearModel::new(&m, crate::linear::Damping::Fluid)
                .unwrap()
                .k_t_n_m_per_a
        };
        approx::assert_relative_eq!(k_t(&p), k_t(&paper), max_relative = 1e-14);
        // Unequal clutches: the tied value is undefined, but setting it
        // ties them again, each clutch keeping its own k_T.
        let unequal = paper.with(&key("magnetic.lambda2_per_s"), 10.0).unwrap();
        assert!(matches!(
            tau.get(&unequal),
            Err(PresetError::UntiedValues { .. })
        ));
        let tied = unequal.with(&tau, 0.1).unwrap();
        approx::assert_relative_eq!(
            tied.magnetic.c2_per_m_s / tied.magnetic.lambda2_per_s,
            unequal.magnetic.c2_per_m_s / 10.0,
            max_relative = 1e-14
        );
        assert!(paper.with(&tau, 0.0).is_err());
    }

    #[test]
    fn settings_apply_in_order_and_validate_once() {
        let settings: Vec<Setting> = [
            "fluid.yield_stress.law=tanh",
            "fluid.yield_stress.saturation_pa=40000",
            "kp=0.8",
            "controller.current_limit_a = 1.5",
        ]
        .iter()
        .map(|s| s.parse().unwrap())
        .collect();
        let p = Preset::paper().with_settings(&settings).unwrap();
        assert!(matches!(
            p.fluid.yield_stress,
            crate::physics::fluid::YieldStressLaw::Tanh { saturation_pa, .. } if saturation_pa == 40000.0
        ));
        assert_eq!(p.controller.kp_a_per_rad, 0.8);
        assert_eq!(p.controller.current_limit_a, Some(1.5));
        assert_eq!(settings[2].to_string(), "kp=0.8");
        assert!(matches!(
            "kp".parse::<Setting>(),
            Err(PresetError::BadSetting { .. })
        ));
        assert!(matches!(
            "kp=fast".parse::<Setting>(),
            Err(PresetError::BadSetting { .. })
        ));
        let alone: Setting = "fluid.yield_stress.law=tanh".parse().unwrap();
        assert!(Preset::paper().with_settings(&[alone]).is_err());
    }

    fn parsed(settings: &[&str]) -> Vec<Setting> {
        settings.iter().map(|s| s.parse().unwrap()).collect()
    }

    /// `KEY=none` leaves optional values out: the paper-rig without its
    /// rig is the paper's continuous loop, model for model.
    #[test]
    fn none_leaves_optional_values_out() {
        let rig = Preset::builtin("paper-rig").unwrap();
        let elements = parsed(&[
            "controller.sample_period_s=none",
            "controller.delay_s=none",
            "controller.velocity=none",
            "controller.velocity_filter_hz=none",
            "encoder.counts_per_rev=none",
            "driver.bandwidth_hz=none",
        ]);
        let continuous = rig.with_settings(&elements).unwrap();
        assert_eq!(continuous.encoder, None);
        assert_eq!(continuous.driver, None);
        assert_eq!(
            continuous.model().unwrap(),
            Preset::paper().model().unwrap()
        );
        assert_eq!(elements[5].to_string(), "driver.bandwidth_hz=none");
        // Leaving out what is absent changes nothing.
        let again = continuous.with_settings(&elements).unwrap();
        assert_eq!(again.model(), continuous.model());
        // A sampled element without the sample period is refused, named.
        let e = rig.with_settings(&elements[..1]).unwrap_err().to_string();
        assert!(e.contains("controller.delay_s"), "{e}");
        // The tanh law's saturation, for a return to the linear law.
        let back = parsed(&[
            "fluid.yield_stress.law=tanh",
            "fluid.yield_stress.saturation_pa=3000",
            "fluid.yield_stress.law=linear",
            "fluid.yield_stress.saturation_pa=none",
        ]);
        assert_eq!(
            Preset::paper().with_settings(&back).unwrap().model(),
            Preset::paper().model()
        );
    }

    #[test]
    fn none_is_refused_for_values_every_preset_needs() {
        for text in [
            "magnetic.lambda1_per_s=none",
            "kp=none",
            "magnetic.lambda_per_s=none",
        ] {
            let e = Preset::paper()
                .with_settings(&parsed(&[text]))
                .unwrap_err()
                .to_string();
            let key = text.trim_end_matches("=none");
            assert!(e.contains(&format!("{key} cannot be left out")), "{e}");
            assert!(
                e.contains("driver.bandwidth_hz"),
                "lists the optional keys: {e}"
            );
        }
    }
}
