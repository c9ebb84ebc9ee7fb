//! `GET /healthz`, for anyone (a monitor, a load balancer): whether the server can do its work. And
//! `GET /api/instructor/health`, for the instructor: why not, with the disk, the machines that train
//! and the queue.

use axum::extract::State;
use serde::Serialize;

use crate::store::DiskHealth;
use crate::web::auth::Instructor;
use crate::web::error::{ApiError, ErrorBody};
use crate::web::extract::Json;
use crate::web::jobs_service::Workers;
use crate::web::openapi::Health;
use crate::web::state::AppState;

/// The disk and the training capacity now, and the reasons they give for `degraded`.
fn assess(state: &AppState) -> (DiskHealth, Workers, Vec<String>) {
    let disk = state.jobs.disk.health();
    let workers = state.jobs.workers(state.settings.workers);
    let mut reasons: Vec<String> = disk.reason.iter().cloned().collect();
    if workers.capacity == 0 {
        reasons.push(if workers.engine.is_some() {
            "nenhuma máquina de treino está conectada ao motor: os treinos esperam na fila até um reforco worker \
             entrar"
                .into()
        } else {
            "o servidor não tem vagas de treino: os treinos esperam na fila".into()
        });
    }
    (disk, workers, reasons)
}

fn status(reasons: &[String]) -> &'static str {
    if reasons.is_empty() {
        "ok"
    } else {
        "degraded"
    }
}

/// Health check
///
/// The server is up and answering (always 200 while it answers). `status` is `degraded` while its disk is full
/// or read-only (lessons and finished jobs are still served, new jobs are refused with `507 disk_full` or
/// `503 read_only`) or while no machine can train (with `--engine`, no `reforco worker` is connected: jobs
/// wait in the queue). Nothing else: the instructor's `GET /api/instructor/health` has the details.
#[utoipa::path(
    get,
    path = "/healthz",
    tag = "health",
    operation_id = "healthz",
    responses((status = 200, description = "`{\"status\": \"ok\"}`.", body = Health)),
)]
pub async fn healthz(State(state): State<AppState>) -> Json<Health> {
    let (_, _, reasons) = assess(&state);
    Json(Health {
        status: status(&reasons),
    })
}

/// The jobs waiting and training, over everyone.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct QueueLength {
    pub queued: u64,
    pub running: u64,
}

/// `GET /api/instructor/health`'s body.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct HealthDetail {
    /// As `GET /healthz` says it: `ok` or `degraded`.
    #[schema(example = "ok")]
    pub status: &'static str,
    /// Why `degraded`, one reason per cause, in Portuguese; empty when `ok`.
    pub reasons: Vec<String>,
    pub disk: DiskHealth,
    /// The machines that train, as `GET /api/instructor/workers` lists them.
    pub workers: Workers,
    pub queue: QueueLength,
}

/// The server's health, in detail
///
/// `GET /healthz`'s status with its reasons, the disk (free space, the fault, files recovery set aside), the
/// machines that train and their capacity, and the queue's length.
#[utoipa::path(
    get,
    path = "/api/instructor/health",
    tag = "instructor",
    operation_id = "instructor_health",
    security(("instructor" = []), ("instructor_session" = [])),
    responses(
        (status = 200, description = "The details.", body = HealthDetail),
        (status = 401, description = "`instructor_required`.", body = ErrorBody),
    )
)]
pub async fn detail(State(state): State<AppState>, _: Instructor) -> Result<Json<HealthDetail>, ApiError> {
    let (disk, workers, reasons) = assess(&state);
    let (queued, running) = state.jobs.with_store(|s| s.count_active()).await?;
    Ok(Json(HealthDetail {
        status: status(&reasons),
        reasons,
        disk,
        workers,
        queue: QueueLength { queued, running },
    }))
}
