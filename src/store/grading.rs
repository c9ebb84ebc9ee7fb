//! What grades rest on and what they produce: quiz attempts, uploaded SB3 models, the grader's
//! held-out evaluations, mini-project reports, trajectories opened on the page, the instructor's
//! overrides and their audit log, and certificates. The grade of an item is never stored: the
//! course computes it from these each time it is asked, so new evidence counts at once.

use rusqlite::{params, OptionalExtension, Row};
use serde::Serialize;
use serde_json::Value;

use super::{get_json, now_ms, to_json, JobId, Result, Store, StoreError};

/// One attempt at a quiz: the questions as drawn for it and, once submitted, the answers.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct QuizAttempt {
    pub id: i64,
    pub owner: String,
    pub quiz: String,
    /// The drawn questions and their option order (the course's, with the answers: never sent
    /// to the browser before submitting).
    pub drawn: Value,
    pub answers: Option<Value>,
    pub correct: Option<u32>,
    pub total: u32,
    pub passed: Option<bool>,
    pub created_ms: i64,
    pub submitted_ms: Option<i64>,
}

/// An SB3 model a student uploaded (the zip itself is read with [`Store::upload_zip`]).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, utoipa::ToSchema)]
pub struct Upload {
    pub id: i64,
    pub owner: String,
    pub env_id: String,
    pub file_name: String,
    pub sb3_version: Option<String>,
    pub size_bytes: u64,
    pub created_ms: i64,
    /// The zip's SHA-256, as hex (`null` for uploads kept before it was recorded).
    pub sha256: Option<String>,
}

/// One file that several students uploaded: its digest, and each upload of it, oldest first.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, utoipa::ToSchema)]
pub struct SharedUpload {
    pub sha256: String,
    pub uploads: Vec<Upload>,
}

/// A held-out evaluation to record: of a job's model or of an upload.
#[derive(Clone, Debug, PartialEq)]
pub struct NewHeldout {
    pub owner: String,
    pub job_id: Option<JobId>,
    pub upload_id: Option<i64>,
    pub env_id: String,
    pub n_episodes: u32,
    /// `rl::eval::EvalResult`, without trajectories.
    pub result: Value,
    /// A baseline's result on the same seeds, where the rule compares against one.
    pub baseline: Option<Value>,
}

/// The grader's evaluation of a student's model on seeds the student never saw.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct HeldoutEvaluation {
    pub id: i64,
    pub owner: String,
    pub job_id: Option<JobId>,
    pub upload_id: Option<i64>,
    pub env_id: String,
    pub n_episodes: u32,
    pub result: Value,
    pub baseline: Option<Value>,
    pub created_ms: i64,
}

impl HeldoutEvaluation {
    fn number(v: &Value, key: &str) -> Option<f64> {
        v.get(key).and_then(Value::as_f64)
    }
    pub fn mean_reward(&self) -> Option<f64> {
        Self::number(&self.result, "mean_reward")
    }
    pub fn success_rate(&self) -> Option<f64> {
        Self::number(&self.result, "success_rate")
    }
    pub fn collision_rate(&self) -> Option<f64> {
        Self::number(&self.result, "collision_rate")
    }
    pub fn baseline_number(&self, key: &str) -> Option<f64> {
        self.baseline.as_ref().and_then(|b| Self::number(b, key))
    }
}

/// A mini-project report and the instructor's verdict on it.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, utoipa::ToSchema)]
pub struct Report {
    pub id: i64,
    pub owner: String,
    pub body: String,
    pub submitted_ms: i64,
    /// `aprovado` or `revisar`, once graded.
    pub verdict: Option<String>,
    pub comment: Option<String>,
    pub graded_ms: Option<i64>,
}

/// The instructor's status for an item, over what the rules say.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, utoipa::ToSchema)]
pub struct Override {
    pub owner: String,
    pub item: String,
    pub status: String,
    pub comment: String,
    pub created_ms: i64,
}

/// One manual grade or override.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, utoipa::ToSchema)]
pub struct AuditEntry {
    pub id: i64,
    pub at_ms: i64,
    pub actor: String,
    pub owner: String,
    pub item: String,
    pub old_value: String,
    pub new_value: String,
    pub comment: String,
}

/// A certificate as issued.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, utoipa::ToSchema)]
pub struct Certificate {
    pub id: String,
    pub owner: String,
    pub display_name: String,
    pub class_name: String,
    pub issued_ms: i64,
    pub revoked_ms: Option<i64>,
    pub revoked_reason: Option<String>,
    /// When the instructor allowed the student a new certificate after this one was revoked; until
    /// then the student cannot have another.
    pub reissue_allowed_ms: Option<i64>,
}

const ATTEMPT_COLUMNS: &str = "id, owner, quiz, drawn, answers, correct, total, passed, created_ms, submitted_ms";

fn attempt_from_row(r: &Row<'_>) -> rusqlite::Result<QuizAttempt> {
    let answers: Option<String> = r.get(4)?;
    Ok(QuizAttempt {
        id: r.get(0)?,
        owner: r.get(1)?,
        quiz: r.get(2)?,
        drawn: get_json(r, 3)?,
        answers: answers.and_then(|a| serde_json::from_str(&a).ok()),
        correct: r.get(5)?,
        total: r.get(6)?,
        passed: r.get(7)?,
        created_ms: r.get(8)?,
        submitted_ms: r.get(9)?,
    })
}

const UPLOAD_COLUMNS: &str = "id, owner, env_id, file_name, sb3_version, size_bytes, created_ms, sha256";

fn upload_from_row(r: &Row<'_>) -> rusqlite::Result<Upload> {
    Ok(Upload {
        id: r.get(0)?,
        owner: r.get(1)?,
        env_id: r.get(2)?,
        file_name: r.get(3)?,
        sb3_version: r.get(4)?,
        size_bytes: super::get_u64(r, 5)?,
        created_ms: r.get(6)?,
        sha256: r.get(7)?,
    })
}

const HELDOUT_COLUMNS: &str = "id, owner, job_id, upload_id, env_id, n_episodes, result, baseline, created_ms";

fn heldout_from_row(r: &Row<'_>) -> rusqlite::Result<HeldoutEvaluation> {
    let baseline: Option<String> = r.get(7)?;
    Ok(HeldoutEvaluation {
        id: r.get(0)?,
        owner: r.get(1)?,
        job_id: r.get(2)?,
        upload_id: r.get(3)?,
        env_id: r.get(4)?,
        n_episodes: r.get(5)?,
        result: get_json(r, 6)?,
        baseline: baseline.and_then(|b| serde_json::from_str(&b).ok()),
        created_ms: r.get(8)?,
    })
}

const REPORT_COLUMNS: &str = "id, owner, body, submitted_ms, verdict, comment, graded_ms";

fn report_from_row(r: &Row<'_>) -> rusqlite::Result<Report> {
    Ok(Report {
        id: r.get(0)?,
        owner: r.get(1)?,
        body: r.get(2)?,
        submitted_ms: r.get(3)?,
        verdict: r.get(4)?,
        comment: r.get(5)?,
        graded_ms: r.get(6)?,
    })
}

const CERTIFICATE_COLUMNS: &str =
    "id, owner, display_name, class_name, issued_ms, revoked_ms, revoked_reason, reissue_allowed_ms";

fn certificate_from_row(r: &Row<'_>) -> rusqlite::Result<Certificate> {
    Ok(Certificate {
        id: r.get(0)?,
        owner: r.get(1)?,
        display_name: r.get(2)?,
        class_name: r.get(3)?,
        issued_ms: r.get(4)?,
        revoked_ms: r.get(5)?,
        revoked_reason: r.get(6)?,
        reissue_allowed_ms: r.get(7)?,
    })
}

impl Store {
    /// Records a quiz drawn for `owner`.
    pub fn insert_quiz_attempt(&self, owner: &str, quiz: &str, drawn: &Value, total: u32) -> Result<QuizAttempt> {
        self.conn.execute(
            "INSERT INTO quiz_attempts (owner, quiz, drawn, total, created_ms) VALUES (?1, ?2, ?3, ?4, ?5)",
            params![owner, quiz, to_json(drawn, "quiz_attempts.drawn")?, total, now_ms()],
        )?;
        self.get_quiz_attempt(self.conn.last_insert_rowid())
    }

    pub fn get_quiz_attempt(&self, id: i64) -> Result<QuizAttempt> {
        self.conn
            .query_row(
                &format!("SELECT {ATTEMPT_COLUMNS} FROM quiz_attempts WHERE id = ?1"),
                [id],
                attempt_from_row,
            )
            .optional()?
            .ok_or(StoreError::AttemptNotFound(id))
    }

    /// Stores the answers of attempt `id` and their grade; `None` when it was already submitted
    /// (an attempt is answered once).
    pub fn submit_quiz_attempt(
        &self,
        id: i64,
        answers: &Value,
        correct: u32,
        passed: bool,
    ) -> Result<Option<QuizAttempt>> {
        let changed = self.conn.execute(
            "UPDATE quiz_attempts SET answers = ?2, correct = ?3, passed = ?4, submitted_ms = ?5
             WHERE id = ?1 AND submitted_ms IS NULL",
            params![
                id,
                to_json(answers, "quiz_attempts.answers")?,
                correct,
                passed,
                now_ms()
            ],
        )?;
        if changed == 0 {
            self.get_quiz_attempt(id)?;
            return Ok(None);
        }
        self.get_quiz_attempt(id).map(Some)
    }

    /// `owner`'s attempts (at `quiz`, or at every quiz), newest first.
    pub fn list_quiz_attempts(&self, owner: &str, quiz: Option<&str>) -> Result<Vec<QuizAttempt>> {
        let mut stmt = self.conn.prepare(&format!(
            "SELECT {ATTEMPT_COLUMNS} FROM quiz_attempts WHERE owner = ?1 AND (?2 IS NULL OR quiz = ?2)
             ORDER BY id DESC"
        ))?;
        let rows = stmt
            .query_map(params![owner, quiz], attempt_from_row)?
            .collect::<rusqlite::Result<_>>()?;
        Ok(rows)
    }

    /// Keeps an uploaded SB3 zip, with its SHA-256 (`sha256`, hex).
    pub fn insert_upload(
        &self,
        owner: &str,
        env_id: &str,
        file_name: &str,
        sb3_version: Option<&str>,
        zip: &[u8],
        sha256: &str,
    ) -> Result<Upload> {
        self.conn.execute(
            "INSERT INTO uploads (owner, env_id, file_name, sb3_version, size_bytes, zip, created_ms, sha256)
             VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8)",
            params![
                owner,
                env_id,
                file_name,
                sb3_version,
                zip.len() as i64,
                zip,
                now_ms(),
                sha256
            ],
        )?;
        let id = self.conn.last_insert_rowid();
        Ok(self.conn.query_row(
            &format!("SELECT {UPLOAD_COLUMNS} FROM uploads WHERE id = ?1"),
            [id],
            upload_from_row,
        )?)
    }

    /// `owner`'s uploads, newest first.
    pub fn list_uploads(&self, owner: &str) -> Result<Vec<Upload>> {
        let mut stmt = self.conn.prepare(&format!(
            "SELECT {UPLOAD_COLUMNS} FROM uploads WHERE owner = ?1 ORDER BY id DESC"
        ))?;
        let rows = stmt
            .query_map([owner], upload_from_row)?
            .collect::<rusqlite::Result<_>>()?;
        Ok(rows)
    }

    /// The bytes `owner`'s uploads take, all together.
    pub fn upload_bytes(&self, owner: &str) -> Result<u64> {
        Ok(self.conn.query_row(
            "SELECT coalesce(sum(size_bytes), 0) FROM uploads WHERE owner = ?1",
            [owner],
            |r| super::get_u64(r, 0),
        )?)
    }

    /// The files that more than one student uploaded, the most recently shared first.
    pub fn shared_uploads(&self) -> Result<Vec<SharedUpload>> {
        let mut stmt = self.conn.prepare(&format!(
            "SELECT {UPLOAD_COLUMNS} FROM uploads WHERE sha256 IN
                 (SELECT sha256 FROM uploads WHERE sha256 IS NOT NULL GROUP BY sha256 HAVING count(DISTINCT owner) > 1)
             ORDER BY id"
        ))?;
        let rows: Vec<Upload> = stmt.query_map([], upload_from_row)?.collect::<rusqlite::Result<_>>()?;
        let mut shared: Vec<SharedUpload> = Vec::new();
        for upload in rows {
            let digest = upload.sha256.clone().expect("selected by digest");
            match shared.iter_mut().find(|s| s.sha256 == digest) {
                Some(s) => s.uploads.push(upload),
                None => shared.push(SharedUpload {
                    sha256: digest,
                    uploads: vec![upload],
                }),
            }
        }
        shared.sort_by_key(|s| std::cmp::Reverse(s.uploads.last().map(|u| u.id)));
        Ok(shared)
    }

    /// The bytes of upload `id`.
    pub fn upload_zip(&self, id: i64) -> Result<Option<Vec<u8>>> {
        Ok(self
            .conn
            .query_row("SELECT zip FROM uploads WHERE id = ?1", [id], |r| r.get(0))
            .optional()?)
    }

    /// Records a held-out evaluation; a second one of the same job or upload is ignored.
    pub fn insert_heldout(&self, new: &NewHeldout) -> Result<()> {
        self.conn.execute(
            "INSERT INTO heldout_evaluations (owner, job_id, upload_id, env_id, n_episodes, result, baseline, created_ms)
             VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7, ?8) ON CONFLICT DO NOTHING",
            params![
                new.owner,
                new.job_id,
                new.upload_id,
                new.env_id,
                new.n_episodes,
                to_json(&new.result, "heldout_evaluations.result")?,
                new.baseline
                    .as_ref()
                    .map(|b| to_json(b, "heldout_evaluations.baseline"))
                    .transpose()?,
                now_ms()
            ],
        )?;
        Ok(())
    }

    /// `owner`'s held-out evaluations, oldest first.
    pub fn heldout_evaluations(&self, owner: &str) -> Result<Vec<HeldoutEvaluation>> {
        let mut stmt = self.conn.prepare(&format!(
            "SELECT {HELDOUT_COLUMNS} FROM heldout_evaluations WHERE owner = ?1 ORDER BY id"
        ))?;
        let rows = stmt
            .query_map([owner], heldout_from_row)?
            .collect::<rusqlite::Result<_>>()?;
        Ok(rows)
    }

    /// The finished jobs with a model on one of `env_ids` or on an env id that starts with
    /// `id_prefix` (students' scripts), or in an experiment, that the grader has not evaluated
    /// yet, oldest first.
    pub fn jobs_awaiting_heldout(&self, env_ids: &[&str], id_prefix: &str) -> Result<Vec<super::Job>> {
        let envs = serde_json::to_string(env_ids).expect("strings serialize");
        let mut stmt = self.conn.prepare(
            "SELECT j.id FROM jobs j
             WHERE j.status = 'finished'
               AND EXISTS (SELECT 1 FROM files f WHERE f.job_id = j.id AND f.kind = 'model')
               AND NOT EXISTS (SELECT 1 FROM heldout_evaluations h WHERE h.job_id = j.id)
               AND (j.env_id IN (SELECT value FROM json_each(?1))
                    OR substr(j.env_id, 1, length(?2)) = ?2
                    OR EXISTS (SELECT 1 FROM experiment_runs r WHERE r.job_id = j.id))
             ORDER BY j.id",
        )?;
        let ids: Vec<JobId> = stmt
            .query_map(params![envs, id_prefix], |r| r.get(0))?
            .collect::<rusqlite::Result<_>>()?;
        ids.into_iter().map(|id| self.get_job(id)).collect()
    }

    /// Keeps a mini-project report of `owner`.
    /// How many reports `owner` has submitted.
    pub fn count_reports(&self, owner: &str) -> Result<u64> {
        Ok(self
            .conn
            .query_row("SELECT count(*) FROM reports WHERE owner = ?1", [owner], |r| {
                super::get_u64(r, 0)
            })?)
    }

    pub fn insert_report(&self, owner: &str, body: &str) -> Result<Report> {
        self.conn.execute(
            "INSERT INTO reports (owner, body, submitted_ms) VALUES (?1, ?2, ?3)",
            params![owner, body, now_ms()],
        )?;
        self.get_report(self.conn.last_insert_rowid())
    }

    pub fn get_report(&self, id: i64) -> Result<Report> {
        self.conn
            .query_row(
                &format!("SELECT {REPORT_COLUMNS} FROM reports WHERE id = ?1"),
                [id],
                report_from_row,
            )
            .optional()?
            .ok_or(StoreError::ReportNotFound(id))
    }

    /// `owner`'s reports, newest first.
    pub fn list_reports(&self, owner: &str) -> Result<Vec<Report>> {
        let mut stmt = self.conn.prepare(&format!(
            "SELECT {REPORT_COLUMNS} FROM reports WHERE owner = ?1 ORDER BY id DESC"
        ))?;
        let rows = stmt
            .query_map([owner], report_from_row)?
            .collect::<rusqlite::Result<_>>()?;
        Ok(rows)
    }

    /// The instructor's verdict on report `id`, with the audit entry, in one transaction.
    /// Returns the report before and after.
    pub fn grade_report(&self, id: i64, verdict: &str, comment: &str, actor: &str) -> Result<(Report, Report)> {
        let tx = self.write_tx()?;
        let before = self.get_report(id)?;
        tx.execute(
            "UPDATE reports SET verdict = ?2, comment = ?3, graded_ms = ?4 WHERE id = ?1",
            params![id, verdict, comment, now_ms()],
        )?;
        insert_audit(
            &tx,
            actor,
            &before.owner,
            "mini-projeto/relatorio",
            before.verdict.as_deref().unwrap_or("sem nota"),
            verdict,
            comment,
        )?;
        let after = self.get_report(id)?;
        tx.commit()?;
        Ok((before, after))
    }

    /// Records that `owner` opened `trajectories` trajectories of evaluation `evaluation_id`.
    pub fn record_trajectory_view(&self, owner: &str, evaluation_id: i64, trajectories: u32) -> Result<()> {
        self.conn.execute(
            "INSERT INTO trajectory_views (owner, evaluation_id, trajectories, viewed_ms) VALUES (?1, ?2, ?3, ?4)
             ON CONFLICT (owner, evaluation_id) DO UPDATE SET
                 trajectories = max(trajectories, excluded.trajectories), viewed_ms = excluded.viewed_ms",
            params![owner, evaluation_id, trajectories, now_ms()],
        )?;
        Ok(())
    }

    /// `(evaluation id, trajectories opened)` of `owner`.
    pub fn trajectory_views(&self, owner: &str) -> Result<Vec<(i64, u32)>> {
        let mut stmt = self
            .conn
            .prepare("SELECT evaluation_id, trajectories FROM trajectory_views WHERE owner = ?1 ORDER BY viewed_ms")?;
        let rows = stmt
            .query_map([owner], |r| Ok((r.get(0)?, r.get(1)?)))?
            .collect::<rusqlite::Result<_>>()?;
        Ok(rows)
    }

    /// Sets the instructor's status for `owner`'s `item` (`status` `None` removes the override, so
    /// the rules decide again), with its audit entry, in one transaction. `old` is what the student
    /// had before, as the caller computed it.
    pub fn set_override(
        &self,
        owner: &str,
        item: &str,
        status: Option<&str>,
        old: &str,
        comment: &str,
        actor: &str,
    ) -> Result<()> {
        let tx = self.write_tx()?;
        match status {
            Some(status) => tx.execute(
                "INSERT INTO grade_overrides (owner, item, status, comment, created_ms) VALUES (?1, ?2, ?3, ?4, ?5)
                 ON CONFLICT (owner, item) DO UPDATE SET status = excluded.status, comment = excluded.comment,
                     created_ms = excluded.created_ms",
                params![owner, item, status, comment, now_ms()],
            )?,
            None => tx.execute(
                "DELETE FROM grade_overrides WHERE owner = ?1 AND item = ?2",
                params![owner, item],
            )?,
        };
        insert_audit(&tx, actor, owner, item, old, status.unwrap_or("regras"), comment)?;
        tx.commit()?;
        Ok(())
    }

    /// `owner`'s overrides.
    pub fn overrides(&self, owner: &str) -> Result<Vec<Override>> {
        let mut stmt = self.conn.prepare(
            "SELECT owner, item, status, comment, created_ms FROM grade_overrides WHERE owner = ?1 ORDER BY item",
        )?;
        let rows = stmt
            .query_map([owner], |r| {
                Ok(Override {
                    owner: r.get(0)?,
                    item: r.get(1)?,
                    status: r.get(2)?,
                    comment: r.get(3)?,
                    created_ms: r.get(4)?,
                })
            })?
            .collect::<rusqlite::Result<_>>()?;
        Ok(rows)
    }

    /// The audit log (of `owner`, or everyone's), newest first.
    pub fn audit_log(&self, owner: Option<&str>) -> Result<Vec<AuditEntry>> {
        let mut stmt = self.conn.prepare(
            "SELECT id, at_ms, actor, owner, item, old_value, new_value, comment FROM audit_log
             WHERE ?1 IS NULL OR owner = ?1 ORDER BY id DESC",
        )?;
        let rows = stmt
            .query_map([owner], |r| {
                Ok(AuditEntry {
                    id: r.get(0)?,
                    at_ms: r.get(1)?,
                    actor: r.get(2)?,
                    owner: r.get(3)?,
                    item: r.get(4)?,
                    old_value: r.get(5)?,
                    new_value: r.get(6)?,
                    comment: r.get(7)?,
                })
            })?
            .collect::<rusqlite::Result<_>>()?;
        Ok(rows)
    }

    /// Records an issued certificate.
    pub fn insert_certificate(
        &self,
        id: &str,
        owner: &str,
        display_name: &str,
        class_name: &str,
    ) -> Result<Certificate> {
        self.conn.execute(
            "INSERT INTO certificates (id, owner, display_name, class_name, issued_ms) VALUES (?1, ?2, ?3, ?4, ?5)",
            params![id, owner, display_name, class_name, now_ms()],
        )?;
        self.get_certificate(id)
    }

    pub fn get_certificate(&self, id: &str) -> Result<Certificate> {
        self.conn
            .query_row(
                &format!("SELECT {CERTIFICATE_COLUMNS} FROM certificates WHERE id = ?1"),
                [id],
                certificate_from_row,
            )
            .optional()?
            .ok_or_else(|| StoreError::CertificateNotFound(id.to_string()))
    }

    /// `owner`'s certificate that still holds, if any.
    pub fn valid_certificate(&self, owner: &str) -> Result<Option<Certificate>> {
        Ok(self
            .conn
            .query_row(
                &format!(
                    "SELECT {CERTIFICATE_COLUMNS} FROM certificates WHERE owner = ?1 AND revoked_ms IS NULL
                     ORDER BY issued_ms DESC LIMIT 1"
                ),
                [owner],
                certificate_from_row,
            )
            .optional()?)
    }

    /// `owner`'s newest certificate, valid or revoked.
    pub fn latest_certificate(&self, owner: &str) -> Result<Option<Certificate>> {
        Ok(self
            .conn
            .query_row(
                &format!(
                    "SELECT {CERTIFICATE_COLUMNS} FROM certificates WHERE owner = ?1 ORDER BY issued_ms DESC LIMIT 1"
                ),
                [owner],
                certificate_from_row,
            )
            .optional()?)
    }

    /// Lets the student of revoked certificate `id` have a new one, with its audit entry; `None`
    /// when the certificate is not revoked (there is nothing to allow).
    pub fn allow_reissue(&self, id: &str, comment: &str, actor: &str) -> Result<Option<Certificate>> {
        let tx = self.write_tx()?;
        let before = self.get_certificate(id)?;
        if before.revoked_ms.is_none() {
            return Ok(None);
        }
        tx.execute(
            "UPDATE certificates SET reissue_allowed_ms = COALESCE(reissue_allowed_ms, ?2) WHERE id = ?1",
            params![id, now_ms()],
        )?;
        insert_audit(
            &tx,
            actor,
            &before.owner,
            "certificado",
            "revogado",
            "nova emissão permitida",
            comment,
        )?;
        let after = self.get_certificate(id)?;
        tx.commit()?;
        Ok(Some(after))
    }

    /// Every certificate, newest first.
    pub fn list_certificates(&self) -> Result<Vec<Certificate>> {
        let mut stmt = self.conn.prepare(&format!(
            "SELECT {CERTIFICATE_COLUMNS} FROM certificates ORDER BY issued_ms DESC"
        ))?;
        let rows = stmt
            .query_map([], certificate_from_row)?
            .collect::<rusqlite::Result<_>>()?;
        Ok(rows)
    }

    /// Revokes certificate `id`, with its audit entry.
    pub fn revoke_certificate(&self, id: &str, reason: &str, actor: &str) -> Result<Certificate> {
        let tx = self.write_tx()?;
        let before = self.get_certificate(id)?;
        tx.execute(
            "UPDATE certificates SET revoked_ms = COALESCE(revoked_ms, ?2), revoked_reason = ?3 WHERE id = ?1",
            params![id, now_ms(), reason],
        )?;
        insert_audit(&tx, actor, &before.owner, "certificado", "válido", "revogado", reason)?;
        let after = self.get_certificate(id)?;
        tx.commit()?;
        Ok(after)
    }

    /// Records in the audit log something the instructor did that is not a grade (stopping or deleting
    /// a student's job).
    pub fn record_audit(
        &self,
        actor: &str,
        owner: &str,
        item: &str,
        old: &str,
        new: &str,
        comment: &str,
    ) -> Result<()> {
        let tx = self.write_tx()?;
        insert_audit(&tx, actor, owner, item, old, new, comment)?;
        tx.commit()?;
        Ok(())
    }
}

fn insert_audit(
    tx: &rusqlite::Transaction<'_>,
    actor: &str,
    owner: &str,
    item: &str,
    old: &str,
    new: &str,
    comment: &str,
) -> Result<()> {
    tx.execute(
        "INSERT INTO audit_log (at_ms, actor, owner, item, old_value, new_value, comment)
         VALUES (?1, ?2, ?3, ?4, ?5, ?6, ?7)",
        params![now_ms(), actor, owner, item, old, new, comment],
    )?;
    Ok(())
}
