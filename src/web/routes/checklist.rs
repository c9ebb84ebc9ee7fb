//! A student's checklist and what they hand in for it: quiz attempts, the mini-project's report,
//! and the trajectories they opened. Every grade is computed on the server
//! ([`crate::web::grader::Grader`]); nothing here takes a score from the browser.

use std::collections::HashMap;

use axum::extract::State;
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use axum::Router;
use serde::{Deserialize, Serialize};

use crate::course::grading::{self, ItemGrade};
use crate::course::quiz::{Drawn, Graded, PublicQuestion};
use crate::store;
use crate::web::auth::Student;
use crate::web::error::{ApiError, ErrorBody};
use crate::web::extract::{Json, Path};
use crate::web::rate_limit::Action;
use crate::web::state::AppState;

pub fn routes() -> Router<AppState> {
    Router::new()
        .route("/checklist", get(checklist))
        .route("/quizzes/{id}", get(quiz))
        .route("/quizzes/{id}/attempts", post(new_attempt))
        .route("/quiz-attempts/{id}/answers", post(answer))
        .route("/reports", post(submit_report).get(reports))
        .route("/evaluations/{id}/trajectories-viewed", post(trajectories_viewed))
}

/// Longest report, in characters.
pub const MAX_REPORT_CHARS: usize = 20_000;
/// Shortest report worth an instructor's time, in characters.
pub const MIN_REPORT_CHARS: usize = 200;
/// Reports one student may submit in all: each is kept, and the instructor reads the newest.
pub const MAX_REPORTS_PER_STUDENT: u64 = 30;

/// `GET /api/checklist`'s body.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct Checklist {
    pub student: store::Student,
    /// The 11 items, in the module's order.
    pub items: Vec<ItemGrade>,
    /// Items `concluido`.
    pub done: usize,
    pub total: usize,
    /// The certificate, once issued (and not revoked).
    pub certificate: Option<store::Certificate>,
}

/// The student's checklist
///
/// The module's 11 items, each with its status (`nao_iniciado`, `em_andamento`, `concluido`, `revisar`), the
/// evidence it used, what is missing and where to do it. Computed now from what the server recorded: a job
/// that finished a moment ago counts once the grader has evaluated it on held-out seeds.
#[utoipa::path(
    get,
    path = "/api/checklist",
    tag = "grading",
    operation_id = "get_checklist",
    security(("session" = []), ("bearer" = [])),
    responses(
        (status = 200, description = "The checklist.", body = Checklist),
        (status = 401, description = "`sign_in_required`.", body = ErrorBody),
        (status = 429, description = "`rate_limited`: more grade requests in a short time than the server \
            takes from one student (`Retry-After` says when to try again).", body = ErrorBody),
    )
)]
async fn checklist(State(state): State<AppState>, student: Student) -> Result<axum::Json<Checklist>, ApiError> {
    state.rate_limits.check(Action::Grade, &student.owner)?;
    let items = state.grader.grades(&student.owner).await?;
    let owner = student.owner.clone();
    let certificate = state.jobs.with_store(move |s| s.valid_certificate(&owner)).await?;
    Ok(axum::Json(Checklist {
        done: items.iter().filter(|g| g.status == grading::Status::Concluido).count(),
        total: items.len(),
        items,
        student: student.student,
        certificate,
    }))
}

fn quiz_of<'a>(state: &'a AppState, id: &str) -> Result<&'a crate::course::quiz::Quiz, ApiError> {
    state.course.quiz(id).ok_or_else(|| {
        let ids: Vec<&str> = state.course.quizzes().iter().map(|q| q.id.as_str()).collect();
        ApiError::not_found(format!("não há quiz \"{id}\"; os quizzes são: {}", ids.join(", ")))
            .with_code("quiz_not_found")
    })
}

/// A quiz's heading and the student's past attempts.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct QuizInfo {
    pub id: String,
    pub title: String,
    pub intro: String,
    pub lesson: String,
    pub pass_percent: u32,
    /// Questions per attempt.
    pub ask: usize,
    /// Newest first.
    pub attempts: Vec<AttemptSummary>,
}

#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct AttemptSummary {
    pub id: i64,
    pub created_ms: i64,
    pub submitted_ms: Option<i64>,
    pub correct: Option<u32>,
    pub total: u32,
    pub passed: Option<bool>,
}

impl From<&store::QuizAttempt> for AttemptSummary {
    fn from(a: &store::QuizAttempt) -> Self {
        AttemptSummary {
            id: a.id,
            created_ms: a.created_ms,
            submitted_ms: a.submitted_ms,
            correct: a.correct,
            total: a.total,
            passed: a.passed,
        }
    }
}

/// A quiz and the student's attempts
#[utoipa::path(
    get,
    path = "/api/quizzes/{id}",
    tag = "grading",
    operation_id = "get_quiz",
    security(("session" = []), ("bearer" = [])),
    params(("id" = String, Path, description = "The quiz: `conceitos`, `curvas` or `ros2`.")),
    responses(
        (status = 200, description = "The quiz's heading (no questions) and the attempts.", body = QuizInfo),
        (status = 401, description = "`sign_in_required`.", body = ErrorBody),
        (status = 404, description = "`quiz_not_found`.", body = ErrorBody),
    )
)]
async fn quiz(State(state): State<AppState>, student: Student, Path(id): Path<String>) -> Result<Response, ApiError> {
    let quiz = quiz_of(&state, &id)?.clone();
    let owner = student.owner;
    let qid = quiz.id.clone();
    let attempts = state
        .jobs
        .with_store(move |s| s.list_quiz_attempts(&owner, Some(&qid)))
        .await?;
    Ok(axum::Json(QuizInfo {
        attempts: attempts.iter().map(AttemptSummary::from).collect(),
        id: quiz.id,
        title: quiz.title,
        intro: quiz.intro,
        lesson: quiz.lesson,
        pass_percent: quiz.pass_percent,
        ask: quiz.ask,
    })
    .into_response())
}

/// `POST /api/quizzes/{id}/attempts`'s answer: the questions to answer, without their answers.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct NewAttempt {
    pub attempt_id: i64,
    pub pass_percent: u32,
    pub questions: Vec<PublicQuestion>,
}

/// Start a quiz attempt
///
/// Draws the attempt's questions from the quiz's pool, in a random order with their options shuffled, and
/// keeps the drawing: the answers are checked against it, and no answer reaches the browser before then.
/// A few attempts of one quiz at once, then one more every few minutes: time to reread the lesson.
#[utoipa::path(
    post,
    path = "/api/quizzes/{id}/attempts",
    tag = "grading",
    operation_id = "start_quiz_attempt",
    security(("session" = []), ("bearer" = [])),
    params(("id" = String, Path, description = "The quiz.")),
    responses(
        (status = 201, description = "The drawn questions.", body = NewAttempt),
        (status = 401, description = "`sign_in_required`.", body = ErrorBody),
        (status = 403, description = "`csrf`.", body = ErrorBody),
        (status = 404, description = "`quiz_not_found`.", body = ErrorBody),
        (status = 429, description = "`rate_limited`: more attempts of this quiz in a short time than the server \
            takes (`Retry-After` says when to try again).", body = ErrorBody),
    )
)]
async fn new_attempt(
    State(state): State<AppState>,
    student: Student,
    Path(id): Path<String>,
) -> Result<Response, ApiError> {
    let quiz = quiz_of(&state, &id)?;
    state.rate_limits.quiz_attempt(&student.owner, &quiz.id)?;
    let drawn = quiz.draw(&mut rand::rng());
    let questions = quiz.public(&drawn);
    let (owner, qid, total) = (student.owner, quiz.id.clone(), drawn.questions.len() as u32);
    let value = serde_json::to_value(&drawn).expect("a drawing is plain data");
    let attempt = state
        .jobs
        .with_store(move |s| s.insert_quiz_attempt(&owner, &qid, &value, total))
        .await?;
    let body = NewAttempt {
        attempt_id: attempt.id,
        pass_percent: quiz.pass_percent,
        questions,
    };
    Ok((StatusCode::CREATED, axum::Json(body)).into_response())
}

/// `POST /api/quiz-attempts/{id}/answers`'s body.
#[derive(Debug, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Answers {
    /// By question id: the index of the chosen option, in the order the attempt showed them.
    pub answers: HashMap<String, usize>,
}

/// Answer a quiz attempt
///
/// Grades the answers against the attempt's drawing, once: each question comes back with whether it was
/// answered right and the lesson's explanation, never with which option is right (the next attempt draws
/// from the same pool). An attempt already answered is refused (start another).
#[utoipa::path(
    post,
    path = "/api/quiz-attempts/{id}/answers",
    tag = "grading",
    operation_id = "answer_quiz_attempt",
    security(("session" = []), ("bearer" = [])),
    params(("id" = i64, Path, description = "The attempt.")),
    request_body(content = Answers, content_type = "application/json"),
    responses(
        (status = 200, description = "The grade, question by question.", body = Graded),
        (status = 400, description = "`invalid_json`.", body = ErrorBody),
        (status = 401, description = "`sign_in_required`.", body = ErrorBody),
        (status = 403, description = "`csrf`.", body = ErrorBody),
        (status = 404, description = "`attempt_not_found` (also another student's attempt).", body = ErrorBody),
        (status = 409, description = "`attempt_answered`.", body = ErrorBody),
    )
)]
async fn answer(
    State(state): State<AppState>,
    student: Student,
    Path(id): Path<i64>,
    Json(body): Json<Answers>,
) -> Result<Response, ApiError> {
    let attempt = state.jobs.with_store(move |s| s.get_quiz_attempt(id)).await?;
    if attempt.owner != student.owner {
        return Err(store::StoreError::AttemptNotFound(id).into());
    }
    let quiz = quiz_of(&state, &attempt.quiz)?;
    let drawn: Drawn = serde_json::from_value(attempt.drawn).map_err(ApiError::internal)?;
    let graded = quiz.grade(&drawn, &body.answers);
    let answers = serde_json::to_value(&body.answers).expect("plain data");
    let (correct, passed) = (graded.correct, graded.passed);
    let stored = state
        .jobs
        .with_store(move |s| s.submit_quiz_attempt(id, &answers, correct, passed))
        .await?;
    if stored.is_none() {
        return Err(ApiError::new(
            StatusCode::CONFLICT,
            "attempt_answered",
            "esta tentativa já foi respondida; comece outra (as perguntas mudam)",
        ));
    }
    Ok(axum::Json(graded).into_response())
}

/// `POST /api/reports`'s body.
#[derive(Debug, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct NewReport {
    /// The report of lesson 07's section 9, in Markdown.
    pub body: String,
}

/// Submit the mini-project's report
///
/// Each submission is kept, up to a few dozen per student; the instructor grades the newest (`aprovado` or
/// `revisar`, with a comment).
#[utoipa::path(
    post,
    path = "/api/reports",
    tag = "grading",
    operation_id = "submit_report",
    security(("session" = []), ("bearer" = [])),
    request_body(content = NewReport, content_type = "application/json"),
    responses(
        (status = 201, description = "Submitted.", body = store::Report),
        (status = 401, description = "`sign_in_required`.", body = ErrorBody),
        (status = 403, description = "`csrf`.", body = ErrorBody),
        (status = 409, description = "`limit_reports`: the student has submitted as many reports as the server \
            keeps.", body = ErrorBody),
        (status = 422, description = "`invalid_report` (`field`: `body`): too short or too long.", body = ErrorBody),
        (status = 429, description = "`rate_limited`: more reports in a short time than the server takes from one \
            student (`Retry-After` says when to try again).", body = ErrorBody),
    )
)]
async fn submit_report(
    State(state): State<AppState>,
    student: Student,
    Json(report): Json<NewReport>,
) -> Result<Response, ApiError> {
    let body = report.body.trim().to_string();
    let chars = body.chars().count();
    if !(MIN_REPORT_CHARS..=MAX_REPORT_CHARS).contains(&chars) {
        return Err(ApiError::unprocessable(
            "invalid_report",
            format!(
                "o relatório tem {chars} caracteres; escreva de {MIN_REPORT_CHARS} a {MAX_REPORT_CHARS} (o que você \
                 fez, os números da comparação e o que aprendeu)"
            ),
        )
        .with_field("body"));
    }
    state.rate_limits.check(Action::Report, &student.owner)?;
    let owner = student.owner;
    let stored = state
        .jobs
        .with_store(move |s| {
            if s.count_reports(&owner)? >= MAX_REPORTS_PER_STUDENT {
                return Ok(None);
            }
            s.insert_report(&owner, &body).map(Some)
        })
        .await?
        .ok_or_else(|| {
            ApiError::new(
                StatusCode::CONFLICT,
                "limit_reports",
                format!(
                    "você já enviou {MAX_REPORTS_PER_STUDENT} relatórios, o que o servidor guarda por aluno; fale com \
                     o instrutor"
                ),
            )
        })?;
    Ok((StatusCode::CREATED, axum::Json(stored)).into_response())
}

/// `GET /api/reports`'s body.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct ReportList {
    /// Newest first.
    pub reports: Vec<store::Report>,
}

/// The student's reports
#[utoipa::path(
    get,
    path = "/api/reports",
    tag = "grading",
    operation_id = "list_reports",
    security(("session" = []), ("bearer" = [])),
    responses(
        (status = 200, description = "Newest first, with the instructor's verdicts.", body = ReportList),
        (status = 401, description = "`sign_in_required`.", body = ErrorBody),
    )
)]
async fn reports(State(state): State<AppState>, student: Student) -> Result<axum::Json<ReportList>, ApiError> {
    let owner = student.owner;
    let reports = state.jobs.with_store(move |s| s.list_reports(&owner)).await?;
    Ok(axum::Json(ReportList { reports }))
}

/// `POST /api/evaluations/{id}/trajectories-viewed`'s answer.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct Viewed {
    pub evaluation_id: i64,
    /// The trajectories the evaluation recorded, as the server counts them.
    pub trajectories: u32,
}

/// Record that the trajectories of an evaluation were opened
///
/// The evaluate widget calls this when it shows an evaluation's trajectories. The server counts them from
/// the stored evaluation, which must be of one of the student's jobs.
#[utoipa::path(
    post,
    path = "/api/evaluations/{id}/trajectories-viewed",
    tag = "grading",
    operation_id = "trajectories_viewed",
    security(("session" = []), ("bearer" = [])),
    params(("id" = i64, Path, description = "The evaluation.")),
    responses(
        (status = 200, description = "Recorded.", body = Viewed),
        (status = 401, description = "`sign_in_required`.", body = ErrorBody),
        (status = 403, description = "`csrf`.", body = ErrorBody),
        (status = 404, description = "`evaluation_not_found` (also another student's).", body = ErrorBody),
    )
)]
async fn trajectories_viewed(
    State(state): State<AppState>,
    student: Student,
    Path(id): Path<i64>,
) -> Result<axum::Json<Viewed>, ApiError> {
    let owner = student.owner;
    let trajectories = state
        .jobs
        .with_store(move |s| {
            let evaluation = s.get_evaluation(id)?;
            if s.get_job(evaluation.job_id)?.owner != owner {
                return Err(store::StoreError::EvaluationNotFound(id));
            }
            let n = evaluation
                .result
                .get("trajectories")
                .and_then(serde_json::Value::as_array)
                .map_or(0, |t| t.len() as u32);
            s.record_trajectory_view(&owner, id, n)?;
            Ok(n)
        })
        .await?;
    Ok(axum::Json(Viewed {
        evaluation_id: id,
        trajectories,
    }))
}
