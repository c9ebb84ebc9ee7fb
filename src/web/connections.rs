//! The accept loop: HTTP/1.1 connections (websockets upgrade from them) with the limits that keep a
//! flood of slow or idle clients from taking the server down with it.
//!
//! - **Header-read timeout.** A client has [`ConnectionLimits::header_read_timeout`] to send a
//!   request's headers, from the moment it connects and again after each response on a kept-alive
//!   connection: a client that trickles its headers, or that opens a connection and sends nothing,
//!   is cut off, and so is an idle keep-alive connection.
//! - **Caps.** At most [`ConnectionLimits::max_per_ip`] connections per client address and
//!   [`ConnectionLimits::max_total`] in all (websockets included: a slot goes with the socket, not
//!   with the request that opened it). A connection over a cap is answered `503` with
//!   `Retry-After` and closed at once, without a task, a buffer or a timer: a flood from one
//!   address costs the others nothing but the accept. When a flood from many addresses fills the
//!   total, an address that holds fewer than [`FEW`] connections still gets in, on a further
//!   [`OVERFLOW`] slots kept for them: a student opening the page is not locked out by the flood.
//! - **Descriptors.** At start-up the soft limit of open files is raised to the hard one, and the
//!   total cap is kept below it, so that `accept` never fails with "too many open files" and the
//!   store and the jobs always have descriptors left.
//!
//! A request body its handler left unread is read to its end or ends the connection
//! ([`super::leftover`]). Websockets have their own bounds once upgraded (a write timeout and pings, in `routes::stream`).

use std::collections::HashMap;
use std::convert::Infallible;
use std::future::Future;
use std::io;
use std::net::{IpAddr, SocketAddr};
use std::pin::Pin;
use std::sync::{Arc, Mutex};
use std::task::{Context, Poll};
use std::time::Duration;

use axum::extract::ConnectInfo;
use axum::Router;
use hyper_util::rt::{TokioExecutor, TokioIo, TokioTimer};
use hyper_util::server::conn::auto;
use hyper_util::server::graceful::GracefulShutdown;
use tokio::io::{AsyncRead, AsyncWrite, ReadBuf};
use tokio::net::{TcpListener, TcpStream};
use tokio::sync::{OwnedSemaphorePermit, Semaphore};

use super::leftover;

/// How many connections the server holds, and for how long a silent one.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct ConnectionLimits {
    /// Open connections over all clients (lowered to fit the process's descriptor limit).
    pub max_total: usize,
    /// Open connections from one IP address. A classroom behind one NAT address shares it: each
    /// browser keeps about six connections and a websocket per job it watches.
    pub max_per_ip: usize,
    /// Time to send a request's headers, and the longest a kept-alive connection may sit idle.
    pub header_read_timeout: Duration,
}

pub const DEFAULT_MAX_CONNECTIONS: usize = 4096;
pub const DEFAULT_MAX_CONNECTIONS_PER_IP: usize = 512;
pub const DEFAULT_HEADER_READ_TIMEOUT: Duration = Duration::from_secs(10);

/// An address holding fewer connections than this is a visitor, not a flood.
pub const FEW: usize = 8;
/// Slots past the total for visitors while the total is full.
pub const OVERFLOW: usize = 256;

/// Descriptors kept for everything but client connections: SQLite, models, checkpoints, logs.
const RESERVED_DESCRIPTORS: u64 = 256;

/// How long in-flight requests may take to finish once shutdown begins.
const GRACE: Duration = Duration::from_secs(10);

impl Default for ConnectionLimits {
    fn default() -> Self {
        ConnectionLimits {
            max_total: DEFAULT_MAX_CONNECTIONS,
            max_per_ip: DEFAULT_MAX_CONNECTIONS_PER_IP,
            header_read_timeout: DEFAULT_HEADER_READ_TIMEOUT,
        }
    }
}

/// What a refused connection is told before it is closed.
const REFUSED: &[u8] =
    b"HTTP/1.1 503 Service Unavailable\r\nRetry-After: 5\r\nContent-Type: text/plain; charset=utf-8\r\n\
Content-Length: 62\r\nConnection: close\r\n\r\nconexoes demais deste endereco; tente de novo em 5 segundos.\r\n";

/// Raises the soft limit of open files to the hard limit and returns how many connections fit
/// under it (`wanted` at most).
pub fn fit_to_descriptors(wanted: usize) -> usize {
    let mut lim = libc::rlimit {
        rlim_cur: 0,
        rlim_max: 0,
    };
    // SAFETY: getrlimit/setrlimit only read and write the struct passed to them.
    let soft = unsafe {
        if libc::getrlimit(libc::RLIMIT_NOFILE, &mut lim) != 0 {
            return wanted;
        }
        if lim.rlim_cur < lim.rlim_max {
            let raised = libc::rlimit {
                rlim_cur: lim.rlim_max,
                rlim_max: lim.rlim_max,
            };
            if libc::setrlimit(libc::RLIMIT_NOFILE, &raised) == 0 {
                lim.rlim_cur = lim.rlim_max;
            }
        }
        lim.rlim_cur
    };
    let room = soft.saturating_sub(RESERVED_DESCRIPTORS + OVERFLOW as u64).max(16);
    wanted.min(usize::try_from(room).unwrap_or(usize::MAX))
}

/// Who holds how many connections.
#[derive(Clone)]
struct Slots {
    total: Arc<Semaphore>,
    overflow: Arc<Semaphore>,
    per_ip: Arc<Mutex<HashMap<IpAddr, usize>>>,
    max_per_ip: usize,
}

/// One connection's place under both caps, given back when the socket is dropped.
struct Slot {
    _total: OwnedSemaphorePermit,
    ip: IpAddr,
    per_ip: Arc<Mutex<HashMap<IpAddr, usize>>>,
}

impl Slots {
    fn take(&self, ip: IpAddr) -> Option<Slot> {
        let mut per_ip = self.per_ip.lock().expect("connections lock");
        let held = per_ip.entry(ip).or_default();
        if *held >= self.max_per_ip {
            if *held == 0 {
                per_ip.remove(&ip);
            }
            return None;
        }
        let total = match self.total.clone().try_acquire_owned() {
            Ok(p) => p,
            Err(_) if *held < FEW => match self.overflow.clone().try_acquire_owned() {
                Ok(p) => p,
                Err(_) => {
                    if *held == 0 {
                        per_ip.remove(&ip);
                    }
                    return None;
                }
            },
            Err(_) => return None,
        };
        *held += 1;
        Some(Slot {
            _total: total,
            ip,
            per_ip: self.per_ip.clone(),
        })
    }
}

impl Drop for Slot {
    fn drop(&mut self) {
        let mut per_ip = self.per_ip.lock().expect("connections lock");
        if let Some(held) = per_ip.get_mut(&self.ip) {
            *held -= 1;
            if *held == 0 {
                per_ip.remove(&self.ip);
            }
        }
    }
}

/// A client's socket with its slot: wherever the socket goes (an upgraded websocket too), the
/// slot goes with it.
struct Counted {
    stream: TcpStream,
    _slot: Slot,
}

impl AsyncRead for Counted {
    fn poll_read(mut self: Pin<&mut Self>, cx: &mut Context<'_>, buf: &mut ReadBuf<'_>) -> Poll<io::Result<()>> {
        Pin::new(&mut self.stream).poll_read(cx, buf)
    }
}

impl AsyncWrite for Counted {
    fn poll_write(mut self: Pin<&mut Self>, cx: &mut Context<'_>, buf: &[u8]) -> Poll<io::Result<usize>> {
        Pin::new(&mut self.stream).poll_write(cx, buf)
    }
    fn poll_flush(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        Pin::new(&mut self.stream).poll_flush(cx)
    }
    fn poll_shutdown(mut self: Pin<&mut Self>, cx: &mut Context<'_>) -> Poll<io::Result<()>> {
        Pin::new(&mut self.stream).poll_shutdown(cx)
    }
    fn poll_write_vectored(
        mut self: Pin<&mut Self>,
        cx: &mut Context<'_>,
        bufs: &[io::IoSlice<'_>],
    ) -> Poll<io::Result<usize>> {
        Pin::new(&mut self.stream).poll_write_vectored(cx, bufs)
    }
    fn is_write_vectored(&self) -> bool {
        self.stream.is_write_vectored()
    }
}

/// Serves `router` on `listener` within `limits` until `shutdown` completes, then gives in-flight
/// requests [`GRACE`] to finish. Handlers can read the client's address as `ConnectInfo<SocketAddr>`.
pub async fn serve(
    listener: TcpListener,
    router: Router,
    limits: &ConnectionLimits,
    shutdown: impl Future<Output = ()> + Send + 'static,
) -> io::Result<()> {
    let slots = Slots {
        total: Arc::new(Semaphore::new(limits.max_total)),
        overflow: Arc::new(Semaphore::new(OVERFLOW)),
        per_ip: Arc::default(),
        max_per_ip: limits.max_per_ip,
    };
    let graceful = GracefulShutdown::new();
    let header_read_timeout = limits.header_read_timeout;
    tokio::pin!(shutdown);
    loop {
        let (stream, peer) = tokio::select! {
            accepted = listener.accept() => match accepted {
                Ok(a) => a,
                Err(error) => {
                    // Out of descriptors or memory for a moment: the backlog waits, nothing is lost.
                    tracing::warn!(%error, "accept failed");
                    tokio::time::sleep(Duration::from_millis(50)).await;
                    continue;
                }
            },
            () = &mut shutdown => break,
        };
        let Some(slot) = slots.take(peer.ip()) else {
            // One try, no waiting: a client that does not read this is closed all the same.
            let _ = stream.try_write(REFUSED);
            continue;
        };
        let _ = stream.set_nodelay(true);
        let io = TokioIo::new(Counted { stream, _slot: slot });
        let router = router.clone();
        let service = hyper::service::service_fn(move |request: hyper::Request<hyper::body::Incoming>| {
            let (mut parts, body) = request.into_parts();
            parts.extensions.insert(ConnectInfo::<SocketAddr>(peer));
            let (body, leftover) = leftover::track(body);
            let answer = tower::ServiceExt::oneshot(router.clone(), axum::extract::Request::from_parts(parts, body));
            async move {
                let mut response = answer.await?;
                leftover.settle(&mut response).await;
                Ok::<_, Infallible>(response)
            }
        });
        let mut builder = auto::Builder::new(TokioExecutor::new()).http1_only();
        builder
            .http1()
            .timer(TokioTimer::new())
            .header_read_timeout(header_read_timeout);
        let connection = graceful.watch(builder.serve_connection_with_upgrades(io, service).into_owned());
        tokio::spawn(async move {
            if let Err(error) = connection.await {
                tracing::debug!(%peer, %error, "connection ended with an error");
            }
        });
    }
    drop(listener);
    if tokio::time::timeout(GRACE, graceful.shutdown()).await.is_err() {
        tracing::warn!("some requests were still running {GRACE:?} after shutdown began");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn slots_cap_each_address_and_the_total_and_come_back() {
        let slots = Slots {
            total: Arc::new(Semaphore::new(3)),
            overflow: Arc::new(Semaphore::new(1)),
            per_ip: Arc::default(),
            max_per_ip: 2,
        };
        let a: IpAddr = "10.0.0.1".parse().unwrap();
        let b: IpAddr = "10.0.0.2".parse().unwrap();
        let c: IpAddr = "10.0.0.3".parse().unwrap();
        let a1 = slots.take(a).unwrap();
        let _a2 = slots.take(a).unwrap();
        assert!(slots.take(a).is_none(), "a third from the same address");
        let _b1 = slots.take(b).unwrap();
        // The total is full: a new address still gets one of the overflow slots, once.
        let c1 = slots.take(c).expect("a visitor gets in past a full total");
        let d: IpAddr = "10.0.0.4".parse().unwrap();
        assert!(slots.take(d).is_none(), "the overflow is full too");
        assert!(
            !slots.per_ip.lock().unwrap().contains_key(&d),
            "a refused address leaves no entry"
        );
        drop(c1);
        drop(a1);
        assert!(slots.take(c).is_some(), "a slot comes back when its socket goes");
        assert_eq!(slots.per_ip.lock().unwrap().get(&a), Some(&1));
    }

    #[test]
    fn the_refusal_is_a_complete_response() {
        let text = std::str::from_utf8(REFUSED).unwrap();
        let (head, body) = text.split_once("\r\n\r\n").unwrap();
        let length: usize = head
            .lines()
            .find_map(|l| l.strip_prefix("Content-Length: "))
            .unwrap()
            .parse()
            .unwrap();
        assert_eq!(body.len(), length);
    }
}
