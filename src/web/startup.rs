//! Start-up: bind the listener, create the data directory, build the router, serve until told to
//! stop. `Application::build` binds before serving so that a caller (a test) can ask for port 0
//! and read the port it got.

use std::future::Future;
use std::io;
use std::net::SocketAddr;
use std::path::PathBuf;

use axum::routing::get;
use axum::Router;
use tokio::net::TcpListener;
use tower_http::trace::TraceLayer;

use super::configuration::Settings;
use super::error::{api_method_not_allowed, api_not_found};
use super::routes;
use super::state::AppState;
use crate::rl::env::EnvError;

/// Why the server could not start, worded for the terminal.
#[derive(Debug, thiserror::Error)]
pub enum StartupError {
    #[error("não foi possível criar o diretório de dados {}: {source}", path.display())]
    DataDir { path: PathBuf, source: io::Error },
    #[error("não foi possível escutar em {addr}: {source}{}", bind_hint(source))]
    Bind { addr: SocketAddr, source: io::Error },
    #[error("não foi possível preparar os ambientes: {0}")]
    Env(#[from] EnvError),
    #[error("não foi possível abrir o banco de dados: {0}")]
    Store(#[from] crate::store::StoreError),
    #[error("lição com erro em {0}")]
    Course(#[from] crate::course::CourseError),
    #[error("{0}")]
    Engine(#[from] crate::engine::EngineError),
    #[error("o motor distribuído em {url} não respondeu em {} s; ele está rodando (nats-server -js)? Sem --engine, os treinos rodam nesta máquina", ENGINE_CONNECT_TIMEOUT.as_secs())]
    EngineTimeout { url: String },
}

/// How long the web node waits for the engine at start-up before it gives up with a message.
const ENGINE_CONNECT_TIMEOUT: std::time::Duration = std::time::Duration::from_secs(30);

fn bind_hint(e: &io::Error) -> &'static str {
    match e.kind() {
        io::ErrorKind::AddrInUse => {
            " — a porta já está em uso (outro Reforço aberto?); escolha outra com --addr ou REFORCO_ADDR"
        }
        io::ErrorKind::AddrNotAvailable => " — este endereço IP não pertence a este computador",
        io::ErrorKind::PermissionDenied => " — portas abaixo de 1024 exigem privilégios; use, por exemplo, a 8080",
        _ => "",
    }
}

/// Connections the kernel holds for `accept`: a burst of clients (a flood, or a class opening the
/// page at once) waits there instead of having its handshakes dropped (and retried a second later).
const LISTEN_BACKLOG: u32 = 4096;

fn listen(addr: SocketAddr) -> io::Result<TcpListener> {
    let socket = match addr {
        SocketAddr::V4(_) => tokio::net::TcpSocket::new_v4()?,
        SocketAddr::V6(_) => tokio::net::TcpSocket::new_v6()?,
    };
    socket.set_reuseaddr(true)?;
    socket.bind(addr)?;
    socket.listen(LISTEN_BACKLOG)
}

/// A bound, not yet serving, Reforço server.
pub struct Application {
    listener: TcpListener,
    local_addr: SocketAddr,
    state: AppState,
}

impl Application {
    /// Creates the data directory, prepares the state and binds `settings.addr`.
    pub async fn build(mut settings: Settings) -> Result<Self, StartupError> {
        std::fs::create_dir_all(&settings.data_dir).map_err(|source| StartupError::DataDir {
            path: settings.data_dir.clone(),
            source,
        })?;
        let addr = settings.addr;
        let program = match settings.sandbox_program.clone() {
            Some(p) => p,
            None => std::env::current_exe().map_err(|source| StartupError::DataDir {
                path: PathBuf::from("reforco"),
                source,
            })?,
        };
        crate::sandbox::install(program);
        settings.connections.max_total = super::connections::fit_to_descriptors(settings.connections.max_total);
        let engine = match settings.engine.clone() {
            Some(url) => Some(
                tokio::time::timeout(
                    ENGINE_CONNECT_TIMEOUT,
                    crate::engine::Engine::connect(&url, &settings.engine_auth, "reforco web"),
                )
                .await
                .map_err(|_| StartupError::EngineTimeout { url })??,
            ),
            None => None,
        };
        // Bound first: the links the server writes (certificates, badges) name the port it really has.
        let listener = listen(addr).map_err(|source| StartupError::Bind { addr, source })?;
        let local_addr = listener
            .local_addr()
            .map_err(|source| StartupError::Bind { addr, source })?;
        let state = AppState::new(settings, engine, local_addr)?;
        // Before any request can queue a new job, so that the interrupted ones keep their places.
        if state.settings.resume_on_start {
            state.jobs.resume_interrupted_at_start().await;
        }
        Ok(Self {
            listener,
            local_addr,
            state,
        })
    }

    /// The address actually bound (the real port when `settings.addr` had port 0).
    pub fn local_addr(&self) -> SocketAddr {
        self.local_addr
    }

    pub fn port(&self) -> u16 {
        self.local_addr.port()
    }

    /// The URL to open in a browser, e.g. `http://127.0.0.1:8080`. When bound to every interface
    /// (`0.0.0.0` or `::`), the URL names this machine's loopback address.
    pub fn url(&self) -> String {
        let mut addr = self.local_addr;
        if addr.ip().is_unspecified() {
            addr.set_ip(match addr {
                SocketAddr::V4(_) => std::net::Ipv4Addr::LOCALHOST.into(),
                SocketAddr::V6(_) => std::net::Ipv6Addr::LOCALHOST.into(),
            });
        }
        format!("http://{addr}")
    }

    pub fn state(&self) -> &AppState {
        &self.state
    }

    /// Serves until `shutdown` completes, then lets in-flight requests finish.
    pub async fn run_until_stopped(self, shutdown: impl Future<Output = ()> + Send + 'static) -> io::Result<()> {
        tracing::info!(addr = %self.local_addr, data_dir = %self.state.settings.data_dir.display(),
            workers = self.state.settings.workers, "serving");
        let jobs = self.state.jobs.clone();
        let closing = jobs.clone();
        let shutdown = async move {
            shutdown.await;
            closing.begin_closing();
        };
        let limits = self.state.settings.connections.clone();
        let served = super::connections::serve(self.listener, router(self.state), &limits, shutdown).await;
        // Running jobs checkpoint and end `interrupted`; the writer stores everything first.
        let _ = tokio::task::spawn_blocking(move || jobs.shutdown()).await;
        served
    }
}

/// Every route of the server, with its state. Tests can drive it with `tower::ServiceExt::oneshot`.
pub fn router(state: AppState) -> Router {
    let api = Router::new()
        .merge(routes::envs::routes())
        .merge(routes::scripts::routes())
        .merge(routes::jobs::routes())
        .merge(routes::artifacts::routes())
        .merge(routes::evaluations::routes())
        .merge(routes::experiments::routes())
        .merge(routes::stream::routes())
        .merge(routes::sessions::routes())
        .merge(routes::progress::routes())
        .merge(routes::students::routes())
        .merge(routes::checklist::routes())
        .merge(routes::certificates::routes())
        .merge(routes::instructor::routes())
        .merge(routes::uploads::routes())
        .merge(super::openapi::routes())
        .fallback(api_not_found)
        .method_not_allowed_fallback(api_method_not_allowed)
        .layer(axum::middleware::from_fn(super::security::no_store_when_personal));
    let router = Router::new()
        .route("/healthz", get(routes::health::healthz))
        .nest("/api", api)
        .merge(routes::pages::routes())
        .fallback(routes::pages::not_found);
    super::security::header_layers()
        .into_iter()
        .fold(router, Router::layer)
        .layer(TraceLayer::new_for_http())
        .with_state(state)
}

/// Completes on Ctrl-C or, on Unix, SIGTERM: the signal for a graceful shutdown.
pub async fn shutdown_signal() {
    let ctrl_c = async {
        if let Err(error) = tokio::signal::ctrl_c().await {
            tracing::error!(%error, "cannot listen for Ctrl-C");
            std::future::pending::<()>().await;
        }
    };
    #[cfg(unix)]
    let terminate = async {
        match tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()) {
            Ok(mut s) => {
                s.recv().await;
            }
            Err(error) => {
                tracing::error!(%error, "cannot listen for SIGTERM");
                std::future::pending::<()>().await;
            }
        }
    };
    #[cfg(not(unix))]
    let terminate = std::future::pending::<()>();
    tokio::select! {
        () = ctrl_c => tracing::info!("Ctrl-C received, shutting down"),
        () = terminate => tracing::info!("SIGTERM received, shutting down"),
    }
}
