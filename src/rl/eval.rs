//! `evaluate_policy` (SB3's `stable_baselines3.common.evaluation.evaluate_policy`) and the agents
//! it can evaluate: a trained policy, or the random baseline on the same seeds.
//!
//! Episode `k` of an evaluation resets with `seed + k`, so two agents evaluated with the same seed
//! meet exactly the same start states; [`evaluate_on_seeds`] takes the list of seeds instead, and
//! [`evaluate_episodes`] reset options too (e.g. a start state recorded from Gymnasium).

use serde::Serialize;
use serde_json::Value;

use super::env::{make, Env, EnvError, MakeOptions};
use super::logger::CancelToken;
use super::ppo::policy::{ActorCritic, Workspace};
use super::rng::{seeded, EnvRng};
use super::space::{Action, OwnedAction, Space};

/// Something that picks actions: a policy, a controller, or chance.
pub trait Agent {
    /// Writes the action for `obs` into `action` (an index as `f32` for `Discrete`).
    fn act(&mut self, env: &dyn Env, obs: &[f32], action: &mut [f32]);
}

/// A trained policy, deterministic (argmax / mean) or sampling.
pub struct PolicyAgent<'a> {
    pub policy: &'a ActorCritic,
    pub deterministic: bool,
    rng: EnvRng,
    ws: Workspace,
}

impl<'a> PolicyAgent<'a> {
    pub fn new(policy: &'a ActorCritic, deterministic: bool, seed: u64) -> Self {
        Self {
            policy,
            deterministic,
            rng: seeded(seed),
            ws: Workspace::default(),
        }
    }
}

impl Agent for PolicyAgent<'_> {
    fn act(&mut self, _env: &dyn Env, obs: &[f32], action: &mut [f32]) {
        self.policy
            .predict(obs, self.deterministic, &mut self.rng, &mut self.ws, action);
    }
}

/// Uniformly random actions from the action space (the course's "robô aleatório").
pub struct RandomAgent {
    rng: EnvRng,
}

impl RandomAgent {
    pub fn new(seed: u64) -> Self {
        Self { rng: seeded(seed) }
    }
}

impl Agent for RandomAgent {
    fn act(&mut self, env: &dyn Env, _obs: &[f32], action: &mut [f32]) {
        match env.action_space().sample(&mut self.rng) {
            OwnedAction::Discrete(a) => action[0] = a as f32,
            OwnedAction::Box(v) => action.copy_from_slice(&v),
        }
    }
}

/// One evaluated episode, step by step: what a page needs to draw it and to play it back.
#[derive(Clone, Debug, Serialize)]
pub struct Trajectory {
    pub seed: u64,
    /// `return` in JSON, as everywhere an episode's return is shown.
    #[serde(rename = "return")]
    pub ep_return: f64,
    pub success: Option<bool>,
    /// `render_state()` after reset and after every step.
    pub states: Vec<Value>,
    /// The action of each step (an integer for `Discrete`, an array for `Box`).
    pub actions: Vec<OwnedAction>,
    /// The reward of each step.
    pub rewards: Vec<f64>,
    /// Why the episode ended, in Portuguese (the env's `end_reason`).
    pub end_reason: Option<String>,
}

/// The outcome of an evaluation.
#[derive(Clone, Debug, Serialize)]
pub struct EvalResult {
    pub mean_reward: f64,
    pub std_reward: f64,
    /// Fraction of episodes whose last `info.is_success` was true; `None` if the env reports none.
    pub success_rate: Option<f64>,
    /// Fraction of episodes with a collision, where the env reports collisions.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub collision_rate: Option<f64>,
    pub episode_rewards: Vec<f64>,
    pub episode_lengths: Vec<u32>,
    /// Each episode's last `info.is_success`, where the env reports it.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub episode_successes: Vec<bool>,
    /// Each episode's driven distance in metres, where the env reports `info.path_length`.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub episode_path_lengths: Vec<f64>,
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub trajectories: Vec<Trajectory>,
}

/// How one evaluated episode starts: `reset(seed, options)`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EpisodeStart {
    pub seed: u64,
    /// Env-specific reset options (e.g. CartPole's `{"init_state": [...]}`); `None` for the
    /// env's own seeded start.
    pub options: Option<Value>,
}

impl From<u64> for EpisodeStart {
    fn from(seed: u64) -> Self {
        EpisodeStart { seed, options: None }
    }
}

/// Runs `n_eval_episodes` episodes of `agent` on `env_id`, episode `k` reset with `seed + k`,
/// and records the first `record` of them step by step.
pub fn evaluate_policy(
    agent: &mut dyn Agent,
    env_id: &str,
    options: &MakeOptions,
    n_eval_episodes: usize,
    seed: u64,
    record: usize,
) -> Result<EvalResult, EnvError> {
    let seeds: Vec<u64> = (0..n_eval_episodes as u64).map(|k| seed.wrapping_add(k)).collect();
    evaluate_on_seeds(agent, env_id, options, &seeds, record)
}

/// Runs one episode of `agent` on `env_id` per seed, episode `k` reset with `seeds[k]`, and
/// records the first `record` of them step by step. For held-out seeds chosen by the caller
/// (a grader's secret list, say) rather than a consecutive range.
pub fn evaluate_on_seeds(
    agent: &mut dyn Agent,
    env_id: &str,
    options: &MakeOptions,
    seeds: &[u64],
    record: usize,
) -> Result<EvalResult, EnvError> {
    let starts: Vec<EpisodeStart> = seeds.iter().map(|&s| s.into()).collect();
    evaluate_episodes(agent, env_id, options, &starts, record)
}

/// Runs one episode of `agent` on `env_id` per start, episode `k` reset with `starts[k]`'s seed
/// and options, and records the first `record` of them step by step.
pub fn evaluate_episodes(
    agent: &mut dyn Agent,
    env_id: &str,
    options: &MakeOptions,
    starts: &[EpisodeStart],
    record: usize,
) -> Result<EvalResult, EnvError> {
    let never = CancelToken::new();
    let done = run_episodes(agent, env_id, options, starts, record, &never)?;
    Ok(done.expect("not cancelled"))
}

/// [`evaluate_policy`] that gives up between two episodes once `cancel` is set (`None`): an
/// evaluation during training must not hold up a stop.
pub fn evaluate_policy_unless_cancelled(
    agent: &mut dyn Agent,
    env_id: &str,
    options: &MakeOptions,
    n_eval_episodes: usize,
    seed: u64,
    cancel: &CancelToken,
) -> Result<Option<EvalResult>, EnvError> {
    let starts: Vec<EpisodeStart> = (0..n_eval_episodes as u64)
        .map(|k| seed.wrapping_add(k).into())
        .collect();
    run_episodes(agent, env_id, options, &starts, 0, cancel)
}

fn run_episodes(
    agent: &mut dyn Agent,
    env_id: &str,
    options: &MakeOptions,
    starts: &[EpisodeStart],
    record: usize,
    cancel: &CancelToken,
) -> Result<Option<EvalResult>, EnvError> {
    let mut env = make(env_id, options)?;
    let obs_dim = env.observation_space().flat_dim();
    let act_dim = env.action_space().flat_dim();
    let discrete = matches!(env.action_space(), Space::Discrete { .. });
    let mut obs = vec![0.0f32; obs_dim];
    let mut action = vec![0.0f32; act_dim];
    let (mut rewards, mut lengths) = (Vec::new(), Vec::new());
    let (mut successes, mut collisions, mut paths) = (Vec::new(), Vec::new(), Vec::new());
    let mut trajectories = Vec::new();
    for (k, start) in starts.iter().enumerate() {
        if cancel.is_cancelled() {
            return Ok(None);
        }
        let ep_seed = start.seed;
        env.reset_into(Some(ep_seed), start.options.as_ref(), &mut obs)?;
        let recording = k < record;
        let mut states = if recording {
            vec![env.render_state()]
        } else {
            Vec::new()
        };
        let (mut actions, mut step_rewards) = (Vec::new(), Vec::new());
        let (mut ret, mut len) = (0.0, 0u32);
        let mut collided = None;
        loop {
            agent.act(env.as_ref(), &obs, &mut action);
            let a = if discrete {
                Action::Discrete(action[0] as usize)
            } else {
                Action::Box(&action)
            };
            let t = env.step_into(a, &mut obs)?;
            ret += t.reward;
            len += 1;
            if let Some(c) = t.info.collision {
                collided = Some(collided.unwrap_or(false) || c);
            }
            if recording {
                states.push(env.render_state());
                actions.push(if discrete {
                    OwnedAction::Discrete(action[0] as usize)
                } else {
                    OwnedAction::Box(action.clone())
                });
                step_rewards.push(t.reward);
            }
            if t.terminated || t.truncated {
                if let Some(s) = t.info.is_success {
                    successes.push(s);
                }
                if let Some(c) = collided {
                    collisions.push(c);
                }
                if let Some(p) = t.info.path_length {
                    paths.push(p);
                }
                if recording {
                    trajectories.push(Trajectory {
                        seed: ep_seed,
                        ep_return: ret,
                        success: t.info.is_success,
                        states: std::mem::take(&mut states),
                        actions: std::mem::take(&mut actions),
                        rewards: std::mem::take(&mut step_rewards),
                        end_reason: env.end_reason(),
                    });
                }
                break;
            }
        }
        rewards.push(ret);
        lengths.push(len);
    }
    let n = rewards.len().max(1) as f64;
    let mean = rewards.iter().sum::<f64>() / n;
    let std = (rewards.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / n).sqrt();
    let rate = |v: &[bool]| (!v.is_empty()).then(|| v.iter().filter(|s| **s).count() as f64 / v.len() as f64);
    Ok(Some(EvalResult {
        mean_reward: mean,
        std_reward: std,
        success_rate: rate(&successes),
        collision_rate: rate(&collisions),
        episode_rewards: rewards,
        episode_lengths: lengths,
        episode_path_lengths: paths,
        episode_successes: successes,
        trajectories,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn random_baseline_on_cartpole_is_short_and_reproducible() {
        let opts = MakeOptions::default();
        let a = evaluate_policy(&mut RandomAgent::new(1), "CartPole-v1", &opts, 20, 100, 2).unwrap();
        let b = evaluate_policy(&mut RandomAgent::new(1), "CartPole-v1", &opts, 20, 100, 0).unwrap();
        assert_eq!(a.episode_rewards, b.episode_rewards);
        // A random CartPole policy lasts about 22 steps on average.
        assert!(a.mean_reward > 10.0 && a.mean_reward < 40.0, "{}", a.mean_reward);
        assert_eq!(a.trajectories.len(), 2);
        let t = &a.trajectories[0];
        assert_eq!(t.states.len(), a.episode_lengths[0] as usize + 1);
        assert_eq!(
            (t.actions.len(), t.rewards.len()),
            (t.states.len() - 1, t.states.len() - 1)
        );
        assert!((t.rewards.iter().sum::<f64>() - t.ep_return).abs() < 1e-9);
        assert!(
            t.end_reason
                .as_deref()
                .is_some_and(|r| r.contains("haste") || r.contains("carrinho")),
            "{t:?}"
        );
        assert_eq!(a.success_rate, None);
    }

    #[test]
    fn explicit_seeds_give_each_seed_its_own_episode() {
        let opts = MakeOptions::default();
        let seeds = [7u64, 123_456_789, 3];
        let listed = evaluate_on_seeds(&mut RandomAgent::new(5), "CartPole-v1", &opts, &seeds, 3).unwrap();
        assert_eq!(listed.episode_rewards.len(), 3);
        let recorded: Vec<u64> = listed.trajectories.iter().map(|t| t.seed).collect();
        assert_eq!(recorded, seeds);
        // The start states are the seeds' own: each trajectory begins where reset(seed) puts it.
        for (t, &seed) in listed.trajectories.iter().zip(&seeds) {
            let mut env = make("CartPole-v1", &opts).unwrap();
            env.reset(Some(seed), None).unwrap();
            assert_eq!(t.states[0], env.render_state(), "seed {seed}");
        }
        // A consecutive list is what evaluate_policy runs.
        let range = evaluate_policy(&mut RandomAgent::new(5), "CartPole-v1", &opts, 3, 40, 0).unwrap();
        let same = evaluate_on_seeds(&mut RandomAgent::new(5), "CartPole-v1", &opts, &[40, 41, 42], 0).unwrap();
        assert_eq!(range.episode_rewards, same.episode_rewards);
        assert_eq!(range.episode_lengths, same.episode_lengths);
    }

    #[test]
    fn episodes_can_start_from_a_given_state() {
        let opts = MakeOptions::default();
        // Pole far past 12°: the first step terminates, whatever the action.
        let fallen = EpisodeStart {
            seed: 1,
            options: Some(serde_json::json!({"init_state": [0.0, 0.0, 0.5, 0.0]})),
        };
        let r = evaluate_episodes(&mut RandomAgent::new(0), "CartPole-v1", &opts, &[fallen, 1.into()], 0).unwrap();
        assert_eq!(r.episode_lengths[0], 1);
        assert!(r.episode_lengths[1] > 1);
    }
}
