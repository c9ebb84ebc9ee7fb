//! The Level 2 certificate, "Criador em Robótica Humanoide": issued to a student whose 11 items
//! all pass, verifiable by anyone at its public URL, and published as an Open Badges 2.0 hosted
//! assertion (with its BadgeClass and issuer Profile) so it can be added to LinkedIn's "licenses
//! and certifications" with its ID and URL. The instructor can revoke one; the assertion then
//! says so (`revoked`), as Open Badges 2.0 asks of a hosted assertion.

use axum::extract::State;
use axum::http::{header, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use axum::Router;
use serde_json::{json, Value};

use crate::course::grading;
use crate::store::Certificate;
use crate::web::auth::{random_code, Student};
use crate::web::error::{ApiError, ErrorBody};
use crate::web::extract::Path;
use crate::web::rate_limit::Action;
use crate::web::state::AppState;

pub fn routes() -> Router<AppState> {
    Router::new()
        .route("/certificate", post(issue).get(mine))
        .route("/certificates/{id}", get(public))
        .route("/badges/assertions/{id}", get(assertion))
        .route("/badges/badge", get(badge_class))
        .route("/badges/issuer", get(issuer))
}

/// The certificate's name, as the module names it.
pub const CERTIFICATE_NAME: &str = "Criador em Robótica Humanoide";
/// The issuer, as the module names it.
pub const ISSUER_NAME: &str = "Comunidade FTH — Reforço";

/// The URL links to this server start with ([`AppState::public_url`]), or 503
/// `public_url_required` when the server cannot tell it.
pub fn base_url(state: &AppState) -> Result<&str, ApiError> {
    state.public_url.as_deref().ok_or_else(|| {
        ApiError::new(
            StatusCode::SERVICE_UNAVAILABLE,
            "public_url_required",
            "o servidor escuta em todas as interfaces sem --public-url, e um certificado precisa de um endereço fixo \
             para ser verificado; avise o instrutor para iniciar o servidor com --public-url <o endereço que os alunos \
             abrem>",
        )
    })
}

/// Where anyone checks certificate `id`.
pub fn verification_url(base: &str, id: &str) -> String {
    format!("{base}/certificados/{id}")
}

/// Issue the certificate
///
/// When every item of the checklist passes, issues the student's certificate (once; asking again answers the
/// same one). A revoked certificate stays revoked: a new one is issued only after the instructor allows it
/// (`POST /api/instructor/certificates/{id}/allow-reissue`). Its `id` and the verification URL `/certificados/{id}` are what LinkedIn asks for.
#[utoipa::path(
    post,
    path = "/api/certificate",
    tag = "certificates",
    operation_id = "issue_certificate",
    security(("session" = []), ("bearer" = [])),
    responses(
        (status = 201, description = "Issued.", body = Certificate),
        (status = 200, description = "Already issued: the same certificate.", body = Certificate),
        (status = 401, description = "`sign_in_required`.", body = ErrorBody),
        (status = 403, description = "`csrf`.", body = ErrorBody),
        (status = 409, description = "`checklist_incomplete`: the message lists the items still missing; \
            `certificate_revoked`: the student's certificate was revoked and the instructor has not allowed a new one.",
            body = ErrorBody),
        (status = 429, description = "`rate_limited`: more grade requests in a short time than the server \
            takes from one student (`Retry-After` says when to try again).", body = ErrorBody),
        (status = 503, description = "`public_url_required`: the server listens on every interface without \
            `--public-url`, so no link to it can be written.", body = ErrorBody),
    )
)]
async fn issue(State(state): State<AppState>, student: Student) -> Result<Response, ApiError> {
    state.rate_limits.check(Action::Grade, &student.owner)?;
    // A certificate that nobody can verify is not issued.
    base_url(&state)?;
    let owner = student.owner.clone();
    match state.jobs.with_store(move |s| s.latest_certificate(&owner)).await? {
        Some(c) if c.revoked_ms.is_none() => return Ok(axum::Json(c).into_response()),
        Some(c) if c.reissue_allowed_ms.is_none() => {
            return Err(ApiError::new(
                StatusCode::CONFLICT,
                "certificate_revoked",
                format!(
                    "o seu certificado {} foi revogado pelo instrutor; um novo só pode ser emitido quando ele permitir",
                    c.id
                ),
            ))
        }
        _ => {}
    }
    let grades = state.grader.grades(&student.owner).await?;
    if !grading::all_done(&grades) {
        let missing: Vec<&str> = grades
            .iter()
            .filter(|g| g.status != grading::Status::Concluido)
            .map(|g| g.title)
            .collect();
        return Err(ApiError::new(
            StatusCode::CONFLICT,
            "checklist_incomplete",
            format!(
                "o certificado pede os 11 itens concluídos; faltam: {}",
                missing.join("; ")
            ),
        ));
    }
    let (owner, name, class_id) = (student.owner, student.student.display_name, student.student.class_id);
    let c = state
        .jobs
        .with_store(move |s| {
            let class = s.get_class(class_id)?;
            s.insert_certificate(&random_code(4), &owner, &name, &class.name)
        })
        .await?;
    Ok((StatusCode::CREATED, axum::Json(c)).into_response())
}

/// The student's certificate
#[utoipa::path(
    get,
    path = "/api/certificate",
    tag = "certificates",
    operation_id = "get_my_certificate",
    security(("session" = []), ("bearer" = [])),
    responses(
        (status = 200, description = "The certificate.", body = Certificate),
        (status = 401, description = "`sign_in_required`.", body = ErrorBody),
        (status = 404, description = "`certificate_not_found`: not issued yet.", body = ErrorBody),
    )
)]
async fn mine(State(state): State<AppState>, student: Student) -> Result<Response, ApiError> {
    let owner = student.owner;
    match state.jobs.with_store(move |s| s.valid_certificate(&owner)).await? {
        Some(c) => Ok(axum::Json(c).into_response()),
        None => Err(
            ApiError::not_found("o certificado ainda não foi emitido: conclua os 11 itens do checklist")
                .with_code("certificate_not_found"),
        ),
    }
}

/// What anyone may read of certificate `id` (revoked ones too, saying so).
pub async fn find(state: &AppState, id: &str) -> Result<Certificate, ApiError> {
    let id = id.to_ascii_uppercase();
    state.jobs.with_store(move |s| s.get_certificate(&id)).await
}

/// A certificate as anyone with its ID sees it: what it says, never the server's id of the student.
#[derive(Debug, serde::Serialize, utoipa::ToSchema)]
pub struct PublicCertificate {
    /// The public verification ID.
    pub id: String,
    pub display_name: String,
    pub class_name: String,
    pub issued_ms: i64,
    pub revoked_ms: Option<i64>,
    pub revoked_reason: Option<String>,
}

impl From<Certificate> for PublicCertificate {
    fn from(c: Certificate) -> Self {
        PublicCertificate {
            id: c.id,
            display_name: c.display_name,
            class_name: c.class_name,
            issued_ms: c.issued_ms,
            revoked_ms: c.revoked_ms,
            revoked_reason: c.revoked_reason,
        }
    }
}

/// Verify a certificate
///
/// Public: anyone with the ID can check it. It names the student as the certificate does, by the name they
/// chose, and holds no internal id.
#[utoipa::path(
    get,
    path = "/api/certificates/{id}",
    tag = "certificates",
    operation_id = "verify_certificate",
    params(("id" = String, Path, description = "The certificate's ID.")),
    responses(
        (status = 200, description = "The certificate; `revoked_ms` is set when revoked.", body = PublicCertificate),
        (status = 404, description = "`certificate_not_found`.", body = ErrorBody),
    )
)]
async fn public(State(state): State<AppState>, Path(id): Path<String>) -> Result<Response, ApiError> {
    Ok(axum::Json(PublicCertificate::from(find(&state, &id).await?)).into_response())
}

fn ob_json(value: Value) -> Response {
    (
        [(header::CONTENT_TYPE, "application/ld+json; charset=utf-8")],
        value.to_string(),
    )
        .into_response()
}

/// The Open Badges 2.0 hosted assertion of `c`.
pub fn assertion_json(base: &str, c: &Certificate) -> Value {
    let issued = iso8601(c.issued_ms);
    let mut a = json!({
        "@context": "https://w3id.org/openbadges/v2",
        "type": "Assertion",
        "id": format!("{base}/api/badges/assertions/{}", c.id),
        "recipient": {
            "type": "url",
            "hashed": false,
            "identity": verification_url(base, &c.id),
        },
        "badge": format!("{base}/api/badges/badge"),
        "verification": { "type": "hosted" },
        "issuedOn": issued,
        "evidence": [{
            "id": verification_url(base, &c.id),
            "narrative": format!(
                "{} concluiu os 11 itens do checklist do módulo 2.3 (Introdução a Aprendizado por Reforço) na turma \
                 {}, avaliados pelo servidor do Reforço a partir do que fez.",
                c.display_name, c.class_name
            ),
        }],
        "extensions:recipientProfile": {
            "@context": "https://openbadgespec.org/extensions/recipientProfile/context.json",
            "type": ["Extension", "extensions:RecipientProfile"],
            "name": c.display_name,
        },
    });
    if let Some(reason) = c.revoked_ms.map(|_| c.revoked_reason.clone().unwrap_or_default()) {
        a["revoked"] = json!(true);
        a["revocationReason"] = json!(reason);
    }
    a
}

/// The Open Badges 2.0 BadgeClass.
pub fn badge_class_json(base: &str) -> Value {
    json!({
        "@context": "https://w3id.org/openbadges/v2",
        "type": "BadgeClass",
        "id": format!("{base}/api/badges/badge"),
        "name": format!("Certificado Nível 2: {CERTIFICATE_NAME}"),
        "description": "Concluiu o módulo 2.3, Introdução a Aprendizado por Reforço: conceitos de RL, o \
            Stable-Baselines3, o CartPole, um ambiente Gym próprio, o robô que alcança o objetivo, avaliação, curvas e \
            trajetórias, ROS 2, ajuste de hiperparâmetros e o mini-projeto de desvio de obstáculos.",
        "image": format!("{base}/static/badge.svg"),
        "criteria": {
            "id": format!("{base}/lessons/09-checklist-de-conclusao"),
            "narrative": "Os 11 itens do checklist de conclusão do módulo, cada um avaliado pelo servidor a partir do que o \
                aluno fez (modelos avaliados em episódios que o aluno nunca viu, quizzes corrigidos no servidor) e o \
                relatório do mini-projeto aprovado pelo instrutor.",
        },
        "issuer": format!("{base}/api/badges/issuer"),
        "tags": ["aprendizado por reforço", "robótica humanoide", "PPO"],
    })
}

/// The Open Badges 2.0 issuer Profile.
pub fn issuer_json(base: &str) -> Value {
    json!({
        "@context": "https://w3id.org/openbadges/v2",
        "type": "Issuer",
        "id": format!("{base}/api/badges/issuer"),
        "name": ISSUER_NAME,
        "url": base,
    })
}

/// Open Badges 2.0 assertion
///
/// The hosted assertion of a certificate (`application/ld+json`), public.
#[utoipa::path(
    get,
    path = "/api/badges/assertions/{id}",
    tag = "certificates",
    operation_id = "badge_assertion",
    params(("id" = String, Path, description = "The certificate's ID.")),
    responses(
        (status = 200, description = "The assertion; a revoked one has `revoked: true` and its reason.",
            content_type = "application/ld+json", body = Object),
        (status = 404, description = "`certificate_not_found`.", body = ErrorBody),
        (status = 503, description = "`public_url_required`: the server listens on every interface without \
            `--public-url`, so no link to it can be written.", body = ErrorBody),
    )
)]
async fn assertion(State(state): State<AppState>, Path(id): Path<String>) -> Result<Response, ApiError> {
    let c = find(&state, &id).await?;
    Ok(ob_json(assertion_json(base_url(&state)?, &c)))
}

/// Open Badges 2.0 BadgeClass
#[utoipa::path(
    get,
    path = "/api/badges/badge",
    tag = "certificates",
    operation_id = "badge_class",
    responses(
        (status = 200, description = "The BadgeClass.", content_type = "application/ld+json", body = Object),
        (status = 503, description = "`public_url_required`: the server listens on every interface without \
            `--public-url`, so no link to it can be written.", body = ErrorBody),
    )
)]
async fn badge_class(State(state): State<AppState>) -> Result<Response, ApiError> {
    Ok(ob_json(badge_class_json(base_url(&state)?)))
}

/// Open Badges 2.0 issuer
#[utoipa::path(
    get,
    path = "/api/badges/issuer",
    tag = "certificates",
    operation_id = "badge_issuer",
    responses(
        (status = 200, description = "The issuer Profile.", content_type = "application/ld+json", body = Object),
        (status = 503, description = "`public_url_required`: the server listens on every interface without \
            `--public-url`, so no link to it can be written.", body = ErrorBody),
    )
)]
async fn issuer(State(state): State<AppState>) -> Result<Response, ApiError> {
    Ok(ob_json(issuer_json(base_url(&state)?)))
}

/// Unix milliseconds as ISO 8601 UTC (`2026-12-17T19:07:08Z`).
pub fn iso8601(ms: i64) -> String {
    let secs = ms.div_euclid(1000);
    let days = secs.div_euclid(86_400);
    let rem = secs.rem_euclid(86_400);
    let (y, m, d) = civil_from_days(days);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

/// Unix milliseconds as a Brazilian date (`17/12/2026`).
pub fn date_br(ms: i64) -> String {
    let (y, m, d) = civil_from_days(ms.div_euclid(1000).div_euclid(86_400));
    format!("{d:02}/{m:02}/{y:04}")
}

/// Days since 1970-01-01 → (year, month, day), proleptic Gregorian (Howard Hinnant's algorithm).
fn civil_from_days(z: i64) -> (i64, u32, u32) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    (yoe + era * 400 + i64::from(m <= 2), m, d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dates_are_utc_and_brazilian() {
        assert_eq!(iso8601(0), "1970-01-01T00:00:00Z");
        assert_eq!(iso8601(1_797_361_628_000), "2026-12-15T19:07:08Z");
        assert_eq!(date_br(1_797_361_628_000), "15/12/2026");
        assert_eq!(iso8601(951_782_400_000), "2000-02-29T00:00:00Z");
    }
}
