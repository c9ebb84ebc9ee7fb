//! Proximal Policy Optimization, faithful to Stable-Baselines3 2.x `PPO("MlpPolicy")`.

pub mod adam;
pub mod buffer;
pub mod config;
pub mod flops;
pub mod mlp;
pub mod policy;
pub mod reference;
pub mod train;

pub use config::{preset, PpoConfig, Preset, Schedule};
pub use train::{CheckpointSchedule, LearnOutcome, Ppo, TrainError};
