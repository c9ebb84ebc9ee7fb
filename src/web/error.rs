//! The API's one error type: a status, a stable machine-readable `code`, and a message for the
//! student that says what was wrong and what is allowed. It answers as
//! `{"error": {"code": "...", "message": "..."}}` (plus `"field"` when one field is to blame).
//!
//! Library errors become `ApiError`s through `From`, so handlers can use `?`.

use axum::extract::rejection::{JsonRejection, PathRejection, QueryRejection};
use axum::extract::OriginalUri;
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use serde::Serialize;

use crate::rl::env::EnvError;
use crate::rl::ppo::config::ConfigError;
use crate::rl::script::ScriptError;

/// An error answered to an API client.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ApiError {
    pub status: StatusCode,
    /// Stable identifier for programs: `invalid_json`, `unknown_env`, `not_found`, ...
    pub code: &'static str,
    /// What went wrong and what is allowed, in Portuguese.
    pub message: String,
    /// The request field to blame, when there is one (e.g. `n_steps`), so a form can mark it.
    pub field: Option<String>,
    /// A student's script failed: where, so that the editor can mark the line.
    pub script: Option<Box<ScriptError>>,
    /// When to try again (`Retry-After`), for 429 and 503.
    pub retry_after: Option<std::time::Duration>,
}

/// Every API error's body: `{"error": {"code": "...", "message": "...", "field": "..."}}`.
#[derive(Serialize, utoipa::ToSchema)]
pub(crate) struct ErrorBody<'a> {
    error: ErrorFields<'a>,
}

#[derive(Serialize, utoipa::ToSchema)]
pub(crate) struct ErrorFields<'a> {
    /// Stable, for programs. Each operation's responses say which it answers; all of them, by status:
    ///
    /// - 400: `invalid_json`, `invalid_path`, `invalid_query`, `invalid_body`, `invalid_step`,
    ///   `websocket_required`;
    /// - 401: `sign_in_required`, `invalid_token`, `instructor_required`;
    /// - 403: `csrf`, `forbidden`, `class_closed`, `origin_refused`, `session_required`;
    /// - 404: `not_found`, `unknown_env`, `job_not_found`, `model_not_found`, `experiment_not_found`,
    ///   `evaluation_not_found`, `session_not_found`, `class_not_found`, `student_not_found`,
    ///   `resume_code_not_found`, `token_not_found`, `lesson_not_found`, `quiz_not_found`, `attempt_not_found`,
    ///   `report_not_found`, `certificate_not_found`, `script_not_found`, `unknown_item`, `upload_unknown_env`;
    /// - 405: `method_not_allowed`;
    /// - 409: `job_active`, `job_not_active`, `job_not_resumable`, `invalid_transition`, `episode_over`,
    ///   `attempt_answered`, `checklist_incomplete`, `certificate_revoked`, `certificate_not_revoked`,
    ///   `class_code_taken`, `limit_tokens`, `limit_reports`;
    /// - 413: `payload_too_large`, `upload_too_large`;
    /// - 422: `invalid_hyperparameter`, `invalid_total_timesteps`, `limit_timesteps`, `job_too_large`,
    ///   `invalid_evaluation`, `invalid_env_option`, `invalid_action`, `invalid_widget`, `invalid_experiment`,
    ///   `unknown_policy`, `env_mismatch`, `invalid_name`, `invalid_label`, `invalid_report`, `invalid_status`,
    ///   `invalid_comment`, `invalid_verdict`, `invalid_script_name`, `script_too_large`, `script_error`,
    ///   `upload_not_zip`, `upload_corrupt`, `upload_not_sb3`, `upload_not_ppo`, `upload_unsupported`,
    ///   `upload_bad_tensor`, `upload_spaces`, `upload_ambiguous_env`;
    /// - 426: `websocket_required`;
    /// - 429: `rate_limited`, `limit_owner_jobs`, `limit_pending_runs` (with `Retry-After`, but the last);
    /// - 500: `internal`;
    /// - 503: `queue_full`, `shutting_down`, `sessions_full`, `read_only`, `disk_error`, `public_url_required`;
    /// - 507: `disk_full`, `upload_quota`, `script_quota`.
    #[schema(example = "job_not_found")]
    code: &'a str,
    /// What was wrong and what is allowed, in Portuguese, for the student.
    #[schema(example = "o job 42 não existe")]
    message: &'a str,
    /// The request field to blame, when there is one (e.g. `n_steps`), so a form can mark it.
    #[serde(skip_serializing_if = "Option::is_none")]
    field: Option<&'a str>,
    /// `script_error` only: `{"code", "message", "location": {"line", "column"}, "snippet", "detail"}`.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Option<Object>)]
    script: Option<&'a ScriptError>,
}

impl ApiError {
    pub fn new(status: StatusCode, code: &'static str, message: impl Into<String>) -> Self {
        Self {
            status,
            code,
            message: message.into(),
            field: None,
            script: None,
            retry_after: None,
        }
    }

    /// Tells the client when to try again (the `Retry-After` header, in whole seconds).
    pub fn with_retry_after(mut self, after: std::time::Duration) -> Self {
        self.retry_after = Some(after);
        self
    }

    /// Names the request field to blame.
    pub fn with_field(mut self, field: impl Into<String>) -> Self {
        self.field = Some(field.into());
        self
    }

    /// The same error with another stable code.
    pub fn with_code(mut self, code: &'static str) -> Self {
        self.code = code;
        self
    }

    /// 404 `not_found`.
    pub fn not_found(message: impl Into<String>) -> Self {
        Self::new(StatusCode::NOT_FOUND, "not_found", message)
    }

    /// 400 with the given code.
    pub fn bad_request(code: &'static str, message: impl Into<String>) -> Self {
        Self::new(StatusCode::BAD_REQUEST, code, message)
    }

    /// 422 with the given code: the request was well formed but a value is not allowed.
    pub fn unprocessable(code: &'static str, message: impl Into<String>) -> Self {
        Self::new(StatusCode::UNPROCESSABLE_ENTITY, code, message)
    }

    /// 500 `internal`: logs `error` and answers without its details.
    pub fn internal(error: impl std::fmt::Display) -> Self {
        tracing::error!(%error, "internal error answering a request");
        Self::new(
            StatusCode::INTERNAL_SERVER_ERROR,
            "internal",
            "erro interno do servidor; o detalhe está no log do servidor",
        )
    }
}

impl std::fmt::Display for ApiError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{} {}: {}", self.status.as_u16(), self.code, self.message)
    }
}

impl std::error::Error for ApiError {}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let body = ErrorBody {
            error: ErrorFields {
                code: self.code,
                message: &self.message,
                field: self.field.as_deref(),
                script: self.script.as_deref(),
            },
        };
        let mut response = (self.status, axum::Json(body)).into_response();
        if let Some(after) = self.retry_after {
            response
                .headers_mut()
                .insert(axum::http::header::RETRY_AFTER, after.as_secs().max(1).into());
        }
        response
    }
}

/// An invalid hyperparameter: 422 `invalid_hyperparameter`, naming the field and its range.
impl From<ConfigError> for ApiError {
    fn from(e: ConfigError) -> Self {
        let field = e.parameter.clone();
        Self::unprocessable("invalid_hyperparameter", e.to_string()).with_field(field)
    }
}

/// An unknown env id is 404 `unknown_env` (the message lists the ids that exist); a bad env
/// option 422 `invalid_env_option`; an action outside the action space 422 `invalid_action`.
impl From<EnvError> for ApiError {
    fn from(e: EnvError) -> Self {
        match e {
            EnvError::UnknownEnv(..) => {
                Self::new(StatusCode::NOT_FOUND, "unknown_env", e.to_string()).with_field("env")
            }
            EnvError::InvalidOption { .. } => Self::unprocessable("invalid_env_option", e.to_string()),
            EnvError::InvalidAction { .. } => Self::unprocessable("invalid_action", e.to_string()),
            // A server-side misuse of the env, not the client's doing.
            EnvError::NotReset(_) => Self::internal(e),
            EnvError::Script(script) => Self::from(script),
        }
    }
}

/// A student's script failed: 422 `script_error`, with where (`error.script`).
impl From<ScriptError> for ApiError {
    fn from(script: ScriptError) -> Self {
        let mut e = Self::unprocessable("script_error", script.text());
        e.script = Some(Box::new(script));
        e
    }
}

/// A body that is not the JSON expected: 400 `invalid_json`, saying what was wrong and where.
/// (A body over the size limit keeps its 413, as `payload_too_large`.)
impl From<JsonRejection> for ApiError {
    fn from(rejection: JsonRejection) -> Self {
        let detail = || inner_detail(&rejection);
        let message = match &rejection {
            JsonRejection::JsonSyntaxError(_) => {
                format!("o corpo da requisição não é JSON válido: {}", detail())
            }
            JsonRejection::JsonDataError(_) => {
                format!("o corpo JSON não tem a forma esperada: {}", detail())
            }
            JsonRejection::MissingJsonContentType(_) => {
                "o corpo precisa ser JSON, enviado com o cabeçalho Content-Type: application/json".to_string()
            }
            _ if rejection.status() == StatusCode::PAYLOAD_TOO_LARGE => {
                return Self::new(
                    StatusCode::PAYLOAD_TOO_LARGE,
                    "payload_too_large",
                    "o corpo da requisição é grande demais",
                );
            }
            _ => format!("não foi possível ler o corpo da requisição: {}", rejection.body_text()),
        };
        Self::bad_request("invalid_json", message)
    }
}

/// A path segment of the wrong type (e.g. `/api/jobs/abc`): 400 `invalid_path`.
impl From<PathRejection> for ApiError {
    fn from(rejection: PathRejection) -> Self {
        match &rejection {
            PathRejection::FailedToDeserializePathParams(_) => Self::bad_request(
                "invalid_path",
                format!(
                    "parâmetro inválido no caminho: {}",
                    translate_serde(&inner_detail(&rejection))
                ),
            ),
            _ => Self::internal(rejection.body_text()),
        }
    }
}

/// A query string that does not fit (e.g. `?since=ontem`): 400 `invalid_query`.
impl From<QueryRejection> for ApiError {
    fn from(rejection: QueryRejection) -> Self {
        Self::bad_request(
            "invalid_query",
            format!("parâmetro inválido na query string: {}", inner_detail(&rejection)),
        )
    }
}

/// The fallback under `/api`: 404 `not_found` naming the path.
pub async fn api_not_found(OriginalUri(uri): OriginalUri) -> ApiError {
    ApiError::not_found(format!("rota da API inexistente: {}", uri.path()))
}

/// The answer under `/api` when the path exists but not for this method: 405.
pub async fn api_method_not_allowed(OriginalUri(uri): OriginalUri) -> ApiError {
    ApiError::new(
        StatusCode::METHOD_NOT_ALLOWED,
        "method_not_allowed",
        format!("método não permitido em {}", uri.path()),
    )
}

/// The innermost useful message of a rejection: the serde error with the path to the field,
/// translated where its wording is known.
fn inner_detail(rejection: &(dyn std::error::Error + 'static)) -> String {
    // axum's rejections wrap the serde error once or twice; the last source is the most precise
    // one that still carries the field path (`serde_path_to_error` formats as `path: message`).
    let mut current = rejection;
    let mut detail = None;
    while let Some(source) = current.source() {
        detail = Some(source.to_string());
        current = source;
    }
    translate_serde(&detail.unwrap_or_else(|| rejection.to_string()))
}

/// Puts serde's usual English phrases into Portuguese, whole words only and never inside
/// backticks (where serde quotes field names and values); what it does not know it leaves as is.
fn translate_serde(message: &str) -> String {
    const PHRASES: &[(&str, &str)] = &[
        ("missing field", "falta o campo"),
        ("unknown field", "campo desconhecido"),
        ("unknown variant", "valor desconhecido"),
        ("invalid type:", "tipo inválido:"),
        ("invalid value:", "valor inválido:"),
        ("invalid length", "tamanho inválido"),
        ("duplicate field", "campo repetido"),
        ("expected one of", "os aceitos são"),
        ("there are no fields", "não há campos aceitos"),
        ("EOF while parsing", "o JSON terminou antes do fim de"),
        ("trailing characters", "caracteres depois do fim do JSON"),
        ("trailing comma", "vírgula sobrando"),
        ("key must be a string", "a chave precisa ser um texto entre aspas"),
        ("expected", "esperado"),
        ("floating point", "número real"),
        ("integer", "inteiro"),
        ("a string", "um texto"),
        ("string", "texto"),
        ("a boolean", "um booleano"),
        ("boolean", "booleano"),
        ("a sequence", "uma lista"),
        ("sequence", "lista"),
        ("a map", "um objeto"),
        ("map", "objeto"),
        ("an object", "um objeto"),
        ("a list", "uma lista"),
        ("a value", "um valor"),
        ("value", "valor"),
        ("or", "ou"),
        ("u8", "um inteiro não negativo"),
        ("u16", "um inteiro não negativo"),
        ("u32", "um inteiro não negativo"),
        ("u64", "um inteiro não negativo"),
        ("usize", "um inteiro não negativo"),
        ("i32", "um inteiro"),
        ("i64", "um inteiro"),
        ("f32", "um número"),
        ("f64", "um número"),
        ("at line", "na linha"),
        ("column", "coluna"),
    ];
    let mut out = String::with_capacity(message.len());
    for (i, segment) in message.split('`').enumerate() {
        if i > 0 {
            out.push('`');
        }
        if i % 2 == 1 {
            out.push_str(segment); // inside backticks
            continue;
        }
        let mut seg = segment.to_string();
        for (en, pt) in PHRASES {
            seg = replace_words(&seg, en, pt);
        }
        out.push_str(&seg.replace(" coluna ", ", coluna "));
    }
    out
}

/// Replaces `from` in `text` where it stands as whole words.
fn replace_words(text: &str, from: &str, to: &str) -> String {
    let is_word = |c: char| c.is_alphanumeric() || c == '_';
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(pos) = rest.find(from) {
        let before = rest[..pos].chars().next_back();
        let after = rest[pos + from.len()..].chars().next();
        out.push_str(&rest[..pos]);
        if before.is_some_and(is_word) || after.is_some_and(is_word) {
            out.push_str(from);
        } else {
            out.push_str(to);
        }
        rest = &rest[pos + from.len()..];
    }
    out.push_str(rest);
    out
}

/// The store: a missing job is 404, a refused status change or an action on an active job 409;
/// anything else is the server's fault.
impl From<crate::store::StoreError> for ApiError {
    fn from(e: crate::store::StoreError) -> Self {
        use crate::store::StoreError as S;
        match &e {
            S::JobNotFound(..) => Self::new(StatusCode::NOT_FOUND, "job_not_found", e.to_string()),
            S::ExperimentNotFound(..) => Self::new(StatusCode::NOT_FOUND, "experiment_not_found", e.to_string()),
            S::EvaluationNotFound(..) => Self::new(StatusCode::NOT_FOUND, "evaluation_not_found", e.to_string()),
            S::ClassNotFound(..) => Self::new(StatusCode::NOT_FOUND, "class_not_found", e.to_string()),
            S::StudentNotFound(..) => Self::new(StatusCode::NOT_FOUND, "student_not_found", e.to_string()),
            S::AttemptNotFound(..) => Self::new(StatusCode::NOT_FOUND, "attempt_not_found", e.to_string()),
            S::ReportNotFound(..) => Self::new(StatusCode::NOT_FOUND, "report_not_found", e.to_string()),
            S::CertificateNotFound(..) => Self::new(StatusCode::NOT_FOUND, "certificate_not_found", e.to_string()),
            S::CodeTaken(..) => Self::new(StatusCode::CONFLICT, "class_code_taken", e.to_string()),
            S::InvalidTransition { .. } => Self::new(StatusCode::CONFLICT, "invalid_transition", e.to_string()),
            S::JobActive { .. } => Self::new(StatusCode::CONFLICT, "job_active", e.to_string()),
            _ => match e.disk_fault() {
                Some(fault) => Self::from(fault),
                None => Self::internal(e),
            },
        }
    }
}

/// A full disk is 507 `disk_full`; a read-only one (or a read-only start) 503 `read_only`; another
/// I/O error 503 `disk_error`. What was already stored is still served.
impl From<crate::store::DiskFault> for ApiError {
    fn from(fault: crate::store::DiskFault) -> Self {
        use crate::store::DiskFault as D;
        let (status, what) = match fault {
            D::Full => (
                StatusCode::INSUFFICIENT_STORAGE,
                "não há espaço para gravar nada novo; o que já foi treinado continua disponível. Avise o instrutor",
            ),
            D::ReadOnly => (
                StatusCode::SERVICE_UNAVAILABLE,
                "o servidor está só para leitura: as lições e os treinos terminados continuam disponíveis, mas nada \
                 novo pode ser gravado. Avise o instrutor",
            ),
            D::Io => (
                StatusCode::SERVICE_UNAVAILABLE,
                "a gravação falhou; tente de novo daqui a pouco e, se continuar, avise o instrutor",
            ),
        };
        Self::new(status, fault.code(), format!("{fault}: {what}")).with_retry_after(std::time::Duration::from_secs(60))
    }
}

/// The pool's limits and states, each with its stable code.
impl From<crate::jobs::PoolError> for ApiError {
    fn from(e: crate::jobs::PoolError) -> Self {
        use crate::jobs::PoolError as P;
        let status = match e {
            P::TooManyTimesteps { .. } => StatusCode::UNPROCESSABLE_ENTITY,
            P::OwnerLimit { .. } => StatusCode::TOO_MANY_REQUESTS,
            P::QueueFull { .. } | P::ShuttingDown => StatusCode::SERVICE_UNAVAILABLE,
            P::NotActive(_) | P::AlreadyActive(_) => StatusCode::CONFLICT,
        };
        let err = Self::new(status, e.code(), e.to_string());
        match e {
            P::TooManyTimesteps { .. } => err.with_field("total_timesteps"),
            // Room comes back as jobs end; a class's CartPole job takes seconds.
            P::OwnerLimit { .. } => err.with_retry_after(std::time::Duration::from_secs(10)),
            P::QueueFull { room_in_seconds, .. } => {
                err.with_retry_after(std::time::Duration::from_secs(room_in_seconds.unwrap_or(10).max(1)))
            }
            _ => err,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn config_error_is_422_naming_the_field() {
        let e: ApiError = ConfigError {
            parameter: "n_steps".into(),
            value: "0".into(),
            allowed: "precisa ser um inteiro maior ou igual a 1".into(),
        }
        .into();
        assert_eq!(e.status, StatusCode::UNPROCESSABLE_ENTITY);
        assert_eq!(e.code, "invalid_hyperparameter");
        assert_eq!(e.field.as_deref(), Some("n_steps"));
        assert!(e.message.contains("n_steps") && e.message.contains("maior ou igual a 1"));
    }

    #[test]
    fn env_errors_map_by_kind() {
        let e: ApiError = crate::rl::env::make("Nope-v0", &Default::default())
            .err()
            .unwrap()
            .into();
        assert_eq!((e.status, e.code), (StatusCode::NOT_FOUND, "unknown_env"));
        assert!(e.message.contains("CartPole-v1"));
        let e: ApiError = EnvError::InvalidOption {
            env: "ReachGoal-v0".into(),
            message: "x".into(),
        }
        .into();
        assert_eq!(
            (e.status, e.code),
            (StatusCode::UNPROCESSABLE_ENTITY, "invalid_env_option")
        );
    }

    #[test]
    fn serde_phrases_are_translated() {
        assert_eq!(
            translate_serde("env: invalid type: integer `5`, expected a string at line 1 column 9"),
            "env: tipo inválido: inteiro `5`, esperado um texto na linha 1, coluna 9"
        );
        assert_eq!(translate_serde("missing field `env`"), "falta o campo `env`");
        assert_eq!(
            translate_serde("unknown field `map_string`, expected one of `env`, `seed`"),
            "campo desconhecido `map_string`, os aceitos são `env`, `seed`"
        );
    }
}
