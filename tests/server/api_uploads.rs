//! Uploading the `.zip` that SB3's `model.save()` wrote (module Part 2) through the API: a real SB3
//! PPO model is read, kept and evaluated on the student's held-out seeds, which completes the
//! "Instalar o Stable-Baselines3" item; anything else gets a 4xx that says what to send instead.
//! (`tests/sb3_models.rs` checks the reader against SB3's own `evaluate_policy`.)

use crate::common;

use common::{spawn, App};
use serde_json::Value;

fn fixture(name: &str) -> Vec<u8> {
    std::fs::read(format!("{}/tests/fixtures/sb3/{name}", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

async fn upload(app: &App, user: &str, query: &str, bytes: Vec<u8>) -> (u16, Value) {
    let r = app
        .client
        .post(format!("{}/api/uploads{query}", app.url))
        .bearer_auth(app.token(user).await)
        .header("content-type", "application/zip")
        .body(bytes)
        .send()
        .await
        .unwrap();
    (r.status().as_u16(), r.json().await.unwrap())
}

#[tokio::test(flavor = "multi_thread")]
async fn a_real_sb3_model_is_read_evaluated_on_held_out_seeds_and_counts_for_the_checklist() {
    let app = spawn(1, None).await;
    let (s, body) = upload(&app, "ana", "?name=ppo_cartpole.zip", fixture("ppo_cartpole.zip")).await;
    assert_eq!(s, 201, "{body}");
    assert_eq!(
        body["upload"]["env_id"], "CartPole-v1",
        "the spaces pick the env: {body}"
    );
    assert_eq!(body["upload"]["file_name"], "ppo_cartpole.zip");
    assert!(
        body["upload"]["sb3_version"].as_str().unwrap().starts_with('2'),
        "{body}"
    );
    let heldout = &body["heldout"];
    assert_eq!(heldout["n_episodes"], 20);
    let mean = heldout["result"]["mean_reward"].as_f64().unwrap();
    // The fixture was trained briefly: it balances for a while, but not to 500.
    assert!((100.0..475.0).contains(&mean), "{heldout}");

    let (_, c) = app.get_as("/api/checklist", "ana").await;
    let item = |id: &str| {
        c["items"]
            .as_array()
            .unwrap()
            .iter()
            .find(|i| i["item"] == id)
            .unwrap()
            .clone()
    };
    assert_eq!(item("instalar-sb3")["status"], "concluido", "{c}");
    assert_eq!(item("treinar-cartpole")["status"], "em_andamento", "{c}");
    let (_, list) = app.get_as("/api/uploads", "ana").await;
    assert_eq!(list["uploads"].as_array().unwrap().len(), 1);
    let (_, other) = app.get_as("/api/uploads", "bia").await;
    assert!(
        other["uploads"].as_array().unwrap().is_empty(),
        "uploads are the student's own"
    );

    // The same model uploaded by another student meets other held-out seeds.
    let (_, bia) = upload(&app, "bia", "", fixture("ppo_cartpole.zip")).await;
    assert_ne!(
        bia["heldout"]["result"]["episode_rewards"],
        heldout["result"]["episode_rewards"]
    );
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn anything_but_an_sb3_ppo_model_of_a_hosted_env_is_refused_with_a_clear_message() {
    let app = spawn(1, None).await;
    let good = fixture("ppo_cartpole.zip");
    let mut oversized = good.clone();
    oversized.resize(6 * 1024 * 1024, 0);
    let cases = [
        (
            "a2c_cartpole.zip",
            fixture("a2c_cartpole.zip"),
            "",
            422,
            "upload_not_ppo",
        ),
        (
            "dqn_cartpole.zip",
            fixture("dqn_cartpole.zip"),
            "",
            422,
            "upload_not_ppo",
        ),
        (
            "ppo_pendulum.zip",
            fixture("ppo_pendulum.zip"),
            "",
            422,
            "upload_spaces",
        ),
        (
            "cartpole as ReachGoal",
            good.clone(),
            "?env=ReachGoal-v1",
            422,
            "upload_spaces",
        ),
        (
            "an unknown env",
            good.clone(),
            "?env=MountainCar-v0",
            404,
            "upload_unknown_env",
        ),
        ("truncated", good[..good.len() / 2].to_vec(), "", 422, "upload_corrupt"),
        ("not a zip", b"isto nao e um zip".repeat(100), "", 422, "upload_not_zip"),
        ("too large", oversized, "", 413, "upload_too_large"),
    ];
    for (what, bytes, query, status, code) in cases {
        let (s, e) = upload(&app, "ana", query, bytes).await;
        assert_eq!((s, e["error"]["code"].as_str()), (status, Some(code)), "{what}: {e}");
        let message = e["error"]["message"].as_str().unwrap();
        assert!(
            message.chars().count() > 40,
            "{what}: the message says what to do: {message}"
        );
    }
    let (_, list) = app.get_as("/api/uploads", "ana").await;
    assert!(
        list["uploads"].as_array().unwrap().is_empty(),
        "nothing refused was kept"
    );
    let (_, c) = app.get_as("/api/checklist", "ana").await;
    assert_eq!(c["items"][1]["status"], "nao_iniciado", "{c}");
    app.shutdown().await;
}

/// Uploads are rate limited per student and refused while the disk is full; one student's uploads take at
/// most `MAX_UPLOAD_BYTES_PER_STUDENT`; a file several students upload is shown to the instructor.
#[tokio::test(flavor = "multi_thread")]
async fn uploads_are_limited_per_student_and_a_shared_file_is_flagged() {
    use reforco::web::rate_limit::Rate;
    use reforco::web::routes::uploads::MAX_UPLOAD_BYTES_PER_STUDENT;
    let app = common::spawn_with(1, None, |s| {
        s.rate_limits.upload = Rate {
            burst: 2,
            per: std::time::Duration::from_secs(600),
        }
    })
    .await;
    let zip = fixture("ppo_cartpole.zip");
    for _ in 0..2 {
        let (s, body) = upload(&app, "ana", "", zip.clone()).await;
        assert_eq!(s, 201, "{body}");
    }
    let (s, e) = upload(&app, "ana", "", zip.clone()).await;
    assert_eq!((s, e["error"]["code"].as_str()), (429, Some("rate_limited")), "{e}");
    let (_, shared) = app
        .instructor(reqwest::Method::GET, "/api/instructor/shared-uploads", None)
        .await;
    let shared: Value = serde_json::from_str(&shared).unwrap();
    assert_eq!(
        shared["shared"],
        serde_json::json!([]),
        "one student's own file twice is not shared"
    );

    // Bia hands in Ana's very file.
    let (s, bia) = upload(&app, "bia", "?name=meu_modelo.zip", zip.clone()).await;
    assert_eq!(s, 201, "{bia}");
    let (s, shared) = app
        .instructor(reqwest::Method::GET, "/api/instructor/shared-uploads", None)
        .await;
    assert_eq!(s, 200, "{shared}");
    let shared: Value = serde_json::from_str(&shared).unwrap();
    let files = shared["shared"].as_array().unwrap();
    assert_eq!(files.len(), 1, "{shared}");
    let owners: Vec<String> = files[0]["uploads"]
        .as_array()
        .unwrap()
        .iter()
        .map(|u| u["owner"].as_str().unwrap().to_string())
        .collect();
    let (ana, bia_id) = (
        app.student_id("ana").await.to_string(),
        app.student_id("bia").await.to_string(),
    );
    assert_eq!(owners, [ana.clone(), ana, bia_id], "{shared}");
    assert_eq!(files[0]["sha256"], bia["upload"]["sha256"]);
    assert_eq!(files[0]["sha256"].as_str().unwrap().len(), 64);

    // Caio's uploads already take all but a little of his share: the next is refused, and not kept.
    let caio = app.student_id("caio").await;
    let db = rusqlite::Connection::open(app.dir.path().join("reforco.sqlite3")).unwrap();
    db.busy_timeout(std::time::Duration::from_secs(10)).unwrap();
    db.execute(
        "INSERT INTO uploads (owner, env_id, file_name, size_bytes, zip, created_ms) VALUES (?1, 'CartPole-v1', 'x.zip', ?2, x'00', 0)",
        rusqlite::params![caio.to_string(), (MAX_UPLOAD_BYTES_PER_STUDENT - 1000) as i64],
    )
    .unwrap();
    let (s, e) = upload(&app, "caio", "", zip.clone()).await;
    assert_eq!((s, e["error"]["code"].as_str()), (507, Some("upload_quota")), "{e}");
    let (_, listed) = app.get_as("/api/uploads", "caio").await;
    assert_eq!(listed["uploads"].as_array().unwrap().len(), 1, "{listed}");
    app.shutdown().await;

    // A full disk keeps no upload.
    let app = common::spawn_with(1, None, |s| s.disk.min_free_bytes = 1 << 60).await;
    let (s, e) = upload(&app, "ana", "", zip).await;
    assert_eq!((s, e["error"]["code"].as_str()), (507, Some("disk_full")), "{e}");
    app.shutdown().await;
}
