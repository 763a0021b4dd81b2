//! `hexfleet`: plans UAV tours over a hexagonal tessellation from the command line.

mod args;
mod bench;
mod export;
mod paper;
mod report;
mod timed;

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let cli = args::Cli::parse();
    match cli.run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::FAILURE
        }
    }
}
