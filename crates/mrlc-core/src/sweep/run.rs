//! Evaluating grid points: one full simulation and classification each,
//! in parallel on a local thread pool, results in the order asked for.

use super::error::SweepError;
use super::grid::Grid;
use crate::classify::{Class, ClassifierOptions};
use crate::decide::{decide, DecideOptions, DecidedBy, Run};
use crate::preset::{Key, Preset};
use crate::simulate::{simulate, Scenario, SimulationOptions};
use crate::validate::{self, OutOfRange};
use rayon::prelude::*;

/// How each point is simulated and classified.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct PointOptions {
    /// Initial state, run length and excitation. Default: the
    /// [`Scenario::default`] start (θ = 0.5 rad, at rest, no field) run for
    /// 100 s, about 20 periods of the paper preset's limit cycles.
    pub scenario: Scenario,
    /// Default: [`SimulationOptions::default`] (Dormand–Prince, rtol 1e-8,
    /// atol 1e-10, no samples).
    pub simulation: SimulationOptions,
    /// Default: [`ClassifierOptions::default`].
    pub classifier: ClassifierOptions,
    /// How a point the run alone leaves open is decided (orbits, a longer
    /// run). Default: [`DecideOptions::default`].
    pub decide: DecideOptions,
}

impl Default for PointOptions {
    fn default() -> Self {
        PointOptions {
            scenario: Scenario {
                end_s: 100.0,
                ..Scenario::default()
            },
            simulation: SimulationOptions::default(),
            classifier: ClassifierOptions::default(),
            decide: DecideOptions::default(),
        }
    }
}

/// The class of a point: the classifier's verdict, or `Failed` when the
/// point could not be simulated (an integration error, e.g. the step limit).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PointClass {
    /// The classifier's verdict.
    Classified(Class),
    /// The point could not be simulated.
    Failed,
}

impl PointClass {
    /// Every class, in the order maps and summaries list them: the
    /// classifier's, in [`Class`]'s order, then `failed`.
    pub fn all() -> impl Iterator<Item = PointClass> {
        use strum::VariantArray;
        Class::VARIANTS
            .iter()
            .map(|&class| PointClass::Classified(class))
            .chain([PointClass::Failed])
    }

    /// The serialised name (a [`Class`]'s, or `failed`).
    pub fn as_str(&self) -> &'static str {
        match self {
            PointClass::Classified(class) => class.as_str(),
            PointClass::Failed => "failed",
        }
    }

    /// The inverse of [`PointClass::as_str`].
    pub fn parse(text: &str) -> Option<PointClass> {
        PointClass::all().find(|c| c.as_str() == text)
    }
}

impl std::fmt::Display for PointClass {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The outcome of one point (one row of a map).
#[derive(Debug, Clone, PartialEq)]
pub struct PointResult {
    /// The point's class.
    pub class: PointClass,
    /// Amplitude of the last full period, rad (0 when converged).
    pub amplitude_rad: Option<f64>,
    /// 1/period of the last periods, Hz.
    pub frequency_hz: Option<f64>,
    /// A(last period)/A(period before).
    pub growth_per_period: Option<f64>,
    /// How the class was decided.
    pub decided_by: DecidedBy,
    /// Why, in one sentence (the classifier's reason or the error).
    pub reason: String,
}

/// Simulates and classifies grid point `index`.
pub fn evaluate_point(grid: &Grid, index: usize, options: &PointOptions) -> PointResult {
    match grid.preset_at(index) {
        Ok(preset) => evaluate_preset(&preset, options),
        Err(e) => PointResult::failed(e.to_string()),
    }
}

/// Simulates and classifies one preset at its gains.
pub fn evaluate_preset(preset: &Preset, options: &PointOptions) -> PointResult {
    let model = match preset.model() {
        Ok(model) => model,
        Err(e) => return PointResult::failed(e.to_string()),
    };
    match simulate(&model, &options.scenario, &options.simulation, |_| {}) {
        Ok(simulation) => {
            let run = Run {
                model: &model,
                scenario: &options.scenario,
                options: &options.simulation,
                simulation: &simulation,
            };
            let d = decide(&run, &options.classifier, &options.decide);
            let c = d.classification;
            PointResult {
                class: PointClass::Classified(c.class),
                amplitude_rad: c.amplitude_rad,
                frequency_hz: c.frequency_hz,
                growth_per_period: c.growth_per_period,
                decided_by: d.decided_by,
                reason: c.reason,
            }
        }
        Err(e) => PointResult::failed(e.to_string()),
    }
}

/// Simulates and classifies `base` with `key` at each of `values` (a line
/// sweep, as `mrlc continue` checks its branch with), in parallel on the
/// global pool; the results are in the order of `values`. A value the
/// preset refuses is a [`PointClass::Failed`] point with the reason.
///
/// ```
/// use mrlc_core::prelude::*;
/// use mrlc_core::preset::Key;
/// use mrlc_core::sweep::{evaluate_line, PointClass, PointOptions};
///
/// let mut options = PointOptions::default();
/// options.scenario.end_s = 100.0;
/// let line = evaluate_line(&Preset::paper(), &Key::Kp, &[0.1, 0.5], &options);
/// // kp 0.1 settles, kp 0.5 oscillates (Figs. 10-11).
/// assert_eq!(line[0].class, PointClass::Classified(Class::Converged));
/// assert_eq!(line[1].class, PointClass::Classified(Class::LimitCycle));
/// ```
pub fn evaluate_line(
    base: &Preset,
    key: &Key,
    values: &[f64],
    options: &PointOptions,
) -> Vec<PointResult> {
    values
        .par_iter()
        .with_max_len(1)
        .map(|&value| match base.with(key, value) {
            Ok(preset) => evaluate_preset(&preset, options),
            Err(e) => PointResult::failed(format!("{key} = {value}: {e}")),
        })
        .collect()
}

impl PointResult {
    fn failed(reason: String) -> PointResult {
        PointResult {
            class: PointClass::Failed,
            amplitude_rad: None,
            frequency_hz: None,
            growth_per_period: None,
            decided_by: DecidedBy::Undecided,
            reason,
        }
    }

    /// Checks the values a result can hold, for a result read back from a
    /// file (a map's journal): the amplitude in 0..=2·`position_bound_rad`
    /// (a run stops as diverged once |θ − θ_ref| passes the bound, so no
    /// half or whole swing is larger), the frequency > 0 and finite, the
    /// growth ratio ≥ 0 and finite.
    ///
    /// ```
    /// use mrlc_core::sweep::{evaluate_preset, PointOptions};
    /// use mrlc_core::Preset;
    ///
    /// let options = PointOptions::default();
    /// let mut result = evaluate_preset(&Preset::paper(), &options);
    /// assert!(result.validate(options.simulation.position_bound_rad).is_ok());
    /// result.amplitude_rad = Some(1e300);
    /// assert!(result.validate(options.simulation.position_bound_rad).is_err());
    /// ```
    pub fn validate(&self, position_bound_rad: f64) -> Result<(), OutOfRange> {
        if let Some(a) = self.amplitude_rad {
            validate::within("amplitude_rad", a, 0.0, 2.0 * position_bound_rad, "rad")?;
        }
        if let Some(f) = self.frequency_hz {
            validate::positive("frequency_hz", f, "Hz")?;
        }
        if let Some(g) = self.growth_per_period {
            validate::non_negative("growth_per_period", g, "")?;
        }
        Ok(())
    }
}

/// Most worker threads [`evaluate`] starts: well above the cores of the
/// machines this tool targets, low enough that a slip (`--threads 100000`)
/// cannot exhaust the process's threads.
pub const MAX_THREADS: usize = 256;

/// A worker thread count, checked: 1..=[`MAX_THREADS`].
///
/// ```
/// use mrlc_core::sweep::check_threads;
///
/// assert_eq!(check_threads(4), Ok(4));
/// assert!(check_threads(0).is_err());
/// assert!(check_threads(100_000).is_err());
/// ```
pub fn check_threads(threads: usize) -> Result<usize, OutOfRange> {
    validate::within("threads", threads as f64, 1.0, MAX_THREADS as f64, "").map(|_| threads)
}

/// Evaluates the grid points `indices` on a pool of `threads` worker threads
/// (`None`: one per core; at most [`MAX_THREADS`]), calling `on_done(index, &result)` from the worker
/// as each point finishes (in any order). Returns the results in the order of
/// `indices`, identical for any thread count.
pub fn evaluate(
    grid: &Grid,
    indices: &[usize],
    options: &PointOptions,
    threads: Option<usize>,
    on_done: impl Fn(usize, &PointResult) + Sync,
) -> Result<Vec<PointResult>, SweepError> {
    Ok(evaluate_on(
        &worker_pool(threads)?,
        grid,
        indices,
        options,
        on_done,
    ))
}

/// A pool of `threads` worker threads for [`evaluate_on`] (`None`: one per
/// core; at most [`MAX_THREADS`]): a local pool, so the caller's thread
/// count holds whatever the global pool is. One pool serves every chunk of
/// a map computed in parts.
pub fn worker_pool(threads: Option<usize>) -> Result<rayon::ThreadPool, SweepError> {
    if let Some(threads) = threads {
        check_threads(threads)?;
    }
    let threads = threads.unwrap_or(0);
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| SweepError::ThreadPool {
            threads,
            reason: e.to_string(),
        })
}

/// [`evaluate`] on a pool the caller keeps.
pub fn evaluate_on(
    pool: &rayon::ThreadPool,
    grid: &Grid,
    indices: &[usize],
    options: &PointOptions,
    on_done: impl Fn(usize, &PointResult) + Sync,
) -> Vec<PointResult> {
    pool.install(|| {
        indices
            .par_iter()
            // One point per task: a point costs milliseconds, and neighbouring
            // points cost very different amounts (limit cycles vs. rest).
            .with_max_len(1)
            .map(|&index| {
                let result = evaluate_point(grid, index, options);
                on_done(index, &result);
                result
            })
            .collect()
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::preset::Preset;
    use crate::sweep::Axis;

    fn small_grid() -> Grid {
        Grid::new(
            Preset::paper(),
            Axis::parse("kp=0.1:0.7:3").unwrap(),
            Axis::parse("kd=0:0.04:3").unwrap(),
        )
        .unwrap()
    }

    #[test]
    fn results_do_not_depend_on_the_thread_count() {
        let grid = small_grid();
        let options = PointOptions {
            scenario: Scenario {
                end_s: 40.0,
                ..PointOptions::default().scenario
            },
            ..PointOptions::default()
        };
        // Reversed, to check the results follow the order asked for.
        let indices: Vec<usize> = (0..grid.len()).rev().collect();
        let one = evaluate(&grid, &indices, &options, Some(1), |_, _| {}).unwrap();
        let three = evaluate(&grid, &indices, &options, Some(3), |_, _| {}).unwrap();
        assert_eq!(one, three);
        for (&i, r) in indices.iter().zip(&one) {
            assert_eq!(*r, evaluate_point(&grid, i, &options));
        }
        let at = |i: usize| &one[indices.iter().position(|&j| j == i).unwrap()];
        // kp = 0.7, kd = 0 (point 2) oscillates; kp = 0.1, kd = 0.04 (point
        // 6) converges: the paper preset's behaviour (COMMON.md facts).
        assert_eq!(at(2).class, PointClass::Classified(Class::LimitCycle));
        assert_eq!(at(6).class, PointClass::Classified(Class::Converged));
    }

    #[test]
    fn classes_round_trip_through_their_names() {
        for c in PointClass::all() {
            assert_eq!(PointClass::parse(c.as_str()), Some(c));
        }
        assert_eq!(PointClass::parse("stable"), None);
    }

    /// Regression (found by the Python front end): `quantization_cycle`
    /// was missing from a hand-written list of the classes, so a map's
    /// summary never counted it and a journal with such a row could not be
    /// resumed. The list is now derived from [`Class`]; every class the
    /// classifier can give must parse back.
    #[test]
    fn every_class_of_the_classifier_is_a_point_class() {
        use strum::VariantArray;
        assert!(Class::VARIANTS.contains(&Class::QuantizationCycle));
        for &class in Class::VARIANTS {
            assert_eq!(
                PointClass::parse(class.as_str()),
                Some(PointClass::Classified(class)),
                "{class:?}"
            );
        }
    }
}
