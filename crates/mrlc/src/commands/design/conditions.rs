//! What the design is for — the load and the reference — and the tracking
//! check of its gains, as Markdown and as the terminal's lines.

use crate::number::{short, sig};
use crate::output::outln;
use anyhow::Result;
use mrlc_core::model::reference::Reference;
use mrlc_core::report::{DesignReport, DesignTracking};
use std::fmt::Write as _;

/// A reference in words, with its values and units.
pub fn describe_reference(reference: &Reference) -> String {
    match reference {
        Reference::Step(s) => format!(
            "step to {} rad at {} s",
            short(s.position_rad, 6),
            short(s.time_s, 6)
        ),
        Reference::Ramp(r) => format!(
            "ramp of {} rad/s from {} s to {} s, holding after",
            short(r.rate_rad_s, 6),
            short(r.start_s, 6),
            short(r.end_s, 6)
        ),
        Reference::Sine(s) => format!(
            "sine of {} rad at {} Hz about {} rad, phase {} rad",
            short(s.amplitude_rad, 6),
            short(s.frequency_hz, 6),
            short(s.offset_rad, 6),
            short(s.phase_rad, 6)
        ),
        Reference::Table(t) => format!(
            "table of {} knots ({} interpolation) to {} s",
            t.len(),
            t.interpolation().as_str(),
            short(t.end_s(), 6)
        ),
    }
}

/// The load's keys and values, `key = value` (empty: no load).
fn load_entries(d: &DesignReport) -> Vec<String> {
    let Ok(serde_json::Value::Object(map)) = serde_json::to_value(d.load) else {
        return Vec::new();
    };
    map.iter()
        .map(|(key, value)| format!("`load.{key}` = {value}"))
        .collect()
}

/// "## Designed for": the load (and what the linear analysis leaves out
/// of it) and the reference.
pub fn conditions_section(md: &mut String, d: &DesignReport) {
    let _ = writeln!(md, "## Designed for\n");
    let load = load_entries(d);
    if load.is_empty() {
        let _ = writeln!(md, "- Load: none (the link's viscous friction only).");
    } else {
        let _ = writeln!(md, "- Load: {}.", load.join(", "));
    }
    for note in &d.bound.left_out {
        let _ = writeln!(md, "- Left out of the linear analysis: {note}.");
    }
    match &d.tracking {
        Some(t) => {
            let _ = writeln!(
                md,
                "- Reference: {} (checked below by a tracking run).",
                describe_reference(&t.reference)
            );
        }
        None => {
            let _ = writeln!(
                md,
                "- Reference: the step of the margins and the map (no tracking check; `--reference` adds one)."
            );
        }
    }
    md.push('\n');
}

/// "## Tracking check": the run and its tracking report.
pub fn tracking_section(md: &mut String, t: &DesignTracking) {
    let r = &t.report;
    let _ = writeln!(md, "## Tracking check\n");
    let _ = writeln!(
        md,
        "The gains kp = {} A/rad, kd = {} A·s/rad simulated from rest for {} s on the {}, sampled at {} Hz; the error θ_ref − θ read from {} s for {} s (docs/references.md).\n",
        short(t.kp_a_per_rad, 6),
        short(t.kd_a_s_per_rad, 6),
        short(t.t_end_s, 6),
        describe_reference(&t.reference),
        short(t.sample_rate_hz, 6),
        short(r.settling_s, 6),
        short(r.window_s, 6)
    );
    let _ = writeln!(md, "**Verdict: {}.** {}.\n", r.class.as_str(), r.reason);
    md.push_str("| quantity | value |\n|---|---|\n");
    let mut rows = vec![
        ("RMS error", format!("{} rad", sig(r.rms_error_rad, 6))),
        ("peak error", format!("{} rad", sig(r.peak_error_rad, 6))),
        ("mean error", format!("{} rad", sig(r.mean_error_rad, 6))),
    ];
    if let Some(f) = r.cycle_frequency_hz {
        rows.push(("riding cycle's frequency", format!("{} Hz", short(f, 6))));
    }
    if let Some(a) = r.cycle_amplitude_rad {
        rows.push(("riding cycle's amplitude", format!("{} rad", short(a, 6))));
    }
    if let (Some(q), Some(p)) = (r.locked_periods, r.locked_harmonic) {
        rows.push(("locked", format!("{p}/{q} of the reference's frequency")));
    }
    if let Some(s) = &t.stuck {
        rows.push((
            "stuck by friction",
            format!(
                "{} time(s), {} s in all (longest {} s)",
                s.count,
                short(s.total_s, 6),
                short(s.longest_s, 6)
            ),
        ));
    }
    for (q, v) in rows {
        let _ = writeln!(md, "| {q} | {v} |");
    }
    md.push('\n');
}

/// The terminal's lines of the tracking check.
pub fn print_tracking(t: &DesignTracking) -> Result<()> {
    outln!(
        "  tracking check on the {}:",
        describe_reference(&t.reference)
    )?;
    crate::commands::simulate::print_tracking(&t.report)
}
