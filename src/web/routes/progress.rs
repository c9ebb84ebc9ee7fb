//! A student's progress through the course, computed on the server from what they did: the
//! lessons they read to the end, and in each lesson the widgets that record work (a playground
//! with a finished job, an experiment whose jobs all finished, an evaluation, a comparison), each
//! counted only for what was done in that widget.

use std::collections::HashMap;

use axum::extract::State;
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use axum::Router;
use serde::{Deserialize, Serialize};

use crate::course::{Lesson, LessonWidget, Widget};
use crate::store::WidgetEvidence;
use crate::web::auth::Student;
use crate::web::error::{ApiError, ErrorBody};
use crate::web::extract::Json;
use crate::web::state::AppState;

pub fn routes() -> Router<AppState> {
    Router::new()
        .route("/progress", get(show))
        .route("/progress/visits", post(visit))
}

/// A piece of a lesson that asks the student to do something the server records.
#[derive(Clone, Debug, Serialize, utoipa::ToSchema)]
pub struct Activity {
    /// The widget's id (`<lesson slug>/<key>`); the page's `[data-widget-id]`.
    pub widget: String,
    /// `playground`, `script-editor`, `experiment`, `evaluate` or `compare`.
    pub kind: &'static str,
    /// What counts: in Portuguese, for the index.
    pub asks: &'static str,
    /// The student has done it, in this widget.
    pub done: bool,
}

impl Activity {
    /// The activity of `widget`, if its kind records work.
    fn of(widget: &LessonWidget, evidence: &WidgetEvidence) -> Option<Activity> {
        let (asks, found) = match &widget.widget {
            Widget::Playground(_) | Widget::ScriptEditor(_) => ("um treino concluído", &evidence.finished_jobs),
            Widget::Experiment(_) => (
                "um experimento com todos os treinos concluídos",
                &evidence.finished_experiments,
            ),
            Widget::Evaluate(_) => ("uma avaliação", &evidence.evaluations),
            Widget::Compare(_) => ("uma comparação", &evidence.comparisons),
            _ => return None,
        };
        Some(Activity {
            widget: widget.id.clone(),
            kind: widget.widget.kind(),
            asks,
            done: found.contains(&widget.id),
        })
    }
}

/// One lesson's line of a student's progress.
#[derive(Clone, Debug, Serialize, utoipa::ToSchema)]
pub struct LessonProgress {
    pub slug: String,
    pub title: String,
    /// The student has opened the lesson.
    pub opened: bool,
    /// The student has reached the end of the lesson.
    pub read: bool,
    /// The lesson's pieces that record work, in page order; empty when it has none.
    pub activities: Vec<Activity>,
    /// `read`, and every activity done.
    pub done: bool,
}

impl LessonProgress {
    fn of(lesson: &Lesson, visit: Option<bool>, evidence: &WidgetEvidence) -> LessonProgress {
        let activities: Vec<Activity> = lesson
            .widgets
            .iter()
            .filter_map(|w| Activity::of(w, evidence))
            .collect();
        let read = visit == Some(true);
        LessonProgress {
            slug: lesson.slug.clone(),
            title: lesson.title.clone(),
            opened: visit.is_some(),
            read,
            done: read && activities.iter().all(|a| a.done),
            activities,
        }
    }
}

/// `GET /api/progress`'s body.
#[derive(Clone, Debug, Serialize, utoipa::ToSchema)]
pub struct Progress {
    /// The student's display name.
    pub name: String,
    /// In course order.
    pub lessons: Vec<LessonProgress>,
    /// Lessons `done`.
    pub done: usize,
    pub total: usize,
}

/// A student's progress
///
/// For the signed-in student: each lesson opened and read to the end, and each of its pieces that
/// records work, done or not, counting only what was done in that piece.
#[utoipa::path(
    get,
    path = "/api/progress",
    tag = "progress",
    operation_id = "get_progress",
    security(("session" = []), ("bearer" = [])),
    responses(
        (status = 200, description = "The progress.", body = Progress),
        (status = 401, description = "`sign_in_required`.", body = ErrorBody),
    )
)]
async fn show(State(state): State<AppState>, student: Student) -> Result<Response, ApiError> {
    let who = student.owner.clone();
    let (visits, evidence) = state
        .jobs
        .with_store(move |s| Ok((s.visited_lessons(&who)?, s.widget_evidence(&who)?)))
        .await?;
    let visits: HashMap<String, bool> = visits.into_iter().map(|v| (v.slug, v.read)).collect();
    let lessons: Vec<LessonProgress> = state
        .course
        .lessons()
        .iter()
        .map(|l| LessonProgress::of(l, visits.get(&l.slug).copied(), &evidence))
        .collect();
    let done = lessons.iter().filter(|l| l.done).count();
    Ok(axum::Json(Progress {
        name: student.student.display_name,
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
    /// The student reached the end of the lesson (default `false`: they opened it).
    #[serde(default)]
    pub read: bool,
}

/// Record a lesson visit
///
/// Called by the lesson page of a signed-in student: once when they open the lesson, and with `read: true`
/// when they reach its end.
#[utoipa::path(
    post,
    path = "/api/progress/visits",
    tag = "progress",
    operation_id = "record_visit",
    security(("session" = []), ("bearer" = [])),
    request_body(content = Visit, content_type = "application/json"),
    responses(
        (status = 204, description = "Recorded."),
        (status = 400, description = "`invalid_json`.", body = ErrorBody),
        (status = 401, description = "`sign_in_required`.", body = ErrorBody),
        (status = 404, description = "`lesson_not_found`.", body = ErrorBody),
    )
)]
async fn visit(
    State(state): State<AppState>,
    student: Student,
    Json(visit): Json<Visit>,
) -> Result<StatusCode, ApiError> {
    let owner = student.owner;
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
        .with_store(move |s| s.record_visit(&owner, &visit.slug, visit.read))
        .await?;
    Ok(StatusCode::NO_CONTENT)
}
