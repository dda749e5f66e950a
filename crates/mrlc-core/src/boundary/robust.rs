//! Robust bounds over a box of uncertain values (docs/analysis.md, "Robust
//! bounds"): the worst case of kd_min, kp_max, the margins or a solved value
//! when some preset values are only known to lie in ranges (a viscosity
//! that falls as the fluid warms, a payload's inertia, ν, λ).
//!
//! Each quantity is evaluated at every corner of the box and on a grid of
//! [`RobustOptions::grid_points`] values per key; the worst grid point is
//! then refined by a compass search inside the box. Where the quantity is
//! monotone along every grid line of every key, its worst case is at a
//! corner and the corners are exact (a coordinatewise monotone function
//! takes its extremes at corners); the report says so, and says when the
//! worst case was found inside the box instead.
//!
//! ```
//! use mrlc_core::boundary::robust::{robust_bounds, RobustOptions, UncertainRange};
//! use mrlc_core::prelude::*;
//!
//! let preset = Preset::paper().with_gains(0.5, 0.03)?;
//! let ranges = vec!["fluid.viscosity_pa_s=0.1:0.3".parse::<UncertainRange>()?];
//! let r = robust_bounds(&preset, &ranges, None, &RobustOptions::default())?;
//! let kd_min = r.worst.iter().find(|w| w.quantity == "kd_min_a_s_per_rad").unwrap();
//! // Less fluid damping (thinner, warmer fluid) needs more kd.
//! assert!(kd_min.corners_exact && kd_min.at[0].value == 0.1);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

use super::bounds::{kd_min, kd_range, kp_max, BoundError, Method};
use super::solve::{solve, Side, SolveError, SolveOptions};
use crate::linear::margins::{margins, MarginsError};
use crate::linear::plant::Damping;
use crate::numerics::compass::{compass_maximise, CompassOptions};
use crate::preset::{Key, Preset, PresetError, Setting, SettingValue};
use crate::validate::{check, finite, OutOfRange};
use serde::{Deserialize, Serialize};
use std::str::FromStr;

/// The most uncertain keys of one box (2^4 corners, 4^4 grid points).
pub const MAX_RANGES: usize = 4;

/// One uncertain value: `KEY=LO:HI`.
#[derive(Debug, Clone, PartialEq)]
pub struct UncertainRange {
    /// The key.
    pub key: Key,
    /// Low end, in the key's unit.
    pub low: f64,
    /// High end (≥ low), in the key's unit.
    pub high: f64,
}

/// Why a robust bound was refused.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RobustError {
    /// A range that is not KEY=LO:HI.
    #[error(
        "bad range `{text}`: {reason} (expected KEY=LO:HI, e.g. fluid.viscosity_pa_s=0.1:0.3)"
    )]
    BadRange {
        /// The text given.
        text: String,
        /// Why.
        reason: String,
    },
    /// An end out of range (LO > HI, non-finite).
    #[error(transparent)]
    OutOfRange(#[from] OutOfRange),
    /// The key or a value of the box is refused by the preset.
    #[error(transparent)]
    Preset(#[from] PresetError),
    /// A key given twice, a gain, or the solved key.
    #[error("range `{key}`: {reason}")]
    Key {
        /// The key.
        key: String,
        /// Why it cannot be a range here.
        reason: String,
    },
    /// Too many ranges.
    #[error("{count} ranges given; at most {MAX_RANGES} are allowed (2^{MAX_RANGES} corners)")]
    TooManyRanges {
        /// How many were given.
        count: usize,
    },
    /// The margins at a point of the box cannot be computed.
    #[error(transparent)]
    Margins(#[from] MarginsError),
    /// A bound at a point of the box cannot be computed.
    #[error(transparent)]
    Bound(#[from] BoundError),
    /// The solved key at a point of the box.
    #[error(transparent)]
    Solve(#[from] SolveError),
}

impl FromStr for UncertainRange {
    type Err = RobustError;

    fn from_str(text: &str) -> Result<Self, RobustError> {
        let bad = |reason: &str| RobustError::BadRange {
            text: text.into(),
            reason: reason.into(),
        };
        let (key, span) = text.split_once('=').ok_or_else(|| bad("no `=`"))?;
        let key: Key = key.parse()?;
        let (lo, hi) = span
            .split_once(':')
            .ok_or_else(|| bad("no `:` between LO and HI"))?;
        let number = |s: &str| {
            s.trim()
                .parse::<f64>()
                .map_err(|_| bad("LO and HI must be numbers"))
        };
        let (low, high) = (number(lo)?, number(hi)?);
        UncertainRange::new(key, low, high)
    }
}

impl UncertainRange {
    /// A range, checked: finite ends with low ≤ high.
    pub fn new(key: Key, low: f64, high: f64) -> Result<Self, RobustError> {
        let field = format!("range {} (LO)", key.name());
        finite(&field, low)?;
        finite(&format!("range {} (HI)", key.name()), high)?;
        check(&field, low, low <= high, format!("LO ≤ HI = {high}"))?;
        Ok(UncertainRange { key, low, high })
    }
}

/// How to search the box.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub struct RobustOptions {
    /// The linear damping. Default: [`Damping::Fluid`].
    pub damping: Damping,
    /// Grid values per key (ends included); `None`: 9 for one or two keys,
    /// 5 for three, 4 for four.
    pub grid_points: Option<usize>,
    /// Largest number of evaluations of the compass search per quantity.
    /// Default 40.
    pub refine_evaluations: usize,
}

impl Default for RobustOptions {
    fn default() -> Self {
        RobustOptions {
            damping: Damping::Fluid,
            grid_points: None,
            refine_evaluations: 40,
        }
    }
}

/// A key's value at a point of the box.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct KeyValue {
    /// The key.
    pub key: String,
    /// Its value, in the key's unit.
    pub value: f64,
}

/// How a worst case was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FoundBy {
    /// At a corner of the box.
    Corner,
    /// At an interior point of the grid or the compass search.
    Interior,
}

/// The worst case of one quantity over the box.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WorstCase {
    /// The quantity, with its unit (`kd_min_a_s_per_rad`, `phase_margin_deg`, ...).
    pub quantity: String,
    /// `largest` or `smallest`: which end is the worst.
    pub worst_is: String,
    /// Its value at the nominal preset.
    pub nominal: f64,
    /// Its worst value over the box.
    pub worst: f64,
    /// Where.
    pub at: Vec<KeyValue>,
    /// Corner or interior.
    pub found_by: FoundBy,
    /// Monotone along every grid line of every key.
    pub monotone: bool,
    /// Monotonicity makes the corners exact: the worst case is the worst corner.
    pub corners_exact: bool,
    /// Points evaluated for this quantity.
    pub evaluations: usize,
}

/// The range of one key, as reported.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RangeRecord {
    /// The key.
    pub key: String,
    /// Its unit.
    pub unit: String,
    /// Low end.
    pub low: f64,
    /// High end.
    pub high: f64,
}

/// The robust bounds over one box.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobustBounds {
    /// The box.
    pub ranges: Vec<RangeRecord>,
    /// The damping used.
    pub damping: Damping,
    /// Grid values per key.
    pub grid_points_per_key: usize,
    /// The worst case of each quantity.
    pub worst: Vec<WorstCase>,
    /// The operating point is stable (linearised) at every point evaluated.
    pub stable_over_box: bool,
}

/// The quantities of one point of the box (`None`: infinite or absent).
#[derive(Debug, Clone, Copy, PartialEq)]
struct PointValues {
    values: [Option<f64>; QUANTITIES.len() + 1],
    stable: bool,
}

/// (name, worst is the largest) of each quantity, in report order; the
/// solved value comes last when asked for.
const QUANTITIES: [(&str, bool); 6] = [
    ("kd_min_a_s_per_rad", true),
    ("kp_max_a_per_rad", false),
    ("gain_margin_db", false),
    ("phase_margin_deg", false),
    ("delay_margin_s", false),
    ("dominant_damping_ratio", false),
];

/// The box as settings applied to a preset.
struct Evaluator<'a> {
    base: &'a Preset,
    ranges: &'a [UncertainRange],
    solve: Option<(&'a Key, SolveOptions)>,
    damping: Damping,
}

impl Evaluator<'_> {
    fn preset_at(&self, point: &[f64]) -> Result<Preset, PresetError> {
        let settings: Vec<Setting> = self
            .ranges
            .iter()
            .zip(point)
            .map(|(r, &v)| Setting {
                key: r.key.clone(),
                value: SettingValue::Number(v),
            })
            .collect();
        self.base.with_settings(&settings)
    }

    fn evaluate(&self, point: &[f64]) -> Result<PointValues, RobustError> {
        let preset = self.preset_at(point)?;
        let model = preset.model()?;
        let m = margins(&model, self.damping)?;
        let exact = Method::Exact(self.damping);
        let solved = match &self.solve {
            Some((key, options)) => Some(solve(&preset, key, options)?.boundary_value),
            None => None,
        };
        Ok(PointValues {
            values: [
                Some(kd_min(&model, exact)?),
                Some(kp_max(&model, exact)?),
                Some(m.gain_margin_db.unwrap_or(f64::INFINITY)),
                m.phase_margin_deg,
                Some(m.delay_margin_s.unwrap_or(0.0)),
                Some(m.dominant_pole.damping_ratio),
                solved,
            ],
            stable: m.stable,
        })
    }
}

/// Checks a box: at most [`MAX_RANGES`] keys, each once, none a gain nor
/// the solved key.
pub fn check_ranges(ranges: &[UncertainRange], solve: Option<&Key>) -> Result<(), RobustError> {
    if ranges.len() > MAX_RANGES {
        return Err(RobustError::TooManyRanges {
            count: ranges.len(),
        });
    }
    for (i, r) in ranges.iter().enumerate() {
        let refuse = |reason: &str| {
            Err(RobustError::Key {
                key: r.key.name().into(),
                reason: reason.into(),
            })
        };
        if r.key.is_gain() {
            return refuse(
                "the gains are the operating point (--kp, --kd), not an uncertain value",
            );
        }
        if ranges[..i].iter().any(|o| o.key.path() == r.key.path()) {
            return refuse("given twice");
        }
        if solve.is_some_and(|k| k.path() == r.key.path()) {
            return refuse("it is also the key solved for");
        }
    }
    Ok(())
}

/// Refuses, up front and by the value given, a range end the preset does
/// not accept (a negative inertia, an absurd size).
fn check_ends(preset: &Preset, ranges: &[UncertainRange]) -> Result<(), RobustError> {
    for r in ranges {
        preset.with(&r.key, r.low)?;
        preset.with(&r.key, r.high)?;
    }
    Ok(())
}

/// The worst case of every quantity (and of the value of `solve_for`, if
/// given) over the box `ranges` about `preset` at its gains.
pub fn robust_bounds(
    preset: &Preset,
    ranges: &[UncertainRange],
    solve_for: Option<&Key>,
    options: &RobustOptions,
) -> Result<RobustBounds, RobustError> {
    check_ranges(ranges, solve_for)?;
    check_ends(preset, ranges)?;
    let mut solve_options = SolveOptions {
        damping: options.damping,
        ..SolveOptions::default()
    };
    let mut nominal_side = None;
    if let Some(key) = solve_for {
        let s = solve(preset, key, &solve_options)?;
        // Each point of the box scans two decades about the nominal boundary.
        solve_options.center = Some(s.boundary_value).filter(|v| *v > 0.0);
        solve_options.decades = 1.0;
        nominal_side = Some(s.safe_side);
    }
    let evaluator = Evaluator {
        base: preset,
        ranges,
        solve: solve_for.map(|k| (k, solve_options)),
        damping: options.damping,
    };
    let n = options.grid_points.unwrap_or(match ranges.len() {
        0..=2 => 9,
        3 => 5,
        _ => 4,
    });
    let grid = Grid::new(ranges, n.max(2));
    let samples: Vec<(Vec<f64>, PointValues)> = grid
        .points()
        .into_iter()
        .map(|p| evaluator.evaluate(&p).map(|v| (p, v)))
        .collect::<Result<_, _>>()?;
    let nominal = evaluator.evaluate(
        &ranges
            .iter()
            .map(|r| r.key.get(preset))
            .collect::<Result<Vec<_>, _>>()?,
    )?;
    let worst = quantities(solve_for, nominal_side)
        .iter()
        .enumerate()
        .map(|(i, (name, largest))| {
            let search = Search {
                evaluator: &evaluator,
                grid: &grid,
                index: i,
                largest: *largest,
            };
            search.worst(
                name,
                &samples,
                nominal.values[i],
                options.refine_evaluations,
            )
        })
        .collect();
    Ok(RobustBounds {
        ranges: ranges
            .iter()
            .map(|r| RangeRecord {
                key: r.key.name().into(),
                unit: r.key.unit().into(),
                low: r.low,
                high: r.high,
            })
            .collect(),
        damping: options.damping,
        grid_points_per_key: n.max(2),
        worst,
        stable_over_box: samples.iter().all(|(_, v)| v.stable),
    })
}

/// The exact kd interval that is free of cycles at each of `kps` (A/rad) for
/// every point of the box's grid ([`RobustOptions::grid_points`] per key):
/// the largest kd_min and the smallest kd_max (∞ for a continuous loop)
/// over the grid, A·s/rad, for shading a map. `None` at a kp where some
/// point of the box has no stable kd.
pub fn robust_kd_range(
    preset: &Preset,
    ranges: &[UncertainRange],
    kps: &[f64],
    options: &RobustOptions,
) -> Result<Vec<Option<(f64, f64)>>, RobustError> {
    check_ranges(ranges, None)?;
    check_ends(preset, ranges)?;
    let evaluator = Evaluator {
        base: preset,
        ranges,
        solve: None,
        damping: options.damping,
    };
    let n = options
        .grid_points
        .unwrap_or(if ranges.len() <= 2 { 5 } else { 3 });
    let grid = Grid::new(ranges, n.max(2));
    let models = grid
        .points()
        .iter()
        .map(|p| Ok(evaluator.preset_at(p)?.model()?))
        .collect::<Result<Vec<_>, RobustError>>()?;
    Ok(kps
        .iter()
        .map(|&kp| {
            models
                .iter()
                .try_fold((0.0f64, f64::INFINITY), |(lo, hi), m| {
                    let m = m.with_gains(kp, 0.0).ok()?;
                    let (low, high) = kd_range(&m, options.damping).ok()?;
                    Some((lo.max(low), hi.min(high)))
                })
        })
        .collect())
}

/// (name, worst is the largest) of every quantity bounded, the solved
/// key's boundary last: its worst is the one that leaves the least room on
/// its safe side.
fn quantities(solve_for: Option<&Key>, side: Option<Side>) -> Vec<(String, bool)> {
    let mut out: Vec<(String, bool)> = QUANTITIES
        .iter()
        .map(|&(q, l)| (q.to_string(), l))
        .collect();
    if let Some(key) = solve_for {
        out.push((
            format!("boundary {} ({})", key.name(), key.unit()),
            side == Some(Side::Above),
        ));
    }
    out
}

/// The grid over the box: `n` values per key, x (the first key) fastest.
struct Grid {
    axes: Vec<Vec<f64>>,
    lows: Vec<f64>,
    highs: Vec<f64>,
}

impl Grid {
    fn new(ranges: &[UncertainRange], n: usize) -> Self {
        let axes = ranges
            .iter()
            .map(|r| {
                (0..n)
                    .map(|i| r.low + (r.high - r.low) * i as f64 / (n - 1) as f64)
                    .collect()
            })
            .collect();
        Grid {
            axes,
            lows: ranges.iter().map(|r| r.low).collect(),
            highs: ranges.iter().map(|r| r.high).collect(),
        }
    }

    fn n(&self) -> usize {
        self.axes.first().map_or(1, Vec::len)
    }

    /// Every grid point (one, the empty point, for an empty box).
    fn points(&self) -> Vec<Vec<f64>> {
        let n = self.n();
        let total = n.pow(self.axes.len() as u32);
        (0..total)
            .map(|mut i| {
                self.axes
                    .iter()
                    .map(|axis| {
                        let v = axis[i % n];
                        i /= n;
                        v
                    })
                    .collect()
            })
            .collect()
    }

    fn is_corner(&self, point: &[f64]) -> bool {
        point
            .iter()
            .zip(self.lows.iter().zip(&self.highs))
            .all(|(&v, (&lo, &hi))| v == lo || v == hi)
    }

    /// Whether values along every grid line of every axis are monotone.
    fn monotone(&self, values: &[Option<f64>]) -> bool {
        let n = self.n();
        let dims = self.axes.len();
        (0..dims).all(|d| {
            let stride = n.pow(d as u32);
            (0..values.len())
                .filter(|i| (i / stride) % n == 0)
                .all(|start| {
                    let line: Vec<f64> = (0..n)
                        .map(|k| values[start + k * stride].unwrap_or(f64::INFINITY))
                        .collect();
                    let tol = |a: f64, b: f64| 1e-9 * a.abs().max(b.abs());
                    let up = line
                        .windows(2)
                        .all(|w| w[1] >= w[0] - tol(w[0], w[1]) || w[0] == w[1]);
                    let down = line
                        .windows(2)
                        .all(|w| w[1] <= w[0] + tol(w[0], w[1]) || w[0] == w[1]);
                    up || down
                })
        })
    }
}

/// The worst-case search of one quantity.
struct Search<'a> {
    evaluator: &'a Evaluator<'a>,
    grid: &'a Grid,
    index: usize,
    largest: bool,
}

impl Search<'_> {
    /// How bad a value is: larger is worse (∞ margins are the best).
    fn badness(&self, v: Option<f64>) -> f64 {
        match v {
            Some(v) if self.largest => v,
            Some(v) => -v,
            None => f64::NEG_INFINITY,
        }
    }

    fn worst(
        &self,
        name: &str,
        samples: &[(Vec<f64>, PointValues)],
        nominal: Option<f64>,
        budget: usize,
    ) -> WorstCase {
        let values: Vec<Option<f64>> = samples.iter().map(|(_, v)| v.values[self.index]).collect();
        let monotone = self.grid.monotone(&values);
        let (mut best_point, mut best) = samples
            .iter()
            .map(|(p, v)| (p.clone(), self.badness(v.values[self.index])))
            .fold((Vec::new(), f64::NEG_INFINITY), |acc, x| {
                // Among equally bad points a corner is reported.
                let tie_at_corner =
                    x.1 == acc.1 && self.grid.is_corner(&x.0) && !self.grid.is_corner(&acc.0);
                if x.1 > acc.1 || acc.0.is_empty() || tie_at_corner {
                    x
                } else {
                    acc
                }
            });
        let mut evaluations = samples.len();
        if !monotone || !self.grid.is_corner(&best_point) {
            let (p, b, used) = self.compass(best_point.clone(), best, budget);
            (best_point, best, evaluations) = (p, b, evaluations + used);
        }
        let worst = if self.largest { best } else { -best };
        WorstCase {
            quantity: name.into(),
            worst_is: if self.largest { "largest" } else { "smallest" }.into(),
            nominal: nominal.unwrap_or(f64::NAN),
            worst,
            at: self
                .evaluator
                .ranges
                .iter()
                .zip(&best_point)
                .map(|(r, &v)| KeyValue {
                    key: r.key.name().into(),
                    value: v,
                })
                .collect(),
            found_by: if self.grid.is_corner(&best_point) {
                FoundBy::Corner
            } else {
                FoundBy::Interior
            },
            monotone,
            corners_exact: monotone,
            evaluations,
        }
    }

    /// Compass search from `start` inside the box: step ±h along each key,
    /// keep a worse point, halve h when none is; at most `budget` evaluations.
    fn compass(&self, start: Vec<f64>, badness: f64, budget: usize) -> (Vec<f64>, f64, usize) {
        let (lows, highs) = (&self.grid.lows, &self.grid.highs);
        let options = CompassOptions {
            steps: lows
                .iter()
                .zip(highs)
                .map(|(l, h)| 0.5 * (h - l) / (self.grid.n() - 1) as f64)
                .collect(),
            lows: lows.clone(),
            highs: highs.clone(),
            step_fraction: 1e-4,
            budget,
        };
        let worse = |point: &[f64]| {
            let v = self.evaluator.evaluate(point).ok()?;
            Some(self.badness(v.values[self.index]))
        };
        let r = compass_maximise(worse, start, badness, &options);
        (r.point, r.value, r.evaluations)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linear::conditions::hurwitz_kd_min;
    use crate::linear::LinearModel;

    fn preset() -> Preset {
        Preset::paper().with_gains(0.5, 0.03).unwrap()
    }

    fn range(text: &str) -> UncertainRange {
        text.parse().unwrap()
    }

    #[test]
    fn a_reversed_range_is_refused_by_name() {
        let e = "fluid.viscosity_pa_s=0.3:0.1"
            .parse::<UncertainRange>()
            .unwrap_err();
        assert!(
            e.to_string()
                .contains("range fluid.viscosity_pa_s (LO) = 0.3"),
            "{e}"
        );
        assert!(e.to_string().contains("LO ≤ HI"), "{e}");
        assert!(matches!(
            "kp=0:1"
                .parse::<UncertainRange>()
                .map(|r| check_ranges(&[r], None)),
            Ok(Err(RobustError::Key { .. }))
        ));
    }

    #[test]
    fn the_worst_kd_min_over_a_box_is_the_exact_one_at_the_worst_corner() {
        // Reference: hurwitz_kd_min at each corner evaluated directly; the
        // largest is the robust kd_min, to 1e-12.
        let ranges = vec![
            range("fluid.viscosity_pa_s=0.1:0.3"),
            range("link.link_inertia_kg_m2=0.05:0.2"),
        ];
        let r = robust_bounds(&preset(), &ranges, None, &RobustOptions::default()).unwrap();
        let w = r
            .worst
            .iter()
            .find(|w| w.quantity == "kd_min_a_s_per_rad")
            .unwrap();
        let mut corner_max = 0.0f64;
        for eta in [0.1, 0.3] {
            for j in [0.05, 0.2] {
                let p = preset()
                    .with(&"fluid.viscosity_pa_s".parse().unwrap(), eta)
                    .unwrap()
                    .with(&"link.link_inertia_kg_m2".parse().unwrap(), j)
                    .unwrap();
                let lin = LinearModel::new(&p.model().unwrap(), Damping::Fluid).unwrap();
                corner_max = corner_max.max(hurwitz_kd_min(&lin, 0.5));
            }
        }
        assert!(
            (w.worst / corner_max - 1.0).abs() < 1e-12,
            "{} vs {corner_max}",
            w.worst
        );
        assert!(w.monotone && w.corners_exact && w.found_by == FoundBy::Corner);
    }

    #[test]
    fn an_interior_worst_case_is_found_by_the_search() {
        // The delay margin against the link inertia is not monotone at every
        // gain; whatever it is here, no grid point may be worse than the
        // reported worst case (a brute-force 41-point line is the check).
        let ranges = vec![range("link.link_inertia_kg_m2=0.02:0.5")];
        let r = robust_bounds(&preset(), &ranges, None, &RobustOptions::default()).unwrap();
        let w = r
            .worst
            .iter()
            .find(|w| w.quantity == "phase_margin_deg")
            .unwrap();
        let key: Key = "link.link_inertia_kg_m2".parse().unwrap();
        for i in 0..=40 {
            let j = 0.02 + 0.48 * i as f64 / 40.0;
            let m = margins(
                &preset().with(&key, j).unwrap().model().unwrap(),
                Damping::Fluid,
            )
            .unwrap();
            assert!(
                m.phase_margin_deg.unwrap() >= w.worst - 1e-6,
                "J {j}: {:?} < {}",
                m.phase_margin_deg,
                w.worst
            );
        }
    }
}
