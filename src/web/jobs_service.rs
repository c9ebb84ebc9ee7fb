//! The server's side of training: the store, the worker pool and the store writer, opened at
//! start-up (with crash recovery) and closed at shutdown (running jobs checkpoint and end
//! `interrupted`). Handlers reach SQLite only through [`JobsService::with_store`], on a blocking
//! thread, never on tokio's workers.

use std::path::{Path, PathBuf};
use std::sync::{mpsc, Arc, Mutex};
use std::thread::JoinHandle;

use axum::http::StatusCode;
use tokio::sync::{watch, Semaphore, SemaphorePermit};

use crate::jobs::{spawn_store_writer, Limits, LocalRunner, PersistSink, Pool};
use crate::store::{Job, Store, StoreError};
use crate::web::error::ApiError;

pub struct JobsService {
    store: Arc<Mutex<Store>>,
    pub pool: Pool,
    /// Evaluations running at once (each takes a core while it runs).
    evaluations: Semaphore,
    /// Set when the server begins to shut down: live streams end so that shutdown never waits on a viewer.
    closing: watch::Sender<bool>,
    sink: Mutex<Option<PersistSink>>,
    writer: Mutex<Option<JoinHandle<()>>>,
}

impl JobsService {
    /// Opens the store in `data_dir`, recovers from a previous crash (jobs left `running` or `queued`
    /// become `interrupted`, to be resumed; files and rows are reconciled), and starts `workers`
    /// worker threads.
    pub fn start(data_dir: &Path, workers: usize, limits: Limits) -> Result<JobsService, StoreError> {
        let store = Store::open(data_dir)?;
        let orphans = store.reconcile()?;
        if !orphans.rows_without_file.is_empty() || !orphans.files_without_row.is_empty() {
            tracing::warn!(
                rows = orphans.rows_without_file.len(),
                files = orphans.files_without_row.len(),
                "reconciled files and rows left by a crash"
            );
        }
        let mut interrupted = store.mark_running_as_interrupted()?;
        // Jobs still waiting when the server stopped lost their place with the old process's queue.
        for job in store.jobs_with_status(crate::store::JobStatus::Queued)? {
            store.set_status(job.id, crate::store::JobStatus::Interrupted, None)?;
            interrupted.push(job.id);
        }
        if !interrupted.is_empty() {
            tracing::warn!(
                ?interrupted,
                "jobs that were running when the server stopped are now interrupted"
            );
        }
        let (sink, rx) = mpsc::channel();
        let writer = spawn_store_writer(Store::open(data_dir)?, rx);
        let runner = LocalRunner {
            data_dir: data_dir.to_path_buf(),
            checkpoints_per_run: 10,
        };
        Ok(JobsService {
            store: Arc::new(Mutex::new(store)),
            pool: Pool::new(workers, limits, Arc::new(runner)),
            evaluations: Semaphore::new(workers.max(1)),
            closing: watch::Sender::new(false),
            sink: Mutex::new(Some(sink)),
            writer: Mutex::new(Some(writer)),
        })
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

    /// Runs `f` with the store on a blocking thread.
    pub async fn with_store<T: Send + 'static>(
        &self,
        f: impl FnOnce(&Store) -> Result<T, StoreError> + Send + 'static,
    ) -> Result<T, ApiError> {
        let store = self.store.clone();
        tokio::task::spawn_blocking(move || f(&store.lock().expect("store lock")))
            .await
            .map_err(ApiError::internal)?
            .map_err(ApiError::from)
    }

    /// The job `id` with its newest policy file: its model, or while it trains its latest
    /// checkpoint, with that file's `num_timesteps`. `model_not_found` (404) when it has neither yet.
    pub async fn newest_policy(&self, id: i64) -> Result<(Job, u64, PathBuf), ApiError> {
        let (job, newest) = self
            .with_store(move |s| {
                let job = s.get_job(id)?;
                let newest = s
                    .list_files(id, None)?
                    .into_iter()
                    .max_by_key(|f| (f.num_timesteps, f.id))
                    .map(|f| (f.num_timesteps, s.absolute(&f.path)));
                Ok((job, newest))
            })
            .await?;
        match newest {
            Some((num_timesteps, path)) => Ok((job, num_timesteps, path)),
            None => Err(ApiError::new(
                StatusCode::NOT_FOUND,
                "model_not_found",
                format!(
                    "o treino {id} ainda não salvou nenhum modelo nem checkpoint (status '{}'); espere o primeiro checkpoint",
                    job.status.as_str()
                ),
            )),
        }
    }

    /// Interrupts running jobs (they checkpoint), then lets the writer store everything and end.
    /// Blocking: call it from a blocking thread.
    pub fn shutdown(&self) {
        self.pool.shutdown();
        self.sink.lock().expect("sink lock").take();
        self.pool.forget_jobs();
        if let Some(w) = self.writer.lock().expect("writer lock").take() {
            let _ = w.join();
        }
    }
}
