//! The fit as a least-squares problem: free keys in log-parameters, each
//! measured point's exact orbit (warm-started from the last accepted
//! iterate), weighted residuals, and their Jacobian by central differences
//! of orbits.

use super::{FitError, FitOptions, FitPoint};
use crate::model::{FIELD1, FIELD2};
use crate::numerics::lm::Problem;
use crate::orbit::{find_orbit, refine_orbit, OrbitError, PeriodicOrbit};
use crate::preset::{Key, KeyInfo, Preset, Setting, SettingValue, ValueKind};
use nalgebra::{DMatrix, DVector};
use rayon::prelude::*;

/// The free keys and the preset they act on.
#[derive(Debug, Clone)]
pub struct FreeKeys {
    base: Preset,
    keys: Vec<Key>,
}

impl FreeKeys {
    /// Checks that each key can be fitted: a real, positive value of the
    /// preset (log-parameters), not a gain (each point sets its own), named
    /// once.
    pub fn new(base: &Preset, keys: &[Key]) -> Result<FreeKeys, FitError> {
        if keys.is_empty() {
            return Err(FitError::NoFreeKeys);
        }
        for (i, key) in keys.iter().enumerate() {
            let refuse = |reason: &str| FitError::BadFreeKey {
                key: key.name().to_string(),
                reason: reason.to_string(),
            };
            if key.is_gain() {
                return Err(refuse(
                    "the gains are set by each measured point, they cannot be fitted",
                ));
            }
            if let Key::Value(KeyInfo { kind, .. }) = key {
                if *kind != ValueKind::Real {
                    return Err(refuse("not a real-valued key (a count or a word)"));
                }
            }
            if keys[..i].contains(key) {
                return Err(refuse("named twice"));
            }
            let value = key.get(base)?;
            if !(value > 0.0 && value.is_finite()) {
                return Err(refuse(&format!(
                    "its value {value} is not > 0: the fit works in log-parameters"
                )));
            }
        }
        Ok(FreeKeys {
            base: base.clone(),
            keys: keys.to_vec(),
        })
    }

    /// The keys, in the order given.
    pub fn keys(&self) -> &[Key] {
        &self.keys
    }

    /// The preset the keys start from.
    pub fn base(&self) -> &Preset {
        &self.base
    }

    /// ln of each key's value in the base preset.
    pub fn initial(&self) -> DVector<f64> {
        DVector::from_iterator(
            self.keys.len(),
            self.keys
                .iter()
                .map(|k| k.get(&self.base).map_or(f64::NAN, f64::ln)),
        )
    }

    /// The base preset with the keys set to exp(u), validated.
    pub fn preset(&self, u: &DVector<f64>) -> Result<Preset, FitError> {
        let settings: Vec<Setting> = self
            .keys
            .iter()
            .zip(u.iter())
            .map(|(key, v)| Setting {
                key: key.clone(),
                value: SettingValue::Number(v.exp()),
            })
            .collect();
        Ok(self.base.with_settings(&settings)?)
    }
}

/// A point's fixed point on the section, its fields in equivalent amperes
/// (θ, 0, H1 and H2 divided by the field per ampere, the controller's
/// states), so that it stays a good guess when c or λ changes.
type Warm = Vec<f64>;

/// One point's orbit and its warm start for the next evaluation.
#[derive(Debug, Clone)]
pub(crate) struct PointOrbit {
    pub orbit: PeriodicOrbit,
    pub warm: Warm,
}

/// One evaluation: every point's orbit and the weighted residuals.
#[derive(Debug, Clone)]
pub(crate) struct Eval {
    pub orbits: Vec<PointOrbit>,
    pub residuals: DVector<f64>,
}

/// A measured value the fit matches: which point, which quantity, and its σ.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Datum {
    pub point: usize,
    pub amplitude: bool,
    pub value: f64,
    pub std: f64,
}

/// The exact orbit of `preset` at a point's gains, from a warm start when
/// there is one, else from the warm-up simulation.
pub(crate) fn orbit_at(
    preset: &Preset,
    kp: f64,
    kd: f64,
    warm: Option<&Warm>,
    options: &FitOptions,
) -> Result<PointOrbit, OrbitError> {
    let model = preset.with_gains(kp, kd)?.model()?;
    let per_ampere = model.field_per_ampere();
    let refined = warm.and_then(|w| {
        let mut start = w.clone();
        start[FIELD1] *= per_ampere;
        start[FIELD2] *= per_ampere;
        refine_orbit(&model, &start, &options.shooting).ok()
    });
    let orbit = match refined {
        Some(o) => o,
        None => find_orbit(&model, &options.shooting)?,
    };
    let mut warm = orbit.fixed_point.state();
    warm[FIELD1] /= per_ampere;
    warm[FIELD2] /= per_ampere;
    Ok(PointOrbit { orbit, warm })
}

/// The least-squares problem of a fit.
pub(crate) struct OrbitFit<'a> {
    pub free: &'a FreeKeys,
    pub points: &'a [FitPoint],
    pub data: Vec<Datum>,
    pub options: &'a FitOptions,
}

impl OrbitFit<'_> {
    /// Every point's orbit at u (in parallel; the result is in point order).
    pub fn orbits(
        &self,
        u: &DVector<f64>,
        from: Option<&Eval>,
    ) -> Result<Vec<PointOrbit>, FitError> {
        let preset = self.free.preset(u)?;
        self.points
            .par_iter()
            .enumerate()
            .map(|(i, p)| {
                let warm = from.map(|e| &e.orbits[i].warm);
                orbit_at(
                    &preset,
                    p.kp_a_per_rad,
                    p.kd_a_s_per_rad,
                    warm,
                    self.options,
                )
                .map_err(|e| FitError::no_cycle(i, p, e))
            })
            .collect()
    }

    /// The weighted residuals of these orbits.
    pub fn residuals_of(&self, orbits: &[PointOrbit]) -> DVector<f64> {
        DVector::from_iterator(
            self.data.len(),
            self.data.iter().map(|d| {
                let o = &orbits[d.point].orbit;
                let model = if d.amplitude {
                    o.amplitude_rad
                } else {
                    o.frequency_hz
                };
                (model - d.value) / d.std
            }),
        )
    }
}

impl Problem for OrbitFit<'_> {
    type Eval = Eval;
    type Error = FitError;

    fn evaluate(&self, u: &DVector<f64>, from: Option<&Eval>) -> Result<Eval, FitError> {
        let orbits = self.orbits(u, from)?;
        let residuals = self.residuals_of(&orbits);
        Ok(Eval { orbits, residuals })
    }

    fn residuals(eval: &Eval) -> &DVector<f64> {
        &eval.residuals
    }

    /// Central differences of the orbits, step `difference_step` in each
    /// log-parameter, every orbit warm-started from `at`.
    fn jacobian(&self, u: &DVector<f64>, at: &Eval) -> Result<DMatrix<f64>, FitError> {
        let h = self.options.difference_step;
        let columns: Vec<DVector<f64>> = (0..u.len())
            .into_par_iter()
            .map(|k| {
                let side = |sign: f64| {
                    let mut v = u.clone();
                    v[k] += sign * h;
                    self.orbits(&v, Some(at)).map(|o| self.residuals_of(&o))
                };
                Ok((side(1.0)? - side(-1.0)?) / (2.0 * h))
            })
            .collect::<Result<_, FitError>>()?;
        Ok(DMatrix::from_columns(&columns))
    }
}
