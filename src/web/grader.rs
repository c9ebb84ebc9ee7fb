//! The grader: evaluates each student's models on held-out seeds, and gathers the evidence the
//! checklist's rules read ([`crate::course::grading`]).
//!
//! Held-out seeds come from the server's grading secret, per student and env
//! ([`Secrets::derived_seed`]): every model a student has of one env meets the same episodes (so
//! their models compare fairly), nobody can choose them, and they never reach the browser. A
//! job's model is evaluated once, when the job finishes (a task follows the pool's end signal,
//! and a pass at start-up catches up on jobs that finished while no grader ran); an uploaded SB3
//! model, when it is uploaded. The evaluations run on blocking threads, a few at a time.

use std::sync::Arc;

use serde_json::Value;
use tokio::sync::broadcast::error::RecvError;
use tokio::sync::Mutex;

use crate::course::checklist::{self, CARTPOLE_EPISODES, GRADED_ENVS, HELDOUT_EPISODES, MINI_PROJECT_BASELINE};
use crate::course::grading::{self, Evidence, ItemGrade};
use crate::course::scripts::{parse_env_id, NAMESPACE};
use crate::rl::baselines::baseline;
use crate::rl::checkpoint::load_model;
use crate::rl::env::{EnvError, MakeOptions};
use crate::rl::eval::{evaluate_policy, PolicyAgent};
use crate::rl::ppo::policy::ActorCritic;
use crate::store::{self, JobFilter, NewHeldout};
use crate::web::auth::Secrets;
use crate::web::error::ApiError;
use crate::web::jobs_service::JobsService;
use crate::web::scripts;

pub struct Grader {
    jobs: Arc<JobsService>,
    secrets: Arc<Secrets>,
    /// One catch-up pass at a time, so that no model is evaluated twice at once.
    pass: Mutex<()>,
}

/// What a held-out evaluation found: the model's result and, where a rule compares, the baseline's.
pub struct Heldout {
    pub n_episodes: u32,
    pub result: Value,
    pub baseline: Option<Value>,
}

impl Heldout {
    /// The row that records this evaluation of `owner`'s model of `env_id` (a job's or an upload's).
    fn record(self, owner: &str, env_id: &str, job_id: Option<store::JobId>, upload_id: Option<i64>) -> NewHeldout {
        NewHeldout {
            owner: owner.to_string(),
            job_id,
            upload_id,
            env_id: env_id.to_string(),
            n_episodes: self.n_episodes,
            result: self.result,
            baseline: self.baseline,
        }
    }
}

/// Episodes of a held-out evaluation on `env_id`.
pub fn heldout_episodes(env_id: &str) -> u32 {
    if env_id == "CartPole-v1" {
        CARTPOLE_EPISODES
    } else {
        HELDOUT_EPISODES
    }
}

/// The baseline a rule compares a model of `env_id` with: the mini-project's on ObstacleAvoid-v0,
/// the random policy on a student's own env.
fn rule_baseline(env_id: &str) -> Option<&'static str> {
    if env_id == "ObstacleAvoid-v0" {
        Some(MINI_PROJECT_BASELINE)
    } else if parse_env_id(env_id).is_some() {
        Some("random")
    } else {
        None
    }
}

/// Evaluates `policy` deterministically on `n` episodes of `env_id` built with `options` from
/// `seed` (episode `k` resets with `seed + k`), and the rule's baseline, if any, on the same
/// episodes. Blocking.
pub fn evaluate_heldout(
    policy: &ActorCritic,
    env_id: &str,
    options: &MakeOptions,
    seed: u64,
) -> Result<Heldout, EnvError> {
    let n = heldout_episodes(env_id);
    let mut agent = PolicyAgent::new(policy, true, seed);
    let result = evaluate_policy(&mut agent, env_id, options, n as usize, seed, 0)?;
    let baseline = match rule_baseline(env_id).and_then(|name| baseline(name, env_id, seed)) {
        Some(mut b) => Some(evaluate_policy(b.as_mut(), env_id, options, n as usize, seed, 0)?),
        None => None,
    };
    let json = |r| serde_json::to_value(r).expect("an EvalResult is plain data");
    Ok(Heldout {
        n_episodes: n,
        result: json(result),
        baseline: baseline.map(json),
    })
}

impl Grader {
    /// The service, with its task that evaluates models as jobs finish (and once now). Call from
    /// within the tokio runtime.
    pub fn start(jobs: Arc<JobsService>, secrets: Arc<Secrets>) -> Arc<Grader> {
        let grader = Arc::new(Grader {
            jobs,
            secrets,
            pass: Mutex::new(()),
        });
        let service = grader.clone();
        let mut ended = service.jobs.pool.ended();
        let closed = service.jobs.closed();
        tokio::spawn(async move {
            let work = async {
                service.catch_up().await;
                loop {
                    match ended.recv().await {
                        Ok(id) => service.settled(id).await,
                        Err(RecvError::Lagged(_)) => {}
                        Err(RecvError::Closed) => break,
                    }
                    service.catch_up().await;
                }
            };
            tokio::select! {
                () = work => {}
                () = closed => {}
            }
        });
        grader
    }

    /// Waits (a few seconds at most) until the store has job `id`'s end: the pool signals it before
    /// the store writer, which batches, has written the final status and the model's row.
    async fn settled(&self, id: store::JobId) {
        for _ in 0..50 {
            match self.jobs.with_store(move |s| s.get_job(id)).await {
                Ok(job) if !job.status.is_active() => return,
                Ok(_) => tokio::time::sleep(std::time::Duration::from_millis(100)).await,
                Err(_) => return,
            }
        }
    }

    /// The held-out seed of `owner`'s models of `env_id`.
    pub fn heldout_seed(&self, owner: &str, env_id: &str) -> u64 {
        self.secrets.derived_seed(&format!("heldout/{owner}/{env_id}"))
    }

    /// Evaluates every finished job the rules grade that has no held-out evaluation yet.
    pub async fn catch_up(&self) {
        let _one = self.pass.lock().await;
        let jobs = match self
            .jobs
            .with_store(|s| s.jobs_awaiting_heldout(GRADED_ENVS, NAMESPACE))
            .await
        {
            Ok(jobs) => jobs,
            Err(error) => {
                tracing::error!(%error, "grader: cannot list the jobs to evaluate");
                return;
            }
        };
        for job in jobs {
            if let Err(error) = self.evaluate_job(&job).await {
                tracing::error!(job = job.id, %error, "grader: held-out evaluation failed");
            }
        }
    }

    async fn evaluate_job(&self, job: &store::Job) -> Result<(), ApiError> {
        let (_, _, path) = self.jobs.newest_policy(job.id).await?;
        let seed = self.heldout_seed(&job.owner, &job.env_id);
        let options = scripts::make_options(&self.jobs, &job.owner, &job.env_id).await?;
        let env_id = job.env_id.clone();
        let _slot = self.jobs.evaluation_slot().await;
        let found = tokio::task::spawn_blocking(move || {
            let (policy, _) = load_model(&path).map_err(|e| ApiError::internal(e.to_string()))?;
            evaluate_heldout(&policy, &env_id, &options, seed).map_err(ApiError::from)
        })
        .await
        .map_err(ApiError::internal)??;
        let new = found.record(&job.owner, &job.env_id, Some(job.id), None);
        self.jobs.with_store(move |s| s.insert_heldout(&new)).await
    }

    /// Evaluates an uploaded model of `owner` on their held-out seeds and records it.
    pub async fn evaluate_upload(
        &self,
        owner: &str,
        upload_id: i64,
        env_id: &str,
        policy: ActorCritic,
    ) -> Result<store::HeldoutEvaluation, ApiError> {
        let seed = self.heldout_seed(owner, env_id);
        let env = env_id.to_string();
        let _slot = self.jobs.evaluation_slot().await;
        let found = tokio::task::spawn_blocking(move || evaluate_heldout(&policy, &env, &MakeOptions::default(), seed))
            .await
            .map_err(ApiError::internal)??;
        let new = found.record(owner, env_id, None, Some(upload_id));
        let owner = owner.to_string();
        self.jobs
            .with_store(move |s| {
                s.insert_heldout(&new)?;
                Ok(s.heldout_evaluations(&owner)?
                    .into_iter()
                    .find(|h| h.upload_id == Some(upload_id))
                    .expect("the evaluation just stored"))
            })
            .await
    }

    /// Everything of `owner`'s the rules read.
    pub async fn evidence(&self, owner: &str) -> Result<Evidence, ApiError> {
        let owner = owner.to_string();
        self.jobs
            .with_store(move |s| {
                let experiments = s.list_experiments(&owner, None, None, usize::MAX)?;
                let mut curve_means = Vec::new();
                for job in experiments.iter().flat_map(|x| x.runs.iter().filter_map(|r| r.job_id)) {
                    if let Some(m) = s.curve_mean(job)? {
                        curve_means.push((job, m));
                    }
                }
                Ok(Evidence {
                    jobs: s.list_jobs(&JobFilter::owner(&owner))?,
                    heldout: s.heldout_evaluations(&owner)?,
                    uploads: s.list_uploads(&owner)?,
                    evaluations: s.requested_evaluations(&owner)?,
                    trajectory_views: s.trajectory_views(&owner)?,
                    quiz_attempts: s.list_quiz_attempts(&owner, None)?,
                    experiments,
                    curve_means,
                    reports: s.list_reports(&owner)?,
                    overrides: s.overrides(&owner)?,
                    scripts: s.script_versions(&owner, None)?,
                })
            })
            .await
    }

    /// `owner`'s grades, from their evidence as it stands.
    pub async fn grades(&self, owner: &str) -> Result<Vec<ItemGrade>, ApiError> {
        Ok(grading::grade(&self.evidence(owner).await?))
    }

    /// `owner`'s grade of `item`.
    pub async fn grade_of(&self, owner: &str, item: &str) -> Result<ItemGrade, ApiError> {
        let grades = self.grades(owner).await?;
        grades
            .into_iter()
            .find(|g| g.item == item)
            .ok_or_else(|| unknown_item(item))
    }
}

/// 404 `unknown_item`, listing the items.
pub fn unknown_item(item: &str) -> ApiError {
    let ids: Vec<&str> = checklist::ITEMS.iter().map(|i| i.id).collect();
    ApiError::not_found(format!(
        "o checklist não tem o item \"{item}\"; os itens são: {}",
        ids.join(", ")
    ))
    .with_code("unknown_item")
    .with_field("item")
}
