//! Which lessons each student has opened: the "lida" of the course index. A visit is evidence a
//! page load gives, so it is recorded, not graded.

use rusqlite::params;

use super::{now_ms, Result, Store};

impl Store {
    /// Records that `owner` opened lesson `slug` now (the first visit's time is kept).
    pub fn record_visit(&self, owner: &str, slug: &str) -> Result<()> {
        let now = now_ms();
        self.conn.execute(
            "INSERT INTO lesson_visits (owner, slug, first_ms, last_ms) VALUES (?1, ?2, ?3, ?3)
             ON CONFLICT (owner, slug) DO UPDATE SET last_ms = excluded.last_ms",
            params![owner, slug, now],
        )?;
        Ok(())
    }

    /// The slugs `owner` has opened, in no particular order.
    pub fn visited_lessons(&self, owner: &str) -> Result<Vec<String>> {
        let mut stmt = self.conn.prepare("SELECT slug FROM lesson_visits WHERE owner = ?1")?;
        let slugs = stmt
            .query_map([owner], |r| r.get(0))?
            .collect::<rusqlite::Result<_>>()?;
        Ok(slugs)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn visits_are_per_owner_and_recorded_once() {
        let dir = tempfile::tempdir().unwrap();
        let store = Store::open(dir.path()).unwrap();
        store.record_visit("ana", "01-a").unwrap();
        store.record_visit("ana", "01-a").unwrap();
        store.record_visit("ana", "02-b").unwrap();
        store.record_visit("bia", "03-c").unwrap();
        let mut ana = store.visited_lessons("ana").unwrap();
        ana.sort();
        assert_eq!(ana, ["01-a", "02-b"]);
        assert_eq!(store.visited_lessons("caio").unwrap(), Vec::<String>::new());
    }
}
