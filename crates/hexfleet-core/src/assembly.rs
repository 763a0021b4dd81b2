//! A finished run's plan, put together in bounded slices: the cell counts,
//! each sortie's flown length, the cell records and the joined tours. The
//! plan is the same as [`Plan::assemble`]'s, however the work is sliced.

use crate::assign::Assignment;
use crate::grid::{CellId, Grid};
use crate::metrics::{AreaBounds, FleetMetrics, Measured};
use crate::plan::{CellRecord, Plan, SCHEMA_VERSION};
use crate::scenario::{Prepared, Scenario};
use crate::schedule::{Schedule, SortieSlot};
use crate::step::{Meter, Sliced};
use crate::tour::Tour;

/// Where an assembly is.
#[derive(Debug, Clone, Copy)]
enum Stage {
    /// Counting each UAV's cells.
    Counts(Sliced),
    /// Measuring the sorties, leg by leg: UAV, sortie, leg.
    Lengths { uav: usize, sortie: usize, leg: usize },
    /// Recording the cells.
    Cells(Sliced),
    /// Joining each UAV's sorties into its tour ([`joined`]), a slice at a
    /// time: the sortie and the next of its cells to copy.
    Tours { sortie: usize, next: usize },
}

/// Cells a join copies between two looks at the meter.
const JOIN_PER_CHECK: usize = 4096;

/// A plan being put together.
pub struct Assembly {
    assignment: Assignment,
    sorties: Vec<Vec<Tour>>,
    stage: Stage,
    counts: Vec<usize>,
    lengths: Vec<Vec<f64>>,
    /// The length of the sortie being measured, so far.
    partial_m: f64,
    bounds: AreaBounds,
    cells: Vec<CellRecord>,
    tours: Vec<Tour>,
    /// The tour being joined.
    joining: Tour,
    /// Per UAV, each sortie's climb and descent over the terrain (empty: flat).
    vertical: Vec<Vec<(f64, f64)>>,
}

/// A UAV's tour: its depot, then the cells of its sorties in flying order.
pub fn joined(depot: CellId, sorties: &[Tour]) -> Tour {
    let mut tour = vec![depot];
    tour.extend(sorties.iter().flat_map(|s| s.iter().skip(1).copied()));
    tour
}

/// Flown length of the leg from `tour[k]` to the next cell (closing the
/// tour), summed in tour order as [`crate::tour::tour_length_m`] sums it.
fn leg_m(grid: &Grid, tour: &[CellId], k: usize) -> f64 {
    let (a, b) = (tour[k], tour[(k + 1) % tour.len()]);
    if grid.area().is_none() { grid.centre(a).distance(grid.centre(b)) } else { grid.distance_m(a, b) }
}

impl Assembly {
    /// Starts putting the plan of `assignment` and its `sorties` together
    /// (`bounds`: the area's [`crate::metrics::area_bounds`], measured beforehand).
    pub fn new(assignment: Assignment, sorties: Vec<Vec<Tour>>, bounds: AreaBounds) -> Assembly {
        let stage = Stage::Counts(Sliced::new(assignment.owner.len()));
        let counts = vec![0; assignment.uavs()];
        let lengths = sorties.iter().map(|list| Vec::with_capacity(list.len())).collect();
        Assembly {
            assignment,
            sorties,
            stage,
            counts,
            lengths,
            partial_m: 0.0,
            bounds,
            cells: Vec::new(),
            tours: Vec::new(),
            joining: Vec::new(),
            vertical: Vec::new(),
        }
    }

    /// Works until the meter's budget is spent or every part is ready;
    /// returns whether they are.
    pub fn advance(&mut self, grid: &Grid, meter: &mut Meter) -> bool {
        while !meter.spent() {
            match self.stage {
                Stage::Counts(mut slice) => {
                    let (owner, counts) = (&self.assignment.owner, &mut self.counts);
                    let over = slice.run(meter, 1, |c| {
                        if let Some(u) = owner[c] {
                            counts[u as usize] += 1;
                        }
                    });
                    self.stage = if over { Stage::Lengths { uav: 0, sortie: 0, leg: 0 } } else { Stage::Counts(slice) };
                }
                Stage::Lengths { uav, sortie, leg } => self.measure(grid, uav, sortie, leg, meter),
                Stage::Cells(mut slice) => {
                    let (centres, cells) = (grid.centres(), &mut self.cells);
                    // A record fills fresh memory: its page faults cost more than the copy.
                    let over = slice.run(meter, 3, |id| {
                        let c = centres[id];
                        cells.push(CellRecord { id: id as CellId, x_m: c.x, y_m: c.y });
                    });
                    self.stage = if over { Stage::Tours { sortie: 0, next: 1 } } else { Stage::Cells(slice) };
                }
                Stage::Tours { sortie, next } => {
                    let Some(list) = self.sorties.get(self.tours.len()) else { return true };
                    if self.joining.is_empty() {
                        let cells: usize = list.iter().map(|s| s.len().saturating_sub(1)).sum();
                        self.joining = Vec::with_capacity(cells + 1);
                        self.joining.push(self.assignment.depots.home(self.tours.len()));
                    }
                    self.stage = if let Some(s) = list.get(sortie) {
                        let from = next.min(s.len());
                        let until = (from + JOIN_PER_CHECK).min(s.len());
                        self.joining.extend_from_slice(&s[from..until]);
                        meter.add((until - from) as u64 / 4 + 1);
                        if until == s.len() {
                            Stage::Tours { sortie: sortie + 1, next: 1 }
                        } else {
                            Stage::Tours { sortie, next: until }
                        }
                    } else {
                        self.tours.push(std::mem::take(&mut self.joining));
                        Stage::Tours { sortie: 0, next: 1 }
                    };
                }
            }
        }
        matches!(self.stage, Stage::Tours { .. }) && self.tours.len() == self.sorties.len()
    }

    /// Measures legs of sortie `sortie` of UAV `uav` from leg `leg` on.
    fn measure(&mut self, grid: &Grid, uav: usize, sortie: usize, mut leg: usize, meter: &mut Meter) {
        let Some(list) = self.sorties.get(uav) else {
            self.cells = Vec::with_capacity(grid.len());
            self.stage = Stage::Cells(Sliced::new(grid.len()));
            return;
        };
        let Some(tour) = list.get(sortie) else {
            self.stage = Stage::Lengths { uav: uav + 1, sortie: 0, leg: 0 };
            return;
        };
        let units = if grid.area().is_none() { 2 } else { 16 };
        let legs = if tour.len() < 2 { 0 } else { tour.len() };
        while leg < legs && !meter.spent() {
            self.partial_m += leg_m(grid, tour, leg);
            leg += 1;
            meter.add(units);
        }
        if leg < legs {
            self.stage = Stage::Lengths { uav, sortie, leg };
            return;
        }
        self.lengths[uav].push(std::mem::take(&mut self.partial_m));
        self.stage = Stage::Lengths { uav, sortie: sortie + 1, leg: 0 };
    }

    /// The assignment being put into the plan.
    pub fn assignment(&self) -> &Assignment {
        &self.assignment
    }

    /// Each UAV's tour (its sorties joined).
    pub fn tours(&self) -> Vec<Tour> {
        self.sorties.iter().enumerate().map(|(u, list)| joined(self.assignment.depots.home(u), list)).collect()
    }

    /// Each UAV's sorties.
    pub fn sorties(&self) -> &[Vec<Tour>] {
        &self.sorties
    }

    /// The plan, once [`Assembly::advance`] said every part is ready.
    pub fn into_plan(self, scenario: &Scenario, prepared: &Prepared) -> Plan {
        let grid = &prepared.grid;
        let measured = Measured {
            counts: &self.counts,
            sorties: &self.sorties,
            lengths: &self.lengths,
            makespan_lower_bound_s: self.bounds.makespan_s,
            far_longest_m: self.bounds.far_longest_m,
            vertical: &self.vertical,
        };
        let mut metrics =
            FleetMetrics::from_measured(grid, &self.assignment, measured, &prepared.uavs, prepared.turnaround_s);
        let schedule = scheduled(&mut metrics, prepared, &[], 0.0);
        Plan {
            schema_version: SCHEMA_VERSION,
            scenario: scenario.clone(),
            sink: self.assignment.depots.first(),
            bases: prepared.bases.clone(),
            starts: self.assignment.starts,
            cells: self.cells,
            owner: self.assignment.owner,
            tours: self.tours,
            sorties: self.sorties,
            area: grid.area().map(|a| a.local().clone()),
            metrics,
            terrain: None,
            schedule,
            replan: None,
        }
    }
}

/// Schedules the sorties of `metrics` over `prepared` (`fixed` and
/// `not_before_s` as in [`crate::schedule::Demand`]), sets the mission
/// times from that schedule and the per-base figures from those; returns
/// the schedule.
pub fn scheduled(
    metrics: &mut FleetMetrics,
    prepared: &Prepared,
    fixed: &[Vec<SortieSlot>],
    not_before_s: f64,
) -> Schedule {
    let schedule = crate::schedule::for_plan(prepared, metrics, fixed, not_before_s);
    crate::schedule::apply(metrics, &schedule, prepared.turnaround_s);
    metrics.per_base =
        crate::metrics::per_base(&prepared.grid, &prepared.bases, metrics, &prepared.uavs, prepared.turnaround_s);
    schedule
}

impl Plan {
    /// Assembles a plan from its parts: `sorties[i]` are the sorties of UAV
    /// `i` (its tour is their concatenation).
    pub fn assemble(scenario: &Scenario, prepared: &Prepared, assignment: Assignment, sorties: Vec<Vec<Tour>>) -> Plan {
        Plan::assemble_over_terrain(scenario, prepared, assignment, sorties, &[])
    }

    /// Like [`Plan::assemble`], the flight times with each sortie's climb
    /// and descent (`vertical[i][j]`, metres, of UAV `i`'s sortie `j`).
    pub fn assemble_over_terrain(
        scenario: &Scenario,
        prepared: &Prepared,
        assignment: Assignment,
        sorties: Vec<Vec<Tour>>,
        vertical: &[Vec<(f64, f64)>],
    ) -> Plan {
        let bounds =
            crate::metrics::area_bounds(&prepared.grid, &assignment.depots, &prepared.uavs, prepared.turnaround_s);
        let mut assembly = Assembly::new(assignment, sorties, bounds);
        assembly.vertical = vertical.to_vec();
        assembly.advance(&prepared.grid, &mut Meter { done: 0, until: u64::MAX });
        assembly.into_plan(scenario, prepared)
    }
}
