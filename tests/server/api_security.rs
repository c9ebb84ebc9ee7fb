//! What a security probe of the server found (issue 22), each against the real server: spreadsheet-safe
//! CSVs, no cache keeping personal answers, public certificates without internal ids, CSRF values that are
//! always the server's, links that never come from the `Host` header, revoked certificates that stay
//! revoked, and instructor sessions that end with the token that opened them.

use crate::common;

use common::{spawn, spawn_with, App, INSTRUCTOR_TOKEN};
use reqwest::Method;
use serde_json::{json, Value};

/// Overrides every checklist item of `user` to `concluido` (the fixture of a finished course) and
/// issues their certificate; its ID.
async fn certify(app: &App, user: &str) -> String {
    let id = app.student_id(user).await;
    let (s, c) = app.get_as("/api/checklist", user).await;
    assert_eq!(s, 200, "{c}");
    for i in c["items"].as_array().unwrap() {
        let (s, g) = app
            .instructor(
                Method::POST,
                &format!("/api/instructor/students/{id}/overrides"),
                Some(json!({"item": i["item"], "status": "concluido", "comment": "visto em aula"})),
            )
            .await;
        assert_eq!(s, 200, "{g}");
    }
    let (s, cert) = app.post("/api/certificate", json!({}), user).await;
    assert_eq!(s, 201, "{cert}");
    cert["id"].as_str().unwrap().to_string()
}

/// The keys of every object in `v`, however deep.
fn keys(v: &Value, out: &mut Vec<String>) {
    match v {
        Value::Object(m) => {
            for (k, v) in m {
                out.push(k.clone());
                keys(v, out);
            }
        }
        Value::Array(a) => a.iter().for_each(|v| keys(v, out)),
        _ => {}
    }
}

/// The `(name, value)` pairs of a response's `Set-Cookie` headers.
fn set_cookies(r: &reqwest::Response) -> Vec<(String, String)> {
    r.headers()
        .get_all("set-cookie")
        .iter()
        .filter_map(|v| v.to_str().unwrap().split(';').next())
        .filter_map(|pair| pair.split_once('='))
        .map(|(k, v)| (k.to_string(), v.to_string()))
        .collect()
}

fn cookie_value<'a>(cookies: &'a [(String, String)], name: &str) -> &'a str {
    &cookies.iter().find(|(k, _)| k == name).unwrap().1
}

#[tokio::test(flavor = "multi_thread")]
async fn csv_cells_that_a_student_typed_never_run_as_formulas() {
    let app = spawn(1, None).await;
    let names = [
        "=HYPERLINK(\"http://x.example/?\"&A1, \"clique\")",
        "+cmd|' /C calc'!A0",
        "@SUM(1+1)*cmd|' /C calc'!A0",
        "-2+3+cmd|' /C calc'!A0",
    ];
    for name in names {
        let id = app.student_id(name).await;
        let (s, g) = app
            .instructor(
                Method::POST,
                &format!("/api/instructor/students/{id}/overrides"),
                Some(json!({"item": "conceitos", "status": "concluido", "comment": "=1+1"})),
            )
            .await;
        assert_eq!(s, 200, "{g}");
    }
    for (path, name_column) in [("grades.csv", 1), ("audit.csv", 3)] {
        let r = app
            .client
            .get(format!("{}/api/instructor/{path}", app.url))
            .send()
            .await
            .unwrap();
        assert_eq!(r.status(), 200);
        let rows = crate::api_grading::python_csv(&r.bytes().await.unwrap());
        assert_eq!(rows.len(), 1 + names.len(), "{path}: {rows:?}");
        for row in &rows {
            for cell in row {
                assert!(
                    !cell.starts_with(['=', '+', '-', '@', '\t', '\r']),
                    "{path}: a cell a spreadsheet would run: {cell:?} in {row:?}"
                );
            }
        }
        let shown: Vec<&str> = rows[1..].iter().map(|r| r[name_column].as_str()).collect();
        for name in names {
            assert!(
                shown.contains(&format!("'{name}").as_str()),
                "{path}: {name} kept whole, as text: {shown:?}"
            );
        }
        if path == "audit.csv" {
            assert!(rows[1..].iter().all(|r| r[7] == "'=1+1"), "{rows:?}");
        }
    }
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn no_cache_keeps_an_answer_that_depends_on_who_asks() {
    let app = spawn(1, None).await;
    let ana = app.student("ana").await;
    let cookies = common::cookie_header(&ana.cookies);
    let plain = reqwest::Client::new();
    let cache_control = |r: &reqwest::Response| {
        r.headers()
            .get("cache-control")
            .map(|v| v.to_str().unwrap().to_string())
    };
    for (what, request) in [
        (
            "/api/me by token",
            plain.get(format!("{}/api/me", app.url)).bearer_auth(&ana.token),
        ),
        (
            "/api/jobs by token",
            plain.get(format!("{}/api/jobs", app.url)).bearer_auth(&ana.token),
        ),
        (
            "/api/checklist by cookie",
            plain
                .get(format!("{}/api/checklist", app.url))
                .header("cookie", &cookies),
        ),
        (
            "/api/me/tokens by cookie",
            plain
                .get(format!("{}/api/me/tokens", app.url))
                .header("cookie", &cookies),
        ),
        (
            "/api/envs by token",
            plain.get(format!("{}/api/envs", app.url)).bearer_auth(&ana.token),
        ),
        (
            "/api/instructor/grades",
            plain
                .get(format!("{}/api/instructor/grades", app.url))
                .bearer_auth(INSTRUCTOR_TOKEN),
        ),
        (
            "/api/instructor/students/{id}",
            plain
                .get(format!("{}/api/instructor/students/{}", app.url, ana.id))
                .bearer_auth(INSTRUCTOR_TOKEN),
        ),
        (
            "a 404 of a job by token",
            plain.get(format!("{}/api/jobs/999", app.url)).bearer_auth(&ana.token),
        ),
    ] {
        let r = request.send().await.unwrap();
        assert_eq!(cache_control(&r).as_deref(), Some("no-store"), "{what}: {}", r.status());
    }
    // What is the same for everyone may be cached.
    let r = plain.get(format!("{}/api/envs", app.url)).send().await.unwrap();
    assert_eq!((r.status().as_u16(), cache_control(&r)), (200, None));
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn a_public_certificate_names_the_student_and_holds_no_internal_id() {
    let app = spawn(1, None).await;
    let id = certify(&app, "Ana Souza").await;
    let student = app.student_id("Ana Souza").await;
    for path in [
        format!("/api/certificates/{id}"),
        format!("/api/badges/assertions/{id}"),
    ] {
        let r = reqwest::get(format!("{}{path}", app.url)).await.unwrap();
        assert_eq!(r.status(), 200, "{path}");
        let body: Value = serde_json::from_str(&r.text().await.unwrap()).unwrap();
        let mut found = Vec::new();
        keys(&body, &mut found);
        for internal in ["owner", "student", "student_id", "class_id", "reissue_allowed_ms"] {
            assert!(!found.iter().any(|k| k == internal), "{path}: {internal} in {body}");
        }
        assert!(body.to_string().contains("Ana Souza"), "{path}: {body}");
        if path.contains("badges") {
            // Open Badges 2.0's recipient: the certificate's own verification URL, not the student's id.
            assert_eq!(body["recipient"]["type"], "url");
            assert_eq!(
                body["recipient"]["identity"],
                format!("{}/certificados/{id}", app.url),
                "{body}"
            );
        } else {
            assert_eq!(
                (body["id"].as_str(), body["class_name"].as_str()),
                (Some(id.as_str()), Some("Turma aberta"))
            );
        }
    }
    // The student and the instructor still see whose it is.
    let (_, mine) = app.get_as("/api/certificate", "Ana Souza").await;
    assert_eq!(mine["owner"], student.to_string(), "{mine}");
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn a_csrf_cookie_the_client_brings_is_never_the_sessions() {
    let app = spawn(1, None).await;
    let planted = "0123456789abcdef0123456789abcdef";
    let client = reqwest::Client::new();
    let r = client
        .post(format!("{}/api/students", app.url))
        .header("cookie", format!("reforco_csrf={planted}"))
        .json(&json!({"display_name": "Ana", "class_code": "ABERTA"}))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 201);
    let cookies = set_cookies(&r);
    let issued = cookie_value(&cookies, "reforco_csrf").to_string();
    assert_ne!(issued, planted, "the server made its own");
    assert_eq!(issued.len(), 32);
    let session = format!("reforco_session={}", cookie_value(&cookies, "reforco_session"));
    // A report too short is refused after the CSRF check: 422 means the check let it through.
    let report = |csrf: &str| {
        client
            .post(format!("{}/api/reports", app.url))
            .header("cookie", format!("{session}; reforco_csrf={csrf}"))
            .header("x-csrf-token", csrf)
            .json(&json!({"body": "curto"}))
            .send()
    };
    assert_eq!(
        report(planted).await.unwrap().status(),
        403,
        "the planted value is refused"
    );
    assert_eq!(
        report(&issued).await.unwrap().status(),
        422,
        "the issued one is the session's"
    );

    // The instructor signing in in the same browser gets the value of the session already there,
    // which the server made, and never the planted one.
    let r = client
        .post(format!("{}/api/instructor/session", app.url))
        .header("cookie", format!("{session}; reforco_csrf={planted}"))
        .json(&json!({ "token": INSTRUCTOR_TOKEN }))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 204);
    assert_eq!(cookie_value(&set_cookies(&r), "reforco_csrf"), issued);
    let r = client
        .post(format!("{}/api/instructor/session", app.url))
        .header("cookie", format!("reforco_csrf={planted}"))
        .json(&json!({ "token": INSTRUCTOR_TOKEN }))
        .send()
        .await
        .unwrap();
    let alone = cookie_value(&set_cookies(&r), "reforco_csrf").to_string();
    assert!(alone != planted && alone != issued, "{alone}");
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn links_come_from_the_settings_never_from_the_host_header() {
    let app = spawn(1, None).await;
    let id = certify(&app, "ana").await;
    let forged = reqwest::Client::new();
    let get = |url: String| forged.get(url).header("host", "evil.example").send();
    let assertion: Value = get(format!("{}/api/badges/assertions/{id}", app.url))
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let badge: Value = get(format!("{}/api/badges/badge", app.url))
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let issuer: Value = get(format!("{}/api/badges/issuer", app.url))
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let page = get(format!("{}/certificados/{id}", app.url))
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    for (what, text) in [
        ("assertion", assertion.to_string()),
        ("badge", badge.to_string()),
        ("issuer", issuer.to_string()),
        ("page", page),
    ] {
        assert!(!text.contains("evil.example"), "{what}: {text}");
    }
    // Without --public-url, the address the server listens on.
    assert_eq!(assertion["id"], format!("{}/api/badges/assertions/{id}", app.url));
    assert_eq!(issuer["url"], app.url);
    app.shutdown().await;

    // --public-url is what every link starts with.
    let app = spawn_with(1, None, |s| s.public_url = Some("https://rl.escola.example".into())).await;
    let id = certify(&app, "bia").await;
    let assertion: Value = get(format!("{}/api/badges/assertions/{id}", app.url))
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(
        assertion["id"],
        format!("https://rl.escola.example/api/badges/assertions/{id}")
    );
    app.shutdown().await;

    // Listening on every interface without --public-url, no address is the one students reach: no
    // certificate is issued (one nobody could verify), and the server says why.
    let app = spawn_with(1, None, |s| s.addr = "0.0.0.0:0".parse().unwrap()).await;
    let (s, e) = app.post("/api/certificate", json!({}), "caio").await;
    assert_eq!(
        (s, e["error"]["code"].as_str()),
        (503, Some("public_url_required")),
        "{e}"
    );
    assert!(e["error"]["message"].as_str().unwrap().contains("--public-url"), "{e}");
    let r = reqwest::get(format!("{}/api/badges/issuer", app.url)).await.unwrap();
    assert_eq!(r.status(), 503);
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn a_revoked_certificate_stays_revoked_until_the_instructor_allows_a_new_one() {
    let app = spawn(1, None).await;
    let first = certify(&app, "ana").await;
    let (s, e) = app
        .instructor(
            Method::POST,
            &format!("/api/instructor/certificates/{first}/allow-reissue"),
            Some(json!({"comment": "nada a permitir"})),
        )
        .await;
    assert_eq!(s, 409, "{e}");
    assert!(e.contains("certificate_not_revoked"), "{e}");
    let (s, _) = app
        .instructor(
            Method::POST,
            &format!("/api/instructor/certificates/{first}/revoke"),
            Some(json!({"reason": "plágio no relatório"})),
        )
        .await;
    assert_eq!(s, 200);

    // Every item still passes, yet asking again brings no new certificate.
    for _ in 0..2 {
        let (s, e) = app.post("/api/certificate", json!({}), "ana").await;
        assert_eq!(
            (s, e["error"]["code"].as_str()),
            (409, Some("certificate_revoked")),
            "{e}"
        );
    }
    let (s, _) = app.get_as("/api/certificate", "ana").await;
    assert_eq!(s, 404, "the student has no valid certificate");
    let (_, list) = app.instructor(Method::GET, "/api/instructor/certificates", None).await;
    let list: Value = serde_json::from_str(&list).unwrap();
    assert_eq!(list["certificates"].as_array().unwrap().len(), 1, "{list}");

    // The instructor allows a new one, on the record.
    let (s, allowed) = app
        .instructor(
            Method::POST,
            &format!("/api/instructor/certificates/{}/allow-reissue", first.to_lowercase()),
            Some(json!({"comment": "refez o relatório"})),
        )
        .await;
    assert_eq!(s, 200, "{allowed}");
    let allowed: Value = serde_json::from_str(&allowed).unwrap();
    assert!(
        allowed["reissue_allowed_ms"].is_i64() && allowed["revoked_ms"].is_i64(),
        "{allowed}"
    );
    let (_, audit) = app.instructor(Method::GET, "/api/instructor/audit", None).await;
    let audit: Value = serde_json::from_str(&audit).unwrap();
    let newest = &audit["entries"][0];
    assert_eq!(
        (
            newest["item"].as_str(),
            newest["old_value"].as_str(),
            newest["new_value"].as_str(),
            newest["comment"].as_str()
        ),
        (
            Some("certificado"),
            Some("revogado"),
            Some("nova emissão permitida"),
            Some("refez o relatório")
        ),
        "{audit}"
    );
    let (s, second) = app.post("/api/certificate", json!({}), "ana").await;
    assert_eq!(s, 201, "{second}");
    assert_ne!(second["id"], first.as_str());
    let old: Value = reqwest::get(format!("{}/api/badges/assertions/{first}", app.url))
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(old["revoked"], true, "the old one stays revoked: {old}");

    // Revoked again, the new one stays revoked too: the permission was for one new certificate.
    let second = second["id"].as_str().unwrap();
    app.instructor(
        Method::POST,
        &format!("/api/instructor/certificates/{second}/revoke"),
        Some(json!({"reason": "de novo"})),
    )
    .await;
    let (s, e) = app.post("/api/certificate", json!({}), "ana").await;
    assert_eq!(
        (s, e["error"]["code"].as_str()),
        (409, Some("certificate_revoked")),
        "{e}"
    );
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn a_new_instructor_token_ends_the_sessions_of_the_old_one_across_restarts() {
    let app = spawn(1, None).await;
    let r = reqwest::Client::new()
        .post(format!("{}/api/instructor/session", app.url))
        .json(&json!({ "token": INSTRUCTOR_TOKEN }))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 204);
    let cookies = set_cookies(&r);
    let header = common::cookie_header(&cookies);
    let csrf = cookie_value(&cookies, "reforco_csrf").to_string();
    let as_session = |url: String| {
        let (header, csrf) = (header.clone(), csrf.clone());
        async move {
            let client = reqwest::Client::new();
            let read = client
                .get(format!("{url}/api/instructor/classes"))
                .header("cookie", &header)
                .send()
                .await
                .unwrap()
                .status()
                .as_u16();
            let write = client
                .post(format!("{url}/api/instructor/classes"))
                .header("cookie", &header)
                .header("x-csrf-token", &csrf)
                .json(&json!({"name": "Turma da sessão antiga"}))
                .send()
                .await
                .unwrap()
                .status()
                .as_u16();
            (read, write)
        }
    };
    assert_eq!(as_session(app.url.clone()).await, (200, 201));
    let dir = app.shutdown().await;

    // The same token again: the session holds.
    let app = spawn(1, Some(dir)).await;
    assert_eq!(as_session(app.url.clone()).await, (200, 201));
    let dir = app.shutdown().await;

    // Another token: the old session can neither read nor write, now or after later restarts.
    let new_token = "outro-token-do-instrutor-9876543210";
    let app = spawn_with(1, Some(dir), |s| s.instructor_token = Some(new_token.into())).await;
    assert_eq!(as_session(app.url.clone()).await, (401, 401));
    let (s, _) = app.instructor(Method::GET, "/api/instructor/classes", None).await;
    assert_eq!(s, 401, "nor does the old token");
    let dir = app.shutdown().await;
    let app = spawn_with(1, Some(dir), |s| s.instructor_token = Some(new_token.into())).await;
    assert_eq!(as_session(app.url.clone()).await, (401, 401));
    let r = common::bearer_client(new_token)
        .get(format!("{}/api/instructor/classes", app.url))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    app.shutdown().await;
}

/// Polls the instructor's `GET /api/instructor/health` until `ready` holds (30 s at most).
async fn wait_health(app: &App, what: &str, ready: impl Fn(&Value) -> bool) -> Value {
    let start = std::time::Instant::now();
    loop {
        let (s, h) = app.get("/api/instructor/health").await;
        assert_eq!(s, 200, "{h}");
        if ready(&h) {
            return h;
        }
        assert!(
            start.elapsed() < std::time::Duration::from_secs(30),
            "never {what}: {h}"
        );
        tokio::time::sleep(std::time::Duration::from_millis(50)).await;
    }
}

async fn public_health(app: &App) -> Value {
    let r = reqwest::get(format!("{}/healthz", app.url)).await.unwrap();
    assert_eq!(r.status(), 200);
    r.json().await.unwrap()
}

#[tokio::test(flavor = "multi_thread")]
async fn the_public_health_check_says_only_ok_and_the_instructor_sees_the_details() {
    let app = spawn(1, None).await;
    assert_eq!(public_health(&app).await, json!({"status": "ok"}));
    let r = reqwest::get(format!("{}/api/instructor/health", app.url))
        .await
        .unwrap();
    assert_eq!(r.status(), 401, "the details are the instructor's");
    let h = wait_health(&app, "read", |_| true).await;
    assert_eq!(
        (h["status"].as_str(), h["reasons"].as_array().map(Vec::len)),
        (Some("ok"), Some(0)),
        "{h}"
    );
    assert!(h["disk"]["free_bytes"].as_u64().is_some_and(|b| b > 0), "{h}");
    assert_eq!(
        (h["workers"]["capacity"].as_u64(), h["workers"]["engine"].is_null()),
        (Some(1), true),
        "{h}"
    );
    assert_eq!(h["queue"], json!({"queued": 0, "running": 0}));
    // One worker: a second long job waits behind the first.
    let first = app.create(common::small(2_000_000), "ana").await;
    let second = app.create(common::small(2_000_000), "bia").await;
    wait_health(&app, "one running, one queued", |h| {
        h["queue"] == json!({"queued": 1, "running": 1})
    })
    .await;
    for id in [second, first] {
        let (s, _) = app
            .post(
                &format!("/api/jobs/{id}/stop"),
                json!({}),
                if id == first { "ana" } else { "bia" },
            )
            .await;
        assert_eq!(s, 200);
    }
    wait_health(&app, "empty again", |h| {
        h["queue"] == json!({"queued": 0, "running": 0})
    })
    .await;
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn with_an_engine_and_no_worker_the_server_is_degraded_until_one_joins() {
    let Some(nats) = common::engine::Nats::start() else {
        return;
    };
    let url = nats.url.clone();
    let app = spawn_with(1, None, move |s| s.engine = Some(url)).await;
    assert_eq!(public_health(&app).await, json!({"status": "degraded"}));
    let job = app.create(common::small(2048), "ana").await;
    let h = wait_health(&app, "queued", |h| h["queue"]["queued"] == 1).await;
    assert_eq!(
        (h["status"].as_str(), h["workers"]["capacity"].as_u64()),
        (Some("degraded"), Some(0)),
        "{h}"
    );
    let reasons = h["reasons"].to_string();
    assert!(reasons.contains("reforco worker"), "{h}");
    let _worker = common::engine::Worker::start(&nats.url, "sala-1");
    wait_health(&app, "ok with a worker", |h| h["status"] == "ok").await;
    assert_eq!(public_health(&app).await, json!({"status": "ok"}));
    app.wait_status(job, &["finished"]).await;
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn only_a_browser_session_makes_credentials_and_a_new_resume_code_signs_out_the_others() {
    let app = spawn(1, None).await;
    let ana = app.student("ana").await;
    let browser = common::cookie_header(&ana.cookies);
    let csrf = cookie_value(&ana.cookies, "reforco_csrf").to_string();
    let client = reqwest::Client::new();
    // An API token can neither mint another nor change the resume code.
    for path in ["/api/me/tokens", "/api/me/resume-code"] {
        let r = client
            .post(format!("{}{path}", app.url))
            .bearer_auth(&ana.token)
            .json(&json!({}))
            .send()
            .await
            .unwrap();
        assert_eq!(r.status(), 403, "{path}");
        let e: Value = r.json().await.unwrap();
        assert_eq!(e["error"]["code"], "session_required", "{path}: {e}");
    }

    // Another device signs in with the resume code.
    let r = client
        .post(format!("{}/api/students/resume", app.url))
        .json(&json!({"resume_code": ana.resume_code}))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    let other_cookies = set_cookies(&r);
    let other_csrf = cookie_value(&other_cookies, "reforco_csrf").to_string();
    let other = common::cookie_header(&other_cookies);
    let me = |cookies: String| {
        let client = client.clone();
        let url = app.url.clone();
        async move {
            client
                .get(format!("{url}/api/me"))
                .header("cookie", cookies)
                .send()
                .await
                .unwrap()
                .status()
                .as_u16()
        }
    };
    assert_eq!((me(browser.clone()).await, me(other.clone()).await), (200, 200));
    // That device makes itself a token.
    let r = client
        .post(format!("{}/api/me/tokens", app.url))
        .header("cookie", &other)
        .header("x-csrf-token", &other_csrf)
        .json(&json!({"label": "do outro aparelho"}))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 201);
    let other_token = r.json::<Value>().await.unwrap()["token"].as_str().unwrap().to_string();
    let by_token = |token: String| {
        let client = client.clone();
        let url = app.url.clone();
        async move {
            let r = client
                .get(format!("{url}/api/me"))
                .bearer_auth(token)
                .send()
                .await
                .unwrap();
            r.status().as_u16()
        }
    };
    assert_eq!(by_token(other_token.clone()).await, 200);
    // A new code from the first browser signs the other one out (whoever had the old code).
    let r = client
        .post(format!("{}/api/me/resume-code", app.url))
        .header("cookie", &browser)
        .header("x-csrf-token", &csrf)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    assert_eq!((me(browser.clone()).await, me(other).await), (200, 401));
    assert_eq!(
        by_token(other_token).await,
        401,
        "a token the ended session made ends with it"
    );
    assert_eq!(
        by_token(ana.token.clone()).await,
        200,
        "the tokens this browser made keep working"
    );

    // At most MAX_TOKENS_PER_STUDENT tokens hold at once (the harness made one).
    let max = reforco::web::routes::students::MAX_TOKENS_PER_STUDENT;
    let create = || {
        client
            .post(format!("{}/api/me/tokens", app.url))
            .header("cookie", &browser)
            .header("x-csrf-token", &csrf)
            .json(&json!({"label": "mais um"}))
            .send()
    };
    let mut last = None;
    for _ in 1..max {
        let r = create().await.unwrap();
        assert_eq!(r.status(), 201);
        last = Some(r.json::<Value>().await.unwrap()["id"].as_i64().unwrap());
    }
    let r = create().await.unwrap();
    assert_eq!(r.status(), 409);
    let e: Value = r.json().await.unwrap();
    assert_eq!(e["error"]["code"], "limit_tokens", "{e}");
    let r = client
        .delete(format!("{}/api/me/tokens/{}", app.url, last.unwrap()))
        .bearer_auth(&ana.token)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 204);
    assert_eq!(create().await.unwrap().status(), 201, "a revoked token frees its place");
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn a_session_ends_on_the_server_when_idle_too_long_or_too_old() {
    use reforco::store::{SESSION_IDLE_DAYS, SESSION_MAX_AGE_DAYS};
    let app = spawn(1, None).await;
    let client = reqwest::Client::new();
    let session = |name: &'static str| {
        let url = app.url.clone();
        async move {
            let r = reqwest::Client::new()
                .post(format!("{url}/api/students"))
                .json(&json!({"display_name": name, "class_code": "ABERTA"}))
                .send()
                .await
                .unwrap();
            let cookies = set_cookies(&r);
            let token = cookie_value(&cookies, "reforco_session").to_string();
            (
                format!("reforco_session={token}"),
                reforco::web::auth::sha256_hex(&token),
            )
        }
    };
    let me = |cookie: String| {
        let client = client.clone();
        let url = app.url.clone();
        async move {
            client
                .get(format!("{url}/api/me"))
                .header("cookie", cookie)
                .send()
                .await
                .unwrap()
                .status()
                .as_u16()
        }
    };
    let (idle, idle_hash) = session("ana").await;
    let (old, old_hash) = session("bia").await;
    let (fresh, _) = session("caio").await;
    let day_ms: i64 = 24 * 3600 * 1000;
    let db = rusqlite::Connection::open(app.dir.path().join("reforco.sqlite3")).unwrap();
    db.busy_timeout(std::time::Duration::from_secs(10)).unwrap();
    // Unused for a day more than the idle limit; in use every day, but started longer ago than the maximum.
    db.execute(
        "UPDATE auth_sessions SET last_ms = last_ms - ?2 WHERE token_hash = ?1",
        rusqlite::params![idle_hash, (SESSION_IDLE_DAYS + 1) * day_ms],
    )
    .unwrap();
    db.execute(
        "UPDATE auth_sessions SET created_ms = created_ms - ?2 WHERE token_hash = ?1",
        rusqlite::params![old_hash, (SESSION_MAX_AGE_DAYS + 1) * day_ms],
    )
    .unwrap();
    assert_eq!((me(idle).await, me(old).await, me(fresh).await), (401, 401, 200));
    let left: i64 = db
        .query_row(
            "SELECT count(*) FROM auth_sessions WHERE token_hash IN (?1, ?2)",
            rusqlite::params![idle_hash, old_hash],
            |r| r.get(0),
        )
        .unwrap();
    assert_eq!(left, 0, "an ended session is deleted");
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn the_instructor_stops_and_deletes_a_students_job_on_the_record() {
    let app = spawn(1, None).await;
    let id = app.create(common::small(2_000_000), "ana").await;
    common::wait_steps(&app.client, &app.url, id, 256).await;
    let (s, body) = app
        .instructor(Method::POST, &format!("/api/jobs/{id}/stop"), None)
        .await;
    assert_eq!(s, 200, "{body}");
    app.wait_status(id, &["stopped"]).await;
    let (s, body) = app.instructor(Method::DELETE, &format!("/api/jobs/{id}"), None).await;
    assert_eq!(s, 204, "{body}");
    let (s, _) = app.get(&format!("/api/jobs/{id}")).await;
    assert_eq!(s, 404);
    let (_, audit) = app.instructor(Method::GET, "/api/instructor/audit", None).await;
    let audit: Value = serde_json::from_str(&audit).unwrap();
    let entries: Vec<(&str, &str, &str, &str)> = audit["entries"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| {
            (
                e["item"].as_str().unwrap(),
                e["old_value"].as_str().unwrap(),
                e["new_value"].as_str().unwrap(),
                e["actor"].as_str().unwrap(),
            )
        })
        .collect();
    let item = format!("treino {id}");
    assert_eq!(
        entries,
        [
            (item.as_str(), "stopped", "apagado", "instrutor"),
            (item.as_str(), "running", "parado", "instrutor")
        ],
        "{audit}"
    );
    assert_eq!(audit["entries"][0]["owner"], app.student_id("ana").await.to_string());
    // Another student still cannot.
    let other = app.create(common::small(2_000_000), "ana").await;
    let (s, _) = app.post(&format!("/api/jobs/{other}/stop"), json!({}), "bia").await;
    assert_eq!(s, 404);
    let (s, _) = app.post(&format!("/api/jobs/{other}/stop"), json!({}), "ana").await;
    assert_eq!(s, 200);
    app.shutdown().await;
}

/// Quiz attempts (per quiz), reports and script versions each allow a burst then answer 429; reports and
/// script versions have a quota per student, past which nothing more is kept.
#[tokio::test(flavor = "multi_thread")]
async fn quiz_attempts_reports_and_scripts_are_limited_per_student() {
    use reforco::web::rate_limit::Rate;
    use reforco::web::routes::checklist::{MAX_REPORTS_PER_STUDENT, MIN_REPORT_CHARS};
    use reforco::web::routes::scripts::MAX_SCRIPT_BYTES_PER_STUDENT;
    let two = Rate {
        burst: 2,
        per: std::time::Duration::from_secs(3600),
    };
    let app = spawn_with(1, None, |s| {
        s.rate_limits.quiz_attempt = two;
        s.rate_limits.report = two;
        s.rate_limits.save_script = two;
    })
    .await;
    let code = |e: &Value| e["error"]["code"].as_str().map(str::to_string);

    // Two attempts of one quiz, then a wait; another quiz has its own window, and so has another student.
    for _ in 0..2 {
        let (s, a) = app.post("/api/quizzes/conceitos/attempts", json!({}), "ana").await;
        assert_eq!(s, 201, "{a}");
    }
    let (s, e) = app.post("/api/quizzes/conceitos/attempts", json!({}), "ana").await;
    assert_eq!((s, code(&e).as_deref()), (429, Some("rate_limited")), "{e}");
    assert!(e["error"]["message"].as_str().unwrap().contains("quiz"), "{e}");
    assert_eq!(app.post("/api/quizzes/curvas/attempts", json!({}), "ana").await.0, 201);
    assert_eq!(
        app.post("/api/quizzes/conceitos/attempts", json!({}), "bia").await.0,
        201
    );

    // Reports.
    let report = json!({"body": "r".repeat(MIN_REPORT_CHARS)});
    for _ in 0..2 {
        let (s, r) = app.post("/api/reports", report.clone(), "ana").await;
        assert_eq!(s, 201, "{r}");
    }
    let (s, e) = app.post("/api/reports", report.clone(), "ana").await;
    assert_eq!((s, code(&e).as_deref()), (429, Some("rate_limited")), "{e}");

    // Scripts.
    let script = |n: usize| json!({"name": "MeuAmbiente", "kind": "env", "source": format!("# versão {n}\n")});
    for n in 0..2 {
        let (s, v) = app.post("/api/scripts", script(n), "ana").await;
        assert_eq!(s, 201, "{v}");
    }
    let (s, e) = app.post("/api/scripts", script(2), "ana").await;
    assert_eq!((s, code(&e).as_deref()), (429, Some("rate_limited")), "{e}");

    // Caio has handed in all the reports the server keeps, and his scripts hold nearly all it keeps of them.
    let caio = app.student_id("caio").await.to_string();
    let db = rusqlite::Connection::open(app.dir.path().join("reforco.sqlite3")).unwrap();
    db.busy_timeout(std::time::Duration::from_secs(10)).unwrap();
    for _ in 0..MAX_REPORTS_PER_STUDENT {
        db.execute(
            "INSERT INTO reports (owner, body, submitted_ms) VALUES (?1, 'antigo', 0)",
            [&caio],
        )
        .unwrap();
    }
    db.execute(
        "INSERT INTO scripts (owner, name, created_ms) VALUES (?1, 'Grande', 0)",
        [&caio],
    )
    .unwrap();
    db.execute(
        "INSERT INTO script_versions (script_id, version, kind, source, created_ms)
         VALUES (last_insert_rowid(), 1, 'env', ?1, 0)",
        ["#".repeat(MAX_SCRIPT_BYTES_PER_STUDENT as usize - 4)],
    )
    .unwrap();
    let (s, e) = app.post("/api/reports", report, "caio").await;
    assert_eq!((s, code(&e).as_deref()), (409, Some("limit_reports")), "{e}");
    let (s, e) = app.post("/api/scripts", script(0), "caio").await;
    assert_eq!((s, code(&e).as_deref()), (507, Some("script_quota")), "{e}");
    let (_, reports) = app.get_as("/api/reports", "caio").await;
    assert_eq!(
        reports["reports"].as_array().unwrap().len() as u64,
        MAX_REPORTS_PER_STUDENT,
        "the refused one is not kept"
    );
    let (_, scripts) = app.get_as("/api/scripts", "caio").await;
    assert_eq!(scripts.as_array().unwrap().len(), 1, "{scripts}");
    app.shutdown().await;
}
