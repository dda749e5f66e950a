//! A loaded loop at other gains (model.md §13): a law with a finite static
//! gain holds the load with a steady error, so its rest, and the torque
//! slope and load stiffness there, move with its gains. The loop at other
//! gains is linearised afresh about its own rest, and a PD's kp_max is
//! scanned over the rests of each kp (the closed form of §8 holds one rest
//! fixed).

use super::general::kp_scan;
use super::LinearLoop;
use crate::linear::conditions::hurwitz_kp_max;
use crate::linear::plant::{Damping, LinearModel, LinearModelError};
use crate::model::controller::Controller;
use crate::model::load::Load;
use crate::model::{Model, Plant};

impl LinearLoop {
    /// The loop of the loaded `model` closed by `controller`, about the
    /// rest that controller holds (the plant and its discretisation kept
    /// when that rest is this loop's).
    pub(super) fn relinearised(
        &self,
        model: &Model,
        controller: Controller,
    ) -> Result<Self, LinearModelError> {
        let moved = Model::new(*model.plant(), controller, *model.clock());
        let plant = LinearModel::new(&moved, self.plant.damping)?;
        let mut linear = if plant == self.plant {
            self.keeping_plant(controller)
        } else {
            Self::of_controller(&plant, moved.clock(), controller)
        };
        linear.loaded = Some(moved);
        Ok(linear)
    }

    /// kp_max at the model's kd with `damping` (stable for kp below it; see
    /// [`LinearLoop::kp_max`]): for a PD whose rest moves with kp, scanned
    /// over the rests of each kp, so the model's own kp need not have one
    /// (kp = 0 holds no load); otherwise the loop's at the model's gains.
    pub fn kp_max_of(model: &Model, damping: Damping) -> Result<Option<f64>, LinearModelError> {
        if model.controller().is_pd() && Self::pd_rest_moves_with_kp(model) {
            return Ok(Self::kp_max_over_rests(model, damping));
        }
        Ok(LinearLoop::new(model, damping)?.kp_max())
    }

    /// Whether a PD's rest moves with kp: the load takes a torque at θ = 0,
    /// which the PD holds with the steady error i/kp.
    pub(super) fn pd_rest_moves_with_kp(model: &Model) -> bool {
        model.plant().load.torque_n_m(0.0, 0.0) != 0.0
    }

    /// The upper edge of the first stable kp interval at the model's kd,
    /// each kp linearised about its own rest (a kp whose rest is refused
    /// counts as unstable), scanned about the unloaded loop's kp_max.
    pub(super) fn kp_max_over_rests(model: &Model, damping: Damping) -> Option<f64> {
        let kd = model.kd_a_s_per_rad();
        let stable = |kp: f64| {
            model
                .with_gains(kp, kd)
                .ok()
                .and_then(|m| LinearLoop::new(&m, damping).ok())
                .is_some_and(|l| l.stable())
        };
        let unloaded = Model::new(
            Plant {
                load: Load::default(),
                ..*model.plant()
            },
            *model.controller(),
            *model.clock(),
        );
        let reference =
            LinearModel::new(&unloaded, damping).map_or(f64::NAN, |l| hurwitz_kp_max(&l, kd));
        kp_scan(&stable, reference)
    }
}
