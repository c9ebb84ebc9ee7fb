//! Server load benchmark (not a test): what watching and browsing cost a training job.
//!
//! 1. Latency: p50/p99 of `GET <path>` (a lesson page) from a few concurrent clients, with no job
//!    and while a job trains.
//! 2. Fan-out: the training speed (env steps/s) of the same job unwatched and watched by `viewers`
//!    websocket clients that read everything, alternating, `reps` times each.
//!
//! It starts `target/release/reforco serve` with one worker on a fresh data dir, so the job has a
//! core and the server and clients share the other (the machine these targets are set for has 2).
//!
//! ```text
//! cargo build --release && cargo run --release --example server_load -- --viewers 200
//! ```
//!
//! `--client-nice 19` runs the clients at the lowest priority, standing in for browsers on other
//! machines: the figure then is what the server's own work for the viewers costs the job.

#[path = "../tests/server/common/mod.rs"]
mod common;

use std::process::{Command, Stdio};
use std::time::Instant;

use futures_util::StreamExt;
use serde_json::{json, Value};

struct Args {
    viewers: usize,
    timesteps: u64,
    reps: usize,
    requests: usize,
    clients: usize,
    path: String,
    client_nice: u32,
}

fn parse_args() -> Args {
    let mut a = Args {
        viewers: 200,
        timesteps: 300_000,
        reps: 3,
        requests: 2000,
        clients: 4,
        path: "/lessons/00-playground".into(),
        client_nice: 0,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let value = it.next().unwrap_or_else(|| panic!("{flag} needs a value"));
        match flag.as_str() {
            "--viewers" => a.viewers = value.parse().unwrap(),
            "--timesteps" => a.timesteps = value.parse().unwrap(),
            "--reps" => a.reps = value.parse().unwrap(),
            "--requests" => a.requests = value.parse().unwrap(),
            "--clients" => a.clients = value.parse().unwrap(),
            "--path" => a.path = value,
            "--client-nice" => a.client_nice = value.parse().unwrap(),
            _ => panic!(
                "unknown flag {flag}; flags: --viewers --timesteps --reps --requests --clients --path --client-nice"
            ),
        }
    }
    a
}

struct Server {
    process: common::ServerProcess,
    _dir: tempfile::TempDir,
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.process.child.kill();
        let _ = self.process.child.wait();
    }
}

fn start_server() -> Server {
    let exe = std::env::current_exe().unwrap();
    // target/release/examples/server_load → target/release/reforco
    let bin = exe.parent().unwrap().parent().unwrap().join("reforco");
    let dir = tempfile::tempdir().unwrap();
    Server {
        process: common::start_process(&bin, dir.path(), 1),
        _dir: dir,
    }
}

async fn create(client: &reqwest::Client, url: &str, total: u64) -> i64 {
    let body = json!({"env": "CartPole-v1", "preset": "tuned", "total_timesteps": total, "seed": 1});
    let job: Value = client
        .post(format!("{url}/api/jobs"))
        .json(&body)
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    job["id"].as_i64().unwrap_or_else(|| panic!("{job}"))
}

/// Steps per second of a finished job, from its start and end times.
fn fps(job: &Value) -> f64 {
    job["num_timesteps"].as_f64().unwrap() * 1000.0
        / (job["finished_ms"].as_f64().unwrap() - job["started_ms"].as_f64().unwrap())
}

/// Latencies in ms of `n` GETs of `path` from `clients` concurrent clients.
async fn latencies(url: &str, path: &str, n: usize, clients: usize) -> Vec<f64> {
    let per = n / clients;
    let tasks: Vec<_> = (0..clients)
        .map(|_| {
            let target = format!("{url}{path}");
            tokio::spawn(async move {
                let client = reqwest::Client::new();
                let mut out = Vec::with_capacity(per);
                for _ in 0..per {
                    let t = Instant::now();
                    let r = client.get(&target).send().await.unwrap();
                    assert!(r.status().is_success(), "{target}: {}", r.status());
                    r.bytes().await.unwrap();
                    out.push(t.elapsed().as_secs_f64() * 1000.0);
                }
                out
            })
        })
        .collect();
    let mut all = Vec::new();
    for t in tasks {
        all.extend(t.await.unwrap());
    }
    all.sort_by(f64::total_cmp);
    all
}

fn pct(sorted: &[f64], p: f64) -> f64 {
    sorted[((sorted.len() as f64 - 1.0) * p).round() as usize]
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Runs one job watched by `viewers` reading clients; returns its fps and the messages each got.
async fn watched_run(client: &reqwest::Client, token: &str, url: &str, total: u64, viewers: usize) -> (f64, usize) {
    use tokio_tungstenite::tungstenite::client::IntoClientRequest;
    let id = create(client, url, total).await;
    let ws_url = format!("{}/api/jobs/{id}/ws", url.replacen("http", "ws", 1));
    let readers: Vec<_> = (0..viewers)
        .map(|_| {
            let mut request = ws_url.clone().into_client_request().unwrap();
            let bearer = format!("Bearer {token}").parse().unwrap();
            request.headers_mut().insert("authorization", bearer);
            tokio::spawn(async move {
                let (mut ws, _) = tokio_tungstenite::connect_async(request).await.unwrap();
                let mut n = 0;
                while let Some(Ok(_)) = ws.next().await {
                    n += 1;
                }
                n
            })
        })
        .collect();
    let job = common::wait_status(client, url, id, &["finished"]).await;
    let mut messages = 0;
    for r in readers {
        messages += r.await.unwrap();
    }
    (fps(&job), messages / viewers.max(1))
}

fn main() {
    let args = parse_args();
    let server = start_server();
    if args.client_nice > 0 {
        // Lowers this process only (the server is already running at normal priority), and before
        // the runtime's threads exist, so that they inherit it: clients that stand in for browsers
        // on other machines then take only the CPU the server leaves.
        let status = Command::new("renice")
            .args([
                "-n",
                &args.client_nice.to_string(),
                "-p",
                &std::process::id().to_string(),
            ])
            .stdout(Stdio::null())
            .status()
            .unwrap();
        assert!(status.success(), "renice failed");
    }
    tokio::runtime::Runtime::new().unwrap().block_on(run(args, server));
}

async fn run(args: Args, server: Server) {
    let url = server.process.url.clone();
    // One student trains and watches (signed in with an API token, as a script would be).
    let token = common::join(&url, "carga").await.token;
    let mut headers = reqwest::header::HeaderMap::new();
    headers.insert(
        reqwest::header::AUTHORIZATION,
        format!("Bearer {token}").parse().unwrap(),
    );
    let client = reqwest::Client::builder().default_headers(headers).build().unwrap();

    let idle = latencies(&url, &args.path, args.requests, args.clients).await;
    let id = create(&client, &url, 2_000_000).await;
    common::wait_status(&client, &url, id, &["running"]).await;
    let busy = latencies(&url, &args.path, args.requests, args.clients).await;
    client.post(format!("{url}/api/jobs/{id}/stop")).send().await.unwrap();
    common::wait_status(&client, &url, id, &["stopped"]).await;
    println!(
        "GET {} ({} requests, {} clients): idle p50 {:.2} ms p99 {:.2} ms | while training p50 {:.2} ms p99 {:.2} ms max {:.2} ms",
        args.path,
        args.requests,
        args.clients,
        pct(&idle, 0.5),
        pct(&idle, 0.99),
        pct(&busy, 0.5),
        pct(&busy, 0.99),
        busy[busy.len() - 1]
    );

    let (mut alone, mut watched) = (Vec::new(), Vec::new());
    for rep in 0..args.reps {
        // Alternate which goes first, so that neither side gains from running second.
        let (a, (w, per_viewer)) = if rep % 2 == 0 {
            let a = watched_run(&client, &token, &url, args.timesteps, 0).await.0;
            (
                a,
                watched_run(&client, &token, &url, args.timesteps, args.viewers).await,
            )
        } else {
            let w = watched_run(&client, &token, &url, args.timesteps, args.viewers).await;
            (watched_run(&client, &token, &url, args.timesteps, 0).await.0, w)
        };
        println!(
            "rep {rep}: unwatched {a:.0} steps/s, {} viewers {w:.0} steps/s ({per_viewer} messages each)",
            args.viewers
        );
        alone.push(a);
        watched.push(w);
    }
    let (a, w) = (median(alone), median(watched));
    println!(
        "median: unwatched {a:.0} steps/s, {} viewers {w:.0} steps/s: cost {:.1} %",
        args.viewers,
        100.0 * (1.0 - w / a)
    );
    println!(
        "{}",
        json!({
            "latency_ms": {"idle_p50": pct(&idle, 0.5), "idle_p99": pct(&idle, 0.99),
                           "training_p50": pct(&busy, 0.5), "training_p99": pct(&busy, 0.99)},
            "fps": {"unwatched": a, "watched": w, "viewers": args.viewers, "cost_percent": 100.0 * (1.0 - w / a)}
        })
    );
}
