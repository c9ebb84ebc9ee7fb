//! The PPO training loop, read top to bottom as SB3's `OnPolicyAlgorithm.learn` and
//! `PPO.train`: collect `n_steps × n_envs` transitions with the current policy, compute GAE(λ),
//! then `n_epochs` passes of shuffled minibatches of the clipped-surrogate loss with Adam.
//!
//! Differences from SB3, none of which changes the maths:
//! - `total_timesteps` is the absolute target, also when resuming from a checkpoint (SB3's
//!   `reset_num_timesteps=False` adds it to the steps already done); schedules therefore continue
//!   exactly where an uninterrupted run would be.
//! - Checkpoints are taken between rollouts (at the first rollout boundary at or after each
//!   multiple of `checkpoint_every`), where the state is complete; so are the evaluations of an
//!   [`EvalCallback`] (see [`crate::rl::callbacks`]).

use std::collections::VecDeque;
use std::path::PathBuf;
use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::adam::{clip_grad_norm, Adam};
use super::buffer::RolloutBuffer;
use super::config::{ConfigError, PpoConfig};
use super::mlp::Tape;
use super::policy::{ActOutput, ActorCritic, LossCoefs, LossStats, Workspace};
use crate::rl::callbacks::{EvalCallback, EvalPoint};
use crate::rl::env::{EnvError, MakeOptions};
use crate::rl::logger::{CancelToken, Observer, ProgressRecord};
use crate::rl::rng::{seeded, EnvRng};
use crate::rl::vec_env::{EpisodeRecord, VecEnv};

/// SB3's `stats_window_size`: `rollout/ep_rew_mean` averages the last 100 episodes.
pub const STATS_WINDOW: usize = 100;

#[derive(Debug, thiserror::Error)]
pub enum TrainError {
    #[error(transparent)]
    Config(#[from] ConfigError),
    #[error(transparent)]
    Env(#[from] EnvError),
    #[error("checkpoint: {0}")]
    Checkpoint(String),
    #[error("erro de arquivo: {0}")]
    Io(#[from] std::io::Error),
}

/// How one call to [`Ppo::learn`] ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LearnOutcome {
    /// `total_timesteps` reached.
    Finished,
    /// An evaluation reached the [`EvalCallback`]'s `stop_at_reward` (SB3's
    /// `StopTrainingOnRewardThreshold`): solved before `total_timesteps`.
    RewardThreshold,
    /// The cancel token was set; the policy keeps what it learned so far.
    Cancelled,
}

/// Where and how often to write checkpoints (SB3's `CheckpointCallback`).
#[derive(Clone, Debug)]
pub struct CheckpointSchedule {
    /// Timesteps between checkpoints.
    pub every: u64,
    pub dir: PathBuf,
    /// File names are `<prefix>_<num_timesteps>_steps.safetensors` (SB3's `name_prefix`).
    pub prefix: String,
}

/// The random streams of a run, all derived from `config.seed`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub(crate) struct Rngs {
    pub action: EnvRng,
    pub shuffle: EnvRng,
}

/// A distinct stream for each use of the seed.
pub(crate) fn derive_seed(seed: u64, stream: u64) -> u64 {
    // SplitMix64 of (seed, stream): nearby seeds give unrelated streams.
    let mut z = seed ^ stream.wrapping_mul(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A PPO run: the policy, its optimiser, the envs and the counters.
pub struct Ppo {
    pub env_id: String,
    pub make_options: MakeOptions,
    pub config: PpoConfig,
    pub policy: ActorCritic,
    pub(crate) adam: Adam,
    pub(crate) rngs: Rngs,
    /// Env steps taken so far, over all envs (SB3's `num_timesteps`).
    pub num_timesteps: u64,
    /// Rollouts collected so far (SB3's `iterations`).
    pub iteration: u64,
    /// Epochs of gradient steps done (SB3's `train/n_updates`).
    pub n_updates: u64,
    /// The last [`STATS_WINDOW`] episodes (SB3's `ep_info_buffer`).
    pub ep_info_buffer: VecDeque<EpisodeRecord>,
    /// The best evaluation of the run's [`EvalCallback`], kept in checkpoints.
    pub best_evaluation: Option<EvalPoint>,
    env: VecEnv,
    buffer: RolloutBuffer,
    last_episode_starts: Vec<bool>,
    needs_reset: bool,
    ws: Workspace,
    grads: Vec<f32>,
}

impl Ppo {
    /// A new run on `n_envs` copies of `env_id`, with weights drawn from the seed.
    pub fn new(env_id: &str, make_options: MakeOptions, config: PpoConfig) -> Result<Ppo, TrainError> {
        config.validate()?;
        let env = VecEnv::make(env_id, &make_options, config.n_envs)?;
        let policy = ActorCritic::new(
            env.observation_space(),
            env.action_space(),
            &mut seeded(derive_seed(config.seed, 1)),
        );
        let rngs = Rngs {
            action: seeded(derive_seed(config.seed, 2)),
            shuffle: seeded(derive_seed(config.seed, 3)),
        };
        Ok(Self::assemble(
            env_id,
            make_options,
            config,
            policy,
            Adam::new(0),
            rngs,
            env,
        ))
    }

    pub(crate) fn assemble(
        env_id: &str,
        make_options: MakeOptions,
        config: PpoConfig,
        policy: ActorCritic,
        adam: Adam,
        rngs: Rngs,
        env: VecEnv,
    ) -> Ppo {
        let n_params = policy.params().len();
        let adam = if adam.exp_avg.len() == n_params {
            adam
        } else {
            Adam::new(n_params)
        };
        let buffer = RolloutBuffer::new(config.n_steps, config.n_envs, policy.obs_dim, policy.kind.action_dim());
        Ppo {
            env_id: env_id.to_string(),
            make_options,
            last_episode_starts: vec![true; config.n_envs],
            config,
            policy,
            adam,
            rngs,
            num_timesteps: 0,
            iteration: 0,
            n_updates: 0,
            ep_info_buffer: VecDeque::with_capacity(STATS_WINDOW),
            best_evaluation: None,
            env,
            buffer,
            needs_reset: true,
            ws: Workspace::default(),
            grads: vec![0.0; n_params],
        }
    }

    /// The spaces of the env the policy acts in.
    pub fn policy_spaces(&self) -> (crate::rl::space::Space, crate::rl::space::Space) {
        (self.env.observation_space().clone(), self.env.action_space().clone())
    }

    /// Trains until `num_timesteps >= total_timesteps`, `cancel` is set, or an evaluation of `eval`
    /// reaches its `stop_at_reward`, reporting to `observer`.
    pub fn learn(
        &mut self,
        total_timesteps: u64,
        observer: &mut dyn Observer,
        cancel: &CancelToken,
        checkpoints: Option<&CheckpointSchedule>,
        mut eval: Option<&mut EvalCallback>,
    ) -> Result<LearnOutcome, TrainError> {
        let start = Instant::now();
        let start_timesteps = self.num_timesteps;
        if self.needs_reset {
            // Env copy i starts from seed + i (and the run's offset on resume), as SB3's env.seed().
            self.env
                .reset(Some(self.config.seed.wrapping_add(self.num_timesteps)))?;
            self.last_episode_starts.fill(true);
            self.needs_reset = false;
        }
        if let Some(cb) = eval.as_deref_mut() {
            // A resumed run goes on from its best so far.
            cb.best = cb.best.take().or_else(|| self.best_evaluation.clone());
        }
        let rollout = self.config.rollout_size() as u64;
        while self.num_timesteps < total_timesteps {
            if !self.collect_rollout(observer, cancel)? {
                return Ok(LearnOutcome::Cancelled);
            }
            self.iteration += 1;
            let progress_remaining = 1.0 - self.num_timesteps as f64 / total_timesteps as f64;
            let Some(stats) = self.train(progress_remaining, cancel) else {
                return Ok(LearnOutcome::Cancelled);
            };
            let mut record = self.progress_record(&stats, start, start_timesteps);
            let mut solved = false;
            if let Some(cb) = eval.as_deref_mut() {
                let span = (self.num_timesteps - rollout, self.num_timesteps);
                let (env_id, options, n_envs) = (&self.env_id, &self.make_options, self.config.n_envs);
                let evaluated = cb.after_rollout(&self.policy, env_id, options, span, n_envs, cancel)?;
                if let Some(e) = evaluated {
                    e.point.record_into(&mut record);
                    if e.new_best {
                        self.best_evaluation = Some(e.point.clone());
                        observer.on_new_best(&self.policy, &e.point);
                    }
                    solved = e.solved;
                }
            }
            observer.on_progress(&record);
            if let Some(schedule) = checkpoints {
                if self.num_timesteps / schedule.every > (self.num_timesteps - rollout) / schedule.every {
                    let path = schedule
                        .dir
                        .join(format!("{}_{}_steps.safetensors", schedule.prefix, self.num_timesteps));
                    self.save_checkpoint(&path, total_timesteps)?;
                    observer.on_checkpoint(&path, self.num_timesteps);
                }
            }
            if solved {
                return Ok(LearnOutcome::RewardThreshold);
            }
        }
        Ok(LearnOutcome::Finished)
    }

    /// Fills the rollout buffer with `n_steps` steps of every env (SB3's `collect_rollouts`).
    /// Returns false if cancelled.
    fn collect_rollout(&mut self, observer: &mut dyn Observer, cancel: &CancelToken) -> Result<bool, TrainError> {
        let n_envs = self.config.n_envs;
        let ad = self.policy.kind.action_dim();
        let gamma = self.config.gamma as f32;
        let mut actions = vec![0.0f32; n_envs * ad];
        let mut clipped = vec![0.0f32; n_envs * ad];
        let mut out = vec![
            ActOutput {
                value: 0.0,
                log_prob: 0.0
            };
            n_envs
        ];
        let mut values = vec![0.0f32; n_envs];
        let mut log_probs = vec![0.0f32; n_envs];
        let mut rewards = vec![0.0f32; n_envs];
        let mut finished = Vec::new();
        let mut tape = Tape::default();
        let mut terminal_value = [0.0f32];
        let mut obs = Vec::with_capacity(self.env.obs.len());
        self.buffer.reset();
        while !self.buffer.is_full() {
            if cancel.is_cancelled() {
                return Ok(false);
            }
            // Sample a ~ π(·|s) and V(s) for every env.
            obs.clear();
            obs.extend_from_slice(&self.env.obs);
            self.policy
                .act(&obs, false, &mut self.rngs.action, &mut self.ws, &mut actions, &mut out);
            // Gaussian actions are clipped to the action space for the env; the buffer keeps the sample.
            clipped.copy_from_slice(&actions);
            self.policy.kind.clip(&mut clipped);
            finished.clear();
            self.env.step(&clipped, &mut finished)?;
            self.num_timesteps += n_envs as u64;
            observer.on_step(&self.policy, self.num_timesteps);
            for ep in &finished {
                if self.ep_info_buffer.len() == STATS_WINDOW {
                    self.ep_info_buffer.pop_front();
                }
                self.ep_info_buffer.push_back(ep.clone());
                observer.on_episode(ep, self.num_timesteps);
            }
            // A truncated episode could have gone on: bootstrap with γ·V(terminal observation).
            rewards.copy_from_slice(&self.env.rewards);
            let d = self.policy.obs_dim;
            for (i, r) in rewards.iter_mut().enumerate() {
                if self.env.truncated[i] && !self.env.terminated[i] {
                    self.policy.values(
                        &self.env.terminal_obs[i * d..(i + 1) * d],
                        &mut tape,
                        &mut terminal_value,
                    );
                    *r += gamma * terminal_value[0];
                }
            }
            for (i, o) in out.iter().enumerate() {
                values[i] = o.value;
                log_probs[i] = o.log_prob;
            }
            self.buffer
                .add(&obs, &actions, &rewards, &self.last_episode_starts, &values, &log_probs);
            self.last_episode_starts.copy_from_slice(&self.env.dones);
        }
        // V of the observations after the last step, for GAE's tail.
        let mut last_values = vec![0.0f32; n_envs];
        self.policy.values(&self.env.obs, &mut tape, &mut last_values);
        self.buffer
            .compute_returns_and_advantage(&last_values, &self.env.dones, gamma, self.config.gae_lambda as f32);
        Ok(true)
    }

    /// `n_epochs` passes over the rollout (SB3's `PPO.train`). Returns the mean statistics, or
    /// `None` if cancelled between minibatches.
    fn train(&mut self, progress_remaining: f64, cancel: &CancelToken) -> Option<TrainStats> {
        let c = &self.config;
        let lr = c.learning_rate.value(progress_remaining);
        let coefs = LossCoefs {
            clip_range: c.clip_range.value(progress_remaining) as f32,
            clip_range_vf: c.clip_range_vf.map(|v| v as f32),
            ent_coef: c.ent_coef as f32,
            vf_coef: c.vf_coef as f32,
            normalize_advantage: c.normalize_advantage,
        };
        let (batch_size, n_epochs, max_grad_norm, target_kl) = (c.batch_size, c.n_epochs, c.max_grad_norm, c.target_kl);
        let mut sum = LossStats::default();
        let mut count = 0usize;
        let mut last = LossStats::default();
        let mut continue_training = true;
        for _epoch in 0..n_epochs {
            self.buffer.shuffle(&mut self.rngs.shuffle);
            for k in 0..self.buffer.n_minibatches(batch_size) {
                if cancel.is_cancelled() {
                    return None;
                }
                let mb = self.buffer.minibatch(k, batch_size);
                let s = self.policy.loss_and_grad(&mb, coefs, &mut self.ws, &mut self.grads);
                sum.policy_gradient_loss += s.policy_gradient_loss;
                sum.value_loss += s.value_loss;
                sum.entropy_loss += s.entropy_loss;
                sum.approx_kl += s.approx_kl;
                sum.clip_fraction += s.clip_fraction;
                count += 1;
                last = s;
                if target_kl.is_some_and(|kl| s.approx_kl > 1.5 * kl) {
                    continue_training = false;
                    break;
                }
                clip_grad_norm(&mut self.grads, max_grad_norm);
                self.adam.step(&mut self.policy.params_mut(), &self.grads, lr);
            }
            self.n_updates += 1;
            if !continue_training {
                break;
            }
        }
        let n = count.max(1) as f64;
        Some(TrainStats {
            mean: LossStats {
                policy_gradient_loss: sum.policy_gradient_loss / n,
                value_loss: sum.value_loss / n,
                entropy_loss: sum.entropy_loss / n,
                approx_kl: sum.approx_kl / n,
                clip_fraction: sum.clip_fraction / n,
                loss: last.loss,
            },
            learning_rate: lr,
            clip_range: coefs.clip_range as f64,
            explained_variance: explained_variance(&self.buffer.values, &self.buffer.returns),
        })
    }

    fn progress_record(&self, t: &TrainStats, start: Instant, start_timesteps: u64) -> ProgressRecord {
        let mut r = ProgressRecord::default();
        let elapsed = start.elapsed().as_secs_f64();
        r.set("time/iterations", self.iteration as f64);
        r.set("time/total_timesteps", self.num_timesteps as f64);
        r.set("time/time_elapsed", elapsed.floor());
        r.set(
            "time/fps",
            ((self.num_timesteps - start_timesteps) as f64 / elapsed.max(1e-9)).floor(),
        );
        if !self.ep_info_buffer.is_empty() {
            let n = self.ep_info_buffer.len() as f64;
            r.set(
                "rollout/ep_rew_mean",
                self.ep_info_buffer.iter().map(|e| e.ep_return).sum::<f64>() / n,
            );
            r.set(
                "rollout/ep_len_mean",
                self.ep_info_buffer.iter().map(|e| e.length as f64).sum::<f64>() / n,
            );
            let successes: Vec<bool> = self.ep_info_buffer.iter().filter_map(|e| e.is_success).collect();
            if !successes.is_empty() {
                r.set(
                    "rollout/success_rate",
                    successes.iter().filter(|s| **s).count() as f64 / successes.len() as f64,
                );
            }
        }
        r.set("train/policy_gradient_loss", t.mean.policy_gradient_loss);
        r.set("train/value_loss", t.mean.value_loss);
        r.set("train/entropy_loss", t.mean.entropy_loss);
        r.set("train/approx_kl", t.mean.approx_kl);
        r.set("train/clip_fraction", t.mean.clip_fraction);
        r.set("train/loss", t.mean.loss);
        r.set("train/explained_variance", t.explained_variance);
        r.set("train/learning_rate", t.learning_rate);
        r.set("train/clip_range", t.clip_range);
        r.set("train/n_updates", self.n_updates as f64);
        if let Some(v) = self.config.clip_range_vf {
            r.set("train/clip_range_vf", v);
        }
        if let Some(std) = self.policy.mean_std() {
            r.set("train/std", std);
        }
        r
    }
}

struct TrainStats {
    mean: LossStats,
    learning_rate: f64,
    clip_range: f64,
    explained_variance: f64,
}

/// `1 − Var(returns − values) / Var(returns)` over the rollout (SB3's `explained_variance`); NaN
/// when the returns do not vary.
pub fn explained_variance(values: &[f32], returns: &[f32]) -> f64 {
    let var = |xs: &mut dyn Iterator<Item = f64>| {
        let v: Vec<f64> = xs.collect();
        let m = v.iter().sum::<f64>() / v.len() as f64;
        v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64
    };
    let var_y = var(&mut returns.iter().map(|&r| r as f64));
    if var_y == 0.0 {
        return f64::NAN;
    }
    1.0 - var(&mut returns.iter().zip(values).map(|(&r, &v)| (r - v) as f64)) / var_y
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::logger::NoObserver;

    fn first_rollout(seed: u64) -> RolloutBuffer {
        let config = PpoConfig {
            n_steps: 128,
            n_envs: 2,
            batch_size: 64,
            seed,
            ..Default::default()
        };
        let mut ppo = Ppo::new("CartPole-v1", MakeOptions::default(), config).unwrap();
        ppo.env.reset(Some(seed)).unwrap();
        ppo.needs_reset = false;
        assert!(ppo.collect_rollout(&mut NoObserver, &CancelToken::new()).unwrap());
        ppo.buffer
    }

    #[test]
    fn truncated_steps_are_bootstrapped_with_the_terminal_value() {
        // CartPole cut at 5 steps by its TimeLimit: pole still up, so every 5th step is a
        // truncation (not a termination) and its stored reward must be 1 + γ·V(terminal obs).
        let config = PpoConfig {
            n_steps: 20,
            n_envs: 1,
            batch_size: 20,
            gamma: 0.9,
            seed: 2,
            ..Default::default()
        };
        let options = MakeOptions {
            max_episode_steps: Some(5),
            ..Default::default()
        };
        let mut ppo = Ppo::new("CartPole-v1", options, config).unwrap();
        ppo.env.reset(Some(2)).unwrap();
        ppo.needs_reset = false;
        struct Ends(Vec<EpisodeRecord>);
        impl Observer for Ends {
            fn on_episode(&mut self, e: &EpisodeRecord, _: u64) {
                self.0.push(e.clone());
            }
        }
        let mut ends = Ends(Vec::new());
        assert!(ppo.collect_rollout(&mut ends, &CancelToken::new()).unwrap());
        assert_eq!(ends.0.len(), 4);
        assert!(ends.0.iter().all(|e| e.truncated && e.length == 5));
        let mut tape = Tape::default();
        let mut v = [0.0f32];
        for t in 0..20 {
            let r = ppo.buffer.rewards[t];
            if t % 5 == 4 {
                // The terminal observation is the one the next episode's first step does not see:
                // replay the stored obs and action through the env to recover it.
                let mut env = crate::rl::env::make("CartPole-v1", &MakeOptions::default()).unwrap();
                let obs = &ppo.buffer.obs[t * 4..t * 4 + 4];
                let init: Vec<f64> = obs.iter().map(|&x| x as f64).collect();
                let mut o = vec![0.0f32; 4];
                env.reset_into(None, Some(&serde_json::json!({ "init_state": init })), &mut o)
                    .unwrap();
                let a = ppo.buffer.actions[t] as usize;
                env.step_into(crate::rl::space::Action::Discrete(a), &mut o).unwrap();
                ppo.policy.values(&o, &mut tape, &mut v);
                assert!(
                    (r - (1.0 + 0.9 * v[0])).abs() < 1e-4,
                    "step {t}: {r} vs 1 + 0.9·{}",
                    v[0]
                );
                assert!((r - 1.0).abs() > 1e-6, "the bootstrap changed the reward");
            } else {
                assert_eq!(r, 1.0, "step {t}");
            }
        }
        assert!((0..20).all(|t| (ppo.buffer.episode_starts[t] == 1.0) == (t % 5 == 0)));
    }

    #[test]
    fn same_seed_gives_identical_first_rollouts() {
        let (a, b) = (first_rollout(11), first_rollout(11));
        let bits = |v: &[f32]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a.obs), bits(&b.obs));
        assert_eq!(bits(&a.actions), bits(&b.actions));
        assert_eq!(bits(&a.log_probs), bits(&b.log_probs));
        assert_eq!(bits(&a.values), bits(&b.values));
        assert_eq!(bits(&a.advantages), bits(&b.advantages));
        let c = first_rollout(12);
        assert_ne!(bits(&a.obs), bits(&c.obs));
    }

    #[test]
    fn same_seed_gives_the_same_curve_and_cancel_stops_at_once() {
        let run = |cancel_after: Option<usize>| {
            struct Rec(Vec<ProgressRecord>, Option<(usize, CancelToken)>);
            impl Observer for Rec {
                fn on_progress(&mut self, r: &ProgressRecord) {
                    self.0.push(r.clone());
                    if let Some((n, c)) = &self.1 {
                        if self.0.len() >= *n {
                            c.cancel();
                        }
                    }
                }
            }
            let config = PpoConfig {
                n_steps: 64,
                n_envs: 4,
                batch_size: 64,
                n_epochs: 4,
                seed: 3,
                ..Default::default()
            };
            let mut ppo = Ppo::new("CartPole-v1", MakeOptions::default(), config).unwrap();
            let cancel = CancelToken::new();
            let mut rec = Rec(Vec::new(), cancel_after.map(|n| (n, cancel.clone())));
            let outcome = ppo.learn(2048, &mut rec, &cancel, None, None).unwrap();
            (outcome, rec.0, ppo.num_timesteps)
        };
        let (o1, a, _) = run(None);
        let (_, b, _) = run(None);
        assert_eq!(o1, LearnOutcome::Finished);
        assert_eq!(a.len(), 8);
        let strip = |r: &ProgressRecord| {
            let mut r = r.clone();
            r.0.retain(|k, _| !k.starts_with("time/fps") && !k.starts_with("time/time_elapsed"));
            r
        };
        assert_eq!(
            a.iter().map(strip).collect::<Vec<_>>(),
            b.iter().map(strip).collect::<Vec<_>>()
        );
        let (o3, c, steps) = run(Some(2));
        assert_eq!(o3, LearnOutcome::Cancelled);
        assert_eq!(c.len(), 2);
        assert_eq!(steps, 2 * 256, "stopped at the first step of the third rollout");
    }

    #[test]
    fn an_eval_callback_stops_at_its_threshold_and_its_best_survives_a_checkpoint() {
        use crate::rl::callbacks::EvalSettings;
        struct Seen {
            evals: Vec<(u64, f64)>,
            best: Vec<f64>,
        }
        impl Observer for Seen {
            fn on_progress(&mut self, r: &ProgressRecord) {
                if let Some(m) = r.get("eval/mean_reward") {
                    assert!(r.get("eval/mean_ep_length").is_some());
                    self.evals.push((r.total_timesteps(), m));
                }
            }
            fn on_new_best(&mut self, _: &ActorCritic, e: &EvalPoint) {
                self.best.push(e.mean_reward);
            }
        }
        let config = super::super::preset(super::super::Preset::Tuned, "CartPole-v1");
        let mut ppo = Ppo::new("CartPole-v1", MakeOptions::default(), config).unwrap();
        let mut cb = EvalCallback::new(EvalSettings {
            eval_freq: 500,
            n_eval_episodes: 5,
            stop_at_reward: Some(500.0),
            ..EvalSettings::for_run(0)
        });
        let mut seen = Seen {
            evals: Vec::new(),
            best: Vec::new(),
        };
        let outcome = ppo
            .learn(100_000, &mut seen, &CancelToken::new(), None, Some(&mut cb))
            .unwrap();
        assert_eq!(outcome, LearnOutcome::RewardThreshold);
        assert!(ppo.num_timesteps < 100_000, "{}", ppo.num_timesteps);
        // One evaluation at the first rollout (256 steps) at or past each multiple of 500 × 8.
        let at: Vec<u64> = seen.evals.iter().map(|e| e.0).collect();
        let expected: Vec<u64> = (1..=at.len() as u64).map(|k| (k * 4000).div_ceil(256) * 256).collect();
        assert_eq!(at, expected);
        assert_eq!(seen.evals.last().unwrap().1, 500.0);
        assert!(seen.best.windows(2).all(|w| w[0] < w[1]), "{:?}", seen.best);
        assert_eq!(cb.evaluations.len(), seen.evals.len());
        assert_eq!(ppo.best_evaluation, cb.best);
        let best_policy = cb.best_policy.as_ref().unwrap();
        assert_eq!(best_policy.params(), ppo.policy.params(), "it stopped on its best");

        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("ckpt.safetensors");
        ppo.save_checkpoint(&path, 100_000).unwrap();
        let (back, _) = Ppo::from_checkpoint(&path).unwrap();
        assert_eq!(back.best_evaluation, ppo.best_evaluation);
    }
}
