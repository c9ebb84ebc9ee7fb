//! Black-box tests of the persistence layer: `reforco::store` on a temporary data dir.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::{Arc, Barrier};
use std::time::{Duration, Instant};

use reforco::rl::logger::ProgressRecord;
use reforco::rl::ppo::{preset, Preset};
use reforco::store::{
    EpisodeRow, FileKind, JobFilter, JobStatus, NewEvaluation, NewJob, NewProgress, Store, StoreError, DB_FILE,
    SCHEMA_VERSION,
};
use serde_json::json;

fn new_job(owner: &str) -> NewJob {
    let mut hyperparameters = preset(Preset::Tuned, "CartPole-v1");
    hyperparameters.seed = 7;
    NewJob {
        owner: owner.to_string(),
        env_id: "CartPole-v1".to_string(),
        preset: Some("tuned".to_string()),
        hyperparameters,
        total_timesteps: 100_000,
        widget: None,
        evaluation: None,
    }
}

fn record(iteration: u64, steps: u64) -> ProgressRecord {
    let mut r = ProgressRecord::default();
    r.set("time/iterations", iteration as f64);
    r.set("time/total_timesteps", steps as f64);
    r.set("rollout/ep_rew_mean", 10.0 + iteration as f64);
    r.set("train/approx_kl", 0.01);
    r
}

fn episode(steps: u64, ep_return: f64) -> EpisodeRow {
    EpisodeRow {
        num_timesteps: steps,
        env_index: 0,
        ep_return,
        length: 20,
        is_success: None,
        truncated: false,
    }
}

fn write_file(path: &Path, bytes: &[u8]) {
    std::fs::create_dir_all(path.parent().unwrap()).unwrap();
    std::fs::write(path, bytes).unwrap();
}

/// A job moved to `running`.
fn running_job(store: &Store, owner: &str) -> i64 {
    let job = store.create_job(&new_job(owner)).unwrap();
    store.set_status(job.id, JobStatus::Running, None).unwrap();
    job.id
}

#[test]
fn a_fresh_data_dir_gets_its_folders_and_schema() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("nested").join("data");
    let store = Store::open(&dir).unwrap();
    assert!(dir.join(DB_FILE).is_file());
    assert!(dir.join("models").is_dir());
    assert!(dir.join("checkpoints").is_dir());
    assert_eq!(store.schema_version().unwrap(), SCHEMA_VERSION);
    const { assert!(SCHEMA_VERSION >= 1) };
    assert_eq!(store.data_dir(), std::fs::canonicalize(&dir).unwrap());
}

#[test]
fn wal_is_on_and_persists_in_the_file() {
    let tmp = tempfile::tempdir().unwrap();
    let store = Store::open(tmp.path()).unwrap();
    assert_eq!(store.journal_mode().unwrap(), "wal");
    // WAL is a property of the database file: a plain connection sees it too, and foreign keys are enforced
    // by the store's own connection (a job for a missing job id is refused, see below).
    let raw = rusqlite::Connection::open(tmp.path().join(DB_FILE)).unwrap();
    let mode: String = raw.query_row("PRAGMA journal_mode", [], |r| r.get(0)).unwrap();
    assert_eq!(mode, "wal");
    let version: u32 = raw.query_row("PRAGMA user_version", [], |r| r.get(0)).unwrap();
    assert_eq!(version, SCHEMA_VERSION);
    let err = store.append_episodes(12345, &[episode(10, 1.0)]).unwrap_err();
    assert!(matches!(err, StoreError::JobNotFound(12345)), "{err}");
}

#[test]
fn reopening_an_existing_data_dir_is_idempotent() {
    let tmp = tempfile::tempdir().unwrap();
    let id = {
        let store = Store::open(tmp.path()).unwrap();
        let job = store.create_job(&new_job("ana")).unwrap();
        store.append_progress(job.id, 1, 256, &record(1, 256)).unwrap();
        job.id
    };
    for _ in 0..3 {
        let store = Store::open(tmp.path()).unwrap();
        assert_eq!(store.schema_version().unwrap(), SCHEMA_VERSION);
        let job = store.get_job(id).unwrap();
        assert_eq!(job.owner, "ana");
        assert_eq!(job.num_timesteps, 256);
        assert_eq!(store.list_jobs(&JobFilter::default()).unwrap().len(), 1);
    }
    // Two stores open on the same dir at once.
    let a = Store::open(tmp.path()).unwrap();
    let b = Store::open(tmp.path()).unwrap();
    assert_eq!(a.get_job(id).unwrap(), b.get_job(id).unwrap());
}

#[test]
fn a_job_row_keeps_what_it_was_created_with() {
    let tmp = tempfile::tempdir().unwrap();
    let store = Store::open(tmp.path()).unwrap();
    let new = new_job("ana");
    let job = store.create_job(&new).unwrap();
    assert_eq!(job.status, JobStatus::Queued);
    assert_eq!(job.hyperparameters, new.hyperparameters);
    assert_eq!(job.seed, 7);
    assert_eq!(job.n_envs, 8);
    assert_eq!(job.total_timesteps, 100_000);
    assert_eq!(job.preset.as_deref(), Some("tuned"));
    assert_eq!(
        (job.started_ms, job.finished_ms, job.error.as_deref()),
        (None, None, None)
    );
    assert_eq!(job.num_timesteps, 0);
    assert!(job.created_ms > 1_600_000_000_000, "unix ms: {}", job.created_ms);
    assert_eq!(store.get_job(job.id).unwrap(), job);

    // A seed past i64::MAX survives the INTEGER column.
    let mut big = new_job("ana");
    big.hyperparameters.seed = u64::MAX - 1;
    big.preset = None;
    let job = store.create_job(&big).unwrap();
    assert_eq!(store.get_job(job.id).unwrap().seed, u64::MAX - 1);
    assert_eq!(store.get_job(job.id).unwrap().preset, None);

    let err = store.get_job(999).unwrap_err();
    assert_eq!(err.to_string(), "o treino 999 não existe");
}

#[test]
fn job_lifecycle_and_refused_transitions() {
    let tmp = tempfile::tempdir().unwrap();
    let store = Store::open(tmp.path()).unwrap();
    let id = store.create_job(&new_job("ana")).unwrap().id;

    let err = store.set_status(id, JobStatus::Finished, None).unwrap_err();
    assert!(matches!(
        err,
        StoreError::InvalidTransition {
            from: JobStatus::Queued,
            to: JobStatus::Finished,
            ..
        }
    ));

    let job = store.set_status(id, JobStatus::Running, None).unwrap();
    assert_eq!(job.status, JobStatus::Running);
    let started = job.started_ms.expect("started_ms set");
    assert_eq!(job.finished_ms, None);

    let job = store.set_status(id, JobStatus::Stopped, None).unwrap();
    assert!(job.finished_ms.is_some());
    // Resume: stopped → queued → running keeps the first start time.
    let job = store.set_status(id, JobStatus::Queued, None).unwrap();
    assert_eq!(job.finished_ms, None);
    let job = store.set_status(id, JobStatus::Running, None).unwrap();
    assert_eq!(job.started_ms, Some(started));
    let job = store
        .set_status(id, JobStatus::Interrupted, Some("servidor desligado"))
        .unwrap();
    assert_eq!(job.error.as_deref(), Some("servidor desligado"));
    store.set_status(id, JobStatus::Queued, None).unwrap();
    let job = store.set_status(id, JobStatus::Running, None).unwrap();
    assert_eq!(job.error, None, "the error is replaced");
    let job = store.set_status(id, JobStatus::Finished, None).unwrap();
    assert_eq!(job.status, JobStatus::Finished);
    assert!(job.finished_ms.unwrap() >= started);

    // Finished is final; setting it again is a no-op.
    for to in JobStatus::ALL.into_iter().filter(|&s| s != JobStatus::Finished) {
        assert!(store.set_status(id, to, None).is_err(), "finished → {to}");
    }
    assert_eq!(store.set_status(id, JobStatus::Finished, None).unwrap(), job);
    let err = store.set_status(id, JobStatus::Running, None).unwrap_err();
    assert!(matches!(
        err,
        StoreError::InvalidTransition {
            from: JobStatus::Finished,
            to: JobStatus::Running,
            ..
        }
    ));
    let msg = err.to_string();
    assert!(msg.contains("'finished'") && msg.contains("'running'"), "{msg}");
    assert_eq!(
        store.get_job(id).unwrap().status,
        JobStatus::Finished,
        "a refused change changes nothing"
    );

    // Failed is final too, and keeps its error.
    let id2 = running_job(&store, "ana");
    let job = store.set_status(id2, JobStatus::Failed, Some("NaN na perda")).unwrap();
    assert_eq!(job.error.as_deref(), Some("NaN na perda"));
    let err = store.set_status(id2, JobStatus::Queued, None).unwrap_err();
    assert!(err.to_string().contains("nada mais muda"), "{err}");

    assert!(matches!(
        store.set_status(999, JobStatus::Running, None),
        Err(StoreError::JobNotFound(999))
    ));

    // A queued job's repeated status (a new queue position) changes nothing; at shut-down it may become
    // interrupted without having run.
    let id3 = store.create_job(&new_job("ana")).unwrap().id;
    let queued = store.get_job(id3).unwrap();
    assert_eq!(store.set_status(id3, JobStatus::Queued, None).unwrap(), queued);
    let job = store.set_status(id3, JobStatus::Interrupted, None).unwrap();
    assert_eq!((job.status, job.started_ms), (JobStatus::Interrupted, None));
    assert_eq!(
        store.set_status(id3, JobStatus::Queued, None).unwrap().status,
        JobStatus::Queued
    );
}

#[test]
fn jobs_are_listed_newest_first_and_counted_per_owner() {
    let tmp = tempfile::tempdir().unwrap();
    let store = Store::open(tmp.path()).unwrap();
    let a1 = store.create_job(&new_job("ana")).unwrap().id;
    let b1 = store.create_job(&new_job("bia")).unwrap().id;
    let a2 = running_job(&store, "ana");
    let a3 = running_job(&store, "ana");
    store.set_status(a3, JobStatus::Finished, None).unwrap();

    let ids = |jobs: Vec<reforco::store::Job>| jobs.into_iter().map(|j| j.id).collect::<Vec<_>>();
    let list = |f: JobFilter| ids(store.list_jobs(&f).unwrap());
    assert_eq!(list(JobFilter::default()), vec![a3, a2, b1, a1]);
    assert_eq!(list(JobFilter::owner("ana")), vec![a3, a2, a1]);
    assert_eq!(list(JobFilter::owner("ninguém")), Vec::<i64>::new());
    // Filters combine, and pages go on from `before`.
    let page = |before, limit| JobFilter {
        before,
        limit,
        ..JobFilter::default()
    };
    assert_eq!(list(page(None, 2)), vec![a3, a2]);
    assert_eq!(list(page(Some(a2), 2)), vec![b1, a1]);
    assert_eq!(list(page(Some(a1), 2)), Vec::<i64>::new());
    let with_status = |statuses: Vec<JobStatus>| JobFilter {
        owner: Some("ana".into()),
        statuses,
        ..JobFilter::default()
    };
    assert_eq!(list(with_status(vec![JobStatus::Running])), vec![a2]);
    assert_eq!(
        list(with_status(vec![JobStatus::Running, JobStatus::Queued])),
        vec![a2, a1]
    );
    assert_eq!(
        list(JobFilter {
            env_id: Some("ReachGoal-v1".into()),
            ..JobFilter::default()
        }),
        Vec::<i64>::new()
    );
    let from = store
        .create_job(&NewJob {
            widget: Some("02-x/curso".into()),
            evaluation: None,
            ..new_job("ana")
        })
        .unwrap()
        .id;
    let widget = |owner: &str| JobFilter {
        owner: Some(owner.into()),
        widget: Some("02-x/curso".into()),
        ..JobFilter::default()
    };
    assert_eq!(list(widget("ana")), vec![from]);
    assert_eq!(list(widget("bia")), Vec::<i64>::new());
    assert_eq!(store.get_job(from).unwrap().widget.as_deref(), Some("02-x/curso"));
    store.set_status(from, JobStatus::Stopped, None).unwrap();
    assert_eq!(ids(store.jobs_with_status(JobStatus::Queued).unwrap()), vec![a1, b1]);

    assert_eq!(store.count_active_by_owner("ana").unwrap(), 2);
    assert_eq!(store.count_active_by_owner("bia").unwrap(), 1);
    assert_eq!(store.count_active_by_owner("ninguém").unwrap(), 0);
    store.set_status(a1, JobStatus::Stopped, None).unwrap();
    assert_eq!(store.count_active_by_owner("ana").unwrap(), 1);
}

#[test]
fn crash_recovery_after_a_store_is_dropped_uncleanly() {
    let tmp = tempfile::tempdir().unwrap();
    let (r1, r2, done) = {
        let store = Store::open(tmp.path()).unwrap();
        let r1 = running_job(&store, "ana");
        let r2 = running_job(&store, "bia");
        let done = running_job(&store, "ana");
        store.append_progress(r1, 1, 256, &record(1, 256)).unwrap();
        store.set_status(done, JobStatus::Finished, None).unwrap();
        // No destructor: the connection is never closed, the WAL never checkpointed.
        std::mem::forget(store);
        (r1, r2, done)
    };
    let store = Store::open(tmp.path()).unwrap();
    assert_eq!(store.mark_running_as_interrupted().unwrap(), vec![r1, r2]);
    for id in [r1, r2] {
        let job = store.get_job(id).unwrap();
        assert_eq!(job.status, JobStatus::Interrupted);
        assert!(job.finished_ms.is_some());
        assert!(job.error.as_deref().unwrap().contains("retome"), "{:?}", job.error);
    }
    assert_eq!(store.get_job(done).unwrap().status, JobStatus::Finished);
    assert_eq!(
        store.mark_running_as_interrupted().unwrap(),
        Vec::<i64>::new(),
        "nothing left running"
    );
    // And it resumes.
    assert_eq!(
        store.set_status(r1, JobStatus::Queued, None).unwrap().status,
        JobStatus::Queued
    );
}

const CRASH_DIR_VAR: &str = "REFORCO_STORE_TEST_CRASH_DIR";

/// The child half of `crash_recovery_after_kill_9`: writes until it is killed. Without the variable it
/// does nothing (and passes).
#[test]
fn crash_child_writes_until_killed() {
    let Ok(dir) = std::env::var(CRASH_DIR_VAR) else { return };
    let dir = PathBuf::from(dir);
    let store = Store::open(&dir).unwrap();
    let done = running_job(&store, "ana");
    for i in 1..=5 {
        store.append_progress(done, i, i * 256, &record(i, i * 256)).unwrap();
    }
    store
        .append_episodes(done, &[episode(256, 9.0), episode(512, 12.0)])
        .unwrap();
    store.set_status(done, JobStatus::Finished, None).unwrap();
    let a = running_job(&store, "ana");
    let b = running_job(&store, "bia");
    std::fs::write(dir.join("ready"), format!("{done} {a} {b}")).unwrap();
    let mut i = 1;
    loop {
        store.append_progress(a, i, i * 256, &record(i, i * 256)).unwrap();
        store.append_episodes(b, &vec![episode(i * 256, 1.0); 16]).unwrap();
        i += 1;
    }
}

#[test]
fn crash_recovery_after_kill_9() {
    let tmp = tempfile::tempdir().unwrap();
    let mut child = Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "crash_child_writes_until_killed",
            "--nocapture",
            "--test-threads=1",
        ])
        .env(CRASH_DIR_VAR, tmp.path())
        .stdout(std::process::Stdio::null())
        .spawn()
        .unwrap();
    let ready = tmp.path().join("ready");
    let start = Instant::now();
    while !ready.exists() {
        assert!(start.elapsed() < Duration::from_secs(60), "the child never got ready");
        assert!(child.try_wait().unwrap().is_none(), "the child exited early");
        std::thread::sleep(Duration::from_millis(10));
    }
    std::thread::sleep(Duration::from_millis(300)); // let it write for a while, then kill it mid-write
    child.kill().unwrap(); // SIGKILL
    assert!(!child.wait().unwrap().success());
    let ids: Vec<i64> = std::fs::read_to_string(&ready)
        .unwrap()
        .split(' ')
        .map(|s| s.parse().unwrap())
        .collect();
    let (done, a, b) = (ids[0], ids[1], ids[2]);

    let store = Store::open(tmp.path()).unwrap();
    let raw = rusqlite::Connection::open(tmp.path().join(DB_FILE)).unwrap();
    let check: String = raw.query_row("PRAGMA integrity_check", [], |r| r.get(0)).unwrap();
    assert_eq!(check, "ok");
    assert_eq!(store.mark_running_as_interrupted().unwrap(), vec![a, b]);
    let finished = store.get_job(done).unwrap();
    assert_eq!(finished.status, JobStatus::Finished);
    assert_eq!(finished.num_timesteps, 5 * 256);
    assert_eq!(store.metrics_counts(done).unwrap(), (5, 2));
    let progress = store.progress_since(a, 0, 100_000).unwrap();
    assert!(!progress.is_empty());
    // What was committed is whole: iterations 1..=n without a gap, and the job's progress matches.
    for (k, p) in progress.iter().enumerate() {
        assert_eq!(p.iteration, k as u64 + 1);
    }
    assert_eq!(
        store.get_job(a).unwrap().num_timesteps,
        progress.last().unwrap().num_timesteps
    );
    assert_eq!(
        store.metrics_counts(b).unwrap().1 % 16,
        0,
        "episodes are appended a batch at a time"
    );
}

#[test]
fn progress_and_episodes_page_forward() {
    let tmp = tempfile::tempdir().unwrap();
    let store = Store::open(tmp.path()).unwrap();
    let id = running_job(&store, "ana");
    let other = running_job(&store, "bia");
    let batch: Vec<NewProgress> = (1..=10).map(|i| NewProgress::from_record(record(i, i * 256))).collect();
    assert_eq!((batch[2].iteration, batch[2].num_timesteps), (3, 768));
    store.append_progress_batch(id, &batch).unwrap();
    store.append_progress(other, 1, 256, &record(1, 256)).unwrap();
    assert_eq!(store.get_job(id).unwrap().num_timesteps, 2560);

    let first = store.progress_since(id, 0, 4).unwrap();
    assert_eq!(first.iter().map(|p| p.iteration).collect::<Vec<_>>(), vec![1, 2, 3, 4]);
    assert_eq!(first[0].record, record(1, 256));
    let next = store.progress_since(id, first.last().unwrap().iteration, 4).unwrap();
    assert_eq!(next.iter().map(|p| p.iteration).collect::<Vec<_>>(), vec![5, 6, 7, 8]);
    let last = store.progress_since(id, 8, 4).unwrap();
    assert_eq!(last.iter().map(|p| p.iteration).collect::<Vec<_>>(), vec![9, 10]);
    assert!(store.progress_since(id, 10, 4).unwrap().is_empty());

    // An iteration twice is refused, and the whole batch with it.
    let err = store.append_progress_batch(id, &[NewProgress::from_record(record(11, 2816)), batch[4].clone()]);
    assert!(
        matches!(err, Err(StoreError::DuplicateProgress { iteration: 5, .. })),
        "{err:?}"
    );
    assert!(store.progress_since(id, 10, 4).unwrap().is_empty(), "rolled back");

    // A non-finite value round-trips as NaN.
    let mut odd = record(11, 2816);
    odd.set("train/explained_variance", f64::NAN);
    store.append_progress(id, 11, 2816, &odd).unwrap();
    let back = &store.progress_since(id, 10, 1).unwrap()[0];
    assert!(back.record.get("train/explained_variance").unwrap().is_nan());

    let eps: Vec<EpisodeRow> = (1..=25)
        .map(|i| EpisodeRow {
            num_timesteps: i * 100,
            env_index: (i % 4) as u32,
            ep_return: i as f64,
            length: i as u32,
            is_success: Some(i % 2 == 0),
            truncated: i == 25,
        })
        .collect();
    store.append_episodes(id, &eps[..10]).unwrap();
    store.append_episodes(other, &[episode(5, 5.0)]).unwrap();
    store.append_episodes(id, &eps[10..]).unwrap();
    let mut since = 0;
    let mut got = Vec::new();
    loop {
        let page = store.episodes_since(id, since, 7).unwrap();
        if page.is_empty() {
            break;
        }
        assert!(page.len() <= 7);
        since = page.last().unwrap().id;
        got.extend(page);
    }
    assert_eq!(got.iter().map(|e| e.row.clone()).collect::<Vec<_>>(), eps);
    assert!(got.windows(2).all(|w| w[0].id < w[1].id));
    let json = serde_json::to_value(&got[1]).unwrap();
    assert_eq!(json["return"], json!(2.0));
    assert_eq!(json["is_success"], json!(true));
    assert_eq!(store.metrics_counts(id).unwrap(), (11, 25));
}

#[test]
fn truncate_after_drops_what_came_after_a_checkpoint() {
    let tmp = tempfile::tempdir().unwrap();
    let store = Store::open(tmp.path()).unwrap();
    let id = running_job(&store, "ana");
    let batch: Vec<NewProgress> = (1..=8).map(|i| NewProgress::from_record(record(i, i * 1000))).collect();
    store.append_progress_batch(id, &batch).unwrap();
    let eps: Vec<EpisodeRow> = (1..=16).map(|i| episode(i * 500, i as f64)).collect();
    store.append_episodes(id, &eps).unwrap();
    let last_episode_id = store.episodes_since(id, 0, 100).unwrap().last().unwrap().id;
    store.set_status(id, JobStatus::Interrupted, None).unwrap();

    // The last checkpoint was at 5000 steps.
    let t = store.truncate_after(id, 5000).unwrap();
    assert_eq!((t.progress, t.episodes), (3, 6));
    assert_eq!(store.get_job(id).unwrap().num_timesteps, 5000);
    let progress = store.progress_since(id, 0, 100).unwrap();
    assert_eq!(progress.last().unwrap().iteration, 5);
    let episodes = store.episodes_since(id, 0, 100).unwrap();
    assert_eq!(episodes.last().unwrap().row.num_timesteps, 5000);

    // The resumed run goes on from iteration 6, and new episodes get ids past all the old ones.
    store.append_progress(id, 6, 6000, &record(6, 6000)).unwrap();
    store.append_episodes(id, &[episode(5500, 3.0)]).unwrap();
    let new = store.episodes_since(id, 0, 100).unwrap();
    assert!(new.last().unwrap().id > last_episode_id);
    assert_eq!(store.get_job(id).unwrap().num_timesteps, 6000);
    assert!(matches!(
        store.truncate_after(999, 0),
        Err(StoreError::JobNotFound(999))
    ));
}

#[test]
fn evaluations_are_stored_per_job() {
    let tmp = tempfile::tempdir().unwrap();
    let store = Store::open(tmp.path()).unwrap();
    let id = running_job(&store, "ana");
    let other = running_job(&store, "bia");
    let result = json!({"mean_reward": 500.0, "std_reward": 0.0, "success_rate": null,
                        "episode_rewards": [500.0, 500.0], "episode_lengths": [500, 500]});
    let baseline = json!({"mean_reward": 22.5, "std_reward": 11.0, "success_rate": null,
                          "episode_rewards": [30.0, 15.0], "episode_lengths": [30, 15]});
    let new = NewEvaluation {
        job_id: id,
        num_timesteps: 100_000,
        n_eval_episodes: 2,
        deterministic: true,
        seed: 1000,
        result: result.clone(),
        baseline: Some(baseline.clone()),
        widget: None,
    };
    let e1 = store.insert_evaluation(&new).unwrap();
    assert_eq!((e1.result.clone(), e1.baseline.clone()), (result, Some(baseline)));
    assert_eq!(e1.mean_reward(), Some(500.0));
    assert_eq!(e1.success_rate(), None);
    let e2 = store
        .insert_evaluation(&NewEvaluation {
            deterministic: false,
            baseline: None,
            ..new.clone()
        })
        .unwrap();
    let e3 = store
        .insert_evaluation(&NewEvaluation {
            job_id: other,
            ..new.clone()
        })
        .unwrap();
    assert_eq!(store.list_evaluations(id).unwrap(), vec![e1.clone(), e2.clone()]);
    assert_eq!(store.get_evaluation(e2.id).unwrap(), e2);
    assert!(!e2.deterministic && e2.baseline.is_none());

    store.set_final_evaluation(id, e1.id).unwrap();
    assert_eq!(store.get_job(id).unwrap().final_evaluation_id, Some(e1.id));
    let err = store.set_final_evaluation(id, e3.id).unwrap_err();
    assert!(matches!(err, StoreError::EvaluationOfAnotherJob { .. }), "{err}");
    assert!(matches!(
        store.get_evaluation(9999),
        Err(StoreError::EvaluationNotFound(9999))
    ));
    assert!(matches!(
        store.insert_evaluation(&NewEvaluation { job_id: 9999, ..new }),
        Err(StoreError::JobNotFound(9999))
    ));
}

#[test]
fn files_are_registered_after_they_are_written() {
    let tmp = tempfile::tempdir().unwrap();
    let store = Store::open(tmp.path()).unwrap();
    let id = running_job(&store, "ana");
    let other = running_job(&store, "bia");

    // File first, then row: a file that isn't there is refused.
    let ck1 = store.checkpoint_dir(id).join("ppo_model_1000_steps.safetensors");
    let err = store.register_file(id, FileKind::Checkpoint, &ck1, 1000).unwrap_err();
    assert!(matches!(err, StoreError::Io { .. }), "{err}");
    write_file(&ck1, b"one");
    let row = store.register_file(id, FileKind::Checkpoint, &ck1, 1000).unwrap();
    assert_eq!(
        row.path,
        format!("checkpoints/job-{id}/ppo_model_1000_steps.safetensors")
    );
    assert_eq!(
        (row.size_bytes, row.num_timesteps, row.kind),
        (3, 1000, FileKind::Checkpoint)
    );
    assert_eq!(store.absolute(&row.path), ck1);

    let ck2 = store.checkpoint_dir(id).join("ppo_model_2000_steps.safetensors");
    write_file(&ck2, b"second");
    // A path relative to the data dir works too.
    let rel2 = format!("checkpoints/job-{id}/ppo_model_2000_steps.safetensors");
    store.register_file(id, FileKind::Checkpoint, &rel2, 2000).unwrap();
    assert_eq!(store.latest_checkpoint(id).unwrap().unwrap().num_timesteps, 2000);
    assert_eq!(store.latest_checkpoint(other).unwrap(), None);

    let model = store.model_path(id);
    write_file(&model, b"model at 1500");
    store.register_file(id, FileKind::Model, &model, 1500).unwrap();
    // Saved again at the end of a resumed run: the same row, updated.
    write_file(&model, b"model at 2500 steps");
    let m = store.register_file(id, FileKind::Model, &model, 2500).unwrap();
    assert_eq!((m.num_timesteps, m.size_bytes), (2500, 19));
    assert_eq!(store.latest_model(id).unwrap().unwrap(), m);
    assert_eq!(store.list_files(id, Some(FileKind::Model)).unwrap(), vec![m.clone()]);
    let all = store.list_files(id, None).unwrap();
    assert_eq!(
        all.iter().map(|f| f.num_timesteps).collect::<Vec<_>>(),
        vec![1000, 2000, 2500]
    );

    // Wrong folder, outside the data dir, another job's path.
    let err = store.register_file(id, FileKind::Model, &ck1, 1000).unwrap_err();
    assert!(matches!(err, StoreError::InvalidPath { .. }), "{err}");
    let outside = tmp.path().parent().unwrap().join("x.safetensors");
    assert!(matches!(
        store.register_file(id, FileKind::Model, &outside, 1),
        Err(StoreError::InvalidPath { .. })
    ));
    let err = store.register_file(other, FileKind::Model, &model, 1).unwrap_err();
    assert!(
        matches!(err, StoreError::PathTaken { other_job, .. } if other_job == id),
        "{err}"
    );

    // Row first, then file.
    assert_eq!(store.unregister_file(&ck1).unwrap().unwrap().num_timesteps, 1000);
    assert_eq!(store.unregister_file(&ck1).unwrap(), None);
    store.remove_files(std::slice::from_ref(&ck1)).unwrap();
    assert!(!ck1.exists() && ck2.exists());
}

#[test]
fn delete_job_cascades_and_returns_its_files() {
    let tmp = tempfile::tempdir().unwrap();
    let store = Store::open(tmp.path()).unwrap();
    let id = running_job(&store, "ana");
    let keep = running_job(&store, "ana");
    for job in [id, keep] {
        store.append_progress(job, 1, 1000, &record(1, 1000)).unwrap();
        store
            .append_episodes(job, &[episode(500, 1.0), episode(1000, 2.0)])
            .unwrap();
        let ck = store.checkpoint_dir(job).join("ppo_model_1000_steps.safetensors");
        write_file(&ck, b"ck");
        store.register_file(job, FileKind::Checkpoint, &ck, 1000).unwrap();
        let model = store.model_path(job);
        write_file(&model, b"model");
        store.register_file(job, FileKind::Model, &model, 1000).unwrap();
    }
    let ev = store
        .insert_evaluation(&NewEvaluation {
            job_id: id,
            num_timesteps: 1000,
            n_eval_episodes: 1,
            deterministic: true,
            seed: 0,
            result: json!({"mean_reward": 1.0}),
            baseline: None,
            widget: None,
        })
        .unwrap();
    store.set_final_evaluation(id, ev.id).unwrap();

    let err = store.delete_job(id).unwrap_err();
    assert!(
        matches!(
            err,
            StoreError::JobActive {
                status: JobStatus::Running,
                ..
            }
        ),
        "{err}"
    );
    assert!(err.to_string().contains("pare-o"), "{err}");
    store.set_status(id, JobStatus::Stopped, None).unwrap();

    let mut paths = store.delete_job(id).unwrap();
    paths.sort();
    let mut expected = vec![
        store.checkpoint_dir(id).join("ppo_model_1000_steps.safetensors"),
        store.model_path(id),
    ];
    expected.sort();
    assert_eq!(paths, expected);
    assert!(
        paths.iter().all(|p| p.exists()),
        "the store leaves removing the files to the caller"
    );
    assert!(matches!(store.get_job(id), Err(StoreError::JobNotFound(_))));
    assert_eq!(store.metrics_counts(id).unwrap(), (0, 0));
    assert!(store.list_evaluations(id).unwrap().is_empty());
    assert!(store.list_files(id, None).unwrap().is_empty());
    assert!(matches!(
        store.get_evaluation(ev.id),
        Err(StoreError::EvaluationNotFound(_))
    ));
    store.remove_files(&paths).unwrap();
    assert!(
        !store.checkpoint_dir(id).exists(),
        "the job's empty checkpoint folder goes too"
    );
    assert!(tmp.path().join("checkpoints").is_dir() && tmp.path().join("models").is_dir());

    // The other job is untouched, and nothing is orphaned.
    assert_eq!(store.metrics_counts(keep).unwrap(), (1, 2));
    assert_eq!(store.list_files(keep, None).unwrap().len(), 2);
    assert!(store.scan_orphans().unwrap().is_empty());
    // A new job never gets the deleted one's id.
    assert!(store.create_job(&new_job("ana")).unwrap().id > keep);
}

#[test]
fn reconcile_finds_both_kinds_of_orphans() {
    let tmp = tempfile::tempdir().unwrap();
    let store = Store::open(tmp.path()).unwrap();
    let id = running_job(&store, "ana");
    let good = store.checkpoint_dir(id).join("ppo_model_1000_steps.safetensors");
    write_file(&good, b"good");
    store.register_file(id, FileKind::Checkpoint, &good, 1000).unwrap();
    // A row whose file went away (removed by hand).
    let gone = store.checkpoint_dir(id).join("ppo_model_2000_steps.safetensors");
    write_file(&gone, b"gone");
    let gone_row = store.register_file(id, FileKind::Checkpoint, &gone, 2000).unwrap();
    std::fs::remove_file(&gone).unwrap();
    // Files without rows: a crash after writing but before registering, a temp file of an interrupted write,
    // and a model of a job that never got its row.
    let unregistered = store.checkpoint_dir(id).join("ppo_model_3000_steps.safetensors");
    write_file(&unregistered, b"late");
    let temp = store.checkpoint_dir(id).join("ppo_model_4000_steps.tmp.123");
    write_file(&temp, b"half");
    let stray_model = store.model_path(77);
    write_file(&stray_model, b"stray");
    // An orphan already moved once, with the same name, is not overwritten.
    write_file(
        &tmp.path().join("orphans").join("models").join("job-77.safetensors"),
        b"older stray",
    );

    let scan = store.scan_orphans().unwrap();
    assert_eq!(scan.rows_without_file, vec![gone_row.clone()]);
    let orphan_paths: Vec<&str> = scan.files_without_row.iter().map(|o| o.path.as_str()).collect();
    let ck = format!("checkpoints/job-{id}");
    assert_eq!(
        orphan_paths,
        vec![
            format!("{ck}/ppo_model_3000_steps.safetensors"),
            format!("{ck}/ppo_model_4000_steps.tmp.123"),
            "models/job-77.safetensors".to_string(),
        ]
    );
    assert!(scan.files_without_row.iter().all(|o| o.moved_to.is_none()));
    assert!(
        unregistered.exists() && store.list_files(id, None).unwrap().len() == 2,
        "scan changes nothing"
    );

    let fixed = store.reconcile().unwrap();
    assert_eq!(fixed.rows_without_file, vec![gone_row]);
    let moved: Vec<&str> = fixed
        .files_without_row
        .iter()
        .map(|o| o.moved_to.as_deref().unwrap())
        .collect();
    assert_eq!(
        moved,
        vec![
            format!("orphans/{ck}/ppo_model_3000_steps.safetensors"),
            format!("orphans/{ck}/ppo_model_4000_steps.tmp.123"),
            "orphans/models/job-77.safetensors.1".to_string(),
        ]
    );
    assert!(!unregistered.exists() && !temp.exists() && !stray_model.exists());
    assert_eq!(std::fs::read(store.absolute(moved[0])).unwrap(), b"late");
    assert_eq!(std::fs::read(store.absolute(moved[2])).unwrap(), b"stray");
    assert_eq!(
        std::fs::read(tmp.path().join("orphans/models/job-77.safetensors")).unwrap(),
        b"older stray"
    );
    assert_eq!(
        store
            .list_files(id, None)
            .unwrap()
            .iter()
            .map(|f| f.num_timesteps)
            .collect::<Vec<_>>(),
        vec![1000]
    );
    assert!(good.exists());
    assert!(
        store.scan_orphans().unwrap().is_empty(),
        "after reconcile, rows and files match"
    );
}

#[test]
fn two_stores_on_one_file_read_while_the_other_writes() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().to_path_buf();
    let writer_store = Store::open(&dir).unwrap();
    let id = running_job(&writer_store, "ana");
    let other = running_job(&writer_store, "bia");
    // Three connections start together: the writer, a second writer (so writes contend with each other as
    // well as with reads), and the reader on this thread.
    let start = Arc::new(Barrier::new(3));
    const N: u64 = 400;

    let writer = {
        let start = start.clone();
        std::thread::spawn(move || {
            start.wait();
            for i in 1..=N {
                writer_store
                    .append_progress(id, i, i * 256, &record(i, i * 256))
                    .unwrap();
                writer_store
                    .append_episodes(id, &[episode(i * 256, 1.0), episode(i * 256, 2.0)])
                    .unwrap();
            }
            writer_store.set_status(id, JobStatus::Finished, None).unwrap();
        })
    };
    let other_writer = {
        let dir = dir.clone();
        let start = start.clone();
        std::thread::spawn(move || {
            let store = Store::open(&dir).unwrap();
            start.wait();
            for i in 1..=N {
                store.append_progress(other, i, i, &record(i, i)).unwrap();
            }
        })
    };

    let reader = Store::open(&dir).unwrap();
    start.wait();
    let mut since = 0;
    let mut reads = 0;
    loop {
        let page = reader.progress_since(id, since, 50).unwrap();
        for p in &page {
            assert_eq!(p.iteration, since + 1, "in order, no gap");
            since = p.iteration;
        }
        reader.episodes_since(id, 0, 10).unwrap();
        reader.list_jobs(&JobFilter::default()).unwrap();
        reads += 1;
        if reader.get_job(id).unwrap().status == JobStatus::Finished && since == N {
            break;
        }
    }
    writer.join().unwrap();
    other_writer.join().unwrap();
    assert!(reads > 1);
    assert_eq!(reader.metrics_counts(id).unwrap(), (N, 2 * N));
    assert_eq!(reader.metrics_counts(other).unwrap(), (N, 0));
    assert_eq!(reader.get_job(other).unwrap().num_timesteps, N);
}
