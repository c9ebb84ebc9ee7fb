//! Evaluating a job's model on the server, with the random baseline on the same seeds: every
//! number a student sees (or a grade uses) is computed here, never in the browser.

use axum::extract::State;
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use axum::Router;

use crate::jobs::{evaluate_with_baseline, EvalRequest};
use crate::rl::checkpoint::load_model;
use crate::store::{Evaluation, NewEvaluation};
use crate::web::error::{ApiError, ErrorBody};
use crate::web::extract::{Json, Path};
use crate::web::state::AppState;

pub fn routes() -> Router<AppState> {
    Router::new()
        .route("/jobs/{id}/evaluate", post(evaluate))
        .route("/jobs/{id}/evaluations", get(list))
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
    let (job, newest) = state
        .jobs
        .with_store(move |s| {
            let job = s.get_job(id)?;
            let newest = s
                .list_files(id, None)?
                .into_iter()
                .max_by_key(|f| (f.num_timesteps, f.id))
                .map(|f| (f.num_timesteps, s.absolute(&f.path)));
            Ok((job, newest))
        })
        .await?;
    let Some((num_timesteps, path)) = newest else {
        return Err(ApiError::new(
            StatusCode::NOT_FOUND,
            "model_not_found",
            format!(
                "o treino {id} ainda não salvou nenhum modelo nem checkpoint (status '{}'); espere o primeiro checkpoint",
                job.status.as_str()
            ),
        ));
    };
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
