//! The server's side of training: the store, the worker pool and the store writer, opened at
//! start-up (with crash recovery) and closed at shutdown (running jobs checkpoint and end
//! `interrupted`). Handlers reach SQLite only through [`JobsService::with_store`], on a blocking
//! thread, never on tokio's workers.

use std::path::{Path, PathBuf};
use std::sync::atomic::Ordering;
use std::sync::{mpsc, Arc, Mutex};
use std::thread::JoinHandle;

use axum::http::StatusCode;
use serde_json::{Map, Value};
use tokio::sync::{watch, Semaphore, SemaphorePermit};

use crate::engine::{DelayStats, Engine, RemoteRunner, WorkerView};
use crate::jobs::Retention;
pub use crate::jobs::DEFAULT_TIMESTEPS;
use crate::jobs::{
    spawn_store_writer, stored_history, Job as LiveJob, JobId, JobSpec, Limits, LocalRunner, PersistSink, Pool,
    PoolError, Start,
};
use crate::rl::callbacks::EvalCallbackRequest;
use crate::rl::env::MakeOptions;
use crate::rl::ppo::buffer::RolloutBuffer;
use crate::rl::ppo::{preset, PpoConfig, Preset};
use crate::store::{Disk, DiskSettings, Job, JobStatus, NewJob, Store, StoreError};
use crate::web::error::ApiError;

/// The most memory one job's rollout buffer may take (the envs and histories are small beside it).
pub const MAX_ROLLOUT_BYTES: u64 = 512 << 20;

fn open_store(data_dir: &Path, disk: &Disk) -> Result<Store, StoreError> {
    if disk.is_read_only() {
        Store::open_immutable(data_dir)
    } else {
        Store::open(data_dir)
    }
}

/// Start-up recovery: reconciles files and rows, and turns the jobs a stop of the previous
/// process left running or queued into `interrupted` ones, to resume; returns them, running first.
/// The jobs a clean stop interrupted, in the order they go back in the queue at the next start
/// (a JSON list of ids in the data dir, read and removed at start-up).
const RESUME_FILE: &str = "resume-at-start.json";

/// Takes the list a clean stop left: its jobs that are still `interrupted`.
fn take_resume_list(store: &Store, data_dir: &Path) -> Result<Vec<JobId>, StoreError> {
    let path = data_dir.join(RESUME_FILE);
    let Ok(bytes) = std::fs::read(&path) else {
        return Ok(Vec::new());
    };
    let listed: Vec<JobId> = serde_json::from_slice(&bytes).unwrap_or_default();
    let interrupted: std::collections::HashSet<JobId> = store
        .jobs_with_status(JobStatus::Interrupted)?
        .into_iter()
        .map(|j| j.id)
        .collect();
    // Read once: a later crash must not resume them again.
    let _ = std::fs::remove_file(&path);
    Ok(listed.into_iter().filter(|id| interrupted.contains(id)).collect())
}

fn recover(store: &Store, data_dir: &Path) -> Result<Vec<JobId>, StoreError> {
    let orphans = store.reconcile()?;
    if !orphans.rows_without_file.is_empty() || !orphans.files_without_row.is_empty() {
        tracing::warn!(
            rows = orphans.rows_without_file.len(),
            files = orphans.files_without_row.len(),
            "reconciled files and rows left by a crash"
        );
    }
    // A clean stop's jobs first (it ran last and knew its order), then a crash's.
    let mut interrupted = take_resume_list(store, data_dir)?;
    interrupted.extend(store.mark_running_as_interrupted()?);
    // Jobs still waiting when the server stopped lost their place with the old process's queue.
    for job in store.jobs_with_status(JobStatus::Queued)? {
        store.set_status(job.id, JobStatus::Interrupted, None)?;
        interrupted.push(job.id);
    }
    if !interrupted.is_empty() {
        tracing::warn!(
            ?interrupted,
            "jobs that were running when the server stopped are now interrupted"
        );
    }
    Ok(interrupted)
}

/// Store calls on blocking threads at once: one running, one ready to take the lock.
const STORE_TURNS: usize = 2;

/// A training job to create, as its owner asked for it (every field but `env` optional).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct JobRequest {
    pub owner: String,
    pub env: String,
    /// `course` (the default) or `tuned`.
    pub preset: Option<String>,
    /// Overrides of the preset, by SB3 name.
    pub hyperparameters: Map<String, Value>,
    /// [`DEFAULT_TIMESTEPS`] when absent.
    pub total_timesteps: Option<u64>,
    pub seed: Option<u64>,
    pub n_envs: Option<usize>,
    /// The lesson widget it comes from (already checked against the course).
    pub widget: Option<String>,
    /// Evaluations during training, and when to stop.
    pub eval: EvalCallbackRequest,
}

pub struct JobsService {
    store: Arc<Mutex<Store>>,
    pub pool: Arc<Pool>,
    /// The data dir's disk: room, faults, read-only start.
    pub disk: Arc<Disk>,
    /// How many checkpoints and evaluations each job keeps.
    pub retention: Retention,
    /// Evaluations running at once (each takes a core while it runs).
    evaluations: Semaphore,
    /// Store calls handed to blocking threads at once; the store is one connection behind a lock,
    /// so more would only wait there.
    store_turns: Semaphore,
    /// Set when the server begins to shut down: live streams end so that shutdown never waits on a viewer.
    closing: watch::Sender<bool>,
    sink: Mutex<Option<PersistSink>>,
    writer: Mutex<Option<JoinHandle<()>>>,
    /// The jobs a stop of the previous process interrupted: running ones first, then queued ones.
    pub interrupted_at_start: Vec<JobId>,
    /// The engine's workers, when jobs train on them.
    pub remote: Option<Remote>,
    data_dir: PathBuf,
}

/// What the web node sees of training on worker machines.
pub struct Remote {
    pub url: String,
    pub workers: Arc<WorkerView>,
    pub delays: Arc<DelayStats>,
}

/// The machines that train, as the instructor's dashboard shows them.
#[derive(Debug, serde::Serialize, utoipa::ToSchema)]
pub struct Workers {
    /// The engine's URL; `null` when jobs train in this server's own pool.
    pub engine: Option<String>,
    /// Jobs that can train at once.
    pub capacity: usize,
    pub workers: Vec<WorkerInfo>,
    /// How long the workers' messages took to reach this server since it started (the worker's
    /// send time to this server's arrival, so it includes any clock difference between the two);
    /// `null` for this server's own pool.
    pub event_delay: Option<EventDelay>,
}

#[derive(Debug, serde::Serialize, utoipa::ToSchema)]
pub struct EventDelay {
    /// Messages received.
    pub count: u64,
    pub mean_ms: f64,
    pub max_ms: u64,
}

#[derive(Debug, serde::Serialize, utoipa::ToSchema)]
pub struct WorkerInfo {
    pub id: String,
    pub host: String,
    pub slots: usize,
    /// The jobs it trains now.
    pub jobs: Vec<i64>,
    /// When its last heartbeat arrived (Unix ms); now, for this server's own pool.
    pub last_heartbeat_ms: u64,
    /// When it started (Unix ms, its own clock); `null` for this server's own pool.
    pub started_ms: Option<u64>,
    /// Why it gets no work, when it does not: it sent something invalid (it stays out until the
    /// server restarts; remove its credentials to lock it out), or speaks another protocol.
    pub refused: Option<String>,
}

/// Checkpoints a run writes, evenly spaced (the same on this node and on the workers).
pub const CHECKPOINTS_PER_RUN: u64 = 10;

/// Runs the web node follows at once on worker machines (a thread each, mostly asleep).
const REMOTE_RUNS: usize = 256;

impl JobsService {
    /// Opens the store in `data_dir`, recovers from a previous crash (jobs left `running` or `queued`
    /// become `interrupted`, to be resumed; files and rows are reconciled), and starts `workers`
    /// worker threads. When the disk is full or read-only and the database cannot be written, the
    /// service starts read-only ([`Disk`]): it serves what is stored and refuses new jobs.
    pub fn start(
        data_dir: &Path,
        workers: usize,
        limits: Limits,
        disk: DiskSettings,
        retention: Retention,
        engine: Option<Engine>,
    ) -> Result<JobsService, StoreError> {
        let disk = Arc::new(Disk::new(data_dir, disk));
        let (store, interrupted) = match Store::open(data_dir).and_then(|s| recover(&s, data_dir).map(|i| (s, i))) {
            Ok(opened) => opened,
            Err(e) if e.disk_fault().is_some() => {
                tracing::error!(error = %e, "the data dir cannot be written: starting read-only");
                disk.set_read_only("o banco de dados não pôde ser gravado na partida");
                (Store::open_immutable(data_dir)?, Vec::new())
            }
            Err(e) => return Err(e),
        };
        let (sink, rx) = mpsc::channel();
        let writer = spawn_store_writer(open_store(data_dir, &disk)?, disk.clone(), rx, retention.clone());
        let (pool, remote) = match engine {
            None => {
                let runner = LocalRunner {
                    data_dir: data_dir.to_path_buf(),
                    checkpoints_per_run: CHECKPOINTS_PER_RUN,
                    disk: disk.clone(),
                };
                (Pool::new(workers, limits, Arc::new(runner)), None)
            }
            Some(engine) => {
                let runner = Arc::new(RemoteRunner::new(engine, data_dir, disk.clone()));
                let remote = Remote {
                    url: runner.url().to_string(),
                    workers: runner.workers.clone(),
                    delays: runner.delays.clone(),
                };
                // Each thread only follows a run; the workers' free slots decide how many start.
                (Pool::new(REMOTE_RUNS, limits, runner), Some(remote))
            }
        };
        let pool = Arc::new(pool);
        if let Some(remote) = &remote {
            // The pool's threads wait for room; a worker that joins makes some.
            let (workers, pool) = (remote.workers.clone(), Arc::downgrade(&pool));
            tokio::spawn(async move {
                loop {
                    workers.grew.notified().await;
                    match pool.upgrade() {
                        Some(pool) => pool.wake(),
                        None => return,
                    }
                }
            });
        }
        let failing = Arc::downgrade(&pool);
        disk.on_fault(move |fault, _| {
            if let Some(pool) = failing.upgrade() {
                pool.fail_running(&format!(
                    "{fault} ({}): o treino parou; o que ele gravou até o último checkpoint continua salvo",
                    fault.code()
                ));
            }
        });
        Ok(JobsService {
            store: Arc::new(Mutex::new(store)),
            pool,
            disk,
            retention,
            evaluations: Semaphore::new(workers.max(1)),
            store_turns: Semaphore::new(STORE_TURNS),
            closing: watch::Sender::new(false),
            sink: Mutex::new(Some(sink)),
            writer: Mutex::new(Some(writer)),
            interrupted_at_start: interrupted,
            remote,
            data_dir: data_dir.to_path_buf(),
        })
    }

    /// The machines that train: the engine's live workers, or this server's pool of `threads`.
    pub fn workers(&self, threads: usize) -> Workers {
        match &self.remote {
            Some(remote) => {
                let mut workers: Vec<WorkerInfo> = remote
                    .workers
                    .live()
                    .into_iter()
                    .map(|(s, seen_ms)| WorkerInfo {
                        refused: remote.workers.refused(&s),
                        id: s.id,
                        host: s.host,
                        slots: s.slots,
                        jobs: s.jobs,
                        last_heartbeat_ms: seen_ms,
                        started_ms: Some(s.started_ms),
                    })
                    .collect();
                workers.sort_by(|a, b| a.id.cmp(&b.id));
                let count = remote.delays.count.load(Ordering::Relaxed);
                let sum_ms = remote.delays.sum_ms.load(Ordering::Relaxed);
                Workers {
                    engine: Some(remote.url.clone()),
                    capacity: workers.iter().filter(|w| w.refused.is_none()).map(|w| w.slots).sum(),
                    workers,
                    event_delay: Some(EventDelay {
                        count,
                        mean_ms: if count == 0 { 0.0 } else { sum_ms as f64 / count as f64 },
                        max_ms: remote.delays.max_ms.load(Ordering::Relaxed),
                    }),
                }
            }
            None => Workers {
                engine: None,
                capacity: threads,
                workers: vec![WorkerInfo {
                    id: "local".into(),
                    host: crate::engine::host_name(),
                    slots: threads,
                    jobs: self.pool.running(),
                    last_heartbeat_ms: crate::engine::unix_ms(),
                    started_ms: None,
                    refused: None,
                }],
                event_delay: None,
            },
        }
    }

    /// Another connection to the store (read-only after a read-only start).
    pub fn open_store(&self, data_dir: &Path) -> Result<Store, StoreError> {
        open_store(data_dir, &self.disk)
    }

    /// Stores an evaluation a student asked for, keeping the job's newest ones only ([`Retention`]).
    pub async fn store_evaluation(
        &self,
        new: crate::store::NewEvaluation,
    ) -> Result<crate::store::Evaluation, ApiError> {
        let keep = self.retention.evaluations_per_job;
        self.with_store(move |s| {
            let stored = s.insert_evaluation(&new)?;
            s.prune_evaluations(new.job_id, keep)?;
            Ok(stored)
        })
        .await
    }

    /// `Ok` if a job may start now; else 507 `disk_full` or 503 `read_only`.
    pub fn disk_room(&self) -> Result<(), ApiError> {
        self.disk.room_for_new_job().map_err(ApiError::from)
    }

    /// Validates `request` (env, preset, every hyperparameter, the step limits), stores the job and
    /// queues it. A job the pool refuses (a limit, a full queue) leaves no row behind.
    /// 422 `job_too_large` when the rollout buffer of `config` on `env_id` would take more than
    /// [`MAX_ROLLOUT_BYTES`], naming the product that makes it so.
    async fn check_memory(&self, env_id: &str, options: &MakeOptions, config: &PpoConfig) -> Result<(), ApiError> {
        let (id, opts) = (env_id.to_string(), options.clone());
        let (obs, act) = tokio::task::spawn_blocking(move || {
            crate::rl::env::make(&id, &opts).map(|e| (e.observation_space().flat_dim(), e.action_space().flat_dim()))
        })
        .await
        .map_err(ApiError::internal)??;
        let bytes = RolloutBuffer::bytes(config.n_steps, config.n_envs, obs, act);
        if bytes <= MAX_ROLLOUT_BYTES {
            return Ok(());
        }
        let mib = |b: u64| b >> 20;
        Err(ApiError::unprocessable(
            "job_too_large",
            format!(
                "n_steps × n_envs = {} × {} = {} transições, cada uma com {obs} números de observação, {act} de ação \
                 e 6 do PPO, ocupariam {} MiB de memória; o limite por treino é {} MiB: diminua n_steps ou n_envs",
                config.n_steps,
                config.n_envs,
                config.n_steps * config.n_envs,
                mib(bytes),
                mib(MAX_ROLLOUT_BYTES)
            ),
        )
        .with_field("n_steps"))
    }

    /// Puts a stopped or interrupted job back in the queue, to go on from its latest checkpoint
    /// with its curve up to that checkpoint; 409 `job_not_resumable` for any other status.
    pub async fn resume(&self, id: JobId) -> Result<(), ApiError> {
        self.disk_room()?;
        let (job, class, checkpoint, earlier) = self
            .with_store(move |s| {
                let job = s.get_job(id)?;
                let class = s.student_of_owner(&job.owner)?.map(|st| st.class_id);
                let checkpoint = s.latest_checkpoint(id)?.map(|c| (c.num_timesteps, s.absolute(&c.path)));
                let mut earlier = stored_history(s, id)?;
                earlier.truncate_after(checkpoint.as_ref().map_or(0, |c| c.0));
                Ok((job, class, checkpoint, earlier))
            })
            .await?;
        if !job.status.can_become(JobStatus::Queued) {
            return Err(ApiError::new(
                StatusCode::CONFLICT,
                "job_not_resumable",
                format!(
                    "o treino {id} está '{}': só dá para retomar um treino parado (stopped) ou interrompido (interrupted)",
                    job.status.as_str()
                ),
            ));
        }
        let make_options = crate::web::scripts::make_options(self, &job.owner, &job.env_id).await?;
        let spec = JobSpec {
            owner: job.owner,
            class,
            env_id: job.env_id,
            make_options,
            config: job.hyperparameters,
            total_timesteps: job.total_timesteps,
            eval: job.evaluation,
            start: Start::Resume {
                checkpoint: checkpoint.map(|c| c.1),
            },
        };
        let live = LiveJob::new(id, spec, self.sink());
        live.preload(earlier);
        self.pool.submit(live)?;
        Ok(())
    }

    /// Resumes, in their old order, the jobs a stop of the server interrupted (running ones
    /// first, then those that were queued); what cannot resume stays `interrupted`, and is logged.
    pub async fn resume_interrupted_at_start(&self) {
        for id in self.interrupted_at_start.clone() {
            match self.resume(id).await {
                Ok(()) => tracing::info!(job = id, "resumed after the restart"),
                Err(error) => tracing::warn!(job = id, reason = %error.message, "not resumed after the restart"),
            }
        }
    }

    pub async fn create(&self, request: JobRequest) -> Result<Job, ApiError> {
        self.disk_room()?;
        let make_options = crate::web::scripts::make_options(self, &request.owner, &request.env).await?;
        let preset_name = request.preset.clone().unwrap_or_else(|| "course".into());
        let p: Preset = preset_name
            .parse()
            .map_err(|e: crate::rl::ppo::config::ConfigError| ApiError::from(e).with_field("preset"))?;
        let mut config = preset(p, &request.env);
        for (name, value) in &request.hyperparameters {
            config.set(name, value)?;
        }
        if let Some(seed) = request.seed {
            config.seed = seed;
        }
        if let Some(n) = request.n_envs {
            config.n_envs = n;
        }
        config.validate()?;
        self.check_memory(&request.env, &make_options, &config).await?;
        let total_timesteps = request.total_timesteps.unwrap_or(DEFAULT_TIMESTEPS);
        self.check_total_timesteps(total_timesteps)?;
        let eval = request
            .eval
            .settings(config.seed)
            .map_err(|e| ApiError::unprocessable("invalid_evaluation", e.message).with_field(e.field))?;
        let new = NewJob {
            owner: request.owner.clone(),
            env_id: request.env.clone(),
            preset: Some(preset_name),
            hyperparameters: config.clone(),
            total_timesteps,
            widget: request.widget,
            evaluation: eval.clone(),
        };
        let (row, class) = self
            .with_store(move |s| {
                let class = s.student_of_owner(&new.owner)?.map(|st| st.class_id);
                Ok((s.create_job(&new)?, class))
            })
            .await?;
        let spec = JobSpec {
            owner: request.owner,
            class,
            env_id: request.env,
            make_options,
            config,
            total_timesteps,
            eval,
            start: Default::default(),
        };
        let id = row.id;
        if let Err(e) = self.pool.submit(LiveJob::new(id, spec, self.sink())) {
            // Refused by a limit: the row must not linger as a job that will never run.
            let msg = e.to_string();
            self.with_store(move |s| {
                s.set_status(id, JobStatus::Failed, Some(&msg))?;
                s.delete_job(id).map(drop)
            })
            .await?;
            return Err(e.into());
        }
        Ok(row)
    }

    /// A job's `total_timesteps`, if at least 1 and within the server's limit.
    pub fn check_total_timesteps(&self, total_timesteps: u64) -> Result<(), ApiError> {
        if total_timesteps == 0 {
            return Err(
                ApiError::unprocessable("invalid_total_timesteps", "total_timesteps precisa ser pelo menos 1")
                    .with_field("total_timesteps"),
            );
        }
        let limit = self.pool.limits().max_timesteps;
        if total_timesteps > limit {
            return Err(PoolError::TooManyTimesteps {
                asked: total_timesteps,
                limit,
            }
            .into());
        }
        Ok(())
    }

    /// A sender for a new job's lasting events.
    pub fn sink(&self) -> Option<PersistSink> {
        self.sink.lock().expect("sink lock").clone()
    }

    /// Waits for a free evaluation slot; the evaluation holds it while it runs.
    pub async fn evaluation_slot(&self) -> SemaphorePermit<'_> {
        self.evaluations.acquire().await.expect("the semaphore is never closed")
    }

    /// Tells live streams that the server is going down.
    pub fn begin_closing(&self) {
        self.closing.send_replace(true);
    }

    /// Completes once [`JobsService::begin_closing`] has been called.
    pub fn closed(&self) -> impl std::future::Future<Output = ()> + Send + 'static {
        let mut rx = self.closing.subscribe();
        async move {
            let _ = rx.wait_for(|closing| *closing).await;
        }
    }

    /// Runs `f` with the store on a blocking thread. Requests wait for their turn here, as tasks,
    /// rather than as blocking threads parked on the store's lock: 500 viewers opening at once
    /// would otherwise start hundreds of threads, whose memory the allocator keeps after they end.
    pub async fn with_store<T: Send + 'static>(
        &self,
        f: impl FnOnce(&Store) -> Result<T, StoreError> + Send + 'static,
    ) -> Result<T, ApiError> {
        let store = self.store.clone();
        let _turn = self.store_turns.acquire().await.expect("the semaphore is never closed");
        tokio::task::spawn_blocking(move || f(&store.lock().expect("store lock")))
            .await
            .map_err(ApiError::internal)?
            .map_err(ApiError::from)
    }

    /// The job `id` with its newest policy file: its model, or while it trains its latest
    /// checkpoint, with that file's `num_timesteps`. `model_not_found` (404) when it has neither yet.
    pub async fn newest_policy(&self, id: i64) -> Result<(Job, u64, PathBuf), ApiError> {
        self.policy_file(id, None).await
    }

    /// The job `id` with the policy file it saved at `num_timesteps` (a checkpoint, or its model),
    /// or with `None` its newest one. `model_not_found` (404) when there is no such file.
    pub async fn policy_file(&self, id: i64, num_timesteps: Option<u64>) -> Result<(Job, u64, PathBuf), ApiError> {
        let (job, found) = self
            .with_store(move |s| {
                let job = s.get_job(id)?;
                let found = s
                    .list_files(id, None)?
                    .into_iter()
                    .filter(|f| num_timesteps.is_none_or(|n| f.num_timesteps == n))
                    .max_by_key(|f| (f.num_timesteps, f.id))
                    .map(|f| (f.num_timesteps, s.absolute(&f.path)));
                Ok((job, found))
            })
            .await?;
        match (found, num_timesteps) {
            (Some((n, path)), _) => Ok((job, n, path)),
            (None, None) => Err(ApiError::new(
                StatusCode::NOT_FOUND,
                "model_not_found",
                format!(
                    "o treino {id} ainda não salvou nenhum modelo nem checkpoint (status '{}'); espere o primeiro checkpoint",
                    job.status.as_str()
                ),
            )),
            (None, Some(n)) => Err(ApiError::new(
                StatusCode::NOT_FOUND,
                "model_not_found",
                format!(
                    "o treino {id} não tem checkpoint nem modelo com {n} passos; os que ele tem estão em /api/jobs/{id}/checkpoints"
                ),
            )
            .with_field("num_timesteps")),
        }
    }

    /// Interrupts running jobs (they checkpoint), then lets the writer store everything and end.
    /// Blocking: call it from a blocking thread.
    pub fn shutdown(&self) {
        let interrupted = self.pool.shutdown();
        self.sink.lock().expect("sink lock").take();
        self.pool.forget_jobs();
        if let Some(w) = self.writer.lock().expect("writer lock").take() {
            let _ = w.join();
        }
        // After the writer: their `interrupted` rows are stored. The next start resumes them.
        if !interrupted.is_empty() {
            let list = serde_json::to_vec(&interrupted).expect("ids serialise");
            if let Err(e) = crate::rl::checkpoint::write_atomically(&self.data_dir.join(RESUME_FILE), &list) {
                tracing::error!("cannot keep the interrupted jobs for the next start: {e}");
            }
        }
    }
}
