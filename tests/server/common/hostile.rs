//! The worst scripts a curious class sends, and one hostile student's round through every use of
//! a script (the check, the env list, the stepper, the export, training): shared by the test
//! (`tests/server/sandbox.rs`) and the reliability benchmark's `hostile` phase.

use serde_json::{json, Value};

const ROBO: &str = include_str!("../../../lessons/scripts/robo_alcanca_objetivo.py");

/// The ten hostile bodies (indented as a function's), with the limit each may be told it passed
/// (a `ScriptError` code).
pub const HOSTILE: [(&str, &str, &[&str]); 10] = [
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
    // The crash loop of old: a job whose env grows as it is built.
    ("inicio", "l = [0] * 100000\n    l *= 100000", &["memory", "sequence"]),
];

/// The module's 3.2 env with `body` run where `place` says: `reset` (checked, stepped, trained),
/// `__init__` (the env list builds it), or anything else for the module's top level (the export
/// compiles it).
pub fn source(body: &str, place: &str) -> String {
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

/// Whether a message says which limit the code passed.
pub fn names_a_limit(message: &str) -> bool {
    ["memória", "limite", "demorou", "passos", "aninhadas", "CPU"]
        .iter()
        .any(|w| message.contains(w))
}

/// A student's error (`ScriptError`) whose code is one of `codes` and whose message names the limit.
fn named(error: &Value, codes: &[&str]) -> Result<(), String> {
    let code = error["code"].as_str().unwrap_or("");
    let message = error["message"].as_str().unwrap_or("");
    if codes.contains(&code) && names_a_limit(message) {
        Ok(())
    } else {
        Err(format!("{code} (allowed {codes:?}): {error}"))
    }
}

/// What one hostile student's round answered: each use (`Ok` when it failed with its limit named)
/// and the training job, when one was accepted.
pub struct Attack {
    pub name: &'static str,
    pub uses: Vec<(&'static str, Result<(), String>)>,
    pub job: Option<i64>,
}

async fn send(request: reqwest::RequestBuilder) -> (u16, Value) {
    let r = request.send().await.unwrap();
    let status = r.status().as_u16();
    (status, r.json().await.unwrap_or(Value::Null))
}

/// Hostile case `i` sent by `client` (a signed-in student) through every use of a script.
pub async fn attack(client: &reqwest::Client, url: &str, i: usize) -> Attack {
    let (name, body, codes) = HOSTILE[i];
    let place = if name == "inicio" { "__init__" } else { "reset" };
    for (script, place) in [
        (name.to_string(), place),
        (format!("{name}_init"), "__init__"),
        (format!("{name}_topo"), "top"),
    ] {
        let (s, v) = send(client.post(format!("{url}/api/scripts")).json(&json!({
            "name": script, "kind": "env", "source": source(body, place)
        })))
        .await;
        assert_eq!(s, 201, "{v}");
    }
    let mut uses = Vec::new();
    let (s, check) = send(
        client
            .post(format!("{url}/api/scripts/{name}/versions/1/check"))
            .json(&json!({})),
    )
    .await;
    uses.push((
        "check",
        match (s, check["ok"].as_bool(), check["script_error"].is_null()) {
            (200, Some(false), false) => named(&check["script_error"], codes),
            // The child lived: the checker reports the failed call as a finding.
            (200, Some(false), true) if names_a_limit(check["text"].as_str().unwrap_or("")) => Ok(()),
            _ => Err(format!("{s}: {check}")),
        },
    ));
    let (s, envs) = send(client.get(format!("{url}/api/envs"))).await;
    let listed = envs["envs"]
        .as_array()
        .is_some_and(|e| e.iter().all(|e| e["id"] != format!("meu/{name}_init-v1")));
    uses.push((
        "list",
        if s == 200 && listed {
            Ok(())
        } else {
            Err(format!("{s}: {envs}"))
        },
    ));
    let (s, session) = send(
        client
            .post(format!("{url}/api/envs/meu%2F{name}-v1/sessions"))
            .json(&json!({"seed": 1})),
    )
    .await;
    uses.push((
        "session",
        if s == 422 {
            named(&session["error"]["script"], codes)
        } else {
            Err(format!("{s}: {session}"))
        },
    ));
    let (s, e) = send(client.get(format!("{url}/api/scripts/{name}_topo/versions/1/python"))).await;
    uses.push((
        "export",
        if s == 422 {
            named(&e["error"]["script"], codes)
        } else {
            Err(format!("{s}: {e}"))
        },
    ));
    // A job on an env whose __init__ grows is refused when it is created (its spaces are read
    // then); one whose reset grows is accepted and fails in its child.
    let (s, job) = send(client.post(format!("{url}/api/jobs")).json(&json!({
        "env": format!("meu/{name}-v1"), "hyperparameters": {"n_steps": 256}, "total_timesteps": 2048
    })))
    .await;
    let job = match s {
        201 => job["id"].as_i64(),
        422 => {
            uses.push(("job", named(&job["error"]["script"], codes)));
            None
        }
        _ => {
            uses.push(("job", Err(format!("{s}: {job}"))));
            None
        }
    };
    Attack { name, uses, job }
}

/// Whether a hostile job ended `failed` with its limit named (waits for its end).
pub async fn job_failed_with_a_limit(client: &reqwest::Client, url: &str, id: i64) -> Result<(), String> {
    let job = super::wait_status(client, url, id, &["finished", "failed", "stopped", "interrupted"]).await;
    if job["status"] == "failed" && names_a_limit(job["error"].as_str().unwrap_or("")) {
        Ok(())
    } else {
        Err(job.to_string())
    }
}
