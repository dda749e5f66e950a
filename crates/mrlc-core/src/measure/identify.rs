//! τ_T and k_T/J from measured limit-cycle frequencies (model.md §7).
//!
//! At a limit cycle of frequency ω the quasi-linear loop with an unknown
//! effective damping B satisfies both
//!
//! ```text
//! ω² = k_T·kp / (J + B·τ_T)        and        ω² = (B + k_T·kd) / (J·τ_T)
//! ```
//!
//! Eliminating B (solve the second for B/J = ω²τ_T − a·kd, with a = k_T/J,
//! and put it in the first) leaves one relation per measured point,
//!
//! ```text
//! a·(kp + kd·τ_T·ω²) = ω²·(1 + ω²τ_T²)
//! ```
//!
//! so two points at different gains fix (τ_T, a), and more are fitted by
//! least squares on the frequencies. For given (a, τ_T) the relation is a
//! quadratic in x = ω², τ_T²x² + (1 − a·kd·τ_T)x − a·kp = 0, whose roots have
//! the product −a·kp/τ_T² < 0: exactly one positive root, the predicted
//! frequency. Each point's B/J = ω²τ_T − a·kd is reported too; it must be
//! positive for the point to be a cycle of this model.
//!
//! Eq. 30 (ω² ≈ kp·k_T·k_l/τ_l = kp·a, since k_l/τ_l = 1/J) is the τ_T → 0
//! limit: it gives a but says nothing about τ_T, and predicts f ∝ √kp. It is
//! fitted beside the corrected relations for comparison.

use crate::validate::{non_negative, positive, OutOfRange};
use serde::Serialize;
use std::f64::consts::PI;

/// One measured limit cycle.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct MeasuredPoint {
    /// kp, A/rad (> 0).
    pub kp_a_per_rad: f64,
    /// kd, A·s/rad (≥ 0).
    pub kd_a_s_per_rad: f64,
    /// Measured cycle frequency, Hz (> 0).
    pub frequency_hz: f64,
    /// One standard deviation of the frequency, Hz; `None` if unknown.
    pub frequency_std_hz: Option<f64>,
}

/// Upper end of the global search over τ_T, s (the lower end is 1 µs).
const TAU_SEARCH_MAX_S: f64 = 100.0;

/// Settings of the fit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[non_exhaustive]
pub struct IdentifyOptions {
    /// Relative standard deviation assumed for a frequency that carries none
    /// when the residuals cannot estimate it (two points, an exact solve).
    /// Default 0.01 (1 %).
    pub assumed_frequency_rel_std: f64,
}

impl Default for IdentifyOptions {
    fn default() -> Self {
        IdentifyOptions {
            assumed_frequency_rel_std: 0.01,
        }
    }
}

/// An estimate with its standard deviation and a 95 % interval.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Estimate {
    /// The estimate, in `unit`.
    pub value: f64,
    /// One standard deviation (linearised).
    pub std: f64,
    /// 95 % interval, taken symmetric in the logarithm so it stays positive.
    pub low: f64,
    /// Upper end of the 95 % interval.
    pub high: f64,
    /// Unit of the value and its bounds (`s`, `1/(A·s²)`, `1/s`).
    pub unit: String,
}

/// Where the frequency uncertainties came from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum UncertaintySource {
    /// Every point carried its own.
    Given,
    /// Assumed (`assumed_frequency_rel_std`) for points without one, and no
    /// residual degrees of freedom to check it.
    Assumed,
    /// Scaled from the fit's residuals (more than two points).
    Residuals,
}

/// The fit at one point.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct PointFit {
    /// kp of the point, A/rad.
    pub kp_a_per_rad: f64,
    /// kd of the point, A·s/rad.
    pub kd_a_s_per_rad: f64,
    /// Measured frequency, Hz.
    pub frequency_hz: f64,
    /// The standard deviation used in the fit, Hz.
    pub frequency_std_hz: f64,
    /// Frequency of the fitted relation at these gains, Hz.
    pub predicted_frequency_hz: f64,
    /// Measured − predicted, Hz.
    pub residual_hz: f64,
    /// B/J = ω²τ_T − a·kd at the fitted parameters, 1/s.
    pub damping_over_inertia_per_s: f64,
    /// Eq. 30's prediction with its own fitted a, Hz.
    pub eq30_frequency_hz: f64,
}

/// How τ_T moves with each measured frequency (two points, exact solve).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Sensitivity {
    /// ∂τ_T/∂f_i, s/Hz.
    pub dtau_t_dfrequency_s_per_hz: f64,
    /// (f_i/τ_T)·∂τ_T/∂f_i: per cent change of τ_T per per cent of f_i.
    pub tau_t_elasticity: f64,
    /// ∂(k_T/J)/∂f_i, 1/(A·s²·Hz).
    pub dk_t_over_j_dfrequency: f64,
}

/// What eq. 30 (f ∝ √kp, no τ_T) implies for the same points.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Eq30Fit {
    /// a = k_T/J fitted to ω² = kp·a, 1/(A·s²).
    pub k_t_over_j: f64,
    /// Exponent n of f ∝ kp^n fitted to the kd = 0 points (eq. 30: 0.5);
    /// `None` with fewer than two distinct kp at kd = 0.
    pub frequency_exponent: Option<f64>,
    /// RMS of f − f_eq30, Hz.
    pub residual_rms_hz: f64,
}

/// Another (τ_T, k_T/J) that fits the points locally best.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Alternative {
    /// τ_T, s.
    pub tau_t_s: f64,
    /// a = k_T/J, 1/(A·s²).
    pub k_t_over_j: f64,
    /// Σ(residual/std)² at this minimum.
    pub chi_square: f64,
}

/// How the parameters were found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FitMethod {
    /// Two points, two unknowns: the relation holds exactly at both.
    ExactSolve,
    /// More points: weighted least squares on the frequencies.
    LeastSquares,
}

/// The identified τ_T and k_T/J.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Identification {
    /// Exact solve (two points) or least squares.
    pub method: FitMethod,
    /// τ_T, the torque lag, s.
    pub tau_t_s: Estimate,
    /// a = k_T/J, 1/(A·s²).
    pub k_t_over_j: Estimate,
    /// λ = 1/τ_T, 1/s (interval: the inverse of τ_T's).
    pub lambda_per_s: Estimate,
    /// Correlation of the τ_T and a estimates.
    pub correlation: f64,
    /// Where the frequency uncertainties came from.
    pub uncertainty_source: UncertaintySource,
    /// Σ(residual/std)², and its degrees of freedom (n − 2).
    pub chi_square: f64,
    /// n − 2.
    pub degrees_of_freedom: usize,
    /// Factor applied to the covariance: χ²/dof for residual-based
    /// uncertainties, max(1, χ²/dof) for given ones, 1 for assumed ones.
    pub covariance_scale: f64,
    /// The fit at each point, in input order.
    pub points: Vec<PointFit>,
    /// Present for an exact solve: one entry per point.
    pub sensitivity: Option<Vec<Sensitivity>>,
    /// Other local minima of the fit (another branch of the relation), best
    /// first; an exact solve lists every other exact solution here.
    pub alternatives: Vec<Alternative>,
    /// The same points under eq. 30 (f ∝ √kp, no τ_T), for comparison.
    pub eq30: Eq30Fit,
}

/// Why the identification failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum IdentifyError {
    #[error("{count} points given; at least 2 at different gains are needed")]
    /// Fewer than two points.
    TooFewPoints {
        /// Number of points given.
        count: usize,
    },
    #[error("point {index}: {error}")]
    /// A point is out of range.
    InvalidPoint {
        /// Index of the point.
        index: usize,
        /// What is wrong with it.
        error: OutOfRange,
    },
    #[error("the points do not fix τ_T: {reason}")]
    /// The points do not fix τ_T (e.g. all at one gain pair, or no solution).
    NotIdentifiable {
        /// Why, in one sentence.
        reason: String,
    },
    #[error(transparent)]
    /// An option is out of range.
    OutOfRange(#[from] OutOfRange),
}

/// The positive root ω² of τ²x² + (1 − a·kd·τ)x − a·kp = 0, in the form
/// that stays accurate as τ → 0, and the quadratic's slope there.
fn predicted_omega_sq(a: f64, tau: f64, kp: f64, kd: f64) -> (f64, f64) {
    let b = 1.0 - a * kd * tau;
    let root = (b * b + 4.0 * tau * tau * a * kp).sqrt();
    let x = if b >= 0.0 {
        2.0 * a * kp / (b + root)
    } else {
        (root - b) / (2.0 * tau * tau)
    };
    (x, root)
}

/// The frequency the corrected relations predict at (kp, kd), Hz.
pub fn predicted_frequency_hz(k_t_over_j: f64, tau_t_s: f64, kp: f64, kd: f64) -> f64 {
    predicted_omega_sq(k_t_over_j, tau_t_s, kp, kd).0.sqrt() / (2.0 * PI)
}

/// f and ∂f/∂(ln a), ∂f/∂(ln τ) at one point.
fn frequency_and_gradient(a: f64, tau: f64, p: &MeasuredPoint) -> (f64, [f64; 2]) {
    let (kp, kd) = (p.kp_a_per_rad, p.kd_a_s_per_rad);
    let (x, fx) = predicted_omega_sq(a, tau, kp, kd);
    let f = x.sqrt() / (2.0 * PI);
    let dx_da = (kd * tau * x + kp) / fx;
    let dx_dtau = -(2.0 * tau * x * x - a * kd * x) / fx;
    let df_dx = f / (2.0 * x);
    (f, [df_dx * dx_da * a, df_dx * dx_dtau * tau])
}

fn validate(points: &[MeasuredPoint], options: &IdentifyOptions) -> Result<(), IdentifyError> {
    positive(
        "assumed_frequency_rel_std",
        options.assumed_frequency_rel_std,
        "",
    )?;
    for (index, p) in points.iter().enumerate() {
        let checked = || -> Result<(), OutOfRange> {
            positive("kp_a_per_rad", p.kp_a_per_rad, "A/rad")?;
            non_negative("kd_a_s_per_rad", p.kd_a_s_per_rad, "A·s/rad")?;
            positive("frequency_hz", p.frequency_hz, "Hz")?;
            if let Some(s) = p.frequency_std_hz {
                positive("frequency_std_hz", s, "Hz")?;
            }
            Ok(())
        };
        checked().map_err(|error| IdentifyError::InvalidPoint { index, error })?;
    }
    let distinct = points.iter().any(|p| {
        (p.kp_a_per_rad, p.kd_a_s_per_rad) != (points[0].kp_a_per_rad, points[0].kd_a_s_per_rad)
    });
    if points.len() < 2 || !distinct {
        return Err(IdentifyError::TooFewPoints {
            count: points.len(),
        });
    }
    Ok(())
}

/// Weighted sum of squares at (ln a, ln τ); infinite where some point would
/// need a negative damping B/J = ω²τ − a·kd (a second, unphysical branch of
/// the relation exists once kd > 0).
fn cost(points: &[MeasuredPoint], sigma: &[f64], log_a: f64, log_tau: f64) -> f64 {
    let (a, tau) = (log_a.exp(), log_tau.exp());
    let unphysical = points
        .iter()
        .any(|p| (2.0 * PI * p.frequency_hz).powi(2) * tau - a * p.kd_a_s_per_rad <= 0.0);
    if unphysical {
        return f64::INFINITY;
    }
    points
        .iter()
        .zip(sigma)
        .map(|(p, s)| {
            let f = predicted_frequency_hz(a, tau, p.kp_a_per_rad, p.kd_a_s_per_rad);
            ((p.frequency_hz - f) / s).powi(2)
        })
        .sum()
}

/// For a fixed τ, the a that zeroes the eliminated relation in least squares
/// (it is linear in a): a starting point for the frequency fit.
fn best_a_for(points: &[MeasuredPoint], tau: f64) -> f64 {
    let (mut gg, mut gh) = (0.0, 0.0);
    for p in points {
        let w = (2.0 * PI * p.frequency_hz).powi(2);
        let g = p.kp_a_per_rad / w + p.kd_a_s_per_rad * tau;
        let h = 1.0 + w * tau * tau;
        gg += g * g;
        gh += g * h;
    }
    gh / gg
}

/// Fits τ_T and k_T/J to the points (see the module docs).
pub fn identify(
    points: &[MeasuredPoint],
    options: &IdentifyOptions,
) -> Result<Identification, IdentifyError> {
    validate(points, options)?;
    let n = points.len();
    let sigma: Vec<f64> = points
        .iter()
        .map(|p| {
            p.frequency_std_hz
                .unwrap_or(options.assumed_frequency_rel_std * p.frequency_hz)
        })
        .collect();
    let all_given = points.iter().all(|p| p.frequency_std_hz.is_some());

    let minima = search(points, &sigma);
    let best = best_minimum(&minima)?;
    let alternatives: Vec<Alternative> = minima[1..]
        .iter()
        .filter(|m| m.log_tau.exp() >= 1e-5)
        .map(|m| Alternative {
            tau_t_s: m.log_tau.exp(),
            k_t_over_j: m.log_a.exp(),
            chi_square: m.chi_square,
        })
        .collect();
    let (a, tau) = (best.log_a.exp(), best.log_tau.exp());
    let cov = covariance(points, &sigma, &best, all_given)?;
    let estimate = |value: f64, log_std: f64, unit: &str| Estimate {
        value,
        std: value * log_std,
        low: value * (-cov.coverage * log_std).exp(),
        high: value * (cov.coverage * log_std).exp(),
        unit: unit.to_string(),
    };
    let (sa, st) = (cov.matrix[0][0].sqrt(), cov.matrix[1][1].sqrt());

    let eq30 = fit_eq30(points, &sigma);
    let fits = point_fits(points, &sigma, a, tau, &eq30);
    let method = if n == 2 {
        FitMethod::ExactSolve
    } else {
        FitMethod::LeastSquares
    };
    let sensitivity = (n == 2)
        .then(|| exact_sensitivity(points, a, tau))
        .flatten();
    if n == 2 {
        check_exact_solve(&fits)?;
    }
    let tau_estimate = estimate(tau, st, "s");
    let lambda = Estimate {
        value: 1.0 / tau,
        std: st / tau,
        low: 1.0 / tau_estimate.high,
        high: 1.0 / tau_estimate.low,
        unit: "1/s".into(),
    };
    Ok(Identification {
        method,
        tau_t_s: tau_estimate,
        k_t_over_j: estimate(a, sa, "1/(A·s²)"),
        lambda_per_s: lambda,
        correlation: cov.matrix[0][1] / (sa * st),
        uncertainty_source: cov.source,
        chi_square: best.chi_square,
        degrees_of_freedom: cov.degrees_of_freedom,
        covariance_scale: cov.scale,
        points: fits,
        sensitivity,
        alternatives,
        eq30,
    })
}

/// A local minimum of the fit's cost, in (ln a, ln τ).
#[derive(Debug, Clone, Copy)]
struct Minimum {
    /// ln(k_T/J), k_T/J in 1/(A·s²).
    log_a: f64,
    /// ln τ_T, τ_T in s.
    log_tau: f64,
    /// Σ(residual/std)² there.
    chi_square: f64,
}

/// The global search: the cost profile over τ (1 µs .. 100 s, with the best
/// of a few candidate a for each), then Levenberg–Marquardt from every local
/// minimum of the profile. Once kd > 0 the relation can have two branches
/// that fit about equally; every distinct minimum is kept, lowest cost
/// first, ties (exact solves) to the smaller τ.
fn search(points: &[MeasuredPoint], sigma: &[f64]) -> Vec<Minimum> {
    let grid: Vec<(f64, f64, f64)> = (0..=400)
        .map(|k| {
            let tau = 1e-6 * (TAU_SEARCH_MAX_S / 1e-6).powf(k as f64 / 400.0);
            let (c, a) = profile(points, sigma, tau);
            (tau, a, c)
        })
        .collect();
    let mut minima: Vec<Minimum> = Vec::new();
    for k in 0..grid.len() {
        let c = grid[k].2;
        let left = k == 0 || grid[k - 1].2 >= c;
        let right = k + 1 == grid.len() || grid[k + 1].2 > c;
        if c.is_finite() && left && right {
            let m = refine(points, sigma, grid[k].1.ln(), grid[k].0.ln());
            let duplicate = minima
                .iter()
                .any(|o| (o.log_tau - m.log_tau).abs() < 1e-6 && (o.log_a - m.log_a).abs() < 1e-6);
            if !duplicate {
                minima.push(m);
            }
        }
    }
    minima.sort_by(|x, y| {
        let tie = 1e-12 * (1.0 + x.chi_square.min(y.chi_square));
        if (x.chi_square - y.chi_square).abs() <= tie {
            x.log_tau.total_cmp(&y.log_tau)
        } else {
            x.chi_square.total_cmp(&y.chi_square)
        }
    });
    minima
}

/// The best minimum, refused when there is none or its τ_T runs to 0 or ∞.
fn best_minimum(minima: &[Minimum]) -> Result<Minimum, IdentifyError> {
    let Some(&best) = minima.first() else {
        return Err(IdentifyError::NotIdentifiable {
            reason: "no positive k_T/J with positive damping at every point fits for any τ_T"
                .into(),
        });
    };
    let tau = best.log_tau.exp();
    if tau < 1e-5 {
        return Err(IdentifyError::NotIdentifiable {
            reason: format!(
                "the best fit runs to τ_T → 0 ({tau:.2e} s): the frequencies grow at least as fast \
                 as √kp, which the corrected relations allow only with τ_T = 0"
            ),
        });
    }

    if tau > TAU_SEARCH_MAX_S / 2.0 {
        return Err(IdentifyError::NotIdentifiable {
            reason: format!(
                "the best fit runs to τ_T → ∞ ({tau:.3e} s): the frequencies grow too slowly with \
                 the gains (at kd = 0, no faster than kp^(1/4), which the corrected relations \
                 reach only as τ_T → ∞)"
            ),
        });
    }
    Ok(best)
}

/// The covariance of (ln a, ln τ) at the best fit and how it was scaled.
struct Covariance {
    /// Scaled covariance matrix, rows (ln a, ln τ).
    matrix: [[f64; 2]; 2],
    /// Where the frequency uncertainties came from.
    source: UncertaintySource,
    /// Factor applied to (JᵀWJ)⁻¹.
    scale: f64,
    /// n − 2.
    degrees_of_freedom: usize,
    /// Half-width of the 95 % interval in standard deviations.
    coverage: f64,
}

/// The covariance at `best`; refused when the fit is singular.
fn covariance(
    points: &[MeasuredPoint],
    sigma: &[f64],
    best: &Minimum,
    all_given: bool,
) -> Result<Covariance, IdentifyError> {
    let (jtj, _) = normal_equations(points, sigma, best.log_a, best.log_tau);
    let dof = points.len() - 2;
    // Given uncertainties that the residuals contradict (χ²/dof > 1) are
    // scaled up by χ²/dof (the Birge ratio squared), never down.
    let (source, scale) = if all_given {
        let birge = if dof > 0 {
            best.chi_square / dof as f64
        } else {
            1.0
        };
        (UncertaintySource::Given, birge.max(1.0))
    } else if dof == 0 {
        (UncertaintySource::Assumed, 1.0)
    } else {
        (UncertaintySource::Residuals, best.chi_square / dof as f64)
    };
    let det = jtj[0][0] * jtj[1][1] - jtj[0][1] * jtj[1][0];
    if det <= 0.0 || det.is_nan() {
        return Err(IdentifyError::NotIdentifiable {
            reason: "the points do not separate τ_T from k_T/J (singular fit)".into(),
        });
    }
    let matrix = [
        [jtj[1][1] / det * scale, -jtj[0][1] / det * scale],
        [-jtj[1][0] / det * scale, jtj[0][0] / det * scale],
    ];
    let coverage = if source == UncertaintySource::Residuals || scale > 1.0 {
        student_t_975(dof)
    } else {
        1.959_964
    };
    Ok(Covariance {
        matrix,
        source,
        scale,
        degrees_of_freedom: dof,
        coverage,
    })
}

/// The fit at each point under the identified a (1/(A·s²)) and τ (s).
fn point_fits(
    points: &[MeasuredPoint],
    sigma: &[f64],
    a: f64,
    tau: f64,
    eq30: &Eq30Fit,
) -> Vec<PointFit> {
    points
        .iter()
        .zip(sigma)
        .map(|(p, &s)| {
            let f = predicted_frequency_hz(a, tau, p.kp_a_per_rad, p.kd_a_s_per_rad);
            let w = (2.0 * PI * p.frequency_hz).powi(2);
            PointFit {
                kp_a_per_rad: p.kp_a_per_rad,
                kd_a_s_per_rad: p.kd_a_s_per_rad,
                frequency_hz: p.frequency_hz,
                frequency_std_hz: s,
                predicted_frequency_hz: f,
                residual_hz: p.frequency_hz - f,
                damping_over_inertia_per_s: w * tau - a * p.kd_a_s_per_rad,
                eq30_frequency_hz: (eq30.k_t_over_j * p.kp_a_per_rad).sqrt() / (2.0 * PI),
            }
        })
        .collect()
}

/// An exact solve (two points) must reproduce both frequencies.
fn check_exact_solve(fits: &[PointFit]) -> Result<(), IdentifyError> {
    let worst = fits
        .iter()
        .map(|f| (f.residual_hz / f.frequency_hz).abs())
        .fold(0.0, f64::max);
    if worst > 1e-9 {
        return Err(IdentifyError::NotIdentifiable {
            reason: format!(
                "no (τ_T > 0, k_T/J > 0) satisfies both points (closest misses by {:.3} %)",
                100.0 * worst
            ),
        });
    }
    Ok(())
}

/// min over a few candidate a of the cost at τ, and that a.
fn profile(points: &[MeasuredPoint], sigma: &[f64], tau: f64) -> (f64, f64) {
    let exact = points.iter().map(|p| {
        let w = (2.0 * PI * p.frequency_hz).powi(2);
        w * (1.0 + w * tau * tau) / (p.kp_a_per_rad + p.kd_a_s_per_rad * tau * w)
    });
    exact
        .chain(std::iter::once(best_a_for(points, tau)))
        .filter(|a| *a > 0.0 && a.is_finite())
        .map(|a| (cost(points, sigma, a.ln(), tau.ln()), a))
        .fold((f64::INFINITY, 1.0), |m, c| if c.0 < m.0 { c } else { m })
}

/// Levenberg–Marquardt in (ln a, ln τ) from a start; returns the end and its cost.
fn refine(points: &[MeasuredPoint], sigma: &[f64], log_a: f64, log_tau: f64) -> Minimum {
    let (mut log_a, mut log_tau) = (log_a, log_tau);
    let mut best = cost(points, sigma, log_a, log_tau);
    let mut damping = 1e-3;
    for _ in 0..200 {
        let (jtj, jtr) = normal_equations(points, sigma, log_a, log_tau);
        let m = [
            [jtj[0][0] * (1.0 + damping), jtj[0][1]],
            [jtj[1][0], jtj[1][1] * (1.0 + damping)],
        ];
        let Some(step) = solve2(m, jtr) else { break };
        let (na, nt) = (log_a + step[0], log_tau + step[1]);
        let c = cost(points, sigma, na, nt);
        if c < best {
            let small = step[0].abs() < 1e-13 && step[1].abs() < 1e-13;
            (log_a, log_tau, best) = (na, nt, c);
            damping = (damping * 0.3).max(1e-12);
            if small || best == 0.0 {
                break;
            }
        } else {
            damping *= 10.0;
            if damping > 1e12 {
                break;
            }
        }
    }
    Minimum {
        log_a,
        log_tau,
        chi_square: best,
    }
}

/// JᵀWJ and −JᵀWr in (ln a, ln τ).
fn normal_equations(
    points: &[MeasuredPoint],
    sigma: &[f64],
    log_a: f64,
    log_tau: f64,
) -> ([[f64; 2]; 2], [f64; 2]) {
    let (mut jtj, mut jtr) = ([[0.0; 2]; 2], [0.0; 2]);
    let (a, tau) = (log_a.exp(), log_tau.exp());
    for (p, s) in points.iter().zip(sigma) {
        let (f, g) = frequency_and_gradient(a, tau, p);
        let r = (p.frequency_hz - f) / s;
        let g = [g[0] / s, g[1] / s];
        for i in 0..2 {
            jtr[i] += g[i] * r;
            for j in 0..2 {
                jtj[i][j] += g[i] * g[j];
            }
        }
    }
    (jtj, jtr)
}

fn solve2(m: [[f64; 2]; 2], r: [f64; 2]) -> Option<[f64; 2]> {
    let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
    (det != 0.0 && det.is_finite()).then(|| {
        [
            (m[1][1] * r[0] - m[0][1] * r[1]) / det,
            (m[0][0] * r[1] - m[1][0] * r[0]) / det,
        ]
    })
}

/// d(a, τ)/d(f1, f2) = (∂f/∂(a, τ))⁻¹ at an exact solution.
fn exact_sensitivity(points: &[MeasuredPoint], a: f64, tau: f64) -> Option<Vec<Sensitivity>> {
    let rows: Vec<[f64; 2]> = points
        .iter()
        .map(|p| {
            let (_, g) = frequency_and_gradient(a, tau, p);
            [g[0] / a, g[1] / tau]
        })
        .collect();
    let det = rows[0][0] * rows[1][1] - rows[0][1] * rows[1][0];
    if det == 0.0 || !det.is_finite() {
        return None;
    }
    let inv = [
        [rows[1][1] / det, -rows[0][1] / det],
        [-rows[1][0] / det, rows[0][0] / det],
    ];
    Some(
        (0..2)
            .map(|i| Sensitivity {
                dtau_t_dfrequency_s_per_hz: inv[1][i],
                tau_t_elasticity: inv[1][i] * points[i].frequency_hz / tau,
                dk_t_over_j_dfrequency: inv[0][i],
            })
            .collect(),
    )
}

/// Eq. 30: f = √(a·kp)/(2π), a fitted in weighted least squares (closed
/// form in √a), and the exponent of f ∝ kp^n over the kd = 0 points.
fn fit_eq30(points: &[MeasuredPoint], sigma: &[f64]) -> Eq30Fit {
    let (mut num, mut den) = (0.0, 0.0);
    for (p, s) in points.iter().zip(sigma) {
        num += p.frequency_hz * p.kp_a_per_rad.sqrt() / (s * s);
        den += p.kp_a_per_rad / (s * s);
    }
    let c = num / den;
    let a = (2.0 * PI * c).powi(2);
    let rms = (points
        .iter()
        .map(|p| (p.frequency_hz - c * p.kp_a_per_rad.sqrt()).powi(2))
        .sum::<f64>()
        / points.len() as f64)
        .sqrt();
    let free: Vec<(f64, f64)> = points
        .iter()
        .filter(|p| p.kd_a_s_per_rad == 0.0)
        .map(|p| (p.kp_a_per_rad.ln(), p.frequency_hz.ln()))
        .collect();
    let m = free.len() as f64;
    let xm = free.iter().map(|v| v.0).sum::<f64>() / m;
    let ym = free.iter().map(|v| v.1).sum::<f64>() / m;
    let sxx: f64 = free.iter().map(|v| (v.0 - xm).powi(2)).sum();
    let sxy: f64 = free.iter().map(|v| (v.0 - xm) * (v.1 - ym)).sum();
    Eq30Fit {
        k_t_over_j: a,
        frequency_exponent: (free.len() >= 2 && sxx > 0.0).then(|| sxy / sxx),
        residual_rms_hz: rms,
    }
}

/// The 97.5 % quantile of Student's t with `dof` degrees of freedom (table
/// to 30, then the first Cornish–Fisher term about the normal quantile).
pub(crate) fn student_t_975(dof: usize) -> f64 {
    const TABLE: [f64; 30] = [
        12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179, 2.160,
        2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064, 2.060, 2.056,
        2.052, 2.048, 2.045, 2.042,
    ];
    match dof {
        0 => f64::INFINITY,
        1..=30 => TABLE[dof - 1],
        _ => 1.959_964 + 2.372 / dof as f64,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::linear::{Damping, LinearModel};
    use crate::preset::Preset;

    fn point(kp: f64, kd: f64, f: f64) -> MeasuredPoint {
        MeasuredPoint {
            kp_a_per_rad: kp,
            kd_a_s_per_rad: kd,
            frequency_hz: f,
            frequency_std_hz: None,
        }
    }

    /// The eliminated relation against the characteristic polynomial of
    /// `LinearModel` (paper preset): with the predicted ω and B = J(ω²τ − a·kd),
    /// p(jω) must vanish in both its real and imaginary parts.
    #[test]
    fn predicted_cycle_is_a_root_of_the_linear_model_polynomial() {
        let model = Preset::paper().model().unwrap();
        let lin = LinearModel::new(&model, Damping::Fluid).unwrap();
        let (j, tau, kt) = (lin.inertia_kg_m2, lin.tau_t_s, lin.k_t_n_m_per_a);
        for (kp, kd) in [(0.5, 0.0), (0.5, 0.01), (2.0, 0.3), (30.0, 3.0)] {
            let f = predicted_frequency_hz(kt / j, tau, kp, kd);
            let w = 2.0 * PI * f;
            let b = j * (w * w * tau - kt / j * kd);
            let [a3, a2, a1, a0] = lin.characteristic_polynomial(kp, kd, b);
            let re = a0 - a2 * w * w;
            let im = a1 * w - a3 * w.powi(3);
            assert!(re.abs() < 1e-12 * a0, "kp {kp} kd {kd}: Re p(jω) = {re}");
            assert!(
                im.abs() < 1e-12 * a1 * w,
                "kp {kp} kd {kd}: Im p(jω) = {im}"
            );
            // ω² = k_T·kp/(J + Bτ) directly (model.md §7, first form).
            assert!((w * w / (kt * kp / (j + b * tau)) - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn exact_solve_recovers_parameters_from_exact_frequencies() {
        let (a, tau) = (116.2, 0.13);
        let pts = [(0.8, 0.0), (3.0, 0.0)]
            .map(|(kp, kd)| point(kp, kd, predicted_frequency_hz(a, tau, kp, kd)));
        let id = identify(&pts, &IdentifyOptions::default()).unwrap();
        assert_eq!(id.method, FitMethod::ExactSolve);
        assert!((id.tau_t_s.value / tau - 1.0).abs() < 1e-8, "{id:?}");
        assert!((id.k_t_over_j.value / a - 1.0).abs() < 1e-8, "{id:?}");
        // The sensitivity against a finite difference of the solve.
        let s = id.sensitivity.as_ref().unwrap();
        let h = 1e-6 * pts[1].frequency_hz;
        let mut bumped = pts;
        bumped[1].frequency_hz += h;
        let id2 = identify(&bumped, &IdentifyOptions::default()).unwrap();
        let fd = (id2.tau_t_s.value - id.tau_t_s.value) / h;
        assert!(
            (fd / s[1].dtau_t_dfrequency_s_per_hz - 1.0).abs() < 1e-3,
            "{fd} {s:?}"
        );
    }

    #[test]
    fn a_second_exact_branch_is_reported() {
        // With kd > 0 two (τ, a) can satisfy both points exactly.
        let (a, tau) = (116.2, 0.13);
        let pts = [(0.8, 0.02), (3.0, 0.2)]
            .map(|(kp, kd)| point(kp, kd, predicted_frequency_hz(a, tau, kp, kd)));
        let id = identify(&pts, &IdentifyOptions::default()).unwrap();
        let taus: Vec<f64> = std::iter::once(id.tau_t_s.value)
            .chain(id.alternatives.iter().map(|alt| alt.tau_t_s))
            .collect();
        assert!(taus.len() >= 2, "{taus:?}");
        assert!(
            taus.iter().any(|t| (t / tau - 1.0).abs() < 1e-6),
            "{taus:?}"
        );
    }

    #[test]
    fn least_squares_recovers_parameters_and_covers_them() {
        let (a, tau) = (3.2, 1.0 / 7.69);
        let gains = [
            (5.0, 0.5),
            (9.0, 1.0),
            (17.0, 2.0),
            (25.0, 3.0),
            (33.0, 4.0),
        ];
        // Deterministic ±0.1 % perturbations.
        let wiggle = [1e-3, -1e-3, 5e-4, -5e-4, 0.0];
        let pts: Vec<MeasuredPoint> = gains
            .iter()
            .zip(wiggle)
            .map(|(&(kp, kd), e)| point(kp, kd, predicted_frequency_hz(a, tau, kp, kd) * (1.0 + e)))
            .collect();
        let id = identify(&pts, &IdentifyOptions::default()).unwrap();
        assert_eq!(id.uncertainty_source, UncertaintySource::Residuals);
        assert!(
            id.tau_t_s.low < tau && tau < id.tau_t_s.high,
            "{:?}",
            id.tau_t_s
        );
        assert!(
            (id.tau_t_s.value / tau - 1.0).abs() < 0.05,
            "{:?}",
            id.tau_t_s
        );
    }

    #[test]
    fn frequencies_growing_as_sqrt_kp_have_no_tau() {
        let pts = [point(1.0, 0.0, 1.0), point(2.0, 0.0, 2f64.sqrt() * 1.01)];
        assert!(matches!(
            identify(&pts, &IdentifyOptions::default()),
            Err(IdentifyError::NotIdentifiable { .. })
        ));
        // f ∝ kp^0.24 at kd = 0: slower than any finite τ_T allows (kp^(1/4)).
        let slow = [point(1.0, 0.0, 1.0), point(2.0, 0.0, 2f64.powf(0.24))];
        assert!(matches!(
            identify(&slow, &IdentifyOptions::default()),
            Err(IdentifyError::NotIdentifiable { .. })
        ));
        assert!(matches!(
            identify(&[point(1.0, 0.0, 1.0)], &IdentifyOptions::default()),
            Err(IdentifyError::TooFewPoints { count: 1 })
        ));
        assert!(matches!(
            identify(
                &[point(1.0, 0.0, 1.0), point(-1.0, 0.0, 1.0)],
                &IdentifyOptions::default()
            ),
            Err(IdentifyError::InvalidPoint { index: 1, .. })
        ));
    }
}
