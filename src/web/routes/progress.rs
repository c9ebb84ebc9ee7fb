//! A student's progress through the course, computed on the server from what they did: the
//! lessons they opened, and for a lesson that trains, a finished job of theirs on its env.

use std::collections::HashSet;

use axum::extract::State;
use axum::http::{HeaderMap, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use axum::Router;
use serde::{Deserialize, Serialize};

use super::jobs::owner;
use crate::course::Widget;
use crate::store::JobStatus;
use crate::web::error::{ApiError, ErrorBody};
use crate::web::extract::Json;
use crate::web::state::AppState;

pub fn routes() -> Router<AppState> {
    Router::new()
        .route("/progress", get(show))
        .route("/progress/visits", post(visit))
}

/// One lesson's line of a student's progress.
#[derive(Clone, Debug, Serialize, utoipa::ToSchema)]
pub struct LessonProgress {
    pub slug: String,
    pub title: String,
    /// The student has opened the lesson.
    pub read: bool,
    /// The envs the lesson trains on (its playgrounds and experiments); empty when it trains none.
    pub practice_envs: Vec<&'static str>,
    /// A job of the student's on one of `practice_envs` has finished (true when there are none).
    pub practiced: bool,
    /// `read` and `practiced`.
    pub done: bool,
}

/// `GET /api/progress`'s body.
#[derive(Clone, Debug, Serialize, utoipa::ToSchema)]
pub struct Progress {
    pub owner: String,
    /// In course order.
    pub lessons: Vec<LessonProgress>,
    /// Lessons `done`.
    pub done: usize,
    pub total: usize,
}

/// A student's progress
///
/// For the student in `X-Reforco-User`: each lesson read or not, and for the lessons that train, whether one
/// of their jobs on the lesson's envs has finished.
#[utoipa::path(
    get,
    path = "/api/progress",
    tag = "progress",
    operation_id = "get_progress",
    params(("X-Reforco-User" = Option<String>, Header, description = "The student (UTF-8, raw or percent-encoded).")),
    responses(
        (status = 200, description = "The progress.", body = Progress),
        (status = 400, description = "`invalid_user`.", body = ErrorBody),
    )
)]
async fn show(State(state): State<AppState>, headers: HeaderMap) -> Result<Response, ApiError> {
    let owner = owner(&headers)?;
    let who = owner.clone();
    let (visited, jobs) = state
        .jobs
        .with_store(move |s| Ok((s.visited_lessons(&who)?, s.list_jobs(Some(&who))?)))
        .await?;
    let visited: HashSet<String> = visited.into_iter().collect();
    let trained: HashSet<String> = jobs
        .into_iter()
        .filter(|j| j.status == JobStatus::Finished)
        .map(|j| j.env_id)
        .collect();
    let lessons: Vec<LessonProgress> = state
        .course
        .lessons()
        .iter()
        .map(|l| {
            let mut practice_envs: Vec<&'static str> = l
                .widgets
                .iter()
                .filter(|w| matches!(w, Widget::Playground(_) | Widget::Experiment(_)))
                .flat_map(Widget::envs)
                .collect();
            practice_envs.sort_unstable();
            practice_envs.dedup();
            let read = visited.contains(&l.slug);
            let practiced = practice_envs.is_empty() || practice_envs.iter().any(|e| trained.contains(*e));
            LessonProgress {
                slug: l.slug.clone(),
                title: l.title.clone(),
                read,
                practice_envs,
                practiced,
                done: read && practiced,
            }
        })
        .collect();
    let done = lessons.iter().filter(|l| l.done).count();
    Ok(axum::Json(Progress {
        owner,
        total: lessons.len(),
        done,
        lessons,
    })
    .into_response())
}

/// `POST /api/progress/visits`'s body.
#[derive(Clone, Debug, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Visit {
    /// The lesson's slug, as in `/lessons/{slug}`.
    pub slug: String,
}

/// Record a lesson visit
///
/// Called by the lesson page when the student has chosen a name; an anonymous visit is refused, since it would
/// be nobody's progress.
#[utoipa::path(
    post,
    path = "/api/progress/visits",
    tag = "progress",
    operation_id = "record_visit",
    params(("X-Reforco-User" = String, Header, description = "The student (UTF-8, raw or percent-encoded).")),
    request_body(content = Visit, content_type = "application/json"),
    responses(
        (status = 204, description = "Recorded."),
        (status = 400, description = "`invalid_json`, `invalid_user`.", body = ErrorBody),
        (status = 404, description = "`lesson_not_found`.", body = ErrorBody),
        (status = 422, description = "`user_required`: no `X-Reforco-User`.", body = ErrorBody),
    )
)]
async fn visit(
    State(state): State<AppState>,
    headers: HeaderMap,
    Json(visit): Json<Visit>,
) -> Result<StatusCode, ApiError> {
    if headers.get("x-reforco-user").is_none() {
        return Err(ApiError::unprocessable(
            "user_required",
            "escolha um nome (no topo da página) para o Reforço guardar o seu progresso",
        )
        .with_field("X-Reforco-User"));
    }
    let owner = owner(&headers)?;
    if state.course.get(&visit.slug).is_none() {
        return Err(ApiError::new(
            StatusCode::NOT_FOUND,
            "lesson_not_found",
            format!("não há lição \"{}\"", visit.slug),
        )
        .with_field("slug"));
    }
    state
        .jobs
        .with_store(move |s| s.record_visit(&owner, &visit.slug))
        .await?;
    Ok(StatusCode::NO_CONTENT)
}
