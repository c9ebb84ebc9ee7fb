//! The RL core: spaces, environments, vectorised envs, PPO, evaluation, checkpoints.
//! Synchronous and free of any web or async dependency: usable as a library and from the CLI.

pub mod env;
pub mod rng;
pub mod space;
