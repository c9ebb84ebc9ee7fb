//! The HTML pages — course index, lessons, jobs, one job — rendered with askama from `templates/`,
//! and the browser's files from `static/`, embedded in the binary. The pages are shells: the live
//! parts (charts, canvas, forms) are ES modules that talk to the JSON API.

use askama::Template;
use axum::extract::State;
use axum::http::{header, HeaderMap, HeaderValue, StatusCode};
use axum::response::{Html, IntoResponse, Response};
use axum::routing::get;
use axum::Router;
use rust_embed::RustEmbed;

use crate::course::{checklist, Lesson};
use crate::store::{self, Job, StoreError};
use crate::web::auth::{MaybeStudent, Reader};
use crate::web::extract::Path;
use crate::web::routes::certificates::{self, base_url, verification_url};
use crate::web::state::AppState;

pub fn routes() -> Router<AppState> {
    Router::new()
        .route("/", get(index))
        .route("/lessons/{slug}", get(lesson))
        .route("/jobs", get(jobs))
        .route("/jobs/{id}", get(job))
        .route("/entrar", get(join))
        .route("/progresso", get(progress))
        .route("/instrutor", get(instructor))
        .route("/certificado", get(my_certificate))
        .route("/certificados/{id}", get(public_certificate))
        .route("/static/{*path}", get(static_file))
}

/// Which header link is the current section.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Nav {
    Course,
    Jobs,
    Progress,
    None,
}

/// Consecutive lessons that share a part label.
struct Part<'a> {
    label: Option<&'a str>,
    lessons: Vec<&'a Lesson>,
}

#[derive(Template)]
#[template(path = "index.html")]
struct IndexPage<'a> {
    nav: Nav,
    parts: Vec<Part<'a>>,
}

#[derive(Template)]
#[template(path = "lesson.html")]
struct LessonPage<'a> {
    nav: Nav,
    lesson: &'a Lesson,
    /// The checklist items done in this lesson.
    items: Vec<&'static checklist::Item>,
    prev: Option<&'a Lesson>,
    next: Option<&'a Lesson>,
}

#[derive(Template)]
#[template(path = "jobs.html")]
struct JobsPage {
    nav: Nav,
}

#[derive(Template)]
#[template(path = "job.html")]
struct JobPage {
    nav: Nav,
    job: Job,
}

#[derive(Template)]
#[template(path = "entrar.html")]
struct JoinPage {
    nav: Nav,
    /// The default class's code, when it is open.
    default_code: Option<String>,
}

#[derive(Template)]
#[template(path = "progresso.html")]
struct ProgressPage {
    nav: Nav,
}

#[derive(Template)]
#[template(path = "instrutor.html")]
struct InstructorPage {
    nav: Nav,
}

#[derive(Template)]
#[template(path = "certificado.html")]
struct CertificatePage {
    nav: Nav,
    c: store::Certificate,
    issued: String,
    verify_url: String,
    assertion_url: String,
    certificate_name: &'static str,
    issuer_name: &'static str,
    /// The student's own view (with how to share it), not the public verification.
    owner_view: bool,
}

#[derive(Template)]
#[template(path = "certificado_ausente.html")]
struct NoCertificatePage {
    nav: Nav,
    message: String,
}

#[derive(Template)]
#[template(path = "not_found.html")]
struct NotFoundPage {
    nav: Nav,
    message: String,
}

/// The 500 page, without a template: it is what is left when a template fails.
const INTERNAL_ERROR_PAGE: &str = r#"<!doctype html>
<html lang="pt-BR"><head><meta charset="utf-8"><meta name="viewport" content="width=device-width, initial-scale=1">
<title>Erro interno · Reforço</title><link rel="stylesheet" href="/static/app.css"></head>
<body><main id="conteudo" class="page"><h1>Algo deu errado no servidor</h1>
<p>A página não pôde ser montada. O detalhe está no log do servidor; tente de novo ou volte ao <a href="/">curso</a>.</p>
</main></body></html>"#;

/// The page as a response with `status`; a template error becomes the 500 page.
fn render(status: StatusCode, page: &impl Template) -> Response {
    match page.render() {
        Ok(html) => (status, Html(html)).into_response(),
        Err(error) => internal_error(error),
    }
}

fn internal_error(error: impl std::fmt::Display) -> Response {
    tracing::error!(%error, "cannot render a page");
    (StatusCode::INTERNAL_SERVER_ERROR, Html(INTERNAL_ERROR_PAGE)).into_response()
}

fn not_found_page(message: impl Into<String>) -> Response {
    render(
        StatusCode::NOT_FOUND,
        &NotFoundPage {
            nav: Nav::None,
            message: message.into(),
        },
    )
}

/// The fallback of every path that is neither a page, a static file nor the API.
pub async fn not_found() -> Response {
    not_found_page("Este endereço não existe no Reforço.")
}

async fn index(State(state): State<AppState>) -> Response {
    let mut parts: Vec<Part<'_>> = Vec::new();
    for lesson in state.course.lessons() {
        let label = lesson.part.as_deref();
        match parts.last_mut() {
            Some(part) if part.label == label => part.lessons.push(lesson),
            _ => parts.push(Part {
                label,
                lessons: vec![lesson],
            }),
        }
    }
    render(
        StatusCode::OK,
        &IndexPage {
            nav: Nav::Course,
            parts,
        },
    )
}

async fn lesson(State(state): State<AppState>, Path(slug): Path<String>) -> Response {
    match state.course.get(&slug) {
        Some((prev, lesson, next)) => render(
            StatusCode::OK,
            &LessonPage {
                nav: Nav::Course,
                items: checklist::ITEMS.iter().filter(|i| i.lesson == lesson.slug).collect(),
                lesson,
                prev,
                next,
            },
        ),
        None => not_found_page(format!(
            "Não há uma lição chamada “{slug}”. As lições estão no índice do curso."
        )),
    }
}

async fn jobs() -> Response {
    render(StatusCode::OK, &JobsPage { nav: Nav::Jobs })
}

async fn join(State(state): State<AppState>) -> Response {
    match state.jobs.with_store(|s| s.default_class()).await {
        Ok(class) => render(
            StatusCode::OK,
            &JoinPage {
                nav: Nav::None,
                default_code: class.open.then_some(class.code),
            },
        ),
        Err(e) => internal_error(e),
    }
}

async fn progress() -> Response {
    render(StatusCode::OK, &ProgressPage { nav: Nav::Progress })
}

async fn instructor() -> Response {
    render(StatusCode::OK, &InstructorPage { nav: Nav::None })
}

fn certificate_page(state: &AppState, c: store::Certificate, owner_view: bool) -> Response {
    // Without a known public URL the page's links stay relative to wherever it was opened.
    let base = base_url(state).unwrap_or_default();
    render(
        StatusCode::OK,
        &CertificatePage {
            nav: Nav::Progress,
            issued: certificates::date_br(c.issued_ms),
            verify_url: verification_url(base, &c.id),
            assertion_url: format!("{base}/api/badges/assertions/{}", c.id),
            certificate_name: certificates::CERTIFICATE_NAME,
            issuer_name: certificates::ISSUER_NAME,
            owner_view,
            c,
        },
    )
}

/// The signed-in student's certificate, printable.
async fn my_certificate(State(state): State<AppState>, student: MaybeStudent) -> Response {
    let Some(student) = student.0 else {
        return render(
            StatusCode::UNAUTHORIZED,
            &NoCertificatePage {
                nav: Nav::Progress,
                message: "Entre na sua turma (em /entrar) para ver o seu certificado.".into(),
            },
        );
    };
    let owner = student.owner;
    match state.jobs.with_store(move |s| s.valid_certificate(&owner)).await {
        Ok(Some(c)) => certificate_page(&state, c, true),
        Ok(None) => render(
            StatusCode::NOT_FOUND,
            &NoCertificatePage {
                nav: Nav::Progress,
                message: "O certificado ainda não foi emitido: ele fica disponível quando os 11 itens do checklist \
                          estiverem concluídos."
                    .into(),
            },
        ),
        Err(e) => internal_error(e),
    }
}

/// The public verification page of a certificate: anyone with the link may open it.
async fn public_certificate(State(state): State<AppState>, Path(id): Path<String>) -> Response {
    match certificates::find(&state, &id).await {
        Ok(c) => certificate_page(&state, c, false),
        Err(e) if e.status == StatusCode::NOT_FOUND => not_found_page(format!(
            "Não há certificado com o ID “{id}” neste servidor. Confira o ID com quem o compartilhou."
        )),
        Err(e) => internal_error(e),
    }
}

async fn job(
    State(state): State<AppState>,
    reader: Result<Reader, crate::web::ApiError>,
    Path(id): Path<String>,
) -> Response {
    let reader = reader.ok();
    let missing = || {
        not_found_page(format!(
            "Não há um treino “{id}”. Os treinos estão na lista de treinos."
        ))
    };
    let Ok(job_id) = id.parse::<i64>() else {
        return missing();
    };
    let found = state
        .jobs
        .with_store(move |s| match s.get_job(job_id) {
            Ok(job) => Ok(Some(job)),
            Err(StoreError::JobNotFound(_)) => Ok(None),
            Err(e) => Err(e),
        })
        .await;
    match found {
        // Another student's job is as missing as one that never was.
        Ok(Some(job)) if reader.as_ref().is_some_and(|r| r.may_read(&job.owner)) => {
            render(StatusCode::OK, &JobPage { nav: Nav::Jobs, job })
        }
        Ok(Some(_)) if reader.is_none() => render(
            StatusCode::UNAUTHORIZED,
            &NotFoundPage {
                nav: Nav::Jobs,
                message: "Entre na sua turma (em /entrar) para ver os seus treinos.".into(),
            },
        ),
        Ok(Some(_)) => missing(),
        Ok(None) => missing(),
        Err(e) => internal_error(e),
    }
}

#[derive(RustEmbed)]
#[folder = "static/"]
struct StaticFiles;

/// A file of `static/`, with its type. The URLs carry no version, so browsers revalidate every
/// time (`no-cache`) and get a 304 while the file's hash (the ETag) is unchanged.
async fn static_file(Path(path): Path<String>, headers: HeaderMap) -> Response {
    let Some(file) = StaticFiles::get(&path) else {
        return not_found_page(format!("O arquivo “{path}” não existe."));
    };
    let etag = format!(
        "\"{}\"",
        file.metadata.sha256_hash()[..16]
            .iter()
            .map(|b| format!("{b:02x}"))
            .collect::<String>()
    );
    let cache = [
        (header::CACHE_CONTROL, "no-cache".to_string()),
        (header::ETAG, etag.clone()),
    ];
    let matches = headers
        .get(header::IF_NONE_MATCH)
        .and_then(|v| v.to_str().ok())
        .is_some_and(|v| v.split(',').any(|tag| tag.trim() == etag));
    if matches {
        return (StatusCode::NOT_MODIFIED, cache).into_response();
    }
    let mime = file.metadata.mimetype();
    let content_type = if mime.starts_with("text/") || mime == "image/svg+xml" {
        format!("{mime}; charset=utf-8")
    } else {
        mime.to_string()
    };
    let content_type =
        HeaderValue::from_str(&content_type).unwrap_or(HeaderValue::from_static("application/octet-stream"));
    ([(header::CONTENT_TYPE, content_type)], cache, file.data.into_owned()).into_response()
}
