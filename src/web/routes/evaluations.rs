//! Evaluating a job's model on the server, with the random baseline on the same seeds: every
//! number a student sees (or a grade uses) is computed here, never in the browser.

use axum::extract::State;
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use axum::Router;

use serde::Deserialize;

use crate::jobs::evaluation::{compare_policies, ComparedPolicy};
use crate::jobs::{evaluate_with_baseline, EvalRequest};
use crate::rl::baselines::{baseline, baselines_for};
use crate::rl::checkpoint::load_model;
use crate::rl::env::DT;
use crate::rl::eval::{Agent, PolicyAgent};
use crate::store::{Evaluation, NewEvaluation};
use crate::web::error::{ApiError, ErrorBody};
use crate::web::extract::{Json, Path};
use crate::web::state::AppState;

pub fn routes() -> Router<AppState> {
    Router::new()
        .route("/jobs/{id}/evaluate", post(evaluate))
        .route("/jobs/{id}/evaluations", get(list))
        .route("/envs/{id}/compare", post(compare))
}

/// Evaluate a job's policy
///
/// `POST /api/jobs/{id}/evaluate` with an `EvalRequest` (every field optional): evaluates the
/// job's newest policy (its model, or while it trains its latest checkpoint), stores the result and
/// answers it (201). The random policy is evaluated on the same reset seeds as the `baseline`. The body may
/// be left out (no `Content-Type`): SB3's `evaluate_policy` defaults, 10 deterministic episodes from seed 0,
/// the first 5 step by step.
#[utoipa::path(
    post,
    path = "/api/jobs/{id}/evaluate",
    tag = "evaluations",
    operation_id = "evaluate_job",
    params(("id" = i64, Path, description = "The job's id.")),
    request_body(content = Option<EvalRequest>, content_type = "application/json"),
    responses(
        (status = 201, description = "The stored evaluation.", body = Evaluation),
        (status = 400, description = "`invalid_path`, or `invalid_json` (not JSON, an unknown field, a wrong \
            type, or a body sent with another `Content-Type`).", body = ErrorBody),
        (status = 404, description = "`job_not_found`.", body = ErrorBody),
        (status = 404, description = "`job_not_found`, or `model_not_found`: the job has saved neither a model nor a checkpoint.",
            body = ErrorBody),
        (status = 413, description = "`payload_too_large`.", body = ErrorBody),
        (status = 422, description = "`invalid_evaluation` (`field`: `n_eval_episodes` or `n_trajectories`).",
            body = ErrorBody),
        (status = 500, description = "`internal`.", body = ErrorBody),
    )
)]
async fn evaluate(
    State(state): State<AppState>,
    Path(id): Path<i64>,
    body: Option<Json<EvalRequest>>,
) -> Result<Response, ApiError> {
    let request = body.map(|Json(r)| r).unwrap_or_default();
    request
        .validate()
        .map_err(|e| ApiError::unprocessable("invalid_evaluation", e.message).with_field(e.field))?;
    let (job, num_timesteps, path) = state.jobs.newest_policy(id).await?;
    // Evaluations run beside training, a few at a time, never on tokio's workers.
    let _slot = state.jobs.evaluation_slot().await;
    let env_id = job.env_id.clone();
    let req = request.clone();
    let report = tokio::task::spawn_blocking(move || {
        let (policy, _) = load_model(&path).map_err(|e| ApiError::internal(e.to_string()))?;
        evaluate_with_baseline(&policy, &env_id, &req).map_err(ApiError::from)
    })
    .await
    .map_err(ApiError::internal)??;
    let new = NewEvaluation {
        job_id: id,
        num_timesteps,
        n_eval_episodes: request.n_eval_episodes,
        deterministic: request.deterministic,
        seed: request.seed,
        result: report.result,
        baseline: Some(report.baseline),
    };
    let stored = state.jobs.with_store(move |s| s.insert_evaluation(&new)).await?;
    Ok((StatusCode::CREATED, axum::Json(stored)).into_response())
}

/// List a job's evaluations
///
/// `GET /api/jobs/{id}/evaluations`, newest first: the final one (taken when the job finished) and every
/// `POST /api/jobs/{id}/evaluate`.
#[utoipa::path(
    get,
    path = "/api/jobs/{id}/evaluations",
    tag = "evaluations",
    operation_id = "list_job_evaluations",
    params(("id" = i64, Path, description = "The job's id.")),
    responses(
        (status = 200, description = "The evaluations.", body = crate::web::openapi::EvaluationList),
        (status = 400, description = "`invalid_path`.", body = ErrorBody),
        (status = 404, description = "`job_not_found`.", body = ErrorBody),
        (status = 500, description = "`internal`.", body = ErrorBody),
    )
)]
async fn list(State(state): State<AppState>, Path(id): Path<i64>) -> Result<Response, ApiError> {
    let mut evaluations = state
        .jobs
        .with_store(move |s| {
            s.get_job(id)?;
            s.list_evaluations(id)
        })
        .await?;
    evaluations.reverse();
    Ok(axum::Json(serde_json::json!({ "evaluations": evaluations })).into_response())
}

/// A policy to compare: `"random"`, a baseline's name, or `{"job": id}` for a job's newest policy.
#[derive(Clone, Debug, Deserialize, utoipa::ToSchema)]
#[serde(untagged)]
pub enum PolicyRef {
    Named(String),
    Job { job: i64 },
}

/// `POST /api/envs/{id}/compare`'s body: the policies, and the evaluation every one gets.
#[derive(Clone, Debug, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct CompareRequest {
    /// 1 to [`MAX_COMPARED`] policies.
    pub policies: Vec<PolicyRef>,
    /// Default 100.
    #[serde(default = "compare_episodes")]
    pub n_eval_episodes: u32,
    /// Default 1,000,000, seeds no training run resets with.
    #[serde(default = "compare_seed")]
    pub seed: u64,
    /// Default 5.
    #[serde(default = "compare_trajectories")]
    pub n_trajectories: u32,
}

/// Most policies in one comparison.
pub const MAX_COMPARED: usize = 6;

fn compare_episodes() -> u32 {
    100
}
fn compare_seed() -> u64 {
    1_000_000
}
fn compare_trajectories() -> u32 {
    5
}

/// Compare policies on the same seeds
///
/// `POST /api/envs/{id}/compare`: evaluates each policy (deterministic, as `evaluate_policy`) on the
/// same reset seeds, and answers, in the request's order, success and collision rates, mean time to the
/// goal and path length over the successful episodes, and the first `n_trajectories` episodes step by step.
#[utoipa::path(
    post,
    path = "/api/envs/{id}/compare",
    tag = "evaluations",
    operation_id = "compare_policies",
    params(("id" = String, Path, description = "An env id.")),
    request_body(content = CompareRequest, content_type = "application/json"),
    responses(
        (status = 200, description = "One line per policy.", body = Comparison),
        (status = 400, description = "`invalid_json`.", body = ErrorBody),
        (status = 404, description = "`unknown_env`, `job_not_found`, `model_not_found`.", body = ErrorBody),
        (status = 422, description = "`invalid_evaluation` (`field`: `policies`, `n_eval_episodes` or \
            `n_trajectories`), `unknown_policy`, `env_mismatch`.", body = ErrorBody),
    )
)]
async fn compare(
    State(state): State<AppState>,
    Path(env_id): Path<String>,
    Json(request): Json<CompareRequest>,
) -> Result<Response, ApiError> {
    let env_id = state.envs.get(&env_id)?.id;
    let eval = EvalRequest {
        n_eval_episodes: request.n_eval_episodes,
        deterministic: true,
        seed: request.seed,
        n_trajectories: request.n_trajectories,
    };
    eval.validate()
        .map_err(|e| ApiError::unprocessable("invalid_evaluation", e.message).with_field(e.field))?;
    if request.policies.is_empty() || request.policies.len() > MAX_COMPARED {
        return Err(
            ApiError::unprocessable("invalid_evaluation", format!("compare de 1 a {MAX_COMPARED} políticas"))
                .with_field("policies"),
        );
    }
    let mut files = Vec::new();
    for p in &request.policies {
        match p {
            PolicyRef::Named(name) if baseline(name, env_id, 0).is_none() => {
                return Err(ApiError::unprocessable(
                    "unknown_policy",
                    format!(
                        "a política \"{name}\" não existe para {env_id}; use {{\"job\": id}} ou uma de: {}",
                        baselines_for(env_id).join(", ")
                    ),
                )
                .with_field("policies"))
            }
            PolicyRef::Named(name) => files.push((name.clone(), None)),
            PolicyRef::Job { job } => {
                let (row, _, path) = state.jobs.newest_policy(*job).await?;
                if row.env_id != env_id {
                    return Err(ApiError::unprocessable(
                        "env_mismatch",
                        format!("o treino {job} é de {}, não de {env_id}", row.env_id),
                    )
                    .with_field("policies"));
                }
                files.push((format!("job:{job}"), Some(path)));
            }
        }
    }
    let _slot = state.jobs.evaluation_slot().await;
    let lines = tokio::task::spawn_blocking(move || {
        let policies = files
            .into_iter()
            .map(|(name, path)| {
                let policy = path.map(|p| load_model(&p).map(|(policy, _)| policy)).transpose();
                Ok((name, policy.map_err(|e| ApiError::internal(e.to_string()))?))
            })
            .collect::<Result<Vec<_>, ApiError>>()?;
        let agents = policies
            .iter()
            .map(|(name, policy)| {
                let agent: Box<dyn Agent + '_> = match policy {
                    Some(p) => Box::new(PolicyAgent::new(p, true, eval.seed)),
                    None => baseline(name, env_id, eval.seed).expect("checked above"),
                };
                (name.clone(), agent)
            })
            .collect();
        compare_policies(env_id, agents, &eval, DT).map_err(ApiError::from)
    })
    .await
    .map_err(ApiError::internal)??;
    Ok(axum::Json(Comparison {
        env: env_id,
        n_eval_episodes: request.n_eval_episodes,
        seed: request.seed,
        policies: lines,
    })
    .into_response())
}

/// `POST /api/envs/{id}/compare`'s answer.
#[derive(Clone, Debug, serde::Serialize, utoipa::ToSchema)]
pub struct Comparison {
    pub env: &'static str,
    pub n_eval_episodes: u32,
    /// Episode `k` of every policy reset with `seed + k`.
    pub seed: u64,
    /// In the request's order.
    pub policies: Vec<ComparedPolicy>,
}
