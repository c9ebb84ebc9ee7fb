//! The jobs API against the real server on an ephemeral port: create → run → finish with its
//! metrics; validation errors by field; queueing past the pool size; stop; per-owner limits; and
//! a shutdown that leaves a running job `interrupted` in the store.

use std::time::{Duration, Instant};

use reforco::web::{Application, Settings};
use serde_json::{json, Value};
use tokio::sync::oneshot;

struct App {
    url: String,
    dir: tempfile::TempDir,
    stop: oneshot::Sender<()>,
    server: tokio::task::JoinHandle<std::io::Result<()>>,
    client: reqwest::Client,
}

async fn spawn(workers: usize, dir: Option<tempfile::TempDir>) -> App {
    let dir = dir.unwrap_or_else(|| tempfile::tempdir().unwrap());
    let settings = Settings {
        addr: "127.0.0.1:0".parse().unwrap(),
        data_dir: dir.path().to_path_buf(),
        workers,
    };
    let app = Application::build(settings).await.unwrap();
    let url = app.url();
    let (stop, rx) = oneshot::channel::<()>();
    let server = tokio::spawn(app.run_until_stopped(async {
        let _ = rx.await;
    }));
    App {
        url,
        dir,
        stop,
        server,
        client: reqwest::Client::new(),
    }
}

impl App {
    async fn post(&self, path: &str, body: Value, user: &str) -> (u16, Value) {
        let r = self
            .client
            .post(format!("{}{path}", self.url))
            .header("x-reforco-user", user)
            .json(&body)
            .send()
            .await
            .unwrap();
        (r.status().as_u16(), r.json().await.unwrap())
    }
    async fn get(&self, path: &str) -> (u16, Value) {
        let r = self.client.get(format!("{}{path}", self.url)).send().await.unwrap();
        (r.status().as_u16(), r.json().await.unwrap())
    }
    async fn wait_status(&self, id: i64, want: &[&str]) -> Value {
        let start = Instant::now();
        loop {
            let (_, job) = self.get(&format!("/api/jobs/{id}")).await;
            if want.contains(&job["status"].as_str().unwrap()) {
                return job;
            }
            assert!(start.elapsed() < Duration::from_secs(60), "job {id} stuck: {job}");
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    }
    async fn shutdown(self) -> tempfile::TempDir {
        let _ = self.stop.send(());
        self.server.await.unwrap().unwrap();
        self.dir
    }
}

fn small(total: u64) -> Value {
    json!({"env": "CartPole-v1", "hyperparameters": {"n_steps": 256, "n_epochs": 2}, "total_timesteps": total, "seed": 3})
}

#[tokio::test(flavor = "multi_thread")]
async fn a_job_is_created_runs_and_keeps_its_metrics() {
    let app = spawn(1, None).await;
    let (status, job) = app.post("/api/jobs", small(2048), "ana").await;
    assert_eq!(status, 201, "{job}");
    assert_eq!(job["owner"], "ana");
    assert_eq!(job["env_id"], "CartPole-v1");
    assert_eq!(job["hyperparameters"]["n_steps"], 256);
    assert_eq!(job["hyperparameters"]["seed"], 3);
    let id = job["id"].as_i64().unwrap();
    let done = app.wait_status(id, &["finished"]).await;
    assert_eq!(done["num_timesteps"], 2048);
    // The writer batches every 0.25 s; give it a moment after the status.
    tokio::time::sleep(Duration::from_millis(400)).await;
    let (_, m) = app.get(&format!("/api/jobs/{id}/metrics")).await;
    assert_eq!(m["progress"].as_array().unwrap().len(), 8, "{m}");
    assert!(m["progress"][7]["record"]["rollout/ep_rew_mean"].is_number());
    assert!(!m["episodes"].as_array().unwrap().is_empty());
    let (_, page) = app.get(&format!("/api/jobs/{id}/metrics?since=6")).await;
    assert_eq!(page["progress"].as_array().unwrap().len(), 2, "paged with ?since=");
    let (_, all) = app.get("/api/jobs").await;
    assert_eq!(all.as_array().unwrap().len(), 1);
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn bad_fields_are_refused_by_name() {
    let app = spawn(1, None).await;
    let cases = [
        (json!({"env": "Nope-v0"}), 404, "unknown_env", None),
        (
            json!({"env": "CartPole-v1", "hyperparameters": {"gamma": 1.5}}),
            422,
            "invalid_hyperparameter",
            Some("gamma"),
        ),
        (
            json!({"env": "CartPole-v1", "hyperparameters": {"batch_size": 99999}}),
            422,
            "invalid_hyperparameter",
            Some("batch_size"),
        ),
        (
            json!({"env": "CartPole-v1", "preset": "fast"}),
            422,
            "invalid_hyperparameter",
            Some("preset"),
        ),
        (
            json!({"env": "CartPole-v1", "n_envs": 0}),
            422,
            "invalid_hyperparameter",
            Some("n_envs"),
        ),
        (
            json!({"env": "CartPole-v1", "total_timesteps": 0}),
            422,
            "invalid_total_timesteps",
            Some("total_timesteps"),
        ),
        (
            json!({"env": "CartPole-v1", "total_timesteps": 10_000_000_000u64}),
            422,
            "limit_timesteps",
            Some("total_timesteps"),
        ),
        (json!({"env": "CartPole-v1", "timesteps": 5}), 400, "invalid_json", None),
        (json!({"env": 5}), 400, "invalid_json", None),
    ];
    for (body, status, code, field) in cases {
        let (s, e) = app.post("/api/jobs", body.clone(), "ana").await;
        assert_eq!(s, status, "{body} → {e}");
        assert_eq!(e["error"]["code"], code, "{body} → {e}");
        assert!(!e["error"]["message"].as_str().unwrap().is_empty());
        if let Some(f) = field {
            assert_eq!(e["error"]["field"], f, "{body} → {e}");
        }
    }
    let (s, e) = app.get("/api/jobs/999").await;
    assert_eq!((s, e["error"]["code"].as_str().unwrap()), (404, "job_not_found"));
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn jobs_queue_past_the_pool_stop_and_respect_owner_limits() {
    let app = spawn(1, None).await;
    let long = small(1_000_000);
    let (_, a) = app.post("/api/jobs", long.clone(), "ana").await;
    let (_, b) = app.post("/api/jobs", long.clone(), "ana").await;
    let (_, c) = app.post("/api/jobs", long.clone(), "ana").await;
    let (ida, idb) = (a["id"].as_i64().unwrap(), b["id"].as_i64().unwrap());
    app.wait_status(ida, &["running"]).await;
    let (_, b_now) = app.get(&format!("/api/jobs/{idb}")).await;
    assert_eq!(b_now["status"], "queued");
    assert_eq!(b_now["queue_position"], 0);
    let (_, c_now) = app.get(&format!("/api/jobs/{}", c["id"])).await;
    assert_eq!(c_now["queue_position"], 1);

    let (s, e) = app.post("/api/jobs", long.clone(), "ana").await;
    assert_eq!(
        (s, e["error"]["code"].as_str().unwrap()),
        (429, "limit_owner_jobs"),
        "{e}"
    );
    let (s, _) = app.post("/api/jobs", small(1000), "bia").await;
    assert_eq!(s, 201, "another owner is not limited by ana's jobs");

    let t = Instant::now();
    let (s, _) = app.post(&format!("/api/jobs/{ida}/stop"), json!({}), "ana").await;
    assert_eq!(s, 200);
    app.wait_status(ida, &["stopped"]).await;
    assert!(t.elapsed() < Duration::from_secs(2), "stop took {:?}", t.elapsed());
    let (s, e) = app.post(&format!("/api/jobs/{ida}/stop"), json!({}), "ana").await;
    assert_eq!((s, e["error"]["code"].as_str().unwrap()), (409, "job_not_active"));
    app.wait_status(idb, &["running"]).await;
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn shutdown_leaves_running_jobs_interrupted_and_a_restart_keeps_them() {
    let app = spawn(1, None).await;
    let (_, a) = app.post("/api/jobs", small(1_000_000), "ana").await;
    let (_, queued) = app.post("/api/jobs", small(1_000_000), "ana").await;
    let id = a["id"].as_i64().unwrap();
    app.wait_status(id, &["running"]).await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    let dir = app.shutdown().await;
    let again = spawn(1, Some(dir)).await;
    let (_, job) = again.get(&format!("/api/jobs/{id}")).await;
    assert_eq!(job["status"], "interrupted", "{job}");
    assert!(job["num_timesteps"].as_u64().unwrap() > 0);
    let (_, waiting) = again.get(&format!("/api/jobs/{}", queued["id"])).await;
    assert_eq!(
        waiting["status"], "interrupted",
        "a job left in the queue is not lost: {waiting}"
    );
    again.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn after_a_crash_jobs_left_running_or_queued_come_back_interrupted() {
    // A data dir as a killed server leaves it: one job running, one queued, no clean shutdown.
    let dir = tempfile::tempdir().unwrap();
    {
        let store = reforco::store::Store::open(dir.path()).unwrap();
        let new = reforco::store::NewJob {
            owner: "ana".into(),
            env_id: "CartPole-v1".into(),
            preset: None,
            hyperparameters: Default::default(),
            total_timesteps: 1000,
        };
        let running = store.create_job(&new).unwrap();
        store
            .set_status(running.id, reforco::store::JobStatus::Running, None)
            .unwrap();
        store.create_job(&new).unwrap();
    }
    let app = spawn(1, Some(dir)).await;
    let (_, jobs) = app.get("/api/jobs").await;
    let statuses: Vec<&str> = jobs
        .as_array()
        .unwrap()
        .iter()
        .map(|j| j["status"].as_str().unwrap())
        .collect();
    assert_eq!(statuses, vec!["interrupted", "interrupted"]);
    app.shutdown().await;
}
