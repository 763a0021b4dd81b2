//! The rows of `hexfleet bench` that hold the planner to its goals: whole
//! plans at 1,000,000 and 100,000 cells against their time budgets, and
//! fields with a no-fly zone beside the sink against the open field.

use std::time::Duration;

use anyhow::Result;
use hexfleet_core::base::{BaseSpec, Place};
use hexfleet_core::fields::{ZoneBySink, square_with_zone};
use hexfleet_core::{Method, Plan, Scenario};

use crate::timed::{self, human};

/// A performance goal: a whole `hexfleet plan` of a square field, 16 UAVs.
struct Goal {
    /// Side of the square, metres (`--area SIDExSIDE`).
    side_m: f64,
    method: Method,
    /// Runs whose median counts.
    runs: usize,
    /// The budget of the median whole plan (none: a row to compare with).
    budget: Option<Duration>,
    /// Bases: one at the default sink, or four, at the centres of the
    /// square's quarters (its UAVs spread four a base).
    bases: usize,
}

/// The goals: about 1,000,000 cells with cluster formation (8 s) and the
/// balanced method (10 s), one run each, coalition formation beside them
/// (no budget), and about 100,000 cells with the balanced method (1.5 s,
/// median of five), and with four bases (3 s, median of three).
const GOALS: [Goal; 5] = [
    Goal { side_m: 32_200.0, method: Method::Cluster, runs: 1, budget: Some(Duration::from_secs(8)), bases: 1 },
    Goal { side_m: 32_200.0, method: Method::Coalition, runs: 1, budget: None, bases: 1 },
    Goal { side_m: 32_200.0, method: Method::Balanced, runs: 1, budget: Some(Duration::from_secs(10)), bases: 1 },
    Goal { side_m: 10_200.0, method: Method::Balanced, runs: 5, budget: Some(Duration::from_millis(1500)), bases: 1 },
    Goal { side_m: 10_200.0, method: Method::Balanced, runs: 3, budget: Some(Duration::from_secs(3)), bases: 4 },
];

/// The scenario of `goal`: 16 UAVs over its square.
fn scenario_of(goal: &Goal) -> Scenario {
    let mut scenario = Scenario { uavs: 16, ..Scenario::paper(goal.side_m, goal.method) };
    if goal.bases == 4 {
        let q = goal.side_m / 4.0;
        scenario.bases =
            [(1.0, 1.0, "south-west"), (3.0, 1.0, "south-east"), (1.0, 3.0, "north-west"), (3.0, 3.0, "north-east")]
                .iter()
                .map(|&(x, y, name)| BaseSpec {
                    name: name.into(),
                    at: Place::Local { x_m: x * q, y_m: y * q },
                    pads: None,
                })
                .collect();
    }
    scenario
}

/// The whole plan's wall time (tessellation, assignment, tours, sorties).
fn whole(t: &timed::Timings) -> Duration {
    t.prepare + t.assign + t.tours + t.sorties
}

/// The goal rows: each goal's median whole-plan time, whether it is met,
/// and the plan's longest tour and total distance (so that a faster plan
/// is seen not to be a worse one). `runs` overrides each goal's own count.
pub fn goal_rows(runs: Option<usize>, json: bool) -> Result<()> {
    if !json {
        outln!(
            "\ngoals: whole plans (hexfleet plan --area SIDExSIDE --uavs 16), median of the runs\n{:>8} {:>4} {:>5} {:<10} {:>4} {:>9} {:>9} {:>8} {:>7} {:>8} {:>12} {:>14}",
            "cells",
            "UAVs",
            "bases",
            "method",
            "runs",
            "median",
            "assign",
            "budget",
            "met",
            "peak MiB",
            "longest m",
            "total m"
        );
    }
    for goal in &GOALS {
        let scenario = scenario_of(goal);
        let runs = runs.unwrap_or(goal.runs).max(1);
        let mut times = Vec::with_capacity(runs);
        let mut assign = Vec::with_capacity(runs);
        let mut plan: Option<Plan> = None;
        let tracked = crate::memory::reset_peak();
        for _ in 0..runs {
            let (p, t) = timed::plan(&scenario)?;
            times.push(whole(&t));
            assign.push(t.assign);
            plan = Some(p);
        }
        times.sort_unstable();
        assign.sort_unstable();
        let (median, assign) = (times[runs / 2], assign[runs / 2]);
        let Some(plan) = plan else { continue };
        let m = &plan.metrics;
        let met = goal.budget.map(|b| median <= b);
        let peak = if tracked { crate::memory::peak_mib() } else { None };
        if json {
            let row = serde_json::json!({
                "table": "goals",
                "cells": plan.cells.len(),
                "uavs": 16,
                "bases": goal.bases,
                "peak_mib": peak,
                "method": goal.method.name(),
                "runs": runs,
                "median_s": median.as_secs_f64(),
                "times_s": times.iter().map(Duration::as_secs_f64).collect::<Vec<_>>(),
                "assign_s": assign.as_secs_f64(),
                "budget_s": goal.budget.map(|b| b.as_secs_f64()),
                "met": met,
                "max_distance_m": m.max_distance_m,
                "total_distance_m": m.total_distance_m,
            });
            outln!("{row}");
            continue;
        }
        outln!(
            "{:>8} {:>4} {:>5} {:<10} {runs:>4} {:>9} {:>9} {:>8} {:>7} {:>8} {:>12.1} {:>14.1}",
            plan.cells.len(),
            16,
            goal.bases,
            goal.method.name(),
            human(median),
            human(assign),
            goal.budget.map_or_else(|| "-".to_string(), human),
            match met {
                Some(true) => "yes",
                Some(false) => "NO",
                None => "-",
            },
            peak.map_or_else(|| "-".to_string(), |p| format!("{p:.0}")),
            m.max_distance_m,
            m.total_distance_m
        );
    }
    crate::terrain_goal::terrain_row(json)?;
    crate::replan_goal::replan_row(json)
}

/// Fields with a no-fly zone beside the sink: a 1 km square, the sink at
/// its centre, open, with a 40 m × 800 m wall 40 m east of the sink, or
/// with a 200 m square zone there, each with 4 and 8 UAVs, balanced: Jain on
/// distance and the longest tour against its lower bound (which counts the
/// detours around the zones). With `save`, each plan is also written there
/// as `zone-NAME-UAVS.json` (to open in the app).
pub fn zone_field_rows(json: bool, save: Option<&std::path::Path>) -> Result<()> {
    if !json {
        outln!(
            "\nno-fly zone beside the sink: 1 km square, sink at the centre, balanced\n{:<7} {:>5} {:>5} {:>8} {:>10} {:>10} {:>7} {:>11} {:>8}",
            "zone",
            "cells",
            "UAVs",
            "J(dist)",
            "longest m",
            "bound m",
            "gap",
            "total m",
            "time"
        );
    }
    for zone in ZoneBySink::ALL {
        for uavs in [4, 8] {
            let scenario = square_with_zone(1000.0, zone, uavs, Method::Balanced)?;
            let (plan, t) = timed::plan(&scenario)?;
            if let Some(dir) = save {
                let path = dir.join(format!("zone-{}-{uavs}.json", zone.name()));
                hexfleet_core::io::write_atomic(&path, plan.to_json().as_bytes())?;
            }
            let m = &plan.metrics;
            let gap = m.max_distance_m / m.longest_lower_bound_m.max(1e-9);
            if json {
                let row = serde_json::json!({
                    "table": "zone_by_sink",
                    "zone": zone.name(),
                    "cells": plan.cells.len(),
                    "uavs": uavs,
                    "jain_distance": m.jain_distance,
                    "max_distance_m": m.max_distance_m,
                    "longest_lower_bound_m": m.longest_lower_bound_m,
                    "total_distance_m": m.total_distance_m,
                    "time_s": whole(&t).as_secs_f64(),
                });
                outln!("{row}");
                continue;
            }
            outln!(
                "{:<7} {:>5} {uavs:>5} {:>8.3} {:>10.1} {:>10.1} {:>7.3} {:>11.1} {:>8}",
                zone.name(),
                plan.cells.len(),
                m.jain_distance,
                m.max_distance_m,
                m.longest_lower_bound_m,
                gap,
                m.total_distance_m,
                human(whole(&t))
            );
        }
    }
    Ok(())
}
