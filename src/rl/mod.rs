//! The RL core: spaces, environments, vectorised envs, PPO, evaluation, checkpoints.
//! Synchronous and free of any web or async dependency: usable as a library and from the CLI.

pub mod baselines;
pub mod callbacks;
pub mod checkpoint;
pub mod env;
pub mod eval;
pub mod logger;
pub mod ppo;
pub mod rng;
pub mod sb3;
pub mod script;
pub mod space;
pub mod tensorboard;
pub mod vec_env;
