//! `hexfleet`: plans UAV tours over a hexagonal tessellation from the command line.
//!
//! Each command lives in its own module, which owns the command's `Args` and
//! its `run`; this file only parses the command line and dispatches.

/// Prints to standard output like `print!`, through [`emit`].
macro_rules! out {
    ($($arg:tt)*) => { $crate::emit(format_args!($($arg)*), false) };
}

/// Prints a line to standard output like `println!`, through [`emit`].
macro_rules! outln {
    ($($arg:tt)*) => { $crate::emit(format_args!($($arg)*), true) };
}

mod bench;
mod camera;
mod export;
mod figures;
mod memory;
mod paper;
mod plan;
mod published;
mod replan;
mod replan_goal;
mod schedule;
mod targets;
mod terrain;
mod terrain_goal;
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
    Plan(Box<plan::Args>),
    /// Reproduces the paper's evaluation (Figs. 5-8 and Table I).
    Paper(paper::Args),
    /// Prints how the methods scale: time, peak memory and quality.
    Bench(bench::Args),
    /// Writes a plan file as missions for ground control or GIS tools.
    Export(export::Args),
    /// Prints a plan's take-off and landing table (and, with
    /// --repeat-until, the plan flown in rounds).
    Schedule(schedule::Args),
    /// Re-plans a plan from a moment of its mission: a UAV lost, back or
    /// added, a flight log's progress.
    Replan(replan::Args),
}

impl Command {
    /// Runs the command.
    fn run(&self) -> anyhow::Result<()> {
        match self {
            Command::Plan(args) => plan::run(args),
            Command::Paper(args) => paper::run(args),
            Command::Bench(args) => bench::run(args),
            Command::Export(args) => export::run(args),
            Command::Schedule(args) => schedule::run(args),
            Command::Replan(args) => replan::run(args),
        }
    }
}

/// Writes `args` (and a newline) to standard output. When the reader has
/// gone (a closed pipe, as in `hexfleet bench | head`), the program stops
/// quietly, as Unix tools do; another write error stops it with a message.
pub(crate) fn emit(args: std::fmt::Arguments<'_>, newline: bool) {
    use std::io::Write;
    let mut stdout = std::io::stdout().lock();
    let written = stdout
        .write_fmt(args)
        .and_then(|()| if newline { stdout.write_all(b"\n") } else { Ok(()) })
        .and_then(|()| stdout.flush());
    if let Err(err) = written {
        if err.kind() == std::io::ErrorKind::BrokenPipe {
            std::process::exit(0);
        }
        eprintln!("error: writing the output: {err}");
        std::process::exit(1);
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
