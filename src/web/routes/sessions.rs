//! Env sessions over HTTP: open one on an env, step it with the student's action or a policy's,
//! reset it, close it. See [`crate::web::sessions`].

use std::sync::Arc;

use axum::extract::State;
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use axum::routing::{delete, post};
use axum::Router;
use serde::Deserialize;
use serde_json::Value;

use crate::rl::checkpoint::load_model;
use crate::rl::ppo::policy::ActorCritic;
use crate::web::auth::Student;
use crate::web::error::{ApiError, ErrorBody};
use crate::web::extract::{Json, Path};
use crate::web::sessions::{Actor, CachedPolicy, SessionError, SessionView};
use crate::web::state::AppState;

pub fn routes() -> Router<AppState> {
    Router::new()
        .route("/envs/{id}/sessions", post(create))
        .route("/sessions/{id}/step", post(step))
        .route("/sessions/{id}/reset", post(reset))
        .route("/sessions/{id}", delete(close))
}

impl From<SessionError> for ApiError {
    fn from(e: SessionError) -> Self {
        let message = e.to_string();
        match e {
            SessionError::NotFound(_) => ApiError::new(StatusCode::NOT_FOUND, "session_not_found", message),
            SessionError::Full => ApiError::new(StatusCode::SERVICE_UNAVAILABLE, "sessions_full", message),
            SessionError::EpisodeOver => ApiError::new(StatusCode::CONFLICT, "episode_over", message),
            SessionError::UnknownPolicy(..) => ApiError::unprocessable("unknown_policy", message).with_field("policy"),
            SessionError::InvalidAction(_) => ApiError::unprocessable("invalid_action", message).with_field("action"),
            SessionError::Env(e) => e.into(),
        }
    }
}

/// `POST /api/envs/{id}/sessions`'s body; both fields optional.
#[derive(Clone, Debug, Default, Deserialize, utoipa::ToSchema)]
#[serde(default, deny_unknown_fields)]
pub struct CreateSession {
    /// The first reset's seed (default 0).
    pub seed: u64,
    /// Also answer each step's ROS 2 messages (`/scan`, `/odom`, `/cmd_vel`); LIDAR envs only.
    pub ros2: bool,
}

/// Open an env session
///
/// Makes the env, resets it with `seed` and answers its first observation. Each student
/// keeps at most 8 sessions: a 9th closes their least recently used. Sessions unused for 30 minutes end.
#[utoipa::path(
    post,
    path = "/api/envs/{id}/sessions",
    tag = "sessions",
    operation_id = "create_session",
    security(("session" = []), ("bearer" = [])),
    params(("id" = String, Path, description = "The env id.", example = "ReachGoal-v1")),
    request_body(content = Option<CreateSession>, content_type = "application/json"),
    responses(
        (status = 201, description = "The new session, after reset.", body = SessionView),
        (status = 400, description = "`invalid_json`.", body = ErrorBody),
        (status = 404, description = "`unknown_env`.", body = ErrorBody),
        (status = 503, description = "`sessions_full`.", body = ErrorBody),
    )
)]
async fn create(
    State(state): State<AppState>,
    Path(env_id): Path<String>,
    student: Student,
    body: Option<Json<CreateSession>>,
) -> Result<Response, ApiError> {
    let owner = student.owner;
    // A built-in env by its catalog id; a student's script by its `meu/` id, for its owner only.
    let options = crate::web::scripts::make_options(&state.jobs, &owner, &env_id).await?;
    let request = body.map(|Json(b)| b).unwrap_or_default();
    let sessions = state.sessions.clone();
    let view = blocking(move || sessions.create(&owner, &env_id, &options, request.seed, request.ros2)).await?;
    Ok((StatusCode::CREATED, axum::Json(view)).into_response())
}

/// `POST /api/sessions/{id}/step`'s body: exactly one of `action` and `policy`.
#[derive(Clone, Debug, Default, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct StepSession {
    /// The student's action: an integer for a `Discrete` space, an array of numbers for a `Box`.
    #[schema(value_type = Option<crate::web::openapi::ActionValue>)]
    pub action: Option<Value>,
    /// `random`, a baseline that fits the env (see the env's `baselines`), or `trained` with `job`.
    pub policy: Option<String>,
    /// With `policy: "trained"`: the job whose newest policy acts (deterministic).
    pub job: Option<i64>,
}

/// Step an env session
#[utoipa::path(
    post,
    path = "/api/sessions/{id}/step",
    tag = "sessions",
    operation_id = "step_session",
    security(("session" = []), ("bearer" = [])),
    params(("id" = u64, Path, description = "The session's id.")),
    request_body(content = StepSession, content_type = "application/json"),
    responses(
        (status = 200, description = "The session after the step.", body = SessionView),
        (status = 400, description = "`invalid_json`, `invalid_step` (neither or both of `action` and `policy`).",
            body = ErrorBody),
        (status = 404, description = "`session_not_found`, `job_not_found`, `model_not_found`.", body = ErrorBody),
        (status = 409, description = "`episode_over`: reset first.", body = ErrorBody),
        (status = 422, description = "`invalid_action`, `unknown_policy`, `env_mismatch`.", body = ErrorBody),
    )
)]
async fn step(
    State(state): State<AppState>,
    student: Student,
    Path(id): Path<u64>,
    Json(request): Json<StepSession>,
) -> Result<Response, ApiError> {
    let actor = match (request.action, request.policy.as_deref()) {
        (Some(action), None) => Actor::Manual(action),
        (None, Some("trained")) => {
            let job = request.job.ok_or_else(|| {
                ApiError::bad_request("invalid_step", "policy \"trained\" precisa do id do treino em job")
                    .with_field("job")
            })?;
            Actor::Policy(trained_policy(&state, &student, id, job).await?)
        }
        (None, Some(name)) => Actor::Baseline(name.to_string()),
        _ => {
            return Err(ApiError::bad_request(
                "invalid_step",
                "envie action (a sua ação) ou policy (quem age), um dos dois",
            ))
        }
    };
    let (sessions, owner) = (state.sessions.clone(), student.owner);
    let view = blocking(move || sessions.step(id, &owner, &actor)).await?;
    Ok(axum::Json(view).into_response())
}

/// Runs a session's work on a blocking thread: a step of a student's script may take its whole
/// call budget, which must not hold one of tokio's workers.
async fn blocking<T: Send + 'static>(
    work: impl FnOnce() -> Result<T, SessionError> + Send + 'static,
) -> Result<T, ApiError> {
    Ok(tokio::task::spawn_blocking(work).await.map_err(ApiError::internal)??)
}

/// The newest policy of `job`, which must be on the session's env; read from disk once per file.
async fn trained_policy(
    state: &AppState,
    student: &Student,
    session: u64,
    job: i64,
) -> Result<Arc<ActorCritic>, ApiError> {
    let env_id = state.sessions.env_id(session, &student.owner)?;
    super::owned_job(state, student, job).await?;
    let cached = match state.policies.get(job) {
        Some(c) if c.settled => c,
        earlier => {
            let (row, _, path) = state.jobs.newest_policy(job).await?;
            let policy = match earlier {
                Some(c) if c.path == path => c.policy,
                _ => {
                    let file = path.clone();
                    let (policy, _) = tokio::task::spawn_blocking(move || load_model(&file))
                        .await
                        .map_err(ApiError::internal)?
                        .map_err(|e| ApiError::internal(e.to_string()))?;
                    Arc::new(policy)
                }
            };
            let entry = CachedPolicy {
                env_id: row.env_id,
                path,
                policy,
                settled: row.status.is_final(),
            };
            state.policies.insert(job, entry.clone());
            entry
        }
    };
    if cached.env_id != env_id {
        return Err(ApiError::unprocessable(
            "env_mismatch",
            format!("o treino {job} é de {}, e esta sessão é de {env_id}", cached.env_id),
        )
        .with_field("job"));
    }
    Ok(cached.policy)
}

/// `POST /api/sessions/{id}/reset`'s body.
#[derive(Clone, Debug, Default, Deserialize, utoipa::ToSchema)]
#[serde(default, deny_unknown_fields)]
pub struct ResetSession {
    /// The new episode's seed; the current seed + 1 when absent.
    pub seed: Option<u64>,
}

/// Reset an env session
#[utoipa::path(
    post,
    path = "/api/sessions/{id}/reset",
    tag = "sessions",
    operation_id = "reset_session",
    security(("session" = []), ("bearer" = [])),
    params(("id" = u64, Path, description = "The session's id.")),
    request_body(content = Option<ResetSession>, content_type = "application/json"),
    responses(
        (status = 200, description = "The session after reset.", body = SessionView),
        (status = 400, description = "`invalid_json`.", body = ErrorBody),
        (status = 404, description = "`session_not_found`.", body = ErrorBody),
    )
)]
async fn reset(
    State(state): State<AppState>,
    student: Student,
    Path(id): Path<u64>,
    body: Option<Json<ResetSession>>,
) -> Result<Response, ApiError> {
    let seed = body.and_then(|Json(b)| b.seed);
    let (sessions, owner) = (state.sessions.clone(), student.owner);
    Ok(axum::Json(blocking(move || sessions.reset(id, &owner, seed)).await?).into_response())
}

/// Close an env session
#[utoipa::path(
    delete,
    path = "/api/sessions/{id}",
    tag = "sessions",
    operation_id = "close_session",
    security(("session" = []), ("bearer" = [])),
    params(("id" = u64, Path, description = "The session's id.")),
    responses(
        (status = 204, description = "Closed."),
        (status = 400, description = "`invalid_path`.", body = ErrorBody),
        (status = 404, description = "`session_not_found`: it ended, or it is not the student's.", body = ErrorBody),
    )
)]
async fn close(State(state): State<AppState>, student: Student, Path(id): Path<u64>) -> Result<StatusCode, ApiError> {
    state.sessions.close(id, &student.owner)?;
    Ok(StatusCode::NO_CONTENT)
}
