//! A reference given as a table of (t, θ_ref): read from CSV text (the
//! front end reads the file), checked row by row, and interpolated
//! linearly or by a monotone cubic (Fritsch and Carlson, "Monotone
//! piecewise cubic interpolation", SIAM J. Numer. Anal. 17, 1980), with
//! θ̇_ref the interpolant's own derivative. Before the first knot θ_ref
//! holds the first value, after the last the last one, with θ̇_ref = 0.
//!
//! The cubic is the Hermite cubic on each interval with knot slopes m_k:
//! the three-point derivative (h_k·Δ_{k−1} + h_{k−1}·Δ_k)/(h_{k−1} + h_k)
//! inside (exact for a quadratic), the one-sided three-point one at the
//! ends, 0 where the secants Δ change sign, then Fritsch–Carlson's limit:
//! on an interval where α² + β² > 9 (α = m_k/Δ_k, β = m_{k+1}/Δ_k) both
//! slopes are scaled by 3/√(α² + β²). The interpolant is then monotone
//! wherever the data are, never overshoots a plateau, and reproduces a
//! quadratic exactly where the limit does not act.

use crate::validate::{finite, OutOfRange};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// How a table is interpolated between its knots.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, strum::IntoStaticStr,
)]
#[serde(rename_all = "snake_case")]
#[strum(serialize_all = "snake_case")]
pub enum Interpolation {
    /// Straight lines between knots (θ̇_ref jumps at every knot). The default.
    #[default]
    Linear,
    /// The monotone cubic of Fritsch and Carlson (θ̇_ref continuous).
    Cubic,
}

impl Interpolation {
    /// The serialised name.
    pub fn as_str(&self) -> &'static str {
        self.into()
    }
}

/// Why a reference table was refused: where (a CSV's `line N`, an array's
/// `row k`), the value and what is allowed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TableError {
    /// No header and no rows.
    #[error("the reference table is empty: it needs a header naming time_s and position_rad, then at least two rows")]
    Empty,
    /// The header lacks a column.
    #[error("{at}: no column `{column}` (columns: {columns}); a reference table needs time_s and position_rad")]
    MissingColumn {
        /// Where.
        at: String,
        /// The column missing.
        column: &'static str,
        /// The header's columns.
        columns: String,
    },
    /// A row ends before one of the two columns.
    #[error("{at}: no {column} value (the row has {cells} cells)")]
    MissingCell {
        /// Where.
        at: String,
        /// The column.
        column: &'static str,
        /// Cells the row has.
        cells: usize,
    },
    /// A cell is not a number.
    #[error("{at}: {column} = `{text}` is not a number")]
    NotANumber {
        /// Where.
        at: String,
        /// The column.
        column: &'static str,
        /// The cell.
        text: String,
    },
    /// A value is NaN or infinite.
    #[error("{at}: {refusal}")]
    NotFinite {
        /// Where.
        at: String,
        /// The value and its column (not the error's source: the message
        /// carries it, and a chained display would print it twice).
        refusal: OutOfRange,
    },
    /// A time does not follow the one before.
    #[error(
        "{at}: time_s = {time_s} is not after the previous row's {previous_s}: times must increase"
    )]
    NotIncreasing {
        /// Where.
        at: String,
        /// The row's time, s.
        time_s: f64,
        /// The previous row's, s.
        previous_s: f64,
    },
    /// Fewer than two rows.
    #[error("the reference table has {rows} row(s): it needs at least 2 to interpolate between")]
    TooFewRows {
        /// Rows it has.
        rows: usize,
    },
    /// The two columns differ in length.
    #[error("time_s has {times} values and position_rad {positions}: they must be as many")]
    LengthMismatch {
        /// time_s's length.
        times: usize,
        /// position_rad's.
        positions: usize,
    },
}

/// One knot with its slope.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Knot {
    time_s: f64,
    position_rad: f64,
    slope_rad_s: f64,
}

/// A checked table of (t, θ_ref) with its interpolation (see the module
/// docs). Cloning shares the knots.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(try_from = "TableData", into = "TableData")]
pub struct ReferenceTable {
    knots: Arc<[Knot]>,
    interpolation: Interpolation,
}

/// A table's serialised form.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct TableData {
    time_s: Vec<f64>,
    position_rad: Vec<f64>,
    #[serde(default)]
    interpolation: Interpolation,
}

impl TryFrom<TableData> for ReferenceTable {
    type Error = TableError;
    fn try_from(d: TableData) -> Result<Self, TableError> {
        ReferenceTable::new(&d.time_s, &d.position_rad, d.interpolation)
    }
}

impl From<ReferenceTable> for TableData {
    fn from(t: ReferenceTable) -> Self {
        TableData {
            time_s: t.times_s().collect(),
            position_rad: t.knots.iter().map(|k| k.position_rad).collect(),
            interpolation: t.interpolation,
        }
    }
}

impl ReferenceTable {
    /// The table of `time_s` and `position_rad` (as many, at least two,
    /// finite, times increasing); a refusal names the row (`row k`, from 0).
    pub fn new(
        time_s: &[f64],
        position_rad: &[f64],
        interpolation: Interpolation,
    ) -> Result<Self, TableError> {
        if time_s.len() != position_rad.len() {
            return Err(TableError::LengthMismatch {
                times: time_s.len(),
                positions: position_rad.len(),
            });
        }
        let rows: Vec<(String, f64, f64)> = time_s
            .iter()
            .zip(position_rad)
            .enumerate()
            .map(|(k, (&t, &p))| (format!("row {k}"), t, p))
            .collect();
        Self::from_rows(&rows, interpolation)
    }

    /// The table of CSV text: a header naming `time_s` and `position_rad`
    /// (other columns ignored), then one row per line; blank lines and
    /// lines starting with `#` are skipped. A refusal names the line (from
    /// 1).
    pub fn from_csv(text: &str, interpolation: Interpolation) -> Result<Self, TableError> {
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(k, line)| (k + 1, line.trim()))
            .filter(|(_, line)| !line.is_empty() && !line.starts_with('#'));
        let (header_line, header) = lines.next().ok_or(TableError::Empty)?;
        let names: Vec<&str> = cells(header).collect();
        let column = |name: &'static str| {
            names
                .iter()
                .position(|n| *n == name)
                .ok_or_else(|| TableError::MissingColumn {
                    at: format!("line {header_line}"),
                    column: name,
                    columns: names.join(", "),
                })
        };
        let columns = [
            ("time_s", column("time_s")?),
            ("position_rad", column("position_rad")?),
        ];
        let mut rows = Vec::new();
        for (number, line) in lines {
            let at = format!("line {number}");
            let row: Vec<&str> = cells(line).collect();
            let mut values = [0.0; 2];
            for (value, (name, index)) in values.iter_mut().zip(columns) {
                let text = row.get(index).ok_or_else(|| TableError::MissingCell {
                    at: at.clone(),
                    column: name,
                    cells: row.len(),
                })?;
                *value = text.parse().map_err(|_| TableError::NotANumber {
                    at: at.clone(),
                    column: name,
                    text: text.to_string(),
                })?;
            }
            rows.push((at, values[0], values[1]));
        }
        Self::from_rows(&rows, interpolation)
    }

    /// The table of checked rows (where, t, θ_ref).
    fn from_rows(
        rows: &[(String, f64, f64)],
        interpolation: Interpolation,
    ) -> Result<Self, TableError> {
        let mut previous: Option<f64> = None;
        for (at, t, p) in rows {
            for (name, v) in [("time_s", *t), ("position_rad", *p)] {
                finite(name, v).map_err(|refusal| TableError::NotFinite {
                    at: at.clone(),
                    refusal,
                })?;
            }
            if let Some(previous_s) = previous.filter(|&before| *t <= before) {
                return Err(TableError::NotIncreasing {
                    at: at.clone(),
                    time_s: *t,
                    previous_s,
                });
            }
            previous = Some(*t);
        }
        if rows.len() < 2 {
            return Err(TableError::TooFewRows { rows: rows.len() });
        }
        let times: Vec<f64> = rows.iter().map(|r| r.1).collect();
        let positions: Vec<f64> = rows.iter().map(|r| r.2).collect();
        let slopes = match interpolation {
            Interpolation::Linear => vec![0.0; rows.len()],
            Interpolation::Cubic => monotone_slopes(&times, &positions),
        };
        let knots = (0..rows.len())
            .map(|k| Knot {
                time_s: times[k],
                position_rad: positions[k],
                slope_rad_s: slopes[k],
            })
            .collect();
        Ok(ReferenceTable {
            knots,
            interpolation,
        })
    }

    /// The interpolation.
    pub fn interpolation(&self) -> Interpolation {
        self.interpolation
    }

    /// The knots' times, s.
    pub fn times_s(&self) -> impl Iterator<Item = f64> + '_ {
        self.knots.iter().map(|k| k.time_s)
    }

    /// The last knot's time, s (θ_ref holds from there).
    pub fn end_s(&self) -> f64 {
        self.knots[self.knots.len() - 1].time_s
    }

    /// How many knots.
    pub fn len(&self) -> usize {
        self.knots.len()
    }

    /// Whether there are none (never: a table has at least two).
    pub fn is_empty(&self) -> bool {
        self.knots.is_empty()
    }

    /// (θ_ref(t) rad, θ̇_ref(t) rad/s), the derivative right-continuous at
    /// knots.
    #[inline]
    pub fn at(&self, time_s: f64) -> (f64, f64) {
        let knots = &self.knots;
        let last = knots[knots.len() - 1];
        if time_s < knots[0].time_s || time_s >= last.time_s {
            let held = if time_s < knots[0].time_s {
                knots[0]
            } else {
                last
            };
            return (held.position_rad, 0.0);
        }
        let k = knots.partition_point(|knot| knot.time_s <= time_s) - 1;
        let (a, b) = (knots[k], knots[k + 1]);
        let h = b.time_s - a.time_s;
        let secant = (b.position_rad - a.position_rad) / h;
        let s = (time_s - a.time_s) / h;
        match self.interpolation {
            Interpolation::Linear => (a.position_rad + secant * (time_s - a.time_s), secant),
            Interpolation::Cubic => hermite(a, b, s),
        }
    }

    /// Appends the knots where θ̇_ref jumps: every knot of a linear table,
    /// the first and last of a cubic one.
    pub fn push_breakpoints(&self, times: &mut Vec<f64>) {
        match self.interpolation {
            Interpolation::Linear => times.extend(self.times_s()),
            Interpolation::Cubic => times.extend([self.knots[0].time_s, self.end_s()]),
        }
    }
}

/// A CSV line's cells, trimmed and unquoted.
fn cells(line: &str) -> impl Iterator<Item = &str> {
    line.split(',').map(|c| c.trim().trim_matches('"').trim())
}

/// The Hermite cubic between knots `a` and `b` at s = (t − t_a)/h ∈ [0, 1):
/// its value and derivative.
#[inline]
fn hermite(a: Knot, b: Knot, s: f64) -> (f64, f64) {
    let h = b.time_s - a.time_s;
    let (s2, s3) = (s * s, s * s * s);
    let (h00, h10, h01, h11) = (
        2.0 * s3 - 3.0 * s2 + 1.0,
        s3 - 2.0 * s2 + s,
        -2.0 * s3 + 3.0 * s2,
        s3 - s2,
    );
    let (d00, d10, d01, d11) = (
        6.0 * s2 - 6.0 * s,
        3.0 * s2 - 4.0 * s + 1.0,
        -6.0 * s2 + 6.0 * s,
        3.0 * s2 - 2.0 * s,
    );
    let (ma, mb) = (h * a.slope_rad_s, h * b.slope_rad_s);
    (
        h00 * a.position_rad + h10 * ma + h01 * b.position_rad + h11 * mb,
        (d00 * a.position_rad + d10 * ma + d01 * b.position_rad + d11 * mb) / h,
    )
}

/// The knot slopes of the monotone cubic (see the module docs).
fn monotone_slopes(t: &[f64], y: &[f64]) -> Vec<f64> {
    let n = t.len();
    let h: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
    let d: Vec<f64> = (0..n - 1).map(|k| (y[k + 1] - y[k]) / h[k]).collect();
    if n == 2 {
        return vec![d[0]; 2];
    }
    let mut m = vec![0.0; n];
    for k in 1..n - 1 {
        if d[k - 1] * d[k] > 0.0 {
            m[k] = (h[k] * d[k - 1] + h[k - 1] * d[k]) / (h[k - 1] + h[k]);
        }
    }
    m[0] = end_slope(h[0], h[1], d[0], d[1]);
    m[n - 1] = end_slope(h[n - 2], h[n - 3], d[n - 2], d[n - 3]);
    for k in 0..n - 1 {
        if d[k] == 0.0 {
            m[k] = 0.0;
            m[k + 1] = 0.0;
            continue;
        }
        let (alpha, beta) = (m[k] / d[k], m[k + 1] / d[k]);
        let radius = alpha.hypot(beta);
        if radius > 3.0 {
            let tau = 3.0 / radius;
            m[k] = tau * alpha * d[k];
            m[k + 1] = tau * beta * d[k];
        }
    }
    m
}

/// The slope at an end knot: the one-sided three-point derivative (h0, d0
/// the end interval's width and secant, h1, d1 its neighbour's), set to 0
/// against the end secant's sign and held to 3·d0 where the secants turn.
fn end_slope(h0: f64, h1: f64, d0: f64, d1: f64) -> f64 {
    let m = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
    if m * d0 <= 0.0 {
        0.0
    } else if d0 * d1 < 0.0 && m.abs() > 3.0 * d0.abs() {
        3.0 * d0
    } else {
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(t: &[f64], y: &[f64], interpolation: Interpolation) -> ReferenceTable {
        ReferenceTable::new(t, y, interpolation).unwrap()
    }

    #[test]
    fn linear_interpolation_and_its_rate_between_knots_and_the_holds_outside() {
        let r = table(&[1.0, 2.0, 4.0], &[0.0, 1.0, 0.0], Interpolation::Linear);
        assert_eq!(r.at(0.0), (0.0, 0.0));
        assert_eq!(r.at(1.5), (0.5, 1.0));
        assert_eq!(r.at(3.0), (0.5, -0.5));
        // Right-continuous at a knot; held after the last.
        assert_eq!(r.at(2.0).1, -0.5);
        assert_eq!(r.at(9.0), (0.0, 0.0));
        let mut times = Vec::new();
        r.push_breakpoints(&mut times);
        assert_eq!(times, [1.0, 2.0, 4.0]);
    }

    #[test]
    fn the_cubic_reproduces_a_quadratic_exactly_where_the_limit_does_not_act() {
        // y = t² + t on uneven knots: monotone, and α² + β² < 9 everywhere
        // (the three-point slopes are the quadratic's own), so the Hermite
        // cubic is the quadratic itself.
        let t = [0.0, 0.3, 1.0, 1.4, 2.5, 3.0];
        let f = |t: f64| t * t + t;
        let y: Vec<f64> = t.iter().map(|&t| f(t)).collect();
        let r = table(&t, &y, Interpolation::Cubic);
        for k in 0..=300 {
            let s = k as f64 * 0.01;
            let (value, rate) = r.at(s);
            if s < 3.0 {
                assert!((value - f(s)).abs() < 1e-13, "t {s}: {value}");
                assert!((rate - (2.0 * s + 1.0)).abs() < 1e-12, "t {s}: {rate}");
            }
        }
    }

    #[test]
    fn the_cubics_error_on_a_cubic_falls_as_h_cubed_and_its_rate_as_h_squared() {
        // y = t³ on [0.5, 2.5] (monotone): the three-point slopes are
        // second-order, so the value error is O(h³), the rate's O(h²).
        let f = |t: f64| t * t * t;
        let errors = |n: usize| {
            let t: Vec<f64> = (0..=n).map(|k| 0.5 + 2.0 * k as f64 / n as f64).collect();
            let y: Vec<f64> = t.iter().map(|&t| f(t)).collect();
            let r = table(&t, &y, Interpolation::Cubic);
            let (mut value, mut rate) = (0.0f64, 0.0f64);
            for k in 0..4000 {
                let s = 0.5 + 2.0 * k as f64 / 4000.0;
                let (v, d) = r.at(s);
                value = value.max((v - f(s)).abs());
                rate = rate.max((d - 3.0 * s * s).abs());
            }
            (value, rate)
        };
        let (coarse, fine) = (errors(20), errors(40));
        let value_order = (coarse.0 / fine.0).log2();
        let rate_order = (coarse.1 / fine.1).log2();
        assert!((value_order - 3.0).abs() < 0.3, "value order {value_order}");
        assert!((rate_order - 2.0).abs() < 0.3, "rate order {rate_order}");
        assert!(fine.0 < 1e-4 && fine.1 < 1e-2, "{fine:?}");
    }

    #[test]
    fn the_cubic_is_monotone_on_monotone_data_and_flat_on_a_plateau() {
        // A step-like profile whose plain cubic spline would overshoot.
        let t = [0.0, 1.0, 2.0, 2.2, 3.0, 4.0, 5.0];
        let y = [0.0, 0.0, 0.1, 1.0, 1.0, 1.05, 1.05];
        let r = table(&t, &y, Interpolation::Cubic);
        let mut previous = r.at(0.0).0;
        for k in 1..=5000 {
            let (value, rate) = r.at(k as f64 * 1e-3);
            assert!(value >= previous - 1e-15, "falls at {}", k as f64 * 1e-3);
            assert!(rate >= -1e-15);
            assert!(value <= 1.05 + 1e-15);
            previous = value;
        }
        // Flat on each plateau (equal knots: both slopes 0).
        for (s, plateau) in [(0.4, 0.0), (2.6, 1.0), (4.5, 1.05)] {
            let (value, rate) = r.at(s);
            assert!((value - plateau).abs() < 1e-15, "{s}: {value}");
            assert!(rate.abs() < 1e-15, "{s}: {rate}");
        }
        let mut times = Vec::new();
        r.push_breakpoints(&mut times);
        assert_eq!(times, [0.0, 5.0]);
    }

    #[test]
    fn csv_rows_are_read_by_their_header_and_refused_by_their_line() {
        let text = "# a reference\ncurrent_a, time_s,position_rad\n\n9,0,0\n9,1,0.5\n9,3,0.25\n";
        let r = ReferenceTable::from_csv(text, Interpolation::Linear).unwrap();
        assert_eq!(r.len(), 3);
        assert_eq!(r.at(0.5).0, 0.25);
        let refused = |text: &str| {
            ReferenceTable::from_csv(text, Interpolation::Linear)
                .unwrap_err()
                .to_string()
        };
        assert!(refused("").contains("empty"));
        assert!(refused("# only a comment\n").contains("empty"));
        assert_eq!(
            refused("time_s,angle\n0,1\n"),
            "line 1: no column `position_rad` (columns: time_s, angle); a reference table needs time_s and position_rad"
        );
        assert_eq!(
            refused("time_s,position_rad\n0,0\n1,NaN\n"),
            "line 3: position_rad = NaN is out of range: allowed finite"
        );
        assert_eq!(
            refused("time_s,position_rad\n0,0\n2,1\n1.5,0\n"),
            "line 4: time_s = 1.5 is not after the previous row's 2: times must increase"
        );
        assert_eq!(
            refused("time_s,position_rad\n0,0\n0,1\n"),
            "line 3: time_s = 0 is not after the previous row's 0: times must increase"
        );
        assert!(refused("time_s,position_rad\n0,0\n").contains("1 row(s)"));
        assert_eq!(
            refused("time_s,position_rad\n0,0\n1,x\n"),
            "line 3: position_rad = `x` is not a number"
        );
        assert_eq!(
            refused("time_s,position_rad\n0,0\n1\n"),
            "line 3: no position_rad value (the row has 1 cells)"
        );
    }

    #[test]
    fn a_table_serialises_as_its_columns_and_is_checked_when_read_back() {
        let r = table(&[0.0, 1.0, 2.0], &[0.0, 1.0, 0.5], Interpolation::Cubic);
        let json = serde_json::to_string(&r).unwrap();
        assert_eq!(
            json,
            "{\"time_s\":[0.0,1.0,2.0],\"position_rad\":[0.0,1.0,0.5],\"interpolation\":\"cubic\"}"
        );
        let back: ReferenceTable = serde_json::from_str(&json).unwrap();
        assert_eq!(back, r);
        let bad = "{\"time_s\":[0.0,0.0],\"position_rad\":[0.0,1.0]}";
        let e = serde_json::from_str::<ReferenceTable>(bad).unwrap_err();
        assert!(
            e.to_string().contains("row 1: time_s = 0 is not after"),
            "{e}"
        );
    }
}
