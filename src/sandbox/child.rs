//! The child's side: what it gives up before it reads its first request ([`enter`]), how it
//! reports an allocation that failed ([`ReportingAlloc`]), and the loop of an env child
//! ([`serve_env`]).

use std::alloc::{GlobalAlloc, Layout, System};
use std::io::{BufRead, Write};
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};

use super::env::{EnvReply, EnvRequest};
use crate::rl::env::{make, Env};

/// The line a child writes on stderr when an allocation fails, before the script function that
/// was running: the server names it in the student's message.
pub const CALLING: &str = "reforco-sandbox calling: ";

static IN_CHILD: AtomicBool = AtomicBool::new(false);

/// What [`enter`] could enforce beyond the limits set before `exec`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Enforced {
    /// Sockets and `exec` refused by a seccomp filter.
    pub seccomp: bool,
    /// File system closed but for the role's directories (Landlock, where the kernel has it).
    pub landlock: bool,
}

/// Called first in a child: drops sockets and `exec` (seccomp) and, where the kernel has Landlock,
/// every file access but under `writable`. Also turns on the report of a failed allocation.
pub fn enter(writable: &[PathBuf]) -> Enforced {
    IN_CHILD.store(true, Ordering::SeqCst);
    let landlock = restrict_files(writable);
    let seccomp = refuse_sockets_and_exec();
    Enforced { seccomp, landlock }
}

fn refuse_sockets_and_exec() -> bool {
    use seccompiler::{BpfProgram, SeccompAction, SeccompFilter};
    let denied = [
        libc::SYS_socket,
        libc::SYS_socketpair,
        libc::SYS_connect,
        libc::SYS_bind,
        libc::SYS_listen,
        libc::SYS_accept,
        libc::SYS_accept4,
        libc::SYS_execve,
        libc::SYS_execveat,
        libc::SYS_ptrace,
        libc::SYS_process_vm_readv,
        libc::SYS_process_vm_writev,
        libc::SYS_kill,
    ];
    let Ok(arch) = std::env::consts::ARCH.try_into() else {
        return false;
    };
    let filter = SeccompFilter::new(
        denied.iter().map(|&s| (s, vec![])).collect(),
        SeccompAction::Allow,
        SeccompAction::Errno(libc::EACCES as u32),
        arch,
    );
    let Ok(program) = filter.and_then(BpfProgram::try_from) else {
        return false;
    };
    seccompiler::apply_filter(&program).is_ok()
}

fn restrict_files(writable: &[PathBuf]) -> bool {
    use landlock::{Access, AccessFs, Ruleset, RulesetAttr, RulesetCreatedAttr, RulesetStatus, ABI};
    let abi = ABI::V3;
    let all = AccessFs::from_all(abi);
    let status = Ruleset::default()
        .handle_access(all)
        .and_then(|r| r.create())
        .and_then(|r| r.add_rules(landlock::path_beneath_rules(writable, all)))
        .and_then(|r| r.restrict_self());
    matches!(status, Ok(s) if s.ruleset != RulesetStatus::NotEnforced)
}

/// The binary's allocator: the system's, and, in a child, one line on stderr naming the script
/// function that was running when an allocation failed (at the address-space limit).
pub struct ReportingAlloc;

// SAFETY: every call is forwarded to `System` unchanged.
unsafe impl GlobalAlloc for ReportingAlloc {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        checked(System.alloc(layout))
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        checked(System.alloc_zeroed(layout))
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        System.dealloc(ptr, layout)
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        checked(System.realloc(ptr, layout, new_size))
    }
}

fn checked(p: *mut u8) -> *mut u8 {
    if p.is_null() && IN_CHILD.load(Ordering::Relaxed) {
        // No allocation here: two raw writes of static bytes.
        let function = crate::rl::script::current_call();
        // SAFETY: writes of valid buffers to stderr.
        unsafe {
            libc::write(2, CALLING.as_ptr().cast(), CALLING.len());
            libc::write(2, function.as_ptr().cast(), function.len());
            libc::write(2, b"\n".as_ptr().cast(), 1);
        }
    }
    p
}

/// An env child: builds the env of its first request, then answers one request per line until
/// its stdin ends.
pub fn serve_env() -> std::io::Result<()> {
    enter(&[]);
    let stdin = std::io::stdin().lock();
    let mut out = std::io::stdout().lock();
    let mut env: Option<Box<dyn Env>> = None;
    let mut obs = Vec::new();
    for line in stdin.lines() {
        let request: EnvRequest = match serde_json::from_str(&line?) {
            Ok(r) => r,
            Err(_) => return Ok(()),
        };
        let reply = match (request, env.as_mut()) {
            (EnvRequest::Make { env_id, options }, _) => match make(&env_id, &options) {
                Ok(e) => {
                    let reply = EnvReply::made(e.as_ref());
                    obs = vec![0.0; e.observation_space().flat_dim()];
                    env = Some(e);
                    reply
                }
                Err(e) => EnvReply::Error(e),
            },
            (request, Some(e)) => request.answer(e.as_mut(), &mut obs),
            (_, None) => return Ok(()),
        };
        serde_json::to_writer(&mut out, &reply)?;
        out.write_all(b"\n")?;
        out.flush()?;
    }
    Ok(())
}
