//! What a job tells its viewers, and what a late viewer is shown first.
//!
//! Every event goes to the job's `tokio::sync::broadcast` channel: live viewers each read at
//! their own pace, and one that falls behind loses the oldest messages instead of slowing the
//! job. Status, progress and episodes are also kept in a bounded [`History`] so that a viewer
//! who joins late first receives the run so far; frames are only live.

use std::sync::{Arc, OnceLock};

use bytes::Bytes;
use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::evaluation::EvalReport;
use crate::rl::logger::ProgressRecord;
use crate::rl::vec_env::EpisodeRecord;

/// The life of a job; one enum for the store, the jobs layer, the API and the pages.
pub use crate::store::JobStatus;

/// One message to viewers, tagged by `"type"` in JSON.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "type", rename_all = "lowercase")]
pub enum JobEvent {
    Status {
        status: JobStatus,
        /// 0-based place in the queue while queued.
        #[serde(skip_serializing_if = "Option::is_none")]
        queue_position: Option<usize>,
        #[serde(skip_serializing_if = "Option::is_none")]
        error: Option<String>,
    },
    /// A rollout + update, with SB3's logger keys.
    Progress { record: ProgressRecord },
    /// A finished training episode.
    Episode {
        num_timesteps: u64,
        #[serde(flatten)]
        episode: EpisodeRecord,
    },
    /// One step of the viewer episode played with the current policy: the env's `render_state`.
    Frame {
        num_timesteps: u64,
        episode: u64,
        /// The viewer episode's reset seed.
        seed: u64,
        step: u32,
        state: Value,
    },
    /// A checkpoint was written (path relative to the data dir).
    Checkpoint { path: String, num_timesteps: u64 },
    /// The model was saved (at the end, or when stopped), path relative to the data dir.
    Model { path: String, num_timesteps: u64 },
    /// A resumed run starts here: what came after `num_timesteps` in the earlier run is dropped.
    Resumed { num_timesteps: u64 },
    /// An evaluation during training beat every one before it: its policy was saved as the job's
    /// best model (path relative to the data dir).
    #[serde(rename = "best_model")]
    BestModel {
        path: String,
        num_timesteps: u64,
        mean_reward: f64,
    },
    /// An evaluation during training reached the job's `stop_at_reward`: training ends here, as
    /// `finished`, before `total_timesteps`.
    Solved {
        num_timesteps: u64,
        mean_reward: f64,
        stop_at_reward: f64,
    },
    /// The policy evaluated with the random baseline on the same seeds; `final` for the one taken
    /// when the job finished.
    Evaluation {
        num_timesteps: u64,
        #[serde(rename = "final")]
        is_final: bool,
        #[serde(flatten)]
        report: EvalReport,
    },
}

/// An event as live viewers receive it, with its JSON made once for all of them (by the first
/// viewer that sends it, not on the training thread).
#[derive(Debug)]
pub struct LiveEvent {
    pub event: Arc<JobEvent>,
    json: OnceLock<Bytes>,
}

impl JobEvent {
    /// The file this event names, if any: a path relative to the data dir.
    pub fn file(&self) -> Option<&str> {
        match self {
            JobEvent::Checkpoint { path, .. } | JobEvent::Model { path, .. } | JobEvent::BestModel { path, .. } => {
                Some(path)
            }
            _ => None,
        }
    }
}

impl LiveEvent {
    pub fn new(event: Arc<JobEvent>) -> LiveEvent {
        LiveEvent {
            event,
            json: OnceLock::new(),
        }
    }

    /// The event as JSON text (UTF-8).
    pub fn json(&self) -> &Bytes {
        self.json.get_or_init(|| {
            serde_json::to_vec(&*self.event)
                .expect("job events are plain data")
                .into()
        })
    }
}

/// How many progress records and episodes a late viewer receives at most; past that, the
/// history keeps every other one (the curve's shape survives, its size stays bounded).
pub const HISTORY_LIMIT: usize = 2000;

/// The run so far, for late viewers. It holds the same [`LiveEvent`]s the live viewers got, so a
/// viewer's replay is a list of pointers and each event's JSON is made once for all viewers: 500
/// viewers joining a long run share one history instead of copying it 500 times.
#[derive(Clone, Debug, Default)]
pub struct History {
    pub status: Option<Arc<LiveEvent>>,
    pub progress: Vec<Arc<LiveEvent>>,
    pub episodes: Vec<Arc<LiveEvent>>,
    pub evaluation: Option<Arc<LiveEvent>>,
    /// The latest saved model, so that a late viewer knows it can download one.
    pub model: Option<Arc<LiveEvent>>,
    /// Why training ended early, if it did.
    pub solved: Option<Arc<LiveEvent>>,
}

fn push_bounded(v: &mut Vec<Arc<LiveEvent>>, e: Arc<LiveEvent>) {
    if v.len() >= HISTORY_LIMIT {
        // Keep every other element, always keeping the first and the newest.
        let mut i = 0;
        v.retain(|_| {
            i += 1;
            i % 2 == 1
        });
    }
    v.push(e);
}

impl History {
    /// Records `e` (frames and checkpoints are not kept).
    pub fn record(&mut self, e: &Arc<LiveEvent>) {
        let keep = Some(e.clone());
        match &*e.event {
            JobEvent::Status { .. } => self.status = keep,
            JobEvent::Progress { .. } => push_bounded(&mut self.progress, e.clone()),
            JobEvent::Episode { .. } => push_bounded(&mut self.episodes, e.clone()),
            JobEvent::Evaluation { .. } => self.evaluation = keep,
            JobEvent::Resumed { num_timesteps } => self.truncate_after(*num_timesteps),
            JobEvent::Model { .. } => self.model = keep,
            JobEvent::Solved { .. } => self.solved = keep,
            JobEvent::Frame { .. } | JobEvent::Checkpoint { .. } | JobEvent::BestModel { .. } => {}
        }
    }

    /// Records an event that no live viewer has seen (one read back from the store).
    pub fn push(&mut self, e: JobEvent) {
        self.record(&Arc::new(LiveEvent::new(Arc::new(e))));
    }

    /// Drops the progress records and episodes past `num_timesteps`.
    pub fn truncate_after(&mut self, num_timesteps: u64) {
        self.progress.retain(|e| match &*e.event {
            JobEvent::Progress { record } => record.total_timesteps() <= num_timesteps,
            _ => true,
        });
        self.episodes.retain(|e| match &*e.event {
            JobEvent::Episode { num_timesteps: n, .. } => *n <= num_timesteps,
            _ => true,
        });
    }

    /// The events a late viewer receives first: status, then progress, then episodes (each oldest
    /// first), then the latest model and evaluation.
    pub fn replay(&self) -> Vec<Arc<LiveEvent>> {
        self.status
            .iter()
            .chain(&self.progress)
            .chain(&self.episodes)
            .chain(&self.model)
            .chain(&self.solved)
            .chain(&self.evaluation)
            .cloned()
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn events_serialise_tagged_by_type() {
        let e = JobEvent::Status {
            status: JobStatus::Queued,
            queue_position: Some(2),
            error: None,
        };
        assert_eq!(
            serde_json::to_value(&e).unwrap(),
            serde_json::json!({"type": "status", "status": "queued", "queue_position": 2})
        );
        let ep = EpisodeRecord {
            env_index: 1,
            ep_return: 10.0,
            length: 10,
            is_success: None,
            truncated: false,
        };
        let v = serde_json::to_value(JobEvent::Episode {
            num_timesteps: 80,
            episode: ep,
        })
        .unwrap();
        assert_eq!(v["type"], "episode");
        assert_eq!(v["return"], 10.0);
        assert_eq!(v["num_timesteps"], 80);
    }

    #[test]
    fn history_stays_bounded_and_keeps_the_ends() {
        let mut h = History::default();
        for i in 0..(3 * HISTORY_LIMIT) {
            let mut r = ProgressRecord::default();
            r.set("time/total_timesteps", i as f64);
            h.push(JobEvent::Progress { record: r });
        }
        assert!(h.progress.len() <= HISTORY_LIMIT);
        let steps: Vec<f64> = h
            .progress
            .iter()
            .map(|e| match &*e.event {
                JobEvent::Progress { record } => record.get("time/total_timesteps").unwrap(),
                _ => unreachable!(),
            })
            .collect();
        assert_eq!(steps[0], 0.0);
        assert_eq!(*steps.last().unwrap(), (3 * HISTORY_LIMIT - 1) as f64);
        assert!(steps.windows(2).all(|w| w[0] < w[1]));
    }
}
