//! `mrlc map merge`: joins the complete shards of one map into a whole map
//! folder, identical to the folder an unsharded run would have written.

use super::journal::{self, Records};
use super::manifest::{Manifest, ShardRecord};
use crate::output::outln;
use anyhow::{bail, Result};
use mrlc_core::sweep::Shard;
use std::path::{Path, PathBuf};

pub fn merge(dirs: &[PathBuf], out: &Path, plot: bool) -> Result<()> {
    let manifests: Vec<Manifest> = dirs
        .iter()
        .map(|d| Manifest::read(d))
        .collect::<Result<_>>()?;
    let (first, first_dir) = (&manifests[0], &dirs[0]);
    for (m, dir) in manifests.iter().zip(dirs).skip(1) {
        let (a, b) = (first_dir.display().to_string(), dir.display().to_string());
        let differences = first.differences(m, true, (&a, &b));
        if !differences.is_empty() {
            bail!(
                "{} and {} are not shards of the same map ({})",
                first_dir.display(),
                dir.display(),
                differences.join("; ")
            );
        }
    }
    let count = first.shard.count;
    let mut owner: Vec<Option<&PathBuf>> = vec![None; count];
    for (m, dir) in manifests.iter().zip(dirs) {
        if let Some(other) = owner[m.shard.index] {
            bail!(
                "shard {} is given twice: {} and {}",
                m.shard(),
                other.display(),
                dir.display()
            );
        }
        owner[m.shard.index] = Some(dir);
    }
    let missing: Vec<String> = (0..count)
        .filter(|&k| owner[k].is_none())
        .map(|k| Shard { index: k, count }.to_string())
        .collect();
    if !missing.is_empty() {
        bail!(
            "cannot merge: shard(s) {} of the {count} are missing",
            missing.join(", ")
        );
    }

    let grid = first.grid()?;
    let mut records = Records::new();
    for (m, dir) in manifests.iter().zip(dirs) {
        let shard = m.shard();
        let part = journal::read(dir, &grid, shard, m.run.position_bound_rad)?;
        let expected = shard.indices(grid.len()).len();
        if part.records.len() < expected {
            let damage = part
                .damage_note()
                .map_or(String::new(), |note| format!(", {note}"));
            bail!(
                "shard {shard} in {} is incomplete: {} of {expected} points{damage}; \
                 rerun its `mrlc map` command to finish it",
                dir.display(),
                part.records.len()
            );
        }
        records.extend(part.records);
    }

    let mut whole = first.clone();
    whole.shard = ShardRecord { index: 0, count: 1 };
    let _lock = super::claim(out, &whole)?;
    journal::write_all(out, &grid, &records)?;
    outln!("merged {count} shards into {}", out.display())?;
    super::finish(out, &grid, Shard::default(), &records, plot)
}
