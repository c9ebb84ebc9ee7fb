//! A training job on a student's script env runs whole in a training child (`crate::sandbox`):
//! env and PPO together, so no step crosses a process boundary. The child trains with the same
//! [`LocalRunner`] and sends the job's events over its stdout; the server forwards them to the
//! job, and sends stops, interrupts and whether anyone watches over the child's stdin.
//!
//! The server trusts nothing a child sends beyond "an event of this job": a file an event names
//! must be a relative path under the job's own `models/job-<id>…` or `checkpoints/job-<id>/`, or
//! the child is killed and the job fails.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::mpsc;
use std::sync::Arc;
use std::time::{Duration, Instant};

use serde::{Deserialize, Serialize};

use super::events::JobEvent;
use super::job::{is_job_file, Job, JobId, JobSpec};
use super::runner::{LocalRunner, RunOutcome, Runner};
use crate::sandbox::{Child, Died, Role};
use crate::store::{Disk, DiskSettings};

/// How often the server looks at the job for a stop or a change of viewers while its child trains.
const CHECK: Duration = Duration::from_millis(50);
/// How long a child has to checkpoint and end after a stop before it is killed.
const STOP_GRACE: Duration = Duration::from_secs(20);

#[derive(Serialize, Deserialize)]
struct TrainRequest {
    id: JobId,
    spec: JobSpec,
    data_dir: PathBuf,
    checkpoints_per_run: u64,
}

#[derive(Serialize, Deserialize)]
enum Control {
    Stop,
    Interrupt,
    Viewers(bool),
}

#[derive(Serialize, Deserialize)]
enum TrainMessage {
    Event(JobEvent),
    Ended(Ended),
}

#[derive(Serialize, Deserialize)]
enum Ended {
    Finished,
    Cancelled,
    Failed(String),
}

/// The server's side: trains `job` in a child and forwards its events; how the run ended.
pub fn run_in_child(runner: &LocalRunner, job: &Job) -> RunOutcome {
    let dirs = writable_dirs(&runner.data_dir);
    for d in &dirs {
        if let Err(e) = std::fs::create_dir_all(d) {
            return RunOutcome::Failed(format!("não foi possível criar {}: {e}", d.display()));
        }
    }
    let args: Vec<std::ffi::OsString> = dirs.iter().map(|d| d.clone().into_os_string()).collect();
    let mut child = match Child::spawn(Role::Train, &args) {
        Ok(c) => c,
        Err(d) => return RunOutcome::Failed(d.to_string()),
    };
    child.send(&TrainRequest {
        id: job.id,
        spec: job.spec.clone(),
        data_dir: runner.data_dir.clone(),
        checkpoints_per_run: runner.checkpoints_per_run,
    });
    let mut viewers = false;
    let mut stopped_at: Option<Instant> = None;
    loop {
        if job.cancel.is_cancelled() && stopped_at.is_none() {
            child.send(&if job.was_interrupted() {
                Control::Interrupt
            } else {
                Control::Stop
            });
            stopped_at = Some(Instant::now());
        }
        if stopped_at.is_some_and(|t| t.elapsed() > STOP_GRACE) {
            child.kill();
        }
        let watched = job.has_viewers();
        if watched != viewers {
            child.send(&Control::Viewers(watched));
            viewers = watched;
        }
        match child.poll::<TrainMessage>(CHECK) {
            Ok(None) => {}
            Ok(Some(TrainMessage::Event(event))) => {
                if let Some(path) = event.file() {
                    if !is_job_file(job.id, path) {
                        child.kill();
                        return RunOutcome::Failed(format!(
                            "o processo do treino mandou um arquivo fora do lugar ({path}); o treino foi encerrado"
                        ));
                    }
                }
                job.emit(event);
            }
            Ok(Some(TrainMessage::Ended(ended))) => {
                return match ended {
                    Ended::Finished => RunOutcome::Finished,
                    Ended::Cancelled => RunOutcome::Cancelled,
                    Ended::Failed(e) => RunOutcome::Failed(e),
                }
            }
            // Killed after a stop that it did not honour: what it saved stays.
            Err(_) if stopped_at.is_some_and(|t| t.elapsed() > STOP_GRACE) => return RunOutcome::Cancelled,
            Err(died) => return RunOutcome::Failed(died_message(died)),
        }
    }
}

fn died_message(died: Died) -> String {
    format!("{died} (código {})", died.code())
}

/// The directories a training child may write: models and checkpoints.
fn writable_dirs(data_dir: &Path) -> [PathBuf; 2] {
    [data_dir.join("models"), data_dir.join("checkpoints")]
}

/// The child's side: reads the request, trains with [`LocalRunner`], writes the events and the end.
pub fn serve_training(writable: &[PathBuf]) -> std::io::Result<()> {
    crate::sandbox::child::enter(writable);
    let mut first = String::new();
    std::io::stdin().read_line(&mut first)?;
    let request: TrainRequest = serde_json::from_str(&first).map_err(std::io::Error::other)?;
    let (sink, events) = mpsc::channel();
    let job = Arc::new(Job::new(request.id, request.spec, Some(sink)));
    let (out_tx, out_rx) = mpsc::channel::<TrainMessage>();

    let control = {
        // Weak: the job must go when training ends, which closes its event sink.
        let (weak, out) = (Arc::downgrade(&job), out_tx.clone());
        std::thread::spawn(move || {
            let mut frames: Option<std::thread::JoinHandle<()>> = None;
            for line in std::io::stdin().lines() {
                let Ok(Ok(control)) = line.map(|l| serde_json::from_str::<Control>(&l)) else {
                    break;
                };
                let Some(job) = weak.upgrade() else { continue };
                match control {
                    Control::Stop => job.cancel.cancel(),
                    Control::Interrupt => job.interrupt(),
                    Control::Viewers(true) if frames.is_none() => {
                        let (_, mut live) = job.subscribe();
                        let out = out.clone();
                        frames = Some(std::thread::spawn(move || {
                            while let Ok(e) = live.blocking_recv() {
                                if matches!(*e.event, JobEvent::Frame { .. })
                                    && out.send(TrainMessage::Event((*e.event).clone())).is_err()
                                {
                                    return;
                                }
                            }
                        }));
                    }
                    // A frames thread ends with the job's channel; viewers come and go rarely.
                    Control::Viewers(_) => {}
                }
            }
            // The server has gone: nobody reads what this child would send.
            std::process::exit(0);
        })
    };
    drop(control);
    let persisted = {
        let out = out_tx.clone();
        std::thread::spawn(move || {
            for (_, event) in events {
                if out.send(TrainMessage::Event((*event).clone())).is_err() {
                    return;
                }
            }
        })
    };
    let writer = std::thread::spawn(move || -> std::io::Result<()> {
        let mut stdout = std::io::stdout().lock();
        for message in out_rx {
            serde_json::to_writer(&mut stdout, &message)?;
            stdout.write_all(b"\n")?;
            if let TrainMessage::Ended(_) = message {
                stdout.flush()?;
                return Ok(());
            }
            stdout.flush()?;
        }
        Ok(())
    });

    let data_dir = request.data_dir.clone();
    let runner = LocalRunner {
        data_dir: request.data_dir,
        checkpoints_per_run: request.checkpoints_per_run,
        // The server keeps the disk's reserve and watches its room; a child only writes.
        disk: Arc::new(Disk::new(
            &data_dir,
            DiskSettings {
                min_free_bytes: 0,
                reserve_bytes: 0,
            },
        )),
    };
    let outcome = runner.run(&job);
    // The job (and its sink) goes: the persisted events are all sent before the end.
    drop(job);
    let _ = persisted.join();
    let ended = match outcome {
        RunOutcome::Finished => Ended::Finished,
        RunOutcome::Cancelled => Ended::Cancelled,
        RunOutcome::Failed(e) => Ended::Failed(e),
    };
    let _ = out_tx.send(TrainMessage::Ended(ended));
    drop(out_tx);
    writer.join().unwrap_or(Ok(()))
}
