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

use crate::course::Lesson;
use crate::store::{Job, StoreError};
use crate::web::extract::Path;
use crate::web::state::AppState;

pub fn routes() -> Router<AppState> {
    Router::new()
        .route("/", get(index))
        .route("/lessons/{slug}", get(lesson))
        .route("/jobs", get(jobs))
        .route("/jobs/{id}", get(job))
        .route("/static/{*path}", get(static_file))
}

/// Which header link is the current section.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Nav {
    Course,
    Jobs,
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

async fn job(State(state): State<AppState>, Path(id): Path<String>) -> Response {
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
        Ok(Some(job)) => render(StatusCode::OK, &JobPage { nav: Nav::Jobs, job }),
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
