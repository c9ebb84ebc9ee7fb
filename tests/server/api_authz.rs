//! Who may do what. The routes come from the OpenAPI document, so a route added later is covered
//! without touching this file: every instructor route answers 401 without the instructor's token
//! and with a wrong one; every route on a student's job, env session, experiment, evaluation or
//! quiz attempt answers 404 to another student (the same 404 as an id that does not exist), and
//! the websocket of another student's job is refused.

use crate::common;

use common::spawn;
use serde_json::{json, Value};

const ID_ROUTES: &[(&str, &str)] = &[
    ("/api/jobs/{id}", "job"),
    ("/api/sessions/{id}", "session"),
    ("/api/experiments/{id}", "experiment"),
    ("/api/quiz-attempts/{id}", "attempt"),
    ("/api/evaluations/{id}", "evaluation"),
];

fn body_for(operation: &str) -> Value {
    match operation {
        "step_session" => json!({"action": 0}),
        "answer_quiz_attempt" => json!({"answers": {}}),
        "evaluate_job" => json!({"n_eval_episodes": 1}),
        _ => json!({}),
    }
}

#[tokio::test(flavor = "multi_thread")]
async fn another_students_resources_are_not_found_on_every_route() {
    let app = spawn(2, None).await;
    // Ana's things: a finished job with an evaluation, an env session, an experiment, a quiz attempt.
    let job = app.create(common::small(512), "ana").await;
    app.wait_status(job, &["finished"]).await;
    let (s, evaluation) = app
        .post(
            &format!("/api/jobs/{job}/evaluate"),
            json!({"n_eval_episodes": 2, "n_trajectories": 1}),
            "ana",
        )
        .await;
    assert_eq!(s, 201, "{evaluation}");
    let (s, session) = app.post("/api/envs/CartPole-v1/sessions", json!({}), "ana").await;
    assert_eq!(s, 201, "{session}");
    let (s, experiment) = app
        .post(
            "/api/experiments",
            json!({"widget": "06-hiperparametros-e-troubleshooting/learning-rate"}),
            "ana",
        )
        .await;
    assert_eq!(s, 201, "{experiment}");
    let (s, attempt) = app.post("/api/quizzes/conceitos/attempts", json!({}), "ana").await;
    assert_eq!(s, 201, "{attempt}");
    let ids = [
        ("job", job.to_string()),
        ("session", session["id"].to_string()),
        ("experiment", experiment["id"].to_string()),
        ("attempt", attempt["attempt_id"].to_string()),
        ("evaluation", evaluation["id"].to_string()),
    ];

    let (_, doc) = app.get("/api/openapi.json").await;
    let mut checked = 0;
    for (path, item) in doc["paths"].as_object().unwrap() {
        let Some((_, kind)) = ID_ROUTES.iter().find(|(prefix, _)| path.starts_with(prefix)) else {
            continue;
        };
        let id = &ids.iter().find(|(k, _)| k == kind).unwrap().1;
        let url = path.replace("{id}", id);
        for (method, op) in item.as_object().unwrap() {
            let operation = op["operationId"].as_str().unwrap();
            let bia = app.client_as("bia").await;
            let mut req = bia.request(method.to_uppercase().parse().unwrap(), format!("{}{url}", app.url));
            if method != "get" && method != "delete" {
                req = req.json(&body_for(operation));
            }
            let r = req.send().await.unwrap();
            let status = r.status().as_u16();
            let text = r.text().await.unwrap();
            assert_eq!(
                status,
                404,
                "{} {url} ({operation}) as bia: {text}",
                method.to_uppercase()
            );
            assert!(text.contains("not_found"), "{operation}: {text}");
            checked += 1;
        }
    }
    assert!(checked >= 16, "every route on an owned resource was tried ({checked})");

    // Bia cannot use Ana's job as a policy, either.
    let (s, _) = app
        .post(
            "/api/envs/CartPole-v1/compare",
            json!({"policies": [{"job": job}]}),
            "bia",
        )
        .await;
    assert_eq!(s, 404);
    let (s, _) = app
        .post(
            &format!("/api/sessions/{}/step", ids[1].1),
            json!({"policy": "trained", "job": job}),
            "ana",
        )
        .await;
    assert_eq!(s, 200, "ana drives her own session with her own job");
    let (s, bia_session) = app.post("/api/envs/CartPole-v1/sessions", json!({}), "bia").await;
    assert_eq!(s, 201);
    let (s, _) = app
        .post(
            &format!("/api/sessions/{}/step", bia_session["id"]),
            json!({"policy": "trained", "job": job}),
            "bia",
        )
        .await;
    assert_eq!(s, 404, "bia's session cannot run ana's policy");
    // Lists show only one's own.
    let (_, list) = app.get_as("/api/jobs", "bia").await;
    assert!(list["jobs"].as_array().unwrap().is_empty(), "{list}");
    let (s, _) = app
        .get_as(&format!("/api/jobs?student={}", app.student_id("ana").await), "bia")
        .await;
    assert_eq!(s, 403);

    // The websocket of ana's job: refused to bia, open to ana.
    let refused = app.try_ws(job, "bia").await;
    match refused {
        Err(tokio_tungstenite::tungstenite::Error::Http(r)) => assert_eq!(r.status().as_u16(), 404),
        other => panic!("bia's websocket to ana's job was not refused: {:?}", other.map(|_| ())),
    }
    assert!(app.try_ws(job, "ana").await.is_ok());
    // And the page of ana's job is a 404 page for bia.
    let page = app
        .client_as("bia")
        .await
        .get(format!("{}/jobs/{job}", app.url))
        .send()
        .await
        .unwrap();
    assert_eq!(page.status(), 404);
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn every_instructor_route_needs_the_instructors_token() {
    let app = spawn(1, None).await;
    let (_, doc) = app.get("/api/openapi.json").await;
    let student = app.token("ana").await;
    let mut checked = 0;
    for (path, item) in doc["paths"].as_object().unwrap() {
        if !path.starts_with("/api/instructor/") {
            continue;
        }
        let url = path.replace("{id}", "1");
        for (method, _) in item.as_object().unwrap() {
            for auth in [None, Some("errado-errado-errado-errado"), Some(student.as_str())] {
                // A body each route would take, so that only the missing or wrong token is to blame.
                let body = match url.as_str() {
                    "/api/instructor/session" => json!({"token": auth.unwrap_or("")}),
                    "/api/instructor/classes" => json!({"name": "x"}),
                    u if u.ends_with("/overrides") => {
                        json!({"item": "conceitos", "status": "concluido", "comment": "x"})
                    }
                    u if u.ends_with("/grade") => json!({"verdict": "aprovado", "comment": "x"}),
                    u if u.ends_with("/revoke") => json!({"reason": "x"}),
                    _ => json!({}),
                };
                let mut req = reqwest::Client::new()
                    .request(method.to_uppercase().parse().unwrap(), format!("{}{url}", app.url))
                    .json(&body);
                if let Some(token) = auth {
                    req = req.bearer_auth(token);
                }
                let r = req.send().await.unwrap();
                let status = r.status().as_u16();
                let text = r.text().await.unwrap();
                assert_eq!(status, 401, "{} {url} with {auth:?}: {text}", method.to_uppercase());
                assert!(text.contains("instructor_required"), "{text}");
                checked += 1;
            }
        }
    }
    assert!(checked >= 3 * 15, "every instructor route was tried ({checked})");
    let (s, _) = app
        .instructor(reqwest::Method::GET, "/api/instructor/grades", None)
        .await;
    assert_eq!(s, 200, "and the right token opens them");
    app.shutdown().await;
}
