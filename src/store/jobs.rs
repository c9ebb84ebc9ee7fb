//! Job rows: what to train, for whom, and where it stands.

use std::fmt;
use std::path::PathBuf;
use std::str::FromStr;

use rusqlite::types::{Assign, FromSql, FromSqlError, FromSqlResult, ToSql, ValueRef};
use rusqlite::{params, OptionalExtension, Row};
use serde::{Deserialize, Serialize};

use super::{get_json, get_u64, now_ms, to_json, to_sql_int, Result, Store, StoreError};
use crate::rl::callbacks::EvalSettings;
use crate::rl::ppo::PpoConfig;

/// A job's id (the row id; never reused, also after a delete).
pub type JobId = i64;

/// Where a job stands. The same names in Rust, JSON, SQL and JS.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum JobStatus {
    /// Waiting for a worker.
    Queued,
    /// Training on a worker.
    Running,
    /// Reached its total timesteps; final.
    Finished,
    /// Stopped by its owner; keeps the model trained so far; can be resumed.
    Stopped,
    /// Training failed (the error says why); final.
    Failed,
    /// The server stopped while it ran (shut down, or crashed); can be resumed from its last checkpoint.
    Interrupted,
}

impl JobStatus {
    pub const ALL: [JobStatus; 6] = [
        JobStatus::Queued,
        JobStatus::Running,
        JobStatus::Finished,
        JobStatus::Stopped,
        JobStatus::Failed,
        JobStatus::Interrupted,
    ];

    pub fn as_str(self) -> &'static str {
        match self {
            JobStatus::Queued => "queued",
            JobStatus::Running => "running",
            JobStatus::Finished => "finished",
            JobStatus::Stopped => "stopped",
            JobStatus::Failed => "failed",
            JobStatus::Interrupted => "interrupted",
        }
    }

    /// Queued or running: what counts against an owner's limit.
    pub fn is_active(self) -> bool {
        matches!(self, JobStatus::Queued | JobStatus::Running)
    }

    /// The statuses a job in this one may move to:
    ///
    /// | from        | to                                          |
    /// |-------------|---------------------------------------------|
    /// | queued      | running, stopped, failed (could not start), |
    /// |             | interrupted (the server shut down first)    |
    /// | running     | finished, stopped, failed, interrupted      |
    /// | stopped     | queued (resume)                             |
    /// | interrupted | queued (resume), stopped (give up resuming) |
    /// | finished    | — (final)                                   |
    /// | failed      | — (final)                                   |
    pub fn allowed_next(self) -> &'static [JobStatus] {
        use JobStatus::*;
        match self {
            Queued => &[Running, Stopped, Failed, Interrupted],
            Running => &[Finished, Stopped, Failed, Interrupted],
            Stopped => &[Queued],
            Interrupted => &[Queued, Stopped],
            Finished | Failed => &[],
        }
    }

    pub fn can_become(self, to: JobStatus) -> bool {
        self.allowed_next().contains(&to)
    }

    /// Nothing changes a finished or failed job any more.
    pub fn is_final(self) -> bool {
        self.allowed_next().is_empty()
    }
}

impl fmt::Display for JobStatus {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// The error of an unknown status name, worded for the API.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("status desconhecido '{0}'; os status são: queued, running, finished, stopped, failed, interrupted")]
pub struct UnknownStatus(pub String);

impl FromStr for JobStatus {
    type Err = UnknownStatus;
    fn from_str(s: &str) -> std::result::Result<Self, UnknownStatus> {
        JobStatus::ALL
            .into_iter()
            .find(|st| st.as_str() == s)
            .ok_or_else(|| UnknownStatus(s.to_string()))
    }
}

impl ToSql for JobStatus {
    fn to_sql(&self, a: Assign<'_>) -> rusqlite::Result<()> {
        self.as_str().to_sql(a)
    }
}

impl FromSql for JobStatus {
    fn column_result(value: ValueRef<'_>) -> FromSqlResult<Self> {
        value.as_str()?.parse().map_err(|e| FromSqlError::Other(Box::new(e)))
    }
}

/// What [`Store::create_job`] needs. The seed and the number of envs are the hyperparameters' own.
#[derive(Clone, Debug, PartialEq)]
pub struct NewJob {
    pub owner: String,
    pub env_id: String,
    /// The preset the hyperparameters started from, if any (`course`, `tuned`).
    pub preset: Option<String>,
    /// The resolved hyperparameters: preset, then the user's overrides, validated.
    pub hyperparameters: PpoConfig,
    pub total_timesteps: u64,
    /// The lesson widget that started it (`<lesson slug>/<key>`), if any.
    pub widget: Option<String>,
    /// Evaluations during training, if any (SB3's `EvalCallback`).
    pub evaluation: Option<EvalSettings>,
}

/// Which jobs [`Store::list_jobs`] answers: every filter that is set must hold. Newest first.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct JobFilter {
    pub owner: Option<String>,
    pub widget: Option<String>,
    pub env_id: Option<String>,
    /// Any of these statuses; all when empty.
    pub statuses: Vec<JobStatus>,
    /// Only jobs older than this one (the paging cursor: the last id of the previous page).
    pub before: Option<JobId>,
    pub limit: usize,
}

impl Default for JobFilter {
    fn default() -> Self {
        JobFilter {
            owner: None,
            widget: None,
            env_id: None,
            statuses: Vec::new(),
            before: None,
            limit: usize::MAX,
        }
    }
}

impl JobFilter {
    /// One owner's jobs, all of them.
    pub fn owner(owner: &str) -> JobFilter {
        JobFilter {
            owner: Some(owner.to_string()),
            ..JobFilter::default()
        }
    }
}

/// A job row.
#[derive(Clone, Debug, PartialEq, Serialize, utoipa::ToSchema)]
pub struct Job {
    #[schema(value_type = i64)]
    pub id: JobId,
    /// Who started it: the `X-Reforco-User` header of its `POST /api/jobs`, else `anonimo`.
    pub owner: String,
    pub env_id: String,
    /// The preset the hyperparameters started from (`course`, `tuned`).
    #[schema(value_type = Option<crate::web::openapi::PresetName>)]
    pub preset: Option<String>,
    /// The resolved hyperparameters, every one by its SB3 name: the preset, then the request's overrides.
    #[schema(value_type = Object, example = json!({"learning_rate": 0.0003, "n_steps": 2048, "batch_size": 64,
        "n_epochs": 10, "gamma": 0.99, "gae_lambda": 0.95, "clip_range": 0.2, "clip_range_vf": null,
        "normalize_advantage": true, "ent_coef": 0.0, "vf_coef": 0.5, "max_grad_norm": 0.5, "target_kl": null,
        "n_envs": 1, "seed": 0}))]
    pub hyperparameters: PpoConfig,
    /// Environment steps to train for, over all envs.
    pub total_timesteps: u64,
    pub seed: u64,
    pub n_envs: u32,
    pub status: JobStatus,
    /// Why it failed (or, for `interrupted`, what happened); `None` (`null`) otherwise.
    pub error: Option<String>,
    /// Unix milliseconds.
    pub created_ms: i64,
    /// When it first ran.
    pub started_ms: Option<i64>,
    /// When it last left `running` (finished, stopped, failed, interrupted); cleared when it runs again.
    pub finished_ms: Option<i64>,
    /// Progress so far: the step count of the last progress record.
    pub num_timesteps: u64,
    pub final_evaluation_id: Option<i64>,
    /// The lesson widget that started it (`<lesson slug>/<key>`); `null` for a job made by a script.
    pub widget: Option<String>,
    /// Evaluations during training (SB3's `EvalCallback`): `eval_freq` (steps of the vectorised env between
    /// them), `n_eval_episodes`, `seed` (episode `k` resets with `seed + k`) and `stop_at_reward` (or `null`);
    /// `null` for none.
    #[schema(value_type = Option<Object>, example = json!({"eval_freq": 500, "n_eval_episodes": 5,
        "seed": 2000000, "stop_at_reward": 475.0}))]
    pub evaluation: Option<EvalSettings>,
    /// Why a `finished` job ended before its `total_timesteps`: `reward_threshold` (an evaluation
    /// reached `evaluation.stop_at_reward`); `null` otherwise.
    pub stop_reason: Option<String>,
}

/// `stop_reason` of a job an evaluation ended by reaching its `stop_at_reward`.
pub const STOP_REWARD_THRESHOLD: &str = "reward_threshold";

const JOB_COLUMNS: &str = "id, owner, env_id, preset, hyperparameters, total_timesteps, seed, n_envs, status, error, \
                           created_ms, started_ms, finished_ms, num_timesteps, final_evaluation_id, widget, \
                           evaluation, stop_reason";

fn job_from_row(row: &Row<'_>) -> rusqlite::Result<Job> {
    let n_envs: i64 = row.get(7)?;
    Ok(Job {
        id: row.get(0)?,
        owner: row.get(1)?,
        env_id: row.get(2)?,
        preset: row.get(3)?,
        hyperparameters: get_json(row, 4)?,
        total_timesteps: get_u64(row, 5)?,
        seed: row.get::<_, i64>(6)? as u64,
        n_envs: u32::try_from(n_envs).map_err(|_| rusqlite::Error::IntegralValueOutOfRange(7, n_envs))?,
        status: row.get(8)?,
        error: row.get(9)?,
        created_ms: row.get(10)?,
        started_ms: row.get(11)?,
        finished_ms: row.get(12)?,
        num_timesteps: get_u64(row, 13)?,
        final_evaluation_id: row.get(14)?,
        widget: row.get(15)?,
        evaluation: row
            .get::<_, Option<String>>(16)?
            .map(|text| {
                serde_json::from_str(&text).map_err(|e| {
                    rusqlite::Error::FromSqlConversionFailure(16, rusqlite::types::Type::Text, Box::new(e))
                })
            })
            .transpose()?,
        stop_reason: row.get(17)?,
    })
}

/// The error message of a job the server lost while it ran.
const CRASH_MESSAGE: &str =
    "o servidor parou inesperadamente durante o treino; retome o job para continuar do último checkpoint";

fn allowed_wording(from: JobStatus) -> String {
    let next = from.allowed_next();
    if next.is_empty() {
        return "nada mais muda".to_string();
    }
    let names: Vec<String> = next.iter().map(|s| format!("'{s}'")).collect();
    format!("só pode passar para {}", names.join(", "))
}

impl Store {
    /// Inserts a job, `queued`.
    pub fn create_job(&self, new: &NewJob) -> Result<Job> {
        let hp = to_json(&new.hyperparameters, "hyperparameters")?;
        let total = to_sql_int(new.total_timesteps, "total_timesteps")?;
        let n_envs = to_sql_int(new.hyperparameters.n_envs as u64, "n_envs")?;
        let evaluation = new.evaluation.as_ref().map(|e| to_json(e, "evaluation")).transpose()?;
        let tx = self.write_tx()?;
        let job = tx.query_row(
            &format!(
                "INSERT INTO jobs (owner, env_id, preset, hyperparameters, total_timesteps, seed, n_envs, status, \
                 created_ms, widget, evaluation) VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, 'queued', ?8, ?9, ?10) \
                 RETURNING {JOB_COLUMNS}"
            ),
            params![
                new.owner,
                new.env_id,
                new.preset,
                hp,
                total,
                new.hyperparameters.seed as i64,
                n_envs,
                now_ms(),
                new.widget,
                evaluation
            ],
            job_from_row,
        )?;
        tx.commit()?;
        Ok(job)
    }

    /// The job, or [`StoreError::JobNotFound`].
    pub fn get_job(&self, id: JobId) -> Result<Job> {
        self.conn
            .query_row(
                &format!("SELECT {JOB_COLUMNS} FROM jobs WHERE id = ?1"),
                [id],
                job_from_row,
            )
            .optional()?
            .ok_or(StoreError::JobNotFound(id))
    }

    /// The jobs that pass `filter`, newest first, at most `filter.limit`.
    pub fn list_jobs(&self, filter: &JobFilter) -> Result<Vec<Job>> {
        let statuses = (!filter.statuses.is_empty())
            .then(|| serde_json::to_string(&filter.statuses).expect("statuses are plain names"));
        let limit = i64::try_from(filter.limit).unwrap_or(i64::MAX);
        let mut stmt = self.conn.prepare_cached(&format!(
            "SELECT {JOB_COLUMNS} FROM jobs
             WHERE (?1 IS NULL OR owner = ?1) AND (?2 IS NULL OR widget = ?2) AND (?3 IS NULL OR env_id = ?3)
               AND (?4 IS NULL OR status IN (SELECT value FROM json_each(?4))) AND (?5 IS NULL OR id < ?5)
             ORDER BY id DESC LIMIT ?6"
        ))?;
        let jobs = stmt
            .query_map(
                params![
                    filter.owner,
                    filter.widget,
                    filter.env_id,
                    statuses,
                    filter.before,
                    limit
                ],
                job_from_row,
            )?
            .collect::<rusqlite::Result<_>>()?;
        Ok(jobs)
    }

    /// The jobs with this status, oldest first (at start-up: the queue to rebuild, in FIFO order).
    pub fn jobs_with_status(&self, status: JobStatus) -> Result<Vec<Job>> {
        let mut stmt = self
            .conn
            .prepare_cached(&format!("SELECT {JOB_COLUMNS} FROM jobs WHERE status = ?1 ORDER BY id"))?;
        let jobs = stmt
            .query_map([status], job_from_row)?
            .collect::<rusqlite::Result<_>>()?;
        Ok(jobs)
    }

    /// Moves a job to `status` if its current status allows it ([`JobStatus::allowed_next`]), else
    /// [`StoreError::InvalidTransition`] naming both. `error` replaces the job's error (pass `None` to clear
    /// it). Entering `running` sets `started_ms` the first time; leaving it sets `finished_ms`; re-queueing
    /// clears `finished_ms`. Setting the status the job already has changes nothing (so repeated status events,
    /// such as a queued job's new queue position, can be passed on as they come). Check and update are one
    /// transaction.
    /// Records why the job ended before its `total_timesteps` ([`STOP_REWARD_THRESHOLD`]).
    pub fn set_stop_reason(&self, id: JobId, reason: &str) -> Result<()> {
        let tx = self.write_tx()?;
        let n = tx.execute("UPDATE jobs SET stop_reason = ?2 WHERE id = ?1", params![id, reason])?;
        tx.commit()?;
        if n == 0 {
            return Err(StoreError::JobNotFound(id));
        }
        Ok(())
    }

    pub fn set_status(&self, id: JobId, status: JobStatus, error: Option<&str>) -> Result<Job> {
        let tx = self.write_tx()?;
        let from: JobStatus = tx
            .query_row("SELECT status FROM jobs WHERE id = ?1", [id], |r| r.get(0))
            .optional()?
            .ok_or(StoreError::JobNotFound(id))?;
        if from == status {
            let job = tx.query_row(
                &format!("SELECT {JOB_COLUMNS} FROM jobs WHERE id = ?1"),
                [id],
                job_from_row,
            )?;
            tx.commit()?;
            return Ok(job);
        }
        if !from.can_become(status) {
            return Err(StoreError::InvalidTransition {
                id,
                from,
                to: status,
                allowed: allowed_wording(from),
            });
        }
        let now = now_ms();
        let job = tx.query_row(
            &format!(
                "UPDATE jobs SET status = ?2, error = ?3,
                     started_ms = CASE WHEN ?2 = 'running' THEN COALESCE(started_ms, ?4) ELSE started_ms END,
                     finished_ms = CASE WHEN ?2 IN ('running', 'queued') THEN NULL ELSE ?4 END
                 WHERE id = ?1 RETURNING {JOB_COLUMNS}"
            ),
            params![id, status, error, now],
            job_from_row,
        )?;
        tx.commit()?;
        Ok(job)
    }

    /// Sets the job's progress so far: the step count of its last progress record, or of the model or
    /// checkpoint it saved last (on a stop, the rollout under way counts too).
    pub fn set_num_timesteps(&self, id: JobId, num_timesteps: u64) -> Result<()> {
        let n = to_sql_int(num_timesteps, "num_timesteps")?;
        let tx = self.write_tx()?;
        if tx.execute("UPDATE jobs SET num_timesteps = ?2 WHERE id = ?1", params![id, n])? == 0 {
            return Err(StoreError::JobNotFound(id));
        }
        tx.commit()?;
        Ok(())
    }

    /// Marks an evaluation of this job as its final one (shown on the job page, used for grading).
    pub fn set_final_evaluation(&self, job_id: JobId, evaluation_id: i64) -> Result<()> {
        let tx = self.write_tx()?;
        let owner_job: JobId = tx
            .query_row("SELECT job_id FROM evaluations WHERE id = ?1", [evaluation_id], |r| {
                r.get(0)
            })
            .optional()?
            .ok_or(StoreError::EvaluationNotFound(evaluation_id))?;
        if owner_job != job_id {
            return Err(StoreError::EvaluationOfAnotherJob {
                job_id,
                evaluation_id,
                owner_job,
            });
        }
        tx.execute(
            "UPDATE jobs SET final_evaluation_id = ?2 WHERE id = ?1",
            params![job_id, evaluation_id],
        )?;
        tx.commit()?;
        Ok(())
    }

    /// `(queued, running)`: the jobs waiting in the queue and training, over everyone.
    pub fn count_active(&self) -> Result<(u64, u64)> {
        Ok(self.conn.query_row(
            "SELECT count(*) FILTER (WHERE status = 'queued'), count(*) FILTER (WHERE status = 'running') FROM jobs
             WHERE status IN ('queued', 'running')",
            [],
            |r| Ok((super::get_u64(r, 0)?, super::get_u64(r, 1)?)),
        )?)
    }

    /// The owner's queued and running jobs, for the per-owner limits.
    pub fn count_active_by_owner(&self, owner: &str) -> Result<u64> {
        let n: i64 = self.conn.query_row(
            "SELECT count(*) FROM jobs WHERE owner = ?1 AND status IN ('queued', 'running')",
            [owner],
            |r| r.get(0),
        )?;
        Ok(n as u64)
    }

    /// Start-up recovery: every `running` job (the process that ran it is gone) becomes `interrupted`, with
    /// `finished_ms` at its last progress record and an error saying what happened. Returns their ids, oldest
    /// first. Call it once, before any worker starts.
    pub fn mark_running_as_interrupted(&self) -> Result<Vec<JobId>> {
        let tx = self.write_tx()?;
        let mut ids: Vec<JobId> = {
            let mut stmt = tx.prepare(
                "UPDATE jobs SET status = 'interrupted', error = ?1,
                     finished_ms = COALESCE((SELECT max(p.created_ms) FROM progress p WHERE p.job_id = jobs.id), ?2)
                 WHERE status = 'running' RETURNING id",
            )?;
            let ids = stmt
                .query_map(params![CRASH_MESSAGE, now_ms()], |r| r.get(0))?
                .collect::<rusqlite::Result<_>>()?;
            ids
        };
        tx.commit()?;
        ids.sort_unstable();
        Ok(ids)
    }

    /// Deletes a job and, by cascade, its progress records, episodes, evaluations and file rows. Returns the
    /// absolute paths of its files, which the caller removes afterwards ([`Store::remove_files`]; rows first,
    /// then files: see the module's docs). A queued or running job is refused: stop it first.
    pub fn delete_job(&self, id: JobId) -> Result<Vec<PathBuf>> {
        let tx = self.write_tx()?;
        let status: JobStatus = tx
            .query_row("SELECT status FROM jobs WHERE id = ?1", [id], |r| r.get(0))
            .optional()?
            .ok_or(StoreError::JobNotFound(id))?;
        if status.is_active() {
            return Err(StoreError::JobActive { id, status });
        }
        let paths: Vec<String> = {
            let mut stmt = tx.prepare("SELECT path FROM files WHERE job_id = ?1 ORDER BY id")?;
            let paths = stmt.query_map([id], |r| r.get(0))?.collect::<rusqlite::Result<_>>()?;
            paths
        };
        tx.execute("DELETE FROM jobs WHERE id = ?1", [id])?;
        tx.commit()?;
        Ok(paths.iter().map(|p| self.absolute(p)).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn status_names_round_trip() {
        for st in JobStatus::ALL {
            assert_eq!(st.as_str().parse::<JobStatus>().unwrap(), st);
            assert_eq!(serde_json::to_string(&st).unwrap(), format!("\"{st}\""));
        }
        let err = "done".parse::<JobStatus>().unwrap_err();
        assert!(err.to_string().contains("'done'"), "{err}");
    }

    #[test]
    fn finished_and_failed_are_final() {
        assert!(JobStatus::Finished.is_final());
        assert!(JobStatus::Failed.is_final());
        for st in [
            JobStatus::Queued,
            JobStatus::Running,
            JobStatus::Stopped,
            JobStatus::Interrupted,
        ] {
            assert!(!st.is_final(), "{st}");
        }
        assert!(JobStatus::Stopped.can_become(JobStatus::Queued));
        assert!(!JobStatus::Stopped.can_become(JobStatus::Running));
        assert_eq!(allowed_wording(JobStatus::Finished), "nada mais muda");
        assert_eq!(allowed_wording(JobStatus::Stopped), "só pode passar para 'queued'");
    }
}
