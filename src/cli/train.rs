//! `reforco train`: PPO on an env, with a progress bar, SB3's log table, JSON logs,
//! TensorBoard runs, checkpoints and resume.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use indicatif::{ProgressBar, ProgressStyle};
use serde_json::Value;

use super::CliResult;
use crate::rl::callbacks::{EvalCallback, EvalCallbackRequest, EvalPoint};
use crate::rl::checkpoint::{save_model, ModelMeta};
use crate::rl::logger::{CancelToken, Fanout, Observer, ProgressRecord};
use crate::rl::ppo::policy::ActorCritic;
use crate::rl::ppo::{preset, CheckpointSchedule, LearnOutcome, Ppo, PpoConfig, Preset, Schedule};

#[derive(clap::Args, Debug)]
pub struct TrainArgs {
    /// Env id, e.g. CartPole-v1.
    #[arg(long)]
    pub env: Option<String>,
    /// Starting hyperparameters: course (the module's values) or tuned (known to work for the env).
    #[arg(long, default_value = "course")]
    pub preset: String,
    /// Total env steps to reach (absolute, also when resuming) [default: 100000, or the
    /// checkpoint's own total when resuming].
    #[arg(long)]
    pub timesteps: Option<u64>,
    #[arg(long)]
    pub seed: Option<u64>,
    /// Where to save the trained model.
    #[arg(long, default_value = "model.safetensors")]
    pub out: PathBuf,
    /// Write a checkpoint every N timesteps (SB3's CheckpointCallback save_freq, in env steps).
    #[arg(long)]
    pub checkpoint_every: Option<u64>,
    /// Folder for checkpoints (default: `checkpoints/` beside --out).
    #[arg(long)]
    pub checkpoint_dir: Option<PathBuf>,
    /// Resume from a checkpoint file.
    #[arg(long)]
    pub resume: Option<PathBuf>,
    /// TensorBoard log folder (SB3's tensorboard_log): each run goes to PPO_1, PPO_2, …
    #[arg(long)]
    pub tensorboard_log: Option<PathBuf>,
    /// Write one JSON object per rollout, with SB3's logger keys.
    #[arg(long)]
    pub log_json: Option<PathBuf>,
    /// Print SB3's log table every N rollouts (0: never).
    #[arg(long, default_value_t = 1)]
    pub log_interval: u64,
    /// Env keyword arguments as a JSON object.
    #[arg(long)]
    pub kwargs: Option<String>,
    /// Evaluate the policy every N steps of the vectorised env, i.e. every N × n_envs timesteps
    /// (SB3's EvalCallback eval_freq) [default: 10000 when --stop-at-reward is given].
    #[arg(long)]
    pub eval_freq: Option<u64>,
    /// Episodes per evaluation (SB3's n_eval_episodes) [default: 5].
    #[arg(long)]
    pub n_eval_episodes: Option<usize>,
    /// Stop once an evaluation's mean reward reaches this (SB3's StopTrainingOnRewardThreshold),
    /// e.g. 475 for CartPole-v1.
    #[arg(long)]
    pub stop_at_reward: Option<f64>,
    #[command(flatten)]
    pub hyperparameters: Hyperparameters,
}

/// SB3's hyperparameters, by SB3's names; each overrides the preset. Schedules as
/// rl-baselines3-zoo writes them: `lin_1e-3` is linear from 1e-3 to 0.
#[derive(clap::Args, Debug, Default)]
pub struct Hyperparameters {
    /// Adam step size, e.g. 3e-4 or lin_1e-3.
    #[arg(long = "learning_rate", alias = "learning-rate", value_name = "V")]
    pub learning_rate: Option<String>,
    /// Steps per env per rollout.
    #[arg(long = "n_steps", alias = "n-steps", value_name = "N")]
    pub n_steps: Option<String>,
    /// Minibatch size; should divide n_steps × n_envs.
    #[arg(long = "batch_size", alias = "batch-size", value_name = "N")]
    pub batch_size: Option<String>,
    /// Passes over each rollout.
    #[arg(long = "n_epochs", alias = "n-epochs", value_name = "N")]
    pub n_epochs: Option<String>,
    /// Discount factor, in (0, 1].
    #[arg(long, value_name = "V")]
    pub gamma: Option<String>,
    /// GAE λ, in [0, 1].
    #[arg(long = "gae_lambda", alias = "gae-lambda", value_name = "V")]
    pub gae_lambda: Option<String>,
    /// PPO's clip ε, e.g. 0.2 or lin_0.2.
    #[arg(long = "clip_range", alias = "clip-range", value_name = "V")]
    pub clip_range: Option<String>,
    /// Clip of the value update (unset: none).
    #[arg(long = "clip_range_vf", alias = "clip-range-vf", value_name = "V")]
    pub clip_range_vf: Option<String>,
    /// Entropy bonus weight.
    #[arg(long = "ent_coef", alias = "ent-coef", value_name = "V")]
    pub ent_coef: Option<String>,
    /// Value loss weight.
    #[arg(long = "vf_coef", alias = "vf-coef", value_name = "V")]
    pub vf_coef: Option<String>,
    /// Global gradient-norm clip.
    #[arg(long = "max_grad_norm", alias = "max-grad-norm", value_name = "V")]
    pub max_grad_norm: Option<String>,
    /// Early-stop an update past 1.5 × this approximate KL (unset: never).
    #[arg(long = "target_kl", alias = "target-kl", value_name = "V")]
    pub target_kl: Option<String>,
    /// Normalise advantages per minibatch (true/false).
    #[arg(long = "normalize_advantage", alias = "normalize-advantage", value_name = "B")]
    pub normalize_advantage: Option<String>,
    /// Envs stepped together.
    #[arg(long = "n_envs", alias = "n-envs", value_name = "N")]
    pub n_envs: Option<String>,
}

impl Hyperparameters {
    fn pairs(&self) -> Vec<(&'static str, &str)> {
        let all = [
            ("learning_rate", &self.learning_rate),
            ("n_steps", &self.n_steps),
            ("batch_size", &self.batch_size),
            ("n_epochs", &self.n_epochs),
            ("gamma", &self.gamma),
            ("gae_lambda", &self.gae_lambda),
            ("clip_range", &self.clip_range),
            ("clip_range_vf", &self.clip_range_vf),
            ("ent_coef", &self.ent_coef),
            ("vf_coef", &self.vf_coef),
            ("max_grad_norm", &self.max_grad_norm),
            ("target_kl", &self.target_kl),
            ("normalize_advantage", &self.normalize_advantage),
            ("n_envs", &self.n_envs),
        ];
        all.into_iter()
            .filter_map(|(k, v)| v.as_deref().map(|v| (k, v)))
            .collect()
    }
}

/// Parses a value as SB3 configs write it: a number, `lin_<v>` (linear schedule), true/false.
fn parse_value(name: &str, raw: &str) -> Result<Value, String> {
    if let Some(v) = raw.strip_prefix("lin_") {
        let v: f64 = v
            .parse()
            .map_err(|_| format!("--{name} {raw}: depois de lin_ vem um número"))?;
        return Ok(serde_json::json!({ "linear": v }));
    }
    if let Ok(b) = raw.parse::<bool>() {
        return Ok(Value::Bool(b));
    }
    if let Ok(i) = raw.parse::<u64>() {
        return Ok(Value::from(i));
    }
    if let Ok(i) = raw.parse::<i64>() {
        return Ok(Value::from(i));
    }
    raw.parse::<f64>()
        .map(Value::from)
        .map_err(|_| format!("--{name} {raw}: esperado um número (ou lin_<número>)"))
}

/// Applies the hyperparameters given on the command line to `config`.
fn apply_overrides(config: &mut PpoConfig, h: &Hyperparameters) -> Result<(), Box<dyn std::error::Error>> {
    for (name, raw) in h.pairs() {
        config.set(name, &parse_value(name, raw)?)?;
    }
    Ok(())
}

/// Progress bar with steps, fps, ETA and ep_rew_mean; SB3's table every `log_interval` rollouts.
struct Console {
    bar: ProgressBar,
    log_interval: u64,
}

impl Observer for Console {
    fn on_progress(&mut self, r: &ProgressRecord) {
        self.bar.set_position(r.total_timesteps());
        let rew = r
            .get("rollout/ep_rew_mean")
            .map(|v| format!("{v:.1}"))
            .unwrap_or_else(|| "—".into());
        self.bar
            .set_message(format!("{} fps, ep_rew_mean {rew}", r.get("time/fps").unwrap_or(0.0)));
        let it = r.get("time/iterations").unwrap_or(0.0) as u64;
        if self.log_interval > 0 && it.is_multiple_of(self.log_interval) {
            self.bar.println(r.to_table());
        }
    }
    fn on_checkpoint(&mut self, path: &Path, _: u64) {
        self.bar.println(format!("checkpoint salvo em {}", path.display()));
    }
}

/// Saves each new best model of the evaluations, as SB3's `best_model_save_path`.
struct BestModel {
    path: PathBuf,
    meta: ModelMeta,
    bar: ProgressBar,
}

impl Observer for BestModel {
    fn on_new_best(&mut self, policy: &ActorCritic, e: &EvalPoint) {
        self.meta.num_timesteps = e.num_timesteps;
        let said = match save_model(&self.path, policy, &self.meta) {
            Ok(()) => format!("salvo em {}", self.path.display()),
            Err(err) => format!("não foi possível salvá-lo: {err}"),
        };
        self.bar.println(format!(
            "novo melhor modelo em {} passos: eval/mean_reward {:.1}, {said}",
            e.num_timesteps, e.mean_reward
        ));
    }
}

/// One JSON object per rollout.
struct JsonLog(BufWriter<File>);

impl Observer for JsonLog {
    fn on_progress(&mut self, r: &ProgressRecord) {
        // A full disk must not stop training; the console still reports progress.
        if serde_json::to_writer(&mut self.0, r).is_ok() {
            let _ = self.0.write_all(b"\n");
        }
    }
}

pub fn run(a: TrainArgs) -> CliResult {
    let (mut ppo, total) = match &a.resume {
        Some(path) => {
            let (ppo, saved_total) = Ppo::from_checkpoint(path)?;
            eprintln!(
                "retomando {} de {} passos ({})",
                ppo.env_id,
                ppo.num_timesteps,
                path.display()
            );
            (ppo, a.timesteps.unwrap_or(saved_total))
        }
        None => {
            let env = a
                .env
                .as_deref()
                .ok_or("informe o ambiente com --env (por exemplo --env CartPole-v1)")?;
            let mut config = preset(a.preset.parse::<Preset>()?, env);
            apply_overrides(&mut config, &a.hyperparameters)?;
            if let Some(seed) = a.seed {
                config.seed = seed;
            }
            for w in config.validate()? {
                eprintln!("aviso: {}", w.message);
            }
            (
                Ppo::new(env, super::make_options(a.kwargs.as_deref())?, config)?,
                a.timesteps.unwrap_or(100_000),
            )
        }
    };
    eprintln!("treinando PPO em {} com {}", ppo.env_id, describe(&ppo.config));

    let bar = ProgressBar::new(total);
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} passos [{elapsed_precise}<{eta_precise}] {msg}")
            .expect("valid template"),
    );
    bar.set_position(ppo.num_timesteps);
    let mut console = Console {
        bar: bar.clone(),
        log_interval: a.log_interval,
    };
    let mut json = a
        .log_json
        .as_ref()
        .map(|p| File::create(p).map(|f| JsonLog(BufWriter::new(f))))
        .transpose()?;
    let mut tb = match &a.tensorboard_log {
        Some(dir) => Some(crate::rl::logger::TensorBoardObserver::create(dir)?),
        None => None,
    };
    let mut observers: Vec<&mut dyn Observer> = vec![&mut console];
    if let Some(j) = json.as_mut() {
        observers.push(j);
    }
    if let Some(t) = tb.as_mut() {
        eprintln!(
            "TensorBoard: tensorboard --logdir {}",
            a.tensorboard_log.as_ref().expect("set").display()
        );
        observers.push(t);
    }
    let schedule = a.checkpoint_every.map(|every| CheckpointSchedule {
        every,
        dir: a
            .checkpoint_dir
            .clone()
            .unwrap_or_else(|| a.out.parent().unwrap_or(Path::new(".")).join("checkpoints")),
        prefix: "ppo_model".into(),
    });
    let request = EvalCallbackRequest {
        eval_freq: a.eval_freq,
        n_eval_episodes: a.n_eval_episodes,
        stop_at_reward: a.stop_at_reward,
    };
    let mut eval = request.settings(ppo.config.seed)?.map(EvalCallback::new);
    let mut best = eval.as_ref().map(|_| BestModel {
        path: a.out.with_file_name("best_model.safetensors"),
        meta: ppo.model_meta(),
        bar: bar.clone(),
    });
    if let Some(b) = best.as_mut() {
        observers.push(b);
    }
    let cancel = CancelToken::new();
    let outcome = ppo.learn(total, &mut Fanout(observers), &cancel, schedule.as_ref(), eval.as_mut())?;
    bar.finish();
    if let (LearnOutcome::RewardThreshold, Some(e)) = (outcome, eval.as_ref().and_then(|e| e.evaluations.last())) {
        eprintln!(
            "resolvido: eval/mean_reward {:.1} ≥ {} em {} passos; o treino parou antes dos {total}",
            e.mean_reward,
            a.stop_at_reward.unwrap_or_default(),
            e.num_timesteps
        );
    }
    if let Some(j) = json.as_mut() {
        j.0.flush()?;
    }
    ppo.save_model(&a.out)?;
    eprintln!("modelo salvo em {} ({} passos)", a.out.display(), ppo.num_timesteps);
    Ok(())
}

fn describe(c: &PpoConfig) -> String {
    let s = |s: &Schedule| match s {
        Schedule::Constant(v) => format!("{v}"),
        Schedule::Linear { linear } => format!("lin_{linear}"),
    };
    format!(
        "learning_rate={} n_steps={} batch_size={} n_epochs={} gamma={} gae_lambda={} clip_range={} ent_coef={} n_envs={} seed={}",
        s(&c.learning_rate), c.n_steps, c.batch_size, c.n_epochs, c.gamma, c.gae_lambda, s(&c.clip_range), c.ent_coef, c.n_envs, c.seed
    )
}
