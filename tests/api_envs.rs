//! The server as a client sees it: started on a random port with a fresh data directory, asked
//! over HTTP. Covers start-up, `/healthz`, `/api/envs`, the JSON errors and graceful shutdown.

use std::time::Duration;

use reforco::web::{Application, Settings};
use serde_json::Value;
use tokio::sync::oneshot;
use tokio::task::JoinHandle;

struct TestApp {
    url: String,
    data_dir: std::path::PathBuf,
    _tmp: tempfile::TempDir,
    stop: Option<oneshot::Sender<()>>,
    server: JoinHandle<std::io::Result<()>>,
    client: reqwest::Client,
}

impl TestApp {
    async fn spawn() -> Self {
        let tmp = tempfile::tempdir().unwrap();
        // A directory that does not exist yet: start-up must create it.
        let data_dir = tmp.path().join("nested").join("data");
        let settings = Settings {
            addr: "127.0.0.1:0".parse().unwrap(),
            data_dir: data_dir.clone(),
            workers: 2,
            sandbox_program: Some(env!("CARGO_BIN_EXE_reforco").into()),
            ..Default::default()
        };
        let app = Application::build(settings).await.expect("server starts");
        assert_ne!(app.port(), 0);
        let url = app.url();
        assert_eq!(url, format!("http://127.0.0.1:{}", app.port()));
        let (tx, rx) = oneshot::channel::<()>();
        let server = tokio::spawn(app.run_until_stopped(async {
            let _ = rx.await;
        }));
        Self {
            url,
            data_dir,
            _tmp: tmp,
            stop: Some(tx),
            server,
            client: reqwest::Client::new(),
        }
    }

    async fn get(&self, path: &str) -> (u16, Value) {
        let resp = self.client.get(format!("{}{path}", self.url)).send().await.unwrap();
        let status = resp.status().as_u16();
        let ct = resp
            .headers()
            .get("content-type")
            .map(|v| v.to_str().unwrap().to_string())
            .unwrap_or_default();
        assert!(ct.starts_with("application/json"), "{path}: content-type {ct:?}");
        (status, resp.json().await.unwrap())
    }

    async fn stop(mut self) {
        self.stop.take().unwrap().send(()).unwrap();
        tokio::time::timeout(Duration::from_secs(5), self.server)
            .await
            .expect("graceful shutdown within 5 s")
            .unwrap()
            .unwrap();
    }
}

fn assert_api_error(body: &Value, code: &str) -> String {
    let err = &body["error"];
    assert_eq!(err["code"], code, "{body}");
    let message = err["message"].as_str().expect("message is a string").to_string();
    assert!(!message.is_empty());
    message
}

#[tokio::test]
async fn healthz_and_data_dir() {
    let app = TestApp::spawn().await;
    assert!(app.data_dir.is_dir(), "the data dir was created");
    let (status, body) = app.get("/healthz").await;
    assert_eq!(status, 200);
    assert_eq!(
        body,
        serde_json::json!({"status": "ok"}),
        "the public check tells nothing about the machine (the instructor's /api/instructor/health does)"
    );
    app.stop().await;
}

#[tokio::test]
async fn envs_lists_every_env_with_spaces_presets_and_hyperparameters() {
    let app = TestApp::spawn().await;
    let (status, body) = app.get("/api/envs").await;
    assert_eq!(status, 200);
    let envs = body["envs"].as_array().expect("envs is a list");
    let ids: Vec<&str> = envs.iter().map(|e| e["id"].as_str().unwrap()).collect();
    assert_eq!(ids, ["CartPole-v1", "ReachGoal-v0", "ReachGoal-v1", "ObstacleAvoid-v0"]);

    let cartpole = &envs[0];
    assert_eq!(cartpole["max_episode_steps"], 500);
    assert_eq!(cartpole["reward_threshold"], 475.0);
    assert!(cartpole["description"].as_str().unwrap().contains("haste"));
    assert_eq!(
        cartpole["action_space"],
        serde_json::json!({"type": "Discrete", "n": 2})
    );
    let obs = &cartpole["observation_space"];
    assert_eq!(obs["type"], "Box");
    assert_eq!(obs["shape"], serde_json::json!([4]));
    assert_eq!(obs["low"].as_array().unwrap().len(), 4);
    assert_eq!(obs["high"][0], 4.8);

    for env in envs {
        let id = env["id"].as_str().unwrap();
        assert_eq!(env["observation_space"]["type"], "Box", "{id}");
        if id.starts_with("ReachGoal") {
            assert_eq!(env["action_space"]["type"], "Box", "{id}");
            assert_eq!(env["action_space"]["shape"], serde_json::json!([2]), "{id}");
            assert_eq!(env["max_episode_steps"], 200, "{id}");
            assert!(env["reward_threshold"].is_null(), "{id}");
        }
        // Both presets, as full configs with SB3's names.
        let course = &env["presets"]["course"];
        assert_eq!(course["learning_rate"], 3e-4, "{id}");
        assert_eq!(course["n_steps"], 2048, "{id}");
        assert_eq!(course["batch_size"], 64, "{id}");
        assert_eq!(course["gamma"], 0.99, "{id}");
        assert_eq!(course["n_envs"], 1, "{id}");
        assert!(env["presets"]["tuned"]["n_steps"].is_u64(), "{id}");
        // The hyperparameter table with ranges and help.
        let params = env["hyperparameters"].as_array().unwrap();
        let names: Vec<&str> = params.iter().map(|p| p["name"].as_str().unwrap()).collect();
        for name in [
            "learning_rate",
            "n_steps",
            "batch_size",
            "n_epochs",
            "gamma",
            "gae_lambda",
            "clip_range",
        ] {
            assert!(names.contains(&name), "{id}: {name} missing from {names:?}");
        }
        for p in params {
            // `null` is no upper bound (the seed).
            let max = p["max"].as_f64().unwrap_or(f64::INFINITY);
            assert!(p["min"].as_f64().unwrap() <= max, "{p}");
            assert!(p["integer"].is_boolean(), "{p}");
            assert!(!p["help"].as_str().unwrap().is_empty(), "{p}");
        }
        let gamma = params.iter().find(|p| p["name"] == "gamma").unwrap();
        assert_eq!((gamma["min"].as_f64(), gamma["max"].as_f64()), (Some(0.0), Some(1.0)));
        assert_eq!(params.iter().find(|p| p["name"] == "n_steps").unwrap()["integer"], true);
        assert!(
            params.iter().find(|p| p["name"] == "seed").unwrap()["max"].is_null(),
            "any seed from 0"
        );

        // What every number means, from the env itself: one component per observation index.
        let layout = &env["layout"];
        let indices: Vec<u64> = layout["observation"]
            .as_array()
            .unwrap()
            .iter()
            .flat_map(|g| {
                g["components"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|c| c["index"].as_u64().unwrap())
            })
            .collect();
        let dim = env["observation_space"]["shape"][0].as_u64().unwrap();
        assert_eq!(indices, (0..dim).collect::<Vec<_>>(), "{id}");
        assert!(
            layout["dt"].as_f64().unwrap() > 0.0 && layout["view"].is_string(),
            "{id}: {layout}"
        );
        assert!(env["quick_timesteps"].as_u64().unwrap() > 0);
    }
    let limit = |name: &str| {
        cartpole["layout"]["limits"]
            .as_array()
            .unwrap()
            .iter()
            .find(|l| l["name"] == name)
            .unwrap()["value"]
            .as_f64()
            .unwrap()
    };
    assert_eq!(limit("x_threshold"), 2.4, "Gymnasium's");
    assert!((limit("theta_threshold") - 12f64.to_radians()).abs() < 1e-12);
    assert_eq!(cartpole["layout"]["dt"], 0.02, "Gymnasium's tau");
    // CartPole's tuned preset is rl-baselines3-zoo's, with its linear schedules.
    let tuned = &cartpole["presets"]["tuned"];
    assert_eq!(tuned["n_envs"], 8);
    assert_eq!(tuned["n_steps"], 32);
    assert_eq!(tuned["learning_rate"], serde_json::json!({"linear": 1e-3}));

    // One env by id: the same object as in the list.
    let (status, one) = app.get("/api/envs/ReachGoal-v1").await;
    assert_eq!(status, 200);
    assert_eq!(one, envs[2]);
    app.stop().await;
}

#[tokio::test]
async fn unknown_env_and_unknown_route_are_json_404s() {
    let app = TestApp::spawn().await;
    let (status, body) = app.get("/api/envs/Nope-v0").await;
    assert_eq!(status, 404);
    let message = assert_api_error(&body, "unknown_env");
    assert!(message.contains("Nope-v0"), "{message}");
    for id in ["CartPole-v1", "ReachGoal-v0", "ReachGoal-v1"] {
        assert!(message.contains(id), "{message} should list {id}");
    }

    for path in ["/api/whatever", "/api", "/api/envs/CartPole-v1/extra"] {
        let (status, body) = app.get(path).await;
        assert_eq!(status, 404, "{path}");
        let message = assert_api_error(&body, "not_found");
        assert!(message.contains(path), "{message}");
    }

    // A known path with the wrong method is a JSON 405.
    let resp = app.client.delete(format!("{}/api/envs", app.url)).send().await.unwrap();
    assert_eq!(resp.status().as_u16(), 405);
    assert_api_error(&resp.json().await.unwrap(), "method_not_allowed");

    // Outside /api a missing page is a plain 404.
    let resp = app.client.get(format!("{}/nada-aqui", app.url)).send().await.unwrap();
    assert_eq!(resp.status().as_u16(), 404);
    app.stop().await;
}

#[tokio::test]
async fn a_taken_port_is_a_clear_error() {
    let app = TestApp::spawn().await;
    let port: u16 = app.url.rsplit(':').next().unwrap().parse().unwrap();
    let tmp = tempfile::tempdir().unwrap();
    let settings = Settings {
        addr: format!("127.0.0.1:{port}").parse().unwrap(),
        data_dir: tmp.path().to_path_buf(),
        workers: 1,
        sandbox_program: Some(env!("CARGO_BIN_EXE_reforco").into()),
        ..Default::default()
    };
    let err = Application::build(settings).await.err().expect("second bind fails");
    let message = err.to_string();
    assert!(
        message.contains("já está em uso") && message.contains("--addr"),
        "{message}"
    );
    app.stop().await;
}
