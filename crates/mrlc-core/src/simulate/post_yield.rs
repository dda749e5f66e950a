//! The sampled loop's segments in which the loop is linear, propagated
//! exactly by a matrix exponential.
//!
//! With the linear yield law τ_y = ν·|H|, a clutch whose whole disk is
//! post-yield gives G·(℘1·τ_y·sgn(θ̇_r) + ℘2·θ̇_r) (eq. 5): affine in its
//! field and the link's velocity. The slips θ̇_r = ±θ̇_m − G·θ̇ sum to
//! −2G·θ̇, so while both clutches stay post-yield, slips and fields keep
//! their signs and the current keeps its sign, a segment between two events
//! obeys a linear, time-invariant system in
//!
//! ```text
//! z = (θ, θ̇, H1/s, H2/s, i − i_cmd, i_cmd)      (s = c1/λ1, A/m per A)
//! θ̈ = [G·℘1·ν·(σ1·H1 + σ2·H2) − (2G²℘2 + b)·θ̇] / J,  σj = sgn(θ̇_r,j·Hj)
//! Ḣj = −λj·Hj + cj·κj·i,   d(i − i_cmd)/dt = −r·(i − i_cmd),   di_cmd/dt = 0
//! ```
//!
//! (κ routes the current to the clutch of its sign; r = 2π·f_drv, 0 without
//! a driver lag, when i − i_cmd is 0), whose solution over a step h is
//! z(h) = e^{A·h}·z(0): exact, with no error to control. e^{A·h} is
//! computed once per step length and regime (nalgebra's scaled Padé
//! approximant); a segment is then one 6×6 product (36 multiply-adds) and
//! the slopes at its ends (20 more) for the dense output.
//!
//! The regime is checked at both ends of the segment; a segment that leaves
//! it at either end is handed to the Bogacki–Shampine path, which
//! integrates the full torque. An excursion out of the regime and back
//! within one segment (under 1 ms at the rig's rate) is not seen; the
//! torque is continuous across the regime's boundary, so it costs the
//! difference between the two torques over that excursion. Why:
//! docs/decisions/0006.

use crate::model::Model;
use crate::physics::clutch::Clutch;
use crate::physics::fluid::YieldStressLaw;
use nalgebra::SMatrix;

/// Components of z.
const DIM: usize = 6;
const POSITION: usize = 0;
const VELOCITY: usize = 1;
const FIELD1: usize = 2;
const FIELD2: usize = 3;
const LAG: usize = 4;
const COMMAND: usize = 5;

/// Which linear system a segment is in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Regime {
    /// The current drives clutch 1 (true) or clutch 2.
    coil_positive: bool,
    /// σj = sgn(θ̇_r,j)·sgn(Hj): the sign with which each clutch's yield
    /// torque acts on the link.
    yield_signs: [bool; 2],
}

/// A and e^{A·h} of one regime and step length, each stored by columns.
#[derive(Debug, Clone, Copy)]
struct Propagator {
    step_s: f64,
    regime: Regime,
    generator: [[f64; DIM]; DIM],
    exponential: [[f64; DIM]; DIM],
}

impl Propagator {
    /// Whether this is the propagator of a step of length h (within 1e-9
    /// relative, as the field factors' cache) in `regime`.
    #[inline]
    fn fits(&self, h: f64, regime: Regime) -> bool {
        self.regime == regime && (self.step_s - h).abs() <= 1e-9 * h
    }
}

/// The state at a segment's end and ẋ at both ends, in the simulator's
/// (θ, θ̇, H1, H2).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct ExactStep {
    pub(super) x1: [f64; 4],
    pub(super) f0: [f64; 4],
    pub(super) f1: [f64; 4],
    /// The driver's current at the end, A.
    pub(super) current_end_a: f64,
}

/// The post-yield linear loop of one model: the test of its regime, its
/// coefficients and the propagators computed so far.
#[derive(Debug, Clone)]
pub(super) struct PostYield {
    test: RegimeTest,
    loop_: LinearLoop,
    propagators: Propagators,
}

/// Where the loop is post-yield: the clutches' slips and yield stresses.
#[derive(Debug, Clone, Copy)]
struct RegimeTest {
    clutch: Clutch,
    motor_speed_rad_s: f64,
    gear_ratio: f64,
    /// ν, Pa per A/m.
    slope_pa_per_a_m: f64,
}

/// The coefficients of ż = A·z.
#[derive(Debug, Clone, Copy)]
struct LinearLoop {
    /// s = c1/λ1, A/m per A: the fields' scale in z, so that e^{A·h} is
    /// computed on a well-balanced matrix.
    field_scale_a_m: f64,
    /// 1/s, A per A/m.
    per_field_scale_m_a: f64,
    /// G·℘1·ν·s/J, rad/s² per unit of scaled field.
    yield_gain_rad_s2: f64,
    /// (2G²℘2 + b)/J, 1/s.
    damping_per_s: f64,
    lambda_per_s: [f64; 2],
    /// cj/s, 1/s: the scaled fields' gain per ampere.
    input_per_s: [f64; 2],
    /// r = 2π·f_drv, 0 without a driver lag.
    lag_rate_per_s: f64,
}

/// The propagators computed so far, most recently used first.
#[derive(Debug, Clone, Default)]
struct Propagators(Vec<Propagator>);

/// Propagators kept: enough for two step lengths (a delay that is not a
/// multiple of the period alternates two) in both coil directions, with two
/// patterns of yield signs; the least recently used goes first.
const CACHED: usize = 8;

impl PostYield {
    /// The linear loop of `model` with a driver of lag rate `rate_per_s`
    /// (infinite: no lag); `None` unless its yield law is linear and
    /// nothing loads the link (gravity's sin θ and a wall are not linear
    /// pieces: model.md §13).
    pub(super) fn new(model: &Model, rate_per_s: f64) -> Option<PostYield> {
        if !model.plant().load.is_none() {
            return None;
        }
        let actuator = model.actuator();
        let clutch = *actuator.clutch();
        let YieldStressLaw::Linear { slope_pa_per_a_m } = clutch.fluid().yield_stress else {
            return None;
        };
        let m = model.magnetic();
        let scale = model.field_per_ampere();
        let field_scale_a_m = if scale.is_finite() && scale > 0.0 {
            scale
        } else {
            1.0
        };
        let g = actuator.gear_ratio();
        let j = model.inertia_kg_m2();
        Some(PostYield {
            test: RegimeTest {
                clutch,
                motor_speed_rad_s: actuator.motor_speed_rad_s(),
                gear_ratio: g,
                slope_pa_per_a_m,
            },
            loop_: LinearLoop {
                field_scale_a_m,
                per_field_scale_m_a: 1.0 / field_scale_a_m,
                yield_gain_rad_s2: g * clutch.p1_m3() * slope_pa_per_a_m * field_scale_a_m / j,
                damping_per_s: (2.0 * g * g * clutch.p2_n_m_s() + model.viscous_friction_n_m_s())
                    / j,
                lambda_per_s: [m.lambda1_per_s, m.lambda2_per_s],
                input_per_s: [
                    m.c1_per_m_s / field_scale_a_m,
                    m.c2_per_m_s / field_scale_a_m,
                ],
                lag_rate_per_s: if rate_per_s.is_finite() {
                    rate_per_s
                } else {
                    0.0
                },
            },
            propagators: Propagators(Vec::with_capacity(CACHED)),
        })
    }

    /// The exact step over h from x = (θ, θ̇, H1, H2) with the driver's
    /// current `current_a` approaching `command_a` and routed by
    /// `coil_positive`; `None` if the loop is not post-yield at both ends.
    #[inline]
    pub(super) fn step(
        &mut self,
        x: &[f64; 4],
        (current_a, command_a, coil_positive): (f64, f64, bool),
        h: f64,
    ) -> Option<ExactStep> {
        let yield_signs = self.test.yield_signs(x)?;
        let regime = Regime {
            coil_positive,
            yield_signs,
        };
        let (s, per_s) = (self.loop_.field_scale_a_m, self.loop_.per_field_scale_m_a);
        let z0 = [
            x[0],
            x[1],
            x[2] * per_s,
            x[3] * per_s,
            current_a - command_a,
            command_a,
        ];
        let unscaled = |r: [f64; DIM]| [r[POSITION], r[VELOCITY], r[FIELD1] * s, r[FIELD2] * s];
        let p = self.propagators.get(h, regime, &self.loop_);
        let z1 = product(&p.exponential, &z0);
        let x1 = unscaled(z1);
        if self.test.yield_signs(&x1)? != yield_signs {
            return None;
        }
        Some(ExactStep {
            x1,
            f0: unscaled(p.rates(&z0)),
            f1: unscaled(p.rates(&z1)),
            current_end_a: z1[LAG] + z1[COMMAND],
        })
    }
}

impl RegimeTest {
    /// σ1, σ2 where both clutches are post-yield with a nonzero slip;
    /// `None` elsewhere.
    #[inline]
    fn yield_signs(&self, x: &[f64; 4]) -> Option<[bool; 2]> {
        let out = self.gear_ratio * x[1];
        let slips = [self.motor_speed_rad_s - out, -self.motor_speed_rad_s - out];
        let mut signs = [false; 2];
        for (j, sign) in signs.iter_mut().enumerate() {
            let field = x[2 + j];
            let yield_stress = self.slope_pa_per_a_m * field.abs();
            if slips[j] == 0.0 || !self.clutch.is_post_yield(yield_stress, slips[j]) {
                return None;
            }
            *sign = (slips[j] > 0.0) == (field >= 0.0);
        }
        Some(signs)
    }
}

impl LinearLoop {
    /// A of ż = A·z in `regime`.
    fn generator(&self, regime: Regime) -> [[f64; DIM]; DIM] {
        let mut a = [[0.0; DIM]; DIM];
        let signed = |positive: bool| if positive { 1.0 } else { -1.0 };
        a[POSITION][VELOCITY] = 1.0;
        a[VELOCITY][VELOCITY] = -self.damping_per_s;
        a[VELOCITY][FIELD1] = self.yield_gain_rad_s2 * signed(regime.yield_signs[0]);
        a[VELOCITY][FIELD2] = self.yield_gain_rad_s2 * signed(regime.yield_signs[1]);
        a[FIELD1][FIELD1] = -self.lambda_per_s[0];
        a[FIELD2][FIELD2] = -self.lambda_per_s[1];
        // u = |i| to the clutch of the current's sign.
        let (field, gain) = if regime.coil_positive {
            (FIELD1, self.input_per_s[0])
        } else {
            (FIELD2, -self.input_per_s[1])
        };
        a[field][LAG] = gain;
        a[field][COMMAND] = gain;
        a[LAG][LAG] = -self.lag_rate_per_s;
        a
    }
}

impl Propagator {
    /// (θ̇, θ̈, Ḣ1/s, Ḣ2/s) at z: A·z over the entries
    /// [`LinearLoop::generator`] can make nonzero.
    #[inline]
    fn rates(&self, z: &[f64; DIM]) -> [f64; DIM] {
        // By columns: a[column][row].
        let a = &self.generator;
        let field =
            |row: usize| a[row][row] * z[row] + a[LAG][row] * z[LAG] + a[COMMAND][row] * z[COMMAND];
        [
            z[VELOCITY],
            a[VELOCITY][VELOCITY] * z[VELOCITY]
                + a[FIELD1][VELOCITY] * z[FIELD1]
                + a[FIELD2][VELOCITY] * z[FIELD2],
            field(FIELD1),
            field(FIELD2),
            a[LAG][LAG] * z[LAG],
            0.0,
        ]
    }
}

impl Propagators {
    /// A and e^{A·h} of `regime`, from the cache when a step of this length
    /// has been seen.
    #[inline]
    fn get(&mut self, h: f64, regime: Regime, loop_: &LinearLoop) -> &Propagator {
        if !self.0.first().is_some_and(|p| p.fits(h, regime)) {
            self.refresh(h, regime, loop_);
        }
        &self.0[0]
    }

    /// Moves the propagator of (h, `regime`) to the front, computing it if
    /// it is not there.
    #[cold]
    fn refresh(&mut self, h: f64, regime: Regime, loop_: &LinearLoop) {
        match self.0.iter().position(|p| p.fits(h, regime)) {
            Some(i) => self.0[..=i].rotate_right(1),
            None => {
                let a = loop_.generator(regime);
                let e = SMatrix::<f64, DIM, DIM>::from_fn(|i, j| a[i][j] * h).exp();
                self.0.truncate(CACHED - 1);
                self.0.insert(
                    0,
                    Propagator {
                        step_s: h,
                        regime,
                        generator: std::array::from_fn(|j| std::array::from_fn(|i| a[i][j])),
                        exponential: std::array::from_fn(|j| std::array::from_fn(|i| e[(i, j)])),
                    },
                );
            }
        }
    }
}

/// m·z, m stored by columns (a sum of scaled columns, which vectorises).
#[inline]
fn product(columns: &[[f64; DIM]; DIM], z: &[f64; DIM]) -> [f64; DIM] {
    let mut out = [0.0; DIM];
    for (column, zj) in columns.iter().zip(z) {
        for (o, m) in out.iter_mut().zip(column) {
            *o += m * zj;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::preset::Preset;

    /// The full model's ẋ at a held current i(τ) = i_cmd + (i0 − i_cmd)·e^{−rτ}.
    fn full_rates(
        model: &Model,
        (i0, cmd, r): (f64, f64, f64),
        tau: f64,
        x: &[f64; 4],
    ) -> [f64; 4] {
        let current = if r.is_finite() {
            cmd + (i0 - cmd) * (-r * tau).exp()
        } else {
            cmd
        };
        model.plant().derivative(current, x)
    }

    /// The full model by classical RK4 at 2·10⁴ steps: the slow, obviously
    /// correct check.
    fn rk4(model: &Model, drive: (f64, f64, f64), x0: [f64; 4], h: f64) -> [f64; 4] {
        let n = 20_000;
        let dt = h / n as f64;
        let mut x = x0;
        let add = |x: &[f64; 4], k: &[f64; 4], c: f64| std::array::from_fn(|i| x[i] + c * k[i]);
        for step in 0..n {
            let t = step as f64 * dt;
            let k1 = full_rates(model, drive, t, &x);
            let k2 = full_rates(model, drive, t + 0.5 * dt, &add(&x, &k1, 0.5 * dt));
            let k3 = full_rates(model, drive, t + 0.5 * dt, &add(&x, &k2, 0.5 * dt));
            let k4 = full_rates(model, drive, t + dt, &add(&x, &k3, dt));
            x = std::array::from_fn(|i| {
                x[i] + dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            });
        }
        x
    }

    fn rig_model(driver_hz: Option<f64>, lambda_per_s: f64, gear_ratio: f64) -> Model {
        let mut p = Preset::builtin("paper-rig").unwrap();
        p.driver = driver_hz.map(|bandwidth_hz| crate::model::clock::Driver { bandwidth_hz });
        p.magnetic.lambda1_per_s = lambda_per_s;
        p.magnetic.lambda2_per_s = lambda_per_s;
        p.link.gear_ratio = gear_ratio;
        p.model().unwrap()
    }

    /// The exact step matches a fine integration of the full model, in both
    /// coil directions, with a driver lag, at λ = r (a repeated eigenvalue),
    /// without a driver lag, through a gear, and with the link overrunning
    /// the motor (both slips negative).
    #[test]
    fn the_exact_step_matches_a_fine_integration_of_the_full_model() {
        let cases = [
            (Some(500.0), 7.69, 1.0, 0.7),
            (Some(40.0 / (2.0 * std::f64::consts::PI)), 40.0, 1.0, 0.7),
            (None, 7.69, 1.0, 0.7),
            (Some(500.0), 7.69, 2.5, 0.3),
            (Some(500.0), 7.69, 1.0, 4.0),
        ];
        for (driver_hz, lambda, gear, velocity) in cases {
            let model = rig_model(driver_hz, lambda, gear);
            let r = driver_hz.map_or(f64::INFINITY, |f| 2.0 * std::f64::consts::PI * f);
            let mut exact = PostYield::new(&model, r).unwrap();
            for (i0, cmd) in [(0.3, 0.8), (-0.2, -0.6)] {
                let i0 = if r.is_finite() { i0 } else { cmd };
                let x0 = [0.4, velocity, 2500.0, 1800.0];
                for h in [1e-3, 2e-2] {
                    let step = exact.step(&x0, (i0, cmd, cmd > 0.0), h).unwrap();
                    let fine = rk4(&model, (i0, cmd, r), x0, h);
                    let case = format!(
                        "f_drv {driver_hz:?}, λ {lambda}, G {gear}, θ̇ {velocity}, i {cmd}, h {h}"
                    );
                    assert!(
                        close(&step.x1, &fine, 1e-11),
                        "{case}: {:?} vs {fine:?}",
                        step.x1
                    );
                    let (f0, f1) = (
                        full_rates(&model, (i0, cmd, r), 0.0, &x0),
                        full_rates(&model, (i0, cmd, r), h, &step.x1),
                    );
                    assert!(
                        close(&step.f0, &f0, 1e-9),
                        "{case}: {:?} vs {f0:?}",
                        step.f0
                    );
                    assert!(
                        close(&step.f1, &f1, 1e-9),
                        "{case}: {:?} vs {f1:?}",
                        step.f1
                    );
                }
            }
        }
    }

    /// Each component within `relative` of b's (of 1 when smaller).
    fn close(a: &[f64; 4], b: &[f64; 4], relative: f64) -> bool {
        a.iter()
            .zip(b)
            .all(|(x, y)| (x - y).abs() <= relative * y.abs().max(1.0))
    }

    /// The sparse rates are the dense A·z in every regime.
    #[test]
    fn the_rates_are_the_generator_times_the_state() {
        let model = rig_model(Some(500.0), 7.69, 1.0);
        let mut exact = PostYield::new(&model, 2.0 * std::f64::consts::PI * 500.0).unwrap();
        let z = [0.3, -0.7, 0.55, 0.21, -0.13, 0.42];
        for coil_positive in [true, false] {
            for yield_signs in [[true, false], [false, true], [true, true], [false, false]] {
                let regime = Regime {
                    coil_positive,
                    yield_signs,
                };
                let p = *exact.propagators.get(1e-3, regime, &exact.loop_);
                let dense = product(&p.generator, &z);
                let sparse = p.rates(&z);
                for (d, s) in dense.iter().zip(sparse) {
                    assert!(
                        (d - s).abs() <= 1e-12 * d.abs().max(1.0),
                        "{regime:?}: {dense:?} vs {sparse:?}"
                    );
                }
            }
        }
    }

    #[test]
    fn a_clutch_out_of_the_post_yield_regime_is_refused() {
        let model = rig_model(Some(500.0), 7.69, 1.0);
        let mut exact = PostYield::new(&model, 2.0 * std::f64::consts::PI * 500.0).unwrap();
        // The link at the motor's speed: clutch 1 has no slip.
        let motor = model.actuator().motor_speed_rad_s();
        assert_eq!(
            exact.step(&[0.0, motor, 2500.0, 0.0], (0.5, 0.5, true), 1e-3),
            None
        );
        // A field so strong that clutch 1 is pre-yield at a small slip.
        let almost = motor - 1e-3;
        assert_eq!(
            exact.step(&[0.0, almost, 1e5, 0.0], (0.5, 0.5, true), 1e-3),
            None
        );
        // Post-yield at the start (slip 0.35 rad/s, yield slip 0.30 at
        // 2500 A/m) but driven towards the motor's speed: after 1 ms it
        // still is, after 50 ms the driving clutch is partly pre-yield.
        let x0 = [0.0, motor - 0.35, 2500.0, 0.0];
        assert!(exact.step(&x0, (0.8, 0.8, true), 1e-3).is_some());
        assert_eq!(exact.step(&x0, (0.8, 0.8, true), 5e-2), None);
        // The tanh law has no linear regime.
        let mut p = Preset::builtin("paper-rig").unwrap();
        p.fluid.yield_stress = YieldStressLaw::Tanh {
            slope_pa_per_a_m: 0.3,
            saturation_pa: 3000.0,
        };
        assert!(PostYield::new(&p.model().unwrap(), 100.0).is_none());
    }
}
