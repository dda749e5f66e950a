//! The rows of `journal.csv` and `map.csv`: one point each, numbers in
//! Rust's shortest round-trip form so that a value read back and written
//! again is the same text (which keeps resumed and merged maps byte-identical
//! to uninterrupted ones).

use anyhow::{bail, Context, Result};
use mrlc_core::decide::DecidedBy;
use mrlc_core::sweep::{Grid, PointClass, PointResult};
use std::path::Path;

/// The result columns after the two swept values.
pub const RESULT_COLUMNS: &str = "class,amplitude_rad,frequency_hz,growth_per_period,decided_by";

fn number(v: f64) -> String {
    format!("{v}")
}

fn optional(v: Option<f64>) -> String {
    v.map(number).unwrap_or_default()
}

/// `x,y,class,amplitude_rad,frequency_hz,growth_per_period,decided_by` of
/// point `index`.
pub fn row(grid: &Grid, index: usize, result: &PointResult) -> String {
    let (x, y) = grid.point(index);
    format!(
        "{},{},{},{},{},{},{}",
        number(x),
        number(y),
        result.class,
        optional(result.amplitude_rad),
        optional(result.frequency_hz),
        optional(result.growth_per_period),
        result.decided_by.as_str()
    )
}

/// The header of `map.csv`.
pub fn map_header(grid: &Grid) -> String {
    format!(
        "{},{},{RESULT_COLUMNS}",
        grid.x.quantity.column(),
        grid.y.quantity.column()
    )
}

/// Parses the fields of a row written by [`row`] (without any leading index)
/// for point `index`, checking that its swept values are that point's.
pub fn parse_row(grid: &Grid, index: usize, fields: &[&str]) -> Result<PointResult> {
    if fields.len() != 7 {
        bail!("expected 7 fields after the index, found {}", fields.len());
    }
    let (x, y) = grid.point(index);
    if fields[0] != number(x) || fields[1] != number(y) {
        bail!(
            "point {index} should be at {} = {}, {} = {}, the row says {} and {}",
            grid.x.quantity.name(),
            number(x),
            grid.y.quantity.name(),
            number(y),
            fields[0],
            fields[1]
        );
    }
    let class =
        PointClass::parse(fields[2]).with_context(|| format!("`{}` is not a class", fields[2]))?;
    let value = |text: &str| -> Result<Option<f64>> {
        if text.is_empty() {
            Ok(None)
        } else {
            Ok(Some(
                text.parse()
                    .with_context(|| format!("`{text}` is not a number"))?,
            ))
        }
    };
    Ok(PointResult {
        class,
        amplitude_rad: value(fields[3])?,
        frequency_hz: value(fields[4])?,
        growth_per_period: value(fields[5])?,
        decided_by: DecidedBy::parse(fields[6])
            .with_context(|| format!("`{}` is not a way of deciding", fields[6]))?,
        reason: String::new(),
    })
}

/// Writes `map.csv` (header, then the given points in the given order) by
/// way of a temporary file, so that a kill never leaves half a table.
pub fn write_map(path: &Path, grid: &Grid, points: &[(usize, &PointResult)]) -> Result<()> {
    let mut text = map_header(grid);
    text.push('\n');
    for (index, result) in points {
        text.push_str(&row(grid, *index, result));
        text.push('\n');
    }
    write_atomically(path, &text)
}

/// Writes `text` to `path` through `path.tmp` and a rename.
pub fn write_atomically(path: &Path, text: &str) -> Result<()> {
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, text).with_context(|| format!("cannot write {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("cannot write {}", path.display()))
}
