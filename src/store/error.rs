//! The store's error type. Messages are in Portuguese: the ones a student can reach (an unknown job, a
//! refused status change, a job that must be stopped first) pass through the web layer unchanged.

use std::path::PathBuf;

use super::jobs::{JobId, JobStatus};

#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    #[error("o treino {0} não existe")]
    JobNotFound(JobId),

    #[error("a avaliação {0} não existe")]
    EvaluationNotFound(i64),

    #[error("o experimento {0} não existe")]
    ExperimentNotFound(i64),

    #[error("a turma {0} não existe")]
    ClassNotFound(i64),

    #[error("o aluno {0} não existe")]
    StudentNotFound(i64),

    #[error("o código de turma {0} já é de outra turma")]
    CodeTaken(String),

    #[error("a tentativa de quiz {0} não existe")]
    AttemptNotFound(i64),

    #[error("o relatório {0} não existe")]
    ReportNotFound(i64),

    #[error("o certificado {0} não existe")]
    CertificateNotFound(String),

    #[error("o treino {id} está '{from}' e não pode passar para '{to}'; a partir de '{from}' {allowed}")]
    InvalidTransition {
        id: JobId,
        from: JobStatus,
        to: JobStatus,
        /// The allowed next statuses, already worded ("só pode passar para 'queued'" or "nada mais muda").
        allowed: String,
    },

    #[error("o treino {id} está '{status}'; pare-o antes de apagá-lo")]
    JobActive { id: JobId, status: JobStatus },

    #[error("a avaliação {evaluation_id} é do treino {owner_job}, não do treino {job_id}")]
    EvaluationOfAnotherJob {
        job_id: JobId,
        evaluation_id: i64,
        owner_job: JobId,
    },

    #[error(
        "o treino {job_id} já tem o registro de progresso da iteração {iteration}; ao retomar um treino, \
         apague antes o que passou do checkpoint (truncate_after)"
    )]
    DuplicateProgress { job_id: JobId, iteration: u64 },

    #[error("caminho de arquivo inválido '{path}': {reason}")]
    InvalidPath { path: PathBuf, reason: String },

    #[error("o arquivo '{path}' já está registrado para o treino {other_job}")]
    PathTaken { path: String, other_job: JobId },

    #[error("{what} = {value} está fora do intervalo que o banco de dados guarda (0 a {max})", max = i64::MAX)]
    OutOfRange { what: &'static str, value: u64 },

    #[error(
        "o banco de dados '{path}' tem a versão de esquema {found}, mais nova que a desta versão do Reforço \
         ({supported}); use uma versão mais nova do Reforço ou outra pasta de dados"
    )]
    SchemaTooNew { path: PathBuf, found: u32, supported: u32 },

    #[error(
        "o SQLite não ativou o modo WAL em '{path}' (ficou em '{mode}'); a pasta de dados precisa estar num \
         disco local"
    )]
    WalUnavailable { path: PathBuf, mode: String },

    #[error(
        "o banco de dados ficou ocupado por mais de {seconds} s; outro processo do Reforço está usando a \
         mesma pasta de dados?"
    )]
    Busy { seconds: u64 },

    #[error("erro de arquivo em '{path}': {source}")]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },

    #[error("dado inválido no banco de dados ({what}): {source}")]
    Json {
        what: &'static str,
        #[source]
        source: serde_json::Error,
    },

    #[error("erro no banco de dados: {0}")]
    Sqlite(#[source] rusqlite::Error),
}

impl From<rusqlite::Error> for StoreError {
    fn from(e: rusqlite::Error) -> Self {
        match e.sqlite_error_code() {
            Some(rusqlite::ErrorCode::DatabaseBusy) | Some(rusqlite::ErrorCode::DatabaseLocked) => StoreError::Busy {
                seconds: super::BUSY_TIMEOUT.as_secs(),
            },
            _ => StoreError::Sqlite(e),
        }
    }
}

impl StoreError {
    /// The disk fault behind this error, if it is one (a full or read-only disk, an I/O error).
    pub fn disk_fault(&self) -> Option<super::DiskFault> {
        match self {
            StoreError::Io { source, .. } => super::DiskFault::of_io(source),
            StoreError::Sqlite(e) => super::DiskFault::of_sqlite(e),
            _ => None,
        }
    }

    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        StoreError::Io {
            path: path.into(),
            source,
        }
    }
}

/// The store's result type.
pub type Result<T, E = StoreError> = std::result::Result<T, E>;
