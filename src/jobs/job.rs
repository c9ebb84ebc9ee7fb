//! One training job as the server holds it while it is queued or running: what to train, its
//! status, its cancel token, and the fan-out of its events.

use std::path::{Component, Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{mpsc, Arc, Mutex};

use serde::{Deserialize, Serialize};
use tokio::sync::broadcast;

use super::events::{History, JobEvent, JobStatus, LiveEvent};
use crate::rl::callbacks::EvalSettings;
use crate::rl::env::MakeOptions;
use crate::rl::logger::CancelToken;
use crate::rl::ppo::PpoConfig;

pub use crate::store::JobId;

/// Messages a live viewer may fall behind by before it starts losing the oldest ones.
const CHANNEL_CAPACITY: usize = 1024;

/// What to train.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct JobSpec {
    pub owner: String,
    /// The owner's class: the queue is fair between classes before it is between owners, and each
    /// class has its own share of the queue ([`super::pool::Limits::max_queued_per_class`]).
    #[serde(default)]
    pub class: Option<i64>,
    pub env_id: String,
    /// What builds `env_id` (a student's script rides here, so the job and its checkpoints replay
    /// exactly the version it was started with).
    pub make_options: MakeOptions,
    /// The fully resolved hyperparameters (preset + overrides), `n_envs` and `seed` included.
    pub config: PpoConfig,
    pub total_timesteps: u64,
    /// Evaluations during training, and when to stop (SB3's `EvalCallback`); `None` for none.
    pub eval: Option<EvalSettings>,
    pub start: Start,
}

/// How a job starts.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub enum Start {
    /// A new run.
    #[default]
    New,
    /// Again, after a stop or a crash: from its latest checkpoint, or from scratch when the run
    /// ended before its first one. The runner then emits [`JobEvent::Resumed`] first, so that the
    /// store and the viewers drop what came after that point and the curve goes on without a fork.
    Resume { checkpoint: Option<PathBuf> },
}

/// Where persistent events go: every status, progress, episode and checkpoint event, in order,
/// losslessly (unlike live viewers, who may miss some). The store's writer drains it.
pub type PersistSink = mpsc::Sender<(JobId, Arc<JobEvent>)>;

pub struct Job {
    pub id: JobId,
    pub spec: JobSpec,
    pub cancel: CancelToken,
    /// Set before `cancel` when the server shuts down: the job ends `interrupted`, not `stopped`.
    interrupted: AtomicBool,
    /// Set before `cancel` when the job must end `failed` with this error (a full disk).
    failure: Mutex<Option<String>>,
    status: Mutex<JobStatus>,
    history: Mutex<History>,
    events: broadcast::Sender<Arc<LiveEvent>>,
    persist: Option<PersistSink>,
}

impl std::fmt::Debug for Job {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Job")
            .field("id", &self.id)
            .field("status", &self.status())
            .field("spec", &self.spec)
            .finish()
    }
}

impl Job {
    pub fn new(id: JobId, spec: JobSpec, persist: Option<PersistSink>) -> Job {
        Job {
            id,
            spec,
            cancel: CancelToken::new(),
            interrupted: AtomicBool::new(false),
            failure: Mutex::new(None),
            status: Mutex::new(JobStatus::Queued),
            history: Mutex::new(History::default()),
            events: broadcast::channel(CHANNEL_CAPACITY).0,
            persist,
        }
    }

    pub fn status(&self) -> JobStatus {
        *self.status.lock().expect("status lock")
    }

    /// Sets the status and tells everyone.
    pub fn set_status(&self, status: JobStatus, queue_position: Option<usize>, error: Option<String>) {
        *self.status.lock().expect("status lock") = status;
        self.emit(JobEvent::Status {
            status,
            queue_position,
            error,
        });
    }

    /// Sends `event` to live viewers and, except frames, to the history and the persistence sink.
    /// Never blocks on a viewer.
    pub fn emit(&self, event: JobEvent) {
        let lasting = !matches!(event, JobEvent::Frame { .. });
        // Unwatched frames go nowhere: spare the training thread the allocation.
        if !lasting && !self.has_viewers() {
            return;
        }
        let event = Arc::new(LiveEvent::new(Arc::new(event)));
        // The history lock is held while sending so that a viewer joining now sees each event
        // exactly once: either in its replay or on its receiver.
        let mut history = self.history.lock().expect("history lock");
        if lasting {
            history.record(&event);
            if let Some(sink) = &self.persist {
                // The writer has gone only when the server is shutting down.
                let _ = sink.send((self.id, event.event.clone()));
            }
        }
        if self.has_viewers() {
            let _ = self.events.send(event);
        }
    }

    /// Gives a resumed job the curve of its earlier runs, for late viewers; not persisted again.
    pub fn preload(&self, earlier: History) {
        *self.history.lock().expect("history lock") = earlier;
    }

    /// The run so far and a receiver for what comes next, with no gap and no repeat between them.
    pub fn subscribe(&self) -> (Vec<Arc<LiveEvent>>, broadcast::Receiver<Arc<LiveEvent>>) {
        let history = self.history.lock().expect("history lock");
        (history.replay(), self.events.subscribe())
    }

    /// Whether anyone is watching live (frames are only produced then).
    pub fn has_viewers(&self) -> bool {
        self.events.receiver_count() > 0
    }

    /// Asks the job to end because the server is going down.
    pub fn interrupt(&self) {
        self.interrupted.store(true, Ordering::SeqCst);
        self.cancel.cancel();
    }

    pub fn was_interrupted(&self) -> bool {
        self.interrupted.load(Ordering::SeqCst)
    }

    /// Asks the job to end `failed` with `error` (the first reason given wins).
    pub fn fail(&self, error: &str) {
        self.failure
            .lock()
            .expect("failure lock")
            .get_or_insert_with(|| error.to_string());
        self.cancel.cancel();
    }

    /// Seconds until the job reaches its `total_timesteps` at the speed of its latest progress
    /// record (`time/fps`); `None` before its first one.
    pub fn seconds_left(&self) -> Option<f64> {
        let history = self.history.lock().expect("history lock");
        let JobEvent::Progress { record } = &*history.progress.last()?.event else {
            return None;
        };
        let fps = record.get("time/fps").filter(|f| *f > 0.0)?;
        let left = self.spec.total_timesteps.saturating_sub(record.total_timesteps());
        Some(left as f64 / fps)
    }

    /// Why [`Job::fail`] was called, if it was.
    pub fn failure(&self) -> Option<String> {
        self.failure.lock().expect("failure lock").clone()
    }
}

/// Whether `path` (relative to the data dir) is one of job `id`'s files.
pub fn is_job_file(id: JobId, path: &str) -> bool {
    let p = Path::new(path);
    let normal = p.components().all(|c| matches!(c, Component::Normal(_)));
    let model = format!("job-{id}.safetensors");
    let best = format!("job-{id}-best.safetensors");
    let checkpoints = Path::new("checkpoints").join(format!("job-{id}"));
    normal
        && (p == Path::new("models").join(&model)
            || p == Path::new("models").join(&best)
            || (p.starts_with(&checkpoints) && p.components().count() == 3))
}

#[cfg(test)]
mod tests {
    use super::is_job_file;

    #[test]
    fn a_child_owns_only_its_jobs_files() {
        assert!(is_job_file(7, "models/job-7.safetensors"));
        assert!(is_job_file(7, "models/job-7-best.safetensors"));
        assert!(is_job_file(7, "checkpoints/job-7/ppo_model_2048_steps.safetensors"));
        for other in [
            "models/job-8.safetensors",
            "checkpoints/job-8/ppo_model_2048_steps.safetensors",
            "checkpoints/job-7/../job-8/x.safetensors",
            "/etc/passwd",
            "../reforco.db",
            "checkpoints/job-7",
            "checkpoints/job-7/a/b.safetensors",
            "reforco.db",
        ] {
            assert!(!is_job_file(7, other), "{other}");
        }
    }
}
