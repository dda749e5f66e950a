//! A (kp, kd) map held against the exact Routh–Hurwitz boundary of the
//! linear model (model.md §8): which classified points lie on the wrong
//! side of it, and how far from it they are.

use super::grid::Grid;
use super::run::{PointClass, PointResult};
use crate::classify::Class;
use crate::linear::{LinearLoop, LoopKind};
use serde::Serialize;

/// One point whose class contradicts the linear prediction.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WrongSide {
    /// Index of the point in the grid.
    pub index: usize,
    /// kp, A/rad.
    pub kp_a_per_rad: f64,
    /// kd, A·s/rad.
    pub kd_a_s_per_rad: f64,
    /// The class found, by its serialised name.
    pub class: &'static str,
    /// kd − kd_min(kp), A·s/rad: > 0 on the side Hurwitz calls stable.
    pub kd_minus_boundary_a_s_per_rad: f64,
    /// The same in kd grid steps (how many cells from the boundary).
    pub kd_steps_from_boundary: f64,
}

/// Where a set of points lies.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Region {
    /// Number of points.
    pub points: usize,
    /// Smallest and largest kp, A/rad.
    pub kp_range_a_per_rad: Option<[f64; 2]>,
    /// Smallest and largest (kd − kd_min(kp)) in kd grid steps.
    pub kd_steps_range: Option<[f64; 2]>,
}

fn is_zero(n: &usize) -> bool {
    *n == 0
}

fn widen(range: Option<[f64; 2]>, v: f64) -> Option<[f64; 2]> {
    let [lo, hi] = range.unwrap_or([v, v]);
    Some([lo.min(v), hi.max(v)])
}

impl Region {
    fn add(&mut self, kp: f64, steps: f64) {
        self.points += 1;
        self.kp_range_a_per_rad = widen(self.kp_range_a_per_rad, kp);
        self.kd_steps_range = widen(self.kd_steps_range, steps);
    }
}

/// How a map agrees with the Hurwitz boundary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BoundaryComparison {
    /// Which linear damping the boundary uses (`fluid` or `paper`).
    pub damping: &'static str,
    /// The boundary is the sampled loop's exact discrete one (model.md
    /// §11), not the continuous Routh–Hurwitz one.
    pub sampled: bool,
    /// Points with a verdict (converged, limit cycle or diverged).
    pub points_compared: usize,
    /// Undetermined or failed points, left out of the comparison.
    pub points_without_verdict: usize,
    /// `neutral` points (kp = 0: no equilibrium to compare), left out too.
    pub neutral: usize,
    /// Points whose loaded rest the linearisation refuses (a load beyond
    /// what the actuator holds at that kp, model.md §13), left out too
    /// (not serialised when 0).
    #[serde(skip_serializing_if = "is_zero")]
    pub points_without_rest: usize,
    /// Of those, the points at kp = 0, where nothing pulls the link back.
    pub without_verdict_at_zero_kp: usize,
    /// The other points without a verdict on the side Hurwitz calls stable.
    pub without_verdict_stable_side: Region,
    /// The other points without a verdict on the side Hurwitz calls unstable.
    pub without_verdict_unstable_side: Region,
    /// Hurwitz-stable points that did not converge.
    pub stable_but_oscillating: usize,
    /// Hurwitz-unstable points that converged.
    pub unstable_but_converged: usize,
    /// (stable_but_oscillating + unstable_but_converged) / points_compared.
    pub wrong_side_fraction: f64,
    /// Largest |kd − kd_min(kp)| of a wrong-side point, in kd grid steps.
    pub max_kd_steps_from_boundary: f64,
    /// Every wrong-side point, in grid order.
    pub wrong_side: Vec<WrongSide>,
}

/// Compares the classes of a full (kp, kd) map (`results` in grid order)
/// with the exact boundary of the loop as configured, `linear` (the
/// discrete one of a sampled loop, model.md §11, the continuous
/// Routh–Hurwitz one otherwise; its gains are ignored). `None` unless the
/// axes are the two gains and `results` covers the grid.
pub fn compare_with_exact(
    grid: &Grid,
    results: &[PointResult],
    linear: &LinearLoop,
) -> Option<BoundaryComparison> {
    if results.len() != grid.len() {
        return None;
    }
    grid.gains_at(0)?;
    let kd_step = match (&grid.x.quantity, &grid.y.quantity) {
        (crate::preset::Key::Kd, _) => grid.x.step(),
        _ => grid.y.step(),
    };
    let mut out = BoundaryComparison::empty(
        linear.plant().damping.as_str(),
        linear.kind() == LoopKind::Sampled,
    );
    for (index, result) in results.iter().enumerate() {
        let (kp, kd) = grid.gains_at(index)?;
        // Under a load each kp has its own rest (model.md §13).
        let Ok(at) = linear.with_gains(kp, kd) else {
            out.points_without_rest += 1;
            continue;
        };
        let kd_min = at.kd_range().map_or(f64::INFINITY, |r| r.kd_min);
        let distance = kd - kd_min;
        let steps = if kd_step > 0.0 {
            distance / kd_step
        } else {
            f64::INFINITY
        };
        let point = ComparedPoint {
            index,
            kp,
            kd,
            distance,
            steps,
            stable: at.stable(),
        };
        out.add(&point, result);
    }
    let wrong = out.stable_but_oscillating + out.unstable_but_converged;
    out.wrong_side_fraction = if out.points_compared > 0 {
        wrong as f64 / out.points_compared as f64
    } else {
        0.0
    };
    Some(out)
}

/// One grid point placed against the boundary.
struct ComparedPoint {
    index: usize,
    kp: f64,
    kd: f64,
    /// kd − kd_min(kp), A·s/rad.
    distance: f64,
    /// The distance in kd grid steps.
    steps: f64,
    /// The origin is stable there.
    stable: bool,
}

impl BoundaryComparison {
    fn empty(damping: &'static str, sampled: bool) -> Self {
        BoundaryComparison {
            damping,
            sampled,
            points_compared: 0,
            points_without_verdict: 0,
            neutral: 0,
            points_without_rest: 0,
            without_verdict_at_zero_kp: 0,
            without_verdict_stable_side: Region::default(),
            without_verdict_unstable_side: Region::default(),
            stable_but_oscillating: 0,
            unstable_but_converged: 0,
            wrong_side_fraction: 0.0,
            max_kd_steps_from_boundary: 0.0,
            wrong_side: Vec::new(),
        }
    }

    /// Counts one point: compared, left out (with where it lies), or on the
    /// wrong side (recorded).
    fn add(&mut self, p: &ComparedPoint, result: &PointResult) {
        let converged = match result.class {
            PointClass::Classified(Class::Converged | Class::QuantizationCycle) => true,
            PointClass::Classified(Class::LimitCycle | Class::Diverged) => false,
            PointClass::Classified(Class::Neutral) => {
                self.neutral += 1;
                return;
            }
            PointClass::Classified(Class::Undetermined) | PointClass::Failed => {
                self.points_without_verdict += 1;
                if p.kp == 0.0 {
                    self.without_verdict_at_zero_kp += 1;
                } else if p.stable {
                    self.without_verdict_stable_side.add(p.kp, p.steps);
                } else {
                    self.without_verdict_unstable_side.add(p.kp, p.steps);
                }
                return;
            }
        };
        self.points_compared += 1;
        if p.stable == converged {
            return;
        }
        if p.stable {
            self.stable_but_oscillating += 1;
        } else {
            self.unstable_but_converged += 1;
        }
        self.max_kd_steps_from_boundary = self.max_kd_steps_from_boundary.max(p.steps.abs());
        self.wrong_side.push(WrongSide {
            index: p.index,
            kp_a_per_rad: p.kp,
            kd_a_s_per_rad: p.kd,
            class: result.class.as_str(),
            kd_minus_boundary_a_s_per_rad: p.distance,
            kd_steps_from_boundary: p.steps,
        });
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linear::Damping;
    use crate::preset::Preset;
    use crate::sweep::Axis;

    fn result(class: Class) -> PointResult {
        PointResult {
            class: PointClass::Classified(class),
            amplitude_rad: None,
            frequency_hz: None,
            growth_per_period: None,
            decided_by: crate::decide::DecidedBy::Simulation,
            reason: String::new(),
        }
    }

    #[test]
    fn wrong_side_points_are_counted_and_located() {
        let grid = Grid::new(
            Preset::paper(),
            Axis::parse("kp=0.5:0.5:1").unwrap(),
            Axis::parse("kd=0:0.04:5").unwrap(),
        )
        .unwrap();
        let lin = LinearLoop::new(&grid.base.model().unwrap(), Damping::Fluid).unwrap();
        // kd_min(0.5) ≈ 0.0238 (COMMON.md): kd = 0, 0.01, 0.02 unstable,
        // 0.03, 0.04 stable. Put kd = 0.02 on the wrong side.
        let classes = [
            Class::LimitCycle,
            Class::LimitCycle,
            Class::Converged,
            Class::Converged,
            Class::Undetermined,
        ];
        let results: Vec<_> = classes.into_iter().map(result).collect();
        let c = compare_with_exact(&grid, &results, &lin).unwrap();
        assert_eq!((c.points_compared, c.points_without_verdict), (4, 1));
        let side = &c.without_verdict_stable_side;
        assert_eq!(
            (side.points, c.without_verdict_unstable_side.points),
            (1, 0)
        );
        let [lo, hi] = side.kd_steps_range.unwrap();
        assert!(lo == hi && lo > 1.0 && lo < 2.0, "{lo}");
        assert_eq!((c.unstable_but_converged, c.stable_but_oscillating), (1, 0));
        assert_eq!(c.wrong_side_fraction, 0.25);
        assert_eq!(c.wrong_side[0].index, 2);
        let steps = c.wrong_side[0].kd_steps_from_boundary;
        assert!(steps < 0.0 && steps > -0.5, "{steps}");
        assert!(compare_with_exact(&grid, &results[..3], &lin).is_none());
    }
}
