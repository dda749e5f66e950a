//! The classifier on real runs a hair from the stability boundary, where the
//! oscillation decays or grows by well under 0.1 % per period. For small
//! velocities the full model is exactly the linear model with
//! b_lin = b + 2℘2 (both clutches post-yield), so its exact Hurwitz boundary
//! is the model's own small-amplitude boundary.

use mrlc_core::linear::{conditions, Damping, LinearModel};
use mrlc_core::{classify, Class, ClassifierOptions, Preset, Scenario, SimulationOptions};

fn class_at(kp: f64, kd: f64) -> (Class, String) {
    let model = Preset::paper().with_gains(kp, kd).unwrap().model().unwrap();
    let sim = mrlc_core::simulate(
        &model,
        &Scenario::default(),
        &SimulationOptions::default(),
        |_| {},
    )
    .unwrap();
    let c = classify(&sim, &ClassifierOptions::default());
    (c.class, c.reason)
}

#[test]
fn slow_decay_just_inside_the_boundary_converges_and_slow_growth_is_not_called_a_cycle() {
    let model = Preset::paper().model().unwrap();
    let lin = LinearModel::new(&model, Damping::Fluid).unwrap();
    for kp in [0.5, 1.0] {
        let boundary = conditions::hurwitz_kd_min(&lin, kp);
        let (inside, why) = class_at(kp, boundary * 1.003);
        assert_eq!(
            inside,
            Class::Converged,
            "kp {kp}, kd {}: {why}",
            boundary * 1.003
        );
        let (outside, why) = class_at(kp, boundary * 0.997);
        assert_eq!(
            outside,
            Class::Undetermined,
            "kp {kp}, kd {}: {why}",
            boundary * 0.997
        );
        assert!(why.contains("growing exponentially"), "{why}");
    }
}
