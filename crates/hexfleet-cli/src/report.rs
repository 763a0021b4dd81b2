//! `hexfleet plan`: per-UAV table and fleet metrics.

use anyhow::{Context, Result};
use hexfleet_core::io::write_atomic;
use hexfleet_core::metrics::clock;
use hexfleet_core::{Plan, PlanError};

use crate::args::PlanArgs;
use crate::timed::{self, Timings, human};

/// Runs `hexfleet plan`.
pub fn plan(args: &PlanArgs) -> Result<()> {
    let scenario = args.scenario();
    let (plan, timings) = timed::plan(&scenario).map_err(|e| anyhow::anyhow!("{}: {e}", flag_for(&e)))?;
    let json = plan.to_json();
    if let Some(path) = &args.out {
        write_atomic(path, json.as_bytes()).with_context(|| format!("cannot write --out {}", path.display()))?;
    }
    if args.json {
        print!("{json}");
    } else {
        print!("{}", render(&plan, &timings));
        if let Some(path) = &args.out {
            println!("plan written to {}", path.display());
        }
    }
    Ok(())
}

/// The command-line flag behind a core error.
fn flag_for(err: &PlanError) -> &'static str {
    match err {
        PlanError::InvalidValue { field: "radius_m", .. } => "--radius",
        PlanError::InvalidValue { field: "origin_lat_deg", .. } => "--lat",
        PlanError::InvalidValue { field: "origin_lon_deg", .. } => "--lon",
        PlanError::InvalidValue { field: "heading_deg", .. } => "--heading",
        PlanError::InvalidValue { field: "altitude_m", .. } => "--altitude",
        PlanError::InvalidValue { field: "speed_mps", .. } => "--speed",
        PlanError::InvalidValue { field: "hover_s", .. } => "--hover",
        PlanError::InvalidValue { .. } | PlanError::EmptyGrid { .. } => "--area",
        PlanError::TooManyCells { .. } => "--area/--radius",
        PlanError::NoSuchSink { .. } => "--sink",
        PlanError::InvalidUavCount { .. } => "--uavs",
    }
}

/// The human-readable report of a plan.
pub fn render(plan: &Plan, timings: &Timings) -> String {
    use std::fmt::Write as _;
    let s = &plan.scenario;
    let m = &plan.metrics;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "area {} m x {} m, r = {} m, {} layout, {} cells, sink {}, {} UAVs, {} formation",
        s.length_m,
        s.width_m,
        s.radius_m,
        s.layout.name(),
        plan.cells.len(),
        plan.sink,
        s.uavs,
        s.method.name()
    );
    let _ = writeln!(out);
    let _ = writeln!(
        out,
        "{:>4} {:>6} {:>6} {:>12} {:>7} {:>10}",
        "UAV", "start", "cells", "distance_m", "share", "flight"
    );
    for (uav, u) in m.per_uav.iter().enumerate() {
        let share = if m.total_distance_m > 0.0 { 100.0 * u.distance_m / m.total_distance_m } else { 0.0 };
        let _ = writeln!(
            out,
            "{uav:>4} {:>6} {:>6} {:>12.1} {share:>6.1}% {:>10}",
            plan.starts[uav],
            u.cells,
            u.distance_m,
            clock(u.flight_time_s)
        );
    }
    let _ = writeln!(out);
    let _ = writeln!(out, "Jain (cells)        {:.4}", m.jain_cells);
    let _ = writeln!(out, "Jain (distance)     {:.4}", m.jain_distance);
    let _ = writeln!(out, "average distance    {:.1} m", m.average_distance_m);
    let _ = writeln!(out, "longest tour        {:.1} m", m.max_distance_m);
    let _ = writeln!(out, "total distance      {:.1} m", m.total_distance_m);
    let _ = writeln!(out, "lattice lower bound {:.1} m (efficiency {:.3})", m.lower_bound_m, m.efficiency);
    let _ = writeln!(
        out,
        "mission time        {} (longest flight; {} m/s, {} s hover a cell)",
        clock(m.max_flight_time_s),
        s.mission.speed_mps,
        s.mission.hover_s
    );
    let _ = writeln!(out, "rounds {}, switches {}", m.rounds, m.switches);
    let _ = writeln!(out, "assignment time     {}", human(timings.assign));
    let _ = writeln!(out, "tour time           {}", human(timings.tours));
    out
}
