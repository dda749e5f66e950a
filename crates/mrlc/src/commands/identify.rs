//! `mrlc identify`: τ_T and k_T/J from measured (kp, kd, frequency) points
//! with the corrected limit-cycle relations (model.md §7), beside eq. 30.

use crate::args::parse_numbers;
use anyhow::{bail, Context, Result};
use clap::Args;
use mrlc_core::measure::identify::{Estimate, FitMethod, UncertaintySource};
use mrlc_core::measure::{identify, paper_fig13, Identification, IdentifyOptions, MeasuredPoint};
use serde::Deserialize;
use std::path::{Path, PathBuf};

#[derive(Debug, Args)]
pub struct IdentifyArgs {
    /// Use the paper's two Fig. 13 points (kp = 1: 1.9048 Hz, kp = 2: 2.4876 Hz, kd = 0).
    #[arg(long, conflicts_with_all = ["points", "point"])]
    pub paper: bool,
    /// CSV of points: kp_a_per_rad, kd_a_s_per_rad, frequency_hz[, frequency_std_hz].
    #[arg(long, value_name = "FILE")]
    pub points: Option<PathBuf>,
    /// One point, repeatable: KP,KD,FREQ_HZ or KP,KD,FREQ_HZ,STD_HZ.
    #[arg(
        long,
        value_name = "KP,KD,FREQ_HZ[,STD_HZ]",
        allow_hyphen_values = true
    )]
    pub point: Vec<String>,
    /// Relative standard deviation assumed for a frequency without one (two points only).
    #[arg(long, default_value_t = IdentifyOptions::default().assumed_frequency_rel_std)]
    pub frequency_rel_std: f64,
    /// Print the result as JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, Deserialize)]
struct PointRow {
    kp_a_per_rad: f64,
    kd_a_s_per_rad: f64,
    frequency_hz: f64,
    #[serde(default)]
    frequency_std_hz: Option<f64>,
}

fn read_points(path: &Path) -> Result<Vec<MeasuredPoint>> {
    let mut reader = csv::ReaderBuilder::new()
        .trim(csv::Trim::All)
        .from_path(path)
        .with_context(|| format!("cannot read the points file {}", path.display()))?;
    let mut points = Vec::new();
    for row in reader.deserialize::<PointRow>() {
        let row = row.with_context(|| {
            format!(
                "{}: each row needs kp_a_per_rad, kd_a_s_per_rad, frequency_hz and optionally frequency_std_hz",
                path.display()
            )
        })?;
        points.push(MeasuredPoint {
            kp_a_per_rad: row.kp_a_per_rad,
            kd_a_s_per_rad: row.kd_a_s_per_rad,
            frequency_hz: row.frequency_hz,
            frequency_std_hz: row.frequency_std_hz,
        });
    }
    Ok(points)
}

fn parse_point(text: &str) -> Result<MeasuredPoint> {
    let v = parse_numbers("--point", text)?;
    if v.len() != 3 && v.len() != 4 {
        bail!("--point takes KP,KD,FREQ_HZ or KP,KD,FREQ_HZ,STD_HZ, got `{text}`");
    }
    Ok(MeasuredPoint {
        kp_a_per_rad: v[0],
        kd_a_s_per_rad: v[1],
        frequency_hz: v[2],
        frequency_std_hz: v.get(3).copied(),
    })
}

pub fn run(args: &IdentifyArgs) -> Result<()> {
    let options = {
        let mut o = IdentifyOptions::default();
        o.assumed_frequency_rel_std = args.frequency_rel_std;
        o
    };
    if args.paper {
        let cmp = paper_fig13(&options).context("identification on the paper's points failed")?;
        if args.json {
            println!("{}", serde_json::to_string_pretty(&cmp)?);
            return Ok(());
        }
        println!("the paper's Fig. 13 points (kd = 0), no uncertainty stated in the paper");
        print_identification(&cmp.identification);
        println!();
        println!(
            "Table I            λ = {} 1/s, τ_T = {:.5} s; identified τ_T is {:.3} × Table I's",
            cmp.table1_lambda_per_s, cmp.table1_tau_t_s, cmp.tau_t_ratio_to_table1
        );
        println!(
            "f(kp = 2)          measured 2.4876 Hz; Table I's τ_T with kp = 1 fitted predicts {:.4} Hz; √kp law {:.4} Hz",
            cmp.table1_predicted_second_frequency_hz, cmp.sqrt_law_second_frequency_hz
        );
        return Ok(());
    }
    let mut points = match &args.points {
        Some(path) => read_points(path)?,
        None => Vec::new(),
    };
    for text in &args.point {
        points.push(parse_point(text)?);
    }
    if points.is_empty() {
        bail!("no points: give --paper, --points FILE or --point KP,KD,FREQ_HZ (at least twice)");
    }
    let id = identify(&points, &options).context("the identification failed")?;
    if args.json {
        warn_poor_fit(&id);
        println!("{}", serde_json::to_string_pretty(&id)?);
    } else {
        print_identification(&id);
    }
    Ok(())
}

fn estimate(e: &Estimate) -> String {
    format!(
        "{:.5} ± {:.5} {}  (95 %: {:.5} .. {:.5})",
        e.value, e.std, e.unit, e.low, e.high
    )
}

/// χ²/dof above which the fit is called poor: for a few degrees of freedom a
/// value of 3 has a chance of well under 5 % when the model and the stated
/// uncertainties are right.
const POOR_FIT_CHI_SQUARE_PER_DOF: f64 = 3.0;

/// Warns on stderr when χ²/dof ≫ 1: the relation does not fit the points
/// within their uncertainties (the uncertainties are scaled up to cover it).
fn warn_poor_fit(id: &Identification) {
    if id.degrees_of_freedom == 0 || id.uncertainty_source == UncertaintySource::Residuals {
        return;
    }
    let per_dof = id.chi_square / id.degrees_of_freedom as f64;
    if per_dof > POOR_FIT_CHI_SQUARE_PER_DOF {
        eprintln!(
            "warning: χ²/dof = {per_dof:.2} ≫ 1 ({} degrees of freedom): the corrected relation does not fit these frequencies within their uncertainties; check the points (kp, kd, units) or the uncertainties before trusting τ_T",
            id.degrees_of_freedom
        );
    }
}

fn print_identification(id: &Identification) {
    let method = match id.method {
        FitMethod::ExactSolve => "exact solve of two points",
        FitMethod::LeastSquares => "least squares on the frequencies",
    };
    let source = match id.uncertainty_source {
        UncertaintySource::Given if id.covariance_scale > 1.0 => format!(
            "the points' own, scaled by χ²/dof = {:.4} because the residuals exceed them",
            id.covariance_scale
        ),
        UncertaintySource::Given => "the points' own".to_string(),
        UncertaintySource::Assumed => {
            let rel = id.points[0].frequency_std_hz / id.points[0].frequency_hz;
            format!("assumed {:.2} % per frequency", 100.0 * rel)
        }
        UncertaintySource::Residuals => "from the residuals".to_string(),
    };
    println!("corrected relations (model.md §7): a·(kp + kd·τ_T·ω²) = ω²·(1 + ω²τ_T²), a = k_T/J");
    println!("method             {method}; frequency uncertainty {source}");
    println!("τ_T                {}", estimate(&id.tau_t_s));
    println!("λ = 1/τ_T          {}", estimate(&id.lambda_per_s));
    println!("k_T/J              {}", estimate(&id.k_t_over_j));
    println!(
        "correlation        {:.4}; χ² = {:.4} with {} degrees of freedom",
        id.correlation, id.chi_square, id.degrees_of_freedom
    );
    warn_poor_fit(id);
    println!("    kp         kd    f meas Hz   f fit Hz   resid Hz     B/J 1/s  f eq.30 Hz");
    for p in &id.points {
        println!(
            "{:>6.4} {:>10.4} {:>11.5} {:>10.5} {:>10.2e} {:>11.4} {:>11.5}",
            p.kp_a_per_rad,
            p.kd_a_s_per_rad,
            p.frequency_hz,
            p.predicted_frequency_hz,
            p.residual_hz,
            p.damping_over_inertia_per_s,
            p.eq30_frequency_hz
        );
    }
    if let Some(sens) = &id.sensitivity {
        for (i, s) in sens.iter().enumerate() {
            println!(
                "sensitivity f{}     ∂τ_T/∂f = {:.4} s/Hz; 1 % on f{} moves τ_T by {:.2} %",
                i + 1,
                s.dtau_t_dfrequency_s_per_hz,
                i + 1,
                s.tau_t_elasticity
            );
        }
    }
    for alt in &id.alternatives {
        println!(
            "also fits          τ_T = {:.5} s, k_T/J = {:.5} 1/(A·s²) (χ² = {:.4}): another branch of the relation",
            alt.tau_t_s, alt.k_t_over_j, alt.chi_square
        );
    }
    let e = &id.eq30;
    println!(
        "eq. 30 (f ∝ √kp)   k_T/J = {:.5} 1/(A·s²), RMS residual {:.2e} Hz; τ_T does not appear{}",
        e.k_t_over_j,
        e.residual_rms_hz,
        e.frequency_exponent.map_or(String::new(), |n| format!(
            "; measured f ∝ kp^{n:.4} (eq. 30: 0.5)"
        ))
    );
}
