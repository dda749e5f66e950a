//! What the data say about the free keys: singular values of the weighted
//! Jacobian (identifiability), the covariance of the log-parameters, and
//! from it each key's standard deviation, 95 % interval and correlations.

use super::{FitError, FitOptions};
use crate::measure::identify::{student_t_975, UncertaintySource};
use crate::preset::Key;
use nalgebra::{DMatrix, DVector};

/// Singular values of the weighted Jacobian J (columns: ∂r/∂ln v), largest
/// first, and the right singular vector of the smallest.
pub(crate) fn singular_values(j: &DMatrix<f64>) -> (Vec<f64>, DVector<f64>) {
    let svd = j.clone().svd(false, true);
    let mut order: Vec<usize> = (0..svd.singular_values.len()).collect();
    order.sort_by(|&a, &b| svd.singular_values[b].total_cmp(&svd.singular_values[a]));
    let values = order.iter().map(|&k| svd.singular_values[k]).collect();
    let v_t = svd.v_t.expect("asked for V");
    let weakest = v_t
        .row(*order.last().expect("at least one key"))
        .transpose();
    (values, weakest)
}

/// Refuses a fit the data cannot determine: more free keys than measured
/// values, or a direction of the keys (the weakest singular vector) that
/// moves no residual.
pub(crate) fn check_identifiable(
    keys: &[Key],
    data_count: usize,
    j: &DMatrix<f64>,
    options: &FitOptions,
) -> Result<Vec<f64>, FitError> {
    if keys.len() > data_count {
        return Err(FitError::NotIdentifiable {
            reason: format!(
                "{} free keys from {} measured values: at most {} keys can be determined",
                keys.len(),
                data_count,
                data_count
            ),
        });
    }
    let (values, weakest) = singular_values(j);
    let largest = values[0];
    let smallest = *values.last().expect("at least one key");
    let full_rank = smallest > options.rank_tolerance * largest; // false for NaN
    if !full_rank {
        let involved: Vec<String> = keys
            .iter()
            .zip(weakest.iter())
            .filter(|(_, c)| c.abs() > 0.2)
            .map(|(k, c)| format!("{k} ({c:+.2})"))
            .collect();
        return Err(FitError::NotIdentifiable {
            reason: format!(
                "the data do not determine the combination {} of ln-values: singular values {:.3e} / {:.3e} \
                 = {:.1e} < {:.0e} (the measured values do not change when these keys move together); \
                 free fewer keys or add points at other gains",
                involved.join(" "),
                smallest,
                largest,
                smallest / largest,
                options.rank_tolerance
            ),
        });
    }
    Ok(values)
}

/// The covariance of the log-parameters and how it was scaled.
pub(crate) struct Covariance {
    pub matrix: DMatrix<f64>,
    pub scale: f64,
    pub source: UncertaintySource,
    /// The half-width multiplier of a 95 % interval (1.96, or Student's t
    /// when the scale came from the residuals).
    pub quantile: f64,
}

/// (JᵀJ)⁻¹ of the weighted Jacobian, scaled as `identify` does
/// (docs/measurement.md §3): by max(1, χ²/dof) when every value carried its
/// own σ, by χ²/dof when some σ were assumed and there are residual degrees
/// of freedom, else not at all.
pub(crate) fn covariance(
    j: &DMatrix<f64>,
    cost: f64,
    all_given: bool,
) -> Result<Covariance, FitError> {
    let dof = j.nrows().saturating_sub(j.ncols());
    let information = j.transpose() * j;
    let inverse = information
        .clone()
        .cholesky()
        .map(|c| c.inverse())
        .ok_or_else(|| FitError::NotIdentifiable {
            reason: "the information matrix JᵀJ is singular at the fitted values".into(),
        })?;
    let birge = if dof > 0 { cost / dof as f64 } else { 1.0 };
    let (scale, source) = match (all_given, dof) {
        (true, _) => (birge.max(1.0), UncertaintySource::Given),
        (false, 0) => (1.0, UncertaintySource::Assumed),
        (false, _) => (birge, UncertaintySource::Residuals),
    };
    let scaled = scale > 1.0 || source == UncertaintySource::Residuals;
    let quantile = if scaled {
        student_t_975(dof)
    } else {
        1.959_964
    };
    Ok(Covariance {
        matrix: inverse * scale,
        scale,
        source,
        quantile,
    })
}

/// Correlations from a covariance matrix.
pub(crate) fn correlations(c: &DMatrix<f64>) -> Vec<Vec<f64>> {
    let n = c.nrows();
    (0..n)
        .map(|a| {
            (0..n)
                .map(|b| c[(a, b)] / (c[(a, a)] * c[(b, b)]).sqrt())
                .collect()
        })
        .collect()
}
