//! Students' scripted envs: the editor's starting points, saving versions, reading them back,
//! `check_env` on a version and its export as a Gymnasium file. A version's env id (`meu/<name>-v<version>`) trains, steps and is
//! evaluated like any env id, for its owner only.

use axum::extract::State;
use axum::http::{header, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use axum::Router;
use serde::{Deserialize, Serialize};

use crate::course::scripts::{env_id, Template, TEMPLATES};
use crate::rl::script::{ScriptKind, MAX_SOURCE_BYTES};
use crate::store::ScriptVersion;
use crate::web::auth::Student;
use crate::web::error::{ApiError, ErrorBody};
use crate::web::extract::{Json, Path};
use crate::web::rate_limit::Action;
use crate::web::scripts::{self, ScriptCheck};
use crate::web::state::AppState;

/// The bytes of source one student's script versions may hold together: hundreds of versions of the
/// course's scripts (a few KB each), dozens of the largest a version may be.
pub const MAX_SCRIPT_BYTES_PER_STUDENT: u64 = 32 * MAX_SOURCE_BYTES as u64;

pub fn routes() -> Router<AppState> {
    Router::new()
        .route("/scripts/templates", get(templates))
        .route("/scripts", get(list).post(save))
        .route("/scripts/{name}", get(versions))
        .route("/scripts/{name}/versions/{version}", get(version))
        .route("/scripts/{name}/versions/{version}/check", post(check))
        .route("/scripts/{name}/versions/{version}/python", get(python))
}

/// One version of a script, as the API shows it.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct ScriptVersionView {
    pub name: String,
    pub version: u32,
    /// The env id this version trains and steps as, e.g. `meu/RoboAlcancaObjetivo-v3`.
    pub env_id: String,
    pub kind: ScriptKind,
    pub source: String,
    pub created_ms: i64,
    /// Whether `check_env` passed on this version (`null` until it ran).
    pub check_ok: Option<bool>,
}

impl ScriptVersionView {
    fn of(v: ScriptVersion) -> Result<Self, ApiError> {
        let kind = scripts::source_of(&v)?.kind;
        Ok(Self {
            env_id: env_id(&v.name, v.version),
            name: v.name,
            version: v.version,
            kind,
            source: v.source,
            created_ms: v.created_ms,
            check_ok: v.check_ok,
        })
    }
}

/// `POST /api/scripts`'s body.
#[derive(Debug, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct SaveScript {
    /// An identifier, e.g. `RoboAlcancaObjetivo`.
    pub name: String,
    pub kind: ScriptKind,
    pub source: String,
}

/// The editor's starting points
#[utoipa::path(get, path = "/api/scripts/templates", tag = "scripts", operation_id = "script_templates",
    responses((status = 200, description = "The module's 3.1 template, its 3.2 env and ReachGoal-v0's reward.", body = Vec<Template>)))]
async fn templates() -> axum::Json<&'static [Template]> {
    axum::Json(TEMPLATES)
}

/// The student's scripts, with their newest versions
#[utoipa::path(get, path = "/api/scripts", tag = "scripts", operation_id = "list_scripts",
    security(("session" = []), ("bearer" = [])),
    responses((status = 200, body = Vec<ScriptVersionView>), (status = 401, body = ErrorBody)))]
async fn list(State(state): State<AppState>, student: Student) -> Result<axum::Json<Vec<ScriptVersionView>>, ApiError> {
    let owner = student.owner.clone();
    let rows = state.jobs.with_store(move |s| s.list_scripts(&owner)).await?;
    let views = rows
        .into_iter()
        .map(|r| ScriptVersionView::of(r.latest))
        .collect::<Result<_, _>>()?;
    Ok(axum::Json(views))
}

/// Save a version of a script
///
/// Saves `source` as the next version of the student's script `name` (created when new); the same
/// source as the newest version returns that version (200) instead of a copy (201). The code is
/// kept even when it does not compile, so no work is lost; `check` says what is wrong. A student's versions
/// together hold at most what the server keeps per student.
#[utoipa::path(post, path = "/api/scripts", tag = "scripts", operation_id = "save_script",
    security(("session" = []), ("bearer" = [])),
    request_body = SaveScript,
    responses((status = 201, body = ScriptVersionView), (status = 200, body = ScriptVersionView),
        (status = 401, body = ErrorBody), (status = 403, body = ErrorBody),
        (status = 422, description = "`invalid_script_name`, `script_too_large`.", body = ErrorBody),
        (status = 429, description = "`rate_limited`: more saves in a short time than the server takes from one \
            student (`Retry-After` says when to try again).", body = ErrorBody),
        (status = 507, description = "`script_quota`: the student's versions already hold what the server keeps \
            per student.", body = ErrorBody)))]
async fn save(
    State(state): State<AppState>,
    student: Student,
    Json(req): Json<SaveScript>,
) -> Result<Response, ApiError> {
    scripts::check_name(&req.name)?;
    if req.source.len() > MAX_SOURCE_BYTES {
        return Err(ApiError::unprocessable(
            "script_too_large",
            format!("o código tem {} bytes; o limite é {MAX_SOURCE_BYTES}", req.source.len()),
        )
        .with_field("source"));
    }
    state.rate_limits.check(Action::SaveScript, &student.owner)?;
    let owner = student.owner.clone();
    let kind = req.kind.as_str();
    let (saved, added) = state
        .jobs
        .with_store(move |s| {
            if s.script_bytes(&owner)? + req.source.len() as u64 > MAX_SCRIPT_BYTES_PER_STUDENT {
                return Ok(None);
            }
            s.save_script(&owner, &req.name, kind, &req.source).map(Some)
        })
        .await?
        .ok_or_else(|| {
            ApiError::new(
                StatusCode::INSUFFICIENT_STORAGE,
                "script_quota",
                format!(
                    "as versões dos seus códigos já somam quase {} KB, o que o servidor guarda por aluno; fale com o \
                     instrutor",
                    MAX_SCRIPT_BYTES_PER_STUDENT / 1024
                ),
            )
        })?;
    let status = if added { StatusCode::CREATED } else { StatusCode::OK };
    if added {
        // Described now, in a child, so that listing the student's envs runs nothing of it.
        let source = scripts::source_of(&saved)?;
        tokio::task::spawn_blocking(move || drop(scripts::describe(source)));
    }
    Ok((status, axum::Json(ScriptVersionView::of(saved)?)).into_response())
}

async fn find(state: &AppState, owner: &str, name: &str, version: u32) -> Result<ScriptVersion, ApiError> {
    let (o, n) = (owner.to_string(), name.to_string());
    state
        .jobs
        .with_store(move |s| s.script_version(&o, &n, version))
        .await?
        .ok_or_else(|| {
            ApiError::new(
                StatusCode::NOT_FOUND,
                "script_not_found",
                format!("você não tem a versão {version} de {name}"),
            )
        })
}

/// Every version of a script
#[utoipa::path(get, path = "/api/scripts/{name}", tag = "scripts", operation_id = "script_versions",
    security(("session" = []), ("bearer" = [])),
    params(("name" = String, Path)),
    responses((status = 200, body = Vec<ScriptVersionView>), (status = 401, body = ErrorBody),
        (status = 404, description = "`script_not_found`.", body = ErrorBody)))]
async fn versions(
    State(state): State<AppState>,
    student: Student,
    Path(name): Path<String>,
) -> Result<axum::Json<Vec<ScriptVersionView>>, ApiError> {
    let (owner, n) = (student.owner.clone(), name.clone());
    let rows = state
        .jobs
        .with_store(move |s| s.script_versions(&owner, Some(&n)))
        .await?;
    if rows.is_empty() {
        return Err(ApiError::new(
            StatusCode::NOT_FOUND,
            "script_not_found",
            format!("você não tem um código chamado {name}"),
        ));
    }
    Ok(axum::Json(
        rows.into_iter().map(ScriptVersionView::of).collect::<Result<_, _>>()?,
    ))
}

/// One version of a script
#[utoipa::path(get, path = "/api/scripts/{name}/versions/{version}", tag = "scripts", operation_id = "script_version",
    security(("session" = []), ("bearer" = [])),
    params(("name" = String, Path), ("version" = u32, Path)),
    responses((status = 200, body = ScriptVersionView), (status = 401, body = ErrorBody),
        (status = 404, description = "`script_not_found`.", body = ErrorBody)))]
async fn version(
    State(state): State<AppState>,
    student: Student,
    Path((name, version)): Path<(String, u32)>,
) -> Result<axum::Json<ScriptVersionView>, ApiError> {
    let v = find(&state, &student.owner, &name, version).await?;
    Ok(axum::Json(ScriptVersionView::of(v)?))
}

/// Check a version (check_env)
///
/// Builds the env from the version's code and runs the env checker on it (every check of
/// `GET /api/envs/{id}/check`, the same messages). Findings raised inside the code carry its
/// `location`; code that does not compile answers `ok: false` with `script_error`. The outcome is
/// kept with the version (the checklist's "Criar um ambiente Gym personalizado" rests on it).
#[utoipa::path(post, path = "/api/scripts/{name}/versions/{version}/check", tag = "scripts", operation_id = "check_script",
    security(("session" = []), ("bearer" = [])),
    params(("name" = String, Path), ("version" = u32, Path)),
    responses((status = 200, body = ScriptCheck), (status = 401, body = ErrorBody), (status = 403, body = ErrorBody),
        (status = 404, description = "`script_not_found`.", body = ErrorBody)))]
async fn check(
    State(state): State<AppState>,
    student: Student,
    Path((name, version)): Path<(String, u32)>,
) -> Result<axum::Json<serde_json::Value>, ApiError> {
    let v = find(&state, &student.owner, &name, version).await?;
    let source = scripts::source_of(&v)?;
    let _slot = state.jobs.evaluation_slot().await;
    let (ok, report) = tokio::task::spawn_blocking(move || scripts::check(&source))
        .await
        .map_err(ApiError::internal)?;
    let (id, json) = (v.id, report.to_string());
    state
        .jobs
        .with_store(move |s| s.set_script_check(id, ok, &json))
        .await?;
    Ok(axum::Json(report))
}

/// Download a version as a Gymnasium env file
///
/// "Baixar como Python": a whole-env version as a Python file with a `gym.Env` class seeded through
/// `self.np_random`, registered under the version's id without `meu/`, whose `__main__` runs
/// Gymnasium's and SB3's `check_env` and a short PPO training. Only whole envs export: a reward over
/// the course's robot needs the robot.
#[utoipa::path(get, path = "/api/scripts/{name}/versions/{version}/python", tag = "scripts", operation_id = "export_script",
    security(("session" = []), ("bearer" = [])),
    params(("name" = String, Path), ("version" = u32, Path)),
    responses((status = 200, description = "The file (UTF-8), as an attachment.", content_type = "text/x-python", body = String,
            headers(("Content-Disposition" = String, description = "`attachment; filename=\"<file name>.py\"`"))),
        (status = 401, body = ErrorBody), (status = 404, description = "`script_not_found`.", body = ErrorBody),
        (status = 422, description = "`script_error`: not a whole env (`not_exportable`) or it does not compile.",
            body = ErrorBody)))]
async fn python(
    State(state): State<AppState>,
    student: Student,
    Path((name, version)): Path<(String, u32)>,
) -> Result<Response, ApiError> {
    let v = find(&state, &student.owner, &name, version).await?;
    let source = scripts::source_of(&v)?;
    // Compiling runs the script's top level, in a task child: off tokio's workers.
    let _slot = state.jobs.evaluation_slot().await;
    let (file, file_name) = tokio::task::spawn_blocking(move || scripts::export(&source))
        .await
        .map_err(ApiError::internal)??;
    Ok((
        [
            (header::CONTENT_TYPE, "text/x-python; charset=utf-8".to_string()),
            (
                header::CONTENT_DISPOSITION,
                format!("attachment; filename=\"{file_name}\""),
            ),
        ],
        file,
    )
        .into_response())
}
