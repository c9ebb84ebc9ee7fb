//! The HTTP routes, one module per resource.

pub mod envs;
pub mod health;
