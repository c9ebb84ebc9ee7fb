//! The HTTP routes, one module per resource.

pub mod artifacts;
pub mod envs;
pub mod evaluations;
pub mod health;
pub mod jobs;
pub mod pages;
pub mod progress;
pub mod sessions;
pub mod stream;
