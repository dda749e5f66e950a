//! Every request round-trips through serde, reads the front ends'
//! spellings, refuses unknown names and out-of-range values by field, and
//! defaults to the library's options.

#![allow(clippy::field_reassign_with_default)]

use super::*;
use crate::orbit::ShootingOptions;
use crate::prediction::{NyquistOptions, PredictionOptions, RollOffModel};
use crate::sweep::PointOptions;
use crate::{Scenario, SimulationOptions};
use serde::de::DeserializeOwned;
use serde::Serialize;
use serde_json::json;

fn round_trip<T: Serialize + DeserializeOwned + PartialEq + std::fmt::Debug>(request: &T) {
    let text = serde_json::to_string(request).unwrap();
    let back: T = serde_json::from_str(&text).unwrap();
    assert_eq!(&back, request, "{text}");
}

fn from<T: DeserializeOwned>(value: serde_json::Value) -> Result<T, String> {
    serde_json::from_value(value).map_err(|e| e.to_string())
}

#[test]
fn every_request_round_trips_through_serde() {
    let mut simulate = SimulateRequest::default();
    simulate.kp_a_per_rad = Some(0.8);
    simulate.sample_rate_hz = Some(50.0);
    simulate.reference = Some(crate::model::reference::Reference::Step(
        crate::model::reference::ReferenceStep {
            time_s: 1.0,
            position_rad: 0.3,
        },
    ));
    round_trip(&simulate);
    let sine = "sine:0.1,0.2,0.05,0.3".parse::<super::reference::ReferenceText>();
    simulate.reference = Some(sine.unwrap().read(|_| Err(String::new())).unwrap());
    round_trip(&simulate);
    round_trip(&SimulateRequest::default());
    let mut predict = PredictRequest::default();
    predict.roll_off = RollOffModel::PaperDeadZone;
    round_trip(&predict);
    round_trip(&NyquistRequest::default());
    let mut bound = BoundRequest::default();
    bound.kd_a_s_per_rad = Some(0.03);
    bound.solve = Some("magnetic.time_constant_s".into());
    bound.ranges = vec![
        RangeSpec::Text("fluid.viscosity_pa_s=0.1:0.3".into()),
        RangeSpec::Parts("link.link_inertia_kg_m2".into(), 0.1, 0.2),
    ];
    round_trip(&bound);
    let mut orbit = OrbitRequest::default();
    orbit.atol = Some(1e-13);
    round_trip(&orbit);
    round_trip(&ContinueRequest::new("kp", 0.4, 1.0));
    let mut map = MapRequest::default();
    map.x = AxisSpec::Parts("kp".into(), 0.0, 1.0, 3);
    round_trip(&map);
    round_trip(&DesignRequest::default());
    let mut choice = PresetChoice::default();
    choice.settings = vec!["kp=0.8".into()];
    round_trip(&choice);
}

#[test]
fn requests_read_the_front_ends_spellings_and_shapes() {
    let r: SimulateRequest = from(json!({
        "kp": 0.5, "t_end": 60, "x0": "1,0,0,0", "step": "1,0.3", "pulse": [2, 4, 0.1]
    }))
    .unwrap();
    assert_eq!((r.kp_a_per_rad, r.t_end_s), (Some(0.5), 60.0));
    assert_eq!(r.initial_state, [1.0, 0.0, 0.0, 0.0]);
    let Some(crate::model::reference::Reference::Step(step)) = r.reference else {
        panic!("`step` is a step reference: {:?}", r.reference)
    };
    assert_eq!((step.time_s, step.position_rad), (1.0, 0.3));
    assert_eq!(r.current_pulse.unwrap().current_a, 0.1);
    let r: SimulateRequest = from(json!({"reference": "ramp:0.1,0,10"})).unwrap();
    assert_eq!(r.reference.unwrap().kind(), "ramp");
    // One reference a run: a step and another are refused.
    let e = from::<SimulateRequest>(json!({"step": "1,0.3", "reference": "ramp:0.1,0,10"}))
        .unwrap_err();
    assert!(e.contains("duplicate field `reference`"), "{e}");
    let r: OrbitRequest = from(json!({"warmup_x0": [2, 0, 0, 0], "warmup_time": 30})).unwrap();
    assert_eq!(r.warmup_initial_state[0], 2.0);
    assert_eq!(r.warmup_duration_s, 30.0);
    let r: PredictRequest = from(json!({"roll_off": "paper-dead-zone"})).unwrap();
    assert_eq!(r.roll_off, RollOffModel::PaperDeadZone);
    let r: BoundRequest = from(json!({"range": {"fluid.viscosity_pa_s": [0.1, 0.3]}})).unwrap();
    let ranges = r.uncertain_ranges().unwrap();
    assert_eq!((ranges[0].low, ranges[0].high), (0.1, 0.3));
    let r: BoundRequest = from(json!({"range": "fluid.viscosity_pa_s=0.1:0.3"})).unwrap();
    assert_eq!(r.uncertain_ranges().unwrap(), ranges);
    let r: ContinueRequest = from(json!({"param": "kd", "start": 0.0, "stop": 0.01})).unwrap();
    assert_eq!(r, ContinueRequest::new("kd", 0.0, 0.01));
}

#[test]
fn unknown_names_and_bad_shapes_are_refused() {
    let e = from::<SimulateRequest>(json!({"kP": 0.5})).unwrap_err();
    assert!(e.contains("unknown field `kP`"), "{e}");
    let e = from::<SimulateRequest>(json!({"x0": [0.5, 0.0]})).unwrap_err();
    assert!(e.contains("length 4"), "{e}");
    let e = from::<PredictRequest>(json!({"damping": "wet"})).unwrap_err();
    assert!(e.contains("`wet` is not one of fluid, paper"), "{e}");
    // The along-cycle roll-off has no single locus.
    let e = from::<NyquistRequest>(json!({"roll_off": "clutch_law_along_cycle"})).unwrap_err();
    assert!(e.contains("clutch-law, paper-dead-zone"), "{e}");
    let e = from::<ContinueRequest>(json!({"from": 0.1, "to": 1.0})).unwrap_err();
    assert!(e.contains("missing field `parameter`"), "{e}");
}

#[test]
fn out_of_range_values_are_refused_by_field() {
    let field_of = |e: &dyn std::fmt::Display| e.to_string();
    let mut s = SimulateRequest::default();
    s.t_end_s = -1.0;
    assert!(field_of(&s.validate().unwrap_err()).starts_with("end_s = -1"));
    let mut o = OrbitRequest::default();
    o.rtol = 0.5;
    assert!(field_of(&o.validate().unwrap_err()).starts_with("rtol = 0.5"));
    let mut n = NyquistRequest::default();
    n.loop_points = 1;
    let e = n.validate().unwrap_err();
    assert_eq!((e.field.as_str(), e.value), ("loop_points", 1.0));
    let mut d = DesignRequest::default();
    d.map_points = 61;
    assert_eq!(d.validate().unwrap_err().field, "map_points");
    let mut m = MapRequest::default();
    m.boundary_points = 1;
    assert!(field_of(&m.validate().unwrap_err()).starts_with("boundary_points = 1"));
    let mut b = BoundRequest::default();
    b.ranges = vec![RangeSpec::Text("fluid.viscosity_pa_s=0.3:0.1".into())];
    let e = field_of(&b.validate().unwrap_err());
    assert!(
        e.starts_with("range fluid.viscosity_pa_s (LO) = 0.3"),
        "{e}"
    );
    let mut b = BoundRequest::default();
    b.tolerance = 0.0;
    assert!(field_of(&b.validate().unwrap_err()).starts_with("tolerance = 0"));
    let mut c = ContinueRequest::new("kp", 0.4, 1.0);
    c.max_step = -1.0;
    assert!(c.validate().is_err());
}

#[test]
fn the_defaults_are_the_librarys_options() {
    let s = SimulateRequest::default();
    assert_eq!(s.scenario(), Scenario::default());
    assert_eq!(s.options(None), SimulationOptions::default());
    let p = PredictRequest::default().options();
    assert_eq!(p, PredictionOptions::default());
    assert_eq!(
        NyquistRequest::default().options(),
        NyquistOptions::default()
    );
    let m = MapRequest::default().point_options();
    assert_eq!(m, PointOptions::default());
    let b = BoundRequest::default();
    assert_eq!(
        b.boundary_options(),
        Some(crate::boundary::BoundaryOptions::default())
    );
    assert_eq!(b.confirm_options(), Some(PointOptions::default()));
    // Both gains: no bisection unless asked for.
    let mut both = BoundRequest::default();
    (both.kp_a_per_rad, both.kd_a_s_per_rad) = (Some(0.5), Some(0.03));
    assert_eq!(both.boundary_options(), None);
    both.simulated = Some(true);
    assert!(both.boundary_options().is_some());
    let o = OrbitRequest::default().options();
    let library = ShootingOptions::default();
    assert_eq!(o.rtol, library.rtol);
    assert_eq!(o.warmup_initial_state, library.warmup_initial_state);
    assert_eq!(o.warmup_duration_s, library.warmup_duration_s);
}

#[test]
fn shooting_takes_atol_as_a_tenth_of_rtol_unless_given() {
    let mut o = OrbitRequest::default();
    o.rtol = 1e-9;
    assert_eq!(o.options().atol, 0.1 * 1e-9);
    o.atol = Some(1e-13);
    assert_eq!(o.options().atol, 1e-13);
}
