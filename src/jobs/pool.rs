//! The worker pool: a fixed number of dedicated threads (never tokio's) taking jobs from one queue,
//! fair between owners ([`FairQueue`]). Each job runs on one thread, which it owns until it ends.

use std::collections::HashMap;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;

use tokio::sync::broadcast;

use super::events::JobStatus;
use super::job::{Job, JobId};
use super::queue::{ClassKey, FairQueue, Running};
use super::runner::{RunOutcome, Runner};

/// Limits that keep one student from filling the machine. All configurable.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Limits {
    /// Largest `total_timesteps` of one job.
    pub max_timesteps: u64,
    /// Jobs one owner may have queued or running at once.
    pub max_active_per_owner: usize,
    /// Jobs waiting in the queue, over all classes: the bound on the queue's memory.
    pub max_queued: usize,
    /// Jobs one class may have waiting before its owners who already have one queued or running
    /// may add no more: a class flooded with made-up students fills its own share, never the
    /// others'. An owner with nothing queued or running may always queue one job (up to
    /// `max_queued`), so a student who waits for nothing is never locked out by a flood.
    pub max_queued_per_class: usize,
}

/// Active jobs per owner by default: an experiment of the course's Part 6 runs up to 4 at once.
pub const DEFAULT_MAX_ACTIVE_PER_OWNER: usize = 4;

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_timesteps: 2_000_000,
            max_active_per_owner: DEFAULT_MAX_ACTIVE_PER_OWNER,
            max_queued: 400,
            max_queued_per_class: 100,
        }
    }
}

/// Why the pool refused a request; each with a stable code for the API.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PoolError {
    #[error("total_timesteps = {asked} passa do limite deste servidor: no máximo {limit} passos por treino")]
    TooManyTimesteps { asked: u64, limit: u64 },
    #[error("{owner} já tem {active} treinos na fila ou rodando; o limite é {limit}. Espere um terminar, ou pare um (na página Treinos), e tente de novo")]
    OwnerLimit { owner: String, active: usize, limit: usize },
    #[error("{}", queue_full_message(*.class, *.queued, *.room_in_seconds))]
    QueueFull {
        /// Whether it is the class's share that is full, not the whole queue.
        class: bool,
        queued: usize,
        /// When a running job should end, at its latest speed, so that a waiting one starts and
        /// makes room; `None` when no running job has reported its speed yet.
        room_in_seconds: Option<u64>,
    },
    #[error("o treino {0} não está na fila nem rodando")]
    NotActive(JobId),
    #[error("o servidor está desligando e não aceita novos treinos")]
    ShuttingDown,
    #[error("o treino {0} já está na fila ou rodando")]
    AlreadyActive(JobId),
}

impl PoolError {
    pub fn code(&self) -> &'static str {
        match self {
            PoolError::TooManyTimesteps { .. } => "limit_timesteps",
            PoolError::OwnerLimit { .. } => "limit_owner_jobs",
            PoolError::QueueFull { .. } => "queue_full",
            PoolError::NotActive(_) => "job_not_active",
            PoolError::ShuttingDown => "shutting_down",
            PoolError::AlreadyActive(_) => "job_active",
        }
    }
}

fn queue_full_message(class: bool, queued: usize, room_in_seconds: Option<u64>) -> String {
    let which = if class { "da sua turma" } else { "do servidor" };
    let when = match room_in_seconds {
        Some(s) => format!("deve abrir lugar em cerca de {s} s, quando um treino em andamento terminar"),
        None => "abre lugar quando um treino em andamento terminar".into(),
    };
    format!("a fila {which} está cheia ({queued} treinos esperando); {when}")
}

#[derive(Default)]
struct State {
    queue: FairQueue,
    /// Queued and running jobs.
    active: HashMap<JobId, Arc<Job>>,
    /// Running jobs per owner and per class.
    running: Running,
    /// Running jobs on students' script envs.
    running_scripts: usize,
    shutting_down: bool,
}

/// Whether `job` trains a student's script env: those share at most [`script_slots`] of the pool.
fn is_script(job: &Job) -> bool {
    job.spec.make_options.script.is_some()
}

/// Jobs on script envs that may run at once in a pool of `slots`: half of it, at least one, so a
/// few slow scripts never hold a class's training.
pub fn script_slots(slots: usize) -> usize {
    (slots / 2).max(1)
}

impl State {
    /// Tells every waiting job its place.
    fn announce_positions(&self) {
        for (i, job) in self.queue.order(&self.running).iter().enumerate() {
            job.set_status(JobStatus::Queued, Some(i), None);
        }
    }

    /// Why the queue has no room for one more job of `class` from an owner with `active` jobs,
    /// if it has none.
    fn no_room(&self, limits: &Limits, class: ClassKey, active: usize) -> Option<PoolError> {
        let in_class = self.queue.len_of_class(class);
        let class_full = active > 0 && in_class >= limits.max_queued_per_class;
        if !class_full && self.queue.len() < limits.max_queued {
            return None;
        }
        let room_in_seconds = self
            .active
            .values()
            .filter_map(|j| j.seconds_left())
            .min_by(f64::total_cmp)
            .map(|s| s.ceil() as u64);
        Some(PoolError::QueueFull {
            class: class_full,
            queued: if class_full { in_class } else { self.queue.len() },
            room_in_seconds,
        })
    }
}

struct Shared {
    state: Mutex<State>,
    work: Condvar,
    limits: Limits,
    runner: Arc<dyn Runner>,
    /// Worker threads.
    threads: usize,
    /// The id of each job that leaves the pool (finished, stopped, failed or interrupted): its
    /// owner has room for another one.
    ended: broadcast::Sender<JobId>,
}

impl Shared {
    fn announce_end(&self, job: &Job) {
        // Nobody listening is fine: then nobody waits for room.
        let _ = self.ended.send(job.id);
    }
}

pub struct Pool {
    shared: Arc<Shared>,
    workers: Mutex<Vec<JoinHandle<()>>>,
}

impl Pool {
    /// Starts `workers` threads (at least one) that run jobs with `runner`.
    pub fn new(workers: usize, limits: Limits, runner: Arc<dyn Runner>) -> Pool {
        let shared = Arc::new(Shared {
            state: Mutex::new(State::default()),
            work: Condvar::new(),
            limits,
            runner,
            threads: workers.max(1),
            ended: broadcast::channel(256).0,
        });
        let handles = (0..workers.max(1))
            .map(|i| {
                let shared = shared.clone();
                std::thread::Builder::new()
                    .name(format!("reforco-worker-{i}"))
                    .spawn(move || worker(&shared))
                    .expect("spawn worker thread")
            })
            .collect();
        Pool {
            shared,
            workers: Mutex::new(handles),
        }
    }

    pub fn limits(&self) -> &Limits {
        &self.shared.limits
    }

    /// The owner's queued and running jobs.
    pub fn active_of(&self, owner: &str) -> usize {
        let st = self.shared.state.lock().expect("pool lock");
        st.active.values().filter(|j| j.spec.owner == owner).count()
    }

    /// Each job that leaves the pool, as it leaves.
    pub fn ended(&self) -> broadcast::Receiver<JobId> {
        self.shared.ended.subscribe()
    }

    /// Queues `job` (its status becomes `queued` with its position), or refuses it.
    pub fn submit(&self, job: Job) -> Result<Arc<Job>, PoolError> {
        let limits = &self.shared.limits;
        if job.spec.total_timesteps > limits.max_timesteps {
            return Err(PoolError::TooManyTimesteps {
                asked: job.spec.total_timesteps,
                limit: limits.max_timesteps,
            });
        }
        let mut st = self.shared.state.lock().expect("pool lock");
        if st.shutting_down {
            return Err(PoolError::ShuttingDown);
        }
        if st.active.contains_key(&job.id) {
            return Err(PoolError::AlreadyActive(job.id));
        }
        let active = st.active.values().filter(|j| j.spec.owner == job.spec.owner).count();
        if active >= limits.max_active_per_owner {
            return Err(PoolError::OwnerLimit {
                owner: job.spec.owner.clone(),
                active,
                limit: limits.max_active_per_owner,
            });
        }
        if let Some(full) = st.no_room(limits, job.spec.class, active) {
            return Err(full);
        }
        let job = Arc::new(job);
        st.active.insert(job.id, job.clone());
        st.queue.push(job.clone());
        // A job that goes ahead of others (its owner has fewer running) moves them back.
        st.announce_positions();
        self.shared.work.notify_one();
        Ok(job)
    }

    /// Looks at the runner's capacity again: a runner whose capacity grows by itself (machines
    /// joining) calls this, as nothing else would wake the threads waiting for room.
    pub fn wake(&self) {
        // Under the lock: a thread between its look at the capacity and its wait cannot miss it.
        let _st = self.shared.state.lock().expect("pool lock");
        self.shared.work.notify_all();
    }

    /// The running jobs' ids, in order.
    pub fn running(&self) -> Vec<JobId> {
        let st = self.shared.state.lock().expect("pool lock");
        let mut ids: Vec<JobId> = st
            .active
            .values()
            .filter(|j| j.status() == JobStatus::Running)
            .map(|j| j.id)
            .collect();
        ids.sort_unstable();
        ids
    }

    /// A queued or running job.
    pub fn get(&self, id: JobId) -> Option<Arc<Job>> {
        self.shared.state.lock().expect("pool lock").active.get(&id).cloned()
    }

    /// 0-based place in the queue, if queued.
    pub fn queue_position(&self, id: JobId) -> Option<usize> {
        let st = self.shared.state.lock().expect("pool lock");
        st.queue.order(&st.running).iter().position(|j| j.id == id)
    }

    /// Stops a job: a queued one leaves the queue at once (`stopped`); a running one is cancelled
    /// and ends `stopped` within one env step or one gradient step, keeping its model.
    pub fn stop(&self, id: JobId) -> Result<(), PoolError> {
        let mut st = self.shared.state.lock().expect("pool lock");
        if let Some(job) = st.queue.remove(id) {
            st.active.remove(&id);
            job.set_status(JobStatus::Stopped, None, None);
            st.announce_positions();
            drop(st);
            self.shared.announce_end(&job);
            return Ok(());
        }
        match st.active.get(&id) {
            Some(job) => {
                job.cancel.cancel();
                Ok(())
            }
            None => Err(PoolError::NotActive(id)),
        }
    }

    /// Fails every running job with `error` (they stop within a step, as on a stop, and end
    /// `failed`); queued ones wait, as new jobs are refused until the cause has passed.
    pub fn fail_running(&self, error: &str) {
        let st = self.shared.state.lock().expect("pool lock");
        for job in st.active.values().filter(|j| j.status() == JobStatus::Running) {
            job.fail(error);
        }
    }

    /// Ends every job: queued ones become `interrupted` at once; running ones are interrupted
    /// (they checkpoint) and this waits for their threads. Returns the jobs it interrupted in the
    /// order they would go on: the running ones by id, then the queue's in its order.
    pub fn shutdown(&self) -> Vec<JobId> {
        let mut order = Vec::new();
        {
            let mut st = self.shared.state.lock().expect("pool lock");
            st.shutting_down = true;
            let mut running: Vec<JobId> = st
                .active
                .values()
                .filter(|j| j.status() == JobStatus::Running)
                .map(|j| j.id)
                .collect();
            running.sort_unstable();
            order.extend(running);
            let State { queue, running, .. } = &mut *st;
            for job in queue.drain(running) {
                job.set_status(JobStatus::Interrupted, None, None);
                order.push(job.id);
            }
            for job in st.active.values() {
                job.interrupt();
            }
            self.shared.work.notify_all();
        }
        for handle in self.workers.lock().expect("workers lock").drain(..) {
            let _ = handle.join();
        }
        order
    }
}

impl Pool {
    /// Drops the pool's references to jobs that ended during shutdown, so that their event
    /// senders close (the store writer ends when the last one does).
    pub fn forget_jobs(&self) {
        self.shared.state.lock().expect("pool lock").active.clear();
    }
}

fn worker(shared: &Shared) {
    loop {
        let job = {
            let mut st = shared.state.lock().expect("pool lock");
            loop {
                if st.shutting_down {
                    return;
                }
                let capacity = shared.runner.capacity();
                if capacity.is_none_or(|c| st.running.total() < c) {
                    let scripts_may_start =
                        st.running_scripts < script_slots(capacity.unwrap_or(shared.threads).min(shared.threads));
                    let State { queue, running, .. } = &mut *st;
                    let next = queue.pop(running, |job| scripts_may_start || !is_script(job));
                    if let Some(job) = next {
                        st.running.start(&job);
                        st.running_scripts += usize::from(is_script(&job));
                        st.announce_positions();
                        break job;
                    }
                }
                st = shared.work.wait(st).expect("pool lock");
            }
        };
        job.set_status(JobStatus::Running, None, None);
        // A bug in one job must not take the worker (and the queue behind it) down.
        let outcome = catch_unwind(AssertUnwindSafe(|| shared.runner.run(&job))).unwrap_or_else(|_| {
            RunOutcome::Failed("erro interno durante o treino (panic); veja o log do servidor".into())
        });
        let (status, error) = match (outcome, job.failure()) {
            // Failed from outside (a full disk): that is the error, whatever the run said on its way out.
            (RunOutcome::Cancelled | RunOutcome::Failed(_), Some(failure)) => (JobStatus::Failed, Some(failure)),
            (outcome, _) => match outcome {
                RunOutcome::Finished => (JobStatus::Finished, None),
                RunOutcome::Cancelled if job.was_interrupted() => (JobStatus::Interrupted, None),
                RunOutcome::Cancelled => (JobStatus::Stopped, None),
                RunOutcome::Failed(e) => (JobStatus::Failed, Some(e)),
            },
        };
        {
            let mut st = shared.state.lock().expect("pool lock");
            st.active.remove(&job.id);
            st.running_scripts -= usize::from(is_script(&job));
            st.running.end(&job);
            // Whose turn comes next may have changed.
            st.announce_positions();
        }
        job.set_status(status, None, error);
        shared.announce_end(&job);
    }
}
