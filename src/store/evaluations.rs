//! Evaluations of a job's model, each with the random policy's baseline on the same seeds.

use rusqlite::{params, OptionalExtension, Row};
use serde::Serialize;
use serde_json::Value;

use super::jobs::JobId;
use super::{get_json, get_u64, now_ms, sql_limit, to_json, to_sql_int, Result, Store, StoreError};

/// An evaluation to insert. `result` and `baseline` are `rl::eval::EvalResult`s as JSON:
/// `serde_json::to_value(&eval_result)`.
#[derive(Clone, Debug, PartialEq)]
pub struct NewEvaluation {
    pub job_id: JobId,
    /// The evaluated model's step count.
    pub num_timesteps: u64,
    pub n_eval_episodes: u32,
    pub deterministic: bool,
    /// Episode `k` was reset with `seed + k`.
    pub seed: u64,
    pub result: Value,
    /// The random policy on the same seeds, where it was evaluated.
    pub baseline: Option<Value>,
    /// The lesson widget that asked for it (`<lesson slug>/<key>`), if any.
    pub widget: Option<String>,
}

/// A stored evaluation.
#[derive(Clone, Debug, PartialEq, Serialize, utoipa::ToSchema)]
pub struct Evaluation {
    pub id: i64,
    #[schema(value_type = i64)]
    pub job_id: JobId,
    /// Unix milliseconds.
    pub created_ms: i64,
    /// The evaluated model's step count.
    pub num_timesteps: u64,
    pub n_eval_episodes: u32,
    pub deterministic: bool,
    /// Episode `k` was reset with `seed + k`.
    pub seed: u64,
    /// The policy's `EvalResult`, as `reforco eval` prints it: `mean_reward`, `std_reward`, `success_rate`
    /// (`null` where the env reports no success), `collision_rate` (where the env reports collisions),
    /// `episode_rewards`, `episode_lengths`, and `trajectories` (the first `n_trajectories` episodes step by
    /// step, each with its `render_state`s; left out when none was asked for).
    #[schema(value_type = Object, example = json!({"mean_reward": 500.0, "std_reward": 0.0, "success_rate": null,
        "episode_rewards": [500.0, 500.0], "episode_lengths": [500, 500]}))]
    pub result: Value,
    /// The random policy's `EvalResult` on the same reset seeds (same keys as `result`); `null` for an
    /// evaluation stored without one.
    #[schema(value_type = Option<Object>)]
    pub baseline: Option<Value>,
    /// The lesson widget that asked for it (`<lesson slug>/<key>`); `null` for the final evaluation and for
    /// scripts.
    pub widget: Option<String>,
}

impl Evaluation {
    /// `result.mean_reward`.
    pub fn mean_reward(&self) -> Option<f64> {
        self.result.get("mean_reward").and_then(Value::as_f64)
    }
    /// `result.success_rate`, where the env reports success.
    pub fn success_rate(&self) -> Option<f64> {
        self.result.get("success_rate").and_then(Value::as_f64)
    }
}

/// [`EVAL_COLUMNS`] of the table aliased `alias` in a join.
fn eval_columns_of(alias: &str) -> String {
    EVAL_COLUMNS
        .split(", ")
        .map(|c| format!("{alias}.{c}"))
        .collect::<Vec<_>>()
        .join(", ")
}

const EVAL_COLUMNS: &str =
    "id, job_id, created_ms, num_timesteps, n_eval_episodes, deterministic, seed, result, baseline, widget";

fn evaluation_from_row(row: &Row<'_>) -> rusqlite::Result<Evaluation> {
    let n: i64 = row.get(4)?;
    let baseline: Option<String> = row.get(8)?;
    let baseline = match baseline {
        None => None,
        Some(text) => Some(
            serde_json::from_str(&text)
                .map_err(|e| rusqlite::Error::FromSqlConversionFailure(8, rusqlite::types::Type::Text, Box::new(e)))?,
        ),
    };
    Ok(Evaluation {
        id: row.get(0)?,
        job_id: row.get(1)?,
        created_ms: row.get(2)?,
        num_timesteps: get_u64(row, 3)?,
        n_eval_episodes: u32::try_from(n).map_err(|_| rusqlite::Error::IntegralValueOutOfRange(4, n))?,
        deterministic: row.get(5)?,
        seed: row.get::<_, i64>(6)? as u64,
        result: get_json(row, 7)?,
        baseline,
        widget: row.get(9)?,
    })
}

impl Store {
    /// Inserts an evaluation of a job's model.
    pub fn insert_evaluation(&self, new: &NewEvaluation) -> Result<Evaluation> {
        let steps = to_sql_int(new.num_timesteps, "num_timesteps")?;
        let result = to_json(&new.result, "evaluation result")?;
        let baseline = new
            .baseline
            .as_ref()
            .map(|b| to_json(b, "evaluation baseline"))
            .transpose()?;
        let tx = self.write_tx()?;
        let exists: i64 = tx.query_row("SELECT count(*) FROM jobs WHERE id = ?1", [new.job_id], |r| r.get(0))?;
        if exists == 0 {
            return Err(StoreError::JobNotFound(new.job_id));
        }
        let evaluation = tx.query_row(
            &format!(
                "INSERT INTO evaluations
                     (job_id, created_ms, num_timesteps, n_eval_episodes, deterministic, seed, result, baseline, widget)
                 VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8, ?9) RETURNING {EVAL_COLUMNS}"
            ),
            params![
                new.job_id,
                now_ms(),
                steps,
                new.n_eval_episodes,
                new.deterministic,
                new.seed as i64,
                result,
                baseline,
                new.widget
            ],
            evaluation_from_row,
        )?;
        tx.commit()?;
        Ok(evaluation)
    }

    /// The evaluation, or [`StoreError::EvaluationNotFound`].
    pub fn get_evaluation(&self, id: i64) -> Result<Evaluation> {
        self.conn
            .query_row(
                &format!("SELECT {EVAL_COLUMNS} FROM evaluations WHERE id = ?1"),
                [id],
                evaluation_from_row,
            )
            .optional()?
            .ok_or(StoreError::EvaluationNotFound(id))
    }

    /// The evaluations `owner` asked for from `widget` (on their own jobs), newest first, at most
    /// `limit`, older than `before` when set.
    pub fn widget_evaluations(
        &self,
        owner: &str,
        widget: &str,
        before: Option<i64>,
        limit: usize,
    ) -> Result<Vec<Evaluation>> {
        let columns = eval_columns_of("e");
        let mut stmt = self.conn.prepare_cached(&format!(
            "SELECT {columns} FROM evaluations e JOIN jobs j ON j.id = e.job_id
             WHERE e.widget = ?1 AND j.owner = ?2 AND (?3 IS NULL OR e.id < ?3) ORDER BY e.id DESC LIMIT ?4"
        ))?;
        let rows = stmt
            .query_map(params![widget, owner, before, sql_limit(limit)], evaluation_from_row)?
            .collect::<rusqlite::Result<_>>()?;
        Ok(rows)
    }

    /// The evaluations `owner` asked for on their own jobs (not the final one each job takes by
    /// itself), oldest first.
    pub fn requested_evaluations(&self, owner: &str) -> Result<Vec<Evaluation>> {
        let columns = eval_columns_of("e");
        let mut stmt = self.conn.prepare_cached(&format!(
            "SELECT {columns} FROM evaluations e JOIN jobs j ON j.id = e.job_id
             WHERE j.owner = ?1 AND e.id IS NOT j.final_evaluation_id ORDER BY e.id"
        ))?;
        let rows = stmt
            .query_map([owner], evaluation_from_row)?
            .collect::<rusqlite::Result<_>>()?;
        Ok(rows)
    }

    /// The job's evaluations, oldest first.
    pub fn list_evaluations(&self, job_id: JobId) -> Result<Vec<Evaluation>> {
        let mut stmt = self.conn.prepare_cached(&format!(
            "SELECT {EVAL_COLUMNS} FROM evaluations WHERE job_id = ?1 ORDER BY id"
        ))?;
        let rows = stmt
            .query_map([job_id], evaluation_from_row)?
            .collect::<rusqlite::Result<_>>()?;
        Ok(rows)
    }

    /// Deletes the job's evaluations past the newest `keep`, never its final one nor one whose
    /// trajectories a student opened (a grade rests on that). Returns how many went.
    pub fn prune_evaluations(&self, job_id: JobId, keep: usize) -> Result<usize> {
        let n = self.conn.execute(
            "DELETE FROM evaluations WHERE job_id = ?1
               AND id IS NOT (SELECT final_evaluation_id FROM jobs WHERE id = ?1)
               AND id NOT IN (SELECT evaluation_id FROM trajectory_views)
               AND id NOT IN (SELECT id FROM evaluations WHERE job_id = ?1 ORDER BY id DESC LIMIT ?2)",
            params![job_id, sql_limit(keep)],
        )?;
        Ok(n)
    }
}
