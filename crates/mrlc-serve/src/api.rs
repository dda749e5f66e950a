//! The JSON endpoints but the map: each parses its query, checks the size
//! of what it asks for, runs the library on the blocking pool and answers
//! with the library's report record — the keys of the CLI's `--json`.

use crate::error::ApiError;
use crate::query::Params;
use crate::state::{AppState, BasePreset, Resolved};
use axum::extract::{RawQuery, State};
use axum::http::{header, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::Json;
use mrlc_core::boundary::BoundaryOptions;
use mrlc_core::decide::Run;
use mrlc_core::linear::Damping;
use mrlc_core::model::excitation::{CurrentPulse, ReferenceStep};
use mrlc_core::orbit::ShootingOptions;
use mrlc_core::prediction::options::RollOffModel;
use mrlc_core::prediction::{
    nyquist as nyquist_diagram, NyquistDiagram, NyquistOptions, PredictionOptions,
};
use mrlc_core::preset::{Key, ValueKind};
use mrlc_core::report::trajectory::TrajectoryColumns;
use mrlc_core::report::{
    bound_report, orbit_report, prediction_report, simulation_summary, BoundRequest,
    SimulationSummary,
};
use mrlc_core::simulate::Sample;
use mrlc_core::validate::{at_most, positive};
use mrlc_core::{Scenario, SimulationOptions};
use serde::Serialize;

/// Parameters every model endpoint takes.
const MODEL: [&str; 4] = ["preset", "set", "kp", "kd"];

fn params(raw: &Option<String>, extra: &[&str]) -> Result<Params, ApiError> {
    let names: Vec<&str> = MODEL.iter().chain(extra).copied().collect();
    Params::parse(raw.as_deref(), &names)
}

/// The request's preset with its gains (`kp`, `kd`; default the preset's).
pub(crate) fn with_gains(state: &AppState, p: &Params) -> Result<Resolved, ApiError> {
    let mut r = state.resolve(p)?;
    let kp = p.number("kp")?.unwrap_or(r.preset.controller.kp_a_per_rad);
    let kd = p
        .number("kd")?
        .unwrap_or(r.preset.controller.kd_a_s_per_rad);
    r.preset = r.preset.with_gains(kp, kd)?;
    Ok(r)
}

/// A simulation as a request asks for it.
struct SimRequest {
    resolved: Resolved,
    scenario: Scenario,
    options: SimulationOptions,
}

const SIMULATE: [&str; 8] = [
    "t_end",
    "x0",
    "sample_rate",
    "rtol",
    "atol",
    "step",
    "pulse",
    "format",
];

/// Parses and bounds a simulation (the CLI's defaults: 300 s from
/// θ = 0.5 rad at rest, 100 Hz samples, rtol 1e-8, atol 1e-10).
fn sim_request(state: &AppState, p: &Params, sampled: bool) -> Result<SimRequest, ApiError> {
    let limits = state.limits();
    let t_end = p.number_or("t_end", 300.0)?;
    positive("t_end", t_end, "s").map_err(|e| ApiError::out_of_range(&e))?;
    at_most("t_end", t_end, limits.max_t_end_s, "s (the server's limit)")
        .map_err(|e| ApiError::out_of_range(&e))?;
    let rate = p.number_or("sample_rate", 100.0)?;
    positive("sample_rate", rate, "Hz").map_err(|e| ApiError::out_of_range(&e))?;
    let samples = (t_end * rate).floor() + 1.0;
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
    let mut scenario = Scenario {
        end_s: t_end,
        ..Scenario::default()
    };
    if let Some(v) = p.list("x0", 4)? {
        scenario.initial_state = [v[0], v[1], v[2], v[3]];
    }
    if let Some(v) = p.list("step", 2)? {
        scenario.excitation.reference_step = Some(ReferenceStep {
            time_s: v[0],
            position_rad: v[1],
        });
    }
    if let Some(v) = p.list("pulse", 3)? {
        scenario.excitation.current_pulse = Some(CurrentPulse {
            start_s: v[0],
            end_s: v[1],
            current_a: v[2],
        });
    }
    scenario.validate()?;
    let mut options = SimulationOptions::default();
    options.rtol = p.number_or("rtol", options.rtol)?;
    options.atol = p.number_or("atol", options.atol)?;
    options.max_steps = limits.max_steps;
    options.sample_rate_hz = sampled.then_some(rate);
    options.validate()?;
    Ok(SimRequest {
        resolved: with_gains(state, p)?,
        scenario,
        options,
    })
}

/// Runs `r`, keeping the samples when it samples.
fn simulate(r: &SimRequest) -> Result<(SimulationSummary, Vec<Sample>), ApiError> {
    let model = r.resolved.preset.model()?;
    let mut samples = Vec::new();
    let sim = mrlc_core::simulate(&model, &r.scenario, &r.options, |s: &Sample| {
        samples.push(*s)
    })?;
    let run = Run {
        model: &model,
        scenario: &r.scenario,
        options: &r.options,
        simulation: &sim,
    };
    Ok((
        simulation_summary(r.resolved.provenance.clone(), &run),
        samples,
    ))
}

/// `GET /api/simulate`: the run's summary (`simulate --json`).
pub async fn simulate_summary(
    State(state): State<AppState>,
    RawQuery(raw): RawQuery,
) -> Result<Json<SimulationSummary>, ApiError> {
    let p = params(&raw, &SIMULATE[..7])?;
    let request = sim_request(&state, &p, false)?;
    let (summary, _) = state.compute(move || simulate(&request)).await?;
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
}

/// `GET /api/trajectory`: summary and samples as JSON, or with
/// `format=csv` the run's `trajectory.csv`.
pub async fn trajectory(
    State(state): State<AppState>,
    RawQuery(raw): RawQuery,
) -> Result<Response, ApiError> {
    let p = params(&raw, &SIMULATE)?;
    let csv = p.choice("format", &["json", "csv"], "json")? == "csv";
    let request = sim_request(&state, &p, true)?;
    let (summary, trajectory) = state.compute(move || simulate(&request)).await?;
    if !csv {
        return Ok(Json(TrajectoryAnswer {
            summary,
            trajectory: TrajectoryColumns::new(&trajectory),
        })
        .into_response());
    }
    let mut writer = csv::Writer::from_writer(Vec::new());
    for sample in &trajectory {
        writer
            .serialize(sample)
            .map_err(|e| ApiError::other(StatusCode::INTERNAL_SERVER_ERROR, e.to_string()))?;
    }
    let body = writer
        .into_inner()
        .map_err(|e| ApiError::other(StatusCode::INTERNAL_SERVER_ERROR, e.to_string()))?;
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

/// `GET /api/predict` (`predict --json`): `damping` = fluid | paper,
/// `roll_off` = clutch-law-along-cycle | clutch-law | paper-dead-zone.
pub async fn predict(
    State(state): State<AppState>,
    RawQuery(raw): RawQuery,
) -> Result<Response, ApiError> {
    let p = params(&raw, &["damping", "roll_off"])?;
    let resolved = with_gains(&state, &p)?;
    let mut options = PredictionOptions::default();
    options.damping = damping(&p)?;
    options.roll_off = match p.choice(
        "roll_off",
        &["clutch-law-along-cycle", "clutch-law", "paper-dead-zone"],
        "clutch-law-along-cycle",
    )? {
        "clutch-law" => RollOffModel::ClutchLaw,
        "paper-dead-zone" => RollOffModel::PaperDeadZone,
        _ => RollOffModel::ClutchLawAlongCycle,
    };
    let report = state
        .compute(move || {
            let model = resolved.preset.model()?;
            Ok(prediction_report(resolved.provenance, &model, &options)?)
        })
        .await?;
    Ok(Json(report).into_response())
}

fn damping(p: &Params) -> Result<Damping, ApiError> {
    Ok(match p.choice("damping", &["fluid", "paper"], "fluid")? {
        "paper" => Damping::Paper,
        _ => Damping::Fluid,
    })
}

/// `GET /api/bound` (`bound --json`): kd_min at `kp` (default the
/// preset's), or kp_max at `kd`; `simulated=false` skips the bisection,
/// `tolerance`, `t_end` and `max_t_end` set it as the CLI's flags do.
pub async fn bound(
    State(state): State<AppState>,
    RawQuery(raw): RawQuery,
) -> Result<Response, ApiError> {
    let p = params(&raw, &["simulated", "tolerance", "t_end", "max_t_end"])?;
    let resolved = state.resolve(&p)?;
    let mut request = BoundRequest::default();
    request.kp_a_per_rad = p.number("kp")?;
    request.kd_a_s_per_rad = p.number("kd")?;
    request.simulated = if p.flag("simulated", true)? {
        Some(boundary_options(&state, &p)?)
    } else {
        None
    };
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

/// The bisection's options (the CLI's defaults), bounded by the limits.
fn boundary_options(state: &AppState, p: &Params) -> Result<BoundaryOptions, ApiError> {
    let max = state.limits().max_t_end_s;
    let mut options = BoundaryOptions::default();
    options.tolerance = p.number_or("tolerance", 1e-4)?;
    positive("tolerance", options.tolerance, "").map_err(|e| ApiError::out_of_range(&e))?;
    for (name, value) in [("t_end", 200.0), ("max_t_end", 1600.0)] {
        let v = p.number_or(name, value)?;
        positive(name, v, "s").map_err(|e| ApiError::out_of_range(&e))?;
        at_most(name, v, max, "s (the server's limit)").map_err(|e| ApiError::out_of_range(&e))?;
        if name == "t_end" {
            options.scenario.end_s = v;
        } else {
            options.max_end_s = v;
        }
    }
    options.simulation.max_steps = state.limits().max_steps;
    Ok(options)
}

/// `GET /api/orbit` (`orbit --json`): `rtol` (1e-11), `warmup_x0`
/// (3,0,0,0), `warmup_time` (60 s), as the CLI's flags.
pub async fn orbit(
    State(state): State<AppState>,
    RawQuery(raw): RawQuery,
) -> Result<Response, ApiError> {
    let p = params(&raw, &["rtol", "warmup_x0", "warmup_time"])?;
    let resolved = with_gains(&state, &p)?;
    let mut options = ShootingOptions::default();
    options.rtol = p.number_or("rtol", 1e-11)?;
    options.atol = 0.1 * options.rtol;
    if let Some(v) = p.list("warmup_x0", 4)? {
        options.warmup_initial_state = [v[0], v[1], v[2], v[3]];
    } else {
        options.warmup_initial_state = [3.0, 0.0, 0.0, 0.0];
    }
    options.warmup_duration_s = p.number_or("warmup_time", 60.0)?;
    at_most(
        "warmup_time",
        options.warmup_duration_s,
        state.limits().max_t_end_s,
        "s (the server's limit)",
    )
    .map_err(|e| ApiError::out_of_range(&e))?;
    options.max_steps = options.max_steps.min(state.limits().max_steps);
    options
        .validate()
        .map_err(|e| ApiError::from(mrlc_core::report::ReportError::Orbit(e)))?;
    let report = state
        .compute(move || {
            let model = resolved.preset.model()?;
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
/// library's [`NyquistDiagram`] at the query's gains; `damping` = fluid |
/// paper, `roll_off` = clutch-law | paper-dead-zone (the CLI's defaults:
/// fluid, clutch-law).
pub async fn nyquist(
    State(state): State<AppState>,
    RawQuery(raw): RawQuery,
) -> Result<Json<NyquistDiagram>, ApiError> {
    let p = params(&raw, &["damping", "roll_off"])?;
    let resolved = with_gains(&state, &p)?;
    let mut options = NyquistOptions::default();
    options.damping = damping(&p)?;
    options.roll_off =
        match p.choice("roll_off", &["clutch-law", "paper-dead-zone"], "clutch-law")? {
            "paper-dead-zone" => RollOffModel::PaperDeadZone,
            _ => RollOffModel::ClutchLaw,
        };
    let diagram = state
        .compute(move || Ok(nyquist_diagram(&resolved.preset.model()?, &options)?))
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
        toml: r.preset.to_toml_string(),
    })
}

/// `GET /api/preset`: the preset a query names, its values and TOML; with
/// `format=toml` the TOML alone, as a download (`mrlc --config` reads it).
pub async fn preset(
    State(state): State<AppState>,
    RawQuery(raw): RawQuery,
) -> Result<Response, ApiError> {
    let p = params(&raw, &["format"])?;
    let toml = p.choice("format", &["json", "toml"], "json")? == "toml";
    let r = with_gains(&state, &p)?;
    let answer = preset_answer(p.text("preset").map(str::to_string), &r)?;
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
