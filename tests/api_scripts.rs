//! Students' scripted envs through the API: saved with versions, checked with located findings,
//! trained and stepped under their `meu/` env ids by their owner only, and a hostile script fails
//! its own job with the line to fix while a job on another env trains to the end beside it.

mod common;

use common::{small, spawn};
use serde_json::{json, Value};

const ROBO: &str = include_str!("../lessons/scripts/robo_alcanca_objetivo.py");
const V1: &str = include_str!("fixtures/scripts/recompensa_v1.py");

fn enc(id: &str) -> String {
    id.replace('/', "%2F")
}

#[tokio::test(flavor = "multi_thread")]
async fn a_saved_script_checks_trains_and_steps_for_its_owner_only() {
    let app = spawn(2, None).await;
    let (_, templates) = app.get("/api/scripts/templates").await;
    assert_eq!(templates.as_array().unwrap().len(), 3, "{templates}");

    let (s, v1) = app
        .post(
            "/api/scripts",
            json!({"name": "Robo", "kind": "env", "source": ROBO}),
            "ana",
        )
        .await;
    assert_eq!(s, 201, "{v1}");
    assert_eq!(
        (v1["version"].as_u64(), v1["env_id"].as_str()),
        (Some(1), Some("meu/Robo-v1"))
    );
    let (s, same) = app
        .post(
            "/api/scripts",
            json!({"name": "Robo", "kind": "env", "source": ROBO}),
            "ana",
        )
        .await;
    assert_eq!(
        (s, same["version"].as_u64()),
        (200, Some(1)),
        "the same code is not a new version"
    );

    let (s, check) = app.post("/api/scripts/Robo/versions/1/check", json!({}), "ana").await;
    assert_eq!(s, 200, "{check}");
    assert_eq!(check["ok"], true, "{}", check["text"]);

    // Another student sees neither the script nor its env.
    let (s, _) = app.get_as("/api/scripts/Robo", "bia").await;
    assert_eq!(s, 404);
    let (s, e) = app
        .post(
            "/api/jobs",
            json!({"env": "meu/Robo-v1", "total_timesteps": 512}),
            "bia",
        )
        .await;
    assert_eq!((s, e["error"]["code"].as_str()), (404, Some("unknown_env")), "{e}");

    let job = app
        .create(
            json!({"env": "meu/Robo-v1", "hyperparameters": {"n_steps": 256, "n_epochs": 2}, "total_timesteps": 1024}),
            "ana",
        )
        .await;
    let done = app.wait_status(job, &["finished", "failed"]).await;
    assert_eq!(done["status"], "finished", "{done}");

    let (s, session) = app
        .post(
            &format!("/api/envs/{}/sessions", enc("meu/Robo-v1")),
            json!({"seed": 3}),
            "ana",
        )
        .await;
    assert_eq!(s, 201, "{session}");
    assert_eq!(session["observation"].as_array().unwrap().len(), 5, "{session}");
    let (s, _) = app
        .post(
            &format!("/api/envs/{}/sessions", enc("meu/Robo-v1")),
            json!({"seed": 3}),
            "bia",
        )
        .await;
    assert_eq!(s, 404);
}

#[tokio::test(flavor = "multi_thread")]
async fn a_broken_script_is_checked_with_its_line_and_fails_its_job_alone() {
    let app = spawn(2, None).await;
    // A reward that divides by zero once the robot has moved 5 steps.
    let broken = V1.replace(
        "    r = 1.0 * (state.distance - next_state.distance) - 0.01\n",
        "    r = 1.0 * (state.distance - next_state.distance) - 0.01\n    if next_state.steps > 5:\n        r = r / 0\n",
    );
    let line = broken.lines().position(|l| l.contains("r / 0")).unwrap() as u64 + 1;
    let (s, _) = app
        .post(
            "/api/scripts",
            json!({"name": "Quebrado", "kind": "reach_goal", "source": broken}),
            "ana",
        )
        .await;
    assert_eq!(s, 201);
    let (_, check) = app
        .post("/api/scripts/Quebrado/versions/1/check", json!({}), "ana")
        .await;
    assert_eq!(check["ok"], false, "{check}");
    let located: Vec<&Value> = check["errors"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|f| f["location"]["line"].as_u64() == Some(line))
        .collect();
    assert!(!located.is_empty(), "a finding points at line {line}: {check}");

    let cartpole = app.create(small(4096), "bia").await;
    let bad = app
        .create(json!({"env": "meu/Quebrado-v1", "total_timesteps": 4096}), "ana")
        .await;
    let failed = app.wait_status(bad, &["finished", "failed"]).await;
    assert_eq!(failed["status"], "failed", "{failed}");
    let error = failed["error"].as_str().unwrap();
    assert!(error.contains(&format!("linha {line}")), "{error}");
    let other = app.wait_status(cartpole, &["finished", "failed"]).await;
    assert_eq!(other["status"], "finished", "{other}");

    // Code that does not compile is kept, and the check says where.
    let (s, _) = app
        .post(
            "/api/scripts",
            json!({"name": "Quebrado", "kind": "reach_goal", "source": "import numpy as np\n"}),
            "ana",
        )
        .await;
    assert_eq!(s, 201);
    let (_, check) = app
        .post("/api/scripts/Quebrado/versions/2/check", json!({}), "ana")
        .await;
    assert_eq!(check["script_error"]["location"]["line"], 1, "{check}");
    assert_eq!(check["script_error"]["code"], "syntax", "{check}");
}
