//! The API's OpenAPI 3.1 document, served at `GET /api/openapi.json`.
//!
//! Each handler carries its own `#[utoipa::path]` (parameters, body, every status it can answer); the types
//! it reads and answers derive `utoipa::ToSchema` where they are defined. This module gathers them, and
//! holds the schemas of the bodies that handlers build as `serde_json::json!` (the lists, the metrics page)
//! and of the websocket's messages. `tests/server/api_openapi.rs` requests every documented operation from a
//! live server, so the document cannot list a route that does not exist, and checks the answers against
//! these schemas; `tests/server/api_contract.rs` sends each operation requests generated from the document
//! (valid, at and past the bounds, of the wrong type) and checks that the server takes and refuses what the
//! document says it does.
//!
//! Passes over what the derives write, each stating a fact once:
//!
//! - **Integers** ([`Integers`]): every integer has a `format` naming its Rust type's width and an explicit
//!   `minimum` and `maximum`. The convention: `u64` is `format: uint64` with `minimum: 0, maximum:
//!   18446744073709551615` (not `int64`, whose range it is not); `u32` is `uint32` (0 to 4294967295); `usize`
//!   is written as the `uint64` it is on the 64-bit machines the server runs on; `i64` and `i32` keep
//!   OpenAPI's `int64` and `int32`, with their ranges spelt out. `uint64` and `uint32` are not in OpenAPI's
//!   format registry, which has no unsigned formats: the bounds say the same to tools that ignore them.
//! - **Ranges** ([`Ranges`]): the narrower ranges the server refuses values outside of (422 or 400), each
//!   taken from the constant its validator checks against (`MAX_EVAL_EPISODES`, `MAX_N_ENVS`,
//!   `Limits::default().max_timesteps`, ...), never restated as a literal. Page sizes (`limit`) are clamped,
//!   not refused, so they keep their type's range and state the clamp in their description.
//! - **Errors** ([`Errors`]): the errors an operation answers because of its extractors and its sign-in
//!   (400 `invalid_path`, `invalid_query`, `invalid_json`; 413; 401; 403 `csrf`), because of the store (500,
//!   507, 503), and `Retry-After` on 429, 503 and 507; each handler's `#[utoipa::path]` lists its own.

use std::sync::OnceLock;

use axum::http::header;
use axum::response::IntoResponse;
use axum::routing::get;
use axum::Router;
use serde::Serialize;
use serde_json::Value;
use utoipa::openapi::path::Operation;
use utoipa::openapi::schema::{
    AdditionalProperties, ArrayItems, KnownFormat, Object, Schema, SchemaFormat, SchemaType, Type,
};
use utoipa::openapi::{RefOr, Required};
use utoipa::Number;
use utoipa::{Modify, OpenApi, ToSchema};

use super::error::{ErrorBody, ErrorFields};
use super::routes;
use super::state::AppState;
use crate::jobs::EvalRequest;
use crate::store::{Episode, Evaluation, JobStatus, ProgressRow};

#[derive(OpenApi)]
#[openapi(
    info(
        title = "Reforço API",
        description = "The jobs API of Reforço, the playground of the course module \"Introdução a Aprendizado \
            por Reforço\": the env catalogue, PPO training jobs (Stable-Baselines3 2.x maths, hyperparameters by \
            their SB3 names), their metrics, models, checkpoints and evaluations, and a websocket of each job's \
            live events.\n\nEvery error is `{\"error\": {\"code\": \"...\", \"message\": \"...\", \"field\": \
            \"...\"}}` (`ErrorBody`) with a 4xx or 5xx status: `code` is stable, for programs; `message` is for \
            the student, in Portuguese; `field` names the request field to blame, when there is one. A path \
            under `/api` that does not exist answers 404 `not_found`; a method a path does not take, 405 \
            `method_not_allowed`.\n\nCounts of steps (`num_timesteps`, `total_timesteps`) are environment steps \
            over all of a job's envs; times (`*_ms`) are Unix milliseconds.",
        license(name = "MIT"),
    ),
    paths(
        routes::envs::list,
        routes::envs::show,
        routes::jobs::create,
        routes::jobs::list,
        routes::jobs::read,
        routes::jobs::delete,
        routes::jobs::stop,
        routes::jobs::resume,
        routes::jobs::metrics,
        routes::artifacts::model,
        routes::artifacts::checkpoints,
        routes::evaluations::evaluate,
        routes::evaluations::list,
        routes::evaluations::widget_evaluations,
        routes::evaluations::episode,
        routes::evaluations::compare,
        routes::evaluations::comparisons,
        routes::experiments::create,
        routes::experiments::list,
        routes::experiments::read,
        routes::experiments::stop,
        routes::envs::check,
        routes::sessions::create,
        routes::sessions::step,
        routes::sessions::reset,
        routes::sessions::close,
        routes::progress::show,
        routes::progress::visit,
        routes::students::join,
        routes::students::resume,
        routes::students::me,
        routes::students::sign_out,
        routes::students::new_resume_code,
        routes::students::create_token,
        routes::students::list_tokens,
        routes::students::revoke_token,
        routes::checklist::checklist,
        routes::checklist::quiz,
        routes::checklist::new_attempt,
        routes::checklist::answer,
        routes::checklist::submit_report,
        routes::checklist::reports,
        routes::checklist::trajectories_viewed,
        routes::certificates::issue,
        routes::certificates::mine,
        routes::certificates::public,
        routes::certificates::assertion,
        routes::certificates::badge_class,
        routes::certificates::issuer,
        routes::scripts::templates,
        routes::scripts::list,
        routes::scripts::save,
        routes::scripts::versions,
        routes::scripts::version,
        routes::scripts::check,
        routes::scripts::python,
        routes::uploads::upload,
        routes::uploads::list,
        routes::instructor::sign_in,
        routes::instructor::sign_out,
        routes::instructor::classes,
        routes::instructor::create_class,
        routes::instructor::rotate_code,
        routes::instructor::close_class,
        routes::instructor::open_class,
        routes::instructor::grades,
        routes::instructor::grades_csv,
        routes::instructor::student,
        routes::instructor::set_override,
        routes::instructor::grade_report,
        routes::instructor::audit,
        routes::instructor::audit_csv,
        routes::instructor::certificates,
        routes::instructor::revoke,
        routes::instructor::allow_reissue,
        routes::instructor::shared_uploads,
        routes::workers::workers,
        routes::stream::upgrade,
        routes::health::healthz,
        routes::health::detail,
        openapi_json,
    ),
    components(schemas(
        ErrorBody,
        ErrorFields,
        JobStatus,
        EvalRequest,
        WsMessage,
        routes::jobs::CreateJob,
        routes::jobs::JobView,
    )),
    tags(
        (name = "envs", description = "The environments and their hyperparameter presets."),
        (name = "jobs", description = "PPO training jobs: create, read, stop, resume, delete; their metrics."),
        (name = "artifacts", description = "A job's files: its model and its checkpoints."),
        (name = "evaluations", description = "Evaluations of a job's policy, with the random baseline; policies \
            compared on the same seeds; an episode of a policy, step by step."),
        (name = "experiments", description = "One job per value of one hyperparameter, kept as a record."),
        (name = "sessions", description = "Envs stepped one action at a time: the stepper and the ROS 2 view."),
        (name = "progress", description = "A student's progress through the course, from what they did."),
        (name = "students", description = "Joining a class, continuing on another device, API tokens. A student is \
            signed in by the session cookie `reforco_session` (state-changing requests then echo the `reforco_csrf` \
            cookie in `X-CSRF-Token`) or by `Authorization: Bearer <API token>`."),
        (name = "scripts", description = "Envs the students write in Python syntax (Starlark), kept with versions; \
            a version's env id, `meu/<name>-v<version>`, trains, steps and is evaluated like any env id, for its owner."),
        (name = "grading", description = "The module's checklist, graded on the server from what the student did; \
            quizzes, the SB3 upload, the mini-project's report."),
        (name = "certificates", description = "The Level 2 certificate: issuing, public verification, and its Open \
            Badges 2.0 hosted assertion, BadgeClass and issuer."),
        (name = "instructor", description = "The instructor's routes: classes, grades, overrides, the audit log. \
            `Authorization: Bearer <instructor token>` or the instructor's session cookie; 401 \
            `instructor_required` without."),
        (name = "stream", description = "A job's live events, over a websocket."),
        (name = "health", description = "Liveness."),
        (name = "docs", description = "This document."),
    ),
    modifiers(&Tidy, &Security, &Ranges, &Integers, &Errors),
)]
pub struct ApiDoc;

/// The ways to sign in that operations name in their `security`.
struct Security;

impl Modify for Security {
    fn modify(&self, openapi: &mut utoipa::openapi::OpenApi) {
        use utoipa::openapi::security::{ApiKey, ApiKeyValue, HttpAuthScheme, HttpBuilder, SecurityScheme};
        let components = openapi.components.get_or_insert_with(Default::default);
        let bearer = |what: &str| {
            SecurityScheme::Http(
                HttpBuilder::new()
                    .scheme(HttpAuthScheme::Bearer)
                    .description(Some(what.to_string()))
                    .build(),
            )
        };
        let cookie =
            |name: &str, what: &str| SecurityScheme::ApiKey(ApiKey::Cookie(ApiKeyValue::with_description(name, what)));
        components.add_security_scheme("bearer", bearer("A student's API token (`POST /api/me/tokens`)."));
        components.add_security_scheme(
            "session",
            cookie(
                crate::web::auth::STUDENT_COOKIE,
                "A student's session (`POST /api/students`); state-changing requests echo the `reforco_csrf` cookie \
                 in `X-CSRF-Token`.",
            ),
        );
        components.add_security_scheme("instructor", bearer("The instructor's token."));
        components.add_security_scheme(
            "instructor_session",
            cookie(
                crate::web::auth::INSTRUCTOR_COOKIE,
                "The instructor's session (`POST /api/instructor/session`), with the same CSRF rule.",
            ),
        );
    }
}

/// Straightens what utoipa writes for `Option`s where `null` is not a value: an optional request body is
/// the body's schema (not `oneOf: [null, ...]`), and an optional parameter (a header) is a string, not
/// `string | null`. Whether they may be left out is their `required`.
struct Tidy;

impl Modify for Tidy {
    fn modify(&self, openapi: &mut utoipa::openapi::OpenApi) {
        let not_null = |schema: &mut RefOr<Schema>| match schema {
            RefOr::T(Schema::OneOf(one)) => {
                one.items.retain(
                    |s| !matches!(s, RefOr::T(Schema::Object(o)) if o.schema_type == SchemaType::Type(Type::Null)),
                );
                if one.items.len() == 1 {
                    *schema = one.items.remove(0);
                }
            }
            RefOr::T(Schema::Object(o)) => {
                if let SchemaType::Array(types) = &o.schema_type {
                    let types: Vec<Type> = types.iter().filter(|t| **t != Type::Null).cloned().collect();
                    if types.len() == 1 {
                        o.schema_type = SchemaType::Type(types[0].clone());
                    }
                }
            }
            _ => {}
        };
        for item in openapi.paths.paths.values_mut() {
            let operations: [&mut Option<Operation>; 6] = [
                &mut item.get,
                &mut item.put,
                &mut item.post,
                &mut item.delete,
                &mut item.patch,
                &mut item.head,
            ];
            for op in operations.into_iter().flatten() {
                if let Some(body) = &mut op.request_body {
                    if body.required != Some(Required::True) {
                        body.content
                            .values_mut()
                            .filter_map(|c| c.schema.as_mut())
                            .for_each(not_null);
                    }
                }
                for p in op.parameters.iter_mut().flatten() {
                    if p.required == Required::False {
                        p.schema.iter_mut().for_each(not_null);
                    }
                }
            }
        }
    }
}

/// The document as JSON, built once.
pub fn document() -> &'static str {
    static JSON: OnceLock<String> = OnceLock::new();
    JSON.get_or_init(|| ApiDoc::openapi().to_json().expect("the OpenAPI document serialises"))
}

/// `GET /openapi.json`, to be nested under `/api`.
pub fn routes() -> Router<AppState> {
    Router::new().route("/openapi.json", get(openapi_json))
}

/// This OpenAPI document
#[utoipa::path(
    get,
    path = "/api/openapi.json",
    tag = "docs",
    operation_id = "openapi_document",
    responses((status = 200, description = "The OpenAPI 3.1 document of this API.", body = Object)),
)]
async fn openapi_json() -> impl IntoResponse {
    ([(header::CONTENT_TYPE, "application/json")], document())
}

/// The presets a job can start from (`rl::ppo::Preset`).
#[derive(Serialize, ToSchema)]
#[serde(rename_all = "lowercase")]
#[allow(dead_code)] // only a schema
pub enum PresetName {
    /// The module's values: SB3's defaults, one env.
    Course,
    /// Values known to work well for the env.
    Tuned,
}

/// `GET /api/jobs/{id}/model`'s body: a safetensors file.
#[derive(ToSchema)]
#[schema(value_type = String, format = Binary, content_media_type = "application/octet-stream")]
#[allow(dead_code)] // only a schema
pub struct ModelFile(Vec<u8>);

/// An action, as `POST /api/sessions/{id}/step` takes it: an integer below `n` for a `Discrete` action space,
/// an array of numbers (one per dimension) for a `Box`.
#[derive(ToSchema)]
#[serde(untagged)]
#[allow(dead_code)] // only a schema
pub enum ActionValue {
    Discrete(u64),
    Box(Vec<f64>),
}

/// `POST /api/uploads`'s body: the `.zip` that SB3's `model.save()` wrote.
#[derive(ToSchema)]
#[schema(value_type = String, format = Binary, content_media_type = "application/zip")]
#[allow(dead_code)] // only a schema
pub struct ZipFile(Vec<u8>);

/// `GET /healthz`'s body: whether the server can do its work, and nothing about the machine it runs on.
#[derive(Serialize, ToSchema)]
pub struct Health {
    /// `ok`, or `degraded` while the disk is full or read-only or nothing can train (the server still
    /// answers); the instructor's `GET /api/instructor/health` says why.
    #[schema(example = "ok")]
    pub status: &'static str,
}

/// `GET /api/jobs/{id}/metrics`'s body: one page of each list, oldest first.
#[derive(Serialize, ToSchema)]
pub struct MetricsPage {
    /// One record per rollout + update; page on with `?since=<last iteration>`.
    pub progress: Vec<ProgressRow>,
    /// Finished training episodes; page on with `?since_episode=<last id>`.
    pub episodes: Vec<Episode>,
}

/// `GET /api/jobs/{id}/checkpoints`'s body, oldest first.
#[derive(Serialize, ToSchema)]
pub struct CheckpointList {
    pub checkpoints: Vec<routes::artifacts::Checkpoint>,
}

/// `GET /api/jobs/{id}/evaluations`'s body, newest first.
#[derive(Serialize, ToSchema)]
pub struct EvaluationList {
    pub evaluations: Vec<Evaluation>,
}

/// One hyperparameter a student can set, with its range and a pt-BR explanation (`rl::ppo::config::PARAMS`).
#[derive(Serialize, ToSchema)]
pub struct ParamHelp {
    /// The SB3 name.
    #[schema(example = "learning_rate")]
    pub name: String,
    pub min: f64,
    /// `null` where there is no upper bound (`seed`).
    pub max: Option<f64>,
    /// Whether only integers are allowed.
    pub integer: bool,
    /// What it does, in Portuguese.
    pub help: String,
}

/// One message of `GET /api/jobs/{id}/ws`, a JSON text frame tagged by `type` (`jobs::JobEvent`).
#[derive(Serialize, ToSchema)]
#[serde(tag = "type", rename_all = "lowercase")]
#[allow(dead_code)] // only a schema
pub enum WsMessage {
    /// The job's status changed (first message of every stream). A status other than `queued` or `running`
    /// ends the stream.
    #[schema(example = json!({"type": "status", "status": "queued", "queue_position": 0}))]
    Status {
        status: JobStatus,
        /// 0-based place in the queue, only while `queued`.
        queue_position: Option<usize>,
        /// Why it failed (`failed`), only when there is a reason.
        error: Option<String>,
    },
    /// A rollout + update, with SB3's logger keys (as `ProgressRow.record`).
    #[schema(example = json!({"type": "progress", "record": {"time/iterations": 1.0, "time/total_timesteps": 2048.0,
        "time/fps": 19048.0, "rollout/ep_rew_mean": 21.1, "rollout/ep_len_mean": 21.1, "train/approx_kl": 0.0069,
        "train/loss": 5.65}}))]
    Progress {
        #[schema(value_type = Object)]
        record: Value,
    },
    /// A finished training episode.
    #[schema(example = json!({"type": "episode", "num_timesteps": 2048, "env_index": 0, "return": 15.0, "length": 15,
        "is_success": null, "truncated": false}))]
    Episode {
        /// The job's step count when it ended.
        num_timesteps: u64,
        /// Which of the job's envs ran it.
        env_index: usize,
        /// Sum of rewards (SB3's `r`).
        #[serde(rename = "return")]
        ep_return: f64,
        /// Steps (SB3's `l`).
        length: u32,
        /// `info.is_success` of its last step, where the env reports it.
        is_success: Option<bool>,
        /// Ended by the time limit rather than by termination.
        truncated: bool,
    },
    /// One step of the viewer episode the current policy plays (up to ~30 a second, live only).
    #[schema(example = json!({"type": "frame", "num_timesteps": 4096, "episode": 3, "step": 17,
        "seed": 1000003, "state": {"x": 0.02, "theta": -0.01}}))]
    Frame {
        num_timesteps: u64,
        /// The viewer episode's number, from 0.
        episode: u64,
        /// The viewer episode's reset seed (`GET /api/jobs/{id}/episode?seed=` plays it again).
        seed: u64,
        /// The step within it: 0 is the state after reset.
        step: u32,
        /// The env's `render_state`: CartPole `{"x", "theta"}` (metres, radians); ReachGoal `{"x", "y",
        /// "theta", "goal": [x, y], "goal_radius", "arena"}`; `null` before a reset.
        #[schema(value_type = Option<Object>)]
        state: Value,
    },
    /// A checkpoint was written.
    #[schema(example = json!({"type": "checkpoint", "path": "checkpoints/job-1/ppo_model_2048_steps.safetensors",
        "num_timesteps": 2048}))]
    Checkpoint {
        /// Relative to the data dir.
        path: String,
        num_timesteps: u64,
    },
    /// The model was saved (when the job finishes or is stopped): `GET /api/jobs/{id}/model` downloads it.
    #[schema(example = json!({"type": "model", "path": "models/job-1.safetensors", "num_timesteps": 6144}))]
    Model {
        /// Relative to the data dir.
        path: String,
        num_timesteps: u64,
    },
    /// A resumed run starts here: drop what an earlier run showed after `num_timesteps`.
    #[schema(example = json!({"type": "resumed", "num_timesteps": 4096}))]
    Resumed { num_timesteps: u64 },
    /// An evaluation during training (the job's `evaluation`) beat every one before it: its policy is now the
    /// job's best model (`GET /api/jobs/{id}/model?best=true`).
    #[serde(rename = "best_model")]
    #[schema(example = json!({"type": "best_model", "path": "models/job-1-best.safetensors", "num_timesteps": 20480,
        "mean_reward": 500.0}))]
    BestModel {
        /// Relative to the data dir.
        path: String,
        num_timesteps: u64,
        mean_reward: f64,
    },
    /// An evaluation reached the job's `stop_at_reward`: training ends here and the job `finished`, with
    /// `stop_reason` `reward_threshold`.
    #[schema(example = json!({"type": "solved", "num_timesteps": 30720, "mean_reward": 500.0, "stop_at_reward": 475.0}))]
    Solved {
        num_timesteps: u64,
        mean_reward: f64,
        stop_at_reward: f64,
    },
    /// The policy evaluated with the random baseline on the same seeds (as `Evaluation.result` and
    /// `.baseline`); `final` for the one taken when the job finished.
    #[schema(example = json!({"type": "evaluation", "num_timesteps": 6144, "final": true,
        "request": {"n_eval_episodes": 10, "deterministic": true, "seed": 0, "n_trajectories": 5},
        "result": {"mean_reward": 500.0, "std_reward": 0.0, "success_rate": null},
        "baseline": {"mean_reward": 21.9, "std_reward": 8.3, "success_rate": null}}))]
    Evaluation {
        num_timesteps: u64,
        #[serde(rename = "final")]
        is_final: bool,
        request: EvalRequest,
        #[schema(value_type = Object)]
        result: Value,
        /// `null` for an evaluation stored without one.
        #[schema(value_type = Option<Object>)]
        baseline: Value,
    },
}

/// Every integer's range: the one its Rust type has, where no narrower range is set. utoipa (with
/// `non_strict_integers`) names each integer's width in `format`: `uint64` (`u64`), `uint32` (`u32`), `int64`
/// (`i64`), ...; `usize`, the one it leaves without a format, is written as the `uint64` (or `uint32`) it is on
/// this machine. `minimum` and `maximum` are then the type's, unless a narrower pass or attribute set them.
struct Integers;

impl Modify for Integers {
    fn modify(&self, openapi: &mut utoipa::openapi::OpenApi) {
        each_schema(openapi, &mut |schema| {
            if let Schema::Object(o) = schema {
                integer_range(o);
            }
        });
    }
}

fn is_integer(o: &Object) -> bool {
    match &o.schema_type {
        SchemaType::Type(t) => *t == Type::Integer,
        SchemaType::Array(types) => types.contains(&Type::Integer),
        SchemaType::AnyValue => false,
    }
}

fn integer_range(o: &mut Object) {
    if !is_integer(o) {
        return;
    }
    // The width's name; utoipa would write `u-int64` for `KnownFormat::UInt64`, so the unsigned
    // ones are written as custom formats.
    let width = match &o.format {
        Some(SchemaFormat::KnownFormat(format)) => match format {
            KnownFormat::UInt64 => "uint64",
            KnownFormat::UInt32 => "uint32",
            KnownFormat::UInt16 => "uint16",
            KnownFormat::UInt8 => "uint8",
            KnownFormat::Int64 => "int64",
            KnownFormat::Int32 => "int32",
            KnownFormat::Int16 => "int16",
            KnownFormat::Int8 => "int8",
            _ => panic!("an integer of a format that is not an integer's"),
        },
        Some(SchemaFormat::Custom(custom)) => match custom.as_str() {
            "uint64" => "uint64",
            "uint32" => "uint32",
            other => panic!("an integer of format {other}"),
        },
        // `usize`.
        None if usize::BITS == 64 => "uint64",
        None => "uint32",
    };
    let unsigned = |max: u64| {
        (
            Number::UInt(0),
            Number::UInt(usize::try_from(max).expect("a 64-bit server")),
        )
    };
    let signed = |min: i64, max: i64| {
        (
            Number::Int(isize::try_from(min).expect("a 64-bit server")),
            Number::Int(isize::try_from(max).expect("a 64-bit server")),
        )
    };
    let (min, max) = match width {
        "uint64" => unsigned(u64::MAX),
        "uint32" => unsigned(u32::MAX.into()),
        "uint16" => unsigned(u16::MAX.into()),
        "uint8" => unsigned(u8::MAX.into()),
        "int64" => signed(i64::MIN, i64::MAX),
        "int32" => signed(i32::MIN.into(), i32::MAX.into()),
        "int16" => signed(i16::MIN.into(), i16::MAX.into()),
        _ => signed(i8::MIN.into(), i8::MAX.into()),
    };
    o.format = Some(match width {
        "int64" => SchemaFormat::KnownFormat(KnownFormat::Int64),
        "int32" => SchemaFormat::KnownFormat(KnownFormat::Int32),
        other => SchemaFormat::Custom(other.to_string()),
    });
    o.minimum.get_or_insert(min);
    o.maximum.get_or_insert(max);
}

/// The ranges the server enforces beyond the types', each from the constant the code checks against:
/// what a handler or a validator refuses (422 or 400) outside them. Ranges that are clamped rather than
/// refused (`limit`) keep their type's range and say so in their description.
struct Ranges;

impl Modify for Ranges {
    fn modify(&self, openapi: &mut utoipa::openapi::OpenApi) {
        use crate::jobs::evaluation::{MAX_EVAL_EPISODES, MAX_TRAJECTORIES};
        let max_timesteps = crate::jobs::Limits::default().max_timesteps;
        let schemas = &mut openapi.components.as_mut().expect("components").schemas;
        let mut range = |schema: &str, field: &str, min: u64, max: u64| {
            let o = property(schemas, schema, field);
            assert!(is_integer(o), "{schema}.{field} is an integer");
            o.minimum = Some(Number::UInt(usize::try_from(min).expect("a 64-bit server")));
            o.maximum = Some(Number::UInt(usize::try_from(max).expect("a 64-bit server")));
        };
        // `JobsService::check_total_timesteps` (the default limit; `--max-timesteps` changes it).
        range("CreateJob", "total_timesteps", 1, max_timesteps);
        range("CreateExperiment", "total_timesteps", 1, max_timesteps);
        // `PpoConfig::validate`.
        range("CreateJob", "n_envs", 1, crate::rl::ppo::config::MAX_N_ENVS as u64);
        // `EvalCallbackRequest::settings`.
        range("CreateJob", "eval_freq", 1, u64::MAX);
        range(
            "CreateJob",
            "n_eval_episodes",
            1,
            crate::rl::callbacks::MAX_N_EVAL_EPISODES as u64,
        );
        // `EvalRequest::validate`, which evaluating and comparing call.
        for schema in ["EvalRequest", "EvaluateBody", "CompareRequest"] {
            range(schema, "n_eval_episodes", 1, MAX_EVAL_EPISODES.into());
            range(schema, "n_trajectories", 0, MAX_TRAJECTORIES.into());
        }
        let mut items =
            |schema: &str, field: &str, min: usize, max: usize| match schemas.get_mut(schema).and_then(|s| match s {
                RefOr::T(Schema::Object(o)) => o.properties.get_mut(field),
                _ => None,
            }) {
                Some(RefOr::T(Schema::Array(a))) => {
                    a.min_items = Some(min);
                    a.max_items = Some(max);
                }
                _ => panic!("{schema}.{field} is an array"),
            };
        // `routes::evaluations::compare`.
        items("CompareRequest", "policies", 1, routes::evaluations::MAX_COMPARED);
        // `course::widget::Experiment::new`: 2 values at least, one job each.
        items(
            "CreateExperiment",
            "values",
            2,
            crate::course::widget::MAX_EXPERIMENT_VALUES,
        );
        // `GET /api/jobs`'s page: clamped, not refused.
        use routes::jobs::{DEFAULT_PAGE, MAX_PAGE};
        let limit = parameter(openapi, "list_jobs", "limit");
        limit.description = Some(format!(
            "Jobs per page: default {DEFAULT_PAGE}; a value below 1 or above {MAX_PAGE} counts as that end."
        ));
    }
}

/// Parameter `name` of operation `id`.
fn parameter<'a>(
    openapi: &'a mut utoipa::openapi::OpenApi,
    id: &str,
    name: &str,
) -> &'a mut utoipa::openapi::path::Parameter {
    openapi
        .paths
        .paths
        .values_mut()
        .flat_map(operations)
        .filter(|(_, op)| op.operation_id.as_deref() == Some(id))
        .flat_map(|(_, op)| op.parameters.iter_mut().flatten())
        .find(|p| p.name == name)
        .unwrap_or_else(|| panic!("{id} has no parameter {name}"))
}

/// The object schema `schema`'s property `field` (through `Option`'s `null`).
fn property<'a>(
    schemas: &'a mut std::collections::BTreeMap<String, RefOr<Schema>>,
    schema: &str,
    field: &str,
) -> &'a mut Object {
    match schemas.get_mut(schema) {
        Some(RefOr::T(Schema::Object(o))) => match o.properties.get_mut(field) {
            Some(RefOr::T(Schema::Object(p))) => p,
            _ => panic!("{schema} has no plain property {field}"),
        },
        _ => panic!("no object schema {schema}"),
    }
}

/// Calls `f` on every schema of the document, depth first: the components, and each operation's
/// parameters, bodies, responses and their headers.
fn each_schema(openapi: &mut utoipa::openapi::OpenApi, f: &mut impl FnMut(&mut Schema)) {
    if let Some(components) = &mut openapi.components {
        components.schemas.values_mut().for_each(|s| walk(s, f));
    }
    for item in openapi.paths.paths.values_mut() {
        for op in operations(item).into_iter().map(|(_, op)| op) {
            for p in op.parameters.iter_mut().flatten() {
                p.schema.iter_mut().for_each(|s| walk(s, f));
            }
            if let Some(body) = &mut op.request_body {
                body.content
                    .values_mut()
                    .filter_map(|c| c.schema.as_mut())
                    .for_each(|s| walk(s, f));
            }
            for response in op.responses.responses.values_mut() {
                if let RefOr::T(r) = response {
                    r.content
                        .values_mut()
                        .filter_map(|c| c.schema.as_mut())
                        .for_each(|s| walk(s, f));
                    r.headers.values_mut().for_each(|h| walk(&mut h.schema, f));
                }
            }
        }
    }
}

fn walk(schema: &mut RefOr<Schema>, f: &mut impl FnMut(&mut Schema)) {
    let RefOr::T(schema) = schema else { return };
    f(schema);
    match schema {
        Schema::Object(o) => {
            o.properties.values_mut().for_each(|s| walk(s, f));
            if let Some(AdditionalProperties::RefOr(s)) = o.additional_properties.as_deref_mut() {
                walk(s, f);
            }
        }
        Schema::Array(a) => {
            if let ArrayItems::RefOrSchema(items) = &mut a.items {
                walk(items, f);
            }
        }
        Schema::OneOf(x) => x.items.iter_mut().for_each(|s| walk(s, f)),
        Schema::AllOf(x) => x.items.iter_mut().for_each(|s| walk(s, f)),
        Schema::AnyOf(x) => x.items.iter_mut().for_each(|s| walk(s, f)),
        _ => {}
    }
}

/// Each operation of a path with its method's name.
fn operations(item: &mut utoipa::openapi::path::PathItem) -> Vec<(&'static str, &mut Operation)> {
    [
        ("get", &mut item.get),
        ("put", &mut item.put),
        ("post", &mut item.post),
        ("delete", &mut item.delete),
        ("patch", &mut item.patch),
        ("head", &mut item.head),
        ("options", &mut item.options),
        ("trace", &mut item.trace),
    ]
    .into_iter()
    .filter_map(|(method, op)| op.as_mut().map(|op| (method, op)))
    .collect()
}

/// Operations that reach neither the store nor anything else that can fail: no 500.
const INFALLIBLE: &[&str] = &[
    "openapi_document",
    "healthz",
    "script_templates",
    "badge_class",
    "badge_issuer",
    "check_env",
];

/// Operations that read with GET but write as they go (the grader stores its held-out evaluations).
const WRITING_READS: &[&str] = &[
    "get_checklist",
    "instructor_grades",
    "instructor_grades_csv",
    "instructor_student",
];

/// The errors every operation of a kind can answer, whatever its handler does, written here once rather
/// than in each `#[utoipa::path]` (which lists what is the handler's own):
///
/// - a path parameter: 400 `invalid_path` (`extract::Path`); a query string: 400 `invalid_query`
///   (`extract::Query`); a JSON body: 400 `invalid_json` and 413 `payload_too_large` (`extract::Json`;
///   a missing `Content-Type` is 400 too, never 415);
/// - a sign-in (`security`): 401 with the extractor's codes; a state-changing method with a cookie
///   session among its ways in: 403 `csrf` (`auth::check_csrf`);
/// - the store: 500 `internal`, and, for what writes, 507 `disk_full` and 503 `read_only` or `disk_error`;
/// - 429, 503 and 507 carry `Retry-After` (whole seconds) when waiting helps (`ApiError::with_retry_after`).
struct Errors;

impl Modify for Errors {
    fn modify(&self, openapi: &mut utoipa::openapi::OpenApi) {
        for item in openapi.paths.paths.values_mut() {
            for (method, op) in operations(item) {
                errors_of(method, op);
            }
        }
    }
}

fn errors_of(method: &str, op: &mut Operation) {
    use utoipa::openapi::path::ParameterIn;
    let id = op.operation_id.clone().unwrap_or_default();
    let has_in = |op: &Operation, place: ParameterIn| op.parameters.iter().flatten().any(|p| p.parameter_in == place);
    if has_in(op, ParameterIn::Path) {
        add_error(
            op,
            400,
            "invalid_path",
            "a path parameter is not of its type or is out of its range",
        );
    }
    if has_in(op, ParameterIn::Query) {
        add_error(
            op,
            400,
            "invalid_query",
            "a query parameter is not of its type or is out of its range",
        );
    }
    let json_body = op
        .request_body
        .as_ref()
        .is_some_and(|b| b.content.contains_key("application/json"));
    if json_body {
        add_error(
            op,
            400,
            "invalid_json",
            "the body is not JSON or not of its schema (a missing or unknown field, a value of the wrong type \
             or out of its range), or came without `Content-Type: application/json`",
        );
        add_error(op, 413, "payload_too_large", "the body is over 2 MB");
    }

    let schemes: Vec<String> = op
        .security
        .iter()
        .flatten()
        .flat_map(|r| match serde_json::to_value(r) {
            Ok(Value::Object(m)) if m.is_empty() => vec![String::new()],
            Ok(Value::Object(m)) => m.keys().cloned().collect(),
            _ => Vec::new(),
        })
        .collect();
    let has = |name: &str| schemes.iter().any(|s| s == name);
    let student = has("session") || has("bearer");
    if !schemes.is_empty() {
        let optional = has("");
        if student {
            if optional {
                add_error(
                    op,
                    401,
                    "invalid_token",
                    "a bearer token that does not exist or was revoked",
                );
            } else {
                add_error(op, 401, "sign_in_required", "the request is signed in as no student");
                add_error(
                    op,
                    401,
                    "invalid_token",
                    "a bearer token that does not exist or was revoked",
                );
            }
        } else if !optional {
            add_error(
                op,
                401,
                "instructor_required",
                "neither the instructor's token nor their session",
            );
        }
        let changes_state = !matches!(method, "get" | "head" | "options");
        if changes_state && (has("session") || has("instructor_session")) {
            add_error(
                op,
                403,
                "csrf",
                "signed in by the session cookie, without the session's `X-CSRF-Token`",
            );
        }
    }

    if !INFALLIBLE.contains(&id.as_str()) {
        add_error(op, 500, "internal", "the detail is in the server's log");
        let writes = !matches!(method, "get" | "head" | "options") || WRITING_READS.contains(&id.as_str());
        if writes {
            add_error(op, 507, "disk_full", "the server's disk is full");
            add_error(
                op,
                503,
                "read_only",
                "the server's disk is read-only, or it started on a full or read-only disk and only serves what \
                 it has",
            );
            add_error(op, 503, "disk_error", "writing failed; try again in a moment");
        }
    }

    for (status, response) in op.responses.responses.iter_mut() {
        if let ("429" | "503" | "507", RefOr::T(r)) = (status.as_str(), response) {
            r.headers.entry("Retry-After".to_string()).or_insert_with(|| {
                utoipa::openapi::HeaderBuilder::new()
                    .schema(
                        utoipa::openapi::ObjectBuilder::new()
                            .schema_type(Type::Integer)
                            .format(Some(SchemaFormat::Custom("uint64".to_string())))
                            .minimum(Some(1))
                            .maximum(Some(Number::UInt(usize::try_from(u64::MAX).expect("a 64-bit server"))))
                            .build(),
                    )
                    .description(Some(
                        "Seconds to wait before trying again, where waiting helps (not with `shutting_down`)."
                            .to_string(),
                    ))
                    .build()
            });
        }
    }
}

/// Lists error `code` under `status`: a new response, or one more code in the description of the one there.
fn add_error(op: &mut Operation, status: u16, code: &str, what: &str) {
    use utoipa::openapi::{ContentBuilder, Ref, ResponseBuilder};
    let line = format!("`{code}`: {what}.");
    match op.responses.responses.entry(status.to_string()) {
        std::collections::btree_map::Entry::Vacant(slot) => {
            slot.insert(RefOr::T(
                ResponseBuilder::new()
                    .description(line)
                    .content(
                        "application/json",
                        ContentBuilder::new()
                            .schema(Some(Ref::from_schema_name("ErrorBody")))
                            .build(),
                    )
                    .build(),
            ));
        }
        std::collections::btree_map::Entry::Occupied(mut slot) => {
            if let RefOr::T(r) = slot.get_mut() {
                if !r.description.contains(&format!("`{code}`")) {
                    r.description = format!("{} {line}", r.description.trim_end());
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn doc() -> Value {
        serde_json::from_str(document()).expect("the document is JSON")
    }

    /// Each integer of `v` (a schema, walked as JSON), with where it is.
    fn integers<'a>(v: &'a Value, at: String, out: &mut Vec<(String, &'a Value)>) {
        match v {
            Value::Object(m) => {
                let t = &m.get("type");
                let integer = matches!(t, Some(Value::String(s)) if s == "integer")
                    || matches!(t, Some(Value::Array(a)) if a.iter().any(|t| t == "integer"));
                if integer {
                    out.push((at.clone(), v));
                }
                for (k, x) in m {
                    integers(x, format!("{at}/{k}"), out);
                }
            }
            Value::Array(a) => {
                for (i, x) in a.iter().enumerate() {
                    integers(x, format!("{at}/{i}"), out);
                }
            }
            _ => {}
        }
    }

    #[test]
    fn openapi_every_integer_states_its_format_and_range() {
        let doc = doc();
        let mut found = Vec::new();
        integers(&doc, String::new(), &mut found);
        assert!(found.len() > 100, "{}", found.len());
        for (at, schema) in found {
            let format = schema["format"].as_str().unwrap_or_else(|| panic!("{at}: no format"));
            let (lo, hi): (i128, i128) = match format {
                "uint64" => (0, u64::MAX.into()),
                "uint32" => (0, u32::MAX.into()),
                "uint8" => (0, u8::MAX.into()),
                "int64" => (i64::MIN.into(), i64::MAX.into()),
                "int32" => (i32::MIN.into(), i32::MAX.into()),
                other => panic!("{at}: format {other}"),
            };
            let bound = |k: &str| -> i128 {
                let v = &schema[k];
                v.as_i64()
                    .map(i128::from)
                    .or(v.as_u64().map(i128::from))
                    .unwrap_or_else(|| panic!("{at}: {k} is {v}"))
            };
            let (min, max) = (bound("minimum"), bound("maximum"));
            assert!(lo <= min && min <= max && max <= hi, "{at}: {min}..={max} in {format}");
        }
        // The seeds are `u64`s: every value of one is accepted.
        let s = &doc["components"]["schemas"];
        for (schema, field) in [
            ("CreateJob", "seed"),
            ("EvalRequest", "seed"),
            ("CompareRequest", "seed"),
        ] {
            let seed = &s[schema]["properties"][field];
            assert_eq!(seed["format"], "uint64", "{schema}.{field}");
            assert_eq!(seed["maximum"], u64::MAX, "{schema}.{field}");
            assert_eq!(seed["minimum"], 0, "{schema}.{field}");
        }
        assert_eq!(
            s["CreateJob"]["properties"]["n_envs"]["maximum"],
            crate::rl::ppo::config::MAX_N_ENVS
        );
        assert_eq!(
            s["CompareRequest"]["properties"]["policies"]["maxItems"],
            routes::evaluations::MAX_COMPARED
        );
    }

    #[test]
    fn openapi_derived_errors_are_listed() {
        let doc = doc();
        for (path, item) in doc["paths"].as_object().unwrap() {
            for (method, op) in item.as_object().unwrap() {
                let responses = &op["responses"];
                let what = format!("{method} {path}");
                let lists = |status: &str, code: &str| {
                    responses[status]["description"]
                        .as_str()
                        .is_some_and(|d| d.contains(&format!("`{code}`")))
                };
                let has_param_in = |place: &str| {
                    op["parameters"]
                        .as_array()
                        .is_some_and(|ps| ps.iter().any(|p| p["in"] == place))
                };
                if has_param_in("path") {
                    assert!(lists("400", "invalid_path"), "{what}");
                }
                if has_param_in("query") {
                    assert!(lists("400", "invalid_query"), "{what}");
                }
                if op["requestBody"]["content"].get("application/json").is_some() {
                    assert!(
                        lists("400", "invalid_json") && lists("413", "payload_too_large"),
                        "{what}"
                    );
                }
                let security = op["security"].as_array().cloned().unwrap_or_default();
                let cookie = security
                    .iter()
                    .any(|r| r.get("session").is_some() || r.get("instructor_session").is_some());
                if cookie && method != "get" {
                    assert!(lists("403", "csrf"), "{what}");
                }
                for status in ["429", "503", "507"] {
                    if responses.get(status).is_some() {
                        assert!(
                            responses[status]["headers"].get("Retry-After").is_some(),
                            "{what} {status}"
                        );
                    }
                }
            }
        }
    }
}
