//! Persistence: the SQLite database (through rusqlite) and the data dir. Nothing else in Reforço touches SQL.
//!
//! # The data dir
//!
//! ```text
//! data/                         (default `./data`, see DEFAULT_DATA_DIR)
//!   reforco.sqlite3             the database, in WAL mode (with -wal and -shm beside it while open)
//!   models/job-<id>.safetensors the model a job finished or stopped with (SB3-loadable)
//!   checkpoints/job-<id>/ppo_model_<steps>_steps.safetensors
//!   orphans/                    files reconcile() found without a row; moved aside, never deleted, counted by /healthz
//! ```
//!
//! Every path stored in the database is relative to the data dir and `/`-separated, so a data dir can be moved.
//!
//! # The order of writes: files and their rows
//!
//! The invariant is that a row in `files` names a file that exists. Whoever writes files (the jobs layer) keeps
//! it by following two rules:
//!
//! 1. **Create: file first, then row.** Write the file atomically (a temporary name in the same folder, fsync,
//!    rename: `rl::checkpoint` does so), then call [`Store::register_file`], which refuses a file that isn't
//!    there.
//! 2. **Delete: row first, then file.** Call [`Store::unregister_file`] or [`Store::delete_job`] (which returns
//!    the paths of the job's files), and only after it returns remove the files ([`Store::remove_files`]).
//!
//! A crash between the two steps of either leaves a file without a row, never a row without a file, and
//! [`Store::reconcile`] at the next start-up moves such a file to `orphans/`. (A row without a file can still
//! come from outside: files deleted by hand, a backup restored in part; reconcile() deletes those rows.)
//!
//! # Start-up
//!
//! [`Store::open`] (creates the dir and the database, applies the migrations) →
//! [`Store::mark_running_as_interrupted`] (jobs that were running when the process died) →
//! [`Store::reconcile`] → start the workers. reconcile() must not run while something writes files: it would
//! take a file still under its temporary name for an orphan.
//!
//! # Threads and connections
//!
//! A [`Store`] owns one `rusqlite::Connection`: it is `Send`, not `Sync`. Keep it on one blocking thread or
//! behind a mutex, or open one `Store` per thread: several stores on the same data dir work together, because
//! in WAL mode readers never wait for the writer, and every write is one `BEGIN IMMEDIATE` transaction that
//! waits up to [`BUSY_TIMEOUT`] for the other writers.

mod comparisons;
pub mod disk;
mod error;
mod evaluations;
mod experiments;
mod files;
mod grading;
mod jobs;
mod metrics;
mod migrations;
mod progress;
mod scripts;
mod students;

use std::path::{Path, PathBuf};
use std::time::Duration;

use rusqlite::{Connection, Transaction, TransactionBehavior};

pub use comparisons::{Comparison, NewComparison};
pub use disk::{Disk, DiskFault, DiskHealth, DiskSettings};
pub use error::{Result, StoreError};
pub use evaluations::{Evaluation, NewEvaluation};
pub use experiments::{Experiment, ExperimentRun, NewExperiment, RunState};
pub use files::{FileKind, FileRow, OrphanFile, Orphans};
pub use grading::{
    AuditEntry, Certificate, HeldoutEvaluation, NewHeldout, Override, QuizAttempt, Report, SharedUpload, Upload,
};
pub use jobs::{Job, JobFilter, JobId, JobStatus, NewJob, UnknownStatus, STOP_REWARD_THRESHOLD};
pub use metrics::{Episode, EpisodeRow, NewProgress, ProgressRow, Truncated};
pub use migrations::SCHEMA_VERSION;
pub use progress::{Visit, WidgetEvidence};
pub use scripts::{ScriptSummary, ScriptVersion};
pub use students::{
    owner_key, ApiToken, AuthSession, Class, Student, SESSION_IDLE_DAYS, SESSION_MAX_AGE_DAYS, SESSION_TOUCH_MS,
};

/// The data dir used when none is given.
pub const DEFAULT_DATA_DIR: &str = "data";
/// The database's file name inside the data dir.
pub const DB_FILE: &str = "reforco.sqlite3";
/// Folder of the final models, inside the data dir.
pub const MODELS_DIR: &str = "models";
/// Folder of the checkpoints, inside the data dir.
pub const CHECKPOINTS_DIR: &str = "checkpoints";
/// Folder where reconcile() moves files that have no row.
pub const ORPHANS_DIR: &str = "orphans";
/// What a path must escape to sit in a `file:` URI.
const URI_PATH: &percent_encoding::AsciiSet = &percent_encoding::CONTROLS.add(b' ').add(b'?').add(b'#').add(b'%');
/// How long a write waits for another connection's write before failing with [`StoreError::Busy`].
pub const BUSY_TIMEOUT: Duration = Duration::from_secs(5);

/// The database and the data dir.
pub struct Store {
    conn: Connection,
    /// Absolute and canonical.
    data_dir: PathBuf,
}

impl Store {
    /// Opens the data dir, creating it, its folders and the database if needed, and brings the schema up to
    /// date. Opening an existing data dir again is safe (the migrations already applied are skipped), also while
    /// another `Store` has it open.
    pub fn open(data_dir: impl AsRef<Path>) -> Result<Store> {
        let data_dir = data_dir.as_ref();
        for sub in [MODELS_DIR, CHECKPOINTS_DIR] {
            let dir = data_dir.join(sub);
            std::fs::create_dir_all(&dir).map_err(|e| StoreError::io(&dir, e))?;
        }
        let data_dir = std::fs::canonicalize(data_dir).map_err(|e| StoreError::io(data_dir, e))?;
        let db_path = data_dir.join(DB_FILE);
        let conn = Connection::open(&db_path)?;
        conn.busy_timeout(BUSY_TIMEOUT)?;
        let mode: String = conn.pragma_update_and_check(None, "journal_mode", "WAL", |row| row.get(0))?;
        if !mode.eq_ignore_ascii_case("wal") {
            return Err(StoreError::WalUnavailable { path: db_path, mode });
        }
        // FULL: each commit is fsynced, so a finished job survives a power cut too (NORMAL would only survive a
        // crash of the process). Commits are batched (a few per second per job), so the cost is small.
        conn.pragma_update(None, "synchronous", "FULL")?;
        conn.pragma_update(None, "foreign_keys", true)?;
        migrations::migrate(&conn, &db_path)?;
        Ok(Store { conn, data_dir })
    }

    /// Opens the store of `data_dir` for reading only, when [`Store::open`] cannot write (a full or
    /// read-only disk), to serve what it has. Read-only with the write-ahead log if SQLite can still
    /// read it; else `immutable` (no lock, no journal: what the database file holds, which after a
    /// clean shutdown is everything). Every write through it fails (`SQLITE_READONLY`).
    pub fn open_immutable(data_dir: impl AsRef<Path>) -> Result<Store> {
        let data_dir = data_dir.as_ref();
        let data_dir = std::fs::canonicalize(data_dir).map_err(|e| StoreError::io(data_dir, e))?;
        let db_path = data_dir.join(DB_FILE);
        let path = percent_encoding::utf8_percent_encode(&db_path.to_string_lossy(), URI_PATH).to_string();
        let flags = rusqlite::OpenFlags::SQLITE_OPEN_READ_ONLY | rusqlite::OpenFlags::SQLITE_OPEN_URI;
        let readable = |uri: String| -> rusqlite::Result<(Connection, u32)> {
            let conn = Connection::open_with_flags(uri, flags)?;
            let version = conn.pragma_query_value(None, "user_version", |row| row.get(0))?;
            Ok((conn, version))
        };
        let (conn, found) =
            readable(format!("file:{path}?mode=ro")).or_else(|_| readable(format!("file:{path}?immutable=1")))?;
        if found != migrations::SCHEMA_VERSION {
            return Err(StoreError::SchemaTooNew {
                path: db_path,
                found,
                supported: migrations::SCHEMA_VERSION,
            });
        }
        Ok(Store { conn, data_dir })
    }

    /// The data dir, absolute and canonical.
    pub fn data_dir(&self) -> &Path {
        &self.data_dir
    }

    /// The database file.
    pub fn db_path(&self) -> PathBuf {
        self.data_dir.join(DB_FILE)
    }

    /// The schema version recorded in the database (`PRAGMA user_version`).
    pub fn schema_version(&self) -> Result<u32> {
        Ok(self.conn.pragma_query_value(None, "user_version", |row| row.get(0))?)
    }

    /// `PRAGMA journal_mode`: always `"wal"` for an opened store.
    pub fn journal_mode(&self) -> Result<String> {
        Ok(self.conn.pragma_query_value(None, "journal_mode", |row| row.get(0))?)
    }

    /// A write transaction. `IMMEDIATE` takes the write lock at the start, so it waits for other writers
    /// (busy_timeout) instead of failing when a read inside it would have to be upgraded to a write.
    fn write_tx(&self) -> Result<Transaction<'_>> {
        Ok(Transaction::new_unchecked(&self.conn, TransactionBehavior::Immediate)?)
    }
}

/// Milliseconds since the Unix epoch.
pub(crate) fn now_ms() -> i64 {
    let since = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .unwrap_or_default();
    i64::try_from(since.as_millis()).unwrap_or(i64::MAX)
}

/// A count for an INTEGER column.
pub(crate) fn to_sql_int(value: u64, what: &'static str) -> Result<i64> {
    i64::try_from(value).map_err(|_| StoreError::OutOfRange { what, value })
}

/// Reads a non-negative INTEGER column as u64.
pub(crate) fn get_u64(row: &rusqlite::Row<'_>, idx: usize) -> rusqlite::Result<u64> {
    let v: i64 = row.get(idx)?;
    u64::try_from(v).map_err(|_| rusqlite::Error::IntegralValueOutOfRange(idx, v))
}

/// Writes `value` as a JSON TEXT column.
pub(crate) fn to_json<T: serde::Serialize>(value: &T, what: &'static str) -> Result<String> {
    serde_json::to_string(value).map_err(|source| StoreError::Json { what, source })
}

/// A page size for an INTEGER `LIMIT`.
pub(crate) fn sql_limit(limit: usize) -> i64 {
    i64::try_from(limit).unwrap_or(i64::MAX)
}

/// Reads a JSON TEXT column into `T`.
pub(crate) fn get_json<T: serde::de::DeserializeOwned>(row: &rusqlite::Row<'_>, idx: usize) -> rusqlite::Result<T> {
    let text: String = row.get(idx)?;
    serde_json::from_str(&text)
        .map_err(|e| rusqlite::Error::FromSqlConversionFailure(idx, rusqlite::types::Type::Text, Box::new(e)))
}
