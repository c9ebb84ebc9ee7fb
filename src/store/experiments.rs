//! Experiments: one training job per value of one hyperparameter, everything else from a preset
//! (the course's Part 6). The record keeps the values and which job trains each, so that a reload
//! shows the experiment again and a later one never overwrites it.
//!
//! A run is `pending` until its owner has room for another active job, then `started` with its
//! job (the job's own status says how it is going), or `cancelled` if the experiment was stopped
//! before it started. The web layer's experiment service moves runs from `pending` to `started`.

use rusqlite::types::{Assign, FromSql, FromSqlError, FromSqlResult, ToSql, ValueRef};
use rusqlite::{params, OptionalExtension, Row};
use serde::Serialize;
use serde_json::Value;

use super::jobs::JobId;
use super::{get_json, get_u64, now_ms, sql_limit, to_json, to_sql_int, Result, Store, StoreError};

/// Where one value of an experiment stands.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, utoipa::ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum RunState {
    /// Waits for its owner to have room for another active job.
    Pending,
    /// Has its job (see the job's status).
    Started,
    /// The experiment was stopped before this run could start.
    Cancelled,
}

impl RunState {
    fn as_str(self) -> &'static str {
        match self {
            RunState::Pending => "pending",
            RunState::Started => "started",
            RunState::Cancelled => "cancelled",
        }
    }
}

impl ToSql for RunState {
    fn to_sql(&self, a: Assign<'_>) -> rusqlite::Result<()> {
        self.as_str().to_sql(a)
    }
}

impl FromSql for RunState {
    fn column_result(value: ValueRef<'_>) -> FromSqlResult<Self> {
        match value.as_str()? {
            "pending" => Ok(RunState::Pending),
            "started" => Ok(RunState::Started),
            "cancelled" => Ok(RunState::Cancelled),
            other => Err(FromSqlError::Other(
                format!("estado de execução desconhecido '{other}'").into(),
            )),
        }
    }
}

/// An experiment to insert: its runs start `pending`.
#[derive(Clone, Debug, PartialEq)]
pub struct NewExperiment {
    pub owner: String,
    /// The lesson widget it belongs to (`<lesson slug>/<key>`), if any.
    pub widget: Option<String>,
    pub env_id: String,
    /// `course` or `tuned`.
    pub preset: String,
    /// An SB3 hyperparameter name, or `n_envs`.
    pub parameter: String,
    /// The values, one run each, in order.
    pub values: Vec<Value>,
    pub total_timesteps: u64,
}

/// One value of an experiment and its job.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ExperimentRun {
    /// 0-based, in the experiment's order of values.
    pub position: u32,
    pub value: Value,
    pub state: RunState,
    /// Set once started; `null` again if the job was deleted.
    pub job_id: Option<JobId>,
    /// Why the run could not start, when the server refused its job.
    pub error: Option<String>,
}

/// A stored experiment with its runs.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Experiment {
    pub id: i64,
    pub owner: String,
    pub widget: Option<String>,
    pub env_id: String,
    pub preset: String,
    pub parameter: String,
    pub total_timesteps: u64,
    /// Unix milliseconds.
    pub created_ms: i64,
    pub runs: Vec<ExperimentRun>,
}

impl Experiment {
    /// The runs still waiting to start, in order.
    pub fn pending(&self) -> impl Iterator<Item = &ExperimentRun> {
        self.runs.iter().filter(|r| r.state == RunState::Pending)
    }
}

const COLUMNS: &str = "id, owner, widget, env_id, preset, parameter, total_timesteps, created_ms";

fn from_row(row: &Row<'_>) -> rusqlite::Result<Experiment> {
    Ok(Experiment {
        id: row.get(0)?,
        owner: row.get(1)?,
        widget: row.get(2)?,
        env_id: row.get(3)?,
        preset: row.get(4)?,
        parameter: row.get(5)?,
        total_timesteps: get_u64(row, 6)?,
        created_ms: row.get(7)?,
        runs: Vec::new(),
    })
}

fn run_from_row(row: &Row<'_>) -> rusqlite::Result<ExperimentRun> {
    Ok(ExperimentRun {
        position: row.get(0)?,
        value: get_json(row, 1)?,
        state: row.get(2)?,
        job_id: row.get(3)?,
        error: row.get(4)?,
    })
}

impl Store {
    /// Inserts an experiment with one `pending` run per value.
    pub fn create_experiment(&self, new: &NewExperiment) -> Result<Experiment> {
        let total = to_sql_int(new.total_timesteps, "total_timesteps")?;
        let values = new
            .values
            .iter()
            .map(|v| to_json(v, "experiment value"))
            .collect::<Result<Vec<_>>>()?;
        let tx = self.write_tx()?;
        let id: i64 = tx.query_row(
            "INSERT INTO experiments (owner, widget, env_id, preset, parameter, total_timesteps, created_ms)
             VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7) RETURNING id",
            params![
                new.owner,
                new.widget,
                new.env_id,
                new.preset,
                new.parameter,
                total,
                now_ms()
            ],
            |r| r.get(0),
        )?;
        for (position, value) in values.iter().enumerate() {
            tx.execute(
                "INSERT INTO experiment_runs (experiment_id, position, value) VALUES (?1, ?2, ?3)",
                params![id, position as i64, value],
            )?;
        }
        tx.commit()?;
        self.get_experiment(id)
    }

    /// The experiment with its runs, or [`StoreError::ExperimentNotFound`].
    pub fn get_experiment(&self, id: i64) -> Result<Experiment> {
        let mut experiment = self
            .conn
            .query_row(
                &format!("SELECT {COLUMNS} FROM experiments WHERE id = ?1"),
                [id],
                from_row,
            )
            .optional()?
            .ok_or(StoreError::ExperimentNotFound(id))?;
        let mut stmt = self.conn.prepare_cached(
            "SELECT position, value, state, job_id, error FROM experiment_runs WHERE experiment_id = ?1 ORDER BY position",
        )?;
        experiment.runs = stmt.query_map([id], run_from_row)?.collect::<rusqlite::Result<_>>()?;
        Ok(experiment)
    }

    /// `owner`'s experiments (from `widget` when set), newest first, at most `limit`, older than
    /// `before` when set.
    pub fn list_experiments(
        &self,
        owner: &str,
        widget: Option<&str>,
        before: Option<i64>,
        limit: usize,
    ) -> Result<Vec<Experiment>> {
        let ids: Vec<i64> = {
            let mut stmt = self.conn.prepare_cached(
                "SELECT id FROM experiments WHERE owner = ?1 AND (?2 IS NULL OR widget = ?2) AND (?3 IS NULL OR id < ?3)
                 ORDER BY id DESC LIMIT ?4",
            )?;
            let ids = stmt
                .query_map(params![owner, widget, before, sql_limit(limit)], |r| r.get(0))?
                .collect::<rusqlite::Result<_>>()?;
            ids
        };
        ids.into_iter().map(|id| self.get_experiment(id)).collect()
    }

    /// `owner`'s experiments with pending runs, oldest first: their pending runs, each in its order
    /// of values, start in that order.
    pub fn with_pending_runs(&self, owner: &str) -> Result<Vec<Experiment>> {
        let ids: Vec<i64> = {
            let mut stmt = self.conn.prepare_cached(
                "SELECT DISTINCT r.experiment_id FROM experiment_runs r JOIN experiments x ON x.id = r.experiment_id
                 WHERE r.state = 'pending' AND x.owner = ?1 ORDER BY r.experiment_id",
            )?;
            let ids = stmt
                .query_map([owner], |r| r.get(0))?
                .collect::<rusqlite::Result<_>>()?;
            ids
        };
        ids.into_iter().map(|id| self.get_experiment(id)).collect()
    }

    /// The owners with pending runs (at start-up, whose experiments to move on).
    pub fn owners_with_pending_runs(&self) -> Result<Vec<String>> {
        let mut stmt = self.conn.prepare(
            "SELECT DISTINCT x.owner FROM experiment_runs r JOIN experiments x ON x.id = r.experiment_id
             WHERE r.state = 'pending' ORDER BY x.owner",
        )?;
        let owners = stmt.query_map([], |r| r.get(0))?.collect::<rusqlite::Result<_>>()?;
        Ok(owners)
    }

    /// Records that a pending run has its job. `Ok(false)` if the run was no longer pending (the
    /// experiment was stopped meanwhile): the caller then stops the job it made.
    pub fn start_run(&self, experiment_id: i64, position: u32, job_id: JobId) -> Result<bool> {
        let tx = self.write_tx()?;
        let n = tx.execute(
            "UPDATE experiment_runs SET state = 'started', job_id = ?3, error = NULL
             WHERE experiment_id = ?1 AND position = ?2 AND state = 'pending'",
            params![experiment_id, position, job_id],
        )?;
        tx.commit()?;
        Ok(n == 1)
    }

    /// Notes why a pending run could not start: it stays pending (to be tried again), or with
    /// `cancel` it is cancelled for good.
    pub fn set_run_error(&self, experiment_id: i64, position: u32, error: &str, cancel: bool) -> Result<()> {
        self.conn.execute(
            "UPDATE experiment_runs SET error = ?3, state = CASE WHEN ?4 THEN 'cancelled' ELSE state END
             WHERE experiment_id = ?1 AND position = ?2 AND state = 'pending'",
            params![experiment_id, position, error, cancel],
        )?;
        Ok(())
    }

    /// Cancels the experiment's pending runs; returns the jobs of its started runs (to stop).
    pub fn cancel_pending_runs(&self, experiment_id: i64) -> Result<Vec<JobId>> {
        let tx = self.write_tx()?;
        let exists: i64 = tx.query_row("SELECT count(*) FROM experiments WHERE id = ?1", [experiment_id], |r| {
            r.get(0)
        })?;
        if exists == 0 {
            return Err(StoreError::ExperimentNotFound(experiment_id));
        }
        tx.execute(
            "UPDATE experiment_runs SET state = 'cancelled' WHERE experiment_id = ?1 AND state = 'pending'",
            [experiment_id],
        )?;
        let jobs: Vec<JobId> = {
            let mut stmt = tx.prepare(
                "SELECT job_id FROM experiment_runs WHERE experiment_id = ?1 AND job_id IS NOT NULL ORDER BY position",
            )?;
            let jobs = stmt
                .query_map([experiment_id], |r| r.get(0))?
                .collect::<rusqlite::Result<_>>()?;
            jobs
        };
        tx.commit()?;
        Ok(jobs)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn new(owner: &str, widget: &str) -> NewExperiment {
        NewExperiment {
            owner: owner.into(),
            widget: Some(widget.into()),
            env_id: "CartPole-v1".into(),
            preset: "course".into(),
            parameter: "learning_rate".into(),
            values: vec![Value::from(1e-5), Value::from(3e-4)],
            total_timesteps: 1000,
        }
    }

    #[test]
    fn runs_start_in_order_and_a_stop_cancels_the_pending_ones() {
        let dir = tempfile::tempdir().unwrap();
        let store = Store::open(dir.path()).unwrap();
        let a = store.create_experiment(&new("ana", "06/lr")).unwrap();
        let b = store.create_experiment(&new("ana", "06/lr")).unwrap();
        store.create_experiment(&new("bia", "06/lr")).unwrap();
        assert_eq!(a.runs.len(), 2);
        assert!(a
            .runs
            .iter()
            .all(|r| r.state == RunState::Pending && r.job_id.is_none()));
        let order: Vec<(i64, u32)> = store
            .with_pending_runs("ana")
            .unwrap()
            .iter()
            .flat_map(|x| x.pending().map(|r| (x.id, r.position)))
            .collect();
        assert_eq!(order, [(a.id, 0), (a.id, 1), (b.id, 0), (b.id, 1)]);
        assert_eq!(store.owners_with_pending_runs().unwrap(), ["ana", "bia"]);

        let job = store
            .create_job(&crate::store::NewJob {
                owner: "ana".into(),
                env_id: "CartPole-v1".into(),
                preset: None,
                hyperparameters: crate::rl::ppo::PpoConfig::default(),
                total_timesteps: 1000,
                widget: Some("06/lr".into()),
                evaluation: None,
            })
            .unwrap();
        assert!(store.start_run(a.id, 0, job.id).unwrap());
        assert!(
            !store.start_run(a.id, 0, job.id).unwrap(),
            "a started run does not start twice"
        );
        assert_eq!(store.cancel_pending_runs(a.id).unwrap(), [job.id]);
        let a = store.get_experiment(a.id).unwrap();
        assert_eq!(
            a.runs.iter().map(|r| r.state).collect::<Vec<_>>(),
            [RunState::Started, RunState::Cancelled]
        );
        assert!(
            !store.start_run(a.id, 1, job.id).unwrap(),
            "a cancelled run stays cancelled"
        );
        let listed: Vec<i64> = store
            .list_experiments("ana", Some("06/lr"), None, 10)
            .unwrap()
            .iter()
            .map(|x| x.id)
            .collect();
        assert_eq!(listed, [b.id, a.id], "newest first");
        assert_eq!(
            store.list_experiments("ana", Some("06/lr"), Some(b.id), 10).unwrap()[0].id,
            a.id
        );
        store.delete_job(job.id).unwrap_err(); // still queued
        store
            .set_status(job.id, crate::store::JobStatus::Stopped, None)
            .unwrap();
        store.delete_job(job.id).unwrap();
        assert_eq!(
            store.get_experiment(a.id).unwrap().runs[0].job_id,
            None,
            "a deleted job leaves its run"
        );
        assert!(matches!(
            store.get_experiment(999),
            Err(StoreError::ExperimentNotFound(999))
        ));
    }
}
