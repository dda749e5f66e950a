//! The driver's current between two events of a sampled loop (model.md
//! §11): the held command and the first-order lag toward it, in closed form.

/// The driver's current between two events of a sampled loop: the held
/// command and the first-order approach to it from `start_a` at `start_s`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Held {
    pub(super) command_a: f64,
    pub(super) start_a: f64,
    pub(super) start_s: f64,
    /// 2π·f_drv, 1/s; infinite without a driver lag.
    pub(super) rate_per_s: f64,
}

impl Held {
    #[inline]
    pub(super) fn current_at(&self, time_s: f64) -> f64 {
        if self.rate_per_s.is_infinite() {
            self.command_a
        } else if time_s == self.start_s {
            self.start_a
        } else {
            self.command_a
                + (self.start_a - self.command_a)
                    * (-(time_s - self.start_s) * self.rate_per_s).exp()
        }
    }
}
