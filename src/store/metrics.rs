//! Progress records (one per rollout + update, SB3's logger keys) and finished episodes.
//!
//! Writes are batched: the jobs layer buffers what a run emits and flushes it every ~0.25 s, one transaction
//! per call. Reads page forward with a cursor (`?since=`): the iteration for progress records, the row id for
//! episodes.

use std::collections::BTreeMap;

use rusqlite::{params, Row, Transaction};
use serde::Serialize;

use super::jobs::JobId;
use super::{get_u64, now_ms, to_sql_int, Result, Store, StoreError};
use crate::rl::logger::ProgressRecord;
use crate::rl::vec_env::EpisodeRecord;

/// A progress record to append.
#[derive(Clone, Debug, PartialEq)]
pub struct NewProgress {
    /// The rollout's number (SB3's `time/iterations`), unique within a job.
    pub iteration: u64,
    /// The job's step count after the rollout (`time/total_timesteps`).
    pub num_timesteps: u64,
    pub record: ProgressRecord,
}

impl NewProgress {
    /// Takes the iteration and the step count from the record's `time/iterations` and `time/total_timesteps`.
    pub fn from_record(record: ProgressRecord) -> NewProgress {
        NewProgress {
            iteration: record.get("time/iterations").unwrap_or(0.0) as u64,
            num_timesteps: record.total_timesteps(),
            record,
        }
    }
}

/// A stored progress record.
#[derive(Clone, Debug, PartialEq, Serialize, utoipa::ToSchema)]
pub struct ProgressRow {
    pub iteration: u64,
    pub num_timesteps: u64,
    /// Unix milliseconds when it was stored.
    pub created_ms: i64,
    /// The flat record: `{"time/fps": 1234.0, "rollout/ep_rew_mean": 21.5, …}`. A non-finite value (stored as
    /// JSON `null`) comes back as NaN.
    #[schema(value_type = Object, example = json!({"time/iterations": 3.0, "time/total_timesteps": 6144.0,
        "time/fps": 41000.0, "rollout/ep_rew_mean": 31.5, "rollout/ep_len_mean": 31.5, "train/approx_kl": 0.008,
        "train/clip_fraction": 0.07, "train/entropy_loss": -0.68, "train/explained_variance": 0.12,
        "train/learning_rate": 0.0003, "train/loss": 7.1, "train/n_updates": 30.0,
        "train/policy_gradient_loss": -0.012, "train/value_loss": 21.3}))]
    pub record: ProgressRecord,
}

/// A finished episode to append.
#[derive(Clone, Debug, PartialEq, Serialize, utoipa::ToSchema)]
pub struct EpisodeRow {
    /// The job's step count when the episode ended.
    pub num_timesteps: u64,
    /// Which of the job's envs ran it.
    pub env_index: u32,
    /// Sum of rewards (SB3's `r`); `return` in JSON, as in the websocket's `episode` messages.
    #[serde(rename = "return")]
    pub ep_return: f64,
    /// Steps (SB3's `l`).
    pub length: u32,
    /// `info.is_success` of the last step, where the env reports it.
    pub is_success: Option<bool>,
    /// Ended by the time limit rather than by termination.
    pub truncated: bool,
}

impl EpisodeRow {
    /// From what `Observer::on_episode` receives.
    pub fn from_record(episode: &EpisodeRecord, num_timesteps: u64) -> EpisodeRow {
        EpisodeRow {
            num_timesteps,
            env_index: episode.env_index as u32,
            ep_return: episode.ep_return,
            length: episode.length,
            is_success: episode.is_success,
            truncated: episode.truncated,
        }
    }

    /// Back to what `Observer::on_episode` received (for a stored history).
    pub fn to_record(&self) -> EpisodeRecord {
        EpisodeRecord {
            env_index: self.env_index as usize,
            ep_return: self.ep_return,
            length: self.length,
            is_success: self.is_success,
            truncated: self.truncated,
        }
    }
}

/// A stored episode; `id` is the paging cursor.
#[derive(Clone, Debug, PartialEq, Serialize, utoipa::ToSchema)]
pub struct Episode {
    pub id: i64,
    #[serde(flatten)]
    pub row: EpisodeRow,
}

/// What [`Store::truncate_after`] deleted.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Truncated {
    pub progress: usize,
    pub episodes: usize,
}

fn ensure_job(tx: &Transaction<'_>, job_id: JobId) -> Result<()> {
    let found = tx.query_row("SELECT count(*) FROM jobs WHERE id = ?1", [job_id], |r| {
        r.get::<_, i64>(0)
    })?;
    if found == 0 {
        return Err(StoreError::JobNotFound(job_id));
    }
    Ok(())
}

fn progress_from_row(row: &Row<'_>) -> rusqlite::Result<ProgressRow> {
    let text: String = row.get(3)?;
    // serde_json writes NaN and ±inf as null; read them back as NaN instead of failing.
    let map: BTreeMap<String, Option<f64>> = serde_json::from_str(&text)
        .map_err(|e| rusqlite::Error::FromSqlConversionFailure(3, rusqlite::types::Type::Text, Box::new(e)))?;
    Ok(ProgressRow {
        iteration: get_u64(row, 0)?,
        num_timesteps: get_u64(row, 1)?,
        created_ms: row.get(2)?,
        record: ProgressRecord(map.into_iter().map(|(k, v)| (k, v.unwrap_or(f64::NAN))).collect()),
    })
}

fn episode_from_row(row: &Row<'_>) -> rusqlite::Result<Episode> {
    let env_index: i64 = row.get(2)?;
    let length: i64 = row.get(4)?;
    Ok(Episode {
        id: row.get(0)?,
        row: EpisodeRow {
            num_timesteps: get_u64(row, 1)?,
            env_index: u32::try_from(env_index).map_err(|_| rusqlite::Error::IntegralValueOutOfRange(2, env_index))?,
            ep_return: row.get::<_, Option<f64>>(3)?.unwrap_or(f64::NAN),
            length: u32::try_from(length).map_err(|_| rusqlite::Error::IntegralValueOutOfRange(4, length))?,
            is_success: row.get(5)?,
            truncated: row.get(6)?,
        },
    })
}

fn is_unique_violation(e: &rusqlite::Error) -> bool {
    matches!(e, rusqlite::Error::SqliteFailure(f, _) if f.extended_code.get() == rusqlite::ffi::SQLITE_CONSTRAINT_UNIQUE)
}

impl Store {
    /// Appends one progress record (see [`Store::append_progress_batch`]).
    pub fn append_progress(
        &self,
        job_id: JobId,
        iteration: u64,
        num_timesteps: u64,
        record: &ProgressRecord,
    ) -> Result<()> {
        self.append_progress_batch(
            job_id,
            std::slice::from_ref(&NewProgress {
                iteration,
                num_timesteps,
                record: record.clone(),
            }),
        )
    }

    /// Appends progress records in one transaction and moves the job's `num_timesteps` up to the largest of
    /// theirs. An iteration the job already has is refused ([`StoreError::DuplicateProgress`]): when a job
    /// resumes from a checkpoint, [`Store::truncate_after`] must drop what came after it first.
    pub fn append_progress_batch(&self, job_id: JobId, rows: &[NewProgress]) -> Result<()> {
        if rows.is_empty() {
            return Ok(());
        }
        let tx = self.write_tx()?;
        ensure_job(&tx, job_id)?;
        let now = now_ms();
        let mut max_steps = 0;
        {
            let mut stmt = tx.prepare_cached(
                "INSERT INTO progress (job_id, iteration, num_timesteps, record, created_ms)
                 VALUES (?1, ?2, ?3, ?4, ?5)",
            )?;
            for row in rows {
                let iteration = to_sql_int(row.iteration, "iteration")?;
                let steps = to_sql_int(row.num_timesteps, "num_timesteps")?;
                let json = serde_json::to_string(&row.record).map_err(|source| StoreError::Json {
                    what: "progress record",
                    source,
                })?;
                stmt.execute(params![job_id, iteration, steps, json, now])
                    .map_err(|e| {
                        if is_unique_violation(&e) {
                            StoreError::DuplicateProgress {
                                job_id,
                                iteration: row.iteration,
                            }
                        } else {
                            e.into()
                        }
                    })?;
                max_steps = max_steps.max(steps);
            }
        }
        tx.execute(
            "UPDATE jobs SET num_timesteps = max(num_timesteps, ?2) WHERE id = ?1",
            params![job_id, max_steps],
        )?;
        tx.commit()?;
        Ok(())
    }

    /// Appends finished episodes in one transaction.
    pub fn append_episodes(&self, job_id: JobId, rows: &[EpisodeRow]) -> Result<()> {
        if rows.is_empty() {
            return Ok(());
        }
        let tx = self.write_tx()?;
        ensure_job(&tx, job_id)?;
        {
            let mut stmt = tx.prepare_cached(
                "INSERT INTO episodes (job_id, num_timesteps, env_index, ep_return, length, is_success, truncated)
                 VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)",
            )?;
            for row in rows {
                let steps = to_sql_int(row.num_timesteps, "num_timesteps")?;
                let ep_return = Some(row.ep_return).filter(|r| r.is_finite());
                stmt.execute(params![
                    job_id,
                    steps,
                    row.env_index,
                    ep_return,
                    row.length,
                    row.is_success,
                    row.truncated
                ])?;
            }
        }
        tx.commit()?;
        Ok(())
    }

    /// Up to `limit` progress records of the job with `iteration > since_iteration`, in order. Iterations start
    /// at 1, so `since_iteration = 0` is the start; the next page starts after the last iteration received.
    pub fn progress_since(&self, job_id: JobId, since_iteration: u64, limit: usize) -> Result<Vec<ProgressRow>> {
        let since = i64::try_from(since_iteration).unwrap_or(i64::MAX);
        let limit = i64::try_from(limit).unwrap_or(i64::MAX);
        let mut stmt = self.conn.prepare_cached(
            "SELECT iteration, num_timesteps, created_ms, record FROM progress
             WHERE job_id = ?1 AND iteration > ?2 ORDER BY iteration LIMIT ?3",
        )?;
        let rows = stmt
            .query_map(params![job_id, since, limit], progress_from_row)?
            .collect::<rusqlite::Result<_>>()?;
        Ok(rows)
    }

    /// The mean of `rollout/ep_rew_mean` over the job's progress records: the area under its
    /// learning curve, per update (how soon it learned, as an experiment's chart shows it).
    pub fn curve_mean(&self, job_id: JobId) -> Result<Option<f64>> {
        Ok(self.conn.query_row(
            "SELECT avg(json_extract(record, '$.\"rollout/ep_rew_mean\"')) FROM progress WHERE job_id = ?1",
            [job_id],
            |r| r.get(0),
        )?)
    }

    /// Up to `limit` episodes of the job with `id > since_id`, in order; `since_id = 0` is the start.
    pub fn episodes_since(&self, job_id: JobId, since_id: i64, limit: usize) -> Result<Vec<Episode>> {
        let limit = i64::try_from(limit).unwrap_or(i64::MAX);
        let mut stmt = self.conn.prepare_cached(
            "SELECT id, num_timesteps, env_index, ep_return, length, is_success, truncated FROM episodes
             WHERE job_id = ?1 AND id > ?2 ORDER BY id LIMIT ?3",
        )?;
        let rows = stmt
            .query_map(params![job_id, since_id, limit], episode_from_row)?
            .collect::<rusqlite::Result<_>>()?;
        Ok(rows)
    }

    /// How many progress records and episodes the job has.
    pub fn metrics_counts(&self, job_id: JobId) -> Result<(u64, u64)> {
        let (p, e): (i64, i64) = self.conn.query_row(
            "SELECT (SELECT count(*) FROM progress WHERE job_id = ?1), (SELECT count(*) FROM episodes WHERE job_id = ?1)",
            [job_id],
            |r| Ok((r.get(0)?, r.get(1)?)),
        )?;
        Ok((p as u64, e as u64))
    }

    /// Before resuming from a checkpoint taken at `num_timesteps`: deletes the progress records and episodes
    /// past it, and brings the job's `num_timesteps` back to it, so the curve goes on from the checkpoint
    /// without a fork. Episode ids are never reused, so a client paging with `since` only sees new rows.
    pub fn truncate_after(&self, job_id: JobId, num_timesteps: u64) -> Result<Truncated> {
        let n = to_sql_int(num_timesteps, "num_timesteps")?;
        let tx = self.write_tx()?;
        ensure_job(&tx, job_id)?;
        let progress = tx.execute(
            "DELETE FROM progress WHERE job_id = ?1 AND num_timesteps > ?2",
            params![job_id, n],
        )?;
        let episodes = tx.execute(
            "DELETE FROM episodes WHERE job_id = ?1 AND num_timesteps > ?2",
            params![job_id, n],
        )?;
        tx.execute(
            "UPDATE jobs SET num_timesteps = min(num_timesteps, ?2) WHERE id = ?1",
            params![job_id, n],
        )?;
        tx.commit()?;
        Ok(Truncated { progress, episodes })
    }
}
