//! `reforco bench`: env stepping and PPO training throughput on one thread, the figures that
//! `bench/side_by_side.sh` sets beside Gymnasium's and SB3's, and what a student's script costs
//! beside the native env it mirrors. Then how close training comes to the machine's limit: the
//! PPO kernels timed alone on CartPole-v1's shapes, the `gemm` crate's single-thread peak on a
//! large product, and each training row's GFLOP/s as a fraction of that peak
//! (`rl::ppo::flops` counts the operations; docs/performance.md reads the figures).

use std::time::Instant;

use rand::Rng;
use serde::Serialize;

use super::CliResult;
use crate::course::scripts::{env_id, TEMPLATES};
use crate::jobs::{run_in_child, Job, JobEvent, JobSpec, LocalRunner, RunOutcome, Start};
use crate::rl::env::{make, MakeOptions};
use crate::rl::logger::{CancelToken, NoObserver};
use crate::rl::ppo::adam::{clip_grad_norm, Adam};
use crate::rl::ppo::flops;
use crate::rl::ppo::policy::{ActOutput, LossCoefs, Minibatch, Workspace, HIDDEN};
use crate::rl::ppo::{preset, Ppo, PpoConfig, Preset};
use crate::rl::rng::seeded;
use crate::rl::script::ScriptSource;
use crate::rl::space::OwnedAction;
use crate::store::{Disk, DiskSettings};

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
    /// Floating-point operations per env step (training rows) or per call (kernel rows), as
    /// `rl::ppo::flops` counts them; absent for env stepping.
    #[serde(skip_serializing_if = "Option::is_none")]
    flops_per_step: Option<f64>,
    /// `flops_per_step × steps_per_second`, in 10⁹ per second.
    #[serde(skip_serializing_if = "Option::is_none")]
    gflops: Option<f64>,
    /// `gflops` over the `gemm peak` row's.
    #[serde(skip_serializing_if = "Option::is_none")]
    fraction_of_peak: Option<f64>,
}

impl Row {
    fn new(what: &str, env: &str, steps: u64, seconds: f64) -> Row {
        Row {
            what: what.into(),
            env: env.into(),
            steps,
            seconds,
            steps_per_second: steps as f64 / seconds,
            flops_per_step: None,
            gflops: None,
            fraction_of_peak: None,
        }
    }

    /// The row with `flops` per step and its GFLOP/s; `fraction_of_peak` is set once the peak
    /// is known ([`run`]).
    fn with_flops(mut self, flops: f64) -> Row {
        self.flops_per_step = Some(flops);
        self.gflops = Some(flops * self.steps_per_second / 1e9);
        self
    }

    /// Seconds per step (per call for the kernel rows).
    fn seconds_per_step(&self) -> f64 {
        self.seconds / self.steps as f64
    }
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
    Ok(Row::new("env.step", &s.label, steps, seconds))
}

/// Trains `p` for `steps`; the row's flops are the preset's per env step.
fn training(s: &Subject, p: Preset, steps: u64) -> Result<Row, Box<dyn std::error::Error>> {
    let mut ppo = Ppo::new(&s.id, s.options.clone(), preset(p, &s.id))?;
    let per_step = flops::per_env_step(&ppo.policy, &ppo.config).total();
    let start = Instant::now();
    ppo.learn(steps, &mut NoObserver, &CancelToken::new(), None, None)?;
    let seconds = start.elapsed().as_secs_f64();
    let name = match p {
        Preset::Course => "train course",
        Preset::Tuned => "train tuned",
    };
    Ok(Row::new(name, &s.label, ppo.num_timesteps, seconds).with_flops(per_step))
}

/// Trains `p` on the script `s` as the server does, in a training child (`crate::sandbox`), and
/// reads the child's own `time/fps` (SB3's: steps since the start of `learn` over its seconds), so
/// the row is set beside [`training`]'s without the child's start-up and final evaluation.
fn training_in_child(s: &Subject, p: Preset, steps: u64) -> Result<Row, Box<dyn std::error::Error>> {
    let dir = std::env::temp_dir().join(format!("reforco-bench-{}", std::process::id()));
    let spec = JobSpec {
        owner: "bench".into(),
        class: None,
        env_id: s.id.clone(),
        make_options: s.options.clone(),
        config: preset(p, &s.id),
        total_timesteps: steps,
        eval: None,
        start: Start::New,
    };
    let (sink, events) = std::sync::mpsc::channel();
    let job = Job::new(1, spec, Some(sink));
    let runner = LocalRunner {
        data_dir: dir.clone(),
        checkpoints_per_run: 1,
        disk: std::sync::Arc::new(Disk::new(
            &dir,
            DiskSettings {
                min_free_bytes: 0,
                reserve_bytes: 0,
            },
        )),
    };
    let outcome = run_in_child(&runner, &job);
    drop(job);
    let _ = std::fs::remove_dir_all(&dir);
    if let RunOutcome::Failed(e) = outcome {
        return Err(e.into());
    }
    let last = events
        .into_iter()
        .filter_map(|(_, e)| match &*e {
            JobEvent::Progress { record } => Some(record.clone()),
            _ => None,
        })
        .last()
        .ok_or("the child reported no progress")?;
    let fps = last.get("time/fps").ok_or("no time/fps")?;
    let done = last.total_timesteps();
    let name = match p {
        Preset::Course => "train course",
        Preset::Tuned => "train tuned",
    };
    Ok(Row::new(
        name,
        &format!("{} (processo filho)", s.label),
        done,
        done as f64 / fps,
    ))
}

/// Rounds a kernel is timed in; its row is the fastest, so that a busy moment of the machine
/// does not count against the kernel.
const ROUNDS: usize = 5;

/// Rounds of the three training rows that compare a script with its native env.
const SCRIPT_ROUNDS: usize = 3;

/// The row of the most steps per second.
fn fastest(rows: Vec<Row>) -> Row {
    rows.into_iter()
        .max_by(|a, b| a.steps_per_second.total_cmp(&b.steps_per_second))
        .expect("at least one round")
}
/// Wall time of one round (and of the warm-up that sizes it), in seconds.
const ROUND_SECONDS: f64 = 0.02;

/// Calls `f` for [`ROUND_SECONDS`] to warm up and size a round, then [`ROUNDS`] rounds of that
/// many calls; returns the calls per round and the fastest round's seconds.
fn time_kernel(mut f: impl FnMut()) -> (u64, f64) {
    let start = Instant::now();
    let mut calls = 0u64;
    while start.elapsed().as_secs_f64() < ROUND_SECONDS {
        f();
        calls += 1;
    }
    let mut best = f64::INFINITY;
    for _ in 0..ROUNDS {
        let t = Instant::now();
        for _ in 0..calls {
            f();
        }
        best = best.min(t.elapsed().as_secs_f64());
    }
    (calls, best)
}

/// Sizes of the square products the peak is measured on.
const PEAK_SIZES: [usize; 2] = [256, 512];

/// `[m, k] · [k, n]` f32 products (row-major, the destination overwritten) through the `gemm`
/// crate on this thread (`Parallelism::None`), the crate the minibatches go through. The row
/// counts `2·m·n·k` flops per call.
fn gemm_row(what: &str, m: usize, n: usize, k: usize) -> Row {
    let mut rng = seeded(0);
    let lhs: Vec<f32> = (0..m * k).map(|_| rng.random_range(-1.0..1.0)).collect();
    let rhs: Vec<f32> = (0..k * n).map(|_| rng.random_range(-1.0..1.0)).collect();
    let mut dst = vec![0.0f32; m * n];
    let (calls, seconds) = time_kernel(|| {
        // SAFETY: `lhs` is m × k, `rhs` k × n and `dst` m × n, all row-major as the strides say,
        // and `dst` is borrowed mutably: every element gemm touches is inside its slice and
        // nothing aliases.
        unsafe {
            gemm::gemm(
                m,
                n,
                k,
                dst.as_mut_ptr(),
                1,
                n as isize,
                false,
                lhs.as_ptr(),
                1,
                k as isize,
                rhs.as_ptr(),
                1,
                n as isize,
                0.0,
                1.0,
                false,
                false,
                false,
                gemm::Parallelism::None,
            );
        }
        std::hint::black_box(&mut dst);
    });
    let flops = 2.0 * (m * n * k) as f64;
    Row::new(what, &format!("f32 {m}x{k} * {k}x{n}"), calls, seconds).with_flops(flops)
}

/// [`gemm_row`] over [`PEAK_SIZES`]³: the machine's single-core peak as a well-tuned kernel
/// reaches it, the reference of every `fraction_of_peak`. [`run`] keeps the best of these rows.
fn gemm_peak() -> Vec<Row> {
    PEAK_SIZES.iter().map(|&n| gemm_row("gemm peak", n, n, n)).collect()
}

/// The rows of one preset's kernels on `env_id`'s shapes: the rollout's `act` on `n_envs`
/// observations; `loss_and_grad` (forward and backward of both nets) on a minibatch of
/// `batch_size`, and the `gemm` crate alone on that minibatch's hidden-layer product; and, if
/// `optimizer`, one optimiser step as training takes it (gradient clip, then Adam through
/// `params_mut`, with whatever its drop does to the packed weights) and its parts alone.
fn kernels(env_id: &str, p: Preset, optimizer: bool) -> Result<Vec<Row>, Box<dyn std::error::Error>> {
    let ppo = Ppo::new(env_id, MakeOptions::default(), preset(p, env_id))?;
    let mut policy = ppo.policy.clone();
    let PpoConfig {
        n_envs,
        batch_size,
        max_grad_norm,
        ..
    } = ppo.config;
    let d = policy.obs_dim;
    let ad = policy.kind.action_dim();
    let head = policy.kind.head_dim();
    let mut rng = seeded(1);
    let mut ws = Workspace::default();
    let mut rows = Vec::new();

    let obs: Vec<f32> = (0..n_envs * d).map(|_| rng.random_range(-0.2..0.2)).collect();
    let mut actions = vec![0.0f32; n_envs * ad];
    let mut out = vec![
        ActOutput {
            value: 0.0,
            log_prob: 0.0
        };
        n_envs
    ];
    let mut act_rng = seeded(2);
    let (calls, seconds) = time_kernel(|| {
        policy.act(&obs, false, &mut act_rng, &mut ws, &mut actions, &mut out);
        std::hint::black_box(&out);
    });
    let per_call = (flops::act(&policy) * n_envs as u64) as f64;
    rows.push(Row::new(&format!("act b{n_envs}"), env_id, calls, seconds).with_flops(per_call));

    let b = batch_size;
    let obs: Vec<f32> = (0..b * d).map(|_| rng.random_range(-0.2..0.2)).collect();
    let actions: Vec<f32> = (0..b * ad).map(|_| rng.random_range(0..head) as f32).collect();
    let old_log_prob: Vec<f32> = (0..b)
        .map(|_| -(head as f32).ln() + rng.random_range(-0.1..0.1))
        .collect();
    let old_values: Vec<f32> = (0..b).map(|_| rng.random_range(-1.0..1.0)).collect();
    let advantages: Vec<f32> = (0..b).map(|_| rng.random_range(-1.0..1.0)).collect();
    let returns: Vec<f32> = (0..b).map(|_| rng.random_range(0.0..10.0)).collect();
    let mb = Minibatch {
        obs: &obs,
        actions: &actions,
        old_log_prob: &old_log_prob,
        old_values: &old_values,
        advantages: &advantages,
        returns: &returns,
    };
    let coefs = LossCoefs {
        clip_range: 0.2,
        clip_range_vf: None,
        ent_coef: 0.0,
        vf_coef: 0.5,
        normalize_advantage: true,
    };
    let mut grads = vec![0.0f32; policy.params().len()];
    let (calls, seconds) = time_kernel(|| {
        std::hint::black_box(policy.loss_and_grad(&mb, coefs, &mut ws, &mut grads));
    });
    let per_call = ((flops::minibatch_forward(&policy) + flops::minibatch_backward(&policy)) * b as u64) as f64;
    rows.push(Row::new(&format!("fwd+bwd b{b}"), env_id, calls, seconds).with_flops(per_call));
    // What gemm reaches on the largest product inside it, a hidden layer's forward on the
    // minibatch: the ceiling for these shapes.
    rows.push(gemm_row(&format!("gemm hidden b{b}"), b, HIDDEN[1], HIDDEN[0]));

    if optimizer {
        let mut adam = Adam::new(policy.params().len());
        let (calls, seconds) = time_kernel(|| {
            clip_grad_norm(&mut grads, max_grad_norm);
            adam.step(&mut policy.params_mut(), &grads, 3e-4);
        });
        let adam_flops = flops::adam_step(&policy) as f64;
        rows.push(Row::new("optimizer step", env_id, calls, seconds).with_flops(adam_flops));
        // Its parts alone: Adam, the clip, and `Mlp::pack` of both networks (the transposed
        // weights the small-batch forward reads). After the first call the gradient's norm is
        // within the clip, so the clip row times the norm (the scaling a clipped gradient adds is
        // one multiply per parameter).
        let mut params = policy.params().to_vec();
        let (calls, seconds) = time_kernel(|| adam.step(&mut params, &grads, 3e-4));
        std::hint::black_box(&params);
        rows.push(Row::new("adam", env_id, calls, seconds).with_flops(adam_flops));
        let (calls, seconds) = time_kernel(|| {
            std::hint::black_box(clip_grad_norm(&mut grads, max_grad_norm));
        });
        rows.push(Row::new("grad clip", env_id, calls, seconds));
        let mut packed = Vec::new();
        let (calls, seconds) = time_kernel(|| {
            policy.pi.pack(policy.params(), &mut packed);
            policy.vf.pack(policy.params(), &mut packed);
            std::hint::black_box(&packed);
        });
        rows.push(Row::new("pack", env_id, calls, seconds));
    }
    Ok(rows)
}

/// Where one CartPole-v1 training row's time per env step goes, from the kernel rows: the
/// rollout's `act` (one call per `n_envs` steps), `env.step`, `n_epochs` forward and backward
/// passes, the step's share of optimiser steps, and the rest: what the kernels timed alone do not
/// account for (buffer, GAE, shuffling, minibatch gathering…, and noise: the kernel rows are the
/// fastest of their rounds, so the rest can come out slightly negative).
fn time_budget(name: &str, config: &PpoConfig, train: &Row, kernel: [&Row; 3], env_step: &Row) -> String {
    let [act, fwd_bwd, optimizer] = kernel;
    let us = |s: f64| s * 1e6;
    let measured = us(train.seconds_per_step());
    let act = us(act.seconds_per_step()) / config.n_envs as f64;
    let env = us(env_step.seconds_per_step());
    let fwd_bwd = us(fwd_bwd.seconds_per_step()) * config.n_epochs as f64 / config.batch_size as f64;
    let steps_per_rollout = config.n_epochs * config.rollout_size().div_ceil(config.batch_size);
    let optimizer = us(optimizer.seconds_per_step()) * steps_per_rollout as f64 / config.rollout_size() as f64;
    let rest = measured - act - env - fwd_bwd - optimizer;
    format!(
        "{name}: {measured:.2} µs per env step = act {act:.2} + env.step {env:.2} + fwd+bwd {fwd_bwd:.2} \
         + optimizer {optimizer:.2} + rest {rest:.2}"
    )
}

pub fn run(a: BenchArgs) -> CliResult {
    // The peak is measured first and again last, and the best kept: a moment of the other core's
    // load or of a slower clock then does not lower the reference.
    let mut peaks = gemm_peak();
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
    let cartpole = Subject::native("CartPole-v1");
    let course_row = rows.len();
    rows.push(training(&cartpole, Preset::Course, a.timesteps)?);
    rows.push(training(&cartpole, Preset::Tuned, a.timesteps)?);
    // The rounds alternate native, script and child, so that a slow spell of the machine falls
    // on all three alike; each keeps its fastest.
    let native = Subject::native(SCRIPT_NATIVE);
    let (mut native_course, mut script_course, mut child_course) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..SCRIPT_ROUNDS {
        native_course.push(training(&native, Preset::Course, a.timesteps)?);
        script_course.push(training(&script, Preset::Course, a.timesteps)?);
        child_course.push(training_in_child(&script, Preset::Course, a.timesteps)?);
    }
    let (native_course, script_course, child_course) =
        (fastest(native_course), fastest(script_course), fastest(child_course));
    let slowdown = native_course.steps_per_second / script_course.steps_per_second;
    let child_slowdown = native_course.steps_per_second / child_course.steps_per_second;
    rows.push(native_course);
    rows.push(script_course);
    rows.push(child_course);
    // The kernels of both CartPole-v1 presets, alone: `act b1`, `fwd+bwd b64`, the optimizer step
    // and its parts (course), then `act b8`, `fwd+bwd b256` (tuned; same network, so the same
    // optimizer step).
    let kernel_row = rows.len();
    rows.extend(kernels(&cartpole.id, Preset::Course, true)?);
    rows.extend(kernels(&cartpole.id, Preset::Tuned, false)?);
    peaks.extend(gemm_peak());
    let gflops = |r: &Row| r.gflops.unwrap_or(0.0);
    let peak = peaks
        .into_iter()
        .max_by(|a, b| gflops(a).total_cmp(&gflops(b)))
        .expect("PEAK_SIZES is not empty");
    let peak_gflops = gflops(&peak);
    rows.push(peak);
    for r in &mut rows {
        r.fraction_of_peak = r.gflops.map(|g| g / peak_gflops);
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
    } else {
        let width = rows.iter().map(|r| r.env.len()).max().unwrap_or(0);
        println!(
            "{:<14} {:<width$} {:>10} {:>9} {:>14} {:>11} {:>8} {:>7}",
            "what", "env", "steps", "seconds", "steps/s", "flops/step", "GFLOP/s", "of peak"
        );
        for r in &rows {
            let flops = match (r.flops_per_step, r.gflops, r.fraction_of_peak) {
                (Some(f), Some(g), Some(p)) => format!(" {f:>11.0} {g:>8.2} {:>6.1}%", 100.0 * p),
                _ => String::new(),
            };
            println!(
                "{:<14} {:<width$} {:>10} {:>9.3} {:>14.0}{flops}",
                r.what, r.env, r.steps, r.seconds, r.steps_per_second
            );
        }
        println!(
            "\nPPO course trains {slowdown:.2}× slower on {} than on {SCRIPT_NATIVE} in this process, \
             {child_slowdown:.2}× in a training child (as the server runs it); each of the three rows is \
             the fastest of {SCRIPT_ROUNDS} alternating rounds.",
            script.label
        );
        println!(
            "\nKernel rows: steps are calls, flops/step per call; each is the fastest of {ROUNDS} rounds. \
             Peak: the gemm crate on one thread, best of {PEAK_SIZES:?}³ measured first and last."
        );
        let kernel = |what: String| {
            rows[kernel_row..]
                .iter()
                .find(|r| r.what == what)
                .expect("a kernel row of each preset")
        };
        for (name, p, train) in [
            ("CartPole-v1 course", Preset::Course, &rows[course_row]),
            ("CartPole-v1 tuned", Preset::Tuned, &rows[course_row + 1]),
        ] {
            let config = preset(p, &cartpole.id);
            let parts = [
                kernel(format!("act b{}", config.n_envs)),
                kernel(format!("fwd+bwd b{}", config.batch_size)),
                kernel("optimizer step".into()),
            ];
            println!("{}", time_budget(name, &config, train, parts, &rows[0]));
        }
    }
    Ok(())
}
