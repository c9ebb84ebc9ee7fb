//! The jobs API against the real server on an ephemeral port: create → run → finish with its
//! metrics; validation errors by field; queueing past the pool size; stop; per-owner limits; and
//! a shutdown that leaves a running job `interrupted` in the store.

use crate::common;

use std::time::{Duration, Instant};

use common::{small, spawn, spawn_with};
use serde_json::json;

#[tokio::test(flavor = "multi_thread")]
async fn a_job_is_created_runs_and_keeps_its_metrics() {
    let app = spawn(1, None).await;
    let (status, job) = app.post("/api/jobs", small(2048), "ana").await;
    assert_eq!(status, 201, "{job}");
    assert_eq!(
        job["owner"],
        app.student_id("ana").await.to_string(),
        "the owner is the student's id"
    );
    assert_eq!(job["env_id"], "CartPole-v1");
    assert_eq!(job["hyperparameters"]["n_steps"], 256);
    assert_eq!(job["hyperparameters"]["seed"], 3);
    let id = job["id"].as_i64().unwrap();
    let done = app.wait_status(id, &["finished"]).await;
    assert_eq!(done["num_timesteps"], 2048);
    // The writer batches every 0.25 s; give it a moment after the status.
    tokio::time::sleep(Duration::from_millis(400)).await;
    let (_, m) = app.get(&format!("/api/jobs/{id}/metrics")).await;
    assert_eq!(m["progress"].as_array().unwrap().len(), 8, "{m}");
    assert!(m["progress"][7]["record"]["rollout/ep_rew_mean"].is_number());
    assert!(!m["episodes"].as_array().unwrap().is_empty());
    let (_, page) = app.get(&format!("/api/jobs/{id}/metrics?since=6")).await;
    assert_eq!(page["progress"].as_array().unwrap().len(), 2, "paged with ?since=");
    assert_eq!(app.jobs("").await.len(), 1);
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn bad_fields_are_refused_by_name() {
    let app = spawn(1, None).await;
    let cases = [
        (json!({"env": "Nope-v0"}), 404, "unknown_env", None),
        (
            json!({"env": "CartPole-v1", "hyperparameters": {"gamma": 1.5}}),
            422,
            "invalid_hyperparameter",
            Some("gamma"),
        ),
        (
            json!({"env": "CartPole-v1", "hyperparameters": {"batch_size": 99999}}),
            422,
            "invalid_hyperparameter",
            Some("batch_size"),
        ),
        (
            json!({"env": "CartPole-v1", "preset": "fast"}),
            422,
            "invalid_hyperparameter",
            Some("preset"),
        ),
        (
            json!({"env": "CartPole-v1", "n_envs": 0}),
            422,
            "invalid_hyperparameter",
            Some("n_envs"),
        ),
        (
            json!({"env": "CartPole-v1", "total_timesteps": 0}),
            422,
            "invalid_total_timesteps",
            Some("total_timesteps"),
        ),
        (
            json!({"env": "CartPole-v1", "total_timesteps": 10_000_000_000u64}),
            422,
            "limit_timesteps",
            Some("total_timesteps"),
        ),
        (json!({"env": "CartPole-v1", "timesteps": 5}), 400, "invalid_json", None),
        (json!({"env": 5}), 400, "invalid_json", None),
    ];
    for (body, status, code, field) in cases {
        let (s, e) = app.post("/api/jobs", body.clone(), "ana").await;
        assert_eq!(s, status, "{body} → {e}");
        assert_eq!(e["error"]["code"], code, "{body} → {e}");
        assert!(!e["error"]["message"].as_str().unwrap().is_empty());
        if let Some(f) = field {
            assert_eq!(e["error"]["field"], f, "{body} → {e}");
        }
    }
    let (s, e) = app.get("/api/jobs/999").await;
    assert_eq!((s, e["error"]["code"].as_str().unwrap()), (404, "job_not_found"));
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn jobs_queue_past_the_pool_stop_and_respect_owner_limits() {
    let app = spawn(1, None).await;
    let long = small(1_000_000);
    let (_, a) = app.post("/api/jobs", long.clone(), "ana").await;
    let (_, b) = app.post("/api/jobs", long.clone(), "ana").await;
    let (_, c) = app.post("/api/jobs", long.clone(), "ana").await;
    // The default limit is 4 active jobs per owner (an experiment of Part 6 runs 4).
    app.post("/api/jobs", long.clone(), "ana").await;
    let (ida, idb) = (a["id"].as_i64().unwrap(), b["id"].as_i64().unwrap());
    app.wait_status(ida, &["running"]).await;
    let (_, b_now) = app.get(&format!("/api/jobs/{idb}")).await;
    assert_eq!(b_now["status"], "queued");
    assert_eq!(b_now["queue_position"], 0);
    let (_, c_now) = app.get(&format!("/api/jobs/{}", c["id"])).await;
    assert_eq!(c_now["queue_position"], 1);

    let (s, e) = app.post("/api/jobs", long.clone(), "ana").await;
    assert_eq!(
        (s, e["error"]["code"].as_str().unwrap()),
        (429, "limit_owner_jobs"),
        "{e}"
    );
    let anas = app.jobs("owner=ana").await;
    assert_eq!(anas.len(), 4, "a refused job leaves no row behind: {anas:?}");
    let (s, _) = app.post("/api/jobs", small(1000), "bia").await;
    assert_eq!(s, 201, "another owner is not limited by ana's jobs");
    let (s, j) = app.post("/api/jobs", small(1000), "João").await;
    assert_eq!(s, 201, "{j}");
    let (_, me) = app.get_as("/api/me", "João").await;
    assert_eq!(me["student"]["display_name"], "João", "names are UTF-8");

    let t = Instant::now();
    let (s, _) = app.post(&format!("/api/jobs/{ida}/stop"), json!({}), "ana").await;
    assert_eq!(s, 200);
    app.wait_status(ida, &["stopped"]).await;
    assert!(t.elapsed() < Duration::from_secs(2), "stop took {:?}", t.elapsed());
    let (s, e) = app.post(&format!("/api/jobs/{ida}/stop"), json!({}), "ana").await;
    assert_eq!((s, e["error"]["code"].as_str().unwrap()), (409, "job_not_active"));
    app.wait_status(idb, &["running"]).await;
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn with_no_resume_on_start_a_clean_stop_leaves_its_jobs_interrupted() {
    let app = spawn(1, None).await;
    let (_, a) = app.post("/api/jobs", small(1_000_000), "ana").await;
    let (_, queued) = app.post("/api/jobs", small(1_000_000), "ana").await;
    let id = a["id"].as_i64().unwrap();
    app.wait_status(id, &["running"]).await;
    tokio::time::sleep(Duration::from_millis(300)).await;
    let dir = app.shutdown().await;
    // The opt-out: the stop's jobs wait to be resumed by hand.
    let again = spawn_with(1, Some(dir), |s| s.resume_on_start = false).await;
    let (_, job) = again.get(&format!("/api/jobs/{id}")).await;
    assert_eq!(job["status"], "interrupted", "{job}");
    assert!(job["num_timesteps"].as_u64().unwrap() > 0);
    let (_, waiting) = again.get(&format!("/api/jobs/{}", queued["id"])).await;
    assert_eq!(
        waiting["status"], "interrupted",
        "a job left in the queue is not lost: {waiting}"
    );
    again.shutdown().await;
}

/// A data dir as a killed server leaves it: one job running, one queued, no clean shutdown.
fn crashed_data_dir() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    let store = reforco::store::Store::open(dir.path()).unwrap();
    let new = reforco::store::NewJob {
        owner: "ana".into(),
        env_id: "CartPole-v1".into(),
        preset: None,
        hyperparameters: Default::default(),
        total_timesteps: 100_000,
        widget: None,
        evaluation: None,
    };
    let running = store.create_job(&new).unwrap();
    store
        .set_status(running.id, reforco::store::JobStatus::Running, None)
        .unwrap();
    store.create_job(&new).unwrap();
    dir
}

#[tokio::test(flavor = "multi_thread")]
async fn after_a_crash_jobs_left_running_or_queued_resume_in_their_old_order() {
    let app = spawn(1, Some(crashed_data_dir())).await;
    let jobs = app.jobs("").await;
    let now: Vec<(i64, &str)> = jobs
        .iter()
        .map(|j| (j["id"].as_i64().unwrap(), j["status"].as_str().unwrap()))
        .collect();
    // Newest first: the one that was queued waits again behind the one that was running.
    assert_eq!(now, [(2, "queued"), (1, "running")], "{jobs:?}");
    assert_eq!(jobs[0]["queue_position"], 0);
    app.shutdown().await;

    let app = common::spawn_with(1, Some(crashed_data_dir()), |s| s.resume_on_start = false).await;
    let statuses: Vec<String> = app
        .jobs("")
        .await
        .iter()
        .map(|j| j["status"].as_str().unwrap().to_string())
        .collect();
    assert_eq!(
        statuses,
        ["interrupted", "interrupted"],
        "--no-resume-on-start leaves them for the student"
    );
    app.shutdown().await;
}

/// The whole life of a job over the API: create → stream → finish (with its final evaluation) →
/// evaluate → download the model → the downloaded model, evaluated here, gives the same figures →
/// delete, which removes its rows and its files.
#[tokio::test(flavor = "multi_thread")]
async fn create_stream_finish_evaluate_download_and_delete() {
    let app = spawn(1, None).await;
    let id = app.create(small(4096), "ana").await;
    let mut ws = app.ws(id).await;
    let messages = common::read_all(&mut ws).await;
    assert_eq!(
        messages.last().unwrap()["status"],
        "finished",
        "the stream ends with the job"
    );
    let job = app.wait_status(id, &["finished"]).await;
    tokio::time::sleep(Duration::from_millis(400)).await;

    let (_, job_now) = app.get(&format!("/api/jobs/{id}")).await;
    let final_id = job_now["final_evaluation_id"]
        .as_i64()
        .expect("a finished job keeps its final evaluation");
    let (_, evals) = app.get(&format!("/api/jobs/{id}/evaluations")).await;
    let final_eval = &evals["evaluations"][0];
    assert_eq!(final_eval["id"].as_i64(), Some(final_id));
    assert_eq!(final_eval["result"]["episode_rewards"].as_array().unwrap().len(), 10);
    assert!(
        final_eval["baseline"]["mean_reward"].is_number(),
        "with the random baseline"
    );

    let (_, ckpts) = app.get(&format!("/api/jobs/{id}/checkpoints")).await;
    let ckpts = ckpts["checkpoints"].as_array().unwrap().clone();
    assert!(!ckpts.is_empty());
    assert!(ckpts
        .windows(2)
        .all(|w| w[0]["num_timesteps"].as_u64() < w[1]["num_timesteps"].as_u64()));

    let request = json!({"n_eval_episodes": 6, "deterministic": true, "seed": 77, "n_trajectories": 2});
    let (s, eval) = app.post(&format!("/api/jobs/{id}/evaluate"), request, "ana").await;
    assert_eq!(s, 201, "{eval}");
    assert_eq!(eval["num_timesteps"], job["num_timesteps"]);
    assert_eq!(eval["result"]["trajectories"].as_array().unwrap().len(), 2);
    let first_state = |v: &serde_json::Value| v["trajectories"][0]["states"][0].clone();
    assert_eq!(
        first_state(&eval["result"]),
        first_state(&eval["baseline"]),
        "same seeds"
    );

    let resp = app.model(id).await;
    assert_eq!(resp.status(), 200);
    assert!(resp.headers()["content-disposition"]
        .to_str()
        .unwrap()
        .contains(".safetensors"));
    let bytes = resp.bytes().await.unwrap();
    let file = app.dir.path().join("downloaded.safetensors");
    std::fs::write(&file, &bytes).unwrap();
    let (policy, meta) = reforco::rl::checkpoint::load_model(&file).unwrap();
    assert_eq!(meta.env_id, "CartPole-v1");
    let req = reforco::jobs::EvalRequest {
        n_eval_episodes: 6,
        deterministic: true,
        seed: 77,
        n_trajectories: 2,
    };
    let local = reforco::jobs::evaluate_with_baseline(&policy, "CartPole-v1", &Default::default(), &req).unwrap();
    assert_eq!(local.result, eval["result"], "the downloaded model evaluates the same");
    assert_eq!(local.baseline, eval["baseline"]);

    let (s, e) = app
        .post(
            &format!("/api/jobs/{id}/evaluate"),
            json!({"n_eval_episodes": 0}),
            "ana",
        )
        .await;
    assert_eq!((s, e["error"]["field"].as_str()), (422, Some("n_eval_episodes")), "{e}");

    assert_eq!(app.delete_as(&format!("/api/jobs/{id}"), "ana").await, 204);
    let (s, _) = app.get(&format!("/api/jobs/{id}")).await;
    assert_eq!(s, 404);
    for c in &ckpts {
        assert!(
            !app.dir.path().join(c["path"].as_str().unwrap()).exists(),
            "files go with the job"
        );
    }
    assert!(!app.dir.path().join(format!("models/job-{id}.safetensors")).exists());
    app.shutdown().await;
}

/// A stopped job resumes from the checkpoint taken when it stopped; its curve goes on from there
/// without a gap or a fork, and an active job can be neither resumed nor deleted.
#[tokio::test(flavor = "multi_thread")]
async fn a_stopped_job_resumes_with_a_continuous_curve() {
    let app = spawn(1, None).await;
    let id = app.create(small(200_000), "ana").await;
    app.wait_status(id, &["running"]).await;
    let (s, e) = app.post(&format!("/api/jobs/{id}/resume"), json!({}), "ana").await;
    assert_eq!(
        (s, e["error"]["code"].as_str()),
        (409, Some("job_not_resumable")),
        "{e}"
    );
    assert_eq!(
        app.delete_as(&format!("/api/jobs/{id}"), "ana").await,
        409,
        "an active job is not deleted"
    );
    tokio::time::sleep(Duration::from_millis(300)).await;
    app.post(&format!("/api/jobs/{id}/stop"), json!({}), "ana").await;
    let stopped = app.wait_status(id, &["stopped"]).await;
    let (at_stop, ckpt) = app.stop_checkpoint(id, &stopped).await;

    let (s, job) = app.post(&format!("/api/jobs/{id}/resume"), json!({}), "ana").await;
    assert_eq!(s, 200, "{job}");
    app.wait_status(id, &["running", "finished"]).await;
    tokio::time::sleep(Duration::from_millis(600)).await;
    app.post(&format!("/api/jobs/{id}/stop"), json!({}), "ana").await;
    app.wait_status(id, &["stopped", "finished"]).await;
    let steps = app.settled_curve(id).await;
    common::assert_resumed_at(&steps, at_stop, ckpt);
    app.shutdown().await;
}

/// A rollout that would not fit in memory is refused before anything is allocated, with the
/// product that makes it too large; one just inside the budget is accepted.
#[tokio::test(flavor = "multi_thread")]
async fn a_job_whose_rollout_would_not_fit_in_memory_is_refused_naming_the_product() {
    let app = spawn(1, None).await;
    let huge = json!({"env": "ObstacleAvoid-v0", "n_envs": 256,
                      "hyperparameters": {"n_steps": 39_062, "batch_size": 64}, "total_timesteps": 100_000});
    let (s, e) = app.post("/api/jobs", huge, "ana").await;
    assert_eq!((s, e["error"]["code"].as_str()), (422, Some("job_too_large")), "{e}");
    let message = e["error"]["message"].as_str().unwrap();
    assert!(message.contains("39062 × 256") && message.contains("MiB"), "{message}");
    assert_eq!(e["error"]["field"], "n_steps");
    assert!(app.jobs("owner=ana").await.is_empty(), "nothing was created");
    let fits = json!({"env": "ObstacleAvoid-v0", "n_envs": 8,
                      "hyperparameters": {"n_steps": 4096}, "total_timesteps": 1024});
    let (s, e) = app.post("/api/jobs", fits, "ana").await;
    assert_eq!(s, 201, "{e}");
    app.shutdown().await;
}

/// SB3's `EvalCallback` with `StopTrainingOnRewardThreshold`, through the API: a `tuned` CartPole job
/// asked to stop once 20 evaluation episodes all reach 500 ends `finished` well before its 100,000 steps,
/// with the reason, the evaluations in its progress records, a `solved` message on its stream, a final
/// evaluation of a solved agent, and its best model to download. Bad evaluation fields are refused by
/// name, and a job without evaluations has no best model.
#[tokio::test(flavor = "multi_thread")]
async fn a_job_asked_to_stop_when_solved_stops_with_its_reason_and_best_model() {
    let app = spawn(1, None).await;
    let body = json!({"env": "CartPole-v1", "preset": "tuned", "total_timesteps": 100_000,
        "eval_freq": 500, "n_eval_episodes": 20, "stop_at_reward": 500.0});
    let (status, job) = app.post("/api/jobs", body, "ana").await;
    assert_eq!(status, 201, "{job}");
    assert_eq!(job["evaluation"]["eval_freq"], 500);
    assert_eq!(job["evaluation"]["n_eval_episodes"], 20);
    assert_eq!(job["evaluation"]["stop_at_reward"], 500.0);
    let id = job["id"].as_i64().unwrap();
    let mut ws = app.ws(id).await;
    let messages = common::read_all(&mut ws).await;
    let solved = messages
        .iter()
        .find(|m| m["type"] == "solved")
        .unwrap_or_else(|| panic!("a solved message: {:?}", messages.last()));
    assert!(solved["mean_reward"].as_f64().unwrap() >= 500.0, "{solved}");
    let best: Vec<f64> = messages
        .iter()
        .filter(|m| m["type"] == "best_model")
        .map(|m| m["mean_reward"].as_f64().unwrap())
        .collect();
    assert!(!best.is_empty() && best.windows(2).all(|w| w[0] < w[1]), "{best:?}");

    // The final evaluation is written after the status: poll for it.
    let deadline = Instant::now() + Duration::from_secs(30);
    let done = loop {
        let (_, j) = app.get(&format!("/api/jobs/{id}")).await;
        if j["status"] == "finished" && j["final_evaluation_id"].is_i64() {
            break j;
        }
        assert!(Instant::now() < deadline, "{j}");
        tokio::time::sleep(Duration::from_millis(50)).await;
    };
    assert_eq!(done["stop_reason"], "reward_threshold");
    let steps = done["num_timesteps"].as_u64().unwrap();
    assert!(
        steps < 100_000 && steps == solved["num_timesteps"].as_u64().unwrap(),
        "{done}"
    );
    assert_eq!(
        steps % 4_000 / 256,
        0,
        "evaluated at the first rollout past a multiple of 500 × 8 steps"
    );
    let (_, m) = app.get(&format!("/api/jobs/{id}/metrics")).await;
    let evals: Vec<f64> = m["progress"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|p| p["record"]["eval/mean_reward"].as_f64())
        .collect();
    assert_eq!(
        evals.len() as u64,
        steps / 4_000,
        "one evaluation per 4,000 steps: {evals:?}"
    );
    assert_eq!(evals.last(), Some(&500.0));
    let (_, e) = app.get(&format!("/api/jobs/{id}/evaluations")).await;
    let final_reward = e["evaluations"][0]["result"]["mean_reward"].as_f64().unwrap();
    assert!(
        final_reward >= 475.0,
        "the agent it stopped with is solved: {final_reward}"
    );

    let client = app.client_as("ana").await;
    let resp = client
        .get(format!("{}/api/jobs/{id}/model?best=true", app.url))
        .send()
        .await
        .unwrap();
    assert_eq!(resp.status(), 200);
    assert!(resp.headers()["content-disposition"]
        .to_str()
        .unwrap()
        .contains(&format!("job-{id}-best-")));

    // Refused by name; nothing is created.
    for (field, body) in [
        ("n_eval_episodes", json!({"env": "CartPole-v1", "n_eval_episodes": 0})),
        ("n_eval_episodes", json!({"env": "CartPole-v1", "n_eval_episodes": 101})),
        ("eval_freq", json!({"env": "CartPole-v1", "eval_freq": 0})),
    ] {
        let (s, err) = app.post("/api/jobs", body, "ana").await;
        assert_eq!(
            (s, err["error"]["code"].as_str()),
            (422, Some("invalid_evaluation")),
            "{err}"
        );
        assert_eq!(err["error"]["field"], field, "{err}");
    }
    let plain = app.create(small(512), "ana").await;
    app.wait_status(plain, &["finished"]).await;
    let (_, j) = app.get(&format!("/api/jobs/{plain}")).await;
    assert!(j["evaluation"].is_null() && j["stop_reason"].is_null(), "{j}");
    let resp = client
        .get(format!("{}/api/jobs/{plain}/model?best=true", app.url))
        .send()
        .await
        .unwrap();
    assert_eq!(resp.status(), 404);
    assert_eq!(app.jobs("").await.len(), 2);
    app.shutdown().await;
}
