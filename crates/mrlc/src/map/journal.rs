//! `journal.csv`: every finished point, appended (one `write` per line, no
//! user-space buffer) the moment it finishes, so a killed run loses at most
//! the points in flight. Each line is `index,` followed by a map row.
//!
//! A kill can tear the last line; on reopening, a last line without its
//! newline is dropped (and cut from the file) and its point computed again.
//! Any other malformed line is corruption and refused.

use super::table;
use anyhow::{bail, Context, Result};
use mrlc_core::sweep::{Grid, PointResult, Shard};
use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

pub const FILE: &str = "journal.csv";

/// Finished points by grid index.
pub type Records = BTreeMap<usize, PointResult>;

fn header(grid: &Grid) -> String {
    format!("index,{}", table::map_header(grid))
}

/// The line of one point, newline included.
pub fn line(grid: &Grid, index: usize, result: &PointResult) -> String {
    format!("{index},{}\n", table::row(grid, index, result))
}

/// Parses a journal's text: the records, and the byte length of its
/// complete lines (anything after it is a torn last line).
fn parse(path: &Path, text: &str, grid: &Grid, shard: Shard) -> Result<(Records, usize)> {
    let complete = text.rfind('\n').map_or(0, |i| i + 1);
    let mut records = Records::new();
    let expected = header(grid);
    for (number, line) in text[..complete].lines().enumerate() {
        let at = || format!("{} line {}", path.display(), number + 1);
        if number == 0 {
            if line != expected {
                bail!("{}: the header is `{line}`, expected `{expected}`", at());
            }
            continue;
        }
        let fields: Vec<&str> = line.split(',').collect();
        let index: usize = fields[0]
            .parse()
            .ok()
            .filter(|&i| i < grid.len() && shard.contains(i))
            .with_context(|| {
                format!(
                    "{}: `{}` is not a point of shard {shard} of this grid",
                    at(),
                    fields[0]
                )
            })?;
        let result = table::parse_row(grid, index, &fields[1..])
            .with_context(|| format!("{} is corrupt", at()))?;
        if let Some(previous) = records.insert(index, result.clone()) {
            if previous != result {
                bail!(
                    "{}: point {index} appears twice with different results",
                    at()
                );
            }
        }
    }
    Ok((records, complete))
}

/// Reads a journal without changing it (a torn last line is ignored).
pub fn read(dir: &Path, grid: &Grid, shard: Shard) -> Result<Records> {
    let path = dir.join(FILE);
    let text = std::fs::read_to_string(&path)
        .with_context(|| format!("cannot read {}", path.display()))?;
    Ok(parse(&path, &text, grid, shard)?.0)
}

/// An open journal to append to.
pub struct Journal {
    file: File,
    path: PathBuf,
}

impl Journal {
    /// Opens (or creates) the journal of `dir`: its records so far, with a
    /// torn last line cut off, ready for appending.
    pub fn open(dir: &Path, grid: &Grid, shard: Shard) -> Result<(Journal, Records)> {
        let path = dir.join(FILE);
        let text = match std::fs::read_to_string(&path) {
            Ok(text) => text,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => String::new(),
            Err(e) => return Err(e).with_context(|| format!("cannot read {}", path.display())),
        };
        let (records, complete) = parse(&path, &text, grid, shard)?;
        let file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(&path)
            .with_context(|| format!("cannot open {}", path.display()))?;
        if complete < text.len() {
            file.set_len(complete as u64)
                .with_context(|| format!("cannot repair {}", path.display()))?;
        }
        let mut journal = Journal { file, path };
        if complete == 0 {
            journal.append(&format!("{}\n", header(grid)))?;
        }
        Ok((journal, records))
    }

    /// Appends one complete line in a single write.
    pub fn append(&mut self, line: &str) -> Result<()> {
        self.file
            .write_all(line.as_bytes())
            .with_context(|| format!("cannot append to {}", self.path.display()))
    }
}

/// Writes a complete journal (used by `merge`), points in grid order.
pub fn write_all(dir: &Path, grid: &Grid, records: &Records) -> Result<()> {
    let mut text = format!("{}\n", header(grid));
    for (&index, result) in records {
        text.push_str(&line(grid, index, result));
    }
    table::write_atomically(&dir.join(FILE), &text)
}
