//! [`ScriptEnv`]: a whole env written by a student (`__init__`, `reset`, `step` over `self`).

use std::sync::Arc;

use serde_json::Value as Json;

use super::error::ScriptError;
use super::owned::Owned;
use super::program::Program;
use super::session::{Arg, Session};
use super::{Limits, Location};
use crate::rl::env::{invalid_action, Env, EnvError, Info, Transition};
use crate::rl::rng::seeded;
use crate::rl::space::{Action, Space};

/// A whole-env script as an [`Env`].
pub struct ScriptEnv {
    program: Arc<Program>,
    session: Session,
    observation_space: Space,
    action_space: Space,
    reset_done: bool,
}

impl ScriptEnv {
    /// Runs `__init__` (if defined) and reads the spaces from `self` or the top level.
    pub fn new(program: Arc<Program>, limits: Limits) -> Result<ScriptEnv, ScriptError> {
        let mut env = ScriptEnv {
            session: Session::new(program.clone(), limits),
            observation_space: Space::Discrete { n: 1 },
            action_space: Space::Discrete { n: 1 },
            reset_done: false,
            program,
        };
        if env.program.defines("__init__") {
            env.session.call("__init__", vec![Arg::This], vec![])?;
        }
        let (top_obs, top_act) = env.program.top_level_spaces();
        let mut find = |name: &'static str, top: Option<&Space>| -> Result<Space, ScriptError> {
            match (env.session.attr(name)?, top) {
                (Some(Owned::Space(s)), _) => Ok(s),
                (Some(_), _) => Err(ScriptError::new(
                    "state",
                    format!("self.{name} precisa ser spaces.Box(...) ou spaces.Discrete(n)"),
                )),
                (None, Some(s)) => Ok(s.clone()),
                (None, None) => Err(ScriptError::new(
                    "missing",
                    format!("defina self.{name} em __init__ (ou {name} no primeiro nível do código)"),
                )),
            }
        };
        let observation_space = find("observation_space", top_obs)?;
        let action_space = find("action_space", top_act)?;
        env.observation_space = observation_space;
        env.action_space = action_space;
        if !matches!(env.observation_space, Space::Box { .. }) {
            return Err(ScriptError::new(
                "state",
                "observation_space precisa ser um spaces.Box (observações são vetores de números)",
            ));
        }
        Ok(env)
    }
}

/// `info["is_success"]` if the script set it.
fn info_of(v: Option<&Owned>) -> Info {
    let mut info = Info::default();
    if let Some(Owned::Dict(kv)) = v {
        for (k, x) in kv {
            if let (Owned::Str(k), Owned::Bool(b)) = (k, x) {
                if k == "is_success" {
                    info.is_success = Some(*b);
                }
            }
        }
    }
    info
}

/// JSON reset options as a script value.
pub(super) fn owned_json(v: &Json) -> Owned {
    match v {
        Json::Null => Owned::None,
        Json::Bool(b) => Owned::Bool(*b),
        Json::Number(n) => match n.as_i64().and_then(|i| i32::try_from(i).ok()) {
            Some(i) => Owned::Int(i),
            None => Owned::Float(n.as_f64().unwrap_or(f64::NAN)),
        },
        Json::String(s) => Owned::Str(s.clone()),
        Json::Array(xs) => Owned::List(xs.iter().map(owned_json).collect()),
        Json::Object(m) => Owned::Dict(m.iter().map(|(k, x)| (Owned::Str(k.clone()), owned_json(x))).collect()),
    }
}

impl Env for ScriptEnv {
    fn id(&self) -> &str {
        self.program.env_id()
    }
    fn observation_space(&self) -> &Space {
        &self.observation_space
    }
    fn action_space(&self) -> &Space {
        &self.action_space
    }

    fn reset_into(&mut self, seed: Option<u64>, options: Option<&Json>, obs: &mut [f32]) -> Result<Info, EnvError> {
        if let Some(seed) = seed {
            *self.session.host().rng.borrow_mut() = seeded(seed);
        }
        let seed_arg = seed.and_then(|s| i32::try_from(s).ok()).map_or(Owned::None, Owned::Int);
        let options_arg = options.map_or(Owned::None, owned_json);
        let out = self
            .session
            .call(
                "reset",
                vec![Arg::This],
                vec![("seed", Arg::Value(seed_arg)), ("options", Arg::Value(options_arg))],
            )
            .map_err(EnvError::Script)?;
        let (o, info) = match &out {
            Owned::Tuple(xs) if xs.len() == 2 => (&xs[0], info_of(xs.get(1))),
            _ => {
                return Err(EnvError::Script(self.program.result_error(
                    "reset",
                    "precisa devolver (observação, info), por exemplo return obs, {}",
                )))
            }
        };
        self.program.observation("reset", o, obs)?;
        self.reset_done = true;
        Ok(info)
    }

    fn step_into(&mut self, action: Action<'_>, obs: &mut [f32]) -> Result<Transition, EnvError> {
        if !self.reset_done {
            return Err(EnvError::NotReset(self.id().to_string()));
        }
        let action_arg = match (action, &self.action_space) {
            (Action::Discrete(a), Space::Discrete { n }) if a < *n => Owned::Int(a as i32),
            (Action::Box(a), Space::Box { .. })
                if a.len() == self.action_space.flat_dim() && a.iter().all(|x| x.is_finite()) =>
            {
                Owned::Array(a.iter().map(|x| *x as f64).collect())
            }
            _ => return Err(invalid_action(self.id(), action, &self.action_space)),
        };
        let out = self
            .session
            .call("step", vec![Arg::This, Arg::Value(action_arg)], vec![])
            .map_err(EnvError::Script)?;
        let xs = match &out {
            Owned::Tuple(xs) if xs.len() == 5 => xs,
            _ => {
                return Err(EnvError::Script(self.program.result_error(
                    "step",
                    "precisa devolver (observação, recompensa, terminated, truncated, info)",
                )))
            }
        };
        self.program.observation("step", &xs[0], obs)?;
        let reward = self.program.reward("step", &xs[1])?;
        let flag = |i: usize, name: &str| match &xs[i] {
            Owned::Bool(b) => Ok(*b),
            _ => Err(EnvError::Script(
                self.program
                    .result_error("step", format!("{name} precisa ser True ou False")),
            )),
        };
        let terminated = flag(2, "terminated")?;
        let truncated = flag(3, "truncated")?;
        Ok(Transition {
            reward,
            terminated,
            truncated,
            info: info_of(xs.get(4)),
        })
    }

    fn prints(&self) -> Vec<String> {
        self.session.prints()
    }

    fn observation_source(&self, call: &str) -> Option<Location> {
        self.program.return_location(call)
    }
}
