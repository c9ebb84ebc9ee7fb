//! A job's files: the trained model (safetensors, loadable by `reforco eval --model` and by SB3)
//! and the list of its checkpoints.

use axum::extract::State;
use axum::http::header;
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use axum::Router;
use serde::{Deserialize, Serialize};

use crate::store::{FileKind, FileRow};
use crate::web::auth::Reader;
use crate::web::error::{ApiError, ErrorBody};
use crate::web::extract::{Path, Query};
use crate::web::state::AppState;

pub fn routes() -> Router<AppState> {
    Router::new()
        .route("/jobs/{id}/model", get(model))
        .route("/jobs/{id}/checkpoints", get(checkpoints))
}

/// `GET /api/jobs/{id}/model`'s query.
#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct ModelQuery {
    /// The best model of the evaluations during training, not the latest.
    #[param(default = false)]
    pub best: Option<bool>,
}

/// Download a job's model
///
/// `GET /api/jobs/{id}/model`: the latest saved model, as a download: a safetensors file with SB3's
/// state-dict names (`reforco eval --model FILE`, `reforco predict --model FILE`, or SB3 with `strict=True`).
/// A job saves its model when it finishes or is stopped. With `?best=true`, the best model of the job's
/// evaluations during training instead (SB3's `best_model.zip`; only for a job created with `eval_freq`,
/// `n_eval_episodes` or `stop_at_reward`).
#[utoipa::path(
    get,
    path = "/api/jobs/{id}/model",
    tag = "artifacts",
    operation_id = "get_job_model",
    security(("session" = []), ("bearer" = []), ("instructor" = []), ("instructor_session" = [])),
    params(("id" = i64, Path, description = "The job's id."), ModelQuery),
    responses(
        (status = 200, description = "The model file.", content_type = "application/octet-stream",
            body = crate::web::openapi::ModelFile,
            headers(("Content-Disposition" = String,
                description = "`attachment; filename=\"reforco-job-<id>-<env>.safetensors\"`"))),
        (status = 400, description = "`invalid_path`.", body = ErrorBody),
        (status = 404, description = "`job_not_found`, or `model_not_found`: the job has not saved a model yet \
            (it is queued, running, failed before saving, or was interrupted), or with `best=true` no evaluation \
            during training has been made yet.", body = ErrorBody),
        (status = 500, description = "`internal`.", body = ErrorBody),
    )
)]
async fn model(
    State(state): State<AppState>,
    reader: Reader,
    Path(id): Path<i64>,
    Query(q): Query<ModelQuery>,
) -> Result<Response, ApiError> {
    super::readable_job(&state, &reader, id).await?;
    let best = q.best.unwrap_or(false);
    let (job, file) = state
        .jobs
        .with_store(move |s| {
            let job = s.get_job(id)?;
            let file = if best { s.best_model(id)? } else { s.latest_model(id)? };
            Ok((job, file.map(|f| s.absolute(&f.path))))
        })
        .await?;
    let Some(path) = file else {
        let message = if best {
            format!(
                "o treino {id} não tem melhor modelo: ele só existe depois da primeira avaliação durante o treino, \
                 num treino criado com eval_freq, n_eval_episodes ou stop_at_reward"
            )
        } else {
            format!(
                "o treino {id} ainda não tem modelo salvo (status '{}'); o modelo é salvo quando o treino termina ou é parado",
                job.status.as_str()
            )
        };
        return Err(ApiError::new(
            axum::http::StatusCode::NOT_FOUND,
            "model_not_found",
            message,
        ));
    };
    let bytes = tokio::fs::read(&path).await.map_err(ApiError::internal)?;
    let which = if best { "-best" } else { "" };
    let name = format!("reforco-job-{id}{which}-{}.safetensors", job.env_id);
    Ok((
        [
            (header::CONTENT_TYPE, "application/octet-stream".to_string()),
            (header::CONTENT_DISPOSITION, format!("attachment; filename=\"{name}\"")),
        ],
        bytes,
    )
        .into_response())
}

/// One checkpoint as the API lists it.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct Checkpoint {
    /// Relative to the data dir: `checkpoints/job-<id>/ppo_model_<steps>_steps.safetensors`.
    #[schema(example = "checkpoints/job-1/ppo_model_2048_steps.safetensors")]
    path: String,
    /// The step count of the policy in it.
    num_timesteps: u64,
    /// Unix milliseconds.
    created_ms: i64,
    /// File size.
    bytes: u64,
}

impl From<FileRow> for Checkpoint {
    fn from(f: FileRow) -> Self {
        Checkpoint {
            path: f.path,
            num_timesteps: f.num_timesteps,
            created_ms: f.created_ms,
            bytes: f.size_bytes,
        }
    }
}

/// List a job's checkpoints
///
/// `GET /api/jobs/{id}/checkpoints`, oldest first. A run writes about 10 (every `total_timesteps / 10` steps,
/// at least one rollout apart) and one more when stopped or interrupted; resuming starts from the newest.
#[utoipa::path(
    get,
    path = "/api/jobs/{id}/checkpoints",
    tag = "artifacts",
    operation_id = "list_job_checkpoints",
    security(("session" = []), ("bearer" = []), ("instructor" = []), ("instructor_session" = [])),
    params(("id" = i64, Path, description = "The job's id.")),
    responses(
        (status = 200, description = "The checkpoints.", body = crate::web::openapi::CheckpointList),
        (status = 400, description = "`invalid_path`.", body = ErrorBody),
        (status = 404, description = "`job_not_found`.", body = ErrorBody),
        (status = 500, description = "`internal`.", body = ErrorBody),
    )
)]
async fn checkpoints(State(state): State<AppState>, reader: Reader, Path(id): Path<i64>) -> Result<Response, ApiError> {
    super::readable_job(&state, &reader, id).await?;
    let files = state
        .jobs
        .with_store(move |s| {
            s.get_job(id)?;
            s.list_files(id, Some(FileKind::Checkpoint))
        })
        .await?;
    let list: Vec<Checkpoint> = files.into_iter().map(Checkpoint::from).collect();
    Ok(axum::Json(serde_json::json!({ "checkpoints": list })).into_response())
}
