//! The instructor's API: sign-in, classes and their codes, every student's grades (JSON and CSV),
//! one student's work, grading reports, overriding items, the audit log, and revoking
//! certificates. Every route takes the [`Instructor`] extractor: without the token (or its
//! session cookie) each answers 401 `instructor_required`.

use axum::extract::State;
use axum::http::{header, HeaderMap, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use axum::Router;
use serde::{Deserialize, Serialize};

use crate::course::checklist::{self, ITEMS};
use crate::course::grading::{self, ItemGrade, Status};
use crate::store;
use crate::web::auth::{
    clear_cookie, cookie, random_code, session_cookies, sha256_hex, start_session, Instructor, INSTRUCTOR_COOKIE,
};
use crate::web::error::{ApiError, ErrorBody};
use crate::web::extract::{ClientIp, Json, Path, Query};
use crate::web::grader::unknown_item;
use crate::web::rate_limit::{Action, INSTRUCTOR};
use crate::web::state::AppState;

pub fn routes() -> Router<AppState> {
    Router::new()
        .route("/instructor/session", post(sign_in).delete(sign_out))
        .route("/instructor/classes", get(classes).post(create_class))
        .route("/instructor/classes/{id}/rotate", post(rotate_code))
        .route("/instructor/classes/{id}/close", post(close_class))
        .route("/instructor/classes/{id}/open", post(open_class))
        .route("/instructor/grades", get(grades))
        .route("/instructor/grades.csv", get(grades_csv))
        .route("/instructor/students/{id}", get(student))
        .route("/instructor/students/{id}/overrides", post(set_override))
        .route("/instructor/reports/{id}/grade", post(grade_report))
        .route("/instructor/audit", get(audit))
        .route("/instructor/audit.csv", get(audit_csv))
        .route("/instructor/certificates", get(certificates))
        .route("/instructor/certificates/{id}/revoke", post(revoke))
        .route("/instructor/certificates/{id}/allow-reissue", post(allow_reissue))
        .route("/instructor/workers", get(super::workers::workers))
        .route("/instructor/health", get(super::health::detail))
        .route("/instructor/shared-uploads", get(shared_uploads))
}

/// Longest comment of an override or a report's grade, in characters.
pub const MAX_COMMENT_CHARS: usize = 2_000;
/// Groups of 4 characters in a class code made here.
const CLASS_CODE_GROUPS: usize = 2;

/// `POST /api/instructor/session`'s body.
#[derive(Debug, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct SignIn {
    pub token: String,
}

/// Sign in as the instructor
///
/// Checks the token and sets the instructor's session cookie (HttpOnly, SameSite=Lax) and the CSRF cookie.
/// Scripts need no session: they send the token as `Authorization: Bearer`.
#[utoipa::path(
    post,
    path = "/api/instructor/session",
    tag = "instructor",
    operation_id = "instructor_sign_in",
    request_body(content = SignIn, content_type = "application/json"),
    responses(
        (status = 204, description = "Signed in."),
        (status = 401, description = "`instructor_required`: wrong token.", body = ErrorBody),
        (status = 429, description = "`rate_limited`: more sign-in attempts from this address in a short time \
            than the server takes (`Retry-After` says when to try again).", body = ErrorBody),
    )
)]
async fn sign_in(
    State(state): State<AppState>,
    ClientIp(ip): ClientIp,
    headers: HeaderMap,
    Json(body): Json<SignIn>,
) -> Result<Response, ApiError> {
    state.rate_limits.instructor_sign_in(ip)?;
    if !state.auth.is_instructor_token(body.token.trim()) {
        return Err(ApiError::new(
            StatusCode::UNAUTHORIZED,
            "instructor_required",
            "token de instrutor errado; ele vem de --instructor-token ou foi mostrado no terminal na primeira vez que o \
             servidor iniciou",
        )
        .with_field("token"));
    }
    let (token, csrf) = start_session(&state, &headers, None).await?;
    Ok((
        StatusCode::NO_CONTENT,
        session_cookies(&state, INSTRUCTOR_COOKIE, &token, &csrf),
    )
        .into_response())
}

/// Sign out the instructor
#[utoipa::path(
    delete,
    path = "/api/instructor/session",
    tag = "instructor",
    operation_id = "instructor_sign_out",
    security(("instructor" = []), ("instructor_session" = [])),
    responses(
        (status = 204, description = "Signed out."),
        (status = 401, description = "`instructor_required`.", body = ErrorBody),
    )
)]
async fn sign_out(State(state): State<AppState>, _: Instructor, headers: HeaderMap) -> Result<Response, ApiError> {
    if let Some(token) = cookie(&headers, INSTRUCTOR_COOKIE) {
        let hash = sha256_hex(&token);
        state.jobs.with_store(move |s| s.delete_auth_session(&hash)).await?;
    }
    Ok((StatusCode::NO_CONTENT, [clear_cookie(INSTRUCTOR_COOKIE)]).into_response())
}

/// `GET /api/instructor/classes`'s body.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct ClassList {
    pub classes: Vec<store::Class>,
}

/// List the classes
#[utoipa::path(
    get,
    path = "/api/instructor/classes",
    tag = "instructor",
    operation_id = "list_classes",
    security(("instructor" = []), ("instructor_session" = [])),
    responses(
        (status = 200, description = "Every class with its code and number of students.", body = ClassList),
        (status = 401, description = "`instructor_required`.", body = ErrorBody),
    )
)]
async fn classes(State(state): State<AppState>, _: Instructor) -> Result<axum::Json<ClassList>, ApiError> {
    let classes = state.jobs.with_store(|s| s.list_classes()).await?;
    Ok(axum::Json(ClassList { classes }))
}

/// `POST /api/instructor/classes`'s body.
#[derive(Debug, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct NewClass {
    #[schema(example = "Robótica 2027.1, turma A")]
    pub name: String,
}

async fn fresh_code(state: &AppState) -> Result<String, ApiError> {
    for _ in 0..8 {
        let code = random_code(CLASS_CODE_GROUPS).replace('-', "");
        let probe = code.clone();
        if state.jobs.with_store(move |s| s.class_by_code(&probe)).await?.is_none() {
            return Ok(code);
        }
    }
    Err(ApiError::internal("no free class code after 8 tries"))
}

/// Create a class
///
/// Makes a class with a fresh code (8 characters that cannot be misread), open to new students.
#[utoipa::path(
    post,
    path = "/api/instructor/classes",
    tag = "instructor",
    operation_id = "create_class",
    security(("instructor" = []), ("instructor_session" = [])),
    request_body(content = NewClass, content_type = "application/json"),
    responses(
        (status = 201, description = "The class, with its code.", body = store::Class),
        (status = 401, description = "`instructor_required`.", body = ErrorBody),
        (status = 403, description = "`csrf`.", body = ErrorBody),
        (status = 422, description = "`invalid_name`.", body = ErrorBody),
    )
)]
async fn create_class(
    State(state): State<AppState>,
    _: Instructor,
    Json(body): Json<NewClass>,
) -> Result<Response, ApiError> {
    let name = crate::web::auth::display_name(&body.name, "name")?;
    let code = fresh_code(&state).await?;
    let class = state.jobs.with_store(move |s| s.create_class(&name, &code)).await?;
    Ok((StatusCode::CREATED, axum::Json(class)).into_response())
}

/// Give a class a new code
///
/// The old code stops working at once (students already in the class stay).
#[utoipa::path(
    post,
    path = "/api/instructor/classes/{id}/rotate",
    tag = "instructor",
    operation_id = "rotate_class_code",
    security(("instructor" = []), ("instructor_session" = [])),
    params(("id" = i64, Path, description = "The class.")),
    responses(
        (status = 200, description = "The class with its new code.", body = store::Class),
        (status = 401, description = "`instructor_required`.", body = ErrorBody),
        (status = 404, description = "`class_not_found`.", body = ErrorBody),
    )
)]
async fn rotate_code(State(state): State<AppState>, _: Instructor, Path(id): Path<i64>) -> Result<Response, ApiError> {
    let code = fresh_code(&state).await?;
    let class = state.jobs.with_store(move |s| s.set_class_code(id, &code)).await?;
    Ok(axum::Json(class).into_response())
}

/// Close a class to new students
#[utoipa::path(
    post,
    path = "/api/instructor/classes/{id}/close",
    tag = "instructor",
    operation_id = "close_class",
    security(("instructor" = []), ("instructor_session" = [])),
    params(("id" = i64, Path, description = "The class.")),
    responses(
        (status = 200, description = "The class, closed: joining it answers 403 `class_closed`.", body = store::Class),
        (status = 401, description = "`instructor_required`.", body = ErrorBody),
        (status = 404, description = "`class_not_found`.", body = ErrorBody),
    )
)]
async fn close_class(State(state): State<AppState>, _: Instructor, Path(id): Path<i64>) -> Result<Response, ApiError> {
    let class = state.jobs.with_store(move |s| s.set_class_open(id, false)).await?;
    Ok(axum::Json(class).into_response())
}

/// Open a class to new students again
#[utoipa::path(
    post,
    path = "/api/instructor/classes/{id}/open",
    tag = "instructor",
    operation_id = "open_class",
    security(("instructor" = []), ("instructor_session" = [])),
    params(("id" = i64, Path, description = "The class.")),
    responses(
        (status = 200, description = "The class, open.", body = store::Class),
        (status = 401, description = "`instructor_required`.", body = ErrorBody),
        (status = 404, description = "`class_not_found`.", body = ErrorBody),
    )
)]
async fn open_class(State(state): State<AppState>, _: Instructor, Path(id): Path<i64>) -> Result<Response, ApiError> {
    let class = state.jobs.with_store(move |s| s.set_class_open(id, true)).await?;
    Ok(axum::Json(class).into_response())
}

/// The grades' filter.
#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct ClassQuery {
    /// Only this class's students (its id); every student when left out.
    pub class: Option<i64>,
}

/// One checklist item, as the grades' columns name it.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct ItemColumn {
    pub id: &'static str,
    pub title: &'static str,
}

/// One student's row of the grades.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct StudentGrades {
    pub student: store::Student,
    pub class_name: String,
    /// Items `concluido`.
    pub done: usize,
    /// In the order of `items`.
    pub items: Vec<ItemGrade>,
    pub certificate: Option<store::Certificate>,
}

/// `GET /api/instructor/grades`'s body.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct Grades {
    pub items: Vec<ItemColumn>,
    pub students: Vec<StudentGrades>,
}

async fn all_grades(state: &AppState, class: Option<i64>) -> Result<Grades, ApiError> {
    let (students, classes, certificates) = state
        .jobs
        .with_store(move |s| Ok((s.list_students(class)?, s.list_classes()?, s.list_certificates()?)))
        .await?;
    let mut rows = Vec::with_capacity(students.len());
    for student in students {
        let items = state.grader.grades(&student.owner()).await?;
        rows.push(StudentGrades {
            class_name: classes
                .iter()
                .find(|c| c.id == student.class_id)
                .map_or_else(String::new, |c| c.name.clone()),
            done: items.iter().filter(|g| g.status == Status::Concluido).count(),
            certificate: certificates
                .iter()
                .find(|c| c.owner == student.owner() && c.revoked_ms.is_none())
                .cloned(),
            items,
            student,
        });
    }
    Ok(Grades {
        items: ITEMS
            .iter()
            .map(|i| ItemColumn {
                id: i.id,
                title: i.title,
            })
            .collect(),
        students: rows,
    })
}

/// Every student's grades
///
/// Students × the 11 items: each cell with its status, the evidence ids it used and the scores it compared.
#[utoipa::path(
    get,
    path = "/api/instructor/grades",
    tag = "instructor",
    operation_id = "instructor_grades",
    security(("instructor" = []), ("instructor_session" = [])),
    params(ClassQuery),
    responses(
        (status = 200, description = "The grades.", body = Grades),
        (status = 401, description = "`instructor_required`.", body = ErrorBody),
        (status = 429, description = "`rate_limited`: more grade requests in a short time than the server \
            takes (`Retry-After` says when to try again).", body = ErrorBody),
    )
)]
async fn grades(
    State(state): State<AppState>,
    _: Instructor,
    Query(q): Query<ClassQuery>,
) -> Result<axum::Json<Grades>, ApiError> {
    state.rate_limits.check(Action::Grade, INSTRUCTOR)?;
    Ok(axum::Json(all_grades(&state, q.class).await?))
}

/// A CSV for spreadsheets: UTF-8 with a byte-order mark (so Excel reads the accents) and `;` between fields
/// (what Excel and LibreOffice expect in Brazil, where `,` is the decimal mark).
fn csv_response(file_name: &str, rows: Vec<Vec<String>>) -> Result<Response, ApiError> {
    let mut writer = csv::WriterBuilder::new()
        .delimiter(b';')
        .from_writer(vec![0xEF, 0xBB, 0xBF]);
    for row in rows {
        writer
            .write_record(row.iter().map(|cell| spreadsheet_safe(cell).into_owned()))
            .map_err(ApiError::internal)?;
    }
    let body = writer.into_inner().map_err(ApiError::internal)?;
    Ok((
        [
            (header::CONTENT_TYPE, "text/csv; charset=utf-8".to_string()),
            (
                header::CONTENT_DISPOSITION,
                format!("attachment; filename=\"{file_name}\""),
            ),
        ],
        body,
    )
        .into_response())
}

/// The first characters with which a spreadsheet reads a cell as a formula (OWASP's "CSV injection").
const FORMULA_STARTS: [char; 6] = ['=', '+', '-', '@', '\t', '\r'];

/// `cell` as a spreadsheet shows it and never runs it: what a student typed (a name, a comment) that
/// starts like a formula gets a leading `'`, which Excel and LibreOffice hide and read as "text".
fn spreadsheet_safe(cell: &str) -> std::borrow::Cow<'_, str> {
    if cell.starts_with(FORMULA_STARTS) {
        format!("'{cell}").into()
    } else {
        cell.into()
    }
}

/// Every student's grades, as CSV
///
/// One row per student after a header row: id, name, class, items done, certificate, then one column per
/// item with its status. UTF-8 with a byte-order mark, fields separated by `;`.
#[utoipa::path(
    get,
    path = "/api/instructor/grades.csv",
    tag = "instructor",
    operation_id = "instructor_grades_csv",
    security(("instructor" = []), ("instructor_session" = [])),
    params(ClassQuery),
    responses(
        (status = 200, description = "The CSV (UTF-8 with a byte-order mark, `;` between fields), as an \
            attachment.", content_type = "text/csv", body = String,
            headers(("Content-Disposition" = String, description = "`attachment; filename=\"notas.csv\"`"))),
        (status = 401, description = "`instructor_required`.", body = ErrorBody),
        (status = 429, description = "`rate_limited`: more grade requests in a short time than the server \
            takes (`Retry-After` says when to try again).", body = ErrorBody),
    )
)]
async fn grades_csv(
    State(state): State<AppState>,
    _: Instructor,
    Query(q): Query<ClassQuery>,
) -> Result<Response, ApiError> {
    state.rate_limits.check(Action::Grade, INSTRUCTOR)?;
    let grades = all_grades(&state, q.class).await?;
    let mut header: Vec<String> = ["aluno_id", "nome", "turma", "itens_concluidos", "certificado"]
        .map(String::from)
        .to_vec();
    header.extend(ITEMS.iter().map(|i| i.title.to_string()));
    let mut rows = vec![header];
    for s in grades.students {
        let mut row = vec![
            s.student.id.to_string(),
            s.student.display_name,
            s.class_name,
            format!("{} de {}", s.done, ITEMS.len()),
            s.certificate.map(|c| c.id).unwrap_or_default(),
        ];
        row.extend(s.items.iter().map(|g| g.status_label.to_string()));
        rows.push(row);
    }
    csv_response("notas.csv", rows)
}

/// `GET /api/instructor/students/{id}`'s body: everything of one student's.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct StudentDetail {
    pub student: store::Student,
    pub class: store::Class,
    pub items: Vec<ItemGrade>,
    pub jobs: Vec<store::Job>,
    #[schema(value_type = Vec<Object>)]
    pub evaluations: Vec<store::Evaluation>,
    #[schema(value_type = Vec<Object>)]
    pub heldout: Vec<store::HeldoutEvaluation>,
    pub uploads: Vec<store::Upload>,
    #[schema(value_type = Vec<Object>)]
    pub quiz_attempts: Vec<store::QuizAttempt>,
    pub reports: Vec<store::Report>,
    pub audit: Vec<store::AuditEntry>,
    pub certificate: Option<store::Certificate>,
}

/// One student's work
///
/// Their grades, jobs (each with its curve at `/jobs/{id}`), evaluations (theirs and the grader's on held-out
/// seeds), uploads, quiz attempts, reports and the audit log of their grades.
#[utoipa::path(
    get,
    path = "/api/instructor/students/{id}",
    tag = "instructor",
    operation_id = "instructor_student",
    security(("instructor" = []), ("instructor_session" = [])),
    params(("id" = i64, Path, description = "The student.")),
    responses(
        (status = 200, description = "The student's work.", body = StudentDetail),
        (status = 401, description = "`instructor_required`.", body = ErrorBody),
        (status = 404, description = "`student_not_found`.", body = ErrorBody),
    )
)]
async fn student(State(state): State<AppState>, _: Instructor, Path(id): Path<i64>) -> Result<Response, ApiError> {
    let student = state.jobs.with_store(move |s| s.get_student(id)).await?;
    let owner = student.owner();
    let evidence = state.grader.evidence(&owner).await?;
    let items = grading::grade(&evidence);
    let class_id = student.class_id;
    let (class, audit, certificate) = state
        .jobs
        .with_store(move |s| {
            Ok((
                s.get_class(class_id)?,
                s.audit_log(Some(&owner))?,
                s.valid_certificate(&owner)?,
            ))
        })
        .await?;
    Ok(axum::Json(StudentDetail {
        student,
        class,
        items,
        jobs: evidence.jobs,
        evaluations: evidence.evaluations,
        heldout: evidence.heldout,
        uploads: evidence.uploads,
        quiz_attempts: evidence.quiz_attempts,
        reports: evidence.reports,
        audit,
        certificate,
    })
    .into_response())
}

fn comment(raw: &str) -> Result<String, ApiError> {
    let c = raw.trim();
    if c.is_empty() || c.chars().count() > MAX_COMMENT_CHARS {
        return Err(ApiError::unprocessable(
            "invalid_comment",
            format!(
                "escreva um comentário de 1 a {MAX_COMMENT_CHARS} caracteres: ele vai para o aluno e para o registro"
            ),
        )
        .with_field("comment"));
    }
    Ok(c.to_string())
}

/// `POST /api/instructor/students/{id}/overrides`'s body.
#[derive(Debug, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct OverrideRequest {
    /// An item id of the checklist.
    #[schema(example = "ambiente-personalizado")]
    pub item: String,
    /// `nao_iniciado`, `em_andamento`, `concluido` or `revisar`; `null` gives the item back to its rules.
    pub status: Option<String>,
    /// Why, for the student and the audit log.
    pub comment: String,
}

/// Override an item
///
/// Sets a student's status for an item over what its rules say (or, with `status: null`, gives it back to
/// them), with a comment; the audit log records who, when, the item, old → new and the comment.
#[utoipa::path(
    post,
    path = "/api/instructor/students/{id}/overrides",
    tag = "instructor",
    operation_id = "override_item",
    security(("instructor" = []), ("instructor_session" = [])),
    params(("id" = i64, Path, description = "The student.")),
    request_body(content = OverrideRequest, content_type = "application/json"),
    responses(
        (status = 200, description = "The item's grade now.", body = ItemGrade),
        (status = 401, description = "`instructor_required`.", body = ErrorBody),
        (status = 403, description = "`csrf`.", body = ErrorBody),
        (status = 404, description = "`student_not_found`, `unknown_item`.", body = ErrorBody),
        (status = 422, description = "`invalid_status`, `invalid_comment`.", body = ErrorBody),
    )
)]
async fn set_override(
    State(state): State<AppState>,
    _: Instructor,
    Path(id): Path<i64>,
    Json(body): Json<OverrideRequest>,
) -> Result<Response, ApiError> {
    let item = checklist::item(&body.item).ok_or_else(|| unknown_item(&body.item))?;
    let status = match body.status.as_deref() {
        None => None,
        Some(s) => Some(Status::parse(s).ok_or_else(|| {
            ApiError::unprocessable(
                "invalid_status",
                format!("status \"{s}\" não existe; use nao_iniciado, em_andamento, concluido, revisar ou null"),
            )
            .with_field("status")
        })?),
    };
    let comment = comment(&body.comment)?;
    let student = state.jobs.with_store(move |s| s.get_student(id)).await?;
    let owner = student.owner();
    let before = state.grader.grade_of(&owner, item.id).await?;
    let who = owner.clone();
    let (item_id, old) = (item.id, before.status.as_str());
    state
        .jobs
        .with_store(move |s| {
            s.set_override(
                &who,
                item_id,
                status.map(Status::as_str),
                old,
                &comment,
                Instructor::ACTOR,
            )
        })
        .await?;
    Ok(axum::Json(state.grader.grade_of(&owner, item.id).await?).into_response())
}

/// `POST /api/instructor/reports/{id}/grade`'s body.
#[derive(Debug, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct ReportGrade {
    /// `aprovado` or `revisar`.
    pub verdict: String,
    pub comment: String,
}

/// Grade a mini-project report
#[utoipa::path(
    post,
    path = "/api/instructor/reports/{id}/grade",
    tag = "instructor",
    operation_id = "grade_report",
    security(("instructor" = []), ("instructor_session" = [])),
    params(("id" = i64, Path, description = "The report.")),
    request_body(content = ReportGrade, content_type = "application/json"),
    responses(
        (status = 200, description = "The report, graded.", body = store::Report),
        (status = 401, description = "`instructor_required`.", body = ErrorBody),
        (status = 403, description = "`csrf`.", body = ErrorBody),
        (status = 404, description = "`report_not_found`.", body = ErrorBody),
        (status = 422, description = "`invalid_verdict`, `invalid_comment`.", body = ErrorBody),
    )
)]
async fn grade_report(
    State(state): State<AppState>,
    _: Instructor,
    Path(id): Path<i64>,
    Json(body): Json<ReportGrade>,
) -> Result<Response, ApiError> {
    if !matches!(body.verdict.as_str(), "aprovado" | "revisar") {
        return Err(
            ApiError::unprocessable("invalid_verdict", "o parecer é aprovado ou revisar").with_field("verdict"),
        );
    }
    let comment = comment(&body.comment)?;
    let verdict = body.verdict;
    let (_, after) = state
        .jobs
        .with_store(move |s| s.grade_report(id, &verdict, &comment, Instructor::ACTOR))
        .await?;
    Ok(axum::Json(after).into_response())
}

/// `GET /api/instructor/audit`'s body.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct AuditLog {
    /// Newest first.
    pub entries: Vec<store::AuditEntry>,
}

/// The audit log
///
/// Every manual grade and override: who, when, the student, the item, old → new, and the comment.
#[utoipa::path(
    get,
    path = "/api/instructor/audit",
    tag = "instructor",
    operation_id = "instructor_audit",
    security(("instructor" = []), ("instructor_session" = [])),
    responses(
        (status = 200, description = "The log.", body = AuditLog),
        (status = 401, description = "`instructor_required`.", body = ErrorBody),
    )
)]
async fn audit(State(state): State<AppState>, _: Instructor) -> Result<axum::Json<AuditLog>, ApiError> {
    let entries = state.jobs.with_store(|s| s.audit_log(None)).await?;
    Ok(axum::Json(AuditLog { entries }))
}

/// The audit log, as CSV
#[utoipa::path(
    get,
    path = "/api/instructor/audit.csv",
    tag = "instructor",
    operation_id = "instructor_audit_csv",
    security(("instructor" = []), ("instructor_session" = [])),
    responses(
        (status = 200, description = "The CSV (UTF-8 with BOM, `;`), as an attachment.", content_type = "text/csv",
            body = String,
            headers(("Content-Disposition" = String, description = "`attachment; filename=\"registro.csv\"`"))),
        (status = 401, description = "`instructor_required`.", body = ErrorBody),
    )
)]
async fn audit_csv(State(state): State<AppState>, _: Instructor) -> Result<Response, ApiError> {
    let (entries, students) = state
        .jobs
        .with_store(|s| Ok((s.audit_log(None)?, s.list_students(None)?)))
        .await?;
    let name = |owner: &str| {
        students
            .iter()
            .find(|s| s.owner() == owner)
            .map_or_else(String::new, |s| s.display_name.clone())
    };
    let mut rows = vec![[
        "quando",
        "quem",
        "aluno_id",
        "aluno",
        "item",
        "antes",
        "depois",
        "comentario",
    ]
    .map(String::from)
    .to_vec()];
    for e in entries {
        rows.push(vec![
            super::certificates::iso8601(e.at_ms),
            e.actor,
            e.owner.clone(),
            name(&e.owner),
            e.item,
            e.old_value,
            e.new_value,
            e.comment,
        ]);
    }
    csv_response("registro.csv", rows)
}

/// `GET /api/instructor/certificates`'s body.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct CertificateList {
    pub certificates: Vec<store::Certificate>,
}

/// Every certificate issued
#[utoipa::path(
    get,
    path = "/api/instructor/certificates",
    tag = "instructor",
    operation_id = "instructor_certificates",
    security(("instructor" = []), ("instructor_session" = [])),
    responses(
        (status = 200, description = "Newest first, revoked ones included.", body = CertificateList),
        (status = 401, description = "`instructor_required`.", body = ErrorBody),
    )
)]
async fn certificates(State(state): State<AppState>, _: Instructor) -> Result<axum::Json<CertificateList>, ApiError> {
    let certificates = state.jobs.with_store(|s| s.list_certificates()).await?;
    Ok(axum::Json(CertificateList { certificates }))
}

/// `POST /api/instructor/certificates/{id}/revoke`'s body.
#[derive(Debug, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct Revoke {
    /// Shown on the verification page and in the assertion.
    pub reason: String,
}

/// Revoke a certificate
#[utoipa::path(
    post,
    path = "/api/instructor/certificates/{id}/revoke",
    tag = "instructor",
    operation_id = "revoke_certificate",
    security(("instructor" = []), ("instructor_session" = [])),
    params(("id" = String, Path, description = "The certificate's ID.")),
    request_body(content = Revoke, content_type = "application/json"),
    responses(
        (status = 200, description = "The certificate, revoked.", body = store::Certificate),
        (status = 401, description = "`instructor_required`.", body = ErrorBody),
        (status = 403, description = "`csrf`.", body = ErrorBody),
        (status = 404, description = "`certificate_not_found`.", body = ErrorBody),
        (status = 422, description = "`invalid_comment`.", body = ErrorBody),
    )
)]
async fn revoke(
    State(state): State<AppState>,
    _: Instructor,
    Path(id): Path<String>,
    Json(body): Json<Revoke>,
) -> Result<Response, ApiError> {
    let reason = comment(&body.reason)?;
    let id = id.to_ascii_uppercase();
    let c = state
        .jobs
        .with_store(move |s| s.revoke_certificate(&id, &reason, Instructor::ACTOR))
        .await?;
    Ok(axum::Json(c).into_response())
}

/// `POST /api/instructor/certificates/{id}/allow-reissue`'s body.
#[derive(Debug, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct AllowReissue {
    /// Why, for the audit log.
    pub comment: String,
}

/// Allow a new certificate after a revoked one
///
/// A revoked certificate stays revoked, and until this its student cannot have another (`POST /api/certificate`
/// answers 409 `certificate_revoked`). From now on they can, once every item passes again; the audit log records
/// who, when and why.
#[utoipa::path(
    post,
    path = "/api/instructor/certificates/{id}/allow-reissue",
    tag = "instructor",
    operation_id = "allow_certificate_reissue",
    security(("instructor" = []), ("instructor_session" = [])),
    params(("id" = String, Path, description = "The revoked certificate's ID.")),
    request_body(content = AllowReissue, content_type = "application/json"),
    responses(
        (status = 200, description = "The revoked certificate, with `reissue_allowed_ms`.", body = store::Certificate),
        (status = 401, description = "`instructor_required`.", body = ErrorBody),
        (status = 403, description = "`csrf`.", body = ErrorBody),
        (status = 404, description = "`certificate_not_found`.", body = ErrorBody),
        (status = 409, description = "`certificate_not_revoked`: the certificate still holds.", body = ErrorBody),
        (status = 422, description = "`invalid_comment`.", body = ErrorBody),
    )
)]
async fn allow_reissue(
    State(state): State<AppState>,
    _: Instructor,
    Path(id): Path<String>,
    Json(body): Json<AllowReissue>,
) -> Result<Response, ApiError> {
    let comment = comment(&body.comment)?;
    let id = id.to_ascii_uppercase();
    let shown = id.clone();
    match state
        .jobs
        .with_store(move |s| s.allow_reissue(&id, &comment, Instructor::ACTOR))
        .await?
    {
        Some(c) => Ok(axum::Json(c).into_response()),
        None => Err(ApiError::new(
            StatusCode::CONFLICT,
            "certificate_not_revoked",
            format!("o certificado {shown} não foi revogado: ele continua valendo, e não há o que permitir"),
        )),
    }
}

/// `GET /api/instructor/shared-uploads`'s body.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct SharedUploads {
    /// The most recently shared first.
    pub shared: Vec<store::SharedUpload>,
}

/// Models uploaded by more than one student
///
/// Each file (by its SHA-256) that two or more students uploaded, with every upload of it: the same model
/// handed in by several students is worth a conversation.
#[utoipa::path(
    get,
    path = "/api/instructor/shared-uploads",
    tag = "instructor",
    operation_id = "instructor_shared_uploads",
    security(("instructor" = []), ("instructor_session" = [])),
    responses(
        (status = 200, description = "The shared files.", body = SharedUploads),
        (status = 401, description = "`instructor_required`.", body = ErrorBody),
    )
)]
async fn shared_uploads(State(state): State<AppState>, _: Instructor) -> Result<axum::Json<SharedUploads>, ApiError> {
    let shared = state.jobs.with_store(|s| s.shared_uploads()).await?;
    Ok(axum::Json(SharedUploads { shared }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cells_that_start_like_a_formula_are_quoted_as_text() {
        for cell in [
            "=HYPERLINK(\"http://x\")",
            "+cmd|' /C calc'!A0",
            "-2+3",
            "@SUM(A1)",
            "\tx",
            "\rx",
        ] {
            assert_eq!(spreadsheet_safe(cell), format!("'{cell}"), "{cell:?}");
        }
        for cell in ["Ana", "11 de 11", "2026-12-15T19:07:08Z", "", "a=b", "'já citado"] {
            assert_eq!(spreadsheet_safe(cell), cell, "{cell:?}");
        }
    }
}
