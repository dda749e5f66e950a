//! The orbit report: the exact periodic orbit by shooting, its Floquet
//! multipliers and stability.

use super::error::ReportError;
use super::provenance::Provenance;
use crate::orbit::{find_orbit, PeriodicOrbit, ShootingOptions};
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
