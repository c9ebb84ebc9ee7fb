//! `reforco predict`: what a saved policy outputs for one observation — the action, V(s) and the
//! distribution's parameters — for checking a model against SB3 after loading it there.

use std::path::PathBuf;

use serde_json::json;

use super::CliResult;
use crate::rl::checkpoint::load_model;
use crate::rl::ppo::mlp::Tape;
use crate::rl::ppo::policy::{ActionKind, Workspace};
use crate::rl::rng::seeded;

#[derive(clap::Args, Debug)]
pub struct PredictArgs {
    #[arg(long)]
    pub model: PathBuf,
    /// Observations, comma-separated; several separated by ';'.
    #[arg(long, allow_hyphen_values = true)]
    pub obs: String,
}

pub fn run(a: PredictArgs) -> CliResult {
    let (policy, _) = load_model(&a.model)?;
    let mut ws = Workspace::default();
    let mut tape = Tape::default();
    for raw in a.obs.split(';').filter(|s| !s.trim().is_empty()) {
        let obs: Vec<f32> = raw
            .split(',')
            .map(|v| v.trim().parse::<f32>().map_err(|_| format!("\"{v}\" não é um número")))
            .collect::<Result<_, _>>()?;
        if obs.len() != policy.obs_dim {
            return Err(format!(
                "a observação tem {} números; o modelo espera {}",
                obs.len(),
                policy.obs_dim
            )
            .into());
        }
        let mut action = vec![0.0f32; policy.kind.action_dim()];
        policy.predict(&obs, true, &mut seeded(0), &mut ws, &mut action);
        let mut value = [0.0f32];
        policy.values(&obs, &mut tape, &mut value);
        let head = policy.head(&obs);
        let dist = match &policy.kind {
            ActionKind::Categorical { .. } => json!({ "logits": head }),
            ActionKind::Gaussian { .. } => json!({ "mean": head, "log_std": policy.log_std_values() }),
        };
        println!(
            "{}",
            json!({ "obs": obs, "action": action, "value": value[0], "distribution": dist })
        );
    }
    Ok(())
}
