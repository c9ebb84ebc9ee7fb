//! `GET /api/instructor/workers`: the machines that train, for the instructor's dashboard.

use axum::extract::State;

use crate::web::auth::Instructor;
use crate::web::error::ErrorBody;
use crate::web::extract::Json;
use crate::web::jobs_service::Workers;
use crate::web::state::AppState;

/// The training machines
///
/// Without an engine (`--engine`), one entry: this server's own pool (`id` `local`). With one,
/// every `reforco worker` whose heartbeat arrived in the last few seconds: its id, host, slots,
/// the jobs it trains now and its last heartbeat (Unix ms, this server's clock). `capacity` is the
/// jobs they can train at once; more wait in the queue, in fair turns between students.
#[utoipa::path(
    get,
    path = "/api/instructor/workers",
    tag = "instructor",
    operation_id = "workers",
    security(("instructor" = []), ("instructor_session" = [])),
    responses(
        (status = 200, description = "The engine (or `null`), the capacity and the workers.", body = Workers),
        (status = 401, description = "`instructor_required`.", body = ErrorBody),
    )
)]
pub async fn workers(State(state): State<AppState>, _: Instructor) -> Json<Workers> {
    Json(state.jobs.workers(state.settings.workers))
}
