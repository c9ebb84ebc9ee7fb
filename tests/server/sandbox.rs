//! Students' code runs in child processes: ten students each send a hostile script (memory that
//! grows by a factor in one builtin call or by doubling, nested comprehensions, deep recursion, an
//! endless loop, a slow step) through the check, the env list, the stepper, training and the
//! export, while twenty classmates train CartPole and read lessons. The server's memory stays
//! under its bound, no classmate's request fails, their jobs finish, each hostile use fails with
//! its own message naming the limit, and a restart afterwards resumes none of the hostile jobs.

use std::time::{Duration, Instant};

use crate::common;

use common::spawn;
use serde_json::{json, Value};

const ROBO: &str = include_str!("../../lessons/scripts/robo_alcanca_objetivo.py");

/// What the README's reliability section states the server's resident memory stays under while a
/// class runs hostile scripts.
const SERVER_RSS_BOUND: u64 = 1 << 30;

/// The ten hostile bodies (indented as a function's), with the limit each must be told it passed
/// (a `ScriptError` code).
const HOSTILE: [(&str, &str, &[&str]); 10] = [
    (
        "multiplica",
        "l = [0] * 100000\n    l *= 100000",
        &["memory", "sequence"],
    ),
    (
        "substitui",
        "s = \"a\" * 100000\n    s = s.replace(\"a\", s)",
        &["memory", "sequence"],
    ),
    (
        "junta",
        "s = \"a\" * 100000\n    s = \",\".join([s] * 100000)",
        &["memory", "sequence"],
    ),
    (
        "formata",
        "s = \"ab\"\n    for i in range(64):\n        s = \"%s%s\" % (s, s)",
        &["memory", "sequence"],
    ),
    (
        "estende",
        "l = [1]\n    for i in range(64):\n        l.extend(l)",
        &["memory", "sequence"],
    ),
    (
        "compreensao",
        "l = [x * y for x in range(100000) for y in range(100000)]",
        &["ticks", "memory", "time"],
    ),
    ("recursao", "r = fundo(0)", &["recursion"]),
    (
        "laco",
        "for i in range(100000):\n        for j in range(100000):\n            pass",
        &["ticks", "time"],
    ),
    (
        "lento",
        "t = \"x\" * 90000\n    for i in range(20000):\n        u = t.find(\"xz\")",
        &["time"],
    ),
    ("inicio", "l = [0] * 100000\n    l *= 100000", &["memory", "sequence"]),
];

/// ROBO with `body` run where `place` says: `reset` (checked, stepped, trained), `__init__` (the
/// env list builds it), or the module's top level (the export compiles it).
fn hostile(body: &str, place: &str) -> String {
    let grow = format!("def cresce():\n    {body}\n    return 0\n\n\ndef fundo(n):\n    return fundo(n + 1)\n\n\n");
    match place {
        "reset" => format!(
            "{grow}{}",
            ROBO.replacen(
                "    self.steps = 0\n\n    return",
                "    self.steps = cresce()\n\n    return",
                1
            )
        ),
        "__init__" => format!(
            "{grow}{}",
            ROBO.replacen("    self.steps = 0\n", "    self.steps = cresce()\n", 1)
        ),
        _ => format!("{grow}_x = cresce()\n\n{ROBO}"),
    }
}

fn rss_bytes() -> u64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap();
    let kb: u64 = status
        .lines()
        .find_map(|l| l.strip_prefix("VmRSS:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
        .unwrap();
    kb << 10
}

/// Whether a message says which limit the code passed.
fn names_a_limit(message: &str) -> bool {
    ["memória", "limite", "demorou", "passos", "aninhadas", "CPU"]
        .iter()
        .any(|w| message.contains(w))
}

/// A student's error (`ScriptError`) whose code is one of `codes` and whose message names the limit.
fn assert_named(what: &str, error: &Value, codes: &[&str]) {
    let code = error["code"].as_str().unwrap_or("");
    assert!(codes.contains(&code), "{what}: {code} not in {codes:?}: {error}");
    let message = error["message"].as_str().unwrap();
    assert!(names_a_limit(message), "{what}: {message}");
}

#[tokio::test(flavor = "multi_thread")]
async fn a_class_with_hostile_scripts_keeps_training_and_reading() {
    let app = spawn(2, None).await;
    let slugs: Vec<String> = std::fs::read_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/lessons"))
        .unwrap()
        .filter_map(|e| e.unwrap().file_name().to_str()?.strip_suffix(".md").map(str::to_string))
        .collect();
    assert!(slugs.len() >= 10, "{slugs:?}");

    // Twenty classmates: a CartPole job each, then lessons read over and over until the hostile
    // ten are done.
    let mut good_jobs = Vec::new();
    for i in 0..20 {
        good_jobs.push(app.create(common::small(10_000), &format!("colega{i}")).await);
    }
    let done = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
    let peak = std::sync::Arc::new(std::sync::atomic::AtomicU64::new(0));
    let mut readers = Vec::new();
    for i in 0..20 {
        let (client, url, slugs, done, peak) = (
            app.client_as(&format!("colega{i}")).await,
            app.url.clone(),
            slugs.clone(),
            done.clone(),
            peak.clone(),
        );
        readers.push(tokio::spawn(async move {
            let mut reads = 0u32;
            let mut k = i;
            while !done.load(std::sync::atomic::Ordering::SeqCst) {
                let path = format!("/lessons/{}", slugs[k % slugs.len()]);
                let r = client.get(format!("{url}{path}")).send().await.unwrap();
                assert_eq!(r.status(), 200, "{path}");
                let r = client.get(format!("{url}/api/envs")).send().await.unwrap();
                assert_eq!(r.status(), 200);
                peak.fetch_max(rss_bytes(), std::sync::atomic::Ordering::SeqCst);
                reads += 1;
                k += 1;
                tokio::time::sleep(Duration::from_millis(20)).await;
            }
            reads
        }));
    }

    let mut hostile_jobs = Vec::new();
    for (i, (name, body, codes)) in HOSTILE.iter().enumerate() {
        let who = format!("hostil{i}");
        let place = if *name == "inicio" { "__init__" } else { "reset" };
        for (script, source) in [
            (name.to_string(), hostile(body, place)),
            (format!("{name}_init"), hostile(body, "__init__")),
            (format!("{name}_topo"), hostile(body, "top")),
        ] {
            let (s, v) = app
                .post(
                    "/api/scripts",
                    json!({"name": script, "kind": "env", "source": source}),
                    &who,
                )
                .await;
            assert_eq!(s, 201, "{v}");
        }
        // The check.
        let (s, check) = app
            .post(&format!("/api/scripts/{name}/versions/1/check"), json!({}), &who)
            .await;
        assert_eq!(s, 200, "{check}");
        assert_eq!(check["ok"], false, "{name}: {check}");
        if check["script_error"].is_null() {
            // The child lived: the checker reports the failed call as a finding.
            assert!(names_a_limit(check["text"].as_str().unwrap()), "check {name}: {check}");
        } else {
            assert_named(&format!("check {name}"), &check["script_error"], codes);
        }
        // The env list: it answers, without the envs that do not build.
        let (s, envs) = app.get_as("/api/envs", &who).await;
        assert_eq!(s, 200, "{envs}");
        assert!(
            envs["envs"]
                .as_array()
                .unwrap()
                .iter()
                .all(|e| e["id"] != format!("meu/{name}_init-v1")),
            "{envs}"
        );
        // The stepper.
        let (s, session) = app
            .post(&format!("/api/envs/meu%2F{name}-v1/sessions"), json!({"seed": 1}), &who)
            .await;
        assert_eq!(s, 422, "{name}: {session}");
        assert_named(&format!("session {name}"), &session["error"]["script"], codes);
        // The export compiles the top level.
        let r = app
            .client_as(&who)
            .await
            .get(format!("{}/api/scripts/{name}_topo/versions/1/python", app.url))
            .send()
            .await
            .unwrap();
        assert_eq!(r.status(), 422, "{name}");
        let e: Value = r.json().await.unwrap();
        assert_named(&format!("export {name}"), &e["error"]["script"], codes);
        // Training. A job on an env whose __init__ grows is refused when it is created; one whose
        // reset grows fails in its child.
        let (s, job) = app
            .post(
                "/api/jobs",
                json!({"env": format!("meu/{name}-v1"), "hyperparameters": {"n_steps": 256}, "total_timesteps": 2048}),
                &who,
            )
            .await;
        match s {
            201 => hostile_jobs.push((*name, *codes, job["id"].as_i64().unwrap())),
            _ => {
                assert_eq!(s, 422, "{name}: {job}");
                assert_named(&format!("job {name}"), &job["error"]["script"], codes);
            }
        }
    }
    assert!(
        hostile_jobs.len() >= 8,
        "the jobs whose reset grows are accepted: {hostile_jobs:?}"
    );
    for (name, _codes, id) in &hostile_jobs {
        let job = app.wait_status(*id, &["finished", "failed"]).await;
        assert_eq!(job["status"], "failed", "{name}: {job}");
        assert!(names_a_limit(job["error"].as_str().unwrap()), "{name}: {job}");
    }
    let started = Instant::now();
    for id in &good_jobs {
        let job = app.wait_status(*id, &["finished", "failed"]).await;
        assert_eq!(job["status"], "finished", "{job}");
    }
    done.store(true, std::sync::atomic::Ordering::SeqCst);
    let mut reads = 0;
    for r in readers {
        reads += r.await.expect("no classmate's request failed");
    }
    assert!(reads > 20, "the classmates read lessons throughout: {reads}");
    let peak = peak.load(std::sync::atomic::Ordering::SeqCst);
    assert!(peak < SERVER_RSS_BOUND, "the server's RSS peaked at {} MiB", peak >> 20);
    println!(
        "hostile class: server RSS peak {} MiB, {reads} lesson reads, classmates' jobs done {:.1} s after the hostile ones",
        peak >> 20,
        started.elapsed().as_secs_f64()
    );

    // A restart starts cleanly and resumes none of the hostile jobs.
    let dir = app.shutdown().await;
    let again = spawn(2, Some(dir)).await;
    let (s, _) = again.get("/healthz").await;
    assert_eq!(s, 200);
    for (name, _, id) in &hostile_jobs {
        let (_, job) = again.get(&format!("/api/jobs/{id}")).await;
        assert_eq!(job["status"], "failed", "{name}: {job}");
    }
    again.shutdown().await;
}
