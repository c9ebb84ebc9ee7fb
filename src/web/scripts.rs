//! Students' scripted envs on the server: their ids (`meu/<name>-v<version>`), saving versions,
//! resolving an env id to what builds it, and running the env checker on a version.

use std::collections::{HashMap, HashSet};

use serde::{Deserialize, Serialize};
use serde_json::Value;

use super::error::ApiError;
use super::jobs_service::JobsService;
use super::routes::envs::{CheckView, EnvInfo, ScriptRef};
use crate::course::scripts::{env_id, parse_env_id};
use crate::rl::env::check::check_env;
use crate::rl::env::{self, MakeOptions};
use crate::rl::script::{self, ScriptError, ScriptKind, ScriptSource};
use crate::sandbox::{self, Role};
use crate::store::{JobFilter, ScriptVersion};

/// Longest script name.
pub const MAX_NAME: usize = 40;

/// A script name is an identifier: a letter, then letters, digits or `_`.
pub fn check_name(name: &str) -> Result<(), ApiError> {
    let ok = name.len() <= MAX_NAME
        && name.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
        && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    if ok {
        Ok(())
    } else {
        Err(ApiError::unprocessable(
            "invalid_script_name",
            format!(
                "o nome \"{name}\" não serve: use até {MAX_NAME} letras, dígitos ou _, começando por uma letra \
                 (por exemplo RoboAlcancaObjetivo)"
            ),
        )
        .with_field("name"))
    }
}

/// What builds version `v`.
pub fn source_of(v: &ScriptVersion) -> Result<ScriptSource, ApiError> {
    let kind = ScriptKind::parse(&v.kind).ok_or_else(|| ApiError::internal(format!("unknown kind {}", v.kind)))?;
    Ok(ScriptSource {
        env_id: env_id(&v.name, v.version),
        kind,
        source: v.source.clone(),
    })
}

/// The options that build `env_id` for `owner`: the registry's defaults for a built-in env, the
/// script for one of `owner`'s script env ids; `unknown_env` (404) otherwise, another student's
/// script included.
pub async fn make_options(jobs: &JobsService, owner: &str, env_id: &str) -> Result<MakeOptions, ApiError> {
    let Some((name, version)) = parse_env_id(env_id) else {
        env::spec(env_id)?;
        return Ok(MakeOptions::default());
    };
    let (owner, name) = (owner.to_string(), name.to_string());
    let found = jobs
        .with_store(move |s| s.script_version(&owner, &name, version))
        .await?;
    match found {
        Some(v) => Ok(MakeOptions::script(source_of(&v)?)),
        // `meu/` ids are never registered: the registry's own "unknown env" error, with the list.
        None => Err(env::spec(env_id).expect_err("script ids are not registered").into()),
    }
}

/// Descriptions of script versions already built, by [`described_key`]: a version never changes,
/// so its script runs (in a child) once to describe it, when it is saved, and never to list it.
static DESCRIBED: std::sync::LazyLock<std::sync::Mutex<Descriptions>> = std::sync::LazyLock::new(Default::default);

/// What each script version built to, or why it did not.
type Descriptions = HashMap<[u8; 32], Result<EnvInfo, env::EnvError>>;

/// Descriptions kept before the oldest are dropped (a student's versions are bounded by their quota).
const DESCRIBED_LIMIT: usize = 10_000;

fn described_key(source: &ScriptSource) -> [u8; 32] {
    use sha2::{Digest, Sha256};
    let mut h = Sha256::new();
    for part in [source.env_id.as_str(), source.kind.as_str(), source.source.as_str()] {
        h.update((part.len() as u64).to_le_bytes());
        h.update(part.as_bytes());
    }
    h.finalize().into()
}

/// The env a script builds, as `GET /api/envs` shows it, or why it does not build. Blocking: the
/// first time, compiles the script and runs its `__init__` in an env child; then from memory.
pub fn describe(source: ScriptSource) -> Result<EnvInfo, env::EnvError> {
    let key = described_key(&source);
    if let Some(known) = DESCRIBED.lock().expect("described lock").get(&key) {
        return known.clone();
    }
    let info = info_of(source);
    // A child that could not start, or died of something else than a limit, may say nothing of the
    // script: not kept, so it is asked again.
    if !matches!(&info, Err(env::EnvError::Script(e)) if e.code == "crashed") {
        let mut described = DESCRIBED.lock().expect("described lock");
        if described.len() >= DESCRIBED_LIMIT {
            described.clear();
        }
        described.insert(key, info.clone());
    }
    info
}

fn info_of(source: ScriptSource) -> Result<EnvInfo, env::EnvError> {
    let (name, version) = parse_env_id(&source.env_id).ok_or_else(|| env::spec(&source.env_id).unwrap_err())?;
    let script = ScriptRef {
        name: name.to_string(),
        version,
        kind: source.kind,
    };
    let env = env::make(&source.env_id, &MakeOptions::script(source.clone()))?;
    let steps = env.max_episode_steps().unwrap_or(script::DEFAULT_MAX_EPISODE_STEPS);
    let what = match source.kind.base_env() {
        None => "um ambiente inteiro".to_string(),
        Some(base) => format!("a sua observação e recompensa sobre o robô do {base}"),
    };
    let description = format!("O seu {name}, versão {version}: {what}, escrito no editor.");
    Ok(EnvInfo::of(
        source.env_id.into(),
        description.into(),
        env.as_ref(),
        steps,
        None,
        Some(script),
    ))
}

/// `owner`'s script envs for their env list: the newest version of each script, and every version
/// they trained on, that builds (the others' checks say why not); by name and version.
pub async fn env_infos(jobs: &JobsService, owner: &str) -> Result<Vec<EnvInfo>, ApiError> {
    let o = owner.to_string();
    let (versions, trained) = jobs
        .with_store(move |s| {
            let trained: HashSet<String> = s
                .list_jobs(&JobFilter::owner(&o))?
                .into_iter()
                .map(|j| j.env_id)
                .collect();
            Ok((s.script_versions(&o, None)?, trained))
        })
        .await?;
    let listed: Vec<ScriptSource> = versions
        .iter()
        .enumerate()
        .filter(|(i, v)| {
            let newest = versions.get(i + 1).is_none_or(|next| next.name != v.name);
            newest || trained.contains(&env_id(&v.name, v.version))
        })
        .filter_map(|(_, v)| source_of(v).ok())
        .collect();
    tokio::task::spawn_blocking(move || listed.into_iter().filter_map(|s| describe(s).ok()).collect())
        .await
        .map_err(ApiError::internal)
}

/// `owner`'s script env `id`, as `GET /api/envs/{id}` shows it: `unknown_env` (404) when it is
/// not theirs, `script_error` (422) when it does not build.
pub async fn env_info(jobs: &JobsService, owner: &str, id: &str) -> Result<EnvInfo, ApiError> {
    let source = make_options(jobs, owner, id)
        .await?
        .script
        .ok_or_else(|| ApiError::internal("a script env id resolved to no script"))?;
    tokio::task::spawn_blocking(move || describe(source))
        .await
        .map_err(ApiError::internal)?
        .map_err(ApiError::from)
}

/// `check_env` on a script version: the report, or the error that kept the env from being built.
#[derive(Clone, Debug, Serialize, utoipa::ToSchema)]
pub struct ScriptCheck {
    /// Whether the env was built and no check found an error.
    pub ok: bool,
    #[serde(flatten)]
    pub report: CheckView,
    /// The script did not compile or its `__init__` failed: where.
    pub script_error: Option<ScriptError>,
    /// What the script printed during the check (its last lines).
    pub prints: Vec<String>,
}

/// What a task child does: one of these, then it ends.
#[derive(Serialize, Deserialize)]
enum Task {
    Check(ScriptSource),
    Export(ScriptSource),
}

#[derive(Serialize, Deserialize)]
enum TaskReply {
    /// A [`ScriptCheck`], and whether it passed.
    Checked {
        ok: bool,
        report: Value,
    },
    Exported(Result<(String, String), ScriptError>),
}

/// `check_env` on `source`, in a task child: whether it passed, and the [`ScriptCheck`]. A child
/// that passed a limit is the check's `script_error`. Blocking: call from a worker thread.
pub fn check(source: &ScriptSource) -> (bool, Value) {
    let failed = |e: ScriptError| {
        let report = serde_json::to_value(failed_check(source, e)).expect("a check serialises");
        (false, report)
    };
    match sandbox::one_shot(Role::Task, &Task::Check(source.clone())) {
        Ok(TaskReply::Checked { ok, report }) => (ok, report),
        Ok(TaskReply::Exported(_)) => failed(ScriptError::new("internal", "resposta trocada do processo do código")),
        Err(died) => failed(died.into()),
    }
}

/// "Baixar como Python", in a task child (compiling runs the script's top level). Blocking.
pub fn export(source: &ScriptSource) -> Result<(String, String), ScriptError> {
    match sandbox::one_shot(Role::Task, &Task::Export(source.clone())) {
        Ok(TaskReply::Exported(result)) => result,
        Ok(TaskReply::Checked { .. }) => Err(ScriptError::new("internal", "resposta trocada do processo do código")),
        Err(died) => Err(died.into()),
    }
}

/// A task child: reads its one task, answers, ends.
pub fn serve_task() -> std::io::Result<()> {
    sandbox::child::enter(&[]);
    let mut line = String::new();
    std::io::stdin().read_line(&mut line)?;
    let Ok(task) = serde_json::from_str::<Task>(&line) else {
        return Ok(());
    };
    let reply = match task {
        Task::Check(source) => {
            let c = check_here(&source);
            TaskReply::Checked {
                ok: c.ok,
                report: serde_json::to_value(c).map_err(std::io::Error::other)?,
            }
        }
        Task::Export(source) => TaskReply::Exported(script::export::export(&source)),
    };
    let mut out = std::io::stdout().lock();
    serde_json::to_writer(&mut out, &reply)?;
    std::io::Write::write_all(&mut out, b"\n")?;
    std::io::Write::flush(&mut out)
}

/// Builds the env of `source` and runs the checker on it, in this process (a task child's).
fn check_here(source: &ScriptSource) -> ScriptCheck {
    match script::make_env(source) {
        Ok(mut e) => {
            let report = check_env(e.as_mut());
            ScriptCheck {
                ok: report.is_ok(),
                report: report.into(),
                script_error: None,
                prints: e.prints(),
            }
        }
        Err(err) => failed_check(
            source,
            match err {
                env::EnvError::Script(s) => s,
                other => ScriptError::new("state", other.to_string()),
            },
        ),
    }
}

/// The check of an env that could not be built: `script_error` says why.
fn failed_check(source: &ScriptSource, script_error: ScriptError) -> ScriptCheck {
    ScriptCheck {
        ok: false,
        report: CheckView {
            env_id: source.env_id.clone(),
            errors: Vec::new(),
            warnings: Vec::new(),
            passed: Vec::new(),
            text: format!(
                "Verificação do ambiente {} (check_env)\n❌ {}",
                source.env_id,
                script_error.text()
            ),
        },
        script_error: Some(script_error),
        prints: Vec::new(),
    }
}
