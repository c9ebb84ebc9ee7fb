//! Students' scripted envs on the server: their ids (`meu/<name>-v<version>`), saving versions,
//! resolving an env id to what builds it, and running the env checker on a version.

use serde::Serialize;

use super::error::ApiError;
use super::jobs_service::JobsService;
use super::routes::envs::CheckView;
use crate::rl::env::check::check_env;
use crate::rl::env::{self, MakeOptions};
use crate::rl::script::{self, ScriptError, ScriptKind, ScriptSource};
use crate::store::ScriptVersion;

/// The namespace of students' env ids: each student sees only their own.
pub const NAMESPACE: &str = "meu/";
/// Longest script name.
pub const MAX_NAME: usize = 40;

/// The env id of version `version` of script `name`.
pub fn env_id(name: &str, version: u32) -> String {
    format!("{NAMESPACE}{name}-v{version}")
}

/// `meu/<name>-v<version>` split, if `id` is a script's env id.
pub fn parse_env_id(id: &str) -> Option<(&str, u32)> {
    let rest = id.strip_prefix(NAMESPACE)?;
    let (name, version) = rest.rsplit_once("-v")?;
    Some((name, version.parse().ok().filter(|v| *v >= 1)?))
}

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

/// Builds the env of `source` and runs the checker on it (blocking: call from a worker thread).
pub fn check(source: &ScriptSource) -> ScriptCheck {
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
        Err(err) => {
            let script_error = match err {
                env::EnvError::Script(s) => s,
                other => ScriptError::new("state", other.to_string()),
            };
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
    }
}
