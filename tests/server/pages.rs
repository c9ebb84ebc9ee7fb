//! The HTML pages and the static files against the real server: the course index, a lesson with
//! its widget placeholders, the jobs and job pages, the embedded static files with their types and
//! caching, and the friendly 404 page in Portuguese.

use crate::common;

use std::collections::BTreeSet;

struct Page {
    status: u16,
    content_type: String,
    body: String,
}

async fn get(app: &common::App, path: &str) -> Page {
    let r = app.client.get(format!("{}{path}", app.url)).send().await.unwrap();
    Page {
        status: r.status().as_u16(),
        content_type: r
            .headers()
            .get("content-type")
            .map(|v| v.to_str().unwrap().to_string())
            .unwrap_or_default(),
        body: r.text().await.unwrap(),
    }
}

/// A page of the site: HTML, in Portuguese, with the shared layout.
async fn html(app: &common::App, path: &str, status: u16) -> String {
    let page = get(app, path).await;
    assert_eq!(page.status, status, "{path}: {}", page.body);
    assert!(
        page.content_type.starts_with("text/html"),
        "{path}: {}",
        page.content_type
    );
    for part in [
        r#"<html lang="pt-BR">"#,
        r#"<meta name="viewport" content="width=device-width, initial-scale=1">"#,
        r##"<a class="skip-link" href="#conteudo">"##,
        r#"<main id="conteudo""#,
        r#"href="/static/app.css""#,
    ] {
        assert!(page.body.contains(part), "{path} lacks {part}:\n{}", page.body);
    }
    page.body
}

#[tokio::test(flavor = "multi_thread")]
async fn the_pages_render() {
    let app = common::spawn(1, None).await;

    let index = html(&app, "/", 200).await;
    assert!(
        index.contains(r#"<a href="/" aria-current="page">Curso</a>"#),
        "{index}"
    );
    assert!(index.contains(r#"href="/lessons/00-playground""#), "{index}");
    assert!(index.contains("Playground: treine um agente"), "{index}");

    let lesson = html(&app, "/lessons/00-playground", 200).await;
    for part in [
        "<h1>Playground: treine um agente</h1>",
        r#"<h2 id="como-ler-a-curva-de-recompensa">"#,
        r#"<code class="language-python">"#,
        r#"data-widget="playground" data-widget-id="00-playground/cartpole" data-env="CartPole-v1" data-preset="course" data-total-timesteps="50000" data-controls="hyperparameters reward losses robot""#,
        r#"data-widget="playground" data-widget-id="00-playground/reachgoal" data-env="ReachGoal-v1" data-preset="tuned""#,
        r#"<script type="module" src="/static/lesson.js"></script>"#,
    ] {
        assert!(lesson.contains(part), "the lesson lacks {part}:\n{lesson}");
    }

    let jobs = html(&app, "/jobs", 200).await;
    assert!(
        jobs.contains(r#"<a href="/jobs" aria-current="page">Treinos</a>"#),
        "{jobs}"
    );
    assert!(
        jobs.contains(r#"id="jobs-app""#) && jobs.contains("/static/jobs.js"),
        "{jobs}"
    );

    let id = app.create(common::small(512), "ana").await;
    let job = html(&app, &format!("/jobs/{id}"), 200).await;
    assert!(job.contains(&format!(r#"data-job-id="{id}""#)), "{job}");
    assert!(
        job.contains(&format!("Treino #{id}")) && job.contains("CartPole-v1"),
        "{job}"
    );
    assert!(job.contains("/static/job.js"), "{job}");

    let missing = html(&app, "/lessons/nao-existe", 404).await;
    assert!(
        missing.contains("Página não encontrada") && missing.contains("nao-existe"),
        "{missing}"
    );
    for path in ["/jobs/999999", "/jobs/abc", "/nada/aqui"] {
        let body = html(&app, path, 404).await;
        assert!(body.contains("Página não encontrada"), "{path}: {body}");
    }
    // The API keeps its JSON errors.
    let (status, body) = app.get("/api/nada").await;
    assert_eq!((status, body["error"]["code"].as_str()), (404, Some("not_found")));

    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn static_files_have_their_type_and_revalidate() {
    let app = common::spawn(1, None).await;
    for (path, mime) in [
        ("/static/app.css", "text/css"),
        ("/static/lesson.js", "text/javascript"),
        ("/static/favicon.svg", "image/svg+xml"),
    ] {
        let r = app.client.get(format!("{}{path}", app.url)).send().await.unwrap();
        assert_eq!(r.status(), 200, "{path}");
        let header = |name: &str| r.headers().get(name).map(|v| v.to_str().unwrap().to_string());
        assert!(
            header("content-type").unwrap().starts_with(mime),
            "{path}: {:?}",
            header("content-type")
        );
        assert_eq!(header("cache-control").as_deref(), Some("no-cache"), "{path}");
        let etag = header("etag").expect("an ETag");
        let again = app
            .client
            .get(format!("{}{path}", app.url))
            .header("if-none-match", &etag)
            .send()
            .await
            .unwrap();
        assert_eq!(again.status(), 304, "{path} with If-None-Match");
    }
    let missing = get(&app, "/static/nao-existe.js").await;
    assert_eq!(missing.status, 404);

    // Every module the pages load, and every module those import, is served.
    let mut seen = BTreeSet::new();
    let mut todo = vec!["lesson.js".to_string(), "jobs.js".to_string(), "job.js".to_string()];
    while let Some(name) = todo.pop() {
        if !seen.insert(name.clone()) {
            continue;
        }
        let page = get(&app, &format!("/static/{name}")).await;
        assert_eq!(
            page.status, 200,
            "{name}, imported by a page or a module, is not served"
        );
        for import in page.body.split("from './").skip(1) {
            todo.push(import.split('\'').next().unwrap().to_string());
        }
    }
    assert!(
        seen.contains("chart.js") && seen.contains("robot.js") && seen.contains("api.js"),
        "{seen:?}"
    );
    app.shutdown().await;
}

/// The parts of Module 2.3, each of which has its lesson (matched on the lesson's title).
const MODULE_PARTS: &[&str] = &[
    "O que é Aprendizado por Reforço",
    "Instalação",
    "Ambiente Gym personalizado",
    "Entendendo e visualizando resultados",
    "ROS 2",
    "Hiperparâmetros",
    "Mini-projeto",
    "Troubleshooting",
    "Checklist",
    "Próximo nível",
];

#[tokio::test(flavor = "multi_thread")]
async fn every_lesson_renders_from_the_index_with_its_widgets() {
    let app = common::spawn(1, None).await;
    let course = reforco::course::Course::load().unwrap();
    let index = html(&app, "/", 200).await;
    assert!(
        index.contains(r#"id="course-progress""#) && index.contains("/static/course-index.js"),
        "{index}"
    );
    let mut used = std::collections::HashSet::new();
    for part in MODULE_PARTS {
        let lesson = course
            .lessons()
            .iter()
            .find(|l| !used.contains(&l.slug) && l.title.to_lowercase().contains(&part.to_lowercase()))
            .unwrap_or_else(|| panic!("no lesson of its own for the module's part \"{part}\""));
        used.insert(lesson.slug.clone());
        assert!(
            index.contains(&format!(r#"href="/lessons/{}""#, lesson.slug)),
            "{part} not on the index"
        );
    }
    for lesson in course.lessons() {
        let page = html(&app, &format!("/lessons/{}", lesson.slug), 200).await;
        assert!(
            page.contains(&format!("<h1>{}</h1>", askama_escape(&lesson.title))),
            "{}",
            lesson.slug
        );
        assert_eq!(
            page.matches("data-widget=").count(),
            lesson.widgets.len(),
            "{}: one placeholder per widget",
            lesson.slug
        );
        if !lesson.widgets.is_empty() {
            assert!(page.contains("/static/lesson.js"), "{}", lesson.slug);
        }
    }
    app.shutdown().await;
}

fn askama_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&#34;")
        .replace('\'', "&#39;")
}

/// Every response tells the browser what the page may load and who may frame it; the pages hold no
/// inline script or handler for the policy to refuse (the browser tests record any violation).
#[tokio::test(flavor = "multi_thread")]
async fn every_response_carries_the_security_headers_and_pages_no_inline_script() {
    let app = common::spawn(1, None).await;
    for path in [
        "/",
        "/lessons/03-ambiente-gym-personalizado",
        "/jobs",
        "/api/envs",
        "/static/app.css",
        "/healthz",
        "/nao-existe",
        "/api/nada",
    ] {
        let r = app.client.get(format!("{}{path}", app.url)).send().await.unwrap();
        let header = |name: &str| r.headers().get(name).map(|v| v.to_str().unwrap().to_string());
        assert_eq!(
            header("content-security-policy").as_deref(),
            Some(reforco::web::security::CONTENT_SECURITY_POLICY),
            "{path}"
        );
        assert_eq!(header("x-content-type-options").as_deref(), Some("nosniff"), "{path}");
        assert_eq!(header("x-frame-options").as_deref(), Some("DENY"), "{path}");
        assert_eq!(header("referrer-policy").as_deref(), Some("same-origin"), "{path}");
        if path.starts_with("/api") || path.starts_with("/static") || path == "/healthz" {
            continue;
        }
        let body = r.text().await.unwrap();
        assert!(
            !body.contains("<script>") && !body.contains(" onclick="),
            "{path} has inline script"
        );
    }
    app.shutdown().await;
}
