//! The no-limit-cycle boundary found by simulation (model.md §8, E7):
//! bisection on one gain with the full nonlinear model and the limit-cycle
//! classifier, the brute-force check of the conditions of
//! [`crate::linear::conditions`].
//!
//! Each probe simulates the free loop and classifies the run. It starts from
//! a deflection large enough that the driving clutch rolls off on the first
//! swing (θ0 = 1.5·(θ̇_m/G)/ω0, ω0 = √(k_T·kp/(J + b_lin·τ_T)) the loop's
//! natural frequency, unless a start is given; under a load, that far above
//! the loaded rest, model.md §13): below the roll-off the loop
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

use crate::classify::{Class, ClassifierOptions};
use crate::decide::{decide, displaced_from_rest, DecideOptions, DecidedBy, Run};
use crate::linear::conditions::{hurwitz_kd_min, hurwitz_kp_max};
use crate::linear::feedback::LinearLoop;
use crate::linear::plant::{Damping, LinearModel};
use crate::model::Model;
use crate::numerics::roots::{bisect_or_stop, Bracket, Tolerance};
use crate::simulate::{simulate, Scenario, SimulationError, SimulationOptions};
use crate::validate::{check, non_negative, positive, OutOfRange};
use serde::{Deserialize, Serialize};

/// Which gain was searched, and the other gain's value (held, from the
/// model).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SearchedGain {
    /// kd_min at this kp, A/rad: oscillating below, settled above.
    Kd {
        /// The held kp, A/rad.
        kp_a_per_rad: f64,
    },
    /// kp_max at this kd, A·s/rad: settled below, oscillating above.
    Kp {
        /// The held kd, A·s/rad.
        kd_a_s_per_rad: f64,
    },
}

impl SearchedGain {
    /// kd searched at the model's kp (`kd = true`), or kp at the model's kd.
    fn of(model: &Model, kd: bool) -> Self {
        if kd {
            SearchedGain::Kd {
                kp_a_per_rad: model.kp_a_per_rad(),
            }
        } else {
            SearchedGain::Kp {
                kd_a_s_per_rad: model.kd_a_s_per_rad(),
            }
        }
    }

    /// The model with the searched gain set to `gain`.
    fn model_at(&self, model: &Model, gain: f64) -> Result<Model, OutOfRange> {
        match *self {
            SearchedGain::Kd { kp_a_per_rad } => model.with_gains(kp_a_per_rad, gain),
            SearchedGain::Kp { kd_a_s_per_rad } => model.with_gains(gain, kd_a_s_per_rad),
        }
    }
}

/// How to search.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct BoundaryOptions {
    /// Initial bracket (low, high) on the searched gain; widened (low halved,
    /// high doubled, up to 6 times) until its ends fall on the two sides.
    /// Default `None`: from the exact boundary with fluid damping
    /// (0.5× and 2× it; (0, 0.01) A·s/rad when kd_min is 0, and (0, 0.01)
    /// or (0.05, 1) when the linear analysis does not apply).
    pub bracket: Option<(f64, f64)>,
    /// Bisection stops when the bracket is narrower than this, in the gain's
    /// unit. Default 1e-4.
    pub tolerance: f64,
    /// The run each probe starts with (end time, excitation). Default:
    /// [`Scenario::default`] with `end_s` = 200 s.
    pub scenario: Scenario,
    /// Initial θ of each probe, rad (the rest of the state zero); under a
    /// load, the deflection from the loaded rest, with the fields and the
    /// controller there (model.md §13). `None` (the default):
    /// 1.5·(θ̇_m/G)/ω0, see the module doc.
    pub initial_position_rad: Option<f64>,
    /// Longest run an undetermined probe is extended to, s. Default 1600.
    pub max_end_s: f64,
    /// How each probe is integrated. Default: its default.
    pub simulation: SimulationOptions,
    /// How each probe is classified. Default: its default.
    pub classifier: ClassifierOptions,
    /// How a probe the run alone leaves open is decided. Default: its default.
    pub decide: DecideOptions,
}

impl Default for BoundaryOptions {
    fn default() -> Self {
        BoundaryOptions {
            bracket: None,
            tolerance: 1e-4,
            scenario: Scenario {
                end_s: 200.0,
                ..Scenario::default()
            },
            initial_position_rad: None,
            max_end_s: 1600.0,
            simulation: SimulationOptions::default(),
            classifier: ClassifierOptions::default(),
            decide: DecideOptions::default(),
        }
    }
}

/// One simulated gain.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Probe {
    /// The searched gain's value (kd in A·s/rad or kp in A/rad).
    pub gain: f64,
    /// The class the simulation at this gain settled to.
    pub class: Class,
    /// Length of the run that decided (or the longest tried), s.
    pub end_s: f64,
    /// How the class was decided ([`crate::decide`]).
    pub decided_by: DecidedBy,
}

/// How the search ended, with what each ending knows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum BoundaryOutcome {
    /// Bracketed to the tolerance: the boundary is `gain`, the midpoint of
    /// the final bracket [`oscillating_gain`, `settled_gain`] (in either
    /// order).
    Found {
        /// Midpoint of the final bracket.
        gain: f64,
        /// The bracket end that oscillated.
        oscillating_gain: f64,
        /// The bracket end that settled.
        settled_gain: f64,
    },
    /// A probe stayed undetermined; the nearest decided gains on each side,
    /// where there are any.
    Undetermined {
        /// Nearest gain that oscillated.
        oscillating_gain: Option<f64>,
        /// Nearest gain that settled.
        settled_gain: Option<f64>,
    },
    /// No bracket with one end on each side was found.
    NotBracketed,
    /// The low end of the bracket is 0 and already settles: no oscillation
    /// at any gain in range (kd_min = 0).
    SettledAtZero,
}

/// The serialised name of an outcome (`status` in JSON).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, strum::IntoStaticStr)]
#[serde(rename_all = "snake_case")]
#[strum(serialize_all = "snake_case")]
pub enum BoundaryStatus {
    /// [`BoundaryOutcome::Found`].
    Found,
    /// [`BoundaryOutcome::Undetermined`].
    Undetermined,
    /// [`BoundaryOutcome::NotBracketed`].
    NotBracketed,
    /// [`BoundaryOutcome::SettledAtZero`].
    SettledAtZero,
}

impl BoundaryStatus {
    /// The serialised name.
    pub fn as_str(&self) -> &'static str {
        self.into()
    }
}

impl BoundaryOutcome {
    /// The boundary gain: the bracket's midpoint when found, 0 when settled
    /// at zero, otherwise none.
    pub fn gain(&self) -> Option<f64> {
        match *self {
            BoundaryOutcome::Found { gain, .. } => Some(gain),
            BoundaryOutcome::SettledAtZero => Some(0.0),
            _ => None,
        }
    }

    /// The nearest gains that oscillated and settled.
    pub fn sides(&self) -> (Option<f64>, Option<f64>) {
        match *self {
            BoundaryOutcome::Found {
                oscillating_gain,
                settled_gain,
                ..
            } => (Some(oscillating_gain), Some(settled_gain)),
            BoundaryOutcome::Undetermined {
                oscillating_gain,
                settled_gain,
            } => (oscillating_gain, settled_gain),
            _ => (None, None),
        }
    }

    /// The status name of this outcome.
    pub fn status(&self) -> BoundaryStatus {
        match self {
            BoundaryOutcome::Found { .. } => BoundaryStatus::Found,
            BoundaryOutcome::Undetermined { .. } => BoundaryStatus::Undetermined,
            BoundaryOutcome::NotBracketed => BoundaryStatus::NotBracketed,
            BoundaryOutcome::SettledAtZero => BoundaryStatus::SettledAtZero,
        }
    }
}

/// The boundary by simulation.
///
/// Serialised flat, as `{searched, status, gain, oscillating_gain,
/// settled_gain, tolerance, simulations, probes}`.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(into = "BoundaryRecord")]
pub struct SimulatedBoundary {
    /// Which gain was searched, at which value of the other.
    pub searched: SearchedGain,
    /// How the search ended.
    pub outcome: BoundaryOutcome,
    /// The bisection tolerance, in the gain's unit.
    pub tolerance: f64,
    /// Simulations run, extensions included.
    pub simulations: usize,
    /// Every probe in the order run.
    pub probes: Vec<Probe>,
}

impl SimulatedBoundary {
    /// The boundary gain, see [`BoundaryOutcome::gain`].
    pub fn gain(&self) -> Option<f64> {
        self.outcome.gain()
    }
}

/// The flat JSON form of a [`SimulatedBoundary`].
#[derive(Serialize)]
struct BoundaryRecord {
    searched: SearchedGain,
    status: BoundaryStatus,
    gain: Option<f64>,
    oscillating_gain: Option<f64>,
    settled_gain: Option<f64>,
    tolerance: f64,
    simulations: usize,
    probes: Vec<Probe>,
}

impl From<SimulatedBoundary> for BoundaryRecord {
    fn from(b: SimulatedBoundary) -> Self {
        let (oscillating_gain, settled_gain) = b.outcome.sides();
        BoundaryRecord {
            searched: b.searched,
            status: b.outcome.status(),
            gain: b.outcome.gain(),
            oscillating_gain,
            settled_gain,
            tolerance: b.tolerance,
            simulations: b.simulations,
            probes: b.probes,
        }
    }
}

impl BoundaryOptions {
    /// Checks the search settings (and the run they use) before any run.
    pub fn validate(&self) -> Result<(), SimulationError> {
        if let Some((low, high)) = self.bracket {
            non_negative("bracket low", low, "")?;
            check(
                "bracket high",
                high,
                high > low && high.is_finite(),
                "> bracket low and finite",
            )?;
        }
        positive("tolerance", self.tolerance, "")?;
        // The run first: a NaN end_s is named as itself, not as a
        // max_end_s it cannot be compared with.
        self.scenario.validate()?;
        check(
            "max_end_s",
            self.max_end_s,
            self.max_end_s >= self.scenario.end_s,
            ">= the scenario's end_s",
        )?;
        self.simulation.validate()
    }

    /// The bracket to start from: the given one, or one around the exact
    /// boundary with fluid damping.
    fn initial_bracket(&self, model: &Model, searched: SearchedGain) -> (f64, f64) {
        if let Some(bracket) = self.bracket {
            return bracket;
        }
        let exact = if model.controller().is_pd() && model.plant().load.is_none() {
            LinearModel::new(model, Damping::Fluid)
                .ok()
                .map(|lin| match searched {
                    SearchedGain::Kd { kp_a_per_rad } => hurwitz_kd_min(&lin, kp_a_per_rad),
                    SearchedGain::Kp { kd_a_s_per_rad } => hurwitz_kp_max(&lin, kd_a_s_per_rad),
                })
        } else {
            // Another law, or a loaded loop: its own exact boundary at the
            // model's gains (about the loaded rest of each kp, model.md §13).
            match searched {
                SearchedGain::Kd { .. } => LinearLoop::new(model, Damping::Fluid)
                    .ok()
                    .and_then(|l| l.kd_range())
                    .map(|r| r.kd_min),
                SearchedGain::Kp { .. } => {
                    LinearLoop::kp_max_of(model, Damping::Fluid).ok().flatten()
                }
            }
        };
        match (searched, exact) {
            (_, Some(e)) if e > 0.0 && e.is_finite() => (0.5 * e, 2.0 * e),
            (SearchedGain::Kd { .. }, _) => (0.0, 0.01),
            (SearchedGain::Kp { .. }, _) => (0.05, 1.0),
        }
    }
}

/// Runs and classifies the probes of one search, keeping their record.
struct Prober<'a> {
    model: &'a Model,
    searched: SearchedGain,
    options: &'a BoundaryOptions,
    simulations: usize,
    probes: Vec<Probe>,
}

impl Prober<'_> {
    /// Which side `gain` is on: `Some(true)` settled, `Some(false)`
    /// oscillating, `None` undetermined after the longest run allowed.
    fn settles(&mut self, gain: f64) -> Result<Option<bool>, SimulationError> {
        let m = self.searched.model_at(self.model, gain)?;
        let mut scenario = self.options.scenario.clone();
        let start = self
            .options
            .initial_position_rad
            .unwrap_or_else(|| crate::decide::rolling_start_rad(&m));
        let (state, controller_state) = displaced_from_rest(&m, start);
        scenario.initial_state = state;
        if !m.plant().load.is_none() {
            scenario.controller_state = controller_state;
        }
        loop {
            let sim = simulate(&m, &scenario, &self.options.simulation, |_| {})?;
            self.simulations += 1;
            let run = Run {
                model: &m,
                scenario: &scenario,
                options: &self.options.simulation,
                simulation: &sim,
            };
            let d = decide(&run, &self.options.classifier, &self.options.decide);
            let class = d.classification.class;
            if class != Class::Undetermined || scenario.end_s * 2.0 > self.options.max_end_s {
                self.probes.push(Probe {
                    gain,
                    class,
                    end_s: scenario.end_s,
                    decided_by: d.decided_by,
                });
                return Ok(match class {
                    Class::Converged | Class::QuantizationCycle => Some(true),
                    Class::LimitCycle | Class::Diverged => Some(false),
                    Class::Undetermined | Class::Neutral => None,
                });
            }
            scenario.end_s *= 2.0;
        }
    }
}

/// Where the bracketing phase ended.
enum Bracketing {
    /// (low, high) with one end on each side.
    Bracket(f64, f64),
    /// Ended without a bracket, with this outcome.
    Ended(BoundaryOutcome),
}

/// Widens the bracket (low halved, high doubled, up to 6 times) until its
/// ends fall on the two sides; each end's verdict is kept until it moves.
fn bracket(
    prober: &mut Prober,
    settled_high: bool,
    (mut low, mut high): (f64, f64),
) -> Result<Bracketing, SimulationError> {
    let (mut known_low, mut known_high) = (None, None);
    for _ in 0..=6 {
        let c_low = match known_low {
            Some(c) => c,
            None => *known_low.insert(prober.settles(low)?),
        };
        let c_high = match known_high {
            Some(c) => c,
            None => *known_high.insert(prober.settles(high)?),
        };
        let low_ok = c_low == Some(!settled_high);
        let high_ok = c_high == Some(settled_high);
        if low_ok && high_ok {
            return Ok(Bracketing::Bracket(low, high));
        }
        if low == 0.0 && settled_high && c_low == Some(true) {
            return Ok(Bracketing::Ended(BoundaryOutcome::SettledAtZero));
        }
        if c_low.is_none() || c_high.is_none() {
            let decided =
                |end: f64, c: Option<bool>, settled: bool| (c == Some(settled)).then_some(end);
            return Ok(Bracketing::Ended(BoundaryOutcome::Undetermined {
                oscillating_gain: decided(low, c_low, false).or(decided(high, c_high, false)),
                settled_gain: decided(low, c_low, true).or(decided(high, c_high, true)),
            }));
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
    Ok(Bracketing::Ended(BoundaryOutcome::NotBracketed))
}

/// The most bisection steps of a simulated search (each one simulation or
/// more): enough to halve any bracket of doubles to its last bit.
const MAX_BISECTIONS: u32 = 200;

/// Bisects a bracket down to the tolerance (or to [`MAX_BISECTIONS`]).
fn bisect(
    prober: &mut Prober,
    settled_high: bool,
    (low, high): (f64, f64),
) -> Result<BoundaryOutcome, SimulationError> {
    let orient = |low: f64, high: f64| {
        if settled_high {
            (low, high)
        } else {
            (high, low)
        }
    };
    let tolerance = Tolerance::Absolute(prober.options.tolerance);
    let mut failed = None;
    // "Holds" where the gain behaves like the low end of the bracket.
    let holds = |gain: f64| match prober.settles(gain) {
        Ok(verdict) => verdict.map(|s| s != settled_high),
        Err(e) => {
            failed = Some(e);
            None
        }
    };
    let edge = bisect_or_stop(holds, low, high, tolerance, MAX_BISECTIONS);
    if let Some(e) = failed {
        return Err(e);
    }
    Ok(match edge {
        Ok((root, Bracket { holds, fails })) => {
            let (oscillating_gain, settled_gain) = orient(holds, fails);
            BoundaryOutcome::Found {
                gain: root.value,
                oscillating_gain,
                settled_gain,
            }
        }
        Err(Bracket { holds, fails }) => {
            let (o, s) = orient(holds, fails);
            BoundaryOutcome::Undetermined {
                oscillating_gain: Some(o),
                settled_gain: Some(s),
            }
        }
    })
}

/// Finds the boundary on kd (`kd = true`: kd_min at the model's kp) or on
/// kp (kp_max at the model's kd) by bracketing and bisection.
pub(crate) fn search(
    model: &Model,
    kd: bool,
    options: &BoundaryOptions,
) -> Result<SimulatedBoundary, SimulationError> {
    options.validate()?;
    let searched = SearchedGain::of(model, kd);
    let start = options.initial_bracket(model, searched);
    let mut prober = Prober {
        model,
        searched,
        options,
        simulations: 0,
        probes: Vec::new(),
    };
    // Orientation: for kd the settled side is high, for kp it is low.
    let outcome = match bracket(&mut prober, kd, start)? {
        Bracketing::Bracket(low, high) => bisect(&mut prober, kd, (low, high))?,
        Bracketing::Ended(outcome) => outcome,
    };
    Ok(SimulatedBoundary {
        searched,
        outcome,
        tolerance: options.tolerance,
        simulations: prober.simulations,
        probes: prober.probes,
    })
}
