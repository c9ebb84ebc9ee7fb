//! `reforco worker`: takes runs from the engine and trains them with [`LocalRunner`], the same
//! code the web node's own pool runs, in a scratch directory of its own. A run's events go back
//! through `REFORCO_EVENTS` in order, the files they name through the files bucket first.

use std::collections::BTreeMap;
use std::future::Future;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{mpsc, Arc, Mutex, Weak};
use std::time::{Duration, Instant};

use async_nats::jetstream::consumer::{pull, AckPolicy, PullConsumer};
use async_nats::jetstream::kv;
use async_nats::jetstream::message::PublishMessage;
use async_nats::jetstream::AckKind;
use futures_util::StreamExt;
use tokio::sync::Semaphore;
use tokio::task::JoinSet;

use super::wire::{
    digest, object_name, path_of, seal, to_bytes, unix_ms, Body, Command, Control, Dispatch, Ended, Envelope,
    RunRecord, WorkerStatus, PROTOCOL,
};
use super::{
    events_subject, frames_subject, Engine, EngineError, ACK_WAIT, DELIVERY_BOUND, FENCE, HEARTBEAT, MAX_FILE_BYTES,
    TAKEOVER_GRACE, WORK_CONSUMER, WORK_SUBJECT,
};
use crate::jobs::{Job, JobEvent, JobId, LocalRunner, RunOutcome, Runner, Start};
use crate::store::{Disk, DiskSettings};

/// How long a run this worker could not deliver waits before the engine offers it again (to any
/// worker): a worker that cannot reach the engine now likely cannot a moment later either.
const HAND_BACK_DELAY: Duration = Duration::from_secs(5);

/// Events sent in one message at most (a message stays well under the engine's 1 MB limit).
const MAX_BATCH: usize = 500;

/// How a worker runs.
#[derive(Clone, Debug)]
pub struct WorkerSettings {
    pub engine_url: String,
    /// Who this worker is to the engine, and the engine's CA.
    pub engine_auth: super::EngineAuth,
    /// Unique among the school's workers; shown on the instructor's dashboard.
    pub id: String,
    pub host: String,
    /// Jobs trained at once, each on its own thread.
    pub slots: usize,
    /// Where runs keep their checkpoints and models until they are uploaded (emptied after each).
    pub scratch_dir: PathBuf,
    /// Checkpoints per run, as the web node's own pool writes them.
    pub checkpoints_per_run: u64,
}

struct Worker {
    settings: WorkerSettings,
    engine: Engine,
    started_ms: u64,
    /// The runs trained now.
    running: Mutex<BTreeMap<JobId, Arc<Job>>>,
    /// Set on shutdown: runs are given back to the queue instead of ending.
    closing: AtomicBool,
    disk: Arc<Disk>,
}

/// Takes runs until `shutdown` completes, then gives back the ones under way (they checkpoint, and
/// another worker goes on from there) and returns.
pub async fn run_worker(settings: WorkerSettings, shutdown: impl Future<Output = ()>) -> Result<(), EngineError> {
    std::fs::create_dir_all(&settings.scratch_dir).map_err(|e| EngineError {
        url: settings.engine_url.clone(),
        what: "diretório de trabalho",
        source: e.into(),
    })?;
    let engine = Engine::connect(
        &settings.engine_url,
        &settings.engine_auth,
        &format!("reforco worker {}", settings.id),
    )
    .await?;
    let consumer: PullConsumer = engine
        .work
        .get_or_create_consumer(
            WORK_CONSUMER,
            pull::Config {
                durable_name: Some(WORK_CONSUMER.into()),
                filter_subject: WORK_SUBJECT.into(),
                ack_policy: AckPolicy::Explicit,
                ack_wait: ACK_WAIT,
                max_deliver: -1,
                ..Default::default()
            },
        )
        .await
        .map_err(|e| EngineError {
            url: settings.engine_url.clone(),
            what: "consumidor da fila",
            source: e.into(),
        })?;
    let slots = Arc::new(Semaphore::new(settings.slots.max(1)));
    let worker = Arc::new(Worker {
        disk: Arc::new(Disk::new(
            &settings.scratch_dir,
            DiskSettings {
                min_free_bytes: 0,
                reserve_bytes: 0,
            },
        )),
        settings,
        engine,
        started_ms: unix_ms(),
        running: Mutex::default(),
        closing: AtomicBool::new(false),
    });
    let status = tokio::spawn(report_status(worker.clone()));
    tracing::info!(id = %worker.settings.id, slots = worker.settings.slots, engine = %worker.engine.url, "worker ready");
    let mut runs = JoinSet::new();
    tokio::pin!(shutdown);
    loop {
        while runs.try_join_next().is_some() {}
        let permit = tokio::select! {
            permit = slots.clone().acquire_owned() => permit.expect("the semaphore is never closed"),
            _ = &mut shutdown => break,
        };
        let next = tokio::select! {
            next = next_dispatch(&consumer) => next,
            _ = &mut shutdown => break,
        };
        match next {
            Some(message) => {
                let worker = worker.clone();
                runs.spawn(async move {
                    worker.run_delivery(message).await;
                    drop(permit);
                });
            }
            // The engine is away, or nothing is queued: ask again.
            None => tokio::time::sleep(Duration::from_millis(100)).await,
        }
    }
    worker.closing.store(true, Ordering::SeqCst);
    for job in worker.running.lock().expect("running lock").values() {
        job.interrupt();
    }
    while runs.join_next().await.is_some() {}
    status.abort();
    let _ = worker.engine.workers.delete(&worker.settings.id).await;
    tracing::info!(id = %worker.settings.id, "worker stopped");
    Ok(())
}

/// The next dispatch in the queue, waiting up to two seconds for one.
async fn next_dispatch(consumer: &PullConsumer) -> Option<async_nats::jetstream::Message> {
    let mut batch = consumer
        .fetch()
        .max_messages(1)
        .expires(Duration::from_secs(2))
        .messages()
        .await
        .ok()?;
    batch.next().await?.ok()
}

/// Puts this worker's status in the workers bucket every heartbeat (the entry expires if it stops).
async fn report_status(worker: Arc<Worker>) {
    loop {
        let status = WorkerStatus {
            id: worker.settings.id.clone(),
            host: worker.settings.host.clone(),
            slots: worker.settings.slots,
            jobs: worker.running.lock().expect("running lock").keys().copied().collect(),
            started_ms: worker.started_ms,
            protocol: PROTOCOL,
        };
        let value = serde_json::to_vec(&status).expect("a status is plain data");
        let _ = worker.engine.workers.put(&worker.settings.id, value.into()).await;
        tokio::time::sleep(HEARTBEAT).await;
    }
}

/// One run's link to the engine: it numbers and sends the run's messages, and knows whether the
/// run is still this worker's.
struct Outbox {
    engine: Engine,
    job_id: JobId,
    generation: u64,
    worker: String,
    /// The run record's revision this worker's claim wrote.
    claim: AtomicU64,
    seq: AtomicU64,
    /// The run is no longer this worker's (superseded, taken over, or its lease lost): send nothing more.
    fenced: AtomicBool,
    /// A message could not be delivered within [`DELIVERY_BOUND`]: the run goes back to the queue.
    undeliverable: AtomicBool,
    /// The run's secret, from its dispatch: every message is sealed with it.
    secret: String,
    /// The run's record as last written, and its revision (the compare-and-set's expectation).
    lease: tokio::sync::Mutex<(u64, RunRecord)>,
}

/// The run's record was rewritten by someone else: the run is theirs now.
struct Lost;

impl Outbox {
    /// Sends `body`, sealed, retrying while the engine is away (a retried message is stored once);
    /// a body too large for one message goes to the files bucket and a pointer to it through the
    /// stream. Gives up when the run is fenced, or after [`DELIVERY_BOUND`] (then the run goes
    /// back to the queue).
    async fn send(&self, body: Body) -> bool {
        let seq = self.seq.fetch_add(1, Ordering::SeqCst);
        let claim = self.claim.load(Ordering::SeqCst);
        let envelope = |body| Envelope {
            generation: self.generation,
            worker: self.worker.clone(),
            claim,
            seq,
            sent_ms: unix_ms(),
            body,
        };
        let mut payload = seal(&self.secret, &envelope(body));
        let started = Instant::now();
        // Room for the message's headers (its id, the stream's reply).
        if payload.len() + 1024 > self.engine.max_payload {
            let object = object_name(&format!("c{claim}"), &format!("events/{}-{seq}.json", self.job_id));
            while self
                .engine
                .files
                .put(object.as_str(), &mut payload.as_slice())
                .await
                .is_err()
            {
                if !self.may_retry(started) {
                    return false;
                }
                tokio::time::sleep(Duration::from_millis(200)).await;
            }
            payload = seal(&self.secret, &envelope(Body::Stored { object }));
        }
        let payload = bytes::Bytes::from(payload);
        let id = format!("{}-{}-{claim}-{seq}", self.job_id, self.generation);
        loop {
            if self.fenced.load(Ordering::SeqCst) {
                return false;
            }
            let publish = PublishMessage::build().payload(payload.clone()).message_id(&id);
            if let Ok(ack) = self.engine.js.send_publish(events_subject(self.job_id), publish).await {
                if ack.await.is_ok() {
                    return true;
                }
            }
            if !self.may_retry(started) {
                return false;
            }
            tokio::time::sleep(Duration::from_millis(200)).await;
        }
    }

    /// Whether a delivery begun at `started` may try again: not once the run is fenced, nor after
    /// [`DELIVERY_BOUND`], when the run is given up (its slot freed, the run back in the queue).
    fn may_retry(&self, started: Instant) -> bool {
        if self.fenced.load(Ordering::SeqCst) {
            return false;
        }
        if started.elapsed() < DELIVERY_BOUND {
            return true;
        }
        tracing::error!(
            job = self.job_id,
            "the engine took no message of this run for {} s: the run goes back to the queue",
            DELIVERY_BOUND.as_secs()
        );
        self.undeliverable.store(true, Ordering::SeqCst);
        self.fenced.store(true, Ordering::SeqCst);
        false
    }

    /// The files-bucket name of a file this claim wrote.
    fn object(&self, path: &str) -> String {
        object_name(&format!("c{}", self.claim.load(Ordering::SeqCst)), path)
    }

    /// Uploads the file an event names, retrying while the engine is away; its digest, or `None`
    /// if fenced. (A file that has gone has no digest: the web node refuses the event.)
    async fn upload(&self, scratch: &Path, name: &str) -> Option<String> {
        let object = self.object(name);
        let bytes = match tokio::fs::read(scratch.join(name)).await {
            Ok(bytes) => bytes,
            Err(e) => {
                tracing::error!(job = self.job_id, name, "the run's file is missing: {e}");
                return Some(String::new());
            }
        };
        let started = Instant::now();
        loop {
            if !self.may_retry(started) {
                return None;
            }
            if self
                .engine
                .files
                .put(object.as_str(), &mut bytes.as_slice())
                .await
                .is_ok()
            {
                return Some(digest(&bytes));
            }
            tokio::time::sleep(Duration::from_millis(200)).await;
        }
    }

    /// Rewrites the run's record (with `change` applied) over the revision this worker last wrote.
    /// `Ok(false)`: the engine did not answer; `Err(Lost)`: someone else wrote it since.
    async fn renew(&self, change: impl FnOnce(&mut RunRecord)) -> Result<bool, Lost> {
        let mut lease = self.lease.lock().await;
        change(&mut lease.1);
        match self
            .engine
            .runs
            .update(self.job_id.to_string(), to_bytes(&lease.1), lease.0)
            .await
        {
            Ok(revision) => {
                lease.0 = revision;
                Ok(true)
            }
            Err(e) if e.kind() == kv::UpdateErrorKind::WrongLastRevision => Err(Lost),
            Err(_) => Ok(false),
        }
    }

    fn fence(&self, job: &Weak<Job>, why: &str) {
        if !self.fenced.swap(true, Ordering::SeqCst) {
            tracing::warn!(
                job = self.job_id,
                generation = self.generation,
                "{why}: stopping the run"
            );
            if let Some(job) = job.upgrade() {
                job.interrupt();
            }
        }
    }
}

impl Worker {
    async fn run_delivery(self: &Arc<Self>, message: async_nats::jetstream::Message) {
        let protocol = serde_json::from_slice::<serde_json::Value>(&message.payload)
            .ok()
            .map(|v| v["protocol"].as_u64().unwrap_or(0));
        if protocol.is_some_and(|p| p != u64::from(PROTOCOL)) {
            tracing::error!(
                "a dispatch of protocol {} (this worker speaks {PROTOCOL}): left for a worker that speaks it",
                protocol.unwrap_or(0)
            );
            let _ = message.ack_with(AckKind::Nak(Some(Duration::from_secs(5)))).await;
            return;
        }
        let Ok(dispatch) = serde_json::from_slice::<Dispatch>(&message.payload) else {
            tracing::error!("a dispatch that does not parse: dropped");
            let _ = message.ack_with(AckKind::Term).await;
            return;
        };
        let (id, generation) = (dispatch.job_id, dispatch.generation);
        let outbox = Arc::new(Outbox {
            engine: self.engine.clone(),
            job_id: id,
            generation,
            worker: self.settings.id.clone(),
            claim: AtomicU64::new(0),
            seq: AtomicU64::new(0),
            fenced: AtomicBool::new(false),
            undeliverable: AtomicBool::new(false),
            secret: dispatch.secret.clone(),
            // Not held yet: written by the claim below.
            lease: tokio::sync::Mutex::new((0, self.record(generation, None, 0))),
        });
        match self.engine.control(id).await {
            Ok(Some(control)) if control.generation == generation => {
                if control.command != Command::Run {
                    // Stopped before anyone ran it: the web node waits for the run's end.
                    if outbox
                        .send(Body::Ended {
                            outcome: Ended::Cancelled,
                        })
                        .await
                    {
                        let _ = message.double_ack().await;
                    }
                    return;
                }
            }
            // Superseded by a newer run of the job, or the job is gone.
            Ok(_) => {
                let _ = message.double_ack().await;
                return;
            }
            Err(_) => {
                let _ = message.ack_with(AckKind::Nak(Some(Duration::from_secs(1)))).await;
                return;
            }
        }
        let Some((revision, record, takeover)) = self.claim(&dispatch).await else {
            let _ = message.ack_with(AckKind::Nak(Some(Duration::from_secs(1)))).await;
            return;
        };
        if takeover {
            tokio::time::sleep(TAKEOVER_GRACE).await;
        }
        *outbox.lease.lock().await = (revision, record.clone());
        outbox.claim.store(revision, Ordering::SeqCst);
        let scratch = self.settings.scratch_dir.join(format!("job-{id}-{generation}"));
        let _ = std::fs::remove_dir_all(&scratch);
        let mut spec = dispatch.spec.clone();
        match &record.checkpoint {
            Some(name) => match self.download(name, &scratch).await {
                Ok(path) => spec.start = Start::Resume { checkpoint: Some(path) },
                Err(e) => {
                    tracing::error!(job = id, name, "cannot fetch the run's checkpoint: {e}");
                    let _ = message.ack_with(AckKind::Nak(Some(Duration::from_secs(1)))).await;
                    return;
                }
            },
            // Taken over before its first checkpoint: from scratch, and what the first holder sent is dropped.
            None if takeover => spec.start = Start::Resume { checkpoint: None },
            None => {}
        }
        // Listed as this worker's from the claim on: the dashboard shows the slot taken.
        let (sink, events) = mpsc::channel();
        let job = Arc::new(Job::new(id, spec, Some(sink)));
        self.running.lock().expect("running lock").insert(id, job.clone());
        if !outbox
            .send(Body::Claimed {
                host: self.settings.host.clone(),
            })
            .await
        {
            self.running.lock().expect("running lock").remove(&id);
            if outbox.undeliverable.load(Ordering::SeqCst) {
                let _ = message.ack_with(AckKind::Nak(Some(HAND_BACK_DELAY))).await;
            }
            return;
        }
        tracing::info!(job = id, generation, takeover, "run claimed");

        if self.closing.load(Ordering::SeqCst) {
            job.interrupt();
        }
        let message = Arc::new(message);
        // Weak: the job must go when training ends, which closes its event sink and ends the publisher.
        let heartbeat = tokio::spawn(heartbeat(outbox.clone(), Arc::downgrade(&job), message.clone()));
        let control = tokio::spawn(follow_control(outbox.clone(), job.clone()));
        let publisher = {
            let (outbox, scratch, handle) = (outbox.clone(), scratch.clone(), tokio::runtime::Handle::current());
            std::thread::spawn(move || handle.block_on(publish_events(events, &outbox, &scratch)))
        };
        let runner = LocalRunner {
            data_dir: scratch.clone(),
            checkpoints_per_run: self.settings.checkpoints_per_run,
            disk: self.disk.clone(),
        };
        let training = job.clone();
        let outcome = tokio::task::spawn_blocking(move || runner.run(&training))
            .await
            .unwrap_or_else(|_| {
                RunOutcome::Failed("erro interno durante o treino (panic); veja o log do worker".into())
            });
        control.abort();
        let _ = control.await;
        self.running.lock().expect("running lock").remove(&id);
        // The job (and with it the event sink) goes: the publisher sends what is left, then ends.
        drop(job);
        let _ = tokio::task::spawn_blocking(move || publisher.join()).await;
        heartbeat.abort();
        let fenced = outbox.fenced.load(Ordering::SeqCst);
        if outbox.undeliverable.load(Ordering::SeqCst) {
            // This worker cannot reach the engine: another may, from the run's last checkpoint.
            let _ = message.ack_with(AckKind::Nak(Some(HAND_BACK_DELAY))).await;
        } else if fenced {
            // Someone else has this run now, or will: leave the dispatch to them.
        } else if self.closing.load(Ordering::SeqCst) && outcome == RunOutcome::Cancelled {
            // Given back: its last checkpoint is in the run's record; the next worker goes on from it at once.
            let _ = message.ack_with(AckKind::Nak(None)).await;
        } else {
            let outcome = match outcome {
                RunOutcome::Finished => Ended::Finished,
                RunOutcome::Cancelled => Ended::Cancelled,
                RunOutcome::Failed(error) => Ended::Failed { error },
            };
            if outbox.send(Body::Ended { outcome }).await {
                let _ = message.double_ack().await;
            }
        }
        let _ = std::fs::remove_dir_all(&scratch);
        tracing::info!(job = id, generation, fenced, "run left this worker");
    }

    /// Makes this worker the run's holder. Returns the record's revision, the record (with the
    /// checkpoint to start from) and whether it took the run over from an earlier holder.
    async fn claim(&self, dispatch: &Dispatch) -> Option<(u64, RunRecord, bool)> {
        let key = dispatch.job_id.to_string();
        let entry = self.engine.runs.entry(&key).await.ok()?;
        let earlier = entry
            .as_ref()
            .filter(|e| e.operation == kv::Operation::Put)
            .and_then(|e| serde_json::from_slice::<RunRecord>(&e.value).ok());
        let same_run = earlier.as_ref().filter(|r| r.generation == dispatch.generation);
        let dispatched = match &dispatch.spec.start {
            Start::Resume { checkpoint: Some(path) } => Some(path.to_string_lossy().into_owned()),
            _ => None,
        };
        let record = self.record(
            dispatch.generation,
            same_run.map_or(dispatched, |r| r.checkpoint.clone()),
            same_run.map_or(0, |r| r.num_timesteps),
        );
        let revision = match &entry {
            Some(e) if e.operation == kv::Operation::Put => self
                .engine
                .runs
                .update(&key, to_bytes(&record), e.revision)
                .await
                .ok()?,
            _ => self.engine.runs.create(&key, to_bytes(&record)).await.ok()?,
        };
        Some((revision, record, same_run.is_some()))
    }

    fn record(&self, generation: u64, checkpoint: Option<String>, num_timesteps: u64) -> RunRecord {
        RunRecord {
            generation,
            worker: self.settings.id.clone(),
            host: self.settings.host.clone(),
            checkpoint,
            num_timesteps,
        }
    }

    /// Fetches a file of the files bucket into `scratch`, at its data-dir path.
    async fn download(&self, object: &str, scratch: &Path) -> Result<PathBuf, async_nats::Error> {
        let path = scratch.join(path_of(object));
        self.engine.fetch_file(object, &path).await?;
        Ok(path)
    }
}

/// Every [`HEARTBEAT`]: tells JetStream the dispatch is in progress and renews the run's record.
/// A lost compare-and-set means someone took the run: stop now. No heartbeat getting through for
/// [`FENCE`] means the lease may be gone: stop too.
async fn heartbeat(outbox: Arc<Outbox>, job: Weak<Job>, message: Arc<async_nats::jetstream::Message>) {
    let mut last_ok = Instant::now();
    loop {
        tokio::time::sleep(HEARTBEAT).await;
        if outbox.undeliverable.load(Ordering::SeqCst) {
            outbox.fence(&job, "its messages could not be delivered");
            return;
        }
        let progress = message.double_ack_with(AckKind::Progress).await.is_ok();
        match outbox.renew(|_| {}).await {
            Ok(true) if progress => last_ok = Instant::now(),
            Ok(_) => {}
            Err(Lost) => {
                outbox.fence(&job, "another worker holds this run now");
                return;
            }
        }
        if last_ok.elapsed() > FENCE {
            outbox.fence(&job, "no heartbeat got through");
            return;
        }
    }
}

/// Follows the job's control key: a stop or an interrupt reaches the run within the engine's
/// latency; a newer generation fences it; viewers turn frames on and off.
async fn follow_control(outbox: Arc<Outbox>, job: Arc<Job>) {
    let frames: Mutex<Option<tokio::task::JoinHandle<()>>> = Mutex::default();
    let key = outbox.job_id.to_string();
    let mut reconnects = outbox.engine.reconnects();
    loop {
        let weak = Arc::downgrade(&job);
        // With history: the entry as it is now first (a stop written before the watch began counts).
        let Ok(mut watch) = outbox.engine.control.watch_with_history(&key).await else {
            tokio::time::sleep(Duration::from_millis(200)).await;
            continue;
        };
        loop {
            let entry = tokio::select! {
                entry = watch.next() => entry,
                // The engine may have restarted, and lost the watch with it: make another.
                _ = reconnects.changed() => break,
            };
            let Some(entry) = entry else { break };
            let Ok(entry) = entry else { continue };
            let control = (entry.operation == kv::Operation::Put)
                .then(|| serde_json::from_slice::<Control>(&entry.value).ok())
                .flatten();
            let Some(control) = control.filter(|c| c.generation == outbox.generation) else {
                outbox.fence(&weak, "the job has a newer run, or none");
                return;
            };
            match control.command {
                Command::Run => {}
                Command::Stop => job.cancel.cancel(),
                Command::Interrupt => job.interrupt(),
            }
            let mut frames = frames.lock().expect("frames lock");
            match (control.viewers, frames.is_some()) {
                (true, false) => *frames = Some(tokio::spawn(forward_frames(outbox.clone(), job.clone()))),
                (false, true) => frames.take().expect("checked").abort(),
                _ => {}
            }
        }
    }
}

/// While someone watches: the job's viewer frames, published as they come (not stored).
async fn forward_frames(outbox: Arc<Outbox>, job: Arc<Job>) {
    let (_, mut live) = job.subscribe();
    drop(job);
    let subject = frames_subject(outbox.job_id);
    loop {
        match live.recv().await {
            Ok(event) if matches!(*event.event, JobEvent::Frame { .. }) => {
                let _ = outbox
                    .engine
                    .client
                    .publish(subject.clone(), to_bytes(&*event.event))
                    .await;
            }
            Ok(_) | Err(tokio::sync::broadcast::error::RecvError::Lagged(_)) => {}
            Err(tokio::sync::broadcast::error::RecvError::Closed) => return,
        }
    }
}

/// Sends the run's events in order until the job is gone: what is ready goes in one message, each
/// file an event names uploaded before it.
async fn publish_events(events: mpsc::Receiver<(JobId, Arc<JobEvent>)>, outbox: &Outbox, scratch: &Path) {
    while let Ok((_, first)) = events.recv() {
        let mut batch = vec![first];
        while batch.len() < MAX_BATCH {
            match events.try_recv() {
                Ok((_, event)) => batch.push(event),
                Err(_) => break,
            }
        }
        let mut digests = BTreeMap::new();
        for event in &batch {
            if let Some(name) = event.file() {
                let Some(digest) = outbox.upload(scratch, name).await else {
                    return;
                };
                digests.insert(name.to_string(), digest);
                // Recorded before the web node hears of it: a worker taking the run over goes on
                // from the newest checkpoint the web node may have stored.
                if let JobEvent::Checkpoint { path, num_timesteps } = &**event {
                    let renewed = outbox
                        .renew(|r| {
                            r.checkpoint = Some(outbox.object(path));
                            r.num_timesteps = *num_timesteps;
                        })
                        .await;
                    if renewed.is_err() {
                        return;
                    }
                }
            }
        }
        let events = batch.iter().map(|e| (**e).clone()).collect();
        if !outbox.send(Body::Events { events, digests }).await {
            return;
        }
    }
}

impl Engine {
    /// The job's control entry, if the web node has written one.
    pub(super) async fn control(&self, id: JobId) -> Result<Option<Control>, async_nats::Error> {
        Ok(self
            .control
            .get(id.to_string())
            .await?
            .and_then(|v| serde_json::from_slice(&v).ok()))
    }

    /// A file of the files bucket, if it is no larger than [`MAX_FILE_BYTES`] (checked before it is read).
    pub(super) async fn read_file(&self, name: &str) -> Result<Vec<u8>, async_nats::Error> {
        use tokio::io::AsyncReadExt;
        let size = self.files.info(name).await?.size;
        if size > MAX_FILE_BYTES {
            return Err(format!("{size} bytes, mais que {MAX_FILE_BYTES}").into());
        }
        let object = self.files.get(name).await?;
        let mut bytes = Vec::new();
        object.take(MAX_FILE_BYTES as u64).read_to_end(&mut bytes).await?;
        Ok(bytes)
    }

    /// Writes a file of the files bucket to `path`.
    pub(super) async fn fetch_file(&self, name: &str, path: &Path) -> Result<(), async_nats::Error> {
        let bytes = self.read_file(name).await?;
        if let Some(dir) = path.parent() {
            tokio::fs::create_dir_all(dir).await?;
        }
        // Whole or not at all: a reader never sees half a checkpoint.
        let partial = path.with_extension("part");
        tokio::fs::write(&partial, &bytes).await?;
        tokio::fs::rename(&partial, path).await?;
        Ok(())
    }
}
