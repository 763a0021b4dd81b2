//! `hexfleet`: plans UAV tours over a hexagonal tessellation from the command line.
//!
//! Each command lives in its own module, which owns the command's `Args` and
//! its `run`; this file only parses the command line and dispatches.

mod bench;
mod export;
mod figures;
mod paper;
mod plan;
mod timed;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Plans how a fleet of UAVs monitors an area cut into hexagonal cells.
#[derive(Debug, Parser)]
#[command(name = "hexfleet", version, about)]
struct Cli {
    /// The command to run.
    #[command(subcommand)]
    command: Command,
}

/// The commands of `hexfleet`.
#[derive(Debug, Subcommand)]
enum Command {
    /// Plans one scenario and prints the per-UAV table and fleet metrics.
    Plan(plan::Args),
    /// Reproduces the paper's evaluation (Figs. 5-8 and Table I).
    Paper(paper::Args),
    /// Prints how the methods scale: time, peak memory and quality.
    Bench(bench::Args),
    /// Writes a plan file as missions for ground control or GIS tools.
    Export(export::Args),
}

impl Command {
    /// Runs the command.
    fn run(&self) -> anyhow::Result<()> {
        match self {
            Command::Plan(args) => plan::run(args),
            Command::Paper(args) => paper::run(args),
            Command::Bench(args) => bench::run(args),
            Command::Export(args) => export::run(args),
        }
    }
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match cli.command.run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {err:#}");
            ExitCode::FAILURE
        }
    }
}
