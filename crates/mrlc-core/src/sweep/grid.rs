//! Axes, the grid they span, and shards of it.

use super::error::SweepError;
use crate::preset::{Key, Preset, Setting, SettingValue};

/// The largest grid accepted: far beyond any map worth plotting, small
/// enough that the index arithmetic and the result table stay in memory.
pub const MAX_POINTS: usize = 100_000_000;

/// One axis: `count` values evenly spaced from `start` to `stop` inclusive.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// What the axis sweeps: a key of the one vocabulary.
    pub quantity: Key,
    /// First value, in the quantity's unit.
    pub start: f64,
    /// Last value, in the quantity's unit.
    pub stop: f64,
    /// Number of values (≥ 1).
    pub count: usize,
}

impl Axis {
    /// Parses `NAME=START:STOP:COUNT`. COUNT ≥ 1; with COUNT = 1, START and
    /// STOP must be equal; otherwise START < STOP. The name is checked
    /// against a preset by [`Grid::new`].
    ///
    /// ```
    /// use mrlc_core::sweep::Axis;
    ///
    /// // The README's map axis: kp from 0 to 1.2 A/rad in 0.01 steps.
    /// let axis = Axis::parse("kp=0:1.2:121")?;
    /// assert_eq!((axis.start, axis.stop, axis.count), (0.0, 1.2, 121));
    /// assert_eq!(axis.value(5), 0.05);
    /// assert!(Axis::parse("kp=1:0:3").is_err());
    /// assert!(Axis::parse("kp=0:1").is_err());
    /// # Ok::<(), mrlc_core::sweep::SweepError>(())
    /// ```
    pub fn parse(spec: &str) -> Result<Axis, SweepError> {
        let bad = |reason: String| SweepError::BadSpec {
            spec: spec.to_string(),
            reason,
        };
        let (name, range) = spec
            .split_once('=')
            .ok_or_else(|| bad("no `=` between the name and the range".into()))?;
        let name = name.trim();
        if name.is_empty() {
            return Err(bad("the name before `=` is empty".into()));
        }
        let parts: Vec<&str> = range.split(':').map(str::trim).collect();
        if parts.len() != 3 {
            return Err(bad(format!(
                "the range has {} part(s) separated by `:`, not 3",
                parts.len()
            )));
        }
        let number = |what: &str, text: &str| -> Result<f64, SweepError> {
            let v: f64 = text
                .parse()
                .map_err(|_| bad(format!("{what} `{text}` is not a number")))?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(bad(format!("{what} `{text}` is not finite")))
            }
        };
        let start = number("START", parts[0])?;
        let stop = number("STOP", parts[1])?;
        let count: usize = parts[2].parse().map_err(|_| {
            bad(format!(
                "COUNT `{}` is not a whole number of points",
                parts[2]
            ))
        })?;
        if count == 0 {
            return Err(bad("COUNT must be at least 1".into()));
        }
        if count > MAX_POINTS {
            // Found by fuzzing: an axis of 10⁸ values is refused before
            // anything lists them, not only when the grid is built.
            return Err(bad(format!("COUNT must be at most {MAX_POINTS}")));
        }
        if count == 1 && start != stop {
            return Err(bad(format!(
                "COUNT = 1 needs START = STOP (got {start} and {stop})"
            )));
        }
        if count > 1 && start >= stop {
            return Err(bad(format!(
                "START must be below STOP (got {start} and {stop})"
            )));
        }
        let quantity = name.parse().map_err(|error| SweepError::Axis {
            name: name.trim().to_string(),
            error,
        })?;
        Ok(Axis {
            quantity,
            start,
            stop,
            count,
        })
    }

    /// The spec this axis parses from (numbers in shortest round-trip form).
    pub fn spec(&self) -> String {
        format!(
            "{}={}:{}:{}",
            self.quantity.name(),
            self.start,
            self.stop,
            self.count
        )
    }

    /// The `index`-th value: START and STOP exactly, and in between
    /// START + index·(STOP − START)/(COUNT − 1) rounded to 15 significant
    /// digits, so that `0:1.2:13` gives 0.1 rather than the
    /// 0.09999999999999999 of binary arithmetic (the rounding moves a value
    /// by less than 1e-14 of itself).
    pub fn value(&self, index: usize) -> f64 {
        if index == 0 {
            return self.start;
        }
        if index + 1 >= self.count {
            return self.stop;
        }
        let raw = self.start + (self.stop - self.start) * index as f64 / (self.count - 1) as f64;
        format!("{raw:.14e}").parse().unwrap_or(raw)
    }

    /// All values, in order.
    pub fn values(&self) -> Vec<f64> {
        (0..self.count).map(|i| self.value(i)).collect()
    }

    /// Spacing of the values (0 for a single value).
    pub fn step(&self) -> f64 {
        if self.count > 1 {
            (self.stop - self.start) / (self.count - 1) as f64
        } else {
            0.0
        }
    }
}

/// A two-axis grid over a base preset.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    /// The preset every point starts from.
    pub base: Preset,
    /// The first (fastest-varying) axis.
    pub x: Axis,
    /// The second axis.
    pub y: Axis,
}

impl Grid {
    /// Builds the grid and checks that every point is a valid preset, so a
    /// sweep never starts on a grid that fails half way: each value alone,
    /// and every combination when both axes are preset keys (which may
    /// constrain each other, e.g. the inner and outer radii).
    ///
    /// ```
    /// use mrlc_core::sweep::{Axis, Grid};
    /// use mrlc_core::Preset;
    ///
    /// // The README's map: 121 kp values by 101 kd values, x fastest.
    /// let x = Axis::parse("kp=0:1.2:121")?;
    /// let y = Axis::parse("kd=0:0.05:101")?;
    /// let grid = Grid::new(Preset::paper(), x.clone(), y)?;
    /// assert_eq!(grid.len(), 121 * 101);
    /// assert_eq!(grid.point(122), (0.01, 0.0005));
    /// assert!(Grid::new(Preset::paper(), x.clone(), x).is_err());
    /// # Ok::<(), mrlc_core::sweep::SweepError>(())
    /// ```
    pub fn new(base: Preset, x: Axis, y: Axis) -> Result<Grid, SweepError> {
        if x.quantity == y.quantity {
            return Err(SweepError::SameQuantity(x.quantity.name().to_string()));
        }
        let points = x.count as u128 * y.count as u128;
        if points > MAX_POINTS as u128 {
            return Err(SweepError::TooManyPoints {
                points,
                max: MAX_POINTS,
            });
        }
        for axis in [&x, &y] {
            for value in axis.values() {
                base.with(&axis.quantity, value)
                    .map_err(|error| SweepError::Axis {
                        name: axis.quantity.name().to_string(),
                        error,
                    })?;
            }
        }
        let grid = Grid { base, x, y };
        let both_values = !grid.x.quantity.is_gain() && !grid.y.quantity.is_gain();
        if both_values {
            for index in 0..grid.len() {
                grid.preset_at(index)?;
            }
        }
        Ok(grid)
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.x.count * self.y.count
    }

    /// True when the grid has no points.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// (x index, y index) of point `index` (x varies fastest).
    pub fn indices(&self, index: usize) -> (usize, usize) {
        (index % self.x.count, index / self.x.count)
    }

    /// (x value, y value) of point `index`.
    pub fn point(&self, index: usize) -> (f64, f64) {
        let (i, j) = self.indices(index);
        (self.x.value(i), self.y.value(j))
    }

    /// The base preset with both swept values of point `index`, validated.
    pub fn preset_at(&self, index: usize) -> Result<Preset, SweepError> {
        let (x, y) = self.point(index);
        let setting = |key: &Key, value| Setting {
            key: key.clone(),
            value: SettingValue::Number(value),
        };
        self.base
            .with_settings(&[setting(&self.x.quantity, x), setting(&self.y.quantity, y)])
            .map_err(|error| SweepError::Point {
                name_x: self.x.quantity.name().to_string(),
                x,
                name_y: self.y.quantity.name().to_string(),
                y,
                error,
            })
    }

    /// The (kp, kd) of point `index` when the axes are the two gains, in
    /// either order.
    pub fn gains_at(&self, index: usize) -> Option<(f64, f64)> {
        let (x, y) = self.point(index);
        match (&self.x.quantity, &self.y.quantity) {
            (Key::Kp, Key::Kd) => Some((x, y)),
            (Key::Kd, Key::Kp) => Some((y, x)),
            _ => None,
        }
    }
}

/// Shard `index` of `count` (0-based, as a Slurm array task id).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct Shard {
    /// This shard, 0-based.
    pub index: usize,
    /// Number of shards.
    pub count: usize,
}

impl Default for Shard {
    /// The whole grid: shard 0 of 1.
    fn default() -> Self {
        Shard { index: 0, count: 1 }
    }
}

impl Shard {
    /// Shard `index` of `count`, checked: 0 ≤ index < count.
    ///
    /// ```
    /// use mrlc_core::sweep::Shard;
    ///
    /// assert!(Shard::new(1, 2).is_ok());
    /// assert!(Shard::new(7, 2).is_err());
    /// assert!(Shard::new(0, 0).is_err());
    /// ```
    pub fn new(index: usize, count: usize) -> Result<Shard, SweepError> {
        let bad = |reason: String| SweepError::BadShard {
            spec: format!("{index}/{count}"),
            reason,
        };
        if count == 0 {
            return Err(bad("N must be at least 1".into()));
        }
        if index >= count {
            return Err(bad(format!(
                "K = {index} is not below N = {count} (shards are numbered from 0)"
            )));
        }
        Ok(Shard { index, count })
    }

    /// Parses `K/N` with 0 ≤ K < N.
    pub fn parse(spec: &str) -> Result<Shard, SweepError> {
        let bad = |reason: String| SweepError::BadShard {
            spec: spec.to_string(),
            reason,
        };
        let (k, n) = spec
            .split_once('/')
            .ok_or_else(|| bad("no `/` between K and N".into()))?;
        let whole = |what: &str, text: &str| -> Result<usize, SweepError> {
            text.trim()
                .parse()
                .map_err(|_| bad(format!("{what} `{}` is not a whole number", text.trim())))
        };
        let (index, count) = (whole("K", k)?, whole("N", n)?);
        Shard::new(index, count).map_err(|e| match e {
            SweepError::BadShard { reason, .. } => bad(reason),
            other => other,
        })
    }

    /// The grid indices of this shard, ascending.
    pub fn indices(&self, points: usize) -> Vec<usize> {
        (self.index..points).step_by(self.count).collect()
    }

    /// Whether grid point `index` belongs to this shard.
    pub fn contains(&self, index: usize) -> bool {
        index % self.count == self.index
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn refused(spec: &str) -> String {
        match Axis::parse(spec) {
            Err(e @ SweepError::BadSpec { .. }) => e.to_string(),
            other => panic!("`{spec}` should be refused, got {other:?}"),
        }
    }

    #[test]
    fn specs_parse_to_evenly_spaced_values() {
        let a = Axis::parse("kp=0:1.2:121").unwrap();
        assert_eq!(a.quantity, Key::Kp);
        assert_eq!(a.count, 121);
        assert_eq!(a.value(0), 0.0);
        assert_eq!(a.value(120), 1.2);
        assert_eq!(a.value(1), 0.01);
        assert_eq!(a.value(60), 0.6);
        assert_eq!(Axis::parse(&a.spec()).unwrap(), a);
        let single = Axis::parse("magnetic.lambda1_per_s=7.69:7.69:1").unwrap();
        assert_eq!(single.values(), vec![7.69]);
        assert_eq!(
            single.quantity,
            "magnetic.lambda1_per_s".parse::<Key>().unwrap()
        );
    }

    #[test]
    fn bad_specs_say_what_is_wrong() {
        assert!(refused("kp").contains("no `=`"));
        assert!(refused("=0:1:3").contains("name"));
        assert!(refused("kp=0:1").contains("2 part(s)"));
        assert!(refused("kp=0:x:3").contains("STOP `x`"));
        assert!(refused("kp=0:1:2.5").contains("COUNT `2.5`"));
        assert!(refused("kp=0:1:0").contains("at least 1"));
        assert!(refused("kd=0:0.05:107777771777").contains("at most"));
        assert!(refused("kp=1:0:5").contains("below STOP"));
        assert!(refused("kp=0:1:1").contains("START = STOP"));
        assert!(refused("kp=0:inf:3").contains("not finite"));
    }

    #[test]
    fn grids_check_names_and_values_against_the_preset() {
        let p = Preset::paper();
        let axis = |s: &str| Axis::parse(s).unwrap();
        // An unknown key is refused as the axis is parsed.
        let err = Axis::parse("magnetic.lambda_1=1:2:3").unwrap_err();
        assert!(err.to_string().contains("magnetic.lambda_1"), "{err}");
        let err = Grid::new(p.clone(), axis("kp=-1:1:3"), axis("kd=0:1:3")).unwrap_err();
        assert!(err.to_string().contains("kp_a_per_rad"), "{err}");
        let err = Grid::new(p.clone(), axis("kp=0:1:3"), axis("kp=0:1:3")).unwrap_err();
        assert_eq!(err, SweepError::SameQuantity("kp".into()));
        // Each radius alone is valid; together some points are not.
        let err = Grid::new(
            p.clone(),
            axis("clutch.inner_radius_m=0.02:0.05:4"),
            axis("clutch.outer_radius_m=0.045:0.06:4"),
        )
        .unwrap_err();
        assert!(matches!(err, SweepError::Point { .. }), "{err}");
        let g = Grid::new(p, axis("kd=0:0.05:3"), axis("kp=0:1:2")).unwrap();
        assert_eq!(g.len(), 6);
        assert_eq!(g.point(4), (0.025, 1.0));
        assert_eq!(g.gains_at(4), Some((1.0, 0.025)));
        let q = g.preset_at(4).unwrap();
        assert_eq!(
            (q.controller.kp_a_per_rad, q.controller.kd_a_s_per_rad),
            (1.0, 0.025)
        );
    }

    #[test]
    fn shards_partition_the_grid() {
        let n = 4;
        let mut all: Vec<usize> = (0..n)
            .flat_map(|k| Shard { index: k, count: n }.indices(10))
            .collect();
        all.sort_unstable();
        assert_eq!(all, (0..10).collect::<Vec<_>>());
        assert_eq!(Shard::parse("2/4").unwrap(), Shard { index: 2, count: 4 });
        for bad in ["4/4", "1", "a/2", "0/0", "-1/3"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
    }
}
