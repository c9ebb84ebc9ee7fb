//! What every handler can reach: the settings and the data computed once at start-up.
//! Cheap to clone (everything is behind `Arc`).

use std::sync::Arc;

use super::configuration::Settings;
use super::routes::envs::EnvCatalog;

#[derive(Clone)]
pub struct AppState {
    pub settings: Arc<Settings>,
    /// The envs, their spaces, presets and hyperparameter table (`GET /api/envs`).
    pub envs: Arc<EnvCatalog>,
}

impl AppState {
    /// The state for `settings`: builds each env once to read its spaces.
    pub fn new(settings: Settings) -> Result<Self, crate::rl::env::EnvError> {
        Ok(Self {
            settings: Arc::new(settings),
            envs: Arc::new(EnvCatalog::build()?),
        })
    }
}
