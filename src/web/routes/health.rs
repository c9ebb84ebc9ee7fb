//! `GET /healthz`: the server is up and answering.

use serde_json::{json, Value};

use crate::web::extract::Json;

pub async fn healthz() -> Json<Value> {
    Json(json!({"status": "ok"}))
}
