//! `journal.csv`: every finished point, appended (one `write` per line, no
//! user-space buffer) the moment it finishes, so a killed run loses at most
//! the points in flight. Each line is `index,` followed by a map row and the
//! CRC-32 (8 hex digits) of everything before its last comma.
//!
//! A line is trusted only when its checksum matches, it names a point of the
//! shard with that point's swept values, and its values are in range
//! ([`PointResult::validate`]). Any other line — torn by a kill, edited,
//! damaged on disk — is dropped and its point computed again; so is a point
//! that appears twice with different results. The header must match exactly.
//!
//! The file is fsynced every [`SYNC_LINES`] lines or [`SYNC_INTERVAL`],
//! whichever comes first, and when a run ends, so that a power cut loses at
//! most that much.

use super::table;
use anyhow::{bail, Context, Result};
use mrlc_core::sweep::{Grid, PointResult, Shard};
use std::collections::BTreeMap;
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

pub const FILE: &str = "journal.csv";

/// Lines appended between two fsyncs at most.
pub const SYNC_LINES: usize = 256;
/// Time between two fsyncs at most (checked when a line is appended).
pub const SYNC_INTERVAL: Duration = Duration::from_secs(1);

/// Bytes per journal line allowed when reading, far above the longest line
/// mrlc writes (an index, seven fields and a checksum: under 200 bytes).
const LINE_BYTES_MAX: u64 = 1024;

/// Finished points by grid index.
pub type Records = BTreeMap<usize, PointResult>;

/// A journal read back: the trusted records and what was dropped.
pub struct Contents {
    pub records: Records,
    /// Lines dropped as damaged: (line number, why), in file order.
    pub damaged: Vec<(usize, String)>,
    /// Byte length of the complete lines.
    complete: usize,
    /// Whether a torn last line (without its newline) follows them; it is
    /// also counted in `damaged`.
    torn: bool,
}

impl Contents {
    /// "N damaged journal line(s) dropped (line L: why)", or `None`.
    pub fn damage_note(&self) -> Option<String> {
        let (line, why) = self.damaged.first()?;
        let n = self.damaged.len();
        let more = if n > 1 { ", …" } else { "" };
        Some(format!(
            "{n} damaged journal line{} dropped (line {line}: {why}{more})",
            if n == 1 { "" } else { "s" }
        ))
    }
}

fn header(grid: &Grid) -> String {
    format!("index,{},crc32", table::map_header(grid))
}

fn checksum(content: &str) -> String {
    format!("{:08x}", crc32fast::hash(content.as_bytes()))
}

/// The line of one point, newline included.
pub fn line(grid: &Grid, index: usize, result: &PointResult) -> String {
    let content = format!("{index},{}", table::row(grid, index, result));
    let sum = checksum(&content);
    format!("{content},{sum}\n")
}

/// The point of one journal line, or why it is not trusted.
fn parse_line(
    line: &str,
    grid: &Grid,
    shard: Shard,
    position_bound_rad: f64,
) -> Result<(usize, PointResult)> {
    let (content, sum) = line.rsplit_once(',').context("no checksum")?;
    if sum != checksum(content) {
        bail!("the checksum does not match");
    }
    let fields: Vec<&str> = content.split(',').collect();
    let index: usize = fields[0]
        .parse()
        .ok()
        .filter(|&i| i < grid.len() && shard.contains(i))
        .with_context(|| format!("`{}` is not a point of shard {shard}", fields[0]))?;
    let result = table::parse_row(grid, index, &fields[1..])?;
    result.validate(position_bound_rad)?;
    Ok((index, result))
}

/// Parses a journal's text.
fn parse(
    path: &Path,
    text: &str,
    grid: &Grid,
    shard: Shard,
    position_bound_rad: f64,
) -> Result<Contents> {
    let complete = text.rfind('\n').map_or(0, |i| i + 1);
    let mut records = Records::new();
    let mut damaged = Vec::new();
    let mut conflicting = Vec::new();
    let expected = header(grid);
    for (number, line) in text[..complete].lines().enumerate() {
        if number == 0 {
            if line != expected {
                bail!(
                    "{} line 1: the header is `{line}`, expected `{expected}`",
                    path.display()
                );
            }
            continue;
        }
        match parse_line(line, grid, shard, position_bound_rad) {
            Ok((index, result)) => {
                if let Some(previous) = records.insert(index, result.clone()) {
                    if previous != result {
                        conflicting.push(index);
                        damaged.push((
                            number + 1,
                            format!("point {index} appears twice with different results"),
                        ));
                    }
                }
            }
            Err(e) => damaged.push((number + 1, format!("{e:#}"))),
        }
    }
    for index in conflicting {
        records.remove(&index);
    }
    let torn = complete < text.len();
    if torn {
        let number = text[..complete].lines().count() + 1;
        damaged.push((number, "torn (no newline)".into()));
    }
    Ok(Contents {
        records,
        damaged,
        complete,
        torn,
    })
}

/// Reads the journal of `dir` without changing it (a missing journal has no
/// records).
pub fn read(dir: &Path, grid: &Grid, shard: Shard, position_bound_rad: f64) -> Result<Contents> {
    let path = dir.join(FILE);
    let limit = (grid.len() as u64 + 1) * LINE_BYTES_MAX;
    let text = table::read_limited(&path, limit)?.unwrap_or_default();
    parse(&path, &text, grid, shard, position_bound_rad)
}

/// An open journal to append to.
pub struct Journal {
    file: File,
    path: PathBuf,
    unsynced: usize,
    last_sync: Instant,
}

impl Journal {
    /// Opens (or creates) the journal of `dir`: its trusted records so far,
    /// ready for appending. Damaged lines (a torn last line included) are
    /// dropped from the file, which is rewritten without them.
    pub fn open(
        dir: &Path,
        grid: &Grid,
        shard: Shard,
        position_bound_rad: f64,
    ) -> Result<(Journal, Contents)> {
        let contents = read(dir, grid, shard, position_bound_rad)?;
        let path = dir.join(FILE);
        let only_torn = contents.torn && contents.damaged.len() == 1;
        if !contents.damaged.is_empty() && !only_torn {
            write_all(dir, grid, &contents.records)?;
        }
        let file = OpenOptions::new()
            .create(true)
            .append(true)
            .open(&path)
            .with_context(|| format!("cannot open {}", path.display()))?;
        if only_torn {
            file.set_len(contents.complete as u64)
                .with_context(|| format!("cannot repair {}", path.display()))?;
        }
        let mut journal = Journal {
            file,
            path,
            unsynced: 0,
            last_sync: Instant::now(),
        };
        if contents_len(&journal.path) == 0 {
            journal.append(&format!("{}\n", header(grid)))?;
        }
        Ok((journal, contents))
    }

    /// Appends one complete line in a single write, fsyncing when
    /// [`SYNC_LINES`] lines or [`SYNC_INTERVAL`] have passed since the last.
    pub fn append(&mut self, line: &str) -> Result<()> {
        self.file
            .write_all(line.as_bytes())
            .with_context(|| format!("cannot append to {}", self.path.display()))?;
        self.unsynced += 1;
        if self.unsynced >= SYNC_LINES || self.last_sync.elapsed() >= SYNC_INTERVAL {
            self.sync()?;
        }
        Ok(())
    }

    /// Forces the appended lines to disk.
    pub fn sync(&mut self) -> Result<()> {
        self.file
            .sync_data()
            .with_context(|| format!("cannot sync {}", self.path.display()))?;
        self.unsynced = 0;
        self.last_sync = Instant::now();
        Ok(())
    }
}

/// The length of the file at `path` (0 when missing).
fn contents_len(path: &Path) -> usize {
    std::fs::metadata(path).map_or(0, |m| m.len() as usize)
}

/// Writes a complete journal (used by `merge` and to drop damaged lines),
/// points in grid order.
pub fn write_all(dir: &Path, grid: &Grid, records: &Records) -> Result<()> {
    let mut text = format!("{}\n", header(grid));
    for (&index, result) in records {
        text.push_str(&line(grid, index, result));
    }
    table::write_atomically(&dir.join(FILE), &text)
}
