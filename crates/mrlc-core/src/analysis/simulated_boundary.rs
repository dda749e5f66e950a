//! The no-limit-cycle boundary found by simulation (model.md §8, E7):
//! bisection on one gain with the full nonlinear model and the limit-cycle
//! classifier, the brute-force check of the conditions of
//! [`super::conditions`].
//!
//! Each probe simulates the free loop and classifies the run. It starts from
//! a deflection large enough that the driving clutch rolls off on the first
//! swing (θ0 = 1.5·(θ̇_m/G)/ω0, ω0 = √(k_T·kp/(J + b_lin·τ_T)) the loop's
//! natural frequency, unless a start is given): below the roll-off the loop
//! is exactly linear (T = T_y − 2℘2·θ̇_l), so near the boundary a start at
//! small amplitude would have to grow for thousands of seconds before it
//! reached the cycle, while from above the cycle is reached in a few periods
//! on the oscillating side and the motion decays into the linear range on
//! the settled side. The classifier recognises a linear oscillation within
//! a few 1e-4 of the boundary, neither growing nor decaying visibly, by its
//! pure-exponential signature (kp = 1: kd = 0.08794 > the exact 0.08779
//! converges). `limit_cycle` and `diverged` count as oscillating,
//! `converged` as settled. An `undetermined` run is repeated with twice the
//! end time, up to `max_end_s`; if it stays undetermined the probe is
//! reported as such and the bisection stops there with the bracket it has,
//! rather than guessing a side. Runs near the boundary need length: on the
//! settling side the classifier's Aitken extrapolation recognises even a
//! slow geometric decay (three periods suffice), but on the oscillating side
//! a slowly growing motion is only judged once it has reached the roll-off.

use super::linear::{Damping, LinearModel};
use crate::classify::{classify, Class, ClassifierOptions};
use crate::model::Model;
use crate::simulate::{simulate, Scenario, SimulationError, SimulationOptions};
use serde::{Deserialize, Serialize};

/// Which gain is searched, the other held.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SearchedGain {
    /// kd_min at this kp, A/rad: oscillating below, settled above.
    Kd { kp_a_per_rad: f64 },
    /// kp_max at this kd, A·s/rad: settled below, oscillating above.
    Kp { kd_a_s_per_rad: f64 },
}

/// How to search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoundaryOptions {
    /// Initial bracket (low, high) on the searched gain; widened (low halved,
    /// high doubled, up to 6 times) until its ends fall on the two sides.
    pub bracket: (f64, f64),
    /// Bisection stops when the bracket is narrower than this, in the gain's
    /// unit. Default 1e-4.
    pub tolerance: f64,
    /// The run each probe starts with (end time, excitation). Default:
    /// [`Scenario::default`] with `end_s` = 200 s.
    pub scenario: Scenario,
    /// Initial θ of each probe, rad (the rest of the state zero). `None`
    /// (the default): 1.5·(θ̇_m/G)/ω0, see the module doc.
    pub initial_position_rad: Option<f64>,
    /// Longest run an undetermined probe is extended to, s. Default 1600.
    pub max_end_s: f64,
    pub simulation: SimulationOptions,
    pub classifier: ClassifierOptions,
}

impl BoundaryOptions {
    /// Defaults with the given initial bracket.
    pub fn with_bracket(low: f64, high: f64) -> Self {
        BoundaryOptions {
            bracket: (low, high),
            tolerance: 1e-4,
            scenario: Scenario {
                end_s: 200.0,
                ..Scenario::default()
            },
            initial_position_rad: None,
            max_end_s: 1600.0,
            simulation: SimulationOptions::default(),
            classifier: ClassifierOptions::default(),
        }
    }
}

/// One simulated gain.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Probe {
    pub gain: f64,
    pub class: Class,
    /// Length of the run that decided (or the longest tried), s.
    pub end_s: f64,
}

/// How the search ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BoundaryStatus {
    /// Bracketed to the tolerance.
    Found,
    /// A probe stayed undetermined; the bracket is as narrow as the decided
    /// probes make it.
    Undetermined,
    /// No bracket with one end on each side was found.
    NotBracketed,
    /// The low end of the bracket is 0 and already settles: no oscillation
    /// at any gain in range (kd_min = 0).
    SettledAtZero,
}

impl BoundaryStatus {
    /// The serialised name.
    pub fn as_str(&self) -> &'static str {
        match self {
            BoundaryStatus::Found => "found",
            BoundaryStatus::Undetermined => "undetermined",
            BoundaryStatus::NotBracketed => "not_bracketed",
            BoundaryStatus::SettledAtZero => "settled_at_zero",
        }
    }
}

/// The boundary by simulation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SimulatedBoundary {
    pub searched: SearchedGain,
    pub status: BoundaryStatus,
    /// Midpoint of the final bracket (None unless bracketed).
    pub gain: Option<f64>,
    /// Nearest gain that oscillated.
    pub oscillating_gain: Option<f64>,
    /// Nearest gain that settled.
    pub settled_gain: Option<f64>,
    pub tolerance: f64,
    /// Simulations run, extensions included.
    pub simulations: usize,
    /// Every probe in the order run.
    pub probes: Vec<Probe>,
}

/// θ0 = 1.5·(θ̇_m/G)/ω0 with ω0 = √(k_T·kp/(J + b_lin·τ_T)) (fluid damping;
/// the undamped natural frequency when the analysis does not apply).
fn rolling_start_rad(model: &Model) -> f64 {
    let a = &model.actuator;
    let kp = model.controller.kp_a_per_rad;
    let omega = match LinearModel::new(model, Damping::Fluid) {
        Ok(l) => (l.k_t_n_m_per_a * kp / (l.inertia_kg_m2 + l.b_lin_n_m_s * l.tau_t_s)).sqrt(),
        Err(_) => 0.0,
    };
    if omega > 0.0 {
        1.5 * a.motor_speed_rad_s / (a.gear_ratio * omega)
    } else {
        Scenario::default().initial_state[0]
    }
}

impl BoundaryOptions {
    /// Checks the search settings (and the run they use) before any run.
    pub fn validate(&self) -> Result<(), SimulationError> {
        let invalid = |field, value, allowed| {
            Err(SimulationError::InvalidOption {
                field,
                value,
                allowed,
            })
        };
        let (low, high) = self.bracket;
        if !(low >= 0.0 && low.is_finite()) {
            return invalid("bracket low", low, ">= 0 and finite");
        }
        if !(high > low && high.is_finite()) {
            return invalid("bracket high", high, "> bracket low and finite");
        }
        if !(self.tolerance > 0.0 && self.tolerance.is_finite()) {
            return invalid("tolerance", self.tolerance, "> 0 and finite");
        }
        if self.max_end_s.is_nan() || self.max_end_s < self.scenario.end_s {
            return invalid("max_end_s", self.max_end_s, ">= the scenario's end_s");
        }
        self.scenario.validate()?;
        self.simulation.validate()
    }
}

/// Finds the boundary on the searched gain.
pub fn simulated_boundary(
    model: &Model,
    searched: SearchedGain,
    options: &BoundaryOptions,
) -> Result<SimulatedBoundary, SimulationError> {
    options.validate()?;
    let mut simulations = 0;
    let mut probes = Vec::new();
    let mut probe = |gain: f64| -> Result<Class, SimulationError> {
        let m = match searched {
            SearchedGain::Kd { kp_a_per_rad } => model.with_gains(kp_a_per_rad, gain),
            SearchedGain::Kp { kd_a_s_per_rad } => model.with_gains(gain, kd_a_s_per_rad),
        };
        let mut scenario = options.scenario;
        match options.initial_position_rad {
            Some(x) => scenario.initial_state = [x, 0.0, 0.0, 0.0],
            None => scenario.initial_state = [rolling_start_rad(&m), 0.0, 0.0, 0.0],
        }
        loop {
            let sim = simulate(&m, &scenario, &options.simulation, |_| {})?;
            simulations += 1;
            let class = classify(&sim, &options.classifier).class;
            if class != Class::Undetermined || scenario.end_s * 2.0 > options.max_end_s {
                probes.push(Probe {
                    gain,
                    class,
                    end_s: scenario.end_s,
                });
                return Ok(class);
            }
            scenario.end_s *= 2.0;
        }
    };
    // Orientation: for kd the settled side is high, for kp it is low.
    let settled_high = matches!(searched, SearchedGain::Kd { .. });
    let side = |class: Class| match class {
        Class::Converged => Some(true),
        Class::LimitCycle | Class::Diverged => Some(false),
        Class::Undetermined => None,
    };
    let (mut low, mut high) = options.bracket;
    let mut status = BoundaryStatus::NotBracketed;
    let (mut oscillating, mut settled) = (None, None);
    // Each end's verdict, kept until that end moves (no run is repeated).
    let (mut known_low, mut known_high) = (None, None);
    for _ in 0..=6 {
        let c_low = match known_low {
            Some(c) => c,
            None => *known_low.insert(side(probe(low)?)),
        };
        let c_high = match known_high {
            Some(c) => c,
            None => *known_high.insert(side(probe(high)?)),
        };
        let low_ok = c_low == Some(!settled_high);
        let high_ok = c_high == Some(settled_high);
        if low_ok && high_ok {
            status = BoundaryStatus::Found;
            break;
        }
        if low == 0.0 && settled_high && c_low == Some(true) {
            status = BoundaryStatus::SettledAtZero;
            break;
        }
        if c_low.is_none() || c_high.is_none() {
            status = BoundaryStatus::Undetermined;
            break;
        }
        if !low_ok {
            low *= 0.5;
            known_low = None;
        }
        if !high_ok {
            high *= 2.0;
            known_high = None;
        }
    }
    let bracketed = status == BoundaryStatus::Found;
    if bracketed {
        while high - low > options.tolerance {
            let mid = 0.5 * (low + high);
            match side(probe(mid)?) {
                Some(s) if s == settled_high => high = mid,
                Some(_) => low = mid,
                None => {
                    status = BoundaryStatus::Undetermined;
                    break;
                }
            }
        }
        let (o, s) = if settled_high {
            (low, high)
        } else {
            (high, low)
        };
        oscillating = Some(o);
        settled = Some(s);
    }
    Ok(SimulatedBoundary {
        searched,
        status,
        gain: if status == BoundaryStatus::SettledAtZero {
            Some(0.0)
        } else {
            bracketed.then_some(0.5 * (low + high))
        },
        oscillating_gain: oscillating,
        settled_gain: settled,
        tolerance: options.tolerance,
        simulations,
        probes,
    })
}
