//! A catalogue of test models with their known answers, shared by the
//! tests, the benches and the examples (after diffsol's `test_models`):
//! one place that says which actuators and operating points the project is
//! checked on, and what is known about each independently of the code under
//! test.
//!
//! * [`paper`] and [`paper_rig`]: the two built-in presets at any gains;
//!   [`paper_with`] the paper preset with settings (a controller, a load).
//! * [`paper_cycle`], [`paper_settling`]: the paper's Fig. 11 and Fig. 12(b)
//!   operating points with what the paper and model.md say of them.
//! * [`variants`]: actuators nobody tuned for (other circuits, gears, motor
//!   speeds, disks, gaps, yield laws, viscosities, inertias).
//! * [`exact_kd_min_closed_form`]: model.md §8's Routh–Hurwitz boundary
//!   written out here from the model's physical values, apart from the
//!   library's linear layer, as the independent check of every exact
//!   boundary.

use crate::model::Model;
use crate::preset::{Preset, Setting};

/// One operating point of one actuator, and what is known about it.
#[derive(Debug, Clone)]
pub struct TestModel {
    /// A short name, for test messages and bench ids.
    pub name: &'static str,
    /// The actuator, its gains set.
    pub preset: Preset,
    /// What is known about it without running the code under test.
    pub known: Known,
}

/// Answers known independently of the analysis under test, each with its
/// source in the doc comment of the catalogue entry.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Known {
    /// The loop ends in a limit cycle (true) or settles (false).
    pub limit_cycle: Option<bool>,
    /// The cycle's position amplitude, rad, and its relative tolerance.
    pub amplitude_rad: Option<(f64, f64)>,
    /// The cycle's frequency, Hz, and its relative tolerance.
    pub frequency_hz: Option<(f64, f64)>,
}

impl TestModel {
    /// The model at the entry's gains.
    pub fn model(&self) -> Model {
        self.preset
            .model()
            .expect("every catalogue preset is valid")
    }
}

/// The `paper` preset (model.md §9) at kp (A/rad) and kd (A·s/rad).
pub fn paper(kp: f64, kd: f64) -> Model {
    Preset::paper()
        .with_gains(kp, kd)
        .and_then(|p| p.model())
        .expect("the paper preset is valid at gains in range")
}

/// The `paper` preset at kp and kd with `settings` (`KEY=VALUE`, as
/// `--set` takes them) applied in order: a controller family of model.md
/// §12, a load of §13, any value.
pub fn paper_with(kp: f64, kd: f64, settings: &[&str]) -> Preset {
    let settings: Vec<Setting> = settings
        .iter()
        .map(|s| s.parse().expect("a well-formed setting"))
        .collect();
    Preset::paper()
        .with_gains(kp, kd)
        .and_then(|p| p.with_settings(&settings))
        .expect("the settings are valid on the paper preset")
}

/// The `paper-rig` preset (model.md §11: 1 kHz, a one-sample delay,
/// differenced velocity, encoder, driver lag) at kp and kd.
pub fn paper_rig(kp: f64, kd: f64) -> Model {
    Preset::builtin("paper-rig")
        .and_then(|p| p.with_gains(kp, kd))
        .and_then(|p| p.model())
        .expect("the paper-rig preset is valid at gains in range")
}

/// Fig. 11: the paper preset at kp = 0.5, kd = 0 ends in a limit cycle.
/// The amplitude 2.449 rad and frequency 0.197 Hz are the converged
/// simulation of this model (300 s, rtol 1e-12 against the default 1e-8
/// agree to 1e-6; docs/simulation.md), held to 1e-3.
pub fn paper_cycle() -> TestModel {
    TestModel {
        name: "paper, kp 0.5, kd 0 (Fig. 11)",
        preset: Preset::paper().with_gains(0.5, 0.0).expect("valid gains"),
        known: Known {
            limit_cycle: Some(true),
            amplitude_rad: Some((2.449, 1e-3)),
            frequency_hz: Some((0.197, 1e-2)),
        },
    }
}

/// Fig. 12(b): the paper preset at kp = 0.5, kd = 0.026 settles (above the
/// exact kd_min 0.023845 of model.md §8).
pub fn paper_settling() -> TestModel {
    TestModel {
        name: "paper, kp 0.5, kd 0.026 (Fig. 12b)",
        preset: Preset::paper().with_gains(0.5, 0.026).expect("valid gains"),
        known: Known {
            limit_cycle: Some(false),
            ..Known::default()
        },
    }
}

/// An actuator other than the paper's, as `--set` settings on the paper
/// preset.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Variant {
    /// What differs.
    pub name: &'static str,
    /// The settings that make it.
    pub settings: &'static [&'static str],
}

impl Variant {
    /// The variant's preset at the paper's gains.
    pub fn preset(&self) -> Preset {
        let settings: Vec<Setting> = self
            .settings
            .iter()
            .map(|s| s.parse().expect("catalogue settings parse"))
            .collect();
        Preset::paper()
            .with_settings(&settings)
            .expect("catalogue settings are valid")
    }
}

/// The actuators nobody tuned for (docs/validation.md): each changes one
/// thing of the paper's, the last several at once.
pub fn variants() -> &'static [Variant] {
    const VARIANTS: &[Variant] = &[
        Variant {
            name: "paper",
            settings: &[],
        },
        Variant {
            name: "λ = 3 1/s",
            settings: &["magnetic.lambda_per_s=3"],
        },
        Variant {
            name: "λ = 20 1/s",
            settings: &["magnetic.lambda_per_s=20"],
        },
        Variant {
            name: "τ_T = 0.05 s, k_T held",
            settings: &["magnetic.time_constant_s=0.05"],
        },
        Variant {
            name: "G = 0.5",
            settings: &["link.gear_ratio=0.5"],
        },
        Variant {
            name: "G = 5",
            settings: &["link.gear_ratio=5"],
        },
        Variant {
            name: "θ̇_m = 10 rad/s",
            settings: &["motor.speed_rad_s=10"],
        },
        Variant {
            name: "4 disks",
            settings: &["clutch.output_disks=4"],
        },
        Variant {
            name: "1 mm gap",
            settings: &["clutch.gap_m=0.001"],
        },
        Variant {
            name: "tanh law, τ_sat = 3 kPa",
            settings: &[
                "fluid.yield_stress.law=tanh",
                "fluid.yield_stress.saturation_pa=3000",
            ],
        },
        Variant {
            name: "η = 0.1 Pa·s",
            settings: &[
                "fluid.viscosity_pa_s=0.1",
                "fluid.pre_yield_viscosity_pa_s=10",
            ],
        },
        Variant {
            name: "η_r = 10η",
            settings: &["fluid.pre_yield_viscosity_pa_s=2.8"],
        },
        Variant {
            name: "η_r = 1000η",
            settings: &["fluid.pre_yield_viscosity_pa_s=280"],
        },
        Variant {
            name: "J_link = 1 kg·m²",
            settings: &["link.link_inertia_kg_m2=1.0"],
        },
        Variant {
            name: "combination",
            settings: &[
                "clutch.output_disks=3",
                "magnetic.time_constant_s=0.08",
                "link.gear_ratio=2",
                "motor.speed_rad_s=6",
                "fluid.yield_stress.law=tanh",
                "fluid.yield_stress.saturation_pa=8000",
            ],
        },
    ];
    VARIANTS
}

/// kd_min at the model's kp by model.md §8, computed here from the model's
/// physical values (not through the library's linear layer): with
/// ℘1 = 4Nπ(R2³ − R1³)/3, ℘2 = Nπη(R2⁴ − R1⁴)/l_f (eq. 6), the yield
/// slope ν at zero field, G the gear ratio and circuit (λ, c),
/// k_T = G·℘1·ν·c/λ, τ_T = 1/λ, b_lin = b + 2G²℘2, and
/// kd_min = (J·τ_T·k_T·kp/(J + b_lin·τ_T) − b_lin)/k_T, floored at 0.
pub fn exact_kd_min_closed_form(model: &Model) -> f64 {
    let a = model.actuator();
    let clutch = a.clutch();
    let g = clutch.geometry();
    let n = f64::from(g.output_disks);
    let (r1, r2) = (g.inner_radius_m, g.outer_radius_m);
    let p1 = 4.0 * n * std::f64::consts::PI * (r2.powi(3) - r1.powi(3)) / 3.0;
    let fluid = clutch.fluid();
    let p2 = n * std::f64::consts::PI * fluid.viscosity_pa_s * (r2.powi(4) - r1.powi(4)) / g.gap_m;
    let nu = fluid.yield_stress.slope_at_zero_pa_per_a_m();
    let gear = a.gear_ratio();
    let m = model.magnetic();
    let k_t = gear * p1 * nu * m.c1_per_m_s / m.lambda1_per_s;
    let tau = 1.0 / m.lambda1_per_s;
    let b = model.viscous_friction_n_m_s() + 2.0 * gear * gear * p2;
    let j = model.inertia_kg_m2();
    ((j * tau * k_t * model.kp_a_per_rad() / (j + b * tau) - b) / k_t).max(0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::boundary::{kd_min, Method};
    use crate::linear::Damping;

    #[test]
    fn the_closed_form_is_the_exact_boundary_on_every_variant() {
        for v in variants() {
            let model = v.preset().model().unwrap().with_gains(1.0, 0.0).unwrap();
            let exact = kd_min(&model, Method::Exact(Damping::Fluid)).unwrap();
            let closed = exact_kd_min_closed_form(&model);
            assert!(
                (exact - closed).abs() <= 1e-12 * closed.max(1e-12),
                "{}: {exact} vs {closed}",
                v.name
            );
        }
    }

    #[test]
    fn the_paper_entries_are_the_papers_operating_points() {
        assert_eq!(paper_cycle().model().kp_a_per_rad(), 0.5);
        assert_eq!(paper_settling().model().kd_a_s_per_rad(), 0.026);
        let kd_min = exact_kd_min_closed_form(&paper(0.5, 0.0));
        // model.md §8 / E7: 0.023845 at kp = 0.5.
        assert!((kd_min - 0.023845).abs() < 1e-6, "{kd_min}");
        assert!(paper_rig(0.5, 0.03).clock().sample_period_s().is_some());
    }
}
