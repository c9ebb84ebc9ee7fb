//! `GET /api/envs` and `GET /api/envs/{id}`: what the playground's env picker and hyperparameter
//! form need — each env's description, spaces and presets, and every hyperparameter's range and
//! help text. It never changes while the server runs, so it is computed once at start-up.

use axum::extract::State;
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use axum::Router;
use serde::Serialize;

use crate::rl::env::{self, EnvError, MakeOptions};
use crate::rl::ppo::config::{ParamHelp, PARAMS};
use crate::rl::ppo::{preset, PpoConfig, Preset};
use crate::rl::space::Space;
use crate::web::error::ApiError;
use crate::web::extract::{Json, Path};
use crate::web::state::AppState;

/// The routes of this module, to be nested under `/api`.
pub fn routes() -> Router<AppState> {
    Router::new().route("/envs", get(list)).route("/envs/{id}", get(show))
}

/// One env as the API shows it.
#[derive(Clone, Debug, Serialize)]
pub struct EnvInfo {
    pub id: &'static str,
    /// One paragraph, in Portuguese.
    pub description: &'static str,
    pub max_episode_steps: u32,
    pub reward_threshold: Option<f64>,
    pub observation_space: Space,
    pub action_space: Space,
    pub presets: Presets,
    /// The hyperparameters a student can set: name, min, max, integer, help.
    pub hyperparameters: &'static [ParamHelp],
}

/// The hyperparameters of each preset for one env, named as in SB3.
#[derive(Clone, Debug, Serialize)]
pub struct Presets {
    pub course: PpoConfig,
    pub tuned: PpoConfig,
}

/// `GET /api/envs`'s body.
#[derive(Clone, Debug, Serialize)]
pub struct EnvList<'a> {
    pub envs: &'a [EnvInfo],
}

/// Every registered env with its spaces and presets, in the registry's order.
#[derive(Clone, Debug)]
pub struct EnvCatalog {
    envs: Vec<EnvInfo>,
}

impl EnvCatalog {
    /// Builds each registered env once (with default options) to read its spaces.
    pub fn build() -> Result<Self, EnvError> {
        let envs = env::registry()
            .iter()
            .map(|spec| {
                let e = env::make(spec.id, &MakeOptions::default())?;
                Ok(EnvInfo {
                    id: spec.id,
                    description: spec.description,
                    max_episode_steps: spec.max_episode_steps,
                    reward_threshold: spec.reward_threshold,
                    observation_space: e.observation_space().clone(),
                    action_space: e.action_space().clone(),
                    presets: Presets {
                        course: preset(Preset::Course, spec.id),
                        tuned: preset(Preset::Tuned, spec.id),
                    },
                    hyperparameters: PARAMS,
                })
            })
            .collect::<Result<_, EnvError>>()?;
        Ok(Self { envs })
    }

    pub fn all(&self) -> &[EnvInfo] {
        &self.envs
    }

    /// The env `id`, or the registry's `UnknownEnv` error listing the ids that exist.
    pub fn get(&self, id: &str) -> Result<&EnvInfo, EnvError> {
        match self.envs.iter().find(|e| e.id == id) {
            Some(e) => Ok(e),
            None => Err(env::spec(id).err().unwrap_or_else(|| {
                EnvError::UnknownEnv(
                    id.to_string(),
                    self.envs.iter().map(|e| e.id).collect::<Vec<_>>().join(", "),
                )
            })),
        }
    }
}

async fn list(State(state): State<AppState>) -> Response {
    Json(EnvList { envs: state.envs.all() }).into_response()
}

async fn show(State(state): State<AppState>, Path(id): Path<String>) -> Result<Response, ApiError> {
    Ok(Json(state.envs.get(&id)?).into_response())
}
