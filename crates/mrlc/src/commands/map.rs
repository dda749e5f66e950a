//! `mrlc map`: a stability map over two swept quantities, and
//! `mrlc map merge`: the join of its shards. The folder layout and the
//! resume rules are in `crate::map` and docs/map.md.

use crate::args::{parse_state, GainArgs, ModelArgs};
use crate::map::{self, Job};
use crate::output::outln;
use anyhow::{Context, Result};
use clap::{Args, Subcommand};
use mrlc_core::boundary::robust::{check_ranges, robust_kd_range, RobustOptions, UncertainRange};
use mrlc_core::preset::Key;
use mrlc_core::request::forms::state_text;
use mrlc_core::request::MapRequest;
use mrlc_core::sweep::{check_threads, Axis, Grid, PointOptions, Shard};
use std::path::PathBuf;

#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
pub struct MapArgs {
    #[command(subcommand)]
    pub command: Option<MapCommand>,
    #[command(flatten)]
    pub run: MapRunArgs,
}

#[derive(Debug, Subcommand)]
pub enum MapCommand {
    /// Join the complete shards of one map (folders of `mrlc map --shard K/N`) into a whole map.
    Merge(MergeArgs),
}

#[derive(Debug, Args)]
pub struct MergeArgs {
    /// The shard folders, all N of them, in any order.
    #[arg(required = true, value_name = "DIR")]
    pub dirs: Vec<PathBuf>,
    /// Folder for the whole map (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Do not draw map.png / map.svg.
    #[arg(long)]
    pub no_plot: bool,
}

#[derive(Debug, Args)]
pub struct MapRunArgs {
    /// First (horizontal) axis: NAME=START:STOP:COUNT, NAME `kp`, `kd` or a numeric preset key (e.g. magnetic.lambda1_per_s).
    #[arg(
        long,
        value_name = "NAME=START:STOP:COUNT",
        required = true,
        allow_hyphen_values = true
    )]
    pub x: Option<String>,
    /// Second (vertical) axis, as --x.
    #[arg(
        long,
        value_name = "NAME=START:STOP:COUNT",
        required = true,
        allow_hyphen_values = true
    )]
    pub y: Option<String>,
    #[command(flatten)]
    pub model: ModelArgs,
    /// Gains held fixed when not swept (default: the preset's).
    #[command(flatten)]
    pub gains: GainArgs,
    /// Run length of every point, s.
    #[arg(long, default_value_t = MapRequest::default().t_end_s, value_name = "S")]
    pub t_end: f64,
    /// Initial state θ,θ̇,H1,H2 in rad, rad/s, A/m, A/m.
    #[arg(
        long,
        default_value_t = state_text(&MapRequest::default().initial_state),
        value_name = "RAD,RAD_S,A_M,A_M",
        allow_hyphen_values = true
    )]
    pub x0: String,
    /// Relative tolerance of the integrator.
    #[arg(long, default_value_t = MapRequest::default().rtol)]
    pub rtol: f64,
    /// Absolute tolerance of θ (rad) and θ̇ (rad/s).
    #[arg(long, default_value_t = MapRequest::default().atol)]
    pub atol: f64,
    /// Current limit of the driver, A (default: the preset's, normally none).
    #[arg(long, value_name = "A")]
    pub current_limit: Option<f64>,
    /// Output folder; rerunning the same command on it resumes.
    #[arg(long, value_name = "DIR", required = true)]
    pub out: Option<PathBuf>,
    /// Accepted-step limit of each point's integration (the library's default: 10 000 000).
    #[arg(long, value_name = "N", default_value_t = MapRequest::default().max_steps)]
    pub max_steps: u64,
    /// Worker threads, 1..=256 (default: one per core). The results do not depend on it.
    #[arg(long, value_name = "N")]
    pub threads: Option<usize>,
    /// Compute only shard K of N (0 <= K < N): the points whose index is K modulo N.
    #[arg(long, value_name = "K/N")]
    pub shard: Option<String>,
    /// Compute at most this many new points, then stop; rerun to continue.
    #[arg(long, value_name = "N")]
    pub max_points: Option<usize>,
    /// Do not draw map.png / map.svg.
    #[arg(long)]
    pub no_plot: bool,
    /// An uncertain value KEY=LO:HI (repeatable, up to 4): on a (kp, kd) map,
    /// also draw map_robust.png with the gains that are free of cycles (exact,
    /// linearised) over the whole box shaded, and write robust_region.csv.
    #[arg(long = "range", value_name = "KEY=LO:HI", value_parser = parse_range)]
    pub ranges: Vec<UncertainRange>,
}

fn parse_range(text: &str) -> Result<UncertainRange, mrlc_core::boundary::RobustError> {
    text.parse()
}

/// One row of robust_region.csv.
#[derive(Debug, serde::Serialize)]
struct RobustRow {
    kp_a_per_rad: f64,
    kd_min_a_s_per_rad: Option<f64>,
    kd_max_a_s_per_rad: Option<f64>,
}

/// The robust region of a finished (kp, kd) map: its CSV and the map
/// figure with the region shaded.
fn draw_robust(dir: &std::path::Path, job: &Job, ranges: &[UncertainRange]) -> Result<()> {
    let grid = &job.grid;
    let kps: Vec<f64> = (0..=200)
        .map(|i| {
            let (a, b) = (grid.x.value(0), grid.x.value(grid.x.count - 1));
            a + (b - a) * i as f64 / 200.0
        })
        .filter(|&kp| kp > 0.0)
        .collect();
    let region = robust_kd_range(&grid.base, ranges, &kps, &RobustOptions::default())?;
    let rows: Vec<RobustRow> = kps
        .iter()
        .zip(&region)
        .map(|(&kp, r)| RobustRow {
            kp_a_per_rad: kp,
            kd_min_a_s_per_rad: r.map(|r| r.0),
            kd_max_a_s_per_rad: r.map(|r| r.1).filter(|v| v.is_finite()),
        })
        .collect();
    let csv = dir.join("robust_region.csv");
    crate::table::write_csv(&csv, &rows, &[])?;
    outln!("wrote {}", csv.display())?;
    let contents = map::journal::read(
        dir,
        grid,
        job.shard,
        job.options.simulation.position_bound_rad,
    )?;
    let results: Vec<_> = contents.records.values().cloned().collect();
    if results.len() != grid.len() {
        return Ok(());
    }
    let what: Vec<String> = ranges
        .iter()
        .map(|r| {
            format!(
                "{} in [{}, {}]",
                r.key,
                crate::number::sig(r.low, 4),
                crate::number::sig(r.high, 4)
            )
        })
        .collect();
    let columns = kps
        .iter()
        .zip(&region)
        .filter_map(|(&kp, r)| r.map(|(lo, hi)| (kp, lo, hi)))
        .collect();
    let figure = crate::plot::map::MapFigure::new(grid, &results)
        .with_robust_region(columns, &what.join(", "));
    for path in crate::plot::save(&figure, dir, "map_robust", (1100, 760))? {
        outln!("wrote {}", path.display())?;
    }
    Ok(())
}

impl MapRunArgs {
    /// The request the flags make (the axes as given; parsed by [`Self::job`]).
    fn request(&self) -> Result<MapRequest> {
        let mut request = MapRequest::default();
        request.kp_a_per_rad = self.gains.kp;
        request.kd_a_s_per_rad = self.gains.kd;
        request.t_end_s = self.t_end;
        request.initial_state = parse_state("--x0", &self.x0)?;
        request.rtol = self.rtol;
        request.atol = self.atol;
        request.max_steps = self.max_steps;
        request.current_limit_a = self.current_limit;
        Ok(request)
    }

    fn options(&self) -> Result<PointOptions> {
        let options = self.request()?.point_options();
        // Refuse bad options before the folder is touched.
        options.simulation.validate()?;
        options.scenario.validate()?;
        Ok(options)
    }

    fn job(&self) -> Result<Job> {
        let preset = self.request()?.preset(&self.model.load()?)?;
        let axis = |flag: &str, spec: &Option<String>| -> Result<Axis> {
            let spec = spec.as_deref().unwrap_or_default();
            Axis::parse(spec).with_context(|| flag.to_string())
        };
        let grid = Grid::new(preset, axis("--x", &self.x)?, axis("--y", &self.y)?)?;
        let shard = match &self.shard {
            Some(text) => Shard::parse(text).context("--shard")?,
            None => Shard::default(),
        };
        if let Some(threads) = self.threads {
            check_threads(threads).context("--threads")?;
        }
        Ok(Job {
            grid,
            options: self.options()?,
            shard,
            threads: self.threads,
            max_points: self.max_points,
            plot: !self.no_plot,
        })
    }
}

pub fn run(args: &MapArgs) -> Result<()> {
    match &args.command {
        Some(MapCommand::Merge(m)) => map::merge::merge(&m.dirs, &m.out, !m.no_plot),
        None => {
            let job = args.run.job()?;
            let out = args.run.out.as_ref().context("--out is required")?;
            check_ranges(&args.run.ranges, None)?;
            let gains = matches!(
                (&job.grid.x.quantity, &job.grid.y.quantity),
                (Key::Kp, Key::Kd)
            );
            if !args.run.ranges.is_empty() && !gains {
                anyhow::bail!(
                    "--range shades the gains free of cycles on a map with --x kp=… --y kd=…; this map's axes are {} and {}",
                    job.grid.x.quantity,
                    job.grid.y.quantity
                );
            }
            map::run(out, &job)?;
            if !args.run.ranges.is_empty() && job.shard.count == 1 {
                draw_robust(out, &job, &args.run.ranges)?;
            }
            Ok(())
        }
    }
}
