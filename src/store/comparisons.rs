//! Comparisons: policies evaluated side by side on the same seeds, kept so that the lesson widget
//! that asked for one shows it again after a reload.

use rusqlite::{params, Row};
use serde::Serialize;
use serde_json::Value;

use super::{get_json, now_ms, sql_limit, to_json, Result, Store};

/// A comparison to insert.
#[derive(Clone, Debug, PartialEq)]
pub struct NewComparison {
    pub owner: String,
    /// The lesson widget that asked for it (`<lesson slug>/<key>`), if any.
    pub widget: Option<String>,
    pub env_id: String,
    /// What was compared (the policies, episodes, seed), as the request gave it.
    pub request: Value,
    /// The answer: one line per policy.
    pub result: Value,
}

/// A stored comparison.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Comparison {
    pub id: i64,
    pub owner: String,
    pub widget: Option<String>,
    pub env_id: String,
    /// Unix milliseconds.
    pub created_ms: i64,
    pub request: Value,
    pub result: Value,
}

const COLUMNS: &str = "id, owner, widget, env_id, created_ms, request, result";

fn from_row(row: &Row<'_>) -> rusqlite::Result<Comparison> {
    Ok(Comparison {
        id: row.get(0)?,
        owner: row.get(1)?,
        widget: row.get(2)?,
        env_id: row.get(3)?,
        created_ms: row.get(4)?,
        request: get_json(row, 5)?,
        result: get_json(row, 6)?,
    })
}

impl Store {
    pub fn insert_comparison(&self, new: &NewComparison) -> Result<Comparison> {
        let request = to_json(&new.request, "comparison request")?;
        let result = to_json(&new.result, "comparison result")?;
        let tx = self.write_tx()?;
        let row = tx.query_row(
            &format!(
                "INSERT INTO comparisons (owner, widget, env_id, created_ms, request, result)
                 VALUES (?1, ?2, ?3, ?4, ?5, ?6) RETURNING {COLUMNS}"
            ),
            params![new.owner, new.widget, new.env_id, now_ms(), request, result],
            from_row,
        )?;
        tx.commit()?;
        Ok(row)
    }

    /// `owner`'s comparisons from `widget`, newest first, at most `limit`, older than `before` when set.
    pub fn list_comparisons(
        &self,
        owner: &str,
        widget: &str,
        before: Option<i64>,
        limit: usize,
    ) -> Result<Vec<Comparison>> {
        let mut stmt = self.conn.prepare_cached(&format!(
            "SELECT {COLUMNS} FROM comparisons WHERE owner = ?1 AND widget = ?2 AND (?3 IS NULL OR id < ?3)
             ORDER BY id DESC LIMIT ?4"
        ))?;
        let rows = stmt
            .query_map(params![owner, widget, before, sql_limit(limit)], from_row)?
            .collect::<rusqlite::Result<_>>()?;
        Ok(rows)
    }
}
