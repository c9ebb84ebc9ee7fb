//! CSRF on every state-changing route, swept from the OpenAPI document: a request that rides a cookie
//! session without the session's `X-CSRF-Token` is refused `403 csrf` before it does anything, whether it
//! comes as JSON, as the `text/plain` body of a cross-site `<form>`, or as a `no-cors` `fetch` from another
//! origin. The same sweep with the header goes through (it is the header, not the route, that decides).
//! The routes that need no session at all (joining, signing in) are listed with why.

use crate::common;

use std::collections::BTreeSet;

use serde_json::{json, Value};

/// Routes that change state without a session, and so have no CSRF value to check: a forged request
/// there acts as nobody.
const WITHOUT_SESSION: &[(&str, &str, &str)] = &[
    (
        "POST",
        "/api/students",
        "joining makes a new student; the session is what it returns",
    ),
    (
        "POST",
        "/api/students/resume",
        "the resume code in the body is the credential",
    ),
    (
        "POST",
        "/api/instructor/session",
        "the instructor token in the body is the credential",
    ),
];

/// The operations of the document that change state: `(method, path)`.
async fn state_changing(app: &common::App) -> Vec<(String, String)> {
    let (_, doc) = app.get("/api/openapi.json").await;
    let mut ops = Vec::new();
    for (path, item) in doc["paths"].as_object().unwrap() {
        for method in ["post", "put", "patch", "delete"] {
            if item.get(method).is_some() {
                ops.push((method.to_uppercase(), path.clone()));
            }
        }
    }
    ops
}

/// `path` with every `{parameter}` replaced by a value of the right shape (the CSRF check comes first,
/// so whether it names something real does not matter).
fn concrete(path: &str) -> String {
    let mut out = String::new();
    let mut rest = path;
    while let Some(i) = rest.find('{') {
        out.push_str(&rest[..i]);
        let j = rest[i..].find('}').unwrap() + i;
        out.push('1');
        rest = &rest[j + 1..];
    }
    out + rest
}

#[derive(Clone, Copy, Debug)]
enum Forgery {
    /// `fetch` with the cookie and a JSON body, no header.
    Json,
    /// A cross-site `<form enctype="text/plain">`: a simple request with a JSON-looking body.
    TextPlainForm,
    /// `fetch(url, {mode: "no-cors", credentials: "include"})` from another origin.
    NoCorsFetch,
}

async fn forge(url: &str, method: &str, path: &str, cookies: &str, how: Forgery) -> (u16, Value) {
    let client = reqwest::Client::new();
    let mut r = client
        .request(method.parse().unwrap(), format!("{url}{}", concrete(path)))
        .header("cookie", cookies);
    r = match how {
        Forgery::Json => r.json(&json!({})),
        Forgery::TextPlainForm => r
            .header("content-type", "text/plain")
            .header("origin", "https://atacante.example")
            .body(r#"{"env": "CartPole-v1", "x": "="}"#),
        Forgery::NoCorsFetch => r
            .header("content-type", "text/plain;charset=UTF-8")
            .header("origin", "https://atacante.example")
            .header("sec-fetch-site", "cross-site")
            .header("sec-fetch-mode", "no-cors")
            .body("{}"),
    };
    let r = r.send().await.unwrap();
    let status = r.status().as_u16();
    let body = r.json().await.unwrap_or(Value::Null);
    (status, body)
}

#[tokio::test(flavor = "multi_thread")]
async fn every_state_changing_route_refuses_a_cookie_request_without_the_csrf_header() {
    let app = common::spawn(1, None).await;
    let ana = app.student("ana").await;
    let student_cookies = common::cookie_header(&ana.cookies);
    let signed_in = reqwest::Client::new()
        .post(format!("{}/api/instructor/session", app.url))
        .json(&json!({"token": common::INSTRUCTOR_TOKEN}))
        .send()
        .await
        .unwrap();
    assert!(signed_in.status().is_success(), "{}", signed_in.status());
    let instructor_cookies: Vec<String> = signed_in
        .headers()
        .get_all("set-cookie")
        .iter()
        .map(|v| v.to_str().unwrap().split(';').next().unwrap().to_string())
        .collect();
    let instructor_cookies = instructor_cookies.join("; ");

    let ops = state_changing(&app).await;
    assert!(
        ops.len() >= 25,
        "the document lists {} state-changing operations",
        ops.len()
    );
    let mut without_session = BTreeSet::new();
    for (method, path) in &ops {
        let cookies = if path.starts_with("/api/instructor") {
            &instructor_cookies
        } else {
            &student_cookies
        };
        for how in [Forgery::Json, Forgery::TextPlainForm, Forgery::NoCorsFetch] {
            let (status, body) = forge(&app.url, method, path, cookies, how).await;
            if status == 403 && body["error"]["code"] == "csrf" {
                continue;
            }
            assert!(status < 500, "{method} {path} ({how:?}) answered {status}: {body}");
            without_session.insert((method.clone(), path.clone()));
        }
    }
    let expected: BTreeSet<(String, String)> = WITHOUT_SESSION
        .iter()
        .map(|(m, p, _)| (m.to_string(), p.to_string()))
        .collect();
    assert_eq!(
        without_session, expected,
        "every state-changing route that reads a session checks its CSRF value"
    );

    // The forged stop and resume of a running job did nothing; with the header, they work.
    let id = app.create(common::small(1_000_000), "ana").await;
    app.wait_status(id, &["running"]).await;
    for how in [Forgery::TextPlainForm, Forgery::NoCorsFetch] {
        let (status, _) = forge(&app.url, "POST", &format!("/api/jobs/{id}/stop"), &student_cookies, how).await;
        assert_eq!(status, 403);
    }
    assert_eq!(app.get(&format!("/api/jobs/{id}")).await.1["status"], "running");
    let csrf = ana.cookies.iter().find(|(k, _)| k == "reforco_csrf").unwrap().1.clone();
    let stopped = reqwest::Client::new()
        .post(format!("{}/api/jobs/{id}/stop", app.url))
        .header("cookie", &student_cookies)
        .header("x-csrf-token", &csrf)
        .send()
        .await
        .unwrap();
    assert_eq!(stopped.status().as_u16(), 200);
    app.wait_status(id, &["stopped"]).await;
    let (status, _) = forge(
        &app.url,
        "POST",
        &format!("/api/jobs/{id}/resume"),
        &student_cookies,
        Forgery::NoCorsFetch,
    )
    .await;
    assert_eq!(status, 403);
    assert_eq!(app.get(&format!("/api/jobs/{id}")).await.1["status"], "stopped");
    app.shutdown().await;
}
