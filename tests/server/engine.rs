//! Training on worker machines through the engine (NATS JetStream), with every part real: Debian's
//! `nats-server` on a free port, the web node, and `reforco worker` processes on this machine. Jobs
//! from several students finish in fair turns; a worker killed with SIGKILL, or frozen past its
//! lease and then woken, loses its job to the other worker, which goes on from the last checkpoint
//! with a continuous curve (one shut down hands it over at once); the engine killed and restarted mid-run loses nothing; the web node
//! killed mid-run follows the run again when it comes back; a remote job stops within a second.
//!
//! Skips loudly where `nats-server` is missing, and fails there under `REFORCO_REQUIRE_ENGINE=1`.

use std::path::Path;
use std::time::{Duration, Instant};

use reforco::engine;
use serde_json::{json, Value};

use crate::common::browser::Browser;
use crate::common::engine::{holder, wait_workers, Nats, Worker, WEB_PASSWORD, WORKER_PASSWORD};
use crate::common::{self, App};

/// The engine's tests share two cores with everything else: one at a time, so that their timings
/// measure the engine, not each other.
static ONE_AT_A_TIME: tokio::sync::Mutex<()> = tokio::sync::Mutex::const_new(());

async fn web_node(nats: &Nats, adjust: impl FnOnce(&mut reforco::web::Settings)) -> App {
    let url = nats.url.clone();
    common::spawn_with(1, None, move |s| {
        s.engine = Some(url);
        adjust(s);
    })
    .await
}

async fn workers_of(client: &reqwest::Client, url: &str, ids: &[&str]) -> Vec<Value> {
    let want: Vec<String> = ids.iter().map(|s| s.to_string()).collect();
    wait_workers(client, url, &format!("listed as {want:?}"), |w| {
        let mut listed: Vec<String> = w.iter().map(|w| w["id"].as_str().unwrap().to_string()).collect();
        listed.sort();
        listed == want
    })
    .await
}

/// The engine, a web node on it and two listed workers, training one job of `total` steps.
struct OneJob {
    app: App,
    workers: [Worker; 2],
    id: i64,
    total: u64,
    // Last: the engine outlives the web node's shutdown.
    nats: Nats,
}

impl OneJob {
    async fn start(total: u64) -> Option<OneJob> {
        let nats = Nats::start()?;
        let app = web_node(&nats, |_| {}).await;
        let workers = [Worker::start(&nats.url, "w1"), Worker::start(&nats.url, "w2")];
        workers_of(&app.client, &app.url, &["w1", "w2"]).await;
        let id = app.create(common::small(total), "ana").await;
        Some(OneJob {
            app,
            workers,
            id,
            total,
            nats,
        })
    }

    /// The worker that trains the job now (once the listing shows it), and the other one's id.
    async fn holder(&self) -> (usize, String) {
        let first = worker_of(&self.app, self.id).await;
        let i = self.workers.iter().position(|w| w.id == first).unwrap();
        (i, self.workers[1 - i].id.clone())
    }

    /// Polls until `other` alone is listed with the job; returns the listing.
    async fn wait_taken_over_by(&self, other: &str) -> Vec<Value> {
        let id = self.id;
        wait_workers(
            &self.app.client,
            &self.app.url,
            &format!("gave job {id} to {other}"),
            |w| holder(w, id).as_deref() == Some(other),
        )
        .await
    }

    /// Waits for the job to finish, shuts the web node down and returns the stored curve.
    async fn finished_curve(self) -> Vec<u64> {
        let job = self.app.wait_status(self.id, &["finished", "failed"]).await;
        assert_eq!(job["status"], "finished", "{job}");
        let steps = common::stored_curve(&self.app.client, &self.app.url, self.id).await;
        self.app.shutdown().await;
        steps
    }
}

/// The worker listed with job `id` (the list follows the workers' heartbeats).
async fn worker_of(app: &App, id: i64) -> String {
    let listed = wait_workers(&app.client, &app.url, "listed the job's worker", |w| {
        holder(w, id).is_some()
    })
    .await;
    holder(&listed, id).expect("checked")
}

/// One record per 256-step rollout, from the first to `total`, each once: a run resumed after a
/// fault neither forks the curve nor leaves a gap in it.
fn assert_continuous(steps: &[u64], total: u64) {
    let want: Vec<u64> = (1..=total / 256).map(|i| i * 256).collect();
    assert_eq!(steps, want, "a continuous curve from 256 to {total}");
}

/// The curve of a run interrupted once at any step and resumed from the checkpoint the interrupt
/// took: one record per rollout, except that the resumed run's first comes 256 steps after the
/// checkpoint, which may lie inside a rollout (or at its end, before its update was recorded).
fn assert_resumed_once(steps: &[u64], total: u64) {
    assert_eq!(steps.first(), Some(&256), "{steps:?}");
    let gaps: Vec<(u64, u64)> = steps
        .windows(2)
        .map(|w| (w[0], w[1]))
        .filter(|(a, b)| b - a != 256)
        .collect();
    assert!(
        gaps.len() <= 1 && gaps.iter().all(|(a, b)| b > a && b - a > 256 && b - a <= 512),
        "one resume, no fork and no lost rollout: {gaps:?}"
    );
    let last = *steps.last().unwrap();
    assert!(
        (total..total + 256).contains(&last),
        "trained to the end: {last} of {total}"
    );
}

#[tokio::test(flavor = "multi_thread")]
async fn twenty_jobs_of_four_students_finish_on_two_workers_in_fair_turns() {
    let _turn = ONE_AT_A_TIME.lock().await;
    let Some(nats) = Nats::start() else { return };
    let app = web_node(&nats, |s| s.limits.max_active_per_owner = 5).await;
    // No worker yet: every job waits in the web node's queue. Ana asks for all five of hers first.
    let (_, view) = app.get("/api/instructor/workers").await;
    assert_eq!(
        (view["capacity"].as_u64(), view["workers"].as_array().map(Vec::len)),
        (Some(0), Some(0)),
        "{view}"
    );
    let mut jobs = Vec::new();
    for student in ["ana", "bia", "caio", "davi"] {
        for seed in 0..5 {
            let body = json!({"env": "CartPole-v1", "hyperparameters": {"n_steps": 256, "n_epochs": 2},
                              "total_timesteps": 2048, "seed": seed});
            jobs.push((student, app.create(body, student).await));
        }
    }
    let (_, first_job) = app.get_as(&format!("/api/jobs/{}", jobs[0].1), "ana").await;
    assert_eq!(first_job["status"], "queued", "{first_job}");
    let workers = [Worker::start(&nats.url, "w1"), Worker::start(&nats.url, "w2")];
    let listed = workers_of(&app.client, &app.url, &["w1", "w2"]).await;
    for w in &listed {
        assert_eq!(w["slots"].as_u64(), Some(1), "{w}");
        assert!(w["host"].as_str().is_some_and(|h| !h.is_empty()) && w["last_heartbeat_ms"].as_u64().is_some());
    }
    let (_, view) = app.get("/api/instructor/workers").await;
    assert_eq!(
        (view["engine"].as_str(), view["capacity"].as_u64()),
        (Some(nats.url.as_str()), Some(2))
    );

    let mut started = Vec::new();
    for (student, id) in &jobs {
        let job = app.wait_status(*id, &["finished", "failed", "stopped"]).await;
        assert_eq!(job["status"], "finished", "{job}");
        started.push((job["started_ms"].as_i64().unwrap(), *student));
        // The web node has the model (fetched from the worker) and the whole curve.
        let model = app.model(*id).await;
        assert_eq!(model.status().as_u16(), 200);
        assert!(model.bytes().await.unwrap().len() > 1000);
        assert_continuous(&common::stored_curve(&app.client, &app.url, *id).await, 2048);
    }
    // Fair turns across the workers: the first four to start are four students, not Ana's first four.
    started.sort();
    let mut first: Vec<&str> = started[..4].iter().map(|(_, s)| *s).collect();
    first.sort();
    assert_eq!(first, ["ana", "bia", "caio", "davi"], "start order: {started:?}");
    // Both machines trained (each logs the runs it claims).
    for w in &workers {
        assert!(
            w.log().contains("run claimed"),
            "worker {} trained nothing:\n{}",
            w.id,
            w.log()
        );
    }
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn a_worker_killed_mid_job_has_it_resumed_on_the_other_with_a_continuous_curve() {
    let _turn = ONE_AT_A_TIME.lock().await;
    let Some(mut run) = OneJob::start(256 * 3000).await else {
        return;
    };
    // Ten checkpoints over the run: past the second, kill the worker that has it.
    common::wait_steps(&run.app.client, &run.app.url, run.id, run.total / 5 + 256).await;
    let (victim, survivor) = run.holder().await;
    run.workers[victim].kill();
    let killed = Instant::now();
    let listed = run.wait_taken_over_by(&survivor).await;
    let waited = killed.elapsed();
    assert!(waited < Duration::from_secs(15), "taken over after {waited:?}");
    assert_eq!(listed.len(), 1, "the killed worker is no longer listed: {listed:?}");
    let total = run.total;
    assert_continuous(&run.finished_curve().await, total);
}

/// A worker asked to stop (SIGTERM, as a machine shutting down) hands its job back: the job
/// checkpoints and the other worker goes on from there at once, not after the lease runs out.
#[tokio::test(flavor = "multi_thread")]
async fn a_worker_shut_down_hands_its_job_to_the_other_at_once() {
    let _turn = ONE_AT_A_TIME.lock().await;
    let Some(mut run) = OneJob::start(256 * 3000).await else {
        return;
    };
    let (leaving, other) = run.holder().await;
    common::wait_steps(&run.app.client, &run.app.url, run.id, run.total / 5).await;
    run.workers[leaving].signal(libc::SIGTERM);
    let asked = Instant::now();
    let listed = run.wait_taken_over_by(&other).await;
    let waited = asked.elapsed();
    assert!(
        waited < engine::ACK_WAIT,
        "handed over after {waited:?}, as if the worker had died"
    );
    assert_eq!(listed.len(), 1, "the leaving worker is no longer listed: {listed:?}");
    let exit = run.workers[leaving].child.wait().unwrap();
    assert!(exit.success(), "a clean exit: {exit:?}\n{}", run.workers[leaving].log());
    let total = run.total;
    assert_resumed_once(&run.finished_curve().await, total);
}

#[tokio::test(flavor = "multi_thread")]
async fn a_worker_frozen_past_its_lease_loses_the_job_and_stands_down_when_it_wakes() {
    let _turn = ONE_AT_A_TIME.lock().await;
    let Some(run) = OneJob::start(256 * 3000).await else {
        return;
    };
    common::wait_steps(&run.app.client, &run.app.url, run.id, run.total / 5 + 256).await;
    let (frozen, other) = run.holder().await;
    let frozen_id = run.workers[frozen].id.clone();
    // SIGSTOP: the process keeps its connection but says nothing, as a machine whose network drops.
    run.workers[frozen].signal(libc::SIGSTOP);
    run.wait_taken_over_by(&other).await;
    run.workers[frozen].signal(libc::SIGCONT);
    // Back, it finds the run is not its own any more, stops it, and is idle (and listed) again.
    wait_workers(&run.app.client, &run.app.url, "saw the woken worker idle", |w| {
        w.iter()
            .any(|w| w["id"] == frozen_id.as_str() && w["jobs"].as_array().is_some_and(|j| j.is_empty()))
    })
    .await;
    let log = run.workers[frozen].log();
    assert!(
        log.contains("stopping the run"),
        "the woken worker fenced itself:\n{log}"
    );
    let total = run.total;
    assert_continuous(&run.finished_curve().await, total);
}

#[tokio::test(flavor = "multi_thread")]
async fn the_engine_killed_and_restarted_mid_run_loses_nothing() {
    let _turn = ONE_AT_A_TIME.lock().await;
    let Some(mut run) = OneJob::start(256 * 1200).await else {
        return;
    };
    common::wait_steps(&run.app.client, &run.app.url, run.id, run.total / 5).await;
    run.nats.restart();
    let job = run.app.wait_status(run.id, &["finished", "failed"]).await;
    assert_eq!(job["status"], "finished", "{job}");
    assert_continuous(
        &common::stored_curve(&run.app.client, &run.app.url, run.id).await,
        run.total,
    );
    // And the engine keeps working for the next job.
    let next = run.app.create(common::small(2048), "bia").await;
    assert_eq!(
        run.app.wait_status(next, &["finished", "failed"]).await["status"],
        "finished"
    );
    run.app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn a_remote_job_stops_within_a_second_and_keeps_its_model() {
    let _turn = ONE_AT_A_TIME.lock().await;
    let Some(nats) = Nats::start() else { return };
    let app = web_node(&nats, |_| {}).await;
    let _worker = Worker::start(&nats.url, "w1");
    workers_of(&app.client, &app.url, &["w1"]).await;
    let id = app.create(common::small(2_000_000), "ana").await;
    common::wait_steps(&app.client, &app.url, id, 20_000).await;
    let asked = Instant::now();
    let (status, _) = app.post(&format!("/api/jobs/{id}/stop"), json!({}), "ana").await;
    assert_eq!(status, 200);
    let job = app.wait_status(id, &["stopped", "failed", "finished"]).await;
    let latency = asked.elapsed();
    assert_eq!(job["status"], "stopped", "{job}");
    eprintln!("remote stop latency: {latency:?}");
    assert!(latency < Duration::from_secs(1), "stopped after {latency:?}");
    let model = app.model(id).await;
    assert_eq!(model.status().as_u16(), 200, "the model trained so far is kept");
    // A stopped remote job resumes, on a worker, from the checkpoint its stop took.
    let (at_stop, ckpt) = app.stop_checkpoint(id, &job).await;
    let (status, _) = app.post(&format!("/api/jobs/{id}/resume"), json!({}), "ana").await;
    assert_eq!(status, 200);
    common::wait_steps(&app.client, &app.url, id, at_stop + 2560).await;
    let (status, _) = app.post(&format!("/api/jobs/{id}/stop"), json!({}), "ana").await;
    assert_eq!(status, 200);
    app.wait_status(id, &["stopped"]).await;
    common::assert_resumed_at(&app.settled_curve(id).await, at_stop, ckpt);
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn the_web_node_killed_mid_run_follows_the_run_again_when_it_comes_back() {
    let _turn = ONE_AT_A_TIME.lock().await;
    let Some(nats) = Nats::start() else { return };
    let workers = [Worker::start(&nats.url, "w1"), Worker::start(&nats.url, "w2")];
    let dir = tempfile::tempdir().unwrap();
    let bin = Path::new(env!("CARGO_BIN_EXE_reforco"));
    let flags = [
        "--engine",
        nats.url.as_str(),
        "--instructor-token",
        common::INSTRUCTOR_TOKEN,
    ];
    let web = common::start_process_with(bin, dir.path(), 1, &flags);
    let instructor = common::bearer_client(common::INSTRUCTOR_TOKEN);
    workers_of(&instructor, &web.url, &["w1", "w2"]).await;
    let ana = common::bearer_client(&common::join(&web.url, "ana").await.token);
    let total = 256 * 1600;
    let created: Value = ana
        .post(format!("{}/api/jobs", web.url))
        .json(&common::small(total))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let id = created["id"].as_i64().unwrap();
    common::wait_steps(&instructor, &web.url, id, total / 5).await;
    let mut child = web.child;
    child.kill().unwrap(); // SIGKILL: the web node says nothing to anyone
    child.wait().unwrap();
    // The run goes on on its worker meanwhile; the web node, back, follows that same run.
    tokio::time::sleep(Duration::from_millis(500)).await;
    let web = common::start_process_with(bin, dir.path(), 1, &flags);
    let job = common::wait_status(&instructor, &web.url, id, &["finished", "failed"]).await;
    assert_eq!(job["status"], "finished", "{job}");
    assert_continuous(&common::stored_curve(&instructor, &web.url, id).await, total);
    let claims: usize = workers.iter().map(|w| w.log().matches("run claimed").count()).sum();
    assert_eq!(claims, 1, "one run, never started twice");
    let mut child = web.child;
    let _ = child.kill();
    let _ = child.wait();
}

/// The instructor's dashboard lists the engine's workers: id, host, the job each trains, and how
/// long ago its last heartbeat came.
#[tokio::test(flavor = "multi_thread")]
async fn the_instructors_dashboard_shows_each_worker_and_its_job() {
    let _turn = ONE_AT_A_TIME.lock().await;
    let Some(nats) = Nats::start() else { return };
    let app = web_node(&nats, |_| {}).await;
    let _workers = [Worker::start(&nats.url, "w1"), Worker::start(&nats.url, "w2")];
    workers_of(&app.client, &app.url, &["w1", "w2"]).await;
    let id = app.create(common::small(2_000_000), "ana").await;
    let busy = worker_of(&app, id).await;
    let Some(t) = Browser::start(1400, 900).await else {
        return;
    };
    t.sign_in_instructor(&app.url).await;
    let row = |w: &str| format!("document.querySelector(\"tr[data-worker='{w}']\")");
    t.wait_for(
        &format!("!!{}?.querySelector(\"a[href='/jobs/{id}']\")", row(&busy)),
        "the busy worker's row naming its job",
    )
    .await;
    let idle = if busy == "w1" { "w2" } else { "w1" };
    t.wait_for(
        &format!("{}?.textContent.includes('livre')", row(idle)),
        "the idle worker's row",
    )
    .await;
    let text = t.eval(&format!("{}.textContent", row(&busy))).await;
    let text = text.as_str().unwrap();
    assert!(
        text.contains(&reforco::engine::host_name()) && text.contains(" s"),
        "host and last heartbeat: {text}"
    );
    let summary = t
        .eval("document.querySelector('#maquinas').parentElement.textContent")
        .await;
    assert!(
        summary.as_str().unwrap().contains(&nats.url),
        "the engine named: {summary}"
    );
    t.screenshot("instructor-workers").await;
    assert!(t.script_errors().await.is_empty(), "{:?}", t.script_errors().await);
    t.close().await;
    let (status, _) = app.post(&format!("/api/jobs/{id}/stop"), json!({}), "ana").await;
    assert_eq!(status, 200);
    app.wait_status(id, &["stopped"]).await;
    app.shutdown().await;
}

/// A web node signed in to a locked engine as `web`.
async fn locked_web_node(nats: &Nats) -> App {
    web_node(nats, |s| {
        s.engine_auth = engine::EngineAuth {
            user: Some("web".into()),
            password: Some(WEB_PASSWORD.into()),
            ..Default::default()
        }
    })
    .await
}

/// A client of the engine with a worker's credentials, as a stolen laptop would have them.
async fn intruder(nats: &Nats) -> async_nats::Client {
    async_nats::ConnectOptions::new()
        .user_and_password("worker".into(), WORKER_PASSWORD.into())
        .connect(&nats.url)
        .await
        .expect("a worker's credentials connect")
}

/// Lists `id` on the dashboard as a worker with `slots` free slots, as a heartbeat would.
async fn pose_as_worker(client: &async_nats::Client, id: &str, slots: usize) {
    let js = async_nats::jetstream::new(client.clone());
    let workers = js.get_key_value("reforco_workers").await.unwrap();
    let status = engine::WorkerStatus {
        id: id.into(),
        host: "laptop".into(),
        slots,
        jobs: vec![],
        started_ms: engine::unix_ms(),
        protocol: engine::PROTOCOL,
    };
    workers
        .put(id, serde_json::to_vec(&status).unwrap().into())
        .await
        .unwrap();
}

/// The dashboard's row of `worker` once it says why the worker gets no work.
async fn refused(app: &App, worker: &str) -> String {
    let rows = wait_workers(&app.client, &app.url, &format!("refusing {worker}"), |w| {
        w.iter().any(|w| w["id"] == worker && w["refused"].is_string())
    })
    .await;
    rows.iter().find(|w| w["id"] == worker).unwrap()["refused"]
        .as_str()
        .unwrap()
        .to_string()
}

/// Takes job `id`'s dispatch off the work stream as a worker would: the message (to ack) and the dispatch.
async fn take_dispatch(
    js: &async_nats::jetstream::Context,
    id: i64,
) -> (async_nats::jetstream::Message, engine::Dispatch) {
    use futures_util::StreamExt;
    let work = js.get_stream("REFORCO_WORK").await.unwrap();
    let consumer: async_nats::jetstream::consumer::PullConsumer = work.get_consumer("workers").await.unwrap();
    let mut batch = consumer
        .fetch()
        .max_messages(1)
        .expires(Duration::from_secs(20))
        .messages()
        .await
        .unwrap();
    let message = batch.next().await.expect("a dispatch").unwrap();
    let dispatch: engine::Dispatch = serde_json::from_slice(&message.payload).unwrap();
    assert_eq!(dispatch.job_id, id);
    (message, dispatch)
}

/// `body` as `worker` would send it for the run of `generation` (claim `claim`), sealed with `secret`.
fn sealed_as(secret: &str, generation: u64, worker: &str, claim: u64, body: engine::Body) -> Vec<u8> {
    engine::seal(
        secret,
        &engine::Envelope {
            generation,
            worker: worker.into(),
            claim,
            seq: 0,
            sent_ms: engine::unix_ms(),
            body,
        },
    )
}

/// `events` of the run `dispatch` gave, sealed with its secret as `worker` (which never claimed it).
fn events_as(
    worker: &str,
    dispatch: &engine::Dispatch,
    events: Vec<reforco::jobs::JobEvent>,
    digests: &[(&str, &[u8])],
) -> Vec<u8> {
    let digests = digests
        .iter()
        .map(|(name, bytes)| (name.to_string(), engine::digest(bytes)))
        .collect();
    sealed_as(
        &dispatch.secret,
        dispatch.generation,
        worker,
        0,
        engine::Body::Events { events, digests },
    )
}

/// Publishes `message` on job `id`'s event subject, as a worker does, and waits for the stream to take it.
async fn publish_event(js: &async_nats::jetstream::Context, id: i64, message: Vec<u8>) {
    js.publish(format!("reforco.events.{id}"), message.into())
        .await
        .unwrap()
        .await
        .unwrap();
}

#[tokio::test(flavor = "multi_thread")]
async fn a_locked_engine_refuses_strangers_and_forged_messages_change_nothing() {
    let _turn = ONE_AT_A_TIME.lock().await;
    // 128 KiB messages at most: a final evaluation with its trajectories goes through the files bucket.
    let Some(nats) = Nats::start_locked("max_payload: 131072") else {
        return;
    };

    // No credentials: refused at once, with a message that says so.
    let started = Instant::now();
    let dir = tempfile::tempdir().unwrap();
    let settings = reforco::web::Settings {
        addr: "127.0.0.1:0".parse().unwrap(),
        data_dir: dir.path().to_path_buf(),
        engine: Some(nats.url.clone()),
        sandbox_program: Some(common::reforco_bin()),
        ..Default::default()
    };
    let refused_start = reforco::web::Application::build(settings).await.err().expect("refused");
    assert!(refused_start.to_string().contains("credenciais"), "{refused_start}");
    assert!(started.elapsed() < Duration::from_secs(10), "said at once");

    let app = locked_web_node(&nats).await;
    let worker = Worker::start_as(&nats.url, "w1", "worker", WORKER_PASSWORD);
    workers_of(&app.client, &app.url, &["w1"]).await;

    // The mini-project's env, with its final evaluation and trajectories, through small messages.
    let oa = app
        .create(
            json!({"env": "ObstacleAvoid-v0", "hyperparameters": {"n_steps": 256}, "total_timesteps": 2048}),
            "ana",
        )
        .await;
    let done = app.wait_status(oa, &["finished", "failed"]).await;
    assert_eq!(done["status"], "finished", "{done}");
    assert!(
        done["final_evaluation_id"].is_i64(),
        "its final evaluation arrived: {done}"
    );
    let evaluations = app
        .client
        .get(format!("{}/api/jobs/{oa}/evaluations", app.url))
        .send()
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    assert!(
        evaluations.len() > 131_072,
        "the evaluation ({} bytes, trajectories included) is larger than one message",
        evaluations.len()
    );

    // A message sealed without the run's secret: ignored, and its sender refused work.
    let id = app.create(common::small(60_000), "bia").await;
    common::wait_steps(&app.client, &app.url, id, 2048).await;
    let stranger = intruder(&nats).await;
    pose_as_worker(&stranger, "falso", 64).await;
    let forged = sealed_as(
        "um segredo inventado",
        1,
        "falso",
        0,
        engine::Body::Ended {
            outcome: engine::Ended::Finished,
        },
    );
    let js = async_nats::jetstream::new(stranger.clone());
    publish_event(&js, id, forged).await;
    assert!(refused(&app, "falso").await.contains("selo inválido"));
    let done = app.wait_status(id, &["finished", "failed"]).await;
    assert_eq!(done["status"], "finished", "{done}");
    assert!(
        done["num_timesteps"].as_u64().unwrap() >= 60_000,
        "trained to its end: {done}"
    );

    // A worker that took a run and names a file outside the job's: nothing is written, the job
    // fails saying why, and the worker gets no more work.
    drop(worker);
    pose_as_worker(&stranger, "ladrao", 1).await;
    let id = app.create(common::small(4096), "caio").await;
    let (message, dispatch) = take_dispatch(&js, id).await;
    let escape = events_as(
        "ladrao",
        &dispatch,
        vec![reforco::jobs::JobEvent::Checkpoint {
            path: "../fora.safetensors".into(),
            num_timesteps: 256,
        }],
        &[("../fora.safetensors", b"")],
    );
    publish_event(&js, id, escape).await;
    let failed = app.wait_status(id, &["finished", "failed"]).await;
    assert_eq!(failed["status"], "failed", "{failed}");
    assert!(failed["error"].as_str().unwrap().contains("fora do lugar"), "{failed}");
    assert!(!app.dir.path().join("../fora.safetensors").exists());
    assert!(refused(&app, "ladrao").await.contains("fora do lugar"));
    let _ = message.ack().await;

    // A forged `claimed` for a classmate's run, sealed without its secret: ignored, its sender refused.
    pose_as_worker(&stranger, "ladrao2", 1).await;
    let id = app.create(common::small(4096), "dani").await;
    let (message, dispatch) = take_dispatch(&js, id).await;
    let claimed = sealed_as(
        "outro segredo inventado",
        dispatch.generation,
        "ladrao3",
        99,
        engine::Body::Claimed { host: "laptop".into() },
    );
    // Listed (and so shown to the instructor), with no slot to take work.
    pose_as_worker(&stranger, "ladrao3", 0).await;
    publish_event(&js, id, claimed).await;
    assert!(refused(&app, "ladrao3").await.contains("selo inválido"));

    // The run's holder announces a model, and the bucket holds other bytes under its name (its own,
    // or someone's who overwrote them): nothing is kept, the job fails, the holder is refused.
    let path = format!("models/job-{id}.safetensors");
    let files = js.get_object_store("reforco_files").await.unwrap();
    files
        .put(format!("c0/{path}").as_str(), &mut &b"um modelo forjado"[..])
        .await
        .unwrap();
    let model = events_as(
        "ladrao2",
        &dispatch,
        vec![reforco::jobs::JobEvent::Model {
            path: path.clone(),
            num_timesteps: 4096,
        }],
        &[(&path, b"o modelo que o treino salvou")],
    );
    publish_event(&js, id, model).await;
    let failed = app.wait_status(id, &["finished", "failed"]).await;
    assert_eq!(failed["status"], "failed", "{failed}");
    assert!(
        failed["error"].as_str().unwrap().contains("diferente do que anunciou"),
        "{failed}"
    );
    assert!(!app.dir.path().join(&path).exists(), "the forged model is not kept");
    let model = app.model(id).await;
    assert_eq!(model.status().as_u16(), 404, "no model to download");
    assert!(refused(&app, "ladrao2").await.contains("diferente do que anunciou"));
    let _ = message.ack().await;
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn a_worker_whose_messages_cannot_be_delivered_frees_its_slot_in_bound() {
    let _turn = ONE_AT_A_TIME.lock().await;
    // `mudo` is a worker that may not publish its runs' events.
    let mute = r#"authorization { users = [ { user: mudo, password: mudo, permissions: { publish: { deny: ["reforco.events.>"] } } } ] }"#;
    let Some(nats) = Nats::start_with_config(mute) else {
        return;
    };
    let app = web_node(&nats, |s| {
        s.engine_auth = engine::EngineAuth {
            user: Some("mudo".into()),
            password: Some("mudo".into()),
            ..Default::default()
        }
    })
    .await;
    let worker = Worker::start_as(&nats.url, "w1", "mudo", "mudo");
    workers_of(&app.client, &app.url, &["w1"]).await;
    let id = app.create(common::small(100_000), "ana").await;
    worker_of(&app, id).await;
    let took = Instant::now();
    wait_workers(&app.client, &app.url, "freeing the slot", |w| {
        w.iter()
            .any(|w| w["id"] == "w1" && w["jobs"].as_array().is_some_and(|j| j.is_empty()))
    })
    .await;
    let freed = took.elapsed();
    assert!(
        freed < engine::DELIVERY_BOUND + Duration::from_secs(10),
        "freed after {freed:?}"
    );
    assert!(worker.log().contains("goes back to the queue"), "{}", worker.log());
    app.shutdown().await;
}
