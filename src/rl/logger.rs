//! Training events for the layers above: progress records under SB3's logger keys, finished
//! episodes, checkpoints; the [`Observer`] that receives them; cooperative cancellation; and
//! SB3's console log table.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use serde::{Deserialize, Serialize};

use super::callbacks::EvalPoint;
use super::ppo::policy::ActorCritic;
use super::vec_env::EpisodeRecord;

/// One record per rollout + update, keyed as SB3's logger: `time/total_timesteps`, `time/fps`,
/// `rollout/ep_rew_mean`, `rollout/ep_len_mean`, `train/approx_kl`, …
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ProgressRecord(pub BTreeMap<String, f64>);

impl ProgressRecord {
    pub fn set(&mut self, key: &str, value: f64) {
        self.0.insert(key.to_string(), value);
    }
    pub fn get(&self, key: &str) -> Option<f64> {
        self.0.get(key).copied()
    }
    /// `time/total_timesteps` as an integer.
    pub fn total_timesteps(&self) -> u64 {
        self.get("time/total_timesteps").unwrap_or(0.0) as u64
    }

    /// SB3's `HumanOutputFormat` table, grouped by the part before `/`.
    pub fn to_table(&self) -> String {
        let mut rows: Vec<(String, String)> = Vec::new();
        let mut section = "";
        for (key, value) in &self.0 {
            let (sec, name) = key.split_once('/').unwrap_or(("", key));
            if sec != section {
                rows.push((format!("{sec}/"), String::new()));
                section = sec;
            }
            rows.push((format!("   {name}"), format_value(*value)));
        }
        let kw = rows.iter().map(|r| r.0.chars().count()).max().unwrap_or(0);
        let vw = rows.iter().map(|r| r.1.chars().count()).max().unwrap_or(0);
        let dashes = "-".repeat(kw + vw + 7);
        let mut out = format!("{dashes}\n");
        for (k, v) in rows {
            out += &format!("| {k:<kw$} | {v:<vw$} |\n");
        }
        out + &dashes
    }
}

/// As SB3 prints: integers plainly, other numbers with 3 significant digits.
fn format_value(v: f64) -> String {
    if v.fract() == 0.0 && v.abs() < 1e15 {
        format!("{}", v as i64)
    } else if v != 0.0 && (v.abs() < 1e-3 || v.abs() >= 1e5) {
        format!("{v:.2e}")
    } else {
        let digits = (3 - 1 - v.abs().log10().floor() as i32).max(0) as usize;
        format!("{v:.digits$}")
    }
}

/// Receives training events. Every method has a default that ignores the event.
pub trait Observer {
    /// A finished episode of any of the envs, with the step count at which it ended.
    fn on_episode(&mut self, _episode: &EpisodeRecord, _num_timesteps: u64) {}
    /// The record of one rollout + update.
    fn on_progress(&mut self, _record: &ProgressRecord) {}
    /// A checkpoint was written.
    fn on_checkpoint(&mut self, _path: &Path, _num_timesteps: u64) {}
    /// After every rollout step, with the policy as it is now (for live views of the robot). Called
    /// on the training hot path: an implementation must return quickly when it has nothing to do.
    fn on_step(&mut self, _policy: &ActorCritic, _num_timesteps: u64) {}
    /// An `EvalCallback`'s evaluation beat every one before it: `policy` is the new best model
    /// (SB3 saves it as `best_model.zip`).
    fn on_new_best(&mut self, _policy: &ActorCritic, _evaluation: &EvalPoint) {}
}

/// An observer that ignores everything.
pub struct NoObserver;
impl Observer for NoObserver {}

/// Forwards every event to each of several observers in turn.
pub struct Fanout<'a>(pub Vec<&'a mut dyn Observer>);

impl Observer for Fanout<'_> {
    fn on_episode(&mut self, episode: &EpisodeRecord, num_timesteps: u64) {
        self.0.iter_mut().for_each(|o| o.on_episode(episode, num_timesteps));
    }
    fn on_progress(&mut self, record: &ProgressRecord) {
        self.0.iter_mut().for_each(|o| o.on_progress(record));
    }
    fn on_checkpoint(&mut self, path: &Path, num_timesteps: u64) {
        self.0.iter_mut().for_each(|o| o.on_checkpoint(path, num_timesteps));
    }
    fn on_step(&mut self, policy: &ActorCritic, num_timesteps: u64) {
        self.0.iter_mut().for_each(|o| o.on_step(policy, num_timesteps));
    }
    fn on_new_best(&mut self, policy: &ActorCritic, evaluation: &EvalPoint) {
        self.0.iter_mut().for_each(|o| o.on_new_best(policy, evaluation));
    }
}

/// A flag another thread sets to ask training to stop; checked at every rollout step and
/// between minibatches, so a stop takes effect within one env step or one gradient step.
#[derive(Clone, Debug, Default)]
pub struct CancelToken(Arc<AtomicBool>);

impl CancelToken {
    pub fn new() -> Self {
        Self::default()
    }
    pub fn cancel(&self) {
        self.0.store(true, Ordering::Relaxed);
    }
    pub fn is_cancelled(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

/// Writes every progress record to a TensorBoard run, one scalar per logger key at step
/// `time/total_timesteps`, as SB3 does with `tensorboard_log`.
pub struct TensorBoardObserver {
    writer: super::tensorboard::TensorBoardWriter,
}

impl TensorBoardObserver {
    /// Opens the next run folder `PPO_<n>` under `log_dir`.
    pub fn create(log_dir: &Path) -> std::io::Result<Self> {
        Ok(Self {
            writer: super::tensorboard::TensorBoardWriter::create_run(log_dir, "PPO")?,
        })
    }

    pub fn run_dir(&self) -> &Path {
        self.writer.run_dir()
    }
}

impl Observer for TensorBoardObserver {
    fn on_progress(&mut self, record: &ProgressRecord) {
        let step = record.total_timesteps() as i64;
        // TensorBoard is a view of the run: a write error must not stop training.
        for (key, value) in &record.0 {
            let _ = self.writer.add_scalar(key, *value as f32, step);
        }
        let _ = self.writer.flush();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn table_groups_keys_like_sb3() {
        let mut r = ProgressRecord::default();
        r.set("rollout/ep_rew_mean", 22.5);
        r.set("time/fps", 1234.0);
        r.set("train/approx_kl", 0.0123456);
        let t = r.to_table();
        assert!(t.contains("| rollout/"), "{t}");
        assert!(t.contains("|    ep_rew_mean | 22.5"), "{t}");
        assert!(t.contains("fps         | 1234"), "{t}");
        assert!(t.contains("0.0123"), "{t}");
    }
}
