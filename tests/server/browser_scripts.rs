//! The script editor in a real browser (headless Chromium over WebDriver), as a student uses it
//! in lesson 6's reward section: they change ReachGoal-v0's reward, check it and see the check
//! fail with the line of their typo marked in the editor; they fix it (ReachGoal-v1's observation
//! and reward), check it again, train it and see the curve rise; then "Comparar" trains their
//! reward beside ReachGoal-v0 and ReachGoal-v1 with the same seed and hyperparameters, and their
//! curve is ReachGoal-v1's, point for point. Screenshots in `target/browser-artifacts/`.
//!
//! Skips loudly where Chromium is missing, and fails there under `REFORCO_REQUIRE_BROWSER=1`.

use crate::common;

use common::browser::Browser;
use serde_json::Value;

const FIXED: &str = include_str!("../fixtures/scripts/recompensa_v1.py");

/// The template with a typo in the reward (`distanc`), and the line it is on.
fn broken(template: &str) -> (String, usize) {
    let source = template.replacen("r = -next_state.distance", "r = -next_state.distanc", 1);
    assert_ne!(source, template, "the template's reward line changed: update the test");
    let line = source.lines().position(|l| l.contains("distanc ")).unwrap() + 1;
    (source, line)
}

/// A browser signed in as a new student on `lesson`, and the CSS selector of its editor `key`,
/// mounted.
async fn open(lesson: &str, key: &str) -> Option<(Browser, common::App, String)> {
    let b = Browser::start(1280, 2000).await?;
    let app = common::spawn(2, None).await;
    b.sign_in(&app.url, &app.student(&format!("aluna-{key}")).await).await;
    b.client.goto(&format!("{}/lessons/{lesson}", app.url)).await.unwrap();
    let css = format!(".widget.script-editor[data-widget-id$='/{key}']");
    b.wait_for(
        &format!("{}?.dataset.mounted === 'true'", node(&css)),
        "the editor to mount",
    )
    .await;
    Some((b, app, css))
}

/// The JS expression of the element `css`.
fn node(css: &str) -> String {
    format!("document.querySelector({})", serde_json::to_string(css).unwrap())
}

async fn set_code(b: &Browser, editor: &str, source: &str) {
    let arg = serde_json::to_string(source).unwrap();
    b.eval(&format!(
        "({editor}.querySelector('.CodeMirror').CodeMirror.setValue({arg}), true)"
    ))
    .await;
}

async fn click(b: &Browser, editor: &str, action: &str) {
    b.eval(&format!(
        "({editor}.querySelector('button[data-action=\"{action}\"]').click(), true)"
    ))
    .await;
}

async fn runs(b: &Browser, editor: &str) -> Value {
    b.eval(&format!(
        "[...{editor}.querySelectorAll('.se-run')].map((r) => ({{env: r.dataset.env, status: r.dataset.status, \
         points: Number(r.dataset.points || 0), first: Number(r.dataset.firstReward), last: Number(r.dataset.lastReward), \
         success: Number(r.dataset.lastSuccess)}}))"
    ))
    .await
}

#[tokio::test(flavor = "multi_thread")]
async fn a_student_fixes_a_reward_the_check_points_at_then_trains_and_compares_it() {
    let Some((b, app, css)) = open("06-hiperparametros-e-troubleshooting", "recompensa").await else {
        return;
    };
    let editor = node(&css);
    let template = b
        .eval(&format!("{editor}.querySelector('.CodeMirror').CodeMirror.getValue()"))
        .await;
    let (source, line) = broken(template.as_str().unwrap());
    set_code(&b, &editor, &source).await;
    click(&b, &editor, "check").await;
    b.wait_for(&format!("{editor}.dataset.checked === 'failed'"), "the check to fail")
        .await;
    let shown = b
        .eval(&format!(
            "({{line: {editor}.dataset.errorLine, marked: [...{editor}.querySelectorAll('.CodeMirror-code > div')].findIndex((d) => d.querySelector('.se-error-line')) + 1, \
             finding: {editor}.querySelector('.se-finding.se-error')?.textContent ?? ''}})"
        ))
        .await;
    assert_eq!(shown["line"], line.to_string(), "{shown}");
    assert_eq!(shown["marked"], line, "the editor marks the typo's line: {shown}");
    let finding = shown["finding"].as_str().unwrap();
    assert!(
        finding.contains(&format!("linha {line}")) && finding.contains("distanc"),
        "the finding names the line and the code: {finding}"
    );
    b.screenshot_of(&css, "script-editor-check-failed").await;

    set_code(&b, &editor, FIXED).await;
    click(&b, &editor, "check").await;
    b.wait_for(&format!("{editor}.dataset.checked === 'ok'"), "the check to pass")
        .await;
    assert_eq!(
        b.eval(&format!("{editor}.dataset.errorLine ?? null")).await,
        Value::Null,
        "the mark is gone"
    );
    let env_id = b.eval(&format!("{editor}.dataset.envId")).await;
    assert_eq!(env_id, "meu/MinhaRecompensa-v2", "the broken code was version 1");

    click(&b, &editor, "train").await;
    b.wait_within(
        &format!("{editor}.querySelector('.se-run')?.dataset.status === 'finished'"),
        "the training to finish",
        180,
    )
    .await;
    let trained = runs(&b, &editor).await;
    let run = &trained[0];
    assert_eq!(run["env"], env_id);
    assert!(run["points"].as_u64().unwrap() >= 10, "{trained}");
    assert!(
        run["last"].as_f64().unwrap() > run["first"].as_f64().unwrap() + 5.0,
        "the curve rises: {trained}"
    );
    b.screenshot_of(&css, "script-editor-trained").await;

    click(&b, &editor, "compare").await;
    b.wait_within(
        &format!(
            "(() => {{ const r = [...{editor}.querySelectorAll('.se-run')]; return r.length === 3 && r.every((x) => x.dataset.status === 'finished'); }})()"
        ),
        "the three trainings to finish",
        300,
    )
    .await;
    let compared = runs(&b, &editor).await;
    let envs: Vec<&str> = compared
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["env"].as_str().unwrap())
        .collect();
    assert_eq!(envs, [env_id.as_str().unwrap(), "ReachGoal-v0", "ReachGoal-v1"]);
    // v1's observation and reward, written by the student: the same run as the native env's.
    assert_eq!(compared[0]["points"], compared[2]["points"], "{compared}");
    assert_eq!(compared[0]["last"], compared[2]["last"], "{compared}");
    assert!(
        compared[2]["success"].as_f64().unwrap() > compared[1]["success"].as_f64().unwrap(),
        "v1 reaches the goal more often than v0: {compared}"
    );
    let status = b
        .eval(&format!("{editor}.querySelector('.se-status').textContent"))
        .await;
    assert!(
        status.as_str().unwrap().contains("coincide com a do ReachGoal-v1"),
        "the page says why one curve hides the other: {status}"
    );
    b.screenshot_of(&css, "script-editor-compared").await;
    assert_eq!(b.script_errors().await, Vec::<String>::new());
    b.close().await;
    app.shutdown().await;
}

/// Lesson 3's editor on a whole env: the module's `RoboAlcancaObjetivo` checks clean, opens in the
/// stepper, which steps it on the server, and downloads as a Gymnasium file.
#[tokio::test(flavor = "multi_thread")]
async fn lesson_03s_whole_env_checks_steps_and_downloads() {
    let Some((b, app, css)) = open("03-ambiente-gym-personalizado", "editor").await else {
        return;
    };
    let editor = node(&css);
    click(&b, &editor, "check").await;
    b.wait_for(
        &format!("{editor}.dataset.checked === 'ok'"),
        "the module's env to pass",
    )
    .await;
    click(&b, &editor, "step").await;
    let stepper = format!("{editor}.querySelector('.widget.stepper')");
    b.wait_for(
        &format!("{stepper}?.dataset.sessionId !== undefined"),
        "the stepper to open a session on the script",
    )
    .await;
    let before = b.eval(&format!("{stepper}.textContent")).await;
    b.eval(&format!(
        "({stepper}.querySelector('button[data-action=\"apply\"]').click(), true)"
    ))
    .await;
    b.wait_for(
        &format!("{stepper}.textContent !== {}", serde_json::to_string(&before).unwrap()),
        "a step to show",
    )
    .await;
    click(&b, &editor, "download").await;
    b.wait_for(
        &format!("{editor}.querySelector('.se-status').textContent.includes('RoboAlcancaObjetivo.py')"),
        "the download",
    )
    .await;
    b.screenshot_of(&css, "script-editor-whole-env").await;
    assert_eq!(b.script_errors().await, Vec::<String>::new());
    b.close().await;
    app.shutdown().await;
}
