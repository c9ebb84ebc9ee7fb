//! `reforco eval`: evaluate a saved model, or a baseline policy, and print a JSON summary.

use std::path::PathBuf;

use super::CliResult;
use crate::rl::baselines::{baseline, BASELINES};
use crate::rl::checkpoint::load_model;
use crate::rl::env::MakeOptions;
use crate::rl::eval::{evaluate_policy, Agent, PolicyAgent};

#[derive(clap::Args, Debug)]
pub struct EvalArgs {
    /// A model saved by `reforco train` (or a checkpoint).
    #[arg(long, conflicts_with = "policy")]
    pub model: Option<PathBuf>,
    /// The env to evaluate on (default: the model's).
    #[arg(long)]
    pub env: Option<String>,
    /// A baseline in place of --model: random, proportional, proportional-reverse (ReachGoal), reactive, potential
    /// (ObstacleAvoid).
    #[arg(long)]
    pub policy: Option<String>,
    #[arg(long, visible_alias = "n-eval-episodes", default_value_t = 10)]
    pub episodes: usize,
    /// Episode k resets with seed + k, so runs with the same seed meet the same starts.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Take the most likely action (SB3's default); `--deterministic false` samples.
    #[arg(long, default_value_t = true, num_args = 0..=1, default_missing_value = "true", action = clap::ArgAction::Set)]
    pub deterministic: bool,
    /// Also record the first N episodes step by step (render states) in the output.
    #[arg(long, default_value_t = 0)]
    pub trajectories: usize,
}

pub fn run(a: EvalArgs) -> CliResult {
    let loaded = a.model.as_ref().map(|p| load_model(p)).transpose()?;
    let env = match (&a.env, &loaded) {
        (Some(e), _) => e.clone(),
        (None, Some((_, meta))) => meta.env_id.clone(),
        (None, None) => return Err("informe --model, ou --env com --policy".into()),
    };
    let mut agent: Box<dyn Agent + '_> = match (&loaded, a.policy.as_deref()) {
        (Some((policy, _)), _) => Box::new(PolicyAgent::new(policy, a.deterministic, a.seed)),
        (None, Some(name)) => baseline(name, &env, a.seed).ok_or_else(|| {
            format!(
                "a política \"{name}\" não existe para {env}; as de referência são: {}",
                BASELINES.join(", ")
            )
        })?,
        (None, None) => return Err("informe --model ou --policy".into()),
    };
    let result = evaluate_policy(
        agent.as_mut(),
        &env,
        &MakeOptions::default(),
        a.episodes,
        a.seed,
        a.trajectories,
    )?;
    println!("{}", serde_json::to_string_pretty(&result)?);
    Ok(())
}
