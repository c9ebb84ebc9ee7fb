//! Joining a class, continuing on another device, signing out, and a student's API tokens.

use axum::extract::State;
use axum::http::{HeaderMap, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::routing::{delete, get, post};
use axum::Router;
use serde::{Deserialize, Serialize};

use crate::store::{self, ApiToken};
use crate::web::auth::{
    clear_cookie, cookie, display_name, normalize_code, random_code, random_hex, session_cookies, sha256_hex,
    start_session, Student, STUDENT_COOKIE,
};
use crate::web::error::{ApiError, ErrorBody};
use crate::web::extract::{ClientIp, Json, Path};
use crate::web::state::AppState;

pub fn routes() -> Router<AppState> {
    Router::new()
        .route("/students", post(join))
        .route("/students/resume", post(resume))
        .route("/me", get(me))
        .route("/me/signout", post(sign_out))
        .route("/me/resume-code", post(new_resume_code))
        .route("/me/tokens", post(create_token).get(list_tokens))
        .route("/me/tokens/{id}", delete(revoke_token))
}

/// Groups of 4 characters in a resume code (60 bits).
const RESUME_GROUPS: usize = 3;
/// Longest label of an API token, in characters.
const MAX_LABEL_CHARS: usize = 64;
/// Unrevoked API tokens one student may hold: a few scripts and notebooks, not a token per request.
pub const MAX_TOKENS_PER_STUDENT: u64 = 20;

/// `POST /api/students`'s body.
#[derive(Debug, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct JoinRequest {
    /// The name the class and the certificate show, 1 to 64 characters.
    #[schema(example = "Ana Souza")]
    pub display_name: String,
    /// The class code the instructor handed out (any case; spaces and dashes ignored).
    #[schema(example = "ABERTA")]
    pub class_code: String,
}

/// Who is signed in.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct Me {
    pub student: store::Student,
    pub class: store::Class,
}

/// `POST /api/students`'s answer: who joined, and their resume code (shown this once).
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct Joined {
    #[serde(flatten)]
    pub me: Me,
    /// Continues this student on another device (`POST /api/students/resume`). Only its hash is kept: this
    /// is the one time it is shown.
    #[schema(example = "K7QX-M2PA-9RTE")]
    pub resume_code: String,
}

async fn me_of(state: &AppState, student: store::Student) -> Result<Me, ApiError> {
    let class_id = student.class_id;
    let class = state.jobs.with_store(move |s| s.get_class(class_id)).await?;
    Ok(Me { student, class })
}

/// The answer that signs `student_id` in: the session and CSRF cookies, and `body`.
async fn signed_in(
    state: &AppState,
    headers: &HeaderMap,
    student_id: i64,
    status: StatusCode,
    body: impl Serialize,
) -> Result<Response, ApiError> {
    let (token, csrf) = start_session(state, headers, Some(student_id)).await?;
    let cookies = session_cookies(state, STUDENT_COOKIE, &token, &csrf);
    Ok((status, cookies, axum::Json(body)).into_response())
}

/// Join a class
///
/// Makes a new student in the class whose code is `class_code`, signs them in (an HttpOnly session cookie,
/// `SameSite=Lax`, `Secure` behind an https `--public-url`, and the readable `reforco_csrf` cookie whose value
/// state-changing requests echo in `X-CSRF-Token`), and answers their resume code, shown this once. The
/// default class (`ABERTA`) is open from the first start.
#[utoipa::path(
    post,
    path = "/api/students",
    tag = "students",
    operation_id = "join_class",
    request_body(content = JoinRequest, content_type = "application/json"),
    responses(
        (status = 201, description = "Joined and signed in.", body = Joined),
        (status = 400, description = "`invalid_json`.", body = ErrorBody),
        (status = 403, description = "`class_closed`: the class takes no new students.", body = ErrorBody),
        (status = 404, description = "`class_not_found`: no class has this code (`field`: `class_code`).",
            body = ErrorBody),
        (status = 422, description = "`invalid_name` (`field`: `display_name`).", body = ErrorBody),
        (status = 429, description = "`rate_limited`: more joins and resumes from this address, or more joins \
            of this class, in a short time than the server takes (`Retry-After` says when to try again).",
            body = ErrorBody),
    )
)]
async fn join(
    State(state): State<AppState>,
    ClientIp(ip): ClientIp,
    headers: HeaderMap,
    Json(req): Json<JoinRequest>,
) -> Result<Response, ApiError> {
    state.rate_limits.join(ip)?;
    let name = display_name(&req.display_name, "display_name")?;
    let code = normalize_code(&req.class_code);
    let resume_code = random_code(RESUME_GROUPS);
    let resume_hash = state.auth.resume_hash(&resume_code);
    let limits = state.rate_limits.clone();
    let student = state
        .jobs
        .with_store(move |s| {
            let Some(class) = s.class_by_code(&code)? else {
                return Ok(Err(ApiError::not_found(format!(
                    "nenhuma turma tem o código \"{code}\"; confira com o seu instrutor (sem instrutor, use ABERTA)"
                ))
                .with_code("class_not_found")
                .with_field("class_code")));
            };
            if !class.open {
                return Ok(Err(ApiError::new(
                    StatusCode::FORBIDDEN,
                    "class_closed",
                    format!(
                        "a turma \"{}\" não aceita mais alunos novos; fale com o seu instrutor",
                        class.name
                    ),
                )
                .with_field("class_code")));
            }
            if let Err(e) = limits.join_class(class.id) {
                return Ok(Err(e));
            }
            s.create_student(class.id, &name, &resume_hash).map(Ok)
        })
        .await??;
    let me = me_of(&state, student).await?;
    let id = me.student.id;
    signed_in(&state, &headers, id, StatusCode::CREATED, Joined { me, resume_code }).await
}

/// `POST /api/students/resume`'s body.
#[derive(Debug, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ResumeRequest {
    /// The code shown when the student joined (any case; spaces and dashes ignored).
    #[schema(example = "K7QX-M2PA-9RTE")]
    pub resume_code: String,
}

/// Continue as a student
///
/// Signs in, on this device, the student whose resume code this is.
#[utoipa::path(
    post,
    path = "/api/students/resume",
    tag = "students",
    operation_id = "resume_student",
    request_body(content = ResumeRequest, content_type = "application/json"),
    responses(
        (status = 200, description = "Signed in.", body = Me),
        (status = 400, description = "`invalid_json`.", body = ErrorBody),
        (status = 404, description = "`resume_code_not_found` (`field`: `resume_code`).", body = ErrorBody),
        (status = 429, description = "`rate_limited`: more joins and resumes from this address in a short time \
            than the server takes (`Retry-After` says when to try again).", body = ErrorBody),
    )
)]
async fn resume(
    State(state): State<AppState>,
    ClientIp(ip): ClientIp,
    headers: HeaderMap,
    Json(req): Json<ResumeRequest>,
) -> Result<Response, ApiError> {
    // Resume codes are secrets: guessing them is limited like joining.
    state.rate_limits.join(ip)?;
    let hash = state.auth.resume_hash(&req.resume_code);
    let student = state.jobs.with_store(move |s| s.student_by_resume(&hash)).await?;
    let Some(student) = student else {
        return Err(ApiError::not_found(
            "nenhum aluno tem este código de retomada; confira as letras (0 e O, 1 e I não são usados)",
        )
        .with_code("resume_code_not_found")
        .with_field("resume_code"));
    };
    let me = me_of(&state, student).await?;
    let id = me.student.id;
    signed_in(&state, &headers, id, StatusCode::OK, me).await
}

/// Who is signed in
#[utoipa::path(
    get,
    path = "/api/me",
    tag = "students",
    operation_id = "get_me",
    security(("session" = []), ("bearer" = [])),
    responses(
        (status = 200, description = "The student and their class.", body = Me),
        (status = 401, description = "`sign_in_required`, `invalid_token`.", body = ErrorBody),
    )
)]
async fn me(State(state): State<AppState>, student: Student) -> Result<axum::Json<Me>, ApiError> {
    Ok(axum::Json(me_of(&state, student.student).await?))
}

/// Sign out
///
/// Ends this browser's session (the student's work stays; the resume code signs them in again).
#[utoipa::path(
    post,
    path = "/api/me/signout",
    tag = "students",
    operation_id = "sign_out",
    security(("session" = []), ("bearer" = [])),
    responses(
        (status = 204, description = "Signed out."),
        (status = 401, description = "`sign_in_required`.", body = ErrorBody),
        (status = 403, description = "`csrf`.", body = ErrorBody),
    )
)]
async fn sign_out(State(state): State<AppState>, _: Student, headers: HeaderMap) -> Result<Response, ApiError> {
    if let Some(token) = cookie(&headers, STUDENT_COOKIE) {
        let hash = sha256_hex(&token);
        state.jobs.with_store(move |s| s.delete_auth_session(&hash)).await?;
    }
    Ok((StatusCode::NO_CONTENT, [clear_cookie(STUDENT_COOKIE)]).into_response())
}

/// `POST /api/me/resume-code`'s answer.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct NewResumeCode {
    /// The new code, shown this once; the old one stops working.
    pub resume_code: String,
}

/// Make a new resume code
///
/// For a student who lost theirs while still signed in somewhere: the old code stops working, every other
/// browser signed in as the student is signed out, and the API tokens made in other browser sessions are
/// revoked. Only in a browser session: an API token cannot.
#[utoipa::path(
    post,
    path = "/api/me/resume-code",
    tag = "students",
    operation_id = "new_resume_code",
    security(("session" = [])),
    responses(
        (status = 200, description = "The new code.", body = NewResumeCode),
        (status = 401, description = "`sign_in_required`.", body = ErrorBody),
        (status = 403, description = "`csrf`; `session_required`: asked with an API token.", body = ErrorBody),
    )
)]
async fn new_resume_code(
    State(state): State<AppState>,
    student: Student,
) -> Result<axum::Json<NewResumeCode>, ApiError> {
    let keep = student
        .browser_session("um código de retomada novo se faz")?
        .to_string();
    let resume_code = random_code(RESUME_GROUPS);
    let hash = state.auth.resume_hash(&resume_code);
    let id = student.id();
    state
        .jobs
        .with_store(move |s| {
            s.set_resume_hash(id, &hash)?;
            // Whoever signed in with the old code (a lost one, a classmate who saw it) is signed out, and the
            // tokens they made stop working.
            s.end_other_sessions(id, &keep).map(|_| ())
        })
        .await?;
    Ok(axum::Json(NewResumeCode { resume_code }))
}

/// `POST /api/me/tokens`'s body.
#[derive(Debug, Default, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct NewToken {
    /// What the token is for, e.g. "notebook do laboratório" (default "script").
    pub label: Option<String>,
}

/// `POST /api/me/tokens`'s answer: the token, shown this once.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct CreatedToken {
    #[serde(flatten)]
    pub info: ApiToken,
    /// Send as `Authorization: Bearer <token>`. Only its hash is kept.
    #[schema(example = "rf_3b1f…")]
    pub token: String,
}

/// Create an API token
///
/// A bearer token for the student's own scripts (`requests.get(url, headers={"Authorization": "Bearer …"})`):
/// it acts as the student on every route but this one and `POST /api/me/resume-code` (which need the browser
/// session), needs no CSRF value, and works until revoked. A student holds a few unrevoked tokens at most.
#[utoipa::path(
    post,
    path = "/api/me/tokens",
    tag = "students",
    operation_id = "create_token",
    security(("session" = [])),
    request_body(content = Option<NewToken>, content_type = "application/json"),
    responses(
        (status = 201, description = "The token, shown this once.", body = CreatedToken),
        (status = 401, description = "`sign_in_required`.", body = ErrorBody),
        (status = 403, description = "`csrf`; `session_required`: asked with an API token.", body = ErrorBody),
        (status = 409, description = "`limit_tokens`: the student already holds as many unrevoked tokens as the \
            server allows; revoke one first.", body = ErrorBody),
        (status = 422, description = "`invalid_label`.", body = ErrorBody),
    )
)]
async fn create_token(
    State(state): State<AppState>,
    student: Student,
    body: Option<Json<NewToken>>,
) -> Result<Response, ApiError> {
    let session = student.browser_session("um token de API novo se cria")?.to_string();
    let label = body
        .and_then(|Json(b)| b.label)
        .map(|l| l.trim().to_string())
        .unwrap_or_else(|| "script".to_string());
    if label.is_empty() || label.chars().count() > MAX_LABEL_CHARS || label.chars().any(char::is_control) {
        return Err(ApiError::unprocessable(
            "invalid_label",
            format!("o rótulo precisa ter de 1 a {MAX_LABEL_CHARS} caracteres"),
        )
        .with_field("label"));
    }
    let token = format!("rf_{}", random_hex(32));
    let hash = sha256_hex(&token);
    let id = student.id();
    let info = state
        .jobs
        .with_store(move |s| {
            if s.active_api_tokens(id)? >= MAX_TOKENS_PER_STUDENT {
                return Ok(None);
            }
            s.create_api_token(id, &hash, &label, &session).map(Some)
        })
        .await?
        .ok_or_else(|| {
            ApiError::new(
                StatusCode::CONFLICT,
                "limit_tokens",
                format!(
                    "você já tem {MAX_TOKENS_PER_STUDENT} tokens de API valendo; revogue um que não usa mais antes de \
                     criar outro"
                ),
            )
        })?;
    Ok((StatusCode::CREATED, axum::Json(CreatedToken { info, token })).into_response())
}

/// `GET /api/me/tokens`'s body.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct TokenList {
    /// Newest first, revoked ones included; never the tokens themselves.
    pub tokens: Vec<ApiToken>,
}

/// List the student's API tokens
#[utoipa::path(
    get,
    path = "/api/me/tokens",
    tag = "students",
    operation_id = "list_tokens",
    security(("session" = []), ("bearer" = [])),
    responses(
        (status = 200, description = "The tokens.", body = TokenList),
        (status = 401, description = "`sign_in_required`.", body = ErrorBody),
    )
)]
async fn list_tokens(State(state): State<AppState>, student: Student) -> Result<axum::Json<TokenList>, ApiError> {
    let id = student.id();
    let tokens = state.jobs.with_store(move |s| s.list_api_tokens(id)).await?;
    Ok(axum::Json(TokenList { tokens }))
}

/// Revoke an API token
///
/// From now on the token is refused (401 `invalid_token`).
#[utoipa::path(
    delete,
    path = "/api/me/tokens/{id}",
    tag = "students",
    operation_id = "revoke_token",
    security(("session" = []), ("bearer" = [])),
    params(("id" = i64, Path, description = "The token's id.")),
    responses(
        (status = 204, description = "Revoked (also when it already was)."),
        (status = 401, description = "`sign_in_required`.", body = ErrorBody),
        (status = 403, description = "`csrf`.", body = ErrorBody),
        (status = 404, description = "`token_not_found`: the student has no token with this id.",
            body = ErrorBody),
    )
)]
async fn revoke_token(
    State(state): State<AppState>,
    student: Student,
    Path(token): Path<i64>,
) -> Result<StatusCode, ApiError> {
    let id = student.id();
    if state.jobs.with_store(move |s| s.revoke_api_token(id, token)).await? {
        Ok(StatusCode::NO_CONTENT)
    } else {
        Err(ApiError::not_found(format!("você não tem um token de API {token}")).with_code("token_not_found"))
    }
}
