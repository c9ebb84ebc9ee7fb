//! The `Env` trait (Gymnasium's `gym.Env` contract), its error type, and the registry of envs.
//!
//! Gymnasium's two calls map to Rust as:
//! - `reset(seed, options) -> (obs, info)`: [`Env::reset`];
//! - `step(action) -> (obs, reward, terminated, truncated, info)`: [`Env::step`].
//!
//! The `*_into` forms write the observation into a caller's buffer and allocate nothing; vectorised
//! envs and the training loop use those.

mod cartpole;
pub mod check;
pub mod layout;
pub(crate) mod obstacle_avoid;
pub(crate) mod reach_goal;
mod registry;
mod time_limit;

pub use cartpole::CartPole;
pub use layout::EnvLayout;
pub use obstacle_avoid::{lidar_scan, Obstacle, ObstacleAvoid};
pub use reach_goal::{proportional_action, wrap_angle, Pose, ReachGoalV0, ReachGoalV1, DT, MAX_ANGULAR, MAX_LINEAR};
pub use registry::{make, registry, set_script_host, spec, EnvSpec, MakeOptions};
pub use time_limit::TimeLimit;

use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::space::{Action, Space};

/// What `reset` and `step` report beside the observation (Gymnasium's `info` dict), with the keys
/// our envs use typed. Every field is optional: an env reports what it knows.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Info {
    /// Whether the episode reached its goal (SB3's `info["is_success"]`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub is_success: Option<bool>,
    /// Distance from the robot to its goal, in metres.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub distance: Option<f64>,
    /// Whether the robot hit an obstacle on this step.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub collision: Option<bool>,
    /// Path length driven so far in this episode, in metres.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub path_length: Option<f64>,
}

/// The outcome of one step, without the observation (written to the caller's buffer).
#[derive(Clone, Debug, PartialEq)]
pub struct Transition {
    pub reward: f64,
    /// The episode ended inside the MDP (goal reached, pole fell, robot crashed).
    pub terminated: bool,
    /// The episode was cut from outside the MDP (time limit); the state could have gone on.
    pub truncated: bool,
    pub info: Info,
}

/// Gymnasium's `step` result, with the observation owned.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Step {
    pub obs: Vec<f32>,
    pub reward: f64,
    pub terminated: bool,
    pub truncated: bool,
    pub info: Info,
}

/// Errors from envs, worded for a student.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, thiserror::Error)]
pub enum EnvError {
    #[error("ação inválida para o ambiente {env}: {action}; o espaço de ações é {space}")]
    InvalidAction { env: String, action: String, space: String },
    #[error("ambiente desconhecido \"{0}\"; os disponíveis são: {1}")]
    UnknownEnv(String, String),
    #[error("opção inválida para {env}: {message}")]
    InvalidOption { env: String, message: String },
    #[error("step() chamado antes de reset() em {0}: chame reset() primeiro")]
    NotReset(String),
    /// A student's script failed (see [`crate::rl::script`]).
    #[error("{0}")]
    Script(crate::rl::script::ScriptError),
}

/// A reinforcement-learning environment with Gymnasium's contract.
///
/// `Send` so that a training job can own its envs on a worker thread.
pub trait Env: Send {
    /// The registry id, e.g. `CartPole-v1`.
    fn id(&self) -> &str;
    fn observation_space(&self) -> &Space;
    fn action_space(&self) -> &Space;

    /// Starts a new episode. With `Some(seed)`, the env's own RNG is re-seeded first, so the same
    /// seed gives the same initial state; with `None` it continues its current stream.
    /// `options` are env-specific (e.g. CartPole's `{"init_state": [x, x_dot, theta, theta_dot]}`).
    fn reset_into(&mut self, seed: Option<u64>, options: Option<&Value>, obs: &mut [f32]) -> Result<Info, EnvError>;

    /// Advances one step with `action`, writing the next observation into `obs`.
    fn step_into(&mut self, action: Action<'_>, obs: &mut [f32]) -> Result<Transition, EnvError>;

    /// A JSON picture of the current state for viewers (cart and pole, robot pose, goal, ...).
    fn render_state(&self) -> Value {
        Value::Null
    }

    /// What each number of the observation and the action means, and how pages draw the env.
    fn layout(&self) -> EnvLayout {
        layout::generic(self.observation_space(), self.action_space())
    }

    /// Why the last step ended the episode, in Portuguese (`None` while it goes on).
    fn end_reason(&self) -> Option<String> {
        None
    }

    /// What a script env printed (its last lines); nothing for the native envs.
    fn prints(&self) -> Vec<String> {
        Vec::new()
    }

    /// The `TimeLimit` this env is wrapped in, when it is.
    fn max_episode_steps(&self) -> Option<u32> {
        None
    }

    /// Where, in a script env's code, the observation that `call` (`reset` or `step`) returns
    /// is made: the env checker points its findings about observations there.
    fn observation_source(&self, _call: &str) -> Option<crate::rl::script::Location> {
        None
    }

    /// Gymnasium's `reset`.
    fn reset(&mut self, seed: Option<u64>, options: Option<&Value>) -> Result<(Vec<f32>, Info), EnvError> {
        let mut obs = vec![0.0; self.observation_space().flat_dim()];
        let info = self.reset_into(seed, options, &mut obs)?;
        Ok((obs, info))
    }

    /// Gymnasium's `step`.
    fn step(&mut self, action: Action<'_>) -> Result<Step, EnvError> {
        let mut obs = vec![0.0; self.observation_space().flat_dim()];
        let t = self.step_into(action, &mut obs)?;
        Ok(Step {
            obs,
            reward: t.reward,
            terminated: t.terminated,
            truncated: t.truncated,
            info: t.info,
        })
    }
}

impl<E: Env + ?Sized> Env for Box<E> {
    fn id(&self) -> &str {
        (**self).id()
    }
    fn observation_space(&self) -> &Space {
        (**self).observation_space()
    }
    fn action_space(&self) -> &Space {
        (**self).action_space()
    }
    fn reset_into(&mut self, seed: Option<u64>, options: Option<&Value>, obs: &mut [f32]) -> Result<Info, EnvError> {
        (**self).reset_into(seed, options, obs)
    }
    fn step_into(&mut self, action: Action<'_>, obs: &mut [f32]) -> Result<Transition, EnvError> {
        (**self).step_into(action, obs)
    }
    fn render_state(&self) -> Value {
        (**self).render_state()
    }
    fn layout(&self) -> EnvLayout {
        (**self).layout()
    }
    fn end_reason(&self) -> Option<String> {
        (**self).end_reason()
    }
    fn prints(&self) -> Vec<String> {
        (**self).prints()
    }
    fn max_episode_steps(&self) -> Option<u32> {
        (**self).max_episode_steps()
    }
    fn observation_source(&self, call: &str) -> Option<crate::rl::script::Location> {
        (**self).observation_source(call)
    }
}

/// The error for an action outside `space`, shared by the envs.
pub(crate) fn invalid_action(env: &str, action: Action<'_>, space: &Space) -> EnvError {
    let action = match action {
        Action::Discrete(a) => a.to_string(),
        Action::Box(v) => format!("{v:?}"),
    };
    let space = space.describe();
    EnvError::InvalidAction {
        env: env.to_string(),
        action,
        space,
    }
}

/// Writes `values` (an env's `f64` state) into the `f32` observation buffer.
pub(crate) fn write_obs(obs: &mut [f32], values: impl IntoIterator<Item = f64>) {
    for (o, v) in obs.iter_mut().zip(values) {
        *o = v as f32;
    }
}
