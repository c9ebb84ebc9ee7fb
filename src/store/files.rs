//! Rows of the model and checkpoint files in the data dir, and the recovery that keeps rows and files matched.
//! The order the writer of the files must follow is in the module docs of `store`.

use std::fmt;
use std::path::{Component, Path, PathBuf};

use rusqlite::types::{Assign, FromSql, FromSqlError, FromSqlResult, ToSql, ValueRef};
use rusqlite::{params, OptionalExtension, Row};
use serde::Serialize;

use super::jobs::JobId;
use super::{get_u64, now_ms, to_sql_int, Result, Store, StoreError, CHECKPOINTS_DIR, MODELS_DIR, ORPHANS_DIR};

/// What a file holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum FileKind {
    /// The policy as SB3 loads it, under `models/`.
    Model,
    /// Policy, optimiser state and counters to resume from, under `checkpoints/`.
    Checkpoint,
    /// The policy of the best evaluation during training (SB3's `best_model.zip`), under `models/`.
    BestModel,
}

impl FileKind {
    pub fn as_str(self) -> &'static str {
        match self {
            FileKind::Model => "model",
            FileKind::Checkpoint => "checkpoint",
            FileKind::BestModel => "best_model",
        }
    }

    /// The folder of the data dir where files of this kind live.
    pub fn dir(self) -> &'static str {
        match self {
            FileKind::Model | FileKind::BestModel => MODELS_DIR,
            FileKind::Checkpoint => CHECKPOINTS_DIR,
        }
    }
}

impl fmt::Display for FileKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl ToSql for FileKind {
    fn to_sql(&self, a: Assign<'_>) -> rusqlite::Result<()> {
        self.as_str().to_sql(a)
    }
}

impl FromSql for FileKind {
    fn column_result(value: ValueRef<'_>) -> FromSqlResult<Self> {
        match value.as_str()? {
            "model" => Ok(FileKind::Model),
            "checkpoint" => Ok(FileKind::Checkpoint),
            "best_model" => Ok(FileKind::BestModel),
            other => Err(FromSqlError::Other(format!("unknown file kind '{other}'").into())),
        }
    }
}

/// A registered file.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct FileRow {
    pub id: i64,
    pub job_id: JobId,
    pub kind: FileKind,
    /// Relative to the data dir, `/`-separated: `checkpoints/job-3/ppo_model_20480_steps.safetensors`.
    pub path: String,
    /// The step count of the policy in it.
    pub num_timesteps: u64,
    pub size_bytes: u64,
    /// Unix milliseconds of its registration.
    pub created_ms: i64,
}

/// A file under `models/` or `checkpoints/` that no row names.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct OrphanFile {
    /// Relative to the data dir.
    pub path: String,
    /// Where reconcile() moved it (relative to the data dir); `None` from scan_orphans().
    pub moved_to: Option<String>,
}

/// What [`Store::scan_orphans`] found or [`Store::reconcile`] repaired.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize)]
pub struct Orphans {
    /// Rows whose file is missing (reconcile() deleted them).
    pub rows_without_file: Vec<FileRow>,
    /// Files without a row (reconcile() moved them to `orphans/`).
    pub files_without_row: Vec<OrphanFile>,
}

impl Orphans {
    pub fn is_empty(&self) -> bool {
        self.rows_without_file.is_empty() && self.files_without_row.is_empty()
    }
}

const FILE_COLUMNS: &str = "id, job_id, kind, path, num_timesteps, size_bytes, created_ms";

fn file_from_row(row: &Row<'_>) -> rusqlite::Result<FileRow> {
    Ok(FileRow {
        id: row.get(0)?,
        job_id: row.get(1)?,
        kind: row.get(2)?,
        path: row.get(3)?,
        num_timesteps: get_u64(row, 4)?,
        size_bytes: get_u64(row, 5)?,
        created_ms: row.get(6)?,
    })
}

fn invalid(path: &Path, reason: impl Into<String>) -> StoreError {
    StoreError::InvalidPath {
        path: path.to_path_buf(),
        reason: reason.into(),
    }
}

impl Store {
    /// The absolute path of a path relative to the data dir (as stored in [`FileRow::path`]).
    pub fn absolute(&self, relative: &str) -> PathBuf {
        relative.split('/').fold(self.data_dir.clone(), |p, c| p.join(c))
    }

    /// Where a job's model goes: `<data>/models/job-<id>.safetensors`.
    pub fn model_path(&self, job_id: JobId) -> PathBuf {
        self.data_dir.join(MODELS_DIR).join(format!("job-{job_id}.safetensors"))
    }

    /// The folder of a job's checkpoints: `<data>/checkpoints/job-<id>` (the trainer names the files
    /// `ppo_model_<steps>_steps.safetensors`).
    pub fn checkpoint_dir(&self, job_id: JobId) -> PathBuf {
        self.data_dir.join(CHECKPOINTS_DIR).join(format!("job-{job_id}"))
    }

    /// `path` (absolute inside the data dir, or relative to it) as stored: relative, `/`-separated, and under
    /// the kind's folder.
    fn stored_path(&self, path: &Path, kind: FileKind) -> Result<String> {
        let relative = if path.is_absolute() {
            match path.strip_prefix(&self.data_dir) {
                Ok(r) => r.to_path_buf(),
                // The data dir is canonical; the path may reach it through a symlink.
                Err(_) => std::fs::canonicalize(path)
                    .ok()
                    .and_then(|c| c.strip_prefix(&self.data_dir).ok().map(Path::to_path_buf))
                    .ok_or_else(|| invalid(path, format!("fica fora da pasta de dados {}", self.data_dir.display())))?,
            }
        } else {
            path.to_path_buf()
        };
        let mut parts = Vec::new();
        for c in relative.components() {
            match c {
                Component::Normal(s) => parts.push(
                    s.to_str()
                        .ok_or_else(|| invalid(path, "o nome não é UTF-8"))?
                        .to_string(),
                ),
                Component::CurDir => {}
                _ => return Err(invalid(path, "use um caminho sem '..' dentro da pasta de dados")),
            }
        }
        if parts.len() < 2 || parts[0] != kind.dir() {
            return Err(invalid(
                path,
                format!("um arquivo do tipo '{kind}' fica dentro de '{}/'", kind.dir()),
            ));
        }
        Ok(parts.join("/"))
    }

    /// Registers a file that has been written (atomically) into the data dir: file first, then row. The size
    /// is read from the file, which must exist. Registering the same path again (a model saved again when a
    /// resumed job ends) updates its row; a path another job registered is refused.
    pub fn register_file(
        &self,
        job_id: JobId,
        kind: FileKind,
        path: impl AsRef<Path>,
        num_timesteps: u64,
    ) -> Result<FileRow> {
        let stored = self.stored_path(path.as_ref(), kind)?;
        let absolute = self.absolute(&stored);
        let meta = std::fs::metadata(&absolute).map_err(|e| StoreError::io(&absolute, e))?;
        if !meta.is_file() {
            return Err(invalid(&absolute, "não é um arquivo"));
        }
        let size = to_sql_int(meta.len(), "size_bytes")?;
        let steps = to_sql_int(num_timesteps, "num_timesteps")?;
        let tx = self.write_tx()?;
        let exists: i64 = tx.query_row("SELECT count(*) FROM jobs WHERE id = ?1", [job_id], |r| r.get(0))?;
        if exists == 0 {
            return Err(StoreError::JobNotFound(job_id));
        }
        let row = tx
            .query_row(
                &format!(
                    "INSERT INTO files (job_id, kind, path, num_timesteps, size_bytes, created_ms)
                     VALUES (?1, ?2, ?3, ?4, ?5, ?6)
                     ON CONFLICT (path) DO UPDATE SET kind = excluded.kind, num_timesteps = excluded.num_timesteps,
                         size_bytes = excluded.size_bytes, created_ms = excluded.created_ms
                     WHERE files.job_id = excluded.job_id
                     RETURNING {FILE_COLUMNS}"
                ),
                params![job_id, kind, stored, steps, size, now_ms()],
                file_from_row,
            )
            .optional()?;
        let Some(row) = row else {
            let other_job = tx.query_row("SELECT job_id FROM files WHERE path = ?1", [&stored], |r| r.get(0))?;
            return Err(StoreError::PathTaken {
                path: stored,
                other_job,
            });
        };
        tx.commit()?;
        Ok(row)
    }

    /// Deletes a file's row (row first: remove the file after this returns). Returns the row, if there was one.
    pub fn unregister_file(&self, path: impl AsRef<Path>) -> Result<Option<FileRow>> {
        let path = path.as_ref();
        let stored = self
            .stored_path(path, FileKind::Model)
            .or_else(|_| self.stored_path(path, FileKind::Checkpoint))?;
        let tx = self.write_tx()?;
        let row = tx
            .query_row(
                &format!("DELETE FROM files WHERE path = ?1 RETURNING {FILE_COLUMNS}"),
                [stored],
                file_from_row,
            )
            .optional()?;
        tx.commit()?;
        Ok(row)
    }

    /// The job's files (of one kind, or all), by step count.
    pub fn list_files(&self, job_id: JobId, kind: Option<FileKind>) -> Result<Vec<FileRow>> {
        let mut stmt = self.conn.prepare_cached(&format!(
            "SELECT {FILE_COLUMNS} FROM files WHERE job_id = ?1 AND (?2 IS NULL OR kind = ?2)
             ORDER BY num_timesteps, id"
        ))?;
        let rows = stmt
            .query_map(params![job_id, kind], file_from_row)?
            .collect::<rusqlite::Result<_>>()?;
        Ok(rows)
    }

    /// The job's checkpoint with the most steps: where a resume starts.
    pub fn latest_checkpoint(&self, job_id: JobId) -> Result<Option<FileRow>> {
        self.latest_file(job_id, FileKind::Checkpoint)
    }

    /// The job's model with the most steps (normally its only one).
    pub fn latest_model(&self, job_id: JobId) -> Result<Option<FileRow>> {
        self.latest_file(job_id, FileKind::Model)
    }

    /// The job's best model of its evaluations during training, if it has one.
    pub fn best_model(&self, job_id: JobId) -> Result<Option<FileRow>> {
        self.latest_file(job_id, FileKind::BestModel)
    }

    fn latest_file(&self, job_id: JobId, kind: FileKind) -> Result<Option<FileRow>> {
        Ok(self
            .conn
            .query_row(
                &format!(
                    "SELECT {FILE_COLUMNS} FROM files WHERE job_id = ?1 AND kind = ?2
                     ORDER BY num_timesteps DESC, id DESC LIMIT 1"
                ),
                params![job_id, kind],
                file_from_row,
            )
            .optional()?)
    }

    /// Rows whose file is missing and files under `models/` or `checkpoints/` that no row names, without
    /// changing anything.
    pub fn scan_orphans(&self) -> Result<Orphans> {
        self.orphans(false)
    }

    /// Start-up recovery, so that no file is left without its row nor a row without its file: deletes the
    /// rows whose file is missing and moves the files without a row to `orphans/` (same relative path; `.1`,
    /// `.2`, … appended if taken), then removes the folders left empty. Returns what it did. Run it before any
    /// worker starts writing files.
    pub fn reconcile(&self) -> Result<Orphans> {
        self.orphans(true)
    }

    fn orphans(&self, repair: bool) -> Result<Orphans> {
        // One write transaction: no registration slips in between the look at the rows and at the files.
        let tx = self.write_tx()?;
        let rows: Vec<FileRow> = {
            let mut stmt = tx.prepare(&format!("SELECT {FILE_COLUMNS} FROM files ORDER BY id"))?;
            let rows = stmt.query_map([], file_from_row)?.collect::<rusqlite::Result<_>>()?;
            rows
        };
        let mut found = Orphans::default();
        let mut known = std::collections::HashSet::new();
        for row in rows {
            if self.absolute(&row.path).is_file() {
                known.insert(row.path.clone());
            } else {
                found.rows_without_file.push(row);
            }
        }
        let mut on_disk = Vec::new();
        for dir in [MODELS_DIR, CHECKPOINTS_DIR] {
            walk(&self.data_dir.join(dir), dir, &mut on_disk)?;
        }
        on_disk.sort();
        for path in on_disk.into_iter().filter(|p| !known.contains(p)) {
            let moved_to = if repair {
                Some(self.move_to_orphans(&path)?)
            } else {
                None
            };
            found.files_without_row.push(OrphanFile { path, moved_to });
        }
        if repair {
            for row in &found.rows_without_file {
                tx.execute("DELETE FROM files WHERE id = ?1", [row.id])?;
            }
            tx.commit()?;
            for dir in [MODELS_DIR, CHECKPOINTS_DIR] {
                prune_empty_dirs(&self.data_dir.join(dir));
            }
        }
        Ok(found)
    }

    /// Moves `relative` to `orphans/relative` (or `.1`, `.2`, … if taken); returns the new relative path.
    fn move_to_orphans(&self, relative: &str) -> Result<String> {
        let mut target = format!("{ORPHANS_DIR}/{relative}");
        let mut n = 0;
        while std::fs::symlink_metadata(self.absolute(&target)).is_ok() {
            n += 1;
            target = format!("{ORPHANS_DIR}/{relative}.{n}");
        }
        let to = self.absolute(&target);
        if let Some(parent) = to.parent() {
            std::fs::create_dir_all(parent).map_err(|e| StoreError::io(parent, e))?;
        }
        let from = self.absolute(relative);
        std::fs::rename(&from, &to).map_err(|e| StoreError::io(&from, e))?;
        Ok(target)
    }

    /// Removes files whose rows are gone (what [`Store::delete_job`] returned), then the job folders left
    /// empty under `models/` and `checkpoints/`. A file already missing is no error.
    pub fn remove_files(&self, paths: &[PathBuf]) -> Result<()> {
        let roots = [self.data_dir.join(MODELS_DIR), self.data_dir.join(CHECKPOINTS_DIR)];
        for path in paths {
            match std::fs::remove_file(path) {
                Ok(()) => {}
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                Err(e) => return Err(StoreError::io(path, e)),
            }
            let mut dir = path.parent();
            while let Some(d) = dir {
                if roots.iter().any(|r| r == d) || !roots.iter().any(|r| d.starts_with(r)) {
                    break;
                }
                // Fails (and stops) on a folder that still has files.
                if std::fs::remove_dir(d).is_err() {
                    break;
                }
                dir = d.parent();
            }
        }
        Ok(())
    }
}

/// Collects the relative paths (`prefix/...`) of everything but folders under `dir`. Symlinks are not
/// followed: a link is an entry like a file.
fn walk(dir: &Path, prefix: &str, out: &mut Vec<String>) -> Result<()> {
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(()),
        Err(e) => return Err(StoreError::io(dir, e)),
    };
    for entry in entries {
        let entry = entry.map_err(|e| StoreError::io(dir, e))?;
        let name = entry.file_name();
        let Some(name) = name.to_str() else {
            // A name that isn't UTF-8 can't have a row; leave it where it is.
            continue;
        };
        let relative = format!("{prefix}/{name}");
        let file_type = entry.file_type().map_err(|e| StoreError::io(entry.path(), e))?;
        if file_type.is_dir() {
            walk(&entry.path(), &relative, out)?;
        } else {
            out.push(relative);
        }
    }
    Ok(())
}

/// Removes the empty folders below `root` (not `root` itself).
fn prune_empty_dirs(root: &Path) {
    let Ok(entries) = std::fs::read_dir(root) else { return };
    for entry in entries.flatten() {
        if entry.file_type().is_ok_and(|t| t.is_dir()) {
            let path = entry.path();
            prune_empty_dirs(&path);
            let _ = std::fs::remove_dir(&path);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stored_paths_are_relative_and_inside_their_folder() {
        let dir = tempfile::tempdir().unwrap();
        let store = Store::open(dir.path()).unwrap();
        let ck = FileKind::Checkpoint;
        assert_eq!(
            store
                .stored_path(Path::new("checkpoints/job-1/a.safetensors"), ck)
                .unwrap(),
            "checkpoints/job-1/a.safetensors"
        );
        let abs = store.checkpoint_dir(1).join("a.safetensors");
        assert_eq!(store.stored_path(&abs, ck).unwrap(), "checkpoints/job-1/a.safetensors");
        assert_eq!(
            store.stored_path(&store.model_path(7), FileKind::Model).unwrap(),
            "models/job-7.safetensors"
        );
        for bad in [
            "models/job-1.safetensors",
            "checkpoints/../x",
            "checkpoints",
            "/etc/passwd",
            "x/a",
        ] {
            let err = store.stored_path(Path::new(bad), ck).unwrap_err();
            assert!(matches!(err, StoreError::InvalidPath { .. }), "{bad}: {err}");
        }
        assert_eq!(store.absolute("models/job-7.safetensors"), store.model_path(7));
    }
}
