//! The API's OpenAPI 3.1 document, served at `GET /api/openapi.json`.
//!
//! Each handler carries its own `#[utoipa::path]` (parameters, body, every status it can answer); the types
//! it reads and answers derive `utoipa::ToSchema` where they are defined. This module gathers them, and
//! holds the schemas of the bodies that handlers build as `serde_json::json!` (the lists, the metrics page)
//! and of the websocket's messages. `tests/api_openapi.rs` requests every documented operation from a live
//! server, so the document cannot list a route that does not exist, and checks the answers against these
//! schemas.

use std::sync::OnceLock;

use axum::http::header;
use axum::response::IntoResponse;
use axum::routing::get;
use axum::Router;
use serde::Serialize;
use serde_json::Value;
use utoipa::openapi::path::Operation;
use utoipa::openapi::schema::{Schema, SchemaType, Type};
use utoipa::openapi::{RefOr, Required};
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
        routes::stream::upgrade,
        routes::health::healthz,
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
    modifiers(&Tidy, &Security),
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

/// `GET /healthz`'s body.
#[derive(Serialize, ToSchema)]
pub struct Health {
    #[schema(example = "ok")]
    pub status: String,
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
        #[schema(value_type = Object)]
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
