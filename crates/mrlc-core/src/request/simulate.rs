//! `simulate`: one run of the closed loop (`mrlc simulate`,
//! `mrlc.simulate`, `/api/simulate` and `/api/trajectory`).

use super::forms::{optional_numbers, state};
use super::gains::at_gains;
use super::reference::optional_reference;
use crate::linear::{Damping, LinearModel};
use crate::model::excitation::CurrentPulse;
use crate::model::reference::Reference;
use crate::preset::{Key, PresetError};
use crate::simulate::SimulationError;
use crate::tracking::TrackingOptions;
use crate::validate::{check, OutOfRange};
use crate::{Model, Preset, Scenario, SimulationOptions, State};
use serde::{Deserialize, Serialize};

/// The default sample rate's floor, Hz (the paper's figures read well at 100 Hz).
pub const SAMPLE_RATE_FLOOR_HZ: f64 = 100.0;
/// Samples per period of the loop's oscillation the default rate gives at least.
pub const SAMPLES_PER_PERIOD: f64 = 50.0;

/// What to simulate. Every default is the library's
/// ([`Scenario::default`], [`SimulationOptions::default`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
#[non_exhaustive]
pub struct SimulateRequest {
    /// kp, A/rad (`kp`). Default: the preset's.
    #[serde(alias = "kp")]
    pub kp_a_per_rad: Option<f64>,
    /// kd, A·s/rad (`kd`). Default: the preset's.
    #[serde(alias = "kd")]
    pub kd_a_s_per_rad: Option<f64>,
    /// End of the run, s (`t_end`). Default 300.
    #[serde(alias = "t_end")]
    pub t_end_s: f64,
    /// Initial state θ, θ̇, H1, H2 in rad, rad/s, A/m, A/m (`x0`).
    /// Default (0.5, 0, 0, 0).
    #[serde(alias = "x0", deserialize_with = "state")]
    pub initial_state: State,
    /// Rate of the samples handed back, Hz (`sample_rate`). Default: at
    /// least 100 Hz and 50 samples a period of the loop's linear natural
    /// frequency ([`default_sample_rate_hz`]).
    #[serde(alias = "sample_rate")]
    pub sample_rate_hz: Option<f64>,
    /// Relative tolerance of the integrator. Default 1e-8.
    pub rtol: f64,
    /// Absolute tolerance of θ (rad) and θ̇ (rad/s); the fields get the
    /// same in equivalent amperes. Default 1e-10.
    pub atol: f64,
    /// Current limit of the driver, A (`current_limit`). Default: the preset's.
    #[serde(alias = "current_limit")]
    pub current_limit_a: Option<f64>,
    /// The position reference (`reference`, also `step`): a step (`T_S,RAD`
    /// or `step:T_S,RAD`, or (time s, θ_ref rad)), a ramp
    /// (`ramp:RATE_RAD_S,T0_S,T1_S`), a sine
    /// (`sine:OFFSET_RAD,AMPLITUDE_RAD,FREQUENCY_HZ[,PHASE_RAD]`), a table's
    /// columns (`{"table": {"time_s": […], "position_rad": […],
    /// "interpolation": "cubic"}}`; a front end reads `table:FILE.csv`
    /// itself), or the structured form of each
    /// ([`super::reference`]). Default: none (θ_ref = 0).
    #[serde(
        alias = "step",
        alias = "reference_step",
        deserialize_with = "optional_reference"
    )]
    pub reference: Option<Reference>,
    /// Current pulse added to the controller output (`pulse`, also
    /// `START_S,END_S,A`; the paper's: 2, 4, 0.1). Default: none.
    #[serde(alias = "pulse", deserialize_with = "optional_numbers")]
    pub current_pulse: Option<CurrentPulse>,
    /// Accepted-step limit of the integration. Default 10 000 000.
    pub max_steps: u64,
    /// The tracking report of a reference other than a step reads the
    /// error from this time on, s (`settling`). Default: the run's second
    /// half.
    #[serde(alias = "settling")]
    pub settling_s: Option<f64>,
}

impl Default for SimulateRequest {
    fn default() -> Self {
        let (scenario, options) = (Scenario::default(), SimulationOptions::default());
        SimulateRequest {
            kp_a_per_rad: None,
            kd_a_s_per_rad: None,
            t_end_s: scenario.end_s,
            initial_state: scenario.initial_state,
            sample_rate_hz: None,
            rtol: options.rtol,
            atol: options.atol,
            current_limit_a: None,
            reference: None,
            current_pulse: None,
            max_steps: options.max_steps,
            settling_s: None,
        }
    }
}

impl SimulateRequest {
    /// `base` at the request's gains and current limit, validated.
    pub fn preset(&self, base: &Preset) -> Result<Preset, PresetError> {
        let preset = at_gains(base, self.kp_a_per_rad, self.kd_a_s_per_rad)?;
        match self.current_limit_a {
            Some(limit) => preset.with(&"controller.current_limit_a".parse::<Key>()?, limit),
            None => Ok(preset),
        }
    }

    /// The run: start, end and excitation.
    pub fn scenario(&self) -> Scenario {
        let mut scenario = Scenario {
            initial_state: self.initial_state,
            end_s: self.t_end_s,
            ..Scenario::default()
        };
        scenario.excitation.reference = self.reference.clone();
        scenario.excitation.current_pulse = self.current_pulse;
        scenario
    }

    /// The integrator's options, sampling at `sample_rate_hz` (`None`: no
    /// samples).
    pub fn options(&self, sample_rate_hz: Option<f64>) -> SimulationOptions {
        SimulationOptions {
            rtol: self.rtol,
            atol: self.atol,
            sample_rate_hz,
            max_steps: self.max_steps,
            ..SimulationOptions::default()
        }
    }

    /// The sample rate asked for, or the default for `model`.
    pub fn sample_rate_hz(&self, model: &Model) -> f64 {
        self.sample_rate_hz
            .unwrap_or_else(|| default_sample_rate_hz(model))
    }

    /// How the tracking report reads the run: from `settling_s` (before
    /// the run's end) on.
    pub fn tracking_options(&self) -> Result<TrackingOptions, OutOfRange> {
        let options = TrackingOptions {
            settling_s: self.settling_s,
            ..TrackingOptions::default()
        };
        if let Some(s) = self.settling_s {
            check(
                "settling_s",
                s,
                s < self.t_end_s && s.is_finite(),
                format!("< t_end_s = {} s and finite", self.t_end_s),
            )?;
        }
        options.validate()?;
        Ok(options)
    }

    /// Refuses a run or options out of range (the library's fields:
    /// `end_s`, `rtol`, …).
    pub fn validate(&self) -> Result<(), SimulationError> {
        self.scenario().validate()?;
        self.tracking_options()?;
        self.options(self.sample_rate_hz).validate()
    }
}

/// The default sample rate: at least 100 Hz and 50 samples per period of
/// ω0 = √(k_T·kp/(J + b_lin·τ_T)) (the cycle's frequency is near it, §7),
/// rounded up to a whole Hz.
pub fn default_sample_rate_hz(model: &Model) -> f64 {
    let natural_hz = LinearModel::new(model, Damping::Fluid)
        .map(|l| l.natural_frequency_rad_s(model.kp_a_per_rad()) / (2.0 * std::f64::consts::PI))
        .unwrap_or(0.0);
    (SAMPLES_PER_PERIOD * natural_hz)
        .ceil()
        .max(SAMPLE_RATE_FLOOR_HZ)
}
