//! The store writer: one thread that drains the jobs' [`PersistSink`](super::PersistSink) into
//! SQLite, so that nothing on the training path or on tokio's threads waits for the disk.
//!
//! Events are written in the order they were emitted, in batches: whatever arrived within
//! [`BATCH_WINDOW`] of the first event goes in together, progress and episodes of a job in one
//! transaction each. A status change first flushes what came before it, so the database never
//! shows a job `finished` without its last records.

use std::collections::BTreeMap;
use std::sync::mpsc::Receiver;
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use super::evaluation::{EvalReport, EvalRequest};
use super::events::{History, JobEvent};
use super::job::JobId;
use super::retention::Retention;
use crate::store::{Disk, EpisodeRow, FileKind, NewEvaluation, NewProgress, Store, STOP_REWARD_THRESHOLD};

/// How long the writer gathers events before writing them.
pub const BATCH_WINDOW: Duration = Duration::from_millis(250);

#[derive(Default)]
struct Pending {
    progress: BTreeMap<JobId, Vec<NewProgress>>,
    episodes: BTreeMap<JobId, Vec<EpisodeRow>>,
}

impl Pending {
    fn flush_job(&mut self, store: &Store, disk: &Disk, id: JobId) {
        if let Some(rows) = self.progress.remove(&id) {
            if let Some(last) = rows.last() {
                log_err(disk, store.append_progress_batch(id, &rows), id, "progresso");
                log_err(disk, store.set_num_timesteps(id, last.num_timesteps), id, "passos");
            }
        }
        if let Some(rows) = self.episodes.remove(&id) {
            log_err(disk, store.append_episodes(id, &rows), id, "episódios");
        }
    }

    fn flush_all(&mut self, store: &Store, disk: &Disk) {
        let ids: Vec<JobId> = self.progress.keys().chain(self.episodes.keys()).copied().collect();
        for id in ids {
            self.flush_job(store, disk, id);
        }
    }
}

/// Logs a failed write; a disk fault also goes to `disk`, which fails the running jobs and frees
/// the reserve, so that their final status can still be written.
fn log_err<T>(disk: &Disk, r: crate::store::Result<T>, job: JobId, what: &str) {
    if let Err(e) = r {
        tracing::error!(job, "não consegui gravar {what}: {e}");
        if let Some(fault) = e.disk_fault() {
            disk.report(fault, &format!("gravando {what} do treino {job}"));
        }
    }
}

/// Writes that must get through even on a full disk (a job's status, a checkpoint's row): after a
/// disk fault the reserve is freed, and the write is tried once more.
fn retried<T>(
    disk: &Disk,
    job: JobId,
    what: &str,
    write: impl Fn() -> crate::store::Result<T>,
) -> crate::store::Result<T> {
    match write() {
        Err(e) if e.disk_fault().is_some() => {
            disk.report(
                e.disk_fault().expect("checked"),
                &format!("gravando {what} do treino {job}"),
            );
            write()
        }
        done => done,
    }
}

fn apply(store: &Store, disk: &Disk, retention: &Retention, pending: &mut Pending, id: JobId, event: &JobEvent) {
    match event {
        JobEvent::Status { status, error, .. } => {
            pending.flush_job(store, disk, id);
            let written = retried(disk, id, "o status", || store.set_status(id, *status, error.as_deref()));
            log_err(disk, written, id, "o status");
        }
        JobEvent::Progress { record } => pending
            .progress
            .entry(id)
            .or_default()
            .push(NewProgress::from_record(record.clone())),
        JobEvent::Episode { num_timesteps, episode } => pending
            .episodes
            .entry(id)
            .or_default()
            .push(EpisodeRow::from_record(episode, *num_timesteps)),
        JobEvent::Checkpoint { path, num_timesteps }
        | JobEvent::Model { path, num_timesteps }
        | JobEvent::BestModel {
            path, num_timesteps, ..
        } => {
            let kind = match event {
                JobEvent::Model { .. } => FileKind::Model,
                JobEvent::BestModel { .. } => FileKind::BestModel,
                _ => FileKind::Checkpoint,
            };
            pending.flush_job(store, disk, id);
            let written = retried(disk, id, "o arquivo", || {
                store.register_file(id, kind, path, *num_timesteps)
            });
            log_err(disk, written, id, "o arquivo");
            if kind == FileKind::Checkpoint {
                log_err(
                    disk,
                    prune_checkpoints(store, retention, id),
                    id,
                    "a limpeza dos checkpoints",
                );
            }
            if kind == FileKind::Model {
                // One count of steps everywhere: the job has trained what its saved model has (on a
                // stop, the rollout under way too, which no progress record counts).
                log_err(disk, store.set_num_timesteps(id, *num_timesteps), id, "passos");
            }
        }
        JobEvent::Evaluation {
            num_timesteps,
            is_final,
            report,
        } => {
            let new = NewEvaluation {
                job_id: id,
                num_timesteps: *num_timesteps,
                n_eval_episodes: report.request.n_eval_episodes,
                deterministic: report.request.deterministic,
                seed: report.request.seed,
                result: report.result.clone(),
                baseline: Some(report.baseline.clone()),
                widget: None,
            };
            match store.insert_evaluation(&new) {
                Ok(e) if *is_final => {
                    log_err(disk, store.set_final_evaluation(id, e.id), id, "a avaliação final");
                    let pruned = store.prune_evaluations(id, retention.evaluations_per_job);
                    log_err(disk, pruned, id, "a limpeza das avaliações");
                }
                Ok(_) => {}
                Err(e) => log_err::<()>(disk, Err(e), id, "a avaliação"),
            }
        }
        JobEvent::Resumed { num_timesteps } => {
            pending.flush_job(store, disk, id);
            log_err(disk, store.truncate_after(id, *num_timesteps), id, "o recomeço");
        }
        JobEvent::Solved { .. } => {
            pending.flush_job(store, disk, id);
            log_err(
                disk,
                store.set_stop_reason(id, STOP_REWARD_THRESHOLD),
                id,
                "o motivo da parada",
            );
        }
        JobEvent::Frame { .. } => {}
    }
}

/// Deletes the job's checkpoints that `retention` does not keep: each file first, then its row, so
/// that a crash in between leaves a row without a file (which start-up removes), never an orphan.
fn prune_checkpoints(store: &Store, retention: &Retention, id: JobId) -> crate::store::Result<()> {
    let total = store.get_job(id)?.total_timesteps;
    let checkpoints = store.list_files(id, Some(FileKind::Checkpoint))?;
    let steps: Vec<u64> = checkpoints.iter().map(|c| c.num_timesteps).collect();
    for i in retention.checkpoints_to_delete(&steps, total) {
        let path = store.absolute(&checkpoints[i].path);
        store.remove_files(std::slice::from_ref(&path))?;
        store.unregister_file(&path)?;
    }
    Ok(())
}

/// Starts the writer on its own thread. It ends when every sender of `rx` is gone, after writing
/// everything they sent.
pub fn spawn_store_writer(
    store: Store,
    disk: Arc<Disk>,
    rx: Receiver<(JobId, Arc<JobEvent>)>,
    retention: Retention,
) -> JoinHandle<()> {
    std::thread::Builder::new()
        .name("reforco-store-writer".into())
        .spawn(move || {
            let mut pending = Pending::default();
            while let Ok((id, event)) = rx.recv() {
                apply(&store, &disk, &retention, &mut pending, id, &event);
                let deadline = Instant::now() + BATCH_WINDOW;
                while let Ok((id, event)) = rx.recv_timeout(deadline.saturating_duration_since(Instant::now())) {
                    apply(&store, &disk, &retention, &mut pending, id, &event);
                }
                pending.flush_all(&store, &disk);
            }
        })
        .expect("spawn store writer")
}

/// A stored job's curve as a late viewer receives it ([`History`], bounded), with its status:
/// for a job no worker holds (ended, or from before a restart).
pub fn stored_history(store: &Store, id: JobId) -> crate::store::Result<History> {
    let job = store.get_job(id)?;
    let mut history = History::default();
    history.push(JobEvent::Status {
        status: job.status,
        queue_position: None,
        error: job.error.clone(),
    });
    let mut since = 0;
    loop {
        let page = store.progress_since(id, since, PAGE)?;
        for row in &page {
            history.push(JobEvent::Progress {
                record: row.record.clone(),
            });
        }
        match page.last() {
            Some(last) if page.len() == PAGE => since = last.iteration,
            _ => break,
        }
    }
    let mut since = 0;
    loop {
        let page = store.episodes_since(id, since, PAGE)?;
        for e in &page {
            history.push(JobEvent::Episode {
                num_timesteps: e.row.num_timesteps,
                episode: e.row.to_record(),
            });
        }
        match page.last() {
            Some(last) if page.len() == PAGE => since = last.id,
            _ => break,
        }
    }
    if let Some(model) = store.latest_model(id)? {
        history.push(JobEvent::Model {
            path: model.path,
            num_timesteps: model.num_timesteps,
        });
    }
    if let Some(eval_id) = job.final_evaluation_id {
        let e = store.get_evaluation(eval_id)?;
        history.push(JobEvent::Evaluation {
            num_timesteps: e.num_timesteps,
            is_final: true,
            report: EvalReport {
                request: EvalRequest {
                    n_eval_episodes: e.n_eval_episodes,
                    deterministic: e.deterministic,
                    seed: e.seed,
                    n_trajectories: e.result["trajectories"].as_array().map_or(0, |t| t.len() as u32),
                },
                result: e.result,
                baseline: e.baseline.unwrap_or(serde_json::Value::Null),
            },
        });
    }
    Ok(history)
}

/// Rows read per query when loading a stored history.
const PAGE: usize = 5000;
