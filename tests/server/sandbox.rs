//! Students' code runs in child processes: ten students each send a hostile script (memory that
//! grows by a factor in one builtin call or by doubling, nested comprehensions, deep recursion, an
//! endless loop, a slow step; `common::hostile`) through the check, the env list, the stepper,
//! training and the export, while twenty classmates train CartPole and read lessons. The server's
//! memory stays under its bound, no classmate's request fails, their jobs finish, each hostile use
//! fails with its own message naming the limit, and a restart afterwards resumes none of the
//! hostile jobs.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Duration;

use crate::common;

use common::hostile::{attack, job_failed_with_a_limit, HOSTILE};
use common::spawn;

use reforco::sandbox::SERVER_RSS_BOUND_BYTES as SERVER_RSS_BOUND;

fn rss_bytes() -> u64 {
    common::ProcStats::of(std::process::id()).unwrap().rss_kib << 10
}

#[tokio::test(flavor = "multi_thread")]
async fn a_class_with_hostile_scripts_keeps_training_and_reading() {
    let app = spawn(2, None).await;
    let slugs: Vec<String> = std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/lessons"))
        .unwrap()
        .filter_map(|e| e.unwrap().file_name().to_str()?.strip_suffix(".md").map(str::to_string))
        .collect();
    assert!(slugs.len() >= 10, "{slugs:?}");

    // Twenty classmates: a CartPole job each, then lessons and the env list read over and over
    // until the hostile ten are done.
    let mut good_jobs = Vec::new();
    for i in 0..20 {
        good_jobs.push(app.create(common::small(10_000), &format!("colega{i}")).await);
    }
    let done = Arc::new(AtomicBool::new(false));
    let peak = Arc::new(AtomicU64::new(0));
    let mut readers = Vec::new();
    for i in 0..20 {
        let (client, url, slugs, done, peak) = (
            app.client_as(&format!("colega{i}")).await,
            app.url.clone(),
            slugs.clone(),
            done.clone(),
            peak.clone(),
        );
        readers.push(tokio::spawn(async move {
            let mut reads = 0usize;
            while !done.load(Ordering::SeqCst) {
                let path = format!("/lessons/{}", slugs[(i + reads) % slugs.len()]);
                for path in [path.as_str(), "/api/envs"] {
                    let r = client.get(format!("{url}{path}")).send().await.unwrap();
                    assert_eq!(r.status(), 200, "{path}");
                }
                peak.fetch_max(rss_bytes(), Ordering::SeqCst);
                reads += 1;
                tokio::time::sleep(Duration::from_millis(20)).await;
            }
            reads
        }));
    }

    let mut hostile_jobs = Vec::new();
    for i in 0..HOSTILE.len() {
        let client = app.client_as(&format!("hostil{i}")).await;
        let a = attack(&client, &app.url, i).await;
        for (what, outcome) in &a.uses {
            if let Err(e) = outcome {
                panic!("{} through {what}: {e}", a.name);
            }
        }
        if let Some(id) = a.job {
            hostile_jobs.push((a.name, client, id));
        }
    }
    assert!(hostile_jobs.len() >= 8, "the jobs whose reset grows are accepted");
    for (name, client, id) in &hostile_jobs {
        if let Err(e) = job_failed_with_a_limit(client, &app.url, *id).await {
            panic!("{name}'s job: {e}");
        }
    }
    for id in &good_jobs {
        let job = app.wait_status(*id, &["finished", "failed"]).await;
        assert_eq!(job["status"], "finished", "{job}");
    }
    done.store(true, Ordering::SeqCst);
    let mut reads = 0;
    for r in readers {
        reads += r.await.expect("no classmate's request failed");
    }
    assert!(reads > 20, "the classmates read lessons throughout: {reads}");
    let peak = peak.load(Ordering::SeqCst);
    assert!(peak < SERVER_RSS_BOUND, "the server's RSS peaked at {} MiB", peak >> 20);

    // A restart starts cleanly and resumes none of the hostile jobs.
    let dir = app.shutdown().await;
    let again = spawn(2, Some(dir)).await;
    let (s, _) = again.get("/healthz").await;
    assert_eq!(s, 200);
    for (name, _, id) in &hostile_jobs {
        let (_, job) = again.get(&format!("/api/jobs/{id}")).await;
        assert_eq!(job["status"], "failed", "{name}: {job}");
    }
    again.shutdown().await;
}
