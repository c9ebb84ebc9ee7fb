//! Env sessions: an env kept on the server between requests, so that a page can step it one
//! action at a time — the stepper of Parts 1 and 3, the ROS 2 view of Part 5. Every number the
//! page shows (observation, reward, return, the policy's action) is computed here.
//!
//! Sessions live in memory only: they are cheap to recreate, and a restart loses nothing a
//! student made. Each owner keeps at most [`MAX_PER_OWNER`] (the oldest gives way to a new one),
//! the server at most [`MAX_SESSIONS`], and a session unused for [`IDLE`] is dropped.

use std::collections::hash_map::Entry;
use std::collections::HashMap;
use std::path::PathBuf;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use serde::Serialize;
use serde_json::Value;

use crate::course::ros2;
use crate::rl::baselines::baseline;
use crate::rl::env::{make, Env, EnvError, Info, MakeOptions};
use crate::rl::eval::{Agent, PolicyAgent};
use crate::rl::ppo::policy::ActorCritic;
use crate::rl::space::{Action, Space};

pub const MAX_PER_OWNER: usize = 8;
pub const MAX_SESSIONS: usize = 1024;
pub const IDLE: Duration = Duration::from_secs(30 * 60);

/// What picks the next action.
/// Owned, so that a step can run on a blocking thread (a student's script may take its whole
/// call budget).
pub enum Actor {
    /// The student's own action, as JSON: an integer for `Discrete`, an array for `Box`.
    Manual(Value),
    /// `random` or a baseline controller that fits the env.
    Baseline(String),
    /// A trained policy (deterministic, as `evaluate_policy` plays it).
    Policy(Arc<ActorCritic>),
}

/// Why a session request cannot be served; the web layer maps each to its status and code.
#[derive(Debug, thiserror::Error)]
pub enum SessionError {
    #[error("a sessão {0} não existe (ou expirou depois de 30 minutos sem uso); crie outra")]
    NotFound(u64),
    #[error("o servidor já tem {MAX_SESSIONS} sessões abertas; tente de novo em alguns minutos")]
    Full,
    #[error("o episódio acabou (terminated ou truncated); chame reset para começar outro")]
    EpisodeOver,
    #[error("a política \"{0}\" não existe para {1}")]
    UnknownPolicy(String, String),
    #[error("{0}")]
    InvalidAction(String),
    #[error(transparent)]
    Env(#[from] EnvError),
}

/// A session as the API shows it after create, reset or step.
#[derive(Clone, Debug, Serialize, utoipa::ToSchema)]
pub struct SessionView {
    pub id: u64,
    pub env: String,
    /// The seed of the current episode's reset.
    pub seed: u64,
    /// Steps taken in the current episode.
    pub step: u32,
    /// Sum of the episode's rewards so far.
    #[serde(rename = "return")]
    pub ep_return: f64,
    pub observation: Vec<f32>,
    /// The action applied by the last step (as the env received it), `null` after reset.
    #[schema(value_type = Option<crate::web::openapi::ActionValue>)]
    pub action: Option<Value>,
    /// The last step's reward, `null` after reset.
    pub reward: Option<f64>,
    pub terminated: bool,
    pub truncated: bool,
    /// Why the episode ended, in Portuguese (`null` while it goes on).
    pub end_reason: Option<String>,
    #[schema(value_type = Object)]
    pub info: Info,
    /// The env's render state (what the canvas draws); `null` where the env has none (a script env
    /// whose `render_state` returns nothing).
    #[schema(value_type = Option<Object>)]
    pub state: Value,
    /// The ROS 2 messages of this step, for sessions created with `ros2: true`.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Option<Object>)]
    pub ros2: Option<ros2::Messages>,
}

struct Session {
    owner: String,
    env: Box<dyn Env>,
    with_ros2: bool,
    seed: u64,
    step: u32,
    ep_return: f64,
    obs: Vec<f32>,
    action: Vec<f32>,
    last: Option<(Value, f64, bool, bool)>,
    info: Info,
    /// Controllers keep state within an episode (the potential field's chosen side).
    agents: HashMap<String, Box<dyn Agent + Send>>,
    used: Instant,
}

impl Session {
    fn reset(&mut self, seed: u64) -> Result<(), EnvError> {
        self.info = self.env.reset_into(Some(seed), None, &mut self.obs)?;
        self.seed = seed;
        self.step = 0;
        self.ep_return = 0.0;
        self.last = None;
        self.agents.clear();
        Ok(())
    }

    fn step(&mut self, actor: &Actor) -> Result<(), SessionError> {
        if matches!(self.last, Some((_, _, true, _) | (_, _, _, true))) {
            return Err(SessionError::EpisodeOver);
        }
        let discrete = matches!(self.env.action_space(), Space::Discrete { .. });
        match actor {
            Actor::Manual(value) => parse_action(self.env.action_space(), value, &mut self.action)?,
            Actor::Baseline(name) => {
                let env_id = self.env.id().to_string();
                let seed = self.seed;
                let agent = match self.agents.entry(name.clone()) {
                    Entry::Occupied(e) => e.into_mut(),
                    Entry::Vacant(e) => e.insert(
                        baseline(name, &env_id, seed)
                            .ok_or_else(|| SessionError::UnknownPolicy(name.to_string(), env_id.clone()))?,
                    ),
                };
                agent.act(self.env.as_ref(), &self.obs, &mut self.action);
            }
            Actor::Policy(policy) => {
                PolicyAgent::new(policy, true, self.seed).act(self.env.as_ref(), &self.obs, &mut self.action)
            }
        }
        let (action, applied) = if discrete {
            let a = self.action[0] as usize;
            (Action::Discrete(a), Value::from(a))
        } else {
            (Action::Box(&self.action), Value::from(self.action.clone()))
        };
        let t = self.env.step_into(action, &mut self.obs)?;
        self.step += 1;
        self.ep_return += t.reward;
        self.info = t.info;
        self.last = Some((applied, t.reward, t.terminated, t.truncated));
        Ok(())
    }

    fn view(&self, id: u64) -> SessionView {
        let state = self.env.render_state();
        let (action, reward, terminated, truncated) = match &self.last {
            Some((a, r, te, tr)) => (Some(a.clone()), Some(*r), *te, *tr),
            None => (None, None, false, false),
        };
        let ros2 = self
            .with_ros2
            .then(|| ros2::messages(&state, action.as_ref().map(|_| self.action.as_slice()), self.step))
            .flatten();
        SessionView {
            id,
            env: self.env.id().to_string(),
            seed: self.seed,
            step: self.step,
            ep_return: self.ep_return,
            observation: self.obs.clone(),
            action,
            reward,
            terminated,
            truncated,
            end_reason: if terminated || truncated {
                self.env.end_reason()
            } else {
                None
            },
            info: self.info.clone(),
            state,
            ros2,
        }
    }
}

/// `value` as an action of `space`, written into `out`, or a message saying what the space takes.
fn parse_action(space: &Space, value: &Value, out: &mut [f32]) -> Result<(), SessionError> {
    let bad = || {
        SessionError::InvalidAction(format!(
            "ação inválida {value}; o espaço de ações é {}",
            space.describe()
        ))
    };
    match space {
        Space::Discrete { n } => match value.as_u64() {
            Some(a) if (a as usize) < *n => {
                out[0] = a as f32;
                Ok(())
            }
            _ => Err(bad()),
        },
        _ => {
            let items = value.as_array().ok_or_else(bad)?;
            if items.len() != out.len() {
                return Err(bad());
            }
            for (slot, v) in out.iter_mut().zip(items) {
                let x = v.as_f64().filter(|x| x.is_finite()).ok_or_else(bad)?;
                *slot = x as f32;
            }
            Ok(())
        }
    }
}

/// What tells the time to sessions: the real clock, or a test's.
pub type Clock = Arc<dyn Fn() -> Instant + Send + Sync>;

/// Every open session, by id.
pub struct Sessions {
    sessions: Mutex<HashMap<u64, Session>>,
    now: Clock,
}

impl Default for Sessions {
    fn default() -> Self {
        Sessions::with_clock(Arc::new(Instant::now))
    }
}

impl Sessions {
    /// Sessions that read the time from `now` (a test moves it on by half an hour at a time).
    pub fn with_clock(now: Clock) -> Sessions {
        Sessions {
            sessions: Mutex::default(),
            now,
        }
    }

    /// Sessions open now, everyone's (expired ones count until the next create sweeps them).
    pub fn len(&self) -> usize {
        self.sessions.lock().expect("sessions lock").len()
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Opens a session on `env_id` for `owner`, reset with `seed`.
    pub fn create(
        &self,
        owner: &str,
        env_id: &str,
        options: &MakeOptions,
        seed: u64,
        with_ros2: bool,
    ) -> Result<SessionView, SessionError> {
        let env = make(env_id, options)?;
        let (obs_dim, act_dim) = (env.observation_space().flat_dim(), env.action_space().flat_dim());
        let mut session = Session {
            owner: owner.to_string(),
            env,
            with_ros2,
            seed,
            step: 0,
            ep_return: 0.0,
            obs: vec![0.0; obs_dim],
            action: vec![0.0; act_dim],
            last: None,
            info: Info::default(),
            agents: HashMap::new(),
            used: (self.now)(),
        };
        session.reset(seed)?;
        let mut sessions = self.sessions.lock().expect("sessions lock");
        let now = (self.now)();
        sessions.retain(|_, s| now.duration_since(s.used) < IDLE);
        let mine: Vec<(Instant, u64)> = sessions
            .iter()
            .filter(|(_, s)| s.owner == owner)
            .map(|(id, s)| (s.used, *id))
            .collect();
        if mine.len() >= MAX_PER_OWNER {
            if let Some((_, oldest)) = mine.into_iter().min() {
                sessions.remove(&oldest);
            }
        }
        if sessions.len() >= MAX_SESSIONS {
            return Err(SessionError::Full);
        }
        // Random ids (53 bits, exact in JavaScript): one student cannot guess another's session.
        let id = loop {
            let id = rand::random::<u64>() >> 11;
            if id != 0 && !sessions.contains_key(&id) {
                break id;
            }
        };
        let view = session.view(id);
        sessions.insert(id, session);
        Ok(view)
    }

    /// Resets `owner`'s session `id` with `seed` (the next seed after the current one when `None`).
    pub fn reset(&self, id: u64, owner: &str, seed: Option<u64>) -> Result<SessionView, SessionError> {
        self.with(id, owner, |s| {
            let seed = seed.unwrap_or(s.seed.wrapping_add(1));
            s.reset(seed)?;
            Ok(())
        })
    }

    /// One step of `owner`'s session `id`, the action chosen by `actor`.
    pub fn step(&self, id: u64, owner: &str, actor: &Actor) -> Result<SessionView, SessionError> {
        self.with(id, owner, |s| s.step(actor))
    }

    /// The env id of `owner`'s session `id`.
    pub fn env_id(&self, id: u64, owner: &str) -> Result<String, SessionError> {
        let sessions = self.sessions.lock().expect("sessions lock");
        sessions
            .get(&id)
            .filter(|s| s.owner == owner)
            .map(|s| s.env.id().to_string())
            .ok_or(SessionError::NotFound(id))
    }

    /// Closes `owner`'s session `id`: [`SessionError::NotFound`] when they have no such session
    /// (it ended, or it is someone else's, which stays open).
    pub fn close(&self, id: u64, owner: &str) -> Result<(), SessionError> {
        let mut sessions = self.sessions.lock().expect("sessions lock");
        if sessions.get(&id).is_some_and(|s| s.owner == owner) {
            sessions.remove(&id);
            Ok(())
        } else {
            Err(SessionError::NotFound(id))
        }
    }

    /// Runs `f` on session `id` if `owner` has it: another student's session is as missing as one
    /// that never was.
    fn with(
        &self,
        id: u64,
        owner: &str,
        f: impl FnOnce(&mut Session) -> Result<(), SessionError>,
    ) -> Result<SessionView, SessionError> {
        let mut sessions = self.sessions.lock().expect("sessions lock");
        let now = (self.now)();
        if sessions.get(&id).is_some_and(|s| now.duration_since(s.used) >= IDLE) {
            sessions.remove(&id);
        }
        let s = sessions
            .get_mut(&id)
            .filter(|s| s.owner == owner)
            .ok_or(SessionError::NotFound(id))?;
        s.used = now;
        f(s)?;
        Ok(s.view(id))
    }
}

/// A trained policy loaded for sessions, and which job file it came from.
#[derive(Clone)]
pub struct CachedPolicy {
    pub env_id: String,
    pub path: PathBuf,
    pub policy: Arc<ActorCritic>,
    /// The job had ended for good (finished or failed): it will write no newer file.
    pub settled: bool,
}

/// Trained policies loaded for sessions, by job, so that a policy stepping a session ten times a
/// second is read from disk once. A settled job's entry is used as is; for a job that may still
/// write files the store names its newest one each time, and the entry serves while it is that one.
#[derive(Default)]
pub struct PolicyCache {
    jobs: Mutex<HashMap<i64, CachedPolicy>>,
}

impl PolicyCache {
    /// Jobs kept before the cache starts over (a policy is a few tens of kilobytes).
    const CAPACITY: usize = 64;

    pub fn get(&self, job: i64) -> Option<CachedPolicy> {
        self.jobs.lock().expect("policy cache lock").get(&job).cloned()
    }

    pub fn insert(&self, job: i64, entry: CachedPolicy) {
        let mut jobs = self.jobs.lock().expect("policy cache lock");
        if jobs.len() >= Self::CAPACITY {
            jobs.clear();
        }
        jobs.insert(job, entry);
    }

    /// Drops a deleted job's policy.
    pub fn forget(&self, job: i64) {
        self.jobs.lock().expect("policy cache lock").remove(&job);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn manual_steps_add_up_to_the_return_and_an_ended_episode_needs_a_reset() {
        let sessions = Sessions::default();
        let v = sessions
            .create("ana", "CartPole-v1", &MakeOptions::default(), 5, false)
            .unwrap();
        assert_eq!((v.step, v.reward, v.observation.len()), (0, None, 4));
        let mut total = 0.0;
        let mut last = v;
        while !last.terminated {
            last = sessions.step(last.id, "ana", &Actor::Manual(Value::from(1))).unwrap();
            total += last.reward.unwrap();
        }
        assert_eq!(last.ep_return, total);
        assert!(matches!(
            sessions.step(last.id, "ana", &Actor::Manual(Value::from(1))),
            Err(SessionError::EpisodeOver)
        ));
        assert!(matches!(
            sessions.step(last.id, "ana", &Actor::Manual(Value::from(2))),
            Err(SessionError::EpisodeOver)
        ));
        let again = sessions.reset(last.id, "ana", Some(5)).unwrap();
        assert_eq!(
            again.observation,
            sessions
                .create("ana", "CartPole-v1", &MakeOptions::default(), 5, false)
                .unwrap()
                .observation
        );
        assert!(matches!(
            sessions.step(again.id, "ana", &Actor::Manual(Value::from(2))),
            Err(SessionError::InvalidAction(_))
        ));
    }

    #[test]
    fn a_baseline_drives_and_the_ros2_view_follows() {
        let sessions = Sessions::default();
        let v = sessions
            .create("ana", "ObstacleAvoid-v0", &MakeOptions::default(), 1, true)
            .unwrap();
        assert!(v.ros2.as_ref().unwrap().cmd_vel.is_none());
        let v = sessions
            .step(v.id, "ana", &Actor::Baseline("potential".into()))
            .unwrap();
        let ros = v.ros2.unwrap();
        let a = v.action.unwrap();
        assert_eq!(
            ros.cmd_vel.unwrap()["linear"]["x"].as_f64().unwrap(),
            a[0].as_f64().unwrap().clamp(-1.0, 1.0) * 0.5
        );
        assert!(matches!(
            sessions.step(v.id, "ana", &Actor::Baseline("reactive-ish".into())),
            Err(SessionError::UnknownPolicy(..))
        ));
    }

    #[test]
    fn an_owner_keeps_a_bounded_number_of_sessions() {
        let sessions = Sessions::default();
        let first = sessions
            .create("ana", "CartPole-v1", &MakeOptions::default(), 0, false)
            .unwrap()
            .id;
        for _ in 0..MAX_PER_OWNER {
            sessions
                .create("ana", "CartPole-v1", &MakeOptions::default(), 0, false)
                .unwrap();
        }
        assert!(matches!(
            sessions.reset(first, "ana", None),
            Err(SessionError::NotFound(_))
        ));
        let other = sessions
            .create("bia", "CartPole-v1", &MakeOptions::default(), 0, false)
            .unwrap()
            .id;
        assert!(sessions.reset(other, "bia", None).is_ok());
        assert!(
            matches!(sessions.reset(other, "ana", None), Err(SessionError::NotFound(_))),
            "another owner's session is not found"
        );
        assert!(matches!(sessions.close(other, "ana"), Err(SessionError::NotFound(_))));
        assert!(sessions.reset(other, "bia", None).is_ok(), "nor closed by them");
    }

    #[test]
    fn a_session_unused_for_30_minutes_expires_and_one_in_use_does_not() {
        let start = Instant::now();
        let offset = Arc::new(Mutex::new(Duration::ZERO));
        let clock = offset.clone();
        let sessions = Sessions::with_clock(Arc::new(move || start + *clock.lock().unwrap()));
        let advance = |by: Duration| *offset.lock().unwrap() += by;
        let opts = MakeOptions::default();
        let kept = sessions.create("ana", "CartPole-v1", &opts, 0, false).unwrap().id;
        let idle = sessions.create("ana", "CartPole-v1", &opts, 0, false).unwrap().id;
        // Used every 29 minutes, a session stays open for hours.
        for _ in 0..4 {
            advance(Duration::from_secs(29 * 60));
            sessions.step(kept, "ana", &Actor::Baseline("random".into())).unwrap();
        }
        assert!(
            matches!(sessions.reset(idle, "ana", None), Err(SessionError::NotFound(_))),
            "unused for 116 minutes"
        );
        advance(IDLE - Duration::from_secs(1));
        assert!(sessions.reset(kept, "ana", None).is_ok(), "1 s before its 30 minutes");
        advance(IDLE);
        assert!(
            matches!(sessions.reset(kept, "ana", None), Err(SessionError::NotFound(_))),
            "30 minutes unused"
        );
        // A new session sweeps every expired one, everyone's.
        let other = sessions.create("bia", "CartPole-v1", &opts, 0, false).unwrap().id;
        advance(IDLE);
        sessions.create("caio", "CartPole-v1", &opts, 0, false).unwrap();
        assert_eq!(sessions.len(), 1);
        assert!(matches!(
            sessions.reset(other, "bia", None),
            Err(SessionError::NotFound(_))
        ));
        assert_eq!(IDLE, Duration::from_secs(30 * 60), "the documented 30 minutes");
    }
}
