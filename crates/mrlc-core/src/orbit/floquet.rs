//! Floquet multipliers: the eigenvalues of the monodromy matrix
//! M = ∂φ_T(x*)/∂x of one period of the orbit through x*.
//!
//! For a periodic orbit of an autonomous system one multiplier is exactly 1
//! (M maps the flow direction f(x*) to itself); the other N − 1 are those
//! of the Poincaré return map on Σ. The orbit is (linearly, orbitally)
//! stable when those lie inside the unit circle. How close the computed
//! trivial multiplier is to 1 measures the accuracy of M.
//!
//! The eigenvalues come from nalgebra's real Schur decomposition
//! (`docs/decisions/0002-eigenvalues-nalgebra.md`).

use super::OrbitError;
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// One multiplier μ = re + j·im.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Multiplier {
    /// Real part.
    pub re: f64,
    /// Imaginary part.
    pub im: f64,
}

impl Multiplier {
    /// |μ|.
    pub fn modulus(&self) -> f64 {
        self.re.hypot(self.im)
    }

    /// |μ − 1|.
    pub fn distance_to_one(&self) -> f64 {
        (self.re - 1.0).hypot(self.im)
    }
}

/// Distance from the unit circle within which a non-trivial multiplier is
/// counted as on it: the accuracy of the computed multipliers (the trivial
/// one is measured to be within 1e-8 of 1 on the paper's branches;
/// `docs/orbits.md`).
pub const NEUTRAL_BAND: f64 = 1e-6;

/// What the non-trivial multipliers say about the orbit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Stability {
    /// All inside the unit circle (by more than [`NEUTRAL_BAND`]).
    Stable,
    /// One or more outside it (by more than [`NEUTRAL_BAND`]).
    Unstable,
    /// The largest on the unit circle within [`NEUTRAL_BAND`]: a fold, a
    /// bifurcation, or a family of orbits such as the linear centre at the
    /// loss of stability of the equilibrium.
    Neutral,
}

/// The multipliers of an orbit and what they say.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Floquet {
    /// All N multipliers, by decreasing modulus.
    pub multipliers: Vec<Multiplier>,
    /// Index (in `multipliers`) of the trivial one, the one nearest 1.
    pub trivial_index: usize,
    /// |μ_trivial − 1|: the accuracy check of the monodromy matrix.
    pub trivial_multiplier_error: f64,
    /// Largest modulus of the others.
    pub max_nontrivial_modulus: f64,
    /// Stability from the non-trivial multipliers' moduli.
    pub stability: Stability,
}

impl Floquet {
    /// `stability == Stable`.
    pub fn stable(&self) -> bool {
        self.stability == Stability::Stable
    }
}

fn sorted(mut values: Vec<Multiplier>) -> Vec<Multiplier> {
    values.sort_by(|a, b| b.modulus().total_cmp(&a.modulus()));
    values
}

/// Complex eigenvalues as multipliers, by decreasing modulus.
fn by_modulus(eigenvalues: &[nalgebra::Complex<f64>]) -> Vec<Multiplier> {
    sorted(
        eigenvalues
            .iter()
            .map(|z| Multiplier { re: z.re, im: z.im })
            .collect(),
    )
}

/// Eigenvalues of a square real matrix, by decreasing modulus.
pub fn eigenvalues(m: &DMatrix<f64>) -> Result<Vec<Multiplier>, OrbitError> {
    let schur = nalgebra::linalg::Schur::try_new(m.clone(), f64::EPSILON, 10_000)
        .ok_or(OrbitError::Eigenvalues)?;
    Ok(by_modulus(schur.complex_eigenvalues().as_slice()))
}

/// The multipliers of a monodromy matrix and the stability verdict.
pub fn floquet(monodromy: &DMatrix<f64>) -> Result<Floquet, OrbitError> {
    let multipliers = eigenvalues(monodromy)?;
    let trivial_index = (0..multipliers.len())
        .min_by(|&a, &b| {
            multipliers[a]
                .distance_to_one()
                .total_cmp(&multipliers[b].distance_to_one())
        })
        .unwrap_or(0);
    let max_nontrivial_modulus = multipliers
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != trivial_index)
        .map(|(_, m)| m.modulus())
        .fold(0.0, f64::max);
    let stability = if (max_nontrivial_modulus - 1.0).abs() <= NEUTRAL_BAND {
        Stability::Neutral
    } else if max_nontrivial_modulus < 1.0 {
        Stability::Stable
    } else {
        Stability::Unstable
    };
    Ok(Floquet {
        trivial_multiplier_error: multipliers[trivial_index].distance_to_one(),
        stability,
        max_nontrivial_modulus,
        trivial_index,
        multipliers,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_abs_diff_eq;

    fn rows(m: [[f64; 4]; 4]) -> DMatrix<f64> {
        DMatrix::from_fn(4, 4, |r, c| m[r][c])
    }

    /// A rotation by φ scaled by r has eigenvalues r·e^{±jφ}; block-diagonal
    /// with 1 and 0.25 (a case checked by hand).
    #[test]
    fn eigenvalues_of_a_block_diagonal_matrix() {
        let (r, phi) = (0.8_f64, 0.7_f64);
        let (c, s) = (r * phi.cos(), r * phi.sin());
        let m = [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, c, -s, 0.0],
            [0.0, s, c, 0.0],
            [0.0, 0.0, 0.0, 0.25],
        ];
        let f = floquet(&rows(m)).unwrap();
        assert_abs_diff_eq!(f.trivial_multiplier_error, 0.0, epsilon = 1e-14);
        assert_abs_diff_eq!(f.max_nontrivial_modulus, 0.8, epsilon = 1e-14);
        assert!(f.stable());
        let complex: Vec<_> = f.multipliers.iter().filter(|m| m.im != 0.0).collect();
        assert_eq!(complex.len(), 2);
        assert_abs_diff_eq!(complex[0].im.abs(), s, epsilon = 1e-14);
        assert_abs_diff_eq!(f.multipliers[3].re, 0.25, epsilon = 1e-14);
    }

    #[test]
    fn a_multiplier_outside_the_circle_is_unstable() {
        let m = [
            [1.0, 0.0, 0.0, 0.0],
            [0.0, 1.5, 0.0, 0.0],
            [0.0, 0.0, 0.1, 0.0],
            [0.0, 0.0, 0.0, 0.2],
        ];
        let f = floquet(&rows(m)).unwrap();
        assert!(!f.stable());
        assert_eq!(f.stability, Stability::Unstable);
        assert_abs_diff_eq!(f.max_nontrivial_modulus, 1.5, epsilon = 1e-14);
        let mut m = m;
        m[1][1] = 1.0 - 1e-8;
        assert_eq!(floquet(&rows(m)).unwrap().stability, Stability::Neutral);
    }
}
