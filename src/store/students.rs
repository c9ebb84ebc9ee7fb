//! Classes, their students, and how a student or the instructor proves who they are: cookie
//! sessions and API tokens. The store keeps only hashes of what is secret (session and API
//! tokens, resume codes); the web layer makes and hashes them. A student's id, as text, is the
//! `owner` of everything they do (see [`owner_key`]).

use rusqlite::{params, OptionalExtension, Row};
use serde::Serialize;

use super::{now_ms, Result, Store, StoreError};

/// The `owner` value of student `id` in every table that records what someone did.
pub fn owner_key(student_id: i64) -> String {
    student_id.to_string()
}

/// A class: students join it with its code.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, utoipa::ToSchema)]
pub struct Class {
    pub id: i64,
    pub name: String,
    /// What a student types to join (upper case; compared without regard to case).
    pub code: String,
    /// Whether new students may join.
    pub open: bool,
    /// The class that exists from the first start, so one person needs no set-up.
    pub is_default: bool,
    pub created_ms: i64,
    pub students: u64,
}

/// A student of a class.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, utoipa::ToSchema)]
pub struct Student {
    pub id: i64,
    pub class_id: i64,
    pub display_name: String,
    pub created_ms: i64,
}

impl Student {
    /// The `owner` of what this student does.
    pub fn owner(&self) -> String {
        owner_key(self.id)
    }
}

/// A cookie session ends this many days after it started, however much it is used (a school term).
pub const SESSION_MAX_AGE_DAYS: i64 = 180;
/// A cookie session ends after this many days unused (a shared machine left signed in).
pub const SESSION_IDLE_DAYS: i64 = 30;
/// A session's last use is written at most this often, in milliseconds: not a write per request.
pub const SESSION_TOUCH_MS: i64 = 60_000;

/// A cookie session: a student's, or the instructor's when `student_id` is `None`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct AuthSession {
    pub student_id: Option<i64>,
    /// What a state-changing request must carry in `X-CSRF-Token`.
    pub csrf: String,
}

/// An API token as its owner sees it (never the token itself, which is shown once).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, utoipa::ToSchema)]
pub struct ApiToken {
    pub id: i64,
    pub label: String,
    pub created_ms: i64,
    pub last_used_ms: Option<i64>,
    pub revoked_ms: Option<i64>,
}

const CLASS_COLUMNS: &str = "c.id, c.name, c.code, c.open, c.is_default, c.created_ms, \
    (SELECT count(*) FROM students s WHERE s.class_id = c.id)";

fn class_from_row(r: &Row<'_>) -> rusqlite::Result<Class> {
    Ok(Class {
        id: r.get(0)?,
        name: r.get(1)?,
        code: r.get(2)?,
        open: r.get(3)?,
        is_default: r.get(4)?,
        created_ms: r.get(5)?,
        students: super::get_u64(r, 6)?,
    })
}

fn student_from_row(r: &Row<'_>) -> rusqlite::Result<Student> {
    Ok(Student {
        id: r.get(0)?,
        class_id: r.get(1)?,
        display_name: r.get(2)?,
        created_ms: r.get(3)?,
    })
}

const STUDENT_COLUMNS: &str = "id, class_id, display_name, created_ms";

impl Store {
    /// Creates a class; `code` must not be taken ([`StoreError::CodeTaken`]).
    pub fn create_class(&self, name: &str, code: &str) -> Result<Class> {
        let inserted = self.conn.execute(
            "INSERT INTO classes (name, code, created_ms) VALUES (?1, ?2, ?3) ON CONFLICT (code) DO NOTHING",
            params![name, code, now_ms()],
        )?;
        if inserted == 0 {
            return Err(StoreError::CodeTaken(code.to_string()));
        }
        self.get_class(self.conn.last_insert_rowid())
    }

    pub fn get_class(&self, id: i64) -> Result<Class> {
        self.conn
            .query_row(
                &format!("SELECT {CLASS_COLUMNS} FROM classes c WHERE c.id = ?1"),
                [id],
                class_from_row,
            )
            .optional()?
            .ok_or(StoreError::ClassNotFound(id))
    }

    /// The class whose code is `code` (already upper case), open or not.
    pub fn class_by_code(&self, code: &str) -> Result<Option<Class>> {
        Ok(self
            .conn
            .query_row(
                &format!("SELECT {CLASS_COLUMNS} FROM classes c WHERE c.code = ?1"),
                [code],
                class_from_row,
            )
            .optional()?)
    }

    /// Every class, oldest first.
    pub fn list_classes(&self) -> Result<Vec<Class>> {
        let mut stmt = self
            .conn
            .prepare(&format!("SELECT {CLASS_COLUMNS} FROM classes c ORDER BY c.id"))?;
        let rows = stmt.query_map([], class_from_row)?.collect::<rusqlite::Result<_>>()?;
        Ok(rows)
    }

    /// The class made at the first start.
    pub fn default_class(&self) -> Result<Class> {
        Ok(self.conn.query_row(
            &format!("SELECT {CLASS_COLUMNS} FROM classes c WHERE c.is_default = 1 ORDER BY c.id LIMIT 1"),
            [],
            class_from_row,
        )?)
    }

    /// Gives class `id` a new code (the old one stops working at once).
    pub fn set_class_code(&self, id: i64, code: &str) -> Result<Class> {
        let changed = self.conn.execute(
            "UPDATE classes SET code = ?2 WHERE id = ?1 AND NOT EXISTS (SELECT 1 FROM classes WHERE code = ?2)",
            params![id, code],
        )?;
        if changed == 0 {
            self.get_class(id)?;
            return Err(StoreError::CodeTaken(code.to_string()));
        }
        self.get_class(id)
    }

    /// Opens or closes class `id` to new students (those in it keep working).
    pub fn set_class_open(&self, id: i64, open: bool) -> Result<Class> {
        if self
            .conn
            .execute("UPDATE classes SET open = ?2 WHERE id = ?1", params![id, open])?
            == 0
        {
            return Err(StoreError::ClassNotFound(id));
        }
        self.get_class(id)
    }

    /// Adds a student to class `class_id`, with the hash of their resume code.
    pub fn create_student(&self, class_id: i64, display_name: &str, resume_hash: &str) -> Result<Student> {
        self.conn.execute(
            "INSERT INTO students (class_id, display_name, resume_hash, created_ms) VALUES (?1, ?2, ?3, ?4)",
            params![class_id, display_name, resume_hash, now_ms()],
        )?;
        self.get_student(self.conn.last_insert_rowid())
    }

    pub fn get_student(&self, id: i64) -> Result<Student> {
        self.conn
            .query_row(
                &format!("SELECT {STUDENT_COLUMNS} FROM students WHERE id = ?1"),
                [id],
                student_from_row,
            )
            .optional()?
            .ok_or(StoreError::StudentNotFound(id))
    }

    /// The student whose `owner` key is `owner`, if it is one.
    pub fn student_of_owner(&self, owner: &str) -> Result<Option<Student>> {
        match owner.parse::<i64>() {
            Ok(id) => match self.get_student(id) {
                Ok(s) => Ok(Some(s)),
                Err(StoreError::StudentNotFound(_)) => Ok(None),
                Err(e) => Err(e),
            },
            Err(_) => Ok(None),
        }
    }

    /// The student whose resume code hashes to `resume_hash`.
    pub fn student_by_resume(&self, resume_hash: &str) -> Result<Option<Student>> {
        Ok(self
            .conn
            .query_row(
                &format!("SELECT {STUDENT_COLUMNS} FROM students WHERE resume_hash = ?1"),
                [resume_hash],
                student_from_row,
            )
            .optional()?)
    }

    /// The student named `display_name` in class `class_id` who has no resume code (made by the
    /// development header, or carried over from before sign-in existed), if any.
    pub fn student_without_resume(&self, class_id: i64, display_name: &str) -> Result<Option<Student>> {
        Ok(self
            .conn
            .query_row(
                &format!(
                    "SELECT {STUDENT_COLUMNS} FROM students
                     WHERE class_id = ?1 AND display_name = ?2 AND resume_hash IS NULL ORDER BY id LIMIT 1"
                ),
                params![class_id, display_name],
                student_from_row,
            )
            .optional()?)
    }

    /// Replaces student `id`'s resume code (the old one stops working).
    pub fn set_resume_hash(&self, id: i64, resume_hash: &str) -> Result<()> {
        if self.conn.execute(
            "UPDATE students SET resume_hash = ?2 WHERE id = ?1",
            params![id, resume_hash],
        )? == 0
        {
            return Err(StoreError::StudentNotFound(id));
        }
        Ok(())
    }

    /// Adds a student with no resume code (the development header's students).
    pub fn create_student_without_resume(&self, class_id: i64, display_name: &str) -> Result<Student> {
        self.conn.execute(
            "INSERT INTO students (class_id, display_name, created_ms) VALUES (?1, ?2, ?3)",
            params![class_id, display_name, now_ms()],
        )?;
        self.get_student(self.conn.last_insert_rowid())
    }

    /// The students of class `class_id`, or of every class, oldest first.
    pub fn list_students(&self, class_id: Option<i64>) -> Result<Vec<Student>> {
        let mut stmt = self.conn.prepare(&format!(
            "SELECT {STUDENT_COLUMNS} FROM students WHERE ?1 IS NULL OR class_id = ?1 ORDER BY id"
        ))?;
        let rows = stmt
            .query_map([class_id], student_from_row)?
            .collect::<rusqlite::Result<_>>()?;
        Ok(rows)
    }

    /// Starts a cookie session (`student_id` `None`: the instructor's).
    pub fn create_auth_session(&self, token_hash: &str, student_id: Option<i64>, csrf: &str) -> Result<()> {
        let now = now_ms();
        self.conn.execute(
            "INSERT INTO auth_sessions (token_hash, student_id, csrf, created_ms, last_ms) VALUES (?1, ?2, ?3, ?4, ?4)",
            params![token_hash, student_id, csrf, now],
        )?;
        Ok(())
    }

    /// The session whose token hashes to `token_hash`, while it lasts: at most
    /// [`SESSION_MAX_AGE_DAYS`] after it started and [`SESSION_IDLE_DAYS`] after it was last used.
    /// An ended one is deleted; a live one notes the use (at most every [`SESSION_TOUCH_MS`]).
    pub fn auth_session(&self, token_hash: &str) -> Result<Option<AuthSession>> {
        let found = self
            .conn
            .query_row(
                "SELECT student_id, csrf, created_ms, last_ms FROM auth_sessions WHERE token_hash = ?1",
                [token_hash],
                |r| {
                    let session = AuthSession {
                        student_id: r.get(0)?,
                        csrf: r.get(1)?,
                    };
                    Ok((session, r.get::<_, i64>(2)?, r.get::<_, i64>(3)?))
                },
            )
            .optional()?;
        let Some((session, created_ms, last_ms)) = found else {
            return Ok(None);
        };
        let now = now_ms();
        let day_ms: i64 = 24 * 3600 * 1000;
        let write = if now - created_ms > SESSION_MAX_AGE_DAYS * day_ms || now - last_ms > SESSION_IDLE_DAYS * day_ms {
            self.conn
                .execute("DELETE FROM auth_sessions WHERE token_hash = ?1", [token_hash])
                .map(|_| None)
        } else if now - last_ms > SESSION_TOUCH_MS {
            self.conn
                .execute(
                    "UPDATE auth_sessions SET last_ms = ?2 WHERE token_hash = ?1",
                    params![token_hash, now],
                )
                .map(|_| Some(session.clone()))
        } else {
            Ok(Some(session.clone()))
        };
        match write {
            Ok(found) => Ok(found),
            // After a read-only start nothing can be written: sessions still sign in, their clocks stand still.
            Err(e) if super::DiskFault::of_sqlite(&e).is_some() => Ok(Some(session)),
            Err(e) => Err(e.into()),
        }
    }

    /// Ends every cookie session of `student_id` but the one whose token hashes to `keep`, and revokes
    /// the API tokens made in any other session (ended now or before): whoever signed in with the old
    /// resume code (a lost device, a classmate) keeps nothing it made. Tokens made before sessions were
    /// recorded stay. Returns how many tokens were revoked.
    pub fn end_other_sessions(&self, student_id: i64, keep: &str) -> Result<usize> {
        let tx = self.write_tx()?;
        let revoked = tx.execute(
            "UPDATE api_tokens SET revoked_ms = ?3
             WHERE student_id = ?1 AND revoked_ms IS NULL AND made_by_session IS NOT NULL AND made_by_session <> ?2",
            params![student_id, keep, now_ms()],
        )?;
        tx.execute(
            "DELETE FROM auth_sessions WHERE student_id = ?1 AND token_hash <> ?2",
            params![student_id, keep],
        )?;
        tx.commit()?;
        Ok(revoked)
    }

    /// Ends a session (signing out).
    pub fn delete_auth_session(&self, token_hash: &str) -> Result<()> {
        self.conn
            .execute("DELETE FROM auth_sessions WHERE token_hash = ?1", [token_hash])?;
        Ok(())
    }

    /// Ends every instructor session (the instructor's token changed).
    pub fn end_instructor_sessions(&self) -> Result<()> {
        self.conn
            .execute("DELETE FROM auth_sessions WHERE student_id IS NULL", [])?;
        Ok(())
    }

    /// Records a new API token of `student_id`.
    /// `made_by_session` is the hash of the browser session's token that asks for it: ending that session
    /// for cause ([`Store::end_other_sessions`]) revokes it too.
    pub fn create_api_token(
        &self,
        student_id: i64,
        token_hash: &str,
        label: &str,
        made_by_session: &str,
    ) -> Result<ApiToken> {
        self.conn.execute(
            "INSERT INTO api_tokens (student_id, token_hash, label, created_ms, made_by_session)
             VALUES (?1, ?2, ?3, ?4, ?5)",
            params![student_id, token_hash, label, now_ms(), made_by_session],
        )?;
        let id = self.conn.last_insert_rowid();
        Ok(self
            .list_api_tokens(student_id)?
            .into_iter()
            .find(|t| t.id == id)
            .expect("the token just inserted"))
    }

    /// The student whose unrevoked API token hashes to `token_hash`; notes the use.
    pub fn student_by_api_token(&self, token_hash: &str) -> Result<Option<i64>> {
        let student: Option<i64> = self
            .conn
            .query_row(
                "UPDATE api_tokens SET last_used_ms = ?2 WHERE token_hash = ?1 AND revoked_ms IS NULL
                 RETURNING student_id",
                params![token_hash, now_ms()],
                |r| r.get(0),
            )
            .optional()?;
        Ok(student)
    }

    /// How many unrevoked tokens `student_id` holds.
    pub fn active_api_tokens(&self, student_id: i64) -> Result<u64> {
        Ok(self.conn.query_row(
            "SELECT count(*) FROM api_tokens WHERE student_id = ?1 AND revoked_ms IS NULL",
            [student_id],
            |r| super::get_u64(r, 0),
        )?)
    }

    /// `student_id`'s tokens, newest first, revoked ones included.
    pub fn list_api_tokens(&self, student_id: i64) -> Result<Vec<ApiToken>> {
        let mut stmt = self.conn.prepare(
            "SELECT id, label, created_ms, last_used_ms, revoked_ms FROM api_tokens WHERE student_id = ?1
             ORDER BY id DESC",
        )?;
        let rows = stmt
            .query_map([student_id], |r| {
                Ok(ApiToken {
                    id: r.get(0)?,
                    label: r.get(1)?,
                    created_ms: r.get(2)?,
                    last_used_ms: r.get(3)?,
                    revoked_ms: r.get(4)?,
                })
            })?
            .collect::<rusqlite::Result<_>>()?;
        Ok(rows)
    }

    /// Revokes `student_id`'s token `id`; false when they have no such token.
    pub fn revoke_api_token(&self, student_id: i64, id: i64) -> Result<bool> {
        let changed = self.conn.execute(
            "UPDATE api_tokens SET revoked_ms = COALESCE(revoked_ms, ?3) WHERE id = ?1 AND student_id = ?2",
            params![id, student_id, now_ms()],
        )?;
        Ok(changed == 1)
    }

    /// The secret `name`, made with `make` and stored the first time it is asked for. Two servers
    /// starting at once on one data dir agree on one value.
    pub fn secret(&self, name: &str, make: impl FnOnce() -> String) -> Result<String> {
        if let Some(value) = self.stored_secret(name)? {
            return Ok(value);
        }
        self.conn.execute(
            "INSERT INTO secrets (name, value) VALUES (?1, ?2) ON CONFLICT (name) DO NOTHING",
            params![name, make()],
        )?;
        Ok(self.stored_secret(name)?.expect("the secret just stored"))
    }

    /// The secret `name`, if one was stored.
    pub fn stored_secret(&self, name: &str) -> Result<Option<String>> {
        Ok(self
            .conn
            .query_row("SELECT value FROM secrets WHERE name = ?1", [name], |r| r.get(0))
            .optional()?)
    }

    /// Replaces the secret `name`.
    pub fn set_secret(&self, name: &str, value: &str) -> Result<()> {
        // Unchanged, nothing is written (so a read-only start with the same configuration works).
        if self.stored_secret(name)?.as_deref() == Some(value) {
            return Ok(());
        }
        self.conn.execute(
            "INSERT INTO secrets (name, value) VALUES (?1, ?2) ON CONFLICT (name) DO UPDATE SET value = excluded.value",
            params![name, value],
        )?;
        Ok(())
    }
}
