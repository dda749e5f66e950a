//! `mrlc reproduce`: every claim of the paper (model.md §10) on a preset,
//! written as `DIR/report.md` with the figures and the CSV behind each.
//! The core's `report::reproduce` computes and judges each claim; this
//! module renders the record: one file a claim (its Markdown and figures),
//! `report` the sections. Every number in the report comes from a run made
//! in this invocation.

mod bandwidth;
mod conditions;
mod fig6;
mod frequency;
mod frequency_fit;
mod prediction;
mod report;
mod responses;
mod rig;

use crate::args::ModelArgs;
use crate::plot::{self, Figure};
use anyhow::{Context as _, Result};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use mrlc_core::report::reproduce::{reproduce, ReproductionReport, CLAIMS};
use report::ClaimReport;
use serde::Serialize;
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Debug, Args)]
pub struct ReproduceArgs {
    /// Output folder for report.md, figures/ and data/.
    #[arg(long, default_value = "mrlc-out", value_name = "DIR")]
    pub out: PathBuf,
    #[command(flatten)]
    pub model: ModelArgs,
}

/// Where the report goes, and how its command lines name the preset.
pub struct Output {
    pub out: PathBuf,
    /// How the preset is named on the command lines the report shows.
    pub preset_flag: String,
}

impl Output {
    /// Saves a figure under figures/ (PNG and SVG); returns the PNG's path
    /// relative to the report.
    pub fn figure(&self, figure: &impl Figure, stem: &str, size: (u32, u32)) -> Result<String> {
        plot::save(figure, &self.out.join("figures"), stem, size)?;
        Ok(format!("figures/{stem}.png"))
    }

    /// Writes rows to data/NAME.csv; returns the path relative to the report.
    pub fn csv<T: Serialize>(&self, name: &str, rows: &[T]) -> Result<String> {
        let dir = self.out.join("data");
        std::fs::create_dir_all(&dir)
            .with_context(|| format!("cannot create {}", dir.display()))?;
        crate::table::write_csv(&dir.join(format!("{name}.csv")), rows, &[])?;
        Ok(format!("data/{name}.csv"))
    }
}

/// Progress on a terminal as a bar; otherwise one plain line per step.
struct Progress {
    bar: Option<ProgressBar>,
    total: usize,
}

impl Progress {
    fn new(total: usize) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let bar = ProgressBar::new(total as u64);
            bar.set_style(
                ProgressStyle::with_template(
                    "{spinner} [{elapsed_precise}] {bar:30} {pos}/{len} {msg}",
                )
                .expect("a valid template"),
            );
            bar
        });
        Progress { bar, total }
    }

    fn start(&self, index: usize, name: &str) {
        match &self.bar {
            Some(bar) => bar.set_message(name.to_string()),
            None => eprintln!("[{}/{}] {name}", index + 1, self.total),
        }
    }

    fn advance(&self) {
        if let Some(bar) = &self.bar {
            bar.inc(1);
        }
    }

    fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

pub fn run(args: &ReproduceArgs) -> Result<()> {
    let started = Instant::now();
    let (preset, preset_text) = args.model.load_with_text()?;
    let out = Output {
        preset_flag: {
            let source = match &args.model.config {
                Some(path) => format!("--config {}", path.display()),
                None => format!("--preset {}", args.model.preset),
            };
            args.model
                .settings_text()
                .iter()
                .fold(source, |flag, s| format!("{flag} --set {s}"))
        },
        out: args.out.clone(),
    };
    std::fs::create_dir_all(&out.out)
        .with_context(|| format!("cannot create {}", out.out.display()))?;

    let progress = Progress::new(CLAIMS.len());
    let report = reproduce(args.model.provenance(&preset), &preset, |index| {
        if index > 0 {
            progress.advance();
        }
        progress.start(index, CLAIMS[index]);
    })?;
    progress.advance();
    progress.finish();

    let reports = render_claims(&out, &report)?;
    let text = report::render(
        &preamble(&out, &report),
        &reports,
        &appendix(&report, &preset_text),
    );
    let path = out.out.join("report.md");
    std::fs::write(&path, text).with_context(|| format!("cannot write {}", path.display()))?;
    println!("{:<4}{:<46}verdict", "#", "claim");
    for (r, name) in reports.iter().zip(&CLAIMS) {
        println!("{:<4}{:<46}{}", r.number, name, r.verdict.as_str());
    }
    println!(
        "wrote {} ({:.1} s)",
        path.display(),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}

/// Each claim's section: its figures and data written, its findings in Markdown.
fn render_claims(out: &Output, r: &ReproductionReport) -> Result<Vec<ClaimReport>> {
    Ok(vec![
        fig6::render(out, &r.fig6)?,
        responses::fig10(out, &r.fig10)?,
        responses::fig11(out, &r.fig11)?,
        responses::fig12(out, &r.fig12)?,
        prediction::render(out, &r.prediction)?,
        conditions::render(out, &r.conditions)?,
        frequency::render(out, &r.frequency)?,
        bandwidth::render(out, &r.bandwidth)?,
        rig::render(out, &r.rig)?,
    ])
}

fn preamble(out: &Output, r: &ReproductionReport) -> String {
    let lin = &r.linearisation;
    format!(
        "# Reproduction: \"Study of Limit Cycle in Antagonistically Coupled Magneto-Rheological Actuators\"\n\n\
         Written by `mrlc reproduce {flag}` (mrlc {version}). Each section states a claim of the paper, the \
         command that checks it on its own, what this model gives, and a verdict: *holds*, *holds with a \
         different value*, or *does not hold*. All numbers below were computed by this invocation.\n\n\
         The model is the paper's (eqs. 1–9) with the corrections of the errata E1–E7 (the project's \
         `docs/model.md`, summarised at the end); the preset `{name}` and the provenance of each of its values \
         are listed at the end. Simulations use Dormand–Prince 5(4) at rtol 1e-8 from θ = 0.5 rad, at rest, \
         no field, as the paper's figures; runs are classified from their oscillation peaks \
         (`docs/simulation.md`).\n\n\
         Linearisation used by the analysis (E2): with the fluid's own damping b_lin = b + 2℘2 = {bf:.5} N·m·s; \
         the paper's b_lin = b = {bp:.5} N·m·s. k_T = {kt:.4} N·m/A, τ_T = {tt:.4} s, J = {j:.4} kg·m².\n",
        flag = out.preset_flag,
        version = env!("CARGO_PKG_VERSION"),
        name = r.provenance.preset,
        bf = lin.fluid_b_lin_n_m_s,
        bp = lin.paper_b_lin_n_m_s,
        kt = lin.k_t_n_m_per_a,
        tt = lin.tau_t_s,
        j = lin.inertia_kg_m2,
    )
}

fn appendix(r: &ReproductionReport, preset_text: &str) -> String {
    let mut md = format!(
        "\n## The preset `{}`\n\n| key | value | source |\n|---|---|---|\n",
        r.provenance.preset
    );
    for v in mrlc_core::preset::annotated_values(preset_text) {
        md.push_str(&format!(
            "| `{}` | {} | {} |\n",
            v.key,
            report::cell(&v.value),
            report::cell(&v.note)
        ));
    }
    md.push_str(ERRATA);
    md
}

/// model.md's errata, in one line each (the report must stand alone).
const ERRATA: &str = "\n## Errata applied (from the project's docs/model.md)\n\n\
- **E1** Eq. 19 prints k_l = 1/J; dimensionally and from eq. 8, k_l = 1/b.\n\
- **E2** The paper neglects fluid viscosity; about zero velocity the clutches add 2℘2 of damping, ≈ 40× Table I's b. \
Analyses offer b_lin = b (paper) and b_lin = b + 2℘2 (fluid) and say which they use.\n\
- **E3** Eq. 15 as printed (no sin ωt factor) is not the describing-function integral; the standard one is used.\n\
- **E4** Eqs. 16–17 are the describing function of a continuous dead zone; for ψ as printed in eq. 14 the sign inside \
is −; both are offered.\n\
- **E5** ψ is a damping torque: the link sees B(A) = b_lin − N(A) ≥ b_lin, i.e. β = B/b_lin ≥ 1.\n\
- **E6** The quartic of eq. 25 has a root β = kp·τ_l/kd that does not satisfy p(jω) = 0; it is reported as the paper's only.\n\
- **E7** The paper's kd_min = 0.025 at kp = 0.5 does not follow from its eq. 29 with Table I.\n";
