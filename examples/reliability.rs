//! Reliability benchmark (not a test): what the server holds, and how fast it still answers, under
//! the loads of the hardening issue. It starts `target/release/reforco serve --workers 2` on a fresh
//! data dir and prints a Markdown table per phase, for the README's reliability section.
//!
//! 1. **Slow connections** (`--slow N`, 20,000 by default). N connections that each send half a
//!    request line (`GET / HTTP/1.1\r\nHo`) and then nothing, `--per-addr` (500) from each of the
//!    local addresses 127.0.0.2, 127.0.0.3, …, so that the total cap (4096), not the per-address
//!    one (512), is what binds. Figures: the server's RSS, threads and descriptors before, at their
//!    peak while the connections are held and after they are gone (once the descriptors are back,
//!    30 s at most); how many were held and how many refused with `503`; how long the server took to
//!    cut the held ones (its header-read timeout, 10 s); and the latency, from 127.0.0.1, of a lesson
//!    page and `/healthz` on a kept-alive connection, and of `/healthz` on a new connection each time,
//!    while the flood connects and while it is held (until the server cuts the first one); and how
//!    many handshakes the kernel dropped because the listen queue was full. The flood
//!    runs in child processes of this example (a hidden `--flood-child` mode), as many as the
//!    descriptor hard limit asks for: 20,000 sockets and a margin do not fit in one process under a
//!    hard limit of 20,000 (`ulimit -Hn`), so that takes two.
//! 2. **Viewers** (`--viewers V`, 500, `--rounds R`, 5). A long CartPole job (trained 60,000 steps
//!    first, so that the run so far is worth sending), and R rounds of V websocket viewers (100 per
//!    local address, from 127.0.1.1 on) that read their first message (the run so far) and then
//!    stop reading, held `--hold` seconds (5) and then closed. Per round: RSS, threads and
//!    descriptors before, at their peak and after; the p50/p99/max latency of `GET /api/jobs/{id}`
//!    and of the lesson page meanwhile. Round 0 has no viewers: the job alone, to compare with.
//!    Then the job is stopped.
//! 3. **A class** (`--class C`, 30). C students join and each starts CartPole-v1 `tuned` (the default
//!    100,000 steps; student `i` with seed `i`, so that the runs differ), all at once. Figures: the
//!    wall time until all have finished, the training time of each, how many reached a final
//!    evaluation mean reward ≥ 475, and the latency of the lesson page and of `GET /api/jobs` meanwhile.
//! 4. **A class that stops when solved** (`class-stop`): the same, with the lessons' "Parar quando
//!    resolver" on ([`STOP_WHEN_SOLVED`]: evaluated every 500 × 8 steps on 20 episodes, stopped once all
//!    20 reach 500), and the steps each job trained. Its students join under other names, so run it
//!    on its own (`--phases class-stop`) when the class phase runs too: one address may join only
//!    so many times at once.
//!
//! With `--engine N` the server trains on N `reforco worker` processes through a `nats-server -js`
//! of the benchmark's own (Debian's `nats-server`), worker `i` pinned to core `i` with `taskset`,
//! as machines of their own would be; the class tables then also give the web node's CPU while
//! the workers train and the delay of the workers' messages to it (`bench/remote_class.sh` runs
//! the class both ways).
//!
//! Latencies are of requests sent one after another every 50 ms per target (a user, not a load
//! generator: the phases measure the server under their own load, not under the sampler's); p50,
//! p99 and max are of the `200`s, the other answers are counted apart.
//!
//! ```text
//! cargo build --release && cargo run --release --example reliability -- [flags]
//! bench/reliability.sh [flags]
//! ```
//!
//! Flags: `--phases slow,viewers,class` (all by default), `--slow N`, `--per-addr P`,
//! `--flood-procs K` (at least K flood processes), `--viewers V`, `--rounds R`, `--hold SECONDS`,
//! `--class C`, `--path /lessons/<slug>` (the page sampled), `--engine N` (N workers; 0, this
//! server's own pool of 2, by default). A quick check of the benchmark itself:
//! `--slow 2000 --viewers 50 --rounds 2 --class 4`. Every client runs on the server's machine and
//! takes its share of the cores: the latencies are an upper bound of what clients on other machines
//! would see. Run it on a quiet machine.

#[path = "../tests/server/common/mod.rs"]
mod common;

use std::io::{BufRead, BufReader};
use std::net::{IpAddr, Ipv4Addr, SocketAddr};
use std::ops::Range;
use std::process::{Child, Command, Stdio};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use common::ProcStats;
use futures_util::StreamExt;
use serde_json::{json, Value};
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::sync::{mpsc, Semaphore};

/// Workers of the server under test: one per core of the target machine.
const WORKERS: usize = 2;
/// What each slow connection sends, and then nothing more.
const HALF_REQUEST: &[u8] = b"GET / HTTP/1.1\r\nHo";
/// How long a slow connection waits for the server to cut it (three times its header-read timeout).
const CUT_WAIT: Duration = Duration::from_secs(30);
/// Connects in flight at once per flood process. (The kernel completes handshakes whether or not the
/// server accepts them, so this does not keep the listen queue from overflowing.)
const CONNECTING_AT_ONCE: usize = 256;
/// Descriptors a flood process keeps for everything but its connections.
const FD_MARGIN: u64 = 256;
/// How long the server's descriptors may take to come back after a phase.
const SETTLE_WAIT: Duration = Duration::from_secs(30);
/// Descriptors over the figure before a phase that still count as "back".
const SETTLE_SLACK: u64 = 8;
/// Between two requests of one latency target.
const SAMPLE_EVERY: Duration = Duration::from_millis(50);
/// Viewers per local address (under the per-address cap of 512).
const VIEWERS_PER_ADDR: usize = 100;
/// Steps the viewers' job trains before the first round, so that its history is worth sending.
const HISTORY_STEPS: u64 = 60_000;
/// Joins allowed from one address at once (the server's rate limit: a burst of 60).
const JOIN_BURST: usize = 60;
/// The final evaluation's mean reward that counts as solving CartPole-v1.
const SOLVED: f64 = 475.0;

#[derive(Debug)]
struct Args {
    slow: usize,
    per_addr: usize,
    flood_procs: usize,
    viewers: usize,
    rounds: usize,
    hold: Duration,
    class: usize,
    path: String,
    phases: Vec<String>,
    /// Worker processes on an engine; 0: the server's own pool.
    engine: usize,
}

/// The phases, in the order they run.
const PHASES: [&str; 5] = ["slow", "viewers", "class", "class-stop", "hostile"];

/// What the lessons' "Parar quando resolver" sends with a CartPole job (`lessons/00-playground.md`):
/// an evaluation every 500 steps of the 8 envs, on 20 episodes, and a stop once all 20 reach 500.
const STOP_WHEN_SOLVED: (u64, u64, f64) = (500, 20, 500.0);

const USAGE: &str =
    "flags: --phases slow,viewers,class,class-stop,hostile --slow N --per-addr P --flood-procs K --viewers V \
                     --rounds R --hold SECONDS --class C --path /lessons/<slug> --engine N";

fn parse_args() -> Args {
    let mut a = Args {
        slow: 20_000,
        per_addr: 500,
        flood_procs: 1,
        viewers: 500,
        rounds: 5,
        hold: Duration::from_secs(5),
        class: 30,
        path: "/lessons/00-playground".into(),
        phases: vec!["slow".into(), "viewers".into(), "class".into()],
        engine: 0,
    };
    let mut it = std::env::args().skip(1);
    while let Some(flag) = it.next() {
        let value = it.next().unwrap_or_else(|| panic!("{flag} needs a value; {USAGE}"));
        let number = || -> usize { value.parse().unwrap_or_else(|_| panic!("{flag} {value}: not a number")) };
        match flag.as_str() {
            "--slow" => a.slow = number(),
            "--per-addr" => a.per_addr = number().max(1),
            "--flood-procs" => a.flood_procs = number().max(1),
            "--viewers" => a.viewers = number(),
            "--rounds" => a.rounds = number(),
            "--hold" => a.hold = Duration::from_secs_f64(value.parse().expect("--hold: seconds")),
            "--class" => a.class = number(),
            "--path" => a.path = value,
            "--engine" => a.engine = number(),
            "--phases" => a.phases = value.split(',').map(|p| p.trim().to_string()).collect(),
            _ => panic!("unknown flag {flag}; {USAGE}"),
        }
    }
    for p in &a.phases {
        assert!(PHASES.contains(&p.as_str()), "unknown phase {p}; {USAGE}");
    }
    let classes = usize::from(a.runs("class")) + usize::from(a.runs("class-stop"));
    let joins = classes * a.class + usize::from(a.runs("viewers"));
    assert!(
        classes == 0 || joins <= JOIN_BURST,
        "--class {}: the server lets one address join {JOIN_BURST} times at once, and this run joins {joins}",
        a.class
    );
    a
}

impl Args {
    fn runs(&self, phase: &str) -> bool {
        self.phases.iter().any(|p| p == phase)
    }
}

fn main() {
    let argv: Vec<String> = std::env::args().collect();
    if argv.get(1).map(String::as_str) == Some("--flood-child") {
        flood_child(&argv[2..]);
        return;
    }
    let args = parse_args();
    raise_nofile();
    let server = start_server(args.engine);
    tokio::runtime::Runtime::new().unwrap().block_on(run(args, server));
}

async fn run(args: Args, mut server: Server) {
    let training = match &server.engine {
        None => format!("`reforco serve --workers {WORKERS}`"),
        Some(engine) => {
            let ids: Vec<String> = engine.workers.iter().map(|w| w.id.clone()).collect();
            let instructor = common::bearer_client(common::INSTRUCTOR_TOKEN);
            common::engine::wait_workers(&instructor, &server.url, "all connected", |w| w.len() == ids.len()).await;
            format!(
                "`reforco serve --engine` with {} `reforco worker`s, each pinned to one core",
                ids.len()
            )
        }
    };
    println!(
        "# Reliability: {training}, {} cores, descriptor hard limit {}\n",
        std::thread::available_parallelism().map_or(0, |n| n.get()),
        nofile().1
    );
    let lesson = format!("{}{}", server.url, args.path);
    let r = reqwest::get(&lesson).await.unwrap();
    assert_eq!(r.status().as_u16(), 200, "GET {lesson}: pick a lesson with --path");
    for phase in PHASES {
        if !args.runs(phase) {
            continue;
        }
        let start = Instant::now();
        match phase {
            "slow" => slow_phase(&args, &server).await,
            "viewers" => viewers_phase(&args, &server).await,
            "class" => class_phase(&args, &server, false).await,
            "hostile" => hostile_phase(&args, &server).await,
            _ => class_phase(&args, &server, true).await,
        }
        server.check_alive();
        println!("\n_The {phase} phase took {} s._", start.elapsed().as_secs());
    }
}

// ---------------------------------------------------------------------------------------------
// The server, /proc and descriptors

struct Server {
    process: common::ServerProcess,
    url: String,
    pid: u32,
    _dir: tempfile::TempDir,
    /// The engine and its workers, when the server trains on them (stopped after the server).
    engine: Option<Engine>,
}

struct Engine {
    workers: Vec<common::engine::Worker>,
    _nats: common::engine::Nats,
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.process.child.kill();
        let _ = self.process.child.wait();
    }
}

impl Server {
    /// The server's figures now; the benchmark stops if the server has gone.
    fn stats(&self) -> ProcStats {
        ProcStats::of(self.pid)
            .unwrap_or_else(|e| panic!("cannot read /proc/{} (has the server exited?): {e}", self.pid))
    }

    fn check_alive(&mut self) {
        if let Ok(Some(status)) = self.process.child.try_wait() {
            panic!("the server exited: {status}");
        }
    }

    fn addr(&self) -> SocketAddr {
        self.url.trim_start_matches("http://").parse().unwrap()
    }
}

fn start_server(engine_workers: usize) -> Server {
    let bin = common::reforco_bin();
    let dir = tempfile::tempdir().unwrap();
    let (process, engine) = if engine_workers == 0 {
        let flags = ["--instructor-token", common::INSTRUCTOR_TOKEN];
        (common::start_process_with(&bin, dir.path(), WORKERS, &flags), None)
    } else {
        let nats = common::engine::Nats::start().expect("the engine's benchmark needs Debian's nats-server");
        let flags = [
            "--engine",
            nats.url.as_str(),
            "--instructor-token",
            common::INSTRUCTOR_TOKEN,
        ];
        let process = common::start_process_with(&bin, dir.path(), WORKERS, &flags);
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        let workers = (0..engine_workers)
            .map(|i| common::engine::Worker::pinned(&nats.url, &format!("w{}", i + 1), i % cores))
            .collect();
        (process, Some(Engine { workers, _nats: nats }))
    };
    Server {
        url: process.url.clone(),
        pid: process.child.id(),
        process,
        _dir: dir,
        engine,
    }
}

/// This process's limit of open files: `(soft, hard)`.
fn nofile() -> (u64, u64) {
    let mut lim = libc::rlimit {
        rlim_cur: 0,
        rlim_max: 0,
    };
    // SAFETY: getrlimit only writes the struct passed to it.
    if unsafe { libc::getrlimit(libc::RLIMIT_NOFILE, &mut lim) } != 0 {
        return (1024, 1024);
    }
    (lim.rlim_cur, lim.rlim_max)
}

/// Raises this process's soft limit of open files to the hard one.
fn raise_nofile() {
    let (soft, hard) = nofile();
    if soft < hard {
        let raised = libc::rlimit {
            rlim_cur: hard,
            rlim_max: hard,
        };
        // SAFETY: setrlimit only reads the struct passed to it.
        if unsafe { libc::setrlimit(libc::RLIMIT_NOFILE, &raised) } != 0 {
            eprintln!("could not raise the open files limit from {soft} to {hard}");
        }
    }
}

/// The peak of a process's figures, sampled every 100 ms on a thread of its own until [`ProcWatch::peak`].
struct ProcWatch {
    stop: Arc<AtomicBool>,
    thread: std::thread::JoinHandle<ProcStats>,
}

impl ProcWatch {
    fn start(pid: u32) -> ProcWatch {
        let stop = Arc::new(AtomicBool::new(false));
        let flag = stop.clone();
        let thread = std::thread::spawn(move || {
            let mut peak = ProcStats::default();
            while !flag.load(Ordering::Relaxed) {
                if let Ok(now) = ProcStats::of(pid) {
                    peak = peak.max(now);
                }
                std::thread::sleep(Duration::from_millis(100));
            }
            peak
        });
        ProcWatch { stop, thread }
    }

    fn peak(self) -> ProcStats {
        self.stop.store(true, Ordering::Relaxed);
        self.thread.join().unwrap()
    }
}

/// Waits until the server's descriptors are back within [`SETTLE_SLACK`] of `before` ([`SETTLE_WAIT`]
/// at most): how long that took (`None`: they did not come back) and the figures then.
async fn settle(server: &Server, before: ProcStats) -> (Option<Duration>, ProcStats) {
    let start = Instant::now();
    loop {
        let now = server.stats();
        if now.fds <= before.fds + SETTLE_SLACK {
            return (Some(start.elapsed()), now);
        }
        if start.elapsed() > SETTLE_WAIT {
            return (None, now);
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

// ---------------------------------------------------------------------------------------------
// Latency sampling

/// One target of the sampler: `GET url` with `client`.
struct Target {
    label: String,
    url: String,
    client: reqwest::Client,
}

impl Target {
    /// Requests on one kept-alive connection (the client's pool), as a browser's.
    fn kept(label: &str, url: String, client: Option<&reqwest::Client>) -> Target {
        let client = client.cloned().unwrap_or_else(|| {
            reqwest::Client::builder()
                .timeout(Duration::from_secs(10))
                .build()
                .unwrap()
        });
        Target {
            label: label.to_string(),
            url,
            client,
        }
    }

    /// Each request on a new connection, as a visitor arriving.
    fn fresh(label: &str, url: String) -> Target {
        let client = reqwest::Client::builder()
            .pool_max_idle_per_host(0)
            .timeout(Duration::from_secs(10))
            .build()
            .unwrap();
        Target {
            label: label.to_string(),
            url,
            client,
        }
    }
}

struct Sample {
    /// When the request was sent.
    at: Instant,
    ms: f64,
    /// `None`: no answer (a connection error or a timeout).
    status: Option<u16>,
}

/// Requests every target every [`SAMPLE_EVERY`], one after another, until [`Sampler::finish`].
struct Sampler {
    stop: Arc<AtomicBool>,
    tasks: Vec<(String, tokio::task::JoinHandle<Vec<Sample>>)>,
}

impl Sampler {
    fn start(targets: Vec<Target>) -> Sampler {
        let stop = Arc::new(AtomicBool::new(false));
        let tasks = targets
            .into_iter()
            .map(|t| {
                let stop = stop.clone();
                let task = tokio::spawn(async move {
                    let mut out = Vec::new();
                    while !stop.load(Ordering::Relaxed) {
                        let at = Instant::now();
                        let status = match t.client.get(&t.url).timeout(Duration::from_secs(10)).send().await {
                            Ok(r) => {
                                let status = r.status().as_u16();
                                r.bytes().await.ok().map(|_| status)
                            }
                            Err(_) => None,
                        };
                        out.push(Sample {
                            at,
                            ms: at.elapsed().as_secs_f64() * 1000.0,
                            status,
                        });
                        tokio::time::sleep_until((at + SAMPLE_EVERY).into()).await;
                    }
                    out
                });
                (t.label, task)
            })
            .collect();
        Sampler { stop, tasks }
    }

    async fn finish(self) -> Vec<(String, Vec<Sample>)> {
        self.stop.store(true, Ordering::Relaxed);
        let mut out = Vec::new();
        for (label, task) in self.tasks {
            out.push((label, task.await.unwrap()));
        }
        out
    }
}

fn pct(sorted: &[f64], p: f64) -> f64 {
    sorted[((sorted.len() as f64 - 1.0) * p).round() as usize]
}

/// A row of a latency table: the samples sent within `window`, how they were answered, and the
/// p50/p99/max of the `200`s.
fn latency_row(label: &str, samples: &[Sample], window: Range<Instant>) -> Vec<String> {
    let within: Vec<&Sample> = samples.iter().filter(|s| window.contains(&s.at)).collect();
    let mut ok: Vec<f64> = within.iter().filter(|s| s.status == Some(200)).map(|s| s.ms).collect();
    ok.sort_by(f64::total_cmp);
    let refused = within.iter().filter(|s| s.status == Some(503)).count();
    let errors = within.iter().filter(|s| s.status.is_none()).count();
    let other = within.len() - ok.len() - refused - errors;
    let ms = |p: f64| {
        if ok.is_empty() {
            "–".to_string()
        } else {
            format!("{:.1}", pct(&ok, p))
        }
    };
    vec![
        label.to_string(),
        within.len().to_string(),
        ok.len().to_string(),
        refused.to_string(),
        other.to_string(),
        errors.to_string(),
        ms(0.5),
        ms(0.99),
        ms(1.0),
    ]
}

const LATENCY_HEADER: [&str; 9] = [
    "request",
    "sent",
    "200",
    "503",
    "other",
    "no answer",
    "p50 ms",
    "p99 ms",
    "max ms",
];

// ---------------------------------------------------------------------------------------------
// Tables

fn table(title: &str, header: &[&str], rows: &[Vec<String>]) {
    println!("\n{title}\n");
    println!("| {} |", header.join(" | "));
    let rule: Vec<&str> = (0..header.len()).map(|i| if i == 0 { "---" } else { "---:" }).collect();
    println!("|{}|", rule.join("|"));
    for r in rows {
        println!("| {} |", r.join(" | "));
    }
}

fn mib(kib: u64) -> String {
    format!("{:.1}", kib as f64 / 1024.0)
}

fn stats_row(label: &str, s: ProcStats) -> Vec<String> {
    vec![
        label.to_string(),
        mib(s.rss_kib),
        s.threads.to_string(),
        s.fds.to_string(),
    ]
}

const STATS_HEADER: [&str; 4] = ["server", "RSS MiB", "threads", "fds"];

fn settled_label(settled: Option<Duration>) -> String {
    match settled {
        Some(d) => format!("after (fds back in {:.1} s)", d.as_secs_f64()),
        None => format!("after (fds NOT back within {} s)", SETTLE_WAIT.as_secs()),
    }
}

fn secs(d: Duration) -> String {
    format!("{:.1}", d.as_secs_f64())
}

// ---------------------------------------------------------------------------------------------
// Phase 1: slow connections

/// The local address of slow connection `i`: 127.0.0.2 for the first `per_addr`, then 127.0.0.3, …
fn flood_addr(i: usize, per_addr: usize) -> IpAddr {
    IpAddr::V4(Ipv4Addr::from(
        u32::from(Ipv4Addr::new(127, 0, 0, 2)) + (i / per_addr) as u32,
    ))
}

/// What became of one slow connection.
enum Fate {
    ConnectFailed(String),
    /// Answered `503` (over a cap) and closed.
    Refused,
    /// Held, then closed by the server without an answer after this long (a second at least).
    Cut(Duration),
    /// Closed after this long with something else than a `503` (its first line), or at once with nothing.
    Other(Duration, String),
    /// Still open after [`CUT_WAIT`].
    NotCut,
}

enum FloodEvent {
    Opened(bool),
    Ended(Fate),
}

/// Connects from `from`, sends [`HALF_REQUEST`] and waits for the server to answer or close.
async fn slow_connection(
    from: IpAddr,
    server: SocketAddr,
    gate: &Semaphore,
    events: &mpsc::UnboundedSender<FloodEvent>,
) -> Fate {
    let permit = gate.acquire().await.unwrap();
    let mut stream = match tokio::time::timeout(Duration::from_secs(30), common::connect_from(from, server)).await {
        Ok(Ok(s)) => s,
        Ok(Err(e)) => {
            let _ = events.send(FloodEvent::Opened(false));
            return Fate::ConnectFailed(e.to_string());
        }
        Err(_) => {
            let _ = events.send(FloodEvent::Opened(false));
            return Fate::ConnectFailed("connect timed out after 30 s".into());
        }
    };
    // A refused connection may already be closed: what it was told is still there to read.
    let _ = stream.write_all(HALF_REQUEST).await;
    let sent = Instant::now();
    drop(permit);
    let _ = events.send(FloodEvent::Opened(true));
    let (mut got, mut reset) = (Vec::new(), false);
    let mut buf = [0u8; 512];
    let read = tokio::time::timeout(CUT_WAIT, async {
        // Until the server closes (or resets) the connection.
        loop {
            match stream.read(&mut buf).await {
                Ok(0) => break,
                Ok(n) => got.extend_from_slice(&buf[..n.min(4096usize.saturating_sub(got.len()))]),
                Err(_) => {
                    reset = true;
                    break;
                }
            }
        }
    })
    .await;
    let after = sent.elapsed();
    if got.starts_with(b"HTTP/1.1 503") {
        Fate::Refused
    } else if read.is_err() {
        Fate::NotCut
    } else if got.is_empty() && after >= Duration::from_secs(1) {
        Fate::Cut(after)
    } else if got.is_empty() {
        let how = if reset { "reset" } else { "closed" };
        Fate::Other(after, format!("{how} at once, nothing to read"))
    } else {
        let text = String::from_utf8_lossy(&got);
        Fate::Other(after, text.lines().next().unwrap_or("").to_string())
    }
}

/// The hidden `--flood-child <server> <first> <count> <per-addr>` mode: opens slow connections
/// `first..first + count` and reports on stdout, one JSON object a line: `opened` once every one has
/// connected (or failed to), `first_cut` when the server cuts the first held one, and `done` with
/// what became of each once all are closed.
fn flood_child(argv: &[String]) {
    let server: SocketAddr = argv[0].parse().unwrap();
    let first: usize = argv[1].parse().unwrap();
    let count: usize = argv[2].parse().unwrap();
    let per_addr: usize = argv[3].parse().unwrap();
    raise_nofile();
    let runtime = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .unwrap();
    runtime.block_on(async move {
        let start = Instant::now();
        let gate = Arc::new(Semaphore::new(CONNECTING_AT_ONCE));
        let (tx, mut rx) = mpsc::unbounded_channel();
        for i in first..first + count {
            let (gate, tx) = (gate.clone(), tx.clone());
            tokio::spawn(async move {
                let fate = slow_connection(flood_addr(i, per_addr), server, &gate, &tx).await;
                let _ = tx.send(FloodEvent::Ended(fate));
            });
        }
        drop(tx);
        let (mut connected, mut failed, mut ended) = (0, 0, 0);
        let (mut refused, mut not_cut, mut cut_ms, mut other) = (0, 0, Vec::new(), Vec::new());
        let mut connect_errors = Vec::new();
        while let Some(event) = rx.recv().await {
            match event {
                FloodEvent::Opened(ok) => {
                    if ok {
                        connected += 1;
                    } else {
                        failed += 1;
                    }
                    if connected + failed == count {
                        let ms = start.elapsed().as_millis() as u64;
                        println!(
                            "{}",
                            json!({"event": "opened", "connected": connected, "failed": failed, "ms": ms})
                        );
                    }
                }
                FloodEvent::Ended(fate) => {
                    ended += 1;
                    match fate {
                        Fate::ConnectFailed(e) => connect_errors.push(e),
                        Fate::Refused => refused += 1,
                        Fate::NotCut => not_cut += 1,
                        Fate::Cut(after) => {
                            if cut_ms.is_empty() {
                                println!("{}", json!({"event": "first_cut"}));
                            }
                            cut_ms.push(after.as_millis() as u64);
                        }
                        Fate::Other(after, line) => other.push(json!([after.as_millis() as u64, line])),
                    }
                    if ended == count {
                        break;
                    }
                }
            }
        }
        connect_errors.sort();
        connect_errors.dedup();
        connect_errors.truncate(3);
        println!(
            "{}",
            json!({"event": "done", "connected": connected, "connect_failed": failed, "connect_errors": connect_errors,
                   "refused": refused, "not_cut": not_cut, "cut_ms": cut_ms, "other": other})
        );
    });
}

/// Starts `procs` flood processes that share slow connections `0..n` between them; their reports
/// come on the channel.
fn spawn_flood(
    server: SocketAddr,
    n: usize,
    per_addr: usize,
    procs: usize,
) -> (Vec<Child>, mpsc::UnboundedReceiver<Value>) {
    let exe = std::env::current_exe().unwrap();
    let (tx, rx) = mpsc::unbounded_channel();
    let mut children = Vec::new();
    for k in 0..procs {
        let (first, end) = (k * n / procs, (k + 1) * n / procs);
        let mut child = Command::new(&exe)
            .args(["--flood-child", &server.to_string()])
            .args([first, end - first, per_addr].map(|v| v.to_string()))
            .stdout(Stdio::piped())
            .spawn()
            .unwrap();
        let stdout = child.stdout.take().unwrap();
        let tx = tx.clone();
        std::thread::spawn(move || {
            for line in BufReader::new(stdout).lines() {
                let Ok(line) = line else { break };
                let report: Value =
                    serde_json::from_str(&line).unwrap_or_else(|e| panic!("flood child: {line:?}: {e}"));
                if tx.send(report).is_err() {
                    break;
                }
            }
        });
        children.push(child);
    }
    (children, rx)
}

/// What the flood processes have reported so far.
#[derive(Default)]
struct FloodProgress {
    opened: usize,
    /// When every process had opened its connections.
    opened_at: Option<Instant>,
    /// When a process saw the server cut its first held connection.
    first_cut_at: Option<Instant>,
    /// The processes' final reports.
    done: Vec<Value>,
}

impl FloodProgress {
    fn note(&mut self, report: Value, procs: usize) {
        match report["event"].as_str() {
            Some("opened") => {
                self.opened += 1;
                if self.opened == procs {
                    self.opened_at = Some(Instant::now());
                }
            }
            Some("first_cut") => {
                self.first_cut_at.get_or_insert_with(Instant::now);
            }
            Some("done") => self.done.push(report),
            _ => panic!("flood child: {report}"),
        }
    }
}

/// The next report of a flood process; the benchmark stops if they all ended without one.
async fn next_report(reports: &mut mpsc::UnboundedReceiver<Value>, children: &mut [Child]) -> Value {
    match reports.recv().await {
        Some(report) => report,
        None => {
            let statuses: Vec<_> = children.iter_mut().map(|c| c.try_wait()).collect();
            panic!("the flood processes ended without their reports: {statuses:?}");
        }
    }
}

/// How many handshakes the system has dropped because a listen queue was full (`TcpExt:
/// ListenOverflows` in `/proc/net/netstat`, for all sockets): a client dropped so retries its
/// handshake after 1 s, then 3 s.
fn listen_overflows() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/net/netstat").ok()?;
    let mut lines = text.lines().filter(|l| l.starts_with("TcpExt:"));
    let (names, values) = (lines.next()?, lines.next()?);
    let i = names.split_whitespace().position(|n| n == "ListenOverflows")?;
    values.split_whitespace().nth(i)?.parse().ok()
}

async fn slow_phase(args: &Args, server: &Server) {
    let n = args.slow;
    let (_, hard) = nofile();
    let fit = hard.saturating_sub(FD_MARGIN).max(1) as usize;
    let procs = args.flood_procs.max(n.div_ceil(fit)).max(1);
    let addrs = n.div_ceil(args.per_addr);
    if args.per_addr > 512 {
        println!(
            "\n(--per-addr {} is over the per-address cap of 512: that cap binds, not the total.)",
            args.per_addr
        );
    }
    let healthz = format!("{}/healthz", server.url);
    let targets = vec![
        Target::kept(
            &format!("GET {} (kept-alive)", args.path),
            format!("{}{}", server.url, args.path),
            None,
        ),
        Target::kept("GET /healthz (kept-alive)", healthz.clone(), None),
        Target::fresh("GET /healthz (new connection each)", healthz),
    ];
    for t in &targets {
        let r = t.client.get(&t.url).send().await.unwrap();
        assert_eq!(r.status().as_u16(), 200, "{}", t.url);
        r.bytes().await.unwrap();
    }

    let before = server.stats();
    let watch = ProcWatch::start(server.pid);
    let sampler = Sampler::start(targets);
    let overflows_before = listen_overflows();
    let t0 = Instant::now();
    let (mut children, mut reports) = spawn_flood(server.addr(), n, args.per_addr, procs);
    let mut flood = FloodProgress::default();
    // The connections are held until the server cuts the first one (or all of them are closed).
    while flood.first_cut_at.is_none() && flood.done.len() < procs {
        flood.note(next_report(&mut reports, &mut children).await, procs);
    }
    let held_until = flood.first_cut_at.unwrap_or_else(Instant::now);
    let peak = watch.peak();
    let samples = sampler.finish().await;
    while flood.done.len() < procs {
        flood.note(next_report(&mut reports, &mut children).await, procs);
    }
    for c in &mut children {
        let status = c.wait().unwrap();
        assert!(status.success(), "a flood process failed: {status}");
    }
    let FloodProgress { opened_at, done, .. } = flood;
    let overflows = overflows_before
        .zip(listen_overflows())
        .map_or("–".to_string(), |(a, b)| (b - a).to_string());
    let (settled, after) = settle(server, before).await;

    let sum = |key: &str| done.iter().map(|d| d[key].as_u64().unwrap()).sum::<u64>();
    let mut cut: Vec<f64> = done
        .iter()
        .flat_map(|d| {
            d["cut_ms"]
                .as_array()
                .unwrap()
                .iter()
                .map(|v| v.as_f64().unwrap() / 1000.0)
        })
        .collect();
    cut.sort_by(f64::total_cmp);
    let others: Vec<&Value> = done.iter().flat_map(|d| d["other"].as_array().unwrap()).collect();
    let errors: Vec<&Value> = done
        .iter()
        .flat_map(|d| d["connect_errors"].as_array().unwrap())
        .collect();
    let held = cut.len() as u64 + sum("not_cut");

    println!(
        "\n## Slow connections: {n} that send half a request line, {} per address from {addrs} addresses (127.0.0.2…)",
        args.per_addr
    );
    println!(
        "\nThe flood runs in {procs} client process(es): one holds {fit} sockets at most under its descriptor hard limit of {hard}."
    );
    table(
        "Server resources",
        &STATS_HEADER,
        &[
            stats_row("before", before),
            stats_row("peak while held", peak),
            stats_row(&settled_label(settled), after),
        ],
    );
    let open_all = opened_at.map_or("not all connected".to_string(), |t| secs(t - t0));
    let cut_range = if cut.is_empty() {
        "–".to_string()
    } else {
        format!("{:.2} / {:.2} / {:.2}", cut[0], pct(&cut, 0.5), cut[cut.len() - 1])
    };
    let mut rows = vec![
        vec!["attempted".into(), n.to_string()],
        vec!["connected".into(), sum("connected").to_string()],
        vec!["connect failed".into(), sum("connect_failed").to_string()],
        vec!["held (accepted)".into(), held.to_string()],
        vec!["refused with 503".into(), sum("refused").to_string()],
        vec!["closed with another answer".into(), others.len().to_string()],
        vec![
            format!("still open after {} s", CUT_WAIT.as_secs()),
            sum("not_cut").to_string(),
        ],
        vec!["s to connect them all".into(), open_all],
        vec!["handshakes dropped, listen queue full (system-wide)".into(), overflows],
        vec!["s until the server cut a held one: min / p50 / max".into(), cut_range],
    ];
    if let Some(first) = errors.first() {
        rows.push(vec!["first connect error".into(), first.to_string()]);
    }
    if let Some(first) = others.first() {
        rows.push(vec!["first other answer (ms, line)".into(), first.to_string()]);
    }
    table("Connections", &["", "count"], &rows);

    let connecting = t0..opened_at.unwrap_or(held_until).min(held_until);
    let all_open = opened_at.unwrap_or(held_until).min(held_until)..held_until;
    let mut rows = Vec::new();
    for (label, s) in &samples {
        rows.push(latency_row(
            &format!("{label}, while connecting"),
            s,
            connecting.clone(),
        ));
        rows.push(latency_row(&format!("{label}, all open and held"), s, all_open.clone()));
    }
    table(
        &format!(
            "From 127.0.0.1 during the flood (connecting: {} s; all open until the first cut: {} s)",
            secs(connecting.end - connecting.start),
            secs(all_open.end - all_open.start)
        ),
        &LATENCY_HEADER,
        &rows,
    );
}

// ---------------------------------------------------------------------------------------------
// Phase 2: viewers that stop reading

/// The local address of viewer `i`: 127.0.1.1 for the first [`VIEWERS_PER_ADDR`], then 127.0.1.2, …
fn viewer_addr(i: usize) -> IpAddr {
    IpAddr::V4(Ipv4Addr::from(
        u32::from(Ipv4Addr::new(127, 0, 1, 1)) + (i / VIEWERS_PER_ADDR) as u32,
    ))
}

/// Opens a viewer and reads its first message; it then reads nothing more.
async fn open_viewer(url: &str, id: i64, token: &str, from: IpAddr) -> Result<common::Ws, String> {
    let mut ws = tokio::time::timeout(Duration::from_secs(20), common::ws_from(url, id, token, from))
        .await
        .map_err(|_| "no handshake within 20 s".to_string())?
        .map_err(|e| e.to_string())?;
    match tokio::time::timeout(Duration::from_secs(20), ws.next()).await {
        Ok(Some(Ok(_))) => Ok(ws),
        Ok(Some(Err(e))) => Err(e.to_string()),
        Ok(None) => Err("closed before the first message".into()),
        Err(_) => Err("no first message within 20 s".into()),
    }
}

async fn job_json(client: &reqwest::Client, url: &str, id: i64) -> Value {
    common::get_json(client, &format!("{url}/api/jobs/{id}")).await
}

async fn viewers_phase(args: &Args, server: &Server) {
    let url = &server.url;
    let token = common::join(url, "plateia").await.token;
    let client = common::bearer_client(&token);
    let r = client
        .post(format!("{url}/api/jobs"))
        .json(&json!({"env": "CartPole-v1", "total_timesteps": 2_000_000}))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 201);
    let id = r.json::<Value>().await.unwrap()["id"].as_i64().unwrap();
    common::wait_steps(&client, url, id, HISTORY_STEPS).await;

    let (mut resources, mut latencies) = (Vec::new(), Vec::new());
    // Round 0 has no viewers: the figures of the job alone, to compare the others with.
    for round in 0..=args.rounds {
        let wanted = if round == 0 { 0 } else { args.viewers };
        let name = if round == 0 {
            "0 (no viewers)".to_string()
        } else {
            round.to_string()
        };
        let before = server.stats();
        let watch = ProcWatch::start(server.pid);
        let sampler = Sampler::start(vec![
            Target::kept("GET /api/jobs/{id}", format!("{url}/api/jobs/{id}"), Some(&client)),
            Target::kept(&format!("GET {}", args.path), format!("{url}{}", args.path), None),
        ]);
        let t0 = Instant::now();
        let opens = (0..wanted).map(|i| open_viewer(url, id, &token, viewer_addr(i)));
        let results = futures_util::future::join_all(opens).await;
        let opened_in = t0.elapsed();
        let mut failures: Vec<String> = results.iter().filter_map(|r| r.as_ref().err().cloned()).collect();
        let viewers: Vec<common::Ws> = results.into_iter().filter_map(Result::ok).collect();
        tokio::time::sleep(args.hold).await;
        let t1 = Instant::now();
        let peak = watch.peak();
        let samples = sampler.finish().await;
        let open = viewers.len();
        drop(viewers);
        let (settled, after) = settle(server, before).await;
        failures.dedup();
        resources.push(vec![
            name.clone(),
            format!("{open} / {wanted}"),
            secs(opened_in),
            format!(
                "{} → {} → {}",
                mib(before.rss_kib),
                mib(peak.rss_kib),
                mib(after.rss_kib)
            ),
            format!("{} → {} → {}", before.threads, peak.threads, after.threads),
            format!("{} → {} → {}", before.fds, peak.fds, after.fds),
            settled.map_or(format!("NOT within {} s", SETTLE_WAIT.as_secs()), secs),
            failures.first().cloned().unwrap_or_default(),
        ]);
        for (label, s) in &samples {
            let mut row = latency_row(label, s, t0..t1);
            row[0] = format!("round {name}: {}", row[0]);
            latencies.push(row);
        }
    }
    let r = client.post(format!("{url}/api/jobs/{id}/stop")).send().await.unwrap();
    assert_eq!(r.status().as_u16(), 200, "stopping the job");
    common::wait_status(&client, url, id, &["stopped"]).await;

    println!(
        "\n## Viewers: {} rounds of {} websocket viewers (from {} local address(es)) that read one message and stop reading, held {} s",
        args.rounds,
        args.viewers,
        args.viewers.div_ceil(VIEWERS_PER_ADDR),
        secs(args.hold)
    );
    table(
        "Server resources: before → peak while held → after they closed",
        &[
            "round",
            "viewers open",
            "s to open",
            "RSS MiB",
            "threads",
            "fds",
            "s until fds back",
            "first failure",
        ],
        &resources,
    );
    table(
        "Latency while the viewers open and are held",
        &LATENCY_HEADER,
        &latencies,
    );
}

// ---------------------------------------------------------------------------------------------
// Phase 3: a class

/// The final evaluation's mean reward of a finished job (the store may record it a moment after
/// the status).
async fn final_mean_reward(client: &reqwest::Client, url: &str, id: i64) -> Option<f64> {
    for _ in 0..50 {
        let job = job_json(client, url, id).await;
        if let Some(eval_id) = job["final_evaluation_id"].as_i64() {
            let list: Value = client
                .get(format!("{url}/api/jobs/{id}/evaluations"))
                .send()
                .await
                .unwrap()
                .json()
                .await
                .unwrap();
            return list["evaluations"]
                .as_array()?
                .iter()
                .find(|e| e["id"].as_i64() == Some(eval_id))?["result"]["mean_reward"]
                .as_f64();
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    None
}

fn min_median_max(mut v: Vec<f64>, digits: usize) -> String {
    if v.is_empty() {
        return "–".into();
    }
    v.sort_by(f64::total_cmp);
    format!(
        "{:.d$} / {:.d$} / {:.d$}",
        v[0],
        v[v.len() / 2],
        v[v.len() - 1],
        d = digits
    )
}

/// Each phase's students join a class of their own, as a school's classes do (a class takes only
/// so many joins at once); an API client for each.
async fn join_new_class(url: &str, class: &str, names: &[String]) -> Vec<reqwest::Client> {
    let r = common::bearer_client(common::INSTRUCTOR_TOKEN)
        .post(format!("{url}/api/instructor/classes"))
        .json(&json!({ "name": class }))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 201, "creating the class {class}");
    let code = r.json::<Value>().await.unwrap()["code"].as_str().unwrap().to_string();
    let joins = names.iter().map(|name| common::join_from(url, None, name, &code));
    futures_util::future::join_all(joins)
        .await
        .into_iter()
        .map(|j| common::bearer_client(&j.unwrap_or_else(|e| panic!("joining: {e:?}")).token))
        .collect()
}

async fn class_phase(args: &Args, server: &Server, stop: bool) {
    let url = &server.url;
    let c = args.class;
    let prefix = if stop { "resolve" } else { "aluno" };
    let names: Vec<String> = (1..=c).map(|i| format!("{prefix}-{i:02}")).collect();
    let students = join_new_class(url, prefix, &names).await;
    if students.is_empty() {
        return;
    }

    let before = server.stats();
    let cpu_before = ProcStats::cpu_seconds(server.pid).unwrap();
    let watch = ProcWatch::start(server.pid);
    let sampler = Sampler::start(vec![
        Target::kept(&format!("GET {}", args.path), format!("{url}{}", args.path), None),
        Target::kept("GET /api/jobs", format!("{url}/api/jobs"), Some(&students[0])),
    ]);
    let t0 = Instant::now();
    let creates = students.iter().enumerate().map(|(i, client)| async move {
        let mut body = json!({"env": "CartPole-v1", "preset": "tuned", "seed": i + 1});
        if stop {
            let (eval_freq, n_eval_episodes, stop_at_reward) = STOP_WHEN_SOLVED;
            body["eval_freq"] = eval_freq.into();
            body["n_eval_episodes"] = n_eval_episodes.into();
            body["stop_at_reward"] = stop_at_reward.into();
        }
        let r = client.post(format!("{url}/api/jobs")).json(&body).send().await.unwrap();
        let status = r.status().as_u16();
        let job: Value = r.json().await.unwrap();
        assert_eq!(status, 201, "student {}: {job}", i + 1);
        job["id"].as_i64().unwrap()
    });
    let ids = futures_util::future::join_all(creates).await;

    let deadline = Duration::from_secs(600 + 120 * c as u64);
    let mut ended: Vec<Option<Value>> = vec![None; c];
    let mut last_report = Instant::now();
    while ended.iter().any(Option::is_none) {
        tokio::time::sleep(Duration::from_millis(200)).await;
        for (i, id) in ids.iter().enumerate() {
            if ended[i].is_none() {
                let job = job_json(&students[i], url, *id).await;
                if ["finished", "failed", "stopped", "interrupted"].contains(&job["status"].as_str().unwrap_or("")) {
                    ended[i] = Some(job);
                }
            }
        }
        let done = ended.iter().flatten().count();
        if last_report.elapsed() > Duration::from_secs(30) {
            eprintln!("class: {done}/{c} ended after {} s", t0.elapsed().as_secs());
            last_report = Instant::now();
        }
        assert!(
            t0.elapsed() < deadline,
            "class: only {done}/{c} ended in {} s",
            deadline.as_secs()
        );
    }
    let wall = t0.elapsed();
    let server_cpu = ProcStats::cpu_seconds(server.pid).unwrap() - cpu_before;
    let t1 = Instant::now();
    let peak = watch.peak();
    let samples = sampler.finish().await;
    let (settled, after) = settle(server, before).await;

    let jobs: Vec<Value> = ended.into_iter().flatten().collect();
    let finished: Vec<usize> = (0..c).filter(|&i| jobs[i]["status"] == "finished").collect();
    let mut rewards = Vec::new();
    for &i in &finished {
        if let Some(r) = final_mean_reward(&students[i], url, ids[i]).await {
            rewards.push(r);
        }
    }
    let ms = |j: &Value, key: &str| j[key].as_f64().unwrap_or(f64::NAN);
    let training: Vec<f64> = jobs
        .iter()
        .map(|j| (ms(j, "finished_ms") - ms(j, "started_ms")) / 1000.0)
        .collect();
    let waiting: Vec<f64> = jobs
        .iter()
        .map(|j| (ms(j, "started_ms") - ms(j, "created_ms")) / 1000.0)
        .collect();
    let steps = jobs[0]["total_timesteps"].as_u64().unwrap_or(0);
    let solved = rewards.iter().filter(|&&r| r >= SOLVED).count();
    let trained: Vec<f64> = jobs
        .iter()
        .map(|j| j["num_timesteps"].as_f64().unwrap_or(f64::NAN))
        .collect();
    let stopped = jobs.iter().filter(|j| j["stop_reason"] == "reward_threshold").count();

    let how = if stop {
        let (eval_freq, n, reward) = STOP_WHEN_SOLVED;
        format!(", stopping when solved (eval_freq {eval_freq}, {n} episodes, stop_at_reward {reward})")
    } else {
        String::new()
    };
    let on = match &server.engine {
        None => format!("{WORKERS} workers"),
        Some(engine) => format!("{} `reforco worker`s through the engine", engine.workers.len()),
    };
    println!("\n## A class: {c} students start CartPole-v1 `tuned` ({steps} steps{how}) at once, {on}");
    table(
        "Jobs",
        &["", "value"],
        &[
            vec!["s from the first start to the last finished".into(), secs(wall)],
            vec!["finished".into(), format!("{} / {c}", finished.len())],
            vec![
                "s training, each: min / median / max".into(),
                min_median_max(training, 1),
            ],
            vec!["s queued, each: min / median / max".into(), min_median_max(waiting, 1)],
            vec![
                "final evaluation mean reward: min / median / max".into(),
                min_median_max(rewards.clone(), 1),
            ],
            vec![
                format!("final evaluation mean reward ≥ {SOLVED}"),
                format!("{solved} / {c}"),
            ],
            vec![
                "steps trained, each: min / median / max".into(),
                min_median_max(trained, 0),
            ],
            vec!["stopped when solved".into(), format!("{stopped} / {c}")],
            vec![
                "jobs per minute".into(),
                format!("{:.1}", c as f64 * 60.0 / wall.as_secs_f64()),
            ],
            vec![
                "web node CPU meanwhile, in cores (its CPU seconds / wall seconds)".into(),
                format!("{:.3}", server_cpu / wall.as_secs_f64()),
            ],
        ],
    );
    if server.engine.is_some() {
        let instructor = common::bearer_client(common::INSTRUCTOR_TOKEN);
        let view = common::get_json(&instructor, &format!("{url}/api/instructor/workers")).await;
        let delay = &view["event_delay"];
        table(
            "Worker → web node: each message's delay (worker's send time to the web node's arrival)",
            &["messages", "mean ms", "max ms"],
            &[vec![
                delay["count"].to_string(),
                format!("{:.2}", delay["mean_ms"].as_f64().unwrap_or(f64::NAN)),
                delay["max_ms"].to_string(),
            ]],
        );
    }
    table(
        "Server resources",
        &STATS_HEADER,
        &[
            stats_row("before", before),
            stats_row("peak while training", peak),
            stats_row(&settled_label(settled), after),
        ],
    );
    let rows: Vec<Vec<String>> = samples.iter().map(|(label, s)| latency_row(label, s, t0..t1)).collect();
    table("Latency while the class trains", &LATENCY_HEADER, &rows);
}

// ---------------------------------------------------------------------------------------------
// Hostile scripts beside a class

/// Classmates who train CartPole and read lessons while the hostile students send their scripts.
const CLASSMATES: usize = 20;

/// Ten students each send one of `common::hostile`'s scripts through the check, the env list, the
/// stepper, the export and training, all at once, while twenty classmates train CartPole-v1
/// `tuned` and the sampler reads a lesson and the env list.
async fn hostile_phase(args: &Args, server: &Server) {
    let url = &server.url;
    let names: Vec<String> = (0..CLASSMATES)
        .map(|i| format!("colega-{i:02}"))
        .chain((0..common::hostile::HOSTILE.len()).map(|i| format!("hostil-{i:02}")))
        .collect();
    let clients = join_new_class(url, "hostil", &names).await;
    let (classmates, hostile) = clients.split_at(CLASSMATES);

    let before = server.stats();
    let watch = ProcWatch::start(server.pid);
    let sampler = Sampler::start(vec![
        Target::kept(&format!("GET {}", args.path), format!("{url}{}", args.path), None),
        Target::kept("GET /api/envs", format!("{url}/api/envs"), Some(&classmates[0])),
    ]);
    let t0 = Instant::now();
    let creates = classmates.iter().enumerate().map(|(i, client)| async move {
        let body = json!({"env": "CartPole-v1", "preset": "tuned", "seed": i + 1, "total_timesteps": 50_000});
        let r = client.post(format!("{url}/api/jobs")).json(&body).send().await.unwrap();
        assert_eq!(r.status().as_u16(), 201);
        r.json::<Value>().await.unwrap()["id"].as_i64().unwrap()
    });
    let attacks = hostile
        .iter()
        .enumerate()
        .map(|(i, client)| async move { (common::hostile::attack(client, url, i).await, client) });
    let (ids, attacks) = tokio::join!(
        futures_util::future::join_all(creates),
        futures_util::future::join_all(attacks)
    );
    let hostile_done = t0.elapsed();
    let mut refused = 0;
    let mut uses = 0;
    let mut wrong = Vec::new();
    for (a, client) in &attacks {
        let mut outcomes: Vec<(&str, Result<(), String>)> = a.uses.clone();
        if let Some(id) = a.job {
            outcomes.push(("job", common::hostile::job_failed_with_a_limit(client, url, id).await));
        }
        for (what, outcome) in outcomes {
            uses += 1;
            match outcome {
                Ok(()) => refused += 1,
                Err(e) => wrong.push(format!("{} through {what}: {e}", a.name)),
            }
        }
    }
    let mut finished = 0;
    for (client, id) in classmates.iter().zip(&ids) {
        let job = common::wait_status(client, url, *id, &["finished", "failed", "stopped", "interrupted"]).await;
        finished += usize::from(job["status"] == "finished");
    }
    let wall = t0.elapsed();
    let t1 = Instant::now();
    let peak = watch.peak();
    let samples = sampler.finish().await;
    let (settled, after) = settle(server, before).await;

    println!(
        "\n## Hostile scripts: {} students each send one through the check, the env list, the stepper, \
         the export and training, while {CLASSMATES} classmates train CartPole-v1 `tuned` (50,000 steps)",
        hostile.len()
    );
    table(
        "Outcomes",
        &["", "value"],
        &[
            vec![
                "hostile uses that failed alone, naming the limit".into(),
                format!("{refused} / {uses}"),
            ],
            vec!["s until every hostile round was answered".into(), secs(hostile_done)],
            vec!["classmates' jobs finished".into(), format!("{finished} / {CLASSMATES}")],
            vec!["s from the first job to the last classmate's end".into(), secs(wall)],
        ],
    );
    for w in &wrong {
        println!("- not as expected: {w}");
    }
    table(
        "Server resources",
        &STATS_HEADER,
        &[
            stats_row("before", before),
            stats_row("peak", peak),
            stats_row(&settled_label(settled), after),
        ],
    );
    let rows: Vec<Vec<String>> = samples.iter().map(|(label, s)| latency_row(label, s, t0..t1)).collect();
    table("Latency meanwhile", &LATENCY_HEADER, &rows);
}
