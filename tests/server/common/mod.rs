//! The server as the black-box tests see it: started in-process on an ephemeral port with its own
//! data directory, driven over HTTP and websockets.
#![allow(dead_code)] // each test binary uses its own part of this module

pub mod browser;
pub mod engine;
pub mod hostile;
pub mod schema;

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
    /// The instructor's client (bearer token): it reads every student's jobs, so a test can watch
    /// any job; acting on one (creating, stopping, deleting) goes through a student.
    pub client: reqwest::Client,
    /// Each student, by display name: students join the default class on first use.
    tokens: std::sync::Mutex<std::collections::HashMap<String, Joined>>,
}

/// The instructor token every test server is started with.
pub const INSTRUCTOR_TOKEN: &str = "instrutor-de-teste-0123456789";

/// A student as the tests hold them.
#[derive(Clone, Debug)]
pub struct Joined {
    /// Their API token.
    pub token: String,
    pub id: i64,
    /// The session cookies of the join, `(name, value)`.
    pub cookies: Vec<(String, String)>,
    /// What signs the student in on another device (a browser, in the tests).
    pub resume_code: String,
}

/// `cookies` as one `Cookie` header, as a browser sends them.
pub fn cookie_header(cookies: &[(String, String)]) -> String {
    cookies
        .iter()
        .map(|(k, v)| format!("{k}={v}"))
        .collect::<Vec<_>>()
        .join("; ")
}

/// Joins the default class as `name` and creates an API token.
pub async fn join(url: &str, name: &str) -> Joined {
    match join_from(url, None, name, "ABERTA").await {
        Ok(joined) => joined,
        Err((status, body)) => panic!("joining as {name}: {status} {body}"),
    }
}

/// Joins class `class_code` as `name` from the local address `from` (any of 127.0.0.0/8; the
/// default one when `None`) and creates an API token; the status and body of a refused join.
pub async fn join_from(
    url: &str,
    from: Option<std::net::IpAddr>,
    name: &str,
    class_code: &str,
) -> Result<Joined, (u16, Value)> {
    let client = reqwest::Client::builder().local_address(from).build().unwrap();
    let r = client
        .post(format!("{url}/api/students"))
        .json(&json!({"display_name": name, "class_code": class_code}))
        .send()
        .await
        .unwrap();
    if r.status().as_u16() != 201 {
        return Err((r.status().as_u16(), r.json().await.unwrap()));
    }
    let cookies: Vec<String> = r
        .headers()
        .get_all("set-cookie")
        .iter()
        .map(|v| v.to_str().unwrap().split(';').next().unwrap().to_string())
        .collect();
    let joined: Value = r.json().await.unwrap();
    let id = joined["student"]["id"].as_i64().unwrap();
    let csrf = cookies
        .iter()
        .find_map(|c| c.strip_prefix("reforco_csrf="))
        .unwrap()
        .to_string();
    let r = client
        .post(format!("{url}/api/me/tokens"))
        .header("cookie", cookies.join("; "))
        .header("x-csrf-token", csrf)
        .json(&json!({"label": "testes"}))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 201);
    let body: Value = r.json().await.unwrap();
    Ok(Joined {
        token: body["token"].as_str().unwrap().to_string(),
        resume_code: joined["resume_code"].as_str().unwrap().to_string(),
        id,
        cookies: cookies
            .iter()
            .filter_map(|c| c.split_once('='))
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect(),
    })
}

/// A client that sends `Authorization: Bearer <token>` with every request.
pub fn bearer_client(token: &str) -> reqwest::Client {
    let mut headers = reqwest::header::HeaderMap::new();
    headers.insert(
        reqwest::header::AUTHORIZATION,
        format!("Bearer {token}").parse().unwrap(),
    );
    reqwest::Client::builder().default_headers(headers).build().unwrap()
}

pub type Ws = tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>;

/// Starts a server with `workers` worker threads on `dir` (a fresh one when `None`).
pub async fn spawn(workers: usize, dir: Option<tempfile::TempDir>) -> App {
    spawn_with(workers, dir, |_| {}).await
}

/// As [`spawn`], with the settings `adjust` changes.
pub async fn spawn_with(workers: usize, dir: Option<tempfile::TempDir>, adjust: impl FnOnce(&mut Settings)) -> App {
    let dir = dir.unwrap_or_else(|| tempfile::tempdir().unwrap());
    let mut settings = Settings {
        addr: "127.0.0.1:0".parse().unwrap(),
        data_dir: dir.path().to_path_buf(),
        workers,
        instructor_token: Some(INSTRUCTOR_TOKEN.to_string()),
        sandbox_program: Some(reforco_bin()),
        ..Default::default()
    };
    // Each test server has its own data dir: a small reserve spares the disk 16 MiB per test.
    settings.disk.reserve_bytes = 1 << 20;
    adjust(&mut settings);
    let app = Application::build(settings).await.unwrap();
    let url = app.url();
    let (stop, rx) = oneshot::channel::<()>();
    let server = tokio::spawn(app.run_until_stopped(async {
        let _ = rx.await;
    }));
    App {
        client: bearer_client(INSTRUCTOR_TOKEN),
        tokens: std::sync::Mutex::default(),
        url,
        dir,
        stop,
        server,
    }
}

/// A small CartPole job: 256-step rollouts, 2 epochs.
pub fn small(total: u64) -> Value {
    json!({"env": "CartPole-v1", "hyperparameters": {"n_steps": 256, "n_epochs": 2}, "total_timesteps": total, "seed": 3})
}

impl App {
    /// A stopped job's `num_timesteps` and the steps of the checkpoint its stop took (which also
    /// counts the rollout it was collecting, as SB3's `num_timesteps` does). The store writer
    /// records that checkpoint a moment after the status.
    pub async fn stop_checkpoint(&self, id: i64, stopped: &Value) -> (u64, u64) {
        let at_stop = stopped["num_timesteps"].as_u64().unwrap();
        let start = Instant::now();
        let ckpt = loop {
            let (_, ckpts) = self.get(&format!("/api/jobs/{id}/checkpoints")).await;
            let last = ckpts["checkpoints"].as_array().unwrap().last().cloned();
            match last.and_then(|c| c["num_timesteps"].as_u64()) {
                Some(steps) if steps >= at_stop => break steps,
                _ => assert!(start.elapsed() < Duration::from_secs(10), "no stop checkpoint: {ckpts}"),
            }
            tokio::time::sleep(Duration::from_millis(50)).await;
        };
        assert!(
            (at_stop..=at_stop + 256).contains(&ckpt),
            "stopping checkpoints where it stopped: {ckpt} vs {at_stop}"
        );
        (at_stop, ckpt)
    }

    /// Job `id`'s stored curve once it has settled (the store writer batches: two reads a moment
    /// apart agree).
    pub async fn settled_curve(&self, id: i64) -> Vec<u64> {
        let mut seen = None;
        loop {
            let steps = stored_curve(&self.client, &self.url, id).await;
            if seen.as_ref() == Some(&steps) {
                return steps;
            }
            seen = Some(steps);
            tokio::time::sleep(Duration::from_millis(250)).await;
        }
    }

    /// The API token of student `user` (joining the default class the first time).
    pub async fn token(&self, user: &str) -> String {
        self.student(user).await.token
    }

    /// The id of student `user`, as the `owner` of their jobs shows it.
    pub async fn student_id(&self, user: &str) -> i64 {
        self.student(user).await.id
    }

    /// Student `user` (joining the default class the first time).
    pub async fn student(&self, user: &str) -> Joined {
        if let Some(t) = self.tokens.lock().unwrap().get(user) {
            return t.clone();
        }
        let joined = join(&self.url, user).await;
        self.tokens
            .lock()
            .unwrap()
            .entry(user.to_string())
            .or_insert(joined)
            .clone()
    }

    /// A client signed in as student `user`.
    pub async fn client_as(&self, user: &str) -> reqwest::Client {
        bearer_client(&self.token(user).await)
    }

    /// `POST path` with a JSON body as student `user`.
    pub async fn post(&self, path: &str, body: Value, user: &str) -> (u16, Value) {
        let r = self
            .client
            .post(format!("{}{path}", self.url))
            .bearer_auth(self.token(user).await)
            .json(&body)
            .send()
            .await
            .unwrap();
        (r.status().as_u16(), r.json().await.unwrap())
    }

    /// `GET path` as student `user`.
    pub async fn get_as(&self, path: &str, user: &str) -> (u16, Value) {
        let r = self
            .client
            .get(format!("{}{path}", self.url))
            .bearer_auth(self.token(user).await)
            .send()
            .await
            .unwrap();
        (r.status().as_u16(), r.json().await.unwrap())
    }

    /// `path` with the instructor's token: the status and the body as text.
    pub async fn instructor(&self, method: reqwest::Method, path: &str, body: Option<Value>) -> (u16, String) {
        let mut r = self
            .client
            .request(method, format!("{}{path}", self.url))
            .bearer_auth(INSTRUCTOR_TOKEN);
        if let Some(b) = body {
            r = r.json(&b);
        }
        let r = r.send().await.unwrap();
        (r.status().as_u16(), r.text().await.unwrap())
    }

    /// `GET /api/jobs/{id}/model` with the app's client: the response, to read its status or bytes.
    pub async fn model(&self, id: i64) -> reqwest::Response {
        self.client
            .get(format!("{}/api/jobs/{id}/model", self.url))
            .send()
            .await
            .unwrap()
    }

    pub async fn get(&self, path: &str) -> (u16, Value) {
        let r = self.client.get(format!("{}{path}", self.url)).send().await.unwrap();
        (r.status().as_u16(), r.json().await.unwrap())
    }

    /// The jobs `GET /api/jobs?{query}` lists (its first page) to the instructor: everyone's, or with
    /// `owner=<name>` in the query, that student's.
    pub async fn jobs(&self, query: &str) -> Vec<Value> {
        let mut parts = Vec::new();
        for part in query.split('&').filter(|p| !p.is_empty()) {
            match part.strip_prefix("owner=") {
                Some(name) => parts.push(format!("student={}", self.student_id(name).await)),
                None => parts.push(part.to_string()),
            }
        }
        let (status, page) = self.get(&format!("/api/jobs?{}", parts.join("&"))).await;
        assert_eq!(status, 200, "{page}");
        page["jobs"].as_array().unwrap().clone()
    }

    /// `DELETE path` as student `user`; the status.
    pub async fn delete_as(&self, path: &str, user: &str) -> u16 {
        let r = self
            .client
            .delete(format!("{}{path}", self.url))
            .bearer_auth(self.token(user).await)
            .send()
            .await
            .unwrap();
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

    /// Opens the job's websocket as the instructor (who may watch any job).
    pub async fn ws(&self, id: i64) -> Ws {
        self.ws_with_token(id, INSTRUCTOR_TOKEN).await.unwrap()
    }

    /// Opens the job's websocket as student `user`.
    pub async fn try_ws(&self, id: i64, user: &str) -> Result<Ws, tokio_tungstenite::tungstenite::Error> {
        self.ws_with_token(id, &self.token(user).await).await
    }

    async fn ws_with_token(&self, id: i64, token: &str) -> Result<Ws, tokio_tungstenite::tungstenite::Error> {
        use tokio_tungstenite::tungstenite::client::IntoClientRequest;
        let url = format!("{}/api/jobs/{id}/ws", self.url.replacen("http", "ws", 1));
        let mut request = url.into_client_request().unwrap();
        request
            .headers_mut()
            .insert("authorization", format!("Bearer {token}").parse().unwrap());
        tokio_tungstenite::connect_async(request).await.map(|(ws, _)| ws)
    }

    pub async fn shutdown(self) -> tempfile::TempDir {
        let _ = self.stop.send(());
        self.server.await.unwrap().unwrap();
        self.dir
    }
}

/// `GET url`'s JSON body, whatever the status.
pub async fn get_json(client: &reqwest::Client, url: &str) -> Value {
    client.get(url).send().await.unwrap().json().await.unwrap()
}

/// Job `id`'s stored curve now: its progress records' step counts.
pub async fn stored_curve(client: &reqwest::Client, url: &str, id: i64) -> Vec<u64> {
    let m = get_json(client, &format!("{url}/api/jobs/{id}/metrics?limit=10000")).await;
    progress_steps(m["progress"].as_array().unwrap())
}

/// Polls `GET /api/jobs/{id}` until the job has trained at least `steps` steps (a minute at most).
pub async fn wait_steps(client: &reqwest::Client, url: &str, id: i64, steps: u64) {
    let start = Instant::now();
    loop {
        let job = get_json(client, &format!("{url}/api/jobs/{id}")).await;
        if job["num_timesteps"].as_u64().unwrap_or(0) >= steps {
            return;
        }
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "job {id} never reached {steps}: {job}"
        );
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
}

/// Polls `GET /api/jobs/{id}` until its status is one of `want` (a minute at most).
pub async fn wait_status(client: &reqwest::Client, url: &str, id: i64, want: &[&str]) -> Value {
    let start = Instant::now();
    loop {
        let job = get_json(client, &format!("{url}/api/jobs/{id}")).await;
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
/// A curve stopped at `at_stop` (the job's `num_timesteps`), checkpointed at `ckpt` and resumed:
/// one record per 256-step update up to the stop, then on from the checkpoint, no gap, no fork.
pub fn assert_resumed_at(steps: &[u64], at_stop: u64, ckpt: u64) {
    let (before, after): (Vec<u64>, Vec<u64>) = steps.iter().partition(|&&s| s <= ckpt);
    // A stop that lands after a rollout is collected but before its update is recorded has one
    // record fewer than `at_stop` rollouts.
    assert_eq!(
        before,
        (1..=before.len() as u64).map(|i| 256 * i).collect::<Vec<_>>(),
        "the first run's curve is kept"
    );
    assert!(
        before.last().is_some_and(|&last| last + 256 >= at_stop),
        "up to where it stopped: {before:?}, {at_stop}"
    );
    assert!(!after.is_empty(), "the resumed run adds to it: {steps:?}");
    for (i, s) in after.iter().enumerate() {
        assert_eq!(
            *s,
            ckpt + 256 * (i as u64 + 1),
            "and goes on from the checkpoint, no gap, no fork: {steps:?}"
        );
    }
}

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
    start_process_with(bin, data_dir, workers, &[])
}

/// The `reforco` binary: Cargo's for a test; for a benchmark (an example, which Cargo tells
/// nothing), the one beside the examples' directory (`target/release/reforco`).
pub fn reforco_bin() -> std::path::PathBuf {
    match option_env!("CARGO_BIN_EXE_reforco") {
        Some(bin) => bin.into(),
        None => {
            let exe = std::env::current_exe().unwrap();
            let bin = exe.parent().and_then(Path::parent).unwrap().join("reforco");
            assert!(
                bin.exists(),
                "{} is missing: cargo build --release first",
                bin.display()
            );
            bin
        }
    }
}

/// As [`start_process`], with more flags.
pub fn start_process_with(bin: &Path, data_dir: &Path, workers: usize, flags: &[&str]) -> ServerProcess {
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
        .args(flags)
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

/// A TCP connection to `server` from the local address `from` (any of 127.0.0.0/8 is this machine, so
/// a test or a benchmark can stand in for many clients, each under its own per-address cap).
pub async fn connect_from(
    from: std::net::IpAddr,
    server: std::net::SocketAddr,
) -> std::io::Result<tokio::net::TcpStream> {
    let socket = tokio::net::TcpSocket::new_v4()?;
    socket.bind(std::net::SocketAddr::new(from, 0))?;
    socket.connect(server).await
}

/// Opens job `id`'s websocket on the server at `url` (`http://host:port`) with the API `token`, from the
/// local address `from`.
pub async fn ws_from(
    url: &str,
    id: i64,
    token: &str,
    from: std::net::IpAddr,
) -> Result<Ws, tokio_tungstenite::tungstenite::Error> {
    use tokio_tungstenite::tungstenite::client::IntoClientRequest;
    let server: std::net::SocketAddr = url
        .trim_start_matches("http://")
        .parse()
        .unwrap_or_else(|e| panic!("{url} is not http://ip:port: {e}"));
    let mut request = format!("ws://{server}/api/jobs/{id}/ws").into_client_request()?;
    request
        .headers_mut()
        .insert("authorization", format!("Bearer {token}").parse().unwrap());
    let stream = connect_from(from, server).await?;
    let (ws, _) = tokio_tungstenite::client_async(request, tokio_tungstenite::MaybeTlsStream::Plain(stream)).await?;
    Ok(ws)
}

/// What a process holds, from `/proc/<pid>`: resident memory, threads and open descriptors.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ProcStats {
    /// `VmRSS`, in KiB.
    pub rss_kib: u64,
    pub threads: u64,
    /// Entries of `/proc/<pid>/fd`.
    pub fds: u64,
}

impl ProcStats {
    /// The figures of process `pid` now (an error once it has exited).
    pub fn of(pid: u32) -> std::io::Result<ProcStats> {
        let status = std::fs::read_to_string(format!("/proc/{pid}/status"))?;
        let field = |name: &str| -> u64 {
            status
                .lines()
                .find_map(|l| l.strip_prefix(name))
                .and_then(|v| v.split_whitespace().next())
                .and_then(|v| v.parse().ok())
                .unwrap_or(0)
        };
        Ok(ProcStats {
            rss_kib: field("VmRSS:"),
            threads: field("Threads:"),
            fds: std::fs::read_dir(format!("/proc/{pid}/fd"))?.count() as u64,
        })
    }

    /// The CPU time process `pid` has used so far, user and system, in seconds.
    pub fn cpu_seconds(pid: u32) -> std::io::Result<f64> {
        let stat = std::fs::read_to_string(format!("/proc/{pid}/stat"))?;
        // After the command name, which may hold spaces, in brackets: utime and stime are the
        // 12th and 13th fields (the 14th and 15th of the line), in clock ticks.
        let rest = stat.rsplit_once(')').map_or("", |(_, r)| r);
        let ticks: u64 = rest
            .split_whitespace()
            .skip(11)
            .take(2)
            .filter_map(|v| v.parse::<u64>().ok())
            .sum();
        // SAFETY: sysconf only reads a configuration value.
        let per_second = unsafe { libc::sysconf(libc::_SC_CLK_TCK) }.max(1);
        Ok(ticks as f64 / per_second as f64)
    }

    /// Each figure's larger of `self` and `other`.
    pub fn max(self, other: ProcStats) -> ProcStats {
        ProcStats {
            rss_kib: self.rss_kib.max(other.rss_kib),
            threads: self.threads.max(other.threads),
            fds: self.fds.max(other.fds),
        }
    }
}
