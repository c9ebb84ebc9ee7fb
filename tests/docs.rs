//! Numbers that prose quotes are the code's. Each quote below is written from the constant or
//! setting it states and must appear, word for word (whitespace aside), in the document that
//! quotes it: the README, the lessons, `docs/`, the OpenAPI document. A changed default or limit then
//! fails here, naming the sentence to change, instead of leaving a page that says something else.
//! The env descriptions are checked beside the registry (`rl::env::registry`), and the pages take
//! every env's numbers from its served layout (`tests/browser_widgets.rs`), so neither is here.

use reforco::jobs::{Limits, DEFAULT_TIMESTEPS};
use reforco::rl::ppo::mlp::GEMM_BATCH;
use reforco::rl::ppo::policy::{ActionKind, ActorCritic};
use reforco::rl::ppo::{flops, preset, Preset};
use reforco::web::experiments::MAX_PENDING_RUNS;
use reforco::web::routes::envs::EnvCatalog;
use serde_json::Value;

/// `text` with every run of whitespace made one space.
fn squash(text: &str) -> String {
    text.split_whitespace().collect::<Vec<_>>().join(" ")
}

fn read(path: &str) -> String {
    let full = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(path);
    squash(&std::fs::read_to_string(&full).unwrap_or_else(|e| panic!("{path}: {e}")))
}

/// A whole number as the English prose writes it: `1,074,130`.
fn thousands(x: f64) -> String {
    let digits = format!("{:.0}", x.round());
    let mut out = String::new();
    for (i, c) in digits.chars().enumerate() {
        if i > 0 && (digits.len() - i) % 3 == 0 {
            out.push(',');
        }
        out.push(c);
    }
    out
}

/// A number as the Portuguese prose writes it: `0,3`, `5`.
fn pt(x: f64) -> String {
    format!("{x}").replace('.', ",")
}

fn limit(env: &Value, name: &str) -> f64 {
    env["layout"]["limits"]
        .as_array()
        .unwrap()
        .iter()
        .find(|l| l["name"] == name)
        .unwrap_or_else(|| panic!("{}: no limit {name}", env["id"]))["value"]
        .as_f64()
        .unwrap()
}

#[test]
fn the_readme_lessons_and_api_docs_quote_the_code() {
    use reforco::engine;
    use reforco::web::connections;
    let limits = Limits::default();
    let catalog = EnvCatalog::build().unwrap();
    let env = |id: &str| serde_json::to_value(catalog.get(id).unwrap()).unwrap();
    let (cartpole, reach, obstacles) = (env("CartPole-v1"), env("ReachGoal-v1"), env("ObstacleAvoid-v0"));
    let steps = |e: &Value| e["max_episode_steps"].as_u64().unwrap();
    let rays = obstacles["observation_space"]["shape"][0].as_u64().unwrap() - 5;
    let openapi = squash(reforco::web::openapi::document());
    let cartpole_policy = ActorCritic::zeros(4, ActionKind::Categorical { n: 2 });
    let step_flops = |p: Preset| flops::per_env_step(&cartpole_policy, &preset(p, "CartPole-v1"));
    let (course, tuned) = (step_flops(Preset::Course), step_flops(Preset::Tuned));

    let join_class = reforco::web::rate_limit::RateLimitSettings::default().join_class;
    let quotes: Vec<(&str, String)> = vec![
        // The README's settings and errors.
        (
            "README.md",
            format!(
                "| `--max-timesteps` | `REFORCO_MAX_TIMESTEPS` | `{}` |",
                limits.max_timesteps
            ),
        ),
        (
            "README.md",
            format!(
                "| `--max-jobs-per-owner` | `REFORCO_MAX_JOBS_PER_OWNER` | `{}` |",
                limits.max_active_per_owner
            ),
        ),
        (
            "README.md",
            format!("| `--max-queued` | `REFORCO_MAX_QUEUED` | `{}` |", limits.max_queued),
        ),
        (
            "README.md",
            format!(
                "| `--max-queued-per-class` | `REFORCO_MAX_QUEUED_PER_CLASS` | `{}` |",
                limits.max_queued_per_class
            ),
        ),
        // Students' code, out of the server's process.
        (
            "README.md",
            format!(
                "an address-space limit ({} MiB; {} MiB for a training job",
                reforco::sandbox::SCRIPT_MEMORY_BYTES >> 20,
                reforco::sandbox::TRAIN_MEMORY_BYTES >> 20
            ),
        ),
        (
            "README.md",
            format!(
                "a CPU-time limit ({} s for a check or an export; {} s for a training job",
                reforco::sandbox::TASK_CPU_SECONDS,
                reforco::sandbox::TRAIN_CPU_SECONDS
            ),
        ),
        (
            "README.md",
            format!(
                "A step of the script may take {} s",
                reforco::rl::script::Limits::default().step_seconds
            ),
        ),
        (
            "README.md",
            format!(
                "One class takes {} joins at once, then one every {} s",
                join_class.burst,
                (join_class.per / join_class.burst).as_secs()
            ),
        ),
        (
            "README.md",
            format!(
                "A class may hold {} waiting jobs (`--max-queued-per-class`)",
                limits.max_queued_per_class
            ),
        ),
        (
            "README.md",
            format!("{} wait in all (`--max-queued`)", limits.max_queued),
        ),
        (
            "README.md",
            format!(
                "a session ends on the server after {} days unused and {} days in all",
                reforco::store::SESSION_IDLE_DAYS,
                reforco::store::SESSION_MAX_AGE_DAYS
            ),
        ),
        (
            "README.md",
            format!(
                "the instructor token must have {} characters, {} of them different",
                reforco::web::configuration::MIN_INSTRUCTOR_TOKEN_CHARS,
                reforco::web::configuration::MIN_INSTRUCTOR_TOKEN_DISTINCT
            ),
        ),
        // The engine's bounds.
        (
            "README.md",
            format!("refuse one under {} KiB", reforco::engine::MIN_MAX_PAYLOAD >> 10),
        ),
        (
            "README.md",
            format!("(files up to {} MiB)", reforco::engine::MAX_FILE_BYTES >> 20),
        ),
        (
            "README.md",
            format!(
                "cannot deliver a message within {} s gives the job back",
                reforco::engine::DELIVERY_BOUND.as_secs()
            ),
        ),
        (
            "README.md",
            format!(
                "| `--max-connections` | `REFORCO_MAX_CONNECTIONS` | `{}` |",
                connections::DEFAULT_MAX_CONNECTIONS
            ),
        ),
        (
            "README.md",
            format!(
                "| `--max-connections-per-ip` | `REFORCO_MAX_CONNECTIONS_PER_IP` | `{}` |",
                connections::DEFAULT_MAX_CONNECTIONS_PER_IP
            ),
        ),
        (
            "README.md",
            format!(
                "| `--header-read-timeout` | `REFORCO_HEADER_READ_TIMEOUT` | `{}` |",
                connections::DEFAULT_HEADER_READ_TIMEOUT.as_secs()
            ),
        ),
        (
            "README.md",
            format!(
                "| `--keep-checkpoints` | `REFORCO_KEEP_CHECKPOINTS` | `{}` |",
                reforco::jobs::Retention::default().checkpoints_keep_last
            ),
        ),
        // The README's reliability section.
        (
            "README.md",
            format!(
                "a client has {} s to send a request's headers",
                connections::DEFAULT_HEADER_READ_TIMEOUT.as_secs()
            ),
        ),
        (
            "README.md",
            format!(
                "at most {} connections per address and {} in all",
                connections::DEFAULT_MAX_CONNECTIONS_PER_IP,
                connections::DEFAULT_MAX_CONNECTIONS
            ),
        ),
        (
            "README.md",
            format!(
                "an address holding fewer than {} connections still gets in on a further {} slots",
                connections::FEW,
                connections::OVERFLOW
            ),
        ),
        (
            "README.md",
            format!(
                "a viewer whose socket does not drain in {} s is dropped; quiet streams are pinged every {} s",
                reforco::web::routes::stream::WRITE_TIMEOUT.as_secs(),
                reforco::web::routes::stream::PING_INTERVAL.as_secs()
            ),
        ),
        (
            "README.md",
            format!(
                "a {} MiB reserve file is freed",
                reforco::store::DiskSettings::default().reserve_bytes >> 20
            ),
        ),
        (
            "README.md",
            format!(
                "job keeps its {} newest checkpoints plus those at 25/50/75 %",
                reforco::jobs::Retention::default().checkpoints_keep_last
            ),
        ),
        (
            "README.md",
            format!(
                "and its {} newest evaluations",
                reforco::jobs::Retention::default().evaluations_per_job
            ),
        ),
        (
            "README.md",
            format!(
                "env sessions close after {} minutes unused",
                reforco::web::sessions::IDLE.as_secs() / 60
            ),
        ),
        (
            "README.md",
            format!(
                "`limit_owner_jobs` | the owner already has {} jobs queued or running",
                limits.max_active_per_owner
            ),
        ),
        (
            "README.md",
            format!("`limit_pending_runs` | the owner's experiments already have {MAX_PENDING_RUNS} runs waiting"),
        ),
        (
            "README.md",
            format!(
                "`queue_full` | {} jobs are already waiting (`--max-queued`), or {} of your class's",
                limits.max_queued, limits.max_queued_per_class
            ),
        ),
        (
            "README.md",
            format!(
                "`job_too_large` | the rollout of `n_steps × n_envs` transitions would take over {} MiB",
                reforco::web::jobs_service::MAX_ROLLOUT_BYTES >> 20
            ),
        ),
        (
            "README.md",
            format!(
                "`limit_timesteps` | `total_timesteps` over the server's limit, {}",
                limits.max_timesteps
            ),
        ),
        (
            "README.md",
            format!(
                "`total_timesteps` {DEFAULT_TIMESTEPS}, at most {}",
                limits.max_timesteps
            ),
        ),
        (
            "README.md",
            "| `GET` | `/api/jobs` | `{\"jobs\": [...], \"next_before\"}`: the caller's jobs (the instructor's: everyone's, or `student=<id>`), newest first".into(),
        ),
        // When a script env's heap is collected.
        (
            "docs/scripting.md",
            format!(
                "collected between calls once it holds {} MiB (or twice what the last collection kept)",
                reforco::rl::script::COLLECT_AT >> 20
            ),
        ),
        // The scaling note's fault bounds.
        (
            "docs/scaling.md",
            format!(
                "| `ACK_WAIT` ({} s) + `TAKEOVER_GRACE` ({} s) |",
                engine::ACK_WAIT.as_secs(),
                engine::TAKEOVER_GRACE.as_secs_f64()
            ),
        ),
        (
            "docs/scaling.md",
            format!("with no heartbeat through for `FENCE` ({} s)", engine::FENCE.as_secs()),
        ),
        (
            "docs/scaling.md",
            format!(
                "It heartbeats every {}: \"in progress\"",
                match engine::HEARTBEAT.as_secs() {
                    1 => "second".to_string(),
                    n => format!("{n} seconds"),
                }
            ),
        ),
        // The performance note's counts.
        (
            "docs/performance.md",
            format!(
                "A forward pass of both networks costs {} flops per sample. - A backward pass costs {}. - Adam touches {} parameters, so one Adam step costs {} flops.",
                thousands(flops::act(&cartpole_policy) as f64),
                thousands(flops::minibatch_backward(&cartpole_policy) as f64),
                thousands(cartpole_policy.params().len() as f64),
                thousands(flops::adam_step(&cartpole_policy) as f64),
            ),
        ),
        (
            "docs/performance.md",
            format!(
                "| **total** | **{}** | **{}** |",
                thousands(course.total()),
                thousands(tuned.total())
            ),
        ),
        (
            "docs/performance.md",
            format!("below `GEMM_BATCH` = {GEMM_BATCH} rows"),
        ),
        // The lessons.
        (
            "lessons/08-troubleshooting.md",
            format!(
                "cada pessoa pode ter até {} treinos na fila ou rodando",
                limits.max_active_per_owner
            ),
        ),
        (
            "lessons/00-playground.md",
            format!("o episódio é cortado em {} passos", steps(&cartpole)),
        ),
        (
            "lessons/02-instalacao-e-primeiro-codigo.md",
            format!("ou {} passos |", steps(&cartpole)),
        ),
        (
            "lessons/02-instalacao-e-primeiro-codigo.md",
            format!(
                "haste inclinada mais de {}°",
                limit(&cartpole, "theta_threshold").to_degrees().round()
            ),
        ),
        (
            "lessons/00-playground.md",
            format!(
                "a menos de {} m do objetivo (a estrela) em até {} passos",
                pt(limit(&reach, "goal_radius")),
                steps(&reach)
            ),
        ),
        (
            "lessons/03-ambiente-gym-personalizado.md",
            format!(
                "limite de {} passos e raio de {} m",
                steps(&reach),
                pt(limit(&reach, "goal_radius"))
            ),
        ),
        (
            "lessons/05-integracao-com-ros-2.md",
            format!("o LIDAR tem {rays} raios em 360°"),
        ),
        (
            "lessons/05-integracao-com-ros-2.md",
            format!("`range_max = {}` m", pt(limit(&obstacles, "range_max"))),
        ),
        (
            "lessons/07-mini-projeto-desvio-de-obstaculos.md",
            format!(
                "| obstáculos | de {} a {},",
                limit(&obstacles, "min_obstacles"),
                limit(&obstacles, "max_obstacles")
            ),
        ),
        (
            "lessons/07-mini-projeto-desvio-de-obstaculos.md",
            format!("| LIDAR | {rays} raios em 360°"),
        ),
        (
            "lessons/07-mini-projeto-desvio-de-obstaculos.md",
            format!("os episódios aqui vão até {} passos", steps(&obstacles)),
        ),
    ];
    let mut missing = Vec::new();
    for (path, quote) in &quotes {
        if !read(path).contains(&squash(quote)) {
            missing.push(format!("{path}: \"{quote}\""));
        }
    }
    // The API's own document states its limits as schema ranges made from the constants (its unit tests
    // check them), and its prose names them without numbers: a quoted number there is a copy to go stale.
    for stale in [
        format!("{} by default", limits.max_timesteps),
        format!("({} jobs waiting)", limits.max_queued),
    ] {
        if openapi.contains(&stale) {
            missing.push(format!("the OpenAPI document quotes a limit: \"{stale}\""));
        }
    }
    assert!(
        missing.is_empty(),
        "prose that no longer says what the code does:\n{}",
        missing.join("\n")
    );

    // And nothing says the newest-first list is oldest first.
    let readme = read("README.md");
    assert!(
        !readme.contains("`/api/jobs` | Every job, oldest first"),
        "the jobs list is newest first"
    );
}

/// The pages keep no copy of what an env is: no env id, and none of the numbers the layouts
/// serve, written in `static/`'s code (comments may name envs, as examples).
#[test]
fn static_holds_no_env_layout_or_limit() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("static");
    let mut found = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("js") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        for (n, line) in text.lines().enumerate() {
            let code = line.split("//").next().unwrap_or("");
            let code = code.trim_start();
            if code.starts_with('*') || code.starts_with("/*") {
                continue; // a doc comment
            }
            for needle in [
                "CartPole-v",
                "ReachGoal-v",
                "ObstacleAvoid-v",
                "startsWith('CartPole",
                "startsWith('ReachGoal",
                "2.4",
                "2,4",
                "12 * Math.PI",
                "MAX_LINEAR",
                "MAX_ANGULAR",
                "÷ 5",
                "0,5·a0",
                "1,0·a1",
                "dt = 0,1",
            ] {
                if code.contains(needle) {
                    found.push(format!(
                        "{}:{}: {needle}: {}",
                        path.file_name().unwrap().to_string_lossy(),
                        n + 1,
                        line.trim()
                    ));
                }
            }
        }
    }
    assert!(
        found.is_empty(),
        "static/ keeps its own copy of an env:\n{}",
        found.join("\n")
    );
}
