//! `reforco bench`: env stepping and PPO training throughput on one thread, the figures that
//! `bench/side_by_side.sh` sets beside Gymnasium's and SB3's, and what a student's script costs
//! beside the native env it mirrors.

use std::time::Instant;

use serde::Serialize;

use super::CliResult;
use crate::course::scripts::{env_id, TEMPLATES};
use crate::rl::env::{make, MakeOptions};
use crate::rl::logger::{CancelToken, NoObserver};
use crate::rl::ppo::{preset, Ppo, Preset};
use crate::rl::rng::seeded;
use crate::rl::script::ScriptSource;
use crate::rl::space::OwnedAction;

/// The template whose env the script rows run: the module's 3.2 env, which mirrors ReachGoal-v0.
const SCRIPT_TEMPLATE: &str = "robo_alcanca_objetivo";
/// The native env the script is set beside.
const SCRIPT_NATIVE: &str = "ReachGoal-v0";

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

/// An env to measure: its id, the options that build it, and the name its rows show.
struct Subject {
    id: String,
    options: MakeOptions,
    label: String,
}

impl Subject {
    fn native(id: &str) -> Subject {
        Subject {
            id: id.into(),
            options: MakeOptions::default(),
            label: id.into(),
        }
    }

    /// The script editor's template `template`, as a student's first version of it.
    fn script(template: &str) -> Subject {
        let t = TEMPLATES
            .iter()
            .find(|t| t.id == template)
            .expect("the bench's template is one of the editor's");
        let id = env_id(t.name, 1);
        Subject {
            options: MakeOptions::script(ScriptSource {
                env_id: id.clone(),
                kind: t.kind,
                source: t.source.into(),
            }),
            id,
            label: format!("script:{}.py", t.id),
        }
    }
}

/// Steps the env with random actions (drawn beforehand), resetting at episode ends.
fn env_stepping(s: &Subject, steps: u64) -> Result<Row, Box<dyn std::error::Error>> {
    let mut env = make(&s.id, &s.options)?;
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
        env: s.label.clone(),
        steps,
        seconds,
        steps_per_second: steps as f64 / seconds,
    })
}

fn training(s: &Subject, p: Preset, steps: u64) -> Result<Row, Box<dyn std::error::Error>> {
    let mut ppo = Ppo::new(&s.id, s.options.clone(), preset(p, &s.id))?;
    let start = Instant::now();
    ppo.learn(steps, &mut NoObserver, &CancelToken::new(), None, None)?;
    let seconds = start.elapsed().as_secs_f64();
    let name = match p {
        Preset::Course => "train course",
        Preset::Tuned => "train tuned",
    };
    Ok(Row {
        what: name.into(),
        env: s.label.clone(),
        steps: ppo.num_timesteps,
        seconds,
        steps_per_second: ppo.num_timesteps as f64 / seconds,
    })
}

pub fn run(a: BenchArgs) -> CliResult {
    let mut rows = vec![env_stepping(&Subject::native("CartPole-v1"), a.env_steps)?];
    for id in crate::rl::env::registry()
        .iter()
        .map(|s| s.id)
        .filter(|id| *id != "CartPole-v1")
    {
        rows.push(env_stepping(&Subject::native(id), a.env_steps / 5)?);
    }
    let script = Subject::script(SCRIPT_TEMPLATE);
    // An interpreted step costs about a hundred native ones: a fiftieth of the steps keeps the row
    // near a second.
    rows.push(env_stepping(&script, a.env_steps / 50)?);
    rows.push(training(&Subject::native("CartPole-v1"), Preset::Course, a.timesteps)?);
    rows.push(training(&Subject::native("CartPole-v1"), Preset::Tuned, a.timesteps)?);
    let native_course = training(&Subject::native(SCRIPT_NATIVE), Preset::Course, a.timesteps)?;
    let script_course = training(&script, Preset::Course, a.timesteps)?;
    let slowdown = native_course.steps_per_second / script_course.steps_per_second;
    rows.push(native_course);
    rows.push(script_course);
    if a.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
    } else {
        let width = rows.iter().map(|r| r.env.len()).max().unwrap_or(0);
        println!(
            "{:<14} {:<width$} {:>10} {:>9} {:>14}",
            "what", "env", "steps", "seconds", "steps/s"
        );
        for r in &rows {
            println!(
                "{:<14} {:<width$} {:>10} {:>9.3} {:>14.0}",
                r.what, r.env, r.steps, r.seconds, r.steps_per_second
            );
        }
        println!(
            "\nPPO course trains {slowdown:.2}× slower on {} than on {SCRIPT_NATIVE}.",
            script.label
        );
    }
    Ok(())
}
