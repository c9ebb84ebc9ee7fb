//! [`ChildEnv`]: a script env that lives in an env child; the server holds a proxy with the env's
//! spaces and layout, and each call is one request and one answer on the child's pipes.

use std::sync::Mutex;

use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::{Child, Died, Role};
use crate::rl::env::{Env, EnvError, EnvLayout, Info, MakeOptions, Transition};
use crate::rl::script::{layout_of, Location, ScriptError, ScriptSource};
use crate::rl::space::{Action, OwnedAction, Space};

/// How long the server waits for building the env (compiling, `__init__`), in seconds: the
/// script's own clock stops it well before.
const MAKE_WAIT: f64 = 15.0;
/// How long the server waits for any other call, in seconds.
const CALL_WAIT: f64 = 10.0;

#[derive(Serialize, Deserialize)]
pub(super) enum EnvRequest {
    Make { env_id: String, options: MakeOptions },
    Reset { seed: Option<u64>, options: Option<Value> },
    Step { action: OwnedAction },
    RenderState,
    EndReason,
    Prints,
    ObservationSource { call: String },
}

#[derive(Serialize, Deserialize)]
pub(super) enum EnvReply {
    Made {
        id: String,
        observation_space: Space,
        action_space: Space,
        max_episode_steps: Option<u32>,
    },
    Reset {
        obs: Vec<f32>,
        info: Info,
    },
    Stepped {
        obs: Vec<f32>,
        reward: f64,
        terminated: bool,
        truncated: bool,
        info: Info,
    },
    Value(Value),
    Text(Option<String>),
    Lines(Vec<String>),
    Location(Option<Location>),
    Error(EnvError),
}

impl EnvReply {
    pub(super) fn made(env: &dyn Env) -> EnvReply {
        EnvReply::Made {
            id: env.id().to_string(),
            observation_space: env.observation_space().clone(),
            action_space: env.action_space().clone(),
            max_episode_steps: env.max_episode_steps(),
        }
    }
}

impl EnvRequest {
    /// The child's side of one call.
    pub(super) fn answer(self, env: &mut dyn Env, obs: &mut [f32]) -> EnvReply {
        match self {
            EnvRequest::Make { .. } => EnvReply::Error(EnvError::InvalidOption {
                env: env.id().to_string(),
                message: "o ambiente já foi criado".into(),
            }),
            EnvRequest::Reset { seed, options } => match env.reset_into(seed, options.as_ref(), obs) {
                Ok(info) => EnvReply::Reset {
                    obs: obs.to_vec(),
                    info,
                },
                Err(e) => EnvReply::Error(e),
            },
            EnvRequest::Step { action } => match env.step_into(action.as_action(), obs) {
                Ok(t) => EnvReply::Stepped {
                    obs: obs.to_vec(),
                    reward: t.reward,
                    terminated: t.terminated,
                    truncated: t.truncated,
                    info: t.info,
                },
                Err(e) => EnvReply::Error(e),
            },
            EnvRequest::RenderState => EnvReply::Value(env.render_state()),
            EnvRequest::EndReason => EnvReply::Text(env.end_reason()),
            EnvRequest::Prints => EnvReply::Lines(env.prints()),
            EnvRequest::ObservationSource { call } => EnvReply::Location(env.observation_source(&call)),
        }
    }
}

/// A script env in its own child process. A child that died (a limit passed) fails every later
/// call with the same error.
pub struct ChildEnv {
    id: String,
    observation_space: Space,
    action_space: Space,
    layout: EnvLayout,
    max_episode_steps: Option<u32>,
    child: Mutex<Result<Child, EnvError>>,
}

impl ChildEnv {
    /// Starts a child and builds `source`'s env in it under the id `id`.
    pub fn make(id: &str, source: &ScriptSource) -> Result<ChildEnv, EnvError> {
        let died = |d: Died| EnvError::Script(ScriptError::from(d));
        let mut child = Child::spawn(Role::Env, &[]).map_err(died)?;
        child.send(&EnvRequest::Make {
            env_id: id.to_string(),
            options: MakeOptions::script(source.clone()),
        });
        match child.recv_or_kill(MAKE_WAIT, Some("__init__")).map_err(died)? {
            EnvReply::Made {
                id,
                observation_space,
                action_space,
                max_episode_steps,
            } => Ok(ChildEnv {
                layout: layout_of(source.kind, &observation_space, &action_space),
                id,
                observation_space,
                action_space,
                max_episode_steps,
                child: Mutex::new(Ok(child)),
            }),
            EnvReply::Error(e) => Err(e),
            _ => Err(died(Died::Crashed {
                how: "resposta fora do protocolo".into(),
            })),
        }
    }

    fn call(&self, request: EnvRequest, function: Option<&str>) -> Result<EnvReply, EnvError> {
        let mut guard = self.child.lock().expect("child lock");
        let child = guard.as_mut().map_err(|e| e.clone())?;
        child.send(&request);
        match child.recv_or_kill::<EnvReply>(CALL_WAIT, function) {
            Ok(EnvReply::Error(e)) => Err(e),
            Ok(reply) => Ok(reply),
            Err(d) => {
                let e = EnvError::Script(ScriptError::from(d));
                *guard = Err(e.clone());
                Err(e)
            }
        }
    }
}

fn off_protocol() -> EnvError {
    EnvError::Script(ScriptError::from(Died::Crashed {
        how: "resposta fora do protocolo".into(),
    }))
}

impl Env for ChildEnv {
    fn id(&self) -> &str {
        &self.id
    }
    fn observation_space(&self) -> &Space {
        &self.observation_space
    }
    fn action_space(&self) -> &Space {
        &self.action_space
    }
    fn max_episode_steps(&self) -> Option<u32> {
        self.max_episode_steps
    }

    fn reset_into(&mut self, seed: Option<u64>, options: Option<&Value>, obs: &mut [f32]) -> Result<Info, EnvError> {
        let request = EnvRequest::Reset {
            seed,
            options: options.cloned(),
        };
        match self.call(request, Some("reset"))? {
            EnvReply::Reset { obs: o, info } => {
                copy(&o, obs);
                Ok(info)
            }
            _ => Err(off_protocol()),
        }
    }

    fn step_into(&mut self, action: Action<'_>, obs: &mut [f32]) -> Result<Transition, EnvError> {
        let action = match action {
            Action::Discrete(a) => OwnedAction::Discrete(a),
            Action::Box(v) => OwnedAction::Box(v.to_vec()),
        };
        match self.call(EnvRequest::Step { action }, Some("step"))? {
            EnvReply::Stepped {
                obs: o,
                reward,
                terminated,
                truncated,
                info,
            } => {
                copy(&o, obs);
                Ok(Transition {
                    reward,
                    terminated,
                    truncated,
                    info,
                })
            }
            _ => Err(off_protocol()),
        }
    }

    fn render_state(&self) -> Value {
        match self.call(EnvRequest::RenderState, None) {
            Ok(EnvReply::Value(v)) => v,
            _ => Value::Null,
        }
    }

    fn layout(&self) -> EnvLayout {
        self.layout.clone()
    }

    fn end_reason(&self) -> Option<String> {
        match self.call(EnvRequest::EndReason, None) {
            Ok(EnvReply::Text(t)) => t,
            _ => None,
        }
    }

    fn prints(&self) -> Vec<String> {
        match self.call(EnvRequest::Prints, None) {
            Ok(EnvReply::Lines(l)) => l,
            _ => Vec::new(),
        }
    }

    fn observation_source(&self, call: &str) -> Option<Location> {
        match self.call(EnvRequest::ObservationSource { call: call.to_string() }, None) {
            Ok(EnvReply::Location(l)) => l,
            _ => None,
        }
    }
}

/// The child's observation into the caller's buffer (a child sends the env's own length).
fn copy(from: &[f32], to: &mut [f32]) {
    for (t, f) in to.iter_mut().zip(from) {
        *t = *f;
    }
}
