//! The server under hostile or crowded use: slow clients, floods from one address, idle
//! connections, and hundreds of websocket viewers that stop reading. Each test asserts a bound on
//! what the server holds (connections, threads, memory), not how fast it answers: the speeds are
//! the benchmark's (`examples/server_load.rs`).

use crate::common;

use std::net::SocketAddr;
use std::path::Path;
use std::time::{Duration, Instant};

use futures_util::StreamExt;
use serde_json::json;
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio::net::TcpStream;

/// A connection to `server` from the local address `from` (any of 127.0.0.0/8 is this machine).
async fn connect_from(from: &str, server: SocketAddr) -> TcpStream {
    common::connect_from(from.parse().unwrap(), server).await.unwrap()
}

/// Reads until the server closes the connection (or `within` passes): what it sent, and whether it closed.
async fn read_to_close(stream: &mut TcpStream, within: Duration) -> (String, bool) {
    let mut got = Vec::new();
    let closed = tokio::time::timeout(within, stream.read_to_end(&mut got)).await.is_ok();
    (String::from_utf8_lossy(&got).into_owned(), closed)
}

/// Connections that trickle their headers, or send nothing, are closed after the header-read timeout;
/// a flood from one address gets a `503` with `Retry-After` past its cap while another address is served
/// at once; an idle kept-alive connection is closed too; and the slots come back when the flood leaves.
#[tokio::test(flavor = "multi_thread")]
async fn slow_and_flooding_clients_are_bounded_and_spare_the_others() {
    const CAP: usize = 40;
    let app = common::spawn_with(1, None, |s| {
        s.connections.max_per_ip = CAP;
        s.connections.header_read_timeout = Duration::from_secs(2);
    })
    .await;
    let server: SocketAddr = app.url.trim_start_matches("http://").parse().unwrap();

    // 3 × CAP connections from 127.0.0.2, each with half a request line, then silence.
    let mut flood = Vec::new();
    for _ in 0..3 * CAP {
        let mut s = connect_from("127.0.0.2", server).await;
        let _ = s.write_all(b"GET /healthz HTTP/1.1\r\nHo").await;
        flood.push(s);
    }
    // Everyone else is served meanwhile.
    let (status, body) = app.get("/healthz").await;
    assert_eq!(status, 200, "{body}");

    // Those past the cap were told why and closed at once; the others are held, until the timeout.
    let started = Instant::now();
    let mut refused = 0;
    let mut held = Vec::new();
    for mut s in flood {
        let (text, closed) = read_to_close(&mut s, Duration::from_millis(100)).await;
        if closed && text.starts_with("HTTP/1.1 503") {
            assert!(text.contains("Retry-After: 5"), "{text}");
            refused += 1;
        } else {
            held.push(s);
        }
    }
    assert_eq!((held.len(), refused), (CAP, 2 * CAP));
    for s in &mut held {
        let (_, closed) = read_to_close(s, Duration::from_secs(5)).await;
        assert!(
            closed,
            "a connection that trickles its headers is closed by the header-read timeout"
        );
    }
    assert!(started.elapsed() < Duration::from_secs(6), "{:?}", started.elapsed());
    drop(held);

    // An idle kept-alive connection is closed too, after its response.
    let mut idle = connect_from("127.0.0.3", server).await;
    idle.write_all(b"GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n")
        .await
        .unwrap();
    let mut first = [0u8; 12];
    idle.read_exact(&mut first).await.unwrap();
    assert_eq!(&first, b"HTTP/1.1 200");
    let (_, closed) = read_to_close(&mut idle, Duration::from_secs(5)).await;
    assert!(closed, "an idle keep-alive connection is closed");

    // The flood's slots are back: the address may open CAP connections again.
    let deadline = Instant::now() + Duration::from_secs(5);
    let mut again = Vec::new();
    while again.len() < CAP {
        let mut s = connect_from("127.0.0.2", server).await;
        s.write_all(b"GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n").await.unwrap();
        let mut head = [0u8; 12];
        s.read_exact(&mut head).await.unwrap();
        if &head == b"HTTP/1.1 200" {
            again.push(s);
        } else {
            assert!(Instant::now() < deadline, "the slots did not come back");
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
    }
    app.shutdown().await;
}

/// Reads one response from `stream`: its head, and its body by `Content-Length`.
async fn read_response(stream: &mut TcpStream) -> (String, Vec<u8>) {
    let mut got = Vec::new();
    let mut byte = [0u8; 1];
    while !got.ends_with(b"\r\n\r\n") {
        stream.read_exact(&mut byte).await.expect("a response head");
        got.push(byte[0]);
    }
    let head = String::from_utf8(got).unwrap().to_ascii_lowercase();
    let length: usize = head
        .lines()
        .find_map(|l| l.strip_prefix("content-length: "))
        .map_or(0, |n| n.trim().parse().unwrap());
    let mut body = vec![0u8; length];
    stream.read_exact(&mut body).await.unwrap();
    (head, body)
}

/// A request refused before its body was read (here 401, an upload without a session) leaves its
/// connection usable: the rest of the body is read, so the client's next request on the same connection
/// is answered. A body too long to read through ends the connection, and its response says so.
#[tokio::test(flavor = "multi_thread")]
async fn a_refused_body_leaves_its_connection_usable_or_says_it_is_closed() {
    use reforco::web::leftover::DRAIN_BYTES;
    let app = common::spawn(1, None).await;
    let server: SocketAddr = app.url.trim_start_matches("http://").parse().unwrap();
    let upload = |length: u64| {
        format!(
            "POST /api/uploads HTTP/1.1\r\nHost: x\r\nContent-Type: application/zip\r\nContent-Length: {length}\r\n\r\n"
        )
    };

    let mut stream = common::connect_from("127.0.0.4".parse().unwrap(), server)
        .await
        .unwrap();
    stream.write_all(upload(200_000).as_bytes()).await.unwrap();
    // The body comes after the handler has refused the request, as it does over a real network.
    tokio::time::sleep(Duration::from_millis(200)).await;
    stream.write_all(&vec![7u8; 200_000]).await.unwrap();
    let (head, body) = read_response(&mut stream).await;
    assert!(head.starts_with("http/1.1 401"), "{head}");
    assert!(!head.contains("connection: close"), "{head}");
    assert!(String::from_utf8_lossy(&body).contains("sign_in_required"));
    stream
        .write_all(b"GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n")
        .await
        .unwrap();
    let (head, _) = tokio::time::timeout(Duration::from_secs(5), read_response(&mut stream))
        .await
        .expect("the next request on the connection is answered");
    assert!(head.starts_with("http/1.1 200"), "{head}");

    let mut stream = common::connect_from("127.0.0.4".parse().unwrap(), server)
        .await
        .unwrap();
    stream.write_all(upload(DRAIN_BYTES + 1).as_bytes()).await.unwrap();
    let (head, _) = read_response(&mut stream).await;
    assert!(head.starts_with("http/1.1 401"), "{head}");
    assert!(head.contains("connection: close"), "{head}");
    let (_, closed) = read_to_close(&mut stream, Duration::from_secs(5)).await;
    assert!(closed, "the server closes the connection it said it would");
    app.shutdown().await;
}

/// A server process killed however the test ends: a failed assertion must not leave it training for hours.
struct KillOnDrop(std::process::Child);

impl Drop for KillOnDrop {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Threads and resident memory (MiB) of process `pid`.
fn threads_and_rss_mib(pid: u32) -> (u64, u64) {
    let now = common::ProcStats::of(pid).unwrap();
    (now.threads, now.rss_kib / 1024)
}

/// 300 viewers of one long job open its websocket at once and read only their first message. The server
/// shares the job's history between them (it once copied it to each) and queues their store reads as tasks
/// (it once parked a thread for each): threads stay few and memory stays within tens of MiB, and both come
/// back down when they leave. The job trains on meanwhile and stops when asked.
#[tokio::test(flavor = "multi_thread")]
async fn viewers_that_stop_reading_hold_little_and_give_it_back() {
    const VIEWERS: usize = 300;
    let dir = tempfile::tempdir().unwrap();
    let p = common::start_process(Path::new(env!("CARGO_BIN_EXE_reforco")), dir.path(), 1);
    let pid = p.child.id();
    let url = p.url.clone();
    let _server = KillOnDrop(p.child);
    let token = common::join(&url, "ana").await.token;
    let client = common::bearer_client(&token);
    let job: serde_json::Value = client
        .post(format!("{}/api/jobs", url))
        .json(&json!({"env": "CartPole-v1", "total_timesteps": 2_000_000, "seed": 1}))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let id = job["id"].as_i64().unwrap();
    // A history worth copying: a few thousand episodes and a few dozen progress records.
    let deadline = Instant::now() + Duration::from_secs(60);
    loop {
        let j: serde_json::Value = client
            .get(format!("{}/api/jobs/{id}", url))
            .send()
            .await
            .unwrap()
            .json()
            .await
            .unwrap();
        if j["num_timesteps"].as_u64().unwrap_or(0) >= 60_000 {
            break;
        }
        assert!(Instant::now() < deadline, "the job does not train: {j}");
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    let (threads_before, rss_before) = threads_and_rss_mib(pid);

    let ws_url = format!("{}/api/jobs/{id}/ws", url.replacen("http", "ws", 1));
    let opens = (0..VIEWERS).map(|_| {
        let ws_url = ws_url.clone();
        let token = token.clone();
        async move {
            use tokio_tungstenite::tungstenite::client::IntoClientRequest;
            let mut request = ws_url.into_client_request().unwrap();
            request
                .headers_mut()
                .insert("authorization", format!("Bearer {token}").parse().unwrap());
            let (mut ws, _) = tokio_tungstenite::connect_async(request).await.unwrap();
            ws.next().await.unwrap().unwrap();
            ws // and never read again
        }
    });
    let viewers = futures_util::future::join_all(opens).await;
    let mut peak = threads_and_rss_mib(pid);
    for _ in 0..20 {
        tokio::time::sleep(Duration::from_millis(100)).await;
        let now = threads_and_rss_mib(pid);
        peak = (peak.0.max(now.0), peak.1.max(now.1));
    }
    drop(viewers);
    let deadline = Instant::now() + Duration::from_secs(30);
    let after = loop {
        let now = threads_and_rss_mib(pid);
        if now.0 <= threads_before + 8 || Instant::now() > deadline {
            break now;
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    };
    eprintln!(
        "{VIEWERS} viewers: threads {threads_before} → {} → {}, RSS {rss_before} → {} → {} MiB",
        peak.0, after.0, peak.1, after.1
    );
    assert!(peak.0 <= threads_before + 24, "threads: {threads_before} → {}", peak.0);
    assert!(peak.1 <= rss_before + 200, "RSS: {rss_before} → {} MiB", peak.1);
    assert!(after.0 <= threads_before + 8, "threads after: {}", after.0);
    assert!(
        after.1 <= rss_before + 120,
        "RSS after the viewers left: {} MiB",
        after.1
    );

    let r = client.post(format!("{}/api/jobs/{id}/stop", url)).send().await.unwrap();
    assert_eq!(r.status().as_u16(), 200);
    common::wait_status(&client, &url, id, &["stopped"]).await;
}

/// 500 viewers of a finished job open its websocket at once, read their first message and leave. They
/// share one reading of the stored run (each once read its own copy, and the memory stayed with the process
/// after they left): memory grows by a few MiB, and goes back down when they leave.
#[tokio::test(flavor = "multi_thread")]
async fn viewers_of_a_finished_job_share_its_run_and_give_the_memory_back() {
    const VIEWERS: usize = 500;
    let dir = tempfile::tempdir().unwrap();
    let p = common::start_process(Path::new(env!("CARGO_BIN_EXE_reforco")), dir.path(), 1);
    let pid = p.child.id();
    let url = p.url.clone();
    let _server = KillOnDrop(p.child);
    let token = common::join(&url, "ana").await.token;
    let client = common::bearer_client(&token);
    let job: serde_json::Value = client
        .post(format!("{}/api/jobs", url))
        // A policy that barely learns keeps its episodes short: many of them in few steps.
        .json(
            &json!({"env": "CartPole-v1", "hyperparameters": {"learning_rate": 1e-6, "n_epochs": 1},
            "total_timesteps": 40_000, "seed": 1}),
        )
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let id = job["id"].as_i64().unwrap();
    common::wait_status(&client, &url, id, &["finished"]).await;
    let ws_url = format!("{}/api/jobs/{id}/ws", url.replacen("http", "ws", 1));
    let open = |ws_url: String, token: String| async move {
        use tokio_tungstenite::tungstenite::client::IntoClientRequest;
        let mut request = ws_url.into_client_request().unwrap();
        request
            .headers_mut()
            .insert("authorization", format!("Bearer {token}").parse().unwrap());
        let (mut ws, _) = tokio_tungstenite::connect_async(request).await.unwrap();
        let first = ws.next().await.unwrap().unwrap();
        (ws, first)
    };
    // One viewer first: the run is worth copying (hundreds of episodes), and the server has warmed up.
    let (mut ws, _) = open(ws_url.clone(), token.clone()).await;
    let mut episodes = 0;
    while let Some(Ok(m)) = ws.next().await {
        if m.to_text().is_ok_and(|t| t.contains("\"type\":\"episode\"")) {
            episodes += 1;
        }
    }
    assert!(episodes >= 1000, "a run worth copying: {episodes} episodes");
    let (_, rss_before) = threads_and_rss_mib(pid);

    let viewers = futures_util::future::join_all((0..VIEWERS).map(|_| open(ws_url.clone(), token.clone()))).await;
    assert!(viewers
        .iter()
        .all(|(_, first)| first.to_text().unwrap().contains("\"status\"")));
    let mut peak = threads_and_rss_mib(pid).1;
    for _ in 0..10 {
        tokio::time::sleep(Duration::from_millis(100)).await;
        peak = peak.max(threads_and_rss_mib(pid).1);
    }
    drop(viewers);
    let deadline = Instant::now() + Duration::from_secs(30);
    let after = loop {
        let now = threads_and_rss_mib(pid).1;
        if now <= rss_before + 12 || Instant::now() > deadline {
            break now;
        }
        tokio::time::sleep(Duration::from_millis(200)).await;
    };
    eprintln!("{VIEWERS} viewers of a finished job ({episodes} episodes): RSS {rss_before} → {peak} → {after} MiB");
    // Each viewer with its own copy, kept by the allocator after they left: 26 → 60 → 60 MiB.
    assert!(peak <= rss_before + 24, "RSS: {rss_before} → {peak} MiB");
    assert!(
        after <= rss_before + 12,
        "RSS after the viewers left: {rss_before} → {after} MiB"
    );
}

/// One worker, and Ana queues three jobs before Bia queues one: Bia's starts second, not fourth, and the
/// queue positions the API reports say so before it happens.
#[tokio::test(flavor = "multi_thread")]
async fn a_student_with_many_jobs_does_not_starve_a_classmate() {
    let app = common::spawn(1, None).await;
    let mut ana = Vec::new();
    for _ in 0..3 {
        ana.push(app.create(common::small(60_000), "ana").await);
    }
    let bia = app.create(common::small(60_000), "bia").await;
    let position = |id: i64| {
        let app = &app;
        async move { app.get(&format!("/api/jobs/{id}")).await.1["queue_position"].as_u64() }
    };
    // Ana's first may still be waiting for the worker to pick it up; Bia is next after it either way.
    let (a1, b, a2, a3) = (
        position(ana[0]).await,
        position(bia).await,
        position(ana[1]).await,
        position(ana[2]).await,
    );
    assert!(a1.is_none() || a1 == Some(0), "{a1:?}");
    let first = u64::from(a1.is_some());
    assert_eq!((b, a2, a3), (Some(first), Some(first + 1), Some(first + 2)));
    let mut started = Vec::new();
    for id in [ana[0], bia, ana[1], ana[2]] {
        let job = app.wait_status(id, &["finished"]).await;
        started.push((job["started_ms"].as_u64().unwrap(), id));
    }
    started.sort();
    let order: Vec<i64> = started.iter().map(|s| s.1).collect();
    assert_eq!(order, [ana[0], bia, ana[1], ana[2]]);
    app.shutdown().await;
}

/// Joining and the instructor's sign-in (per address), creating jobs, evaluating and grading (per student)
/// each allow a burst, then
/// answer `429 rate_limited` with `Retry-After`; a refused job leaves no row, and another student is not
/// held back by the first one's limit.
#[tokio::test(flavor = "multi_thread")]
async fn bursts_past_the_rate_limits_get_429_with_retry_after() {
    use reforco::web::rate_limit::Rate;
    let app = common::spawn_with(1, None, |s| {
        let two = Rate {
            burst: 2,
            per: Duration::from_secs(600),
        };
        s.rate_limits.join = Rate {
            burst: 3,
            per: Duration::from_secs(600),
        };
        s.rate_limits.create_job = two;
        s.rate_limits.evaluate = two;
        s.rate_limits.grade = two;
        s.rate_limits.instructor_sign_in = two;
    })
    .await;
    let ana = app.client_as("ana").await;
    let bia = app.client_as("bia").await;
    let limited = |r: reqwest::Response| async move {
        let status = r.status().as_u16();
        let retry: u64 = r
            .headers()
            .get("retry-after")
            .map(|v| v.to_str().unwrap().parse().unwrap())
            .unwrap_or(0);
        let body: serde_json::Value = r.json().await.unwrap();
        assert_eq!(
            (status, body["error"]["code"].as_str()),
            (429, Some("rate_limited")),
            "{body}"
        );
        assert!((1..=300).contains(&retry), "Retry-After: {retry}");
    };

    // Joining: ana and bia took two of the address's three; one more, then 429 (and for resume codes too).
    let join = |name: &str| {
        reqwest::Client::new()
            .post(format!("{}/api/students", app.url))
            .json(&json!({"display_name": name, "class_code": "ABERTA"}))
            .send()
    };
    assert_eq!(join("caio").await.unwrap().status().as_u16(), 201);
    limited(join("davi").await.unwrap()).await;
    let resume = reqwest::Client::new()
        .post(format!("{}/api/students/resume", app.url))
        .json(&json!({"resume_code": "AAAA-BBBB-CCCC"}))
        .send()
        .await
        .unwrap();
    limited(resume).await;

    // Guessing the instructor's token: two tries from this address, then 429 even for the right one.
    let sign_in = |token: &str| {
        reqwest::Client::new()
            .post(format!("{}/api/instructor/session", app.url))
            .json(&json!({ "token": token }))
            .send()
    };
    for guess in ["palpite-errado-0123456789", "outro-palpite-0123456789"] {
        assert_eq!(sign_in(guess).await.unwrap().status().as_u16(), 401);
    }
    limited(sign_in(common::INSTRUCTOR_TOKEN).await.unwrap()).await;

    // Creating jobs.
    let create = |c: &reqwest::Client| c.post(format!("{}/api/jobs", app.url)).json(&common::small(512)).send();
    let mut made = Vec::new();
    for _ in 0..2 {
        let r = create(&ana).await.unwrap();
        assert_eq!(r.status().as_u16(), 201);
        made.push(r.json::<serde_json::Value>().await.unwrap()["id"].as_i64().unwrap());
    }
    limited(create(&ana).await.unwrap()).await;
    assert_eq!(app.jobs("").await.len(), 2, "the refused job left no row");
    assert_eq!(
        create(&bia).await.unwrap().status().as_u16(),
        201,
        "bia has her own limit"
    );

    // Evaluating.
    app.wait_status(made[0], &["finished"]).await;
    let evaluate = || {
        ana.post(format!("{}/api/jobs/{}/evaluate", app.url, made[0]))
            .json(&json!({"n_eval_episodes": 5, "n_trajectories": 0}))
            .send()
    };
    for _ in 0..2 {
        assert_eq!(evaluate().await.unwrap().status().as_u16(), 201);
    }
    limited(evaluate().await.unwrap()).await;

    // Grading.
    for _ in 0..2 {
        let r = ana.get(format!("{}/api/checklist", app.url)).send().await.unwrap();
        assert_eq!(r.status().as_u16(), 200);
    }
    limited(ana.get(format!("{}/api/checklist", app.url)).send().await.unwrap()).await;
    limited(ana.post(format!("{}/api/certificate", app.url)).send().await.unwrap()).await;
    app.shutdown().await;
}

/// With every log on (`RUST_LOG=debug`, requests traced), no secret reaches a log line: not the instructor's
/// token, not a student's API token, session cookie, CSRF value or resume code.
#[tokio::test(flavor = "multi_thread")]
async fn no_secret_reaches_a_log_line() {
    use std::process::{Command, Stdio};
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("server.log");
    let mut server = KillOnDrop(
        Command::new(env!("CARGO_BIN_EXE_reforco"))
            .args([
                "serve",
                "--addr",
                "127.0.0.1:0",
                "--workers",
                "1",
                "--instructor-token",
                common::INSTRUCTOR_TOKEN,
            ])
            .arg("--data-dir")
            .arg(dir.path().join("data"))
            .env("RUST_LOG", "debug")
            .stdout(Stdio::piped())
            .stderr(std::fs::File::create(&log).unwrap())
            .spawn()
            .unwrap(),
    );
    let mut line = String::new();
    std::io::BufRead::read_line(&mut std::io::BufReader::new(server.0.stdout.take().unwrap()), &mut line).unwrap();
    let url = line
        .split_whitespace()
        .find(|w| w.starts_with("http://"))
        .unwrap()
        .to_string();

    let ana = common::join(&url, "ana").await;
    let bearer = common::bearer_client(&ana.token);
    let r = bearer
        .post(format!("{url}/api/jobs"))
        .json(&common::small(512))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 201);
    let r = reqwest::Client::new()
        .get(format!("{url}/api/me"))
        .header("cookie", common::cookie_header(&ana.cookies))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 200);
    let r = reqwest::Client::new()
        .post(format!("{url}/api/students/resume"))
        .json(&json!({"resume_code": ana.resume_code}))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 200);
    let r = common::bearer_client(common::INSTRUCTOR_TOKEN)
        .get(format!("{url}/api/instructor/grades"))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 200);
    drop(server);

    let written = std::fs::read_to_string(&log).unwrap();
    assert!(written.lines().count() > 5, "the log was written: {written}");
    let mut secrets = vec![("the instructor's token", common::INSTRUCTOR_TOKEN.to_string())];
    secrets.push(("an API token", ana.token.clone()));
    secrets.push(("a resume code", ana.resume_code.clone()));
    for (name, value) in &ana.cookies {
        secrets.push(("a cookie", format!("{name}={value}")));
        secrets.push(("a cookie's value", value.clone()));
    }
    for (what, secret) in secrets {
        assert!(!written.contains(&secret), "{what} is in the log:\n{written}");
    }
}
