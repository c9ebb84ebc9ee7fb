//! SB3's `EvalCallback`, with its `callback_on_new_best=StopTrainingOnRewardThreshold(...)`:
//! evaluate the policy now and then during training, keep the best one, and stop once it is good
//! enough.
//!
//! As in SB3:
//! - `eval_freq` counts steps of the vectorised env (SB3's callback calls), so evaluations are
//!   `eval_freq × n_envs` timesteps apart; defaults `eval_freq = 10_000`, `n_eval_episodes = 5`;
//! - the policy is evaluated deterministically (argmax, or the Gaussian's mean);
//! - the results are logged as `eval/mean_reward`, `eval/mean_ep_length` and, where the env reports
//!   `is_success`, `eval/success_rate`;
//! - a mean reward above the best so far makes a new best model;
//! - with a `stop_at_reward` (`StopTrainingOnRewardThreshold`'s `reward_threshold`), training
//!   ends once the mean reward reaches it.
//!
//! Differences, none of which changes what is evaluated:
//! - Evaluations happen at the first rollout boundary at or after each multiple of
//!   `eval_freq × n_envs` timesteps, after that rollout's update, as our checkpoints do; SB3 evaluates
//!   mid-rollout the policy of the update before. Their results ride in that rollout's progress
//!   record, so every view of the curves (TensorBoard, the websocket, `/metrics`) gets them.
//! - Episode `k` of every evaluation resets with `seed + k`: every evaluation meets the same
//!   starts, so one evaluation compares with the next; SB3 resets its eval env once and lets later
//!   episodes start where chance puts them.
//! - The best model is kept in memory (and reported through
//!   [`Observer::on_new_best`](super::logger::Observer::on_new_best), for the caller to save);
//!   the best mean reward travels in checkpoints, so a resumed run keeps its best.

use serde::{Deserialize, Serialize};

use super::env::{EnvError, MakeOptions};
use super::eval::{evaluate_policy_unless_cancelled, PolicyAgent};
use super::logger::{CancelToken, ProgressRecord};
use super::ppo::policy::ActorCritic;

/// SB3's `EvalCallback(eval_freq=10000)`.
pub const DEFAULT_EVAL_FREQ: u64 = 10_000;
/// SB3's `EvalCallback(n_eval_episodes=5)`.
pub const DEFAULT_N_EVAL_EPISODES: usize = 5;
/// The most episodes one evaluation may take (each evaluation costs up to this many episodes of
/// forward passes, on the training thread).
pub const MAX_N_EVAL_EPISODES: usize = 100;
/// Evaluation episodes reset with the run's seed plus this plus their number: starts that neither
/// training, the live viewer nor the final evaluation use.
pub const EVAL_SEEDS: u64 = 2_000_000;

/// What to evaluate, how often, and when to stop.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EvalSettings {
    /// Steps of the vectorised env between evaluations: `eval_freq × n_envs` timesteps.
    pub eval_freq: u64,
    /// Episodes per evaluation.
    pub n_eval_episodes: usize,
    /// Episode `k` of each evaluation resets with `seed + k`.
    pub seed: u64,
    /// End training once `eval/mean_reward` reaches this.
    pub stop_at_reward: Option<f64>,
}

/// What the caller asked of the evaluations: each is SB3's default when absent, and evaluations
/// run at all only if one is given.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct EvalCallbackRequest {
    pub eval_freq: Option<u64>,
    pub n_eval_episodes: Option<usize>,
    pub stop_at_reward: Option<f64>,
}

/// Why an [`EvalCallbackRequest`] cannot run, with the field it names.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{field}: {message}")]
pub struct EvalSettingsError {
    pub field: &'static str,
    pub message: String,
}

impl EvalCallbackRequest {
    /// The settings for a run seeded with `run_seed`, or `None` when nothing was asked.
    pub fn settings(&self, run_seed: u64) -> Result<Option<EvalSettings>, EvalSettingsError> {
        if *self == EvalCallbackRequest::default() {
            return Ok(None);
        }
        let refuse = |field, message: String| Err(EvalSettingsError { field, message });
        if self.eval_freq == Some(0) {
            return refuse(
                "eval_freq",
                "eval_freq conta passos do ambiente vetorizado entre avaliações: pelo menos 1".into(),
            );
        }
        if let Some(n) = self.n_eval_episodes.filter(|n| !(1..=MAX_N_EVAL_EPISODES).contains(n)) {
            return refuse(
                "n_eval_episodes",
                format!("n_eval_episodes = {n}: cada avaliação usa de 1 a {MAX_N_EVAL_EPISODES} episódios"),
            );
        }
        if let Some(r) = self.stop_at_reward.filter(|r| !r.is_finite()) {
            return refuse(
                "stop_at_reward",
                format!("stop_at_reward = {r}: precisa ser um número (por exemplo 475 no CartPole-v1)"),
            );
        }
        let defaults = EvalSettings::for_run(run_seed);
        Ok(Some(EvalSettings {
            eval_freq: self.eval_freq.unwrap_or(defaults.eval_freq),
            n_eval_episodes: self.n_eval_episodes.unwrap_or(defaults.n_eval_episodes),
            stop_at_reward: self.stop_at_reward,
            ..defaults
        }))
    }
}

impl EvalSettings {
    /// SB3's defaults, on the evaluation seeds of a run seeded with `run_seed`.
    pub fn for_run(run_seed: u64) -> EvalSettings {
        EvalSettings {
            eval_freq: DEFAULT_EVAL_FREQ,
            n_eval_episodes: DEFAULT_N_EVAL_EPISODES,
            seed: run_seed.wrapping_add(EVAL_SEEDS),
            stop_at_reward: None,
        }
    }
}

/// One evaluation during training.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EvalPoint {
    pub num_timesteps: u64,
    pub mean_reward: f64,
    pub mean_ep_length: f64,
    pub success_rate: Option<f64>,
}

impl EvalPoint {
    /// Adds this evaluation to a progress record under SB3's `eval/` keys.
    pub fn record_into(&self, record: &mut ProgressRecord) {
        record.set("eval/mean_reward", self.mean_reward);
        record.set("eval/mean_ep_length", self.mean_ep_length);
        if let Some(rate) = self.success_rate {
            record.set("eval/success_rate", rate);
        }
    }
}

/// The state of the callback over a run.
#[derive(Clone, Debug)]
pub struct EvalCallback {
    pub settings: EvalSettings,
    /// The best evaluation so far (SB3's `best_mean_reward`).
    pub best: Option<EvalPoint>,
    /// The policy of the best evaluation, as it was then.
    pub best_policy: Option<ActorCritic>,
    /// Every evaluation of this run so far (SB3's `evaluations.npz`).
    pub evaluations: Vec<EvalPoint>,
}

/// What one call to [`EvalCallback::after_rollout`] found.
#[derive(Clone, Debug, PartialEq)]
pub struct Evaluated {
    pub point: EvalPoint,
    /// Better than every evaluation before it.
    pub new_best: bool,
    /// At or above `stop_at_reward`.
    pub solved: bool,
}

impl EvalCallback {
    pub fn new(settings: EvalSettings) -> EvalCallback {
        EvalCallback {
            settings,
            best: None,
            best_policy: None,
            evaluations: Vec::new(),
        }
    }

    /// Whether a rollout that took the run from `before` to `after` timesteps, over `n_envs`
    /// envs, crossed a multiple of `eval_freq × n_envs`.
    pub fn due(&self, before: u64, after: u64, n_envs: usize) -> bool {
        let every = self.settings.eval_freq.max(1).saturating_mul(n_envs as u64);
        after / every > before / every
    }

    /// Evaluates `policy` (at `num_timesteps`) if due, and keeps it if it is the best so far;
    /// `None` if not due, or if `cancel` was set during the evaluation (which then counts for
    /// nothing).
    pub fn after_rollout(
        &mut self,
        policy: &ActorCritic,
        env_id: &str,
        options: &MakeOptions,
        (before, after): (u64, u64),
        n_envs: usize,
        cancel: &CancelToken,
    ) -> Result<Option<Evaluated>, EnvError> {
        if !self.due(before, after, n_envs) {
            return Ok(None);
        }
        let mut agent = PolicyAgent::new(policy, true, self.settings.seed);
        let s = &self.settings;
        let result = evaluate_policy_unless_cancelled(&mut agent, env_id, options, s.n_eval_episodes, s.seed, cancel)?;
        let Some(result) = result else {
            return Ok(None);
        };
        let n = result.episode_lengths.len().max(1) as f64;
        let point = EvalPoint {
            num_timesteps: after,
            mean_reward: result.mean_reward,
            mean_ep_length: result.episode_lengths.iter().map(|&l| l as f64).sum::<f64>() / n,
            success_rate: result.success_rate,
        };
        let new_best = self.best.as_ref().is_none_or(|b| point.mean_reward > b.mean_reward);
        if new_best {
            self.best = Some(point.clone());
            self.best_policy = Some(policy.clone());
        }
        let solved = s.stop_at_reward.is_some_and(|t| point.mean_reward >= t);
        self.evaluations.push(point.clone());
        Ok(Some(Evaluated {
            point,
            new_best,
            solved,
        }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::rng::seeded;
    use crate::rl::space::Space;

    #[test]
    fn evaluations_are_eval_freq_steps_of_the_vec_env_apart() {
        let cb = EvalCallback::new(EvalSettings {
            eval_freq: 1000,
            ..EvalSettings::for_run(0)
        });
        // 8 envs: every 8,000 timesteps, at the first rollout boundary at or past it.
        assert!(!cb.due(7_936, 7_999, 8));
        assert!(cb.due(7_936, 8_192, 8));
        assert!(!cb.due(8_192, 8_448, 8));
        assert!(cb.due(15_872, 16_128, 8));
    }

    #[test]
    fn the_best_is_kept_and_the_threshold_stops() {
        let policy = ActorCritic::new(
            &Space::uniform_box(-5.0, 5.0, 4),
            &Space::Discrete { n: 2 },
            &mut seeded(0),
        );
        let mut cb = EvalCallback::new(EvalSettings {
            eval_freq: 1,
            n_eval_episodes: 3,
            seed: 7,
            stop_at_reward: Some(1e9),
        });
        let e = cb
            .after_rollout(
                &policy,
                "CartPole-v1",
                &MakeOptions::default(),
                (0, 4),
                4,
                &CancelToken::new(),
            )
            .unwrap()
            .expect("due");
        assert!(e.new_best && !e.solved, "{e:?}");
        assert!(e.point.mean_reward >= 8.0 && e.point.mean_ep_length == e.point.mean_reward);
        // The same policy on the same seeds scores the same: not a new best.
        let again = cb
            .after_rollout(
                &policy,
                "CartPole-v1",
                &MakeOptions::default(),
                (4, 8),
                4,
                &CancelToken::new(),
            )
            .unwrap()
            .unwrap();
        assert_eq!(again.point.mean_reward, e.point.mean_reward);
        assert!(!again.new_best);
        assert_eq!(cb.evaluations.len(), 2);
        cb.settings.stop_at_reward = Some(e.point.mean_reward);
        let solved = cb
            .after_rollout(
                &policy,
                "CartPole-v1",
                &MakeOptions::default(),
                (8, 12),
                4,
                &CancelToken::new(),
            )
            .unwrap()
            .unwrap();
        assert!(solved.solved, "reaching the threshold is enough: {solved:?}");
        let cancelled = CancelToken::new();
        cancelled.cancel();
        let none = cb
            .after_rollout(&policy, "CartPole-v1", &MakeOptions::default(), (12, 16), 4, &cancelled)
            .unwrap();
        assert!(
            none.is_none() && cb.evaluations.len() == 3,
            "a stop cuts the evaluation short"
        );
    }
}
