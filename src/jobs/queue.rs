//! The waiting jobs and the order they start in: fair between owners, first come first served
//! within one owner's jobs.
//!
//! A free worker takes the oldest waiting job of the owner who has the fewest jobs running; among
//! owners with equally few, the one served least recently (or never). So one student
//! who queues four jobs gets one worker while a classmate who queues one is still waiting, and a
//! class shares the workers one job per student at a time, in turn, whatever order they asked in.

use std::collections::{HashMap, VecDeque};
use std::sync::Arc;

use super::job::{Job, JobId};

#[derive(Default)]
pub struct FairQueue {
    /// Each owner's waiting jobs, oldest first, with the tick each was queued at.
    waiting: HashMap<String, VecDeque<(u64, Arc<Job>)>>,
    /// The tick each owner last had a job started at (owners never served are absent).
    last_served: HashMap<String, u64>,
    /// Counts pushes and starts: it orders who came and who was served when.
    clock: u64,
    len: usize,
}

/// Who goes first: fewest running, then served least recently (never is earliest), then queued earliest.
type Priority = (usize, u64, u64);

impl FairQueue {
    pub fn len(&self) -> usize {
        self.len
    }

    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Adds `job` behind its owner's other waiting jobs.
    pub fn push(&mut self, job: Arc<Job>) {
        self.clock += 1;
        let owner = job.spec.owner.clone();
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
        Some(job)
    }

    /// The job a free worker starts now, given how many jobs each owner has running, among the
    /// owners whose next job `may_start`.
    pub fn pop(&mut self, running: impl Fn(&str) -> usize, may_start: impl Fn(&Job) -> bool) -> Option<Arc<Job>> {
        let owner = self
            .waiting
            .iter()
            .filter(|(_, jobs)| may_start(&jobs[0].1))
            .min_by_key(|(owner, jobs)| self.priority(owner, running(owner), &self.last_served, jobs[0].0))?
            .0
            .clone();
        let jobs = self.waiting.get_mut(&owner)?;
        let (_, job) = jobs.pop_front()?;
        if jobs.is_empty() {
            self.waiting.remove(&owner);
        }
        self.len -= 1;
        self.clock += 1;
        self.last_served.insert(owner, self.clock);
        Some(job)
    }

    /// Every waiting job in the order it would start if no running job ended meanwhile: the place
    /// each is told it has in the queue.
    pub fn order(&self, running: impl Fn(&str) -> usize) -> Vec<Arc<Job>> {
        let mut counts: HashMap<&str, usize> = self.waiting.keys().map(|o| (o.as_str(), running(o))).collect();
        let mut served = self.last_served.clone();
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
                    self.priority(o, counts[o], &served, jobs[next[o]].0)
                });
            let Some((owner, jobs)) = best else { break };
            let o = owner.as_str();
            order.push(jobs[next[o]].1.clone());
            *next.get_mut(o).expect("every owner has a cursor") += 1;
            *counts.get_mut(o).expect("every owner has a count") += 1;
            clock += 1;
            served.insert(owner.clone(), clock);
        }
        order
    }

    /// Empties the queue, in start order.
    pub fn drain(&mut self, running: impl Fn(&str) -> usize) -> Vec<Arc<Job>> {
        let order = self.order(running);
        self.waiting.clear();
        self.len = 0;
        order
    }

    fn priority(&self, owner: &str, running: usize, served: &HashMap<String, u64>, queued_at: u64) -> Priority {
        (running, served.get(owner).copied().unwrap_or(0), queued_at)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::jobs::JobSpec;
    use crate::rl::ppo::PpoConfig;

    fn job(id: JobId, owner: &str) -> Arc<Job> {
        let spec = JobSpec {
            owner: owner.into(),
            env_id: "CartPole-v1".into(),
            make_options: Default::default(),
            config: PpoConfig::default(),
            total_timesteps: 1,
            eval: None,
            start: Default::default(),
        };
        Arc::new(Job::new(id, spec, None))
    }

    fn ids(jobs: &[Arc<Job>]) -> Vec<JobId> {
        jobs.iter().map(|j| j.id).collect()
    }

    #[test]
    fn owners_take_turns_and_each_keeps_its_own_order() {
        let mut q = FairQueue::default();
        for (id, owner) in [(1, "ana"), (2, "ana"), (3, "ana"), (4, "bia"), (5, "caio"), (6, "bia")] {
            q.push(job(id, owner));
        }
        let none = |_: &str| 0;
        assert_eq!(ids(&q.order(none)), [1, 4, 5, 2, 6, 3]);
        let mut popped = Vec::new();
        while let Some(j) = q.pop(none, |_| true) {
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
        let running = |o: &str| if o == "ana" { 2 } else { 0 };
        assert_eq!(ids(&q.order(running)), [2, 1]);
        assert_eq!(q.pop(running, |_| true).unwrap().id, 2);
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
        assert_eq!(ids(&q.drain(|_| 0)), [1, 3]);
        assert!(q.is_empty() && q.waiting.is_empty());
    }

    #[test]
    fn someone_who_arrives_after_a_start_goes_before_the_owner_just_served() {
        let mut q = FairQueue::default();
        q.push(job(1, "ana"));
        q.push(job(2, "ana"));
        assert_eq!(q.pop(|_| 0, |_| true).unwrap().id, 1);
        q.push(job(3, "bia"));
        // Ana's first job has already ended: both have none running, and Ana was served last.
        assert_eq!(ids(&q.order(|_| 0)), [3, 2]);
        assert_eq!(q.pop(|_| 0, |_| true).unwrap().id, 3);
    }
}
