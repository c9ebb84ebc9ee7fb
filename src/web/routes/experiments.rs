//! The experiments API: one job per value of one hyperparameter, as a record the student finds
//! again (see [`crate::web::experiments`]).

use std::num::NonZeroU64;

use axum::extract::State;
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use axum::Router;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::jobs::{live_view, JobView};
use super::{next_before, RecordsQuery};
use crate::course::{widget::EnvId, Widget};
use crate::rl::ppo::Preset;
use crate::store::{self, NewExperiment, RunState};
use crate::web::auth::{Reader, Student};
use crate::web::error::{ApiError, ErrorBody};
use crate::web::extract::{Json, Path, Query};
use crate::web::jobs_service::DEFAULT_TIMESTEPS;
use crate::web::rate_limit::Action;
use crate::web::state::AppState;
use crate::web::widgets::{lesson_widget, WidgetUse};

pub fn routes() -> Router<AppState> {
    Router::new()
        .route("/experiments", post(create).get(list))
        .route("/experiments/{id}", get(read))
        .route("/experiments/{id}/stop", post(stop))
}

/// `POST /api/experiments`'s body: a lesson's experiment widget, or an experiment of your own.
#[derive(Debug, Default, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"widget": "06-hiperparametros-e-troubleshooting/learning-rate"}))]
pub struct CreateExperiment {
    /// An `experiment` widget of the course (`<lesson slug>/<key>`): the experiment is the lesson's, so leave
    /// the other fields out.
    pub widget: Option<String>,
    /// Without `widget`: the env id.
    pub env: Option<String>,
    /// Without `widget`: `course` (the default) or `tuned`, for every hyperparameter but `parameter`.
    #[schema(value_type = Option<crate::web::openapi::PresetName>)]
    pub preset: Option<String>,
    /// Without `widget`: the hyperparameter that changes, by its SB3 name (`n_envs` too).
    pub parameter: Option<String>,
    /// Without `widget`: its values, 2 to `MAX_EXPERIMENT_VALUES`, one job each (a number, or a schedule
    /// `{"linear": v}`).
    pub values: Option<Vec<Value>>,
    /// Without `widget`: steps of each job (default 100000).
    pub total_timesteps: Option<u64>,
}

/// One value of an experiment and, once started, its job.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct RunView {
    /// 0-based, in the order of the values.
    pub position: u32,
    /// The hyperparameter's value: a number, or a schedule `{"linear": v}`.
    pub value: Value,
    /// `pending` (waits until the owner has room for another job), `started` or `cancelled`.
    pub state: RunState,
    /// The job, once started; `null` while pending, when cancelled, or if the job was deleted.
    pub job: Option<JobView>,
    /// Why the run has not started (a full queue), or why it was cancelled.
    pub error: Option<String>,
}

/// An experiment as the API shows it.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct ExperimentView {
    pub id: i64,
    pub owner: String,
    /// The lesson widget it belongs to, if any.
    pub widget: Option<String>,
    pub env_id: String,
    #[schema(value_type = crate::web::openapi::PresetName)]
    pub preset: String,
    pub parameter: String,
    pub total_timesteps: u64,
    /// Unix milliseconds.
    pub created_ms: i64,
    /// A run waits to start or a job is queued or running.
    pub active: bool,
    /// Every run's job has finished.
    pub finished: bool,
    pub runs: Vec<RunView>,
}

fn experiment_view(state: &AppState, x: store::Experiment, jobs: Vec<Option<store::Job>>) -> ExperimentView {
    let runs: Vec<RunView> = x
        .runs
        .into_iter()
        .zip(jobs)
        .map(|(run, job)| RunView {
            position: run.position,
            value: run.value,
            state: run.state,
            job: job.map(|j| live_view(state, j)),
            error: run.error,
        })
        .collect();
    let active = runs
        .iter()
        .any(|r| r.state == RunState::Pending || r.job.as_ref().is_some_and(|j| j.job.status.is_active()));
    let finished = runs.iter().all(|r| {
        r.job
            .as_ref()
            .is_some_and(|j| j.job.status == store::JobStatus::Finished)
    });
    ExperimentView {
        id: x.id,
        owner: x.owner,
        widget: x.widget,
        env_id: x.env_id,
        preset: x.preset,
        parameter: x.parameter,
        total_timesteps: x.total_timesteps,
        created_ms: x.created_ms,
        active,
        finished,
        runs,
    }
}

/// The experiments with their runs' jobs, read in one visit to the store.
async fn views(state: &AppState, experiments: Vec<store::Experiment>) -> Result<Vec<ExperimentView>, ApiError> {
    let read = state
        .jobs
        .with_store(move |s| {
            experiments
                .into_iter()
                .map(|x| {
                    let jobs = x
                        .runs
                        .iter()
                        .map(|r| r.job_id.map(|id| s.get_job(id)).transpose())
                        .collect::<store::Result<Vec<_>>>()?;
                    Ok((x, jobs))
                })
                .collect::<store::Result<Vec<_>>>()
        })
        .await?;
    Ok(read
        .into_iter()
        .map(|(x, jobs)| experiment_view(state, x, jobs))
        .collect())
}

async fn one(state: &AppState, x: store::Experiment) -> Result<ExperimentView, ApiError> {
    Ok(views(state, vec![x]).await?.pop().expect("one in, one out"))
}

/// Start an experiment
///
/// Stores the experiment and starts one job per value, as many as the owner has room for
/// (`--max-jobs-per-owner`); the others are `pending` and start by themselves, in order, as the owner's jobs
/// end. Nothing overwrites an experiment: each request makes a new one.
#[utoipa::path(
    post,
    path = "/api/experiments",
    tag = "experiments",
    operation_id = "create_experiment",
    security(("session" = []), ("bearer" = [])),
    request_body(content = CreateExperiment, content_type = "application/json"),
    responses(
        (status = 201, description = "The experiment, with the runs that started.", body = ExperimentView),
        (status = 400, description = "`invalid_json`.", body = ErrorBody),
        (status = 404, description = "`unknown_env`.", body = ErrorBody),
        (status = 422, description = "`invalid_widget` (not an experiment widget of the course), \
            `invalid_experiment` (a missing or extra field, or a value the preset cannot take: `field` says which), \
            `invalid_hyperparameter` (`field`: `preset`), `limit_timesteps`, `invalid_total_timesteps`.",
            body = ErrorBody),
        (status = 429, description = "`limit_pending_runs`: the owner's experiments already have as many runs \
            waiting as the server takes; `rate_limited`: more new jobs, experiments and comparisons in a short \
            time than the server takes from one student (`Retry-After` says when to try again).", body = ErrorBody),
        (status = 503, description = "`read_only`: the server started on a full or read-only disk and only \
            serves what it has.", body = ErrorBody),
        (status = 507, description = "`disk_full`: the server's disk is full.", body = ErrorBody),
    )
)]
async fn create(
    State(state): State<AppState>,
    student: Student,
    Json(req): Json<CreateExperiment>,
) -> Result<Response, ApiError> {
    state.rate_limits.check(Action::CreateJob, &student.owner)?;
    let owner = student.owner.clone();
    let invalid =
        |field: &str, message: String| ApiError::unprocessable("invalid_experiment", message).with_field(field);
    let (widget, experiment) = match req.widget {
        Some(id) => {
            let w = lesson_widget(&state.course, &id, WidgetUse::Experiment)?;
            let Widget::Experiment(x) = &w.widget else {
                unreachable!("lesson_widget checked the kind")
            };
            let given = [
                ("env", req.env.is_some()),
                ("preset", req.preset.is_some()),
                ("parameter", req.parameter.is_some()),
                ("values", req.values.is_some()),
                ("total_timesteps", req.total_timesteps.is_some()),
            ];
            if let Some((field, _)) = given.iter().find(|(_, set)| *set) {
                return Err(invalid(
                    field,
                    format!("o experimento do widget {id} é o da lição; envie só widget, sem {field}"),
                ));
            }
            (Some(w.id.clone()), x.clone())
        }
        None => {
            let env = req
                .env
                .ok_or_else(|| invalid("env", "falta env (ou widget, um experimento da lição)".into()))?;
            let env: EnvId = env.parse()?;
            let preset: Preset = req
                .preset
                .as_deref()
                .unwrap_or("course")
                .parse()
                .map_err(|e: crate::rl::ppo::config::ConfigError| ApiError::from(e).with_field("preset"))?;
            let parameter = req
                .parameter
                .ok_or_else(|| invalid("parameter", "falta parameter, o hiperparâmetro que muda".into()))?;
            let values = req
                .values
                .ok_or_else(|| invalid("values", "faltam values, os valores de parameter".into()))?;
            if let Some(n) = req.total_timesteps {
                state.jobs.check_total_timesteps(n)?;
            }
            let total = req.total_timesteps.and_then(NonZeroU64::new);
            let x = crate::course::widget::Experiment::new(env, preset, parameter, values, total)
                .map_err(|message| invalid("values", message))?;
            (None, x)
        }
    };
    let total_timesteps = experiment.total_timesteps.map_or(DEFAULT_TIMESTEPS, NonZeroU64::get);
    state.jobs.check_total_timesteps(total_timesteps)?;
    let new = NewExperiment {
        owner,
        widget,
        env_id: experiment.env.0.to_string(),
        preset: experiment.preset_name().to_string(),
        parameter: experiment.parameter,
        values: experiment.values,
        total_timesteps,
    };
    let stored = state.experiments.create(new).await?;
    Ok((StatusCode::CREATED, axum::Json(one(&state, stored).await?)).into_response())
}

/// `GET /api/experiments`'s body.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct ExperimentList {
    /// Newest first.
    pub experiments: Vec<ExperimentView>,
    /// When the page is full: pass it as `before` for the next page.
    pub next_before: Option<i64>,
}

/// List your experiments
///
/// The caller's experiments, newest first (from one widget with `widget`), with their runs' jobs.
#[utoipa::path(
    get,
    path = "/api/experiments",
    tag = "experiments",
    operation_id = "list_experiments",
    params(RecordsQuery),
    security(("session" = []), ("bearer" = [])),
    responses(
        (status = 200, description = "A page of experiments.", body = ExperimentList),
        (status = 400, description = "`invalid_query`, `sign_in_required` (401).", body = ErrorBody),
    )
)]
async fn list(
    State(state): State<AppState>,
    student: Student,
    Query(q): Query<RecordsQuery>,
) -> Result<Response, ApiError> {
    let owner = student.owner.clone();
    let limit = q.limit();
    let experiments = state
        .jobs
        .with_store(move |s| s.list_experiments(&owner, q.widget.as_deref(), q.before, limit))
        .await?;
    let next_before = next_before(&experiments, limit, |x| x.id);
    let experiments = views(&state, experiments).await?;
    Ok(axum::Json(ExperimentList {
        experiments,
        next_before,
    })
    .into_response())
}

/// Read an experiment
#[utoipa::path(
    get,
    path = "/api/experiments/{id}",
    tag = "experiments",
    operation_id = "get_experiment",
    security(("session" = []), ("bearer" = []), ("instructor" = []), ("instructor_session" = [])),
    params(("id" = i64, Path, description = "The experiment's id.")),
    responses(
        (status = 200, description = "The experiment.", body = ExperimentView),
        (status = 400, description = "`invalid_path`.", body = ErrorBody),
        (status = 404, description = "`experiment_not_found`.", body = ErrorBody),
    )
)]
async fn read(State(state): State<AppState>, reader: Reader, Path(id): Path<i64>) -> Result<Response, ApiError> {
    let x = readable_experiment(&state, &reader, id).await?;
    Ok(axum::Json(one(&state, x).await?).into_response())
}

/// Experiment `id` if `reader` may see it, else the 404 of one that does not exist.
async fn readable_experiment(state: &AppState, reader: &Reader, id: i64) -> Result<store::Experiment, ApiError> {
    let x = state.jobs.with_store(move |s| s.get_experiment(id)).await?;
    if reader.may_read(&x.owner) {
        Ok(x)
    } else {
        Err(store::StoreError::ExperimentNotFound(id).into())
    }
}

/// Stop an experiment
///
/// Cancels the runs still waiting and stops the experiment's queued and running jobs (each keeps its model
/// and can be resumed on its own page). Stopping an experiment that has ended changes nothing.
#[utoipa::path(
    post,
    path = "/api/experiments/{id}/stop",
    tag = "experiments",
    operation_id = "stop_experiment",
    security(("session" = []), ("bearer" = [])),
    params(("id" = i64, Path, description = "The experiment's id.")),
    responses(
        (status = 200, description = "The experiment just after the request; running jobs stop within a step.",
            body = ExperimentView),
        (status = 400, description = "`invalid_path`.", body = ErrorBody),
        (status = 404, description = "`experiment_not_found`.", body = ErrorBody),
    )
)]
async fn stop(State(state): State<AppState>, student: Student, Path(id): Path<i64>) -> Result<Response, ApiError> {
    readable_experiment(&state, &Reader::Student(student), id).await?;
    let x = state.experiments.stop(id).await?;
    Ok(axum::Json(one(&state, x).await?).into_response())
}
