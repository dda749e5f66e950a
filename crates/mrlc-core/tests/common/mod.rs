//! Helpers the integration tests share.

use nalgebra::Complex;

/// Each of `a` has a partner in `b` within `tolerance` relative to its size
/// (and the two have as many eigenvalues).
pub fn same_spectrum(a: &[Complex<f64>], b: &[Complex<f64>], tolerance: f64) -> Result<(), String> {
    if a.len() != b.len() {
        return Err(format!(
            "{} vs {} eigenvalues: {a:?} vs {b:?}",
            a.len(),
            b.len()
        ));
    }
    for x in a {
        let nearest = b
            .iter()
            .map(|y| (x - y).norm())
            .fold(f64::INFINITY, f64::min);
        if nearest > tolerance * x.norm().max(1.0) {
            return Err(format!(
                "{x} has no partner within {tolerance}: {a:?} vs {b:?}"
            ));
        }
    }
    Ok(())
}
