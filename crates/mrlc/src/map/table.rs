//! The rows of `journal.csv` and `map.csv`: one point each, numbers in
//! Rust's shortest round-trip form so that a value read back and written
//! again is the same text (which keeps resumed and merged maps byte-identical
//! to uninterrupted ones).

use anyhow::{bail, Context, Result};
use mrlc_core::decide::DecidedBy;
use mrlc_core::sweep::{Grid, PointClass, PointResult};
use std::fs::File;
use std::io::{Read, Write};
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

/// Writes `text` to `path` through `path.tmp`, an fsync and a rename, so
/// that neither a kill nor a power cut leaves half a file under `path`.
pub fn write_atomically(path: &Path, text: &str) -> Result<()> {
    let tmp = path.with_extension("tmp");
    let write = || -> std::io::Result<()> {
        let mut file = File::create(&tmp)?;
        file.write_all(text.as_bytes())?;
        file.sync_all()
    };
    write().with_context(|| format!("cannot write {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("cannot write {}", path.display()))?;
    sync_folder(path);
    Ok(())
}

/// Makes a rename in the folder of `path` durable where the platform can
/// (opening a folder fails on Windows; the rename is then as durable as the
/// file system makes it).
pub fn sync_folder(path: &Path) {
    if let Some(dir) = path.parent() {
        if let Ok(dir) = File::open(dir) {
            let _ = dir.sync_all();
        }
    }
}

/// Reads the text of a file that mrlc wrote, refusing anything else before
/// reading it whole: a path that is not a regular file (a symlink to
/// `/dev/zero`, a FIFO) and a file longer than `limit_bytes`. `Ok(None)`
/// when it does not exist.
pub fn read_limited(path: &Path, limit_bytes: u64) -> Result<Option<String>> {
    let not_regular = || {
        anyhow::anyhow!(
            "{} is not a regular file; refusing to read it",
            path.display()
        )
    };
    // Checked before opening: opening a FIFO would block.
    match std::fs::metadata(path) {
        Ok(m) if m.is_file() => {}
        Ok(_) => return Err(not_regular()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(e).with_context(|| format!("cannot read {}", path.display())),
    }
    let file = File::open(path).with_context(|| format!("cannot read {}", path.display()))?;
    // Checked again on what was opened, in case the path changed meanwhile.
    if !file.metadata().is_ok_and(|m| m.is_file()) {
        return Err(not_regular());
    }
    let mut text = String::new();
    file.take(limit_bytes + 1)
        .read_to_string(&mut text)
        .with_context(|| format!("cannot read {} as text", path.display()))?;
    if text.len() as u64 > limit_bytes {
        bail!(
            "{} is longer than {limit_bytes} bytes, more than mrlc writes there; refusing to read it",
            path.display()
        );
    }
    Ok(Some(text))
}
