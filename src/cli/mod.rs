//! The commands of the `reforco` binary. Each lives in its own module; `run` dispatches.

mod bench;
mod eval;
mod predict;
mod replay;
mod train;
mod worker;

use clap::{Parser, Subcommand};

pub use bench::BenchArgs;
pub use eval::EvalArgs;
pub use predict::PredictArgs;
pub use replay::ReplayArgs;
pub use train::TrainArgs;
pub use worker::WorkerArgs;

/// Reforço: a playground for "Introdução a Aprendizado por Reforço" — Gymnasium-exact envs and
/// SB3-faithful PPO, fast on a laptop CPU.
///
/// Without a command, starts the playground server (the same as `reforco serve`).
#[derive(Parser, Debug)]
#[command(name = "reforco", version, about, args_conflicts_with_subcommands = true)]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
    /// The server's flags when no command is given.
    #[command(flatten)]
    pub serve: crate::web::ServeArgs,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Start the playground server (the default command).
    Serve(Box<crate::web::ServeArgs>),
    /// Train PPO on an env and save the model.
    Train(Box<TrainArgs>),
    /// Evaluate a saved model (or a baseline policy) and print a JSON summary.
    Eval(EvalArgs),
    /// Run the env checker and print its report.
    CheckEnv(CheckEnvArgs),
    /// Print a saved policy's action, value and distribution for given observations.
    Predict(PredictArgs),
    /// Step an env with given actions and print one JSON line per step.
    Replay(ReplayArgs),
    /// Measure env stepping and training throughput.
    Bench(BenchArgs),
    /// Train a web node's jobs on this machine, taken from its engine (--engine nats://…).
    Worker(WorkerArgs),
    /// Internal: the child process that runs a student's code (started by the server itself).
    #[command(hide = true)]
    Sandbox(SandboxArgs),
}

#[derive(clap::Args, Debug)]
pub struct SandboxArgs {
    /// `task`, `env` or `train`.
    pub role: String,
    /// The directories a training child may write.
    pub writable: Vec<std::path::PathBuf>,
}

/// A child's role: its protocol on stdin and stdout.
fn sandbox(a: SandboxArgs) -> CliResult {
    use crate::sandbox::Role;
    match Role::parse(&a.role) {
        Some(Role::Env) => crate::sandbox::child::serve_env()?,
        Some(Role::Task) => crate::web::scripts::serve_task()?,
        Some(Role::Train) => crate::jobs::serve_training(&a.writable)?,
        None => return Err(format!("papel desconhecido: {}", a.role).into()),
    }
    Ok(())
}

#[derive(clap::Args, Debug)]
pub struct CheckEnvArgs {
    /// Env id, e.g. ReachGoal-v0.
    #[arg(long)]
    pub env: String,
    /// Env keyword arguments as a JSON object, e.g. '{"unseeded_rng": true}'.
    #[arg(long)]
    pub kwargs: Option<String>,
    /// Print the report as JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Errors of the CLI: a message for the terminal.
pub type CliResult = Result<(), Box<dyn std::error::Error>>;

pub fn run(cli: Cli) -> CliResult {
    match cli.command {
        None => serve(cli.serve),
        Some(Command::Serve(a)) => serve(*a),
        Some(Command::Train(a)) => train::run(*a),
        Some(Command::Eval(a)) => eval::run(a),
        Some(Command::CheckEnv(a)) => check_env(a),
        Some(Command::Predict(a)) => predict::run(a),
        Some(Command::Replay(a)) => replay::run(a),
        Some(Command::Bench(a)) => bench::run(a),
        Some(Command::Worker(a)) => worker::run(a),
        Some(Command::Sandbox(a)) => sandbox(a),
    }
}

/// How much lower than the training threads the web threads run (a `nice` increment). When a
/// class's viewers and training want the same cores, training gets them: a page costs a fraction
/// of a millisecond either way, while a training step taken by a viewer is lost to the student.
const WEB_THREAD_NICE: i32 = 5;

/// Lowers the calling thread's priority by `increment` (Linux: per thread; elsewhere: no-op).
fn lower_thread_priority(increment: i32) {
    #[cfg(target_os = "linux")]
    // SAFETY: `nice` only changes the calling thread's scheduling priority.
    unsafe {
        libc::nice(increment);
    }
    #[cfg(not(target_os = "linux"))]
    let _ = increment;
}

/// `reforco serve`: resolves the settings (flag > env > default), starts logging and a
/// multi-threaded tokio runtime, and serves until Ctrl-C or SIGTERM.
fn serve(args: crate::web::ServeArgs) -> CliResult {
    let settings = crate::web::Settings::from_env(&args)?;
    init_logging();
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .on_thread_start(|| lower_thread_priority(WEB_THREAD_NICE))
        .build()?;
    runtime.block_on(async {
        let app = crate::web::Application::build(settings).await?;
        println!("Reforço em {}", app.url());
        if app.local_addr().ip().is_unspecified() {
            println!("(aceitando conexões de outras máquinas em {})", app.local_addr());
        }
        app.run_until_stopped(crate::web::shutdown_signal()).await?;
        farewell("Reforço encerrado.");
        Ok(())
    })
}

/// Prints the last line of a clean stop. Whoever read stdout may have gone (a pipe closed, a
/// terminal shut): the stop is still clean, so a failed write is not an error.
fn farewell(line: &str) {
    use std::io::Write;
    let _ = writeln!(std::io::stdout(), "{line}");
}

/// Logs to stderr, at `info` unless `RUST_LOG` says otherwise.
fn init_logging() {
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info"));
    // A second call (a test running commands in-process) keeps the first subscriber.
    let _ = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr)
        .with_ansi(std::io::IsTerminal::is_terminal(&std::io::stderr()))
        .try_init();
}

/// Parses `--kwargs` JSON into make options.
pub(crate) fn make_options(kwargs: Option<&str>) -> Result<crate::rl::env::MakeOptions, Box<dyn std::error::Error>> {
    let mut opts = crate::rl::env::MakeOptions::default();
    if let Some(k) = kwargs {
        match serde_json::from_str(k)? {
            serde_json::Value::Object(m) => opts.kwargs = m,
            other => return Err(format!("--kwargs precisa ser um objeto JSON, recebeu {other}").into()),
        }
    }
    Ok(opts)
}

fn check_env(a: CheckEnvArgs) -> CliResult {
    let mut env = crate::rl::env::make(&a.env, &make_options(a.kwargs.as_deref())?)?;
    let report = crate::rl::env::check::check_env(env.as_mut());
    if a.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        println!("{}", report.to_text());
    }
    if report.is_ok() {
        Ok(())
    } else {
        Err(format!("{} não passou na verificação", a.env).into())
    }
}
