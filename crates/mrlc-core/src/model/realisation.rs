//! The linear part of a control law as a small state-space system
//! (model.md §12), continuous or discrete:
//!
//! ```text
//! ẋ = A·x + B_e·e + B_v·v          (discrete: x_{k+1} = A·x_k + B_e·e_k + B_v·v_k)
//! i = C·x + D_e·e + D_v·v + D_r·θ_ref
//! ```
//!
//! e = θ_ref − θ (the measured position), v the measured velocity. The PD
//! has no state (D_e = kp, D_v = −kd); a PID carries its integrator (state
//! 0) and, with T_f > 0, its derivative filter; a lead–lag one state; a
//! transfer function C = n/d its controllable canonical form. Without the
//! reference, e = −θ and (continuous) v = s·θ, so the loop sees
//!
//! ```text
//! C(s) = G_e(s) − s·G_v(s),   G_e = C(sI − A)⁻¹B_e + D_e,  G_v = C(sI − A)⁻¹B_v + D_v
//! ```
//!
//! [`ControllerPolynomials`] gives G_e and G_v over their common
//! denominator d(s) = det(sI − A) exactly, from the family's own formula.
//! A continuous law on a sampled loop is discretised by Tustin or a
//! zero-order hold ([`LinearController::discretise`]); a transfer function
//! also by matched poles and zeros.

use super::controller::{
    Command, Controller, ControllerState, Discretisation, Domain, Law, TransferFunction,
    MAX_CONTROLLER_STATES,
};
use super::excitation::Drive;
use nalgebra::{Complex, DMatrix, DVector};

const N: usize = MAX_CONTROLLER_STATES;

/// A controller's linear part (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearController {
    states: usize,
    /// Continuous (ẋ) or discrete (x_{k+1}).
    pub domain: Domain,
    /// A, states × states in the top-left corner.
    pub a: [[f64; N]; N],
    /// B_e.
    pub b_e: [f64; N],
    /// B_v.
    pub b_v: [f64; N],
    /// C.
    pub c: [f64; N],
    /// D_e, A/rad.
    pub d_e: f64,
    /// D_v, A·s/rad.
    pub d_v: f64,
    /// D_r, A/rad: the set-point weight's reference path, kp·(b_sp − 1).
    pub d_r: f64,
    /// State 0 is a PID's integrator (the anti-windup acts on it).
    pub integrator: bool,
}

/// G_e = n_e/d and G_v = n_v/d, coefficients highest power first, all of
/// one length (zero-padded at the front).
#[derive(Debug, Clone, PartialEq)]
pub struct ControllerPolynomials {
    /// d(s).
    pub denominator: Vec<f64>,
    /// n_e(s).
    pub error: Vec<f64>,
    /// n_v(s).
    pub velocity: Vec<f64>,
}

impl ControllerPolynomials {
    /// The loop's controller C(s) = (n_e − s·n_v)/d as (numerator,
    /// denominator), the numerator one longer.
    pub fn loop_transfer(&self) -> (Vec<f64>, Vec<f64>) {
        let mut n = vec![0.0];
        n.extend(&self.error);
        for (k, v) in self.velocity.iter().enumerate() {
            n[k] -= v;
        }
        (trim(n), trim(self.denominator.clone()))
    }
}

/// Drops leading zeros (keeping one coefficient).
fn trim(mut p: Vec<f64>) -> Vec<f64> {
    while p.len() > 1 && p[0] == 0.0 {
        p.remove(0);
    }
    p
}

/// (a s + b)(c s + d) and friends: the product of two polynomials.
pub fn multiply(p: &[f64], q: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; p.len() + q.len() - 1];
    for (i, a) in p.iter().enumerate() {
        for (j, b) in q.iter().enumerate() {
            out[i + j] += a * b;
        }
    }
    out
}

/// Pads at the front to `len`.
pub fn padded(p: &[f64], len: usize) -> Vec<f64> {
    let mut out = vec![0.0; len.saturating_sub(p.len())];
    out.extend_from_slice(p);
    out
}

impl LinearController {
    fn empty(domain: Domain) -> Self {
        LinearController {
            states: 0,
            domain,
            a: [[0.0; N]; N],
            b_e: [0.0; N],
            b_v: [0.0; N],
            c: [0.0; N],
            d_e: 0.0,
            d_v: 0.0,
            d_r: 0.0,
            integrator: false,
        }
    }

    /// The linear part of `controller`'s law (continuous, unless it is a
    /// C(z)).
    pub fn of(controller: &Controller) -> Self {
        let (kp, kd) = (controller.kp_a_per_rad, controller.kd_a_s_per_rad);
        let mut l = Self::empty(Domain::S);
        match controller.law {
            Law::Pd => {
                l.d_e = kp;
                l.d_v = -kd;
            }
            Law::Pid(pid) => {
                l.d_e = kp;
                l.d_r = kp * (pid.setpoint_weight - 1.0);
                if pid.ki_a_per_rad_s != 0.0 {
                    // ż = e, i += ki·z.
                    l.integrator = true;
                    l.b_e[0] = 1.0;
                    l.c[0] = pid.ki_a_per_rad_s;
                    l.states = 1;
                }
                if pid.derivative_filter_s > 0.0 {
                    // T_f·v̇_f = v − v_f, i −= kd·v_f.
                    let k = l.states;
                    l.a[k][k] = -1.0 / pid.derivative_filter_s;
                    l.b_v[k] = 1.0 / pid.derivative_filter_s;
                    l.c[k] = -kd;
                    l.states += 1;
                } else {
                    l.d_v = -kd;
                }
            }
            Law::LeadLag(lead) => {
                // T_p·ẋ = u_pd − x, i = k_c·(T_z/T_p·u_pd + (1 − T_z/T_p)·x).
                let r = lead.zero_s / lead.pole_s;
                l.states = 1;
                l.a[0][0] = -1.0 / lead.pole_s;
                l.b_e[0] = kp / lead.pole_s;
                l.b_v[0] = -kd / lead.pole_s;
                l.c[0] = lead.gain * (1.0 - r);
                l.d_e = lead.gain * r * kp;
                l.d_v = -lead.gain * r * kd;
            }
            Law::TransferFunction(tf) => {
                l = canonical(tf.numerator.as_slice(), tf.denominator.as_slice());
                l.domain = tf.domain;
            }
        }
        l
    }

    /// How many states it carries.
    pub fn states(&self) -> usize {
        self.states
    }

    /// The law with its output scaled by `factor` (the loop gain scaled).
    pub fn scaled(&self, factor: f64) -> Self {
        let mut l = *self;
        for c in &mut l.c {
            *c *= factor;
        }
        l.d_e *= factor;
        l.d_v *= factor;
        l.d_r *= factor;
        l
    }

    /// G_e and G_v at the complex frequency `z` (s, or z when discrete):
    /// C(zI − A)⁻¹B + D for the error and the velocity inputs.
    pub fn transfer_at(&self, z: Complex<f64>) -> (Complex<f64>, Complex<f64>) {
        let (d_e, d_v) = (Complex::new(self.d_e, 0.0), Complex::new(self.d_v, 0.0));
        let n = self.states;
        if n == 0 {
            return (d_e, d_v);
        }
        let m = DMatrix::from_fn(n, n, |r, k| {
            let diagonal = if r == k { z } else { Complex::new(0.0, 0.0) };
            diagonal - self.a[r][k]
        });
        let Some(lu_solve) = (|| {
            let lu = m.lu();
            let b_e = DVector::from_fn(n, |r, _| Complex::new(self.b_e[r], 0.0));
            let b_v = DVector::from_fn(n, |r, _| Complex::new(self.b_v[r], 0.0));
            Some((lu.solve(&b_e)?, lu.solve(&b_v)?))
        })() else {
            let pole = Complex::new(f64::INFINITY, 0.0);
            return (pole, pole);
        };
        let through = |x: &DVector<Complex<f64>>| {
            x.iter()
                .zip(&self.c)
                .map(|(x, c)| x * *c)
                .sum::<Complex<f64>>()
        };
        (through(&lu_solve.0) + d_e, through(&lu_solve.1) + d_v)
    }

    /// The output i before the limit, A.
    #[inline]
    pub fn output(
        &self,
        x: &[f64],
        error_rad: f64,
        velocity_rad_s: f64,
        reference_rad: f64,
    ) -> f64 {
        let n = self.states;
        let mut i = self.d_e * error_rad + self.d_v * velocity_rad_s;
        i += self.c[..n]
            .iter()
            .zip(&x[..n])
            .map(|(c, x)| c * x)
            .sum::<f64>();
        if self.d_r != 0.0 {
            i += self.d_r * reference_rad;
        }
        i
    }

    /// A·x + B_e·e + B_v·v (the rates, or the next state of a discrete one).
    #[inline]
    pub fn advance(&self, x: &[f64], error_rad: f64, velocity_rad_s: f64) -> [f64; N] {
        let n = self.states;
        let mut out = [0.0; N];
        for (r, o) in out[..n].iter_mut().enumerate() {
            let coupled: f64 = self.a[r][..n].iter().zip(&x[..n]).map(|(a, x)| a * x).sum();
            *o = self.b_e[r] * error_rad + self.b_v[r] * velocity_rad_s + coupled;
        }
        out
    }

    /// The eigenvalues of A (the controller's poles: s, or z when discrete).
    pub fn poles(&self) -> Vec<Complex<f64>> {
        self.matrices()
            .0
            .complex_eigenvalues()
            .iter()
            .copied()
            .collect()
    }

    /// A, [B_e B_v], C, [D_e D_v] as matrices.
    fn matrices(&self) -> (DMatrix<f64>, DMatrix<f64>, DVector<f64>, [f64; 2]) {
        let n = self.states;
        let a = DMatrix::from_fn(n, n, |r, k| self.a[r][k]);
        let b = DMatrix::from_fn(n, 2, |r, k| if k == 0 { self.b_e[r] } else { self.b_v[r] });
        let c = DVector::from_fn(n, |k, _| self.c[k]);
        (a, b, c, [self.d_e, self.d_v])
    }

    /// The discrete law at sample period `ts` (s) by `rule`; a discrete one
    /// is returned as it is. Matched poles and zeros apply to a transfer
    /// function only (`controller` is its source); others fall back to
    /// Tustin, which [`Controller::validate_discretisation`] refuses first.
    pub fn discretise(&self, controller: &Controller, ts: f64, rule: Discretisation) -> Self {
        if self.domain == Domain::Z || self.states == 0 {
            let mut same = *self;
            same.domain = Domain::Z;
            return same;
        }
        match (rule, controller.law) {
            (Discretisation::Matched, Law::TransferFunction(tf)) => matched(&tf, ts),
            (Discretisation::Zoh, _) => self.zoh(ts),
            _ => self.tustin(ts),
        }
    }

    fn with_matrices(
        &self,
        a: &DMatrix<f64>,
        b: &DMatrix<f64>,
        c: &DVector<f64>,
        d: [f64; 2],
    ) -> Self {
        let mut l = *self;
        l.domain = Domain::Z;
        for r in 0..self.states {
            for k in 0..self.states {
                l.a[r][k] = a[(r, k)];
            }
            l.b_e[r] = b[(r, 0)];
            l.b_v[r] = b[(r, 1)];
            l.c[r] = c[r];
        }
        (l.d_e, l.d_v) = (d[0], d[1]);
        l
    }

    /// Bilinear: A_d = (I − αA)⁻¹(I + αA), B_d = (I − αA)⁻¹B·Ts,
    /// C_d = C(I − αA)⁻¹, D_d = D + C(I − αA)⁻¹B·α, α = Ts/2.
    fn tustin(&self, ts: f64) -> Self {
        let (a, b, c, d) = self.matrices();
        let n = self.states;
        let alpha = 0.5 * ts;
        let identity = DMatrix::<f64>::identity(n, n);
        let inverse = (&identity - &a * alpha)
            .try_inverse()
            .unwrap_or_else(|| identity.clone());
        let ad = &inverse * (&identity + &a * alpha);
        let bd = &inverse * &b * ts;
        let cd = (c.transpose() * &inverse).transpose();
        let extra = (c.transpose() * &inverse * &b) * alpha;
        self.with_matrices(&ad, &bd, &cd, [d[0] + extra[(0, 0)], d[1] + extra[(0, 1)]])
    }

    /// Zero-order hold: one exponential of [[A, B], [0, 0]]·Ts.
    fn zoh(&self, ts: f64) -> Self {
        let (a, b, c, d) = self.matrices();
        let n = self.states;
        let mut f = DMatrix::zeros(n + 2, n + 2);
        f.view_mut((0, 0), (n, n)).copy_from(&(&a * ts));
        f.view_mut((0, n), (n, 2)).copy_from(&(&b * ts));
        let e = f.exp();
        let ad = e.view((0, 0), (n, n)).into_owned();
        let bd = e.view((0, n), (n, 2)).into_owned();
        self.with_matrices(&ad, &bd, &c, d)
    }
}

/// The controllable canonical form of n/d (highest power first; proper,
/// leading coefficient of d ≠ 0).
fn canonical(numerator: &[f64], denominator: &[f64]) -> LinearController {
    let order = denominator.len() - 1;
    let lead = denominator[0];
    let a: Vec<f64> = denominator.iter().map(|x| x / lead).collect();
    let b = padded(
        &numerator.iter().map(|x| x / lead).collect::<Vec<_>>(),
        order + 1,
    );
    let mut l = LinearController::empty(Domain::S);
    l.states = order;
    l.d_e = b[0];
    for i in 0..order {
        // Coefficient of s^i: a[order − i], b[order − i].
        l.c[i] = b[order - i] - a[order - i] * b[0];
        if i + 1 < order {
            l.a[i][i + 1] = 1.0;
        }
        l.a[order - 1][i] = -a[order - i];
    }
    if order > 0 {
        l.b_e[order - 1] = 1.0;
    }
    l
}

/// Matched poles and zeros of a C(s): each root r ↦ e^{r·Ts}, the zeros
/// C(s) lacks (its relative degree) placed at z = −1, the gain matched at
/// s = 0 (at the lowest power present when C has a pole or zero there).
fn matched(tf: &TransferFunction, ts: f64) -> LinearController {
    let (n, d) = (tf.numerator.as_slice(), tf.denominator.as_slice());
    let map =
        |p: &[f64]| -> Vec<Complex<f64>> { roots(p).iter().map(|r| (r * ts).exp()).collect() };
    let (zeros, poles) = (map(n), map(d));
    let mut zeros_z = zeros.clone();
    zeros_z.extend(std::iter::repeat_n(
        Complex::new(-1.0, 0.0),
        poles.len() - zeros.len(),
    ));
    let nz = from_roots(&zeros_z);
    let dz = from_roots(&poles);
    // Gain: C(s) ~ k·s^m near 0 and C_d(z) ~ k_d·((z − 1)/Ts)^m near z = 1.
    let at_zero = |p: &[f64], x: f64| p.iter().fold(0.0, |acc, c| acc * x + c);
    let low = |p: &[f64]| {
        p.iter()
            .rposition(|c| *c != 0.0)
            .map_or(0, |i| p.len() - 1 - i)
    };
    let (ln, ld) = (low(n), low(d));
    let s_gain = n[n.len() - 1 - ln] / d[d.len() - 1 - ld];
    let reduce = |p: &[f64], m: usize| -> Vec<f64> {
        // Divide by (z − 1)^m by synthetic division, then evaluate at 1.
        let mut q = p.to_vec();
        for _ in 0..m {
            // Synthetic division by the root 1: b_i = a_i + b_{i−1}.
            q = q[..q.len() - 1]
                .iter()
                .scan(0.0, |acc, c| {
                    *acc += c;
                    Some(*acc)
                })
                .collect();
        }
        q
    };
    let (ln_z, ld_z) = (reduce(&nz, ln), reduce(&dz, ld));
    let z_gain = at_zero(&ln_z, 1.0) / at_zero(&ld_z, 1.0) * ts.powi(ln as i32 - ld as i32);
    let k = if z_gain != 0.0 { s_gain / z_gain } else { 1.0 };
    let scaled: Vec<f64> = nz.iter().map(|c| c * k).collect();
    let mut l = canonical(&scaled, &dz);
    l.domain = Domain::Z;
    l
}

/// The roots of a real polynomial (highest power first), by the companion
/// matrix's eigenvalues.
pub fn roots(p: &[f64]) -> Vec<Complex<f64>> {
    let p = trim(p.to_vec());
    let n = p.len() - 1;
    if n == 0 {
        return Vec::new();
    }
    let companion = DMatrix::from_fn(n, n, |r, c| {
        if r == 0 {
            -p[c + 1] / p[0]
        } else if c + 1 == r {
            1.0
        } else {
            0.0
        }
    });
    companion.complex_eigenvalues().iter().copied().collect()
}

/// The monic real polynomial with these roots (conjugate pairs expected).
fn from_roots(roots: &[Complex<f64>]) -> Vec<f64> {
    let mut p = vec![Complex::new(1.0, 0.0)];
    for r in roots {
        let mut next = vec![Complex::new(0.0, 0.0); p.len() + 1];
        for (i, c) in p.iter().enumerate() {
            next[i] += c;
            next[i + 1] -= c * r;
        }
        p = next;
    }
    p.iter().map(|c| c.re).collect()
}

impl Controller {
    /// Whether the law feeds the position back at all (C(0) ≠ 0 or an
    /// integrator): kp > 0 for the PD and the lead–lag, kp > 0 or ki > 0
    /// for a PID, n(0) ≠ 0 or d(0) = 0 for a transfer function. Without it
    /// the link has no equilibrium to return to.
    pub fn has_position_feedback(&self) -> bool {
        match self.law {
            Law::Pd | Law::LeadLag(_) => self.kp_a_per_rad > 0.0,
            Law::Pid(pid) => self.kp_a_per_rad > 0.0 || pid.ki_a_per_rad_s > 0.0,
            Law::TransferFunction(tf) => {
                let (n, d) = (tf.numerator.as_slice(), tf.denominator.as_slice());
                let last = |p: &[f64]| p.last().copied().unwrap_or(0.0);
                match tf.domain {
                    Domain::S => last(n) != 0.0 || last(d) == 0.0,
                    // C(z) at z = 1: Σn ≠ 0 or Σd = 0.
                    Domain::Z => n.iter().sum::<f64>() != 0.0 || d.iter().sum::<f64>() == 0.0,
                }
            }
        }
    }

    /// The linear part of the law (without the limit and the anti-windup).
    pub fn linear(&self) -> LinearController {
        LinearController::of(self)
    }

    /// How many states the law carries in the continuous loop.
    pub fn states(&self) -> usize {
        self.linear().states()
    }

    /// The command of a law with states `x` (its linear part `law`, the
    /// continuous or the discrete one) driven by `drive` at measured
    /// position θ and velocity v, and the states' update: their rates
    /// (continuous) or their next values (discrete, `sample_period_s`
    /// given), the anti-windup applied to a PID's integrator. The law's
    /// velocity input is v − θ̇_ref (0 for a step; see
    /// [`super::controller`]).
    #[inline]
    pub fn step(
        &self,
        law: &LinearController,
        drive: Drive,
        (position_rad, velocity_rad_s): (f64, f64),
        x: &ControllerState,
        sample_period_s: Option<f64>,
    ) -> (Command, ControllerState) {
        let reference_rad = drive.reference_rad;
        let error = reference_rad - position_rad;
        let velocity_error = velocity_rad_s - drive.reference_velocity_rad_s;
        let unsaturated_a = law.output(x, error, velocity_error, reference_rad) + drive.pulse_a;
        let command = Command {
            unsaturated_a,
            current_a: self.saturate(unsaturated_a),
        };
        let mut update = law.advance(x, error, velocity_error);
        if law.integrator {
            update[0] = match sample_period_s {
                None => self.integrator_rate(update[0], error, &command),
                Some(ts) => {
                    let rate = (update[0] - x[0]) / ts;
                    let corrected = self.integrator_rate(rate, error, &command);
                    if corrected == rate {
                        update[0]
                    } else {
                        x[0] + ts * corrected
                    }
                }
            };
        }
        (command, update)
    }

    /// G_e and G_v of the continuous law over their common denominator,
    /// from the family's formula (see the module docs).
    pub fn polynomials(&self) -> ControllerPolynomials {
        let (kp, kd) = (self.kp_a_per_rad, self.kd_a_s_per_rad);
        let (d, e, v) = match self.law {
            Law::Pd => (vec![1.0], vec![kp], vec![-kd]),
            Law::Pid(pid) => {
                let ki = pid.ki_a_per_rad_s;
                let tf = pid.derivative_filter_s;
                // G_e = kp + ki/s, G_v = −kd/(T_f s + 1).
                let (ge_n, ge_d) = if ki != 0.0 {
                    (vec![kp, ki], vec![1.0, 0.0])
                } else {
                    (vec![kp], vec![1.0])
                };
                let (gv_n, gv_d) = if tf > 0.0 {
                    (vec![-kd], vec![tf, 1.0])
                } else {
                    (vec![-kd], vec![1.0])
                };
                (
                    multiply(&ge_d, &gv_d),
                    multiply(&ge_n, &gv_d),
                    multiply(&gv_n, &ge_d),
                )
            }
            Law::LeadLag(lead) => {
                let zero = [lead.gain * lead.zero_s, lead.gain];
                (
                    vec![lead.pole_s, 1.0],
                    multiply(&zero, &[kp]),
                    multiply(&zero, &[-kd]),
                )
            }
            Law::TransferFunction(tf) => (
                tf.denominator.as_slice().to_vec(),
                tf.numerator.as_slice().to_vec(),
                vec![0.0],
            ),
        };
        let len = d.len().max(e.len()).max(v.len());
        ControllerPolynomials {
            denominator: padded(&d, len),
            error: padded(&e, len),
            velocity: padded(&v, len),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::super::controller::{AntiWindup, Coefficients, LeadLag, Pid};
    use super::*;

    fn pid(ki: f64, tf: f64) -> Controller {
        Controller {
            law: Law::Pid(Pid {
                ki_a_per_rad_s: ki,
                setpoint_weight: 1.0,
                derivative_filter_s: tf,
                anti_windup: AntiWindup::None,
            }),
            ..Controller::pd(0.7, 0.03)
        }
    }

    /// G_e(s) and G_v(s) from the state space at s = jω.
    fn state_space_at(l: &LinearController, omega: f64) -> (Complex<f64>, Complex<f64>) {
        let (a, b, c, d) = l.matrices();
        let n = l.states();
        if n == 0 {
            return (Complex::new(d[0], 0.0), Complex::new(d[1], 0.0));
        }
        let s = Complex::new(0.0, omega);
        let mut m = a.map(|x| Complex::new(-x, 0.0));
        for i in 0..n {
            m[(i, i)] += s;
        }
        let solve = |col: usize| {
            let rhs = b.column(col).map(|x| Complex::new(x, 0.0));
            let x = m.clone().lu().solve(&rhs).unwrap_or(rhs);
            x.iter()
                .zip(c.iter())
                .map(|(x, c)| x * *c)
                .sum::<Complex<f64>>()
        };
        (solve(0) + d[0], solve(1) + d[1])
    }

    fn eval(p: &[f64], s: Complex<f64>) -> Complex<f64> {
        p.iter().fold(Complex::new(0.0, 0.0), |acc, c| acc * s + c)
    }

    #[test]
    fn the_polynomials_are_the_state_space_of_every_family() {
        let lead = Controller {
            law: Law::LeadLag(LeadLag {
                gain: 1.5,
                zero_s: 0.2,
                pole_s: 0.02,
            }),
            ..Controller::pd(0.7, 0.03)
        };
        let tf = Controller {
            law: Law::TransferFunction(TransferFunction {
                numerator: Coefficients::new(&[0.2, 1.0, 3.0]).unwrap(),
                denominator: Coefficients::new(&[0.5, 2.0, 1.0, 0.0]).unwrap(),
                domain: Domain::S,
            }),
            ..Controller::pd(0.0, 0.0)
        };
        for c in [
            Controller::pd(0.7, 0.03),
            pid(0.4, 0.0),
            pid(0.4, 0.01),
            pid(0.0, 0.01),
            lead,
            tf,
        ] {
            let l = c.linear();
            let p = c.polynomials();
            for omega in [0.1, 1.0, 7.0, 300.0] {
                let s = Complex::new(0.0, omega);
                let den = eval(&p.denominator, s);
                let (ge, gv) = state_space_at(&l, omega);
                let e = eval(&p.error, s) / den;
                let v = eval(&p.velocity, s) / den;
                assert!(
                    (ge - e).norm() < 1e-12 * e.norm().max(1.0),
                    "{c:?} ω {omega}"
                );
                assert!(
                    (gv - v).norm() < 1e-12 * v.norm().max(1.0),
                    "{c:?} ω {omega}"
                );
            }
        }
    }

    #[test]
    fn a_pid_without_integral_or_filter_is_the_pd() {
        assert_eq!(pid(0.0, 0.0).states(), 0);
        let (l, pd) = (pid(0.0, 0.0).linear(), Controller::pd(0.7, 0.03).linear());
        assert_eq!(
            l.output(&[], 0.3, -1.2, 0.0),
            pd.output(&[], 0.3, -1.2, 0.0)
        );
    }

    #[test]
    fn tustin_of_an_integrator_is_the_trapezoidal_rule_and_zoh_the_exact_hold() {
        let l = pid(0.4, 0.0).linear();
        let d = l.discretise(&pid(0.4, 0.0), 0.01, Discretisation::Tustin);
        assert_eq!((d.a[0][0], d.b_e[0], d.c[0]), (1.0, 0.01, 0.4));
        assert!((d.d_e - (0.7 + 0.4 * 0.005)).abs() < 1e-15);
        // A first-order filter T_f = 0.02 s held over Ts: e^{−Ts/T_f}.
        let f = pid(0.0, 0.02);
        let z = f.linear().discretise(&f, 0.01, Discretisation::Zoh);
        assert!((z.a[0][0] - (-0.5f64).exp()).abs() < 1e-14);
        assert!((z.b_v[0] - (1.0 - (-0.5f64).exp())).abs() < 1e-14);
    }

    #[test]
    fn matched_maps_the_poles_and_keeps_the_dc_gain() {
        // C(s) = 2/(0.1 s + 1): pole −10 ↦ e^{−10 Ts}, C_d(1) = C(0) = 2.
        let tf = TransferFunction {
            numerator: Coefficients::new(&[2.0]).unwrap(),
            denominator: Coefficients::new(&[0.1, 1.0]).unwrap(),
            domain: Domain::S,
        };
        let c = Controller {
            law: Law::TransferFunction(tf),
            ..Controller::pd(0.0, 0.0)
        };
        let d = c.linear().discretise(&c, 0.01, Discretisation::Matched);
        assert!((d.a[0][0] - (-0.1f64).exp()).abs() < 1e-12);
        // Steady state of x_{k+1} = a x + b e with e = 1: x = b/(1 − a).
        let x = d.b_e[0] / (1.0 - d.a[0][0]);
        let dc = d.c[0] * x + d.d_e;
        assert!((dc - 2.0).abs() < 1e-12, "{dc}");
    }
}
