//! Evaluating a job's model on the server, with the random baseline on the same seeds: every
//! number a student sees (or a grade uses) is computed here, never in the browser.

use axum::extract::State;
use axum::http::StatusCode;
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use axum::Router;

use serde::{Deserialize, Serialize};

use super::{next_before, owned_job, readable_job, RecordsQuery};
use crate::jobs::evaluation::{compare_policies, ComparedPolicy};
use crate::jobs::{evaluate_with_baseline, EvalRequest};
use crate::rl::baselines::{baseline, baselines_for};
use crate::rl::checkpoint::load_model;
use crate::rl::env::MakeOptions;
use crate::rl::env::DT;
use crate::rl::eval::{evaluate_policy, Agent, PolicyAgent};
use crate::store::{self, Evaluation, NewComparison, NewEvaluation};
use crate::web::auth::{Reader, Student};
use crate::web::error::{ApiError, ErrorBody};
use crate::web::extract::{Json, Path, Query};
use crate::web::rate_limit::Action;
use crate::web::state::AppState;
use crate::web::widgets::{lesson_widget, WidgetUse};

pub fn routes() -> Router<AppState> {
    Router::new()
        .route("/jobs/{id}/evaluate", post(evaluate))
        .route("/jobs/{id}/evaluations", get(list))
        .route("/evaluations", get(widget_evaluations))
        .route("/jobs/{id}/episode", get(episode))
        .route("/envs/{id}/compare", post(compare))
        .route("/comparisons", get(comparisons))
}

/// `POST /api/jobs/{id}/evaluate`'s body: an [`EvalRequest`] (every field optional, SB3's
/// `evaluate_policy` defaults) and the widget that asks.
#[derive(Clone, Debug, Deserialize, utoipa::ToSchema)]
#[serde(default, deny_unknown_fields)]
#[schema(default)]
pub struct EvaluateBody {
    /// Episodes to play, from 1 to `MAX_EVAL_EPISODES`.
    pub n_eval_episodes: u32,
    /// Take the most likely action (as SB3's `evaluate_policy`); `false` samples from the policy.
    pub deterministic: bool,
    /// Episode `k` resets with `seed + k`.
    pub seed: u64,
    /// How many of the episodes to return step by step: from 0 to `MAX_TRAJECTORIES`, and no more than
    /// `n_eval_episodes`.
    pub n_trajectories: u32,
    /// The lesson's `evaluate` widget that asks (`<lesson slug>/<key>`), so that it shows the evaluation again.
    pub widget: Option<String>,
}

impl Default for EvaluateBody {
    fn default() -> Self {
        let r = EvalRequest::default();
        EvaluateBody {
            n_eval_episodes: r.n_eval_episodes,
            deterministic: r.deterministic,
            seed: r.seed,
            n_trajectories: r.n_trajectories,
            widget: None,
        }
    }
}

/// Evaluate a job's policy
///
/// `POST /api/jobs/{id}/evaluate` with an `EvalRequest` (every field optional): evaluates the
/// job's newest policy (its model, or while it trains its latest checkpoint), stores the result and
/// answers it (201). The random policy is evaluated on the same reset seeds as the `baseline`. The body may
/// be left out (no `Content-Type`): SB3's `evaluate_policy` defaults, 10 deterministic episodes from seed 0,
/// the first 5 step by step.
#[utoipa::path(
    post,
    path = "/api/jobs/{id}/evaluate",
    tag = "evaluations",
    operation_id = "evaluate_job",
    security(("session" = []), ("bearer" = [])),
    params(("id" = i64, Path, description = "The job's id.")),
    request_body(content = Option<EvaluateBody>, content_type = "application/json"),
    responses(
        (status = 201, description = "The stored evaluation.", body = Evaluation),
        (status = 400, description = "`invalid_path`, or `invalid_json` (not JSON, an unknown field, a wrong \
            type, or a body sent with another `Content-Type`).", body = ErrorBody),
        (status = 404, description = "`job_not_found`, or `model_not_found`: the job has saved neither a model nor a checkpoint.",
            body = ErrorBody),
        (status = 413, description = "`payload_too_large`.", body = ErrorBody),
        (status = 422, description = "`invalid_evaluation` (`field`: `n_eval_episodes` or `n_trajectories`), \
            `invalid_widget` (not an `evaluate` widget of the course), `script_error` (a script env that no \
            longer builds).", body = ErrorBody),
        (status = 429, description = "`rate_limited`: more evaluations in a short time than the server takes \
            from one student (`Retry-After` says when to try again).", body = ErrorBody),
        (status = 500, description = "`internal`.", body = ErrorBody),
    )
)]
async fn evaluate(
    State(state): State<AppState>,
    student: Student,
    Path(id): Path<i64>,
    body: Option<Json<EvaluateBody>>,
) -> Result<Response, ApiError> {
    state.rate_limits.check(Action::Evaluate, &student.owner)?;
    owned_job(&state, &student, id).await?;
    let body = body.map(|Json(b)| b).unwrap_or_default();
    let widget = body
        .widget
        .map(|w| lesson_widget(&state.course, &w, WidgetUse::Evaluation).map(|w| w.id.clone()))
        .transpose()?;
    let request = EvalRequest {
        n_eval_episodes: body.n_eval_episodes,
        deterministic: body.deterministic,
        seed: body.seed,
        n_trajectories: body.n_trajectories,
    };
    request
        .validate()
        .map_err(|e| ApiError::unprocessable("invalid_evaluation", e.message).with_field(e.field))?;
    let (job, num_timesteps, path) = state.jobs.newest_policy(id).await?;
    // Evaluations run beside training, a few at a time, never on tokio's workers.
    let _slot = state.jobs.evaluation_slot().await;
    let env_id = job.env_id.clone();
    let options = crate::web::scripts::make_options(&state.jobs, &job.owner, &env_id).await?;
    let req = request.clone();
    let report = tokio::task::spawn_blocking(move || {
        let (policy, _) = load_model(&path).map_err(|e| ApiError::internal(e.to_string()))?;
        evaluate_with_baseline(&policy, &env_id, &options, &req).map_err(ApiError::from)
    })
    .await
    .map_err(ApiError::internal)??;
    let new = NewEvaluation {
        job_id: id,
        num_timesteps,
        n_eval_episodes: request.n_eval_episodes,
        deterministic: request.deterministic,
        seed: request.seed,
        result: report.result,
        baseline: Some(report.baseline),
        widget,
    };
    let stored = state.jobs.store_evaluation(new).await?;
    Ok((StatusCode::CREATED, axum::Json(stored)).into_response())
}

/// List a job's evaluations
///
/// `GET /api/jobs/{id}/evaluations`, newest first: the final one (taken when the job finished) and every
/// `POST /api/jobs/{id}/evaluate`.
#[utoipa::path(
    get,
    path = "/api/jobs/{id}/evaluations",
    tag = "evaluations",
    operation_id = "list_job_evaluations",
    security(("session" = []), ("bearer" = []), ("instructor" = []), ("instructor_session" = [])),
    params(("id" = i64, Path, description = "The job's id.")),
    responses(
        (status = 200, description = "The evaluations.", body = crate::web::openapi::EvaluationList),
        (status = 400, description = "`invalid_path`.", body = ErrorBody),
        (status = 404, description = "`job_not_found`.", body = ErrorBody),
        (status = 500, description = "`internal`.", body = ErrorBody),
    )
)]
async fn list(State(state): State<AppState>, reader: Reader, Path(id): Path<i64>) -> Result<Response, ApiError> {
    readable_job(&state, &reader, id).await?;
    let mut evaluations = state.jobs.with_store(move |s| s.list_evaluations(id)).await?;
    evaluations.reverse();
    Ok(axum::Json(serde_json::json!({ "evaluations": evaluations })).into_response())
}

/// `GET /api/jobs/{id}/episode`'s query.
#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[into_params(parameter_in = Query)]
pub struct EpisodeQuery {
    /// The episode's reset seed (default 0).
    #[serde(default)]
    #[param(default = 0)]
    pub seed: u64,
    /// Play the checkpoint (or model) saved at this step count, as `GET /api/jobs/{id}/checkpoints` lists
    /// them; by default the newest policy.
    pub num_timesteps: Option<u64>,
    /// The most likely action, as `evaluate_policy` (default); `false` samples.
    #[serde(default = "yes")]
    #[param(default = true)]
    pub deterministic: bool,
}

fn yes() -> bool {
    true
}

/// `GET /api/jobs/{id}/episode`'s body: one episode of the policy, step by step.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct EpisodeView {
    pub job_id: i64,
    pub env_id: String,
    /// The step count of the policy that played.
    pub num_timesteps: u64,
    pub deterministic: bool,
    /// Steps played.
    pub length: usize,
    /// The reset seed.
    pub seed: u64,
    /// The sum of the rewards.
    #[serde(rename = "return")]
    pub ep_return: f64,
    /// Whether it reached the goal, where the env has one.
    pub success: Option<bool>,
    /// The env's `render_state` after reset and after every step (`length + 1` of them).
    #[schema(value_type = Vec<Object>)]
    pub states: Vec<serde_json::Value>,
    /// Each step's action: an integer (`Discrete`) or an array of numbers (`Box`).
    #[schema(value_type = Vec<serde_json::Value>)]
    pub actions: Vec<crate::rl::space::OwnedAction>,
    /// Each step's reward.
    pub rewards: Vec<f64>,
    /// Why the episode ended, in Portuguese.
    pub end_reason: Option<String>,
}

/// Play an episode of a job's policy
///
/// One episode of the job's newest policy (or of the checkpoint saved at `num_timesteps`) from the reset
/// `seed`, step by step: what the pages' "Ver o agente" plays, at the env's real speed (`layout.dt` of
/// `GET /api/envs/{id}`). Nothing is stored.
#[utoipa::path(
    get,
    path = "/api/jobs/{id}/episode",
    tag = "evaluations",
    operation_id = "play_episode",
    security(("session" = []), ("bearer" = []), ("instructor" = []), ("instructor_session" = [])),
    params(("id" = i64, Path, description = "The job's id."), EpisodeQuery),
    responses(
        (status = 200, description = "The episode.", body = EpisodeView),
        (status = 400, description = "`invalid_path`, `invalid_query`.", body = ErrorBody),
        (status = 404, description = "`job_not_found`, `model_not_found` (no policy saved yet, or none at \
            `num_timesteps`).", body = ErrorBody),
        (status = 500, description = "`internal`.", body = ErrorBody),
    )
)]
async fn episode(
    State(state): State<AppState>,
    reader: Reader,
    Path(id): Path<i64>,
    Query(q): Query<EpisodeQuery>,
) -> Result<Response, ApiError> {
    readable_job(&state, &reader, id).await?;
    let (job, num_timesteps, path) = state.jobs.policy_file(id, q.num_timesteps).await?;
    let _slot = state.jobs.evaluation_slot().await;
    let env_id = job.env_id.clone();
    let (seed, deterministic) = (q.seed, q.deterministic);
    let played = tokio::task::spawn_blocking(move || {
        let (policy, _) = load_model(&path).map_err(|e| ApiError::internal(e.to_string()))?;
        let mut agent = PolicyAgent::new(&policy, deterministic, seed);
        evaluate_policy(&mut agent, &env_id, &MakeOptions::default(), 1, seed, 1).map_err(ApiError::from)
    })
    .await
    .map_err(ApiError::internal)??;
    let t = played
        .trajectories
        .into_iter()
        .next()
        .ok_or_else(|| ApiError::internal("no trajectory"))?;
    Ok(axum::Json(EpisodeView {
        job_id: id,
        env_id: job.env_id,
        num_timesteps,
        deterministic,
        length: t.rewards.len(),
        seed: t.seed,
        ep_return: t.ep_return,
        success: t.success,
        states: t.states,
        actions: t.actions,
        rewards: t.rewards,
        end_reason: t.end_reason,
    })
    .into_response())
}

/// `GET /api/evaluations`'s body.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct EvaluationPage {
    /// Newest first.
    pub evaluations: Vec<Evaluation>,
    /// When the page is full: pass it as `before` for the next page.
    pub next_before: Option<i64>,
}

/// List a widget's evaluations
///
/// The evaluations the caller asked for from a lesson's `evaluate` widget (`widget`), on their own jobs,
/// newest first: what the widget shows again after a reload.
#[utoipa::path(
    get,
    path = "/api/evaluations",
    tag = "evaluations",
    operation_id = "list_widget_evaluations",
    params(
        ("widget" = String, Query, description = "The lesson widget (`<lesson slug>/<key>`)."),
        ("before" = Option<i64>, Query, description = "Only those older than this id: the previous page's `next_before`."),
        ("limit" = Option<usize>, Query,
            description = "Per page: default 20; a value below 1 or above 100 counts as that end."),
    ),
    security(("session" = []), ("bearer" = [])),
    responses(
        (status = 200, description = "A page of evaluations.", body = EvaluationPage),
        (status = 400, description = "`invalid_query` (`widget` is required).", body = ErrorBody),
    )
)]
async fn widget_evaluations(
    State(state): State<AppState>,
    student: Student,
    Query(q): Query<RecordsQuery>,
) -> Result<Response, ApiError> {
    let owner = student.owner;
    let widget = q.required_widget()?;
    let limit = q.limit();
    let evaluations = state
        .jobs
        .with_store(move |s| s.widget_evaluations(&owner, &widget, q.before, limit))
        .await?;
    Ok(axum::Json(EvaluationPage {
        next_before: next_before(&evaluations, limit, |e| e.id),
        evaluations,
    })
    .into_response())
}

/// A policy to compare: `"random"`, a baseline's name, or `{"job": id}` for a job's newest policy.
#[derive(Clone, Debug, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(untagged)]
pub enum PolicyRef {
    Named(String),
    Job { job: i64 },
}

/// `POST /api/envs/{id}/compare`'s body: the policies, and the evaluation every one gets.
#[derive(Clone, Debug, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct CompareRequest {
    /// 1 to [`MAX_COMPARED`] policies.
    pub policies: Vec<PolicyRef>,
    /// Episodes each policy plays, from 1 to `MAX_EVAL_EPISODES`.
    #[serde(default = "compare_episodes")]
    #[schema(default = compare_episodes)]
    pub n_eval_episodes: u32,
    /// Episode `k` resets with `seed + k`; by default seeds no training run resets with.
    #[serde(default = "compare_seed")]
    #[schema(default = compare_seed)]
    pub seed: u64,
    /// Episodes returned step by step: from 0 to `MAX_TRAJECTORIES`, and no more than `n_eval_episodes`.
    #[serde(default = "compare_trajectories")]
    #[schema(default = compare_trajectories)]
    pub n_trajectories: u32,
    /// The lesson's `compare` widget that asks (`<lesson slug>/<key>`), so that it shows the comparison again.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub widget: Option<String>,
}

/// Most policies in one comparison.
pub const MAX_COMPARED: usize = 6;

fn compare_episodes() -> u32 {
    100
}
fn compare_seed() -> u64 {
    1_000_000
}
fn compare_trajectories() -> u32 {
    5
}

/// Compare policies on the same seeds
///
/// `POST /api/envs/{id}/compare`: evaluates each policy (deterministic, as `evaluate_policy`) on the
/// same reset seeds, and answers, in the request's order, success and collision rates, mean time to the
/// goal and path length over the successful episodes, and the first `n_trajectories` episodes step by step.
/// The comparison is kept: `GET /api/comparisons?widget=…` lists it.
#[utoipa::path(
    post,
    path = "/api/envs/{id}/compare",
    tag = "evaluations",
    operation_id = "compare_policies",
    security(("session" = []), ("bearer" = [])),
    params(("id" = String, Path, description = "An env id.", example = "ReachGoal-v1")),
    request_body(content = CompareRequest, content_type = "application/json"),
    responses(
        (status = 200, description = "One line per policy, as stored.", body = ComparisonView),
        (status = 400, description = "`invalid_json`.", body = ErrorBody),
        (status = 404, description = "`unknown_env`, `job_not_found`, `model_not_found`.", body = ErrorBody),
        (status = 422, description = "`invalid_evaluation` (`field`: `policies`, `n_eval_episodes` or \
            `n_trajectories`), `unknown_policy`, `env_mismatch`, `invalid_widget`.", body = ErrorBody),
        (status = 429, description = "`rate_limited`: more new jobs, experiments and comparisons in a short time \
            than the server takes from one student (`Retry-After` says when to try again).", body = ErrorBody),
        (status = 503, description = "`read_only`: the server started on a full or read-only disk and only \
            serves what it has.", body = ErrorBody),
        (status = 507, description = "`disk_full`: the server's disk is full.", body = ErrorBody),
    )
)]
async fn compare(
    State(state): State<AppState>,
    Path(env_id): Path<String>,
    student: Student,
    Json(mut request): Json<CompareRequest>,
) -> Result<Response, ApiError> {
    state.rate_limits.check(Action::CreateJob, &student.owner)?;
    let env_id = state.envs.get(&env_id)?.id.to_string();
    request.widget = request
        .widget
        .take()
        .map(|w| lesson_widget(&state.course, &w, WidgetUse::Comparison).map(|w| w.id.clone()))
        .transpose()?;
    let eval = EvalRequest {
        n_eval_episodes: request.n_eval_episodes,
        deterministic: true,
        seed: request.seed,
        n_trajectories: request.n_trajectories,
    };
    eval.validate()
        .map_err(|e| ApiError::unprocessable("invalid_evaluation", e.message).with_field(e.field))?;
    if request.policies.is_empty() || request.policies.len() > MAX_COMPARED {
        return Err(
            ApiError::unprocessable("invalid_evaluation", format!("compare de 1 a {MAX_COMPARED} políticas"))
                .with_field("policies"),
        );
    }
    let mut files = Vec::new();
    for p in &request.policies {
        match p {
            PolicyRef::Named(name) if baseline(name, &env_id, 0).is_none() => {
                return Err(ApiError::unprocessable(
                    "unknown_policy",
                    format!(
                        "a política \"{name}\" não existe para {env_id}; use {{\"job\": id}} ou uma de: {}",
                        baselines_for(&env_id).join(", ")
                    ),
                )
                .with_field("policies"))
            }
            PolicyRef::Named(name) => files.push((name.clone(), None)),
            PolicyRef::Job { job } => {
                owned_job(&state, &student, *job).await?;
                let (row, _, path) = state.jobs.newest_policy(*job).await?;
                if row.env_id != env_id {
                    return Err(ApiError::unprocessable(
                        "env_mismatch",
                        format!("o treino {job} é de {}, não de {env_id}", row.env_id),
                    )
                    .with_field("policies"));
                }
                files.push((format!("job:{job}"), Some(path)));
            }
        }
    }
    let _slot = state.jobs.evaluation_slot().await;
    let env = env_id.clone();
    let lines = tokio::task::spawn_blocking(move || {
        let env_id = env;
        let policies = files
            .into_iter()
            .map(|(name, path)| {
                let policy = path.map(|p| load_model(&p).map(|(policy, _)| policy)).transpose();
                Ok((name, policy.map_err(|e| ApiError::internal(e.to_string()))?))
            })
            .collect::<Result<Vec<_>, ApiError>>()?;
        let agents = policies
            .iter()
            .map(|(name, policy)| {
                let agent: Box<dyn Agent + '_> = match policy {
                    Some(p) => Box::new(PolicyAgent::new(p, true, eval.seed)),
                    None => baseline(name, &env_id, eval.seed).expect("checked above"),
                };
                (name.clone(), agent)
            })
            .collect();
        compare_policies(&env_id, agents, &eval, DT).map_err(ApiError::from)
    })
    .await
    .map_err(ApiError::internal)??;
    let comparison = Comparison {
        env: env_id.clone(),
        n_eval_episodes: request.n_eval_episodes,
        seed: request.seed,
        policies: lines,
    };
    let new = NewComparison {
        owner: student.owner,
        widget: request.widget.clone(),
        env_id,
        request: serde_json::to_value(&request).expect("a request is plain data"),
        result: serde_json::to_value(&comparison).expect("a comparison is plain data"),
    };
    let stored = state.jobs.with_store(move |s| s.insert_comparison(&new)).await?;
    Ok(axum::Json(ComparisonView::from_row(stored)?).into_response())
}

/// A comparison's lines: the env, the evaluation every policy got, and one line per policy.
#[derive(Clone, Debug, Serialize, Deserialize, utoipa::ToSchema)]
pub struct Comparison {
    pub env: String,
    pub n_eval_episodes: u32,
    /// Episode `k` of every policy reset with `seed + k`.
    pub seed: u64,
    /// In the request's order.
    pub policies: Vec<ComparedPolicy>,
}

/// A stored comparison, as `POST /api/envs/{id}/compare` answers it and `GET /api/comparisons` lists it.
#[derive(Clone, Debug, Serialize, utoipa::ToSchema)]
pub struct ComparisonView {
    pub id: i64,
    /// Unix milliseconds.
    pub created_ms: i64,
    /// The lesson widget that asked for it, if any.
    pub widget: Option<String>,
    #[serde(flatten)]
    pub comparison: Comparison,
}

impl ComparisonView {
    fn from_row(row: store::Comparison) -> Result<ComparisonView, ApiError> {
        Ok(ComparisonView {
            id: row.id,
            created_ms: row.created_ms,
            widget: row.widget,
            comparison: serde_json::from_value(row.result).map_err(ApiError::internal)?,
        })
    }
}

/// `GET /api/comparisons`'s body.
#[derive(Debug, Serialize, utoipa::ToSchema)]
pub struct ComparisonPage {
    /// Newest first.
    pub comparisons: Vec<ComparisonView>,
    /// When the page is full: pass it as `before` for the next page.
    pub next_before: Option<i64>,
}

/// List a widget's comparisons
///
/// The comparisons the caller made from a lesson's `compare` widget (`widget`), newest first.
#[utoipa::path(
    get,
    path = "/api/comparisons",
    tag = "evaluations",
    operation_id = "list_comparisons",
    params(
        ("widget" = String, Query, description = "The lesson widget (`<lesson slug>/<key>`)."),
        ("before" = Option<i64>, Query, description = "Only those older than this id: the previous page's `next_before`."),
        ("limit" = Option<usize>, Query,
            description = "Per page: default 20; a value below 1 or above 100 counts as that end."),
    ),
    security(("session" = []), ("bearer" = [])),
    responses(
        (status = 200, description = "A page of comparisons.", body = ComparisonPage),
        (status = 400, description = "`invalid_query` (`widget` is required).", body = ErrorBody),
    )
)]
async fn comparisons(
    State(state): State<AppState>,
    student: Student,
    Query(q): Query<RecordsQuery>,
) -> Result<Response, ApiError> {
    let owner = student.owner;
    let widget = q.required_widget()?;
    let limit = q.limit();
    let rows = state
        .jobs
        .with_store(move |s| s.list_comparisons(&owner, &widget, q.before, limit))
        .await?;
    let next_before = next_before(&rows, limit, |c| c.id);
    let comparisons = rows
        .into_iter()
        .map(ComparisonView::from_row)
        .collect::<Result<_, _>>()?;
    Ok(axum::Json(ComparisonPage {
        comparisons,
        next_before,
    })
    .into_response())
}
