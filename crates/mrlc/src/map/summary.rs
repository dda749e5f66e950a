//! `summary.json` of a whole map (the library's record,
//! `mrlc_core::report::map`) and its printout: class counts and, when the
//! axes are the gains, the agreement with the exact boundary for both
//! choices of linear damping (model.md E2).

use crate::output::{out, outln};
pub use mrlc_core::report::map::{map_summary as summarise, MapSummary};

pub fn print(s: &MapSummary) -> anyhow::Result<()> {
    outln!("map {} × {}: {} points", s.x, s.y, s.points)?;
    for c in &s.classes {
        if c.points > 0 {
            outln!("  {:<13} {}", c.class, c.points)?;
        }
    }
    for h in &s.hurwitz {
        let wrong = h.stable_but_oscillating + h.unstable_but_converged;
        out!(
            "{} ({} damping): {wrong} of {} classified points on the wrong side ({:.2} %)",
            if h.sampled {
                "Exact boundary of the sampled loop"
            } else {
                "Hurwitz boundary"
            },
            h.damping,
            h.points_compared,
            100.0 * h.wrong_side_fraction
        )?;
        if wrong > 0 {
            let kp = |f: fn(f64, f64) -> f64, init: f64| {
                h.wrong_side.iter().map(|w| w.kp_a_per_rad).fold(init, f)
            };
            out!(
                ": {} oscillating above it, {} converged below it, all within {:.2} kd steps of it, kp {}..{}",
                h.stable_but_oscillating,
                h.unstable_but_converged,
                h.max_kd_steps_from_boundary,
                kp(f64::min, f64::INFINITY),
                kp(f64::max, f64::NEG_INFINITY)
            )?;
        }
        outln!()?;
        if h.points_without_verdict > 0 {
            outln!(
                "  {} undetermined or failed points left out: {} at kp = 0",
                h.points_without_verdict,
                h.without_verdict_at_zero_kp
            )?;
            for (side, region) in [
                ("stable", &h.without_verdict_stable_side),
                ("unstable", &h.without_verdict_unstable_side),
            ] {
                if let (Some([k0, k1]), Some([s0, s1])) =
                    (region.kp_range_a_per_rad, region.kd_steps_range)
                {
                    outln!(
                        "    {} on the {side} side: kp {k0}..{k1}, {s0:.2} to {s1:.2} kd steps from the boundary",
                        region.points
                    )?;
                }
            }
        }
    }
    if let Some(note) = &s.hurwitz_note {
        outln!("no Hurwitz comparison: {note}")?;
    }
    Ok(())
}
