//! `reforco worker`: trains the web node's jobs on this machine, taking them from the engine.

use std::path::PathBuf;

use super::CliResult;
use crate::engine::{run_worker, WorkerSettings};
use crate::web::configuration::{engine_of, parse_engine_url, ENV_ENGINE};
use crate::web::jobs_service::CHECKPOINTS_PER_RUN;

#[derive(clap::Args, Debug)]
pub struct WorkerArgs {
    /// The web node's NATS JetStream server, e.g. nats://10.0.0.5:4222 [env: REFORCO_ENGINE].
    #[arg(long, value_name = "URL")]
    pub engine: Option<String>,
    /// Jobs trained at once, a core each.
    #[arg(long, value_name = "N", default_value_t = 1, value_parser = clap::value_parser!(u16).range(1..))]
    pub slots: u16,
    /// This worker's name on the instructor's dashboard [default: <host>-<pid>].
    #[arg(long)]
    pub id: Option<String>,
    /// Where runs keep their files until they are sent [default: a new temporary directory].
    #[arg(long, value_name = "DIR")]
    pub scratch_dir: Option<PathBuf>,
    #[command(flatten)]
    pub engine_auth: crate::engine::EngineAuthArgs,
}

pub fn run(a: WorkerArgs) -> CliResult {
    let engine = match (
        a.engine,
        std::env::var(ENV_ENGINE).ok().filter(|v| !v.trim().is_empty()),
    ) {
        (Some(v), _) => parse_engine_url("--engine", &v)?,
        (None, Some(v)) => parse_engine_url(ENV_ENGINE, &v)?,
        (None, None) => {
            return Err(format!(
                "diga onde está o motor: --engine nats://host:4222 (ou {ENV_ENGINE}), o mesmo do servidor web"
            )
            .into())
        }
    };
    crate::sandbox::install(std::env::current_exe()?);
    let host = crate::engine::host_name();
    let scratch = match a.scratch_dir {
        Some(dir) => dir,
        None => std::env::temp_dir().join(format!("reforco-worker-{}", std::process::id())),
    };
    let (engine, engine_auth) = engine_of(&a.engine_auth, engine, |name| std::env::var(name).ok())?;
    let settings = WorkerSettings {
        engine_url: engine,
        engine_auth,
        id: a.id.unwrap_or_else(|| format!("{host}-{}", std::process::id())),
        host,
        slots: usize::from(a.slots),
        scratch_dir: scratch.clone(),
        checkpoints_per_run: CHECKPOINTS_PER_RUN,
    };
    super::init_logging();
    println!("worker {} esperando treinos de {}", settings.id, settings.engine_url);
    let runtime = tokio::runtime::Builder::new_multi_thread().enable_all().build()?;
    let done = runtime.block_on(run_worker(settings, crate::web::shutdown_signal()));
    let _ = std::fs::remove_dir_all(&scratch);
    done?;
    super::farewell("worker encerrado.");
    Ok(())
}
