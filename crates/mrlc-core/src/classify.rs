//! Limit-cycle detection from the turning points of a trajectory.
//!
//! The classifier reads the sequence of θ extrema, not the final value. From
//! consecutive extrema it forms half-swing amplitudes aₖ = |θₖ₊₁ − θₖ|/2 and,
//! averaging two neighbours, an amplitude Aₖ per full period (free of any
//! offset or asymmetry). One period apart, the growth ratio is
//! g = Aₖ₊₂/Aₖ. Three amplitudes one period apart, through Aitken's Δ²,
//! give the amplitude the motion is heading to: A∞ = Aₙ + d₁·μ/(1 − μ) with
//! d₁ = Aₙ − Aₙ₋₂, μ = d₁/d₀ the contraction of the differences.
//!
//! * A linear (exponential) decay has Aₙ = c·rⁿ, so μ = r and A∞ = 0
//!   exactly, however slow the decay — which is what near the stability
//!   boundary separates a slowly dying oscillation from a limit cycle.
//! * A cycle being approached has μ ∈ (0, 1) and A∞ > 0; once |g − 1| is
//!   below the settle tolerance the cycle is settled.
//! * An oscillation that still grows with μ ≥ 1 has no finite A∞: the run
//!   was too short to tell, and the class is `undetermined`.
//!
//! Anything that fits none of these is `undetermined`, never a guess.

use crate::simulate::{Extremum, Simulation, Termination};
use serde::{Deserialize, Serialize};

/// The verdict on a run.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Class {
    /// The motion dies out (to the reference).
    Converged,
    /// A sustained periodic oscillation of non-zero amplitude.
    LimitCycle,
    /// The state ran away (past the position bound).
    Diverged,
    /// The run does not decide (too short, too few oscillations, or no
    /// consistent trend).
    Undetermined,
}

impl Class {
    pub fn as_str(&self) -> &'static str {
        match self {
            Class::Converged => "converged",
            Class::LimitCycle => "limit_cycle",
            Class::Diverged => "diverged",
            Class::Undetermined => "undetermined",
        }
    }
}

impl std::fmt::Display for Class {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Thresholds of the classifier.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClassifierOptions {
    /// Full periods at the end of the run averaged for the reported cycle.
    /// Default 3.
    pub settled_periods: usize,
    /// |g − 1| per period below which a cycle is settled. Default 1e-3.
    pub settle_tolerance: f64,
    /// Amplitude, as a fraction of the largest excursion, below which the
    /// motion is at rest. Default 1e-6.
    pub rest_fraction: f64,
    /// Absolute amplitude below which the motion is at rest, rad. Default 1e-9.
    pub rest_floor_rad: f64,
    /// A∞/Aₙ below which a decaying oscillation is heading to rest. Default 0.1.
    pub vanishing_fraction: f64,
    /// A∞/Aₙ above which a decaying oscillation is heading to a cycle. Default 0.5.
    pub persisting_fraction: f64,
}

impl Default for ClassifierOptions {
    fn default() -> Self {
        ClassifierOptions {
            settled_periods: 3,
            settle_tolerance: 1e-3,
            rest_fraction: 1e-6,
            rest_floor_rad: 1e-9,
            vanishing_fraction: 0.1,
            persisting_fraction: 0.5,
        }
    }
}

/// The classification of a run and the cycle it settled to.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Classification {
    pub class: Class,
    /// Half the peak-to-peak of θ over the last full period, rad (0 when
    /// converged to rest; `None` without oscillation).
    pub amplitude_rad: Option<f64>,
    /// Mean time between maxima over the last periods, s.
    pub period_s: Option<f64>,
    pub frequency_hz: Option<f64>,
    /// A(last period)/A(period before), averaged over the settled periods.
    pub growth_per_period: Option<f64>,
    /// A∞ of Aitken's extrapolation, rad, when it exists.
    pub extrapolated_amplitude_rad: Option<f64>,
    /// Full periods observed.
    pub periods_observed: usize,
    /// One sentence saying why.
    pub reason: String,
}

/// Classifies a simulated run.
pub fn classify(sim: &Simulation, options: &ClassifierOptions) -> Classification {
    if let Termination::PositionBound {
        time_s,
        position_rad,
        bound_rad,
    } = sim.termination
    {
        return Classification {
            class: Class::Diverged,
            amplitude_rad: None,
            period_s: None,
            frequency_hz: None,
            growth_per_period: None,
            extrapolated_amplitude_rad: None,
            periods_observed: sim.extrema.len() / 2,
            reason: format!("θ = {position_rad:.3} rad passed the bound of {bound_rad} rad at t = {time_s:.3} s"),
        };
    }
    let rest = options
        .rest_floor_rad
        .max(options.rest_fraction * sim.max_excursion_rad);
    let offset = (sim.final_state[0] - sim.final_reference_rad).abs();
    classify_extrema(&sim.extrema, rest, offset, options)
}

/// The classifier on a bare list of extrema; `rest_rad` is the amplitude
/// counted as rest and `final_offset_rad` the distance from the reference at
/// the end (used when there is no oscillation to read).
pub fn classify_extrema(
    extrema: &[Extremum],
    rest_rad: f64,
    final_offset_rad: f64,
    options: &ClassifierOptions,
) -> Classification {
    let half: Vec<f64> = extrema
        .windows(2)
        .map(|w| 0.5 * (w[1].position_rad - w[0].position_rad).abs())
        .collect();
    let amplitude: Vec<f64> = half.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect();
    let periods_observed = extrema.len().saturating_sub(1) / 2;
    let maxima: Vec<f64> = extrema
        .iter()
        .filter(|e| e.maximum)
        .map(|e| e.time_s)
        .collect();
    let m = options
        .settled_periods
        .max(1)
        .min(maxima.len().saturating_sub(1));
    let period_s =
        (m >= 1).then(|| (maxima[maxima.len() - 1] - maxima[maxima.len() - 1 - m]) / m as f64);
    let mut out = Classification {
        class: Class::Undetermined,
        amplitude_rad: amplitude.last().copied(),
        period_s,
        frequency_hz: period_s.map(|p| 1.0 / p),
        growth_per_period: None,
        extrapolated_amplitude_rad: None,
        periods_observed,
        reason: String::new(),
    };

    // Amplitudes one period (two half-swings) apart, newest last.
    let n = amplitude.len();
    if n < 5 {
        if final_offset_rad <= rest_rad && amplitude.last().is_none_or(|&a| a <= rest_rad) {
            out.class = Class::Converged;
            out.amplitude_rad = Some(0.0);
            out.reason = format!(
                "settled at the reference without sustained oscillation ({} turning points)",
                extrema.len()
            );
        } else {
            out.reason = format!(
                "too few oscillations to judge ({} turning points); run longer",
                extrema.len()
            );
        }
        return out;
    }
    let last = amplitude[n - 1];
    if last <= rest_rad {
        out.class = Class::Converged;
        out.amplitude_rad = Some(0.0);
        out.reason = format!("the oscillation decayed to rest (amplitude {last:.2e} rad)");
        return out;
    }
    let spans = options.settled_periods.max(1).min((n - 1) / 2);
    let growth = (last / amplitude[n - 1 - 2 * spans]).powf(1.0 / spans as f64);
    out.growth_per_period = Some(growth);
    if (growth - 1.0).abs() < options.settle_tolerance {
        out.class = Class::LimitCycle;
        out.extrapolated_amplitude_rad = Some(last);
        out.reason =
            format!("the amplitude settled to {last:.4} rad (growth {growth:.6} per period)");
        return out;
    }

    let d1 = amplitude[n - 1] - amplitude[n - 3];
    let d0 = amplitude[n - 3] - amplitude[n - 5];
    let mu = d1 / d0;
    let heading = (d0 != 0.0 && mu > 0.0 && mu < 1.0).then(|| last + d1 * mu / (1.0 - mu));
    out.extrapolated_amplitude_rad = heading;
    match heading {
        Some(limit) if growth < 1.0 && limit <= options.vanishing_fraction * last => {
            out.class = Class::Converged;
            out.amplitude_rad = Some(0.0);
            out.reason = format!("decaying geometrically to rest ({growth:.6} per period; extrapolated amplitude {limit:.2e} rad)");
        }
        Some(limit) if limit >= options.persisting_fraction * last => {
            out.class = Class::LimitCycle;
            out.reason = format!(
                "approaching a cycle of amplitude {limit:.4} rad (now {last:.4} rad, growth {growth:.6} per period, contraction {mu:.3})"
            );
        }
        _ if growth > 1.0 => {
            out.reason = format!("still growing at the end ({growth:.4} per period) with no settled amplitude in sight; run longer");
        }
        _ => {
            out.reason = format!("no consistent trend (growth {growth:.6} per period); run longer");
        }
    }
    out
}
