//! What the web node and the workers write into the engine, as JSON.

use serde::{Deserialize, Serialize};

use crate::jobs::{JobEvent, JobId, JobSpec};

/// One run of a job, queued in `REFORCO_WORK`. A resumed job's `spec.start` names its checkpoint
/// by its data-dir path, which is also its name in the files bucket.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Dispatch {
    pub job_id: JobId,
    pub generation: u64,
    pub spec: JobSpec,
}

/// What the web node wants of a job's run: the one current `generation`, and what it should do.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Control {
    pub generation: u64,
    pub command: Command,
    /// Someone watches the job live: the worker sends viewer frames.
    pub viewers: bool,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Command {
    Run,
    /// The owner stopped the job: it ends `stopped`, keeping its model.
    Stop,
    /// The web node is shutting down: the job checkpoints and ends `interrupted`.
    Interrupt,
}

/// Who holds a run, and where it can go on from; rewritten by its holder every heartbeat.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunRecord {
    pub generation: u64,
    pub worker: String,
    pub host: String,
    /// The newest checkpoint this run uploaded (its files-bucket name), if any.
    pub checkpoint: Option<String>,
    pub num_timesteps: u64,
}

/// One message of a run in `REFORCO_EVENTS`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Envelope {
    pub generation: u64,
    pub worker: String,
    /// The run record's revision when this worker claimed the run (0 before any claim): after a
    /// takeover, the web node takes only the newest claim's messages.
    pub claim: u64,
    /// Counts the claim's messages (it names each for JetStream's de-duplication of a retried publish).
    pub seq: u64,
    /// When the worker sent it (Unix ms, the worker's clock): the web node measures the delay.
    pub sent_ms: u64,
    pub body: Body,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Body {
    /// A worker took the run (a resumed run's first event then says from which step).
    Claimed { host: String },
    /// The run's events, in order, as many as were ready at once. Their files are uploaded first.
    Events { events: Vec<JobEvent> },
    /// The run is over; nothing of this generation follows.
    Ended { outcome: Ended },
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "outcome", rename_all = "snake_case")]
pub enum Ended {
    Finished,
    Cancelled,
    Failed { error: String },
}

/// A worker as it reports itself every heartbeat.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct WorkerStatus {
    pub id: String,
    pub host: String,
    /// Jobs it trains at once.
    pub slots: usize,
    /// The jobs it trains now.
    pub jobs: Vec<JobId>,
    /// When it started (Unix ms, its own clock).
    pub started_ms: u64,
}

/// A file's name in the files bucket: its data-dir path under the name of whoever wrote it (a
/// claim, `c<revision>`, or the web node's dispatch, `g<generation>`), so that a holder that has
/// lost its run can never overwrite what the new holder wrote.
pub(super) fn object_name(writer: &str, path: &str) -> String {
    format!("{writer}/{path}")
}

/// The data-dir path an object name holds.
pub(super) fn path_of(object: &str) -> &str {
    object.split_once('/').map_or(object, |(_, path)| path)
}

pub(super) fn to_bytes<T: Serialize>(value: &T) -> bytes::Bytes {
    serde_json::to_vec(value).expect("plain data").into()
}

/// Now, in Unix milliseconds.
pub fn unix_ms() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_millis() as u64)
}
