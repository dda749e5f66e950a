//! HTTP tests of every endpoint: each answer equals the library's record
//! for the same request (serialised the same way), and bad queries get a
//! 400 naming the field, the value and the allowed range.

use axum::body::Body;
use axum::http::{Request, StatusCode};
use axum::Router;
use http_body_util::BodyExt;
use mrlc_core::boundary::{kd_min, Method};
use mrlc_core::decide::Run;
use mrlc_core::linear::{margins, Damping};
use mrlc_core::orbit::ShootingOptions;
use mrlc_core::prediction::options::RollOffModel;
use mrlc_core::prediction::{nyquist, NyquistOptions, PredictionOptions};
use mrlc_core::report::{
    bound_report, design_report, orbit_report, prediction_report, simulation_summary, BoundRequest,
    DesignRequest, Provenance,
};
use mrlc_core::request::{OrbitRequest, RangeSpec};
use mrlc_core::simulate::Sample;
use mrlc_core::sweep::{evaluate_preset, PointOptions};
use mrlc_core::{Preset, Scenario, SimulationOptions};
use mrlc_serve::{router, AppState, BasePreset, Limits};
use serde_json::{json, Value};
use std::time::{Duration, Instant};
use tower::ServiceExt;

fn app_with(limits: Limits) -> Router {
    router(AppState::new(BasePreset::builtin("paper").unwrap(), limits))
}

fn app() -> Router {
    app_with(Limits::default())
}

async fn request(app: &Router, req: Request<Body>) -> (StatusCode, Vec<u8>) {
    let response = app.clone().oneshot(req).await.unwrap();
    let status = response.status();
    let body = response.into_body().collect().await.unwrap().to_bytes();
    (status, body.to_vec())
}

async fn get(app: &Router, uri: &str) -> (StatusCode, Value) {
    let req = Request::get(uri).body(Body::empty()).unwrap();
    let (status, body) = request(app, req).await;
    let value = serde_json::from_slice(&body)
        .unwrap_or_else(|e| panic!("{uri}: not JSON ({e}): {}", String::from_utf8_lossy(&body)));
    (status, value)
}

async fn ok(app: &Router, uri: &str) -> Value {
    let (status, body) = get(app, uri).await;
    assert_eq!(status, StatusCode::OK, "{uri}: {body}");
    body
}

fn provenance(settings: &[&str]) -> Provenance {
    Provenance {
        preset: "paper".into(),
        settings: settings.iter().map(|s| s.to_string()).collect(),
    }
}

fn paper_at(kp: f64, kd: f64) -> Preset {
    Preset::paper().with_gains(kp, kd).unwrap()
}

/// The library's run of `preset` for `end_s` s (the CLI's defaults
/// otherwise), with its samples at `rate` Hz when given.
fn library_run(
    preset: &Preset,
    end_s: f64,
    rate: Option<f64>,
    settings: &[&str],
) -> (Value, Vec<Sample>) {
    let model = preset.model().unwrap();
    let scenario = Scenario {
        end_s,
        ..Scenario::default()
    };
    let mut options = SimulationOptions::default();
    options.sample_rate_hz = rate;
    options.max_steps = Limits::default().max_steps;
    let mut samples = Vec::new();
    let sim =
        mrlc_core::simulate(&model, &scenario, &options, |s: &Sample| samples.push(*s)).unwrap();
    let run = Run {
        model: &model,
        scenario: &scenario,
        options: &options,
        simulation: &sim,
    };
    let summary = simulation_summary(provenance(settings), &run);
    (serde_json::to_value(summary).unwrap(), samples)
}

#[tokio::test]
async fn simulate_answers_the_librarys_summary() {
    let app = app();
    let body = ok(&app, "/api/simulate?kp=0.5&kd=0.01&t_end=60").await;
    let (expected, _) = library_run(&paper_at(0.5, 0.01), 60.0, None, &[]);
    assert_eq!(body, expected);
    assert_eq!(body["class"], "limit_cycle");
    // A setting is applied and recorded as `simulate --set` records it.
    let body = ok(
        &app,
        "/api/simulate?kp=0.5&kd=0&t_end=30&set=magnetic.time_constant_s=0.05",
    )
    .await;
    let preset = paper_at(0.5, 0.0)
        .with_settings(&["magnetic.time_constant_s=0.05".parse().unwrap()])
        .unwrap();
    let (expected, _) = library_run(&preset, 30.0, None, &["magnetic.time_constant_s=0.05"]);
    assert_eq!(body, expected);
}

/// `set=KEY=none` leaves a sampled preset's rig out (the page's "sampled"
/// box, unchecked on the paper-rig): the paper's continuous loop.
#[tokio::test]
async fn none_leaves_the_rig_of_a_sampled_preset_out() {
    let app = app();
    let rig = "controller.sample_period_s controller.delay_s controller.velocity \
               controller.velocity_filter_hz encoder.counts_per_rev driver.bandwidth_hz";
    let sets: String = rig
        .split_whitespace()
        .map(|k| format!("&set={k}=none"))
        .collect();
    let body = ok(
        &app,
        &format!("/api/simulate?preset=paper-rig&kp=0.5&kd=0&t_end=20{sets}"),
    )
    .await;
    let continuous = ok(&app, "/api/simulate?kp=0.5&kd=0&t_end=20").await;
    for key in [
        "class",
        "final_position_rad",
        "final_velocity_rad_s",
        "stats",
    ] {
        assert_eq!(body[key], continuous[key], "{key}");
    }
    assert_eq!(body["settings"].as_array().unwrap().len(), 6);
    // Without the rest of the rig the sample period cannot go alone.
    let b = refused(
        &app,
        "/api/simulate?preset=paper-rig&set=controller.sample_period_s=none",
    )
    .await;
    assert!(
        b["message"]
            .as_str()
            .unwrap()
            .contains("controller.delay_s"),
        "{b}"
    );
}

#[tokio::test]
async fn trajectory_answers_every_sample_by_column_and_as_csv() {
    let app = app();
    let uri = "/api/trajectory?kp=0.5&kd=0&t_end=20&sample_rate=50";
    let body = ok(&app, uri).await;
    let (summary, samples) = library_run(&paper_at(0.5, 0.0), 20.0, Some(50.0), &[]);
    assert_eq!(body["summary"], summary);
    assert_eq!(samples.len(), 1001, "20 s at 50 Hz, both ends");
    let columns = body["trajectory"].as_object().unwrap();
    for (i, s) in samples.iter().enumerate() {
        let row = serde_json::to_value(s).unwrap();
        for (key, value) in row.as_object().unwrap() {
            assert_eq!(&columns[key][i], value, "{key}[{i}]");
        }
    }
    let req = Request::get(format!("{uri}&format=csv"))
        .body(Body::empty())
        .unwrap();
    let (status, csv) = request(&app, req).await;
    assert_eq!(status, StatusCode::OK);
    let mut writer = csv::Writer::from_writer(Vec::new());
    for s in &samples {
        writer.serialize(s).unwrap();
    }
    assert_eq!(
        String::from_utf8(csv).unwrap(),
        String::from_utf8(writer.into_inner().unwrap()).unwrap(),
        "the CSV is the CLI's trajectory.csv"
    );
}

/// A PID's trajectory carries the controller's columns as the CLI's
/// `trajectory.csv` does: the command before the limit and the states
/// under the law's names, in JSON and in the CSV's header.
#[tokio::test]
async fn a_pids_trajectory_has_the_controllers_columns_by_name() {
    let app = app();
    let sets = [
        "controller.kind=pid",
        "controller.ki_a_per_rad_s=0.012",
        "controller.derivative_filter_s=0.01",
        "controller.current_limit_a=0.1",
    ];
    let query: String = sets.iter().map(|s| format!("&set={s}")).collect();
    let uri = format!("/api/trajectory?kp=0.5&kd=0.03&t_end=10&sample_rate=20{query}");
    let body = ok(&app, &uri).await;
    let preset = paper_at(0.5, 0.03)
        .with_settings(&sets.map(|s| s.parse().unwrap()))
        .unwrap();
    let (_, samples) = library_run(&preset, 10.0, Some(20.0), &sets);
    let columns = body["trajectory"].as_object().unwrap();
    let mut keys: Vec<&str> = columns.keys().map(|k| k.as_str()).collect();
    keys.sort_unstable();
    let mut expected = mrlc_core::report::trajectory::TrajectoryColumns::NAMES.to_vec();
    expected.extend([
        "unsaturated_current_a",
        "integral_rad_s",
        "filtered_velocity_rad_s",
    ]);
    expected.sort_unstable();
    assert_eq!(keys, expected);
    for (i, s) in samples.iter().enumerate() {
        assert_eq!(columns["integral_rad_s"][i], s.controller_state_1.unwrap());
        assert_eq!(
            columns["filtered_velocity_rad_s"][i],
            s.controller_state_2.unwrap()
        );
        assert_eq!(
            columns["unsaturated_current_a"][i],
            s.unsaturated_current_a.unwrap()
        );
    }
    // The limit holds the current, not the command before it (θ0 = 0.5 rad
    // asks for kp·0.5 = 0.25 A at t = 0).
    let largest = |key: &str| {
        columns[key]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap().abs())
            .fold(0.0, f64::max)
    };
    assert!(
        largest("current_a") <= 0.1 + 1e-12,
        "{}",
        largest("current_a")
    );
    assert!(largest("unsaturated_current_a") > 0.2);
    let req = Request::get(format!("{uri}&format=csv"))
        .body(Body::empty())
        .unwrap();
    let (status, csv) = request(&app, req).await;
    assert_eq!(status, StatusCode::OK);
    let csv = String::from_utf8(csv).unwrap();
    assert_eq!(
        csv.lines().next().unwrap(),
        "time_s,position_rad,velocity_rad_s,field1_a_m,field2_a_m,current_a,\
         commanded_current_a,torque1_n_m,torque2_n_m,unsaturated_current_a,\
         integral_rad_s,filtered_velocity_rad_s"
    );
    assert_eq!(csv.lines().count(), 1 + samples.len());
    assert_eq!(csv.lines().nth(1).unwrap().split(',').count(), 12);
}

/// A PID's value with the PD's kind (the page's picker switched back
/// without dropping it) is refused naming the key and what it needs.
#[tokio::test]
async fn a_pid_value_on_the_pd_is_refused_naming_the_key() {
    let app = app();
    let b = refused(
        &app,
        "/api/trajectory?set=controller.kind=pd&set=controller.ki_a_per_rad_s=0.01",
    )
    .await;
    assert_eq!(b["field"], "controller.ki_a_per_rad_s");
    assert!(
        b["allowed"]
            .as_str()
            .unwrap()
            .contains("controller.kind = \"pid\""),
        "{b}"
    );
}

#[tokio::test]
async fn predict_answers_the_librarys_report() {
    let app = app();
    let body = ok(&app, "/api/predict?kp=0.7&kd=0.005").await;
    let model = paper_at(0.7, 0.005).model().unwrap();
    let expected =
        prediction_report(provenance(&[]), &model, &PredictionOptions::default()).unwrap();
    assert_eq!(body, serde_json::to_value(expected).unwrap());
    let body = ok(&app, "/api/predict?kp=0.7&kd=0.005&damping=paper").await;
    let mut options = PredictionOptions::default();
    options.damping = Damping::Paper;
    let expected = prediction_report(provenance(&[]), &model, &options).unwrap();
    assert_eq!(body, serde_json::to_value(expected).unwrap());
}

#[tokio::test]
async fn bound_answers_the_librarys_report() {
    let app = app();
    let preset = Preset::paper();
    let body = ok(&app, "/api/bound?kp=0.3&simulated=false").await;
    let mut request = BoundRequest::default();
    request.kp_a_per_rad = Some(0.3);
    request.simulated = Some(false);
    let expected = bound_report(provenance(&[]), &preset, &request).unwrap();
    assert_eq!(body, serde_json::to_value(&expected).unwrap());
    // Independent of the report: the exact kd_min straight from the analysis.
    let model = paper_at(0.3, 0.0).model().unwrap();
    let exact = kd_min(&model, Method::Exact(Damping::Fluid)).unwrap();
    assert_eq!(body["kd_min"]["exact_fluid_damping"], json!(exact));
    let body = ok(&app, "/api/bound?kd=0.01&simulated=false").await;
    let mut request = BoundRequest::default();
    request.kd_a_s_per_rad = Some(0.01);
    request.simulated = Some(false);
    let expected = bound_report(provenance(&[]), &preset, &request).unwrap();
    assert_eq!(body, serde_json::to_value(&expected).unwrap());
}

#[tokio::test]
async fn bound_at_both_gains_carries_the_librarys_margins() {
    let app = app();
    let preset = Preset::paper();
    let body = ok(&app, "/api/bound?kp=0.5&kd=0.03&simulated=false").await;
    let mut request = BoundRequest::default();
    request.kp_a_per_rad = Some(0.5);
    request.kd_a_s_per_rad = Some(0.03);
    request.simulated = Some(false);
    let expected = bound_report(provenance(&[]), &preset, &request).unwrap();
    assert_eq!(body, serde_json::to_value(&expected).unwrap());
    // The margins straight from the analysis, not through the report; with
    // the bisection (the default) they are the same.
    let model = paper_at(0.5, 0.03).model().unwrap();
    let library = serde_json::to_value(margins(&model, Damping::Fluid).unwrap()).unwrap();
    assert_eq!(body["operating_point"]["margins"], library);
    let simulated = ok(&app, "/api/bound?kp=0.5&kd=0.03").await;
    assert_eq!(simulated["operating_point"]["margins"], library);
    assert!(simulated["kd_min"]["simulated"].is_object());
    // kd = 0.03 is above kd_min = 0.0238 at kp = 0.5: stable, positive margins.
    let m = &library;
    assert_eq!(m["stable"], true);
    for key in ["phase_margin_deg", "gain_margin_db", "delay_margin_s"] {
        assert!(m[key].as_f64().unwrap() > 0.0, "{key}: {m}");
    }
    // kp = 0: no position feedback, no margins; a 422 naming kp.
    let (status, body) = get(&app, "/api/bound?kp=0&kd=0.03&simulated=false").await;
    assert_eq!(status, StatusCode::UNPROCESSABLE_ENTITY, "{body}");
    assert_eq!(
        (&body["field"], &body["value"]),
        (&json!("kp"), &json!(0.0))
    );
    assert!(body["allowed"].as_str().unwrap().contains("> 0 A/rad"));
}

#[tokio::test]
async fn nyquist_answers_the_librarys_diagram() {
    let app = app();
    let body = ok(&app, "/api/nyquist?kp=0.5&kd=0").await;
    let model = paper_at(0.5, 0.0).model().unwrap();
    let expected = nyquist(&model, &NyquistOptions::default()).unwrap();
    assert_eq!(body, serde_json::to_value(&expected).unwrap());
    // One stable cycle, at the simulated 0.197 Hz within 5 % (the library's
    // doc example; docs/validation.md).
    let cycles = body["intersections"].as_array().unwrap();
    assert_eq!(cycles.len(), 1, "{cycles:?}");
    assert_eq!(cycles[0]["stable"], true);
    let f = cycles[0]["frequency_hz"].as_f64().unwrap();
    assert!((f / 0.197 - 1.0).abs() < 0.05, "{f} Hz");
    // The options and settings are the library's too.
    let uri = "/api/nyquist?kp=0.7&kd=0.005&damping=paper&roll_off=paper-dead-zone\
               &set=controller.sample_period_s=0.005";
    let body = ok(&app, uri).await;
    let model = paper_at(0.7, 0.005)
        .with_settings(&["controller.sample_period_s=0.005".parse().unwrap()])
        .unwrap()
        .model()
        .unwrap();
    let mut options = NyquistOptions::default();
    options.damping = Damping::Paper;
    options.roll_off = RollOffModel::PaperDeadZone;
    let expected = nyquist(&model, &options).unwrap();
    assert_eq!(body, serde_json::to_value(&expected).unwrap());
    assert_eq!(body["roll_off_model"], "paper_dead_zone");
    // Unequal circuits: the linear analysis does not apply, a 422 that says so.
    let (status, body) = get(&app, "/api/nyquist?set=magnetic.lambda1_per_s=50").await;
    assert_eq!(status, StatusCode::UNPROCESSABLE_ENTITY, "{body}");
    assert!(body["message"]
        .as_str()
        .unwrap()
        .contains("identical magnetic circuits"));
}

#[tokio::test]
async fn bad_nyquist_queries_get_400_with_field_value_and_range() {
    let app = app();
    let b = refused(&app, "/api/nyquist?roll_off=clutch-law-along-cycle").await;
    assert_eq!(
        (&b["field"], &b["value"]),
        (&json!("roll_off"), &json!("clutch-law-along-cycle"))
    );
    let allowed = b["allowed"].as_str().unwrap();
    assert!(allowed.contains("clutch-law") && allowed.contains("paper-dead-zone"));
    let b = refused(&app, "/api/nyquist?damping=wet").await;
    assert_eq!(
        (&b["field"], &b["value"]),
        (&json!("damping"), &json!("wet"))
    );
    let b = refused(&app, "/api/nyquist?kd=-1").await;
    assert_eq!(b["field"], "controller.kd_a_s_per_rad");
    assert_eq!(b["value"], json!(-1.0));
    let b = refused(&app, "/api/nyquist?kp=inf").await;
    assert_eq!(b["field"], "controller.kp_a_per_rad");
    assert!(b["allowed"].as_str().unwrap().contains("finite"));
    // The curves' sizes are the request's (`NyquistRequest`), bounded.
    let b = refused(&app, "/api/nyquist?loop_points=100000000").await;
    assert_eq!(
        (&b["field"], &b["value"]),
        (&json!("loop_points"), &json!(1e8))
    );
    let b = refused(&app, "/api/nyquist?loop_point=100").await;
    assert_eq!(
        (&b["field"], &b["value"]),
        (&json!("query"), &json!("loop_point"))
    );
    assert!(
        b["message"]
            .as_str()
            .unwrap()
            .contains("did you mean `loop_points`?"),
        "{b}"
    );
    let b = refused(&app, "/api/nyquist?set=fluid.viscosity_pa_s=-1").await;
    assert_eq!(b["field"], "fluid.viscosity_pa_s");
}

#[tokio::test]
async fn orbit_answers_the_librarys_report() {
    let app = app();
    let body = ok(&app, "/api/orbit?kp=0.5&kd=0").await;
    let model = paper_at(0.5, 0.0).model().unwrap();
    let mut options = ShootingOptions::default();
    options.rtol = 1e-11;
    options.atol = 1e-12;
    options.warmup_initial_state = [3.0, 0.0, 0.0, 0.0];
    options.warmup_duration_s = 60.0;
    let expected = orbit_report(provenance(&[]), &model, &options).unwrap();
    assert_eq!(body, serde_json::to_value(expected).unwrap());
    // kd far above kd_min: no cycle to find, a 422 that says why.
    let (status, body) = get(&app, "/api/orbit?kp=0.5&kd=0.1").await;
    assert_eq!(status, StatusCode::UNPROCESSABLE_ENTITY, "{body}");
    assert!(body["message"]
        .as_str()
        .unwrap()
        .starts_with("no periodic orbit found for kp = 0.5 A/rad, kd = 0.1 A·s/rad"));
}

/// The query deserialises into the library's request: the answer is the
/// library's report for the same request, given as JSON (non-default
/// options, the front ends' spellings).
#[tokio::test]
async fn the_query_is_the_librarys_request() {
    let app = app();
    let body = ok(
        &app,
        "/api/orbit?kp=0.6&kd=0&rtol=1e-10&warmup_x0=2.5,0,0,0&warmup_time=50",
    )
    .await;
    let request: OrbitRequest = serde_json::from_value(json!({
        "kp": 0.6, "kd": 0.0, "rtol": 1e-10, "warmup_x0": [2.5, 0, 0, 0], "warmup_time": 50
    }))
    .unwrap();
    let preset = request.preset(&Preset::paper()).unwrap();
    let model = preset.model().unwrap();
    let expected = orbit_report(provenance(&[]), &model, &request.options()).unwrap();
    assert_eq!(body, serde_json::to_value(expected).unwrap());
    assert_eq!(body["rtol"], json!(1e-10));
    // An option of the request out of range is refused naming its field.
    let b = refused(&app, "/api/orbit?warmup_x0=1,2").await;
    assert_eq!(
        (&b["field"], &b["value"]),
        (&json!("warmup_x0"), &json!("1,2"))
    );
    let b = refused(&app, "/api/orbit?kp=0.5&atol=-1").await;
    assert_eq!((&b["field"], &b["value"]), (&json!("atol"), &json!(-1.0)));
}

#[tokio::test]
async fn design_answers_the_librarys_report() {
    let app = app();
    let body = ok(
        &app,
        "/api/design?kp=0.5&kd=0.03&map_points=3&range=fluid.viscosity_pa_s=0.2:0.3",
    )
    .await;
    let mut request = DesignRequest::default();
    request.map_points = 3;
    request.ranges = vec![RangeSpec::Text("fluid.viscosity_pa_s=0.2:0.3".into())];
    let expected = design_report(provenance(&[]), &paper_at(0.5, 0.03), &request).unwrap();
    assert_eq!(body, serde_json::to_value(&expected).unwrap());
    // Above the exact kd_min at kp = 0.5 (the library's, computed directly).
    let exact = kd_min(
        &paper_at(0.5, 0.0).model().unwrap(),
        Method::Exact(Damping::Fluid),
    )
    .unwrap();
    let op = &body["bound"]["operating_point"];
    assert_eq!(op["kd_min_a_s_per_rad"], json!(exact));
    assert_eq!(op["cycle_free"], true);
    assert_eq!(body["stability_map"]["rows"].as_array().unwrap().len(), 9);
    assert!(body["bound"]["robust"]["worst"].is_array());
}

#[tokio::test]
async fn bad_design_queries_get_400_with_field_value_and_range() {
    let app = app();
    let b = refused(&app, "/api/design?map_points=2").await;
    assert_eq!(
        (&b["field"], &b["value"]),
        (&json!("map_points"), &json!(2.0))
    );
    assert!(b["allowed"].as_str().unwrap().contains("3..=60"));
    // 60² points is over the server's map limit (2500).
    let b = refused(&app, "/api/design?map_points=60").await;
    assert_eq!(
        (&b["field"], &b["value"]),
        (&json!("map_points"), &json!(60))
    );
    assert!(b["allowed"].as_str().unwrap().contains("2500 points"));
    let b = refused(&app, "/api/design?range=fluid.viscosity_pa_s=0.3:0.1").await;
    assert_eq!(b["field"], "range fluid.viscosity_pa_s (LO)");
    assert_eq!(b["value"], json!(0.3));
    let b = refused(&app, "/api/design?range=viscosity").await;
    assert_eq!(
        (&b["field"], &b["value"]),
        (&json!("range"), &json!("viscosity"))
    );
    let b = refused(
        &app,
        "/api/design?kp=0.5&kd=0.03&range=kd=0:0.1&map_points=3",
    )
    .await;
    assert_eq!((&b["field"], &b["value"]), (&json!("range"), &json!("kd")));
    let five = "&range=fluid.viscosity_pa_s=0.2:0.3".repeat(5);
    let b = refused(&app, &format!("/api/design?map_points=3{five}")).await;
    assert_eq!((&b["field"], &b["value"]), (&json!("range"), &json!(5)));
    let b = refused(&app, "/api/design?map_point=3").await;
    assert_eq!(
        (&b["field"], &b["value"]),
        (&json!("query"), &json!("map_point"))
    );
}

/// The NDJSON records of a map answer.
async fn map_records(app: &Router, uri: &str) -> Vec<Value> {
    let req = Request::get(uri).body(Body::empty()).unwrap();
    let (status, body) = request(app, req).await;
    assert_eq!(status, StatusCode::OK, "{}", String::from_utf8_lossy(&body));
    String::from_utf8(body)
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

#[tokio::test]
async fn map_streams_the_header_every_point_and_the_end() {
    let app = app();
    let records = map_records(
        &app,
        "/api/map?x=kp=0.2:0.8:3&y=kd=0:0.04:2&t_end=60&boundary_points=3",
    )
    .await;
    assert_eq!(records.len(), 1 + 6 + 1);
    let header = &records[0];
    assert_eq!(header["x_column"], "kp_a_per_rad");
    assert_eq!(header["y_column"], "kd_a_s_per_rad");
    assert_eq!(header["points"], 6);
    assert_eq!(header["exact_boundary"], "continuous_hurwitz");
    let boundary = header["boundary"].as_array().unwrap();
    assert_eq!(boundary.len(), 3);
    for b in boundary {
        let kp = b["kp_a_per_rad"].as_f64().unwrap();
        let model = paper_at(kp, 0.0).model().unwrap();
        let exact = kd_min(&model, Method::Exact(Damping::Fluid)).unwrap();
        assert_eq!(b["kd_min_a_s_per_rad"], json!(exact), "kp = {kp}");
    }
    let mut options = PointOptions::default();
    options.scenario.end_s = 60.0;
    options.simulation.max_steps = Limits::default().max_steps;
    let mut seen: Vec<u64> = Vec::new();
    for row in &records[1..7] {
        let (kp, kd) = (
            row["kp_a_per_rad"].as_f64().unwrap(),
            row["kd_a_s_per_rad"].as_f64().unwrap(),
        );
        let expected = evaluate_preset(&paper_at(kp, kd), &options);
        assert_eq!(row["class"], expected.class.as_str(), "kp {kp}, kd {kd}");
        assert_eq!(row["amplitude_rad"], json!(expected.amplitude_rad));
        assert_eq!(row["frequency_hz"], json!(expected.frequency_hz));
        assert_eq!(row["decided_by"], expected.decided_by.as_str());
        seen.push(row["index"].as_u64().unwrap());
    }
    seen.sort();
    assert_eq!(seen, vec![0, 1, 2, 3, 4, 5]);
    assert_eq!(records[7]["complete"], true);
    assert_eq!(records[7]["computed"], 6);
}

#[tokio::test]
async fn presets_download_as_toml_and_upload_for_later_queries() {
    let app = app();
    let body = ok(&app, "/api/preset?set=fluid.viscosity_pa_s=0.2&kp=0.8").await;
    assert_eq!(body["name"], "paper");
    assert_eq!(body["sampled"], false);
    let value = |key: &str| {
        body["values"]
            .as_array()
            .unwrap()
            .iter()
            .find(|v| v["key"] == key)
            .map(|v| v["value"].clone())
    };
    assert_eq!(value("fluid.viscosity_pa_s"), Some(json!(0.2)));
    assert_eq!(value("kp"), Some(json!(0.8)));
    // The words the page's controller picker starts from.
    assert_eq!(body["controller_kind"], "pd");
    assert!(body.get("anti_windup").is_none(), "{body}");
    let pid = ok(
        &app,
        "/api/preset?set=controller.kind=pid&set=controller.ki_a_per_rad_s=0.01\
         &set=controller.anti_windup=clamping",
    )
    .await;
    assert_eq!(pid["controller_kind"], "pid");
    assert_eq!(pid["anti_windup"], "clamping");
    // The downloaded TOML is the edited preset.
    let req = Request::get("/api/preset?format=toml&set=fluid.viscosity_pa_s=0.2&kp=0.8")
        .body(Body::empty())
        .unwrap();
    let (status, toml) = request(&app, req).await;
    assert_eq!(status, StatusCode::OK);
    let edited = Preset::from_toml_str(std::str::from_utf8(&toml).unwrap()).unwrap();
    let expected = paper_at(0.8, 0.0)
        .with_settings(&["fluid.viscosity_pa_s=0.2".parse().unwrap()])
        .unwrap();
    assert_eq!(edited, expected);
    // Uploaded, it answers under its id like the library with that preset.
    let mut text = Preset::builtin_text("paper-rig").unwrap().to_string();
    text = text.replace("name = \"paper-rig\"", "name = \"my-rig\"");
    let req = Request::post("/api/preset")
        .body(Body::from(text.clone()))
        .unwrap();
    let (status, body) = request(&app, req).await;
    assert_eq!(status, StatusCode::OK);
    let answer: Value = serde_json::from_slice(&body).unwrap();
    assert_eq!(answer["name"], "my-rig");
    assert_eq!(answer["sampled"], true);
    let id = answer["id"].as_str().unwrap();
    let body = ok(&app, &format!("/api/predict?preset={id}&kp=0.5&kd=0")).await;
    let model = Preset::from_toml_str(&text)
        .unwrap()
        .with_gains(0.5, 0.0)
        .unwrap();
    let expected = prediction_report(
        Provenance {
            preset: "my-rig".into(),
            settings: vec![],
        },
        &model.model().unwrap(),
        &PredictionOptions::default(),
    )
    .unwrap();
    assert_eq!(body, serde_json::to_value(expected).unwrap());
    // A TOML that is not a preset is refused.
    let req = Request::post("/api/preset")
        .body(Body::from("name = 3"))
        .unwrap();
    let (status, body) = request(&app, req).await;
    assert_eq!(status, StatusCode::BAD_REQUEST);
    let body: Value = serde_json::from_slice(&body).unwrap();
    assert_eq!(body["field"], "preset");
}

/// The 400 body of `uri`.
async fn refused(app: &Router, uri: &str) -> Value {
    let (status, body) = get(app, uri).await;
    assert_eq!(status, StatusCode::BAD_REQUEST, "{uri}: {body}");
    for key in ["field", "value", "allowed", "message"] {
        assert!(body.get(key).is_some(), "{uri}: no {key} in {body}");
    }
    body
}

#[tokio::test]
async fn bad_queries_get_400_with_field_value_and_range() {
    let app = app();
    let b = refused(&app, "/api/simulate?kd=-1").await;
    assert_eq!(b["field"], "controller.kd_a_s_per_rad");
    assert_eq!(b["value"], json!(-1.0));
    assert!(b["allowed"].as_str().unwrap().contains(">= 0"));
    let b = refused(&app, "/api/predict?kp=abc").await;
    assert_eq!(
        (b["field"].clone(), b["value"].clone()),
        (json!("kp"), json!("abc"))
    );
    let b = refused(&app, "/api/predict?kP=0.5").await;
    assert_eq!(
        (b["field"].clone(), b["value"].clone()),
        (json!("query"), json!("kP"))
    );
    let b = refused(&app, "/api/predict?kp=0.5&kp=0.6").await;
    assert_eq!(b["field"], "kp");
    let b = refused(&app, "/api/predict?set=magnetic.nonsense=1").await;
    assert_eq!(
        (b["field"].clone(), b["value"].clone()),
        (json!("set"), json!("magnetic.nonsense"))
    );
    let b = refused(&app, "/api/predict?set=fluid.viscosity_pa_s=-2").await;
    assert_eq!(b["field"], "fluid.viscosity_pa_s");
    let b = refused(&app, "/api/predict?set=fluid.yield_stress.law=cubic").await;
    assert_eq!(b["field"], "set");
    assert!(b["message"].as_str().unwrap().contains("cubic"));
    let b = refused(&app, "/api/predict?preset=nope").await;
    assert_eq!(
        (b["field"].clone(), b["value"].clone()),
        (json!("preset"), json!("nope"))
    );
    let b = refused(&app, "/api/predict?damping=wet").await;
    assert_eq!(b["field"], "damping");
    let b = refused(&app, "/api/simulate?t_end=1e9").await;
    assert_eq!(b["field"], "t_end");
    let b = refused(&app, "/api/simulate?t_end=nan").await;
    assert_eq!(b["field"], "t_end");
    let b = refused(&app, "/api/trajectory?t_end=3000&sample_rate=1000").await;
    assert_eq!(b["field"], "sample_rate");
    let b = refused(&app, "/api/simulate?rtol=2").await;
    assert_eq!(b["field"], "rtol");
    let b = refused(&app, "/api/simulate?x0=1,2").await;
    assert_eq!(b["field"], "x0");
    let b = refused(&app, "/api/orbit?rtol=0.1").await;
    assert_eq!(b["field"], "rtol");
    let b = refused(&app, "/api/bound?max_t_end=1e7").await;
    assert_eq!(b["field"], "max_t_end");
    let b = refused(&app, "/api/map?x=kp=0:1:1000&y=kd=0:0.05:1000").await;
    assert_eq!(b["field"], "points");
    let b = refused(&app, "/api/map?x=kp=0:1:50&y=kd=0:0.05:50&t_end=1000").await;
    assert_eq!(b["field"], "t_end");
    let b = refused(&app, "/api/map?x=kp=1:0:3").await;
    assert_eq!(b["field"], "x");
    let b = refused(&app, "/api/map?x=kd=0:0.01:3&y=kd=0:0.05:2").await;
    assert_eq!(b["field"], "y");
    let b = refused(
        &app,
        &format!("/api/predict?kp=0.5&x={}", "a".repeat(20_000)),
    )
    .await;
    assert_eq!(b["field"], "query");
}

#[tokio::test]
async fn other_statuses_are_json_too() {
    let app = app();
    let (status, body) = get(&app, "/api/nothing").await;
    assert_eq!(status, StatusCode::NOT_FOUND);
    assert!(body["message"].is_string());
    // No computation slot at all: 503, at once.
    let (status, _) = get(&app_with(limits(|l| l.max_jobs = 0)), "/api/predict").await;
    assert_eq!(status, StatusCode::SERVICE_UNAVAILABLE);
    // Past the answer time: 504 (the run itself finishes in the background).
    let slow = app_with(limits(|l| l.timeout = Duration::from_millis(1)));
    let (status, body) = get(&slow, "/api/simulate?t_end=3600").await;
    assert_eq!(status, StatusCode::GATEWAY_TIMEOUT, "{body}");
}

fn limits(edit: impl FnOnce(&mut Limits)) -> Limits {
    let mut l = Limits::default();
    edit(&mut l);
    l
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_long_map_does_not_hold_up_other_requests() {
    let app = app();
    let map_app = app.clone();
    let started = Instant::now();
    // 100 runs of the sampled rig for 100 s: seconds of work on two cores.
    let map = tokio::spawn(async move {
        let uri = "/api/map?preset=paper-rig&x=kp=0.3:1:10&y=kd=0:0.03:10&t_end=100";
        map_records(&map_app, uri).await;
        started.elapsed()
    });
    tokio::time::sleep(Duration::from_millis(100)).await;
    let t = Instant::now();
    ok(&app, "/api/predict?kp=0.5").await;
    ok(&app, "/api/bound?kp=0.5&simulated=false").await;
    let fast = t.elapsed() + Duration::from_millis(100);
    let slow = map.await.unwrap();
    assert!(
        fast < slow,
        "predict and bound took {fast:?}, the map {slow:?}: they waited for it"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_map_stops_when_its_client_goes_away() {
    let app = app_with(limits(|l| l.max_maps = 1));
    // 2500 runs of the sampled rig for 100 s: a minute of work on two cores.
    let uri = "/api/map?preset=paper-rig&x=kp=0.3:1:50&y=kd=0:0.03:50&t_end=100";
    let response = app
        .clone()
        .oneshot(Request::get(uri).body(Body::empty()).unwrap())
        .await
        .unwrap();
    assert_eq!(response.status(), StatusCode::OK);
    drop(response); // the client reads the header and leaves
                    // The one map slot frees once the row in progress (50 points) is done,
                    // long before the 2500 points would be.
    let t = Instant::now();
    loop {
        let req = Request::get("/api/map?x=kp=0.5:0.5:1&y=kd=0:0:1&t_end=1")
            .body(Body::empty())
            .unwrap();
        let (status, _) = request(&app, req).await;
        if status == StatusCode::OK {
            break;
        }
        assert_eq!(status, StatusCode::SERVICE_UNAVAILABLE);
        assert!(
            t.elapsed() < Duration::from_secs(15),
            "the abandoned map still runs"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

#[tokio::test]
async fn the_page_and_its_assets_are_embedded() {
    let app = app();
    let (status, page) = request(&app, Request::get("/").body(Body::empty()).unwrap()).await;
    assert_eq!(status, StatusCode::OK);
    let page = String::from_utf8(page).unwrap();
    let script = format!(
        "/assets/vendor/uPlot-{}.iife.min.js",
        mrlc_serve::assets::UPLOT_VERSION
    );
    assert!(page.contains(&script));
    assert!(
        !page.contains("http://") && !page.contains("https://"),
        "no off-site links"
    );
    for path in [script.as_str(), "/assets/app.js", "/assets/app.css"] {
        let (status, body) = request(&app, Request::get(path).body(Body::empty()).unwrap()).await;
        assert_eq!(status, StatusCode::OK, "{path}");
        assert!(body.len() > 100, "{path}");
    }
    // The committed asset is the version the lockfile pins.
    let lock: Value = serde_json::from_str(include_str!("../web/package-lock.json")).unwrap();
    assert_eq!(
        lock["packages"]["node_modules/uplot"]["version"],
        mrlc_serve::assets::UPLOT_VERSION
    );
}

/// A sine to track (docs/references.md): the summary carries the
/// library's tracking report, the trajectory the reference and its error,
/// and a table's file is refused (the server reads no files).
#[tokio::test]
async fn a_tracking_run_answers_the_librarys_tracking_report() {
    use mrlc_core::model::excitation::Excitation;
    use mrlc_core::model::reference::{Reference, Sine};
    use mrlc_core::tracking::{TrackingOptions, TrackingSamples};
    let app = app();
    let query = "kp=0.5&kd=0.1&x0=0,0,0,0&t_end=400&reference=sine:0,0.1,0.05";
    let body = ok(&app, &format!("/api/simulate?{query}")).await;
    let model = paper_at(0.5, 0.1).model().unwrap();
    let reference = Reference::Sine(Sine {
        offset_rad: 0.0,
        amplitude_rad: 0.1,
        frequency_hz: 0.05,
        phase_rad: 0.0,
    });
    let scenario = Scenario {
        initial_state: [0.0; 4],
        end_s: 400.0,
        excitation: Excitation {
            reference: Some(reference),
            current_pulse: None,
        },
        ..Scenario::default()
    };
    let mut options = SimulationOptions::default();
    options.sample_rate_hz = Some(100.0);
    options.max_steps = Limits::default().max_steps;
    let mut tracked = TrackingSamples::default();
    let sim =
        mrlc_core::simulate(&model, &scenario, &options, |s: &Sample| tracked.push(s)).unwrap();
    let run = Run {
        model: &model,
        scenario: &scenario,
        options: &options,
        simulation: &sim,
    };
    let mut summary = simulation_summary(provenance(&[]), &run);
    summary.tracking = tracked
        .report(&scenario.excitation, &TrackingOptions::default())
        .transpose()
        .unwrap();
    assert_eq!(body, serde_json::to_value(&summary).unwrap());
    assert_eq!(body["tracking"]["class"], "tracking");
    let trajectory = ok(&app, &format!("/api/trajectory?{query}")).await;
    assert_eq!(trajectory["summary"], body);
    let columns = trajectory["trajectory"].as_object().unwrap();
    assert_eq!(columns["reference_rad"].as_array().unwrap().len(), 40_001);
    let (status, body) = get(&app, "/api/simulate?reference=table:ref.csv").await;
    assert_eq!(status, StatusCode::BAD_REQUEST, "{body}");
    assert!(body.to_string().contains("read by the front end"), "{body}");
}

/// A run that sticks by friction: /api/trajectory answers every stick
/// (stuck.csv's rows, the library's), a run that never sticks none.
#[tokio::test]
async fn a_trajectory_answers_the_sticks_of_the_run() {
    let app = app();
    let settings = ["load.coulomb_friction_n_m=0.03", "load.stiction_n_m=0.05"];
    let query = format!(
        "kp=0.5&kd=0.03&t_end=100&sample_rate=10&set={}&set={}",
        settings[0], settings[1]
    );
    let answer = ok(&app, &format!("/api/trajectory?{query}")).await;
    let model = paper_at(0.5, 0.03)
        .with_settings(&settings.map(|s| s.parse().unwrap()))
        .unwrap()
        .model()
        .unwrap();
    let scenario = Scenario {
        end_s: 100.0,
        ..Scenario::default()
    };
    let mut options = SimulationOptions::default();
    options.sample_rate_hz = Some(10.0);
    options.max_steps = Limits::default().max_steps;
    let sim = mrlc_core::simulate(&model, &scenario, &options, |_: &Sample| {}).unwrap();
    assert!(!sim.stuck.is_empty());
    assert_eq!(answer["stuck"], serde_json::to_value(&sim.stuck).unwrap());
    assert_eq!(answer["summary"]["stuck"]["count"], sim.stuck.len());
    let plain = ok(
        &app,
        "/api/trajectory?kp=0.5&kd=0.03&t_end=10&sample_rate=10",
    )
    .await;
    assert!(plain.get("stuck").is_none());
}

/// /api/design with a reference carries the library's tracking check; a
/// bad one is a 400 naming its field.
#[tokio::test]
async fn design_with_a_reference_answers_its_tracking_check() {
    let app = app();
    let base = "kp=0.5&kd=0.1&map_points=3";
    let answer = ok(
        &app,
        &format!("/api/design?{base}&reference=sine:0,0.1,0.05&tracking_t_end=400"),
    )
    .await;
    let tracking = &answer["tracking"];
    assert_eq!(tracking["report"]["class"], "tracking");
    assert_eq!(tracking["t_end_s"], 400.0);
    let simulated = ok(
        &app,
        "/api/simulate?kp=0.5&kd=0.1&x0=0,0,0,0&t_end=400&reference=sine:0,0.1,0.05",
    )
    .await;
    assert_eq!(tracking["report"], simulated["tracking"]);
    let (status, body) = get(&app, &format!("/api/design?{base}&reference=sine:0,0.1,-1")).await;
    assert_eq!(status, StatusCode::BAD_REQUEST, "{body}");
    assert_eq!(body["field"], "sine frequency_hz");
    let (status, body) = get(&app, &format!("/api/design?{base}&reference=step:1,0.1")).await;
    assert_eq!(status, StatusCode::BAD_REQUEST, "{body}");
    assert_eq!(body["field"], "reference");
    assert!(body["message"]
        .as_str()
        .unwrap()
        .contains("a step has no tracking report"));
    let (status, body) = get(&app, &format!("/api/design?{base}&settling=10")).await;
    assert_eq!(status, StatusCode::BAD_REQUEST, "{body}");
    assert_eq!(body["field"], "settling_s");
}
