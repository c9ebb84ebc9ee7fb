//! Experiments (the course's Part 6): one training job per value of one hyperparameter. The
//! record lives in the store ([`crate::store::Experiment`]); this service starts its runs.
//!
//! A student may have only so many jobs queued or running (`--max-jobs-per-owner`). An
//! experiment that does not fit starts what fits and leaves the rest `pending`; whenever one of
//! the pool's jobs ends, the pending runs of every owner are tried again, oldest experiment first,
//! so that three experiments started in a row all run to the end, a few jobs at a time, with
//! nobody pressing a button again. Stopping an experiment cancels its pending runs and stops its
//! active jobs.

use std::sync::Arc;

use serde_json::Map;
use tokio::sync::broadcast::error::RecvError;
use tokio::sync::Mutex;

use crate::jobs::PoolError;
use crate::store::{Experiment, NewExperiment};
use crate::web::error::ApiError;
use crate::web::jobs_service::{JobRequest, JobsService};

/// Runs one owner may have waiting over all their experiments.
pub const MAX_PENDING_RUNS: usize = 16;

pub struct Experiments {
    jobs: Arc<JobsService>,
    /// One pass over the pending runs at a time, so that no run starts twice.
    starting: Mutex<()>,
}

impl Experiments {
    /// The service, with a task that starts pending runs as jobs end (and once now, for the runs
    /// left pending by a previous process). Call from within the tokio runtime.
    pub fn start(jobs: Arc<JobsService>) -> Arc<Experiments> {
        let experiments = Arc::new(Experiments {
            jobs,
            starting: Mutex::new(()),
        });
        let service = experiments.clone();
        let mut ended = service.jobs.pool.ended();
        let closed = service.jobs.closed();
        tokio::spawn(async move {
            let wake = async {
                service.start_all_pending().await;
                // Missed some (lagged): a pass over everyone covers them too.
                while let Ok(_) | Err(RecvError::Lagged(_)) = ended.recv().await {
                    service.start_all_pending().await;
                }
            };
            tokio::select! {
                () = wake => {}
                () = closed => {}
            }
        });
        experiments
    }

    /// Stores the experiment and starts as many of its runs as its owner has room for.
    pub async fn create(&self, new: NewExperiment) -> Result<Experiment, ApiError> {
        let owner = new.owner.clone();
        let waiting: usize = self
            .jobs
            .with_store({
                let owner = owner.clone();
                move |s| s.with_pending_runs(&owner)
            })
            .await?
            .iter()
            .map(|x| x.pending().count())
            .sum();
        // The runs this one would leave waiting: those its owner has no room for now (older
        // waiting runs take any room first).
        let room = match waiting {
            0 => self
                .jobs
                .pool
                .limits()
                .max_active_per_owner
                .saturating_sub(self.jobs.pool.active_of(&owner)),
            _ => 0,
        };
        if waiting + new.values.len().saturating_sub(room) > MAX_PENDING_RUNS {
            return Err(ApiError::new(
                axum::http::StatusCode::TOO_MANY_REQUESTS,
                "limit_pending_runs",
                format!(
                    "você já tem {waiting} treinos de experimento esperando a vez (no máximo {MAX_PENDING_RUNS}); \
                     espere terminarem ou pare um experimento antes de começar outro"
                ),
            ));
        }
        let experiment = self.jobs.with_store(move |s| s.create_experiment(&new)).await?;
        self.start_pending(&owner).await;
        let id = experiment.id;
        self.jobs.with_store(move |s| s.get_experiment(id)).await
    }

    /// Cancels the pending runs and stops the active jobs of experiment `id`.
    pub async fn stop(&self, id: i64) -> Result<Experiment, ApiError> {
        let _one = self.starting.lock().await;
        let jobs = self.jobs.with_store(move |s| s.cancel_pending_runs(id)).await?;
        for job in jobs {
            match self.jobs.pool.stop(job) {
                Ok(()) | Err(PoolError::NotActive(_)) => {}
                Err(e) => return Err(e.into()),
            }
        }
        self.jobs.with_store(move |s| s.get_experiment(id)).await
    }

    async fn start_all_pending(&self) {
        match self.jobs.with_store(|s| s.owners_with_pending_runs()).await {
            Ok(owners) => {
                for owner in owners {
                    self.start_pending(&owner).await;
                }
            }
            Err(e) => tracing::error!(error = %e, "cannot read the experiments' pending runs"),
        }
    }

    /// Starts `owner`'s pending runs, oldest first, until the pool refuses one.
    async fn start_pending(&self, owner: &str) {
        let _one = self.starting.lock().await;
        let who = owner.to_string();
        let experiments = match self.jobs.with_store(move |s| s.with_pending_runs(&who)).await {
            Ok(x) => x,
            Err(e) => {
                tracing::error!(owner, error = %e, "cannot read the pending runs");
                return;
            }
        };
        let room = self.jobs.pool.limits().max_active_per_owner;
        let pending: Vec<(&Experiment, u32)> = experiments
            .iter()
            .flat_map(|x| x.pending().map(move |r| (x, r.position)))
            .collect();
        for (experiment, position) in pending {
            // Asked first, so that a run with no room makes no job (and spends no job id).
            if self.jobs.pool.active_of(owner) >= room {
                break;
            }
            let run = &experiment.runs[position as usize];
            let mut hyperparameters = Map::new();
            hyperparameters.insert(experiment.parameter.clone(), run.value.clone());
            let request = JobRequest {
                owner: experiment.owner.clone(),
                env: experiment.env_id.clone(),
                preset: Some(experiment.preset.clone()),
                hyperparameters,
                total_timesteps: Some(experiment.total_timesteps),
                seed: None,
                n_envs: None,
                widget: experiment.widget.clone(),
                eval: Default::default(),
            };
            let id = experiment.id;
            match self.jobs.create(request).await {
                Ok(job) => {
                    let job_id = job.id;
                    let started = self.jobs.with_store(move |s| s.start_run(id, position, job_id)).await;
                    if !matches!(started, Ok(true)) {
                        // Stopped while the job was made: it must not train for nobody.
                        let _ = self.jobs.pool.stop(job_id);
                    }
                }
                // No room yet: the next job to end tries again.
                Err(e) if e.code == "limit_owner_jobs" => break,
                Err(e) => {
                    // A full queue or a shutdown passes: the run waits and says why. Anything else
                    // would refuse it every time: it is cancelled with the reason.
                    let passing = e.status.is_server_error();
                    let message = e.message.clone();
                    let noted = self
                        .jobs
                        .with_store(move |s| s.set_run_error(id, position, &message, !passing))
                        .await;
                    if let Err(e) = noted {
                        tracing::error!(experiment = id, error = %e, "cannot note why a run did not start");
                    }
                    if passing {
                        break;
                    }
                }
            }
        }
    }
}
