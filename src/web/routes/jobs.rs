//! The jobs API: create, list, read, stop, resume, delete, and page through a job's metrics.

use axum::extract::State;
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use axum::Router;
use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

use super::{owned_job, readable_job};
use crate::rl::callbacks::EvalCallbackRequest;
use crate::rl::env;
use crate::store::{self, JobFilter, JobStatus};
use crate::web::auth::{Instructor, Reader, Student};
use crate::web::error::{ApiError, ErrorBody};
use crate::web::extract::{Json, Path, Query};
use crate::web::jobs_service::JobRequest;
use crate::web::rate_limit::Action;
use crate::web::state::AppState;
use crate::web::widgets::{lesson_widget, WidgetUse};

pub fn routes() -> Router<AppState> {
    Router::new()
        .route("/jobs", post(create).get(list))
        .route("/jobs/{id}", get(read).delete(delete))
        .route("/jobs/{id}/stop", post(stop))
        .route("/jobs/{id}/resume", post(resume))
        .route("/jobs/{id}/metrics", get(metrics))
}

/// `POST /api/jobs`. Everything but `env` is optional; unknown fields are refused.
#[derive(Debug, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"env": "CartPole-v1", "preset": "tuned", "hyperparameters": {"learning_rate": 0.001},
    "total_timesteps": 100000, "seed": 1, "n_envs": 8}))]
pub struct CreateJob {
    /// The env id, as in `GET /api/envs`: `CartPole-v1`, `ReachGoal-v0`, `ReachGoal-v1`.
    #[schema(example = "CartPole-v1")]
    pub env: String,
    /// The hyperparameters to start from: `course` (the module's values, SB3's defaults; the default) or
    /// `tuned` (known to work for the env).
    #[schema(value_type = Option<crate::web::openapi::PresetName>, default = "course", example = "tuned")]
    pub preset: Option<String>,
    /// Overrides of the preset, by SB3 name (`learning_rate`, `n_steps`, `batch_size`, `n_epochs`, `gamma`,
    /// `gae_lambda`, `clip_range`, `clip_range_vf`, `normalize_advantage`, `ent_coef`, `vf_coef`,
    /// `max_grad_norm`, `target_kl`, `n_envs`, `seed`). A schedule (`learning_rate`, `clip_range`) is a number
    /// or `{"linear": v}` (linear from `v` to 0). Ranges: `GET /api/envs/{id}`'s `hyperparameters`.
    #[serde(default)]
    #[schema(value_type = Object, example = json!({"learning_rate": {"linear": 0.001}, "n_steps": 32}))]
    pub hyperparameters: Map<String, Value>,
    /// Environment steps to train for, over all envs: from 1 to the server's limit (`maximum` is the default
    /// one; `--max-timesteps` changes it).
    #[schema(default = json!(crate::web::jobs_service::DEFAULT_TIMESTEPS))]
    pub total_timesteps: Option<u64>,
    /// Seed of every random draw; overrides the preset's (0).
    pub seed: Option<u64>,
    /// Envs stepped together; overrides the preset's (`course`: 1; `tuned`: 8).
    pub n_envs: Option<usize>,
    /// The lesson widget the job comes from (`<lesson slug>/<key>`, a playground or a stepper), so that the
    /// widget finds it again (`GET /api/jobs?widget=…`) and the lesson's progress counts it.
    #[schema(example = "02-instalacao-e-primeiro-codigo/curso")]
    pub widget: Option<String>,
    /// Evaluate the policy during training every `eval_freq` steps of the vectorised env, i.e. every
    /// `eval_freq × n_envs` timesteps (SB3's `EvalCallback`; default 10000 when `n_eval_episodes` or
    /// `stop_at_reward` is given). Results: `eval/mean_reward` and `eval/mean_ep_length` in the progress
    /// records; the best policy is kept as the job's best model.
    #[schema(example = 500)]
    pub eval_freq: Option<u64>,
    /// Episodes per evaluation, deterministic (default 5).
    #[schema(example = 5)]
    pub n_eval_episodes: Option<usize>,
    /// End the job, `finished` with `stop_reason` `reward_threshold`, once an evaluation's mean reward reaches
    /// this (SB3's `StopTrainingOnRewardThreshold`), e.g. 475 for CartPole-v1 (its `reward_threshold` in
    /// `GET /api/envs`).
    #[schema(example = 475.0)]
    pub stop_at_reward: Option<f64>,
}

/// A job as the API shows it: the stored row and, while queued, its place in the queue.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct JobView {
    #[serde(flatten)]
    pub job: store::Job,
    /// 0-based place in the queue while the job waits in it; left out once a worker has taken it, even if
    /// `status` still reads `queued` for a moment.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub queue_position: Option<usize>,
}

/// Create a training job
///
/// Starts from the preset, applies `hyperparameters`, `seed` and `n_envs`, validates every value, stores the
/// job and queues it (`queued`, then `running` when a worker is free). A job refused by a limit (429, 503)
/// leaves no job behind.
#[utoipa::path(
    post,
    path = "/api/jobs",
    tag = "jobs",
    operation_id = "create_job",
    security(("session" = []), ("bearer" = [])),
    request_body(content = CreateJob, content_type = "application/json"),
    responses(
        (status = 201, description = "The job, usually `queued` (the store follows the pool within about \
            0.25 s, so it may already be running).", body = JobView),
        (status = 400, description = "`invalid_json`: the body is not JSON, has an unknown field or a value of \
            the wrong type, or was sent without `Content-Type: application/json`.", body = ErrorBody),
        (status = 404, description = "`unknown_env` (`field`: `env`); the message lists the env ids.",
            body = ErrorBody),
        (status = 413, description = "`payload_too_large`: the body is over 2 MB.", body = ErrorBody),
        (status = 422, description = "`invalid_hyperparameter` (`field`: the hyperparameter, or `preset`; the \
            message gives its range), `invalid_total_timesteps` (0), `limit_timesteps` (over the server's \
            limit), `job_too_large` (`field`: `n_steps`: the rollout of `n_steps × n_envs` transitions would \
            take more memory than one job may; the message names the product), `invalid_widget` (`field`: \
            `widget`: not a playground, stepper or script editor of the course), `script_error` (a script env \
            that does not build), `invalid_env_option`.", body = ErrorBody),
        (status = 429, description = "`limit_owner_jobs`: the owner already has as many jobs queued or running \
            as the server allows (`--max-jobs-per-owner`); `rate_limited`: more new jobs, experiments and \
            comparisons in a short time than the server takes from one student. `Retry-After` says when to try \
            again.", body = ErrorBody),
        (status = 503, description = "`queue_full` (as many jobs waiting as the server takes; `Retry-After`), \
            `shutting_down`, or `read_only`: the server started on a full or read-only disk and only serves what \
            it has.", body = ErrorBody),
        (status = 507, description = "`disk_full`: the server's disk is full.", body = ErrorBody),
        (status = 500, description = "`internal`: the detail is in the server's log.", body = ErrorBody),
    )
)]
async fn create(
    State(state): State<AppState>,
    student: Student,
    Json(req): Json<CreateJob>,
) -> Result<Response, ApiError> {
    state.rate_limits.check(Action::CreateJob, &student.owner)?;
    let widget = req
        .widget
        .map(|id| lesson_widget(&state.course, &id, WidgetUse::Job).map(|w| w.id.clone()))
        .transpose()?;
    let request = JobRequest {
        owner: student.owner,
        env: req.env,
        preset: req.preset,
        hyperparameters: req.hyperparameters,
        total_timesteps: req.total_timesteps,
        seed: req.seed,
        n_envs: req.n_envs,
        widget,
        eval: EvalCallbackRequest {
            eval_freq: req.eval_freq,
            n_eval_episodes: req.n_eval_episodes,
            stop_at_reward: req.stop_at_reward,
        },
    };
    let row = state.jobs.create(request).await?;
    let view = view(&state, row.id).await?;
    Ok((StatusCode::CREATED, axum::Json(view)).into_response())
}

/// The stored job with, while a worker holds it, its live status: the store trails the pool by
/// the writer's batch window, and an answer to a stop or a resume should show what just happened.
pub(crate) async fn view(state: &AppState, id: i64) -> Result<JobView, ApiError> {
    let job = state.jobs.with_store(move |s| s.get_job(id)).await?;
    Ok(live_view(state, job))
}

pub(crate) fn live_view(state: &AppState, mut job: store::Job) -> JobView {
    if let Some(live) = state.jobs.pool.get(job.id) {
        job.status = live.status();
    }
    JobView {
        queue_position: state.jobs.pool.queue_position(job.id),
        job,
    }
}

/// List jobs
///
/// The caller's own jobs (the instructor's: every student's, or one's with `student`), newest first, a page
/// at a time, filtered by any of: the lesson widget that started them, env and status. Page on with `before` set to the answer's `next_before`.
#[utoipa::path(
    get,
    path = "/api/jobs",
    tag = "jobs",
    operation_id = "list_jobs",
    security(("session" = []), ("bearer" = []), ("instructor" = []), ("instructor_session" = [])),
    params(ListQuery),
    responses(
        (status = 200, description = "A page of jobs, newest first.", body = JobList),
        (status = 400, description = "`invalid_query`: a parameter of the wrong type or an unknown status.",
            body = ErrorBody),
        (status = 401, description = "`sign_in_required`, `invalid_token`.", body = ErrorBody),
        (status = 403, description = "`forbidden`: a student asked for another student's jobs.", body = ErrorBody),
        (status = 404, description = "`unknown_env`: `env` is not a registered env.", body = ErrorBody),
        (status = 500, description = "`internal`.", body = ErrorBody),
    )
)]
async fn list(
    State(state): State<AppState>,
    reader: Reader,
    Query(q): Query<ListQuery>,
) -> Result<axum::Json<JobList>, ApiError> {
    let owner = match (&reader, q.student) {
        (Reader::Student(s), None) => Some(s.owner.clone()),
        (Reader::Student(s), Some(id)) if id == s.id() => Some(s.owner.clone()),
        (Reader::Student(_), Some(_)) => {
            return Err(ApiError::new(
                StatusCode::FORBIDDEN,
                "forbidden",
                "um aluno vê só os próprios treinos; tire o parâmetro student",
            )
            .with_field("student"))
        }
        (Reader::Instructor, student) => student.map(store::owner_key),
    };
    if let Some(env) = &q.env {
        env::spec(env)?;
    }
    let statuses = match &q.status {
        None => Vec::new(),
        Some(list) => list
            .split(',')
            .map(|s| s.trim().parse::<JobStatus>())
            .collect::<Result<_, _>>()
            .map_err(|e| ApiError::bad_request("invalid_query", e.to_string()).with_field("status"))?,
    };
    let limit = q.limit.unwrap_or(DEFAULT_PAGE).clamp(1, MAX_PAGE);
    let filter = JobFilter {
        owner,
        widget: q.widget,
        env_id: q.env,
        statuses,
        before: q.before,
        limit,
    };
    let jobs = state.jobs.with_store(move |s| s.list_jobs(&filter)).await?;
    let next_before = super::next_before(&jobs, limit, |j| j.id);
    Ok(axum::Json(JobList {
        jobs: jobs.into_iter().map(|job| live_view(&state, job)).collect(),
        next_before,
    }))
}

/// Jobs in one page of `GET /api/jobs` when `limit` is not given.
pub const DEFAULT_PAGE: usize = 100;
/// Most jobs in one page.
pub const MAX_PAGE: usize = 1000;

#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct ListQuery {
    /// The instructor only: this student's jobs (their id).
    pub student: Option<i64>,
    /// Only the jobs started from this lesson widget (`<lesson slug>/<key>`).
    #[param(example = "03-ambiente-gym-personalizado/treino-v0")]
    pub widget: Option<String>,
    /// Only the jobs on this env.
    #[param(example = "CartPole-v1")]
    pub env: Option<String>,
    /// Only the jobs with one of these statuses, comma-separated (`finished,stopped`).
    #[param(example = "finished,stopped")]
    pub status: Option<String>,
    /// Only jobs older than this id: the previous page's `next_before`.
    pub before: Option<i64>,
    /// Jobs per page: default [`DEFAULT_PAGE`]; a value below 1 or above [`MAX_PAGE`] counts as that end.
    #[param(default = json!(DEFAULT_PAGE))]
    pub limit: Option<usize>,
}

/// `GET /api/jobs`'s body.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct JobList {
    /// Newest first.
    pub jobs: Vec<JobView>,
    /// When the page is full: pass it as `before` for the next page; `null` on the last page.
    pub next_before: Option<i64>,
}

/// Read a job
#[utoipa::path(
    get,
    path = "/api/jobs/{id}",
    tag = "jobs",
    operation_id = "get_job",
    security(("session" = []), ("bearer" = []), ("instructor" = []), ("instructor_session" = [])),
    params(("id" = i64, Path, description = "The job's id.")),
    responses(
        (status = 200, description = "The job.", body = JobView),
        (status = 400, description = "`invalid_path`: the id is not an integer.", body = ErrorBody),
        (status = 404, description = "`job_not_found`.", body = ErrorBody),
        (status = 500, description = "`internal`.", body = ErrorBody),
    )
)]
async fn read(
    State(state): State<AppState>,
    reader: Reader,
    Path(id): Path<i64>,
) -> Result<axum::Json<JobView>, ApiError> {
    let job = readable_job(&state, &reader, id).await?;
    Ok(axum::Json(live_view(&state, job)))
}

/// Stop a job
///
/// A queued job leaves the queue at once (`stopped`). A running one is cancelled: it checkpoints, saves its
/// model and becomes `stopped` within one env step or gradient step, so the answer may still say `running`;
/// watch `GET /api/jobs/{id}` or the websocket. A stopped job can be resumed. The instructor may stop any
/// student's job; the audit log records it.
#[utoipa::path(
    post,
    path = "/api/jobs/{id}/stop",
    tag = "jobs",
    operation_id = "stop_job",
    security(("session" = []), ("bearer" = []), ("instructor" = []), ("instructor_session" = [])),
    params(("id" = i64, Path, description = "The job's id.")),
    responses(
        (status = 200, description = "The job, as it stands just after the request.", body = JobView),
        (status = 400, description = "`invalid_path`.", body = ErrorBody),
        (status = 404, description = "`job_not_found`.", body = ErrorBody),
        (status = 409, description = "`job_not_active`: the job is not queued or running.", body = ErrorBody),
        (status = 500, description = "`internal`.", body = ErrorBody),
    )
)]
async fn stop(
    State(state): State<AppState>,
    actor: Reader,
    Path(id): Path<i64>,
) -> Result<axum::Json<JobView>, ApiError> {
    let job = readable_job(&state, &actor, id).await?;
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
    audit_instructor(&state, &actor, &job, "parado").await?;
    Ok(axum::Json(view(&state, id).await?))
}

/// When the instructor acts on a student's job, the audit log says so (a student acting on their own
/// job is not audited: it is their work).
async fn audit_instructor(
    state: &AppState,
    actor: &Reader,
    job: &store::Job,
    new: &'static str,
) -> Result<(), ApiError> {
    if !matches!(actor, Reader::Instructor) {
        return Ok(());
    }
    let (owner, item, old) = (job.owner.clone(), format!("treino {}", job.id), job.status.as_str());
    state
        .jobs
        .with_store(move |s| s.record_audit(Instructor::ACTOR, &owner, &item, old, new, ""))
        .await
}

/// Resume a stopped or interrupted job
///
/// `POST /api/jobs/{id}/resume`: a stopped or interrupted job goes back to the queue and goes on
/// from its latest checkpoint (or from scratch, if it ended before the first one), with its curve
/// continuing from there (metrics past the checkpoint are dropped) up to its `total_timesteps`.
#[utoipa::path(
    post,
    path = "/api/jobs/{id}/resume",
    tag = "jobs",
    operation_id = "resume_job",
    security(("session" = []), ("bearer" = [])),
    params(("id" = i64, Path, description = "The job's id.")),
    responses(
        (status = 200, description = "The job as stored just after the request. The store follows the queue \
            within about 0.25 s, so `status` may still read `stopped` or `interrupted`.", body = JobView),
        (status = 400, description = "`invalid_path`.", body = ErrorBody),
        (status = 404, description = "`job_not_found`.", body = ErrorBody),
        (status = 409, description = "`job_not_resumable` (the job is not `stopped` or `interrupted`) or \
            `job_active` (it is already queued or running).", body = ErrorBody),
        (status = 422, description = "`limit_timesteps`: its `total_timesteps` is over the server's limit.",
            body = ErrorBody),
        (status = 429, description = "`limit_owner_jobs`: the owner already has as many jobs queued or running \
            as the server allows (`--max-jobs-per-owner`); `Retry-After` says when to try again.",
            body = ErrorBody),
        (status = 503, description = "`queue_full` (`Retry-After`), `shutting_down`, or `read_only`: the server \
            started on a full or read-only disk and only serves what it has.", body = ErrorBody),
        (status = 507, description = "`disk_full`: the server's disk is full.", body = ErrorBody),
        (status = 500, description = "`internal`.", body = ErrorBody),
    )
)]
async fn resume(
    State(state): State<AppState>,
    student: Student,
    Path(id): Path<i64>,
) -> Result<axum::Json<JobView>, ApiError> {
    owned_job(&state, &student, id).await?;
    state.jobs.resume(id).await?;
    Ok(axum::Json(view(&state, id).await?))
}

/// Delete a job
///
/// `DELETE /api/jobs/{id}`: the job, its metrics, evaluations and files. An active job is refused. The
/// instructor may delete any student's job; the audit log records it.
#[utoipa::path(
    delete,
    path = "/api/jobs/{id}",
    tag = "jobs",
    operation_id = "delete_job",
    security(("session" = []), ("bearer" = []), ("instructor" = []), ("instructor_session" = [])),
    params(("id" = i64, Path, description = "The job's id.")),
    responses(
        (status = 204, description = "Deleted, with its files; the id is never reused."),
        (status = 400, description = "`invalid_path`.", body = ErrorBody),
        (status = 404, description = "`job_not_found`.", body = ErrorBody),
        (status = 409, description = "`job_active`: stop the job first.", body = ErrorBody),
        (status = 500, description = "`internal`.", body = ErrorBody),
    )
)]
async fn delete(State(state): State<AppState>, actor: Reader, Path(id): Path<i64>) -> Result<StatusCode, ApiError> {
    let job = readable_job(&state, &actor, id).await?;
    state
        .jobs
        .with_store(move |s| {
            let paths = s.delete_job(id)?;
            s.remove_files(&paths)
        })
        .await?;
    state.policies.forget(id);
    audit_instructor(&state, &actor, &job, "apagado").await?;
    Ok(StatusCode::NO_CONTENT)
}

/// `GET /api/jobs/{id}/metrics`'s cursors: pass the last `iteration` and episode `id` already seen.
#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct Since {
    /// Progress records after this iteration (SB3's `time/iterations`; default 0: from the start).
    #[serde(default)]
    #[param(default = 0)]
    pub since: u64,
    /// Episodes after this episode id (default 0: from the start).
    #[serde(default)]
    #[param(default = 0)]
    pub since_episode: i64,
    /// Most progress records, and most episodes, in one answer: default 1000; a value below 1 or above 10000
    /// counts as that end.
    #[param(default = 1000)]
    pub limit: Option<usize>,
}

/// A page of a job's metrics
///
/// Progress records (one per rollout + update, with SB3's logger keys) and finished training episodes,
/// each oldest first, after the cursors. Page on with the last `iteration` and episode `id` received.
#[utoipa::path(
    get,
    path = "/api/jobs/{id}/metrics",
    tag = "jobs",
    operation_id = "get_job_metrics",
    security(("session" = []), ("bearer" = []), ("instructor" = []), ("instructor_session" = [])),
    params(("id" = i64, Path, description = "The job's id."), Since),
    responses(
        (status = 200, description = "The page.", body = crate::web::openapi::MetricsPage),
        (status = 400, description = "`invalid_path`, or `invalid_query` (e.g. `?since=ontem`).",
            body = ErrorBody),
        (status = 404, description = "`job_not_found`.", body = ErrorBody),
        (status = 500, description = "`internal`.", body = ErrorBody),
    )
)]
async fn metrics(
    State(state): State<AppState>,
    reader: Reader,
    Path(id): Path<i64>,
    Query(q): Query<Since>,
) -> Result<axum::Json<Value>, ApiError> {
    readable_job(&state, &reader, id).await?;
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
