//! Training on other machines through NATS JetStream: the web node hands jobs to `reforco worker`
//! processes, which train them with the same RL core and stream back the same [`JobEvent`]s.
//! With no engine configured none of this runs, and jobs train in the web node's own pool.
//!
//! # What lives where in the engine
//!
//! | name | kind | written by | holds |
//! |---|---|---|---|
//! | `REFORCO_WORK` (`reforco.work`) | stream, work queue | web node | one [`Dispatch`] per run of a job |
//! | `REFORCO_EVENTS` (`reforco.events.<job>`) | stream | worker | the run's [`Envelope`]s, in order |
//! | `reforco.frames.<job>` | plain subject | worker | viewer frames, only while someone watches |
//! | `reforco_control` (key `<job>`) | KV | web node | the run's [`Control`]: generation, stop, viewers |
//! | `reforco_runs` (key `<job>`) | KV | worker | the run's [`RunRecord`]: who holds it, its checkpoint |
//! | `reforco_workers` (key `<worker>`) | KV, entries expire | worker | [`WorkerStatus`], every heartbeat |
//! | `reforco_files` | object store | both | checkpoints and models: `<writer>/<data-dir path>` |
//!
//! # The rules that keep a job from running twice or getting lost
//!
//! - **A run is a dispatch.** Each time the web node starts a job it picks a new `generation`,
//!   writes it to the job's control key and queues one [`Dispatch`]. A worker runs a dispatch only
//!   while the control key still names its generation with [`Command::Run`]; an older dispatch is
//!   dropped, and a worker holding an older run stops at once.
//! - **The lease is JetStream's.** A worker acks the dispatch only after the run's last event is
//!   stored in `REFORCO_EVENTS`. Until then it sends "in progress" every [`HEARTBEAT`]; if it dies,
//!   JetStream delivers the dispatch again after [`ACK_WAIT`], and the next worker resumes from the
//!   newest checkpoint its [`RunRecord`] names (the curve goes on through [`JobEvent::Resumed`]).
//! - **Fencing.** Holding a run means owning its [`RunRecord`]: every heartbeat rewrites it with
//!   the revision read before (compare-and-set). A worker that takes a run over rewrites it too,
//!   then waits [`TAKEOVER_GRACE`] before it trains, so the old holder's next heartbeat fails and it
//!   stops first. A worker that cannot heartbeat for [`FENCE`] (shorter than [`ACK_WAIT`]) stops
//!   by itself, before anyone else can be given its run.
//! - **The web node stays the store's only writer.** It follows each run's events in order, fetches
//!   the files they name into its data dir, and emits them into the job as a local run would;
//!   grading reads only what it stored. After a crash of the web node, a job whose run is still
//!   current is followed again from the run's first event ([`JobEvent::Resumed`] drops what was
//!   stored of it before), so nothing a worker finished meanwhile is lost or stored twice.
//! - **An engine restart loses no place.** Streams and buckets are on its disk, but consumers and
//!   watches live in its memory: on every reconnection each follower makes its own again, from the
//!   last message it read (a worker's unacknowledged messages are retried under the same message
//!   id, so the engine stores each once).

mod auth;
mod remote;
mod wire;
mod worker;

use std::time::Duration;

use async_nats::jetstream::{self, kv, object_store, stream};

pub use auth::{EngineAuth, EngineAuthArgs, ENV_ENGINE_PASSWORD, ENV_ENGINE_TOKEN, ENV_ENGINE_USER};
pub use remote::{DelayStats, RemoteRunner, WorkerView};
pub use wire::{
    digest, seal, unix_ms, Body, Command, Control, Dispatch, Ended, Envelope, RunRecord, WorkerStatus, PROTOCOL,
};
pub use worker::{run_worker, WorkerSettings};

/// How often a worker tells the engine it is alive and still holds its runs.
pub const HEARTBEAT: Duration = Duration::from_secs(1);
/// A worker that could not heartbeat for this long stops its runs: it may no longer hold them.
pub const FENCE: Duration = Duration::from_secs(6);
/// How long JetStream waits for a sign of life before it gives a dispatch to another worker.
pub const ACK_WAIT: Duration = Duration::from_secs(10);
/// How long a worker that took a run over waits before training it, so that the old holder sees it has lost it.
pub const TAKEOVER_GRACE: Duration = Duration::from_millis(1500);
/// How long a worker's status stays listed after its last heartbeat.
pub const WORKER_TTL: Duration = Duration::from_secs(5);
/// How long a worker tries to deliver one message or file of a run; past it, it gives the run
/// up (its slot is free, and the run goes back to the queue from its last checkpoint).
pub const DELIVERY_BOUND: Duration = Duration::from_secs(30);
/// Largest file the web node fetches from the engine (a checkpoint, a model, stored events), in
/// bytes: the size of what a training child may write.
pub const MAX_FILE_BYTES: usize = 256 << 20;

const WORK_STREAM: &str = "REFORCO_WORK";
const WORK_SUBJECT: &str = "reforco.work";
const WORK_CONSUMER: &str = "workers";
const EVENTS_STREAM: &str = "REFORCO_EVENTS";
const CONTROL_BUCKET: &str = "reforco_control";
const RUNS_BUCKET: &str = "reforco_runs";
const WORKERS_BUCKET: &str = "reforco_workers";
const FILES_BUCKET: &str = "reforco_files";
/// How long the engine keeps a run's messages and files that nobody cleaned up (a web node that
/// never came back, a file a killed worker uploaded but never announced).
const LEFT_BEHIND_MAX_AGE: Duration = Duration::from_secs(7 * 24 * 3600);

fn events_subject(job: i64) -> String {
    format!("reforco.events.{job}")
}

fn frames_subject(job: i64) -> String {
    format!("reforco.frames.{job}")
}

/// Why the engine could not be reached or used; the message says which URL and what failed.
#[derive(Debug, thiserror::Error)]
#[error("motor distribuído ({url}): {what}: {source}")]
pub struct EngineError {
    pub url: String,
    pub what: &'static str,
    #[source]
    pub source: async_nats::Error,
}

/// The smallest `max_payload` the engine may have: every message stays under it (a larger event
/// travels through the files bucket), and below this even a batch of one progress record would not fit.
pub const MIN_MAX_PAYLOAD: usize = 64 << 10;

/// A connection to the engine, with its streams and buckets made (they are created on first use,
/// by whichever side connects first, with the same settings).
#[derive(Clone)]
pub struct Engine {
    pub url: String,
    client: async_nats::Client,
    js: jetstream::Context,
    work: stream::Stream,
    events: stream::Stream,
    control: kv::Store,
    runs: kv::Store,
    workers: kv::Store,
    files: object_store::ObjectStore,
    /// Counts the connection's (re)connections. The engine's consumers and watches live in its
    /// memory and a restart loses them; the client notices only after missed heartbeats (half a
    /// minute), so each follower makes its own again as soon as this changes.
    connections: tokio::sync::watch::Receiver<u64>,
    /// The engine's `max_payload`: the largest message it takes, in bytes.
    pub max_payload: usize,
}

impl Engine {
    /// Connects to `url` (`nats://host:port`), retrying for as long as the engine is down, and
    /// makes the streams and buckets. `name` shows in the engine's connection list.
    pub async fn connect(url: &str, auth: &EngineAuth, name: &str) -> Result<Engine, EngineError> {
        let fail = |what: &'static str| {
            let url = url.to_string();
            move |e: async_nats::Error| EngineError { url, what, source: e }
        };
        let (connected, connections) = tokio::sync::watch::channel(0u64);
        let (refused_tx, mut refused) = tokio::sync::watch::channel(false);
        let (connected, refused_tx) = (std::sync::Arc::new(connected), std::sync::Arc::new(refused_tx));
        let options = || async {
            let (connected, refused_tx) = (connected.clone(), refused_tx.clone());
            let options = async_nats::ConnectOptions::new()
                .name(name)
                .event_callback(move |event| {
                    let (connected, refused) = (connected.clone(), refused_tx.clone());
                    async move {
                        match event {
                            async_nats::Event::Connected => connected.send_modify(|n| *n += 1),
                            async_nats::Event::ServerError(async_nats::ServerError::AuthorizationViolation) => {
                                refused.send_replace(true);
                            }
                            _ => {}
                        }
                    }
                })
                .max_reconnects(None)
                // Back on within a fraction of a second of the engine's return (the default backs off to seconds).
                .reconnect_delay_callback(|attempts| Duration::from_millis((attempts as u64 * 100).min(500)))
                .connection_timeout(Duration::from_secs(2))
                .request_timeout(Some(Duration::from_secs(2)));
            auth.apply(options).await.map_err(|e| fail("credenciais")(e.into()))
        };
        let refusal = || {
            fail("autorização")(
                "o motor recusou as credenciais (usuário e senha, token, NKey ou .creds): confira-as".into(),
            )
        };
        // One attempt first, so that credentials the engine refuses are said at once; an engine
        // that is down (or not yet up) is then waited for.
        let client = match options().await?.connect(url).await {
            Ok(client) => client,
            Err(e) if e.kind() == async_nats::ConnectErrorKind::AuthorizationViolation => return Err(refusal()),
            Err(_) => options()
                .await?
                .retry_on_initial_connect()
                .connect(url)
                .await
                .map_err(|e| fail("conexão")(e.into()))?,
        };
        // Connected, or refused (an engine that came up with other credentials than expected).
        let mut up = connections.clone();
        tokio::select! {
            _ = up.wait_for(|n| *n > 0) => {}
            _ = refused.wait_for(|r| *r) => return Err(refusal()),
        }
        let max_payload = client.server_info().max_payload;
        if max_payload < MIN_MAX_PAYLOAD {
            return Err(fail("max_payload")(
                format!(
                    "o motor aceita mensagens de até {max_payload} bytes; o Reforço precisa de pelo menos {MIN_MAX_PAYLOAD} \
                     (max_payload na configuração do nats-server)"
                )
                .into(),
            ));
        }
        let js = jetstream::new(client.clone());
        let work = js
            .get_or_create_stream(stream::Config {
                name: WORK_STREAM.into(),
                subjects: vec![WORK_SUBJECT.into()],
                retention: stream::RetentionPolicy::WorkQueue,
                storage: stream::StorageType::File,
                ..Default::default()
            })
            .await
            .map_err(|e| fail("stream de trabalho")(e.into()))?;
        let events = js
            .get_or_create_stream(stream::Config {
                name: EVENTS_STREAM.into(),
                subjects: vec!["reforco.events.*".into()],
                storage: stream::StorageType::File,
                // A job's events are purged when the web node has stored its end; this only bounds
                // what a web node that never comes back leaves behind.
                max_age: LEFT_BEHIND_MAX_AGE,
                ..Default::default()
            })
            .await
            .map_err(|e| fail("stream de eventos")(e.into()))?;
        let bucket = |name: &str, max_age: Duration| kv::Config {
            bucket: name.into(),
            history: 1,
            max_age,
            storage: stream::StorageType::File,
            ..Default::default()
        };
        let control = key_value(&js, bucket(CONTROL_BUCKET, Duration::ZERO))
            .await
            .map_err(fail("controle"))?;
        let runs = key_value(&js, bucket(RUNS_BUCKET, Duration::ZERO))
            .await
            .map_err(fail("execuções"))?;
        let workers = key_value(&js, bucket(WORKERS_BUCKET, WORKER_TTL))
            .await
            .map_err(fail("workers"))?;
        let files = match js.get_object_store(FILES_BUCKET).await {
            Ok(files) => files,
            Err(_) => js
                .create_object_store(object_store::Config {
                    bucket: FILES_BUCKET.into(),
                    storage: stream::StorageType::File,
                    max_age: LEFT_BEHIND_MAX_AGE,
                    ..Default::default()
                })
                .await
                .map_err(|e| fail("arquivos")(e.into()))?,
        };
        Ok(Engine {
            url: url.to_string(),
            client,
            js,
            work,
            events,
            control,
            runs,
            workers,
            files,
            connections,
            max_payload,
        })
    }

    /// Changes each time the connection comes back after a loss.
    pub(super) fn reconnects(&self) -> tokio::sync::watch::Receiver<u64> {
        let mut connections = self.connections.clone();
        connections.mark_unchanged();
        connections
    }
}

/// The bucket, made if missing (two processes starting at once may both try: the second finds it).
/// The bucket's stream is made here with the layout the client's own `create_key_value` uses:
/// that call first asks for the account's limits in a form Debian 12's server (2.9) does not send.
async fn key_value(js: &jetstream::Context, config: kv::Config) -> Result<kv::Store, async_nats::Error> {
    if let Ok(store) = js.get_key_value(config.bucket.clone()).await {
        return Ok(store);
    }
    let made = js
        .create_stream(stream::Config {
            name: format!("KV_{}", config.bucket),
            subjects: vec![format!("$KV.{}.>", config.bucket)],
            max_messages_per_subject: config.history.max(1),
            max_age: config.max_age,
            storage: config.storage,
            allow_rollup: true,
            deny_delete: true,
            allow_direct: true,
            discard: stream::DiscardPolicy::New,
            num_replicas: 1,
            ..Default::default()
        })
        .await;
    match (made, js.get_key_value(config.bucket).await) {
        (_, Ok(store)) => Ok(store),
        (Err(e), Err(_)) => Err(e.into()),
        (Ok(_), Err(e)) => Err(e.into()),
    }
}

/// This machine's name, as the dashboard shows it.
pub fn host_name() -> String {
    let mut buf = [0u8; 256];
    // SAFETY: `gethostname` writes at most `buf.len()` bytes into `buf`.
    let ok = unsafe { libc::gethostname(buf.as_mut_ptr().cast(), buf.len()) } == 0;
    let end = buf.iter().position(|&b| b == 0).unwrap_or(buf.len());
    match std::str::from_utf8(&buf[..end]) {
        Ok(name) if ok && !name.is_empty() => name.to_string(),
        _ => "desconhecido".into(),
    }
}
