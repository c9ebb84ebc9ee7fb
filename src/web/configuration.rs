//! The server's settings: where it listens, where it keeps its data, how many jobs train at once.
//!
//! Each setting comes from a command-line flag, else from an environment variable, else from its
//! default (flag > env > default):
//!
//! | setting    | flag         | variable           | default                         |
//! |------------|--------------|--------------------|---------------------------------|
//! | `addr`     | `--addr`     | `REFORCO_ADDR`     | `127.0.0.1:8080`                |
//! | `data_dir` | `--data-dir` | `REFORCO_DATA_DIR` | `./data`                        |
//! | `workers`  | `--workers`  | `REFORCO_WORKERS`  | the number of cores             |
//! | `limits.max_timesteps` | `--max-timesteps` | `REFORCO_MAX_TIMESTEPS` | 2,000,000 steps per job |
//! | `limits.max_active_per_owner` | `--max-jobs-per-owner` | `REFORCO_MAX_JOBS_PER_OWNER` | 4 queued or running (an experiment of Part 6 runs 4) |
//! | `limits.max_queued` | `--max-queued` | `REFORCO_MAX_QUEUED` | 400 waiting, over all classes |
//! | `limits.max_queued_per_class` | `--max-queued-per-class` | `REFORCO_MAX_QUEUED_PER_CLASS` | 100 waiting per class, past which only a student with nothing queued or running may queue (one job) |
//! | `public_url` | `--public-url` | `REFORCO_PUBLIC_URL` | none: links use the request's `Host` |
//! | `instructor_token` | `--instructor-token` | `REFORCO_INSTRUCTOR_TOKEN` | none: one is made at the first start and printed once |
//! | `dev_user_header` | `--dev-user-header` | `REFORCO_DEV_USER_HEADER` | off: `X-Reforco-User` is ignored |
//! | `resume_on_start` | `--no-resume-on-start` | `REFORCO_NO_RESUME_ON_START` | on: jobs a crash or a clean stop interrupted resume by themselves, in their old order |
//! | `connections.max_total` | `--max-connections` | `REFORCO_MAX_CONNECTIONS` | 4096 open connections (fewer if the descriptor limit is lower) |
//! | `connections.max_per_ip` | `--max-connections-per-ip` | `REFORCO_MAX_CONNECTIONS_PER_IP` | 512 from one address |
//! | `connections.header_read_timeout` | `--header-read-timeout` | `REFORCO_HEADER_READ_TIMEOUT` | 10 s to send headers, or idle |
//! | `retention.checkpoints_keep_last` | `--keep-checkpoints` | `REFORCO_KEEP_CHECKPOINTS` | the newest 3, plus milestones at 25/50/75 % |
//! | `engine` | `--engine` | `REFORCO_ENGINE` | none: jobs train in this process; `nats://host:4222` hands them to `reforco worker`s |
//!
//! An environment variable that is set but empty counts as unset.

use std::net::SocketAddr;
use std::path::PathBuf;

use std::time::Duration;

use super::connections::ConnectionLimits;
use super::rate_limit::RateLimitSettings;
use crate::jobs::{Limits, Retention};
use crate::store::DiskSettings;

/// The address the server listens on when none is given.
pub const DEFAULT_ADDR: &str = "127.0.0.1:8080";
/// The data directory when none is given (relative to the working directory).
pub const DEFAULT_DATA_DIR: &str = "data";

pub const ENV_ADDR: &str = "REFORCO_ADDR";
pub const ENV_DATA_DIR: &str = "REFORCO_DATA_DIR";
pub const ENV_WORKERS: &str = "REFORCO_WORKERS";
pub const ENV_MAX_TIMESTEPS: &str = "REFORCO_MAX_TIMESTEPS";
pub const ENV_MAX_JOBS_PER_OWNER: &str = "REFORCO_MAX_JOBS_PER_OWNER";
pub const ENV_MAX_QUEUED: &str = "REFORCO_MAX_QUEUED";
pub const ENV_MAX_QUEUED_PER_CLASS: &str = "REFORCO_MAX_QUEUED_PER_CLASS";
pub const ENV_PUBLIC_URL: &str = "REFORCO_PUBLIC_URL";
pub const ENV_INSTRUCTOR_TOKEN: &str = "REFORCO_INSTRUCTOR_TOKEN";
pub const ENV_DEV_USER_HEADER: &str = "REFORCO_DEV_USER_HEADER";
pub const ENV_NO_RESUME_ON_START: &str = "REFORCO_NO_RESUME_ON_START";
pub const ENV_MAX_CONNECTIONS: &str = "REFORCO_MAX_CONNECTIONS";
pub const ENV_MAX_CONNECTIONS_PER_IP: &str = "REFORCO_MAX_CONNECTIONS_PER_IP";
pub const ENV_HEADER_READ_TIMEOUT: &str = "REFORCO_HEADER_READ_TIMEOUT";
pub const ENV_KEEP_CHECKPOINTS: &str = "REFORCO_KEEP_CHECKPOINTS";
pub const ENV_ENGINE: &str = "REFORCO_ENGINE";

/// The resolved settings of one server.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Settings {
    /// Address to bind; port 0 picks a free port (tests do this).
    pub addr: SocketAddr,
    /// Directory of the database, models and checkpoints; created at start-up if missing.
    pub data_dir: PathBuf,
    /// Training jobs that run at once, each on its own thread (at least 1).
    pub workers: usize,
    /// What one job and one owner may ask for.
    pub limits: Limits,
    /// The URL students reach the server at (`https://…` makes cookies `Secure`); certificates'
    /// verification links start with it.
    pub public_url: Option<String>,
    /// The instructor's token; when `None`, the one stored (made and printed at the first start).
    pub instructor_token: Option<String>,
    /// Development only: `X-Reforco-User: <name>` acts as the student of that name in the default
    /// class, made on first use, with no sign-in.
    pub dev_user_header: bool,
    /// At start-up, the jobs that were running or queued when the server stopped go back in the
    /// queue by themselves, in their old order, from their last checkpoint.
    pub resume_on_start: bool,
    /// How many connections the server holds, from one address and in all, and for how long a silent one.
    pub connections: ConnectionLimits,
    /// How often one address may join and one student may create jobs, evaluate and grade.
    pub rate_limits: RateLimitSettings,
    /// The free space new jobs need, and the reserve freed on a full disk.
    pub disk: DiskSettings,
    /// How many checkpoints and evaluations each job keeps.
    pub retention: Retention,
    /// The distributed engine (NATS JetStream) that hands jobs to worker machines; `None`: jobs
    /// train in this process's pool of `workers` threads.
    pub engine: Option<String>,
    /// Who the web node is to the engine, and the engine's CA.
    pub engine_auth: crate::engine::EngineAuth,
    /// The program whose hidden `sandbox` command runs students' code in child processes: this
    /// binary when `None` (a test that runs the server in its own process names `reforco`).
    pub sandbox_program: Option<PathBuf>,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            addr: DEFAULT_ADDR.parse().expect("the default address parses"),
            data_dir: PathBuf::from(DEFAULT_DATA_DIR),
            workers: default_workers(),
            limits: Limits::default(),
            public_url: None,
            instructor_token: None,
            dev_user_header: false,
            resume_on_start: true,
            connections: ConnectionLimits::default(),
            rate_limits: RateLimitSettings::default(),
            disk: DiskSettings::default(),
            retention: Retention::default(),
            engine: None,
            engine_auth: Default::default(),
            sandbox_program: None,
        }
    }
}

/// The number of cores, or 1 when it cannot be told.
pub fn default_workers() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// The `serve` command's flags, as typed. Values stay strings here so that a bad flag and a bad
/// environment variable are reported the same way, in Portuguese, by [`Settings::from_sources`].
#[derive(clap::Args, Clone, Debug, Default, PartialEq, Eq)]
pub struct ServeArgs {
    /// Address to listen on, IP:port [env: REFORCO_ADDR] [default: 127.0.0.1:8080].
    #[arg(long, value_name = "IP:PORT")]
    pub addr: Option<String>,
    /// Directory for the database, models and checkpoints [env: REFORCO_DATA_DIR] [default: ./data].
    #[arg(long, value_name = "DIR")]
    pub data_dir: Option<PathBuf>,
    /// Training jobs run at once [env: REFORCO_WORKERS] [default: the number of cores].
    #[arg(long, value_name = "N")]
    pub workers: Option<String>,
    /// Largest total_timesteps of one job [env: REFORCO_MAX_TIMESTEPS] [default: 2000000].
    #[arg(long, value_name = "STEPS")]
    pub max_timesteps: Option<String>,
    /// Jobs one owner may have queued or running [env: REFORCO_MAX_JOBS_PER_OWNER] [default: 4].
    #[arg(long, value_name = "N")]
    pub max_jobs_per_owner: Option<String>,
    /// Jobs waiting in the queue, over all classes [env: REFORCO_MAX_QUEUED] [default: 400].
    #[arg(long, value_name = "N")]
    pub max_queued: Option<String>,
    /// Jobs one class may have waiting; past it only a student with nothing queued or running may
    /// queue one [env: REFORCO_MAX_QUEUED_PER_CLASS] [default: 100].
    #[arg(long, value_name = "N")]
    pub max_queued_per_class: Option<String>,
    /// The URL students open, e.g. https://rl.escola.br; https makes cookies Secure [env: REFORCO_PUBLIC_URL].
    #[arg(long, value_name = "URL")]
    pub public_url: Option<String>,
    /// The instructor's token [env: REFORCO_INSTRUCTOR_TOKEN] [default: made at the first start, printed once].
    #[arg(long, value_name = "TOKEN")]
    pub instructor_token: Option<String>,
    /// Development only: trust the X-Reforco-User header as the student's name [env: REFORCO_DEV_USER_HEADER=1].
    #[arg(long)]
    pub dev_user_header: bool,
    /// Leave the jobs a crash interrupted `interrupted`, to be resumed by hand [env: REFORCO_NO_RESUME_ON_START=1].
    #[arg(long)]
    pub no_resume_on_start: bool,
    /// Open connections in all [env: REFORCO_MAX_CONNECTIONS] [default: 4096, or what the descriptor limit allows].
    #[arg(long, value_name = "N")]
    pub max_connections: Option<String>,
    /// Open connections from one IP address [env: REFORCO_MAX_CONNECTIONS_PER_IP] [default: 512].
    #[arg(long, value_name = "N")]
    pub max_connections_per_ip: Option<String>,
    /// Seconds a client has to send a request's headers, or may stay idle [env: REFORCO_HEADER_READ_TIMEOUT] [default: 10].
    #[arg(long, value_name = "SECONDS")]
    pub header_read_timeout: Option<String>,
    /// Newest checkpoints kept per job, besides its milestones at 25/50/75 % [env: REFORCO_KEEP_CHECKPOINTS] [default: 3].
    #[arg(long, value_name = "N")]
    pub keep_checkpoints: Option<String>,
    /// Train on worker machines through this NATS JetStream server, e.g. nats://10.0.0.5:4222 [env: REFORCO_ENGINE] [default: none, train here].
    #[arg(long, value_name = "URL")]
    pub engine: Option<String>,
    #[command(flatten)]
    pub engine_auth: crate::engine::EngineAuthArgs,
}

/// A setting whose value could not be read, worded for the terminal.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("valor inválido para {source_name}: \"{value}\"; {expected}")]
pub struct ConfigurationError {
    /// The flag (`--addr`) or the environment variable (`REFORCO_ADDR`) that held the value.
    pub source_name: String,
    pub value: String,
    pub expected: String,
}

impl Settings {
    /// Reads the settings from the process's environment variables under `flags`.
    pub fn from_env(flags: &ServeArgs) -> Result<Self, ConfigurationError> {
        Self::from_sources(flags, |name| std::env::var(name).ok())
    }

    /// Resolves each setting as flag > `env(name)` > default. `env` looks a variable up by name;
    /// tests pass a closure over a map instead of touching the process's environment.
    pub fn from_sources(flags: &ServeArgs, env: impl Fn(&str) -> Option<String>) -> Result<Self, ConfigurationError> {
        let env = |name: &str| env(name).filter(|v| !v.trim().is_empty());
        let defaults = Settings::default();

        let addr = match (&flags.addr, env(ENV_ADDR)) {
            (Some(v), _) => parse_addr("--addr", v)?,
            (None, Some(v)) => parse_addr(ENV_ADDR, &v)?,
            (None, None) => defaults.addr,
        };
        let data_dir = match (&flags.data_dir, env(ENV_DATA_DIR)) {
            (Some(v), _) => v.clone(),
            (None, Some(v)) => PathBuf::from(v),
            (None, None) => defaults.data_dir,
        };
        let workers = resolve(
            &flags.workers,
            "--workers",
            env,
            ENV_WORKERS,
            defaults.workers,
            parse_workers,
        )?;
        let limits = Limits {
            max_timesteps: resolve(
                &flags.max_timesteps,
                "--max-timesteps",
                env,
                ENV_MAX_TIMESTEPS,
                defaults.limits.max_timesteps,
                |src, v| parse_count(src, v, "passos por treino, por exemplo 2000000"),
            )?,
            max_active_per_owner: resolve(
                &flags.max_jobs_per_owner,
                "--max-jobs-per-owner",
                env,
                ENV_MAX_JOBS_PER_OWNER,
                defaults.limits.max_active_per_owner,
                |src, v| parse_count(src, v, "treinos na fila ou rodando por pessoa, por exemplo 3"),
            )?,
            max_queued: resolve(
                &flags.max_queued,
                "--max-queued",
                env,
                ENV_MAX_QUEUED,
                defaults.limits.max_queued,
                |src, v| parse_count(src, v, "treinos esperando na fila, por exemplo 400"),
            )?,
            max_queued_per_class: resolve(
                &flags.max_queued_per_class,
                "--max-queued-per-class",
                env,
                ENV_MAX_QUEUED_PER_CLASS,
                defaults.limits.max_queued_per_class,
                |src, v| parse_count(src, v, "treinos esperando na fila de uma turma, por exemplo 100"),
            )?,
        };
        let public_url = match (&flags.public_url, env(ENV_PUBLIC_URL)) {
            (Some(v), _) => Some(parse_public_url("--public-url", v)?),
            (None, Some(v)) => Some(parse_public_url(ENV_PUBLIC_URL, &v)?),
            (None, None) => None,
        };
        let instructor_token = match (&flags.instructor_token, env(ENV_INSTRUCTOR_TOKEN)) {
            (Some(v), _) => Some(parse_token("--instructor-token", v)?),
            (None, Some(v)) => Some(parse_token(ENV_INSTRUCTOR_TOKEN, &v)?),
            (None, None) => None,
        };
        let dev_user_header = flags.dev_user_header
            || match env(ENV_DEV_USER_HEADER) {
                Some(v) => parse_flag(ENV_DEV_USER_HEADER, &v)?,
                None => false,
            };
        let no_resume = flags.no_resume_on_start
            || match env(ENV_NO_RESUME_ON_START) {
                Some(v) => parse_flag(ENV_NO_RESUME_ON_START, &v)?,
                None => false,
            };
        let connections = ConnectionLimits {
            max_total: resolve(
                &flags.max_connections,
                "--max-connections",
                env,
                ENV_MAX_CONNECTIONS,
                defaults.connections.max_total,
                |src, v| parse_count(src, v, "conexões abertas ao todo, por exemplo 4096"),
            )?,
            max_per_ip: resolve(
                &flags.max_connections_per_ip,
                "--max-connections-per-ip",
                env,
                ENV_MAX_CONNECTIONS_PER_IP,
                defaults.connections.max_per_ip,
                |src, v| parse_count(src, v, "conexões abertas por endereço IP, por exemplo 512"),
            )?,
            header_read_timeout: resolve(
                &flags.header_read_timeout,
                "--header-read-timeout",
                env,
                ENV_HEADER_READ_TIMEOUT,
                defaults.connections.header_read_timeout,
                |src, v| parse_count(src, v, "segundos, por exemplo 10").map(Duration::from_secs),
            )?,
        };
        let (engine, engine_auth) = match (&flags.engine, env(ENV_ENGINE)) {
            (Some(v), _) => Some(engine_of(&flags.engine_auth, parse_engine_url("--engine", v)?, env)?),
            (None, Some(v)) => Some(engine_of(&flags.engine_auth, parse_engine_url(ENV_ENGINE, &v)?, env)?),
            (None, None) => None,
        }
        .map_or((None, Default::default()), |(url, auth)| (Some(url), auth));
        Ok(Self {
            addr,
            data_dir,
            workers,
            limits,
            public_url,
            instructor_token,
            dev_user_header,
            resume_on_start: !no_resume,
            connections,
            rate_limits: defaults.rate_limits,
            disk: defaults.disk,
            sandbox_program: None,
            retention: Retention {
                checkpoints_keep_last: resolve(
                    &flags.keep_checkpoints,
                    "--keep-checkpoints",
                    env,
                    ENV_KEEP_CHECKPOINTS,
                    defaults.retention.checkpoints_keep_last,
                    |src, v| parse_count(src, v, "checkpoints guardados por treino, os mais novos, por exemplo 3"),
                )?,
                ..defaults.retention
            },
            engine,
            engine_auth,
        })
    }
}

/// One setting: the flag's value, else the variable's, else the default, parsed by `parse`
/// (which is told the flag's or the variable's name for its error message).
fn resolve<T>(
    flag: &Option<String>,
    flag_name: &str,
    env: impl Fn(&str) -> Option<String>,
    env_name: &str,
    default: T,
    parse: impl Fn(&str, &str) -> Result<T, ConfigurationError>,
) -> Result<T, ConfigurationError> {
    match (flag, env(env_name)) {
        (Some(v), _) => parse(flag_name, v),
        (None, Some(v)) => parse(env_name, &v),
        (None, None) => Ok(default),
    }
}

fn invalid(source_name: &str, value: &str, expected: &str) -> ConfigurationError {
    ConfigurationError {
        source_name: source_name.to_string(),
        value: value.to_string(),
        expected: expected.to_string(),
    }
}

fn parse_public_url(source_name: &str, value: &str) -> Result<String, ConfigurationError> {
    let v = value.trim().trim_end_matches('/');
    let rest = v.strip_prefix("https://").or_else(|| v.strip_prefix("http://"));
    match rest {
        Some(host) if !host.is_empty() && !host.contains(char::is_whitespace) => Ok(v.to_string()),
        _ => Err(invalid(
            source_name,
            value,
            "use o endereço que os alunos abrem, com http:// ou https://, por exemplo https://rl.escola.br",
        )),
    }
}

/// The engine's URL without its `user:password@`, and who this process is to it.
pub fn engine_of(
    args: &crate::engine::EngineAuthArgs,
    url: String,
    env: impl Fn(&str) -> Option<String>,
) -> Result<(String, crate::engine::EngineAuth), ConfigurationError> {
    crate::engine::EngineAuth::resolve(args, &url, env).map_err(|expected| invalid("--engine", "(oculto)", &expected))
}

/// A NATS server's URL: `nats://host:port` (or `tls://` for an encrypted connection).
pub fn parse_engine_url(source_name: &str, value: &str) -> Result<String, ConfigurationError> {
    let v = value.trim();
    let rest = v.strip_prefix("nats://").or_else(|| v.strip_prefix("tls://"));
    match rest {
        Some(host) if !host.is_empty() && !host.contains(char::is_whitespace) && !host.contains('/') => {
            Ok(v.to_string())
        }
        _ => Err(invalid(
            source_name,
            value,
            "use o endereço do servidor NATS com JetStream, por exemplo nats://10.0.0.5:4222",
        )),
    }
}

/// Shortest instructor token accepted from configuration.
pub const MIN_INSTRUCTOR_TOKEN_CHARS: usize = 16;
/// Fewest different characters in it: `aaaaaaaaaaaaaaaa` and `1234123412341234` are not secrets.
pub const MIN_INSTRUCTOR_TOKEN_DISTINCT: usize = 10;

fn parse_token(source_name: &str, value: &str) -> Result<String, ConfigurationError> {
    let v = value.trim();
    let distinct = v.chars().collect::<std::collections::BTreeSet<_>>().len();
    if v.chars().count() < MIN_INSTRUCTOR_TOKEN_CHARS
        || distinct < MIN_INSTRUCTOR_TOKEN_DISTINCT
        || v.chars().any(|c| c.is_whitespace() || c.is_control())
    {
        return Err(invalid(
            source_name,
            "(oculto)",
            &format!(
                "use pelo menos {MIN_INSTRUCTOR_TOKEN_CHARS} caracteres sem espaços, com pelo menos \
                 {MIN_INSTRUCTOR_TOKEN_DISTINCT} caracteres diferentes (um segredo, não uma senha curta; por exemplo \
                 a saída de openssl rand -hex 16)"
            ),
        ));
    }
    Ok(v.to_string())
}

fn parse_flag(source_name: &str, value: &str) -> Result<bool, ConfigurationError> {
    match value.trim() {
        "1" | "true" | "yes" => Ok(true),
        "0" | "false" | "no" => Ok(false),
        _ => Err(invalid(source_name, value, "use 1 (ligado) ou 0 (desligado)")),
    }
}

fn parse_addr(source_name: &str, value: &str) -> Result<SocketAddr, ConfigurationError> {
    value.trim().parse().map_err(|_| {
        invalid(
            source_name,
            value,
            "use IP:porta, por exemplo 127.0.0.1:8080 (só este computador) ou 0.0.0.0:8080 (toda a rede)",
        )
    })
}

fn parse_workers(source_name: &str, value: &str) -> Result<usize, ConfigurationError> {
    parse_count(
        source_name,
        value,
        "treinos simultâneos (por exemplo, o número de núcleos)",
    )
}

/// A whole number, 1 or more, of `what`.
fn parse_count<T: std::str::FromStr + PartialOrd + From<u8>>(
    source_name: &str,
    value: &str,
    what: &str,
) -> Result<T, ConfigurationError> {
    match value.trim().parse::<T>() {
        Ok(n) if n >= T::from(1) => Ok(n),
        _ => Err(invalid(
            source_name,
            value,
            &format!("use um número inteiro, 1 ou mais, de {what}"),
        )),
    }
}

#[cfg(test)]
mod tests {
    use std::collections::HashMap;

    use super::*;

    fn lookup(vars: &[(&str, &str)]) -> impl Fn(&str) -> Option<String> {
        let map: HashMap<String, String> = vars.iter().map(|(k, v)| (k.to_string(), v.to_string())).collect();
        move |name| map.get(name).cloned()
    }

    #[test]
    fn defaults_when_nothing_is_given() {
        let s = Settings::from_sources(&ServeArgs::default(), lookup(&[])).unwrap();
        assert_eq!(s.addr, "127.0.0.1:8080".parse().unwrap());
        assert_eq!(s.data_dir, PathBuf::from("data"));
        assert_eq!(s.workers, default_workers());
        assert!(s.workers >= 1);
        assert_eq!(s, Settings::default());
    }

    #[test]
    fn flag_beats_env_beats_default() {
        let env = lookup(&[
            (ENV_ADDR, "0.0.0.0:9000"),
            (ENV_DATA_DIR, "/var/lib/reforco"),
            (ENV_WORKERS, "3"),
        ]);
        // env over default
        let s = Settings::from_sources(&ServeArgs::default(), &env).unwrap();
        assert_eq!(s.addr, "0.0.0.0:9000".parse().unwrap());
        assert_eq!(s.data_dir, PathBuf::from("/var/lib/reforco"));
        assert_eq!(s.workers, 3);
        // flag over env
        let flags = ServeArgs {
            addr: Some("127.0.0.1:0".into()),
            data_dir: Some("/tmp/x".into()),
            workers: Some("2".into()),
            ..Default::default()
        };
        let s = Settings::from_sources(&flags, &env).unwrap();
        assert_eq!(s.addr, "127.0.0.1:0".parse().unwrap());
        assert_eq!(s.data_dir, PathBuf::from("/tmp/x"));
        assert_eq!(s.workers, 2);
        // one flag, the rest from env
        let flags = ServeArgs {
            workers: Some("5".into()),
            ..Default::default()
        };
        let s = Settings::from_sources(&flags, &env).unwrap();
        assert_eq!((s.addr.port(), s.workers), (9000, 5));
        // the limits, likewise
        let flags = ServeArgs {
            max_jobs_per_owner: Some("1".into()),
            ..Default::default()
        };
        let s = Settings::from_sources(
            &flags,
            lookup(&[(ENV_MAX_TIMESTEPS, "5000"), (ENV_MAX_JOBS_PER_OWNER, "9")]),
        )
        .unwrap();
        assert_eq!(
            s.limits,
            Limits {
                max_timesteps: 5000,
                max_active_per_owner: 1,
                ..Limits::default()
            }
        );
        // an empty variable counts as unset
        let s = Settings::from_sources(&ServeArgs::default(), lookup(&[(ENV_WORKERS, " ")])).unwrap();
        assert_eq!(s.workers, default_workers());
        // IPv6 works too
        let s = Settings::from_sources(&ServeArgs::default(), lookup(&[(ENV_ADDR, "[::1]:8081")])).unwrap();
        assert_eq!(s.addr, "[::1]:8081".parse().unwrap());
    }

    #[test]
    fn the_engine_is_a_nats_url_from_the_flag_or_the_variable() {
        assert_eq!(Settings::default().engine, None);
        let env = lookup(&[(ENV_ENGINE, "nats://10.0.0.5:4222")]);
        let s = Settings::from_sources(&ServeArgs::default(), &env).unwrap();
        assert_eq!(s.engine.as_deref(), Some("nats://10.0.0.5:4222"));
        let flags = ServeArgs {
            engine: Some("tls://engine.escola.br:4222".into()),
            ..Default::default()
        };
        let s = Settings::from_sources(&flags, &env).unwrap();
        assert_eq!(s.engine.as_deref(), Some("tls://engine.escola.br:4222"));
        for bad in ["10.0.0.5:4222", "http://10.0.0.5:4222", "nats://", "nats://a b"] {
            let e = Settings::from_sources(&ServeArgs::default(), lookup(&[(ENV_ENGINE, bad)])).unwrap_err();
            assert_eq!(e.source_name, ENV_ENGINE, "{bad}");
            assert!(e.to_string().contains("nats://"), "{e}");
        }
    }

    #[test]
    fn an_instructor_token_must_be_long_and_varied() {
        let token = |t: &str| {
            Settings::from_sources(&ServeArgs::default(), lookup(&[(ENV_INSTRUCTOR_TOKEN, t)]))
                .map(|s| s.instructor_token.unwrap())
        };
        assert_eq!(token(" 3f9c1a7e5b2d8046 ").unwrap(), "3f9c1a7e5b2d8046");
        for weak in [
            "curto",
            "aaaaaaaaaaaaaaaaaaaa",
            "1234123412341234",
            "abcdefghi abcdefghi",
        ] {
            let e = token(weak).unwrap_err();
            assert_eq!(e.source_name, ENV_INSTRUCTOR_TOKEN, "{weak}");
            assert_eq!(e.value, "(oculto)", "a refused secret is not printed");
            assert!(
                e.to_string()
                    .contains(&format!("{MIN_INSTRUCTOR_TOKEN_DISTINCT} caracteres diferentes")),
                "{e}"
            );
        }
    }

    #[test]
    fn bad_values_name_their_source() {
        let e = Settings::from_sources(&ServeArgs::default(), lookup(&[(ENV_ADDR, "localhost")])).unwrap_err();
        assert_eq!(e.source_name, "REFORCO_ADDR");
        let msg = e.to_string();
        assert!(msg.contains("REFORCO_ADDR") && msg.contains("\"localhost\"") && msg.contains("127.0.0.1:8080"));

        for bad in ["0", "-1", "muitos", "2.5"] {
            let e = Settings::from_sources(&ServeArgs::default(), lookup(&[(ENV_WORKERS, bad)])).unwrap_err();
            assert_eq!(e.source_name, "REFORCO_WORKERS", "{bad}");
            assert!(e.to_string().contains("1 ou mais"));
        }
        let e = Settings::from_sources(&ServeArgs::default(), lookup(&[(ENV_MAX_QUEUED, "0")])).unwrap_err();
        assert_eq!(e.source_name, "REFORCO_MAX_QUEUED");

        let flags = ServeArgs {
            addr: Some("8080".into()),
            ..Default::default()
        };
        let e = Settings::from_sources(&flags, lookup(&[])).unwrap_err();
        assert_eq!(e.source_name, "--addr");
        // A good flag hides a bad variable: the variable is never read.
        let flags = ServeArgs {
            workers: Some("4".into()),
            ..Default::default()
        };
        assert_eq!(
            Settings::from_sources(&flags, lookup(&[(ENV_WORKERS, "x")]))
                .unwrap()
                .workers,
            4
        );
    }
}
