//! The course as a class runs it, in headless Chromium: a student joins the open class, answers the
//! concepts quiz, trains CartPole from lesson 2 and sees those items turn green on their progress
//! page; the instructor signs in, sees it on the dashboard and grades the student's mini-project
//! report there. Screenshots (in `target/browser-artifacts/`) of the join page, the progress page,
//! the dashboard and a certificate (of a student whose items the instructor marked done: the
//! fixture of a finished course).

use crate::common;

use std::time::Duration;

use common::browser::Browser;
use reforco::course::Course;
use serde_json::{json, Value};

const NAME: &str = "Ana Lima";

/// `{question id: the right option's text as the page shows it}` of quiz `id`.
fn right_answers(id: &str) -> Value {
    let course = Course::load().unwrap();
    let quiz = course.quiz(id).unwrap();
    let plain = |t: &str| t.replace(['`', '*'], "");
    quiz.questions
        .iter()
        .map(|q| {
            (
                q.id.clone(),
                json!(plain(&q.options.iter().find(|o| o.correct).unwrap().text)),
            )
        })
        .collect::<serde_json::Map<_, _>>()
        .into()
}

/// Issues the certificate as the student the browser signed in (`me`: their cookies and CSRF value).
async fn b_issue(app: &common::App, me: &Value) -> Value {
    let r = reqwest::Client::new()
        .post(format!("{}/api/certificate", app.url))
        .header("cookie", me["cookie"].as_str().unwrap())
        .header("x-csrf-token", me["csrf"].as_str().unwrap())
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 201);
    r.json().await.unwrap()
}

async fn item_status(b: &Browser, item: &str) -> Value {
    b.eval(&format!(
        "document.querySelector('[data-item=\"{item}\"]')?.dataset.status ?? null"
    ))
    .await
}

#[tokio::test(flavor = "multi_thread")]
async fn a_student_joins_answers_trains_and_the_instructor_grades_it() {
    let Some(b) = Browser::start(1280, 900).await else {
        return;
    };
    let app = common::spawn(2, None).await;

    // Join the open class: its code is already in the form.
    b.client.goto(&format!("{}/entrar", app.url)).await.unwrap();
    b.wait_for("!!document.querySelector('#join-name')", "the join form")
        .await;
    b.eval(&format!(
        "(() => {{ const n = document.querySelector('#join-name'); n.value = '{NAME}'; \
         n.dispatchEvent(new Event('input')); return document.querySelector('#join-code').value; }})()"
    ))
    .await;
    b.click(".join-form button[type=submit]").await;
    b.wait_for(
        "!!document.querySelector('#resume-code-title')",
        "the resume code, shown once",
    )
    .await;
    b.screenshot("grading-joined").await;
    let me = b.eval("fetch('/api/me').then((r) => r.json())").await;
    assert_eq!(me["student"]["display_name"], NAME, "{me}");
    assert_eq!(me["class"]["code"], "ABERTA");

    // The concepts quiz of lesson 1, answered right on the page.
    b.client
        .goto(&format!("{}/lessons/01-o-que-e-aprendizado-por-reforco", app.url))
        .await
        .unwrap();
    b.wait_for(
        "document.querySelector('.quiz')?.dataset.mounted === 'true'",
        "the quiz",
    )
    .await;
    b.click(".quiz button.primary").await;
    b.wait_for(
        "!!document.querySelector('.quiz fieldset.quiz-question')",
        "the drawn questions",
    )
    .await;
    let answered = b
        .eval(&format!(
            "(() => {{ const right = {}; let n = 0; \
             for (const f of document.querySelectorAll('.quiz fieldset.quiz-question')) {{ \
               for (const l of f.querySelectorAll('label.quiz-option')) {{ \
                 if (l.querySelector('.quiz-option-text').textContent.trim() === right[f.dataset.question]) {{ \
                   l.querySelector('input').click(); n++; }} }} }} return n; }})()",
            right_answers("conceitos")
        ))
        .await;
    assert_eq!(answered, 6, "every drawn question found its right option");
    b.click(".quiz form.quiz-form button[type=submit]").await;
    b.wait_for(
        "!!document.querySelector('.quiz .quiz-result.passed')",
        "the quiz passed",
    )
    .await;

    // Train CartPole with the tuned preset from lesson 2's second playground.
    b.client
        .goto(&format!("{}/lessons/02-instalacao-e-primeiro-codigo", app.url))
        .await
        .unwrap();
    let widget = "[data-widget-id='02-instalacao-e-primeiro-codigo/ajustado']";
    b.wait_for(
        &format!("!!document.querySelector(\"{widget} .pg-train\")"),
        "the playground",
    )
    .await;
    b.click(&format!("{widget} .pg-train")).await;
    let student = me["student"]["id"].as_i64().unwrap();
    let job = {
        let start = std::time::Instant::now();
        loop {
            let (_, page) = app.get(&format!("/api/jobs?student={student}")).await;
            if let Some(id) = page["jobs"][0]["id"].as_i64() {
                break id;
            }
            assert!(
                start.elapsed() < Duration::from_secs(20),
                "no job started from the page"
            );
            tokio::time::sleep(Duration::from_millis(100)).await;
        }
    };
    app.wait_status(job, &["finished"]).await;

    // The progress page: the quiz and CartPole are green, the server having evaluated the model.
    b.client.goto(&format!("{}/progresso", app.url)).await.unwrap();
    b.wait_for("!!document.querySelector('[data-item=\"conceitos\"]')", "the checklist")
        .await;
    assert_eq!(item_status(&b, "conceitos").await, "concluido");
    let mut green = false;
    for _ in 0..60 {
        b.client.refresh().await.unwrap();
        b.wait_for(
            "!!document.querySelector('[data-item=\"treinar-cartpole\"]')",
            "the checklist",
        )
        .await;
        if item_status(&b, "treinar-cartpole").await == "concluido" {
            green = true;
            break;
        }
        tokio::time::sleep(Duration::from_millis(500)).await;
    }
    assert!(green, "CartPole turned green once the server evaluated the job");
    b.screenshot("grading-progress").await;

    // The mini-project's report, from lesson 7's widget.
    b.client
        .goto(&format!("{}/lessons/07-mini-projeto-desvio-de-obstaculos", app.url))
        .await
        .unwrap();
    b.wait_for(
        "document.querySelector('.report')?.dataset.mounted === 'true'",
        "the report widget",
    )
    .await;
    let text =
        "Treinei o ObstacleAvoid-v0 com o preset ajustado por 200 mil passos e comparei com o reativo. ".repeat(4);
    b.eval(&format!(
        "(() => {{ const t = document.querySelector('.report textarea'); t.value = {}; \
         t.dispatchEvent(new Event('input')); return true; }})()",
        json!(text)
    ))
    .await;
    b.click(".report form button[type=submit]").await;
    b.wait_for(
        "!!document.querySelector('.report .report-entry, .report li')",
        "the report sent",
    )
    .await;
    let errors = b.script_errors().await;
    assert!(errors.is_empty(), "student pages' script errors: {errors:?}");
    let csrf = b
        .eval("document.cookie.split('; ').find((c) => c.startsWith('reforco_csrf=')).split('=')[1]")
        .await;
    let cookies = b.client.get_all_cookies().await.unwrap();
    let cookie_header: Vec<String> = cookies.iter().map(|c| format!("{}={}", c.name(), c.value())).collect();
    let me = json!({"cookie": cookie_header.join("; "), "csrf": csrf});
    b.close().await;

    // The instructor, in another browser: signs in, sees Ana's green cells, grades her report.
    let Some(t) = Browser::start(1400, 900).await else {
        return;
    };
    t.sign_in_instructor(&app.url).await;
    let row = format!("tr[data-student='{student}']");
    t.wait_for(
        &format!("!!document.querySelector(\"{row}\")"),
        "Ana's row in the grades",
    )
    .await;
    let cell = |item: &str| format!("document.querySelector(\"{row} td[data-item='{item}']\").dataset.status");
    assert_eq!(t.eval(&cell("treinar-cartpole")).await, "concluido");
    assert_eq!(t.eval(&cell("conceitos")).await, "concluido");
    assert_eq!(
        t.eval(&cell("mini-projeto")).await,
        "em_andamento",
        "the report waits for a grade"
    );
    t.click(&format!("{row} th button")).await;
    t.wait_for("!!document.querySelector('form.grade-form')", "the report's grade form")
        .await;
    t.eval(
        "(() => { const f = document.querySelector('form.grade-form'); \
         f.querySelector('input[value=\"revisar\"]').click(); \
         f.querySelector('textarea').value = 'Faltam as trajetórias de um sucesso e de uma colisão.'; return true; })()",
    )
    .await;
    t.click("form.grade-form button[type=submit]").await;
    t.wait_within(
        &format!("document.querySelector(\"{row} td[data-item='mini-projeto']\")?.dataset.status === 'revisar'"),
        "the graded report in the grades",
        20,
    )
    .await;
    let (_, audit) = app
        .instructor(reqwest::Method::GET, "/api/instructor/audit", None)
        .await;
    assert!(
        audit.contains("Faltam as trajetórias"),
        "the grade is in the audit log: {audit}"
    );
    t.screenshot("grading-dashboard").await;

    // A finished course: every item marked done by the instructor, the certificate issued.
    for item in reforco::course::checklist::ITEMS {
        let (s, _) = app
            .instructor(
                reqwest::Method::POST,
                &format!("/api/instructor/students/{student}/overrides"),
                Some(json!({"item": item.id, "status": "concluido", "comment": "concluído em aula"})),
            )
            .await;
        assert_eq!(s, 200);
    }
    let cert = b_issue(&app, &me).await;
    t.client
        .goto(&format!("{}/certificados/{}", app.url, cert["id"].as_str().unwrap()))
        .await
        .unwrap();
    t.wait_for("!!document.querySelector('.certificate-name')", "the certificate")
        .await;
    assert_eq!(
        t.eval("document.querySelector('.certificate-name').textContent.trim()")
            .await,
        NAME
    );
    t.screenshot("grading-certificate").await;
    let errors = t.script_errors().await;
    assert!(errors.is_empty(), "instructor pages' script errors: {errors:?}");
    t.close().await;
    app.shutdown().await;
}
