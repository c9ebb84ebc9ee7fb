pub mod cli;
pub mod course;
pub mod engine;
pub mod jobs;
pub mod rl;
pub mod sandbox;
pub mod store;
pub mod web;
