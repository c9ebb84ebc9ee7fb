//! The jobs API: create, list, read, stop, and page through a job's metrics.

use axum::extract::State;
use axum::http::{HeaderMap, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use axum::Router;
use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

use crate::jobs::{Job as LiveJob, JobSpec};
use crate::rl::env;
use crate::rl::ppo::{preset, Preset};
use crate::store::{self, NewJob};
use crate::web::error::ApiError;
use crate::web::extract::{Json, Path, Query};
use crate::web::state::AppState;

pub fn routes() -> Router<AppState> {
    Router::new()
        .route("/jobs", post(create).get(list))
        .route("/jobs/{id}", get(read))
        .route("/jobs/{id}/stop", post(stop))
        .route("/jobs/{id}/metrics", get(metrics))
}

/// Total steps of a job when the request does not say.
const DEFAULT_TIMESTEPS: u64 = 100_000;
/// Who owns a job until sign-in exists: the `X-Reforco-User` header, or this.
const ANONYMOUS: &str = "anonimo";

/// `POST /api/jobs`. Everything but `env` is optional.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CreateJob {
    pub env: String,
    pub preset: Option<String>,
    /// SB3 names → values; a schedule as a number or `{"linear": v}`.
    #[serde(default)]
    pub hyperparameters: Map<String, Value>,
    pub total_timesteps: Option<u64>,
    pub seed: Option<u64>,
    pub n_envs: Option<usize>,
}

/// A job as the API shows it: the stored row and, while queued, its place in the queue.
#[derive(Debug, Serialize)]
pub struct JobView {
    #[serde(flatten)]
    pub job: store::Job,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub queue_position: Option<usize>,
}

fn owner(headers: &HeaderMap) -> String {
    headers
        .get("x-reforco-user")
        .and_then(|v| v.to_str().ok())
        .map(str::trim)
        .filter(|s| !s.is_empty() && s.len() <= 64)
        .unwrap_or(ANONYMOUS)
        .to_string()
}

async fn create(
    State(state): State<AppState>,
    headers: HeaderMap,
    Json(req): Json<CreateJob>,
) -> Result<Response, ApiError> {
    env::spec(&req.env)?;
    let preset_name = req.preset.clone().unwrap_or_else(|| "course".into());
    let p: Preset = preset_name
        .parse()
        .map_err(|e: crate::rl::ppo::config::ConfigError| ApiError::from(e).with_field("preset"))?;
    let mut config = preset(p, &req.env);
    for (name, value) in &req.hyperparameters {
        config.set(name, value)?;
    }
    if let Some(seed) = req.seed {
        config.seed = seed;
    }
    if let Some(n) = req.n_envs {
        config.n_envs = n;
    }
    config.validate()?;
    let total_timesteps = req.total_timesteps.unwrap_or(DEFAULT_TIMESTEPS);
    if total_timesteps == 0 {
        return Err(
            ApiError::unprocessable("invalid_total_timesteps", "total_timesteps precisa ser pelo menos 1")
                .with_field("total_timesteps"),
        );
    }
    let limit = state.jobs.pool.limits().max_timesteps;
    if total_timesteps > limit {
        return Err(crate::jobs::PoolError::TooManyTimesteps {
            asked: total_timesteps,
            limit,
        }
        .into());
    }
    let owner = owner(&headers);
    let new = NewJob {
        owner: owner.clone(),
        env_id: req.env.clone(),
        preset: Some(preset_name),
        hyperparameters: config.clone(),
        total_timesteps,
    };
    let row = state.jobs.with_store(move |s| s.create_job(&new)).await?;
    let spec = JobSpec {
        owner,
        env_id: req.env,
        config,
        total_timesteps,
        resume_from: None,
    };
    let id = row.id;
    if let Err(e) = state.jobs.pool.submit(LiveJob::new(id, spec, state.jobs.sink())) {
        // Refused by a limit: the row must not linger as a job that will never run.
        let msg = e.to_string();
        state
            .jobs
            .with_store(move |s| s.set_status(id, store::JobStatus::Failed, Some(&msg)))
            .await?;
        return Err(e.into());
    }
    let view = view(&state, id).await?;
    Ok((StatusCode::CREATED, axum::Json(view)).into_response())
}

async fn view(state: &AppState, id: i64) -> Result<JobView, ApiError> {
    let job = state.jobs.with_store(move |s| s.get_job(id)).await?;
    Ok(JobView {
        queue_position: state.jobs.pool.queue_position(id),
        job,
    })
}

async fn list(State(state): State<AppState>) -> Result<axum::Json<Vec<JobView>>, ApiError> {
    let jobs = state.jobs.with_store(|s| s.list_jobs(None)).await?;
    Ok(axum::Json(
        jobs.into_iter()
            .map(|job| JobView {
                queue_position: state.jobs.pool.queue_position(job.id),
                job,
            })
            .collect(),
    ))
}

async fn read(State(state): State<AppState>, Path(id): Path<i64>) -> Result<axum::Json<JobView>, ApiError> {
    Ok(axum::Json(view(&state, id).await?))
}

async fn stop(State(state): State<AppState>, Path(id): Path<i64>) -> Result<axum::Json<JobView>, ApiError> {
    let job = state.jobs.with_store(move |s| s.get_job(id)).await?;
    if !job.status.is_active() {
        return Err(ApiError::new(
            StatusCode::CONFLICT,
            "job_not_active",
            format!(
                "o treino {id} está '{}': só dá para parar um treino na fila ou rodando",
                job.status.as_str()
            ),
        ));
    }
    state.jobs.pool.stop(id)?;
    Ok(axum::Json(view(&state, id).await?))
}

#[derive(Debug, Deserialize)]
pub struct Since {
    /// Progress records after this iteration.
    #[serde(default)]
    pub since: u64,
    /// Episodes after this id.
    #[serde(default)]
    pub since_episode: i64,
    pub limit: Option<usize>,
}

async fn metrics(
    State(state): State<AppState>,
    Path(id): Path<i64>,
    Query(q): Query<Since>,
) -> Result<axum::Json<Value>, ApiError> {
    let limit = q.limit.unwrap_or(1000).clamp(1, 10_000);
    let (progress, episodes) = state
        .jobs
        .with_store(move |s| {
            s.get_job(id)?;
            Ok((
                s.progress_since(id, q.since, limit)?,
                s.episodes_since(id, q.since_episode, limit)?,
            ))
        })
        .await?;
    Ok(axum::Json(
        serde_json::json!({ "progress": progress, "episodes": episodes }),
    ))
}
