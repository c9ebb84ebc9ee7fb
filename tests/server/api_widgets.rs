//! What a student does in a lesson's widgets, recorded on the server under the widget's id, and
//! the API the widgets restore it from: jobs by widget (with the jobs list's filters and paging),
//! experiments whose runs wait for room instead of being refused, evaluations by widget, an
//! episode of a policy played step by step, and one count of steps for a stopped job.

use crate::common;

use std::time::{Duration, Instant};

use common::{small, spawn};
use serde_json::{json, Value};

fn ids(jobs: &[Value]) -> Vec<i64> {
    jobs.iter().map(|j| j["id"].as_i64().unwrap()).collect()
}

fn with_widget(mut body: Value, widget: &str) -> Value {
    body["widget"] = json!(widget);
    body
}

const LESSON_02: &str = "02-instalacao-e-primeiro-codigo";

#[tokio::test(flavor = "multi_thread")]
async fn jobs_record_their_widget_and_the_list_filters_and_pages() {
    let app = spawn(2, None).await;
    let curso = format!("{LESSON_02}/curso");
    let ajustado = format!("{LESSON_02}/ajustado");
    let a = app.create(with_widget(small(1024), &curso), "ana").await;
    let b = app.create(with_widget(small(1024), &ajustado), "ana").await;
    let c = app.create(with_widget(small(1024), &curso), "ana").await;
    let other = app.create(with_widget(small(1024), &curso), "bia").await;
    let reach =
        json!({"env": "ReachGoal-v1", "hyperparameters": {"n_steps": 256, "n_epochs": 1}, "total_timesteps": 512});
    let script = app.create(reach, "ana").await;
    for id in [a, b, c, other, script] {
        app.wait_status(id, &["finished"]).await;
    }
    let (_, job) = app.get(&format!("/api/jobs/{a}")).await;
    assert_eq!(job["widget"], json!(curso));

    let mine = |query: &str| {
        let app = &app;
        let query = query.to_string();
        async move {
            let (s, page) = app.get_as(&format!("/api/jobs?mine=true&{query}"), "ana").await;
            assert_eq!(s, 200, "{query}: {page}");
            page
        }
    };
    // A widget finds its own jobs, newest first, never another widget's or another student's.
    assert_eq!(
        ids(mine(&format!("widget={curso}")).await["jobs"].as_array().unwrap()),
        [c, a]
    );
    assert_eq!(
        ids(mine(&format!("widget={ajustado}")).await["jobs"].as_array().unwrap()),
        [b]
    );
    assert_eq!(
        ids(mine(&format!("widget={curso}&limit=1")).await["jobs"]
            .as_array()
            .unwrap()),
        [c]
    );
    assert_eq!(
        ids(mine("env=ReachGoal-v1").await["jobs"].as_array().unwrap()),
        [script]
    );
    assert_eq!(mine("status=running,queued").await["jobs"], json!([]));
    assert_eq!(
        ids(mine("status=finished").await["jobs"].as_array().unwrap()),
        [script, c, b, a]
    );
    let (_, bia) = app.get_as(&format!("/api/jobs?mine=true&widget={curso}"), "bia").await;
    assert_eq!(ids(bia["jobs"].as_array().unwrap()), [other]);

    // Pages: full pages say where the next one starts, the last one says null.
    let mut seen = Vec::new();
    let mut before: Option<i64> = None;
    loop {
        let q = before.map_or("limit=2".to_string(), |b| format!("limit=2&before={b}"));
        let page = mine(&q).await;
        seen.extend(ids(page["jobs"].as_array().unwrap()));
        match page["next_before"].as_i64() {
            Some(next) => before = Some(next),
            None => break,
        }
    }
    assert_eq!(seen, [script, c, b, a]);
    assert_eq!(app.jobs("").await.len(), 5, "without filters, every job");

    // Bad filters and bad widgets say what is wrong.
    for (query, status, code) in [
        ("status=done", 400, "invalid_query"),
        ("env=MountainCar-v0", 404, "unknown_env"),
        ("limit=abc", 400, "invalid_query"),
    ] {
        let (s, e) = app.get(&format!("/api/jobs?{query}")).await;
        assert_eq!((s, e["error"]["code"].as_str()), (status, Some(code)), "{query}: {e}");
    }
    for widget in [
        "nao/existe",
        "06-hiperparametros-e-troubleshooting/learning-rate",
        "sem-barra",
    ] {
        let (s, e) = app.post("/api/jobs", with_widget(small(1024), widget), "ana").await;
        assert_eq!(
            (s, e["error"]["code"].as_str(), e["error"]["field"].as_str()),
            (422, Some("invalid_widget"), Some("widget")),
            "{widget}: {e}"
        );
    }
    assert_eq!(app.jobs("owner=ana").await.len(), 4, "a refused job leaves no row");
    app.shutdown().await;
}

/// Polls the experiment until `done(experiment)` holds (two minutes at most).
async fn wait_experiment(app: &common::App, id: i64, done: impl Fn(&Value) -> bool) -> Value {
    let start = Instant::now();
    loop {
        let (s, x) = app.get(&format!("/api/experiments/{id}")).await;
        assert_eq!(s, 200, "{x}");
        if done(&x) {
            return x;
        }
        assert!(start.elapsed() < Duration::from_secs(120), "experiment {id} stuck: {x}");
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

fn states(x: &Value) -> Vec<String> {
    x["runs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["state"].as_str().unwrap().to_string())
        .collect()
}

#[tokio::test(flavor = "multi_thread")]
async fn experiments_past_the_owner_limit_wait_their_turn_and_all_finish() {
    let app = spawn(2, None).await;
    let lesson = "06-hiperparametros-e-troubleshooting";
    let lr = format!("{lesson}/learning-rate");
    let n_envs = format!("{lesson}/n-envs");
    let clip = format!("{lesson}/clip-range");
    let limit = reforco::jobs::Limits::default().max_active_per_owner;
    assert_eq!(limit, 4, "this test starts 3 × 3 jobs against the default limit");

    // Three experiments in a row: 9 jobs, with room for 4. None is refused.
    let mut made = Vec::new();
    for widget in [&lr, &n_envs, &clip] {
        let (s, x) = app.post("/api/experiments", json!({ "widget": widget }), "ana").await;
        assert_eq!(s, 201, "{x}");
        assert_eq!(
            (x["widget"].as_str(), x["active"].as_bool()),
            (Some(widget.as_str()), Some(true))
        );
        made.push(x);
    }
    assert_eq!(states(&made[0]), ["started"; 3]);
    assert_eq!(states(&made[1]), ["started", "pending", "pending"], "{}", made[1]);
    assert_eq!(states(&made[2]), ["pending"; 3]);
    assert!(made[1]["runs"][1]["job"].is_null());
    let x = &made[0];
    assert_eq!(
        (
            x["env_id"].as_str(),
            x["preset"].as_str(),
            x["parameter"].as_str(),
            x["total_timesteps"].as_u64()
        ),
        (Some("CartPole-v1"), Some("course"), Some("learning_rate"), Some(50_000)),
        "the lesson's experiment: {x}"
    );
    assert_eq!(x["runs"][0]["job"]["hyperparameters"]["learning_rate"], json!(0.00001));
    assert_eq!(x["runs"][0]["job"]["widget"], json!(lr));

    let ended: Vec<Value> = {
        let mut v = Vec::new();
        for x in &made {
            v.push(wait_experiment(&app, x["id"].as_i64().unwrap(), |x| x["finished"] == true).await);
        }
        v
    };
    for x in &ended {
        assert_eq!(states(x), ["started"; 3], "{x}");
        assert_eq!(x["active"], false);
        let values: Vec<Value> = x["runs"]
            .as_array()
            .unwrap()
            .iter()
            .map(|r| r["value"].clone())
            .collect();
        for (run, value) in x["runs"].as_array().unwrap().iter().zip(&values) {
            let job = &run["job"];
            assert_eq!(job["status"], "finished", "{x}");
            assert_eq!(
                &job["hyperparameters"][x["parameter"].as_str().unwrap()],
                value,
                "{job}"
            );
        }
    }
    let (_, p) = app.get_as("/api/progress", "ana").await;
    let activity = |widget: &str| {
        p["lessons"]
            .as_array()
            .unwrap()
            .iter()
            .flat_map(|l| l["activities"].as_array().unwrap().clone())
            .find(|a| a["widget"] == widget)
            .unwrap()
    };
    assert_eq!(
        activity(&lr)["done"],
        true,
        "a finished experiment counts for its widget"
    );
    assert_eq!(
        activity(&format!("{lesson}/n-steps"))["done"],
        false,
        "not another one's"
    );

    // Each run is a new experiment: the old one stays as it was; the list is newest first.
    let (_, again) = app.post("/api/experiments", json!({ "widget": lr }), "ana").await;
    let (s, listed) = app.get_as(&format!("/api/experiments?widget={lr}"), "ana").await;
    assert_eq!(s, 200, "{listed}");
    let listed_ids: Vec<i64> = listed["experiments"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x["id"].as_i64().unwrap())
        .collect();
    assert_eq!(
        listed_ids,
        [again["id"].as_i64().unwrap(), ended[0]["id"].as_i64().unwrap()]
    );
    let (_, old) = app.get(&format!("/api/experiments/{}", ended[0]["id"])).await;
    assert_eq!(
        old["finished"], true,
        "a later experiment does not overwrite a finished one"
    );
    let (_, bia) = app.get_as(&format!("/api/experiments?widget={lr}"), "bia").await;
    assert_eq!(bia["experiments"], json!([]));

    // Stopping cancels what waits and stops what runs.
    let (_, waiting) = app.post("/api/experiments", json!({ "widget": clip }), "ana").await;
    assert!(states(&waiting).contains(&"pending".to_string()), "{waiting}");
    let (s, stopped) = app
        .post(&format!("/api/experiments/{}/stop", waiting["id"]), json!({}), "ana")
        .await;
    assert_eq!(s, 200, "{stopped}");
    assert!(!states(&stopped).contains(&"pending".to_string()), "{stopped}");
    let stopped = wait_experiment(&app, stopped["id"].as_i64().unwrap(), |x| x["active"] == false).await;
    assert!(states(&stopped).contains(&"cancelled".to_string()), "{stopped}");
    let again = wait_experiment(&app, again["id"].as_i64().unwrap(), |x| x["active"] == false).await;
    assert_eq!(again["finished"], true, "{again}");
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn an_experiment_of_ones_own_is_checked_like_a_lessons() {
    let app = spawn(1, None).await;
    let mine = json!({"env": "CartPole-v1", "parameter": "n_epochs", "values": [1, 2], "total_timesteps": 512});
    let (s, x) = app.post("/api/experiments", mine, "ana").await;
    assert_eq!(s, 201, "{x}");
    assert!(x["widget"].is_null());
    let x = wait_experiment(&app, x["id"].as_i64().unwrap(), |x| x["finished"] == true).await;
    assert_eq!(x["runs"][1]["job"]["hyperparameters"]["n_epochs"], 2);
    for (body, code, field) in [
        (
            json!({"widget": "06-hiperparametros-e-troubleshooting/learning-rate", "env": "CartPole-v1"}),
            "invalid_experiment",
            "env",
        ),
        (
            json!({"widget": "02-instalacao-e-primeiro-codigo/curso"}),
            "invalid_widget",
            "widget",
        ),
        (
            json!({"parameter": "n_epochs", "values": [1, 2]}),
            "invalid_experiment",
            "env",
        ),
        (
            json!({"env": "CartPole-v1", "values": [1, 2]}),
            "invalid_experiment",
            "parameter",
        ),
        (
            json!({"env": "CartPole-v1", "parameter": "n_epochs", "values": [1]}),
            "invalid_experiment",
            "values",
        ),
        (
            json!({"env": "CartPole-v1", "parameter": "n_epochs", "values": [1, 0]}),
            "invalid_experiment",
            "values",
        ),
        (
            json!({"env": "CartPole-v1", "parameter": "n_epochs", "values": [1, 2], "total_timesteps": 0}),
            "invalid_total_timesteps",
            "total_timesteps",
        ),
    ] {
        let (s, e) = app.post("/api/experiments", body.clone(), "ana").await;
        assert_eq!(
            (s, e["error"]["code"].as_str(), e["error"]["field"].as_str()),
            (422, Some(code), Some(field)),
            "{body}: {e}"
        );
    }
    let (s, e) = app.get("/api/experiments/999").await;
    assert_eq!((s, e["error"]["code"].as_str()), (404, Some("experiment_not_found")));
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn evaluations_are_found_by_their_widget_and_episodes_play_step_by_step() {
    let app = spawn(1, None).await;
    let job = app.create(small(4096), "ana").await;
    app.wait_status(job, &["finished"]).await;
    let widget = "04-entendendo-e-visualizando-resultados/avaliar-cartpole";
    let (s, e) = app
        .post(
            &format!("/api/jobs/{job}/evaluate"),
            json!({"n_eval_episodes": 3, "seed": 5, "n_trajectories": 1, "widget": widget}),
            "ana",
        )
        .await;
    assert_eq!(s, 201, "{e}");
    assert_eq!(e["widget"], widget);
    let (s, listed) = app.get_as(&format!("/api/evaluations?widget={widget}"), "ana").await;
    assert_eq!(s, 200, "{listed}");
    assert_eq!(listed["evaluations"], json!([e.clone()]));
    let (_, bia) = app.get_as(&format!("/api/evaluations?widget={widget}"), "bia").await;
    assert_eq!(bia["evaluations"], json!([]), "the evaluations of ana's jobs are ana's");
    let (s, err) = app
        .post(
            &format!("/api/jobs/{job}/evaluate"),
            json!({"widget": "04-entendendo-e-visualizando-resultados/curvas"}),
            "ana",
        )
        .await;
    assert_eq!(
        (s, err["error"]["code"].as_str()),
        (422, Some("invalid_widget")),
        "{err}"
    );

    // An episode of the policy, step by step: the evaluation's own first episode, replayed.
    let (s, ep) = app.get(&format!("/api/jobs/{job}/episode?seed=5")).await;
    assert_eq!(s, 200, "{ep}");
    let recorded = &e["result"]["trajectories"][0];
    assert_eq!(
        ep["states"], recorded["states"],
        "the same seed, the same deterministic episode"
    );
    assert_eq!(ep["rewards"], recorded["rewards"]);
    let n = ep["length"].as_u64().unwrap() as usize;
    assert_eq!(
        (
            ep["states"].as_array().unwrap().len(),
            ep["actions"].as_array().unwrap().len()
        ),
        (n + 1, n)
    );
    let sum: f64 = ep["rewards"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r.as_f64().unwrap())
        .sum();
    assert!((sum - ep["return"].as_f64().unwrap()).abs() < 1e-9);
    assert_eq!(ep["num_timesteps"].as_u64(), Some(4096));
    let reason = ep["end_reason"].as_str().unwrap();
    assert!(
        reason.contains("haste") || reason.contains("carrinho") || reason.contains("limite"),
        "{reason}"
    );

    // Any checkpoint's policy, by its step count.
    let (_, ckpts) = app.get(&format!("/api/jobs/{job}/checkpoints")).await;
    let first = ckpts["checkpoints"][0]["num_timesteps"].as_u64().unwrap();
    let (s, early) = app
        .get(&format!("/api/jobs/{job}/episode?seed=5&num_timesteps={first}"))
        .await;
    assert_eq!((s, early["num_timesteps"].as_u64()), (200, Some(first)), "{early}");
    let (s, missing) = app.get(&format!("/api/jobs/{job}/episode?num_timesteps=7")).await;
    assert_eq!(
        (s, missing["error"]["code"].as_str(), missing["error"]["field"].as_str()),
        (404, Some("model_not_found"), Some("num_timesteps"))
    );
    let (s, _) = app.get("/api/jobs/999/episode").await;
    assert_eq!(s, 404);
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn a_stopped_job_counts_the_steps_its_saved_model_trained() {
    let app = spawn(1, None).await;
    let id = app.create(small(1_000_000), "ana").await;
    let start = Instant::now();
    loop {
        let (_, job) = app.get(&format!("/api/jobs/{id}")).await;
        if job["num_timesteps"].as_u64() > Some(2048) {
            break;
        }
        assert!(start.elapsed() < Duration::from_secs(30), "{job}");
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    let (s, _) = app.post(&format!("/api/jobs/{id}/stop"), json!({}), "ana").await;
    assert_eq!(s, 200);
    app.wait_status(id, &["stopped"]).await;
    // The store writer follows the job's events within its batch window.
    let deadline = Instant::now() + Duration::from_secs(5);
    let (job, model_steps) = loop {
        let (_, job) = app.get(&format!("/api/jobs/{id}")).await;
        let (_, ckpts) = app.get(&format!("/api/jobs/{id}/checkpoints")).await;
        let last = ckpts["checkpoints"].as_array().unwrap().last().cloned();
        if let Some(last) = last.filter(|c| c["num_timesteps"] == job["num_timesteps"]) {
            break (job, last["num_timesteps"].as_u64().unwrap());
        }
        assert!(
            Instant::now() < deadline,
            "the job's steps never became its model's: {job} {ckpts}"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    };
    let (_, ep) = app.get(&format!("/api/jobs/{id}/episode")).await;
    assert_eq!(
        ep["num_timesteps"].as_u64(),
        Some(model_steps),
        "the model is the stop's"
    );
    assert_eq!(job["num_timesteps"].as_u64(), Some(model_steps));
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn experiments_may_leave_only_so_many_runs_waiting() {
    let app = spawn(1, None).await;
    let long =
        json!({"env": "CartPole-v1", "parameter": "n_epochs", "values": [1, 2, 3, 4], "total_timesteps": 2_000_000});
    let limit = reforco::jobs::Limits::default().max_active_per_owner;
    let max = reforco::web::experiments::MAX_PENDING_RUNS;
    // The first fills the owner's room; each next one leaves all its runs waiting.
    let mut made = Vec::new();
    for _ in 0..(1 + max / 4) {
        let (s, x) = app.post("/api/experiments", long.clone(), "ana").await;
        assert_eq!(s, 201, "{x}");
        made.push(x["id"].as_i64().unwrap());
    }
    assert_eq!(limit, 4, "the first experiment's four runs fill the default room");
    let (_, first) = app.get(&format!("/api/experiments/{}", made[0])).await;
    assert_eq!(states(&first), ["started"; 4]);
    let (s, e) = app.post("/api/experiments", long.clone(), "ana").await;
    assert_eq!(
        (s, e["error"]["code"].as_str()),
        (429, Some("limit_pending_runs")),
        "{e}"
    );
    assert!(
        e["error"]["message"].as_str().unwrap().contains(&max.to_string()),
        "{e}"
    );
    let (s, _) = app.post("/api/experiments", long, "bia").await;
    assert_eq!(s, 201, "another student's room is their own");
    for id in made {
        let (s, _) = app.post(&format!("/api/experiments/{id}/stop"), json!({}), "ana").await;
        assert_eq!(s, 200);
    }
    app.shutdown().await;
}
