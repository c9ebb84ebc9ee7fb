//! Students and classes against the real server: joining with a class code, the session cookie's
//! attributes, CSRF on cookie sessions, the resume code on another device, API tokens (hashed,
//! revocable), closed classes and rotated codes, and the old `X-Reforco-User` header ignored
//! unless the development flag is on.

use crate::common;

use common::{spawn, INSTRUCTOR_TOKEN};
use reforco::web::{Application, Settings};
use serde_json::{json, Value};

/// A browser-like client: keeps nothing, so each request carries the cookies we give it.
fn client() -> reqwest::Client {
    reqwest::Client::new()
}

struct Joined {
    cookies: String,
    csrf: String,
    set_cookie: Vec<String>,
    body: Value,
}

async fn join(url: &str, name: &str, code: &str) -> Result<Joined, (u16, Value)> {
    let r = client()
        .post(format!("{url}/api/students"))
        .json(&json!({"display_name": name, "class_code": code}))
        .send()
        .await
        .unwrap();
    let status = r.status().as_u16();
    let set_cookie: Vec<String> = r
        .headers()
        .get_all("set-cookie")
        .iter()
        .map(|v| v.to_str().unwrap().to_string())
        .collect();
    let body: Value = r.json().await.unwrap();
    if status != 201 {
        return Err((status, body));
    }
    let pairs: Vec<&str> = set_cookie.iter().map(|c| c.split(';').next().unwrap()).collect();
    let csrf = pairs
        .iter()
        .find_map(|p| p.strip_prefix("reforco_csrf="))
        .unwrap()
        .to_string();
    Ok(Joined {
        cookies: pairs.join("; "),
        csrf,
        set_cookie,
        body,
    })
}

#[tokio::test(flavor = "multi_thread")]
async fn a_student_joins_with_a_code_and_the_cookie_session_needs_its_csrf_value() {
    let app = spawn(1, None).await;
    let ana = join(&app.url, "  Ana Souza ", "aberta").await.unwrap();
    assert_eq!(ana.body["student"]["display_name"], "Ana Souza", "{}", ana.body);
    assert_eq!(ana.body["class"]["code"], "ABERTA", "codes are compared in any case");
    let session = ana
        .set_cookie
        .iter()
        .find(|c| c.starts_with("reforco_session="))
        .unwrap();
    for attr in ["HttpOnly", "SameSite=Lax", "Path=/"] {
        assert!(session.contains(attr), "{session}");
    }
    assert!(!session.contains("Secure"), "no Secure over plain http: {session}");
    let csrf = ana.set_cookie.iter().find(|c| c.starts_with("reforco_csrf=")).unwrap();
    assert!(!csrf.contains("HttpOnly"), "the page must read the CSRF value: {csrf}");
    let code = ana.body["resume_code"].as_str().unwrap().to_string();
    assert_eq!(code.len(), 14, "{code}");

    // Reading needs only the cookie; changing state needs the CSRF value too.
    let me = client()
        .get(format!("{}/api/me", app.url))
        .header("cookie", &ana.cookies)
        .send()
        .await
        .unwrap();
    assert_eq!(me.status(), 200);
    let job = json!({"env": "CartPole-v1", "total_timesteps": 256, "hyperparameters": {"n_steps": 256}});
    let forged = client()
        .post(format!("{}/api/jobs", app.url))
        .header("cookie", &ana.cookies)
        .json(&job)
        .send()
        .await
        .unwrap();
    assert_eq!(forged.status(), 403, "a cross-site form cannot send the CSRF header");
    let e: Value = forged.json().await.unwrap();
    assert_eq!(e["error"]["code"], "csrf");
    let wrong = client()
        .post(format!("{}/api/jobs", app.url))
        .header("cookie", &ana.cookies)
        .header("x-csrf-token", "0".repeat(32))
        .json(&job)
        .send()
        .await
        .unwrap();
    assert_eq!(wrong.status(), 403);
    let ok = client()
        .post(format!("{}/api/jobs", app.url))
        .header("cookie", &ana.cookies)
        .header("x-csrf-token", &ana.csrf)
        .json(&job)
        .send()
        .await
        .unwrap();
    assert_eq!(ok.status(), 201);
    let job: Value = ok.json().await.unwrap();
    assert_eq!(job["owner"], ana.body["student"]["id"].to_string());

    // Another device continues with the resume code, in any case and with spaces.
    let typed = code.to_lowercase().replace('-', " ");
    let r = client()
        .post(format!("{}/api/students/resume", app.url))
        .json(&json!({"resume_code": typed}))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
    let cookie = r.headers()["set-cookie"]
        .to_str()
        .unwrap()
        .split(';')
        .next()
        .unwrap()
        .to_string();
    let me: Value = client()
        .get(format!("{}/api/me", app.url))
        .header("cookie", cookie)
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(me["student"]["id"], ana.body["student"]["id"]);
    let r = client()
        .post(format!("{}/api/students/resume", app.url))
        .json(&json!({"resume_code": "AAAA-BBBB-CCCC"}))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 404);

    // Nothing secret is stored in the clear.
    let db = rusqlite::Connection::open(app.dir.path().join("reforco.sqlite3")).unwrap();
    let dump: String = db
        .query_row(
            "SELECT group_concat(coalesce(resume_hash, ''), ' ') FROM students",
            [],
            |r| r.get(0),
        )
        .unwrap();
    assert!(
        !dump.contains(&code) && !dump.contains(&code.replace('-', "")),
        "{dump}"
    );
    let sessions: String = db
        .query_row("SELECT group_concat(token_hash, ' ') FROM auth_sessions", [], |r| {
            r.get(0)
        })
        .unwrap();
    let token = ana
        .cookies
        .split("reforco_session=")
        .nth(1)
        .unwrap()
        .split(';')
        .next()
        .unwrap();
    assert!(!sessions.contains(token), "the session token is kept as a hash only");
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn api_tokens_act_as_the_student_until_revoked() {
    let app = spawn(1, None).await;
    let ana = join(&app.url, "Ana", "ABERTA").await.unwrap();
    let r = client()
        .post(format!("{}/api/me/tokens", app.url))
        .header("cookie", &ana.cookies)
        .header("x-csrf-token", &ana.csrf)
        .json(&json!({"label": "notebook"}))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 201);
    let created: Value = r.json().await.unwrap();
    let token = created["token"].as_str().unwrap().to_string();
    assert!(token.starts_with("rf_"), "{created}");
    let me = |t: String| {
        let url = app.url.clone();
        async move {
            client()
                .get(format!("{url}/api/me"))
                .bearer_auth(t)
                .send()
                .await
                .unwrap()
        }
    };
    let r = me(token.clone()).await;
    assert_eq!(r.status(), 200);
    let body: Value = r.json().await.unwrap();
    assert_eq!(body["student"]["display_name"], "Ana");
    // A bearer request needs no CSRF value.
    let r = client()
        .post(format!("{}/api/jobs", app.url))
        .bearer_auth(&token)
        .json(&common::small(256))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 201);
    let list: Value = client()
        .get(format!("{}/api/me/tokens", app.url))
        .bearer_auth(&token)
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(list["tokens"][0]["label"], "notebook");
    assert!(!list.to_string().contains(&token), "the list never shows a token");
    let id = created["id"].as_i64().unwrap();
    let r = client()
        .delete(format!("{}/api/me/tokens/{id}", app.url))
        .bearer_auth(&token)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 204);
    let r = me(token.clone()).await;
    assert_eq!(r.status(), 401);
    let e: Value = r.json().await.unwrap();
    assert_eq!(e["error"]["code"], "invalid_token");
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn classes_take_students_by_their_current_code_while_open() {
    let app = spawn(1, None).await;
    let (s, class) = app
        .instructor(
            reqwest::Method::POST,
            "/api/instructor/classes",
            Some(json!({"name": "Turma A"})),
        )
        .await;
    assert_eq!(s, 201, "{class}");
    let class: Value = serde_json::from_str(&class).unwrap();
    let (id, code) = (
        class["id"].as_i64().unwrap(),
        class["code"].as_str().unwrap().to_string(),
    );
    let bia = join(&app.url, "Bia", &code).await.unwrap();
    assert_eq!(bia.body["class"]["name"], "Turma A");

    let (_, rotated) = app
        .instructor(
            reqwest::Method::POST,
            &format!("/api/instructor/classes/{id}/rotate"),
            None,
        )
        .await;
    let new_code = serde_json::from_str::<Value>(&rotated).unwrap()["code"]
        .as_str()
        .unwrap()
        .to_string();
    assert_ne!(new_code, code);
    let (s, e) = join(&app.url, "Caio", &code).await.err().unwrap();
    assert_eq!((s, e["error"]["code"].as_str()), (404, Some("class_not_found")), "{e}");
    join(&app.url, "Caio", &new_code).await.unwrap();

    app.instructor(
        reqwest::Method::POST,
        &format!("/api/instructor/classes/{id}/close"),
        None,
    )
    .await;
    let (s, e) = join(&app.url, "Duda", &new_code).await.err().unwrap();
    assert_eq!((s, e["error"]["code"].as_str()), (403, Some("class_closed")), "{e}");
    let me = client()
        .get(format!("{}/api/me", app.url))
        .header("cookie", &bia.cookies)
        .send()
        .await
        .unwrap();
    assert_eq!(me.status(), 200, "students already in a closed class keep working");

    let (s, e) = join(&app.url, "", "ABERTA").await.err().unwrap();
    assert_eq!((s, e["error"]["field"].as_str()), (422, Some("display_name")));
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn the_old_header_is_ignored_unless_the_development_flag_is_on() {
    let app = spawn(1, None).await;
    let r = client()
        .post(format!("{}/api/jobs", app.url))
        .header("x-reforco-user", "ana")
        .json(&common::small(256))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 401);
    let e: Value = r.json().await.unwrap();
    assert_eq!(e["error"]["code"], "sign_in_required");
    assert!(e["error"]["message"].as_str().unwrap().contains("/entrar"), "{e}");
    app.shutdown().await;

    let dir = tempfile::tempdir().unwrap();
    let settings = Settings {
        addr: "127.0.0.1:0".parse().unwrap(),
        data_dir: dir.path().to_path_buf(),
        workers: 1,
        dev_user_header: true,
        public_url: Some("https://rl.escola.example".into()),
        instructor_token: Some(INSTRUCTOR_TOKEN.into()),
        sandbox_program: Some(common::reforco_bin()),
        ..Default::default()
    };
    let server = Application::build(settings).await.unwrap();
    let url = server.url();
    let handle = tokio::spawn(server.run_until_stopped(std::future::pending()));
    let r = client()
        .post(format!("{url}/api/jobs"))
        .header("x-reforco-user", "Jo%C3%A3o")
        .json(&common::small(256))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 201, "with --dev-user-header the header names a student");
    let me: Value = client()
        .get(format!("{url}/api/me"))
        .header("x-reforco-user", "Jo%C3%A3o")
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(me["student"]["display_name"], "João");
    let joined = join(&url, "Ana", "ABERTA").await.unwrap();
    let session = joined
        .set_cookie
        .iter()
        .find(|c| c.starts_with("reforco_session="))
        .unwrap();
    assert!(
        session.contains("; Secure"),
        "an https --public-url makes cookies Secure: {session}"
    );
    handle.abort();
}
