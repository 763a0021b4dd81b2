//! `hexfleet replan`: a plan re-planned from a moment of its mission (a
//! UAV lost, one back early, one added, a flight log's progress).

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use hexfleet_core::io::write_atomic;
use hexfleet_core::metrics::clock;
use hexfleet_core::replan::{MAX_LOG_BYTES, Request, parse_time, read_log, replan};

use crate::schedule::{read_plan, table};

/// Arguments of `hexfleet replan`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The plan file being flown (from `hexfleet plan --out`, an earlier
    /// `replan` or the app).
    #[arg(long)]
    pub plan: PathBuf,
    /// The moment to re-plan from: `H:MM:SS`, `MM:SS` or seconds from the
    /// mission's start.
    #[arg(long, value_name = "T")]
    pub at: String,
    /// A UAV lost at that moment, by index (repeatable, or N,N,...).
    #[arg(long, value_name = "UAV", value_delimiter = ',')]
    pub lost: Vec<usize>,
    /// A UAV coming back at once, by index (repeatable): the rest of its
    /// sortie is flown by the others; it may fly new sorties.
    #[arg(long, value_name = "UAV", value_delimiter = ',')]
    pub back: Vec<usize>,
    /// A UAV added at that moment, a copy of UAV N's type at its base (repeatable).
    #[arg(long, value_name = "N")]
    pub add: Vec<usize>,
    /// What was flown, from a log: a MAVLink telemetry log (`.tlog`; system
    /// id N + 1 is UAV N) or the CSV of `export --format csv` with its
    /// `flown` column filled in.
    #[arg(long, value_name = "FILE")]
    pub log: Option<PathBuf>,
    /// Every UAV in the air comes back at once (else each finishes the
    /// sortie it flies).
    #[arg(long)]
    pub return_now: bool,
    /// The re-planned plan file to write (atomically): the flown part and
    /// the new sorties; its exports are the resume missions.
    #[arg(long)]
    pub out: PathBuf,
}

/// Runs `hexfleet replan`.
pub fn run(args: &Args) -> Result<()> {
    let plan = read_plan(&args.plan)?;
    let at_s = parse_time(&args.at).with_context(|| format!("--at {}", args.at))?;
    let flown = match &args.log {
        None => None,
        Some(path) => {
            let name = path.display().to_string();
            let size = std::fs::metadata(path).with_context(|| format!("--log: cannot read {name}"))?.len();
            if size > MAX_LOG_BYTES as u64 {
                bail!("--log: {name}: {size} bytes, more than the limit of {MAX_LOG_BYTES} bytes");
            }
            let bytes = std::fs::read(path).with_context(|| format!("--log: cannot read {name}"))?;
            let file = path.file_name().map_or(name.clone(), |f| f.to_string_lossy().into_owned());
            Some(read_log(&file, &bytes, &plan).with_context(|| format!("--log {name}"))?)
        }
    };
    let logged = flown.as_ref().map(|f| f.cells.len());
    let request = Request {
        at_s,
        lost: args.lost.clone(),
        back: args.back.clone(),
        added: args.add.clone(),
        flown,
        return_now: args.return_now,
    };
    let new = replan(&plan, &request).with_context(|| format!("--plan {}", args.plan.display()))?;
    let json = new.to_json();
    write_atomic(&args.out, json.as_bytes()).with_context(|| format!("cannot write --out {}", args.out.display()))?;
    let Some(record) = &new.replan else { bail!("the re-plan left no record") };
    outln!("re-planned at {}", clock(at_s));
    if let Some(cells) = logged {
        outln!("the log shows {cells} cells flown");
    }
    outln!("open cells: {}, flown by the UAVs left", record.open_cells);
    let ratio = if record.lower_bound_from_s > 0.0 { record.makespan_from_s / record.lower_bound_from_s } else { 1.0 };
    outln!(
        "makespan from {}: {} (lower bound {}, ratio {ratio:.3}); the mission ends at {}",
        clock(at_s),
        clock(record.makespan_from_s),
        clock(record.lower_bound_from_s),
        clock(new.schedule.makespan_s())
    );
    outln!("\nresumed sorties:");
    crate::emit(format_args!("{}", table(&new, &new.schedule, Some(&record.resume))), false);
    outln!("wrote {} ({} bytes)", args.out.display(), json.len());
    Ok(())
}
