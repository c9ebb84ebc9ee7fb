//! `GET /api/envs` and `GET /api/envs/{id}`: what the playground's env picker and hyperparameter
//! form need — each env's description, spaces and presets, and every hyperparameter's range and
//! help text. The built-in envs never change while the server runs, so they are computed once at
//! start-up; a student's script envs are built when asked for.

use std::borrow::Cow;

use axum::extract::State;
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use axum::Router;
use serde::Serialize;

use crate::course::scripts::parse_env_id;
use crate::rl::baselines::baselines_for;
use crate::rl::env::check::{check_env, CheckReport, Finding};
use crate::rl::env::{self, Env, EnvError, EnvLayout, MakeOptions};
use crate::rl::ppo::config::{quick_timesteps, ParamHelp, PARAMS};
use crate::rl::ppo::{preset, PpoConfig, Preset};
use crate::rl::script::ScriptKind;
use crate::rl::space::Space;
use crate::web::auth::MaybeStudent;
use crate::web::error::{ApiError, ErrorBody};
use crate::web::extract::{Json, Path};
use crate::web::scripts;
use crate::web::state::AppState;

/// The routes of this module, to be nested under `/api`.
pub fn routes() -> Router<AppState> {
    Router::new()
        .route("/envs", get(list))
        .route("/envs/{id}", get(show))
        .route("/envs/{id}/check", get(check))
}

/// One env as the API shows it.
#[derive(Clone, Debug, Serialize, utoipa::ToSchema)]
pub struct EnvInfo {
    #[schema(value_type = String, example = "CartPole-v1")]
    pub id: Cow<'static, str>,
    /// One paragraph, in Portuguese.
    #[schema(value_type = String)]
    pub description: Cow<'static, str>,
    /// The script a student's env runs (`meu/<name>-v<version>`); absent for the built-in envs.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub script: Option<ScriptRef>,
    /// Gymnasium's `TimeLimit`: an episode is truncated after this many steps.
    pub max_episode_steps: u32,
    /// The mean return at which the env counts as solved (Gymnasium's), where there is one.
    pub reward_threshold: Option<f64>,
    /// As in Gymnasium: `{"type": "Discrete", "n": 2}` (actions `0..n`) or `{"type": "Box", "low": [...],
    /// "high": [...], "shape": [...]}` (float32 bounds, flattened row-major).
    #[schema(value_type = Object, example = json!({"type": "Box", "low": [-4.8, -3.4028235e38, -0.41887903,
        -3.4028235e38], "high": [4.8, 3.4028235e38, 0.41887903, 3.4028235e38], "shape": [4]}))]
    pub observation_space: Space,
    /// As `observation_space`.
    #[schema(value_type = Object, example = json!({"type": "Discrete", "n": 2}))]
    pub action_space: Space,
    pub presets: Presets,
    /// Steps a quick run of the `tuned` preset takes to drive well.
    pub quick_timesteps: u64,
    /// What every number of the observation and the action means (symbol, label, unit, bounds), the seconds
    /// of simulated time per step (`dt`), how the pages draw the env (`view`: `cartpole` or `robot`), and the
    /// limits its texts quote. The pages read the env from here and keep no copy.
    #[schema(value_type = Object)]
    pub layout: EnvLayout,
    /// The controllers that can drive this env (`random` first), for `/compare` and sessions.
    pub baselines: Vec<&'static str>,
    /// The hyperparameters a student can set: name, min, max, integer, help.
    #[schema(value_type = Vec<crate::web::openapi::ParamHelp>)]
    pub hyperparameters: &'static [ParamHelp],
}

/// Which version of which of the student's scripts an env runs.
#[derive(Clone, Debug, Serialize, utoipa::ToSchema)]
pub struct ScriptRef {
    pub name: String,
    pub version: u32,
    pub kind: ScriptKind,
}

impl EnvInfo {
    /// What the API says of `env` (built), registered as `id` with `TimeLimit` `max_episode_steps`.
    pub fn of(
        id: Cow<'static, str>,
        description: Cow<'static, str>,
        env: &dyn Env,
        max_episode_steps: u32,
        reward_threshold: Option<f64>,
        script: Option<ScriptRef>,
    ) -> EnvInfo {
        EnvInfo {
            presets: Presets {
                course: preset(Preset::Course, &id),
                tuned: preset(Preset::Tuned, &id),
            },
            quick_timesteps: quick_timesteps(&id),
            baselines: baselines_for(&id),
            id,
            description,
            script,
            max_episode_steps,
            reward_threshold,
            observation_space: env.observation_space().clone(),
            action_space: env.action_space().clone(),
            layout: env.layout(),
            hyperparameters: PARAMS,
        }
    }
}

/// The hyperparameters of each preset for one env, named as in SB3: `learning_rate` and `clip_range` are a
/// number or `{"linear": v}`; `clip_range_vf` and `target_kl` may be `null`.
#[derive(Clone, Debug, Serialize, utoipa::ToSchema)]
pub struct Presets {
    /// The module's values (SB3's defaults): `learning_rate=3e-4, n_steps=2048, batch_size=64, n_epochs=10,
    /// gamma=0.99, gae_lambda=0.95, clip_range=0.2`, one env, seed 0.
    #[schema(value_type = Object)]
    pub course: PpoConfig,
    /// Values known to work for the env (CartPole: rl-baselines3-zoo's).
    #[schema(value_type = Object)]
    pub tuned: PpoConfig,
}

/// `GET /api/envs`'s body.
#[derive(Clone, Debug, Serialize, utoipa::ToSchema)]
pub struct EnvList {
    pub envs: Vec<EnvInfo>,
}

/// Every registered env with its spaces and presets, in the registry's order.
#[derive(Clone, Debug)]
pub struct EnvCatalog {
    envs: Vec<EnvInfo>,
    /// `check_env`'s report of each env, in the same order.
    checks: Vec<CheckView>,
}

/// `GET /api/envs/{id}/check`'s body: the report, and the same as text (what the CLI prints).
#[derive(Clone, Debug, Serialize, utoipa::ToSchema)]
pub struct CheckView {
    pub env_id: String,
    /// `{"check", "message", "location"?}`: problems that break training or hide bugs
    /// (`location`, the line and column in a script env's code, when the problem was raised there).
    #[schema(value_type = Vec<Object>)]
    pub errors: Vec<Finding>,
    /// `{"check", "message", "location"?}`: things that work but are likely to hurt learning.
    #[schema(value_type = Vec<Object>)]
    pub warnings: Vec<Finding>,
    /// Codes of the checks that found nothing, in the order they ran.
    pub passed: Vec<String>,
    /// One line per check, in Portuguese, then the verdict (what `reforco check-env` prints).
    pub text: String,
}

impl From<CheckReport> for CheckView {
    fn from(report: CheckReport) -> Self {
        CheckView {
            text: report.to_text(),
            env_id: report.env_id,
            errors: report.errors,
            warnings: report.warnings,
            passed: report.passed,
        }
    }
}

impl EnvCatalog {
    /// Builds each registered env once (with default options) to read its spaces, and runs the
    /// env checker on it (deterministic, a few hundred steps).
    pub fn build() -> Result<Self, EnvError> {
        let (envs, checks) = env::registry()
            .iter()
            .map(|spec| {
                let mut e = env::make(spec.id, &MakeOptions::default())?;
                let info = EnvInfo::of(
                    spec.id.into(),
                    spec.description.into(),
                    e.as_ref(),
                    spec.max_episode_steps,
                    spec.reward_threshold,
                    None,
                );
                Ok((info, CheckView::from(check_env(e.as_mut()))))
            })
            .collect::<Result<Vec<_>, EnvError>>()?
            .into_iter()
            .unzip();
        Ok(Self { envs, checks })
    }

    /// The checker's report for the env `id`.
    pub fn check(&self, id: &str) -> Result<&CheckView, EnvError> {
        let info = self.get(id)?;
        let i = self.envs.iter().position(|e| e.id == info.id).expect("found by get");
        Ok(&self.checks[i])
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
                    self.envs.iter().map(|e| e.id.as_ref()).collect::<Vec<_>>().join(", "),
                )
            })),
        }
    }
}

/// List the envs
///
/// Every registered env with its spaces, presets and hyperparameter ranges, in the registry's order;
/// for a signed-in student, then their own script envs (`script` says which version): the newest
/// version of each script that builds, and every version they trained on.
#[utoipa::path(
    get,
    path = "/api/envs",
    tag = "envs",
    operation_id = "list_envs",
    security((), ("session" = []), ("bearer" = [])),
    responses((status = 200, description = "The env catalogue.", body = EnvList)),
)]
async fn list(State(state): State<AppState>, student: MaybeStudent) -> Result<Response, ApiError> {
    let mut envs = state.envs.all().to_vec();
    if let MaybeStudent(Some(student)) = student {
        envs.extend(scripts::env_infos(&state.jobs, &student.owner).await?);
    }
    Ok(Json(EnvList { envs }).into_response())
}

/// Read one env
#[utoipa::path(
    get,
    path = "/api/envs/{id}",
    tag = "envs",
    operation_id = "get_env",
    security((), ("session" = []), ("bearer" = [])),
    params(("id" = String, Path, description = "The env id: a built-in one, or a signed-in student's \
        `meu/<name>-v<version>`.", example = "CartPole-v1")),
    responses(
        (status = 200, description = "The env.", body = EnvInfo),
        (status = 404, description = "`unknown_env` (`field`: `env`); the message lists the env ids.",
            body = ErrorBody),
        (status = 422, description = "`script_error`: the student's script env does not build.", body = ErrorBody),
    )
)]
async fn show(
    State(state): State<AppState>,
    student: MaybeStudent,
    Path(id): Path<String>,
) -> Result<Response, ApiError> {
    match (parse_env_id(&id), student) {
        (Some(_), MaybeStudent(Some(student))) => {
            Ok(Json(scripts::env_info(&state.jobs, &student.owner, &id).await?).into_response())
        }
        _ => Ok(Json(state.envs.get(&id)?).into_response()),
    }
}

/// Check an env
///
/// The env checker's report (as the CLI's `check-env` and SB3's `check_env`): the checks that passed, the
/// warnings and the errors, each with a message for the student, and the same as text.
#[utoipa::path(
    get,
    path = "/api/envs/{id}/check",
    tag = "envs",
    operation_id = "check_env",
    params(("id" = String, Path, description = "The env id.", example = "ReachGoal-v0")),
    responses(
        (status = 200, description = "The report.", body = CheckView),
        (status = 404, description = "`unknown_env` (`field`: `env`).", body = ErrorBody),
    )
)]
async fn check(State(state): State<AppState>, Path(id): Path<String>) -> Result<Response, ApiError> {
    Ok(Json(state.envs.check(&id)?).into_response())
}
