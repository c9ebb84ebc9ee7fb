//! `reforco train`: PPO on an env, with a progress bar, SB3's log table, JSON logs,
//! TensorBoard runs, checkpoints and resume.

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use indicatif::{ProgressBar, ProgressStyle};
use serde_json::Value;

use super::CliResult;
use crate::rl::logger::{CancelToken, Fanout, Observer, ProgressRecord};
use crate::rl::ppo::{preset, CheckpointSchedule, Ppo, PpoConfig, Preset, Schedule};

#[derive(clap::Args, Debug)]
pub struct TrainArgs {
    /// Env id, e.g. CartPole-v1.
    #[arg(long)]
    pub env: Option<String>,
    /// Starting hyperparameters: course (the module's values) or tuned (known to work for the env).
    #[arg(long, default_value = "course")]
    pub preset: String,
    /// Total env steps to reach (absolute, also when resuming).
    #[arg(long, default_value_t = 100_000)]
    pub timesteps: u64,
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
    /// Hyperparameters with SB3's names: --learning_rate 3e-4 (or lin_1e-3), --n_steps 2048,
    /// --batch_size, --n_epochs, --gamma, --gae_lambda, --clip_range, --clip_range_vf, --ent_coef,
    /// --vf_coef, --max_grad_norm, --target_kl, --n_envs, --normalize_advantage.
    #[arg(trailing_var_arg = true, allow_hyphen_values = true, hide = true)]
    pub hyperparameters: Vec<String>,
}

/// Parses a value as SB3 configs write it: a number, `lin_<v>` (linear schedule), true/false.
fn parse_value(name: &str, raw: &str) -> Result<Value, String> {
    if let Some(v) = raw.strip_prefix("lin_") {
        let v: f64 = v.parse().map_err(|_| format!("--{name} {raw}: depois de lin_ vem um número"))?;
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

/// Applies `--name value` pairs (SB3 names; dashes accepted for underscores) to `config`.
pub(crate) fn apply_overrides(config: &mut PpoConfig, args: &[String]) -> Result<(), Box<dyn std::error::Error>> {
    let mut it = args.iter();
    while let Some(flag) = it.next() {
        let name = flag
            .strip_prefix("--")
            .ok_or_else(|| format!("argumento inesperado {flag}: hiperparâmetros vêm como --nome valor"))?
            .replace('-', "_");
        let raw = it.next().ok_or_else(|| format!("--{name} precisa de um valor"))?;
        config.set(&name, &parse_value(&name, raw)?)?;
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
        let rew = r.get("rollout/ep_rew_mean").map(|v| format!("{v:.1}")).unwrap_or_else(|| "—".into());
        self.bar.set_message(format!("{} fps, ep_rew_mean {rew}", r.get("time/fps").unwrap_or(0.0)));
        let it = r.get("time/iterations").unwrap_or(0.0) as u64;
        if self.log_interval > 0 && it.is_multiple_of(self.log_interval) {
            self.bar.println(r.to_table());
        }
    }
    fn on_checkpoint(&mut self, path: &Path, _: u64) {
        self.bar.println(format!("checkpoint salvo em {}", path.display()));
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
            eprintln!("retomando {} de {} passos ({})", ppo.env_id, ppo.num_timesteps, path.display());
            let total = if a.timesteps == 100_000 && saved_total != 100_000 { saved_total } else { a.timesteps };
            (ppo, total)
        }
        None => {
            let env = a.env.as_deref().ok_or("informe o ambiente com --env (por exemplo --env CartPole-v1)")?;
            let mut config = preset(a.preset.parse::<Preset>()?, env);
            apply_overrides(&mut config, &a.hyperparameters)?;
            if let Some(seed) = a.seed {
                config.seed = seed;
            }
            for w in config.validate()? {
                eprintln!("aviso: {}", w.message);
            }
            (Ppo::new(env, super::make_options(a.kwargs.as_deref())?, config)?, a.timesteps)
        }
    };
    eprintln!("treinando PPO em {} com {}", ppo.env_id, describe(&ppo.config));

    let bar = ProgressBar::new(total);
    bar.set_style(
        ProgressStyle::with_template("{bar:30} {pos}/{len} passos [{elapsed_precise}<{eta_precise}] {msg}")
            .expect("valid template"),
    );
    bar.set_position(ppo.num_timesteps);
    let mut console = Console { bar: bar.clone(), log_interval: a.log_interval };
    let mut json = a.log_json.as_ref().map(|p| File::create(p).map(|f| JsonLog(BufWriter::new(f)))).transpose()?;
    let mut tb = match &a.tensorboard_log {
        Some(dir) => Some(crate::rl::logger::TensorBoardObserver::create(dir)?),
        None => None,
    };
    let mut observers: Vec<&mut dyn Observer> = vec![&mut console];
    if let Some(j) = json.as_mut() {
        observers.push(j);
    }
    if let Some(t) = tb.as_mut() {
        eprintln!("TensorBoard: tensorboard --logdir {}", a.tensorboard_log.as_ref().expect("set").display());
        observers.push(t);
    }
    let schedule = a.checkpoint_every.map(|every| CheckpointSchedule {
        every,
        dir: a.checkpoint_dir.clone().unwrap_or_else(|| a.out.parent().unwrap_or(Path::new(".")).join("checkpoints")),
        prefix: "ppo_model".into(),
    });
    let cancel = CancelToken::new();
    ppo.learn(total, &mut Fanout(observers), &cancel, schedule.as_ref())?;
    bar.finish();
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
