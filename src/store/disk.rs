//! The data directory's disk: how much room is left, and what the server does when a write fails
//! for want of it.
//!
//! - **A reserve.** At start-up a file of [`DiskSettings::reserve_bytes`] (`.reserve` in the data
//!   dir) is written. When a write fails because the disk is full, the reserve is deleted at once,
//!   so that what must still be written can be: the failed jobs' final status and error, the
//!   checkpoints' rows. Nothing is left `running` with no one running it.
//! - **Degraded.** From the first fault until the disk has room again (free space at least
//!   [`DiskSettings::min_free_bytes`] plus the reserve, which is then written again), `/healthz` says
//!   `degraded` with the reason, and new jobs are refused with `507 disk_full`. Lessons, finished
//!   jobs, their models and evaluations are still served.
//! - **Read-only start.** When the database cannot be opened for writing (a full or read-only
//!   disk), the server starts anyway with the database opened immutable: it serves what it has and
//!   refuses what would write, with `503 read_only`.

use std::fmt;
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::{Mutex, OnceLock};

use serde::Serialize;

/// How much room the server keeps and wants.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DiskSettings {
    /// Below this much free space no new job starts (a job writes its checkpoints and model, about a
    /// megabyte each for the course's envs, and its metrics).
    pub min_free_bytes: u64,
    /// Written at start-up and deleted on the first "disk full", to finish what was under way.
    pub reserve_bytes: u64,
}

impl Default for DiskSettings {
    fn default() -> Self {
        DiskSettings {
            min_free_bytes: 64 << 20,
            reserve_bytes: 16 << 20,
        }
    }
}

/// The reserve's file name in the data dir.
pub const RESERVE_FILE: &str = ".reserve";

/// What went wrong with the disk.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DiskFault {
    /// No space left (or over a quota).
    Full,
    /// The file system is mounted read-only, or the database could only be opened read-only.
    ReadOnly,
    /// Any other input/output error of the device.
    Io,
}

impl DiskFault {
    /// The fault an I/O error stands for, if it is the disk's (not, say, a missing file).
    pub fn of_io(e: &io::Error) -> Option<DiskFault> {
        match e.raw_os_error() {
            Some(libc::ENOSPC) | Some(libc::EDQUOT) | Some(libc::EFBIG) => Some(DiskFault::Full),
            Some(libc::EROFS) => Some(DiskFault::ReadOnly),
            Some(libc::EIO) => Some(DiskFault::Io),
            _ => None,
        }
    }

    /// The fault a SQLite error stands for.
    pub fn of_sqlite(e: &rusqlite::Error) -> Option<DiskFault> {
        match e.sqlite_error_code()? {
            rusqlite::ErrorCode::DiskFull => Some(DiskFault::Full),
            rusqlite::ErrorCode::ReadOnly => Some(DiskFault::ReadOnly),
            rusqlite::ErrorCode::SystemIoFailure | rusqlite::ErrorCode::CannotOpen => Some(DiskFault::Io),
            _ => None,
        }
    }

    /// The API's stable code.
    pub fn code(self) -> &'static str {
        match self {
            DiskFault::Full => "disk_full",
            DiskFault::ReadOnly => "read_only",
            DiskFault::Io => "disk_error",
        }
    }
}

impl fmt::Display for DiskFault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            DiskFault::Full => "o disco do servidor está cheio",
            DiskFault::ReadOnly => "o disco do servidor só permite leitura",
            DiskFault::Io => "o disco do servidor deu erro de leitura ou escrita",
        })
    }
}

/// The disk as `/healthz` shows it.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, utoipa::ToSchema)]
pub struct DiskHealth {
    /// `ok`, or `degraded` while a fault lasts (or for the whole run after a read-only start).
    pub status: &'static str,
    /// The fault's code (`disk_full`, `read_only`, `disk_error`), when degraded.
    pub code: Option<&'static str>,
    /// What happened and what the server does about it, in Portuguese.
    pub reason: Option<String>,
    /// Free bytes for the server's files, when the system tells.
    pub free_bytes: Option<u64>,
    /// Files start-up recovery moved to `orphans/` (a crash left them without a row), and their
    /// size: kept for a person to look at, reported here so that they are not forgotten.
    pub orphan_files: u64,
    pub orphan_bytes: u64,
}

#[derive(Default)]
struct State {
    fault: Option<(DiskFault, String)>,
    read_only: bool,
}

/// What is told of a new fault: which, and what could not be written.
type FaultHandler = Box<dyn Fn(DiskFault, &str) + Send + Sync>;

/// The data dir's disk, shared by the store writer, the jobs and the routes.
pub struct Disk {
    dir: PathBuf,
    settings: DiskSettings,
    state: Mutex<State>,
    /// Called once per new fault (the jobs service fails the running jobs).
    on_fault: OnceLock<FaultHandler>,
}

impl Disk {
    /// The disk of `dir`; writes the reserve if there is room for it.
    pub fn new(dir: &Path, settings: DiskSettings) -> Disk {
        let disk = Disk {
            dir: dir.to_path_buf(),
            settings,
            state: Mutex::default(),
            on_fault: OnceLock::new(),
        };
        disk.write_reserve();
        disk
    }

    /// What to do on each new fault (set once, by whoever can fail the running jobs).
    pub fn on_fault(&self, f: impl Fn(DiskFault, &str) + Send + Sync + 'static) {
        let _ = self.on_fault.set(Box::new(f));
    }

    /// Marks the whole run read-only (the database could not be opened for writing).
    pub fn set_read_only(&self, detail: &str) {
        let mut st = self.state.lock().expect("disk lock");
        st.read_only = true;
        st.fault = Some((DiskFault::ReadOnly, detail.to_string()));
    }

    pub fn is_read_only(&self) -> bool {
        self.state.lock().expect("disk lock").read_only
    }

    /// Free bytes for an unprivileged writer on the data dir's file system.
    pub fn free_bytes(&self) -> Option<u64> {
        let path = std::ffi::CString::new(self.dir.as_os_str().as_encoded_bytes()).ok()?;
        // SAFETY: statvfs writes only into the struct it is given; the path is NUL-terminated.
        unsafe {
            let mut st: libc::statvfs = std::mem::zeroed();
            (libc::statvfs(path.as_ptr(), &mut st) == 0).then(|| st.f_bavail as u64 * st.f_frsize as u64)
        }
    }

    /// A write failed with `fault`: frees the reserve (on a full disk), records the fault and, the
    /// first time, tells `on_fault`. `detail` names what could not be written.
    pub fn report(&self, fault: DiskFault, detail: &str) {
        let new = {
            let mut st = self.state.lock().expect("disk lock");
            let new = st.fault.is_none();
            if new {
                st.fault = Some((fault, detail.to_string()));
            }
            new
        };
        if fault == DiskFault::Full {
            let _ = std::fs::remove_file(self.dir.join(RESERVE_FILE));
        }
        if new {
            tracing::error!(
                code = fault.code(),
                detail,
                "disk fault: running jobs fail, new ones are refused"
            );
            if let Some(f) = self.on_fault.get() {
                f(fault, detail);
            }
        }
    }

    /// `Ok` when a new job may start: no fault (or it has passed) and at least the minimum free.
    pub fn room_for_new_job(&self) -> Result<(), DiskFault> {
        self.recover_if_room();
        let st = self.state.lock().expect("disk lock");
        if let Some((fault, _)) = st.fault {
            return Err(fault);
        }
        drop(st);
        match self.free_bytes() {
            Some(free) if free < self.settings.min_free_bytes => Err(DiskFault::Full),
            _ => Ok(()),
        }
    }

    /// The disk now, for `/healthz`.
    pub fn health(&self) -> DiskHealth {
        self.recover_if_room();
        let free_bytes = self.free_bytes();
        let low = free_bytes.is_some_and(|f| f < self.settings.min_free_bytes);
        let st = self.state.lock().expect("disk lock");
        let (code, reason) = match (&st.fault, low) {
            (Some((fault, detail)), _) => (Some(fault.code()), Some(self.explain(*fault, detail, st.read_only))),
            (None, true) => (
                Some(DiskFault::Full.code()),
                Some(format!(
                    "{}: menos de {} MiB livres; treinos novos esperam até haver espaço",
                    DiskFault::Full,
                    self.settings.min_free_bytes >> 20
                )),
            ),
            (None, false) => (None, None),
        };
        let (orphan_files, orphan_bytes) = tree_size(&self.dir.join(super::ORPHANS_DIR));
        DiskHealth {
            status: if code.is_some() { "degraded" } else { "ok" },
            code,
            reason,
            free_bytes,
            orphan_files,
            orphan_bytes,
        }
    }

    fn explain(&self, fault: DiskFault, detail: &str, read_only: bool) -> String {
        if read_only {
            format!(
                "{fault} ({detail}): o servidor iniciou só para leitura; as lições e os treinos terminados continuam \
                 disponíveis, treinos novos não"
            )
        } else {
            format!(
                "{fault} ({detail}): os treinos que rodavam falharam com disk_full e treinos novos são recusados até \
                 haver {} MiB livres",
                (self.settings.min_free_bytes + self.settings.reserve_bytes) >> 20
            )
        }
    }

    /// Clears a fault once the disk has room for the minimum and the reserve (never after a
    /// read-only start: the database stays opened read-only until a restart).
    fn recover_if_room(&self) {
        let mut st = self.state.lock().expect("disk lock");
        if st.fault.is_none() || st.read_only {
            return;
        }
        let wanted = self.settings.min_free_bytes + self.settings.reserve_bytes;
        if self.free_bytes().is_some_and(|free| free >= wanted) {
            st.fault = None;
            drop(st);
            tracing::info!("the disk has room again: new jobs may start");
            self.write_reserve();
        }
    }

    fn write_reserve(&self) {
        let path = self.dir.join(RESERVE_FILE);
        let want = self.settings.reserve_bytes;
        if want == 0 || std::fs::metadata(&path).is_ok_and(|m| m.len() == want) {
            return;
        }
        let written = (|| -> io::Result<()> {
            let mut f = std::fs::File::create(&path)?;
            let chunk = vec![0u8; 1 << 16];
            let mut left = want;
            while left > 0 {
                let n = left.min(chunk.len() as u64) as usize;
                f.write_all(&chunk[..n])?;
                left -= n as u64;
            }
            f.sync_all()
        })();
        if let Err(error) = written {
            // No room for it: the disk is already short, which health() reports.
            let _ = std::fs::remove_file(&path);
            tracing::warn!(%error, "could not write the disk reserve");
        }
    }
}

/// Files under `dir` and their total size (0, 0 when it does not exist).
fn tree_size(dir: &Path) -> (u64, u64) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return (0, 0);
    };
    entries.flatten().fold((0, 0), |(n, bytes), e| match e.file_type() {
        Ok(t) if t.is_dir() => {
            let (n2, b2) = tree_size(&e.path());
            (n + n2, bytes + b2)
        }
        Ok(_) => (n + 1, bytes + e.metadata().map_or(0, |m| m.len())),
        Err(_) => (n, bytes),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn errors_are_classified_by_their_cause() {
        let full = io::Error::from_raw_os_error(libc::ENOSPC);
        assert_eq!(DiskFault::of_io(&full), Some(DiskFault::Full));
        assert_eq!(
            DiskFault::of_io(&io::Error::from_raw_os_error(libc::EROFS)),
            Some(DiskFault::ReadOnly)
        );
        assert_eq!(DiskFault::of_io(&io::Error::from(io::ErrorKind::NotFound)), None);
        assert_eq!(DiskFault::Full.code(), "disk_full");
    }

    #[test]
    fn a_fault_frees_the_reserve_calls_back_once_and_refuses_new_jobs() {
        let dir = tempfile::tempdir().unwrap();
        let disk = Disk::new(
            dir.path(),
            DiskSettings {
                min_free_bytes: 0,
                reserve_bytes: 1 << 20,
            },
        );
        assert_eq!(std::fs::metadata(dir.path().join(RESERVE_FILE)).unwrap().len(), 1 << 20);
        assert!(disk.room_for_new_job().is_ok());
        let calls = std::sync::Arc::new(std::sync::atomic::AtomicUsize::new(0));
        let seen = calls.clone();
        disk.on_fault(move |_, _| {
            seen.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
        });
        disk.report(DiskFault::Full, "checkpoint");
        assert!(!dir.path().join(RESERVE_FILE).exists(), "the reserve is freed at once");
        disk.report(DiskFault::Full, "progresso");
        assert_eq!(
            calls.load(std::sync::atomic::Ordering::SeqCst),
            1,
            "told once per fault"
        );
        // This test's disk has room: the next look clears the fault and writes the reserve again.
        assert_eq!(disk.health().status, "ok");
        assert!(disk.room_for_new_job().is_ok());
        assert!(dir.path().join(RESERVE_FILE).exists());
    }

    #[test]
    fn a_read_only_start_stays_degraded() {
        let dir = tempfile::tempdir().unwrap();
        let disk = Disk::new(dir.path(), DiskSettings::default());
        disk.set_read_only("banco de dados");
        assert_eq!(disk.room_for_new_job(), Err(DiskFault::ReadOnly));
        let h = disk.health();
        assert_eq!((h.status, h.code), ("degraded", Some("read_only")));
        assert!(h.reason.unwrap().contains("só para leitura"));
    }
}
