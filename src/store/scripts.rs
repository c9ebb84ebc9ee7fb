//! Students' scripts and their versions. A version is never changed once written: what a job
//! ran can always be read back by its env id, `meu/<name>-v<version>`.

use rusqlite::{params, OptionalExtension, Row};

use super::{now_ms, Result, Store};

/// One version of a student's script.
#[derive(Clone, Debug, PartialEq)]
pub struct ScriptVersion {
    pub id: i64,
    pub script_id: i64,
    pub owner: String,
    pub name: String,
    pub version: u32,
    /// `env`, `reach_goal` or `obstacle_avoid` (`rl::script::ScriptKind`).
    pub kind: String,
    pub source: String,
    pub created_ms: i64,
    /// Whether `check_env` passed, once it ran.
    pub check_ok: Option<bool>,
    /// The check's report (JSON), once it ran.
    pub check_report: Option<String>,
}

/// A script with its newest version.
#[derive(Clone, Debug, PartialEq)]
pub struct ScriptSummary {
    pub id: i64,
    pub name: String,
    pub created_ms: i64,
    pub latest: ScriptVersion,
    pub versions: u32,
}

const VERSION_COLUMNS: &str = "v.id, v.script_id, s.owner, s.name, v.version, v.kind, v.source, v.created_ms, \
                               v.check_ok, v.check_report";

fn version_row(r: &Row) -> rusqlite::Result<ScriptVersion> {
    Ok(ScriptVersion {
        id: r.get(0)?,
        script_id: r.get(1)?,
        owner: r.get(2)?,
        name: r.get(3)?,
        version: r.get(4)?,
        kind: r.get(5)?,
        source: r.get(6)?,
        created_ms: r.get(7)?,
        check_ok: r.get::<_, Option<i64>>(8)?.map(|b| b != 0),
        check_report: r.get(9)?,
    })
}

impl Store {
    /// The bytes of source every version of `owner`'s scripts holds, all together.
    pub fn script_bytes(&self, owner: &str) -> Result<u64> {
        Ok(self.conn.query_row(
            "SELECT coalesce(sum(length(CAST(v.source AS BLOB))), 0) FROM script_versions v
             JOIN scripts s ON s.id = v.script_id WHERE s.owner = ?1",
            [owner],
            |r| super::get_u64(r, 0),
        )?)
    }

    /// Saves `source` as the next version of `owner`'s script `name` (created if new), and says
    /// whether a version was added: when the newest version already has this kind and source,
    /// returns it instead of a copy.
    pub fn save_script(&self, owner: &str, name: &str, kind: &str, source: &str) -> Result<(ScriptVersion, bool)> {
        let tx = self.write_tx()?;
        let now = now_ms();
        tx.execute(
            "INSERT INTO scripts (owner, name, created_ms) VALUES (?1, ?2, ?3) ON CONFLICT (owner, name) DO NOTHING",
            params![owner, name, now],
        )?;
        let script_id: i64 = tx.query_row(
            "SELECT id FROM scripts WHERE owner = ?1 AND name = ?2",
            params![owner, name],
            |r| r.get(0),
        )?;
        let latest: Option<(i64, u32, String, String)> = tx
            .query_row(
                "SELECT id, version, kind, source FROM script_versions WHERE script_id = ?1 ORDER BY version DESC LIMIT 1",
                params![script_id],
                |r| Ok((r.get(0)?, r.get(1)?, r.get(2)?, r.get(3)?)),
            )
            .optional()?;
        let (id, added) = match latest {
            Some((id, _, k, s)) if k == kind && s == source => (id, false),
            other => {
                let version = other.map_or(1, |(_, v, _, _)| v + 1);
                let id = tx.query_row(
                    "INSERT INTO script_versions (script_id, version, kind, source, created_ms) \
                     VALUES (?1, ?2, ?3, ?4, ?5) RETURNING id",
                    params![script_id, version, kind, source, now],
                    |r| r.get(0),
                )?;
                (id, true)
            }
        };
        let v = tx.query_row(
            &format!(
                "SELECT {VERSION_COLUMNS} FROM script_versions v JOIN scripts s ON s.id = v.script_id WHERE v.id = ?1"
            ),
            params![id],
            version_row,
        )?;
        tx.commit()?;
        Ok((v, added))
    }

    /// Version `version` of `owner`'s script `name`.
    pub fn script_version(&self, owner: &str, name: &str, version: u32) -> Result<Option<ScriptVersion>> {
        Ok(self
            .conn
            .query_row(
                &format!(
                    "SELECT {VERSION_COLUMNS} FROM script_versions v JOIN scripts s ON s.id = v.script_id \
                     WHERE s.owner = ?1 AND s.name = ?2 AND v.version = ?3"
                ),
                params![owner, name, version],
                version_row,
            )
            .optional()?)
    }

    /// Every version of `owner`'s script `name` (of all their scripts when `None`), by name and
    /// version.
    pub fn script_versions(&self, owner: &str, name: Option<&str>) -> Result<Vec<ScriptVersion>> {
        let mut stmt = self.conn.prepare(&format!(
            "SELECT {VERSION_COLUMNS} FROM script_versions v JOIN scripts s ON s.id = v.script_id \
             WHERE s.owner = ?1 AND (?2 IS NULL OR s.name = ?2) ORDER BY s.name, v.version"
        ))?;
        let rows = stmt.query_map(params![owner, name], version_row)?;
        Ok(rows.collect::<rusqlite::Result<_>>()?)
    }

    /// `owner`'s scripts with their newest versions, by name.
    pub fn list_scripts(&self, owner: &str) -> Result<Vec<ScriptSummary>> {
        let mut stmt = self.conn.prepare(&format!(
            "SELECT {VERSION_COLUMNS}, s.created_ms, (SELECT count(*) FROM script_versions c WHERE c.script_id = s.id) \
             FROM scripts s JOIN script_versions v ON v.script_id = s.id \
             WHERE s.owner = ?1 AND v.version = (SELECT max(version) FROM script_versions m WHERE m.script_id = s.id) \
             ORDER BY s.name"
        ))?;
        let rows = stmt.query_map(params![owner], |r| {
            let latest = version_row(r)?;
            Ok(ScriptSummary {
                id: latest.script_id,
                name: latest.name.clone(),
                created_ms: r.get(10)?,
                versions: r.get(11)?,
                latest,
            })
        })?;
        Ok(rows.collect::<rusqlite::Result<_>>()?)
    }

    /// Records what `check_env` found on version `id`.
    pub fn set_script_check(&self, id: i64, ok: bool, report_json: &str) -> Result<()> {
        let tx = self.write_tx()?;
        tx.execute(
            "UPDATE script_versions SET check_ok = ?2, check_report = ?3 WHERE id = ?1",
            params![id, ok as i64, report_json],
        )?;
        tx.commit()?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn versions_grow_only_when_the_source_changes_and_stay_per_owner() {
        let dir = tempfile::tempdir().unwrap();
        let store = Store::open(dir.path()).unwrap();
        let (v1, added1) = store.save_script("1", "Robo", "env", "a = 1").unwrap();
        let (same, added_again) = store.save_script("1", "Robo", "env", "a = 1").unwrap();
        let (v2, _) = store.save_script("1", "Robo", "env", "a = 2").unwrap();
        assert_eq!((v1.version, same.id, v2.version), (1, v1.id, 2));
        assert_eq!((added1, added_again), (true, false));
        let (other, _) = store.save_script("2", "Robo", "env", "b = 1").unwrap();
        assert_eq!(other.version, 1);
        assert_eq!(store.script_version("1", "Robo", 1).unwrap().unwrap().source, "a = 1");
        assert!(store.script_version("2", "Robo", 2).unwrap().is_none());
        store.set_script_check(v2.id, true, "{}").unwrap();
        let list = store.list_scripts("1").unwrap();
        assert_eq!(
            (list.len(), list[0].versions, list[0].latest.check_ok),
            (1, 2, Some(true))
        );
        store.save_script("1", "Outro", "env", "c = 1").unwrap();
        assert_eq!(store.script_versions("1", Some("Robo")).unwrap().len(), 2);
        let all: Vec<_> = store
            .script_versions("1", None)
            .unwrap()
            .iter()
            .map(|v| (v.name.clone(), v.version))
            .collect();
        assert_eq!(all, [("Outro".into(), 1), ("Robo".into(), 1), ("Robo".into(), 2)]);
    }
}
