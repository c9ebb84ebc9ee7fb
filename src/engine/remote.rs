//! The web node's side: [`RemoteRunner`] is the pool's [`Runner`] when an engine is configured.
//! Each pool thread dispatches one job and follows its run to the end, turning the run's messages
//! back into the job's events; the pool itself (its fair queue, limits, stop and shutdown) is the
//! same as for local training, and starts a job only when a worker has a free slot.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use async_nats::jetstream::consumer::{pull, DeliverPolicy};
use async_nats::jetstream::kv;
use async_nats::jetstream::message::PublishMessage;
use futures_util::StreamExt;

use super::wire::{object_name, to_bytes, unix_ms, Body, Command, Control, Dispatch, Ended, Envelope, WorkerStatus};
use super::{events_subject, frames_subject, Engine, WORKER_TTL, WORK_SUBJECT};
use crate::jobs::{Job, JobEvent, JobId, RunOutcome, Runner, Start};
use crate::store::{Disk, DiskFault};

/// How often a followed run checks its job for a stop and for viewers.
const TICK: Duration = Duration::from_millis(20);
/// How long a shutting-down web node waits for an interrupted run to checkpoint and end.
const SHUTDOWN_GRACE: Duration = Duration::from_secs(10);
/// How long to wait before trying the engine again when it does not answer.
const RETRY: Duration = Duration::from_millis(200);

/// The workers the engine knows, as their heartbeats report them.
#[derive(Default)]
pub struct WorkerView {
    seen: Mutex<BTreeMap<String, (WorkerStatus, Instant, u64)>>,
    /// Notified when the capacity grows: a worker joins, comes back, or offers more slots.
    pub grew: tokio::sync::Notify,
}

impl WorkerView {
    /// Each live worker, with the time of its last heartbeat (Unix ms, this node's clock).
    pub fn live(&self) -> Vec<(WorkerStatus, u64)> {
        let mut seen = self.seen.lock().expect("workers lock");
        seen.retain(|_, (_, at, _)| at.elapsed() < WORKER_TTL);
        seen.values().map(|(s, _, ms)| (s.clone(), *ms)).collect()
    }

    /// Jobs the live workers can train at once.
    pub fn capacity(&self) -> usize {
        self.live().iter().map(|(s, _)| s.slots).sum()
    }

    fn update(&self, entry: kv::Entry) {
        let mut seen = self.seen.lock().expect("workers lock");
        match serde_json::from_slice::<WorkerStatus>(&entry.value) {
            Ok(status) if entry.operation == kv::Operation::Put => {
                let grew = seen
                    .get(&entry.key)
                    .is_none_or(|(old, at, _)| status.slots > old.slots || at.elapsed() >= WORKER_TTL);
                seen.insert(entry.key, (status, Instant::now(), unix_ms()));
                if grew {
                    self.grew.notify_one();
                }
            }
            _ => {
                seen.remove(&entry.key);
            }
        }
    }
}

/// Delays of the runs' messages, worker to web node (the worker's send time to this node's arrival).
#[derive(Default)]
pub struct DelayStats {
    pub count: AtomicU64,
    pub sum_ms: AtomicU64,
    pub max_ms: AtomicU64,
}

pub struct RemoteRunner {
    engine: Engine,
    runtime: tokio::runtime::Handle,
    data_dir: PathBuf,
    disk: Arc<Disk>,
    pub workers: Arc<WorkerView>,
    pub delays: Arc<DelayStats>,
}

impl RemoteRunner {
    /// Starts following the workers' heartbeats. Call from within the tokio runtime.
    pub fn new(engine: Engine, data_dir: &Path, disk: Arc<Disk>) -> RemoteRunner {
        let workers = Arc::new(WorkerView::default());
        let view = workers.clone();
        let (bucket, mut reconnects) = (engine.workers.clone(), engine.reconnects());
        tokio::spawn(async move {
            loop {
                if let Ok(mut watch) = bucket.watch_with_history(">").await {
                    loop {
                        tokio::select! {
                            entry = watch.next() => match entry {
                                Some(Ok(entry)) => view.update(entry),
                                Some(Err(_)) => {}
                                None => break,
                            },
                            _ = reconnects.changed() => break,
                        }
                    }
                }
                tokio::time::sleep(RETRY).await;
            }
        });
        RemoteRunner {
            engine,
            runtime: tokio::runtime::Handle::current(),
            data_dir: data_dir.to_path_buf(),
            disk,
            workers,
            delays: Arc::default(),
        }
    }
}

impl RemoteRunner {
    pub fn url(&self) -> &str {
        &self.engine.url
    }
}

impl Runner for RemoteRunner {
    fn run(&self, job: &Job) -> RunOutcome {
        self.runtime.block_on(self.follow(job))
    }

    fn capacity(&self) -> Option<usize> {
        Some(self.workers.capacity())
    }
}

/// A new run's generation: unique for the job, and later than any before it.
fn new_generation() -> u64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(1, |d| d.as_nanos() as u64)
}

impl RemoteRunner {
    /// `what`, again and again while the engine does not answer, until it does or the job is cancelled.
    async fn retry<T, E: std::fmt::Display, F: std::future::Future<Output = Result<T, E>>>(
        &self,
        job: &Job,
        what: &str,
        mut attempt: impl FnMut() -> F,
    ) -> Option<T> {
        let mut logged = false;
        loop {
            match attempt().await {
                Ok(value) => return Some(value),
                Err(e) if !logged => {
                    tracing::warn!(job = job.id, "the engine did not answer ({what}): {e}; trying again");
                    logged = true;
                }
                Err(_) => {}
            }
            if job.cancel.is_cancelled() {
                return None;
            }
            tokio::time::sleep(RETRY).await;
        }
    }

    async fn follow(&self, job: &Job) -> RunOutcome {
        let id = job.id;
        let Some(current) = self.retry(job, "controle", || self.engine.control(id)).await else {
            return RunOutcome::Cancelled;
        };
        // A resumed job whose run is still current: the web node went down while a worker had it.
        // Follow that run from its first message rather than start another.
        let attach = match (current, &job.spec.start) {
            (Some(c), Start::Resume { .. }) if c.command == Command::Run => Some(c.generation),
            _ => None,
        };
        // The run's files in the engine, deleted with the run when it ends.
        let mut objects = BTreeSet::new();
        let (generation, mut queued) = match attach {
            Some(generation) => {
                tracing::info!(
                    job = id,
                    generation,
                    "following the run a worker had when this node stopped"
                );
                (generation, None)
            }
            None => match self.dispatch(job).await {
                Some((generation, seq, resumed_from)) => {
                    objects.extend(resumed_from);
                    (generation, Some(seq))
                }
                None => return RunOutcome::Cancelled,
            },
        };
        // The stream sequence of the last message read: a consumer made again goes on after it.
        let mut read = 0;
        let mut reconnects = self.engine.reconnects();
        let Some(mut messages) = self.retry(job, "eventos", || self.messages(id, read)).await else {
            return RunOutcome::Cancelled;
        };
        let mut frames = self.engine.client.subscribe(frames_subject(id)).await.ok();
        let mut viewers = job.has_viewers();
        let mut sent: Option<(Command, Instant)> = None;
        let mut first_events = attach.is_some();
        let mut holder: Option<u64> = None;
        let mut tick = tokio::time::interval(TICK);
        loop {
            tokio::select! {
                message = messages.next() => {
                    let Some(message) = message else {
                        // The consumer ended (the engine went away for long): make another.
                        match self.retry(job, "eventos", || self.messages(id, read)).await {
                            Some(m) => messages = m,
                            None => return RunOutcome::Cancelled,
                        }
                        continue;
                    };
                    let Ok(message) = message else { continue };
                    match message.info() {
                        Ok(info) if info.stream_sequence > read => read = info.stream_sequence,
                        // Already read, before the consumer was made again.
                        Ok(_) => continue,
                        Err(_) => {}
                    }
                    let Ok(envelope) = serde_json::from_slice::<Envelope>(&message.payload) else {
                        tracing::error!(job = id, "a run message that does not parse: skipped");
                        continue;
                    };
                    // Another run's, or a holder's that has since lost the run to a newer claim.
                    let claimed = matches!(envelope.body, Body::Claimed { .. });
                    if envelope.generation != generation || !claimed && holder.is_some_and(|h| h != envelope.claim) {
                        continue;
                    }
                    self.note_delay(envelope.sent_ms);
                    match envelope.body {
                        Body::Claimed { host } => {
                            queued = None;
                            holder = Some(envelope.claim);
                            tracing::info!(job = id, generation, worker = %envelope.worker, %host, "run claimed");
                        }
                        Body::Events { events } => {
                            // Followed again from its start: drop what the store holds of this run first.
                            if std::mem::take(&mut first_events) && !matches!(events.first(), Some(JobEvent::Resumed { .. })) {
                                job.emit(JobEvent::Resumed { num_timesteps: 0 });
                            }
                            for event in events {
                                objects.extend(self.apply(job, envelope.claim, event).await);
                            }
                        }
                        Body::Ended { outcome } => {
                            self.clean_up(job, generation, &objects).await;
                            return match outcome {
                                Ended::Finished => RunOutcome::Finished,
                                Ended::Cancelled => RunOutcome::Cancelled,
                                Ended::Failed { error } => RunOutcome::Failed(error),
                            };
                        }
                    }
                }
                _ = reconnects.changed() => {
                    // The engine may have restarted, and lost the consumer with it.
                    match self.retry(job, "eventos", || self.messages(id, read)).await {
                        Some(m) => messages = m,
                        None => return RunOutcome::Cancelled,
                    }
                }
                Some(frame) = async { frames.as_mut()?.next().await } => {
                    if let Ok(event @ JobEvent::Frame { .. }) = serde_json::from_slice::<JobEvent>(&frame.payload) {
                        job.emit(event);
                    }
                }
                _ = tick.tick() => {
                    let cancel = job.cancel.is_cancelled().then(|| {
                        if job.was_interrupted() { Command::Interrupt } else { Command::Stop }
                    });
                    let watched = job.has_viewers();
                    if cancel.is_some() && sent.is_none() || watched != viewers {
                        let command = cancel.unwrap_or(Command::Run);
                        let control = Control { generation, command, viewers: watched };
                        if self.put_control(id, &control).await {
                            viewers = watched;
                            if cancel.is_some() && sent.is_none() {
                                sent = Some((command, Instant::now()));
                            }
                        }
                    }
                    if let (Some(_), Some(seq)) = (sent, queued) {
                        // Nobody has taken it yet: take it back out of the queue.
                        if self.engine.work.delete_message(seq).await.unwrap_or(false) {
                            self.clean_up(job, generation, &objects).await;
                            return RunOutcome::Cancelled;
                        }
                        queued = None;
                    }
                    if let Some((Command::Interrupt, at)) = sent {
                        if at.elapsed() > SHUTDOWN_GRACE {
                            // The worker is out of reach; the next start of the job fences it.
                            tracing::warn!(job = id, "the run did not end in time; left as interrupted");
                            return RunOutcome::Cancelled;
                        }
                    }
                }
            }
        }
    }

    /// Queues a new run of `job`; returns its generation, its sequence in the work stream and the
    /// checkpoint it starts from, uploaded.
    async fn dispatch(&self, job: &Job) -> Option<(u64, u64, Option<String>)> {
        let id = job.id;
        let generation = new_generation();
        let mut spec = job.spec.clone();
        let mut resumed_from = None;
        if let Start::Resume { checkpoint: Some(path) } = &job.spec.start {
            let name = object_name(&format!("g{generation}"), &self.relative(path));
            self.retry(job, "checkpoint", || async {
                let mut file = tokio::fs::File::open(path).await?;
                self.engine.files.put(name.as_str(), &mut file).await?;
                Ok::<_, async_nats::Error>(())
            })
            .await?;
            spec.start = Start::Resume {
                checkpoint: Some(PathBuf::from(&name)),
            };
            resumed_from = Some(name);
        }
        // The earlier runs' messages go: the job's subject then holds this run's only.
        self.retry(job, "limpeza", || {
            std::future::IntoFuture::into_future(self.engine.events.purge().filter(events_subject(id)))
        })
        .await?;
        let control = Control {
            generation,
            command: Command::Run,
            viewers: job.has_viewers(),
        };
        self.retry(job, "controle", || {
            self.engine.control.put(id.to_string(), to_bytes(&control))
        })
        .await?;
        let dispatch = to_bytes(&Dispatch {
            job_id: id,
            generation,
            spec,
        });
        let msg_id = format!("{id}-{generation}");
        let ack = self
            .retry(job, "fila", || async {
                let publish = PublishMessage::build().payload(dispatch.clone()).message_id(&msg_id);
                self.engine.js.send_publish(WORK_SUBJECT, publish).await?.await
            })
            .await?;
        tracing::info!(job = id, generation, "run queued for the workers");
        Some((generation, ack.sequence, resumed_from))
    }

    /// The job's run messages after stream sequence `read` (from the first when 0).
    async fn messages(&self, id: JobId, read: u64) -> Result<pull::Ordered, async_nats::Error> {
        let consumer = self
            .engine
            .events
            .create_consumer(pull::OrderedConfig {
                filter_subject: events_subject(id),
                deliver_policy: match read {
                    0 => DeliverPolicy::All,
                    _ => DeliverPolicy::ByStartSequence {
                        start_sequence: read + 1,
                    },
                },
                ..Default::default()
            })
            .await?;
        Ok(consumer.messages().await?)
    }

    async fn put_control(&self, id: JobId, control: &Control) -> bool {
        self.engine.control.put(id.to_string(), to_bytes(control)).await.is_ok()
    }

    /// Emits a run's event into the job, as a local run would; the file it names is fetched first
    /// to the same path under this node's data dir. Returns that file's name in the engine.
    async fn apply(&self, job: &Job, claim: u64, event: JobEvent) -> Option<String> {
        let object = event.file().map(|name| object_name(&format!("c{claim}"), name));
        if let (Some(name), Some(object)) = (event.file(), &object) {
            if let Err(e) = self.engine.fetch_file(object, &self.data_dir.join(name)).await {
                if let Some(fault) = e.downcast_ref::<std::io::Error>().and_then(DiskFault::of_io) {
                    let detail = format!("gravando um arquivo do treino {}", job.id);
                    self.disk.report(fault, &detail);
                    job.fail(&format!("{fault} ({}): {detail}: {e}", fault.code()));
                } else {
                    tracing::error!(job = job.id, name, "cannot fetch the run's file: {e}; event skipped");
                }
                return None;
            }
        }
        job.emit(event);
        object
    }

    /// Once the run's end is stored: its keys, messages and `objects` leave the engine. (A file a
    /// killed worker uploaded but never announced stays: the bucket's age limit takes it.)
    async fn clean_up(&self, job: &Job, generation: u64, objects: &BTreeSet<String>) {
        let (id, key) = (job.id, job.id.to_string());
        // Only this run's: a newer one may already be queued.
        if self
            .engine
            .control(id)
            .await
            .ok()
            .flatten()
            .is_some_and(|c| c.generation == generation)
        {
            let _ = self.engine.control.delete(&key).await;
        }
        let _ = self.engine.runs.delete(&key).await;
        let _ = self.engine.events.purge().filter(events_subject(id)).await;
        for name in objects {
            let _ = self.engine.files.delete(name).await;
        }
    }

    fn note_delay(&self, sent_ms: u64) {
        let delay = unix_ms().saturating_sub(sent_ms);
        self.delays.count.fetch_add(1, Ordering::Relaxed);
        self.delays.sum_ms.fetch_add(delay, Ordering::Relaxed);
        self.delays.max_ms.fetch_max(delay, Ordering::Relaxed);
    }

    fn relative(&self, path: &Path) -> String {
        path.strip_prefix(&self.data_dir)
            .unwrap_or(path)
            .to_string_lossy()
            .into_owned()
    }
}
