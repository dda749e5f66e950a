//! The orbit report: the exact periodic orbit by shooting, its Floquet
//! multipliers and stability; and one period of it sampled (the rows of
//! `orbit_waveform.csv`).

use super::error::ReportError;
use super::provenance::Provenance;
use crate::orbit::{find_orbit, PeriodicOrbit, ShootingOptions};
use crate::simulate::{simulate, Sample, SimulationError, SimulationOptions};
use crate::Model;
use serde::{Deserialize, Serialize};

/// `orbit --json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OrbitReport {
    /// The preset and its settings.
    #[serde(flatten)]
    pub provenance: Provenance,
    /// kp, A/rad.
    pub kp_a_per_rad: f64,
    /// kd, A·s/rad.
    pub kd_a_s_per_rad: f64,
    /// The shooting's relative tolerance.
    pub rtol: f64,
    /// The orbit.
    #[serde(flatten)]
    pub orbit: PeriodicOrbit,
}

/// Finds the periodic orbit of `model` (at its gains) by shooting.
pub fn orbit_report(
    provenance: Provenance,
    model: &Model,
    options: &ShootingOptions,
) -> Result<OrbitReport, ReportError> {
    let orbit = find_orbit(model, options)?;
    Ok(OrbitReport {
        provenance,
        kp_a_per_rad: model.kp_a_per_rad(),
        kd_a_s_per_rad: model.kd_a_s_per_rad(),
        rtol: options.rtol,
        orbit,
    })
}

/// Samples per period of [`orbit_waveform`].
pub const WAVEFORM_SAMPLES: f64 = 400.0;

/// One sample of an orbit's period (a row of `orbit_waveform.csv`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct WaveformRow {
    /// t from the section crossing, s.
    pub time_s: f64,
    /// θ_l, rad.
    pub position_rad: f64,
    /// θ̇_l, rad/s.
    pub velocity_rad_s: f64,
    /// The coil current, A.
    pub current_a: f64,
    /// H1, A/m.
    pub field1_a_m: f64,
    /// H2, A/m.
    pub field2_a_m: f64,
    /// G·℘1·τ_y(H1): the post-yield torque clutch 1's field holds, N·m.
    pub field1_torque_n_m: f64,
    /// The same for clutch 2 (acting in the opposite direction), N·m.
    pub field2_torque_n_m: f64,
    /// Clutch 1's torque on the link, N·m.
    pub torque1_n_m: f64,
    /// Clutch 2's torque on the link, N·m.
    pub torque2_n_m: f64,
}

/// One period of `orbit` from its fixed point, sampled
/// [`WAVEFORM_SAMPLES`] times (rtol 1e-10, atol 1e-12), with each field
/// also as the clutch torque it holds.
pub fn orbit_waveform(
    model: &Model,
    orbit: &PeriodicOrbit,
) -> Result<Vec<WaveformRow>, SimulationError> {
    let scenario = orbit.scenario();
    let options = SimulationOptions {
        rtol: 1e-10,
        atol: 1e-12,
        sample_rate_hz: Some(WAVEFORM_SAMPLES / orbit.period_s),
        ..SimulationOptions::default()
    };
    let a = model.actuator();
    let per_pa = a.gear_ratio() * a.clutch().p1_m3();
    let law = a.clutch().fluid().yield_stress;
    let mut rows = Vec::new();
    simulate(model, &scenario, &options, |s: &Sample| {
        rows.push(WaveformRow {
            time_s: s.time_s,
            position_rad: s.position_rad,
            velocity_rad_s: s.velocity_rad_s,
            current_a: s.current_a,
            field1_a_m: s.field1_a_m,
            field2_a_m: s.field2_a_m,
            field1_torque_n_m: per_pa * law.yield_stress_pa(s.field1_a_m),
            field2_torque_n_m: per_pa * law.yield_stress_pa(s.field2_a_m),
            torque1_n_m: s.torque1_n_m,
            torque2_n_m: s.torque2_n_m,
        })
    })?;
    Ok(rows)
}
