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
//! The rules, in order:
//!
//! 1. The amplitude changes by less than the integration noise from period
//!    to period: a settled cycle (`limit_cycle`).
//! 2. μ equals g: a pure exponential, the linear regime about the
//!    equilibrium. Aₙ = c·gⁿ gives A∞ = 0 exactly, however close g is to 1,
//!    which is what near the stability boundary separates a slowly dying
//!    oscillation (`converged`) from a cycle; growing (g > 1), the run ended
//!    before the growth saturated (`undetermined`).
//! 3. μ ∈ (0, 1): the motion heads to A∞ — to rest if A∞ is a small
//!    fraction of Aₙ (`converged`), to a cycle if it is a large one
//!    (`limit_cycle`).
//!
//! 4. With a quantised position (an encoder, `Simulation::quantum_rad`), a
//!    sustained or irregular oscillation whose last amplitudes are all at
//!    most `ClassifierOptions::quantization_counts` encoder steps is a
//!    `quantization_cycle`: chatter of a few counts of a loop that the
//!    linear analysis may call stable, not a roll-off cycle.
//!
//! 5. With a clock ([`classify_clocked`]: a sampled loop's sample period
//!    and encoder step), an undetermined or only extrapolated cycle whose
//!    last amplitudes stay within the jitter the clock explains, with no
//!    significant trend, is a settled `limit_cycle`: a clocked loop's cycle
//!    is sampled at a different phase every period, so its amplitude
//!    jitters by more than rule 1's integration noise.
//!
//! Anything that fits none of these is `undetermined`, never a guess.

use crate::simulate::{Extremum, Simulation, StuckInterval, Termination};
use serde::{Deserialize, Serialize};

/// The verdict on a run.
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    Hash,
    Serialize,
    Deserialize,
    strum::IntoStaticStr,
    strum::VariantArray,
)]
#[serde(rename_all = "snake_case")]
#[strum(serialize_all = "snake_case")]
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
    /// No position feedback (kp = 0): the link comes to rest wherever its
    /// motion dies out; there is no equilibrium to converge to
    /// ([`crate::decide`]).
    Neutral,
    /// A sustained oscillation of a few encoder counts: the chatter the
    /// quantised position measurement alone sustains (model.md §11).
    QuantizationCycle,
}

impl Class {
    /// The serialised name (`converged`, `limit_cycle`, `diverged`,
    /// `undetermined`, `neutral`, `quantization_cycle`).
    pub fn as_str(&self) -> &'static str {
        self.into()
    }
}

impl std::fmt::Display for Class {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.pad(self.as_str())
    }
}

/// Thresholds of the classifier.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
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
    /// Period-to-period amplitude change, as a fraction of the amplitude,
    /// that counts as integration noise: a cycle whose amplitude changes less
    /// is settled. Default 1e-5 (right for rtol ≤ 1e-6; raise it for looser
    /// tolerances).
    pub noise_fraction: f64,
    /// |μ − g| ≤ this·|g − 1| marks a pure exponential (the linear regime).
    /// Default 0.05.
    pub geometric_tolerance: f64,
    /// A∞/Aₙ below which a decaying oscillation is heading to rest. Default 0.1.
    pub vanishing_fraction: f64,
    /// A∞/Aₙ above which a decaying oscillation is heading to a cycle. Default 0.5.
    pub persisting_fraction: f64,
    /// With a quantised position: largest amplitude, in encoder counts, of
    /// a quantisation cycle. Default 5.
    pub quantization_counts: f64,
}

impl Default for ClassifierOptions {
    fn default() -> Self {
        ClassifierOptions {
            settled_periods: 3,
            settle_tolerance: 1e-3,
            rest_fraction: 1e-6,
            rest_floor_rad: 1e-9,
            noise_fraction: 1e-5,
            geometric_tolerance: 0.05,
            vanishing_fraction: 0.1,
            persisting_fraction: 0.5,
            quantization_counts: 5.0,
        }
    }
}

/// The classification of a run and the cycle it settled to.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Classification {
    /// The verdict.
    pub class: Class,
    /// The last full period's amplitude, rad: the mean of two neighbouring
    /// half-swings, each half the distance between consecutive turning
    /// points (0 when converged to rest; `None` without oscillation).
    pub amplitude_rad: Option<f64>,
    /// Mean time between maxima over the last periods, s.
    pub period_s: Option<f64>,
    /// 1/period, Hz.
    pub frequency_hz: Option<f64>,
    /// A(last period)/A(period before), averaged over the settled periods.
    pub growth_per_period: Option<f64>,
    /// A∞ of Aitken's extrapolation, rad, when it exists.
    pub extrapolated_amplitude_rad: Option<f64>,
    /// The verdict rests on Aitken's extrapolation (a geometric approach
    /// assumed), not on the run alone; [`crate::decide`] confirms it.
    pub extrapolated: bool,
    /// `amplitude_rad` in encoder counts, when the position is quantised
    /// (absent, and not serialised, otherwise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub amplitude_counts: Option<f64>,
    /// For a sampled loop's cycle settled on its clock (rule 5): the
    /// largest deviation of the amplitude from its mean over the tested
    /// periods, rad (absent, and not serialised, otherwise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub amplitude_jitter_rad: Option<f64>,
    /// Full periods observed.
    pub periods_observed: usize,
    /// One sentence saying why.
    pub reason: String,
}

/// Classifies a simulated run.
///
/// # Example
///
/// With a large kd the paper preset settles to rest (kd above kd_min, eq. 29):
///
/// ```
/// use mrlc_core::prelude::*;
///
/// let model = Preset::paper().model()?.with_gains(0.5, 0.05)?;
/// let scenario = Scenario { end_s: 60.0, ..Scenario::default() };
/// let sim = simulate(&model, &scenario, &SimulationOptions::default(), |_| {})?;
/// let c = classify(&sim, &ClassifierOptions::default());
/// assert_eq!(c.class, Class::Converged);
/// assert!(c.amplitude_rad.map_or(true, |a| a < 1e-3));
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn classify(sim: &Simulation, options: &ClassifierOptions) -> Classification {
    classify_about(sim, sim.final_reference_rad, options)
}

/// [`classify`] for a loop that rests at `rest_position_rad` (rad) rather
/// than at its reference: a load's steady error (model.md §13). A run that
/// ends there without oscillating has converged; the turning points'
/// amplitudes are free of any offset already.
pub fn classify_about(
    sim: &Simulation,
    rest_position_rad: f64,
    options: &ClassifierOptions,
) -> Classification {
    if let Termination::PositionBound {
        time_s,
        position_rad,
        bound_rad,
    } = sim.termination
    {
        return without_cycle(
            Class::Diverged,
            None,
            sim,
            format!("θ = {position_rad:.3} rad passed the bound of {bound_rad} rad at t = {time_s:.3} s"),
        );
    }
    if let Some(stick) = sim.stuck.last().filter(|s| s.until_end && s.holds) {
        return stuck_for_good(sim, stick);
    }
    let rest = options
        .rest_floor_rad
        .max(options.rest_fraction * sim.max_excursion_rad);
    let offset = (sim.final_state[0] - rest_position_rad).abs();
    let mut out = classify_extrema(&sim.extrema, rest, offset, options);
    if rest_position_rad != sim.final_reference_rad && out.reason.starts_with(AT_THE_REFERENCE) {
        let at_rest =
            format!("settled at its rest θ = {rest_position_rad:.6} rad (a load's steady error)");
        out.reason = out.reason.replacen(AT_THE_REFERENCE, &at_rest, 1);
    }
    if let Some(q) = sim.quantum_rad {
        out.amplitude_counts = out.amplitude_rad.map(|a| a / q);
        recognise_quantization_cycle(&mut out, &sim.extrema, rest, q, options);
    }
    out
}

/// A run that ends stuck by friction for good (model.md §13): at rest,
/// inside the stiction's dead band, which is not a cycle whatever came
/// before it.
fn stuck_for_good(sim: &Simulation, stick: &StuckInterval) -> Classification {
    without_cycle(
        Class::Converged,
        Some(0.0),
        sim,
        format!(
            "stuck by friction for good at θ = {:.6} rad since t = {:.3} s (error {:.3e} rad; the torque it settles to is inside ±F_s)",
            stick.position_rad,
            stick.start_s,
            sim.final_reference_rad - stick.position_rad
        ),
    )
}

/// A verdict without a cycle to measure: the class, its amplitude (none,
/// or 0 at rest) and why.
fn without_cycle(
    class: Class,
    amplitude_rad: Option<f64>,
    sim: &Simulation,
    reason: String,
) -> Classification {
    Classification {
        class,
        amplitude_rad,
        period_s: None,
        frequency_hz: None,
        growth_per_period: None,
        extrapolated_amplitude_rad: None,
        extrapolated: false,
        amplitude_counts: None,
        amplitude_jitter_rad: None,
        periods_observed: sim.extrema.len() / 2,
        reason,
    }
}

/// The clock of a sampled loop: what its settled cycle's amplitude may
/// jitter by from period to period (model.md §11).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sampling {
    /// Ts, the controller's sample period, s.
    pub sample_period_s: f64,
    /// The encoder's step q, rad, when the position is quantised.
    pub quantum_rad: Option<f64>,
}

impl Sampling {
    /// The largest jitter of a settled cycle of amplitude `amplitude_rad`
    /// and angular frequency `omega_rad_s`, rad: (ω·Ts)²·A + q/2. The loop
    /// reads its position once per Ts, at a phase of the cycle that moves
    /// from period to period; the hold's error changes with that phase in
    /// the second order of ω·Ts, and the position it reads is rounded to
    /// the count. (Measured: under a third of it on the paper-rig and its
    /// variants at Ts = 5–10 ms with 256 to 8000 counts per revolution.)
    pub fn jitter_bound_rad(&self, amplitude_rad: f64, omega_rad_s: f64) -> f64 {
        (omega_rad_s * self.sample_period_s).powi(2) * amplitude_rad
            + 0.5 * self.quantum_rad.unwrap_or(0.0)
    }
}

/// Fewest and most periods a clocked cycle's amplitude is tested over
/// (rule 5): half the periods observed, within these.
pub const CLOCK_PERIODS: (usize, usize) = (8, 32);

/// Classifies a run of a sampled loop, whose clock is `clock`: [`classify`],
/// then rule 5 (see the module docs) for a run it leaves undetermined or
/// whose cycle rests on extrapolation. Over the last half of the periods
/// observed (8 to 32, [`CLOCK_PERIODS`]) the amplitude, one a period, must
/// stay within [`Sampling::jitter_bound_rad`] of its mean; the least-squares
/// line through the amplitudes' logarithms must not move it by more than
/// that bound across the window, and its slope must be within three
/// standard errors of 0 or move the amplitude by less than its own largest
/// deviation from the mean (a slow pattern of the sampling phase is no
/// trend, a smooth exponential is).
pub fn classify_clocked(
    sim: &Simulation,
    clock: &Sampling,
    options: &ClassifierOptions,
) -> Classification {
    classify_clocked_about(sim, clock, sim.final_reference_rad, options)
}

/// [`classify_clocked`] for a loop that rests at `rest_position_rad`, as
/// [`classify_about`].
pub fn classify_clocked_about(
    sim: &Simulation,
    clock: &Sampling,
    rest_position_rad: f64,
    options: &ClassifierOptions,
) -> Classification {
    let mut out = classify_about(sim, rest_position_rad, options);
    let open =
        out.class == Class::Undetermined || (out.class == Class::LimitCycle && out.extrapolated);
    if open {
        settle_on_the_clock(&mut out, &sim.extrema, clock);
    }
    out
}

/// Rule 5 on the run's turning points.
fn settle_on_the_clock(out: &mut Classification, extrema: &[Extremum], clock: &Sampling) {
    let amplitude = swing_amplitudes(extrema);
    let n = amplitude.len();
    let periods = (n / 4).clamp(CLOCK_PERIODS.0, CLOCK_PERIODS.1);
    let (Some(period_s), true) = (out.period_s, n > 2 * periods) else {
        return;
    };
    let window: Vec<f64> = (0..=periods)
        .map(|j| amplitude[n - 1 - 2 * (periods - j)])
        .collect();
    let mean = window.iter().sum::<f64>() / window.len() as f64;
    let jitter = window.iter().map(|a| (a - mean).abs()).fold(0.0, f64::max);
    let bound = clock.jitter_bound_rad(mean, 2.0 * std::f64::consts::PI / period_s);
    let Some((slope, slope_std)) = log_trend(&window) else {
        return;
    };
    let drift = slope.abs() * periods as f64 * mean;
    let no_trend = slope.abs() <= 3.0 * slope_std || drift <= jitter;
    if !(jitter <= bound && drift <= bound && no_trend) {
        return;
    }
    let last = amplitude[n - 1];
    out.class = Class::LimitCycle;
    out.extrapolated = false;
    out.amplitude_rad = Some(last);
    out.extrapolated_amplitude_rad = Some(last);
    out.amplitude_jitter_rad = Some(jitter);
    let encoder = clock
        .quantum_rad
        .map_or(String::new(), |q| format!(", encoder step {q:.3e} rad"));
    out.reason = format!(
        "settled on the clock: over the last {periods} periods the amplitude stays within \
         {jitter:.2e} rad of {mean:.4} rad, within the {bound:.2e} rad the clock explains \
         (Ts = {} s{encoder}), with no trend ({slope:+.2e} ± {slope_std:.1e} per period)",
        clock.sample_period_s
    );
}

/// The slope of the least-squares line through ln aⱼ against j, with its
/// standard error; `None` with a non-positive amplitude.
fn log_trend(a: &[f64]) -> Option<(f64, f64)> {
    if a.iter().any(|&v| v <= 0.0) {
        return None;
    }
    let n = a.len() as f64;
    let k_mean = (n - 1.0) / 2.0;
    let y: Vec<f64> = a.iter().map(|v| v.ln()).collect();
    let y_mean = y.iter().sum::<f64>() / n;
    let sxx: f64 = (0..a.len()).map(|k| (k as f64 - k_mean).powi(2)).sum();
    let slope = y
        .iter()
        .enumerate()
        .map(|(k, v)| (k as f64 - k_mean) * (v - y_mean))
        .sum::<f64>()
        / sxx;
    let rss: f64 = y
        .iter()
        .enumerate()
        .map(|(k, v)| (v - y_mean - slope * (k as f64 - k_mean)).powi(2))
        .sum();
    Some((slope, (rss / (n - 2.0) / sxx).sqrt()))
}

/// Rule 4: a sustained or irregular oscillation (not one decaying to rest)
/// whose last 2·`settled_periods` + 1 swing amplitudes all lie above rest
/// and at most `quantization_counts` steps q.
fn recognise_quantization_cycle(
    out: &mut Classification,
    extrema: &[Extremum],
    rest_rad: f64,
    quantum_rad: f64,
    options: &ClassifierOptions,
) {
    if !matches!(out.class, Class::LimitCycle | Class::Undetermined) {
        return;
    }
    let amplitude = swing_amplitudes(extrema);
    let window = 2 * options.settled_periods.max(1) + 1;
    if amplitude.len() < window.max(5) {
        return;
    }
    let limit = options.quantization_counts * quantum_rad;
    let recent = &amplitude[amplitude.len() - window..];
    if recent.iter().all(|&a| a > rest_rad && a <= limit) {
        let last = amplitude[amplitude.len() - 1];
        out.class = Class::QuantizationCycle;
        out.amplitude_rad = Some(last);
        out.amplitude_counts = Some(last / quantum_rad);
        out.reason = format!(
            "a quantisation cycle: the last {window} swings are all at most {} encoder counts (now {:.2} counts, {last:.3e} rad)",
            options.quantization_counts,
            last / quantum_rad
        );
    }
}

/// How a run that settles without oscillating is described.
const AT_THE_REFERENCE: &str = "settled at the reference";

/// The classifier on a bare list of extrema; `rest_rad` is the amplitude
/// counted as rest and `final_offset_rad` the distance from where the loop
/// rests (its reference, or a load's steady error) at the end (used when
/// there is no oscillation to read).
pub fn classify_extrema(
    extrema: &[Extremum],
    rest_rad: f64,
    final_offset_rad: f64,
    options: &ClassifierOptions,
) -> Classification {
    let amplitude = swing_amplitudes(extrema);
    let period_s = mean_period_s(extrema, options);
    let mut out = Classification {
        class: Class::Undetermined,
        amplitude_rad: amplitude.last().copied(),
        period_s,
        frequency_hz: period_s.map(|p| 1.0 / p),
        growth_per_period: None,
        extrapolated_amplitude_rad: None,
        extrapolated: false,
        amplitude_counts: None,
        amplitude_jitter_rad: None,
        periods_observed: extrema.len().saturating_sub(1) / 2,
        reason: String::new(),
    };

    // Amplitudes one period (two half-swings) apart, newest last.
    let n = amplitude.len();
    if n < 5 {
        if final_offset_rad <= rest_rad && amplitude.last().is_none_or(|&a| a <= rest_rad) {
            out.class = Class::Converged;
            out.amplitude_rad = Some(0.0);
            out.reason = format!(
                "{AT_THE_REFERENCE} without sustained oscillation ({} turning points)",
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
    judge_trend(&mut out, &amplitude, options);
    out
}

/// The amplitude of each swing: the mean of two consecutive half-swings
/// (half the distance between neighbouring turning points), rad.
fn swing_amplitudes(extrema: &[Extremum]) -> Vec<f64> {
    let half: Vec<f64> = extrema
        .windows(2)
        .map(|w| 0.5 * (w[1].position_rad - w[0].position_rad).abs())
        .collect();
    half.windows(2).map(|w| 0.5 * (w[0] + w[1])).collect()
}

/// Mean time between maxima over the last `settled_periods` periods, s
/// (`None` with fewer than two maxima).
fn mean_period_s(extrema: &[Extremum], options: &ClassifierOptions) -> Option<f64> {
    let maxima: Vec<f64> = extrema
        .iter()
        .filter(|e| e.maximum)
        .map(|e| e.time_s)
        .collect();
    let m = options
        .settled_periods
        .max(1)
        .min(maxima.len().saturating_sub(1));
    (m >= 1).then(|| (maxima[maxima.len() - 1] - maxima[maxima.len() - 1 - m]) / m as f64)
}

/// The verdict from the trend of at least five amplitudes whose last is
/// above rest: settled, exponential, or heading to a limit (Aitken).
fn judge_trend(out: &mut Classification, amplitude: &[f64], options: &ClassifierOptions) {
    let n = amplitude.len();
    let last = amplitude[n - 1];
    let spans = options.settled_periods.max(1).min((n - 1) / 2);
    let growth = (last / amplitude[n - 1 - 2 * spans]).powf(1.0 / spans as f64);
    out.growth_per_period = Some(growth);
    let d1 = amplitude[n - 1] - amplitude[n - 3];
    let d0 = amplitude[n - 3] - amplitude[n - 5];
    let mu = d1 / d0;

    // Constant to within the integration noise: a settled cycle.
    if d1.abs().max(d0.abs()) <= options.noise_fraction * last {
        out.class = Class::LimitCycle;
        out.extrapolated_amplitude_rad = Some(last);
        out.reason =
            format!("the amplitude settled to {last:.4} rad (growth {growth:.8} per period)");
        return;
    }
    // A pure exponential (μ equal to the growth ratio): the linear regime
    // about the equilibrium, however close the ratio is to 1.
    if (mu - growth).abs() <= options.geometric_tolerance * (growth - 1.0).abs() {
        if growth < 1.0 {
            out.class = Class::Converged;
            out.amplitude_rad = Some(0.0);
            out.extrapolated_amplitude_rad = Some(0.0);
            out.reason = format!("decaying exponentially to rest ({growth:.6} per period)");
        } else {
            out.reason = format!(
                "growing exponentially ({growth:.6} per period): the equilibrium is unstable, but the run ends before the growth saturates; run longer"
            );
        }
        return;
    }
    let heading = (mu > 0.0 && mu < 1.0).then(|| last + d1 * mu / (1.0 - mu));
    out.extrapolated_amplitude_rad = heading;
    out.extrapolated = heading.is_some();
    match heading {
        Some(limit) if growth < 1.0 && limit <= options.vanishing_fraction * last => {
            out.class = Class::Converged;
            out.amplitude_rad = Some(0.0);
            out.reason = format!(
                "decaying to rest ({growth:.6} per period; extrapolated amplitude {limit:.2e} rad)"
            );
        }
        Some(limit) if limit >= options.persisting_fraction * last => {
            out.class = Class::LimitCycle;
            out.reason = if (growth - 1.0).abs() < options.settle_tolerance {
                format!("settled to a cycle of amplitude {last:.4} rad (growth {growth:.6} per period, heading to {limit:.4} rad)")
            } else {
                format!(
                    "approaching a cycle of amplitude {limit:.4} rad (now {last:.4} rad, growth {growth:.6} per period, contraction {mu:.3} per period)"
                )
            };
        }
        _ => {
            out.reason = format!("no consistent trend (growth {growth:.6} per period, difference ratio {mu:.3}); run longer");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Alternating extrema ±A(k) about `offset`, half a period of 5 s apart.
    fn extrema(count: usize, offset: f64, amplitude: impl Fn(f64) -> f64) -> Vec<Extremum> {
        (0..count)
            .map(|k| {
                let maximum = k % 2 == 0;
                let a = amplitude(k as f64 / 2.0);
                Extremum {
                    time_s: 2.5 * k as f64,
                    position_rad: offset + if maximum { a } else { -a },
                    maximum,
                }
            })
            .collect()
    }

    fn verdict(e: &[Extremum]) -> Classification {
        classify_extrema(e, 1e-9, 1.0, &ClassifierOptions::default())
    }

    #[test]
    fn slow_exponential_decay_converges_however_close_to_neutral() {
        for ratio in [0.5, 0.99, 0.9999] {
            let c = verdict(&extrema(40, 0.3, |k| 0.5 * f64::powf(ratio, k)));
            assert_eq!(c.class, Class::Converged, "ratio {ratio}: {}", c.reason);
            assert!((c.growth_per_period.unwrap() - ratio).abs() < 1e-9);
            assert!((c.period_s.unwrap() - 5.0).abs() < 1e-12);
        }
    }

    #[test]
    fn slow_exponential_growth_is_undetermined_not_a_cycle() {
        for ratio in [1.0001, 1.01] {
            let c = verdict(&extrema(120, 0.0, |k| 0.5 * f64::powf(ratio, k)));
            assert_eq!(c.class, Class::Undetermined, "ratio {ratio}: {}", c.reason);
        }
    }

    #[test]
    fn approach_to_a_cycle_extrapolates_its_amplitude() {
        // From inside and from outside, contraction 0.8 per period.
        for start in [0.5, 4.0] {
            let c = verdict(&extrema(40, -0.2, |k| {
                2.0 + (start - 2.0) * f64::powf(0.8, k)
            }));
            assert_eq!(c.class, Class::LimitCycle, "{}", c.reason);
            assert!(
                (c.extrapolated_amplitude_rad.unwrap() - 2.0).abs() < 1e-6,
                "{c:?}"
            );
        }
    }

    #[test]
    fn settled_cycle_with_integration_noise() {
        let noise = |k: f64| 1e-7 * (k * 12.9898).sin();
        let c = verdict(&extrema(60, 0.0, |k| 2.4 + noise(k)));
        assert_eq!(c.class, Class::LimitCycle, "{}", c.reason);
        assert!((c.amplitude_rad.unwrap() - 2.4).abs() < 1e-6);
    }

    #[test]
    fn too_few_turning_points() {
        let e = extrema(3, 0.0, |_| 1.0);
        assert_eq!(
            classify_extrema(&e, 1e-9, 1.0, &ClassifierOptions::default()).class,
            Class::Undetermined
        );
        assert_eq!(
            classify_extrema(&[], 1e-9, 1e-12, &ClassifierOptions::default()).class,
            Class::Converged
        );
    }
}

#[cfg(test)]
mod name_tests {
    use super::Class;
    use crate::boundary::BoundaryStatus;
    use crate::linear::Damping;
    use crate::prediction::{RollOffModel, Validity};

    fn serde_name<T: serde::Serialize>(value: &T) -> String {
        serde_json::to_value(value)
            .unwrap()
            .as_str()
            .unwrap()
            .to_string()
    }

    #[test]
    fn printed_names_are_the_serialised_names() {
        use Class::*;
        for c in [
            Converged,
            LimitCycle,
            Diverged,
            Undetermined,
            Neutral,
            QuantizationCycle,
        ] {
            assert_eq!(c.as_str(), serde_name(&c));
        }
        for d in [Damping::Paper, Damping::Fluid] {
            assert_eq!(d.as_str(), serde_name(&d));
        }
        use RollOffModel::*;
        for r in [ClutchLaw, ClutchLawAlongCycle, PaperDeadZone] {
            assert_eq!(r.as_str(), serde_name(&r));
        }
        use BoundaryStatus as B;
        for b in [B::Found, B::Undetermined, B::NotBracketed, B::SettledAtZero] {
            assert_eq!(b.as_str(), serde_name(&b));
        }
        use Validity as V;
        for v in [
            V::VelocityBeyondMotorSpeed,
            V::YieldLawSaturated,
            V::SaturationNotModelled,
            V::FrozenFieldFallback,
            V::HoldApproximationPoor,
            V::QuantizationIgnored,
        ] {
            assert_eq!(v.as_str(), serde_name(&v));
        }
    }
}
