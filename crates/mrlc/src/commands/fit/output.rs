//! What `mrlc fit` prints and writes: a table, JSON, and with `--out` the
//! calibrated preset, the JSON, the points and the figure.

use super::{FitArgs, Outcome};
use crate::output::outln;
use crate::plot::fit::fit_figure;
use anyhow::{Context, Result};
use mrlc_core::fit::{Fit, PlannedExperiment};
use mrlc_core::preset::annotated_values;
use mrlc_core::report::fit_curves::fitted_curves;
use mrlc_core::Preset;
use serde::Serialize;
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::Path;

/// The preset's name in the report: the config file, else the built-in's.
pub fn preset_name(args: &FitArgs) -> String {
    match &args.model.config {
        Some(path) => path.display().to_string(),
        None => args.model.preset.clone(),
    }
}

pub fn print_json(o: &Outcome) -> Result<()> {
    outln!("{}", serde_json::to_string_pretty(&o.report)?)
}

pub fn print_text(o: &Outcome) -> Result<()> {
    let r = &o.report;
    if let Some(fit) = &r.fit {
        print_fit(fit)?;
        outln!("fit time           {:.3} s", r.fit_time_s)?;
    }
    if let Some(plan) = &r.plan {
        print_plan(plan, r.fit.is_some())?;
        outln!("plan time          {:.3} s", r.plan_time_s)?;
    }
    Ok(())
}

fn print_fit(fit: &Fit) -> Result<()> {
    outln!("full-model fit: exact periodic orbits, weighted least squares in ln-values (Levenberg–Marquardt)")?;
    outln!(
        "converged          {} ({:?}, {} iterations); cost χ² = {:.4e} with {} degrees of freedom",
        if fit.converged { "yes" } else { "NO" },
        fit.termination,
        fit.iterations,
        fit.cost,
        fit.degrees_of_freedom
    )?;
    outln!(
        "uncertainty        {:?}, covariance scaled by {:.4}; 95 % interval ±{:.3}σ in ln-value",
        fit.uncertainty_source,
        fit.covariance_scale,
        fit.interval_quantile
    )?;
    outln!(
        "{:<28} {:>14} {:>12} {:>29} {:>12}  unit",
        "key",
        "value",
        "std",
        "95 % interval",
        "initial"
    )?;
    for p in &fit.parameters.0 {
        outln!(
            "{:<28} {:>14.6e} {:>12.4e} {:>14.6e}..{:<14.6e} {:>12.4e}  {}",
            p.key,
            p.value,
            p.std,
            p.ci95[0],
            p.ci95[1],
            p.initial,
            p.unit
        )?;
    }
    for (a, row) in fit.correlations.iter().enumerate() {
        for (b, r) in row.iter().enumerate().skip(a + 1) {
            let (ka, kb) = (&fit.parameters.0[a].key, &fit.parameters.0[b].key);
            outln!("correlation        {ka} · {kb}: {r:+.4}")?;
        }
    }
    let sv: Vec<String> = fit
        .singular_values
        .iter()
        .map(|s| format!("{s:.4e}"))
        .collect();
    outln!(
        "singular values    {} (weighted Jacobian in ln-values)",
        sv.join(", ")
    )?;
    outln!("    kp         kd   f meas Hz     ± Hz    f fit Hz  resid/σ   A meas rad  A fit rad  stable  point")?;
    for p in &fit.points {
        outln!(
            "{:>6.4} {:>10.4} {:>11.6} {:>8.1e} {:>11.6} {:>8.2} {:>12} {:>10.5} {:>7}  {}",
            p.kp_a_per_rad,
            p.kd_a_s_per_rad,
            p.frequency_hz,
            p.frequency_std_hz,
            p.fitted_frequency_hz,
            p.frequency_residual_std,
            p.amplitude_rad.map_or("-".into(), |a| format!("{a:.5}")),
            p.fitted_amplitude_rad,
            if p.stable { "yes" } else { "no" },
            p.label
        )?;
    }
    for w in &fit.warnings {
        outln!("warning: {w}")?;
    }
    Ok(())
}

fn print_plan(plan: &[PlannedExperiment], with_data: bool) -> Result<()> {
    let Some(first) = plan.iter().find(|p| !p.keys.is_empty()) else {
        outln!("plan: the model has no cycle at any candidate")?;
        return Ok(());
    };
    outln!(
        "plan: relative σ of each key after one more cycle ({} the data; in brackets: that key alone free)",
        if with_data { "with" } else { "without" }
    )?;
    let mut header = format!("{:>6} {:>8} {:>10}", "kp", "kd", "f Hz");
    for k in &first.keys {
        let _ = write!(header, " {:>30}", k.key);
    }
    outln!("{header}")?;
    let rel = |v: Option<f64>| v.map_or("undetermined".into(), |s| format!("{s:.2e}"));
    for p in plan {
        let c = &p.candidate;
        let mut line = format!("{:>6} {:>8}", c.kp_a_per_rad, c.kd_a_s_per_rad);
        match p.frequency_hz {
            None => {
                let _ = write!(line, " no cycle: {}", p.no_cycle.as_deref().unwrap_or(""));
            }
            Some(f) => {
                let _ = write!(line, " {f:>10.5}");
                for k in &p.keys {
                    let cell = format!("{} [{}]", rel(k.rel_std), rel(k.alone_rel_std));
                    let _ = write!(line, " {cell:>30}");
                }
            }
        }
        outln!("{line}")?;
    }
    if let Some(best) = best(plan) {
        outln!(
            "best next cycle    kp = {}, kd = {} (smallest largest relative σ, {:.2e})",
            best.candidate.kp_a_per_rad,
            best.candidate.kd_a_s_per_rad,
            best.worst_rel_std.unwrap_or(f64::NAN)
        )?;
    }
    Ok(())
}

fn best(plan: &[PlannedExperiment]) -> Option<&PlannedExperiment> {
    plan.iter()
        .filter_map(|p| Some((p, p.worst_rel_std?)))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .map(|(p, _)| p)
}

/// `calibrated.toml`: the fitted preset, each line with its source: the
/// original note, `--set`, or the fit.
fn calibrated_toml(args: &FitArgs, o: &Outcome, fit: &Fit) -> Result<String> {
    let original = Preset::from_toml_str(&o.base_text)?;
    let notes = annotated_values(&o.base_text);
    // Each preset's values by key, written out once (not once a line).
    let values = |p: &Preset| -> HashMap<String, String> {
        annotated_values(&p.to_toml_string())
            .into_iter()
            .map(|a| (a.key, a.value))
            .collect()
    };
    let (fitted, base, first) = (values(&fit.preset), values(&o.base), values(&original));
    let leaf = |values: &HashMap<String, String>, key: &str| values.get(key).cloned();
    let mut out = header(args, fit);
    let mut section = String::new();
    for line in fit.preset.to_toml_string().lines() {
        let trimmed = line.trim();
        if let Some(name) = trimmed.strip_prefix('[').and_then(|l| l.strip_suffix(']')) {
            section = name.to_string();
        }
        let Some((name, _)) = trimmed
            .split_once('=')
            .filter(|_| !trimmed.starts_with('['))
        else {
            out.push_str(line);
            out.push('\n');
            continue;
        };
        let key = format!("{section}.{}", name.trim());
        let (now, before) = (leaf(&fitted, &key), leaf(&base, &key));
        let note = if now != before {
            format!(
                "fitted by mrlc fit (was {})",
                before.unwrap_or_else(|| "absent".into())
            )
        } else if before != leaf(&first, &key) {
            "--set".to_string()
        } else {
            notes
                .iter()
                .find(|a| a.key == key)
                .map_or(String::new(), |a| a.note.clone())
        };
        match note.is_empty() {
            true => out.push_str(&format!("{line}\n")),
            false => out.push_str(&format!("{line}  # {note}\n")),
        }
    }
    Preset::from_toml_str(&out).context("the calibrated preset does not read back")?;
    Ok(out)
}

fn header(args: &FitArgs, fit: &Fit) -> String {
    let mut h = format!(
        "# Calibrated by `mrlc fit` from preset {}{}: exact periodic orbits fitted to {} measured cycles\n",
        preset_name(args),
        args.model.settings_text().iter().map(|s| format!(" --set {s}")).collect::<String>(),
        fit.points.len()
    );
    let _ = writeln!(
        h,
        "# converged: {} ({:?}); cost χ² = {:.4e}, {} degrees of freedom",
        fit.converged, fit.termination, fit.cost, fit.degrees_of_freedom
    );
    for p in &fit.parameters.0 {
        let _ = writeln!(
            h,
            "# fitted {} = {:.8e} ± {:.3e} {} (95 %: {:.6e}..{:.6e})",
            p.key, p.value, p.std, p.unit, p.ci95[0], p.ci95[1]
        );
    }
    for (i, p) in fit.points.iter().enumerate() {
        let _ = writeln!(
            h,
            "# data {}: {} (kp = {}, kd = {}): {:.7} ± {:.1e} Hz{}",
            i + 1,
            p.label,
            p.kp_a_per_rad,
            p.kd_a_s_per_rad,
            p.frequency_hz,
            p.frequency_std_hz,
            p.amplitude_rad
                .map_or(String::new(), |a| format!(", amplitude {a:.6} rad"))
        );
    }
    h.push('\n');
    h
}

/// Everything `--out` writes, computed first so that nothing is written
/// half-way, then written.
pub fn write_out(dir: &Path, args: &FitArgs, o: &Outcome) -> Result<()> {
    let json = serde_json::to_string_pretty(&o.report)?;
    let fitted = match &o.report.fit {
        Some(fit) => Some((
            calibrated_toml(args, o, fit)?,
            fit_figure(&fit.points, &fitted_curves(fit)),
            fit,
        )),
        None => None,
    };
    std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let write = |name: &str, text: &str| {
        let path = dir.join(name);
        std::fs::write(&path, text).with_context(|| format!("cannot write {}", path.display()))
    };
    write("fit.json", &json)?;
    if let Some((toml, figure, fit)) = fitted {
        write("calibrated.toml", &toml)?;
        crate::table::write_csv(&dir.join("points.csv"), &fit.points, &[])?;
        crate::plot::save(&figure, dir, "fit", (1000, 1000))?;
    }
    if let Some(plan) = &o.report.plan {
        crate::table::write_csv(&dir.join("plan.csv"), &plan_rows(plan), &[])?;
    }
    Ok(())
}

/// One row per candidate and key.
#[derive(Serialize)]
struct PlanRow<'a> {
    kp_a_per_rad: f64,
    kd_a_s_per_rad: f64,
    frequency_hz: Option<f64>,
    key: &'a str,
    value: f64,
    rel_std: Option<f64>,
    alone_rel_std: Option<f64>,
    current_rel_std: Option<f64>,
}

fn plan_rows(plan: &[PlannedExperiment]) -> Vec<PlanRow<'_>> {
    plan.iter()
        .flat_map(|p| {
            p.keys.iter().map(move |k| PlanRow {
                kp_a_per_rad: p.candidate.kp_a_per_rad,
                kd_a_s_per_rad: p.candidate.kd_a_s_per_rad,
                frequency_hz: p.frequency_hz,
                key: &k.key,
                value: k.value,
                rel_std: k.rel_std,
                alone_rel_std: k.alone_rel_std,
                current_rel_std: k.current_rel_std,
            })
        })
        .collect()
}
