//! The web layer: axum routes over the RL core (and, as they land, the store and the jobs).
//!
//! - [`configuration`]: [`Settings`] from flags, environment variables and defaults;
//! - [`startup`]: [`Application`] (bind, serve, graceful shutdown) and [`router`];
//! - [`connections`]: the accept loop, its timeouts and its caps per address and in all;
//! - [`state`]: [`AppState`], what handlers share;
//! - [`auth`]: who is asking, a `Student` or the `Instructor`, as extractors;
//! - [`error`]: [`ApiError`], the one JSON error of the API;
//! - [`extract`]: `Json`, `Path`, `Query` whose rejections are [`ApiError`]s, and `ClientIp`;
//! - [`rate_limit`]: 429s with `Retry-After` for joining, creating jobs, evaluating and grading;
//! - [`routes`]: one module per resource;
//! - [`openapi`]: the API's OpenAPI document, `GET /api/openapi.json`.

pub mod auth;
pub mod configuration;
pub mod connections;
pub mod error;
pub mod experiments;
pub mod extract;
pub mod grader;
pub mod jobs_service;
pub mod leftover;
pub mod openapi;
pub mod rate_limit;
pub mod routes;
pub mod scripts;
pub mod security;
pub mod sessions;
pub mod startup;
pub mod state;
pub mod widgets;

pub use configuration::{ServeArgs, Settings};
pub use error::ApiError;
pub use startup::{router, shutdown_signal, Application, StartupError};
pub use state::AppState;
