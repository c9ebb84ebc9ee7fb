//! `GET /healthz`: the server is up and answering, and whether its disk lets it write.

use axum::extract::State;

use crate::web::extract::Json;
use crate::web::openapi::Health;
use crate::web::state::AppState;

/// Health check
///
/// The server is up and answering (always 200 while it answers). `status` is `degraded`, with the
/// disk's `code` and `reason`, while its disk is full or read-only: lessons and finished jobs are still
/// served, new jobs are refused (`507 disk_full`, `503 read_only`).
#[utoipa::path(
    get,
    path = "/healthz",
    tag = "health",
    operation_id = "healthz",
    responses((status = 200, description = "`{\"status\": \"ok\", \"disk\": {…}}`.", body = Health)),
)]
pub async fn healthz(State(state): State<AppState>) -> Json<Health> {
    let disk = state.jobs.disk.health();
    Json(Health {
        status: disk.status,
        disk,
    })
}
