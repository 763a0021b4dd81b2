//! Sorties: a UAV's cells flown as closed tours from its base, each within
//! the UAV's usable endurance, with a battery swap between two of them.
//!
//! A UAV's mission is planned route first, cluster second:
//! 1. **Route**: its whole tour, as without an endurance.
//! 2. **Split** ([`split`]): the tour's order cut into consecutive runs,
//!    each flown as one sortie, choosing the cuts that minimise the UAV's
//!    mission time (flight times plus a turnaround per extra sortie). This
//!    is a shortest path over the cut points; the sortie from cell `i` to
//!    cell `j` costs `A(i) + B(j)`, so the minimum over the feasible `i` for
//!    each `j` is a sliding-window minimum, kept in a monotone deque: O(n)
//!    for n cells. Extending a sortie never makes it shorter (the triangle
//!    inequality of flown distances), so the feasible `i` form a window
//!    that only moves forwards.
//! 3. **Improve** ([`plan_sorties`]): each sortie by 2-opt and Or-opt (from
//!    its split order, so it only gets shorter and stays feasible), then
//!    single cells moved to a neighbouring sortie of the same UAV where that
//!    shortens the mission and fits the receiving sortie's endurance (an
//!    emptied sortie saves its turnaround), then the optimal split of the
//!    sorties' concatenation again (never worse: the current sorties are one
//!    of its splits). Rounds repeat while the mission gets shorter (at most
//!    [`MAX_ROUNDS`]).
//!
//! A UAV without an endurance flies its tour as its only sortie.
//!
//! Mission time of a UAV = its sorties' flight times + one turnaround
//! between each two; the fleet's makespan is the largest.

use std::collections::{HashMap, VecDeque};
use std::sync::Arc;

use crate::assignment::{Assignment, UavId};
use crate::base::Base;
use crate::depots::Depots;
use crate::error::PlanError;
use crate::fleet::{Uav, fits};
use crate::grid::{CellId, Grid};
use crate::step::{Progress, STEP_WORK, Step, StepMachine};
use crate::tour::{Tour, TourOptions, optimise_tour_in, tour_length_m};

/// Improvement rounds at most.
pub const MAX_ROUNDS: usize = 2;
/// Gains below this many seconds are not moves.
const MIN_GAIN_S: f64 = 1e-7;

/// Flight time of the sortie `sortie` (the sink first, closed back to it).
pub fn sortie_time_s(grid: &Grid, sortie: &[CellId], uav: &Uav) -> f64 {
    if uav.wind.is_some() {
        return uav.sortie_time_s(grid, sortie, 0.0);
    }
    uav.flight_time_over_s(grid, tour_length_m(grid, sortie), sortie.get(1..).unwrap_or_default())
}

/// Mission time of sorties flown one after the other: their flight times
/// plus `turnaround_s` between each two.
pub fn mission_time_s(grid: &Grid, sorties: &[Tour], uav: &Uav, turnaround_s: f64) -> f64 {
    let flying: f64 = sorties.iter().map(|s| sortie_time_s(grid, s, uav)).sum();
    flying + turnaround_s * sorties.len().saturating_sub(1) as f64
}

/// The optimal split of `order` (cells in flying order, without the sink)
/// into consecutive sorties from `sink` within `uav`'s usable endurance,
/// minimising the mission time. Each sortie is returned with the sink
/// first. A cell that no sortie can hold (too far for the UAV alone) is the
/// error.
pub fn split(grid: &Grid, sink: CellId, order: &[CellId], uav: &Uav, turnaround_s: f64) -> Result<Vec<Tour>, CellId> {
    let n = order.len();
    if n == 0 {
        return Ok(Vec::new());
    }
    if uav.wind.is_some() {
        return split_in_wind(grid, sink, order, uav, turnaround_s);
    }
    let to_sink: Vec<f64> = order.iter().map(|&c| grid.distance_m(sink, c)).collect();
    let mut prefix = vec![0.0; n];
    for k in 1..n {
        prefix[k] = prefix[k - 1] + grid.distance_m(order[k - 1], order[k]);
    }
    let cuts = if grid.has_own_hovers() {
        // Points that ask for their own hover: `hovered[k]` over order[..k].
        let mut hovered = vec![0.0; n + 1];
        for k in 0..n {
            hovered[k + 1] = hovered[k] + uav.hover_at_s(grid.own_hover_s(order[k]));
        }
        let time = |i: usize, j: usize| {
            (to_sink[i] + (prefix[j] - prefix[i]) + to_sink[j]) / uav.speed_mps + (hovered[j + 1] - hovered[i])
        };
        let key = |value: &[f64], i: usize| value[i] + (to_sink[i] - prefix[i]) / uav.speed_mps - hovered[i];
        split_by(n, time, key, uav.usable_s, turnaround_s)
    } else {
        // Sortie over order[i..=j].
        let time = |i: usize, j: usize| uav.flight_time_s(to_sink[i] + (prefix[j] - prefix[i]) + to_sink[j], j - i + 1);
        // key(i) = value[i] + time(i, j) − (the part that depends on j only).
        let key =
            |value: &[f64], i: usize| value[i] + (to_sink[i] - prefix[i]) / uav.speed_mps - uav.hover_s * i as f64;
        split_by(n, time, key, uav.usable_s, turnaround_s)
    }
    .map_err(|j| order[j])?;
    Ok(sorties_at(&cuts, sink, order))
}

/// [`split`] for a UAV in a wind: every leg at its own ground speed, the
/// flight out to a sortie's first cell and back from its last each their
/// own way.
fn split_in_wind(
    grid: &Grid,
    sink: CellId,
    order: &[CellId],
    uav: &Uav,
    turnaround_s: f64,
) -> Result<Vec<Tour>, CellId> {
    let n = order.len();
    let out: Vec<f64> = order.iter().map(|&c| uav.leg_s(grid, sink, c)).collect();
    let back: Vec<f64> = order.iter().map(|&c| uav.leg_s(grid, c, sink)).collect();
    // prefix[k]: the legs along order[..=k]; hovered[k]: the hovers over order[..k].
    let mut prefix = vec![0.0; n];
    let mut hovered = vec![0.0; n + 1];
    for k in 0..n {
        if k > 0 {
            prefix[k] = prefix[k - 1] + uav.leg_s(grid, order[k - 1], order[k]);
        }
        hovered[k + 1] = hovered[k] + uav.hover_at_s(grid.own_hover_s(order[k]));
    }
    let time = |i: usize, j: usize| out[i] + (prefix[j] - prefix[i]) + back[j] + (hovered[j + 1] - hovered[i]);
    let key = |value: &[f64], i: usize| value[i] + out[i] - prefix[i] - hovered[i];
    let cuts = split_by(n, time, key, uav.usable_s, turnaround_s).map_err(|j| order[j])?;
    Ok(sorties_at(&cuts, sink, order))
}

/// The sorties of `order` cut at `cuts` (0 first, `n` last), each from `sink`.
fn sorties_at(cuts: &[usize], sink: CellId, order: &[CellId]) -> Vec<Tour> {
    cuts.windows(2)
        .map(|w| {
            let mut sortie = Vec::with_capacity(w[1] - w[0] + 1);
            sortie.push(sink);
            sortie.extend_from_slice(&order[w[0]..w[1]]);
            sortie
        })
        .collect()
}

/// The optimal split of `n` cells in flying order into consecutive
/// sorties, each within `usable_s`: `time(i, j)` is the flight time of
/// the sortie over cells `i..=j`, and `key(value, i)` the part of
/// `value[i] + time(i, j)` that does not depend on `j` (see the module
/// documentation). Returns the cut points (0 first, `n` last); the error
/// is a cell no sortie can hold.
pub(crate) fn split_by(
    n: usize,
    time: impl Fn(usize, usize) -> f64,
    key: impl Fn(&[f64], usize) -> f64,
    usable_s: f64,
    turnaround_s: f64,
) -> Result<Vec<usize>, usize> {
    // value[k]: the best mission (with a turnaround after every sortie) over order[..k].
    let mut value = vec![0.0; n + 1];
    let mut cut = vec![0usize; n + 1];
    let mut window: VecDeque<(usize, f64)> = VecDeque::new();
    let mut lo = 0;
    for j in 0..n {
        let k = key(&value, j);
        while window.back().is_some_and(|&(_, b)| b >= k) {
            window.pop_back();
        }
        window.push_back((j, k));
        while lo <= j && !fits(time(lo, j), usable_s) {
            lo += 1;
        }
        while window.front().is_some_and(|&(i, _)| i < lo) {
            window.pop_front();
        }
        let Some(&(i, _)) = window.front() else { return Err(j) };
        value[j + 1] = value[i] + time(i, j) + turnaround_s;
        cut[j + 1] = i;
    }
    let mut cuts = vec![n];
    let mut end = n;
    while end > 0 {
        end = cut[end];
        cuts.push(end);
    }
    cuts.reverse();
    Ok(cuts)
}

/// The sorties of one UAV whose tour is `tour` (the sink first): the tour
/// itself without an endurance, else the optimal split, improved (see the
/// module documentation).
pub fn plan_sorties(grid: &Grid, sink: CellId, tour: &[CellId], uav: &Uav, turnaround_s: f64) -> Vec<Tour> {
    if !uav.limited() || tour.len() <= 1 {
        return vec![tour.to_vec()];
    }
    let split_or_single = |order: &[CellId]| {
        // Cells out of reach are refused or handed over when the run is
        // prepared, so the split succeeds; were one left, every cell would
        // fly a sortie of its own (that cell's over the endurance, which the
        // plan's check refuses) rather than be dropped.
        split(grid, sink, order, uav, turnaround_s).unwrap_or_else(|_| order.iter().map(|&c| vec![sink, c]).collect())
    };
    let mut sorties = split_or_single(&tour[1..]);
    let mut best = mission_time_s(grid, &sorties, uav, turnaround_s);
    for _ in 0..MAX_ROUNDS {
        let options = TourOptions { or_opt: true, kicks: false };
        for sortie in &mut sorties {
            *sortie = optimise_tour_in(grid, sink, &sortie[1..], (options, uav.stretch()), Some(sortie));
        }
        relocate(grid, sink, &mut sorties, uav, turnaround_s);
        let joined: Vec<CellId> = sorties.iter().flat_map(|s| s[1..].iter().copied()).collect();
        let resplit = split_or_single(&joined);
        if mission_time_s(grid, &resplit, uav, turnaround_s) < mission_time_s(grid, &sorties, uav, turnaround_s) {
            sorties = resplit;
        }
        let now = mission_time_s(grid, &sorties, uav, turnaround_s);
        if now >= best - MIN_GAIN_S {
            break;
        }
        best = now;
    }
    sorties
}

/// Moves single cells to a neighbouring sortie where that shortens the
/// mission and fits the endurance, until no move helps (bounded).
fn relocate(grid: &Grid, sink: CellId, sorties: &mut Vec<Tour>, uav: &Uav, turnaround_s: f64) {
    let d = |a: CellId, b: CellId| grid.distance_m(a, b);
    // What flying through `c` between `a` and `b` adds to the flight.
    let detour_s = |a: CellId, c: CellId, b: CellId| match uav.wind {
        None => (d(a, c) + d(c, b) - d(a, b)) / uav.speed_mps,
        Some(_) => uav.leg_s(grid, a, c) + uav.leg_s(grid, c, b) - uav.leg_s(grid, a, b),
    };
    let mut times: Vec<f64> = sorties.iter().map(|s| sortie_time_s(grid, s, uav)).collect();
    let mut at: HashMap<CellId, (usize, usize)> = HashMap::new();
    for (k, s) in sorties.iter().enumerate() {
        for (p, &c) in s.iter().enumerate().skip(1) {
            at.insert(c, (k, p));
        }
    }
    let cells = at.len();
    let mut moves = 0;
    let mut moved = true;
    while moved && moves < 4 * cells {
        moved = false;
        for k in 0..sorties.len() {
            let mut p = 1;
            while p < sorties[k].len() {
                let s = &sorties[k];
                let c = s[p];
                let (prev, next) = (s[p - 1], s[(p + 1) % s.len()]);
                let saving = if s.len() == 2 {
                    times[k] + turnaround_s
                } else {
                    detour_s(prev, c, next) + uav.hover_at_s(grid.own_hover_s(c))
                };
                // Insertion points: next to the cell's neighbours in other
                // sorties, and next to the sink when the cell touches it.
                let mut anchors: Vec<(usize, usize)> =
                    grid.neighbours(c).filter_map(|nb| at.get(&nb).copied()).filter(|&(k2, _)| k2 != k).collect();
                // (Between points every point may go next to the base.)
                if grid.is_points() || grid.adjacent(c, sink) {
                    // (Not into an emptied sortie: its turnaround is saved already.)
                    anchors.extend((0..sorties.len()).filter(|&k2| k2 != k && sorties[k2].len() > 1).map(|k2| (k2, 0)));
                }
                let mut best: Option<(f64, usize, usize)> = None;
                for (k2, q) in anchors {
                    let t = &sorties[k2];
                    for e in [q, (q + t.len() - 1) % t.len()] {
                        let (u, w) = (t[e], t[(e + 1) % t.len()]);
                        let cost = detour_s(u, c, w) + uav.hover_at_s(grid.own_hover_s(c));
                        let gain = saving - cost;
                        if gain > MIN_GAIN_S
                            && fits(times[k2] + cost, uav.usable_s)
                            && best.is_none_or(|(g, bk, be)| {
                                gain > g || (gain.to_bits() == g.to_bits() && (k2, e) < (bk, be))
                            })
                        {
                            best = Some((gain, k2, e));
                        }
                    }
                }
                let Some((_, k2, e)) = best else {
                    p += 1;
                    continue;
                };
                sorties[k].remove(p);
                sorties[k2].insert(e + 1, c);
                for kk in [k, k2] {
                    times[kk] = sortie_time_s(grid, &sorties[kk], uav);
                    for (pp, &cc) in sorties[kk].iter().enumerate().skip(1) {
                        at.insert(cc, (kk, pp));
                    }
                }
                moves += 1;
                moved = true;
                // The cell now at `p` is the next one of this sortie.
            }
        }
    }
    sorties.retain(|s| s.len() > 1);
}

/// Gives cells whose owner cannot reach them (out, hover, back within its
/// usable endurance) to a UAV that can: the lowest-numbered capable owner
/// of a neighbouring cell, else the capable UAV whose start cell is nearest.
/// Returns how many cells moved. Every cell must be reachable by some UAV
/// (checked when the run is prepared).
pub fn reassign_unreachable(grid: &Grid, assignment: &mut Assignment, uavs: &[Uav]) -> usize {
    if uavs.iter().all(|u| !u.limited()) {
        return 0;
    }
    (0..grid.len() as CellId).filter(|&cell| reassign_cell(grid, assignment, uavs, cell)).count()
}

/// Gives `cell` to a UAV that can reach it if its owner cannot (as
/// [`reassign_unreachable`] does, cell by cell in id order); returns
/// whether it moved.
pub fn reassign_cell(grid: &Grid, assignment: &mut Assignment, uavs: &[Uav], cell: CellId) -> bool {
    let depots = &assignment.depots;
    {
        let Some(owner) = assignment.owner[cell as usize] else { return false };
        let distance = |u: UavId| grid.distance_m(depots.home(u as usize), cell);
        let home = |u: UavId| depots.home(u as usize);
        if uavs[owner as usize].reaches_cell(grid, (home(owner), cell), distance(owner)) {
            return false;
        }
        let capable = |u: UavId| uavs[u as usize].reaches_cell(grid, (home(u), cell), distance(u));
        let by_neighbour =
            grid.neighbours(cell).filter_map(|nb| assignment.owner[nb as usize]).filter(|&u| capable(u)).min();
        let by_start = || {
            let here = grid.centre(cell);
            (0..uavs.len() as UavId).filter(|&u| capable(u)).min_by(|&a, &b| {
                let da = grid.centre(assignment.starts[a as usize]).distance_squared(here);
                let db = grid.centre(assignment.starts[b as usize]).distance_squared(here);
                da.total_cmp(&db).then(a.cmp(&b))
            })
        };
        if let Some(to) = by_neighbour.or_else(by_start) {
            assignment.owner[cell as usize] = Some(to);
            return true;
        }
    }
    false
}

/// Checks that every UAV reaches its start cell from its base and that
/// some UAV reaches every cell from its own, naming the first cell that fails.
pub fn check_reachable(grid: &Grid, depots: &Depots, starts: &[CellId], uavs: &[Uav]) -> Result<(), PlanError> {
    if uavs.iter().all(|u| !u.limited()) {
        return Ok(());
    }
    let from = if depots.is_single() { "the sink" } else { "its base" };
    for (k, (&start, uav)) in starts.iter().zip(uavs).enumerate() {
        let distance = grid.distance_m(depots.home(k), start);
        if !uav.reaches_from(grid, (depots.home(k), start), distance) {
            let needed = match uav.wind {
                None => uav.flight_time_s(2.0 * distance, 1),
                Some(_) => uav.out_and_back_s(grid, (depots.home(k), start), distance),
            };
            return Err(PlanError::StartOutOfReach(format!(
                "UAV {k} ({}) cannot reach even its start cell {start}, {distance:.0} m from {from}: a sortie there takes {needed:.0} s, its usable endurance is {:.0} s",
                uav.name, uav.usable_s
            )));
        }
    }
    // Per depot, its UAVs (a distance is measured once per depot).
    let mut homes: Vec<(CellId, Vec<&Uav>)> = Vec::new();
    for (k, uav) in uavs.iter().enumerate() {
        let home = depots.home(k);
        match homes.iter_mut().find(|(h, _)| *h == home) {
            Some((_, list)) => list.push(uav),
            None => homes.push((home, vec![uav])),
        }
    }
    for cell in (0..grid.len() as CellId).filter(|&c| !depots.occupies(c)) {
        // The quickest way there and back so far: (distance, seconds, UAV).
        let mut nearest: Option<(f64, f64, &Uav)> = None;
        let mut reached = false;
        for (home, list) in &homes {
            let distance = grid.distance_m(*home, cell);
            let needed = |u: &Uav| u.out_and_back_s(grid, (*home, cell), distance);
            if list.iter().any(|u| fits(needed(u), u.usable_s)) {
                reached = true;
                break;
            }
            for &u in list {
                let t = needed(u);
                if nearest.is_none_or(|(_, best, _)| t < best) {
                    nearest = Some((distance, t, u));
                }
            }
        }
        if reached {
            continue;
        }
        let (distance, needed_s, quickest) = match nearest {
            Some((d, t, u)) => (d, t, Some(u)),
            None => (0.0, 0.0, None),
        };
        let usable_s = uavs.iter().map(|u| u.usable_s).fold(0.0, f64::max);
        let share = quickest.and_then(|u| u.endurance_s.map(|e| u.usable_s / e)).unwrap_or(1.0);
        return Err(PlanError::OutOfEndurance {
            cell,
            distance_m: distance,
            needed_s,
            usable_s,
            endurance_s: needed_s / share.max(1e-9),
        });
    }
    Ok(())
}

/// With several bases, checks that the UAVs of each base reach the cell
/// nearest to it (out, hover, back), naming the base whose UAVs reach none.
pub fn check_bases_reach(grid: &Grid, bases: &[Base], uavs: &[Uav]) -> Result<(), PlanError> {
    if bases.len() < 2 {
        return Ok(());
    }
    for base in bases.iter().filter(|b| b.uavs.iter().any(|&u| uavs[u].limited())) {
        let nearest = (0..grid.len() as CellId)
            .filter(|&c| bases.iter().all(|b| b.cell != Some(c)))
            .map(|c| (grid.distance_m(base.id, c), c))
            .min_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let Some((distance, cell)) = nearest else { continue };
        if base.uavs.iter().any(|&u| uavs[u].reaches_cell(grid, (base.id, cell), distance)) {
            continue;
        }
        let best = base.uavs.iter().map(|&u| uavs[u].usable_s).fold(0.0, f64::max);
        return Err(PlanError::Base {
            name: base.name.clone(),
            reason: format!(
                "its UAVs reach no cell within their endurance: the nearest, cell {cell}, is {distance:.0} m away, and their usable endurance is at most {best:.0} s"
            ),
        });
    }
    Ok(())
}

/// Plans every UAV's sorties from its tour, one UAV a step (natively,
/// [`SortiePlanner::finish`] does the rest in parallel, with the same result).
pub struct SortiePlanner {
    grid: Arc<Grid>,
    depots: Depots,
    tours: Vec<Tour>,
    uavs: Vec<Uav>,
    turnaround_s: f64,
    sorties: Vec<Vec<Tour>>,
    /// The tour of a UAV without an endurance being copied into its sortie.
    copying: Option<Tour>,
    /// Work units so far (one tour's split a step: the only step here
    /// that grows with a UAV's cells).
    work: u64,
}

impl SortiePlanner {
    /// Prepares the sorties of `tours[i]`, flown by `uavs[i]` from its depot.
    pub fn new(grid: Arc<Grid>, depots: Depots, tours: Vec<Tour>, uavs: Vec<Uav>, turnaround_s: f64) -> SortiePlanner {
        SortiePlanner { grid, depots, tours, uavs, turnaround_s, sorties: Vec::new(), copying: None, work: 0 }
    }

    /// The tours being split.
    pub fn tours(&self) -> &[Tour] {
        &self.tours
    }

    /// The sorties planned so far (one entry per finished UAV).
    pub fn sorties(&self) -> &[Vec<Tour>] {
        &self.sorties
    }

    fn plan_one(&self, uav: usize) -> Vec<Tour> {
        plan_sorties(&self.grid, self.depots.home(uav), &self.tours[uav], &self.uavs[uav], self.turnaround_s)
    }

    /// Whether every UAV's sorties are planned: the step that plans the
    /// last returns `Running`, and [`SortiePlanner::take_sorties`] then
    /// hands them over without a copy.
    pub fn is_finished(&self) -> bool {
        self.sorties.len() == self.tours.len()
    }

    /// Hands the sorties over, leaving none (the planner is spent).
    pub fn take_sorties(&mut self) -> Vec<Vec<Tour>> {
        std::mem::take(&mut self.sorties)
    }

    /// Plans every remaining UAV (in parallel natively) and returns all sorties.
    pub fn finish(&mut self) -> Vec<Vec<Tour>> {
        let from = self.sorties.len();
        let rest: Vec<Vec<Tour>> = {
            #[cfg(not(target_arch = "wasm32"))]
            {
                use rayon::prelude::*;
                (from..self.tours.len()).into_par_iter().map(|u| self.plan_one(u)).collect()
            }
            #[cfg(target_arch = "wasm32")]
            {
                (from..self.tours.len()).map(|u| self.plan_one(u)).collect()
            }
        };
        self.sorties.extend(rest);
        self.sorties.clone()
    }
}

impl StepMachine for SortiePlanner {
    type Output = Vec<Vec<Tour>>;

    fn step(&mut self) -> Step<Vec<Vec<Tour>>> {
        let uav = self.sorties.len();
        if uav == self.tours.len() {
            return Step::Done(self.sorties.clone());
        }
        // A split is linear in the tour's cells; with an endurance, each
        // round re-optimises the sorties as well. Without one the tour is
        // the one sortie: copied a slice a step.
        let sorties = if self.uavs[uav].limited() {
            self.work += 64 * self.tours[uav].len() as u64;
            self.plan_one(uav)
        } else {
            let tour = &self.tours[uav];
            let copy = self.copying.get_or_insert_with(|| Vec::with_capacity(tour.len()));
            let from = copy.len();
            let until = (from + STEP_WORK as usize).min(tour.len());
            copy.extend_from_slice(&tour[from..until]);
            self.work += (until - from) as u64;
            if until < tour.len() {
                return Step::Running(Progress { done: self.sorties.len(), total: self.tours.len() });
            }
            self.copying.take().map(|t| vec![t]).unwrap_or_default()
        };
        self.sorties.push(sorties);
        Step::Running(Progress { done: self.sorties.len(), total: self.tours.len() })
    }

    fn work(&self) -> u64 {
        self.work
    }

    fn run_to_end(&mut self) -> Vec<Vec<Tour>> {
        self.finish()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::grid::{GridSpec, Layout};

    fn grid(side: f64) -> Grid {
        Grid::new(&GridSpec { length_m: side, width_m: side, radius_m: 20.0, layout: Layout::Paper }).unwrap()
    }

    fn uav(usable_s: f64) -> Uav {
        Uav {
            name: "t".into(),
            speed_mps: 10.0,
            hover_s: 5.0,
            climb_mps: 3.0,
            descent_mps: 1.5,
            wind: None,
            max_wind_mps: None,
            endurance_s: Some(usable_s),
            usable_s,
            batteries: None,
        }
    }

    /// The best mission time over every way to cut `order`, by enumeration.
    fn brute_force(grid: &Grid, sink: CellId, order: &[CellId], uav: &Uav, turnaround: f64) -> Option<f64> {
        let n = order.len();
        let mut best: Option<f64> = None;
        for mask in 0u32..(1 << (n - 1)) {
            let mut sorties = Vec::new();
            let mut current = vec![sink];
            for (k, &c) in order.iter().enumerate() {
                current.push(c);
                if k + 1 == n || mask & (1 << k) != 0 {
                    sorties.push(std::mem::replace(&mut current, vec![sink]));
                }
            }
            if sorties.iter().all(|s| fits(sortie_time_s(grid, s, uav), uav.usable_s)) {
                let t = mission_time_s(grid, &sorties, uav, turnaround);
                best = Some(best.map_or(t, |b: f64| b.min(t)));
            }
        }
        best
    }

    #[test]
    fn the_split_is_optimal_for_its_order() {
        let g = grid(400.0);
        let sink = 60;
        // Small tours of scattered cells in a fixed pseudo-random order.
        let mut seed = 7u64;
        let mut next = || {
            seed = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            (seed >> 33) as usize
        };
        let mut checked = 0;
        for case in 0..300 {
            let n = 1 + case % 11;
            let mut order: Vec<CellId> = Vec::new();
            while order.len() < n {
                let c = (next() % g.len()) as CellId;
                if c != sink && !order.contains(&c) {
                    order.push(c);
                }
            }
            let usable = 60.0 + (next() % 200) as f64;
            let turnaround = [0.0, 30.0, 300.0][case % 3];
            let u = uav(usable);
            let expected = brute_force(&g, sink, &order, &u, turnaround);
            match split(&g, sink, &order, &u, turnaround) {
                Ok(sorties) => {
                    let got = mission_time_s(&g, &sorties, &u, turnaround);
                    let best = expected.expect("the split found sorties the enumeration did not");
                    assert!((got - best).abs() < 1e-6, "case {case}: split {got}, best {best}");
                    let flat: Vec<CellId> = sorties.iter().flat_map(|s| s[1..].to_vec()).collect();
                    assert_eq!(flat, order, "the split keeps the order");
                    assert!(sorties.iter().all(|s| s[0] == sink && fits(sortie_time_s(&g, s, &u), usable)));
                    checked += 1;
                }
                Err(cell) => {
                    assert!(expected.is_none(), "case {case}: refused, but a split exists");
                    assert!(!u.reaches(g.distance_m(sink, cell)));
                }
            }
        }
        assert!(checked > 150, "only {checked} feasible cases");
    }

    #[test]
    fn improved_sorties_stay_feasible_and_are_no_longer_than_the_split() {
        let g = grid(600.0);
        let sink = 100;
        let cells: Vec<CellId> = (0..g.len() as CellId).filter(|&c| c != sink).collect();
        let tour = crate::tour::optimise_tour(&g, sink, &cells);
        for usable in [150.0, 400.0, 1000.0] {
            let u = uav(usable);
            let plain = split(&g, sink, &tour[1..], &u, 60.0).unwrap();
            let better = plan_sorties(&g, sink, &tour, &u, 60.0);
            assert!(mission_time_s(&g, &better, &u, 60.0) <= mission_time_s(&g, &plain, &u, 60.0) + 1e-9);
            assert!(better.iter().all(|s| s[0] == sink && fits(sortie_time_s(&g, s, &u), usable)));
            let mut flown: Vec<CellId> = better.iter().flat_map(|s| s[1..].to_vec()).collect();
            flown.sort_unstable();
            assert_eq!(flown, cells);
        }
    }
}
