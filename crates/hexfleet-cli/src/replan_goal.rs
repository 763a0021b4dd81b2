//! The re-plan row of `hexfleet bench --goals`: about 100,000 cells, 16
//! UAVs with a 2,400 s endurance, balanced, one UAV lost at half time.

use std::time::{Duration, Instant};

use anyhow::Result;
use hexfleet_core::fleet::Fleet;
use hexfleet_core::replan::{Request, replan};
use hexfleet_core::{Method, Scenario};

use crate::timed::{self, human};

/// The goal for one re-plan.
const BUDGET: Duration = Duration::from_secs(2);

/// The re-plan row: the plan is made once, then re-planned with UAV 5
/// lost at half its makespan, median of three.
pub fn replan_row(json: bool) -> Result<()> {
    let mut scenario = Scenario { uavs: 16, ..Scenario::paper(10_200.0, Method::Balanced) };
    scenario.fleet = Fleet { endurance_s: Some(2400.0), ..Fleet::default() };
    let (plan, _) = timed::plan(&scenario)?;
    let at_s = plan.schedule.makespan_s() / 2.0;
    let request = Request { at_s, lost: vec![5], ..Request::default() };
    let runs = 3;
    let mut times = Vec::new();
    let mut last = None;
    for _ in 0..runs {
        let started = Instant::now();
        let new = replan(&plan, &request)?;
        times.push(started.elapsed());
        last = Some(new);
    }
    times.sort_unstable();
    let time = times[runs / 2];
    let Some(new) = last else { return Ok(()) };
    let record = new.replan.as_ref();
    let open = record.map_or(0, |r| r.open_cells);
    let ratio = record.map_or(1.0, |r| r.makespan_from_s / r.lower_bound_from_s.max(1e-9));
    let met = time <= BUDGET;
    if json {
        let row = serde_json::json!({
            "table": "replan",
            "cells": plan.cells.len(),
            "uavs": 16,
            "open_cells": open,
            "replan_s": time.as_secs_f64(),
            "budget_s": BUDGET.as_secs_f64(),
            "met": met,
            "makespan_from_s": record.map_or(0.0, |r| r.makespan_from_s),
            "bound_ratio": ratio,
        });
        outln!("{row}");
    } else {
        outln!(
            "\nre-plan: 16 UAVs (2,400 s), UAV 5 lost at half time, balanced, median of {runs}\n{:>8} {:>8} {:>10} {:>10} {:>8} {:>5}",
            "cells",
            "open",
            "re-plan",
            "budget",
            "vs bound",
            "met"
        );
        outln!(
            "{:>8} {open:>8} {:>10} {:>10} {ratio:>8.3} {:>5}",
            plan.cells.len(),
            human(time),
            human(BUDGET),
            if met { "yes" } else { "NO" }
        );
    }
    Ok(())
}
