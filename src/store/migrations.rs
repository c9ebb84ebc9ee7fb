//! The schema, as an ordered list of migrations. Migration `i` (0-based) takes the database from version `i`
//! to `i + 1`; the version is `PRAGMA user_version`. Pending migrations are applied in one transaction with
//! the version bump, so a crash leaves the database at the old version or the new one, never in between.
//!
//! Never edit a migration that has shipped: append a new one.

use std::path::Path;

use rusqlite::{Connection, Transaction, TransactionBehavior};

use super::{Result, StoreError};

/// Version 1: jobs, their progress records and episodes, evaluations, and model/checkpoint files.
const V1: &str = r#"
CREATE TABLE jobs (
    id                  INTEGER PRIMARY KEY AUTOINCREMENT,  -- AUTOINCREMENT: a deleted job's id is never reused
    owner               TEXT NOT NULL,
    env_id              TEXT NOT NULL,
    preset              TEXT,
    hyperparameters     TEXT NOT NULL CHECK (json_valid(hyperparameters)),  -- the resolved PpoConfig
    total_timesteps     INTEGER NOT NULL CHECK (total_timesteps >= 0),
    seed                INTEGER NOT NULL,  -- the u64 seed's bits as i64; the JSON holds the number as is
    n_envs              INTEGER NOT NULL CHECK (n_envs >= 1),
    status              TEXT NOT NULL DEFAULT 'queued'
                        CHECK (status IN ('queued', 'running', 'finished', 'stopped', 'failed', 'interrupted')),
    error               TEXT,
    created_ms          INTEGER NOT NULL,
    started_ms          INTEGER,
    finished_ms         INTEGER,
    num_timesteps       INTEGER NOT NULL DEFAULT 0 CHECK (num_timesteps >= 0),
    final_evaluation_id INTEGER REFERENCES evaluations (id) ON DELETE SET NULL
);
CREATE INDEX jobs_owner_status ON jobs (owner, status);
CREATE INDEX jobs_status ON jobs (status);

-- One row per rollout + update: the logger's record (SB3's keys) as a flat JSON object.
CREATE TABLE progress (
    id            INTEGER PRIMARY KEY,
    job_id        INTEGER NOT NULL REFERENCES jobs (id) ON DELETE CASCADE,
    iteration     INTEGER NOT NULL CHECK (iteration >= 0),
    num_timesteps INTEGER NOT NULL CHECK (num_timesteps >= 0),
    record        TEXT NOT NULL CHECK (json_valid(record)),
    created_ms    INTEGER NOT NULL,
    UNIQUE (job_id, iteration)
);

-- One row per finished episode of any of the job's envs.
CREATE TABLE episodes (
    id            INTEGER PRIMARY KEY AUTOINCREMENT,  -- the paging cursor: never reused after truncate_after
    job_id        INTEGER NOT NULL REFERENCES jobs (id) ON DELETE CASCADE,
    num_timesteps INTEGER NOT NULL CHECK (num_timesteps >= 0),  -- the job's step count when it ended
    env_index     INTEGER NOT NULL CHECK (env_index >= 0),
    ep_return     REAL,  -- NULL stands for a non-finite return (SQLite stores NaN as NULL)
    length        INTEGER NOT NULL CHECK (length >= 0),
    is_success    INTEGER CHECK (is_success IN (0, 1)),  -- NULL where the env reports no success
    truncated     INTEGER NOT NULL CHECK (truncated IN (0, 1))
);
CREATE INDEX episodes_job ON episodes (job_id, id);

CREATE TABLE evaluations (
    id              INTEGER PRIMARY KEY AUTOINCREMENT,
    job_id          INTEGER NOT NULL REFERENCES jobs (id) ON DELETE CASCADE,
    created_ms      INTEGER NOT NULL,
    num_timesteps   INTEGER NOT NULL CHECK (num_timesteps >= 0),  -- the evaluated model's step count
    n_eval_episodes INTEGER NOT NULL CHECK (n_eval_episodes >= 1),
    deterministic   INTEGER NOT NULL CHECK (deterministic IN (0, 1)),
    seed            INTEGER NOT NULL,
    result          TEXT NOT NULL CHECK (json_valid(result)),  -- rl::eval::EvalResult
    baseline        TEXT CHECK (baseline IS NULL OR json_valid(baseline))  -- the random policy, same seeds
);
CREATE INDEX evaluations_job ON evaluations (job_id, id);

-- Model and checkpoint files; path is relative to the data dir, '/'-separated.
CREATE TABLE files (
    id            INTEGER PRIMARY KEY AUTOINCREMENT,
    job_id        INTEGER NOT NULL REFERENCES jobs (id) ON DELETE CASCADE,
    kind          TEXT NOT NULL CHECK (kind IN ('model', 'checkpoint')),
    path          TEXT NOT NULL UNIQUE,
    num_timesteps INTEGER NOT NULL CHECK (num_timesteps >= 0),
    size_bytes    INTEGER NOT NULL CHECK (size_bytes >= 0),
    created_ms    INTEGER NOT NULL
);
CREATE INDEX files_job ON files (job_id, kind, num_timesteps);
"#;

/// Version 2: the lessons each student has opened (the course index's progress).
const V2: &str = r#"
CREATE TABLE lesson_visits (
    owner       TEXT NOT NULL,
    slug        TEXT NOT NULL,
    first_ms    INTEGER NOT NULL,
    last_ms     INTEGER NOT NULL,
    PRIMARY KEY (owner, slug)
) WITHOUT ROWID;
"#;

/// Version 3: what a student does in a lesson's widgets, recorded under the widget's id
/// (`<lesson slug>/<key>`): the jobs, evaluations and comparisons a widget started, and the
/// experiments (one job per value of a hyperparameter, the runs past the owner's limit waiting
/// their turn); and when a student reached the end of a lesson.
const V3: &str = r#"
ALTER TABLE jobs ADD COLUMN widget TEXT;
CREATE INDEX jobs_owner_widget ON jobs (owner, widget, id);
ALTER TABLE evaluations ADD COLUMN widget TEXT;
CREATE INDEX evaluations_widget ON evaluations (widget, id);

-- Policies evaluated side by side on the same seeds (POST /api/envs/{id}/compare).
CREATE TABLE comparisons (
    id          INTEGER PRIMARY KEY AUTOINCREMENT,
    owner       TEXT NOT NULL,
    widget      TEXT,
    env_id      TEXT NOT NULL,
    created_ms  INTEGER NOT NULL,
    request     TEXT NOT NULL CHECK (json_valid(request)),
    result      TEXT NOT NULL CHECK (json_valid(result))
);
CREATE INDEX comparisons_owner_widget ON comparisons (owner, widget, id);

-- One job per value of one hyperparameter, the rest from the preset.
CREATE TABLE experiments (
    id              INTEGER PRIMARY KEY AUTOINCREMENT,
    owner           TEXT NOT NULL,
    widget          TEXT,
    env_id          TEXT NOT NULL,
    preset          TEXT NOT NULL,
    parameter       TEXT NOT NULL,
    total_timesteps INTEGER NOT NULL CHECK (total_timesteps >= 1),
    created_ms      INTEGER NOT NULL
);
CREATE INDEX experiments_owner_widget ON experiments (owner, widget, id);

-- An experiment's value and its job: 'pending' until the owner has room for another job, then
-- 'started' (job_id set; NULL again if the job is deleted), or 'cancelled' (stopped while pending).
CREATE TABLE experiment_runs (
    experiment_id INTEGER NOT NULL REFERENCES experiments (id) ON DELETE CASCADE,
    position      INTEGER NOT NULL CHECK (position >= 0),
    value         TEXT NOT NULL CHECK (json_valid(value)),
    state         TEXT NOT NULL DEFAULT 'pending' CHECK (state IN ('pending', 'started', 'cancelled')),
    job_id        INTEGER REFERENCES jobs (id) ON DELETE SET NULL,
    error         TEXT,
    PRIMARY KEY (experiment_id, position)
) WITHOUT ROWID;
CREATE INDEX experiment_runs_state ON experiment_runs (state, experiment_id);

ALTER TABLE lesson_visits ADD COLUMN read_ms INTEGER;
"#;

/// Version 4: who is who, and what a grade rests on. Classes and their students; sign-in (cookie
/// sessions, API tokens, both stored as hashes only); the server's secrets; and the evidence and
/// records of grading: quiz attempts, uploaded SB3 models, the held-out evaluations the grader
/// ran, mini-project reports, trajectories opened on the page, the instructor's overrides with
/// their audit log, and certificates. The owners of V1–V3 (typed-in names) become students of the
/// default class, so nothing they did is lost; `owner` columns hold the student's id from here on.
const V4: &str = r#"
CREATE TABLE classes (
    id          INTEGER PRIMARY KEY AUTOINCREMENT,
    name        TEXT NOT NULL,
    code        TEXT NOT NULL UNIQUE,  -- what students type to join, upper case
    open        INTEGER NOT NULL DEFAULT 1 CHECK (open IN (0, 1)),  -- closed: nobody new joins
    is_default  INTEGER NOT NULL DEFAULT 0 CHECK (is_default IN (0, 1)),
    created_ms  INTEGER NOT NULL
);
INSERT INTO classes (id, name, code, open, is_default, created_ms) VALUES (1, 'Turma aberta', 'ABERTA', 1, 1, 0);

CREATE TABLE students (
    id            INTEGER PRIMARY KEY AUTOINCREMENT,
    class_id      INTEGER NOT NULL REFERENCES classes (id),
    display_name  TEXT NOT NULL,
    resume_hash   TEXT UNIQUE,  -- HMAC of the resume code; NULL for students carried over from V3
    created_ms    INTEGER NOT NULL
);
CREATE INDEX students_class ON students (class_id, id);

INSERT INTO students (class_id, display_name, created_ms)
    SELECT 1, owner, 0 FROM (
        SELECT owner FROM jobs UNION SELECT owner FROM lesson_visits
        UNION SELECT owner FROM comparisons UNION SELECT owner FROM experiments
    ) ORDER BY owner;
UPDATE jobs SET owner = (SELECT CAST(s.id AS TEXT) FROM students s WHERE s.display_name = jobs.owner);
UPDATE lesson_visits SET owner = (SELECT CAST(s.id AS TEXT) FROM students s WHERE s.display_name = lesson_visits.owner);
UPDATE comparisons SET owner = (SELECT CAST(s.id AS TEXT) FROM students s WHERE s.display_name = comparisons.owner);
UPDATE experiments SET owner = (SELECT CAST(s.id AS TEXT) FROM students s WHERE s.display_name = experiments.owner);

-- Cookie sessions: a student's (student_id set) or the instructor's (NULL). The cookie holds the
-- token; only its SHA-256 is kept. `csrf` is the value state-changing requests must echo.
CREATE TABLE auth_sessions (
    token_hash  TEXT PRIMARY KEY,
    student_id  INTEGER REFERENCES students (id) ON DELETE CASCADE,
    csrf        TEXT NOT NULL,
    created_ms  INTEGER NOT NULL,
    last_ms     INTEGER NOT NULL
) WITHOUT ROWID;

-- A student's bearer tokens for their own scripts (SHA-256 only).
CREATE TABLE api_tokens (
    id            INTEGER PRIMARY KEY AUTOINCREMENT,
    student_id    INTEGER NOT NULL REFERENCES students (id) ON DELETE CASCADE,
    token_hash    TEXT NOT NULL UNIQUE,
    label         TEXT NOT NULL,
    created_ms    INTEGER NOT NULL,
    last_used_ms  INTEGER,
    revoked_ms    INTEGER
);
CREATE INDEX api_tokens_student ON api_tokens (student_id, id);

-- Made at first start: the grading secret, the pepper of resume codes, the instructor token's hash.
CREATE TABLE secrets (
    name   TEXT PRIMARY KEY,
    value  TEXT NOT NULL
) WITHOUT ROWID;

-- A quiz as drawn for one attempt (questions and option order), and the answers once submitted.
CREATE TABLE quiz_attempts (
    id            INTEGER PRIMARY KEY AUTOINCREMENT,
    owner         TEXT NOT NULL,
    quiz          TEXT NOT NULL,
    drawn         TEXT NOT NULL CHECK (json_valid(drawn)),
    answers       TEXT CHECK (answers IS NULL OR json_valid(answers)),
    correct       INTEGER CHECK (correct >= 0),
    total         INTEGER NOT NULL CHECK (total >= 1),
    passed        INTEGER CHECK (passed IN (0, 1)),
    created_ms    INTEGER NOT NULL,
    submitted_ms  INTEGER
);
CREATE INDEX quiz_attempts_owner ON quiz_attempts (owner, quiz, id);

-- SB3 zips students trained on their own machine; kept whole for the instructor.
CREATE TABLE uploads (
    id           INTEGER PRIMARY KEY AUTOINCREMENT,
    owner        TEXT NOT NULL,
    env_id       TEXT NOT NULL,
    file_name    TEXT NOT NULL,
    sb3_version  TEXT,
    size_bytes   INTEGER NOT NULL CHECK (size_bytes >= 0),
    zip          BLOB NOT NULL,
    created_ms   INTEGER NOT NULL
);
CREATE INDEX uploads_owner ON uploads (owner, id);

-- The grader's own evaluations of a student's model (a job's or an upload's) on held-out seeds,
-- with a baseline on the same seeds where a rule compares against one.
CREATE TABLE heldout_evaluations (
    id          INTEGER PRIMARY KEY AUTOINCREMENT,
    owner       TEXT NOT NULL,
    job_id      INTEGER REFERENCES jobs (id) ON DELETE CASCADE,
    upload_id   INTEGER REFERENCES uploads (id) ON DELETE CASCADE,
    env_id      TEXT NOT NULL,
    n_episodes  INTEGER NOT NULL CHECK (n_episodes >= 1),
    result      TEXT NOT NULL CHECK (json_valid(result)),
    baseline    TEXT CHECK (baseline IS NULL OR json_valid(baseline)),
    created_ms  INTEGER NOT NULL,
    CHECK ((job_id IS NULL) <> (upload_id IS NULL)),
    UNIQUE (job_id),
    UNIQUE (upload_id)
);
CREATE INDEX heldout_owner ON heldout_evaluations (owner, env_id);

-- The mini-project's written report (lesson 07, section 9), each submission kept.
CREATE TABLE reports (
    id            INTEGER PRIMARY KEY AUTOINCREMENT,
    owner         TEXT NOT NULL,
    body          TEXT NOT NULL,
    submitted_ms  INTEGER NOT NULL,
    verdict       TEXT CHECK (verdict IS NULL OR verdict IN ('aprovado', 'revisar')),
    comment       TEXT,
    graded_ms     INTEGER
);
CREATE INDEX reports_owner ON reports (owner, id);

-- An evaluation's trajectories opened on the page (the browser says when; the server checks what).
CREATE TABLE trajectory_views (
    owner          TEXT NOT NULL,
    evaluation_id  INTEGER NOT NULL REFERENCES evaluations (id) ON DELETE CASCADE,
    trajectories   INTEGER NOT NULL CHECK (trajectories >= 0),
    viewed_ms      INTEGER NOT NULL,
    PRIMARY KEY (owner, evaluation_id)
) WITHOUT ROWID;

-- The instructor's word on an item, over what the rules say; the newest per (owner, item) holds.
CREATE TABLE grade_overrides (
    owner       TEXT NOT NULL,
    item        TEXT NOT NULL,
    status      TEXT NOT NULL CHECK (status IN ('nao_iniciado', 'em_andamento', 'concluido', 'revisar')),
    comment     TEXT NOT NULL,
    created_ms  INTEGER NOT NULL,
    PRIMARY KEY (owner, item)
) WITHOUT ROWID;

-- Every manual grade and override: who, when, what, from what to what, why. Never updated.
CREATE TABLE audit_log (
    id          INTEGER PRIMARY KEY AUTOINCREMENT,
    at_ms       INTEGER NOT NULL,
    actor       TEXT NOT NULL,
    owner       TEXT NOT NULL,
    item        TEXT NOT NULL,
    old_value   TEXT NOT NULL,
    new_value   TEXT NOT NULL,
    comment     TEXT NOT NULL
);

CREATE TABLE certificates (
    id              TEXT PRIMARY KEY,  -- the public verification id
    owner           TEXT NOT NULL,
    display_name    TEXT NOT NULL,
    class_name      TEXT NOT NULL,
    issued_ms       INTEGER NOT NULL,
    revoked_ms      INTEGER,
    revoked_reason  TEXT
) WITHOUT ROWID;
CREATE INDEX certificates_owner ON certificates (owner);
"#;

/// V5: students' scripted envs. A version's source never changes, so a job on
/// `meu/<name>-v<version>` (its env id) always replays the code it ran.
const V5: &str = r#"
CREATE TABLE scripts (
    id          INTEGER PRIMARY KEY AUTOINCREMENT,
    owner       TEXT NOT NULL,
    name        TEXT NOT NULL,  -- an identifier: letters, digits, _; starts with a letter
    created_ms  INTEGER NOT NULL,
    UNIQUE (owner, name)
);

CREATE TABLE script_versions (
    id          INTEGER PRIMARY KEY AUTOINCREMENT,
    script_id   INTEGER NOT NULL REFERENCES scripts (id) ON DELETE CASCADE,
    version     INTEGER NOT NULL CHECK (version >= 1),
    kind        TEXT NOT NULL CHECK (kind IN ('env', 'reach_goal', 'obstacle_avoid')),
    source      TEXT NOT NULL,
    created_ms  INTEGER NOT NULL,
    check_ok    INTEGER CHECK (check_ok IN (0, 1)),  -- NULL until checked: whether check_env found no error
    check_report TEXT CHECK (check_report IS NULL OR json_valid(check_report)),
    UNIQUE (script_id, version)
);
"#;

/// V6: evaluations during training (SB3's `EvalCallback`): a job's settings, why a finished job
/// ended before its `total_timesteps`, and its best model among the files (the table is rebuilt to
/// widen `kind`'s check; nothing refers to it).
const V6: &str = r#"
ALTER TABLE jobs ADD COLUMN evaluation TEXT CHECK (evaluation IS NULL OR json_valid(evaluation));
ALTER TABLE jobs ADD COLUMN stop_reason TEXT CHECK (stop_reason IS NULL OR stop_reason IN ('reward_threshold'));

CREATE TABLE files_v6 (
    id            INTEGER PRIMARY KEY AUTOINCREMENT,
    job_id        INTEGER NOT NULL REFERENCES jobs (id) ON DELETE CASCADE,
    kind          TEXT NOT NULL CHECK (kind IN ('model', 'checkpoint', 'best_model')),
    path          TEXT NOT NULL UNIQUE,
    num_timesteps INTEGER NOT NULL CHECK (num_timesteps >= 0),
    size_bytes    INTEGER NOT NULL CHECK (size_bytes >= 0),
    created_ms    INTEGER NOT NULL
);
INSERT INTO files_v6 SELECT id, job_id, kind, path, num_timesteps, size_bytes, created_ms FROM files;
DROP TABLE files;
ALTER TABLE files_v6 RENAME TO files;
CREATE INDEX files_job ON files (job_id, kind, num_timesteps);
"#;

/// V7: a revoked certificate stays revoked: the student gets a new one only once the instructor
/// allows it (when, kept on the revoked one; the audit log says who and why). And each upload's
/// SHA-256, so that the instructor sees one file handed in by several students (NULL for the
/// uploads of before, which SQLite cannot hash). And the browser session that made each API token
/// (its token's hash), so that ending that session for cause (a new resume code) ends the tokens it
/// made; NULL for the tokens of before.
const V7: &str = r#"
ALTER TABLE certificates ADD COLUMN reissue_allowed_ms INTEGER;
ALTER TABLE api_tokens ADD COLUMN made_by_session TEXT;
ALTER TABLE uploads ADD COLUMN sha256 TEXT;
CREATE INDEX uploads_sha256 ON uploads (sha256);
"#;

/// The migrations, in order.
const MIGRATIONS: &[&str] = &[V1, V2, V3, V4, V5, V6, V7];

/// The schema version this build writes and reads.
pub const SCHEMA_VERSION: u32 = MIGRATIONS.len() as u32;

/// Applies the pending migrations; returns the version reached.
pub(crate) fn migrate(conn: &Connection, db_path: &Path) -> Result<u32> {
    // IMMEDIATE: two processes opening a new data dir at once apply the migrations once; the second waits for
    // the first and then reads the new version.
    let tx = Transaction::new_unchecked(conn, TransactionBehavior::Immediate)?;
    let found: u32 = tx.pragma_query_value(None, "user_version", |row| row.get(0))?;
    if found > SCHEMA_VERSION {
        return Err(StoreError::SchemaTooNew {
            path: db_path.to_path_buf(),
            found,
            supported: SCHEMA_VERSION,
        });
    }
    for sql in &MIGRATIONS[found as usize..] {
        tx.execute_batch(sql)?;
    }
    if found < SCHEMA_VERSION {
        tx.pragma_update(None, "user_version", SCHEMA_VERSION)?;
    }
    tx.commit()?;
    Ok(SCHEMA_VERSION)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn version(conn: &Connection) -> u32 {
        conn.pragma_query_value(None, "user_version", |row| row.get(0)).unwrap()
    }

    #[test]
    fn applies_once_and_is_idempotent() {
        let conn = Connection::open_in_memory().unwrap();
        assert_eq!(version(&conn), 0);
        assert_eq!(migrate(&conn, Path::new(":memory:")).unwrap(), SCHEMA_VERSION);
        assert_eq!(version(&conn), SCHEMA_VERSION);
        // A second run applies nothing (re-running V1 would fail: its tables exist).
        assert_eq!(migrate(&conn, Path::new(":memory:")).unwrap(), SCHEMA_VERSION);
        let tables: i64 = conn
            .query_row(
                "SELECT count(*) FROM sqlite_master WHERE type = 'table' AND name NOT LIKE 'sqlite_%'",
                [],
                |r| r.get(0),
            )
            .unwrap();
        assert_eq!(
            tables, 24,
            "V1's five tables, V2's lesson_visits, V3's comparisons and experiments, V4's thirteen, V5's two"
        );
    }

    #[test]
    fn v6_keeps_the_files_of_a_v5_database_and_admits_best_models() {
        let conn = Connection::open_in_memory().unwrap();
        for sql in &MIGRATIONS[..5] {
            conn.execute_batch(sql).unwrap();
        }
        conn.pragma_update(None, "user_version", 5).unwrap();
        conn.execute_batch(
            "INSERT INTO jobs (owner, env_id, hyperparameters, total_timesteps, seed, n_envs, created_ms)
                 VALUES ('1', 'CartPole-v1', '{}', 10, 0, 1, 0);
             INSERT INTO files (job_id, kind, path, num_timesteps, size_bytes, created_ms)
                 VALUES (1, 'model', 'models/job-1.safetensors', 10, 5, 0);",
        )
        .unwrap();
        assert_eq!(migrate(&conn, Path::new(":memory:")).unwrap(), SCHEMA_VERSION);
        let kept: (i64, String) = conn
            .query_row("SELECT id, path FROM files", [], |r| Ok((r.get(0)?, r.get(1)?)))
            .unwrap();
        assert_eq!(kept, (1, "models/job-1.safetensors".into()));
        conn.execute(
            "INSERT INTO files (job_id, kind, path, num_timesteps, size_bytes, created_ms)
                 VALUES (1, 'best_model', 'models/job-1-best.safetensors', 8, 5, 0)",
            [],
        )
        .unwrap();
        assert!(conn
            .execute("UPDATE jobs SET stop_reason = 'bored' WHERE id = 1", [])
            .is_err());
        // Deleting the job still takes its files with it.
        conn.execute_batch("PRAGMA foreign_keys = ON; DELETE FROM jobs;")
            .unwrap();
        let left: i64 = conn.query_row("SELECT count(*) FROM files", [], |r| r.get(0)).unwrap();
        assert_eq!(left, 0);
    }

    #[test]
    fn v7_keeps_the_certificates_of_a_v6_database_none_of_them_open_to_reissue() {
        let conn = Connection::open_in_memory().unwrap();
        for sql in &MIGRATIONS[..6] {
            conn.execute_batch(sql).unwrap();
        }
        conn.pragma_update(None, "user_version", 6).unwrap();
        conn.execute_batch(
            "INSERT INTO certificates (id, owner, display_name, class_name, issued_ms, revoked_ms, revoked_reason)
                 VALUES ('AAAA-BBBB-CCCC-DDDD', '1', 'Ana', 'Turma aberta', 5, 9, 'engano');",
        )
        .unwrap();
        assert_eq!(migrate(&conn, Path::new(":memory:")).unwrap(), SCHEMA_VERSION);
        let kept: (String, i64, Option<i64>) = conn
            .query_row("SELECT id, revoked_ms, reissue_allowed_ms FROM certificates", [], |r| {
                Ok((r.get(0)?, r.get(1)?, r.get(2)?))
            })
            .unwrap();
        assert_eq!(kept, ("AAAA-BBBB-CCCC-DDDD".into(), 9, None));
    }

    #[test]
    fn refuses_a_newer_database() {
        let conn = Connection::open_in_memory().unwrap();
        conn.pragma_update(None, "user_version", SCHEMA_VERSION + 1).unwrap();
        let err = migrate(&conn, Path::new("x.sqlite3")).unwrap_err();
        assert!(
            matches!(err, StoreError::SchemaTooNew { found, .. } if found == SCHEMA_VERSION + 1),
            "{err}"
        );
    }

    #[test]
    fn a_failing_migration_leaves_the_version_unchanged() {
        let conn = Connection::open_in_memory().unwrap();
        // A table V1 wants to create already exists: V1 fails, and nothing of it stays.
        conn.execute_batch("CREATE TABLE files (x INTEGER)").unwrap();
        assert!(migrate(&conn, Path::new(":memory:")).is_err());
        assert_eq!(version(&conn), 0);
        let jobs: i64 = conn
            .query_row("SELECT count(*) FROM sqlite_master WHERE name = 'jobs'", [], |r| {
                r.get(0)
            })
            .unwrap();
        assert_eq!(jobs, 0);
    }
}
