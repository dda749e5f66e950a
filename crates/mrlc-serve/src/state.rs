//! What the server holds: the preset it was started with, the presets
//! uploaded since, its limits, and the pool of computation slots.

use crate::error::ApiError;
use axum::http::StatusCode;
use mrlc_core::preset::Setting;
use mrlc_core::report::Provenance;
use mrlc_core::request::PresetChoice;
use mrlc_core::{Preset, PresetError};
use std::collections::VecDeque;
use std::sync::{Arc, Mutex};
use std::time::Duration;
use tokio::sync::Semaphore;

/// Bounds on what one request may ask for: checked before any work starts.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Limits {
    /// Longest simulated time of one run, s. Default 3600.
    pub max_t_end_s: f64,
    /// Most trajectory samples of one answer. Default 200 001 (2000 s at
    /// 100 Hz; about 30 MB of JSON).
    pub max_samples: f64,
    /// Accepted-step limit of every integration. Default 5 000 000.
    pub max_steps: u64,
    /// Most points of one map. Default 2500 (50 × 50).
    pub max_map_points: usize,
    /// Most simulated seconds of one map (points × t_end). Default 250 000
    /// (2500 points of 100 s).
    pub max_map_seconds: f64,
    /// Answer time of one request but a map, after which it gets a 504.
    /// Default 30 s.
    pub timeout: Duration,
    /// Time after which a map stops and says so. Default 120 s.
    pub map_timeout: Duration,
    /// Computations at once (more get a 503). Default 32.
    pub max_jobs: usize,
    /// Maps at once (more get a 503). Default 2.
    pub max_maps: usize,
    /// Uploaded presets kept (the oldest is forgotten first). Default 32.
    pub max_uploads: usize,
    /// Largest uploaded preset TOML, bytes. Default 64 KiB.
    pub max_upload_bytes: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_t_end_s: 3600.0,
            max_samples: 200_001.0,
            max_steps: 5_000_000,
            max_map_points: 2500,
            max_map_seconds: 250_000.0,
            timeout: Duration::from_secs(30),
            map_timeout: Duration::from_secs(120),
            max_jobs: 32,
            max_maps: 2,
            max_uploads: 32,
            max_upload_bytes: 64 * 1024,
        }
    }
}

/// A preset as the server keeps it: the values and the settings applied on
/// top of it.
#[derive(Debug, Clone, PartialEq)]
pub struct BasePreset {
    /// The preset, before `settings`.
    pub preset: Preset,
    /// Settings applied to it before a request's own, in order.
    pub settings: Vec<Setting>,
}

impl BasePreset {
    /// A built-in preset with no settings.
    pub fn builtin(name: &str) -> Result<BasePreset, ApiError> {
        Ok(BasePreset {
            preset: Preset::builtin(name)?,
            settings: Vec::new(),
        })
    }
}

/// The preset a request names, with every setting applied.
#[derive(Debug, Clone)]
pub struct Resolved {
    /// The preset with the settings applied, validated.
    pub preset: Preset,
    /// Where it came from, for the report.
    pub provenance: Provenance,
}

struct Inner {
    start: BasePreset,
    limits: Limits,
    jobs: Arc<Semaphore>,
    maps: Arc<Semaphore>,
    uploads: Mutex<VecDeque<(String, BasePreset)>>,
}

/// The server's state, shared by every handler (cheap to clone).
#[derive(Clone)]
pub struct AppState(Arc<Inner>);

impl AppState {
    /// A server answering with `start` by default, within `limits`.
    pub fn new(start: BasePreset, limits: Limits) -> AppState {
        AppState(Arc::new(Inner {
            jobs: Arc::new(Semaphore::new(limits.max_jobs)),
            maps: Arc::new(Semaphore::new(limits.max_maps)),
            start,
            limits,
            uploads: Mutex::new(VecDeque::new()),
        }))
    }

    /// The limits.
    pub fn limits(&self) -> &Limits {
        &self.0.limits
    }

    /// The base preset a request names with `preset=` (none: the start
    /// preset with its settings).
    pub fn base(&self, name: Option<&str>) -> Result<BasePreset, ApiError> {
        let Some(name) = name else {
            return Ok(self.0.start.clone());
        };
        if let Some((_, base)) = self.lock_uploads().iter().find(|(id, _)| id == name) {
            return Ok(base.clone());
        }
        if name.starts_with("upload-") {
            return Err(ApiError::bad(
                "preset",
                name,
                "paper, paper-rig, or an id from POST /api/preset still kept (the oldest are forgotten)",
            ));
        }
        BasePreset::builtin(name)
    }

    /// The preset of `choice` (`preset=`, then every `set=` in order) with
    /// the provenance that names it.
    pub fn resolve(&self, choice: &PresetChoice) -> Result<Resolved, ApiError> {
        let base = self.base(choice.preset.as_deref())?;
        let (preset, settings) =
            choice
                .apply(&base.preset, &base.settings)
                .map_err(|e| match e {
                    // A value the preset's types refuse (a word no law has).
                    PresetError::Parse(message) => {
                        let mut error = ApiError::bad(
                            "set",
                            choice.settings.join(" "),
                            "values the preset accepts",
                        );
                        error.message = message.trim().to_string();
                        error
                    }
                    other => other.into(),
                })?;
        let provenance = Provenance::new(&preset, settings);
        Ok(Resolved { preset, provenance })
    }

    /// Keeps an uploaded preset; returns its id (`upload-` and a hash of
    /// the text, so the same text gets the same id).
    pub fn upload(&self, text: &str) -> Result<(String, BasePreset), ApiError> {
        if text.len() > self.0.limits.max_upload_bytes {
            return Err(ApiError::bad(
                "body",
                format!("{} bytes", text.len()),
                format!(
                    "a preset TOML of at most {} bytes",
                    self.0.limits.max_upload_bytes
                ),
            ));
        }
        let base = BasePreset {
            preset: Preset::from_toml_str(text)?,
            settings: Vec::new(),
        };
        let id = format!("upload-{:016x}", fnv1a(text.as_bytes()));
        let mut uploads = self.lock_uploads();
        uploads.retain(|(known, _)| *known != id);
        uploads.push_back((id.clone(), base.clone()));
        while uploads.len() > self.0.limits.max_uploads {
            uploads.pop_front();
        }
        Ok((id, base))
    }

    fn lock_uploads(&self) -> std::sync::MutexGuard<'_, VecDeque<(String, BasePreset)>> {
        // A panic while holding the lock leaves the list intact.
        self.0.uploads.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// Runs `work` on the blocking pool, so that requests never wait for
    /// one another's computations; refuses with 503 when every slot is
    /// taken and answers 504 after `timeout` (the work itself, bounded by
    /// the limits checked before it starts, finishes in the background).
    pub async fn compute<T: Send + 'static>(
        &self,
        work: impl FnOnce() -> Result<T, ApiError> + Send + 'static,
    ) -> Result<T, ApiError> {
        let permit = acquire(&self.0.jobs, "computations", self.0.limits.max_jobs)?;
        let timeout = self.0.limits.timeout;
        let task = tokio::task::spawn_blocking(move || {
            let _permit = permit;
            work()
        });
        match tokio::time::timeout(timeout, task).await {
            Err(_) => Err(ApiError::other(
                StatusCode::GATEWAY_TIMEOUT,
                format!(
                    "the computation took longer than {} s; ask for less (a shorter t_end, a lower rate, a smaller map)",
                    timeout.as_secs_f64()
                ),
            )),
            Ok(Err(e)) => Err(ApiError::other(
                StatusCode::INTERNAL_SERVER_ERROR,
                format!("the computation failed: {e}"),
            )),
            Ok(Ok(result)) => result,
        }
    }

    /// A map slot, or a 503 when every one is taken.
    pub fn map_slot(&self) -> Result<tokio::sync::OwnedSemaphorePermit, ApiError> {
        acquire(&self.0.maps, "maps", self.0.limits.max_maps)
    }
}

fn acquire(
    semaphore: &Arc<Semaphore>,
    what: &str,
    max: usize,
) -> Result<tokio::sync::OwnedSemaphorePermit, ApiError> {
    semaphore.clone().try_acquire_owned().map_err(|_| {
        ApiError::other(
            StatusCode::SERVICE_UNAVAILABLE,
            format!("the server is already running {max} {what}; try again shortly"),
        )
    })
}

/// 64-bit FNV-1a: a stable id for an uploaded text (not a security hash;
/// ids only save re-uploading).
fn fnv1a(bytes: &[u8]) -> u64 {
    bytes.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3)
    })
}
