//! The lesson widgets keep each student's work, in a real browser (headless Chromium over
//! WebDriver): after training both playgrounds of lesson 3, and after the experiments of lesson 6
//! (three of them started in a row, past the student's job limit), ten reloads each show every
//! widget with its own job or experiment and its results. "Ver o agente" plays a finished
//! CartPole job's 500 steps; the live view of a ReachGoal-v1 playground ends, once trained, on the
//! goal; the stepper names every number of every env as the env's served layout does; and the
//! jobs page fits a phone.
//!
//! Skips loudly where Chromium is missing, and fails there under `REFORCO_REQUIRE_BROWSER=1`.

use crate::common;

use std::time::{Duration, Instant};

use common::browser::Browser;
use serde_json::{json, Value};

const STUDENT: &str = "aluna-widgets";
const RELOADS: usize = 10;

async fn as_student(b: &Browser, app: &common::App) {
    b.sign_in(&app.url, &app.student(STUDENT).await).await;
}

async fn open(b: &Browser, app: &common::App, slug: &str) {
    b.client.goto(&format!("{}/lessons/{slug}", app.url)).await.unwrap();
    b.wait_for(
        "[...document.querySelectorAll('[data-widget]')].every((w) => w.dataset.mounted === 'true')",
        &format!("{slug}: every widget to mount"),
    )
    .await;
}

/// The student's newest job of widget `id`, as the server has it.
async fn latest_job(app: &common::App, id: &str) -> Value {
    app.jobs(&format!("owner={STUDENT}&widget={id}&limit=1")).await[0].clone()
}

#[tokio::test(flavor = "multi_thread")]
async fn lesson_03_playgrounds_show_their_own_jobs_after_every_reload() {
    let Some(b) = Browser::start(1280, 900).await else {
        return;
    };
    let app = common::spawn(2, None).await;
    let slug = "03-ambiente-gym-personalizado";
    as_student(&b, &app).await;
    open(&b, &app, slug).await;
    let pg = |i: usize| format!("document.querySelectorAll('.widget.playground')[{i}]");
    b.eval(
        "(document.querySelectorAll('.widget.playground').forEach((w) => w.querySelector('.pg-train').click()), true)",
    )
    .await;
    b.wait_within("[...document.querySelectorAll('.widget.playground')].every((w) => w.querySelector('.pg-status').dataset.status === 'finished')",
        "both playgrounds to finish",
        120,
    )
    .await;

    // The live view of the ReachGoal-v1 playground does not freeze: the trained agent plays its
    // episode to the end, on the goal.
    let v1 = pg(1);
    b.wait_within(
        &format!("{v1}.querySelector('.player')?.dataset.ended === 'true'"),
        "the trained agent's episode to end",
        60,
    )
    .await;
    let ending = b
        .eval(&format!(
            "(() => {{ const e = {v1}.querySelector('.player-ending'); return {{good: e.classList.contains('good'), text: e.textContent, env: {v1}.dataset.env, step: {v1}.querySelector('.player').dataset.step, length: {v1}.querySelector('.player').dataset.length}}; }})()"
        ))
        .await;
    assert_eq!(ending["env"], "ReachGoal-v1");
    assert_eq!(ending["good"], true, "the live view ends on the goal: {ending}");
    assert!(
        ending["text"].as_str().unwrap().contains("objetivo alcançado"),
        "{ending}"
    );
    assert_eq!(ending["step"], ending["length"], "played to its last step: {ending}");

    let widgets = [
        (format!("{slug}/treino-v0"), "ReachGoal-v0"),
        (format!("{slug}/treino-v1"), "ReachGoal-v1"),
    ];
    let mut expected = Vec::new();
    for (id, env) in &widgets {
        let job = latest_job(&app, id).await;
        assert_eq!(job["env_id"], *env, "{job}");
        expected.push(job["id"].as_i64().unwrap());
    }
    for reload in 0..RELOADS {
        b.client.refresh().await.unwrap();
        b.wait_for(
            "[...document.querySelectorAll('.widget.playground')].every((w) => w.dataset.jobId && w.querySelector('.pg-evaluation:not([hidden])') && w.querySelector('.player[data-length]:not([data-length=\"0\"])') \
             && Number(w.querySelector('svg[data-points]')?.dataset.points) > 10)",
            &format!("reload {reload}: both playgrounds restored, curves drawn"),
        )
        .await;
        let shown = b
            .eval(
                "[...document.querySelectorAll('.widget.playground')].map((w) => ({id: w.dataset.widgetId, job: Number(w.dataset.jobId), \
                 env: w.querySelector('select[name=env]').value, status: w.querySelector('.pg-status').dataset.status, \
                 evaluation: w.querySelector('.pg-evaluation').textContent, points: Number(w.querySelector('svg[data-points]').dataset.points)}))",
            )
            .await;
        for (i, (id, env)) in widgets.iter().enumerate() {
            let w = &shown[i];
            assert_eq!(
                (
                    w["id"].as_str(),
                    w["job"].as_i64(),
                    w["env"].as_str(),
                    w["status"].as_str()
                ),
                (Some(id.as_str()), Some(expected[i]), Some(*env), Some("finished")),
                "reload {reload}: widget {i} shows another's work: {shown}"
            );
            assert!(w["evaluation"].as_str().unwrap().contains("Avaliação final"), "{w}");
            assert!(w["points"].as_u64() > Some(10), "the curve is back: {w}");
        }
    }
    let errors = b.script_errors().await;
    assert!(errors.is_empty(), "script errors: {errors:?}");
    b.close().await;
    app.shutdown().await;
}

/// What the page shows of each experiment: its id, whether it finished, each run's status and
/// last `ep_rew_mean`, and its chart's points.
const EXPERIMENTS: &str = "[...document.querySelectorAll('.widget.experiment')].map((w) => ({id: w.dataset.widgetId, \
    experiment: Number(w.dataset.experimentId || 0), finished: w.dataset.finished === 'true', \
    rows: [...w.querySelectorAll('.xp-table tbody tr')].map((r) => ({status: r.dataset.status || null, \
    last: r.querySelector('[data-last]')?.dataset.last || ''})), points: Number(w.querySelector('svg[data-points]').dataset.points), \
    status: w.querySelector('.xp-status').textContent}))";

#[tokio::test(flavor = "multi_thread")]
async fn lesson_06_experiments_run_past_the_limit_and_come_back_after_every_reload() {
    let Some(b) = Browser::start(1280, 900).await else {
        return;
    };
    let app = common::spawn(2, None).await;
    let slug = "06-hiperparametros-e-troubleshooting";
    as_student(&b, &app).await;
    open(&b, &app, slug).await;
    let count = b.eval("document.querySelectorAll('.widget.experiment').length").await;
    assert_eq!(count, 4, "lesson 6 has four experiments");

    // Three in a row: nine jobs against a limit of four. Every one ends, its table filled.
    let rounds: [&[usize]; 2] = [&[0, 1, 3], &[2]];
    let mut ran = Vec::new();
    for round in rounds {
        for &i in round {
            b.eval(&format!(
                "(document.querySelectorAll('.widget.experiment')[{i}].querySelector('[data-action=run]').click(), true)"
            ))
            .await;
            b.wait_for(
                &format!("!!document.querySelectorAll('.widget.experiment')[{i}].dataset.experimentId"),
                &format!("experiment {i} to be accepted"),
            )
            .await;
            ran.push(i);
        }
        b.wait_within(
            &format!(
                "{:?}.every((i) => document.querySelectorAll('.widget.experiment')[i].dataset.finished === 'true')",
                round
            ),
            "the experiments to finish",
            240,
        )
        .await;
        // What the server says each widget's latest experiment is.
        let shown = b.eval(EXPERIMENTS).await;
        let mut expected = Vec::new();
        for w in shown.as_array().unwrap() {
            let (_, list) = app
                .get_as(
                    &format!("/api/experiments?widget={}&limit=1", w["id"].as_str().unwrap()),
                    STUDENT,
                )
                .await;
            expected.push(list["experiments"][0]["id"].as_i64().unwrap_or(0));
        }
        for reload in 0..RELOADS {
            b.client.refresh().await.unwrap();
            b.wait_for(
                &format!(
                    "{ran:?}.every((i) => {{ const w = document.querySelectorAll('.widget.experiment')[i]; return w.dataset.finished === 'true' && \
                     [...w.querySelectorAll('.xp-table tbody tr [data-last]')].every((c) => c.dataset.last !== '') && \
                     Number(w.querySelector('svg[data-points]').dataset.points) > 0; }})"
                ),
                &format!("reload {reload}: the experiments restored"),
            )
            .await;
            let shown = b.eval(EXPERIMENTS).await;
            for (i, w) in shown.as_array().unwrap().iter().enumerate() {
                assert_eq!(
                    w["experiment"].as_i64(),
                    Some(expected[i]),
                    "reload {reload}: experiment widget {i} shows another's: {shown}"
                );
                if ran.contains(&i) {
                    assert_eq!(w["finished"], true, "{w}");
                    let rows = w["rows"].as_array().unwrap();
                    assert_eq!(rows.len(), 3, "{w}");
                    for r in rows {
                        assert_eq!(r["status"], "finished", "reload {reload}: {w}");
                        assert!(
                            r["last"].as_str().unwrap().parse::<f64>().is_ok(),
                            "a filled table: {w}"
                        );
                    }
                } else {
                    assert_eq!(w["experiment"], 0, "not run yet: {w}");
                    assert!(w["status"].as_str().unwrap().contains("Pronto"), "{w}");
                }
            }
        }
    }
    let errors = b.script_errors().await;
    assert!(errors.is_empty(), "script errors: {errors:?}");
    b.close().await;
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn ver_o_agente_plays_a_finished_cartpole_job_for_500_steps() {
    let Some(b) = Browser::start(1280, 900).await else {
        return;
    };
    let app = common::spawn(2, None).await;
    let body = json!({"env": "CartPole-v1", "preset": "tuned", "total_timesteps": 50_000, "seed": 0});
    let id = app.create(body, STUDENT).await;
    app.wait_status(id, &["finished"]).await;
    let (_, episode) = app.get(&format!("/api/jobs/{id}/episode?seed=0")).await;
    assert_eq!(
        episode["length"], 500,
        "the tuned preset holds the pole for 500 steps: {}",
        episode["end_reason"]
    );

    as_student(&b, &app).await;
    b.client.goto(&format!("{}/jobs/{id}", app.url)).await.unwrap();
    b.wait_for(
        "document.querySelector('.player')?.dataset.length === '500'",
        "the player with the episode of seed 0",
    )
    .await;
    let started = Instant::now();
    b.click(".player [data-action='watch']").await;
    b.wait_for(
        "document.querySelector('.player').dataset.playing === 'true'",
        "playing",
    )
    .await;
    // Mid-way it is playing, in real time (50 steps a second), the cart and pole drawn.
    tokio::time::sleep(Duration::from_secs(4)).await;
    let mid = b.eval("Number(document.querySelector('.player').dataset.step)").await;
    let mid = mid.as_u64().unwrap();
    assert!(
        (120..=260).contains(&mid),
        "after 4 s at 50 steps/s, about step 200: {mid}"
    );
    b.wait_within(
        "document.querySelector('.player').dataset.ended === 'true'",
        "the 500 steps to play",
        30,
    )
    .await;
    let took = started.elapsed();
    assert!(
        took >= Duration::from_secs(9),
        "500 steps of 0.02 s play in about 10 s, not {took:?}"
    );
    let end = b
        .eval(
            "(() => { const p = document.querySelector('.player'); return {step: p.dataset.step, frames: Number(p.querySelector('canvas').dataset.frames), \
             kind: p.querySelector('.env-view').dataset.kind, ending: p.querySelector('.player-ending').textContent}; })()",
        )
        .await;
    assert_eq!(
        (end["step"].as_str(), end["kind"].as_str()),
        (Some("500"), Some("cartpole")),
        "{end}"
    );
    assert!(end["frames"].as_u64() > Some(100), "{end}");
    assert!(
        end["ending"].as_str().unwrap().contains("500"),
        "the limit of 500 steps: {end}"
    );
    b.screenshot("player-cartpole-500").await;

    // Another seed and an earlier checkpoint, from the same controls.
    b.eval("(document.querySelector('.player input[type=number]').value = 7, true)")
        .await;
    b.eval(
        "(() => { const s = document.querySelector('.player select'); s.value = s.options[s.options.length - 1].value; return true; })()",
    )
    .await;
    b.click(".player [data-action='load-episode']").await;
    b.wait_for(
        "document.querySelector('.player').dataset.seed === '7' && document.querySelector('.player .env-caption').textContent.includes('semente 7')",
        "the episode of seed 7 from the first checkpoint",
    )
    .await;
    let caption = b
        .eval("document.querySelector('.player .env-caption').textContent")
        .await;
    assert!(
        !caption.as_str().unwrap().contains("50.176 passos"),
        "an earlier checkpoint: {caption}"
    );
    let errors = b.script_errors().await;
    assert!(errors.is_empty(), "script errors: {errors:?}");
    b.close().await;
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn the_stepper_names_every_number_as_the_envs_layout_does() {
    let Some(b) = Browser::start(1280, 900).await else {
        return;
    };
    let app = common::spawn(1, None).await;
    let (_, envs) = app.get("/api/envs").await;
    as_student(&b, &app).await;
    for env in envs["envs"].as_array().unwrap() {
        let id = env["id"].as_str().unwrap();
        // A stepper on the env, as a lesson would place it.
        b.client
            .goto(&format!("{}/lessons/01-o-que-e-aprendizado-por-reforco", app.url))
            .await
            .unwrap();
        b.eval(&format!(
            "(() => {{ const d = document.createElement('div'); d.className = 'widget stepper'; d.id = 'probe'; d.dataset.widget = 'stepper'; \
             d.dataset.env = '{id}'; d.dataset.seed = '3'; d.dataset.showSpaces = 'true'; document.querySelector('article').prepend(d); \
             import('/static/stepper.js').then((m) => m.mount(d)).then(() => (d.dataset.mounted = 'true')); return true; }})()"
        ))
        .await;
        b.wait_for(
            "document.querySelector('#probe')?.dataset.mounted === 'true' && !!document.querySelector('#probe .st-obs-group')",
            &format!("{id}: the stepper"),
        )
        .await;
        let shown = b
            .eval(
                "(() => { const p = document.querySelector('#probe'); return { \
                 titles: [...p.querySelectorAll('.st-obs-title')].map((t) => t.textContent), \
                 rows: [...p.querySelectorAll('.st-obs-row[data-index]')].map((r) => ({i: Number(r.dataset.index), text: r.querySelector('dt').textContent})), \
                 rays: [...p.querySelectorAll('.st-lidar li[data-index]')].map((r) => ({i: Number(r.dataset.index), text: r.title})) }; })()",
            )
            .await;
        let groups = env["layout"]["observation"].as_array().unwrap();
        let titles: Vec<&str> = groups.iter().map(|g| g["title"].as_str().unwrap()).collect();
        let shown_titles: Vec<&str> = shown["titles"]
            .as_array()
            .unwrap()
            .iter()
            .map(|t| t.as_str().unwrap())
            .collect();
        assert_eq!(shown_titles, titles, "{id}: the groups, as the layout names them");
        let mut labelled: Vec<(u64, String)> = shown["rows"]
            .as_array()
            .unwrap()
            .iter()
            .chain(shown["rays"].as_array().unwrap())
            .map(|r| (r["i"].as_u64().unwrap(), r["text"].as_str().unwrap().to_string()))
            .collect();
        labelled.sort();
        let components: Vec<&Value> = groups
            .iter()
            .flat_map(|g| g["components"].as_array().unwrap())
            .collect();
        assert_eq!(
            labelled.len(),
            components.len(),
            "{id}: one reading per observation number: {shown}"
        );
        for ((i, text), c) in labelled.iter().zip(components) {
            assert_eq!(*i, c["index"].as_u64().unwrap());
            let label = c["label"].as_str().unwrap();
            assert!(
                text.contains(label),
                "{id}[{i}]: the page says {text:?}, the layout {label:?}"
            );
            if c["reading"] != "ray" {
                assert!(text.contains(c["symbol"].as_str().unwrap()), "{id}[{i}]: {text:?}");
            }
        }
        // The spaces table, too, quotes the layout.
        let table = b
            .eval("document.querySelector('#probe .st-space-table').textContent")
            .await;
        for g in groups {
            let first = &g["components"][0];
            let shown = if first["reading"] == "ray" {
                g["title"].as_str().unwrap()
            } else {
                first["label"].as_str().unwrap()
            };
            assert!(
                table.as_str().unwrap().contains(shown),
                "{id}: the spaces table lacks {shown:?}"
            );
        }
    }
    let errors = b.script_errors().await;
    assert!(errors.is_empty(), "script errors: {errors:?}");
    b.close().await;
    app.shutdown().await;
}

#[tokio::test(flavor = "multi_thread")]
async fn the_jobs_page_names_each_run_and_fits_a_phone() {
    let Some(b) = Browser::start(390, 844).await else {
        return;
    };
    let app = common::spawn(2, None).await;
    let body = json!({"widget": "06-hiperparametros-e-troubleshooting/learning-rate"});
    let (s, x) = app.post("/api/experiments", body, STUDENT).await;
    assert_eq!(s, 201, "{x}");
    for run in x["runs"].as_array().unwrap() {
        app.wait_status(run["job"]["id"].as_i64().unwrap(), &["finished"]).await;
    }
    as_student(&b, &app).await;
    b.client.goto(&format!("{}/jobs", app.url)).await.unwrap();
    b.wait_for(
        "document.querySelectorAll('.jobs-table tbody tr').length === 3",
        "the three jobs",
    )
    .await;
    let labels = b
        .eval("[...document.querySelectorAll('.jobs-table tbody tr .job-label')].map((c) => c.textContent)")
        .await;
    let labels: Vec<&str> = labels.as_array().unwrap().iter().map(|l| l.as_str().unwrap()).collect();
    // Each run is named by what it changed from the preset (0.0003 is the preset's own value).
    let mut distinct = labels.clone();
    distinct.sort();
    distinct.dedup();
    assert_eq!(distinct.len(), 3, "three runs, three names: {labels:?}");
    for change in ["learning_rate = 0.00001", "learning_rate = 0.001"] {
        assert_eq!(
            labels.iter().filter(|l| l.ends_with(change)).count(),
            1,
            "{change} in {labels:?}"
        );
    }
    let progress = b
        .eval("document.querySelector('.jobs-table .progress-text').textContent")
        .await;
    assert!(
        progress.as_str().unwrap().contains("51.200 de 50.000"),
        "exact counts: {progress}"
    );
    let overflow = b
        .eval("document.documentElement.scrollWidth - document.documentElement.clientWidth")
        .await;
    b.screenshot("jobs-phone").await;
    assert!(
        overflow.as_i64() <= Some(1),
        "/jobs scrolls sideways on a phone by {overflow} px"
    );
    let errors = b.script_errors().await;
    assert!(errors.is_empty(), "script errors: {errors:?}");
    b.close().await;
    app.shutdown().await;
}
