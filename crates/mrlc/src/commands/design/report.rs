//! The design report as Markdown, and the summary printed on the terminal.

use super::conditions::{conditions_section, tracking_section};
use super::figures::FigureRef;
use crate::number::sig;
use crate::output::outln;
use anyhow::Result;
use mrlc_core::boundary::solve::Side;
use mrlc_core::report::DesignReport;
use std::fmt::Write as _;

pub fn render(d: &DesignReport, figures: &[FigureRef]) -> String {
    let mut md = String::new();
    let provenance = &d.bound.provenance;
    let settings = if provenance.settings.is_empty() {
        "none".to_string()
    } else {
        provenance
            .settings
            .iter()
            .map(|s| format!("`{s}`"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let _ = writeln!(md, "# Design report: {}\n", provenance.preset);
    let _ = writeln!(md, "Preset `{}`, settings {settings}. Written by `mrlc design` (docs/design.md explains every section).\n", provenance.preset);
    // Stated when set, so a report without a load or reference is as before.
    if !d.load.is_empty() || d.tracking.is_some() {
        conditions_section(&mut md, d);
    }
    load_section(&mut md, d);
    margins_section(&mut md, d);
    solved_section(&mut md, d);
    robust_section(&mut md, d);
    cycle_section(&mut md, d);
    if let Some(t) = &d.tracking {
        tracking_section(&mut md, t);
    }
    let _ = writeln!(md, "## Figures\n");
    for f in figures {
        let _ = writeln!(md, "![{}]({})\n\n{}\n", f.file, f.file, f.caption);
    }
    assumptions_section(&mut md, d);
    md
}

/// The load the design is made under, if any (model.md §13).
fn load_section(md: &mut String, d: &DesignReport) {
    let Some(l) = &d.loaded_rest else {
        return;
    };
    let _ = writeln!(md, "## The loaded rest\n");
    let mut parts = Vec::new();
    if let (Some(m), Some(o)) = (l.gravity_moment_n_m, l.gravity_offset_rad) {
        parts.push(format!(
            "gravity m·g·l_c = {} N·m at θ_0 = {} rad",
            sig(m, 6),
            sig(o, 6)
        ));
    }
    if let Some(w) = l.wall_position_rad {
        parts.push(format!("a wall at θ_w = {} rad", sig(w, 6)));
    }
    if let Some(f) = l.friction_coulomb_n_m {
        parts.push(format!(
            "Coulomb friction F_c = {} N·m (left out of the linear analysis and the prediction)",
            sig(f, 6)
        ));
    }
    let r = &l.rest;
    let _ = writeln!(md, "The design is made under {}. The loop rests at θ_eq = {} rad with i_eq = {} A (load torque {} N·m, stiffness {} N·m/rad): every exact bound below is the loop's linearised about that rest, and the cycle's prediction is the biased (dual-input) harmonic balance. No Nyquist figures: {}.\n",
        parts.join(", "), sig(r.position_rad, 6), sig(r.current_a, 6), sig(r.load_torque_n_m, 6),
        sig(r.load_stiffness_n_m_per_rad, 6), l.nyquist_note);
}

fn opt(v: Option<f64>, unit: &str) -> String {
    v.map_or("none".into(), |v| format!("{} {unit}", sig(v, 5)))
}

fn margins_section(md: &mut String, d: &DesignReport) {
    let Some(op) = &d.bound.operating_point else {
        return;
    };
    let m = &op.margins;
    let _ = writeln!(
        md,
        "## Operating point: kp = {} A/rad, kd = {} A·s/rad\n",
        sig(m.kp_a_per_rad, 6),
        sig(m.kd_a_s_per_rad, 6)
    );
    let _ = writeln!(
        md,
        "**Verdict: {}.** The {} loop linearised with {} damping ({}).\n",
        if op.cycle_free {
            "cycle-free side of every exact boundary"
        } else {
            "on the cycle side: expect a limit cycle"
        },
        m.loop_kind,
        m.damping.as_str(),
        m.damping_meaning
    );
    md.push_str("| quantity | value |\n|---|---|\n");
    let rows = [
        (
            "kd_min at this kp (exact)",
            op.kd_min_a_s_per_rad.map_or("does not apply".into(), |v| {
                format!("{} A·s/rad", sig(v, 6))
            }),
        ),
        (
            "kp_max at this kd (exact)",
            op.kp_max_a_per_rad
                .map_or("does not apply".into(), |v| format!("{} A/rad", sig(v, 6))),
        ),
        (
            "gain margin (factor on kp and kd together)",
            match (m.gain_margin_factor, m.gain_margin_db) {
                (Some(k), Some(db)) => format!("{} ({} dB)", sig(k, 5), sig(db, 4)),
                _ => "infinite".into(),
            },
        ),
        ("phase margin", opt(m.phase_margin_deg, "deg")),
        ("gain crossover", opt(m.gain_crossover_hz, "Hz")),
        ("delay margin", opt(m.delay_margin_s, "s")),
        ("closed-loop bandwidth (−3 dB)", opt(m.bandwidth_hz, "Hz")),
        (
            "dominant poles",
            format!(
                "{} ± {}j 1/s",
                sig(m.dominant_pole.real_per_s, 4),
                sig(m.dominant_pole.imag_rad_s, 4)
            ),
        ),
        (
            "dominant damping ratio ζ",
            sig(m.dominant_pole.damping_ratio, 4),
        ),
    ];
    for (q, v) in rows {
        let _ = writeln!(md, "| {q} | {v} |");
    }
    md.push_str("\n| boundary | method | value | side | margin |\n|---|---|---|---|---|\n");
    for s in &op.sides {
        let value = match (s.kd_a_s_per_rad, s.kp_a_per_rad, s.ki_a_per_rad_s) {
            (Some(v), _, _) => format!("{} A·s/rad", sig(v, 6)),
            (_, Some(v), _) => format!("{} A/rad", sig(v, 6)),
            (_, _, Some(v)) => format!("{} A/(rad·s)", sig(v, 6)),
            _ => "-".into(),
        };
        let margin = s
            .relative_margin
            .map_or("no bound".into(), |m| format!("{:+.1} %", 100.0 * m));
        let _ = writeln!(
            md,
            "| {} | {} | {value} | {} | {margin} |",
            s.boundary, s.method, s.side
        );
    }
    md.push_str("\nThe paper's eq. 29 and the paper-damping rows are shown for comparison; the verdict rests on the exact boundaries with the loop's own damping.\n\n");
}

fn solved_section(md: &mut String, d: &DesignReport) {
    if let Some(note) = &d.solve_note {
        let _ = writeln!(md, "## How fast must the magnetic circuit be?\n\n{note}.\n");
    }
    let Some(s) = &d.bound.solved else { return };
    let side = match s.safe_side {
        Side::Below => "at most",
        Side::Above => "at least",
    };
    let _ = writeln!(md, "## How fast must the magnetic circuit be?\n");
    let _ = writeln!(md, "At these gains the loop is free of cycles for τ_T {side} **{} s** (k_T held; exact). This actuator has τ_T = {} s ({}).\n",
        sig(s.boundary_value, 5), sig(s.current_value, 5),
        if s.current_is_safe { "inside" } else { "outside" });
    if let Some(c) = &s.confirmation {
        let _ = writeln!(
            md,
            "Simulated at τ_T = {} s: {}; at {} s: {}. {} — {}.\n",
            sig(c.safe_probe.value, 5),
            c.safe_probe.class,
            sig(c.cycle_probe.value, 5),
            c.cycle_probe.class,
            if c.confirmed {
                "Confirmed"
            } else {
                "Not confirmed"
            },
            c.note
        );
    }
}

fn robust_section(md: &mut String, d: &DesignReport) {
    let Some(r) = &d.bound.robust else { return };
    let _ = writeln!(md, "## Robust bounds over the uncertain values\n");
    for range in &r.ranges {
        let _ = writeln!(
            md,
            "- `{}` in [{}, {}] {}",
            range.key,
            sig(range.low, 6),
            sig(range.high, 6),
            range.unit
        );
    }
    md.push_str("\n| quantity | nominal | worst | where | how found |\n|---|---|---|---|---|\n");
    for w in &r.worst {
        let at: Vec<String> =
            w.at.iter()
                .map(|kv| format!("{} = {}", kv.key, sig(kv.value, 5)))
                .collect();
        let how = if w.corners_exact {
            "corner (monotone: corners exact)"
        } else {
            "grid + compass search (not monotone)"
        };
        let _ = writeln!(
            md,
            "| {} | {} | {} | {} | {how} |",
            w.quantity,
            sig(w.nominal, 5),
            sig(w.worst, 5),
            at.join(", ")
        );
    }
    let _ = writeln!(
        md,
        "\nThe operating point is {} over the box.\n",
        if r.stable_over_box {
            "stable (linearised) everywhere"
        } else {
            "**unstable somewhere**"
        }
    );
}

fn cycle_section(md: &mut String, d: &DesignReport) {
    let o = &d.outside;
    let _ = writeln!(md, "## The cycle beyond the boundary\n");
    let _ = writeln!(
        md,
        "Gains kp = {} A/rad, kd = {} A·s/rad ({}).\n",
        sig(o.kp_a_per_rad, 6),
        sig(o.kd_a_s_per_rad, 6),
        o.why
    );
    match (&o.orbit, &o.orbit_error) {
        (Some(orbit), _) => {
            let _ = writeln!(md, "Exact orbit (shooting): period {} s ({} Hz), amplitude {} rad, velocity up to {} rad/s, {} (largest non-trivial Floquet multiplier {}).\n",
                sig(orbit.period_s, 6), sig(orbit.frequency_hz, 6), sig(orbit.amplitude_rad, 6),
                sig(orbit.velocity_max_rad_s, 5), if orbit.stable { "stable" } else { "unstable" },
                sig(orbit.max_nontrivial_multiplier_modulus, 4));
        }
        (None, Some(e)) => {
            let _ = writeln!(md, "No periodic orbit was found: {e}.\n");
        }
        _ => {}
    }
    let p = &o.prediction;
    let _ = writeln!(
        md,
        "Harmonic balance ({}, clutch law along the cycle): {}.\n",
        if p.bias.is_some() {
            "biased, about the loaded rest"
        } else {
            "corrected"
        },
        p.reason
    );
}

fn assumptions_section(md: &mut String, d: &DesignReport) {
    let _ = writeln!(md, "## Assumptions and validity\n");
    md.push_str("- Margins, kd_min, kp_max and the solved τ_T are exact for the loop **linearised about rest** (model.md §8, §11); cycles that coexist with a stable rest beyond the exact boundary (a fold of the cycle branch) are caught only by simulation — see the confirmation above and the simulated map.\n");
    md.push_str("- The linear model needs identical magnetic circuits and takes the yield law's slope at zero field; a saturating law changes the cycle, not the boundary.\n");
    if d.sampled {
        md.push_str("- Sampled loop: the exact boundaries are the discrete closed loop's; quantisation and the current limit are not in any linear analysis.\n");
    }
    let flags: Vec<&str> = d
        .outside
        .prediction
        .validity
        .iter()
        .map(|v| v.as_str())
        .collect();
    let _ = writeln!(
        md,
        "- Validity flags of the cycle's prediction: {}.",
        if flags.is_empty() {
            "none".to_string()
        } else {
            flags.join(", ")
        }
    );
}

pub fn print_summary(d: &DesignReport) -> Result<()> {
    if !d.load.is_empty() {
        outln!("designed for the load {}", serde_json::to_string(&d.load)?)?;
    }
    if let Some(op) = &d.bound.operating_point {
        let m = &op.margins;
        outln!(
            "operating point kp = {} A/rad, kd = {} A·s/rad: {}",
            sig(m.kp_a_per_rad, 6),
            sig(m.kd_a_s_per_rad, 6),
            if op.cycle_free {
                "cycle-free (exact, linearised)"
            } else {
                "on the cycle side"
            }
        )?;
        outln!(
            "  gain margin {}, phase margin {}, delay margin {}, ζ = {}",
            opt(m.gain_margin_db, "dB"),
            opt(m.phase_margin_deg, "deg"),
            opt(m.delay_margin_s, "s"),
            sig(m.dominant_pole.damping_ratio, 4)
        )?;
    }
    if let Some(s) = &d.bound.solved {
        outln!(
            "  slowest cycle-free τ_T {} s (now {} s)",
            sig(s.boundary_value, 5),
            sig(s.current_value, 5)
        )?;
    }
    if let Some(t) = &d.tracking {
        super::conditions::print_tracking(t)?;
    }
    Ok(())
}
