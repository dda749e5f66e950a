//! The files of a map folder and the runs that fill them.
//!
//! | file | written | content |
//! |---|---|---|
//! | `map.lock` | first | the pid of the run holding the folder ([`lock`]) |
//! | `manifest.json` | first | preset, axes, run options, shard ([`manifest`]) |
//! | `journal.csv` | as points finish | every finished point ([`journal`]) |
//! | `map.csv` | when complete | the points in grid order ([`table`]) |
//! | `summary.json`, `map.png`, `map.svg` | when a whole map is complete | class counts, Hurwitz comparison, figure |

pub mod journal;
pub mod lock;
pub mod manifest;
pub mod merge;
pub mod progress;
pub mod summary;
pub mod table;

use crate::output::outln;
use anyhow::{bail, Context, Result};
use journal::{Journal, Records};
use lock::FolderLock;
use manifest::Manifest;
use mrlc_core::sweep::{evaluate, Grid, PointClass, PointOptions, PointResult, Shard};
use progress::Progress;
use std::path::Path;
use std::sync::Mutex;

/// Failure reasons printed at most, so a bad region does not flood stderr.
const FAILURES_SHOWN: usize = 5;

/// A map (or one shard of it) to compute into a folder.
pub struct Job {
    pub grid: Grid,
    pub options: PointOptions,
    pub shard: Shard,
    /// Worker threads; `None`: one per core.
    pub threads: Option<usize>,
    /// Compute at most this many new points, then stop (resumable).
    pub max_points: Option<usize>,
    pub plot: bool,
}

/// Prepares `dir` for `manifest`: creates it and locks it, or checks that
/// the map it already holds is the same computation. The folder stays
/// locked while the returned lock lives.
pub fn claim(dir: &Path, manifest: &Manifest) -> Result<FolderLock> {
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create the output folder {}", dir.display()))?;
    let lock = FolderLock::acquire(dir)?;
    if dir.join(manifest::FILE).exists() {
        let existing = Manifest::read(dir)?;
        let differences = existing.differences(manifest, false, ("the folder", "this command"));
        if !differences.is_empty() {
            bail!(
                "{} holds a map made with other settings, refusing to mix them ({}); \
                 choose another --out folder or delete this one",
                dir.display(),
                differences.join("; ")
            );
        }
    } else if dir.join(journal::FILE).exists() {
        bail!(
            "{} has a {} but no {}; it is not a map folder this command can resume",
            dir.display(),
            journal::FILE,
            manifest::FILE
        );
    } else {
        manifest.write(dir)?;
    }
    Ok(lock)
}

struct Shared {
    journal: Journal,
    progress: Progress,
    error: Option<anyhow::Error>,
    failures: usize,
}

impl Shared {
    /// Journals one finished point, reports it if it failed, and advances
    /// the progress line.
    fn record(&mut self, grid: &Grid, index: usize, result: &PointResult) {
        if self.error.is_none() {
            if let Err(e) = self.journal.append(&journal::line(grid, index, result)) {
                self.error = Some(e);
            }
        }
        if result.class == PointClass::Failed {
            self.failures += 1;
            if self.failures <= FAILURES_SHOWN {
                let (x, y) = grid.point(index);
                eprintln!(
                    "map: point {index} ({} = {x}, {} = {y}) failed: {}",
                    grid.x.quantity.name(),
                    grid.y.quantity.name(),
                    result.reason
                );
            }
        }
        self.progress.tick();
    }
}

/// Computes the missing points of `job` into `dir`, then, when the shard is
/// complete, writes its table (and for a whole map its summary and figure).
pub fn run(dir: &Path, job: &Job) -> Result<()> {
    let grid = &job.grid;
    let _lock = claim(dir, &Manifest::new(grid, &job.options, job.shard))?;
    let bound_rad = job.options.simulation.position_bound_rad;
    let (journal, contents) = Journal::open(dir, grid, job.shard, bound_rad)?;
    if let Some(note) = contents.damage_note() {
        eprintln!("map: {note}; their points are computed again");
    }
    let mut records = contents.records;
    let wanted = job.shard.indices(grid.len());
    let missing: Vec<usize> = wanted
        .iter()
        .copied()
        .filter(|i| !records.contains_key(i))
        .take(job.max_points.unwrap_or(usize::MAX))
        .collect();
    let scope = if job.shard.count > 1 {
        format!(
            "shard {} ({} of {} points)",
            job.shard,
            wanted.len(),
            grid.len()
        )
    } else {
        format!("{} points", grid.len())
    };
    eprintln!(
        "map: {scope}; {} already in the journal, computing {}",
        records.len(),
        missing.len()
    );
    let shared = Mutex::new(Shared {
        journal,
        progress: Progress::new(missing.len()),
        error: None,
        failures: 0,
    });
    let results = evaluate(
        grid,
        &missing,
        &job.options,
        job.threads,
        |index, result| {
            // A poisoned lock only means another worker panicked mid-update;
            // the journal itself is still consistent line by line.
            let mut s = shared.lock().unwrap_or_else(|e| e.into_inner());
            s.record(grid, index, result);
        },
    )?;
    let mut shared = shared.into_inner().unwrap_or_else(|e| e.into_inner());
    shared.progress.finish();
    if shared.error.is_none() {
        shared.error = shared.journal.sync().err();
    }
    if let Some(e) = shared.error {
        return Err(e.context("the journal could not be written; finished points may be lost"));
    }
    if shared.failures > 0 {
        eprintln!(
            "map: {} points failed; one that gave up at the step limit may succeed with a \
             larger --max-steps, one whose step size collapsed with looser --rtol/--atol \
             (in another --out folder: both are part of the map's manifest)",
            shared.failures
        );
    }
    records.extend(missing.into_iter().zip(results));
    if records.len() < wanted.len() {
        outln!(
            "{} of {} points done; run the same command again to compute the remaining {}",
            records.len(),
            wanted.len(),
            wanted.len() - records.len()
        )?;
        return Ok(());
    }
    finish(dir, grid, job.shard, &records, job.plot)
}

/// Writes the outputs of a complete shard (or whole map).
pub fn finish(dir: &Path, grid: &Grid, shard: Shard, records: &Records, plot: bool) -> Result<()> {
    let points: Vec<_> = records.iter().map(|(&i, r)| (i, r)).collect();
    let map_csv = dir.join("map.csv");
    table::write_map(&map_csv, grid, &points)?;
    outln!("wrote {}", map_csv.display())?;
    if shard.count > 1 {
        outln!("shard {shard} complete; join the shards with `mrlc map merge DIR... --out DIR`")?;
        return Ok(());
    }
    let results: Vec<_> = records.values().cloned().collect();
    let summary = summary::summarise(grid, &results);
    let path = dir.join("summary.json");
    table::write_atomically(&path, &(serde_json::to_string_pretty(&summary)? + "\n"))?;
    summary::print(&summary)?;
    outln!("wrote {}", path.display())?;
    if plot {
        let figure = crate::plot::map::MapFigure::new(grid, &results);
        for path in crate::plot::save(&figure, dir, "map", (1100, 760))? {
            outln!("wrote {}", path.display())?;
        }
    }
    Ok(())
}
