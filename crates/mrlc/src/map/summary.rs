//! `summary.json` of a whole map: class counts and, when the axes are the
//! gains, the agreement with the exact Hurwitz boundary for both choices of
//! linear damping (model.md E2).

use crate::output::{out, outln};
use mrlc_core::analysis::sampled::SampledLinearLoop;
use mrlc_core::analysis::{Damping, LinearModel};
use mrlc_core::sweep::{compare_with_exact, BoundaryComparison, Grid, PointClass, PointResult};
use serde::Serialize;

#[derive(Debug, Serialize)]
pub struct ClassCount {
    pub class: &'static str,
    pub points: usize,
}

#[derive(Debug, Serialize)]
pub struct MapSummary {
    pub x: String,
    pub y: String,
    pub points: usize,
    pub classes: Vec<ClassCount>,
    /// One comparison per damping; empty unless the axes are kp and kd.
    pub hurwitz: Vec<BoundaryComparison>,
    /// Why there is no comparison, when there is none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hurwitz_note: Option<String>,
}

pub fn summarise(grid: &Grid, results: &[PointResult]) -> MapSummary {
    let classes = PointClass::ALL
        .iter()
        .map(|c| ClassCount {
            class: c.as_str(),
            points: results.iter().filter(|r| r.class == *c).count(),
        })
        .collect();
    let mut hurwitz = Vec::new();
    let mut note = None;
    if grid.gains_at(0).is_none() {
        note = Some("the axes are not the gains kp and kd".to_string());
    } else {
        match grid.base.model() {
            Ok(model) => {
                for damping in [Damping::Fluid, Damping::Paper] {
                    match LinearModel::new(&model, damping) {
                        Ok(lin) => {
                            let sampled = SampledLinearLoop::from_model(&model, damping)
                                .ok()
                                .flatten();
                            hurwitz.extend(compare_with_exact(
                                grid,
                                results,
                                &lin,
                                sampled.as_ref(),
                            ));
                        }
                        Err(e) => note = Some(e.to_string()),
                    }
                }
            }
            Err(e) => note = Some(e.to_string()),
        }
    }
    MapSummary {
        x: grid.x.spec(),
        y: grid.y.spec(),
        points: results.len(),
        classes,
        hurwitz,
        hurwitz_note: note,
    }
}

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
