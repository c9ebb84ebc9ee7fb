//! Models students trained with Stable-Baselines3 on their own machine (module Part 2): the `.zip`
//! that `model.save()` wrote, read without running any of its pickle code ([`crate::rl::sb3`]),
//! checked to be a PPO `MlpPolicy` whose spaces match an env we host, kept, and evaluated by the
//! grader on the student's held-out seeds with our env.

use axum::body::Bytes;
use axum::extract::rejection::BytesRejection;
use axum::extract::{DefaultBodyLimit, State};
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use axum::routing::post;
use axum::Router;
use serde::{Deserialize, Serialize};

use crate::rl::sb3::{self, Sb3Error, MAX_UPLOAD_BYTES};
use crate::store::{self, HeldoutEvaluation};
use crate::web::auth::{sha256_hex, Student};
use crate::web::error::{ApiError, ErrorBody};
use crate::web::extract::Query;
use crate::web::rate_limit::Action;
use crate::web::state::AppState;

/// The bytes one student's uploads may take together: a handful of full-size zips (an SB3 PPO model is
/// about 150 KB, so hundreds of real ones).
pub const MAX_UPLOAD_BYTES_PER_STUDENT: u64 = 8 * MAX_UPLOAD_BYTES;

pub fn routes() -> Router<AppState> {
    Router::new()
        .route("/uploads", post(upload).get(list))
        // The zip's own limit is checked by the reader, with its message; this lets it arrive.
        .layer(DefaultBodyLimit::max(MAX_UPLOAD_BYTES as usize + 1024))
}

impl From<Sb3Error> for ApiError {
    fn from(e: Sb3Error) -> Self {
        let status = match e {
            Sb3Error::TooLarge { .. } | Sb3Error::Inflated { .. } => StatusCode::PAYLOAD_TOO_LARGE,
            Sb3Error::UnknownEnv { .. } => StatusCode::NOT_FOUND,
            _ => StatusCode::UNPROCESSABLE_ENTITY,
        };
        ApiError::new(status, e.code(), e.to_string())
    }
}

/// `POST /api/uploads`'s query.
#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct UploadQuery {
    /// The env the model was trained on; by default the one env we host whose spaces match.
    #[param(example = "CartPole-v1")]
    pub env: Option<String>,
    /// The file's name, as the student's machine called it.
    #[param(example = "ppo_cartpole.zip")]
    pub name: Option<String>,
}

/// `POST /api/uploads`'s answer.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct Uploaded {
    pub upload: store::Upload,
    /// The grader's evaluation on the student's held-out seeds.
    #[schema(value_type = Object)]
    pub heldout: HeldoutEvaluation,
}

/// Upload an SB3 model
///
/// The body is the `.zip` that SB3 2.x's `model.save()` wrote (`Content-Type: application/zip`). The server
/// reads `data` (JSON) and `policy.pth` (the tensors, without running pickle code), checks it is a PPO
/// `MlpPolicy` whose spaces match an env we host, keeps it, and evaluates it on the student's held-out seeds
/// with our env (20 episodes of CartPole-v1, 50 of the others). A student's uploads together take at most what
/// the server keeps per student; the instructor sees a file that several students uploaded
/// (`GET /api/instructor/shared-uploads`).
#[utoipa::path(
    post,
    path = "/api/uploads",
    tag = "grading",
    operation_id = "upload_model",
    security(("session" = []), ("bearer" = [])),
    params(UploadQuery),
    request_body(content = crate::web::openapi::ZipFile, content_type = "application/zip"),
    responses(
        (status = 201, description = "Read, kept and evaluated.", body = Uploaded),
        (status = 400, description = "`invalid_body`: the body could not be read.", body = ErrorBody),
        (status = 401, description = "`sign_in_required`.", body = ErrorBody),
        (status = 403, description = "`csrf`.", body = ErrorBody),
        (status = 404, description = "`upload_unknown_env`: `env` is not an env we host.", body = ErrorBody),
        (status = 413, description = "`upload_too_large`: over 5 MB, or more than 16 MB unpacked.", body = ErrorBody),
        (status = 422, description = "`upload_not_zip`, `upload_corrupt` (a truncated or damaged file), \
            `upload_not_sb3` (not an SB3 zip), `upload_not_ppo` (another algorithm), `upload_unsupported` (a policy \
            we cannot run), `upload_bad_tensor`, `upload_spaces` (spaces of no env we host, or not of `env`), \
            `upload_ambiguous_env` (choose `env`).", body = ErrorBody),
        (status = 429, description = "`rate_limited`: more uploads in a short time than the server takes from one \
            student (`Retry-After` says when to try again).", body = ErrorBody),
        (status = 503, description = "`read_only`: the server started on a full or read-only disk.", body = ErrorBody),
        (status = 507, description = "`disk_full`: the server's disk is full; `upload_quota`: the student's uploads \
            already take what the server keeps per student.", body = ErrorBody),
    )
)]
async fn upload(
    State(state): State<AppState>,
    student: Student,
    Query(q): Query<UploadQuery>,
    body: Result<Bytes, BytesRejection>,
) -> Result<Response, ApiError> {
    state.rate_limits.check(Action::Upload, &student.owner)?;
    // Every upload is kept whole: none while the disk is full.
    state.jobs.disk_room()?;
    let bytes = body
        .map_err(|e| {
            if e.status() == StatusCode::PAYLOAD_TOO_LARGE {
                ApiError::new(
                    StatusCode::PAYLOAD_TOO_LARGE,
                    "upload_too_large",
                    format!(
                        "o arquivo passa de {} MB, o limite; um modelo PPO com MlpPolicy salvo por model.save() tem \
                         cerca de 150 KB: envie o .zip do model.save(), não a pasta do projeto nem os logs",
                        MAX_UPLOAD_BYTES / (1024 * 1024)
                    ),
                )
            } else {
                ApiError::bad_request(
                    "invalid_body",
                    format!("não foi possível ler o arquivo enviado: {}", e.body_text()),
                )
            }
        })?
        .to_vec();
    let model = tokio::task::spawn_blocking(move || sb3::read_sb3_zip(&bytes).map(|m| (m, bytes)))
        .await
        .map_err(ApiError::internal)?;
    let (model, bytes) = model?;
    let env_id = sb3::resolve_env(&model, q.env.as_deref())?;
    let name = q
        .name
        .map(|n| n.chars().filter(|c| !c.is_control()).take(120).collect::<String>())
        .filter(|n| !n.trim().is_empty())
        .unwrap_or_else(|| "modelo.zip".to_string());
    let (owner, version) = (student.owner.clone(), model.sb3_version.clone());
    let env = env_id.to_string();
    let digest = sha256_hex(&bytes);
    let upload = state
        .jobs
        .with_store(move |s| {
            if s.upload_bytes(&owner)? + bytes.len() as u64 > MAX_UPLOAD_BYTES_PER_STUDENT {
                return Ok(None);
            }
            s.insert_upload(&owner, &env, &name, version.as_deref(), &bytes, &digest)
                .map(Some)
        })
        .await?
        .ok_or_else(|| {
            ApiError::new(
                StatusCode::INSUFFICIENT_STORAGE,
                "upload_quota",
                format!(
                    "os seus modelos enviados já somam quase {} MB, o que o servidor guarda por aluno; fale com o \
                     instrutor",
                    MAX_UPLOAD_BYTES_PER_STUDENT / (1024 * 1024)
                ),
            )
        })?;
    let heldout = state
        .grader
        .evaluate_upload(&student.owner, upload.id, env_id, model.policy)
        .await?;
    Ok((StatusCode::CREATED, axum::Json(Uploaded { upload, heldout })).into_response())
}

/// `GET /api/uploads`'s body.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct UploadList {
    /// Newest first.
    pub uploads: Vec<store::Upload>,
}

/// The student's uploaded models
#[utoipa::path(
    get,
    path = "/api/uploads",
    tag = "grading",
    operation_id = "list_uploads",
    security(("session" = []), ("bearer" = [])),
    responses(
        (status = 200, description = "Newest first.", body = UploadList),
        (status = 401, description = "`sign_in_required`.", body = ErrorBody),
    )
)]
async fn list(State(state): State<AppState>, student: Student) -> Result<axum::Json<UploadList>, ApiError> {
    let owner = student.owner;
    let uploads = state.jobs.with_store(move |s| s.list_uploads(&owner)).await?;
    Ok(axum::Json(UploadList { uploads }))
}
