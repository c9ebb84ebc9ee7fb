//! [`Session`]: the interpreter of one env instance, kept for the env's life.
//!
//! One heap and one evaluator serve every call of an env (`__init__`, each `reset` and `step`, or
//! a hook env's `observation`, `reward` and `terminated`). `self` lives on that heap as the very
//! value the script changes, so that, as in Python, what one call leaves in it (aliases included)
//! is what the next call finds, and nothing is copied in and out around each step: a fresh heap
//! and evaluator per call cost more than the course's `step` itself.
//!
//! Invariants, held here:
//! - Values cross the boundary only as [`Owned`] copies: arguments in, results out. Between calls
//!   the host holds no value of the heap; `self` is rooted in the module, so a collection keeps it.
//! - The heap is collected between calls, never during one, once it holds [`COLLECT_AT`] bytes
//!   or twice what the last collection kept, whichever is more.
//! - Per call: at most [`Limits::ticks`] ticks, [`Limits::call_depth`] nested calls and the
//!   call's seconds ([`Limits::seconds_of`]). Per env: at most [`Limits::heap_bytes`] of heap at
//!   any moment (what `self` keeps, what the call builds and garbage not yet collected), checked
//!   by Starlark every thousand ticks and here after every call, and [`Limits::total_seconds`]
//!   in all.
//!
//! The heap's lifetime is a closure's in Starlark's API ([`Module::with_temp_heap_async`]), so the
//! session is that closure's future, suspended between calls: a call puts its request in the
//! mailbox and polls the future once, which serves it and waits for the next.

use std::cell::{Cell, RefCell};
use std::future::Future;
use std::pin::Pin;
use std::rc::Rc;
use std::sync::Arc;
use std::task::{Context, Poll, Waker};
use std::time::{Duration, Instant};

use starlark::environment::Module;
use starlark::eval::Evaluator;
use starlark::values::structs::AllocStruct;
use starlark::values::{Heap, Value, ValueLike};

use super::error::ScriptError;
use super::lang::{EnvSelf, Host, NpRandom, Printer};
use super::owned::Owned;
use super::program::{CallFailure, Program};
use super::Limits;

/// Heap bytes past which the heap is collected after a call: a course `step` allocates about a
/// kilobyte, so this collects every few hundred steps, copying only what `self` keeps.
pub const COLLECT_AT: usize = 1 << 20;

/// Evaluator ticks between two of Starlark's resource checks (its `INFREQUENT_INSTRUCTION_CHECK_PERIOD`).
const TICKS_PER_CHECK: u64 = 1000;

/// An argument of a call.
pub enum Arg {
    Value(Owned),
    /// The env's `self`.
    This,
    /// A read-only record (`state.x`).
    Record(Vec<(&'static str, Owned)>),
}

enum Request {
    Call {
        function: &'static str,
        args: Vec<Arg>,
        named: Vec<(&'static str, Arg)>,
        deadline: Instant,
    },
    /// An attribute of `self`, copied out (`None` if unset).
    Attr(&'static str),
}

type Reply = Result<Option<Owned>, ScriptError>;

/// Why the running call was stopped by the check Starlark makes every thousand ticks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Stopped {
    Ticks,
    Time,
}

/// The running call's budget, read by the evaluator's cancellation check.
struct Budget {
    deadline: Cell<Instant>,
    /// The evaluator's tick count at the call's start, and at its next check.
    ticks_at_start: Cell<u64>,
    ticks_at_next_check: Cell<u64>,
    ticks: u64,
    stopped: Cell<Option<Stopped>>,
}

impl Budget {
    fn start(&self, deadline: Instant, total_ticks: u64) {
        self.deadline.set(deadline);
        self.ticks_at_start.set(total_ticks);
        // Checks run when the evaluator's running count reaches a multiple of a thousand.
        self.ticks_at_next_check
            .set((total_ticks / TICKS_PER_CHECK + 1) * TICKS_PER_CHECK);
        self.stopped.set(None);
    }

    /// The evaluator's check: true stops the call.
    fn exhausted(&self) -> bool {
        let at = self.ticks_at_next_check.get();
        self.ticks_at_next_check.set(at + TICKS_PER_CHECK);
        let stopped = if at - self.ticks_at_start.get() > self.ticks {
            Some(Stopped::Ticks)
        } else if Instant::now() >= self.deadline.get() {
            Some(Stopped::Time)
        } else {
            None
        };
        self.stopped.set(stopped);
        stopped.is_some()
    }
}

struct Shared {
    host: Host,
    budget: Budget,
    request: RefCell<Option<Request>>,
    reply: RefCell<Option<Reply>>,
}

/// Resolves to the next request put in the mailbox.
struct Next<'a>(&'a Shared);

impl Future for Next<'_> {
    type Output = Request;
    fn poll(self: Pin<&mut Self>, _: &mut Context<'_>) -> Poll<Request> {
        match self.0.request.borrow_mut().take() {
            Some(r) => Poll::Ready(r),
            None => Poll::Pending,
        }
    }
}

/// One env's interpreter: its heap, evaluator and `self`, and what its calls have spent.
pub struct Session {
    program: Arc<Program>,
    shared: Rc<Shared>,
    driver: Pin<Box<dyn Future<Output = ()>>>,
    limits: Limits,
    spent: Duration,
}

// SAFETY: a session is owned by one env and moves with it; nothing it holds is shared outside it.
// Its `Rc` and its future (which holds the heap, the evaluator and references into `shared`) are
// reached only through `&mut Session` (`call`, `attr`) or `&Session` (`host`, `prints`) from the
// thread that owns the env at the time. The heap's chunks count their references atomically and
// the program's frozen heap is `Sync`, so moving all of it between threads together is sound.
unsafe impl Send for Session {}

impl Session {
    /// A session with a fresh `self` (holding only `np_random`), its RNG seeded from entropy
    /// until a `reset(seed)`.
    pub fn new(program: Arc<Program>, limits: Limits) -> Session {
        let shared = Rc::new(Shared {
            host: Host::new(crate::rl::rng::from_entropy()),
            budget: Budget {
                deadline: Cell::new(Instant::now()),
                ticks_at_start: Cell::new(0),
                ticks_at_next_check: Cell::new(0),
                ticks: limits.ticks,
                stopped: Cell::new(None),
            },
            request: RefCell::new(None),
            reply: RefCell::new(None),
        });
        let driver = Box::pin(Module::with_temp_heap_async({
            let (program, shared) = (program.clone(), shared.clone());
            async move |module| serve(module, &program, &shared, limits).await
        }));
        let mut session = Session {
            program,
            shared,
            driver,
            limits,
            spent: Duration::ZERO,
        };
        // Runs the set-up, up to the wait for the first request.
        session.poll();
        session
    }

    fn poll(&mut self) {
        let mut cx = Context::from_waker(Waker::noop());
        if self.driver.as_mut().poll(&mut cx).is_ready() {
            unreachable!("a session serves requests for as long as it lives");
        }
    }

    fn ask(&mut self, request: Request) -> Reply {
        *self.shared.request.borrow_mut() = Some(request);
        self.poll();
        self.shared
            .reply
            .borrow_mut()
            .take()
            .expect("the session answers each request in the poll that brings it")
    }

    /// Calls `function` with `args` (and keyword `named`), within the limits, charging its
    /// wall clock to the env.
    pub fn call(
        &mut self,
        function: &'static str,
        args: Vec<Arg>,
        named: Vec<(&'static str, Arg)>,
    ) -> Result<Owned, ScriptError> {
        let left = Duration::from_secs_f64(self.limits.total_seconds).saturating_sub(self.spent);
        if left.is_zero() {
            return Err(ScriptError::new(
                "time",
                format!(
                    "o código deste ambiente já rodou por {} s no total, o limite por treino",
                    self.limits.total_seconds
                ),
            ));
        }
        if !self.program.defines(function) {
            return Err(self.program.missing(function));
        }
        let started = Instant::now();
        let deadline = started + left.min(Duration::from_secs_f64(self.limits.seconds_of(function)));
        super::set_current_call(function);
        let reply = self.ask(Request::Call {
            function,
            args,
            named,
            deadline,
        });
        self.spent += started.elapsed();
        reply.map(|r| r.expect("a call replies with its result"))
    }

    /// `self.<name>` copied out, `None` if unset; `Err` says why it cannot be copied.
    pub fn attr(&mut self, name: &'static str) -> Result<Option<Owned>, ScriptError> {
        self.ask(Request::Attr(name))
    }

    /// The host state the calls reach (the env's RNG, its `print` log).
    pub fn host(&self) -> &Host {
        &self.shared.host
    }

    /// What the script printed (its last lines).
    pub fn prints(&self) -> Vec<String> {
        self.shared.host.prints.borrow().iter().cloned().collect()
    }
}

/// The session's life: sets up the evaluator and `self`, then serves each request.
async fn serve(module: Module<'_>, program: &Program, shared: &Shared, limits: Limits) {
    let heap = module.heap();
    let printer = Printer(&shared.host);
    let mut eval = Evaluator::new(&module);
    // Each setter fails only when called twice on one evaluator or with 0.
    let _ = eval.set_max_heap_size(limits.heap_bytes);
    let _ = eval.set_max_callstack_size(limits.call_depth);
    eval.set_check_cancelled(Box::new(|| shared.budget.exhausted()));
    eval.set_print_handler(&printer);
    eval.extra = Some(&shared.host);
    let functions: Vec<(&str, Value)> = program
        .functions()
        .map(|(name, f)| (name, heap.access_owned_frozen_value(f)))
        .collect();
    module.set_extra_value(new_self(heap));
    let mut collect_at = COLLECT_AT;
    loop {
        let reply = match Next(shared).await {
            Request::Attr(name) => {
                let this = this_of(&module);
                let value = this.0.borrow().get(name).copied();
                value
                    .map(|v| {
                        Owned::from_value(v)
                            .map_err(|what| ScriptError::new("state", format!("self.{name} guarda {what}")))
                    })
                    .transpose()
            }
            Request::Call {
                function,
                args,
                named,
                deadline,
            } => {
                let f = functions
                    .iter()
                    .find(|(n, _)| *n == function)
                    .map(|(_, f)| *f)
                    .expect("Session::call checks that the program defines the function");
                shared.budget.start(deadline, eval.get_total_tick_count());
                let this = module.extra_value().expect("self is set before the first request");
                let to_value = |a: Arg| -> Value {
                    match a {
                        Arg::Value(o) => o.into_value(heap),
                        Arg::This => this,
                        Arg::Record(fields) => {
                            heap.alloc(AllocStruct(fields.iter().map(|(k, v)| (*k, v.to_value(heap)))))
                        }
                    }
                };
                let positional: Vec<Value> = args.into_iter().map(to_value).collect();
                let keywords: Vec<(&str, Value)> = named.into_iter().map(|(k, a)| (k, to_value(a))).collect();
                let failure = |e| CallFailure {
                    function,
                    deadline,
                    limits: &limits,
                    stopped: shared.budget.stopped.get(),
                    error: e,
                };
                match eval.eval_function(f, &positional, &keywords) {
                    Err(e) => Err(program.call_error(failure(e))),
                    Ok(_) if heap.peak_allocated_bytes() > limits.heap_bytes => {
                        Err(program.memory_error(function, &limits))
                    }
                    Ok(out) => Owned::from_value(out).map(Some).map_err(|what| {
                        program.result_error(function, format!("devolveu {what}, que o ambiente não sabe usar"))
                    }),
                }
            }
        };
        *shared.reply.borrow_mut() = Some(reply);
        if heap.allocated_bytes() >= collect_at {
            // SAFETY: no call is running, and the host holds no value of the heap: `self` is the
            // module's extra value (a root); the functions are frozen values, which a collection
            // leaves where they are.
            unsafe { eval.garbage_collect() }
            // As Starlark's own: a collection's cost is what survives it, so wait for as much again.
            collect_at = (2 * heap.allocated_bytes()).max(COLLECT_AT);
        }
    }
}

/// A fresh `self`: only `np_random`, the env's generator.
fn new_self(heap: Heap<'_>) -> Value<'_> {
    let mut attrs = starlark_map::small_map::SmallMap::new();
    attrs.insert("np_random".to_string(), heap.alloc(NpRandom));
    heap.alloc_complex_no_freeze(EnvSelf(RefCell::new(attrs)))
}

fn this_of<'v>(module: &Module<'v>) -> &'v EnvSelf<'v> {
    module
        .extra_value()
        .and_then(|v| v.downcast_ref::<EnvSelf>())
        .expect("the module's extra value is self")
}
