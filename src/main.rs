//! `reforco`: the command line. `reforco` alone (or `reforco serve`) starts the playground server;
//! the other commands drive the RL core directly.

use std::process::ExitCode;

use clap::Parser;

/// The system's allocator; in a child that runs a student's code, an allocation that fails at the
/// address-space limit first names the script function that asked for it.
#[global_allocator]
static ALLOCATOR: reforco::sandbox::child::ReportingAlloc = reforco::sandbox::child::ReportingAlloc;

fn main() -> ExitCode {
    // candle (behind the reference checks and serialisation) re-reads the CPU topology on every
    // matmul unless rayon's pool size is fixed, and one job is meant to use one core. This must
    // happen before any thread starts.
    if std::env::var_os("RAYON_NUM_THREADS").is_none() {
        std::env::set_var("RAYON_NUM_THREADS", "1");
    }
    let cli = reforco::cli::Cli::parse();
    match reforco::cli::run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("erro: {e}");
            ExitCode::FAILURE
        }
    }
}
