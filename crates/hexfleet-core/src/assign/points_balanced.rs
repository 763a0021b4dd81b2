//! The balanced method over points: the min-max multiple TSP
//! ([`crate::points::minmax`]) over the UAVs' mission times, its tours handed to
//! the tour planner as its starting orders.
//!
//! Each UAV's time is its tour's length over its speed plus its hover at
//! each point; the search makes the longest as short as it can, the sum
//! second. The tours are planned without the endurance: the sortie split
//! that follows cuts them where the battery needs it (as for cells).
//!
//! The number of iterations is fixed by the number of points (so the
//! plan does not depend on the machine): 2,000 per point between 20,000
//! and 200,000 up to 1,000 points; beyond, five times the points. (Above
//! 400 points an insertion looks only next to the point's nearest
//! neighbours and at the tours' ends: [`crate::points::minmax`].)

use std::sync::Arc;

use crate::assign::{AssignStats, Assigner, Assignment, UavId};
use crate::depots::Depots;
use crate::fleet::Uav;
use crate::grid::{CellId, Grid};
use crate::points::minmax::{MinMax, Problem, Vehicle};
use crate::step::{Progress, Step, StepMachine};

/// Iterations of one step.
const PER_STEP: u64 = 100;

/// The iterations for `points` points.
pub fn iterations_for(points: usize) -> u64 {
    let n = points as u64;
    if n <= 1000 { (2000 * n).clamp(20_000, 200_000) } else { (5 * n).max(20_000) }
}

/// Most positions (points and depots) whose flown distances around no-fly
/// zones are all measured for the search (8 bytes each pair: 32 MB); above,
/// the search measures straight legs and the tour planner the flown ones.
const MATRIX_POSITIONS: usize = 2000;

/// The flown distances between the search's positions (`cells`, then the
/// depots of `depots`) where no-fly zones bend legs; `None` without zones.
fn flown_matrix(grid: &Grid, cells: &[CellId], depots: &[(CellId, u32)]) -> Option<Vec<f64>> {
    let area = grid.area().filter(|a| !a.router().is_empty())?;
    let ids: Vec<CellId> = cells.iter().copied().chain(depots.iter().map(|&(h, _)| h)).collect();
    if ids.len() > MATRIX_POSITIONS {
        return None;
    }
    let mut matrix = Vec::with_capacity(ids.len() * ids.len());
    for &a in &ids {
        let row = area.distances_from(a);
        matrix.extend(ids.iter().map(|&b| row[b as usize]));
    }
    Some(matrix)
}

/// The balanced method of a points mission, as a step machine.
pub struct PointsBalanced {
    search: Option<MinMax>,
    /// The cell id of each of the search's points.
    cells: Vec<CellId>,
    assignment: Assignment,
    done: bool,
}

impl PointsBalanced {
    /// The search for `uavs` flying from `depots` over the points of `grid`
    /// (those no base occupies).
    pub fn new(grid: &Arc<Grid>, depots: &Depots, uavs: &[Uav]) -> PointsBalanced {
        // In a wind, the mean seconds per metre over all directions (the
        // search's distances are symmetric; the tours then get the exact
        // wind-time search of the tour planner).
        let per_m = |u: &Uav| if u.wind.is_none() { 1.0 / u.speed_mps } else { u.typical_s_per_m() };
        let times: Vec<(f64, f64)> = uavs.iter().map(|u| (per_m(u), u.hover_s)).collect();
        PointsBalanced::with_times(grid, depots, &times)
    }

    /// The search by tour length alone (every UAV alike), for UAVs flying
    /// from `depots`.
    pub fn by_length(grid: &Arc<Grid>, depots: &Depots) -> PointsBalanced {
        PointsBalanced::with_times(grid, depots, &vec![(1.0, 0.0); depots.uavs()])
    }

    /// The search where UAV `i` takes `times[i].0` seconds a metre and
    /// hovers `times[i].1` seconds at each point.
    fn with_times(grid: &Arc<Grid>, depots: &Depots, times: &[(f64, f64)]) -> PointsBalanced {
        let cells: Vec<CellId> = (0..grid.len() as CellId).filter(|&c| !depots.occupies(c)).collect();
        let mut positions: Vec<glam::DVec2> = cells.iter().map(|&c| grid.point(c)).collect();
        let mut depot_index: Vec<(CellId, u32)> = Vec::new();
        let mut vehicles = Vec::with_capacity(times.len());
        for (u, &(per_m, hover_s)) in times.iter().enumerate() {
            let home = depots.home(u);
            let index = if let Some(&(_, i)) = depot_index.iter().find(|(h, _)| *h == home) {
                i
            } else {
                let i = positions.len() as u32;
                positions.push(grid.point(home));
                depot_index.push((home, i));
                i
            };
            vehicles.push(Vehicle { depot: index, per_m, hover_s });
        }
        let assignment = Assignment::with_starts(grid.len(), depots, depots.homes());
        let points = cells.len();
        let search = (points > 0 && !vehicles.is_empty()).then(|| {
            let matrix = flown_matrix(grid, &cells, &depot_index);
            let own_hover_s = if grid.has_own_hovers() {
                cells.iter().map(|&c| grid.own_hover_s(c).unwrap_or(f64::NAN)).collect()
            } else {
                Vec::new()
            };
            let problem = Problem { positions, points, vehicles, own_hover_s, matrix };
            MinMax::new(problem, iterations_for(points), 0x05EE_D0FF_1EE7)
        });
        PointsBalanced { search, cells, assignment, done: false }
    }

    fn finish(&mut self) {
        if let Some(search) = &self.search {
            let mut hint = Vec::with_capacity(search.best_tours().len());
            for (u, tour) in search.best_tours().iter().enumerate() {
                let mut t = Vec::with_capacity(tour.len() + 1);
                t.push(self.assignment.depots.home(u));
                for &p in tour {
                    let cell = self.cells[p as usize];
                    self.assignment.owner[cell as usize] = Some(u as UavId);
                    t.push(cell);
                }
                hint.push(t);
            }
            let (done, _) = search.progress();
            self.assignment.stats = AssignStats { rounds: done as usize, switches: 0, reassigned: 0 };
            self.assignment.tours_hint = Some(hint);
        }
        self.done = true;
    }
}

impl StepMachine for PointsBalanced {
    type Output = Assignment;

    fn step(&mut self) -> Step<Assignment> {
        if !self.done {
            let over = self.search.as_mut().is_none_or(|s| s.run(PER_STEP));
            if !over {
                let (done, total) = self.search.as_ref().map_or((1, 1), MinMax::progress);
                return Step::Running(Progress { done: done as usize, total: total as usize });
            }
            self.finish();
        }
        Step::Done(self.assignment.clone())
    }
}

impl Assigner for PointsBalanced {
    fn assignment(&self) -> &Assignment {
        &self.assignment
    }
}
