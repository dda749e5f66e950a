//! The JSON endpoints but the map: each parses its query, checks the size
//! of what it asks for, runs the library on the blocking pool and answers
//! with the library's report record — the keys of the CLI's `--json`.

use crate::error::ApiError;
use crate::query::Query;
use crate::state::{AppState, BasePreset, Resolved};
use axum::extract::{RawQuery, State};
use axum::http::{header, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::Json;
use mrlc_core::decide::Run;
use mrlc_core::model::controller::{Controller, ControllerKind};
use mrlc_core::prediction::{nyquist as nyquist_diagram, NyquistDiagram};
use mrlc_core::preset::{AntiWindupKind, Key, ValueKind};
use mrlc_core::report::trajectory::TrajectoryColumns;
use mrlc_core::report::{
    bound_report, orbit_report, prediction_report, simulation_summary, SimulationSummary,
};
use mrlc_core::request::{
    at_gains, BoundRequest, NyquistRequest, OrbitRequest, PredictRequest, SimulateRequest,
};
use mrlc_core::simulate::{Sample, StuckInterval, Termination};
use mrlc_core::tracking::{TrackingError, TrackingOptions, TrackingSamples};
use mrlc_core::validate::{at_most, positive};
use mrlc_core::{Scenario, SimulationOptions};
use serde::{Deserialize, Serialize};

/// The library's refusal as a 400.
pub(crate) fn out_of_range(e: mrlc_core::validate::OutOfRange) -> ApiError {
    ApiError::out_of_range(&e)
}

/// A simulation as a request asks for it.
struct SimRequest {
    resolved: Resolved,
    scenario: Scenario,
    options: SimulationOptions,
    /// How a run tracking a reference other than a step is read.
    tracking: TrackingOptions,
}

/// Bounds a simulation by the server's limits and builds it (the
/// request's defaults: the library's; a run samples at `sample_rate`,
/// by default at least 100 Hz and 50 samples a period).
fn sim_request(
    state: &AppState,
    query: Query<SimulateRequest>,
    sampled: bool,
) -> Result<SimRequest, ApiError> {
    let limits = state.limits();
    let mut request = query.request;
    at_most(
        "t_end",
        request.t_end_s,
        limits.max_t_end_s,
        "s (the server's limit)",
    )
    .map_err(out_of_range)?;
    let mut resolved = state.resolve(&query.choice)?;
    resolved.preset = request.preset(&resolved.preset)?;
    let rate = request.sample_rate_hz(&resolved.preset.model()?);
    positive("sample_rate", rate, "Hz").map_err(out_of_range)?;
    let samples = (request.t_end_s * rate).floor() + 1.0;
    // A tracking run is sampled for its report, answered or not.
    let scenario = request.scenario();
    let sampled = sampled || scenario.excitation.tracked().is_some();
    if sampled && samples > limits.max_samples {
        return Err(ApiError::bad(
            "sample_rate",
            rate,
            format!(
                "at most {} samples per answer: t_end × sample_rate + 1 = {samples}; lower the rate or shorten t_end",
                limits.max_samples
            ),
        ));
    }
    request.max_steps = request.max_steps.min(limits.max_steps);
    scenario.validate()?;
    let tracking = request.tracking_options().map_err(out_of_range)?;
    let options = request.options(sampled.then_some(rate));
    options.validate()?;
    Ok(SimRequest {
        resolved,
        scenario,
        options,
        tracking,
    })
}

/// What a run answers: its summary, its samples (when it samples), the
/// controller that names their columns, and its sticks by friction.
type Ran = (
    SimulationSummary,
    Vec<Sample>,
    Controller,
    Vec<StuckInterval>,
);

/// Runs `r`, keeping the samples when it samples.
fn simulate(r: &SimRequest) -> Result<Ran, ApiError> {
    let model = r.resolved.preset.model()?;
    let mut samples = Vec::new();
    let mut tracked = TrackingSamples::default();
    let sim = mrlc_core::simulate(&model, &r.scenario, &r.options, |s: &Sample| {
        tracked.push(s);
        samples.push(*s)
    })?;
    let run = Run {
        model: &model,
        scenario: &r.scenario,
        options: &r.options,
        simulation: &sim,
    };
    let mut summary = simulation_summary(r.resolved.provenance.clone(), &run);
    if sim.termination == Termination::Completed {
        summary.tracking = tracked
            .report(&r.scenario.excitation, &r.tracking)
            .transpose()
            .map_err(|e| match e {
                TrackingError::OutOfRange(o) => ApiError::out_of_range(&o),
                other => ApiError::other(StatusCode::INTERNAL_SERVER_ERROR, other.to_string()),
            })?;
    }
    Ok((summary, samples, *model.controller(), sim.stuck))
}

/// The samples as the CLI's `trajectory.csv`: its header (a controller's
/// states under the law's names), then one row per sample.
fn trajectory_csv(controller: &Controller, samples: &[Sample]) -> Result<Vec<u8>, ApiError> {
    let failed = |e: &dyn std::fmt::Display| {
        ApiError::other(StatusCode::INTERNAL_SERVER_ERROR, e.to_string())
    };
    let mut writer = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(Vec::new());
    writer
        .write_record(TrajectoryColumns::names(
            controller,
            samples.first().is_some_and(|s| s.reference_rad.is_some()),
        ))
        .map_err(|e| failed(&e))?;
    for sample in samples {
        writer.serialize(sample).map_err(|e| failed(&e))?;
    }
    writer.into_inner().map_err(|e| failed(&e))
}

/// `GET /api/simulate`: the run's summary (`simulate --json`).
pub async fn simulate_summary(
    State(state): State<AppState>,
    RawQuery(raw): RawQuery,
) -> Result<Json<SimulationSummary>, ApiError> {
    let query = Query::parse(raw.as_deref(), &[])?;
    let request = sim_request(&state, query, false)?;
    let (summary, _, _, _) = state.compute(move || simulate(&request)).await?;
    Ok(Json(summary))
}

/// The answer of `/api/trajectory`: the summary and the samples by
/// column (the columns of `trajectory.csv`).
#[derive(Debug, Serialize)]
pub struct TrajectoryAnswer {
    /// As `simulate --json`.
    pub summary: SimulationSummary,
    /// The samples at `sample_rate`.
    pub trajectory: TrajectoryColumns,
    /// Every stick of the link by friction, in time order (`stuck.csv`'s
    /// rows; absent when it never stuck).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub stuck: Vec<StuckInterval>,
}

/// `GET /api/trajectory`: summary and samples as JSON, or with
/// `format=csv` the run's `trajectory.csv`.
pub async fn trajectory(
    State(state): State<AppState>,
    RawQuery(raw): RawQuery,
) -> Result<Response, ApiError> {
    let query = Query::parse(raw.as_deref(), &["format"])?;
    let csv = query.own_choice("format", &["json", "csv"])? == "csv";
    let request = sim_request(&state, query, true)?;
    let (summary, samples, controller, stuck) = state.compute(move || simulate(&request)).await?;
    if !csv {
        return Ok(Json(TrajectoryAnswer {
            summary,
            trajectory: TrajectoryColumns::new(&controller, &samples),
            stuck,
        })
        .into_response());
    }
    let body = trajectory_csv(&controller, &samples)?;
    Ok(attachment(
        "text/csv; charset=utf-8",
        "trajectory.csv",
        body,
    ))
}

fn attachment(content_type: &'static str, name: &str, body: Vec<u8>) -> Response {
    (
        [
            (header::CONTENT_TYPE, content_type.to_string()),
            (
                header::CONTENT_DISPOSITION,
                format!("attachment; filename=\"{name}\""),
            ),
        ],
        body,
    )
        .into_response()
}

/// `GET /api/predict` (`predict --json`): the query is the library's
/// `PredictRequest` (`damping`, `roll_off`, the gains).
pub async fn predict(
    State(state): State<AppState>,
    RawQuery(raw): RawQuery,
) -> Result<Response, ApiError> {
    let query: Query<PredictRequest> = Query::parse(raw.as_deref(), &[])?;
    let resolved = state.resolve(&query.choice)?;
    let preset = query.request.preset(&resolved.preset)?;
    let options = query.request.options();
    let report = state
        .compute(move || {
            let model = preset.model()?;
            Ok(prediction_report(resolved.provenance, &model, &options)?)
        })
        .await?;
    Ok(Json(report).into_response())
}

/// `GET /api/bound` (`bound --json`): the query is the library's
/// `BoundRequest` (kd_min at `kp`, or kp_max at `kd`, both: the operating
/// point; `simulated`, `tolerance`, `t_end`, `max_t_end`, `damping`,
/// `solve`, `confirm`, `range`), its probe runs bounded by the limits.
pub async fn bound(
    State(state): State<AppState>,
    RawQuery(raw): RawQuery,
) -> Result<Response, ApiError> {
    let query: Query<BoundRequest> = Query::parse(raw.as_deref(), &[])?;
    let resolved = state.resolve(&query.choice)?;
    let mut request = query.request;
    // The server bisects unless told not to, at one gain or both
    // (docs/serve.md); the page asks `simulated=false`.
    request.simulated.get_or_insert(true);
    let limits = state.limits();
    for (name, value) in [
        ("t_end", request.t_end_s),
        ("max_t_end", request.max_t_end_s),
    ] {
        at_most(name, value, limits.max_t_end_s, "s (the server's limit)").map_err(out_of_range)?;
    }
    request.max_steps = request.max_steps.min(limits.max_steps);
    let report = state
        .compute(move || {
            Ok(bound_report(
                resolved.provenance,
                &resolved.preset,
                &request,
            )?)
        })
        .await?;
    Ok(Json(report).into_response())
}

/// `GET /api/orbit` (`orbit --json`): the query is the library's
/// `OrbitRequest` (`rtol`, `atol`, `warmup_x0`, `warmup_time`), bounded by
/// the limits.
pub async fn orbit(
    State(state): State<AppState>,
    RawQuery(raw): RawQuery,
) -> Result<Response, ApiError> {
    let query: Query<OrbitRequest> = Query::parse(raw.as_deref(), &[])?;
    let resolved = state.resolve(&query.choice)?;
    let mut request = query.request;
    let preset = request.preset(&resolved.preset)?;
    let limits = state.limits();
    at_most(
        "warmup_time",
        request.warmup_duration_s,
        limits.max_t_end_s,
        "s (the server's limit)",
    )
    .map_err(out_of_range)?;
    request.max_steps = request.max_steps.min(limits.max_steps);
    request
        .validate()
        .map_err(|e| ApiError::from(mrlc_core::report::ReportError::Orbit(e)))?;
    let options = request.options();
    let report = state
        .compute(move || {
            let model = preset.model()?;
            orbit_report(resolved.provenance, &model, &options).map_err(|e| {
                let mut error = ApiError::from(e);
                if error.status == StatusCode::UNPROCESSABLE_ENTITY {
                    error.message = format!(
                        "no periodic orbit found for kp = {} A/rad, kd = {} A·s/rad: {}",
                        model.kp_a_per_rad(),
                        model.kd_a_s_per_rad(),
                        error.message
                    );
                }
                error
            })
        })
        .await?;
    Ok(Json(report).into_response())
}

/// `GET /api/nyquist` (`describe --out`'s `nyquist.json`): the loop seen
/// by the roll-off, the −1/N(A) locus and their intersections, the
/// library's [`NyquistDiagram`]; the query is the library's
/// `NyquistRequest` (`damping`, `roll_off` clutch-law | paper-dead-zone,
/// `loop_points`, `locus_points`, the gains).
pub async fn nyquist(
    State(state): State<AppState>,
    RawQuery(raw): RawQuery,
) -> Result<Json<NyquistDiagram>, ApiError> {
    let query: Query<NyquistRequest> = Query::parse(raw.as_deref(), &[])?;
    query.request.validate().map_err(out_of_range)?;
    let resolved = state.resolve(&query.choice)?;
    let preset = query.request.preset(&resolved.preset)?;
    let options = query.request.options();
    let diagram = state
        .compute(move || Ok(nyquist_diagram(&preset.model()?, &options)?))
        .await?;
    Ok(Json(diagram))
}

/// One value of a preset, for the page's controls.
#[derive(Debug, Serialize)]
pub struct PresetValue {
    /// The key (`mrlc preset keys`).
    pub key: &'static str,
    /// Its unit.
    pub unit: &'static str,
    /// Its value in that unit.
    pub value: f64,
}

/// The answer of `/api/preset`.
#[derive(Debug, Serialize)]
pub struct PresetAnswer {
    /// The id to name it with `preset=` (a built-in name, an upload's id,
    /// or `None` for the server's start preset).
    pub id: Option<String>,
    /// The preset's name.
    pub name: String,
    /// The settings applied, `key=value`.
    pub settings: Vec<String>,
    /// Whether its controller is sampled.
    pub sampled: bool,
    /// Every numeric value it has, by key.
    pub values: Vec<PresetValue>,
    /// The controller's family (`controller.kind`), for the page's picker.
    pub controller_kind: ControllerKind,
    /// A PID's anti-windup (`controller.anti_windup`), when the preset
    /// names one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub anti_windup: Option<AntiWindupKind>,
    /// The preset with the settings applied, as TOML.
    pub toml: String,
}

fn preset_answer(id: Option<String>, r: &Resolved) -> Result<PresetAnswer, ApiError> {
    let values = Key::all()
        .into_iter()
        .filter(|k| !matches!(k, Key::Value(i) if i.kind == ValueKind::Text))
        .filter_map(|k| {
            k.get(&r.preset).ok().map(|value| PresetValue {
                key: k.name(),
                unit: k.unit(),
                value,
            })
        })
        .collect();
    Ok(PresetAnswer {
        id,
        name: r.preset.name.clone(),
        settings: r.provenance.settings.clone(),
        sampled: r.preset.clock()?.sample_period_s().is_some(),
        values,
        controller_kind: r.preset.controller.kind,
        anti_windup: r.preset.controller.anti_windup,
        toml: r.preset.to_toml_string(),
    })
}

/// The gains of a `/api/preset` query (default: the preset's).
#[derive(Debug, Default, Deserialize)]
#[serde(deny_unknown_fields, default)]
struct Gains {
    #[serde(alias = "kp")]
    kp_a_per_rad: Option<f64>,
    #[serde(alias = "kd")]
    kd_a_s_per_rad: Option<f64>,
}

/// `GET /api/preset`: the preset a query names, its values and TOML; with
/// `format=toml` the TOML alone, as a download (`mrlc --config` reads it).
pub async fn preset(
    State(state): State<AppState>,
    RawQuery(raw): RawQuery,
) -> Result<Response, ApiError> {
    let query: Query<Gains> = Query::parse(raw.as_deref(), &["format"])?;
    let toml = query.own_choice("format", &["json", "toml"])? == "toml";
    let mut r = state.resolve(&query.choice)?;
    let gains = &query.request;
    r.preset = at_gains(&r.preset, gains.kp_a_per_rad, gains.kd_a_s_per_rad)?;
    let answer = preset_answer(query.choice.preset.clone(), &r)?;
    if toml {
        let name = format!(
            "{}.toml",
            answer
                .name
                .replace(|c: char| !c.is_ascii_alphanumeric() && c != '-', "_")
        );
        return Ok(attachment(
            "application/toml; charset=utf-8",
            &name,
            answer.toml.into_bytes(),
        ));
    }
    Ok(Json(answer).into_response())
}

/// `POST /api/preset` with a preset TOML as the body: keeps it and answers
/// as `GET /api/preset?preset=ID` would.
pub async fn upload(State(state): State<AppState>, body: String) -> Result<Response, ApiError> {
    let (id, base): (String, BasePreset) = state.upload(&body)?;
    let r = Resolved {
        provenance: mrlc_core::report::Provenance::new(&base.preset, Vec::new()),
        preset: base.preset,
    };
    Ok(Json(preset_answer(Some(id), &r)?).into_response())
}
