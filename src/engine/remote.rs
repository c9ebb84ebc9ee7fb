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

use super::wire::{
    digest, hex, object_name, to_bytes, unix_ms, unseal, Body, Command, Control, Dispatch, Ended, Envelope,
    WorkerStatus, PROTOCOL,
};
use super::{events_subject, frames_subject, Engine, WORKER_TTL, WORK_SUBJECT};
use crate::jobs::{is_job_file, Job, JobEvent, JobId, RunOutcome, Runner, Start};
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
    /// Workers that sent something invalid, and what: they get no more work and their messages
    /// are ignored (the instructor sees why; removing their credentials locks them out).
    blocked: Mutex<BTreeMap<String, String>>,
    /// Notified when the capacity grows: a worker joins, comes back, or offers more slots.
    pub grew: tokio::sync::Notify,
}

impl WorkerView {
    /// Why `worker` gets no work, if it does not: it sent something invalid, or speaks another protocol.
    pub fn refused(&self, status: &WorkerStatus) -> Option<String> {
        if let Some(why) = self.blocked.lock().expect("blocked lock").get(&status.id) {
            return Some(why.clone());
        }
        (status.protocol != PROTOCOL).then(|| {
            format!(
                "fala o protocolo {} e este servidor o {PROTOCOL}: atualize o reforco dessa máquina",
                status.protocol
            )
        })
    }

    /// `worker` sent something invalid: no more work for it, and its messages are ignored.
    pub fn block(&self, worker: &str, why: String) {
        tracing::error!(worker, "worker blocked: {why}");
        self.blocked
            .lock()
            .expect("blocked lock")
            .insert(worker.to_string(), why);
    }

    fn is_blocked(&self, worker: &str) -> bool {
        self.blocked.lock().expect("blocked lock").contains_key(worker)
    }

    /// Each live worker, with the time of its last heartbeat (Unix ms, this node's clock).
    pub fn live(&self) -> Vec<(WorkerStatus, u64)> {
        let mut seen = self.seen.lock().expect("workers lock");
        seen.retain(|_, (_, at, _)| at.elapsed() < WORKER_TTL);
        seen.values().map(|(s, _, ms)| (s.clone(), *ms)).collect()
    }

    /// Jobs the live workers that may train can train at once.
    pub fn capacity(&self) -> usize {
        self.live()
            .iter()
            .filter(|(s, _)| self.refused(s).is_none())
            .map(|(s, _)| s.slots)
            .sum()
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
    /// The web node's own key (`engine.key` in its data dir): each run's secret is made from it.
    key: [u8; 32],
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
            key: node_key(data_dir),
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

    /// The secret of run `generation` of job `id`: only this node (which has the key) and the
    /// worker its dispatch reached know it.
    fn secret(&self, id: JobId, generation: u64) -> String {
        use hmac::Mac;
        let mut mac = hmac::Hmac::<sha2::Sha256>::new_from_slice(&self.key).expect("any key length");
        mac.update(format!("{id}-{generation}").as_bytes());
        hex(&mac.finalize().into_bytes())
    }
}

/// What [`RemoteRunner::events_of`] reads from a message: its events, their files' digests by name, and
/// the files-bucket object that held them, if any.
type StoredEvents = (Vec<JobEvent>, BTreeMap<String, String>, Option<String>);

impl Runner for RemoteRunner {
    fn run(&self, job: &Job) -> RunOutcome {
        self.runtime.block_on(self.follow(job))
    }

    fn capacity(&self) -> Option<usize> {
        Some(self.workers.capacity())
    }
}

/// The file that holds the web node's key for the runs' secrets.
const KEY_FILE: &str = "engine.key";

/// The web node's key, made at its first start with the engine (a crash or a restart keeps it,
/// so that runs it dispatched before still open).
fn node_key(data_dir: &Path) -> [u8; 32] {
    let path = data_dir.join(KEY_FILE);
    if let Ok(bytes) = std::fs::read(&path) {
        if let Ok(key) = <[u8; 32]>::try_from(bytes.as_slice()) {
            return key;
        }
    }
    let key: [u8; 32] = rand::random();
    if let Err(e) = crate::rl::checkpoint::write_atomically(&path, &key) {
        tracing::error!("cannot keep the engine key in {}: {e}", path.display());
    }
    key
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
        let secret = self.secret(id, generation);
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
                    let envelope = match unseal(&secret, &message.payload) {
                        Ok(e) if !self.workers.is_blocked(&e.worker) => e,
                        Ok(_) => continue,
                        Err((why, sender)) => {
                            let sender = sender.unwrap_or_else(|| "(sem nome)".into());
                            self.workers.block(&sender, format!("mandou uma mensagem com {why} para o treino {id}"));
                            continue;
                        }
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
                        Body::Events { .. } | Body::Stored { .. } => {
                            let (events, digests) = match self.events_of(&secret, &envelope).await {
                                Ok((events, digests, stored)) => {
                                    objects.extend(stored);
                                    (events, digests)
                                }
                                Err(why) => return self.refuse(job, generation, &objects, &envelope.worker, why).await,
                            };
                            // Followed again from its start: drop what the store holds of this run first.
                            if std::mem::take(&mut first_events) && !matches!(events.first(), Some(JobEvent::Resumed { .. })) {
                                job.emit(JobEvent::Resumed { num_timesteps: 0 });
                            }
                            for event in events {
                                match self.apply(job, envelope.claim, event, &digests).await {
                                    Ok(object) => objects.extend(object),
                                    Err(why) => return self.refuse(job, generation, &objects, &envelope.worker, why).await,
                                }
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
            secret: self.secret(id, generation),
            protocol: PROTOCOL,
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

    /// The events a message carries with their files' digests: its own, or those it stored in the
    /// files bucket (whose name it also returns, to be deleted with the run). `Err`: what was wrong.
    async fn events_of(&self, secret: &str, envelope: &Envelope) -> Result<StoredEvents, String> {
        match &envelope.body {
            Body::Events { events, digests } => Ok((events.clone(), digests.clone(), None)),
            Body::Stored { object } => {
                if !object.starts_with(&format!("c{}/events/", envelope.claim)) {
                    return Err(format!("guardou eventos fora do seu lugar ({object})"));
                }
                let bytes = self
                    .engine
                    .read_file(object)
                    .await
                    .map_err(|e| format!("eventos guardados ilegíveis ({object}): {e}"))?;
                match unseal(secret, &bytes) {
                    Ok(Envelope {
                        body: Body::Events { events, digests },
                        generation,
                        claim,
                        ..
                    }) if generation == envelope.generation && claim == envelope.claim => {
                        Ok((events, digests, Some(object.clone())))
                    }
                    Ok(_) => Err(format!("guardou em {object} outra coisa que os eventos do treino")),
                    Err((why, _)) => Err(format!("guardou eventos com {why} ({object})")),
                }
            }
            _ => Ok((Vec::new(), BTreeMap::new(), None)),
        }
    }

    /// A holder sent something invalid: it is blocked, told to stop, and the job fails with why.
    async fn refuse(
        &self,
        job: &Job,
        generation: u64,
        objects: &BTreeSet<String>,
        worker: &str,
        why: String,
    ) -> RunOutcome {
        self.workers.block(worker, why.clone());
        let stop = Control {
            generation,
            command: Command::Stop,
            viewers: false,
        };
        let _ = self.put_control(job.id, &stop).await;
        self.clean_up(job, generation, objects).await;
        RunOutcome::Failed(format!(
            "a máquina de treino {worker} {why}; nada do que ela mandou foi guardado e ela não recebe mais treinos"
        ))
    }

    /// Emits a run's event into the job, as a local run would; the file it names, which must be
    /// one of this job's, is fetched first to the same path under this node's data dir, and must
    /// have the digest the sealed message gave it and hold a model of the job's env. Returns that
    /// file's name in the engine; `Err`: what was wrong.
    async fn apply(
        &self,
        job: &Job,
        claim: u64,
        event: JobEvent,
        digests: &BTreeMap<String, String>,
    ) -> Result<Option<String>, String> {
        let Some(name) = event.file().map(str::to_string) else {
            job.emit(event);
            return Ok(None);
        };
        if !is_job_file(job.id, &name) {
            return Err(format!("mandou um arquivo fora do lugar ({name})"));
        }
        let Some(sealed_digest) = digests.get(&name).cloned() else {
            return Err(format!("mandou um arquivo sem o seu resumo SHA-256 ({name})"));
        };
        let object = object_name(&format!("c{claim}"), &name);
        let path = self.data_dir.join(&name);
        if let Err(e) = self.engine.fetch_file(&object, &path).await {
            if let Some(fault) = e.downcast_ref::<std::io::Error>().and_then(DiskFault::of_io) {
                let detail = format!("gravando um arquivo do treino {}", job.id);
                self.disk.report(fault, &detail);
                job.fail(&format!("{fault} ({}): {detail}: {e}", fault.code()));
            } else {
                tracing::error!(job = job.id, name, "cannot fetch the run's file: {e}; event skipped");
            }
            return Ok(None);
        }
        let env_id = job.spec.env_id.clone();
        let checked = tokio::task::spawn_blocking({
            let path = path.clone();
            move || match std::fs::read(&path).map(|bytes| digest(&bytes)) {
                Ok(d) if d != sealed_digest => Err(format!(
                    "mandou um arquivo ({name}) diferente do que anunciou: SHA-256 {d}, não {sealed_digest}"
                )),
                Err(e) => Err(format!("mandou um arquivo ilegível ({name}): {e}")),
                Ok(_) => match crate::rl::checkpoint::load_model(&path) {
                    Ok((_, meta)) if meta.env_id == env_id => Ok(()),
                    Ok((_, meta)) => Err(format!(
                        "mandou um modelo de {} para um treino de {env_id}",
                        meta.env_id
                    )),
                    Err(e) => Err(format!("mandou um arquivo que não é um modelo ({name}): {e}")),
                },
            }
        })
        .await
        .unwrap_or_else(|e| Err(e.to_string()));
        if let Err(why) = checked {
            let _ = std::fs::remove_file(&path);
            return Err(why);
        }
        job.emit(event);
        Ok(Some(object))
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
