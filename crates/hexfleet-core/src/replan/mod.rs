//! Re-planning a mission from a moment: a UAV lost, one back early, one
//! added, cells a flight log shows as flown.
//!
//! At the moment `t` of the request ([`Request`]), the plan's
//! [`Motion`] gives what is flown and where every UAV is. Then:
//!
//! - a sortie that has landed by `t` stays as it was;
//! - the sortie in the air at `t` stays whole (the UAV finishes it),
//!   unless its UAV is lost (it keeps the cells flown by `t`, and flies no
//!   more), comes back (`back`), or every UAV comes back
//!   (`return_now`): then it keeps the cells flown and lands after the
//!   flight from where it is to its base;
//! - a sortie not begun by `t` is dropped, but for cells a log shows as
//!   flown already (kept, as the sortie's part flown ahead of the schedule);
//! - every other cell is *open*, and the open cells are shared over the
//!   UAVs left (the added ones too) for the least makespan from `t`: a
//!   sweep around each base cut into one wedge a UAV, each as large as
//!   its UAV can fly by a common finish from when it is free
//!   ([`sweep`]); each wedge gets its tour (the scenario's tour setting)
//!   and its sorties within the endurance, the flown cells closed to them
//!   as the bases' cells are. The new sorties are scheduled from `t`,
//!   each UAV once it has landed from the sortie it finishes.
//!
//! The new plan holds the flown part and the new sorties, its
//! [`Replanned`] record the moment, the events and where each UAV's
//! resumed sorties begin; its exports are the resume missions only. Cells
//! flown before `t` are never flown again. Its metrics count a cut sortie
//! as the closed tour over the cells it flew.

mod log;
mod sweep;
mod tlog;

pub use log::{MAX_LOG_BYTES, read_csv_log, read_log};
pub use tlog::read_tlog;

use std::sync::Arc;

use glam::DVec2;

use crate::assign::{Method, UavId};
use crate::assignment::{AssignStats, Assignment};
use crate::cells::CellId;
use crate::depots::Depots;
use crate::error::ReplanError;
use crate::events::{Event, Replanned};
use crate::fleet::{Uav, UavType};
use crate::metrics::{BaseDistances, area_bounds_from, clock, work_bound_s};
use crate::motion::{Activity, Motion};
use crate::plan::{Plan, SCHEMA_VERSION};
use crate::scenario::{Prepared, Scenario};
use crate::schedule::SortieSlot;
use crate::step::StepMachine;
use crate::tour::Tour;

/// The factor within which a re-plan's makespan from its moment stays of
/// the lower bound it reports (the open cells flown by the UAVs left, each
/// from when it is free; pads and batteries not counted): the tests hold
/// re-plans to it.
pub const BOUND_FACTOR: f64 = 2.0;

/// Cells a flight log shows as flown.
#[derive(Debug, Clone, PartialEq)]
pub struct FlownCells {
    /// Where they come from (a file name).
    pub source: String,
    /// The cells, ascending.
    pub cells: Vec<CellId>,
}

/// What to re-plan from.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Request {
    /// The moment, seconds from the mission's start.
    pub at_s: f64,
    /// UAVs lost at that moment.
    pub lost: Vec<usize>,
    /// UAVs coming back at once (they may fly again).
    pub back: Vec<usize>,
    /// New UAVs, each a copy of the given UAV's type at its base.
    pub added: Vec<usize>,
    /// Cells a flight log shows as flown.
    pub flown: Option<FlownCells>,
    /// Every UAV in the air comes back at once (else each finishes its
    /// current sortie).
    pub return_now: bool,
}

/// Reads a moment: `H:MM:SS`, `MM:SS` or seconds.
///
/// ```
/// use hexfleet_core::replan::parse_time;
/// assert_eq!(parse_time("0:05:30").unwrap(), 330.0);
/// assert_eq!(parse_time("12:00").unwrap(), 720.0);
/// assert_eq!(parse_time("90.5").unwrap(), 90.5);
/// assert!(parse_time("1:75:00").is_err());
/// ```
pub fn parse_time(text: &str) -> Result<f64, ReplanError> {
    let bad = || ReplanError::BadTime(text.to_string());
    let parts: Vec<&str> = text.trim().split(':').collect();
    let number = |s: &str| s.trim().parse::<f64>().ok().filter(|x| x.is_finite() && *x >= 0.0);
    let seconds = match parts.as_slice() {
        [s] => number(s).ok_or_else(bad)?,
        [m, s] => {
            let (m, s) = (number(m).ok_or_else(bad)?, number(s).ok_or_else(bad)?);
            if s >= 60.0 {
                return Err(bad());
            }
            m * 60.0 + s
        }
        [h, m, s] => {
            let (h, m, s) = (number(h).ok_or_else(bad)?, number(m).ok_or_else(bad)?, number(s).ok_or_else(bad)?);
            if m >= 60.0 || s >= 60.0 {
                return Err(bad());
            }
            h * 3600.0 + m * 60.0 + s
        }
        _ => return Err(bad()),
    };
    Ok(seconds)
}

/// What is kept of one UAV's plan at the moment of a re-plan.
struct Kept {
    sorties: Vec<Tour>,
    slots: Vec<SortieSlot>,
}

/// Re-plans `plan` from `request`'s moment (see the module's notes). The
/// plan is not changed; bad requests are refused with an error naming
/// what is wrong.
pub fn replan(plan: &Plan, request: &Request) -> Result<Plan, ReplanError> {
    if plan.terrain.is_some() {
        return Err(ReplanError::Terrain);
    }
    let motion = Motion::new(plan).map_err(|e| ReplanError::Plan(e.to_string()))?;
    let at = request.at_s;
    let n = plan.sorties.len();
    let prior = plan.replan.as_ref();
    let (first, end) = motion.span_s();
    let start = prior.map_or(first, |r| r.at_s);
    if !(at.is_finite() && at >= start && at <= end) {
        return Err(ReplanError::TimeOutside { at: clock(at), start: clock(start), end: clock(end) });
    }
    let lost_before: Vec<(usize, f64, [f64; 2])> = prior.map(Replanned::lost).unwrap_or_default();
    check_ids(request, n, &lost_before, &motion)?;
    let flown = flown_by(plan, &motion, request)?;
    let grid = plan.scenario.prepare_with(plan.area.as_ref())?.grid;
    let state = motion.at(at);
    let mut events: Vec<Event> = prior.map(|r| r.events.clone()).unwrap_or_default();
    let flying = plan.flown().map_err(|e| ReplanError::Plan(e.to_string()))?;
    let fleet = flying.fleet.resolve(flying.uavs, &flying.mission)?;
    let mut kept: Vec<Kept> = Vec::with_capacity(n);
    for u in 0..n {
        let here = state.uavs.get(u).map_or(DVec2::ZERO, |s| s.at);
        let fate = if lost_before.iter().any(|l| l.0 == u) {
            Fate::LostBefore
        } else if request.lost.contains(&u) {
            events.push(Event::Lost { uav: u, at_s: at, x_m: here.x, y_m: here.y });
            Fate::Lost
        } else if request.back.contains(&u) || request.return_now {
            if request.back.contains(&u) {
                events.push(Event::Back { uav: u, at_s: at, x_m: here.x, y_m: here.y });
            }
            let base = plan.sorties[u].first().and_then(|s| s.first()).map_or(here, |&h| grid.point(h));
            let leg_s = match fleet.get(u) {
                // In a wind, each stretch at its ground speed.
                Some(v) if v.wind.is_some() => {
                    let mut path = vec![here];
                    path.extend(grid.area().map(|a| a.router().leg_bends(here, base)).unwrap_or_default());
                    path.push(base);
                    path.windows(2).map(|w| v.straight_s(w[0], w[1])).sum()
                }
                v => {
                    let leg = grid.area().map_or_else(|| here.distance(base), |a| a.router().leg_m(here, base));
                    leg / v.map_or(1.0, |v| v.speed_mps)
                }
            };
            Fate::Back { landing_s: at + leg_s }
        } else {
            Fate::Flies
        };
        kept.push(keep(plan, u, at, fate, &flown));
    }
    if let Some(log) = &request.flown {
        events.push(Event::Flown { source: log.source.clone(), cells: log.cells.clone() });
    }
    let lost = |u: usize| request.lost.contains(&u) || lost_before.iter().any(|l| l.0 == u);
    let left: Vec<usize> = (0..n).filter(|&u| !lost(u)).chain(n..n + request.added.len()).collect();
    let mut scenario = flying.clone();
    scenario.fleet.only_needed = false;
    add_uavs(&mut scenario, plan, &fleet, &request.added, &mut events);
    resume(plan, &scenario, kept, &left, at, request, events)
}

/// What becomes of a UAV's sortie in the air at the moment.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Fate {
    /// Lost at an earlier re-plan: everything stays as it was.
    LostBefore,
    /// Lost now.
    Lost,
    /// Comes back now, landing then.
    Back { landing_s: f64 },
    /// Finishes its sortie.
    Flies,
}

/// Whether each cell is flown by the moment: by the schedule, or by the log.
fn flown_by(plan: &Plan, motion: &Motion, request: &Request) -> Result<Vec<bool>, ReplanError> {
    let cells = plan.cells.len();
    let mut flown: Vec<bool> = (0..cells as CellId).map(|c| motion.flown(c, request.at_s)).collect();
    let Some(log) = &request.flown else { return Ok(flown) };
    for &c in &log.cells {
        let base = plan.bases.iter().any(|b| b.cell == Some(c));
        match flown.get_mut(c as usize) {
            Some(f) if !base => *f = true,
            _ => {
                let reason = format!("cell {c} is not a cell to visit (the plan has cells 0 to {})", cells - 1);
                return Err(ReplanError::OtherPlan { source_name: log.source.clone(), reason });
            }
        }
    }
    Ok(flown)
}

/// What is kept of UAV `u`'s sorties at `at` (see the module's notes).
fn keep(plan: &Plan, u: usize, at: f64, fate: Fate, flown: &[bool]) -> Kept {
    let mut keep = Kept { sorties: Vec::new(), slots: Vec::new() };
    for (k, sortie) in plan.sorties[u].iter().enumerate() {
        let Some(slot) = plan.schedule.uavs.get(u).and_then(|s| s.get(k)) else { continue };
        let done = slot.lost || slot.landing_s <= at;
        let in_air = slot.takeoff_s <= at && !done;
        let mut slot = slot.clone();
        let whole = fate == Fate::LostBefore || done || (in_air && fate == Fate::Flies);
        let cells: Vec<CellId> = if whole {
            sortie[1..].to_vec()
        } else {
            sortie[1..].iter().copied().filter(|&c| flown[c as usize]).collect()
        };
        match fate {
            Fate::Lost if in_air => {
                slot.lost = true;
                slot.landing_s = at;
                slot.landing_pad = None;
            }
            Fate::Back { landing_s } if in_air => slot.landing_s = landing_s,
            _ => {}
        }
        // A UAV called back before its sortie's first cell still flies home:
        // its sortie is kept, the base alone, for its landing's slot.
        let called_back = in_air && matches!(fate, Fate::Back { .. });
        if cells.is_empty() && !called_back {
            continue;
        }
        let mut tour = Vec::with_capacity(cells.len() + 1);
        tour.push(sortie[0]);
        tour.extend(cells);
        keep.sorties.push(tour);
        keep.slots.push(slot);
    }
    keep
}

/// The re-planned plan: each UAV's kept part, then the open cells planned
/// over the UAVs `left` of `scenario` (the added ones included), scheduled
/// from `at`.
fn resume(
    plan: &Plan,
    scenario: &Scenario,
    kept: Vec<Kept>,
    left: &[usize],
    at: f64,
    request: &Request,
    events: Vec<Event>,
) -> Result<Plan, ReplanError> {
    let cells = plan.cells.len();
    let mut closed = vec![false; cells];
    for c in plan.bases.iter().filter_map(|b| b.cell) {
        closed[c as usize] = true;
    }
    for k in &kept {
        for s in &k.sorties {
            for &c in &s[1..] {
                closed[c as usize] = true;
            }
        }
    }
    let open = closed.iter().filter(|&&c| !c).count();
    if open > 0 && left.is_empty() {
        return Err(ReplanError::EveryUavLost { open });
    }
    let prepared = scenario.prepare_with(plan.area.as_ref())?;
    // When each UAV left is free for new sorties, from the moment.
    let ready: Vec<f64> = left
        .iter()
        .map(|&u| {
            let last = kept.get(u).and_then(|k| k.slots.last());
            last.map_or(0.0, |s| (s.landing_s + prepared.turnaround_s - at).max(0.0))
        })
        .collect();
    let (new_sorties, new_starts, lower_bound) = if open == 0 {
        (vec![Vec::new(); left.len()], vec![None; left.len()], 0.0)
    } else {
        plan_open(scenario, &prepared, left, &closed, &ready)?
    };
    let n = plan.sorties.len();
    let total = n + request.added.len();
    let mut sorties: Vec<Vec<Tour>> = Vec::with_capacity(total);
    let mut fixed: Vec<Vec<SortieSlot>> = Vec::with_capacity(total);
    let mut resume = Vec::with_capacity(total);
    let mut kept = kept.into_iter();
    for u in 0..total {
        let Kept { sorties: mut mine, slots } = kept.next().unwrap_or(Kept { sorties: Vec::new(), slots: Vec::new() });
        resume.push(mine.len());
        if let Some(i) = left.iter().position(|&l| l == u) {
            mine.extend(new_sorties[i].iter().cloned());
        }
        sorties.push(mine);
        fixed.push(slots);
    }
    let mut owner: Vec<Option<UavId>> = vec![None; cells];
    for (u, list) in sorties.iter().enumerate() {
        for s in list {
            for &c in &s[1..] {
                owner[c as usize] = Some(u as UavId);
            }
        }
    }
    let mut starts = plan.starts.clone();
    for (i, &u) in left.iter().enumerate() {
        if u >= n {
            // (A points mission's UAVs start from their depots.)
            let depot = prepared.depots.home(u);
            starts.push(if prepared.grid.is_points() { depot } else { new_starts[i].unwrap_or(depot) });
        }
    }
    let stats = AssignStats {
        rounds: plan.metrics.rounds,
        switches: plan.metrics.switches,
        reassigned: plan.metrics.reassigned,
    };
    let assignment = Assignment { depots: prepared.depots.clone(), starts, owner, stats, tours_hint: None };
    let mut out = Plan::assemble(scenario, &prepared, assignment, sorties);
    out.schedule = crate::assembly::scheduled(&mut out.metrics, &prepared, &fixed, at);
    let fixed_end = fixed.iter().filter_map(|s| s.last()).map(|s| s.landing_s).fold(at, f64::max);
    out.replan = Some(Replanned {
        at_s: at,
        events,
        return_now: request.return_now,
        resume,
        open_cells: open,
        makespan_from_s: out.schedule.makespan_s() - at,
        lower_bound_from_s: lower_bound.max(fixed_end - at),
    });
    out.schema_version = SCHEMA_VERSION;
    Ok(out)
}

/// Checks the request's UAV ids: each exists, is not lost, is given once;
/// one that comes back is in the air.
fn check_ids(
    request: &Request,
    n: usize,
    lost_before: &[(usize, f64, [f64; 2])],
    motion: &Motion,
) -> Result<(), ReplanError> {
    let last = n.saturating_sub(1);
    let named: Vec<usize> = request.lost.iter().chain(&request.back).copied().collect();
    for (i, &u) in named.iter().chain(&request.added).enumerate() {
        if u >= n {
            return Err(ReplanError::NoSuchUav { uav: u, last });
        }
        if let Some(&(_, since, _)) = lost_before.iter().find(|l| l.0 == u) {
            return Err(ReplanError::AlreadyLost { uav: u, since: clock(since) });
        }
        if i < named.len() && named[..i].contains(&u) {
            return Err(ReplanError::Twice { uav: u });
        }
    }
    for &u in &request.back {
        if !matches!(motion.uav_at(u, request.at_s).activity, Activity::Flying { .. }) {
            return Err(ReplanError::NotInTheAir { uav: u, at: clock(request.at_s) });
        }
    }
    Ok(())
}

/// Adds a copy of UAV `like`'s type at its base for each of `added`: a
/// uniform fleet at one base grows; otherwise the fleet is listed, each
/// UAV naming its base.
fn add_uavs(scenario: &mut Scenario, plan: &Plan, fleet: &[Uav], added: &[usize], events: &mut Vec<Event>) {
    if added.is_empty() {
        return;
    }
    let base_of = |u: usize| plan.bases.iter().position(|b| b.uavs.contains(&u)).unwrap_or(0);
    let listed = |u: usize, v: &Uav| UavType {
        name: v.name.clone(),
        speed_mps: v.speed_mps,
        hover_s: v.hover_s,
        max_wind_mps: v.max_wind_mps,
        endurance_s: v.endurance_s,
        climb_mps: v.climb_mps,
        descent_mps: v.descent_mps,
        base: (plan.bases.len() > 1).then(|| plan.bases[base_of(u)].name.clone()),
        batteries: v.batteries,
    };
    let uniform = scenario.fleet.uavs.is_empty() && plan.bases.len() < 2;
    if !uniform && scenario.fleet.uavs.is_empty() {
        scenario.fleet.uavs = fleet.iter().enumerate().map(|(u, v)| listed(u, v)).collect();
        scenario.fleet.endurance_s = None;
        scenario.fleet.batteries = None;
        scenario.fleet.max_wind_mps = None;
        scenario.uavs_per_base.clear();
    }
    for &like in added {
        let index = scenario.uavs;
        let name = format!("UAV {index}");
        if !uniform && let Some(v) = fleet.get(like) {
            scenario.fleet.uavs.push(UavType { name: name.clone(), ..listed(like, v) });
        }
        scenario.uavs += 1;
        events.push(Event::Added { name, like, base: base_of(like) });
    }
}

/// Plans the cells not `closed` over the UAVs `left` of `prepared` (the
/// sweep, then tours and sorties): each one's new sorties and start cell
/// (by its place in `left`), and a lower bound on the makespan of that part from
/// the moment, each UAV free `ready[i]` seconds after it: the area's bound
/// for the open cells, the work bound and the reach of the farthest open
/// cell with those delays ([`crate::metrics::work_bound_s`]).
#[allow(clippy::type_complexity)]
fn plan_open(
    scenario: &Scenario,
    prepared: &Prepared,
    left: &[usize],
    closed: &[bool],
    ready: &[f64],
) -> Result<(Vec<Vec<Tour>>, Vec<Option<CellId>>, f64), ReplanError> {
    let mut bases = prepared.bases.clone();
    for base in &mut bases {
        base.uavs = left.iter().enumerate().filter(|&(_, u)| base.uavs.contains(u)).map(|(i, _)| i).collect();
    }
    let uavs: Vec<Uav> = left.iter().map(|&u| prepared.uavs[u].clone()).collect();
    let closed: Vec<CellId> = (0..closed.len() as CellId).filter(|&c| closed[c as usize]).collect();
    // The flown cells closed as the bases' cells are; each UAV starts at
    // its base (the sweep gives it its start).
    let homes: Vec<CellId> = left.iter().map(|&u| prepared.depots.home(u)).collect();
    let occupied = bases.iter().filter_map(|b| b.cell).chain(closed.iter().copied()).collect();
    let depots = Depots::new(homes.clone(), occupied);
    crate::sortie::check_reachable(&prepared.grid, &depots, &[], &uavs)?;
    let sub = Prepared {
        grid: Arc::clone(&prepared.grid),
        bases,
        depots,
        starts: homes,
        uavs,
        turnaround_s: prepared.turnaround_s,
    };
    // Distances from the bases themselves (not from the closed cells).
    let bases_only = Depots::new(sub.depots.homes().to_vec(), sub.bases.iter().filter_map(|b| b.cell).collect());
    let area = BaseDistances::among(&sub.grid, &bases_only, |c| !sub.depots.occupies(c));
    let turnaround = sub.turnaround_s;
    let farthest = area.farthest_m();
    let reach = area
        .bounded_uavs(&sub.uavs)
        .iter()
        .zip(ready)
        .map(|(u, r)| r + 2.0 * farthest / u.speed_mps + u.hover_s)
        .fold(f64::INFINITY, f64::min);
    let bound = area_bounds_from(&area, &sub.uavs, turnaround)
        .makespan_s
        .max(work_bound_s(&area, &sub.uavs, turnaround, ready))
        .max(if reach.is_finite() { reach } else { 0.0 });
    let mut assignment = sweep::sweep(&sub, ready);
    crate::sortie::reassign_unreachable(&sub.grid, &mut assignment, &sub.uavs);
    let mut part = scenario.clone();
    part.method = Method::Balanced;
    part.uavs = left.len();
    if !part.fleet.uavs.is_empty() {
        part.fleet.uavs = left.iter().map(|&u| scenario.fleet.uavs[u].clone()).collect();
    }
    let tours = crate::run::tour_planner(&part, &sub, &assignment).run_to_end();
    let mut sorties = crate::run::sortie_planner(&sub, tours).run_to_end();
    let mut starts: Vec<Option<CellId>> = assignment.starts.iter().map(|&s| Some(s)).collect();
    // Up to a size, the balanced method too (its seed grows from the
    // bases through open cells only, which scattered open cells make slow
    // and poor on large fields): the one that ends first is kept.
    if closed.len() < sub.grid.len() && sub.grid.len() - closed.len() <= BALANCED_UP_TO_CELLS {
        let (bases, uavs) = (sub.bases.clone(), sub.uavs.clone());
        if let Ok(placed) = Prepared::place_closing(Arc::clone(&sub.grid), bases, uavs, sub.turnaround_s, &closed)
            && let Ok(mut run) = crate::run::PlanRun::with_prepared(&part, placed)
        {
            let balanced = run.run_to_end();
            if finish(&sub, &balanced.sorties, ready) < finish(&sub, &sorties, ready) {
                sorties.clone_from(&balanced.sorties);
                starts = balanced.starts.iter().map(|&s| Some(s)).collect();
            }
        }
    }
    for list in &mut sorties {
        list.retain(|s| s.len() > 1);
    }
    Ok((sorties, starts, bound))
}

/// Open cells up to which a re-plan also tries the balanced method.
const BALANCED_UP_TO_CELLS: usize = 5_000;

/// When the last of `sorties` ends, each UAV's flown back to back from
/// `ready` (pads not counted), seconds from the moment.
fn finish(sub: &Prepared, sorties: &[Vec<Tour>], ready: &[f64]) -> f64 {
    sorties
        .iter()
        .enumerate()
        .map(|(i, list)| {
            let uav = &sub.uavs[i];
            let flights: f64 = list.iter().map(|s| crate::sortie::sortie_time_s(&sub.grid, s, uav)).sum();
            ready[i] + flights + sub.turnaround_s * list.len().saturating_sub(1) as f64
        })
        .fold(0.0, f64::max)
}
