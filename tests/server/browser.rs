//! The playground in a real browser: headless Chromium over WebDriver. Opens a lesson, starts a
//! CartPole job from its widget, watches the reward chart gain points and the canvas draw frames,
//! stops it and sees the status change; then the job and jobs pages. Screenshots of each page, on
//! a laptop-sized and a phone-sized window, go to `target/browser-artifacts/`.
//!
//! Skips loudly where Chromium is missing, and fails there under `REFORCO_REQUIRE_BROWSER=1`.

use crate::common;

use common::browser::Browser;

const LESSON: &str = "/lessons/00-playground";

#[tokio::test(flavor = "multi_thread")]
async fn a_student_trains_cartpole_from_a_lesson_and_stops_it() {
    let Some(browser) = Browser::start(1280, 900).await else {
        return;
    };
    let app = common::spawn(2, None).await;
    let b = &browser;
    b.sign_in(&app.url, &app.student("ana").await).await;
    b.client.goto(&format!("{}{LESSON}", app.url)).await.unwrap();
    let widget = ".playground[data-env='CartPole-v1']";
    b.wait_for(
        &format!("!!document.querySelector(\"{widget} .pg-train\")"),
        "the widget to mount",
    )
    .await;
    b.screenshot("lesson-before-training").await;

    // This lesson wants a solved agent: "Parar quando resolver" starts ticked. This test stops the job
    // itself, so it trains to the end instead.
    let stop_box = format!("document.querySelector(\"{widget} input[name='stop_when_solved']\")");
    assert_eq!(b.eval(&format!("{stop_box}.checked")).await, true);
    b.eval(&format!("(() => {{ const c = {stop_box}; c.checked = false; c.dispatchEvent(new Event('change', {{bubbles: true}})); return true; }})()"))
        .await;
    // Short rollouts so that the chart has points within a second or two.
    b.eval(&format!(
        "(() => {{ const i = document.querySelector(\"{widget} input[name='total_timesteps']\"); if (i) {{ i.value = 200000; i.dispatchEvent(new Event('input', {{bubbles: true}})); }} return true; }})()"
    ))
    .await;
    b.click(&format!("{widget} .pg-train")).await;
    let points = format!("Number(document.querySelector(\"{widget} svg[data-points]\")?.dataset.points || 0)");
    let frames = format!("Number(document.querySelector(\"{widget} canvas[data-frames]\")?.dataset.frames || 0)");
    b.wait_for(&format!("{points} > 3"), "the reward chart to gain points")
        .await;
    b.wait_for(&format!("{frames} > 10"), "the canvas to draw frames").await;
    let (p1, f1) = (b.eval(&points).await, b.eval(&frames).await);
    tokio::time::sleep(std::time::Duration::from_millis(1500)).await;
    let (p2, f2) = (b.eval(&points).await, b.eval(&frames).await);
    assert!(
        p2.as_f64() > p1.as_f64() && f2.as_f64() > f1.as_f64(),
        "live: {p1}→{p2} points, {f1}→{f2} frames"
    );
    b.screenshot("lesson-training").await;

    b.click(&format!("{widget} .pg-stop")).await;
    b.wait_for(
        &format!("document.querySelector(\"{widget} .pg-status\").dataset.status === 'stopped'"),
        "the status to become stopped",
    )
    .await;
    let status_text = b
        .eval(&format!("document.querySelector(\"{widget} .pg-status\").textContent"))
        .await;
    assert!(
        status_text.as_str().unwrap().to_lowercase().contains("parado"),
        "{status_text}"
    );
    let jobs = app.jobs("").await;
    let job = &jobs[0];
    assert_eq!(job["status"], "stopped", "the server agrees: {job}");
    b.screenshot("lesson-stopped").await;

    // The job page: curves from the store, evaluation, model download.
    let id = job["id"].as_i64().unwrap();
    b.client.goto(&format!("{}/jobs/{id}", app.url)).await.unwrap();
    b.wait_for(
        "Number(document.querySelector('svg[data-points]')?.dataset.points || 0) > 3",
        "the job page's curve",
    )
    .await;
    b.wait_for(
        "!!document.querySelector(\"a[href$='/model']\")",
        "the model download link",
    )
    .await;
    b.screenshot("job").await;
    b.client.goto(&format!("{}/jobs", app.url)).await.unwrap();
    b.wait_for(
        &format!("!!document.querySelector(\"a[href='/jobs/{id}']\")"),
        "the jobs list",
    )
    .await;
    b.screenshot("jobs").await;
    let errors = b.script_errors().await;
    assert!(errors.is_empty(), "script errors: {errors:?}");
    browser.close().await;

    // The same pages on a phone.
    let Some(phone) = Browser::start(390, 844).await else {
        return;
    };
    phone.sign_in(&app.url, &app.student("ana").await).await;
    for (path, name) in [
        (LESSON.to_string(), "phone-lesson"),
        (format!("/jobs/{id}"), "phone-job"),
    ] {
        phone.client.goto(&format!("{}{path}", app.url)).await.unwrap();
        tokio::time::sleep(std::time::Duration::from_millis(800)).await;
        let overflow = phone
            .eval("document.documentElement.scrollWidth > document.documentElement.clientWidth + 1")
            .await;
        phone.screenshot(name).await;
        assert_eq!(overflow, false, "{path} scrolls sideways on a phone");
    }
    let errors = phone.script_errors().await;
    assert!(errors.is_empty(), "script errors: {errors:?}");
    phone.close().await;
    app.shutdown().await;
}

/// "Parar quando resolver", ticked as lesson 00 has it: the job the playground starts evaluates on the
/// way, stops as `finished` when solved, and the widget says so with the step count, also after a reload.
#[tokio::test(flavor = "multi_thread")]
async fn the_playground_stops_a_cartpole_job_when_it_is_solved() {
    let Some(b) = Browser::start(1280, 900).await else {
        return;
    };
    let app = common::spawn(1, None).await;
    b.sign_in(&app.url, &app.student("ana").await).await;
    b.client.goto(&format!("{}{LESSON}", app.url)).await.unwrap();
    let widget = ".playground[data-env='CartPole-v1']";
    b.wait_for(
        &format!("!!document.querySelector(\"{widget} .pg-train\")"),
        "the widget to mount",
    )
    .await;
    b.eval(&format!(
        "(() => {{ const s = document.querySelector(\"{widget} select[name='preset']\"); if (s) {{ s.value = 'tuned'; s.dispatchEvent(new Event('change', {{bubbles: true}})); }} return true; }})()"
    ))
    .await;
    b.click(&format!("{widget} .pg-train")).await;
    // `?.`: after the reload below, the widget may not be mounted yet.
    let status = format!("document.querySelector(\"{widget} .pg-status\")?.textContent");
    b.wait_within(
        &format!("!!{status}?.includes('Resolvido em')"),
        "the solved message",
        60,
    )
    .await;
    let jobs = app.jobs("").await;
    let job = &jobs[0];
    assert_eq!(
        (job["status"].as_str(), job["stop_reason"].as_str()),
        (Some("finished"), Some("reward_threshold")),
        "{job}"
    );
    let steps = job["num_timesteps"].as_u64().unwrap();
    assert!(steps < job["total_timesteps"].as_u64().unwrap(), "{job}");
    let text = b.eval(&status).await;
    let shown = steps.to_string();
    let grouped = format!("{}.{}", &shown[..shown.len() - 3], &shown[shown.len() - 3..]);
    assert!(text.as_str().unwrap().contains(&grouped), "{text} names {steps} steps");
    b.screenshot("lesson-solved").await;
    b.client.refresh().await.unwrap();
    b.wait_within(
        &format!("!!{status}?.includes('Resolvido em')"),
        "the solved message after a reload",
        20,
    )
    .await;
    let errors = b.script_errors().await;
    assert!(errors.is_empty(), "script errors: {errors:?}");
    b.close().await;
    app.shutdown().await;
}

/// A finished robot job's page: the student evaluates it and sees the success rate beside the
/// random policy's on the same seeds, and the trajectories drawn.
#[tokio::test(flavor = "multi_thread")]
async fn a_finished_robot_job_is_evaluated_on_its_page() {
    let Some(b) = Browser::start(1280, 900).await else {
        return;
    };
    let app = common::spawn(1, None).await;
    let body = serde_json::json!({"env": "ReachGoal-v1", "preset": "tuned", "total_timesteps": 30_000, "seed": 1});
    let id = app.create(body, "ana").await;
    app.wait_status(id, &["finished"]).await;
    b.sign_in(&app.url, &app.student("ana").await).await;
    b.client.goto(&format!("{}/jobs/{id}", app.url)).await.unwrap();
    b.wait_for(
        "!!document.querySelector(\"[data-action='evaluate']\")",
        "the evaluate form",
    )
    .await;
    b.click("[data-action='evaluate']").await;
    b.wait_for(
        "!!document.querySelector('.eval-result:not([hidden]) canvas.trajectory-canvas')",
        "the evaluation's trajectories",
    )
    .await;
    let facts = b
        .eval("document.querySelector('.eval-result .eval-facts').textContent")
        .await;
    let facts = facts.as_str().unwrap().to_lowercase();
    assert!(
        facts.contains("sucesso") && facts.contains("ao acaso") && facts.contains("melhora"),
        "{facts}"
    );
    b.screenshot("job-robot-evaluated").await;
    let errors = b.script_errors().await;
    assert!(errors.is_empty(), "script errors: {errors:?}");
    b.close().await;
    app.shutdown().await;
}
