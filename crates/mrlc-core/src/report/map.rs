//! The map report: a whole map's class counts and its agreement with the
//! exact stability boundary, for both choices of linear damping (model.md
//! E2, §8; §11 for a sampled loop). The record of a map folder's
//! `summary.json`, for any front end that holds the results in memory.

use crate::linear::{Damping, LinearLoop};
use crate::sweep::{compare_with_exact, BoundaryComparison, Grid, PointClass, PointResult};
use serde::Serialize;

/// How many points have one class.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct ClassCount {
    /// The class's serialised name ([`PointClass::as_str`]).
    pub class: &'static str,
    /// Points of that class.
    pub points: usize,
}

/// `summary.json` of a whole map.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MapSummary {
    /// The first axis, `NAME=START:STOP:COUNT`.
    pub x: String,
    /// The second axis, the same way.
    pub y: String,
    /// Points in the map.
    pub points: usize,
    /// Points per class, in [`PointClass::all`]'s order.
    pub classes: Vec<ClassCount>,
    /// One comparison with the exact boundary per damping (fluid, then
    /// paper); empty unless the axes are kp and kd.
    pub hurwitz: Vec<BoundaryComparison>,
    /// Why there is no comparison, when there is none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub hurwitz_note: Option<String>,
}

/// Summarises the `results` of every point of `grid`, in grid order.
pub fn map_summary(grid: &Grid, results: &[PointResult]) -> MapSummary {
    let classes = PointClass::all()
        .map(|c| ClassCount {
            class: c.as_str(),
            points: results.iter().filter(|r| r.class == c).count(),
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
                    match LinearLoop::new(&model, damping) {
                        Ok(linear) => hurwitz.extend(compare_with_exact(grid, results, &linear)),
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::{evaluate, Axis, PointOptions};
    use crate::Preset;

    #[test]
    fn a_small_gain_map_is_counted_and_compared_with_both_dampings() {
        let grid = Grid::new(
            Preset::paper(),
            Axis::parse("kp=0.1:0.5:2").unwrap(),
            Axis::parse("kd=0:0.04:2").unwrap(),
        )
        .unwrap();
        let mut options = PointOptions::default();
        options.scenario.end_s = 60.0;
        let indices: Vec<usize> = (0..grid.len()).collect();
        let results = evaluate(&grid, &indices, &options, Some(1), |_, _| {}).unwrap();
        let summary = map_summary(&grid, &results);
        assert_eq!(summary.points, 4);
        let counted: usize = summary.classes.iter().map(|c| c.points).sum();
        assert_eq!(counted, 4, "{:?}", summary.classes);
        let dampings: Vec<&str> = summary.hurwitz.iter().map(|h| h.damping).collect();
        assert_eq!(dampings, ["fluid", "paper"]);
        assert!(summary.hurwitz_note.is_none());
    }
}
