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

use std::sync::Arc;

use crate::jobs::{stored_history, JobEvent, JobId, LiveEvent};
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
    security(("session" = []), ("bearer" = []), ("instructor" = []), ("instructor_session" = [])),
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
    Ok(ws
        .read_buffer_size(READ_BUFFER)
        .write_buffer_size(WRITE_BUFFER)
        .max_write_buffer_size(MAX_WRITE_BUFFER)
        .max_message_size(MAX_INCOMING_MESSAGE)
        .on_upgrade(move |socket| serve(socket, state, id)))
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

fn ends_stream(event: &JobEvent) -> bool {
    matches!(event, JobEvent::Status { status, .. } if !status.is_active())
}

/// Events sent in one write at most, when many are waiting.
const BATCH: usize = 256;
/// After a write, a viewer rests this long before it looks for more: it then wakes ~30 times a
/// second (the frame rate) whatever the event rate, and sends what came meanwhile in one write.
/// A resting viewer is not waiting on the channel, so the training thread does not wake it either.
const REST: Duration = Duration::from_millis(33);
/// A write that cannot complete in this long means the viewer stopped reading: it is dropped, and
/// with it everything it held. Until then it holds at most [`MAX_WRITE_BUFFER`] of unsent messages.
pub const WRITE_TIMEOUT: Duration = Duration::from_secs(20);
/// How often a quiet stream (a queued job) pings its viewer, which answers by itself; the ping
/// also tells a viewer that stopped reading from one that has nothing to read.
pub const PING_INTERVAL: Duration = Duration::from_secs(20);
/// Socket buffers per viewer: a viewer sends nothing but pongs and a close, and what waits for it
/// is bounded (a message larger than the buffer still goes out, on its own).
const READ_BUFFER: usize = 4 << 10;
const WRITE_BUFFER: usize = 64 << 10;
const MAX_WRITE_BUFFER: usize = 4 << 20;
const MAX_INCOMING_MESSAGE: usize = 64 << 10;

/// Writes `messages` in one go, or gives up on a viewer that does not read them in [`WRITE_TIMEOUT`].
async fn write_all(socket: &mut WebSocket, messages: impl Iterator<Item = Message> + Send) -> Result<(), axum::Error> {
    let write = async {
        for m in messages {
            socket.feed(m).await?;
        }
        socket.flush().await
    };
    tokio::time::timeout(WRITE_TIMEOUT, write)
        .await
        .map_err(|_| axum::Error::new("the viewer stopped reading"))?
}

fn texts(events: &[Arc<LiveEvent>]) -> impl Iterator<Item = Message> + Send + '_ {
    events.iter().map(|e| text(e.json().clone()))
}

/// Sends the history, then the live events until the job ends (`Ok`) or the viewer leaves (`Err`).
/// Whatever is waiting goes out in one write, at most every [`REST`]: with many viewers, a wake-up
/// and a write per event would cost the machine more than the events themselves.
async fn feed(socket: &mut WebSocket, state: &AppState, id: JobId) -> Result<(), axum::Error> {
    let Some(job) = state.jobs.pool.get(id) else {
        return feed_stored(socket, state, id).await;
    };
    let (history, mut live) = job.subscribe();
    drop(job);
    let mut ended = history.iter().any(|e| ends_stream(&e.event));
    write_all(socket, texts(&history)).await?;
    drop(history);
    let mut ping = tokio::time::interval_at(tokio::time::Instant::now() + PING_INTERVAL, PING_INTERVAL);
    while !ended {
        tokio::select! {
            received = live.recv() => match received {
                Ok(first) => {
                    ended = ends_stream(&first.event);
                    let mut batch = vec![first];
                    while !ended && batch.len() < BATCH {
                        match live.try_recv() {
                            Ok(e) => {
                                ended = ends_stream(&e.event);
                                batch.push(e);
                            }
                            // Fell behind: the oldest are gone; the next call gets the oldest kept.
                            Err(TryRecvError::Lagged(_)) => {}
                            Err(TryRecvError::Empty | TryRecvError::Closed) => break,
                        }
                    }
                    write_all(socket, texts(&batch)).await?;
                    if !ended {
                        tokio::time::sleep(REST).await;
                    }
                }
                // Fell behind: the oldest messages are gone; go on with the newest.
                Err(RecvError::Lagged(_)) => {}
                Err(RecvError::Closed) => ended = true,
            },
            _ = ping.tick() => write_all(socket, std::iter::once(Message::Ping(Bytes::new()))).await?,
            incoming = socket.recv() => match incoming {
                Some(Ok(Message::Close(_))) | Some(Err(_)) | None => return Err(axum::Error::new("viewer left")),
                Some(Ok(_)) => {}
            },
        }
    }
    Ok(())
}

/// A job no worker holds: its stored history. A job that has just ended may still show as active
/// in the store for a moment (the store writer batches); wait for it to settle. An ended job's
/// replay is shared by every viewer it has at once ([`StoredReplays`]).
async fn feed_stored(socket: &mut WebSocket, state: &AppState, id: JobId) -> Result<(), axum::Error> {
    let deadline = tokio::time::Instant::now() + SETTLE_TIMEOUT;
    let job = loop {
        let job = match state.jobs.with_store(move |s| s.get_job(id)).await {
            Ok(j) => j,
            // Deleted meanwhile, or the store failed (logged): nothing to show.
            Err(_) => return Ok(()),
        };
        if !job.status.is_active() || tokio::time::Instant::now() >= deadline || state.jobs.pool.get(id).is_some() {
            break job;
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    };
    let replay = if job.status.is_active() {
        // Not settled: this viewer's own reading, shared with nobody.
        match state.jobs.with_store(move |s| stored_history(s, id)).await {
            Ok(h) => Arc::new(Replay::ready(h.replay())),
            Err(_) => return Ok(()),
        }
    } else {
        let replay = state.replays.entry(&job);
        let events = replay
            .events
            .get_or_try_init(|| async {
                state
                    .jobs
                    .with_store(move |s| stored_history(s, id))
                    .await
                    .map(|h| h.replay())
            })
            .await;
        if events.is_err() {
            return Ok(());
        }
        replay
    };
    let sent = write_all(socket, texts(replay.events.get().expect("loaded above"))).await;
    state.replays.leave(replay);
    sent
}

/// One ended job's replay as its viewers share it.
pub struct Replay {
    /// What identifies this ending of the job: a job resumed and ended again is another replay.
    stamp: (JobId, &'static str, Option<i64>, u64, Option<i64>),
    events: tokio::sync::OnceCell<Vec<Arc<LiveEvent>>>,
}

impl Replay {
    fn ready(events: Vec<Arc<LiveEvent>>) -> Replay {
        Replay {
            stamp: (0, "", None, 0, None),
            events: tokio::sync::OnceCell::new_with(Some(events)),
        }
    }
}

fn stamp(job: &crate::store::Job) -> (JobId, &'static str, Option<i64>, u64, Option<i64>) {
    (
        job.id,
        job.status.as_str(),
        job.finished_ms,
        job.num_timesteps,
        job.final_evaluation_id,
    )
}

/// The replays of ended jobs that viewers are being sent now, one per job however many viewers
/// ask for it at once (they once each read and held their own copy: 500 viewers of a finished
/// job, 500 copies). The map holds them weakly: a replay lives while a viewer holds it, and when
/// the last one leaves it is dropped and the memory given back to the system.
#[derive(Default)]
pub struct StoredReplays {
    live: std::sync::Mutex<std::collections::HashMap<JobId, std::sync::Weak<Replay>>>,
}

impl StoredReplays {
    /// `job`'s replay, shared with its other viewers now; loaded by the first one that needs it.
    fn entry(&self, job: &crate::store::Job) -> Arc<Replay> {
        let stamp = stamp(job);
        let mut live = self.live.lock().expect("replays lock");
        if let Some(replay) = live.get(&job.id).and_then(std::sync::Weak::upgrade) {
            if replay.stamp == stamp {
                return replay;
            }
        }
        live.retain(|_, r| r.strong_count() > 0);
        let replay = Arc::new(Replay {
            stamp,
            events: tokio::sync::OnceCell::new(),
        });
        live.insert(job.id, Arc::downgrade(&replay));
        replay
    }

    /// A viewer is done with `replay`. The last one out drops it and asks the allocator to give the
    /// pages back to the system (otherwise a burst of viewers leaves the process that much larger).
    fn leave(&self, replay: Arc<Replay>) {
        let id = replay.stamp.0;
        let last = {
            let mut live = self.live.lock().expect("replays lock");
            let last = Arc::strong_count(&replay) == 1;
            if last && live.get(&id).is_some_and(|w| w.as_ptr() == Arc::as_ptr(&replay)) {
                live.remove(&id);
            }
            drop(replay);
            last
        };
        if last {
            give_back_memory();
        }
    }
}

/// Returns the allocator's free pages to the system (glibc keeps them otherwise).
fn give_back_memory() {
    // SAFETY: malloc_trim only releases free memory; it is thread-safe.
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    unsafe {
        libc::malloc_trim(0);
    }
}
