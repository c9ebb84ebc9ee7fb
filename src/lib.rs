pub mod cli;
pub mod rl;
