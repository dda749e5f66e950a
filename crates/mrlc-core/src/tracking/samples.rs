//! The samples a tracking report reads, collected from a run's samples as
//! they come (a front end keeps these three columns, not the trajectory).

use super::analysis::track;
use super::record::{TrackingError, TrackingOptions, TrackingReport};
use crate::model::excitation::Excitation;
use crate::simulate::Sample;

/// t, θ_ref and θ of a tracking run's samples (those that carry a
/// reference: [`Sample::reference_rad`]).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TrackingSamples {
    /// t, s.
    pub time_s: Vec<f64>,
    /// θ_ref, rad.
    pub reference_rad: Vec<f64>,
    /// θ_l, rad.
    pub position_rad: Vec<f64>,
}

impl TrackingSamples {
    /// Keeps a sample's three values, if it carries a reference.
    #[inline]
    pub fn push(&mut self, s: &Sample) {
        if let Some(r) = s.reference_rad {
            self.time_s.push(s.time_s);
            self.reference_rad.push(r);
            self.position_rad.push(s.position_rad);
        }
    }

    /// The tracking report of a run of `excitation` (`None` when it tracks
    /// no reference but a step, or no samples were kept).
    pub fn report(
        &self,
        excitation: &Excitation,
        options: &TrackingOptions,
    ) -> Option<Result<TrackingReport, TrackingError>> {
        let reference = excitation.tracked()?;
        if self.time_s.is_empty() {
            return None;
        }
        Some(track(
            &self.time_s,
            &self.reference_rad,
            &self.position_rad,
            reference,
            options,
        ))
    }
}
