//! `hexfleet paper`: the paper's evaluation, with its Table I beside ours,
//! and the balanced method (beyond the paper) on the same configurations;
//! the readings of Algorithm 2 against the paper's figures (`--readings`);
//! the paper's figures as SVG charts (`--figures`).

use std::fmt::Write as _;
use std::path::PathBuf;
use std::sync::Arc;

use anyhow::{Context, Result};
use hexfleet_core::assign::Assignment;
use hexfleet_core::assign::readings::{CoalitionFormation, Reading};
use hexfleet_core::io::write_atomic;
use hexfleet_core::metrics::jain;
use hexfleet_core::step::StepMachine;
use hexfleet_core::{Method, Scenario, Tours};

use crate::figures;
use crate::published::{Row, TABLE_ONE};
use crate::timed::{self, human};

/// Arguments of `hexfleet paper`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Also write the table as CSV to this file.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Tour optimisation: `paper` (the paper's 2-opt, as the paper's
    /// figures were made) or `best`.
    #[arg(long, value_enum, default_value_t = Tours::Paper)]
    pub tours: Tours,
    /// Print, instead, every reading of Algorithm 2 that the printed text
    /// allows against the paper's switches, iterations and fairness.
    #[arg(long)]
    pub readings: bool,
    /// Also write the paper's Figs 5-8 and Table I as SVG charts into this
    /// folder (created if missing).
    #[arg(long, value_name = "DIR")]
    pub figures: Option<PathBuf>,
}

/// The first line of `--csv`.
const CSV_HEADER: &str = "side_m,method,cells,cells_per_uav,jain_cells,jain_distance,average_distance_m,max_distance_m,efficiency,assign_s,tours_s,switches,iterations,paper_cells,paper_time_s,paper_switches,paper_iterations\n";

/// Timed repetitions per configuration (the median is reported).
const RUNS: usize = 7;

/// Runs `hexfleet paper`.
pub fn run(args: &Args) -> Result<()> {
    if args.readings {
        out!("{}", readings_table());
        return Ok(());
    }
    let mut text = String::new();
    let mut rows = Vec::new();
    let mut csv = String::from(CSV_HEADER);
    let _ = writeln!(
        text,
        "Paper's evaluation: 4 UAVs, r = 20 m, sink nearest to the centre; times are medians of {RUNS} runs.\n"
    );
    text.push_str(&table_header());
    for (side, paper_cells, cluster_s, coalition_s, paper_switches, paper_iterations) in TABLE_ONE {
        for method in Method::ALL {
            let scenario = Scenario { tours: args.tours, ..Scenario::paper(f64::from(side), method) };
            let (plan, timings) = timed::plan_median(&scenario, RUNS)?;
            let m = &plan.metrics;
            let per_uav: Vec<String> = m.per_uav.iter().map(|u| u.cells.to_string()).collect();
            let dash = || "-".to_string();
            let (paper_time, paper_sw, paper_it) = match method {
                Method::Cluster => (cluster_s.to_string(), dash(), dash()),
                Method::Coalition | Method::CoalitionAll => {
                    (coalition_s.to_string(), paper_switches.to_string(), paper_iterations.to_string())
                }
                Method::Balanced => (dash(), dash(), dash()),
            };
            let sw = if method == Method::Cluster { dash() } else { m.switches.to_string() };
            let it = m.rounds.to_string();
            let _ = writeln!(
                text,
                "{side:>5} {:<13} {:>5} {:<16} {:>7.4} {:>7.4} {:>8.1} {:>8.1} {:>6.3} {:>10} {:>10} {sw:>5} {it:>5} | {paper_cells:>5} {paper_time:>9} {paper_sw:>5} {paper_it:>5}",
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
                if is_coalition(method) { paper_switches.to_string() } else { String::new() },
                if is_coalition(method) { paper_iterations.to_string() } else { String::new() },
            );
            rows.push(Row { side, method, plan, timings });
        }
    }
    text.push_str(
        "\nLeft of '|': this run (max = longest tour, eff = lattice lower bound / total; sw = switches, or cells\n\
         moved by the balanced method; it = rounds played, or the balanced method's tour passes).\n\
         Right of '|': the paper's Table I (cells, processing time in seconds, switches, iterations);\n\
         the balanced method is not in the paper. coalition: only singleton cells play (the reading\n\
         that matches the paper's switches, see --readings); coalition-all: every cell plays.\n",
    );
    let _ = writeln!(text, "Tours: {} (--tours).", args.tours.name());
    out!("{text}");
    if let Some(path) = &args.csv {
        write_atomic(path, csv.as_bytes()).with_context(|| format!("cannot write --csv {}", path.display()))?;
        outln!("CSV written to {}", path.display());
    }
    if let Some(dir) = &args.figures {
        let written = figures::write_all(dir, &rows)?;
        outln!("{} charts written to {}", written.len(), dir.display());
    }
    Ok(())
}

/// The table's column heads.
fn table_header() -> String {
    let heads = ["side", "method", "cells", "cells per UAV", "J(cell)", "J(dist)", "avg m", "max m", "eff"];
    let more = ["assign", "tours", "sw", "it", "cells", "time s", "sw", "it"];
    let [a, b, c, d, e, f, g, h, i] = heads;
    let [j, k, l, m, n, o, p, q] = more;
    format!(
        "{a:>5} {b:<13} {c:>5} {d:<16} {e:>7} {f:>7} {g:>8} {h:>8} {i:>6} {j:>10} {k:>10} {l:>5} {m:>5} | {n:>5} {o:>9} {p:>5} {q:>5}\n"
    )
}

/// Whether `method` is one of the coalition game's readings.
fn is_coalition(method: Method) -> bool {
    matches!(method, Method::Coalition | Method::CoalitionAll)
}

/// One reading's figures on the five configurations.
struct ReadingRun {
    reading: Reading,
    switches: Vec<usize>,
    iterations: Vec<usize>,
    jain: Vec<f64>,
    score: f64,
}

/// Plays Algorithm 2 under `reading` on the paper's configuration of `side` metres.
fn play(side: u32, reading: Reading) -> Result<Assignment> {
    let prepared = Scenario::paper(f64::from(side), Method::Coalition).prepare()?;
    let mut game =
        CoalitionFormation::with_reading(Arc::clone(&prepared.grid), &prepared.depots, &prepared.starts, reading);
    Ok(game.run_to_end())
}

/// How far a reading's figures lie from the paper's: the relative error of
/// switches and of iterations, summed over the configurations, plus the
/// fairness shortfall below 0.98 up to 250 m and the distance to 0.76 at 400 m.
fn score(switches: &[usize], iterations: &[usize], jain_cells: &[f64]) -> f64 {
    let mut total = 0.0;
    for (k, &(side, _, _, _, sw, it)) in TABLE_ONE.iter().enumerate() {
        total += (switches[k] as f64 - sw as f64).abs() / sw as f64;
        total += (iterations[k] as f64 - it as f64).abs() / it as f64;
        match side {
            200 | 250 => total += (0.98 - jain_cells[k]).max(0.0),
            400 => total += (jain_cells[k] - 0.76).abs(),
            _ => {}
        }
    }
    total
}

/// Every reading of Algorithm 2 against the paper's figures, best first.
pub fn readings_table() -> String {
    let mut runs: Vec<ReadingRun> = Reading::all()
        .into_iter()
        .filter_map(|reading| {
            let mut run = ReadingRun { reading, switches: vec![], iterations: vec![], jain: vec![], score: 0.0 };
            for &(side, ..) in &TABLE_ONE {
                let a = play(side, reading).ok()?;
                run.switches.push(a.stats.switches);
                run.iterations.push(a.stats.rounds);
                run.jain.push(jain(&a.counts().iter().map(|&c| c as f64).collect::<Vec<_>>()));
            }
            run.score = score(&run.switches, &run.iterations, &run.jain);
            Some(run)
        })
        .collect();
    runs.sort_by(|a, b| a.score.total_cmp(&b.score));
    let join = |v: &[String]| v.join("/");
    let mut out = String::new();
    let _ = writeln!(out, "Readings of Algorithm 2 on the paper's configurations (200-400 m, 4 UAVs, r = 20 m):");
    let _ = writeln!(out, "switches, iterations and Jain's index on cells at 200/250/300/350/400 m; score: distance");
    let _ = writeln!(out, "to the paper's figures (0 = all of them; see docs/methods.md).\n");
    let _ = writeln!(
        out,
        "{:<52} {:<20} {:<11} {:<34} {:>6}",
        "reading", "switches", "iterations", "Jain (cells)", "score"
    );
    let paper_sw: Vec<String> = TABLE_ONE.iter().map(|r| r.4.to_string()).collect();
    let paper_it: Vec<String> = TABLE_ONE.iter().map(|r| r.5.to_string()).collect();
    let _ = writeln!(
        out,
        "{:<52} {:<20} {:<11} {:<34} {:>6}",
        "the paper (Table I, Fig. 6)",
        join(&paper_sw),
        join(&paper_it),
        ">=0.98/>=0.98/-/-/0.76",
        "-"
    );
    for (k, run) in runs.iter().enumerate() {
        let sw: Vec<String> = run.switches.iter().map(ToString::to_string).collect();
        let it: Vec<String> = run.iterations.iter().map(ToString::to_string).collect();
        let j: Vec<String> = run.jain.iter().map(|x| format!("{x:.3}")).collect();
        let mut label = run.reading.label();
        if run.reading == Reading::COALITION {
            label.push_str(" [coalition]");
        } else if run.reading == Reading::ALL_PLAYERS {
            label.push_str(" [coalition-all]");
        }
        let mark = if k == 0 { " <- best" } else { "" };
        let _ =
            writeln!(out, "{label:<52} {:<20} {:<11} {:<34} {:>6.3}{mark}", join(&sw), join(&it), join(&j), run.score);
    }
    out
}
