//! `reforco bench`: env stepping and PPO training throughput on one thread, the figures that
//! `bench/side_by_side.sh` sets beside Gymnasium's and SB3's.

use std::time::Instant;

use serde::Serialize;

use super::CliResult;
use crate::rl::env::{make, MakeOptions};
use crate::rl::logger::{CancelToken, NoObserver};
use crate::rl::ppo::{preset, Ppo, Preset};
use crate::rl::rng::seeded;
use crate::rl::space::OwnedAction;

#[derive(clap::Args, Debug)]
pub struct BenchArgs {
    /// Env steps for the raw stepping measurement.
    #[arg(long, default_value_t = 5_000_000)]
    pub env_steps: u64,
    /// Training timesteps per preset.
    #[arg(long, default_value_t = 50_000)]
    pub timesteps: u64,
    /// Print JSON instead of a table.
    #[arg(long)]
    pub json: bool,
}

#[derive(Serialize)]
struct Row {
    what: String,
    env: String,
    steps: u64,
    seconds: f64,
    steps_per_second: f64,
}

/// Steps `env_id` with random actions (drawn beforehand), resetting at episode ends.
fn env_stepping(env_id: &str, steps: u64) -> Result<Row, Box<dyn std::error::Error>> {
    let mut env = make(env_id, &MakeOptions::default())?;
    let mut rng = seeded(0);
    let actions: Vec<OwnedAction> = (0..4096).map(|_| env.action_space().sample(&mut rng)).collect();
    let mut obs = vec![0.0f32; env.observation_space().flat_dim()];
    env.reset_into(Some(0), None, &mut obs)?;
    let start = Instant::now();
    for i in 0..steps {
        let t = env.step_into(actions[(i % 4096) as usize].as_action(), &mut obs)?;
        if t.terminated || t.truncated {
            env.reset_into(None, None, &mut obs)?;
        }
    }
    let seconds = start.elapsed().as_secs_f64();
    std::hint::black_box(&obs);
    Ok(Row {
        what: "env.step".into(),
        env: env_id.into(),
        steps,
        seconds,
        steps_per_second: steps as f64 / seconds,
    })
}

fn training(env_id: &str, p: Preset, steps: u64) -> Result<Row, Box<dyn std::error::Error>> {
    let mut ppo = Ppo::new(env_id, MakeOptions::default(), preset(p, env_id))?;
    let start = Instant::now();
    ppo.learn(steps, &mut NoObserver, &CancelToken::new(), None)?;
    let seconds = start.elapsed().as_secs_f64();
    let name = match p {
        Preset::Course => "train course",
        Preset::Tuned => "train tuned",
    };
    Ok(Row {
        what: name.into(),
        env: env_id.into(),
        steps: ppo.num_timesteps,
        seconds,
        steps_per_second: ppo.num_timesteps as f64 / seconds,
    })
}

pub fn run(a: BenchArgs) -> CliResult {
    let mut rows = vec![env_stepping("CartPole-v1", a.env_steps)?];
    for id in crate::rl::env::registry()
        .iter()
        .map(|s| s.id)
        .filter(|id| *id != "CartPole-v1")
    {
        rows.push(env_stepping(id, a.env_steps / 5)?);
    }
    rows.push(training("CartPole-v1", Preset::Course, a.timesteps)?);
    rows.push(training("CartPole-v1", Preset::Tuned, a.timesteps)?);
    if a.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
    } else {
        println!(
            "{:<14} {:<16} {:>10} {:>9} {:>14}",
            "what", "env", "steps", "seconds", "steps/s"
        );
        for r in &rows {
            println!(
                "{:<14} {:<16} {:>10} {:>9.3} {:>14.0}",
                r.what, r.env, r.steps, r.seconds, r.steps_per_second
            );
        }
    }
    Ok(())
}
