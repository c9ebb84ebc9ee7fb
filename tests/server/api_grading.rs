//! The checklist's rules against the real server, each on real evidence (jobs that really trained,
//! quizzes really answered, evaluations the server ran), without it, and against forged requests:
//! a score posted by the client, another student's job or evaluation, an evaluation on seeds the
//! client chose. Models are graded on held-out seeds only the server knows.

use crate::common;

use std::time::{Duration, Instant};

use common::{spawn, App};
use reforco::course::Course;
use serde_json::{json, Value};

/// The checklist item `item` of `user`.
async fn item(app: &App, user: &str, item: &str) -> Value {
    let (s, c) = app.get_as("/api/checklist", user).await;
    assert_eq!(s, 200, "{c}");
    c["items"]
        .as_array()
        .unwrap()
        .iter()
        .find(|i| i["item"] == item)
        .unwrap_or_else(|| panic!("no item {item} in {c}"))
        .clone()
}

/// Polls `user`'s item until its status is `want` (three minutes at most: models train first).
async fn wait_item(app: &App, user: &str, name: &str, want: &str) -> Value {
    let start = Instant::now();
    loop {
        let i = item(app, user, name).await;
        if i["status"] == want {
            return i;
        }
        assert!(
            start.elapsed() < Duration::from_secs(180),
            "{name} of {user} stuck: {i}"
        );
        tokio::time::sleep(Duration::from_millis(200)).await;
    }
}

fn tuned(env: &str, total: u64, seed: u64) -> Value {
    json!({"env": env, "preset": "tuned", "total_timesteps": total, "seed": seed})
}

/// Answers `attempt` of `quiz` right (or, with `right` false, every question wrong), as the page
/// would: by the option texts it was shown.
async fn answer(app: &App, user: &str, quiz: &str, right: bool) -> Value {
    let course = Course::load().unwrap();
    let q = course.quiz(quiz).unwrap();
    let (s, attempt) = app
        .post(&format!("/api/quizzes/{quiz}/attempts"), json!({}), user)
        .await;
    assert_eq!(s, 201, "{attempt}");
    let text = attempt.to_string();
    assert!(
        !text.contains("\"correct\"") && !text.contains("\"why\""),
        "no answer reaches the browser before submitting: {text}"
    );
    let mut answers = serde_json::Map::new();
    for shown in attempt["questions"].as_array().unwrap() {
        let question = q.questions.iter().find(|x| x.id == shown["id"]).unwrap();
        let right_text = &question.options.iter().find(|o| o.correct).unwrap().text;
        let options = shown["options"].as_array().unwrap();
        let index = options
            .iter()
            .position(|o| (o == right_text.as_str()) == right)
            .unwrap();
        answers.insert(shown["id"].as_str().unwrap().into(), json!(index));
    }
    let id = attempt["attempt_id"].as_i64().unwrap();
    let (s, graded) = app
        .post(
            &format!("/api/quiz-attempts/{id}/answers"),
            json!({"answers": answers}),
            user,
        )
        .await;
    assert_eq!(s, 200, "{graded}");
    graded
}

#[tokio::test(flavor = "multi_thread")]
async fn quizzes_are_graded_on_the_server_and_show_why_only_after_answering() {
    let app = spawn(1, None).await;
    for (quiz, item_id) in [
        ("conceitos", "conceitos"),
        ("curvas", "curvas-de-aprendizado"),
        ("ros2", "ros2-conceitual"),
    ] {
        assert_eq!(item(&app, "ana", item_id).await["status"], "nao_iniciado");
        let wrong = answer(&app, "ana", quiz, false).await;
        assert_eq!(
            (wrong["passed"].as_bool(), wrong["correct"].as_u64()),
            (Some(false), Some(0))
        );
        assert!(wrong["questions"][0]["why"].as_str().unwrap().len() > 20, "{wrong}");
        // The sheet says which answers were wrong and why, never which option is right.
        for q in wrong["questions"].as_array().unwrap() {
            assert_eq!(q["right"], false, "{q}");
            assert!(q.get("answer").is_none(), "no key to the next attempt: {q}");
        }
        let i = item(&app, "ana", item_id).await;
        assert_eq!(i["status"], "em_andamento", "{i}");
        let right = answer(&app, "ana", quiz, true).await;
        assert_eq!(right["passed"], true, "{right}");
        let i = item(&app, "ana", item_id).await;
        assert_eq!(i["status"], "concluido", "{i}");
        assert_eq!(i["evidence"][0]["kind"], "quiz_attempt");
    }
    // An attempt is answered once, and a client cannot send its own verdict.
    let (_, attempt) = app.post("/api/quizzes/conceitos/attempts", json!({}), "bia").await;
    let id = attempt["attempt_id"].as_i64().unwrap();
    let (s, e) = app
        .post(
            &format!("/api/quiz-attempts/{id}/answers"),
            json!({"answers": {}, "passed": true}),
            "bia",
        )
        .await;
    assert_eq!((s, e["error"]["code"].as_str()), (400, Some("invalid_json")), "{e}");
    let (s, _) = app
        .post(
            &format!("/api/quiz-attempts/{id}/answers"),
            json!({"answers": {}}),
            "bia",
        )
        .await;
    assert_eq!(s, 200);
    let (s, e) = app
        .post(
            &format!("/api/quiz-attempts/{id}/answers"),
            json!({"answers": {}}),
            "bia",
        )
        .await;
    assert_eq!((s, e["error"]["code"].as_str()), (409, Some("attempt_answered")));
    assert_eq!(item(&app, "bia", "conceitos").await["status"], "em_andamento");
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn cartpole_evaluate_and_trajectories_rest_on_what_the_server_measured() {
    let app = spawn(2, None).await;
    // Ana trains a CartPole that solves it; Bia one that cannot (2,048 steps).
    let good = app.create(tuned("CartPole-v1", 50_000, 0), "ana").await;
    let poor = app.create(common::small(2048), "bia").await;
    let done = wait_item(&app, "ana", "treinar-cartpole", "concluido").await;
    assert_eq!(done["evidence"][0]["kind"], "heldout", "{done}");
    assert!(
        done["scores"]["heldout_mean_reward"].as_f64().unwrap() >= 475.0,
        "{done}"
    );
    assert!(
        !done.to_string().contains("seed"),
        "held-out seeds never reach the browser: {done}"
    );
    app.wait_status(poor, &["finished"]).await;
    let bia = {
        let start = Instant::now();
        loop {
            let i = item(&app, "bia", "treinar-cartpole").await;
            if i["scores"]["heldout_mean_reward"].is_number() {
                break i;
            }
            assert!(
                start.elapsed() < Duration::from_secs(60),
                "bia's job never evaluated: {i}"
            );
            tokio::time::sleep(Duration::from_millis(200)).await;
        }
    };
    assert_eq!(bia["status"], "em_andamento", "{bia}");
    assert!(bia["missing"].as_str().unwrap().contains("475"), "{bia}");

    // Forged: a score in the request is refused, and another student's job is not Bia's evidence.
    let (s, e) = app
        .post(
            &format!("/api/jobs/{poor}/evaluate"),
            json!({"n_eval_episodes": 20, "mean_reward": 500}),
            "bia",
        )
        .await;
    assert_eq!((s, e["error"]["code"].as_str()), (400, Some("invalid_json")));
    let (s, _) = app
        .post(
            &format!("/api/jobs/{good}/evaluate"),
            json!({"n_eval_episodes": 20}),
            "bia",
        )
        .await;
    assert_eq!(s, 404);
    // An evaluation on seeds Bia chose measures her own model: it does not grade CartPole.
    let (s, _) = app
        .post(
            &format!("/api/jobs/{poor}/evaluate"),
            json!({"n_eval_episodes": 5, "seed": 42, "n_trajectories": 2}),
            "bia",
        )
        .await;
    assert_eq!(s, 201);
    assert_eq!(item(&app, "bia", "treinar-cartpole").await["status"], "em_andamento");
    let few = item(&app, "bia", "avaliar-evaluate-policy").await;
    assert_eq!(few["status"], "em_andamento", "5 episodes are too few: {few}");

    // Evaluating with 10 episodes beside the random policy is the evaluate item.
    let (s, ev) = app
        .post(
            &format!("/api/jobs/{poor}/evaluate"),
            json!({"n_eval_episodes": 10, "n_trajectories": 5}),
            "bia",
        )
        .await;
    assert_eq!(s, 201, "{ev}");
    assert_eq!(
        item(&app, "bia", "avaliar-evaluate-policy").await["status"],
        "concluido"
    );

    // Trajectories: opening an evaluation's 5 recorded episodes on the page.
    assert_eq!(
        item(&app, "bia", "visualizar-trajetorias").await["status"],
        "nao_iniciado"
    );
    let (_, evals) = app.get_as(&format!("/api/jobs/{poor}/evaluations"), "bia").await;
    let small = evals["evaluations"]
        .as_array()
        .unwrap()
        .iter()
        .find(|e| e["n_eval_episodes"] == 5)
        .unwrap()["id"]
        .as_i64()
        .unwrap();
    let (s, v) = app
        .post(
            &format!("/api/evaluations/{small}/trajectories-viewed"),
            json!({}),
            "bia",
        )
        .await;
    assert_eq!(
        (s, v["trajectories"].as_u64()),
        (200, Some(2)),
        "the server counts them: {v}"
    );
    assert_eq!(
        item(&app, "bia", "visualizar-trajetorias").await["status"],
        "em_andamento"
    );
    let id = ev["id"].as_i64().unwrap();
    let (s, _) = app
        .post(&format!("/api/evaluations/{id}/trajectories-viewed"), json!({}), "ana")
        .await;
    assert_eq!(s, 404, "ana cannot view bia's evaluation");
    let (s, v) = app
        .post(&format!("/api/evaluations/{id}/trajectories-viewed"), json!({}), "bia")
        .await;
    assert_eq!((s, v["trajectories"].as_u64()), (200, Some(5)));
    assert_eq!(item(&app, "bia", "visualizar-trajetorias").await["status"], "concluido");
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn reach_goal_needs_a_v1_that_reaches_the_goal_and_a_v0_seen_to_fail() {
    let app = spawn(2, None).await;
    let v1 = app.create(tuned("ReachGoal-v1", 50_000, 1), "ana").await;
    app.wait_status(v1, &["finished"]).await;
    let i = {
        let start = Instant::now();
        loop {
            let i = item(&app, "ana", "robo-alcanca-objetivo").await;
            if i["scores"]["heldout_success_rate"].is_number() {
                break i;
            }
            assert!(start.elapsed() < Duration::from_secs(60), "never evaluated: {i}");
            tokio::time::sleep(Duration::from_millis(200)).await;
        }
    };
    assert!(i["scores"]["heldout_success_rate"].as_f64().unwrap() >= 0.9, "{i}");
    assert_eq!(i["status"], "em_andamento", "without a v0 run: {i}");
    assert!(i["missing"].as_str().unwrap().contains("ReachGoal-v0"), "{i}");
    let v0 = app
        .create(
            json!({"env": "ReachGoal-v0", "total_timesteps": 2048, "hyperparameters": {"n_steps": 512}}),
            "ana",
        )
        .await;
    app.wait_status(v0, &["finished"]).await;
    let done = wait_item(&app, "ana", "robo-alcanca-objetivo", "concluido").await;
    let kinds: Vec<&str> = done["evidence"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["kind"].as_str().unwrap())
        .collect();
    assert_eq!(kinds, ["job", "heldout"], "{done}");
    app.shutdown().await;
}

/// The CSV's rows as Python's `csv` module reads them.
pub(crate) fn python_csv(bytes: &[u8]) -> Vec<Vec<String>> {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("notas.csv");
    std::fs::write(&path, bytes).unwrap();
    let out = std::process::Command::new("python3")
        .args([
            "-c",
            "import csv, json, sys; print(json.dumps(list(csv.reader(open(sys.argv[1], encoding='utf-8-sig', newline=''), delimiter=';'))))",
        ])
        .arg(&path)
        .output()
        .expect("python3 runs");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).unwrap()
}

#[tokio::test(flavor = "multi_thread")]
async fn the_instructor_grades_overrides_with_an_audit_trail_and_the_certificate_verifies() {
    let app = spawn(1, None).await;
    let ana = app.student_id("ana").await;
    app.student_id("bia").await;
    use reqwest::Method;

    // The report: submitted by the student, graded by the instructor.
    let (s, e) = app.post("/api/reports", json!({"body": "curto"}), "ana").await;
    assert_eq!((s, e["error"]["code"].as_str()), (422, Some("invalid_report")));
    let body = "Treinei o ObstacleAvoid-v0 com o preset ajustado por 200 mil passos. ".repeat(5);
    let (s, report) = app.post("/api/reports", json!({"body": body}), "ana").await;
    assert_eq!(s, 201, "{report}");
    let rid = report["id"].as_i64().unwrap();
    let (s, _) = app
        .instructor(
            Method::POST,
            &format!("/api/instructor/reports/{rid}/grade"),
            Some(json!({"verdict": "revisar", "comment": "faltam as trajetórias"})),
        )
        .await;
    assert_eq!(s, 200);
    let mini = item(&app, "ana", "mini-projeto").await;
    assert_eq!(mini["status"], "revisar", "{mini}");

    // Overrides: every item, so the certificate can be issued (the fixture of a finished course).
    let (_, c) = app.get_as("/api/checklist", "ana").await;
    let (s, e) = app.post("/api/certificate", json!({}), "ana").await;
    assert_eq!(
        (s, e["error"]["code"].as_str()),
        (409, Some("checklist_incomplete")),
        "{e}"
    );
    for i in c["items"].as_array().unwrap() {
        let (s, g) = app
            .instructor(
                Method::POST,
                &format!("/api/instructor/students/{ana}/overrides"),
                Some(json!({"item": i["item"], "status": "concluido", "comment": "visto em aula"})),
            )
            .await;
        assert_eq!(s, 200, "{g}");
    }
    let (s, e) = app
        .instructor(
            Method::POST,
            &format!("/api/instructor/students/{ana}/overrides"),
            Some(json!({"item": "nada", "status": "concluido", "comment": "x"})),
        )
        .await;
    assert_eq!(s, 404, "{e}");
    let (_, audit) = app.instructor(Method::GET, "/api/instructor/audit", None).await;
    let audit: Value = serde_json::from_str(&audit).unwrap();
    let entries = audit["entries"].as_array().unwrap();
    assert_eq!(entries.len(), 12, "a report grade and 11 overrides: {audit}");
    let mini_entry = entries.iter().find(|e| e["item"] == "mini-projeto").unwrap();
    assert_eq!(
        (
            mini_entry["old_value"].as_str(),
            mini_entry["new_value"].as_str(),
            mini_entry["actor"].as_str()
        ),
        (Some("revisar"), Some("concluido"), Some("instrutor"))
    );
    assert_eq!(mini_entry["comment"], "visto em aula");

    // The grades, as JSON and as a CSV that Python's csv module reads.
    let (_, grades) = app.instructor(Method::GET, "/api/instructor/grades", None).await;
    let grades: Value = serde_json::from_str(&grades).unwrap();
    let row = grades["students"]
        .as_array()
        .unwrap()
        .iter()
        .find(|s| s["student"]["id"] == ana)
        .unwrap();
    assert_eq!(row["done"], 11);
    let csv = app
        .client
        .get(format!("{}/api/instructor/grades.csv", app.url))
        .send()
        .await
        .unwrap();
    assert!(csv.headers()["content-type"].to_str().unwrap().starts_with("text/csv"));
    let rows = python_csv(&csv.bytes().await.unwrap());
    assert_eq!(rows[0][..3], ["aluno_id", "nome", "turma"]);
    assert_eq!(rows[0].len(), 5 + 11, "{:?}", rows[0]);
    assert!(
        rows[0].contains(&"Treinar “Robô Alcança Objetivo”".to_string()),
        "UTF-8 survives: {:?}",
        rows[0]
    );
    assert_eq!(rows.len(), 1 + 2, "a header and one row per student");
    let ana_row = rows.iter().find(|r| r[1] == "ana").unwrap();
    assert_eq!(ana_row[3], "11 de 11");
    assert!(ana_row[5..].iter().all(|s| s == "concluído"), "{ana_row:?}");
    let audit_csv = app
        .client
        .get(format!("{}/api/instructor/audit.csv", app.url))
        .send()
        .await
        .unwrap();
    assert_eq!(python_csv(&audit_csv.bytes().await.unwrap()).len(), 1 + 12);

    // The certificate: issued once, public, an Open Badges 2.0 assertion, revocable.
    let (s, cert) = app.post("/api/certificate", json!({}), "ana").await;
    assert_eq!(s, 201, "{cert}");
    let (s, again) = app.post("/api/certificate", json!({}), "ana").await;
    assert_eq!((s, &again["id"]), (200, &cert["id"]));
    let id = cert["id"].as_str().unwrap();
    let page = reqwest::get(format!("{}/certificados/{id}", app.url)).await.unwrap();
    assert_eq!(page.status(), 200);
    let html = page.text().await.unwrap();
    assert!(
        html.contains("ana") && html.contains("Turma aberta") && html.contains(id),
        "{html}"
    );
    let assertion: Value = reqwest::get(format!("{}/api/badges/assertions/{id}", app.url))
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    check_open_badge(&app, &assertion).await;
    let (s, _) = app
        .instructor(
            Method::POST,
            &format!("/api/instructor/certificates/{id}/revoke"),
            Some(json!({"reason": "emitido por engano"})),
        )
        .await;
    assert_eq!(s, 200);
    let revoked: Value = reqwest::get(format!("{}/api/badges/assertions/{id}", app.url))
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(
        (revoked["revoked"].as_bool(), revoked["revocationReason"].as_str()),
        (Some(true), Some("emitido por engano"))
    );
    let html = reqwest::get(format!("{}/certificados/{id}", app.url))
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
    assert!(html.contains("revogado"), "{html}");
    app.shutdown().await;
}

/// The Open Badges 2.0 required fields of a hosted assertion, its BadgeClass and its issuer, each
/// fetched from the `id` URL the previous one names (hosted verification).
async fn check_open_badge(app: &App, assertion: &Value) {
    let context = "https://w3id.org/openbadges/v2";
    assert_eq!(assertion["@context"], context);
    assert_eq!(assertion["type"], "Assertion");
    for field in ["id", "recipient", "badge", "verification", "issuedOn"] {
        assert!(!assertion[field].is_null(), "assertion.{field}: {assertion}");
    }
    assert_eq!(assertion["verification"]["type"], "hosted");
    assert!(assertion["recipient"]["type"].is_string() && assertion["recipient"]["identity"].is_string());
    assert!(assertion["recipient"]["hashed"].is_boolean());
    let issued = assertion["issuedOn"].as_str().unwrap();
    assert!(
        issued.len() == 20 && issued.ends_with('Z') && issued.as_bytes()[10] == b'T',
        "ISO 8601: {issued}"
    );
    let fetch = |url: &str| {
        let url = url.to_string();
        async move {
            assert!(url.starts_with(&app.url), "{url} is on this server");
            let r = reqwest::get(&url).await.unwrap();
            assert_eq!(r.status(), 200, "{url}");
            r.json::<Value>().await.unwrap()
        }
    };
    let hosted = fetch(assertion["id"].as_str().unwrap()).await;
    assert_eq!(&hosted, assertion, "the id URL serves this very assertion");
    let badge = fetch(assertion["badge"].as_str().unwrap()).await;
    assert_eq!(
        (badge["@context"].as_str(), badge["type"].as_str()),
        (Some(context), Some("BadgeClass"))
    );
    for field in ["id", "name", "description", "image", "criteria", "issuer"] {
        assert!(!badge[field].is_null(), "badge.{field}: {badge}");
    }
    let image = reqwest::get(badge["image"].as_str().unwrap()).await.unwrap();
    assert_eq!(image.status(), 200, "the badge image exists");
    let issuer = fetch(badge["issuer"].as_str().unwrap()).await;
    assert_eq!(issuer["type"], "Issuer");
    for field in ["id", "name", "url"] {
        assert!(!issuer[field].is_null(), "issuer.{field}: {issuer}");
    }
}

#[tokio::test(flavor = "multi_thread")]
async fn the_mini_project_model_must_beat_reactive_on_the_same_held_out_episodes() {
    let app = spawn(2, None).await;
    let ana = app.student_id("ana").await;
    let trained = app.create(tuned("ObstacleAvoid-v0", 100_000, 0), "ana").await;
    let untrained = app
        .create(
            json!({"env": "ObstacleAvoid-v0", "total_timesteps": 1024, "hyperparameters": {"n_steps": 512}}),
            "bia",
        )
        .await;
    for job in [trained, untrained] {
        app.wait_status(job, &["finished"]).await;
    }
    let scored = |user: &'static str| {
        let app = &app;
        async move {
            let start = Instant::now();
            loop {
                let i = item(app, user, "mini-projeto").await;
                if i["scores"]["heldout_success_rate"].is_number() {
                    return i;
                }
                assert!(start.elapsed() < Duration::from_secs(120), "never evaluated: {i}");
                tokio::time::sleep(Duration::from_millis(200)).await;
            }
        }
    };
    let bia = scored("bia").await;
    assert_eq!(bia["status"], "em_andamento", "{bia}");
    assert!(bia["missing"].as_str().unwrap().contains("reativo"), "{bia}");
    let i = scored("ana").await;
    let s = &i["scores"];
    let (ok, rs, col, rcol) = (
        s["heldout_success_rate"].as_f64().unwrap(),
        s["reactive_success_rate"].as_f64().unwrap(),
        s["heldout_collision_rate"].as_f64().unwrap(),
        s["reactive_collision_rate"].as_f64().unwrap(),
    );
    assert!(
        ok > rs && (col < rcol || col == 0.0),
        "100k tuned steps beat reactive on the same episodes: {s}"
    );
    assert_eq!(i["status"], "em_andamento", "the report is still missing: {i}");
    assert!(i["missing"].as_str().unwrap().contains("relatório"), "{i}");
    let body = "Treinei o ObstacleAvoid-v0 com o preset ajustado e comparei com o reativo. ".repeat(4);
    let (_, report) = app.post("/api/reports", json!({"body": body}), "ana").await;
    assert_eq!(
        item(&app, "ana", "mini-projeto").await["status"],
        "em_andamento",
        "waiting for the instructor"
    );
    let (s, _) = app
        .instructor(
            reqwest::Method::POST,
            &format!("/api/instructor/reports/{}/grade", report["id"]),
            Some(json!({"verdict": "aprovado", "comment": "boa comparação"})),
        )
        .await;
    assert_eq!(s, 200);
    let done = item(&app, "ana", "mini-projeto").await;
    assert_eq!(done["status"], "concluido", "{done}");
    let (_, detail) = app
        .instructor(reqwest::Method::GET, &format!("/api/instructor/students/{ana}"), None)
        .await;
    let detail: Value = serde_json::from_str(&detail).unwrap();
    let heldout = &detail["heldout"][0];
    assert_eq!(heldout["job_id"], trained);
    assert_eq!(
        heldout["baseline"]["episode_rewards"].as_array().unwrap().len(),
        heldout["result"]["episode_rewards"].as_array().unwrap().len(),
        "reactive played the same held-out episodes"
    );
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn tuning_needs_an_experiment_whose_other_value_beats_the_presets_on_held_out_episodes() {
    let app = spawn(2, None).await;
    let ana = app.student_id("ana").await;
    assert_eq!(
        item(&app, "ana", "ajuste-de-hiperparametros").await["status"],
        "nao_iniciado"
    );
    let (s, x) = app
        .post(
            "/api/experiments",
            json!({"widget": "06-hiperparametros-e-troubleshooting/learning-rate"}),
            "ana",
        )
        .await;
    assert_eq!(s, 201, "{x}");
    // Wait for the three runs and their held-out evaluations.
    let start = Instant::now();
    let detail = loop {
        let (_, d) = app
            .instructor(reqwest::Method::GET, &format!("/api/instructor/students/{ana}"), None)
            .await;
        let d: Value = serde_json::from_str(&d).unwrap();
        if d["heldout"].as_array().unwrap().len() == 3 {
            break d;
        }
        assert!(start.elapsed() < Duration::from_secs(180), "the experiment's runs: {d}");
        tokio::time::sleep(Duration::from_millis(300)).await;
    };
    // The rule against the numbers the server measured: the preset's learning_rate (3e-4) against the others.
    let mean_of_lr = |lr: f64| {
        let job = detail["jobs"]
            .as_array()
            .unwrap()
            .iter()
            .find(|j| (j["hyperparameters"]["learning_rate"].as_f64().unwrap() - lr).abs() < 1e-12)
            .unwrap()["id"]
            .clone();
        detail["heldout"]
            .as_array()
            .unwrap()
            .iter()
            .find(|h| h["job_id"] == job)
            .unwrap()["result"]["mean_reward"]
            .as_f64()
            .unwrap()
    };
    let preset = mean_of_lr(3e-4);
    let (slow, fast) = (mean_of_lr(1e-5), mean_of_lr(1e-3));
    // At 50,000 steps the preset's 3e-4 already balances for 500 steps on every held-out episode, and so
    // does 1e-3: a tie on the ceiling, which the area under the training curve breaks (1e-3 learns sooner).
    assert!(slow < preset, "1e-5 learns too slowly: {slow} against {preset}");
    let i = wait_item(&app, "ana", "ajuste-de-hiperparametros", "concluido").await;
    let s = &i["scores"];
    assert_eq!(s["preset_heldout_mean_reward"].as_f64(), Some(preset), "{i}");
    assert_eq!(s["best_value"].as_f64(), Some(1e-3), "{i}");
    assert_eq!(s["best_heldout_mean_reward"].as_f64(), Some(fast), "{i}");
    assert!(
        fast > preset || s["best_curve_mean"].as_f64() > s["preset_curve_mean"].as_f64(),
        "the winner is better on held-out episodes, or as good and sooner: {i}"
    );
    app.shutdown().await;
}
