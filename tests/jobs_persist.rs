//! A job's events reach SQLite through the store writer: status, every progress record and
//! episode, and the model and checkpoint files, in order and complete.

use std::sync::{mpsc, Arc};
use std::time::{Duration, Instant};

use reforco::jobs::{spawn_store_writer, Job, JobSpec, JobStatus, Limits, LocalRunner, Pool};
use reforco::rl::ppo::{preset, Preset};
use reforco::store::{FileKind, NewJob, Store};

#[test]
fn a_finished_job_is_in_the_store_with_all_its_records_and_files() {
    let dir = tempfile::tempdir().unwrap();
    let store = Store::open(dir.path()).unwrap();
    let mut config = preset(Preset::Course, "CartPole-v1");
    config.n_steps = 256;
    config.n_epochs = 2;
    let row = store
        .create_job(&NewJob {
            owner: "ana".into(),
            env_id: "CartPole-v1".into(),
            preset: Some("course".into()),
            hyperparameters: config.clone(),
            total_timesteps: 2048,
            widget: None,
            evaluation: None,
        })
        .unwrap();

    let (sink, rx) = mpsc::channel();
    let disk = std::sync::Arc::new(reforco::store::Disk::new(dir.path(), Default::default()));
    let writer = spawn_store_writer(Store::open(dir.path()).unwrap(), disk.clone(), rx, Default::default());
    let pool = Pool::new(
        1,
        Limits::default(),
        Arc::new(LocalRunner {
            data_dir: dir.path().into(),
            checkpoints_per_run: 2,
            disk,
        }),
    );
    let spec = JobSpec {
        owner: "ana".into(),
        class: None,
        make_options: Default::default(),
        env_id: "CartPole-v1".into(),
        config,
        total_timesteps: 2048,
        eval: None,
        start: Default::default(),
    };
    let job = pool.submit(Job::new(row.id, spec, Some(sink))).unwrap();
    let start = Instant::now();
    while job.status().is_active() {
        assert!(start.elapsed() < Duration::from_secs(60));
        std::thread::sleep(Duration::from_millis(5));
    }
    pool.shutdown();
    drop(job); // the last sender: the writer flushes and ends
    writer.join().unwrap();

    let saved = store.get_job(row.id).unwrap();
    assert_eq!(saved.status, JobStatus::Finished);
    assert_eq!(saved.num_timesteps, 2048);
    assert!(saved.started_ms.is_some() && saved.finished_ms.is_some());
    let progress = store.progress_since(row.id, 0, 100).unwrap();
    assert_eq!(progress.len(), 8);
    assert!(progress.windows(2).all(|w| w[0].iteration < w[1].iteration));
    let (_, episodes) = store.metrics_counts(row.id).unwrap();
    assert!(episodes > 10, "{episodes} episodes");
    let models = store.list_files(row.id, Some(FileKind::Model)).unwrap();
    assert_eq!(models.len(), 1);
    assert!(store.absolute(&models[0].path).exists());
    assert_eq!(store.list_files(row.id, Some(FileKind::Checkpoint)).unwrap().len(), 2);
    assert!(
        store.scan_orphans().unwrap().files_without_row.is_empty(),
        "every file has its row"
    );
}
