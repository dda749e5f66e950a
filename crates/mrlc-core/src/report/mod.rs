//! Serialisable reports, one per front-end command (`simulate`, `bound`,
//! `predict`, `orbit`, `design`, `reproduce`): the records the CLI prints with `--json`, the Python
//! module returns as dicts and the web API answers with. Built here, once,
//! so that the three front ends never drift apart in their keys.

pub mod bound;
pub mod design;
pub mod design_data;
pub mod design_tracking;
mod error;
pub mod fit;
pub mod fit_curves;
pub mod map;
pub mod map_stream;
pub mod measure;
pub mod orbit;
pub mod prediction;
mod provenance;
pub mod reproduce;
pub mod simulation;
pub mod trajectory;

pub use bound::{
    bound_report, solve_report, BoundReport, BoundarySide, E7Row, LinearisedAbout, Methods,
    OperatingPoint,
};
pub use design::{design_report, DesignReport};
pub use design_tracking::DesignTracking;
// The requests the reports answer ([`crate::request`]).
pub use crate::request::{BoundRequest, DesignRequest};
pub use orbit::{orbit_report, OrbitReport};
pub use prediction::{prediction_report, PredictionReport};
pub use reproduce::{reproduce, ReproductionReport};
pub use simulation::{simulation_summary, InitialState, SimulationSummary};

pub use error::ReportError;
pub use provenance::Provenance;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::boundary::{kd_min, Method};
    use crate::linear::Damping;
    use crate::preset::Preset;

    #[test]
    fn the_bound_report_carries_the_librarys_exact_kd_min() {
        let preset = Preset::paper();
        let request = BoundRequest {
            kp_a_per_rad: Some(0.3),
            simulated: Some(false),
            ..BoundRequest::default()
        };
        let report = bound_report(Provenance::new(&preset, vec![]), &preset, &request).unwrap();
        let model = preset.model().unwrap().with_gains(0.3, 0.0).unwrap();
        let exact = kd_min(&model, Method::Exact(Damping::Fluid)).unwrap();
        assert_eq!(report.kd_min.unwrap().exact_fluid_damping, exact);
        assert!(report.e7.is_empty(), "E7 is only at kp = 0.5");
    }
}
