//! The HTTP routes, one module per resource.

pub mod envs;
pub mod health;
pub mod jobs;
