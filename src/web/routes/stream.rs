//! `GET /api/jobs/{id}/ws`: a job's events as JSON text messages tagged by `"type"`
//! ([`JobEvent`]). First the run so far (status, progress, episodes, latest evaluation), then,
//! while the job is queued or running, every event as it happens, until the job ends.
//!
//! Each viewer reads the job's broadcast channel at its own pace: one that falls behind loses the
//! oldest messages, and one that stops reading only stalls its own task, never the job or the
//! other viewers. Streams end when the server begins to shut down.

use std::time::Duration;

use axum::extract::ws::rejection::WebSocketUpgradeRejection;
use axum::extract::ws::{close_code, CloseFrame, Message, Utf8Bytes, WebSocket, WebSocketUpgrade};
use axum::extract::State;
use axum::http::{HeaderMap, StatusCode};
use axum::response::Response;
use axum::routing::get;
use axum::Router;
use bytes::Bytes;
use futures_util::SinkExt;
use tokio::sync::broadcast::error::{RecvError, TryRecvError};

use crate::jobs::{stored_history, JobEvent, JobId};
use crate::web::auth::Reader;
use crate::web::error::{ApiError, ErrorBody};
use crate::web::extract::Path;
use crate::web::security::origin_allowed;
use crate::web::state::AppState;

pub fn routes() -> Router<AppState> {
    Router::new().route("/jobs/{id}/ws", get(upgrade))
}

/// How long a closing message may wait for a viewer that does not read.
const CLOSE_TIMEOUT: Duration = Duration::from_secs(1);
/// How long to wait for the store to record the end of a job that has just left the pool.
const SETTLE_TIMEOUT: Duration = Duration::from_secs(2);

/// A job's events, live (websocket)
///
/// A websocket (`ws://…/api/jobs/{id}/ws`): text messages, each one JSON object tagged by `type` (see the
/// `WsMessage` schema): `status`, `progress`, `episode`, `frame`, `checkpoint`, `model`, `resumed`,
/// `evaluation`. First the run so far (the status, then the progress records and episodes, oldest first, at
/// most 2000 of each, then the latest final evaluation), then, while the job is queued or running, every
/// event as it happens. The server closes the socket (code 1000, "fim do treino") after the `status` that
/// ends the job, at once for a job that has already ended, and with code 1001 when it shuts down. A viewer
/// that falls behind loses the oldest messages. Messages sent by the client are ignored.
#[utoipa::path(
    get,
    path = "/api/jobs/{id}/ws",
    tag = "stream",
    operation_id = "job_events_websocket",
    params(
        ("id" = i64, Path, description = "The job's id."),
        ("Connection" = String, Header, description = "`Upgrade`."),
        ("Upgrade" = String, Header, description = "`websocket`."),
        ("Sec-WebSocket-Version" = String, Header, description = "`13`."),
        ("Sec-WebSocket-Key" = String, Header, description = "The client's nonce (RFC 6455)."),
    ),
    responses(
        (status = 101, description = "Switching to the websocket; then `WsMessage`s, as text frames.",
            body = crate::web::openapi::WsMessage, content_type = "application/json"),
        (status = 400, description = "`invalid_path`, or `websocket_required`: a request without the websocket \
            upgrade headers (a plain GET).", body = ErrorBody),
        (status = 403, description = "`origin_refused`: a browser page of another origin.", body = ErrorBody),
        (status = 404, description = "`job_not_found`, answered before the upgrade.", body = ErrorBody),
        (status = 426, description = "`websocket_required`: the connection cannot be upgraded.", body = ErrorBody),
        (status = 500, description = "`internal`.", body = ErrorBody),
    )
)]
async fn upgrade(
    State(state): State<AppState>,
    reader: Reader,
    Path(id): Path<JobId>,
    headers: HeaderMap,
    ws: Result<WebSocketUpgrade, WebSocketUpgradeRejection>,
) -> Result<Response, ApiError> {
    // The browser sends a socket's cookies whatever page opened it: only ours may.
    if !origin_allowed(&headers, state.settings.public_url.as_deref()) {
        return Err(ApiError::new(
            StatusCode::FORBIDDEN,
            "origin_refused",
            "este websocket só abre a partir das páginas deste servidor do Reforço",
        ));
    }
    // An unknown job (or another student's) is a JSON 404, not a socket that closes at once; a plain GET
    // is told what to do.
    super::readable_job(&state, &reader, id).await?;
    let ws = ws.map_err(|e| {
        ApiError::new(
            e.status(),
            "websocket_required",
            format!(
                "esta rota é um websocket: conecte com ws://…/api/jobs/{id}/ws ({})",
                e.body_text()
            ),
        )
    })?;
    Ok(ws.on_upgrade(move |socket| serve(socket, state, id)))
}

async fn serve(mut socket: WebSocket, state: AppState, id: JobId) {
    let closing = state.jobs.closed();
    let reason = tokio::select! {
        r = feed(&mut socket, &state, id) => match r {
            Ok(()) => Some((close_code::NORMAL, "fim do treino")),
            // The viewer went away: nobody to say goodbye to.
            Err(_) => None,
        },
        () = closing => Some((close_code::AWAY, "o servidor está desligando")),
    };
    if let Some((code, reason)) = reason {
        let close = Message::Close(Some(CloseFrame {
            code,
            reason: reason.into(),
        }));
        let _ = tokio::time::timeout(CLOSE_TIMEOUT, socket.send(close)).await;
    }
}

fn text(json: Bytes) -> Message {
    Message::Text(Utf8Bytes::try_from(json).expect("serde_json writes UTF-8"))
}

fn to_json(event: &JobEvent) -> Bytes {
    serde_json::to_vec(event).expect("job events are plain data").into()
}

fn ends_stream(event: &JobEvent) -> bool {
    matches!(event, JobEvent::Status { status, .. } if !status.is_active())
}

/// Events sent in one write at most, when many are waiting.
const BATCH: usize = 256;
/// After a write, a viewer rests this long before it looks for more: it then wakes ~30 times a
/// second (the frame rate) whatever the event rate, and sends what came meanwhile in one write.
/// A resting viewer is not waiting on the channel, so the training thread does not wake it either.
const REST: Duration = Duration::from_millis(33);

/// Sends the history, then the live events until the job ends (`Ok`) or the viewer leaves (`Err`).
/// Whatever is waiting goes out in one write, at most every [`REST`]: with many viewers, a wake-up
/// and a write per event would cost the machine more than the events themselves.
async fn feed(socket: &mut WebSocket, state: &AppState, id: JobId) -> Result<(), axum::Error> {
    let Some(job) = state.jobs.pool.get(id) else {
        return feed_stored(socket, state, id).await;
    };
    let (history, mut live) = job.subscribe();
    drop(job);
    let mut ended = false;
    for event in &history {
        socket.feed(text(to_json(event))).await?;
        ended |= ends_stream(event);
    }
    socket.flush().await?;
    while !ended {
        tokio::select! {
            received = live.recv() => match received {
                Ok(first) => {
                    let mut next = Some(first);
                    let mut batch = 0;
                    while let Some(event) = next.take() {
                        socket.feed(text(event.json().clone())).await?;
                        ended = ends_stream(&event.event);
                        batch += 1;
                        if !ended && batch < BATCH {
                            next = match live.try_recv() {
                                Ok(e) => Some(e),
                                // Fell behind: the oldest are gone; the next call gets the newest.
                                Err(TryRecvError::Lagged(_)) => live.try_recv().ok(),
                                Err(TryRecvError::Empty | TryRecvError::Closed) => None,
                            };
                        }
                    }
                    socket.flush().await?;
                    if !ended {
                        tokio::time::sleep(REST).await;
                    }
                }
                // Fell behind: the oldest messages are gone; go on with the newest.
                Err(RecvError::Lagged(_)) => {}
                Err(RecvError::Closed) => ended = true,
            },
            incoming = socket.recv() => match incoming {
                Some(Ok(Message::Close(_))) | Some(Err(_)) | None => return Err(axum::Error::new("viewer left")),
                Some(Ok(_)) => {}
            },
        }
    }
    Ok(())
}

/// A job no worker holds: its stored history. A job that has just ended may still show as active
/// in the store for a moment (the store writer batches); wait for it to settle.
async fn feed_stored(socket: &mut WebSocket, state: &AppState, id: JobId) -> Result<(), axum::Error> {
    let deadline = tokio::time::Instant::now() + SETTLE_TIMEOUT;
    let history = loop {
        let history = match state.jobs.with_store(move |s| stored_history(s, id)).await {
            Ok(h) => h,
            // Deleted meanwhile, or the store failed (logged): nothing to show.
            Err(_) => return Ok(()),
        };
        let settled = history.status.as_ref().is_some_and(ends_stream);
        if settled || tokio::time::Instant::now() >= deadline || state.jobs.pool.get(id).is_some() {
            break history;
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    };
    for event in history.replay() {
        socket.feed(text(to_json(&event))).await?;
    }
    socket.flush().await
}
