//! `hexfleet bench`: how the methods scale (1k, 10k, 100k cells; 4 and 16 UAVs).

use std::fmt::Write as _;

use anyhow::Result;
use hexfleet_core::{Layout, Method, Scenario};

use crate::timed::{self, human};

/// Arguments of `hexfleet bench`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Approximate cell counts (square areas at r = 20 m).
    #[arg(long, value_delimiter = ',', default_values_t = [1_000, 10_000, 100_000])]
    pub cells: Vec<usize>,
    /// Fleet sizes.
    #[arg(long, value_delimiter = ',', default_values_t = [4, 16])]
    pub uavs: Vec<usize>,
    /// Only these methods (default: all).
    #[arg(long, value_enum, value_delimiter = ',')]
    pub methods: Option<Vec<Method>>,
}

/// Area of one paper-layout cell at r = 20 m: d × 1.5 r.
const CELL_AREA_M2: f64 = 34.641_016_151_377_55 * 30.0;

/// Resets the kernel's peak-RSS counter of this process (Linux), so the next
/// reading is the peak of what follows.
fn reset_peak() -> bool {
    std::fs::write("/proc/self/clear_refs", "5").is_ok()
}

/// Peak resident memory of this process since the last reset, in MiB (Linux).
fn peak_mib() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib / 1024.0)
}

/// Runs `hexfleet bench`.
pub fn run(args: &Args) -> Result<()> {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{:>7} {:>4} {:<9} {:>7} {:>10} {:>10} {:>9} {:>8} {:>8} {:>6}",
        "cells", "UAVs", "method", "area m", "assign", "tours", "peak MiB", "J(cell)", "J(dist)", "eff"
    );
    print!("{out}");
    for &cells in &args.cells {
        let side = (cells as f64 * CELL_AREA_M2).sqrt().round();
        for &uavs in &args.uavs {
            for method in Method::ALL {
                if args.methods.as_ref().is_some_and(|m| !m.contains(&method)) {
                    continue;
                }
                let scenario = Scenario {
                    length_m: side,
                    width_m: side,
                    radius_m: 20.0,
                    layout: Layout::Paper,
                    uavs,
                    sink: None,
                    method,
                    mission: hexfleet_core::mission::Mission::default(),
                };
                let measured = reset_peak();
                let (plan, t) = timed::plan(&scenario)?;
                let peak = if measured { peak_mib() } else { None };
                let m = &plan.metrics;
                println!(
                    "{:>7} {uavs:>4} {:<9} {side:>7} {:>10} {:>10} {:>9} {:>8.4} {:>8.4} {:>6.3}",
                    plan.cells.len(),
                    method.name(),
                    human(t.assign),
                    human(t.tours),
                    peak.map_or_else(|| "n/a".to_string(), |p| format!("{p:.0}")),
                    m.jain_cells,
                    m.jain_distance,
                    m.efficiency
                );
            }
        }
    }
    println!(
        "\nTimes are wall clock of one run each (release builds give the real figures); peak MiB is the\nprocess's peak resident memory during that run (planning, metrics and the plan in memory)."
    );
    Ok(())
}
