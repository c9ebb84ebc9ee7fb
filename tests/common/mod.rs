//! The server as the black-box tests see it: started in-process on an ephemeral port with its own
//! data directory, driven over HTTP and websockets.
#![allow(dead_code)] // each test binary uses its own part of this module

pub mod browser;

use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use futures_util::StreamExt;
use reforco::web::{Application, Settings};
use serde_json::{json, Value};
use tokio::sync::oneshot;
use tokio_tungstenite::tungstenite::Message;

pub struct App {
    pub url: String,
    pub dir: tempfile::TempDir,
    stop: oneshot::Sender<()>,
    server: tokio::task::JoinHandle<std::io::Result<()>>,
    pub client: reqwest::Client,
}

pub type Ws = tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>;

/// Starts a server with `workers` worker threads on `dir` (a fresh one when `None`).
pub async fn spawn(workers: usize, dir: Option<tempfile::TempDir>) -> App {
    let dir = dir.unwrap_or_else(|| tempfile::tempdir().unwrap());
    let settings = Settings {
        addr: "127.0.0.1:0".parse().unwrap(),
        data_dir: dir.path().to_path_buf(),
        workers,
        ..Default::default()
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

/// A small CartPole job: 256-step rollouts, 2 epochs.
pub fn small(total: u64) -> Value {
    json!({"env": "CartPole-v1", "hyperparameters": {"n_steps": 256, "n_epochs": 2}, "total_timesteps": total, "seed": 3})
}

impl App {
    pub async fn post(&self, path: &str, body: Value, user: &str) -> (u16, Value) {
        let r = self
            .client
            .post(format!("{}{path}", self.url))
            .header(
                "x-reforco-user",
                reqwest::header::HeaderValue::from_bytes(user.as_bytes()).unwrap(),
            )
            .json(&body)
            .send()
            .await
            .unwrap();
        (r.status().as_u16(), r.json().await.unwrap())
    }

    /// `GET path` as `user` (`X-Reforco-User`).
    pub async fn get_as(&self, path: &str, user: &str) -> (u16, Value) {
        let r = self
            .client
            .get(format!("{}{path}", self.url))
            .header("x-reforco-user", user)
            .send()
            .await
            .unwrap();
        (r.status().as_u16(), r.json().await.unwrap())
    }

    pub async fn get(&self, path: &str) -> (u16, Value) {
        let r = self.client.get(format!("{}{path}", self.url)).send().await.unwrap();
        (r.status().as_u16(), r.json().await.unwrap())
    }

    /// The jobs `GET /api/jobs?{query}` lists (its first page).
    pub async fn jobs(&self, query: &str) -> Vec<Value> {
        let (status, page) = self.get(&format!("/api/jobs?{query}")).await;
        assert_eq!(status, 200, "{page}");
        page["jobs"].as_array().unwrap().clone()
    }

    /// `DELETE path`; the status.
    pub async fn delete(&self, path: &str) -> u16 {
        let r = self.client.delete(format!("{}{path}", self.url)).send().await.unwrap();
        r.status().as_u16()
    }

    /// Creates a job and returns its id.
    pub async fn create(&self, body: Value, user: &str) -> i64 {
        let (status, job) = self.post("/api/jobs", body, user).await;
        assert_eq!(status, 201, "{job}");
        job["id"].as_i64().unwrap()
    }

    pub async fn wait_status(&self, id: i64, want: &[&str]) -> Value {
        wait_status(&self.client, &self.url, id, want).await
    }

    /// Opens the job's websocket.
    pub async fn ws(&self, id: i64) -> Ws {
        let url = format!("{}/api/jobs/{id}/ws", self.url.replacen("http", "ws", 1));
        tokio_tungstenite::connect_async(url).await.unwrap().0
    }

    pub async fn shutdown(self) -> tempfile::TempDir {
        let _ = self.stop.send(());
        self.server.await.unwrap().unwrap();
        self.dir
    }
}

/// Polls `GET /api/jobs/{id}` until its status is one of `want` (a minute at most).
pub async fn wait_status(client: &reqwest::Client, url: &str, id: i64, want: &[&str]) -> Value {
    let start = Instant::now();
    loop {
        let job: Value = client
            .get(format!("{url}/api/jobs/{id}"))
            .send()
            .await
            .unwrap()
            .json()
            .await
            .unwrap();
        if want.contains(&job["status"].as_str().unwrap_or("")) {
            return job;
        }
        assert!(start.elapsed() < Duration::from_secs(60), "job {id} stuck: {job}");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

/// Reads the websocket's JSON messages until the server closes it (a minute at most).
pub async fn read_all(ws: &mut Ws) -> Vec<Value> {
    let mut out = Vec::new();
    let deadline = Instant::now() + Duration::from_secs(60);
    while let Ok(Some(msg)) = tokio::time::timeout(deadline.saturating_duration_since(Instant::now()), ws.next()).await
    {
        match msg.unwrap() {
            Message::Text(t) => out.push(serde_json::from_str(&t).unwrap()),
            Message::Close(_) => break,
            _ => {}
        }
    }
    out
}

/// The step counts of the `progress` records of `messages` (or of a metrics page's `progress`).
pub fn progress_steps(messages: &[Value]) -> Vec<u64> {
    messages
        .iter()
        .filter(|m| m["type"] == "progress" || m.get("iteration").is_some())
        .map(|m| m["record"]["time/total_timesteps"].as_f64().unwrap() as u64)
        .collect()
}

/// The next JSON text message of the websocket (ten seconds at most).
pub async fn next_json(ws: &mut Ws) -> Value {
    loop {
        let msg = tokio::time::timeout(Duration::from_secs(10), ws.next())
            .await
            .expect("a message within 10 s")
            .expect("the socket is open")
            .unwrap();
        if let Message::Text(t) = msg {
            return serde_json::from_str(&t).unwrap();
        }
    }
}

/// A `reforco serve` process (the real binary, as a student starts it) on an ephemeral port.
pub struct ServerProcess {
    pub child: Child,
    pub url: String,
}

/// Starts `bin serve` with `workers` workers on `data_dir` and reads its URL from its first line.
pub fn start_process(bin: &Path, data_dir: &Path, workers: usize) -> ServerProcess {
    let mut child = Command::new(bin)
        .args([
            "serve",
            "--addr",
            "127.0.0.1:0",
            "--workers",
            &workers.to_string(),
            "--data-dir",
        ])
        .arg(data_dir)
        .env("RUST_LOG", "warn")
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .unwrap_or_else(|e| panic!("cannot start {}: {e}", bin.display()));
    let mut line = String::new();
    BufReader::new(child.stdout.take().unwrap())
        .read_line(&mut line)
        .unwrap();
    let url = line
        .split_whitespace()
        .find(|w| w.starts_with("http://"))
        .unwrap_or_else(|| panic!("no URL in {line:?}"))
        .to_string();
    ServerProcess { child, url }
}
