//! `mrlc simulate`: one run of the closed loop, its trajectory and verdict.

use crate::args::{parse_list, parse_state, GainArgs, ModelArgs};
use crate::output::outln;
use anyhow::{bail, Context, Result};
use clap::Args;
use mrlc_core::decide::Run;
use mrlc_core::model::excitation::{CurrentPulse, Excitation};
use mrlc_core::model::reference::{Reference, ReferenceStep};
use mrlc_core::numerics::ode::IntegrationError;
use mrlc_core::report::trajectory::TrajectoryColumns;
use mrlc_core::report::{simulation_summary, SimulationSummary};
use mrlc_core::request::forms::state_text;
use mrlc_core::request::reference::ReferenceText;
use mrlc_core::request::simulate::default_sample_rate_hz;
use mrlc_core::request::SimulateRequest;
use mrlc_core::simulate::{Sample, SimulationError, Termination};
use mrlc_core::tracking::{TrackingReport, TrackingSamples};
use mrlc_core::{Model, Scenario, Simulation, SimulationOptions};
use std::fs::File;
use std::io::BufWriter;
use std::path::PathBuf;

#[derive(Debug, Clone, Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    #[command(flatten)]
    pub gains: GainArgs,
    /// End time, s.
    #[arg(
        long,
        default_value_t = SimulateRequest::default().t_end_s,
        value_name = "S",
        allow_negative_numbers = true
    )]
    pub t_end: f64,
    /// Initial state θ,θ̇,H1,H2 in rad, rad/s, A/m, A/m.
    #[arg(
        long,
        default_value_t = state_text(&SimulateRequest::default().initial_state),
        value_name = "RAD,RAD_S,A_M,A_M",
        allow_hyphen_values = true
    )]
    pub x0: String,
    /// Rate of the samples in trajectory.csv, Hz (default: at least 100 Hz
    /// and at least 50 samples per period of the loop's oscillation, from
    /// its linear natural frequency; with --log, a whole fraction of
    /// --log-rate).
    #[arg(long = "sample-rate", value_name = "HZ", allow_negative_numbers = true)]
    pub sample_rate_given: Option<f64>,
    /// The sample rate used, Hz (resolved from --sample-rate or the default).
    #[arg(skip)]
    pub sample_rate: f64,
    /// Relative tolerance of the integrator.
    #[arg(long, default_value_t = SimulateRequest::default().rtol, allow_negative_numbers = true)]
    pub rtol: f64,
    /// Absolute tolerance of θ (rad) and θ̇ (rad/s); fields get the same in equivalent amperes.
    #[arg(long, default_value_t = SimulateRequest::default().atol, allow_negative_numbers = true)]
    pub atol: f64,
    /// Current limit of the driver, A (default: none).
    #[arg(long, value_name = "A", allow_negative_numbers = true)]
    pub current_limit: Option<f64>,
    /// Reference step: at time T s, θ_ref becomes θ rad.
    #[arg(long, value_name = "T_S,RAD", allow_hyphen_values = true)]
    pub step: Option<String>,
    /// A reference to track instead: ramp:RATE_RAD_S,T0_S,T1_S (holding after T1),
    /// sine:OFFSET_RAD,AMPLITUDE_RAD,FREQUENCY_HZ[,PHASE_RAD], or
    /// table:FILE.csv[,linear|cubic] (columns time_s, position_rad). Prints
    /// the tracking report (docs/references.md).
    #[arg(
        long,
        value_name = "KIND:VALUES",
        allow_hyphen_values = true,
        conflicts_with = "step"
    )]
    pub reference: Option<String>,
    /// The tracking report reads the error from this time on, s (default:
    /// the run's second half).
    #[arg(long, value_name = "S", allow_negative_numbers = true)]
    pub settling: Option<f64>,
    /// Current pulse added to the controller output: START_S,END_S,AMPS (the paper: 2,4,0.1).
    #[arg(long, value_name = "START_S,END_S,A", allow_hyphen_values = true)]
    pub pulse: Option<String>,
    /// Folder for trajectory.csv and summary.json (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// Also write a rig-like encoder log (time_s,position_rad; a sampled loop adds current_a,commanded_current_a) to FILE.
    #[arg(long, value_name = "FILE")]
    pub log: Option<PathBuf>,
    /// Rate of the log's samples, Hz (the paper's rig: 1000); a multiple of --sample-rate when --out is also given.
    #[arg(long, default_value_t = 1000.0, value_name = "HZ")]
    pub log_rate: f64,
    /// Encoder counts per revolution for the log (default: no quantisation).
    #[arg(long, value_name = "N")]
    pub encoder_counts: Option<u32>,
    /// Standard deviation of Gaussian noise on the logged angle, rad (before quantisation).
    #[arg(long, default_value_t = 0.0, value_name = "RAD")]
    pub noise_rad: f64,
    /// Seed of the log's noise.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Accepted-step limit of the integration (the library's default: 10 000 000).
    #[arg(long, value_name = "N", default_value_t = SimulateRequest::default().max_steps)]
    pub max_steps: u64,
    /// Refuse to start when trajectory.csv and the log together would pass this size, bytes.
    #[arg(long, value_name = "BYTES", default_value_t = MAX_OUTPUT_BYTES)]
    pub max_output_bytes: u64,
}

/// Default of `--max-output-bytes`: 1 GB, hours of trajectory at the
/// default rate and far more than any figure or measurement needs.
pub const MAX_OUTPUT_BYTES: u64 = 1_000_000_000;

/// Bytes of one `trajectory.csv` row, an upper estimate: eight numbers in
/// shortest round-trip form (rows of the paper preset's runs: 145–155 bytes
/// on average, 164 at most), plus the commanded current's column.
const TRAJECTORY_ROW_BYTES: f64 = 190.0;

impl SimulateArgs {
    /// The request the flags make (the sample rate as given).
    pub fn request(&self) -> Result<SimulateRequest> {
        let mut request = SimulateRequest::default();
        request.kp_a_per_rad = self.gains.kp;
        request.kd_a_s_per_rad = self.gains.kd;
        request.t_end_s = self.t_end;
        request.initial_state = parse_state("--x0", &self.x0)?;
        request.sample_rate_hz = self.sample_rate_given;
        request.rtol = self.rtol;
        request.atol = self.atol;
        request.current_limit_a = self.current_limit;
        request.max_steps = self.max_steps;
        request.settling_s = self.settling;
        if let Some(text) = &self.step {
            let v = parse_list("--step", text, 2)?;
            request.reference = Some(Reference::Step(ReferenceStep {
                time_s: v[0],
                position_rad: v[1],
            }));
        }
        if let Some(text) = &self.reference {
            let parsed: ReferenceText = text.parse().context("--reference")?;
            let read = |path: &str| std::fs::read_to_string(path).map_err(|e| e.to_string());
            request.reference = Some(parsed.read(read).context("--reference")?);
        }
        if let Some(text) = &self.pulse {
            let v = parse_list("--pulse", text, 3)?;
            request.current_pulse = Some(CurrentPulse {
                start_s: v[0],
                end_s: v[1],
                current_a: v[2],
            });
        }
        Ok(request)
    }

    /// Integrator options of `request` (validated), sampling at --sample-rate.
    pub fn options(&self, request: &SimulateRequest) -> Result<SimulationOptions> {
        let options = request.options(Some(self.sample_rate));
        options.validate()?;
        Ok(options)
    }
}

/// The default sample rate: the library's ([`default_sample_rate_hz`]);
/// with a log beside the trajectory, the largest whole fraction of the
/// log's rate that is at least that.
fn default_rate_hz(args: &SimulateArgs, model: &Model) -> f64 {
    let wanted = default_sample_rate_hz(model);
    if args.log.is_some() && args.log_rate > 0.0 && args.log_rate.is_finite() {
        let every = (args.log_rate / wanted).floor().max(1.0);
        return args.log_rate / every;
    }
    wanted
}

pub fn run(args: &SimulateArgs) -> Result<()> {
    // Built once: a table reference's file is read here.
    let request = args.request()?;
    let preset = request.preset(&args.model.load()?)?;
    let model = preset.model()?;
    let mut resolved = args.clone();
    resolved.sample_rate = match args.sample_rate_given {
        Some(rate) => rate,
        None => default_rate_hz(args, &model),
    };
    let args = &resolved;
    let scenario = request.scenario();
    scenario.validate_for(&model)?;
    let tracking_options = request.tracking_options()?;
    let mut options = args.options(&request)?;
    check_output_size(args)?;
    let (sim, tracked) = simulate_to_files(args, &model, &scenario, &mut options)?;
    if let (Some(dir), false) = (&args.out, sim.stuck.is_empty()) {
        write_stuck(dir, &sim.stuck)?;
    }
    let run = Run {
        model: &model,
        scenario: &scenario,
        options: &options,
        simulation: &sim,
    };
    let mut summary = simulation_summary(args.model.provenance(&preset), &run);
    if sim.termination == Termination::Completed {
        summary.tracking = tracked
            .report(&scenario.excitation, &tracking_options)
            .transpose()
            .context("the tracking report")?;
    }
    report(args, &summary, &scenario.excitation)
}

/// Refuses, before any file is written, outputs larger than
/// `--max-output-bytes`, naming the flags that shrink them.
fn check_output_size(args: &SimulateArgs) -> Result<()> {
    let rows = |rate_hz: f64| (args.t_end.max(0.0) * rate_hz).floor() + 1.0;
    let mut parts = Vec::new();
    if args.out.is_some() {
        let n = rows(args.sample_rate);
        parts.push(("trajectory.csv", n, n * TRAJECTORY_ROW_BYTES));
    }
    if args.log.is_some() && args.log_rate > 0.0 && args.log_rate.is_finite() {
        let n = rows(args.log_rate);
        let row_bytes = crate::log::row_bytes(args.t_end, args.log_rate);
        parts.push(("the log", n, n * row_bytes));
    }
    let total: f64 = parts.iter().map(|p| p.2).sum();
    if total > args.max_output_bytes as f64 {
        let what: Vec<String> = parts
            .iter()
            .map(|(file, rows, bytes)| format!("{file}: {rows:.3e} rows, {bytes:.2e} bytes"))
            .collect();
        let mut shrink = vec![format!("shorten --t-end ({} s)", args.t_end)];
        if args.out.is_some() {
            shrink.push(format!("lower --sample-rate ({} Hz)", args.sample_rate));
        }
        if args.log.is_some() {
            shrink.push(format!("lower --log-rate ({} Hz)", args.log_rate));
        }
        bail!(
            "the outputs would take about {total:.2e} bytes ({}), more than \
             --max-output-bytes = {}; {}, or raise --max-output-bytes",
            what.join("; "),
            args.max_output_bytes,
            shrink.join(", ")
        );
    }
    Ok(())
}

/// The writer of `trajectory.csv`: the [`Sample`] fields as columns (a
/// tracking run's `reference_rad` and `tracking_error_rad` among them), a
/// controller's states named by what they are (`integral_rad_s`, …).
fn trajectory_writer<W: std::io::Write>(
    out: W,
    model: &Model,
    tracks: bool,
) -> Result<csv::Writer<W>> {
    let mut w = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(out);
    w.write_record(TrajectoryColumns::names(model.controller(), tracks))?;
    Ok(w)
}

/// Runs the simulation, writing `trajectory.csv` (with --out) and the rig
/// log (with --log) as the samples come, and keeping what a tracking
/// report reads (a tracking run is sampled with or without --out).
fn simulate_to_files(
    args: &SimulateArgs,
    model: &Model,
    scenario: &Scenario,
    options: &mut SimulationOptions,
) -> Result<(Simulation, TrackingSamples)> {
    let tracks = scenario.excitation.tracked().is_some();
    let mut writer = None;
    if let Some(dir) = &args.out {
        std::fs::create_dir_all(dir)
            .with_context(|| format!("cannot create the output folder {}", dir.display()))?;
        let path = dir.join("trajectory.csv");
        let file =
            File::create(&path).with_context(|| format!("cannot write {}", path.display()))?;
        writer = Some(trajectory_writer(BufWriter::new(file), model, tracks)?);
    } else if !tracks {
        options.sample_rate_hz = None;
    }
    let mut tracked = TrackingSamples::default();
    let (mut rig_log, every) =
        crate::log::open_for(args, options, model.clock().sample_period_s().is_some())?;
    let mut index = 0u64;
    let mut write_error = None;
    let progress = crate::progress::LongRun::start("simulating");
    let span = (scenario.end_s - scenario.start_s).max(f64::MIN_POSITIVE);
    let sim = mrlc_core::simulate(model, scenario, options, |sample: &Sample| {
        progress.set_fraction((sample.time_s - scenario.start_s) / span);
        if let Some(log) = rig_log.as_mut() {
            log.record(sample);
        }
        tracked.push(sample);
        index += 1;
        if (index - 1) % every != 0 {
            return;
        }
        if let (Some(w), None) = (writer.as_mut(), &write_error) {
            if let Err(e) = w.serialize(sample) {
                write_error = Some(e);
            }
        }
    })
    .map_err(|e| {
        let hint = match &e {
            SimulationError::Integration(IntegrationError::TooManySteps { .. }) => {
                " (raise --max-steps or loosen --rtol/--atol)"
            }
            _ => "",
        };
        anyhow::Error::new(e).context(format!("the simulation failed{hint}"))
    })?;
    drop(progress);
    if let Some(log) = rig_log {
        log.finish()?;
    }
    if let Some(e) = write_error {
        return Err(e).context("cannot write trajectory.csv");
    }
    if let Some(mut w) = writer {
        w.flush().context("cannot write trajectory.csv")?;
    }
    Ok((sim, tracked))
}

/// `scenario.json`: the run's excitation (reference, current pulse) and
/// sample rate, which `mrlc plot` draws the reference from. A step is
/// `reference_step`, as before the other references existed; a ramp, sine
/// or table is `reference`, in its structured form.
#[derive(Debug, serde::Serialize, serde::Deserialize)]
pub struct ScenarioFile {
    /// The current pulse, if any.
    pub current_pulse: Option<CurrentPulse>,
    /// The reference step, if any.
    pub reference_step: Option<ReferenceStep>,
    /// A reference other than a step, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference: Option<Reference>,
    /// The trajectory's sample rate, Hz.
    pub sample_rate_hz: f64,
}

impl ScenarioFile {
    /// The excitation it records.
    pub fn excitation(&self) -> Excitation {
        Excitation {
            reference: self
                .reference
                .clone()
                .or(self.reference_step.map(Reference::Step)),
            current_pulse: self.current_pulse,
        }
    }
}

/// Writes `scenario.json`.
fn write_scenario(args: &SimulateArgs, e: &Excitation, dir: &std::path::Path) -> Result<()> {
    let (reference_step, reference) = match e.reference.clone() {
        Some(Reference::Step(step)) => (Some(step), None),
        other => (None, other),
    };
    let file = ScenarioFile {
        current_pulse: e.current_pulse,
        reference_step,
        reference,
        sample_rate_hz: args.sample_rate,
    };
    let path = dir.join("scenario.json");
    std::fs::write(&path, serde_json::to_string_pretty(&file)? + "\n")
        .with_context(|| format!("cannot write {}", path.display()))
}

/// Writes `stuck.csv`: every stick of the link by friction, in time order.
fn write_stuck(dir: &std::path::Path, stuck: &[mrlc_core::simulate::StuckInterval]) -> Result<()> {
    let path = dir.join("stuck.csv");
    let mut w = csv::Writer::from_path(&path)
        .with_context(|| format!("cannot write {}", path.display()))?;
    for interval in stuck {
        w.serialize(interval)
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    w.flush()
        .with_context(|| format!("cannot write {}", path.display()))
}

/// Writes `summary.json` (with --out) and prints the summary.
fn report(args: &SimulateArgs, summary: &SimulationSummary, excitation: &Excitation) -> Result<()> {
    let json = serde_json::to_string_pretty(summary)?;
    if let Some(dir) = &args.out {
        let path = dir.join("summary.json");
        std::fs::write(&path, format!("{json}\n"))
            .with_context(|| format!("cannot write {}", path.display()))?;
        write_scenario(args, excitation, dir)?;
    }
    if args.json {
        outln!("{json}")?;
    } else {
        print_summary(summary)?;
        if let Some(dir) = &args.out {
            outln!(
                "wrote {0}/trajectory.csv and {0}/summary.json",
                dir.display()
            )?;
        }
    }
    Ok(())
}

fn print_summary(s: &SimulationSummary) -> Result<()> {
    let c = &s.decided.classification;
    let opt = |v: Option<f64>, unit: &str| v.map_or("-".to_string(), |v| format!("{v:.6} {unit}"));
    outln!(
        "preset {}  kp = {} A/rad  kd = {} A·s/rad  t_end = {} s",
        s.provenance.preset,
        s.kp_a_per_rad,
        s.kd_a_s_per_rad,
        s.end_s
    )?;
    outln!(
        "class              {} (decided by {})",
        c.class,
        s.decided.decided_by.as_str()
    )?;
    outln!("reason             {}", c.reason)?;
    outln!("amplitude          {}", opt(c.amplitude_rad, "rad"))?;
    if let Some(counts) = c.amplitude_counts {
        outln!("amplitude          {counts:.2} encoder counts")?;
    }
    outln!("period             {}", opt(c.period_s, "s"))?;
    outln!("frequency          {}", opt(c.frequency_hz, "Hz"))?;
    outln!(
        "growth per period  {}",
        c.growth_per_period
            .map_or("-".into(), |g| format!("{g:.6}"))
    )?;
    if let Some(stuck) = &s.stuck {
        let last = &stuck.last;
        outln!(
            "stuck              {} time(s), {:.6} s in all (longest {:.6} s); last at θ = {:.6} rad from t = {:.6} s {}",
            stuck.count,
            stuck.total_s,
            stuck.longest_s,
            last.position_rad,
            last.start_s,
            match (last.until_end, last.holds) {
                (true, true) => "to the end, for good".to_string(),
                (true, false) => "to the end (it would slip later)".to_string(),
                _ => format!("to t = {:.6} s", last.end_s),
            }
        )?;
    }
    outln!(
        "integrator         {} steps, {} rejected, {} right-hand-side evaluations{}",
        s.stats.steps,
        s.stats.rejected_steps,
        s.stats.rhs_evaluations,
        if s.stats.exact_steps > 0 {
            format!(" ({} of the steps exact)", s.stats.exact_steps)
        } else {
            String::new()
        }
    )?;
    if let Some(t) = &s.tracking {
        print_tracking(t)?;
    }
    Ok(())
}

/// The tracking report's lines (docs/references.md).
pub(crate) fn print_tracking(t: &TrackingReport) -> Result<()> {
    outln!(
        "tracking           {} ({} reference, read from {} s for {} s)",
        t.class.as_str(),
        t.reference,
        t.settling_s,
        t.window_s
    )?;
    outln!("tracking reason    {}", t.reason)?;
    outln!(
        "tracking error     rms {:.6e} rad, peak {:.6e} rad, mean {:.6e} rad",
        t.rms_error_rad,
        t.peak_error_rad,
        t.mean_error_rad
    )?;
    if let (Some(f), Some(a), Some(line)) = (
        t.cycle_frequency_hz,
        t.cycle_amplitude_rad,
        t.cycle_line_amplitude_rad,
    ) {
        outln!("cycle              {f:.6} Hz, amplitude {a:.6} rad (its line {line:.6} rad)")?;
    }
    if let (Some(q), Some(p)) = (t.locked_periods, t.locked_harmonic) {
        outln!("locked             {p}/{q} of the reference's frequency")?;
    }
    Ok(())
}
