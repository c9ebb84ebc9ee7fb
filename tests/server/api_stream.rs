//! The websocket stream of a job, against the real server: messages in order (status, progress,
//! episodes, frames), a late joiner's history, the stored history of an ended job, and a viewer
//! that never reads, which must not hold the job back.

use crate::common;

use std::time::Duration;

use common::{read_all, small, spawn};
use serde_json::Value;

fn of_type<'a>(messages: &'a [Value], kind: &str) -> Vec<&'a Value> {
    messages.iter().filter(|m| m["type"] == kind).collect()
}

#[tokio::test(flavor = "multi_thread")]
async fn a_viewer_receives_status_progress_episodes_and_frames_in_order() {
    let app = spawn(1, None).await;
    let id = app.create(small(40_000), "ana").await;
    let mut ws = app.ws(id).await;
    let messages = read_all(&mut ws).await;

    let statuses: Vec<&str> = of_type(&messages, "status")
        .iter()
        .map(|m| m["status"].as_str().unwrap())
        .collect();
    assert!(
        statuses == ["queued", "running", "finished"] || statuses == ["running", "finished"],
        "{statuses:?}"
    );
    assert_eq!(messages.last().unwrap()["status"], "finished");
    let progress = common::progress_steps(&messages);
    let rollouts = 40_000u64.div_ceil(256);
    assert_eq!(
        progress,
        (1..=rollouts).map(|i| 256 * i).collect::<Vec<_>>(),
        "every progress record, in order"
    );
    let episodes = of_type(&messages, "episode");
    assert!(!episodes.is_empty());
    assert!(episodes
        .windows(2)
        .all(|w| w[0]["num_timesteps"].as_u64() <= w[1]["num_timesteps"].as_u64()));
    let frames = of_type(&messages, "frame");
    assert!(!frames.is_empty(), "a viewer sees the robot");
    assert!(frames[0]["state"]["x"].is_number() && frames[0]["state"]["theta"].is_number());
    // Within one viewer episode, steps count up; episodes count up.
    assert!(frames.windows(2).all(|w| {
        let (a, b) = (w[0]["episode"].as_u64(), w[1]["episode"].as_u64());
        a < b || (a == b && w[0]["step"].as_u64() < w[1]["step"].as_u64())
    }));
    // Every event of the run comes before the final status; the model and the final evaluation too.
    let pos = |kind: &str| messages.iter().position(|m| m["type"] == kind).unwrap();
    let first_running = messages.iter().position(|m| m["status"] == "running").unwrap();
    assert!(first_running < pos("progress") && first_running < pos("episode"));
    assert!(pos("model") < messages.len() - 1);
    assert!(of_type(&messages, "evaluation")[0]["final"].as_bool().unwrap());
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn a_late_joiner_gets_the_history_first_and_an_ended_job_its_stored_one() {
    let app = spawn(1, None).await;
    let id = app.create(small(400_000), "ana").await;
    app.wait_status(id, &["running"]).await;
    tokio::time::sleep(Duration::from_millis(800)).await;
    let mut late = app.ws(id).await;
    // The history arrives at once: status first, then the progress so far, oldest first.
    let mut first = Vec::new();
    while first.len() < 5 {
        first.push(common::next_json(&mut late).await);
    }
    assert_eq!(first[0]["type"], "status");
    assert_eq!(first[0]["status"], "running");
    assert_eq!(first[1]["type"], "progress");
    assert_eq!(
        first[1]["record"]["time/total_timesteps"], 256.0,
        "the history starts at the beginning"
    );
    app.post(&format!("/api/jobs/{id}/stop"), serde_json::json!({}), "ana")
        .await;
    let rest = read_all(&mut late).await;
    assert_eq!(rest.last().unwrap()["status"], "stopped");
    let live_steps = common::progress_steps(&[first.clone(), rest].concat());
    assert!(
        live_steps.windows(2).all(|w| w[0] < w[1]),
        "no repeat between history and live: {live_steps:?}"
    );

    // After the end, the stored history, then the socket closes.
    app.wait_status(id, &["stopped"]).await;
    tokio::time::sleep(Duration::from_millis(400)).await;
    let mut after = app.ws(id).await;
    let stored = read_all(&mut after).await;
    assert_eq!(stored[0]["status"], "stopped");
    let (_, m) = app.get(&format!("/api/jobs/{id}/metrics?limit=10000")).await;
    assert_eq!(
        common::progress_steps(&stored),
        common::progress_steps(m["progress"].as_array().unwrap()),
        "the stored history is the stored curve"
    );
    let (s, e) = app.get("/api/jobs/999/ws").await;
    assert_eq!((s, e["error"]["code"].as_str()), (404, Some("job_not_found")));
    app.shutdown().await;
}

/// A viewer that connects and never reads. The job must run at the speed of an unwatched twin
/// (within a wide margin: this is a check that it is not held back, not a benchmark; the
/// benchmark is `bench/ws_viewers.sh`) and other viewers must still get everything.
#[tokio::test(flavor = "multi_thread")]
async fn a_viewer_that_never_reads_does_not_hold_the_job_back() {
    let app = spawn(1, None).await;
    let fps = |job: Value| {
        job["num_timesteps"].as_f64().unwrap() * 1000.0
            / (job["finished_ms"].as_f64().unwrap() - job["started_ms"].as_f64().unwrap())
    };
    let twin = app.create(small(150_000), "ana").await;
    let alone = fps(app.wait_status(twin, &["finished"]).await);

    let id = app.create(small(150_000), "ana").await;
    let _stuck = app.ws(id).await; // never read
    let mut reader = app.ws(id).await;
    let messages = read_all(&mut reader).await;
    assert_eq!(
        messages.last().unwrap()["status"],
        "finished",
        "the reading viewer got to the end"
    );
    let watched = fps(app.wait_status(id, &["finished"]).await);
    assert!(
        watched > 0.5 * alone,
        "watched by a stuck viewer: {watched:.0} steps/s, alone: {alone:.0} steps/s"
    );
    app.shutdown().await;
}

/// A page of another origin that opens a job's websocket (the browser would send the student's
/// cookie along) is refused before the upgrade; the server's own pages, and clients that are not
/// browsers (no `Origin`), are not.
#[tokio::test(flavor = "multi_thread")]
async fn a_foreign_origin_cannot_open_a_jobs_websocket() {
    use tokio_tungstenite::tungstenite::client::IntoClientRequest;
    use tokio_tungstenite::tungstenite::Error;
    let app = spawn(1, None).await;
    let id = app.create(small(2048), "ana").await;
    let token = app.token("ana").await;
    let open = |origin: Option<String>| {
        let url = format!("{}/api/jobs/{id}/ws", app.url.replacen("http", "ws", 1));
        let mut request = url.into_client_request().unwrap();
        let headers = request.headers_mut();
        headers.insert("authorization", format!("Bearer {token}").parse().unwrap());
        if let Some(o) = origin {
            headers.insert("origin", o.parse().unwrap());
        }
        tokio_tungstenite::connect_async(request)
    };
    match open(Some("http://evil.example".into())).await {
        Err(Error::Http(response)) => {
            assert_eq!(response.status(), 403);
            let body: Value = serde_json::from_slice(response.body().as_deref().unwrap_or_default()).unwrap();
            assert_eq!(body["error"]["code"], "origin_refused", "{body}");
        }
        other => panic!("a foreign origin was not refused: {:?}", other.map(|_| ())),
    }
    assert!(open(Some(app.url.clone())).await.is_ok(), "the server's own origin");
    assert!(open(None).await.is_ok(), "a client that is not a browser");
    app.shutdown().await;
}
