//! The OpenAPI document (`GET /api/openapi.json`) against the server that serves it: the document is
//! OpenAPI 3.x and consistent (every operation has a success, unique ids, declared path parameters,
//! resolvable `$ref`s), and every path + method it lists is a real route — requested on a live server, none
//! may reach the API's fallback (404 `not_found`, 405 `method_not_allowed`), each answers a status the
//! document lists, and each JSON answer fits the documented schema. The websocket is opened for real and its
//! messages are checked against `WsMessage`.

use crate::common;
use crate::common::schema::{check, check_request, check_schema, walk_refs};

use std::collections::BTreeSet;

use reforco::jobs::{EvalReport, EvalRequest, JobEvent, JobStatus};
use reforco::rl::logger::ProgressRecord;
use reforco::rl::vec_env::EpisodeRecord;
use serde_json::{json, Value};

const METHODS: [&str; 8] = ["get", "put", "post", "delete", "patch", "head", "options", "trace"];

fn document() -> Value {
    serde_json::from_str(reforco::web::openapi::document()).expect("the document is JSON")
}

/// Every `(path, method, operation)` of the document.
fn operations(doc: &Value) -> Vec<(String, String, Value)> {
    let mut out = Vec::new();
    for (path, item) in doc["paths"].as_object().expect("paths") {
        for method in METHODS {
            if let Some(op) = item.get(method) {
                out.push((path.clone(), method.to_string(), op.clone()));
            }
        }
    }
    out
}

fn is_websocket(op: &Value) -> bool {
    op["responses"].get("101").is_some()
}

#[test]
fn the_document_is_openapi_3_and_consistent() {
    let doc = document();
    let version = doc["openapi"].as_str().expect("openapi version");
    assert!(version.starts_with("3."), "OpenAPI 3.x, got {version}");
    assert!(doc["info"]["title"].is_string() && doc["info"]["version"].is_string());
    walk_refs(&doc, &doc);

    let ops = operations(&doc);
    assert!(ops.len() >= 16, "every route is documented: {}", ops.len());
    let mut ids = BTreeSet::new();
    for (path, method, op) in &ops {
        let what = format!("{} {path}", method.to_uppercase());
        let id = op["operationId"]
            .as_str()
            .unwrap_or_else(|| panic!("{what}: no operationId"));
        assert!(ids.insert(id.to_string()), "{what}: operationId {id} is used twice");
        assert!(op["summary"].is_string(), "{what}: no summary");
        let responses = op["responses"].as_object().unwrap();
        // A websocket's success is its 101 upgrade; every other operation has a 2xx.
        assert!(
            responses.keys().any(|s| s.starts_with('2')) || is_websocket(op),
            "{what}: no 2xx response in {:?}",
            responses.keys().collect::<Vec<_>>()
        );
        for (status, response) in responses {
            assert!(response["description"].is_string(), "{what} {status}: no description");
        }
        // Path parameters: exactly those of the template.
        let in_template: BTreeSet<String> = path
            .split('/')
            .filter_map(|seg| seg.strip_prefix('{').and_then(|s| s.strip_suffix('}')))
            .map(String::from)
            .collect();
        let declared: BTreeSet<String> = op["parameters"]
            .as_array()
            .into_iter()
            .flatten()
            .filter(|p| p["in"] == "path")
            .map(|p| {
                assert_eq!(p["required"], true, "{what}: path parameter not required");
                p["name"].as_str().unwrap().to_string()
            })
            .collect();
        assert_eq!(in_template, declared, "{what}: path parameters");
    }
}

#[test]
fn documented_defaults_are_the_code_s() {
    let doc = document();
    let s = &doc["components"]["schemas"];
    let defaults = EvalRequest::default();
    let eval = &s["EvalRequest"]["properties"];
    assert_eq!(eval["n_eval_episodes"]["default"], defaults.n_eval_episodes);
    assert_eq!(eval["deterministic"]["default"], defaults.deterministic);
    assert_eq!(eval["seed"]["default"], defaults.seed);
    assert_eq!(eval["n_trajectories"]["default"], defaults.n_trajectories);
    assert_eq!(
        eval["n_eval_episodes"]["maximum"],
        reforco::jobs::evaluation::MAX_EVAL_EPISODES
    );
    assert_eq!(
        eval["n_trajectories"]["maximum"],
        reforco::jobs::evaluation::MAX_TRAJECTORIES
    );
    let create = &s["CreateJob"]["properties"];
    assert_eq!(
        create["total_timesteps"]["default"],
        reforco::web::jobs_service::DEFAULT_TIMESTEPS
    );
    assert_eq!(
        create["total_timesteps"]["maximum"],
        reforco::jobs::Limits::default().max_timesteps
    );
    let statuses: Vec<&str> = JobStatus::ALL.iter().map(|s| s.as_str()).collect();
    assert_eq!(s["JobStatus"]["enum"], json!(statuses));
}

#[test]
fn the_schema_checker_refuses_what_does_not_fit() {
    let doc = document();
    let ok = json!({"error": {"code": "job_not_found", "message": "o job 9 não existe"}});
    assert!(check(&doc, &json!({"$ref": "#/components/schemas/ErrorBody"}), &ok, "ok").is_ok());
    for bad in [
        json!({"error": {"code": "job_not_found"}}),
        json!({"error": {"code": 5, "message": "x"}}),
        json!({"error": {"code": "x", "message": "x", "extra": 1}}),
        json!({"erro": {}}),
    ] {
        assert!(
            check(&doc, &json!({"$ref": "#/components/schemas/ErrorBody"}), &bad, "bad").is_err(),
            "{bad}"
        );
    }
    // Through allOf (a flattened struct): keys of either part are documented, others are not.
    let episode = json!({"id": 1, "num_timesteps": 15, "env_index": 0, "return": 15.0, "length": 15,
        "is_success": null, "truncated": false});
    assert!(check(&doc, &json!({"$ref": "#/components/schemas/Episode"}), &episode, "ok").is_ok());
    let mut extra = episode.clone();
    extra["ep_return"] = json!(15.0);
    assert!(check(&doc, &json!({"$ref": "#/components/schemas/Episode"}), &extra, "extra").is_err());
    // A request reads unlisted keys as JSON Schema does, and every bound counts.
    let create_job = json!({"$ref": "#/components/schemas/CreateJob"});
    let ok = json!({"env": "CartPole-v1", "seed": u64::MAX, "total_timesteps": 1});
    assert!(check_request(&doc, &create_job, &ok, "ok").is_ok());
    for bad in [
        json!({"env": "CartPole-v1", "seed": -1}),
        json!({"env": "CartPole-v1", "total_timesteps": 0}),
        json!({"env": "CartPole-v1", "n_envs": 100_000}),
        json!({"env": "CartPole-v1", "sede": 1}),
        json!({"seed": 1}),
    ] {
        assert!(check_request(&doc, &create_job, &bad, "bad").is_err(), "{bad}");
    }
    let compare = json!({"$ref": "#/components/schemas/CompareRequest"});
    assert!(check_request(&doc, &compare, &json!({"policies": ["random"]}), "ok").is_ok());
    assert!(check_request(&doc, &compare, &json!({"policies": []}), "empty").is_err());
    // oneOf: a websocket message of an unknown type fits none.
    assert!(check(
        &doc,
        &json!({"$ref": "#/components/schemas/WsMessage"}),
        &json!({"type": "nope"}),
        "ws"
    )
    .is_err());
}

/// One `JobEvent` of each kind, serialised as the websocket sends it, fits `WsMessage`; and `WsMessage` has
/// exactly the event kinds.
#[test]
fn every_websocket_message_kind_fits_the_schema() {
    let doc = document();
    let mut record = ProgressRecord::default();
    record.set("time/total_timesteps", 2048.0);
    record.set("rollout/ep_rew_mean", 21.5);
    let events = [
        JobEvent::Status {
            status: JobStatus::Queued,
            queue_position: Some(1),
            error: None,
        },
        JobEvent::Status {
            status: JobStatus::Failed,
            queue_position: None,
            error: Some("falhou".into()),
        },
        JobEvent::Progress { record },
        JobEvent::Episode {
            num_timesteps: 80,
            episode: EpisodeRecord {
                env_index: 1,
                ep_return: 10.0,
                length: 10,
                is_success: Some(false),
                truncated: false,
            },
        },
        JobEvent::Frame {
            num_timesteps: 4096,
            episode: 2,
            seed: 1_000_002,
            step: 7,
            state: json!({"x": 0.1, "theta": -0.02}),
        },
        JobEvent::Checkpoint {
            path: "checkpoints/job-1/ppo_model_2048_steps.safetensors".into(),
            num_timesteps: 2048,
        },
        JobEvent::Model {
            path: "models/job-1.safetensors".into(),
            num_timesteps: 4096,
        },
        JobEvent::Resumed { num_timesteps: 2048 },
        JobEvent::BestModel {
            path: "models/job-1-best.safetensors".into(),
            num_timesteps: 4096,
            mean_reward: 500.0,
        },
        JobEvent::Solved {
            num_timesteps: 4096,
            mean_reward: 500.0,
            stop_at_reward: 500.0,
        },
        JobEvent::Evaluation {
            num_timesteps: 4096,
            is_final: true,
            report: EvalReport {
                request: EvalRequest::default(),
                result: json!({"mean_reward": 500.0, "std_reward": 0.0, "success_rate": null}),
                baseline: json!({"mean_reward": 20.0, "std_reward": 8.0, "success_rate": null}),
            },
        },
    ];
    let mut kinds = BTreeSet::new();
    for event in &events {
        let v = serde_json::to_value(event).unwrap();
        kinds.insert(v["type"].as_str().unwrap().to_string());
        check_schema(&doc, "WsMessage", &v);
    }
    let documented: BTreeSet<String> = doc["components"]["schemas"]["WsMessage"]["oneOf"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v["properties"]["type"]["enum"][0].as_str().unwrap().to_string())
        .collect();
    assert_eq!(documented, kinds);
    assert_eq!(
        kinds.len(),
        10,
        "status, progress, episode, frame, checkpoint, model, resumed, best_model, solved, evaluation"
    );
}

/// Requests one documented operation with `{id}` set to `job` (or `CartPole-v1` under `/api/envs`) and
/// checks the answer: not the API's (or the server's) fallback, a status the operation lists, and a body of
/// the documented media type that fits the documented schema. `Ok` is `"METHOD /path (operationId) → status"`.
async fn probe(
    app: &common::App,
    doc: &Value,
    path: &str,
    method: &str,
    op: &Value,
    job: i64,
) -> Result<String, String> {
    let id = op["operationId"].as_str().unwrap_or("?");
    let url_path = if path.starts_with("/api/envs/") {
        path.replace("{id}", "CartPole-v1")
    } else {
        path.replace("{id}", &job.to_string())
    };
    // The script `save_script` made, before the routes that read it (paths sort after it).
    let url_path = url_path.replace("{name}", "Sonda").replace("{version}", "1");
    if url_path.contains('{') {
        return Err(format!("{path}: a parameter left to substitute"));
    }
    // The lists of a widget's records need the widget, one of the course's.
    let query = match id {
        "list_widget_evaluations" => "?widget=04-entendendo-e-visualizando-resultados/avaliar-cartpole",
        "list_comparisons" => "?widget=07-mini-projeto-desvio-de-obstaculos/comparar",
        "list_jobs" => "?status=finished,stopped&limit=5",
        _ => "",
    };
    let url_path = format!("{url_path}{query}");
    let what = format!("{} {url_path} ({id})", method.to_uppercase());
    // The instructor's routes with the instructor's token, the others as a student.
    let token = if url_path.starts_with("/api/instructor/") {
        common::INSTRUCTOR_TOKEN.to_string()
    } else {
        app.token("openapi").await
    };
    // What only a browser session may do (making credentials), with the student's cookies and CSRF value.
    let schemes = op["security"].as_array().cloned().unwrap_or_default();
    let session_only =
        schemes.iter().any(|r| r.get("session").is_some()) && !schemes.iter().any(|r| r.get("bearer").is_some());
    let method = method.to_uppercase().parse().unwrap();
    let mut req = if session_only {
        let student = app.student("openapi").await;
        let csrf = &student.cookies.iter().find(|(k, _)| k == "reforco_csrf").unwrap().1;
        reqwest::Client::new()
            .request(method, format!("{}{url_path}", app.url))
            .header("cookie", common::cookie_header(&student.cookies))
            .header("x-csrf-token", csrf)
    } else {
        app.client
            .request(method, format!("{}{url_path}", app.url))
            .bearer_auth(token)
    };
    match id {
        "join_class" => req = req.json(&json!({"display_name": "sonda", "class_code": "ABERTA"})),
        "resume_student" => req = req.json(&json!({"resume_code": "AAAA-BBBB-CCCC"})),
        "instructor_sign_in" => req = req.json(&json!({"token": common::INSTRUCTOR_TOKEN})),
        "create_class" => req = req.json(&json!({"name": "Turma da sonda"})),
        "override_item" => req = req.json(&json!({"item": "conceitos", "status": "concluido", "comment": "sonda"})),
        "grade_report" => req = req.json(&json!({"verdict": "aprovado", "comment": "sonda"})),
        "revoke_certificate" => req = req.json(&json!({"reason": "sonda"})),
        "allow_certificate_reissue" => req = req.json(&json!({"comment": "sonda"})),
        "answer_quiz_attempt" => req = req.json(&json!({"answers": {}})),
        "submit_report" => req = req.json(&json!({"body": "relatório da sonda ".repeat(20)})),
        "upload_model" => {
            let zip = std::fs::read(concat!(
                env!("CARGO_MANIFEST_DIR"),
                "/tests/fixtures/sb3/ppo_cartpole.zip"
            ))
            .unwrap();
            req = req.header("content-type", "application/zip").body(zip)
        }
        "create_job" => req = req.json(&common::small(2048)),
        "save_script" => {
            let source = include_str!("../../lessons/scripts/robo_alcanca_objetivo.py");
            req = req.json(&json!({"name": "Sonda", "kind": "env", "source": source}))
        }
        "evaluate_job" => req = req.json(&json!({"n_eval_episodes": 2, "n_trajectories": 1})),
        "create_experiment" => req = req.json(&json!({"widget": "06-hiperparametros-e-troubleshooting/learning-rate"})),
        _ => {}
    }
    let resp = req.send().await.unwrap();
    let status = resp.status().as_u16();
    let ct = resp
        .headers()
        .get("content-type")
        .map(|v| v.to_str().unwrap().to_string())
        .unwrap_or_default();
    let bytes = resp.bytes().await.unwrap();
    let body: Option<Value> = if ct.starts_with("application/json") {
        Some(serde_json::from_slice(&bytes).map_err(|e| format!("{what}: JSON body: {e}"))?)
    } else {
        None
    };

    // The fallbacks: 405 `method_not_allowed`; 404 `not_found` under /api, a page elsewhere.
    if status == 405 {
        return Err(format!("{what}: 405, the route does not take this method: {body:?}"));
    }
    let code = body.as_ref().and_then(|b| b["error"]["code"].as_str());
    if status == 404 && code.is_none_or(|c| c == "not_found") {
        return Err(format!(
            "{what}: 404 from the fallback, the route does not exist: {body:?}"
        ));
    }
    if is_websocket(op) && !matches!(status, 400 | 426) {
        // A plain GET is not an upgrade: refused, but by the route itself.
        return Err(format!("{what}: a GET without upgrade answered {status}"));
    }

    let documented = &op["responses"][status.to_string()];
    if !documented.is_object() {
        return Err(format!(
            "{what}: answered {status}, which the document does not list ({:?}); body {body:?}",
            op["responses"].as_object().map(|r| r.keys().collect::<Vec<_>>())
        ));
    }
    match documented.get("content").and_then(Value::as_object) {
        Some(content) if !content.is_empty() => {
            let media = ct.split(';').next().unwrap().trim();
            let Some(media_type) = content.get(media) else {
                return Err(format!(
                    "{what}: {status} answered {ct:?}, documented {:?}",
                    content.keys().collect::<Vec<_>>()
                ));
            };
            if let (Some(body), Some(schema)) = (&body, media_type.get("schema")) {
                check(doc, schema, body, &what).map_err(|e| format!("{e}\nbody: {body}"))?;
            }
        }
        _ if !bytes.is_empty() => return Err(format!("{what}: {status} has a body the document does not describe")),
        _ => {}
    }
    Ok(format!("{what} → {status}"))
}

#[tokio::test(flavor = "multi_thread")]
async fn every_documented_route_exists_and_answers_as_documented() {
    let app = common::spawn(2, None).await;

    // The served document is the library's, and OpenAPI 3.x.
    let resp = app
        .client
        .get(format!("{}/api/openapi.json", app.url))
        .send()
        .await
        .unwrap();
    assert_eq!(resp.status().as_u16(), 200);
    let ct = resp.headers()["content-type"].to_str().unwrap().to_string();
    assert!(ct.starts_with("application/json"), "{ct}");
    let doc: Value = resp.json().await.expect("the served document parses");
    assert!(doc["openapi"].as_str().unwrap().starts_with("3."));
    assert_eq!(doc, document());

    // A finished job to substitute for `{id}`, so that most routes answer their success.
    let job = app.create(common::small(2048), "openapi").await;
    app.wait_status(job, &["finished"]).await;

    // The probe itself catches routes the server does not have.
    let fake = json!({"operationId": "fake", "responses": {"200": {"description": "-"}}});
    for (path, method) in [
        ("/api/jobs/{id}/nope", "get"),
        ("/api/envs", "delete"),
        ("/nope", "get"),
    ] {
        let got = probe(&app, &doc, path, method, &fake, job).await;
        assert!(got.is_err(), "{method} {path} does not exist, yet: {got:?}");
    }

    // Joined before the probe rotates the open class's code (and revokes the probe's own token).
    app.token("openapi-ws").await;
    let mut ops = operations(&doc);
    // Destructive last.
    // Destructive last, and last of all the one that revokes the probe's own token.
    ops.sort_by_key(|(_, method, op)| (method == "delete", op["operationId"] == "revoke_token"));
    let mut answered = Vec::new();
    for (path, method, op) in &ops {
        match probe(&app, &doc, path, method, op, job).await {
            Ok(line) => answered.push(line),
            Err(e) => panic!("{e}"),
        }
    }
    println!("{}", answered.join("\n"));

    // A finished job has a model, checkpoints, metrics and evaluations: these all reached their success.
    for must in [
        "list_envs",
        "get_env",
        "create_job",
        "list_jobs",
        "get_job",
        "get_job_metrics",
        "get_job_model",
        "list_job_checkpoints",
        "evaluate_job",
        "list_job_evaluations",
        "list_widget_evaluations",
        "play_episode",
        "list_comparisons",
        "create_experiment",
        "list_experiments",
        "delete_job",
        "get_me",
        "create_token",
        "get_checklist",
        "submit_report",
        "upload_model",
        "trajectories_viewed",
        "instructor_sign_in",
        "list_classes",
        "create_class",
        "instructor_grades",
        "instructor_grades_csv",
        "instructor_audit",
        "badge_class",
        "badge_issuer",
        "healthz",
        "openapi_document",
        "script_templates",
        "save_script",
        "list_scripts",
        "script_versions",
        "script_version",
        "check_script",
        "export_script",
    ] {
        assert!(
            answered.iter().any(|a| a.contains(&format!("({must}) → 2"))),
            "{must} did not succeed: {answered:?}"
        );
    }

    // The websocket for real: a live job's messages all fit `WsMessage`.
    // (The probe revoked its own token last: another student watches.)
    let live = app.create(common::small(20_480), "openapi-ws").await;
    let mut ws = app.ws(live).await;
    let messages = common::read_all(&mut ws).await;
    let mut kinds = BTreeSet::new();
    for v in &messages {
        check_schema(&doc, "WsMessage", v);
        kinds.insert(v["type"].as_str().unwrap().to_string());
    }
    // A job that ended before the socket opened replays its history, whose latest model and
    // evaluation are kept; checkpoints and frames are live only.
    let expected = ["status", "progress", "episode", "model", "evaluation"];
    for kind in expected {
        assert!(kinds.contains(kind), "no `{kind}` message: {kinds:?}");
    }

    app.shutdown().await;
}
