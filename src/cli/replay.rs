//! `reforco replay`: step an env with the given actions, one JSON line per step — for checking
//! our envs against Gymnasium's step by step.

use serde_json::{json, Value};

use super::CliResult;
use crate::rl::env::make;
use crate::rl::space::{Action, Space};

#[derive(clap::Args, Debug)]
pub struct ReplayArgs {
    #[arg(long)]
    pub env: String,
    /// The initial state, comma-separated (the env's `init_state` reset option).
    #[arg(long, allow_hyphen_values = true)]
    pub init_state: Option<String>,
    #[arg(long)]
    pub seed: Option<u64>,
    /// Actions: `0,1,1` for Discrete; `0.5,0.1;1,-1` (one group per step) for Box.
    #[arg(long, allow_hyphen_values = true)]
    pub actions: String,
    /// Env keyword arguments as a JSON object.
    #[arg(long)]
    pub kwargs: Option<String>,
}

fn floats(s: &str) -> Result<Vec<f64>, String> {
    s.split(',')
        .map(|v| v.trim().parse::<f64>().map_err(|_| format!("\"{v}\" não é um número")))
        .collect()
}

pub fn run(a: ReplayArgs) -> CliResult {
    let mut env = make(&a.env, &super::make_options(a.kwargs.as_deref())?)?;
    let options = a
        .init_state
        .as_deref()
        .map(floats)
        .transpose()?
        .map(|s| json!({ "init_state": s }));
    let (obs, _) = env.reset(a.seed, options.as_ref())?;
    println!("{}", json!({ "obs": obs, "reset": true }));
    let discrete = matches!(env.action_space(), Space::Discrete { .. });
    let steps: Vec<&str> = if discrete {
        a.actions.split(',').collect()
    } else {
        a.actions.split(';').collect()
    };
    for raw in steps.iter().map(|s| s.trim()).filter(|s| !s.is_empty()) {
        let step = if discrete {
            let i: usize = raw.parse().map_err(|_| format!("ação \"{raw}\" não é um inteiro"))?;
            env.step(Action::Discrete(i))?
        } else {
            let v: Vec<f32> = floats(raw)?.into_iter().map(|x| x as f32).collect();
            env.step(Action::Box(&v))?
        };
        let line: Value = json!({
            "obs": step.obs,
            "reward": step.reward,
            "terminated": step.terminated,
            "truncated": step.truncated,
        });
        println!("{line}");
    }
    Ok(())
}
