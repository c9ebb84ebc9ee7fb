//! Every lesson in a real browser (headless Chromium over WebDriver): each interactive piece
//! mounts, names an env (and preset) the server has, starts — its `[data-start]` control pressed
//! until the widget reports `data-started`, then stopped — and the page records no script error.
//! After a reload, every piece that records work shows the student's again. Screenshots of each
//! lesson after that reload, laptop and phone sized, go to `target/browser-artifacts/` for people
//! to look at; on the phone no lesson scrolls sideways.
//!
//! Skips loudly where Chromium is missing, and fails there under `REFORCO_REQUIRE_BROWSER=1`.

use crate::common;

use std::time::{Duration, Instant};

use common::browser::Browser;
use serde_json::{json, Value};

const STUDENT: &str = "aluna-teste";

/// Waits until the student has no queued or running job, so the next widget's jobs fit the limit.
async fn wait_idle(app: &common::App) {
    let deadline = Instant::now() + Duration::from_secs(30);
    loop {
        let jobs = app.jobs(&format!("owner={STUDENT}")).await;
        let active = jobs
            .iter()
            .filter(|j| j["status"] == "queued" || j["status"] == "running")
            .count();
        if active == 0 {
            return;
        }
        assert!(Instant::now() < deadline, "{active} jobs still active: {jobs:?}");
        tokio::time::sleep(Duration::from_millis(200)).await;
    }
}

/// Marks the page about to be left, so that a wait after the navigation cannot be answered by it:
/// WebDriver may run the next script before the new document has replaced the old one.
async fn leave(b: &Browser) {
    b.eval("(document.documentElement.dataset.left = 'true', true)").await;
}

/// True once the lesson `slug` (a new document, not one [`leave`] marked) has mounted every widget.
fn all_mounted(slug: &str) -> String {
    format!(
        "!document.documentElement.dataset.left && document.querySelector('article.lesson')?.dataset.slug === '{slug}' \
         && [...document.querySelectorAll('[data-widget]')].every((w) => w.dataset.mounted)"
    )
}

#[tokio::test(flavor = "multi_thread")]
async fn every_lesson_loads_and_every_piece_starts_without_a_script_error() {
    let Some(browser) = Browser::start(1280, 900).await else {
        return;
    };
    let app = common::spawn(2, None).await;
    let b = &browser;
    let (_, envs) = app.get("/api/envs").await;
    let env_ids: Vec<String> = envs["envs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["id"].as_str().unwrap().to_string())
        .collect();
    let course = reforco::course::Course::load().unwrap();

    // A finished job of the student's on each env a lesson evaluates or compares, so that those
    // pieces have something to start on.
    let mut evaluated: Vec<&str> = course
        .lessons()
        .iter()
        .flat_map(|l| &l.widgets)
        .filter(|w| {
            matches!(
                w.widget,
                reforco::course::Widget::Evaluate(_) | reforco::course::Widget::Compare(_)
            )
        })
        .flat_map(|w| w.widget.envs())
        .collect();
    evaluated.sort();
    evaluated.dedup();
    for env in evaluated {
        let body = json!({"env": env, "hyperparameters": {"n_steps": 256, "n_epochs": 1}, "total_timesteps": 512});
        let id = app.create(body, STUDENT).await;
        app.wait_status(id, &["finished"]).await;
    }

    b.sign_in(&app.url, &app.student(STUDENT).await).await;

    for lesson in course.lessons() {
        let url = format!("{}/lessons/{}", app.url, lesson.slug);
        let slug = &lesson.slug;
        leave(b).await;
        b.client.goto(&url).await.unwrap();
        b.wait_for(&all_mounted(slug), &format!("{slug}: every widget to mount"))
            .await;
        let widgets = b
            .eval(
                "[...document.querySelectorAll('[data-widget]')].map((w) => ({kind: w.dataset.widget, env: w.dataset.env, \
                 envs: w.dataset.envs || null, preset: w.dataset.preset || null, mounted: w.dataset.mounted, \
                 start: !!w.querySelector('[data-start]')}))",
            )
            .await;
        let widgets = widgets.as_array().unwrap();
        assert_eq!(widgets.len(), lesson.widgets.len(), "{slug}: {widgets:?}");
        for (i, w) in widgets.iter().enumerate() {
            assert_eq!(w["mounted"], "true", "{slug}: widget {i} did not mount: {w}");
            let named: Vec<&str> = match (w["envs"].as_str(), w["env"].as_str()) {
                (Some(envs), _) => envs.split(' ').collect(),
                (None, Some(env)) => vec![env],
                (None, None) => Vec::new(),
            };
            assert_eq!(
                named,
                lesson.widgets[i].widget.envs(),
                "{slug}: widget {i} names the lesson's envs"
            );
            for env in named {
                assert!(
                    env_ids.iter().any(|e| e == env),
                    "{slug}: widget {i} names {env}, not a real env"
                );
            }
            if let Some(preset) = w["preset"].as_str() {
                assert!(
                    ["course", "tuned"].contains(&preset),
                    "{slug}: widget {i}: preset {preset}"
                );
            }
        }

        // Start each piece, in page order, and see it answer.
        for (i, w) in widgets.iter().enumerate() {
            let root = format!("document.querySelectorAll('[data-widget]')[{i}]");
            // What a student hands in (a file, a report) starts nothing by itself: tests/api_uploads.rs and
            // tests/browser_grading.rs send them.
            if w["start"] == false && (w["kind"] == "upload" || w["kind"] == "report") {
                continue;
            }
            if w["start"] == true {
                b.eval(&format!(
                    "({root}.querySelector('[data-start]').scrollIntoView({{block: 'center'}}), true)"
                ))
                .await;
                b.eval(&format!("({root}.querySelector('[data-start]').click(), true)"))
                    .await;
            }
            b.wait_for(
                &format!("{root}.dataset.started === 'true'"),
                &format!("{slug}: widget {i} ({}) to start", w["kind"]),
            )
            .await;
            let stoppable = b
                .eval(&format!(
                    "[...{root}.querySelectorAll('[data-stop]')].filter((s) => !s.disabled && !s.hidden).length"
                ))
                .await;
            if stoppable.as_u64() > Some(0) {
                b.eval(&format!(
                    "([...{root}.querySelectorAll('[data-stop]')].filter((s) => !s.disabled && !s.hidden).forEach((s) => s.click()), true)"
                ))
                .await;
            }
            wait_idle(&app).await;
        }
        tokio::time::sleep(Duration::from_millis(500)).await;
        let errors = b.script_errors().await;
        assert!(errors.is_empty(), "{slug}: script errors: {errors:?}");

        // After a reload, the pieces that record work show it again, each its own.
        leave(b).await;
        b.client.refresh().await.unwrap();
        b.wait_for(&all_mounted(slug), &format!("{slug}: every widget to mount again"))
            .await;
        for (i, w) in widgets.iter().enumerate() {
            let root = format!("document.querySelectorAll('[data-widget]')[{i}]");
            let restored = match w["kind"].as_str().unwrap() {
                "playground" => format!("!!{root}.dataset.jobId"),
                "experiment" => format!("!!{root}.dataset.experimentId"),
                "evaluate" => format!("!!{root}.querySelector('.eval-result:not([hidden])')"),
                "compare" => format!("!!{root}.querySelector('.cmp-result:not([hidden])')"),
                "script-editor" => format!("!!{root}.querySelector('.se-run[data-job]')"),
                _ => continue,
            };
            b.wait_for(
                &restored,
                &format!("{slug}: widget {i} ({}) to show its work again", w["kind"]),
            )
            .await;
        }
        tokio::time::sleep(Duration::from_millis(800)).await;
        let errors = b.script_errors().await;
        assert!(errors.is_empty(), "{slug} (reloaded): script errors: {errors:?}");
        b.screenshot_scrolled(&format!("lesson-{slug}")).await;
    }

    // The phone: every lesson fits the width.
    b.client.set_window_size(390, 844).await.unwrap();
    for lesson in course.lessons() {
        let slug = &lesson.slug;
        leave(b).await;
        b.client.goto(&format!("{}/lessons/{slug}", app.url)).await.unwrap();
        b.wait_for(
            &all_mounted(slug),
            &format!("{slug}: every widget to mount on the phone"),
        )
        .await;
        tokio::time::sleep(Duration::from_millis(300)).await;
        let overflow: Value = b
            .eval("document.documentElement.scrollWidth - document.documentElement.clientWidth")
            .await;
        if overflow.as_i64().unwrap() > 1 {
            // Name the outermost elements that stick out, to say what to fix.
            let culprits = b
                .eval(
                    "(() => { const w = document.documentElement.clientWidth + 1; \
                     const clipped = (e) => { for (let p = e.parentElement; p; p = p.parentElement) \
                     if (getComputedStyle(p).overflowX !== 'visible') return true; return false; }; \
                     return [...document.querySelectorAll('body *')].filter((e) => e.getBoundingClientRect().right > w && \
                     !clipped(e) && !(e.parentElement && e.parentElement.getBoundingClientRect().right > w)).slice(0, 5).map((e) => e.tagName + '.' + e.className + ' ' + \
                     Math.round(e.getBoundingClientRect().width) + 'px'); })()",
                )
                .await;
            b.screenshot(&format!("lesson-{slug}-phone")).await;
            panic!("{slug}: the page scrolls sideways by {overflow} px on a phone: {culprits}");
        }
        let errors = b.script_errors().await;
        assert!(errors.is_empty(), "{slug} (phone): script errors: {errors:?}");
        b.screenshot_scrolled(&format!("lesson-{slug}-phone")).await;
    }

    // The index shows the student's progress, computed by the server.
    b.client.set_window_size(1280, 900).await.unwrap();
    b.client.goto(&format!("{}/", app.url)).await.unwrap();
    b.wait_for(
        "!!document.querySelector('#course-progress progress')",
        "the progress bar",
    )
    .await;
    let read = b.eval("document.querySelectorAll('.lesson-status').length").await;
    assert_eq!(read.as_u64(), Some(course.lessons().len() as u64));
    let done = b
        .eval("document.querySelectorAll('.lesson-item[data-done=\"true\"]').length")
        .await;
    assert!(
        done.as_u64() > Some(0),
        "lessons read with a finished job count as done"
    );
    b.screenshot("course-index-progress").await;
    browser.close().await;
    app.shutdown().await;
}
