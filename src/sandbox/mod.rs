//! Child processes for students' code: nothing of a script runs in the server's process.
//!
//! Every use of a student's script — the env checker, describing an env for the list, a stepper
//! session, a training job, an evaluation, the export — runs in a child process of the same
//! binary (`reforco sandbox <role>`, hidden), spoken to over its stdin and stdout in JSON lines.
//! A child that passes a limit dies alone; the server reads how it died and tells the student, in
//! Portuguese, which limit their code passed ([`Died`]).
//!
//! # Invariants
//!
//! - Once [`install`] has run (the web node and `reforco worker` call it at start-up), a script
//!   cannot be compiled in this process: [`crate::rl::script::Program::compile`] refuses, and the
//!   env registry builds every script env as a [`ChildEnv`]. A path that forgot the sandbox fails
//!   loudly instead of running the script here.
//! - A child starts with its limits already set (`setrlimit` before `exec`, so they hold from
//!   its first instruction): address space, CPU seconds, file size, open files, no core dump. It
//!   inherits no descriptor but its three pipes (every other one is marked close-on-exec before
//!   `exec`) and an empty environment. Before it reads its first request it drops what it does not
//!   need ([`child::enter`]): a seccomp filter refuses sockets and `exec`, and, where the kernel has
//!   Landlock, the file system is closed to it except the directories its role writes.
//! - A limit is the kernel's, not a check "every so often": memory is the address-space limit (the
//!   allocation that would pass it fails, and the child aborts), CPU time is `RLIMIT_CPU` (the
//!   kernel stops the child), a wait is bounded by the parent's clock ([`Child::recv_within`]).
//! - A child dies with its parent: it reads its stdin to the end, and the end of stdin ends it.
//! - Children are reaped: [`Child`]'s `Drop` kills and waits for it.

pub mod child;
mod env;

use std::io::{BufRead, BufReader, Read, Write};
use std::os::fd::AsRawFd;
use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::path::PathBuf;
use std::process::{ChildStdin, ChildStdout, Command, Stdio};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::{Duration, Instant};

use serde::de::DeserializeOwned;
use serde::Serialize;

pub use env::ChildEnv;

use crate::rl::script::ScriptError;

/// What a child is for; each has its limits.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// One short task: the env checker on a version, or its export.
    Task,
    /// One env, stepped by the server for its lifetime (a stepper session, an evaluation, the list).
    Env,
    /// One training job on a script env: env and PPO together, events over the pipe.
    Train,
}

/// A child's limits, set by the kernel.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ChildLimits {
    /// Address space (`RLIMIT_AS`), in bytes: the allocation that would pass it fails.
    pub memory_bytes: u64,
    /// CPU time (`RLIMIT_CPU`), in seconds: past it the kernel stops the child.
    pub cpu_seconds: u64,
    /// Largest file it may write (`RLIMIT_FSIZE`), in bytes.
    pub file_bytes: u64,
}

/// Address space of a task or env child, in bytes (the binary's own mappings included).
pub const SCRIPT_MEMORY_BYTES: u64 = 768 << 20;
/// Address space of a training child: its rollout buffer may take up to the jobs' 512 MiB limit.
pub const TRAIN_MEMORY_BYTES: u64 = 1536 << 20;
/// CPU seconds of one task (a check runs the env a few hundred steps).
pub const TASK_CPU_SECONDS: u64 = 30;
/// CPU seconds of a training job on a script env, PPO included (the course's script envs train
/// 200,000 steps in well under a minute).
pub const TRAIN_CPU_SECONDS: u64 = 900;
/// What the server's own resident memory stays under while a class runs students' code, hostile
/// or not (the README states it, the sandbox test holds the server to it): what a script
/// allocates is its child's.
pub const SERVER_RSS_BOUND_BYTES: u64 = 1 << 30;
/// Largest file a training child writes (a checkpoint), in bytes.
const TRAIN_FILE_BYTES: u64 = 256 << 20;
/// Open files a child may hold.
const CHILD_FILES: u64 = 64;
/// Longest line a child may send, in bytes.
const MAX_LINE: usize = 64 << 20;
/// What is kept of a child's stderr, to tell how it died.
const STDERR_TAIL: usize = 8 << 10;

impl Role {
    pub fn name(self) -> &'static str {
        match self {
            Role::Task => "task",
            Role::Env => "env",
            Role::Train => "train",
        }
    }

    pub fn parse(name: &str) -> Option<Role> {
        [Role::Task, Role::Env, Role::Train]
            .into_iter()
            .find(|r| r.name() == name)
    }

    pub fn limits(self) -> ChildLimits {
        match self {
            Role::Task => ChildLimits {
                memory_bytes: SCRIPT_MEMORY_BYTES,
                cpu_seconds: TASK_CPU_SECONDS,
                file_bytes: 0,
            },
            // A session lives as long as the script's own clock allows it to run.
            Role::Env => ChildLimits {
                memory_bytes: SCRIPT_MEMORY_BYTES,
                cpu_seconds: crate::rl::script::Limits::default().total_seconds as u64 + TASK_CPU_SECONDS,
                file_bytes: 0,
            },
            Role::Train => ChildLimits {
                memory_bytes: TRAIN_MEMORY_BYTES,
                cpu_seconds: TRAIN_CPU_SECONDS,
                file_bytes: TRAIN_FILE_BYTES,
            },
        }
    }
}

static PROGRAM: OnceLock<PathBuf> = OnceLock::new();

/// Runs students' code in children of `program` (this binary, or `reforco` when the server runs
/// inside a test) from now on; see the module's invariants. The first call wins.
pub fn install(program: PathBuf) {
    let _ = PROGRAM.set(program);
    crate::rl::script::forbid_in_process();
    crate::rl::env::set_script_host(|id, source| {
        ChildEnv::make(id, source).map(|e| Box::new(e) as Box<dyn crate::rl::env::Env>)
    });
}

/// Whether [`install`] has run: students' code goes to children.
pub fn installed() -> bool {
    PROGRAM.get().is_some()
}

fn program() -> PathBuf {
    PROGRAM
        .get()
        .cloned()
        .or_else(|| std::env::current_exe().ok())
        .unwrap_or_else(|| PathBuf::from("reforco"))
}

/// How a child ended without answering: which limit its code passed, in the student's words.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Died {
    #[error("o seu código passou do limite de memória ({} MiB){}: uma lista ou um texto que cresce sem parar?", .limit >> 20, in_function(.function))]
    Memory { limit: u64, function: Option<String> },
    #[error("o seu código passou do limite de tempo de CPU ({limit} s){}", in_function(.function))]
    Cpu { limit: u64, function: Option<String> },
    #[error("o seu código não respondeu em {seconds} s{}: um laço grande demais?", in_function(.function))]
    Timeout { seconds: f64, function: Option<String> },
    #[error("chamadas aninhadas demais: a pilha do processo acabou{}; uma recursão sem fim?", in_function(.function))]
    Stack { function: Option<String> },
    #[error("o processo que roda o seu código terminou inesperadamente ({how})")]
    Crashed { how: String },
    #[error("não foi possível iniciar o processo que roda o seu código: {0}")]
    Spawn(String),
}

fn in_function(function: &Option<String>) -> String {
    function.as_ref().map(|f| format!(" em {f}")).unwrap_or_default()
}

impl Died {
    /// The stable code a student's error carries (`ScriptError::code`).
    pub fn code(&self) -> &'static str {
        match self {
            Died::Memory { .. } => "memory",
            Died::Cpu { .. } | Died::Timeout { .. } => "time",
            Died::Stack { .. } => "recursion",
            Died::Crashed { .. } | Died::Spawn(_) => "crashed",
        }
    }
}

impl From<Died> for ScriptError {
    fn from(d: Died) -> ScriptError {
        ScriptError::new(d.code(), d.to_string())
    }
}

/// A running child: its pipes, and what it printed on stderr (the tail, read by a thread).
pub struct Child {
    process: std::process::Child,
    role: Role,
    stdin: Option<ChildStdin>,
    stdout: BufReader<ChildStdout>,
    stderr: Arc<Mutex<Vec<u8>>>,
    stderr_reader: Option<std::thread::JoinHandle<()>>,
    line: String,
}

impl Child {
    /// Starts `reforco sandbox <role> [args]` under the role's limits.
    pub fn spawn(role: Role, args: &[std::ffi::OsString]) -> Result<Child, Died> {
        let limits = role.limits();
        let mut command = Command::new(program());
        command
            .arg("sandbox")
            .arg(role.name())
            .args(args)
            .env_clear()
            .env("RAYON_NUM_THREADS", "1")
            // Two malloc arenas: each reserves address space, which the limit counts.
            .env("MALLOC_ARENA_MAX", "2")
            .env("RUST_BACKTRACE", "0")
            .stdin(Stdio::piped())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped());
        // SAFETY: between fork and exec only async-signal-safe calls (setrlimit, close_range).
        unsafe {
            command.pre_exec(move || restrict_before_exec(limits));
        }
        let mut process = command.spawn().map_err(|e| Died::Spawn(e.to_string()))?;
        let stdin = process.stdin.take();
        let stdout = BufReader::new(process.stdout.take().expect("piped"));
        let mut err = process.stderr.take().expect("piped");
        let stderr = Arc::new(Mutex::new(Vec::new()));
        let tail = stderr.clone();
        let stderr_reader = std::thread::Builder::new()
            .name("sandbox-stderr".into())
            .spawn(move || {
                let mut buf = [0u8; 4096];
                while let Ok(n @ 1..) = err.read(&mut buf) {
                    let mut t = tail.lock().expect("stderr lock");
                    t.extend_from_slice(&buf[..n]);
                    if t.len() > STDERR_TAIL {
                        let cut = t.len() - STDERR_TAIL;
                        t.drain(..cut);
                    }
                }
            })
            .map_err(|e| Died::Spawn(e.to_string()))?;
        Ok(Child {
            process,
            role,
            stdin,
            stdout,
            stderr,
            stderr_reader: Some(stderr_reader),
            line: String::new(),
        })
    }

    /// Sends one message. A child that has gone is reported by the next `recv`.
    pub fn send<T: Serialize>(&mut self, message: &T) -> bool {
        let Some(stdin) = self.stdin.as_mut() else {
            return false;
        };
        let mut line = serde_json::to_vec(message).expect("messages serialise");
        line.push(b'\n');
        stdin.write_all(&line).and_then(|()| stdin.flush()).is_ok()
    }

    /// The next message within `wait` (`Ok(None)` when none came in time; the child goes on).
    pub fn poll<T: DeserializeOwned>(&mut self, wait: Duration) -> Result<Option<T>, Died> {
        self.recv_within(wait)
    }

    /// The next message within `seconds`, else the child is killed and the wait is the error.
    pub fn recv_or_kill<T: DeserializeOwned>(&mut self, seconds: f64, function: Option<&str>) -> Result<T, Died> {
        match self.recv_within(Duration::from_secs_f64(seconds))? {
            Some(m) => Ok(m),
            None => {
                self.kill();
                Err(Died::Timeout {
                    seconds,
                    function: function.map(str::to_string),
                })
            }
        }
    }

    fn recv_within<T: DeserializeOwned>(&mut self, wait: Duration) -> Result<Option<T>, Died> {
        let deadline = Instant::now() + wait;
        loop {
            if self.stdout.buffer().is_empty() {
                let left = deadline.saturating_duration_since(Instant::now());
                if !readable(&self.stdout, left) {
                    return Ok(None);
                }
            }
            let before = self.line.len();
            let read = (&mut self.stdout)
                .take((MAX_LINE - before) as u64 + 1)
                .read_line(&mut self.line);
            match read {
                Ok(0) | Err(_) => return Err(self.death()),
                Ok(_) if self.line.ends_with('\n') => {
                    let line = std::mem::take(&mut self.line);
                    return serde_json::from_str(&line).map(Some).map_err(|e| {
                        self.kill();
                        Died::Crashed {
                            how: format!("mensagem ilegível: {e}"),
                        }
                    });
                }
                Ok(_) if self.line.len() > MAX_LINE => {
                    self.kill();
                    return Err(Died::Crashed {
                        how: format!("mensagem de mais de {} MiB", MAX_LINE >> 20),
                    });
                }
                // Part of a line: read on.
                Ok(_) => {}
            }
        }
    }

    /// Ends the child now.
    pub fn kill(&mut self) {
        let _ = self.process.kill();
    }

    /// Closes the child's stdin: a child reading it ends.
    pub fn close_stdin(&mut self) {
        self.stdin = None;
    }

    /// Waits for the child and tells how it died, from its exit status and its stderr.
    fn death(&mut self) -> Died {
        self.stdin = None;
        let status = self.process.wait();
        if let Some(reader) = self.stderr_reader.take() {
            let _ = reader.join();
        }
        let stderr = String::from_utf8_lossy(&self.stderr.lock().expect("stderr lock")).into_owned();
        let function = stderr
            .lines()
            .rev()
            .find_map(|l| l.strip_prefix(child::CALLING))
            .map(|f| format!("{}()", f.trim()));
        let limits = self.role.limits();
        let signal = status.as_ref().ok().and_then(|s| s.signal());
        if stderr.contains("memory allocation of")
            || stderr.contains("out of memory")
            || stderr.contains("capacity overflow")
        {
            Died::Memory {
                limit: limits.memory_bytes,
                function,
            }
        } else if signal == Some(libc::SIGXCPU) {
            Died::Cpu {
                limit: limits.cpu_seconds,
                function,
            }
        } else if stderr.contains("has overflowed its stack") {
            Died::Stack { function }
        } else {
            let how = match (&status, signal) {
                (_, Some(s)) => format!("sinal {s}"),
                (Ok(s), None) => format!("código {}", s.code().unwrap_or(-1)),
                (Err(e), None) => e.to_string(),
            };
            let last = stderr.lines().rev().find(|l| !l.starts_with(child::CALLING));
            Died::Crashed {
                how: match last {
                    Some(l) => format!("{how}: {}", l.chars().take(300).collect::<String>()),
                    None => how,
                },
            }
        }
    }
}

impl Drop for Child {
    fn drop(&mut self) {
        self.stdin = None;
        let _ = self.process.kill();
        let _ = self.process.wait();
        if let Some(reader) = self.stderr_reader.take() {
            let _ = reader.join();
        }
    }
}

/// Whether `stdout` has something to read (or its end) within `wait`.
fn readable(stdout: &BufReader<ChildStdout>, wait: Duration) -> bool {
    let mut fd = libc::pollfd {
        fd: stdout.get_ref().as_raw_fd(),
        events: libc::POLLIN,
        revents: 0,
    };
    let ms = wait.as_millis().min(i32::MAX as u128) as i32;
    // SAFETY: one valid pollfd for the duration of the call.
    let n = unsafe { libc::poll(&mut fd, 1, ms) };
    n != 0
}

/// In the child, between fork and exec: the kernel's limits, and every descriptor but the three
/// pipes closed at exec.
fn restrict_before_exec(limits: ChildLimits) -> std::io::Result<()> {
    let set = |resource, soft: u64, hard: u64| -> std::io::Result<()> {
        let l = libc::rlimit {
            rlim_cur: soft as libc::rlim_t,
            rlim_max: hard as libc::rlim_t,
        };
        // SAFETY: setrlimit with a valid struct is async-signal-safe.
        if unsafe { libc::setrlimit(resource, &l) } == 0 {
            Ok(())
        } else {
            Err(std::io::Error::last_os_error())
        }
    };
    set(libc::RLIMIT_AS, limits.memory_bytes, limits.memory_bytes)?;
    // The soft limit sends SIGXCPU; the hard one, a second later, SIGKILL.
    set(libc::RLIMIT_CPU, limits.cpu_seconds, limits.cpu_seconds + 1)?;
    set(libc::RLIMIT_FSIZE, limits.file_bytes, limits.file_bytes)?;
    set(libc::RLIMIT_NOFILE, CHILD_FILES, CHILD_FILES)?;
    set(libc::RLIMIT_CORE, 0, 0)?;
    // CLOSE_RANGE_CLOEXEC: marked, not closed, so that std's own exec-error pipe still works.
    const CLOSE_RANGE_CLOEXEC: libc::c_uint = 1 << 2;
    // SAFETY: a plain syscall on descriptor numbers.
    let r = unsafe {
        libc::syscall(
            libc::SYS_close_range,
            3 as libc::c_uint,
            libc::c_uint::MAX,
            CLOSE_RANGE_CLOEXEC,
        )
    };
    if r != 0 {
        return Err(std::io::Error::last_os_error());
    }
    Ok(())
}

/// Runs one request in a fresh child of `role` and returns its answer; the child is gone after.
pub fn one_shot<Req: Serialize, Resp: DeserializeOwned>(role: Role, request: &Req) -> Result<Resp, Died> {
    let mut child = Child::spawn(role, &[])?;
    child.send(request);
    child.close_stdin();
    child.recv_or_kill(role.limits().cpu_seconds as f64, None)
}
