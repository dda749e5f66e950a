//! The fitted model's limit cycles along kp: the exact orbit of the fitted
//! preset at each measured kd over the measured kp range (±20 %), the
//! lines of `mrlc fit --out`'s figure.

use crate::fit::Fit;
use crate::orbit::{find_orbit, ShootingOptions};
use rayon::prelude::*;
use serde::Serialize;

/// Orbits per curve, over 0.8 × the smallest to 1.2 × the largest measured kp.
const CURVE_POINTS: usize = 33;

/// The fitted model's orbit at one kp.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct FittedOrbit {
    /// kp, A/rad.
    pub kp_a_per_rad: f64,
    /// The orbit's frequency, Hz.
    pub frequency_hz: f64,
    /// The orbit's amplitude, rad.
    pub amplitude_rad: f64,
}

/// The fitted model's orbits along kp at one kd.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FittedCurve {
    /// kd, A·s/rad (one of the measured points').
    pub kd_a_s_per_rad: f64,
    /// The orbits found, by increasing kp (a kp without an orbit is left out).
    pub points: Vec<FittedOrbit>,
}

/// One curve per distinct measured kd, in increasing kd; the orbits are
/// found in parallel on the global pool, in kp order whatever the schedule.
pub fn fitted_curves(fit: &Fit) -> Vec<FittedCurve> {
    let mut kds: Vec<f64> = fit.points.iter().map(|p| p.kd_a_s_per_rad).collect();
    kds.sort_by(f64::total_cmp);
    kds.dedup();
    let kps = fit.points.iter().map(|p| p.kp_a_per_rad);
    let (lo, hi) = kps.fold((f64::INFINITY, 0f64), |(l, h), k| (l.min(k), h.max(k)));
    let (lo, hi) = (0.8 * lo, 1.2 * hi);
    let last = (CURVE_POINTS - 1) as f64;
    kds.iter()
        .map(|&kd| {
            let points = (0..CURVE_POINTS)
                .into_par_iter()
                .filter_map(|i| {
                    let kp = lo + (hi - lo) * i as f64 / last;
                    let model = fit.preset.with_gains(kp, kd).ok()?.model().ok()?;
                    let o = find_orbit(&model, &ShootingOptions::default()).ok()?;
                    Some(FittedOrbit {
                        kp_a_per_rad: kp,
                        frequency_hz: o.frequency_hz,
                        amplitude_rad: o.amplitude_rad,
                    })
                })
                .collect();
            FittedCurve {
                kd_a_s_per_rad: kd,
                points,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fit::{fit, FitOptions, FitPoint};
    use crate::preset::{Key, Preset};

    #[test]
    fn the_curve_passes_through_the_fitted_orbits_at_the_measured_gains() {
        let keys: Vec<Key> = ["magnetic.lambda_per_s", "magnetic.c_per_m_s"]
            .iter()
            .map(|k| k.parse().unwrap())
            .collect();
        let fitted = fit(
            &Preset::paper(),
            &keys,
            &FitPoint::paper(),
            &FitOptions::default(),
        )
        .unwrap();
        let curves = fitted_curves(&fitted);
        // Fig. 13's points are both at kd = 0: one curve, from 0.8 to 2.4 A/rad.
        assert_eq!(curves.len(), 1);
        let points = &curves[0].points;
        assert!((points[0].kp_a_per_rad - 0.8).abs() < 1e-12);
        assert!(points
            .windows(2)
            .all(|w| w[0].kp_a_per_rad < w[1].kp_a_per_rad));
        // kp = 1 is the 4th step of 0.05 A/rad: the fitted orbit's frequency there.
        let at_1 = points
            .iter()
            .find(|p| (p.kp_a_per_rad - 1.0).abs() < 1e-9)
            .unwrap();
        let measured = &fitted.points[0];
        assert!((at_1.frequency_hz / measured.fitted_frequency_hz - 1.0).abs() < 1e-6);
    }
}
