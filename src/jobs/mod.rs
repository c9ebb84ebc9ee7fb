//! Training jobs for the server: one job = one PPO run on a dedicated worker thread. The pool,
//! its queue (fair between owners) and limits, cancellation, and the fan-out of each job's events (a lossy
//! broadcast for live viewers, a bounded history for late joiners, a lossless sink for the store).

mod child;
pub mod evaluation;
pub mod events;
pub mod job;
pub mod persist;
pub mod pool;
pub mod queue;
pub mod retention;
pub mod runner;

/// Total steps of a job when its request does not say.
pub const DEFAULT_TIMESTEPS: u64 = 100_000;

pub use child::{run_in_child, serve_training};
pub use evaluation::{evaluate_with_baseline, EvalReport, EvalRequest};
pub use events::{JobEvent, JobStatus, LiveEvent};
pub use job::{is_job_file, Job, JobId, JobSpec, PersistSink, Start};
pub use persist::{spawn_store_writer, stored_history};
pub use pool::{Limits, Pool, PoolError};
pub use retention::Retention;
pub use runner::{LocalRunner, RunOutcome, Runner};
