//! Evaluating a job's policy: the trained policy and the random baseline on the same seeds, so
//! that every figure a student (or a grade) sees is computed here and compares like with like.
//! Used for a finished job's final evaluation and for `POST /api/jobs/{id}/evaluate`.

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::rl::env::{EnvError, MakeOptions};
use crate::rl::eval::{evaluate_policy, Agent, PolicyAgent, RandomAgent};
use crate::rl::ppo::policy::ActorCritic;

/// Largest `n_eval_episodes` of one request: 1,000 CartPole episodes of 500 steps take about a
/// second on one core, which a request may cost; more belongs in a training job.
pub const MAX_EVAL_EPISODES: u32 = 1000;
/// Largest `n_trajectories`: each is every `render_state` of an episode, sent to the browser.
pub const MAX_TRAJECTORIES: u32 = 20;

/// What to evaluate. Defaults: SB3's `evaluate_policy` (10 episodes, deterministic) with reset
/// seeds `seed + k` from 0, and the first 5 episodes recorded step by step.
#[derive(Clone, Debug, PartialEq, Deserialize, Serialize, utoipa::ToSchema)]
#[serde(default, deny_unknown_fields)]
#[schema(default)]
pub struct EvalRequest {
    /// Episodes to play, from 1 to `MAX_EVAL_EPISODES` (1000).
    #[schema(minimum = 1, maximum = 1000)]
    pub n_eval_episodes: u32,
    /// Take the most likely action (as SB3's `evaluate_policy`); `false` samples from the policy.
    pub deterministic: bool,
    /// Episode `k` resets with `seed + k`.
    pub seed: u64,
    /// How many of the episodes to return step by step (their `render_state`s): from 0 to
    /// `MAX_TRAJECTORIES` (20), and no more than `n_eval_episodes`.
    #[schema(minimum = 0, maximum = 20)]
    pub n_trajectories: u32,
}

impl Default for EvalRequest {
    fn default() -> Self {
        EvalRequest {
            n_eval_episodes: 10,
            deterministic: true,
            seed: 0,
            n_trajectories: 5,
        }
    }
}

/// A request outside the allowed ranges: which field, and what is allowed (in Portuguese).
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{field}: {message}")]
pub struct EvalRequestError {
    pub field: &'static str,
    pub message: String,
}

impl EvalRequest {
    pub fn validate(&self) -> Result<(), EvalRequestError> {
        if !(1..=MAX_EVAL_EPISODES).contains(&self.n_eval_episodes) {
            return Err(EvalRequestError {
                field: "n_eval_episodes",
                message: format!(
                    "n_eval_episodes = {} fora do permitido: de 1 a {MAX_EVAL_EPISODES} episódios",
                    self.n_eval_episodes
                ),
            });
        }
        if self.n_trajectories > MAX_TRAJECTORIES.min(self.n_eval_episodes) {
            return Err(EvalRequestError {
                field: "n_trajectories",
                message: format!(
                    "n_trajectories = {} fora do permitido: de 0 a {} (no máximo {MAX_TRAJECTORIES} e não mais que n_eval_episodes)",
                    self.n_trajectories,
                    MAX_TRAJECTORIES.min(self.n_eval_episodes)
                ),
            });
        }
        Ok(())
    }
}

/// The policy's evaluation and the random baseline's on the same seeds, as JSON
/// (`rl::eval::EvalResult`), ready for the store and the API.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EvalReport {
    pub request: EvalRequest,
    pub result: Value,
    pub baseline: Value,
}

/// Evaluates `policy` on `env_id`, then the random policy on the same reset seeds.
pub fn evaluate_with_baseline(
    policy: &ActorCritic,
    env_id: &str,
    options: &MakeOptions,
    request: &EvalRequest,
) -> Result<EvalReport, EnvError> {
    let (n, seed, record) = (
        request.n_eval_episodes as usize,
        request.seed,
        request.n_trajectories as usize,
    );
    let mut agent = PolicyAgent::new(policy, request.deterministic, seed);
    let result = evaluate_policy(&mut agent, env_id, options, n, seed, record)?;
    let baseline = evaluate_policy(&mut RandomAgent::new(seed), env_id, options, n, seed, record)?;
    Ok(EvalReport {
        request: request.clone(),
        result: serde_json::to_value(result).expect("an EvalResult is plain data"),
        baseline: serde_json::to_value(baseline).expect("an EvalResult is plain data"),
    })
}

/// One policy's line of a comparison: its evaluation and the figures the mini-project asks for.
#[derive(Clone, Debug, Serialize, Deserialize, utoipa::ToSchema)]
pub struct ComparedPolicy {
    /// `random`, a baseline's name, or `job:{id}`.
    pub policy: String,
    pub mean_reward: f64,
    pub std_reward: f64,
    pub success_rate: Option<f64>,
    pub collision_rate: Option<f64>,
    /// Mean time to the goal over the successful episodes, in seconds of simulation; `None`
    /// when no episode succeeded or the env has no goal.
    pub mean_time_to_goal: Option<f64>,
    /// Mean driven distance over the successful episodes, in metres.
    pub mean_path_length: Option<f64>,
    /// The whole evaluation (`rl::eval::EvalResult`), trajectories included.
    #[schema(value_type = Object)]
    pub result: Value,
}

/// Evaluates every `(name, agent)` on `env_id` with the same request, hence the same reset seeds.
/// `dt` converts steps to seconds for the time to the goal.
pub fn compare_policies(
    env_id: &str,
    agents: Vec<(String, Box<dyn Agent + '_>)>,
    request: &EvalRequest,
    dt: f64,
) -> Result<Vec<ComparedPolicy>, EnvError> {
    let options = MakeOptions::default();
    let mut out = Vec::new();
    for (policy, mut agent) in agents {
        let r = evaluate_policy(
            agent.as_mut(),
            env_id,
            &options,
            request.n_eval_episodes as usize,
            request.seed,
            request.n_trajectories as usize,
        )?;
        let wins: Vec<usize> = (0..r.episode_successes.len())
            .filter(|&k| r.episode_successes[k])
            .collect();
        let mean = |xs: Vec<f64>| (!xs.is_empty()).then(|| xs.iter().sum::<f64>() / xs.len() as f64);
        out.push(ComparedPolicy {
            policy,
            mean_reward: r.mean_reward,
            std_reward: r.std_reward,
            success_rate: r.success_rate,
            collision_rate: r.collision_rate,
            mean_time_to_goal: mean(wins.iter().map(|&k| r.episode_lengths[k] as f64 * dt).collect()),
            mean_path_length: mean(
                wins.iter()
                    .filter_map(|&k| r.episode_path_lengths.get(k).copied())
                    .collect(),
            ),
            result: serde_json::to_value(&r).expect("an EvalResult is plain data"),
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn requests_outside_the_ranges_name_their_field() {
        assert!(EvalRequest::default().validate().is_ok());
        let zero = EvalRequest {
            n_eval_episodes: 0,
            ..Default::default()
        };
        assert_eq!(zero.validate().unwrap_err().field, "n_eval_episodes");
        let many = EvalRequest {
            n_eval_episodes: 3,
            n_trajectories: 4,
            ..Default::default()
        };
        assert_eq!(many.validate().unwrap_err().field, "n_trajectories");
    }

    #[test]
    fn the_baseline_meets_the_same_start_states() {
        let ppo = crate::rl::ppo::Ppo::new("CartPole-v1", MakeOptions::default(), Default::default()).unwrap();
        let req = EvalRequest {
            n_eval_episodes: 3,
            n_trajectories: 3,
            seed: 42,
            ..Default::default()
        };
        let report = evaluate_with_baseline(&ppo.policy, "CartPole-v1", &MakeOptions::default(), &req).unwrap();
        let first = |v: &Value| {
            v["trajectories"]
                .as_array()
                .unwrap()
                .iter()
                .map(|t| t["states"][0].clone())
                .collect::<Vec<_>>()
        };
        assert_eq!(first(&report.result), first(&report.baseline));
        assert_eq!(report.result["episode_rewards"].as_array().unwrap().len(), 3);
    }
}
