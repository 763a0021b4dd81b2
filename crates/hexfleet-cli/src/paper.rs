//! `hexfleet paper`: the paper's evaluation, with its Table I beside ours,
//! and the balanced method (beyond the paper) on the same configurations.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{Context, Result};
use hexfleet_core::io::write_atomic;
use hexfleet_core::{Method, Scenario};

use crate::timed::{self, human};

/// Arguments of `hexfleet paper`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Also write the table as CSV to this file.
    #[arg(long)]
    pub csv: Option<PathBuf>,
}

/// The paper's Table I: side (m), cells, cluster time (s), coalition time (s), switches, iterations.
pub const TABLE_ONE: [(u32, usize, f64, f64, usize, usize); 5] = [
    (200, 39, 0.016, 62.9, 34, 4),
    (250, 63, 0.016, 61.8, 58, 5),
    (300, 85, 0.016, 151.0, 80, 6),
    (350, 120, 0.047, 774.0, 115, 8),
    (400, 161, 0.047, 12300.0, 156, 9),
];

/// Timed repetitions per configuration (the median is reported).
const RUNS: usize = 7;

/// Runs `hexfleet paper`.
pub fn run(args: &Args) -> Result<()> {
    let mut text = String::new();
    let mut csv = String::from(
        "side_m,method,cells,cells_per_uav,jain_cells,jain_distance,average_distance_m,max_distance_m,efficiency,assign_s,tours_s,switches,iterations,paper_cells,paper_time_s,paper_switches,paper_iterations\n",
    );
    let _ = writeln!(
        text,
        "Paper's evaluation: 4 UAVs, r = 20 m, sink nearest to the centre; times are medians of {RUNS} runs.\n"
    );
    let _ = writeln!(
        text,
        "{:>5} {:<9} {:>5} {:<16} {:>7} {:>7} {:>8} {:>8} {:>6} {:>10} {:>10} {:>5} {:>5} | {:>5} {:>9} {:>5} {:>5}",
        "side",
        "method",
        "cells",
        "cells per UAV",
        "J(cell)",
        "J(dist)",
        "avg m",
        "max m",
        "eff",
        "assign",
        "tours",
        "sw",
        "it",
        "cells",
        "time s",
        "sw",
        "it"
    );
    for (side, paper_cells, cluster_s, coalition_s, paper_switches, paper_iterations) in TABLE_ONE {
        for method in Method::ALL {
            let scenario = Scenario::paper(f64::from(side), method);
            let (plan, timings) = timed::plan_median(&scenario, RUNS)?;
            let m = &plan.metrics;
            let per_uav: Vec<String> = m.per_uav.iter().map(|u| u.cells.to_string()).collect();
            let dash = || "-".to_string();
            let (paper_time, paper_sw, paper_it) = match method {
                Method::Cluster => (cluster_s.to_string(), dash(), dash()),
                Method::Coalition => {
                    (coalition_s.to_string(), paper_switches.to_string(), paper_iterations.to_string())
                }
                Method::Balanced => (dash(), dash(), dash()),
            };
            let sw = if method == Method::Cluster { dash() } else { m.switches.to_string() };
            let it = m.rounds.to_string();
            let _ = writeln!(
                text,
                "{side:>5} {:<9} {:>5} {:<16} {:>7.4} {:>7.4} {:>8.1} {:>8.1} {:>6.3} {:>10} {:>10} {sw:>5} {it:>5} | {paper_cells:>5} {paper_time:>9} {paper_sw:>5} {paper_it:>5}",
                method.name(),
                plan.cells.len(),
                per_uav.join("/"),
                m.jain_cells,
                m.jain_distance,
                m.average_distance_m,
                m.max_distance_m,
                m.efficiency,
                human(timings.assign),
                human(timings.tours),
            );
            let in_paper = method != Method::Balanced;
            let _ = writeln!(
                csv,
                "{side},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                method.name(),
                plan.cells.len(),
                per_uav.join("/"),
                m.jain_cells,
                m.jain_distance,
                m.average_distance_m,
                m.max_distance_m,
                m.efficiency,
                timings.assign.as_secs_f64(),
                timings.tours.as_secs_f64(),
                m.switches,
                m.rounds,
                if in_paper { paper_cells.to_string() } else { String::new() },
                if in_paper { paper_time } else { String::new() },
                if method == Method::Coalition { paper_switches.to_string() } else { String::new() },
                if method == Method::Coalition { paper_iterations.to_string() } else { String::new() },
            );
        }
    }
    text.push_str(
        "\nLeft of '|': this run (max = longest tour, eff = lattice lower bound / total; sw = switches, or cells\n\
         moved by the balanced method; it = rounds played, or the balanced method's tour passes).\n\
         Right of '|': the paper's Table I (cells, processing time in seconds, switches, iterations);\n\
         the balanced method is not in the paper.\n",
    );
    print!("{text}");
    if let Some(path) = &args.csv {
        write_atomic(path, csv.as_bytes()).with_context(|| format!("cannot write --csv {}", path.display()))?;
        println!("CSV written to {}", path.display());
    }
    Ok(())
}
