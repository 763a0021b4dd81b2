//! `hexfleet schedule`: a plan's take-off and landing table, and with
//! `--repeat-until` the plan flown in rounds (revisit intervals, latency).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use hexfleet_core::Plan;
use hexfleet_core::metrics::clock;
use hexfleet_core::motion::Motion;
use hexfleet_core::replan::parse_time;
use hexfleet_core::rounds::{repeat, unseen};
use hexfleet_core::schedule::Schedule;

/// Arguments of `hexfleet schedule`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// The plan file (JSON, from `hexfleet plan --out`, `replan` or the app).
    #[arg(long)]
    pub plan: PathBuf,
    /// Fly the plan in rounds until this moment (`H:MM:SS`, `MM:SS` or
    /// seconds) and print each cell's revisit interval and data latency.
    #[arg(long, value_name = "T")]
    pub repeat_until: Option<String>,
}

/// Reads and checks a plan file, naming it in every error.
pub fn read_plan(path: &Path) -> Result<Plan> {
    let text = std::fs::read_to_string(path).with_context(|| format!("--plan {}", path.display()))?;
    Plan::from_json(&text).with_context(|| format!("--plan {}", path.display()))
}

/// The take-off and landing table of `schedule` for `plan`'s UAVs: one row
/// per sortie (from `from[u]` on, where given), with its base, pads,
/// battery, cells and wait.
pub fn table(plan: &Plan, schedule: &Schedule, from: Option<&[usize]>) -> String {
    let mut out = String::from(
        "UAV  name          sortie  base        pad   battery  take-off  landing   flight    cells  wait\n",
    );
    for (u, slots) in schedule.uavs.iter().enumerate() {
        let name = plan.metrics.per_uav.get(u).map_or("", |m| m.name.as_str());
        let base = plan.bases.iter().find(|b| b.uavs.contains(&u)).map_or("", |b| b.name.as_str());
        let first = from.and_then(|f| f.get(u)).copied().unwrap_or(0);
        for (k, s) in slots.iter().enumerate().skip(first) {
            let cells = plan.sorties.get(u).and_then(|l| l.get(k)).map_or(0, |t| t.len().saturating_sub(1));
            let pad = match (s.takeoff_pad, s.landing_pad) {
                (Some(a), Some(b)) => format!("{}/{}", a + 1, b + 1),
                (Some(a), None) => format!("{}/-", a + 1),
                _ => "-".into(),
            };
            let battery = s.battery.map_or_else(|| "-".into(), |b| (b + 1).to_string());
            let landing = if s.lost { format!("lost {}", clock(s.landing_s)) } else { clock(s.landing_s) };
            let _ = writeln!(
                out,
                "{u:>3}  {name:<12}  {:>6}  {base:<10}  {pad:>4}  {battery:>7}  {:>8}  {landing:>8}  {:>8}  {cells:>5}  {}",
                k + 1,
                clock(s.takeoff_s),
                clock(s.landing_s - s.takeoff_s),
                if s.wait_s > 0.0 { clock(s.wait_s) } else { "-".into() },
            );
        }
    }
    let _ = writeln!(out, "makespan {}", clock(schedule.makespan_s()));
    out
}

/// Runs `hexfleet schedule`.
pub fn run(args: &Args) -> Result<()> {
    let plan = read_plan(&args.plan)?;
    crate::emit(format_args!("{}", table(&plan, &plan.schedule, None)), false);
    let waits: f64 = (0..plan.schedule.uavs.len()).map(|u| plan.schedule.wait_s(u)).sum();
    outln!("waits for pads and batteries: {} in all", clock(waits));
    let Some(until) = &args.repeat_until else { return Ok(()) };
    let until_s = parse_time(until).with_context(|| format!("--repeat-until {until}"))?;
    let motion = Motion::new(&plan).with_context(|| format!("--plan {}", args.plan.display()))?;
    let rounds = repeat(&plan, &motion, until_s).with_context(|| format!("--repeat-until {until}"))?;
    let sorties: usize = rounds.schedule.uavs.iter().map(Vec::len).sum();
    outln!("\nrounds until {}: {} whole rounds by every UAV, {sorties} sorties", clock(until_s), rounds.rounds);
    let fmt = |x: Option<f64>| x.map_or_else(|| "-".into(), clock);
    outln!("revisit interval: worst {}, mean {}", fmt(rounds.worst_revisit_s), fmt(rounds.mean_revisit_s));
    outln!("data latency (visit to landing): worst {}", clock(rounds.worst_latency_s));
    let missed = unseen(&rounds, &plan);
    if !missed.is_empty() {
        outln!("{} cells are not reached by {}", missed.len(), clock(until_s));
    }
    Ok(())
}
