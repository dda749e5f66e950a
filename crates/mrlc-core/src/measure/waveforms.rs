//! A catalogue of periodic waveforms with known amplitude and frequency, for
//! checking [`measure_cycle`](super::measure_cycle) on the cycle shapes a rig
//! records (not only sinusoids) and as regression inputs that tests build
//! instead of storing.
//!
//! Each waveform is a unit shape s(p) of the phase p (in cycles) whose
//! extremes are exactly ±1, so a log x(t) = A·gᶠᵗ·s(f·t + φ) has amplitude A
//! (half its peak-to-peak) at t = 0, frequency f and growth g per period.
//!
//! ```
//! use mrlc_core::measure::waveforms::{Sampling, Shape, Waveform};
//!
//! let w = Waveform::new(Shape::Triangle, 1.0, 1.0, &Sampling::default());
//! assert_eq!(w.time_s.len(), w.position_rad.len());
//! assert!(w.position_rad.iter().all(|x| x.abs() <= 1.0));
//! ```

use std::f64::consts::PI;

/// The shape of one period.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// sin 2πp.
    Sine,
    /// A symmetric triangle (sharp corners).
    Triangle,
    /// A triangle `overdrive` times too tall clipped at ±1: ramps and flat
    /// tops (the rig's velocity-limited swing). Must be ≥ 1.
    Trapezoid {
        /// Gain before clipping (1.5: flat for a third of each period).
        overdrive: f64,
    },
    /// A sinusoid `overdrive` times too tall clipped at ±1.
    ClippedSine {
        /// Gain before clipping.
        overdrive: f64,
    },
    /// A sinusoid that rests at +`level` on its way down and at −`level` on
    /// its way up, each time for `dwell_fraction` of the period (the rest of
    /// the period is the sinusoid, compressed).
    Dwelling {
        /// The resting level, as a fraction of the amplitude, in (0, 1).
        level: f64,
        /// Each rest's share of the period, in (0, 0.5).
        dwell_fraction: f64,
    },
    /// ±1 with instantaneous switches.
    Square,
    /// +1 for `duty` of the period, −1 for the rest, with instantaneous
    /// switches (a pulse train when `duty` is small).
    Rectangle {
        /// The share of the period at +1, in (0, 1).
        duty: f64,
    },
}

impl Shape {
    /// The unit shape at phase `p` (cycles); its extremes are ±1.
    pub fn at(&self, p: f64) -> f64 {
        let p = p.rem_euclid(1.0);
        let triangle = |p: f64| (2.0 / PI) * (2.0 * PI * p).sin().asin();
        match *self {
            Shape::Sine => (2.0 * PI * p).sin(),
            Shape::Triangle => triangle(p),
            Shape::Trapezoid { overdrive } => (overdrive * triangle(p)).clamp(-1.0, 1.0),
            Shape::ClippedSine { overdrive } => (overdrive * (2.0 * PI * p).sin()).clamp(-1.0, 1.0),
            Shape::Dwelling {
                level,
                dwell_fraction: d,
            } => {
                let s = 1.0 - 2.0 * d;
                let a = level.asin();
                // Phases (of the compressed sinusoid's own time) where it
                // meets +level going down and −level going up.
                let down = (PI - a) / (2.0 * PI) * s;
                let up = (2.0 * PI - a) / (2.0 * PI) * s;
                let u = if p < down {
                    p
                } else if p < down + d {
                    return level;
                } else if p < up + d {
                    p - d
                } else if p < up + 2.0 * d {
                    return -level;
                } else {
                    p - 2.0 * d
                };
                (2.0 * PI * u / s).sin()
            }
            Shape::Square => Shape::Rectangle { duty: 0.5 }.at(p),
            Shape::Rectangle { duty } => {
                if p < duty {
                    1.0
                } else {
                    -1.0
                }
            }
        }
    }
}

/// How a waveform is sampled.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sampling {
    /// Samples per second, Hz. Default 1000 (the paper's rig).
    pub rate_hz: f64,
    /// Length of the log, s. Default 20.
    pub duration_s: f64,
    /// Phase at t = 0, cycles. Default 0.0123 (so that no extreme or corner
    /// falls on a sample by construction).
    pub phase: f64,
}

impl Default for Sampling {
    fn default() -> Self {
        Sampling {
            rate_hz: 1000.0,
            duration_s: 20.0,
            phase: 0.0123,
        }
    }
}

/// A sampled log with its known answer.
#[derive(Debug, Clone, PartialEq)]
pub struct Waveform {
    /// The shape.
    pub shape: Shape,
    /// Sample times, s.
    pub time_s: Vec<f64>,
    /// Positions, rad.
    pub position_rad: Vec<f64>,
    /// Half the peak-to-peak at t = 0, rad.
    pub amplitude_rad: f64,
    /// Frequency, Hz.
    pub frequency_hz: f64,
    /// Amplitude ratio per period (1: periodic).
    pub growth_per_period: f64,
}

impl Waveform {
    /// A periodic log of `shape` with amplitude `amplitude_rad` at
    /// `frequency_hz`.
    pub fn new(shape: Shape, amplitude_rad: f64, frequency_hz: f64, sampling: &Sampling) -> Self {
        Waveform::growing(shape, amplitude_rad, frequency_hz, 1.0, sampling)
    }

    /// A log whose amplitude is multiplied by `growth_per_period` every
    /// period (< 1: decaying).
    pub fn growing(
        shape: Shape,
        amplitude_rad: f64,
        frequency_hz: f64,
        growth_per_period: f64,
        sampling: &Sampling,
    ) -> Self {
        let n = (sampling.duration_s * sampling.rate_hz).floor() as usize + 1;
        let time_s: Vec<f64> = (0..n).map(|i| i as f64 / sampling.rate_hz).collect();
        let position_rad = time_s
            .iter()
            .map(|&t| {
                amplitude_rad
                    * growth_per_period.powf(frequency_hz * t)
                    * shape.at(frequency_hz * t + sampling.phase)
            })
            .collect();
        Waveform {
            shape,
            time_s,
            position_rad,
            amplitude_rad,
            frequency_hz,
            growth_per_period,
        }
    }

    /// The amplitude at time `t_s`, rad.
    pub fn amplitude_at(&self, t_s: f64) -> f64 {
        self.amplitude_rad * self.growth_per_period.powf(self.frequency_hz * t_s)
    }
}

/// The shapes of a rig's cycles, at the parameters the measurement tests
/// use: sine, triangle, trapezoid (overdrive 1.5), clipped sine (1.3) and a
/// dwell just inside the default Schmitt band (level 0.2475, 10 % of the
/// period each).
pub fn cycle_shapes() -> [Shape; 5] {
    [
        Shape::Sine,
        Shape::Triangle,
        Shape::Trapezoid { overdrive: 1.5 },
        Shape::ClippedSine { overdrive: 1.3 },
        Shape::Dwelling {
            level: 0.2475,
            dwell_fraction: 0.1,
        },
    ]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::measure::{measure_cycle, CycleClass, CycleMeasurement, CycleOptions};

    fn measure(w: &Waveform) -> CycleMeasurement {
        measure_cycle(&w.time_s, &w.position_rad, &CycleOptions::default())
            .unwrap_or_else(|e| panic!("{:?}: {e}", w.shape))
    }

    /// The shared check: amplitude within 0.5 % and within its own stated
    /// uncertainty (plus 1e-9 relative for rounding), frequency within 1e-6
    /// and within twice its stated uncertainty (plus 1e-12 relative for
    /// rounding; issue 26: the stated 2σ must cover the error).
    fn check_periodic(w: &Waveform, m: &CycleMeasurement) {
        check_periodic_within(w, m, 1e-6);
    }

    /// [`check_periodic`] with the frequency within `frequency_rel` of the
    /// truth.
    fn check_periodic_within(w: &Waveform, m: &CycleMeasurement, frequency_rel: f64) {
        let error = m.amplitude_rad - w.amplitude_rad;
        assert_eq!(m.class, CycleClass::LimitCycle, "{:?}: {m:?}", w.shape);
        assert!(
            (error / w.amplitude_rad).abs() < 5e-3,
            "{:?}: amplitude {} vs {}",
            w.shape,
            m.amplitude_rad,
            w.amplitude_rad
        );
        assert!(
            error.abs() <= m.amplitude_std_rad + 1e-9 * w.amplitude_rad,
            "{:?}: error {error:e} not covered by ± {:e}: {:?}",
            w.shape,
            m.amplitude_std_rad,
            CycleMeasurement {
                cycles: vec![],
                ..m.clone()
            }
        );
        assert!(
            (m.frequency_hz / w.frequency_hz - 1.0).abs() < frequency_rel,
            "{:?}: {} Hz vs {} Hz",
            w.shape,
            m.frequency_hz,
            w.frequency_hz
        );
        let frequency_error = (m.frequency_hz - w.frequency_hz).abs();
        assert!(
            frequency_error <= 2.0 * m.frequency_std_hz + 1e-12 * w.frequency_hz,
            "{:?}: frequency off by {frequency_error:e} Hz, beyond 2 × {:e} Hz",
            w.shape,
            m.frequency_std_hz
        );
    }

    #[test]
    fn every_cycle_shape_measures_within_half_a_percent_and_its_uncertainty() {
        for shape in cycle_shapes() {
            for (frequency, rate) in [(1.0, 1000.0), (1.37, 1000.0), (2.3, 250.0)] {
                let sampling = Sampling {
                    rate_hz: rate,
                    ..Sampling::default()
                };
                let w = Waveform::new(shape, 0.8, frequency, &sampling);
                check_periodic(&w, &measure(&w));
            }
        }
    }

    #[test]
    fn square_wave_is_an_oscillation() {
        let w = Waveform::new(Shape::Square, 1.0, 1.0, &Sampling::default());
        let m = measure(&w);
        check_periodic(&w, &m);
        // Its flat levels are exact: no quantum read into its jumps.
        assert!(m.amplitude_std_rad < 1e-9, "{}", m.amplitude_std_rad);
    }

    /// Issue 26: a square wave of a duty cycle far from ½ was refused ("no
    /// oscillation": its running mean lies near its low level, inside the
    /// Schmitt band) and at 30 % the 2σ did not cover its frequency error
    /// (1e-4 relative at ± 1e-16). Every duty cycle, down to a pulse of one
    /// sample, is measured within 0.5 % and within 2σ, its frequency within
    /// twice a sample interval over the log's length (a switch is only
    /// known to lie between two samples).
    #[test]
    fn rectangular_waves_of_any_duty_cycle_are_measured() {
        for duty in [0.01, 0.02, 0.05, 0.1, 0.3, 0.5, 0.7, 0.9, 0.98, 0.99] {
            for (frequency, rate) in [(1.0, 1000.0), (1.37, 1000.0), (2.3, 250.0)] {
                let sampling = Sampling {
                    rate_hz: rate,
                    ..Sampling::default()
                };
                let w = Waveform::new(Shape::Rectangle { duty }, 1.0, frequency, &sampling);
                let switch_bound = 2.0 / (rate * sampling.duration_s);
                check_periodic_within(&w, &measure(&w), switch_bound);
            }
        }
    }

    /// Issue (hostile tester): a ±1 rad, 1 Hz wave resting at ±0.2475 rad
    /// for 0.1 s each half-period, densely sampled, panicked (a crossing's
    /// line zero past the log's end) or gave a negative amplitude.
    #[test]
    fn dwell_just_inside_the_schmitt_band_neither_panics_nor_goes_negative() {
        for rate in [1e3, 1e4, 5e4] {
            for phase in [0.0, 0.0123, 0.37, 0.81] {
                let shape = Shape::Dwelling {
                    level: 0.2475,
                    dwell_fraction: 0.1,
                };
                let sampling = Sampling {
                    rate_hz: rate,
                    duration_s: 8.0,
                    phase,
                };
                let w = Waveform::new(shape, 1.0, 1.0, &sampling);
                let m = measure(&w);
                assert!(m.amplitude_rad > 0.0, "{m:?}");
                check_periodic(&w, &m);
            }
        }
    }

    /// Issue (hostile tester): over a random family of dwelling logs, 44 of
    /// 65 accepted were more than 2 % off. Fixed seed (xorshift64).
    #[test]
    fn random_dwelling_family_is_within_half_a_percent() {
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        let mut uniform = move |lo: f64, hi: f64| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            lo + (hi - lo) * (state >> 11) as f64 / (1u64 << 53) as f64
        };
        for _ in 0..65 {
            let shape = Shape::Dwelling {
                level: uniform(0.02, 0.9),
                dwell_fraction: uniform(0.01, 0.3),
            };
            let sampling = Sampling {
                rate_hz: uniform(200.0, 5000.0),
                duration_s: 10.0,
                phase: uniform(0.0, 1.0),
            };
            let w = Waveform::new(shape, uniform(0.05, 2.0), uniform(0.5, 3.0), &sampling);
            check_periodic(&w, &measure(&w));
        }
    }

    #[test]
    fn decaying_and_growing_logs_are_results_with_their_growth() {
        for (growth, class) in [(0.95, CycleClass::Decaying), (1.03, CycleClass::Growing)] {
            for shape in [Shape::Sine, Shape::Trapezoid { overdrive: 1.5 }] {
                let w = Waveform::growing(shape, 0.5, 1.0, growth, &Sampling::default());
                let m = measure(&w);
                assert_eq!(m.class, class, "{shape:?} g {growth}: {m:?}");
                assert!(
                    (m.growth_per_period / growth - 1.0).abs() < 2e-3,
                    "{shape:?}: growth {} vs {growth}",
                    m.growth_per_period
                );
                // The last cycle's half peak-to-peak, from the signal itself
                // at 1 µs.
                let last = m.cycles.last().unwrap();
                let dense: Vec<f64> = (0..=(last.period_s * 1e6) as usize)
                    .map(|k| {
                        let t = last.start_s + k as f64 * 1e-6;
                        w.amplitude_at(t) * shape.at(t + Sampling::default().phase)
                    })
                    .collect();
                let truth = 0.5
                    * (dense.iter().copied().fold(f64::MIN, f64::max)
                        - dense.iter().copied().fold(f64::MAX, f64::min));
                assert!(
                    (m.amplitude_rad / truth - 1.0).abs() < 5e-3,
                    "{shape:?} g {growth}: {} vs {truth}",
                    m.amplitude_rad
                );
                assert!((m.frequency_hz - 1.0).abs() < 1e-3, "{m:?}");
            }
        }
    }
}
