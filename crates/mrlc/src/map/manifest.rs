//! `manifest.json`: everything that determines a map's numbers — the full
//! preset, both axes, the run options and the shard — so that a folder is
//! only ever resumed or merged with the same computation.

use super::table::{read_limited, write_atomically};
use anyhow::{bail, Context, Result};
use mrlc_core::sweep::{Axis, Grid, PointOptions, Shard};
use mrlc_core::Preset;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::path::Path;

pub const FILE: &str = "manifest.json";
/// `mrlc-map/2`: journal lines carry a CRC-32 (format 1 had none).
const FORMAT: &str = "mrlc-map/2";
/// Far above any manifest mrlc writes (a preset and a few options).
const SIZE_MAX_BYTES: u64 = 1 << 20;

/// One axis: the spec is authoritative (parsed exactly on reading).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct AxisRecord {
    pub spec: String,
    pub column: String,
}

/// The simulation and classification of each point.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RunRecord {
    pub end_s: f64,
    pub initial_state: [f64; 4],
    pub rtol: f64,
    pub atol: f64,
    pub position_bound_rad: f64,
    pub max_steps: u64,
    /// The classifier's thresholds: always its defaults for now.
    pub classifier: String,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ShardRecord {
    pub index: usize,
    pub count: usize,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Manifest {
    pub format: String,
    /// Informative only: not compared on resume.
    pub mrlc_version: String,
    pub x: AxisRecord,
    pub y: AxisRecord,
    pub run: RunRecord,
    pub shard: ShardRecord,
    /// The full preset (with the fixed gains and options applied) as TOML.
    pub preset_toml: String,
}

impl Manifest {
    pub fn new(grid: &Grid, options: &PointOptions, shard: Shard) -> Manifest {
        let axis = |a: &Axis| AxisRecord {
            spec: a.spec(),
            column: a.quantity.column().to_string(),
        };
        let s = &options.simulation;
        Manifest {
            format: FORMAT.into(),
            mrlc_version: env!("CARGO_PKG_VERSION").into(),
            x: axis(&grid.x),
            y: axis(&grid.y),
            run: RunRecord {
                end_s: options.scenario.end_s,
                initial_state: options.scenario.initial_state,
                rtol: s.rtol,
                atol: s.atol,
                position_bound_rad: s.position_bound_rad,
                max_steps: s.max_steps,
                classifier: "default".into(),
            },
            shard: ShardRecord {
                index: shard.index,
                count: shard.count,
            },
            preset_toml: grid.base.to_toml_string(),
        }
    }

    pub fn shard(&self) -> Shard {
        Shard {
            index: self.shard.index,
            count: self.shard.count,
        }
    }

    /// The grid, rebuilt exactly from the preset text and the axis specs.
    pub fn grid(&self) -> Result<Grid> {
        let preset = Preset::from_toml_str(&self.preset_toml).context("the manifest's preset")?;
        let x = Axis::parse(&self.x.spec)?;
        let y = Axis::parse(&self.y.spec)?;
        Ok(Grid::new(preset, x, y)?)
    }

    pub fn read(dir: &Path) -> Result<Manifest> {
        let path = dir.join(FILE);
        let text = read_limited(&path, SIZE_MAX_BYTES)?.with_context(|| {
            format!(
                "cannot read {} (is {} a map folder?)",
                path.display(),
                dir.display()
            )
        })?;
        let manifest: Manifest = serde_json::from_str(&text)
            .with_context(|| format!("{} is not a map manifest", path.display()))?;
        if manifest.format != FORMAT {
            bail!(
                "{} has format `{}`; this mrlc reads `{FORMAT}`",
                path.display(),
                manifest.format
            );
        }
        Shard::new(manifest.shard.index, manifest.shard.count).with_context(|| {
            format!(
                "{} is damaged: its shard is index {}, count {}",
                path.display(),
                manifest.shard.index,
                manifest.shard.count
            )
        })?;
        Ok(manifest)
    }

    pub fn write(&self, dir: &Path) -> Result<()> {
        let text = serde_json::to_string_pretty(self)? + "\n";
        write_atomically(&dir.join(FILE), &text)
    }

    /// What differs from `other`, one phrase per difference (empty when they
    /// describe the same computation), naming the two sides `mine` and
    /// `theirs`. The shard index is left out when `ignore_shard_index`
    /// (shards of one map differ only there).
    pub fn differences(
        &self,
        other: &Manifest,
        ignore_shard_index: bool,
        (mine, theirs): (&str, &str),
    ) -> Vec<String> {
        // Through JSON text on both sides, so that equal numbers compare
        // equal whatever the float parser does.
        let value = |m: &Manifest| -> serde_json::Value {
            serde_json::from_str(&serde_json::to_string(m).expect("a manifest serialises"))
                .expect("a serialised manifest parses")
        };
        let (a, b) = (value(self), value(other));
        let mut out = Vec::new();
        let mut differ = |what: String, x: String, y: String| {
            out.push(format!("{what}: {x} in {mine}, {y} in {theirs}"));
        };
        if a["format"] != b["format"] {
            differ(
                "format".into(),
                a["format"].to_string(),
                b["format"].to_string(),
            );
        }
        for (field, what) in [("x", "x axis"), ("y", "y axis"), ("run", "run option")] {
            let (Some(x), Some(y)) = (a[field].as_object(), b[field].as_object()) else {
                continue;
            };
            for (key, vx) in x {
                let vy = y.get(key).unwrap_or(&serde_json::Value::Null);
                if vx != vy {
                    differ(format!("{what} {key}"), vx.to_string(), vy.to_string());
                }
            }
        }
        if self.shard.count != other.shard.count
            || (!ignore_shard_index && self.shard.index != other.shard.index)
        {
            differ(
                "shard".into(),
                self.shard().to_string(),
                other.shard().to_string(),
            );
        }
        if self.preset_toml != other.preset_toml {
            match (
                preset_values(&self.preset_toml),
                preset_values(&other.preset_toml),
            ) {
                (Some(x), Some(y)) => {
                    let keys: std::collections::BTreeSet<&String> =
                        x.keys().chain(y.keys()).collect();
                    for key in keys {
                        let shown =
                            |v: Option<&toml::Value>| v.map_or("absent".into(), |v| v.to_string());
                        let (vx, vy) = (x.get(key), y.get(key));
                        if vx != vy {
                            differ(format!("preset {key}"), shown(vx), shown(vy));
                        }
                    }
                }
                // Not TOML on one side: name the first differing line.
                _ => {
                    let line = self
                        .preset_toml
                        .lines()
                        .zip(other.preset_toml.lines())
                        .find(|(x, y)| x != y)
                        .unwrap_or(("(end)", "(end)"));
                    differ(
                        "preset".into(),
                        format!("`{}`", line.0),
                        format!("`{}`", line.1),
                    );
                }
            }
        }
        out
    }
}

/// The values of a preset's TOML by dotted key (`controller.kp_a_per_rad`).
fn preset_values(text: &str) -> Option<BTreeMap<String, toml::Value>> {
    fn flatten(prefix: &str, table: &toml::Table, out: &mut BTreeMap<String, toml::Value>) {
        for (key, value) in table {
            let key = if prefix.is_empty() {
                key.clone()
            } else {
                format!("{prefix}.{key}")
            };
            match value {
                toml::Value::Table(inner) => flatten(&key, inner, out),
                other => {
                    out.insert(key, other.clone());
                }
            }
        }
    }
    let table: toml::Table = text.parse().ok()?;
    let mut out = BTreeMap::new();
    flatten("", &table, &mut out);
    Some(out)
}
