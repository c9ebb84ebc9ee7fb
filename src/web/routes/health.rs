//! `GET /healthz`: the server is up and answering.

use serde_json::{json, Value};

use crate::web::extract::Json;

/// Health check
///
/// The server is up and answering.
#[utoipa::path(
    get,
    path = "/healthz",
    tag = "health",
    operation_id = "healthz",
    responses((status = 200, description = "`{\"status\": \"ok\"}`.", body = crate::web::openapi::Health)),
)]
pub async fn healthz() -> Json<Value> {
    Json(json!({"status": "ok"}))
}
