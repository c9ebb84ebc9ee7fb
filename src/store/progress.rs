//! What a student has done in the course, as evidence for their progress: the lessons they
//! opened and read to the end, and the lesson widgets they did something in (a finished job, an
//! evaluation, a comparison, an experiment whose jobs all finished). The progress itself is
//! computed from this by the course, never sent by the browser.

use std::collections::HashSet;

use rusqlite::params;
use serde::Serialize;

use super::{now_ms, Result, Store};

/// A student's visit to a lesson.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Visit {
    pub slug: String,
    /// The student reached the end of the lesson at least once.
    pub read: bool,
}

/// The widgets (`<lesson slug>/<key>`) in which a student has done what each kind asks.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct WidgetEvidence {
    /// A job started from the widget finished.
    pub finished_jobs: HashSet<String>,
    /// An evaluation was asked for from the widget.
    pub evaluations: HashSet<String>,
    /// A comparison was made from the widget.
    pub comparisons: HashSet<String>,
    /// An experiment of the widget has all its runs started and their jobs finished.
    pub finished_experiments: HashSet<String>,
}

impl Store {
    /// Records that `owner` opened lesson `slug` now, and with `read` that they reached its end
    /// (the first visit's time and a first read are kept).
    pub fn record_visit(&self, owner: &str, slug: &str, read: bool) -> Result<()> {
        let now = now_ms();
        let read_ms = read.then_some(now);
        self.conn.execute(
            "INSERT INTO lesson_visits (owner, slug, first_ms, last_ms, read_ms) VALUES (?1, ?2, ?3, ?3, ?4)
             ON CONFLICT (owner, slug) DO UPDATE SET last_ms = excluded.last_ms,
                 read_ms = COALESCE(lesson_visits.read_ms, excluded.read_ms)",
            params![owner, slug, now, read_ms],
        )?;
        Ok(())
    }

    /// The lessons `owner` has opened, in no particular order.
    pub fn visited_lessons(&self, owner: &str) -> Result<Vec<Visit>> {
        let mut stmt = self
            .conn
            .prepare("SELECT slug, read_ms IS NOT NULL FROM lesson_visits WHERE owner = ?1")?;
        let visits = stmt
            .query_map([owner], |r| {
                Ok(Visit {
                    slug: r.get(0)?,
                    read: r.get(1)?,
                })
            })?
            .collect::<rusqlite::Result<_>>()?;
        Ok(visits)
    }

    /// The widgets `owner` has done something in, by kind of evidence.
    pub fn widget_evidence(&self, owner: &str) -> Result<WidgetEvidence> {
        let set = |sql: &str| -> Result<HashSet<String>> {
            let mut stmt = self.conn.prepare_cached(sql)?;
            let rows = stmt
                .query_map([owner], |r| r.get(0))?
                .collect::<rusqlite::Result<_>>()?;
            Ok(rows)
        };
        Ok(WidgetEvidence {
            finished_jobs: set(
                "SELECT DISTINCT widget FROM jobs WHERE owner = ?1 AND widget IS NOT NULL AND status = 'finished'",
            )?,
            evaluations: set(
                "SELECT DISTINCT e.widget FROM evaluations e JOIN jobs j ON j.id = e.job_id
                 WHERE j.owner = ?1 AND e.widget IS NOT NULL",
            )?,
            comparisons: set("SELECT DISTINCT widget FROM comparisons WHERE owner = ?1 AND widget IS NOT NULL")?,
            finished_experiments: set(
                "SELECT DISTINCT x.widget FROM experiments x WHERE x.owner = ?1 AND x.widget IS NOT NULL
                 AND NOT EXISTS (SELECT 1 FROM experiment_runs r LEFT JOIN jobs j ON j.id = r.job_id
                                 WHERE r.experiment_id = x.id AND (j.status IS NULL OR j.status != 'finished'))",
            )?,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn visits_are_per_owner_and_a_read_is_kept() {
        let dir = tempfile::tempdir().unwrap();
        let store = Store::open(dir.path()).unwrap();
        store.record_visit("ana", "01-a", false).unwrap();
        store.record_visit("ana", "01-a", true).unwrap();
        store.record_visit("ana", "01-a", false).unwrap();
        store.record_visit("ana", "02-b", false).unwrap();
        store.record_visit("bia", "03-c", true).unwrap();
        let mut ana = store.visited_lessons("ana").unwrap();
        ana.sort_by(|a, b| a.slug.cmp(&b.slug));
        let visit = |slug: &str, read| Visit {
            slug: slug.into(),
            read,
        };
        assert_eq!(ana, [visit("01-a", true), visit("02-b", false)]);
        assert_eq!(store.visited_lessons("caio").unwrap(), Vec::<Visit>::new());
    }
}
