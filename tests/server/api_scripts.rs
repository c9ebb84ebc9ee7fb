//! Students' scripted envs through the API: saved with versions, checked with located findings,
//! listed, trained, stepped and exported under their `meu/` env ids by their owner only; every
//! hostile script fails its own job with the line to fix while a job on another env trains to the
//! end beside it; and the module's 3.1 template, filled in, checked and trained, completes the
//! checklist's "Criar ambiente Gym personalizado" once its model beats random on held-out seeds.

use crate::common;

use common::{small, spawn};
use serde_json::{json, Value};

const ROBO: &str = include_str!("../../lessons/scripts/robo_alcanca_objetivo.py");
const V1: &str = include_str!("../fixtures/scripts/recompensa_v1.py");
const TEMPLATE: &str = include_str!("../../lessons/scripts/meu_ambiente.py");

/// The module's 3.1 template filled in as a student would: the robot is rewarded for moving along
/// x, and an episode lasts 200 steps.
fn filled() -> String {
    let mut source = format!("max_episode_steps = 200\n\n{TEMPLATE}");
    for (from, to) in [
        ("    dt = 0.1", "    self.x_antes = self.state[0]\n    dt = 0.1"),
        (
            "    return -0.1  # Penalidade por timestep",
            "    return self.state[0] - self.x_antes",
        ),
    ] {
        assert!(source.contains(from), "the template changed: update the test");
        source = source.replacen(from, to, 1);
    }
    source
}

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

const REWARD_LINE: &str = "    r = 1.0 * (state.distance - next_state.distance) - 0.01";
const OBSERVATION_LINE: &str = "    return np.array([min(state.distance / 10.0, 1.0), np.cos(e), np.sin(e)])";

/// v1's script with its line `anchor` replaced by `line`, and that line's number.
fn hostile(anchor: &str, line: &str) -> (String, u64) {
    assert!(V1.contains(anchor), "the fixture changed: update the test");
    let source = V1.replacen(anchor, &format!("{line}\n    r = 0.0"), 1);
    let at = source.lines().position(|l| l == line).unwrap() as u64 + 1;
    (source, at)
}

#[tokio::test(flavor = "multi_thread")]
async fn every_hostile_script_fails_its_own_job_with_its_line_while_another_trains() {
    let app = spawn(2, None).await;
    let cases = [
        (
            "laco",
            REWARD_LINE,
            "    pairs = [x for x in range(100000) for y in range(100000)]",
        ),
        ("recursao", REWARD_LINE, "    r = deep(0)"),
        ("lista", REWARD_LINE, "    x = [0] * 1000000000"),
        ("texto", REWARD_LINE, "    x = \"x\" * 1000000000"),
        ("excecao", REWARD_LINE, "    x = 1 / 0"),
        ("nan", REWARD_LINE, "    return float(\"nan\")"),
        ("infinito", REWARD_LINE, "    return float(\"inf\")"),
        ("recusa", REWARD_LINE, "    fail(\"ação recusada\")"),
        (
            "tamanho",
            OBSERVATION_LINE,
            "    return np.array([state.distance, 0.0])",
        ),
    ];
    let cartpole = app.create(small(100_000), "bia").await;
    let mut jobs = Vec::new();
    for (i, (name, anchor, line)) in cases.iter().enumerate() {
        let (mut source, mut at) = hostile(anchor, line);
        if *name == "recursao" {
            // Blamed where it recurses.
            source.push_str("\n\ndef deep(n):\n    return deep(n + 1)\n");
            at = source.lines().count() as u64;
        }
        let owner = format!("hostil{i}");
        let (s, v) = app
            .post(
                "/api/scripts",
                json!({"name": name, "kind": "reach_goal", "source": source}),
                &owner,
            )
            .await;
        assert_eq!(s, 201, "{v}");
        let job = app
            .create(
                json!({"env": v["env_id"], "hyperparameters": {"n_steps": 256}, "total_timesteps": 2048}),
                &owner,
            )
            .await;
        jobs.push((name, at, job));
    }
    let mut hostile_started = Vec::new();
    for (name, at, job) in jobs {
        let done = app.wait_status(job, &["finished", "failed"]).await;
        hostile_started.push(done["started_ms"].as_i64().unwrap());
        assert_eq!(done["status"], "failed", "{name}: {done}");
        let error = done["error"].as_str().unwrap();
        // A bad result of a function with two returns names both.
        let returns = error.split("return das linhas ").nth(1).unwrap_or("");
        let named = returns.split([',', ')']).any(|l| l.trim() == at.to_string());
        assert!(error.contains(&format!("linha {at}")) || named, "{name}: {error}");
    }
    let other = app.wait_status(cartpole, &["finished", "failed"]).await;
    assert_eq!(other["status"], "finished", "{other}");
    assert!(other["num_timesteps"].as_u64().unwrap() >= 100_000, "{other}");
    let finished = other["finished_ms"].as_i64().unwrap();
    assert!(
        hostile_started.iter().any(|&s| s < finished),
        "the hostile jobs ran while CartPole trained: {hostile_started:?}, {other}"
    );
}

#[tokio::test(flavor = "multi_thread")]
async fn a_checked_whole_env_whose_model_beats_random_completes_the_custom_env_item() {
    let app = spawn(2, None).await;
    let item = |c: &Value| {
        c["items"]
            .as_array()
            .unwrap()
            .iter()
            .find(|i| i["item"] == "ambiente-personalizado")
            .unwrap()
            .clone()
    };
    let (_, c) = app.get_as("/api/checklist", "ana").await;
    assert_eq!(item(&c)["status"], "nao_iniciado", "{c}");

    let (s, v) = app
        .post(
            "/api/scripts",
            json!({"name": "MeuAmbiente", "kind": "env", "source": filled()}),
            "ana",
        )
        .await;
    assert_eq!(s, 201, "{v}");
    // The env list has it, for its owner only; the export is a Gymnasium file.
    let (_, mine) = app.get_as("/api/envs", "ana").await;
    let listed: Vec<&str> = mine["envs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["id"].as_str().unwrap())
        .collect();
    assert!(listed.contains(&"meu/MeuAmbiente-v1"), "{listed:?}");
    let (_, theirs) = app.get_as("/api/envs", "bia").await;
    assert!(!theirs.to_string().contains("meu/"), "{theirs}");
    let (s, info) = app
        .get_as(&format!("/api/envs/{}", enc("meu/MeuAmbiente-v1")), "ana")
        .await;
    assert_eq!((s, info["max_episode_steps"].as_u64()), (200, Some(200)), "{info}");
    assert_eq!(info["script"]["version"], 1, "{info}");
    let file = app
        .client_as("ana")
        .await
        .get(format!("{}/api/scripts/MeuAmbiente/versions/1/python", app.url))
        .send()
        .await
        .unwrap();
    assert_eq!(file.status(), 200);
    assert!(file.headers()["content-disposition"]
        .to_str()
        .unwrap()
        .contains("MeuAmbiente.py"));
    let text = file.text().await.unwrap();
    assert!(
        text.contains("class MeuAmbiente(gym.Env):") && text.contains("max_episode_steps=200"),
        "{text}"
    );

    // Trained before it was checked: the item waits for the check.
    let job = app
        .create(
            json!({"env": "meu/MeuAmbiente-v1", "total_timesteps": 30_000,
                   "hyperparameters": {"n_envs": 8, "n_steps": 64, "batch_size": 128, "learning_rate": 0.001}}),
            "ana",
        )
        .await;
    assert_eq!(
        app.wait_status(job, &["finished", "failed"]).await["status"],
        "finished"
    );
    let (_, c) = app.get_as("/api/checklist", "ana").await;
    let i = item(&c);
    assert_eq!(i["status"], "em_andamento", "{i}");
    assert!(i["missing"].as_str().unwrap().contains("check_env"), "{i}");

    let (_, check) = app
        .post("/api/scripts/MeuAmbiente/versions/1/check", json!({}), "ana")
        .await;
    assert_eq!(check["ok"], true, "{}", check["text"]);
    let start = std::time::Instant::now();
    let done = loop {
        let (_, c) = app.get_as("/api/checklist", "ana").await;
        let i = item(&c);
        if i["scores"]["heldout_mean_reward"].is_number() {
            break i;
        }
        assert!(start.elapsed().as_secs() < 60, "never evaluated: {i}");
        tokio::time::sleep(std::time::Duration::from_millis(200)).await;
    };
    let (model, random) = (
        done["scores"]["heldout_mean_reward"].as_f64().unwrap(),
        done["scores"]["random_mean_reward"].as_f64().unwrap(),
    );
    assert!(model > random, "{done}");
    assert_eq!(done["status"], "concluido", "{done}");
    app.shutdown().await;
}
