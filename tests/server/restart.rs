//! Crash recovery of the whole server: `reforco serve` is killed with SIGKILL mid-training and
//! started again on the same data directory. The running job resumes by itself from its last
//! checkpoint with a continuous curve, and the one that was queued behind it keeps its place and
//! runs after it; a finished job and its metrics are unchanged; no file is left without its row,
//! nor a row without its file.

use crate::common;

use std::path::Path;
use std::time::Duration;

use serde_json::{json, Value};

struct Server {
    child: std::process::Child,
    url: String,
    client: reqwest::Client,
}

/// Starts the server on `data_dir`, signed in as the student whose API token is `token` (joining the open
/// class the first time: the token survives the restart, as the student's work does).
async fn start(data_dir: &Path, token: &mut Option<String>) -> Server {
    start_with(data_dir, token, 1).await
}

async fn start_with(data_dir: &Path, token: &mut Option<String>, workers: usize) -> Server {
    let p = common::start_process(Path::new(env!("CARGO_BIN_EXE_reforco")), data_dir, workers);
    if token.is_none() {
        *token = Some(common::join(&p.url, "ana").await.token);
    }
    Server {
        client: common::bearer_client(token.as_deref().unwrap()),
        child: p.child,
        url: p.url,
    }
}

impl Server {
    async fn get(&self, path: &str) -> Value {
        let r = self.client.get(format!("{}{path}", self.url)).send().await.unwrap();
        r.json().await.unwrap()
    }
    async fn post(&self, path: &str, body: Value) -> (u16, Value) {
        let r = self
            .client
            .post(format!("{}{path}", self.url))
            .json(&body)
            .send()
            .await
            .unwrap();
        (r.status().as_u16(), r.json().await.unwrap())
    }
    async fn wait_status(&self, id: i64, want: &[&str]) -> Value {
        common::wait_status(&self.client, &self.url, id, want).await
    }
    fn kill(mut self) {
        self.child.kill().unwrap(); // SIGKILL: no shutdown, no last checkpoint
        self.child.wait().unwrap();
    }
    /// SIGTERM, as a service manager stops it: a clean shutdown.
    fn terminate(mut self) {
        // SAFETY: a signal to our own child.
        unsafe { libc::kill(self.child.id() as i32, libc::SIGTERM) };
        assert!(self.child.wait().unwrap().success(), "a clean exit");
    }
}

#[tokio::test(flavor = "multi_thread")]
async fn after_a_clean_stop_the_running_and_queued_jobs_come_back_and_finish() {
    let dir = tempfile::tempdir().unwrap();
    let mut token = None;
    let server = start_with(dir.path(), &mut token, 2).await;
    let total = 300_000;
    let mut running = Vec::new();
    for _ in 0..2 {
        let (_, job) = server.post("/api/jobs", common::small(total)).await;
        running.push(job["id"].as_i64().unwrap());
    }
    let (_, queued) = server.post("/api/jobs", common::small(4096)).await;
    let queued = queued["id"].as_i64().unwrap();
    for id in &running {
        common::wait_steps(&server.client, &server.url, *id, 20_000).await;
    }
    assert_eq!(server.get(&format!("/api/jobs/{queued}")).await["status"], "queued");
    server.terminate();

    let server = start_with(dir.path(), &mut token, 2).await;
    for id in &running {
        let job = server.get(&format!("/api/jobs/{id}")).await;
        assert!(
            ["queued", "running"].contains(&job["status"].as_str().unwrap()),
            "back by itself: {job}"
        );
    }
    let behind = server.get(&format!("/api/jobs/{queued}")).await;
    assert_eq!(
        (behind["status"].as_str(), behind["queue_position"].as_u64()),
        (Some("queued"), Some(0)),
        "the queued job keeps its place behind the two: {behind}"
    );
    for id in running.iter().chain([&queued]) {
        let job = server
            .wait_status(*id, &["finished", "failed", "stopped", "interrupted"])
            .await;
        assert_eq!(job["status"], "finished", "{job}");
        // Settled: the store writer batches.
        tokio::time::sleep(Duration::from_millis(300)).await;
        let steps = common::stored_curve(&server.client, &server.url, *id).await;
        // The stop's checkpoint may fall inside a rollout: the resumed run's records go on from it.
        match steps.windows(2).find(|w| w[1] - w[0] != 256) {
            Some(w) => common::assert_resumed_at(&steps, w[1] - 256, w[1] - 256),
            None => assert!(
                steps.iter().enumerate().all(|(i, s)| *s == 256 * (i as u64 + 1)),
                "a continuous curve for job {id}: {steps:?}"
            ),
        }
        assert!(
            steps
                .last()
                .is_some_and(|&s| s >= job["total_timesteps"].as_u64().unwrap()),
            "{steps:?}"
        );
    }
    server.kill();
}

#[tokio::test(flavor = "multi_thread")]
async fn after_kill_9_finished_jobs_are_intact_and_the_running_one_resumes() {
    let dir = tempfile::tempdir().unwrap();
    let mut token = None;
    let server = start(dir.path(), &mut token).await;
    let (_, done) = server.post("/api/jobs", common::small(4096)).await;
    let done_id = done["id"].as_i64().unwrap();
    server.wait_status(done_id, &["finished"]).await;
    tokio::time::sleep(Duration::from_millis(500)).await;
    let done_before = server.get(&format!("/api/jobs/{done_id}")).await;
    let done_metrics = server.get(&format!("/api/jobs/{done_id}/metrics?limit=10000")).await;

    // 10 checkpoints over 1M steps: one every 100k; wait for the first two to be on disk.
    let (_, long) = server.post("/api/jobs", common::small(1_000_000)).await;
    let id = long["id"].as_i64().unwrap();
    let deadline = std::time::Instant::now() + Duration::from_secs(60);
    loop {
        let c = server.get(&format!("/api/jobs/{id}/checkpoints")).await;
        if c["checkpoints"].as_array().is_some_and(|c| c.len() >= 2) {
            break;
        }
        assert!(std::time::Instant::now() < deadline, "no checkpoints: {c}");
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    let (_, waiting) = server.post("/api/jobs", common::small(4096)).await;
    let waiting = waiting["id"].as_i64().unwrap();
    assert_eq!(server.get(&format!("/api/jobs/{waiting}")).await["status"], "queued");
    server.kill();

    let server = start(dir.path(), &mut token).await;
    let job = server.get(&format!("/api/jobs/{id}")).await;
    assert!(
        ["queued", "running"].contains(&job["status"].as_str().unwrap()),
        "resumed by itself: {job}"
    );
    let behind = server.get(&format!("/api/jobs/{waiting}")).await;
    assert_eq!(
        (behind["status"].as_str(), behind["queue_position"].as_u64()),
        (Some("queued"), Some(0)),
        "the queued job keeps its place, behind the one that was running: {behind}"
    );
    assert_eq!(
        server.get(&format!("/api/jobs/{done_id}")).await,
        done_before,
        "the finished job is unchanged"
    );
    assert_eq!(
        server.get(&format!("/api/jobs/{done_id}/metrics?limit=10000")).await,
        done_metrics,
        "and so are its metrics"
    );
    let ckpts = server.get(&format!("/api/jobs/{id}/checkpoints")).await;
    let ckpt = ckpts["checkpoints"].as_array().unwrap().last().unwrap()["num_timesteps"]
        .as_u64()
        .unwrap();

    server.wait_status(id, &["running"]).await;
    let deadline = std::time::Instant::now() + Duration::from_secs(60);
    let steps = loop {
        let m = server.get(&format!("/api/jobs/{id}/metrics?limit=10000")).await;
        let steps = common::progress_steps(m["progress"].as_array().unwrap());
        if steps.iter().filter(|&&s| s > ckpt).count() >= 5 {
            break steps;
        }
        assert!(
            std::time::Instant::now() < deadline,
            "the resumed job makes no progress"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    };
    // Checkpoints fall on rollout boundaries here, so the curve is one record per rollout from
    // the start, through the checkpoint, with nothing the killed run did after it.
    for (i, s) in steps.iter().enumerate() {
        assert_eq!(*s, 256 * (i as u64 + 1), "a continuous curve: {steps:?}");
    }
    let (s, _) = server.post(&format!("/api/jobs/{id}/stop"), json!({})).await;
    assert_eq!(s, 200);
    server.wait_status(id, &["stopped"]).await;
    assert_eq!(
        server.wait_status(waiting, &["finished", "failed"]).await["status"],
        "finished"
    );
    tokio::time::sleep(Duration::from_millis(400)).await;
    server.kill();

    let store = reforco::store::Store::open(dir.path()).unwrap();
    let orphans = store.scan_orphans().unwrap();
    assert!(
        orphans.is_empty(),
        "no file without its row, no row without its file: {orphans:?}"
    );
}
