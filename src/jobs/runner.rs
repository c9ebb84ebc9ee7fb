//! The one small interface between the pool and whatever trains: [`Runner`]. [`LocalRunner`]
//! trains on the worker thread it is called on; a runner that hands jobs to other machines would
//! implement the same trait (see `docs/scaling.md`).

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};

use super::evaluation::{evaluate_with_baseline, EvalRequest};
use super::events::JobEvent;
use super::job::{Job, Start};
use crate::rl::callbacks::{EvalCallback, EvalPoint};
use crate::rl::checkpoint::{save_model, ModelMeta};
use crate::rl::env::{make, Env, MakeOptions};
use crate::rl::logger::{Observer, ProgressRecord};
use crate::rl::ppo::policy::{ActorCritic, Workspace};
use crate::rl::ppo::{CheckpointSchedule, LearnOutcome, Ppo, TrainError};
use crate::rl::rng::{seeded, EnvRng};
use crate::rl::vec_env::EpisodeRecord;
use crate::store::{Disk, DiskFault};

/// How a run ended, as the runner sees it; the pool turns it into the job's final status.
#[derive(Debug, PartialEq)]
pub enum RunOutcome {
    Finished,
    /// The cancel token was set (a stop, or the server shutting down).
    Cancelled,
    Failed(String),
}

/// Runs one job to its end on the calling thread, reporting through `job.emit`.
pub trait Runner: Send + Sync + 'static {
    fn run(&self, job: &Job) -> RunOutcome;

    /// Jobs it can run at once now, when that is not the pool's thread count (a runner that hands
    /// jobs to other machines has as many as they have free slots, which changes as they come and go).
    fn capacity(&self) -> Option<usize> {
        None
    }
}

/// Trains in this process. Models go to `<data_dir>/models/job-<id>.safetensors`, checkpoints to
/// `<data_dir>/checkpoints/job-<id>/`.
pub struct LocalRunner {
    pub data_dir: PathBuf,
    /// Checkpoints per run (at evenly spaced step counts); at least one rollout apart.
    pub checkpoints_per_run: u64,
    /// Where a failed write is reported (a full disk fails every running job, not just this one).
    pub disk: Arc<Disk>,
}

/// The viewer episodes reset with the job's seed plus this, plus their number: seeds training
/// itself does not reset with.
const VIEWER_SEEDS: u64 = 1_000_000;

/// Viewer frames per second at most.
const FRAME_INTERVAL: Duration = Duration::from_millis(33);

impl LocalRunner {
    fn relative(&self, path: &Path) -> String {
        path.strip_prefix(&self.data_dir)
            .unwrap_or(path)
            .to_string_lossy()
            .into_owned()
    }

    fn train(&self, job: &Job) -> Result<LearnOutcome, String> {
        let spec = &job.spec;
        let mut ppo = match &spec.start {
            Start::Resume { checkpoint: Some(path) } => Ppo::from_checkpoint(path).map_err(|e| self.failed(job, e))?.0,
            _ => Ppo::new(&spec.env_id, spec.make_options.clone(), spec.config.clone())
                .map_err(|e| self.failed(job, e))?,
        };
        if matches!(spec.start, Start::Resume { .. }) {
            job.emit(JobEvent::Resumed {
                num_timesteps: ppo.num_timesteps,
            });
        }
        let rollout = spec.config.rollout_size() as u64;
        let schedule = CheckpointSchedule {
            every: (spec.total_timesteps / self.checkpoints_per_run.max(1)).max(rollout),
            dir: self.data_dir.join("checkpoints").join(format!("job-{}", job.id)),
            prefix: "ppo_model".into(),
        };
        let mut observer = JobObserver {
            job,
            runner: self,
            frames: FrameStreamer::new(&spec.env_id, &spec.make_options, spec.config.seed)?,
            best: spec.eval.as_ref().map(|_| BestModel {
                path: self
                    .data_dir
                    .join("models")
                    .join(format!("job-{}-best.safetensors", job.id)),
                meta: ppo.model_meta(),
                error: None,
            }),
        };
        let mut eval = spec.eval.clone().map(EvalCallback::new);
        let outcome = ppo
            .learn(
                spec.total_timesteps,
                &mut observer,
                &job.cancel,
                Some(&schedule),
                eval.as_mut(),
            )
            .map_err(|e| self.failed(job, e))?;
        if let Some(e) = observer.best.as_mut().and_then(|b| b.error.take()) {
            return Err(self.failed(job, e));
        }
        if let (LearnOutcome::RewardThreshold, Some(e)) = (outcome, eval.as_ref().and_then(|e| e.evaluations.last())) {
            job.emit(JobEvent::Solved {
                num_timesteps: e.num_timesteps,
                mean_reward: e.mean_reward,
                stop_at_reward: spec
                    .eval
                    .as_ref()
                    .and_then(|s| s.stop_at_reward)
                    .unwrap_or(e.mean_reward),
            });
        }
        if outcome == LearnOutcome::Cancelled {
            // Stopped or interrupted: keep everything needed to resume from exactly here.
            let path = schedule
                .dir
                .join(format!("ppo_model_{}_steps.safetensors", ppo.num_timesteps));
            ppo.save_checkpoint(&path, spec.total_timesteps)
                .map_err(|e| self.failed(job, e))?;
            job.emit(JobEvent::Checkpoint {
                path: self.relative(&path),
                num_timesteps: ppo.num_timesteps,
            });
        }
        // Stopped or finished, the model trained so far is kept.
        let model = self.data_dir.join("models").join(format!("job-{}.safetensors", job.id));
        ppo.save_model(&model).map_err(|e| self.failed(job, e))?;
        job.emit(JobEvent::Model {
            path: self.relative(&model),
            num_timesteps: ppo.num_timesteps,
        });
        if outcome != LearnOutcome::Cancelled {
            let report = evaluate_with_baseline(&ppo.policy, &spec.env_id, &spec.make_options, &EvalRequest::default())
                .map_err(|e| self.failed(job, e.into()))?;
            job.emit(JobEvent::Evaluation {
                num_timesteps: ppo.num_timesteps,
                is_final: true,
                report,
            });
        }
        Ok(outcome)
    }
}

impl Runner for LocalRunner {
    fn run(&self, job: &Job) -> RunOutcome {
        // A student's code trains in a child of its own (see `crate::sandbox`); in that child,
        // which installs no sandbox, it trains here.
        if job.spec.make_options.script.is_some() && crate::sandbox::installed() {
            return super::child::run_in_child(self, job);
        }
        match self.train(job) {
            Ok(LearnOutcome::Finished | LearnOutcome::RewardThreshold) => RunOutcome::Finished,
            Ok(LearnOutcome::Cancelled) => RunOutcome::Cancelled,
            Err(e) => RunOutcome::Failed(e),
        }
    }
}

impl LocalRunner {
    /// A training error as the job's error; a disk fault is reported (which fails the other running
    /// jobs too) and worded as such, with its code.
    fn failed(&self, job: &Job, e: TrainError) -> String {
        let fault = match &e {
            TrainError::Io(io) => DiskFault::of_io(io),
            _ => None,
        };
        match fault {
            Some(fault) => {
                let detail = format!("gravando um arquivo do treino {}", job.id);
                self.disk.report(fault, &detail);
                format!("{fault} ({}): {detail}: {e}", fault.code())
            }
            None => e.to_string(),
        }
    }
}

/// Turns training events into job events.
struct JobObserver<'a> {
    job: &'a Job,
    runner: &'a LocalRunner,
    frames: FrameStreamer,
    best: Option<BestModel>,
}

/// Where a job's best model goes, and the first error writing it (which fails the job after
/// `learn` returns, as any other failed write).
struct BestModel {
    path: PathBuf,
    meta: ModelMeta,
    error: Option<TrainError>,
}

impl Observer for JobObserver<'_> {
    fn on_episode(&mut self, episode: &EpisodeRecord, num_timesteps: u64) {
        self.job.emit(JobEvent::Episode {
            num_timesteps,
            episode: episode.clone(),
        });
    }
    fn on_progress(&mut self, record: &ProgressRecord) {
        self.job.emit(JobEvent::Progress { record: record.clone() });
    }
    fn on_checkpoint(&mut self, path: &Path, num_timesteps: u64) {
        self.job.emit(JobEvent::Checkpoint {
            path: self.runner.relative(path),
            num_timesteps,
        });
    }
    fn on_step(&mut self, policy: &ActorCritic, num_timesteps: u64) {
        if self.job.has_viewers() {
            self.frames.maybe_step(self.job, policy, num_timesteps);
        }
    }
    fn on_new_best(&mut self, policy: &ActorCritic, e: &EvalPoint) {
        let Some(best) = self.best.as_mut().filter(|b| b.error.is_none()) else {
            return;
        };
        best.meta.num_timesteps = e.num_timesteps;
        match save_model(&best.path, policy, &best.meta) {
            Ok(()) => self.job.emit(JobEvent::BestModel {
                path: self.runner.relative(&best.path),
                num_timesteps: e.num_timesteps,
                mean_reward: e.mean_reward,
            }),
            Err(err) => best.error = Some(err),
        }
    }
}

/// Plays episodes with the current policy on an env of its own, one step per frame interval,
/// so that viewers see the robot at up to ~30 frames/s whatever the training speed.
struct FrameStreamer {
    env: Box<dyn Env>,
    obs: Vec<f32>,
    action: Vec<f32>,
    rng: EnvRng,
    ws: Workspace,
    seed: u64,
    episode: u64,
    step: u32,
    last: Option<Instant>,
}

impl FrameStreamer {
    fn new(env_id: &str, options: &MakeOptions, seed: u64) -> Result<FrameStreamer, String> {
        let env = make(env_id, options).map_err(|e| e.to_string())?;
        let obs = vec![0.0; env.observation_space().flat_dim()];
        let act_dim = env.action_space().flat_dim();
        Ok(FrameStreamer {
            env,
            obs,
            action: vec![0.0; act_dim],
            rng: seeded(seed),
            ws: Workspace::default(),
            seed,
            episode: 0,
            step: 0,
            last: None,
        })
    }

    fn maybe_step(&mut self, job: &Job, policy: &ActorCritic, num_timesteps: u64) {
        if self.last.is_some_and(|t| t.elapsed() < FRAME_INTERVAL) {
            return;
        }
        self.last = Some(Instant::now());
        let seed = self.seed.wrapping_add(VIEWER_SEEDS).wrapping_add(self.episode);
        let done = if self.step == 0 {
            self.env.reset_into(Some(seed), None, &mut self.obs).is_err()
        } else {
            policy.predict(&self.obs, true, &mut self.rng, &mut self.ws, &mut self.action);
            let action = match self.env.action_space() {
                crate::rl::space::Space::Discrete { .. } => crate::rl::space::Action::Discrete(self.action[0] as usize),
                _ => crate::rl::space::Action::Box(&self.action),
            };
            self.env
                .step_into(action, &mut self.obs)
                .map(|t| t.terminated || t.truncated)
                .unwrap_or(true)
        };
        job.emit(JobEvent::Frame {
            num_timesteps,
            episode: self.episode,
            seed,
            step: self.step,
            state: self.env.render_state(),
        });
        if done {
            self.episode += 1;
            self.step = 0;
        } else {
            self.step += 1;
        }
    }
}
