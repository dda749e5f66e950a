//! `mrlc reproduce`: runs every claim of the paper (model.md §10) on a
//! preset and writes `DIR/report.md` with the figures and the CSV behind
//! each. Every number in the report comes from a run made in this
//! invocation.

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
use mrlc_core::boundary::{simulated_kd_min, BoundaryOptions, BoundaryStatus};
use mrlc_core::linear::{Damping, LinearModel};
use mrlc_core::simulate::Sample;
use mrlc_core::{
    classify, Classification, ClassifierOptions, Model, Preset, Scenario, Simulation,
    SimulationOptions,
};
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

/// What every claim needs: the model, its linearisations and the output folders.
pub struct Context {
    pub preset: Preset,
    pub model: Model,
    pub fluid: LinearModel,
    pub paper: LinearModel,
    pub out: PathBuf,
    /// How the preset is named on the command lines the report shows.
    pub preset_flag: String,
}

/// One simulated case, with samples for its figures.
pub struct Case {
    pub sim: Simulation,
    pub class: Classification,
    pub samples: Vec<Sample>,
}

impl Context {
    /// Simulates the preset at these gains from the paper's initial state.
    pub fn simulate(
        &self,
        kp: f64,
        kd: f64,
        end_s: f64,
        sample_rate_hz: Option<f64>,
    ) -> Result<Case> {
        self.simulate_from(
            kp,
            kd,
            Scenario::default().initial_state,
            end_s,
            sample_rate_hz,
        )
    }

    /// Simulates the preset at these gains from `initial_state`.
    pub fn simulate_from(
        &self,
        kp: f64,
        kd: f64,
        initial_state: mrlc_core::State,
        end_s: f64,
        sample_rate_hz: Option<f64>,
    ) -> Result<Case> {
        let model = self.preset.with_gains(kp, kd)?.model()?;
        let scenario = Scenario {
            initial_state,
            end_s,
            ..Scenario::default()
        };
        let options = {
            let mut o = SimulationOptions::default();
            o.sample_rate_hz = sample_rate_hz;
            o
        };
        let mut samples = Vec::new();
        let sim = mrlc_core::simulate(&model, &scenario, &options, |s| samples.push(*s))
            .with_context(|| format!("simulating kp = {kp}, kd = {kd}"))?;
        let class = classify(&sim, &ClassifierOptions::default());
        Ok(Case {
            sim,
            class,
            samples,
        })
    }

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

/// kd_min found by simulation (bisection with the full model and the
/// classifier, `mrlc bound`), searched in `bracket`.
pub struct SimulatedKdMin {
    /// The boundary, A·s/rad: 0 when even kd = 0 settles; `None` when the
    /// search did not decide.
    pub kd_min: Option<f64>,
    pub status: BoundaryStatus,
    pub simulations: usize,
    pub tolerance: f64,
}

impl Context {
    pub fn simulated_kd_min(
        &self,
        preset: &Preset,
        kp: f64,
        bracket: (f64, f64),
    ) -> Result<SimulatedKdMin> {
        let model = preset.with_gains(kp, 0.0)?.model()?;
        let mut options = BoundaryOptions::default();
        options.bracket = Some(bracket);
        let b = simulated_kd_min(&model, &options)?;
        Ok(SimulatedKdMin {
            kd_min: b.gain(),
            status: b.outcome.status(),
            simulations: b.simulations,
            tolerance: b.tolerance,
        })
    }
}

type Claim = fn(&Context) -> Result<ClaimReport>;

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
    let model = preset.model()?;
    let ctx = Context {
        fluid: LinearModel::new(&model, Damping::Fluid)?,
        paper: LinearModel::new(&model, Damping::Paper)?,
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
        preset,
        model,
        out: args.out.clone(),
    };
    std::fs::create_dir_all(&ctx.out)
        .with_context(|| format!("cannot create {}", ctx.out.display()))?;

    let claims: [(&str, Claim); 9] = [
        ("Fig. 6: torque against velocity", fig6::claim),
        ("Fig. 10: kp = 0.1, kd = 0", responses::fig10),
        ("Fig. 11: kp = 0.5, kd = 0", responses::fig11),
        ("Fig. 12: kd = 0.01 and 0.026", responses::fig12),
        ("Eqs. 24-27: predicted cycle", prediction::claim),
        ("Eqs. 28-29: gains that satisfy them", conditions::claim),
        ("Eq. 30 and Fig. 13: frequency against kp", frequency::claim),
        ("Conclusion: magnetic bandwidth", bandwidth::claim),
        ("Sec. IV: the 1 kHz sampled rig", rig::claim),
    ];
    let progress = Progress::new(claims.len());
    let mut reports = Vec::new();
    for (index, (name, claim)) in claims.iter().enumerate() {
        progress.start(index, name);
        reports.push(claim(&ctx).with_context(|| format!("checking {name}"))?);
        progress.advance();
    }
    progress.finish();

    let text = report::render(&preamble(&ctx), &reports, &appendix(&ctx, &preset_text));
    let path = ctx.out.join("report.md");
    std::fs::write(&path, text).with_context(|| format!("cannot write {}", path.display()))?;
    println!("{:<4}{:<46}verdict", "#", "claim");
    for (r, (name, _)) in reports.iter().zip(&claims) {
        println!("{:<4}{:<46}{}", r.number, name, r.verdict.as_str());
    }
    println!(
        "wrote {} ({:.1} s)",
        path.display(),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}

fn preamble(ctx: &Context) -> String {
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
        flag = ctx.preset_flag,
        version = env!("CARGO_PKG_VERSION"),
        name = ctx.preset.name,
        bf = ctx.fluid.b_lin_n_m_s,
        bp = ctx.paper.b_lin_n_m_s,
        kt = ctx.fluid.k_t_n_m_per_a,
        tt = ctx.fluid.tau_t_s,
        j = ctx.fluid.inertia_kg_m2,
    )
}

fn appendix(ctx: &Context, preset_text: &str) -> String {
    let mut md = format!(
        "\n## The preset `{}`\n\n| key | value | source |\n|---|---|---|\n",
        ctx.preset.name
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
