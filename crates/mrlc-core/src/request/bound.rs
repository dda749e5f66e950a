//! `bound`: the gain bound for no limit cycle by every method, and the
//! operating point's margins (`mrlc bound`, `mrlc.bound`, `/api/bound`).

use super::forms::{ranges, RangeSpec};
use super::predict::damping;
use super::ranges::uncertain_ranges;
use crate::boundary::robust::{check_ranges, RobustError, UncertainRange};
use crate::boundary::BoundaryOptions;
use crate::linear::Damping;
use crate::preset::{Key, PresetError};
use crate::sweep::PointOptions;
use crate::validate::positive;
use crate::{Scenario, SimulationOptions};
use serde::{Deserialize, Serialize};

/// What to bound. The bisection's defaults are [`BoundaryOptions::default`]'s.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
#[non_exhaustive]
pub struct BoundRequest {
    /// kp, A/rad (`kp`): report kd_min at this kp. Default: the preset's
    /// kp, unless only kd is given.
    #[serde(alias = "kp")]
    pub kp_a_per_rad: Option<f64>,
    /// kd, A·s/rad (`kd`): report kp_max at this kd instead (when kp is
    /// not given); with kp, the operating point's margins and sides.
    #[serde(alias = "kd")]
    pub kd_a_s_per_rad: Option<f64>,
    /// Find the boundary by simulation too. Default: yes for one gain, no
    /// for both (it takes seconds).
    pub simulated: Option<bool>,
    /// Bisection tolerance on the gain (A·s/rad for kd, A/rad for kp).
    /// Default 1e-4.
    pub tolerance: f64,
    /// Length of each probe run, s (`t_end`; doubled for an undetermined
    /// run, up to `max_t_end_s`). Default 200.
    #[serde(alias = "t_end")]
    pub t_end_s: f64,
    /// Longest probe run, s (`max_t_end`). Default 1600.
    #[serde(alias = "max_t_end")]
    pub max_t_end_s: f64,
    /// The linear damping of the margins, the solved value and the robust
    /// bounds (the gain bounds are reported with both). Default fluid.
    #[serde(deserialize_with = "damping")]
    pub damping: Damping,
    /// Solve for the boundary value of this key at the gains (any numeric
    /// key of `mrlc preset keys`). Default: none.
    pub solve: Option<String>,
    /// Confirm the solved value by simulating either side. Default true.
    pub confirm: bool,
    /// The relative distance of the confirming runs from the solved value.
    /// Default 0.1.
    pub confirm_distance: f64,
    /// Bound everything over this box of uncertain values (`range`, at
    /// most 4: `KEY=LO:HI` or (key, lo, hi), in each key's unit). Default: none.
    #[serde(alias = "range", deserialize_with = "ranges")]
    pub ranges: Vec<RangeSpec>,
    /// Accepted-step limit of every simulation (the bisection's and the
    /// confirmation's). Default 10 000 000.
    pub max_steps: u64,
}

impl Default for BoundRequest {
    fn default() -> Self {
        let boundary = BoundaryOptions::default();
        BoundRequest {
            kp_a_per_rad: None,
            kd_a_s_per_rad: None,
            simulated: None,
            tolerance: boundary.tolerance,
            t_end_s: boundary.scenario.end_s,
            max_t_end_s: boundary.max_end_s,
            damping: Damping::Fluid,
            solve: None,
            confirm: true,
            confirm_distance: 0.1,
            ranges: Vec::new(),
            max_steps: boundary.simulation.max_steps,
        }
    }
}

impl BoundRequest {
    /// Whether the boundary is also found by simulation.
    pub fn simulates(&self) -> bool {
        let both = self.kp_a_per_rad.is_some() && self.kd_a_s_per_rad.is_some();
        self.simulated.unwrap_or(!both)
    }

    /// The bisection's options, when it simulates.
    pub fn boundary_options(&self) -> Option<BoundaryOptions> {
        self.simulates().then(|| {
            let defaults = BoundaryOptions::default();
            BoundaryOptions {
                tolerance: self.tolerance,
                scenario: Scenario {
                    end_s: self.t_end_s,
                    ..defaults.scenario
                },
                max_end_s: self.max_t_end_s,
                simulation: SimulationOptions {
                    max_steps: self.max_steps,
                    ..defaults.simulation
                },
                ..defaults
            }
        })
    }

    /// The confirming runs' options, when the solved value is confirmed.
    pub fn confirm_options(&self) -> Option<PointOptions> {
        self.confirm.then(|| {
            let defaults = PointOptions::default();
            PointOptions {
                simulation: SimulationOptions {
                    max_steps: self.max_steps,
                    ..defaults.simulation
                },
                ..defaults
            }
        })
    }

    /// The key to solve for, parsed.
    pub fn solve_key(&self) -> Result<Option<Key>, PresetError> {
        self.solve.as_deref().map(str::parse).transpose()
    }

    /// The ranges, parsed and checked.
    pub fn uncertain_ranges(&self) -> Result<Vec<UncertainRange>, RobustError> {
        uncertain_ranges(&self.ranges)
    }

    /// Refuses a bad key, range or probe length before any work.
    pub fn validate(&self) -> Result<(), RobustError> {
        let key = self.solve_key()?;
        check_ranges(&self.uncertain_ranges()?, key.as_ref())?;
        if self.simulates() {
            positive("tolerance", self.tolerance, "")?;
            positive("t_end_s", self.t_end_s, "s")?;
            positive("max_t_end_s", self.max_t_end_s, "s")?;
        }
        positive("confirm_distance", self.confirm_distance, "")?;
        Ok(())
    }
}
