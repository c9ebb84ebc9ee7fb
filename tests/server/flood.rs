//! A flood of made-up students (issue 22): 200 joins to the open class from 20 addresses, each
//! made-up student queueing all the jobs it may. The class as a whole takes only so many joins, the
//! flooded class fills only its own share of the queue (keeping room for a student with nothing
//! queued), and a real student of another class starts at the next slot that frees.

use std::net::{IpAddr, Ipv4Addr};
use std::time::{Duration, Instant};

use crate::common;

use common::{bearer_client, join_from, spawn, Joined};
use reforco::jobs::Limits;
use reforco::web::rate_limit::RateLimitSettings;
use reqwest::Method;
use serde_json::{json, Value};

/// Addresses the flood comes from, and joins tried from each.
const ADDRESSES: u8 = 20;
const JOINS_PER_ADDRESS: usize = 10;

/// A made-up student's job: long enough that the flood's queue takes minutes to drain on 2 workers.
fn flood_job() -> Value {
    json!({"env": "CartPole-v1", "total_timesteps": 200_000})
}

async fn create(url: &str, token: &str, body: &Value) -> (u16, Value, Option<String>) {
    let r = bearer_client(token)
        .post(format!("{url}/api/jobs"))
        .json(body)
        .send()
        .await
        .unwrap();
    let retry = r.headers().get("retry-after").map(|v| v.to_str().unwrap().to_string());
    (r.status().as_u16(), r.json().await.unwrap(), retry)
}

#[tokio::test(flavor = "multi_thread")]
async fn a_flood_of_made_up_students_cannot_lock_out_a_real_one() {
    let app = spawn(2, None).await;
    let (s, class) = app
        .instructor(
            Method::POST,
            "/api/instructor/classes",
            Some(json!({"name": "Turma real"})),
        )
        .await;
    assert_eq!(s, 201, "{class}");
    let code = serde_json::from_str::<Value>(&class).unwrap()["code"]
        .as_str()
        .unwrap()
        .to_string();
    let real = join_from(&app.url, None, "Rita", &code).await.unwrap();
    let real_in_open_class = join_from(&app.url, None, "Olga", "ABERTA").await.unwrap();

    // 200 joins from 20 addresses at once.
    let joins = (0..ADDRESSES).flat_map(|a| {
        let from = IpAddr::V4(Ipv4Addr::new(127, 0, 1, 10 + a));
        let url = app.url.clone();
        (0..JOINS_PER_ADDRESS).map(move |i| {
            let url = url.clone();
            tokio::spawn(async move { join_from(&url, Some(from), &format!("falso {a}-{i}"), "ABERTA").await })
        })
    });
    let mut made_up: Vec<Joined> = Vec::new();
    let mut refused = 0;
    for join in joins.collect::<Vec<_>>() {
        match join.await.unwrap() {
            Ok(j) => made_up.push(j),
            Err((status, body)) => {
                assert_eq!(
                    (status, body["error"]["code"].as_str()),
                    (429, Some("rate_limited")),
                    "{body}"
                );
                assert!(
                    body["error"]["message"].as_str().unwrap().contains("nesta turma"),
                    "{body}"
                );
                refused += 1;
            }
        }
    }
    let burst = RateLimitSettings::default().join_class.burst as usize;
    assert!(
        made_up.len() >= burst.min(2) && made_up.len() <= burst + 2,
        "{} joined",
        made_up.len()
    );
    assert_eq!(made_up.len() + refused, usize::from(ADDRESSES) * JOINS_PER_ADDRESS);

    // Every made-up student queues all it may; past the class's share the queue says when there is room.
    let limits = Limits::default();
    let mut queued = 0;
    let mut full = None;
    for j in &made_up {
        for _ in 0..limits.max_active_per_owner {
            match create(&app.url, &j.token, &flood_job()).await {
                (201, _, _) => queued += 1,
                (503, body, retry) => {
                    assert_eq!(body["error"]["code"], "queue_full", "{body}");
                    full = Some((body, retry));
                }
                (s, body, _) => panic!("{s} {body}"),
            }
        }
    }
    let (body, retry) = full.expect("the flood fills the class's share");
    let message = body["error"]["message"].as_str().unwrap();
    assert!(
        message.contains("da sua turma") && message.contains("lugar"),
        "{message}"
    );
    assert!(retry.is_some_and(|r| r.parse::<u64>().unwrap() >= 1), "{body}");
    let waiting = limits.max_queued_per_class;
    assert!(queued >= waiting, "{queued} made-up jobs in");

    // A real student of the open class with nothing queued still gets in.
    let (s, olga, _) = create(&app.url, &real_in_open_class.token, &common::small(2048)).await;
    assert_eq!(s, 201, "{olga}");

    // The real student of another class goes first in the queue and starts at the next free slot,
    // long before the flood's queue has drained.
    let asked = Instant::now();
    let (s, rita, _) = create(&app.url, &real.token, &common::small(2048)).await;
    assert_eq!(s, 201, "{rita}");
    assert!(
        rita["status"] == "running" || rita["queue_position"] == 0,
        "the real student's job is next: {rita}"
    );
    let id = rita["id"].as_i64().unwrap();
    app.wait_status(id, &["running", "finished"]).await;
    let started_after = asked.elapsed();
    let real_owner = real.id.to_string();
    let flood_waiting = app
        .jobs("status=queued&limit=200")
        .await
        .iter()
        .filter(|j| j["owner"] != real_owner.as_str())
        .count();
    assert!(
        flood_waiting >= waiting - 2,
        "it started before the flood drained: {flood_waiting} made-up jobs still wait"
    );
    println!(
        "flood: {} joined, {refused} joins refused, {queued} jobs queued; the real student's job started \
         after {:.1} s with {flood_waiting} made-up jobs waiting",
        made_up.len(),
        started_after.as_secs_f64()
    );
    assert!(started_after < Duration::from_secs(60), "{started_after:?}");
    app.wait_status(id, &["finished"]).await;
}
