//! The waiting jobs and the order they start in: fair between classes, then between the owners of a
//! class, first come first served within one owner's jobs.
//!
//! A free worker takes a job of the class that has the fewest jobs running (among classes with
//! equally few, the one served least recently, or never); within that class, the oldest waiting job
//! of the owner who has the fewest jobs running, and among owners with equally few, the one served
//! least recently (or never). So one student who queues four jobs gets one worker while a classmate
//! who queues one is still waiting; a class shares the workers one job per student at a time, in
//! turn, whatever order they asked in; and a class flooded with made-up students takes no more of
//! the workers than any other class that has jobs waiting.

use std::collections::{HashMap, VecDeque};
use std::sync::Arc;

use super::job::{Job, JobId};

/// The class a job's owner belongs to (`None`: an owner of no class, such as the CLI's).
pub type ClassKey = Option<i64>;

/// Jobs running now, per owner and per class (those with none are absent).
#[derive(Default)]
pub struct Running {
    owners: HashMap<String, usize>,
    classes: HashMap<ClassKey, usize>,
}

impl Running {
    pub fn of_owner(&self, owner: &str) -> usize {
        self.owners.get(owner).copied().unwrap_or(0)
    }

    pub fn of_class(&self, class: ClassKey) -> usize {
        self.classes.get(&class).copied().unwrap_or(0)
    }

    pub fn total(&self) -> usize {
        self.owners.values().sum()
    }

    pub fn start(&mut self, job: &Job) {
        *self.owners.entry(job.spec.owner.clone()).or_default() += 1;
        *self.classes.entry(job.spec.class).or_default() += 1;
    }

    pub fn end(&mut self, job: &Job) {
        decrement(&mut self.owners, &job.spec.owner);
        decrement(&mut self.classes, &job.spec.class);
    }
}

fn decrement<K: std::hash::Hash + Eq + Clone>(counts: &mut HashMap<K, usize>, key: &K) {
    if let Some(n) = counts.get_mut(key) {
        *n -= 1;
        if *n == 0 {
            counts.remove(key);
        }
    }
}

#[derive(Default)]
pub struct FairQueue {
    /// Each owner's waiting jobs, oldest first, with the tick each was queued at.
    waiting: HashMap<String, VecDeque<(u64, Arc<Job>)>>,
    /// The tick each owner last had a job started at (owners never served are absent).
    last_served: HashMap<String, u64>,
    /// The tick each class last had a job started at (classes never served are absent).
    class_served: HashMap<ClassKey, u64>,
    /// Waiting jobs per class (classes with none are absent).
    class_len: HashMap<ClassKey, usize>,
    /// Counts pushes and starts: it orders who came and who was served when.
    clock: u64,
    len: usize,
}

/// Who goes first: the class with fewest running, then the class served least recently (never is
/// earliest), then the owner with fewest running, then the owner served least recently, then the
/// job queued earliest.
type Priority = (usize, u64, usize, u64, u64);

/// What [`FairQueue::order`] plays forward: counts and ticks as if the jobs ahead had started.
struct Turns<'a> {
    owners: HashMap<&'a str, usize>,
    classes: HashMap<ClassKey, usize>,
    owner_served: HashMap<String, u64>,
    class_served: HashMap<ClassKey, u64>,
}

impl FairQueue {
    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Waiting jobs of `class`.
    pub fn len_of_class(&self, class: ClassKey) -> usize {
        self.class_len.get(&class).copied().unwrap_or(0)
    }

    /// Adds `job` behind its owner's other waiting jobs.
    pub fn push(&mut self, job: Arc<Job>) {
        self.clock += 1;
        let owner = job.spec.owner.clone();
        *self.class_len.entry(job.spec.class).or_default() += 1;
        self.waiting.entry(owner).or_default().push_back((self.clock, job));
        self.len += 1;
    }

    /// Takes job `id` out of the queue, if it waits there.
    pub fn remove(&mut self, id: JobId) -> Option<Arc<Job>> {
        let (owner, i) = self
            .waiting
            .iter()
            .find_map(|(owner, jobs)| jobs.iter().position(|(_, j)| j.id == id).map(|i| (owner.clone(), i)))?;
        let jobs = self.waiting.get_mut(&owner)?;
        let (_, job) = jobs.remove(i)?;
        if jobs.is_empty() {
            self.waiting.remove(&owner);
        }
        self.len -= 1;
        decrement(&mut self.class_len, &job.spec.class);
        Some(job)
    }

    /// The job a free worker starts now, given the jobs `running`, among the owners whose next
    /// job `may_start`.
    pub fn pop(&mut self, running: &Running, may_start: impl Fn(&Job) -> bool) -> Option<Arc<Job>> {
        let owner = self
            .waiting
            .iter()
            .filter(|(_, jobs)| may_start(&jobs[0].1))
            .min_by_key(|(owner, jobs)| {
                let class = jobs[0].1.spec.class;
                priority(
                    (running.of_class(class), self.class_served.get(&class)),
                    (running.of_owner(owner), self.last_served.get(owner.as_str())),
                    jobs[0].0,
                )
            })?
            .0
            .clone();
        let jobs = self.waiting.get_mut(&owner)?;
        let (_, job) = jobs.pop_front()?;
        if jobs.is_empty() {
            self.waiting.remove(&owner);
        }
        self.len -= 1;
        decrement(&mut self.class_len, &job.spec.class);
        self.clock += 1;
        self.last_served.insert(owner, self.clock);
        self.class_served.insert(job.spec.class, self.clock);
        Some(job)
    }

    /// Every waiting job in the order it would start if no running job ended meanwhile: the place
    /// each is told it has in the queue.
    pub fn order(&self, running: &Running) -> Vec<Arc<Job>> {
        let mut turns = Turns {
            owners: self.waiting.keys().map(|o| (o.as_str(), running.of_owner(o))).collect(),
            classes: self.class_len.keys().map(|c| (*c, running.of_class(*c))).collect(),
            owner_served: self.last_served.clone(),
            class_served: self.class_served.clone(),
        };
        let mut next: HashMap<&str, usize> = self.waiting.keys().map(|o| (o.as_str(), 0)).collect();
        let mut clock = self.clock;
        let mut order = Vec::with_capacity(self.len);
        loop {
            let best = self
                .waiting
                .iter()
                .filter(|(owner, jobs)| next[owner.as_str()] < jobs.len())
                .min_by_key(|(owner, jobs)| {
                    let o = owner.as_str();
                    let (queued_at, job) = &jobs[next[o]];
                    let class = job.spec.class;
                    priority(
                        (turns.classes[&class], turns.class_served.get(&class)),
                        (turns.owners[o], turns.owner_served.get(o)),
                        *queued_at,
                    )
                });
            let Some((owner, jobs)) = best else { break };
            let o = owner.as_str();
            let job = &jobs[next[o]].1;
            order.push(job.clone());
            *next.get_mut(o).expect("every owner has a cursor") += 1;
            *turns.owners.get_mut(o).expect("every owner has a count") += 1;
            *turns.classes.get_mut(&job.spec.class).expect("every class has a count") += 1;
            clock += 1;
            turns.owner_served.insert(owner.clone(), clock);
            turns.class_served.insert(job.spec.class, clock);
        }
        order
    }

    /// Empties the queue, in start order.
    pub fn drain(&mut self, running: &Running) -> Vec<Arc<Job>> {
        let order = self.order(running);
        self.waiting.clear();
        self.class_len.clear();
        self.len = 0;
        order
    }
}

/// The priority of a job from its class's and its owner's `(running, last served)` and the tick it
/// was queued at.
fn priority(class: (usize, Option<&u64>), owner: (usize, Option<&u64>), queued_at: u64) -> Priority {
    let served = |s: Option<&u64>| s.copied().unwrap_or(0);
    (class.0, served(class.1), owner.0, served(owner.1), queued_at)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::jobs::JobSpec;
    use crate::rl::ppo::PpoConfig;

    fn job_of(id: JobId, owner: &str, class: ClassKey) -> Arc<Job> {
        let spec = JobSpec {
            owner: owner.into(),
            class,
            env_id: "CartPole-v1".into(),
            make_options: Default::default(),
            config: PpoConfig::default(),
            total_timesteps: 1,
            eval: None,
            start: Default::default(),
        };
        Arc::new(Job::new(id, spec, None))
    }

    fn job(id: JobId, owner: &str) -> Arc<Job> {
        job_of(id, owner, None)
    }

    fn ids(jobs: &[Arc<Job>]) -> Vec<JobId> {
        jobs.iter().map(|j| j.id).collect()
    }

    fn running(jobs: &[Arc<Job>]) -> Running {
        let mut r = Running::default();
        jobs.iter().for_each(|j| r.start(j));
        r
    }

    #[test]
    fn owners_take_turns_and_each_keeps_its_own_order() {
        let mut q = FairQueue::default();
        for (id, owner) in [(1, "ana"), (2, "ana"), (3, "ana"), (4, "bia"), (5, "caio"), (6, "bia")] {
            q.push(job(id, owner));
        }
        let none = Running::default();
        assert_eq!(ids(&q.order(&none)), [1, 4, 5, 2, 6, 3]);
        let mut popped = Vec::new();
        while let Some(j) = q.pop(&none, |_| true) {
            popped.push(j.id);
        }
        assert_eq!(popped, [1, 4, 5, 2, 6, 3], "the order announced is the order served");
        assert!(q.is_empty());
    }

    #[test]
    fn the_owner_with_fewer_running_jobs_goes_first() {
        let mut q = FairQueue::default();
        q.push(job(1, "ana"));
        q.push(job(2, "bia"));
        // Ana already trains two jobs, Bia none: Bia's starts first though Ana asked first.
        let r = running(&[job(10, "ana"), job(11, "ana")]);
        assert_eq!(ids(&q.order(&r)), [2, 1]);
        assert_eq!(q.pop(&r, |_| true).unwrap().id, 2);
    }

    #[test]
    fn a_class_with_jobs_running_waits_for_a_class_with_none() {
        let mut q = FairQueue::default();
        // A flooded class: a hundred made-up students, one job each, all before the real one.
        for id in 1..=100 {
            q.push(job_of(id, &format!("falso{id}"), Some(1)));
        }
        q.push(job_of(200, "real", Some(2)));
        q.push(job_of(201, "colega", Some(2)));
        let r = running(&[job_of(300, "falso300", Some(1)), job_of(301, "falso301", Some(1))]);
        let order = ids(&q.order(&r));
        // Class 2 has none running and class 1 two: both of class 2's go first, then the flood's.
        assert_eq!(order[..3], [200, 201, 1]);
        assert_eq!(q.len_of_class(Some(1)), 100);
        assert_eq!(q.pop(&r, |_| true).unwrap().id, 200);
        assert_eq!(q.len_of_class(Some(2)), 1);
    }

    #[test]
    fn a_removed_job_leaves_no_gap_and_no_turn() {
        let mut q = FairQueue::default();
        q.push(job(1, "ana"));
        q.push(job(2, "bia"));
        q.push(job(3, "ana"));
        assert_eq!(q.remove(2).unwrap().id, 2);
        assert!(q.remove(2).is_none());
        assert_eq!(q.len(), 2);
        assert_eq!(q.len_of_class(None), 2);
        assert_eq!(ids(&q.drain(&Running::default())), [1, 3]);
        assert!(q.is_empty() && q.waiting.is_empty() && q.class_len.is_empty());
    }

    #[test]
    fn someone_who_arrives_after_a_start_goes_before_the_owner_just_served() {
        let mut q = FairQueue::default();
        q.push(job(1, "ana"));
        q.push(job(2, "ana"));
        let none = Running::default();
        assert_eq!(q.pop(&none, |_| true).unwrap().id, 1);
        q.push(job(3, "bia"));
        // Ana's first job has already ended: both have none running, and Ana was served last.
        assert_eq!(ids(&q.order(&none)), [3, 2]);
        assert_eq!(q.pop(&none, |_| true).unwrap().id, 3);
    }
}
