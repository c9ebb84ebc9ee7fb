//! The server on a disk that fills up, on a small tmpfs (mounting needs root: without it the test says so
//! loudly and skips, unless `REFORCO_REQUIRE_TMPFS=1`). A job that trains while the disk fills fails with
//! `disk_full`, its status and checkpoints' rows written (nothing left `running`, no file without its row);
//! `/healthz` says `degraded` (and the instructor's `/api/instructor/health` why); new jobs get `507 disk_full`; the failed job can be deleted; once
//! there is room again everything works. On a read-only disk the server starts read-only, serving lessons
//! and finished jobs and refusing new ones with `503 read_only`.

use crate::common;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

use serde_json::Value;

/// A tmpfs mounted for one test, unmounted when dropped.
struct Tmpfs {
    dir: tempfile::TempDir,
}

impl Tmpfs {
    fn mount(size: &str) -> Option<Tmpfs> {
        let required = std::env::var("REFORCO_REQUIRE_TMPFS").is_ok_and(|v| v == "1");
        let dir = tempfile::tempdir().unwrap();
        let out = Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(dir.path())
            .output();
        match out {
            Ok(o) if o.status.success() => Some(Tmpfs { dir }),
            other => {
                let why = match other {
                    Ok(o) => String::from_utf8_lossy(&o.stderr).into_owned(),
                    Err(e) => e.to_string(),
                };
                assert!(!required, "cannot mount a tmpfs (REFORCO_REQUIRE_TMPFS=1): {why}");
                eprintln!("\n******** SKIPPING DISK TEST: cannot mount a tmpfs (needs root): {why} ********\n");
                None
            }
        }
    }

    fn path(&self) -> &Path {
        self.dir.path()
    }

    fn remount_read_only(&self) {
        let ok = Command::new("mount")
            .args(["-o", "remount,ro"])
            .arg(self.path())
            .status()
            .unwrap();
        assert!(ok.success());
    }
}

impl Drop for Tmpfs {
    fn drop(&mut self) {
        let _ = Command::new("umount").arg("-l").arg(self.dir.path()).status();
    }
}

/// Fills the file system of `dir` until a write fails; returns the file that holds it.
fn fill(dir: &Path) -> PathBuf {
    let path = dir.join("enchimento");
    let mut f = std::fs::File::create(&path).unwrap();
    let chunk = vec![1u8; 64 << 10];
    while f.write_all(&chunk).and_then(|_| f.flush()).is_ok() {}
    path
}

async fn wait_for(app: &common::App, what: &str, mut ok: impl FnMut(&Value) -> bool, path: &str) -> Value {
    let deadline = Instant::now() + Duration::from_secs(60);
    loop {
        let (_, v) = app.get(path).await;
        if ok(&v) {
            return v;
        }
        assert!(Instant::now() < deadline, "{what}: {v}");
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

#[tokio::test(flavor = "multi_thread")]
async fn a_full_disk_fails_the_job_cleanly_and_a_read_only_one_still_serves() {
    let Some(disk) = Tmpfs::mount("16m") else { return };
    let data = disk.path().join("data");
    let app = common::spawn_with(1, None, |s| {
        s.data_dir = data.clone();
        s.disk.min_free_bytes = 1 << 20;
        s.disk.reserve_bytes = 1 << 20;
    })
    .await;
    let (_, h) = app.get("/api/instructor/health").await;
    assert_eq!(h["status"], "ok", "{h}");
    let token = app.token("ana").await;
    let done = app.create(common::small(2048), "ana").await;
    app.wait_status(done, &["finished"]).await;

    // A long job trains; the disk fills up under it.
    let id = app.create(common::small(2_000_000), "ana").await;
    wait_for(
        &app,
        "the job trains",
        |j| j["num_timesteps"].as_u64() > Some(0),
        &format!("/api/jobs/{id}"),
    )
    .await;
    let filler = fill(disk.path());
    let job = app.wait_status(id, &["failed"]).await;
    let error = job["error"].as_str().unwrap();
    eprintln!("the job failed with: {error}");
    assert!(
        error.contains("disk_full") && error.contains("disco do servidor está cheio"),
        "{error}"
    );

    let (_, h) = app.get("/api/instructor/health").await;
    assert_eq!(
        (h["status"].as_str(), h["disk"]["code"].as_str()),
        (Some("degraded"), Some("disk_full")),
        "{h}"
    );
    let (status, body) = app.post("/api/jobs", common::small(2048), "ana").await;
    assert_eq!(
        (status, body["error"]["code"].as_str()),
        (507, Some("disk_full")),
        "{body}"
    );

    // Every checkpoint on disk has its row, and every row its file.
    let (_, listed) = app.get(&format!("/api/jobs/{id}/checkpoints")).await;
    let rows: std::collections::BTreeSet<u64> = listed["checkpoints"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| c["num_timesteps"].as_u64().unwrap())
        .collect();
    let on_disk: std::collections::BTreeSet<u64> = std::fs::read_dir(data.join(format!("checkpoints/job-{id}")))
        .map(|d| {
            d.filter_map(|e| {
                let name = e.unwrap().file_name().into_string().unwrap();
                name.strip_prefix("ppo_model_")?
                    .strip_suffix("_steps.safetensors")?
                    .parse()
                    .ok()
            })
            .collect()
        })
        .unwrap_or_default();
    assert_eq!(rows, on_disk);

    // The failed job can be deleted; with room again, new jobs run.
    assert!([200, 204].contains(&app.delete_as(&format!("/api/jobs/{id}"), "ana").await));
    std::fs::remove_file(filler).unwrap();
    wait_for(&app, "healthy again", |h| h["status"] == "ok", "/healthz").await;
    let again = app.create(common::small(2048), "ana").await;
    app.wait_status(again, &["finished"]).await;
    let _ = app.shutdown().await;

    // A read-only disk: the server starts, serves what it has, refuses what would write.
    disk.remount_read_only();
    let app = common::spawn_with(1, None, |s| {
        s.data_dir = data.clone();
        s.disk.min_free_bytes = 1 << 20;
        s.disk.reserve_bytes = 1 << 20;
    })
    .await;
    let (_, h) = app.get("/api/instructor/health").await;
    assert_eq!(
        (h["status"].as_str(), h["disk"]["code"].as_str()),
        (Some("degraded"), Some("read_only")),
        "{h}"
    );
    let (status, job) = app.get(&format!("/api/jobs/{done}")).await;
    assert_eq!((status, job["status"].as_str()), (200, Some("finished")), "{job}");
    let page = reqwest::get(format!("{}/lessons/01-o-que-e-aprendizado-por-reforco", app.url))
        .await
        .unwrap();
    assert_eq!(page.status().as_u16(), 200);
    let refused = common::bearer_client(&token)
        .post(format!("{}/api/jobs", app.url))
        .json(&common::small(2048))
        .send()
        .await
        .unwrap();
    let status = refused.status().as_u16();
    let body: Value = refused.json().await.unwrap();
    assert_eq!(
        (status, body["error"]["code"].as_str()),
        (503, Some("read_only")),
        "{body}"
    );
    let _ = app.shutdown().await;
}
