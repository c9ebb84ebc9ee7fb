//! The worker pool: jobs run on their own threads, queue in order past the pool size, stop
//! promptly keeping their model, respect per-owner limits, stream frames to viewers, and end
//! `interrupted` with a checkpoint when the server shuts down.

use std::sync::Arc;
use std::time::{Duration, Instant};

use reforco::jobs::{Job, JobEvent, JobSpec, JobStatus, Limits, LocalRunner, Pool, PoolError};
use reforco::rl::ppo::{preset, Preset};
use tokio::sync::broadcast::error::TryRecvError;

fn spec(owner: &str, total: u64) -> JobSpec {
    let mut config = preset(Preset::Course, "CartPole-v1");
    config.n_steps = 256;
    config.batch_size = 64;
    config.n_epochs = 2;
    JobSpec {
        owner: owner.into(),
        class: None,
        make_options: Default::default(),
        env_id: "CartPole-v1".into(),
        config,
        total_timesteps: total,
        eval: None,
        start: Default::default(),
    }
}

fn pool(dir: &std::path::Path, workers: usize, limits: Limits) -> Pool {
    Pool::new(
        workers,
        limits,
        Arc::new(LocalRunner {
            data_dir: dir.to_path_buf(),
            checkpoints_per_run: 4,
            disk: Arc::new(reforco::store::Disk::new(dir, Default::default())),
        }),
    )
}

fn wait_for(job: &Job, pred: impl Fn(JobStatus) -> bool) -> JobStatus {
    let start = Instant::now();
    while !pred(job.status()) {
        assert!(
            start.elapsed() < Duration::from_secs(60),
            "job {} stuck in {:?}",
            job.id,
            job.status()
        );
        std::thread::sleep(Duration::from_millis(5));
    }
    job.status()
}

#[test]
fn a_job_runs_to_the_end_and_reports_in_order() {
    let dir = tempfile::tempdir().unwrap();
    let pool = pool(dir.path(), 1, Limits::default());
    let job = pool.submit(Job::new(1, spec("ana", 2048), None)).unwrap();
    let (replayed, mut rx) = job.subscribe();
    assert!(!replayed.is_empty(), "a late joiner gets at least the status");
    assert_eq!(wait_for(&job, |s| !s.is_active()), JobStatus::Finished);
    let mut kinds = Vec::new();
    // The latest status is replayed (queued, or running if a worker was quicker), the rest is live.
    let mut statuses: Vec<JobStatus> = replayed
        .iter()
        .filter_map(|e| match &*e.event {
            JobEvent::Status { status, .. } => Some(*status),
            _ => None,
        })
        .collect();
    loop {
        match rx.try_recv() {
            Ok(e) => {
                if let JobEvent::Status { status, .. } = &*e.event {
                    statuses.push(*status);
                }
                kinds.push(
                    serde_json::to_value(&*e.event).unwrap()["type"]
                        .as_str()
                        .unwrap()
                        .to_string(),
                );
            }
            Err(TryRecvError::Empty) | Err(TryRecvError::Closed) => break,
            Err(TryRecvError::Lagged(_)) => panic!("a reader that keeps up does not lag"),
        }
    }
    statuses.dedup();
    assert!(
        statuses == [JobStatus::Queued, JobStatus::Running, JobStatus::Finished]
            || statuses == [JobStatus::Running, JobStatus::Finished],
        "{statuses:?}"
    );
    assert_eq!(kinds.iter().filter(|k| *k == "progress").count(), 8);
    assert!(kinds.iter().any(|k| k == "episode"));
    assert!(
        kinds.iter().any(|k| k == "frame"),
        "a viewer was subscribed, so frames were played"
    );
    let first_progress = kinds.iter().position(|k| k == "progress").unwrap();
    assert!(
        kinds[..first_progress].iter().any(|k| k == "episode"),
        "episodes come as they finish"
    );
    assert!(dir.path().join("models/job-1.safetensors").exists());
    // A viewer joining after the end gets the whole (bounded) history.
    let (late, _) = job.subscribe();
    assert_eq!(
        late.iter()
            .filter(|e| matches!(*e.event, JobEvent::Progress { .. }))
            .count(),
        8
    );
}

#[test]
fn jobs_queue_past_the_pool_size_and_stop_promptly() {
    let dir = tempfile::tempdir().unwrap();
    let pool = pool(dir.path(), 1, Limits::default());
    let long = 1_000_000;
    let a = pool.submit(Job::new(1, spec("a", long), None)).unwrap();
    let b = pool.submit(Job::new(2, spec("b", long), None)).unwrap();
    let c = pool.submit(Job::new(3, spec("c", long), None)).unwrap();
    wait_for(&a, |s| s == JobStatus::Running);
    assert_eq!(pool.queue_position(2), Some(0));
    assert_eq!(pool.queue_position(3), Some(1));

    // Stopping a queued job takes it out of the queue; the one behind moves up.
    pool.stop(2).unwrap();
    assert_eq!(b.status(), JobStatus::Stopped);
    assert_eq!(pool.queue_position(3), Some(0));

    std::thread::sleep(Duration::from_millis(300));
    let t = Instant::now();
    pool.stop(1).unwrap();
    assert_eq!(wait_for(&a, |s| !s.is_active()), JobStatus::Stopped);
    let latency = t.elapsed();
    // The real figure is measured by the benchmark; this only catches a stop that waits for a rollout.
    assert!(latency < Duration::from_secs(2), "stop took {latency:?}");
    assert!(
        dir.path().join("models/job-1.safetensors").exists(),
        "a stopped job keeps its model"
    );
    wait_for(&c, |s| s == JobStatus::Running);
    pool.stop(3).unwrap();
    wait_for(&c, |s| !s.is_active());
    assert_eq!(pool.stop(3), Err(PoolError::NotActive(3)));
}

#[test]
fn limits_are_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let limits = Limits {
        max_timesteps: 100_000,
        max_active_per_owner: 2,
        ..Limits::default()
    };
    let pool = pool(dir.path(), 1, limits);
    let e = pool.submit(Job::new(1, spec("ana", 200_000), None)).unwrap_err();
    assert_eq!(e.code(), "limit_timesteps");
    assert!(e.to_string().contains("100000"), "{e}");
    pool.submit(Job::new(2, spec("ana", 100_000), None)).unwrap();
    pool.submit(Job::new(3, spec("ana", 100_000), None)).unwrap();
    let e = pool.submit(Job::new(4, spec("ana", 100_000), None)).unwrap_err();
    assert_eq!(e.code(), "limit_owner_jobs");
    pool.submit(Job::new(5, spec("bia", 1000), None))
        .expect("another owner may still submit");
    pool.shutdown();
}

#[test]
fn a_flooded_class_fills_its_own_share_and_a_student_with_nothing_queued_still_gets_in() {
    let dir = tempfile::tempdir().unwrap();
    let limits = Limits {
        max_queued_per_class: 6,
        max_queued: 12,
        ..Limits::default()
    };
    let pool = pool(dir.path(), 1, limits);
    let of = |id, owner: &str, class| {
        let mut spec = spec(owner, 1_000_000);
        spec.class = Some(class);
        Job::new(id, spec, None)
    };
    // The one worker trains a made-up student's job, so everything below waits.
    let long = pool.submit(of(1, "f0", 1)).unwrap();
    wait_for(&long, |s| s == JobStatus::Running);
    // Three made-up students of class 1 queue two jobs each: the class's share.
    let mut id = 10;
    for owner in ["f1", "f2", "f3"] {
        for _ in 0..2 {
            id += 1;
            pool.submit(of(id, owner, 1)).unwrap();
        }
    }
    let e = pool.submit(of(20, "f1", 1)).unwrap_err();
    assert!(
        matches!(
            e,
            PoolError::QueueFull {
                class: true,
                queued: 6,
                ..
            }
        ),
        "{e:?}"
    );
    assert_eq!(e.code(), "queue_full");
    assert!(e.to_string().contains("da sua turma"), "{e}");
    // A student of class 1 with nothing queued or running still queues one job, not two.
    pool.submit(of(21, "real", 1)).unwrap();
    assert!(matches!(
        pool.submit(of(22, "real", 1)),
        Err(PoolError::QueueFull { class: true, .. })
    ));
    // Another class is untouched, and, as class 1 has a job running and it none, its student goes
    // first in the queue.
    let other = pool.submit(of(30, "colega", 2)).unwrap();
    assert_eq!(pool.queue_position(other.id), Some(0));
    pool.submit(of(31, "colega", 2)).unwrap();
    // The whole queue's bound holds for everyone: 12 waiting now.
    for (i, owner) in ["n1", "n2", "n3"].into_iter().enumerate() {
        pool.submit(of(40 + i as i64, owner, 3)).unwrap();
    }
    let e = pool.submit(of(50, "n4", 3)).unwrap_err();
    assert!(
        matches!(
            e,
            PoolError::QueueFull {
                class: false,
                queued: 12,
                ..
            }
        ),
        "{e:?}"
    );
    assert!(e.to_string().contains("do servidor"), "{e}");
    pool.shutdown();
}

#[test]
fn a_viewer_that_never_reads_does_not_hold_the_job_back() {
    let dir = tempfile::tempdir().unwrap();
    let pool = pool(dir.path(), 1, Limits::default());
    let job = pool.submit(Job::new(1, spec("ana", 20_480), None)).unwrap();
    let (_history, _never_read) = job.subscribe();
    assert_eq!(wait_for(&job, |s| !s.is_active()), JobStatus::Finished);
}

#[test]
fn shutdown_interrupts_running_jobs_with_a_checkpoint_to_resume_from() {
    let dir = tempfile::tempdir().unwrap();
    let pool = pool(dir.path(), 1, Limits::default());
    let job = pool.submit(Job::new(7, spec("ana", 1_000_000), None)).unwrap();
    let queued = pool.submit(Job::new(8, spec("bia", 1000), None)).unwrap();
    wait_for(&job, |s| s == JobStatus::Running);
    std::thread::sleep(Duration::from_millis(300));
    pool.shutdown();
    assert_eq!(job.status(), JobStatus::Interrupted);
    assert_eq!(queued.status(), JobStatus::Interrupted);
    let ckpts: Vec<_> = std::fs::read_dir(dir.path().join("checkpoints/job-7"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    assert_eq!(ckpts.len(), 1);
    let (resumed, total) = reforco::rl::ppo::Ppo::from_checkpoint(&ckpts[0]).unwrap();
    assert_eq!(total, 1_000_000);
    assert!(resumed.num_timesteps > 0);
    assert!(matches!(
        pool.submit(Job::new(9, spec("c", 10), None)),
        Err(PoolError::ShuttingDown)
    ));
}
