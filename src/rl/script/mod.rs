//! Envs a student writes in the page, in Python syntax, run in a sandbox.
//!
//! The language is [Starlark](https://github.com/facebook/starlark-rust), a deterministic dialect
//! of Python with no classes, no imports, no file, network, clock or environment access. What the
//! module's envs use is provided under the names a student knows ([`lang`]): a `np` subset with a
//! 1-D float `ndarray` (`np.array`, `np.cos`, `np.arctan2`, `np.clip`, `np.linalg.norm`,
//! element-wise arithmetic and comparisons…), `spaces.Box` / `spaces.Discrete`, and a seeded
//! `self.np_random` (`uniform`, `integers`, `normal`, `random`) in place of the global
//! `np.random` the module misuses.
//!
//! # Two kinds of script ([`ScriptKind`])
//!
//! **A whole env** (`env`), the module's 3.1 template with the class taken away: each method is a
//! top-level function whose first parameter is `self`, an object that keeps its attributes from
//! call to call.
//!
//! | module (Python class)                     | script                                   |
//! |-------------------------------------------|------------------------------------------|
//! | `class MeuAmbiente(gym.Env):`             | (nothing: the file is the env)           |
//! | `def __init__(self): ...`                 | `def __init__(self): ...` (optional)     |
//! | `super().reset(seed=seed)`                | (done by the host: `self.np_random`)     |
//! | `np.random.uniform(...)`                  | `self.np_random.uniform(...)`            |
//! | `self._get_obs()`                         | `_get_obs(self)`                         |
//! | `def reset(self, seed=None, options=None)` | the same, returns `obs, info`           |
//! | `def step(self, action)`                  | the same, returns `obs, reward, terminated, truncated, info` |
//!
//! `self.action_space` and `self.observation_space` are set in `__init__`, or as top-level
//! `action_space` / `observation_space`. A top-level `max_episode_steps` (default
//! [`DEFAULT_MAX_EPISODE_STEPS`]) is the `TimeLimit` the host wraps the env in, as `gym.make`'s
//! registration would.
//! [`export::to_gymnasium`] ("Baixar como Python") turns such a script back into a Gymnasium class.
//!
//! **Observation, reward and termination over a built-in robot** (`reach_goal`,
//! `obstacle_avoid`): the robot's dynamics, start, goal (and obstacles and LIDAR) are the native
//! env's; the script defines `observation_space`, `observation(state)`,
//! `reward(state, action, next_state)` and, optionally, `terminated(state)` (by default: goal
//! reached, or out of the arena / collided). `state` is a read-only record of the robot
//! ([`hooks`]). `info["is_success"]` stays the host's (goal reached), so that success rates of
//! different rewards are comparable.
//!
//! # Sandbox
//!
//! Each env instance has its own interpreter, kept for its life (`session.rs`): one heap on which
//! `self` lives between calls, collected between calls. Per call of a script function: at most
//! [`Limits::ticks`] ticks (a function call or a loop iteration), [`Limits::call_depth`] nested
//! calls, and [`Limits::call_seconds`] (or [`Limits::step_seconds`]) of wall clock; per env
//! instance, [`Limits::heap_bytes`] of Starlark heap at any moment and [`Limits::total_seconds`]
//! in all.
//! `+` and `*` refuse to build a list or string longer than [`MAX_SEQUENCE`], and `range` longer
//! than that. `print` is captured (the last [`PRINT_LINES`] lines) and shown on the page. Every
//! failure is a [`ScriptError`] that names the line and column of the student's code and quotes
//! it; it fails the call (a check, a step of a session, a job), never the server.
//!
//! Starlark's heap limit is checked every so often, not on each allocation, so one call of a
//! builtin that grows a value by a large factor in one go (a `str.replace` of a long string, an
//! augmented `l *= n`) can allocate far more than the limit before it is caught; `+`, `*` and
//! `range` are guarded for that reason. That is why the server runs scripts only in child
//! processes with an address-space limit (`crate::sandbox`), and refuses to compile one in its own
//! ([`forbid_in_process`]).

mod error;
pub mod export;
mod hooks;
pub mod lang;
mod owned;
mod program;
mod session;
mod whole;

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;

use serde::{Deserialize, Serialize};

pub use error::{Location, ScriptError};
pub use hooks::{HookEnv, RobotBase};
pub use program::Program;
pub use session::COLLECT_AT;
pub use whole::ScriptEnv;

use super::env::{Env, EnvError, EnvLayout, MakeOptions, TimeLimit};
use super::space::Space;

/// Episode length of a whole-env script that does not set `max_episode_steps`.
pub const DEFAULT_MAX_EPISODE_STEPS: u32 = 1000;
/// Longest list, string or range a script may build with `+`, `*` or `range`.
pub const MAX_SEQUENCE: usize = 100_000;
/// Longest source accepted, in bytes.
pub const MAX_SOURCE_BYTES: usize = 64 * 1024;
/// Lines of `print` output kept per env (the last ones).
pub const PRINT_LINES: usize = 200;
/// Longest line of `print` output kept, in characters.
pub const PRINT_LINE_CHARS: usize = 500;

/// What a script defines.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum ScriptKind {
    /// A whole env: spaces, `reset` and `step`.
    Env,
    /// Observation, reward and termination over ReachGoal's robot.
    ReachGoal,
    /// Observation, reward and termination over ObstacleAvoid's robot and its LIDAR.
    ObstacleAvoid,
}

impl ScriptKind {
    pub fn as_str(self) -> &'static str {
        match self {
            ScriptKind::Env => "env",
            ScriptKind::ReachGoal => "reach_goal",
            ScriptKind::ObstacleAvoid => "obstacle_avoid",
        }
    }

    pub fn parse(s: &str) -> Option<ScriptKind> {
        [ScriptKind::Env, ScriptKind::ReachGoal, ScriptKind::ObstacleAvoid]
            .into_iter()
            .find(|k| k.as_str() == s)
    }

    /// The built-in env whose robot a hook script drives (`None` for a whole env).
    pub fn base_env(self) -> Option<&'static str> {
        match self {
            ScriptKind::Env => None,
            ScriptKind::ReachGoal => Some("ReachGoal-v0"),
            ScriptKind::ObstacleAvoid => Some("ObstacleAvoid-v0"),
        }
    }
}

/// A script as stored and as carried by a job and its checkpoints: enough to rebuild the env
/// exactly, on any machine.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ScriptSource {
    /// The env id the script runs as, e.g. `meu/RoboAlcancaObjetivo-v3`.
    pub env_id: String,
    pub kind: ScriptKind,
    pub source: String,
}

/// Resource limits of a script's calls. [`Limits::default`] is what the server uses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits {
    /// Ticks per call: one per function call and per loop iteration.
    pub ticks: u64,
    /// Starlark heap of one env instance at any moment, in bytes: what `self` keeps, what the
    /// running call builds, and garbage not yet collected.
    pub heap_bytes: usize,
    /// Nested calls.
    pub call_depth: usize,
    /// Wall clock of a call of `__init__` (and of the module's top level), in seconds.
    pub call_seconds: f64,
    /// Wall clock of a call of any other function (`reset`, `step`, `observation`, `reward`,
    /// `terminated`), in seconds: the course's envs take microseconds.
    pub step_seconds: f64,
    /// Wall clock in all the calls of one env instance (a job's env, a session), in seconds.
    pub total_seconds: f64,
}

impl Limits {
    /// The wall clock one call of `function` may take, in seconds: [`Limits::step_seconds`] for
    /// the functions called every step, [`Limits::call_seconds`] for the others.
    pub fn seconds_of(&self, function: &str) -> f64 {
        if matches!(function, "reset" | "step" | "observation" | "reward" | "terminated") {
            self.step_seconds
        } else {
            self.call_seconds
        }
    }
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            ticks: 100_000,
            heap_bytes: 64 << 20,
            call_depth: 64,
            call_seconds: 2.0,
            step_seconds: 0.25,
            total_seconds: 1800.0,
        }
    }
}

static FORBIDDEN: AtomicBool = AtomicBool::new(false);

/// From now on no script compiles in this process (the server's: scripts run in its children,
/// see `crate::sandbox`): [`Program::compile`] refuses.
pub fn forbid_in_process() {
    FORBIDDEN.store(true, Ordering::SeqCst);
}

fn in_process_forbidden() -> bool {
    FORBIDDEN.load(Ordering::SeqCst)
}

/// The script functions the host calls, and the module's top level: [`current_call`] names one.
const CALLS: [&str; 7] = [
    "(módulo)",
    "__init__",
    "reset",
    "step",
    "observation",
    "reward",
    "terminated",
];

static CURRENT_CALL: AtomicUsize = AtomicUsize::new(0);

fn set_current_call(function: &str) {
    CURRENT_CALL.store(
        CALLS.iter().position(|c| *c == function).unwrap_or(0),
        Ordering::Relaxed,
    );
}

/// The script function this process called last (read when an allocation fails: no allocation).
pub fn current_call() -> &'static str {
    CALLS[CURRENT_CALL.load(Ordering::Relaxed) % CALLS.len()]
}

/// How pages show a script env of `kind` with these spaces: a whole env's numbers as they are;
/// over a built-in robot, its picture and limits with the script's observation.
pub fn layout_of(kind: ScriptKind, observation: &Space, action: &Space) -> EnvLayout {
    let generic = crate::rl::env::layout::generic(observation, action);
    match kind
        .base_env()
        .map(|base| crate::rl::env::make(base, &MakeOptions::default()))
    {
        Some(Ok(robot)) => EnvLayout {
            observation: generic.observation,
            ..robot.layout()
        },
        _ => generic,
    }
}

/// Compiles `source` and builds one env from it, inside its `TimeLimit`.
pub fn make_env(source: &ScriptSource) -> Result<Box<dyn Env>, EnvError> {
    build(Arc::new(Program::compile(source).map_err(EnvError::Script)?))
}

/// One env of a compiled script, inside its `TimeLimit` of `program.max_episode_steps()`.
pub fn build(program: Arc<Program>) -> Result<Box<dyn Env>, EnvError> {
    let steps = program.max_episode_steps();
    let env: Box<dyn Env> = match program.kind() {
        ScriptKind::Env => Box::new(ScriptEnv::new(program.clone(), Limits::default()).map_err(EnvError::Script)?),
        ScriptKind::ReachGoal => Box::new(HookEnv::new(program.clone(), RobotBase::ReachGoal, Limits::default())),
        ScriptKind::ObstacleAvoid => Box::new(HookEnv::new(
            program.clone(),
            RobotBase::ObstacleAvoid,
            Limits::default(),
        )),
    };
    Ok(Box::new(TimeLimit::new(env, steps)))
}

#[cfg(test)]
mod tests;
