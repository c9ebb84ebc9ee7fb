//! The rest of a request body that its handler did not read: an upload answered 401 before it was
//! read, or 413 once it passed the limit.
//!
//! Left alone, hyper closes such a connection after the response without saying so in it. A client
//! that sends its next request on that connection sees the request fail ("connection closed before
//! message completed"), and a client still writing when the server closes may lose the response
//! too. So before the response goes out the rest is read and thrown away, up to [`DRAIN_BYTES`]
//! within [`DRAIN_TIME`], and the connection stays open. Past either bound, or when a handler still
//! holds the body, the response says `Connection: close`, and the client knows not to reuse it.

use std::future::poll_fn;
use std::pin::Pin;
use std::sync::{Arc, Mutex};
use std::task::{Context, Poll};
use std::time::Duration;

use axum::body::Body;
use axum::http::{header, HeaderValue};
use axum::response::Response;
use hyper::body::{Body as _, Bytes, Frame, Incoming, SizeHint};

/// The most of a body's rest read to keep its connection open: more than an upload's limit, so a
/// refused upload is read to its end and its 413 arrives.
pub const DRAIN_BYTES: u64 = 8 * 1024 * 1024;
/// The longest the response waits for the rest of the body.
pub const DRAIN_TIME: Duration = Duration::from_secs(5);

/// Where a request body is, seen from the connection.
enum State {
    /// The handler has it.
    Held,
    /// Read to its end.
    Read,
    /// Dropped before its end: what is left of it.
    Left(Incoming),
}

/// A request body that says, when dropped, whether it was read to its end.
struct Tracked {
    body: Option<Incoming>,
    state: Arc<Mutex<State>>,
}

/// What the connection must do about a request's body once its response is ready.
pub struct Leftover(Option<Arc<Mutex<State>>>);

/// Wraps a request's body (a request without one needs nothing).
pub fn track(body: Incoming) -> (Body, Leftover) {
    if body.is_end_stream() {
        return (Body::new(body), Leftover(None));
    }
    let state = Arc::new(Mutex::new(State::Held));
    let tracked = Tracked {
        body: Some(body),
        state: state.clone(),
    };
    (Body::new(tracked), Leftover(Some(state)))
}

impl Leftover {
    /// Reads the rest of the body, or marks `response` as the connection's last.
    pub async fn settle(self, response: &mut Response) {
        let Some(state) = self.0 else { return };
        let state = std::mem::replace(&mut *state.lock().expect("body state"), State::Read);
        let drained = match state {
            State::Read => true,
            State::Held => false,
            State::Left(rest) => drain(rest).await,
        };
        if !drained {
            response
                .headers_mut()
                .insert(header::CONNECTION, HeaderValue::from_static("close"));
        }
    }
}

/// Whether `rest` could be read to its end within the bounds.
async fn drain(mut rest: Incoming) -> bool {
    if rest.size_hint().lower() > DRAIN_BYTES {
        return false;
    }
    let read = async {
        let mut room = DRAIN_BYTES;
        while let Some(frame) = poll_fn(|cx| Pin::new(&mut rest).poll_frame(cx)).await {
            let Ok(frame) = frame else { return false };
            let len = frame.data_ref().map_or(0, |d| d.len() as u64);
            let Some(left) = room.checked_sub(len) else {
                return false;
            };
            room = left;
        }
        true
    };
    tokio::time::timeout(DRAIN_TIME, read).await.unwrap_or(false)
}

impl hyper::body::Body for Tracked {
    type Data = Bytes;
    type Error = hyper::Error;

    fn poll_frame(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<Option<Result<Frame<Bytes>, hyper::Error>>> {
        let Some(body) = self.body.as_mut() else {
            return Poll::Ready(None);
        };
        let polled = Pin::new(&mut *body).poll_frame(cx);
        if matches!(polled, Poll::Ready(None)) || body.is_end_stream() {
            self.body = None;
            *self.state.lock().expect("body state") = State::Read;
        }
        polled
    }

    fn is_end_stream(&self) -> bool {
        self.body.as_ref().is_none_or(|b| b.is_end_stream())
    }

    fn size_hint(&self) -> SizeHint {
        self.body
            .as_ref()
            .map_or_else(|| SizeHint::with_exact(0), |b| b.size_hint())
    }
}

impl Drop for Tracked {
    fn drop(&mut self) {
        if let Some(rest) = self.body.take() {
            *self.state.lock().expect("body state") = State::Left(rest);
        }
    }
}
