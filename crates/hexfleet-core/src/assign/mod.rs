//! Cell assignment: which UAV visits which cell.
//!
//! Each assigner is a [`StepMachine`] whose partial [`Assignment`] can be read
//! between steps. [`Method`] (in [`crate::choices`]) lists them; here it builds them.

pub mod balanced;
mod candidates;
pub mod cluster;
pub mod coalition;
pub mod owner_index;
pub mod points_balanced;
pub mod points_cluster;
mod quad_heap;
pub mod readings;
#[cfg(test)]
mod reference;
pub mod routes;

use std::sync::Arc;

pub use crate::assignment::{AssignStats, Assignment, UavId};
pub use crate::choices::Method;

use crate::depots::Depots;
use crate::grid::{CellId, Grid};
use crate::step::StepMachine;

impl Method {
    /// Builds the method's step machine for a prepared scenario (the
    /// balanced method balances its fleet's mission times, and with
    /// [`Tours::Best`](crate::tour::Tours::Best) ends with its route search,
    /// [`routes`]; with `Paper` it plans as earlier releases did).
    pub fn assigner_for(
        self,
        prepared: &crate::scenario::Prepared,
        tours: crate::tour::Tours,
    ) -> Box<dyn Assigner + Send> {
        let grid = Arc::clone(&prepared.grid);
        if grid.is_points() && self == Method::Balanced {
            return Box::new(points_balanced::PointsBalanced::new(&grid, &prepared.depots, &prepared.uavs));
        }
        match self {
            Method::Balanced => Box::new(
                balanced::BalancedFleet::new(
                    &grid,
                    &prepared.depots,
                    &prepared.starts,
                    &prepared.uavs,
                    prepared.turnaround_s,
                )
                .with_routes(tours == crate::tour::Tours::Best),
            ),
            _ => self.assigner(grid, &prepared.depots, &prepared.starts),
        }
    }

    /// Builds the method's step machine for `grid`, the UAVs' `depots` and
    /// the given start cells (the balanced method for a uniform fleet
    /// without endurance).
    ///
    /// Over a points mission's grid: the points' cluster formation and
    /// balanced method ([`crate::points`]), without start cells; the
    /// coalition formation needs start cells and plays from the UAVs'
    /// depots there (which [`crate::scenario::Scenario::prepare`] refuses).
    pub fn assigner(self, grid: Arc<Grid>, depots: &Depots, starts: &[CellId]) -> Box<dyn Assigner + Send> {
        if grid.is_points() {
            match self {
                Method::Cluster => return Box::new(points_cluster::PointsCluster::new(grid, depots)),
                Method::Balanced => return Box::new(points_balanced::PointsBalanced::by_length(&grid, depots)),
                Method::Coalition | Method::CoalitionAll => {}
            }
        }
        match self {
            Method::Cluster => Box::new(cluster::ClusterFormation::new(grid, depots, starts)),
            Method::Coalition => Box::new(coalition::CoalitionFormation::new(grid, depots, starts)),
            Method::CoalitionAll => {
                let all = readings::Reading::ALL_PLAYERS;
                Box::new(coalition::CoalitionFormation::with_rules(grid, depots, starts, all.players, all.tie))
            }
            Method::Balanced => Box::new(balanced::Balanced::new(grid, depots, starts)),
        }
    }
}

/// Each UAV's cells in increasing id order, listed a slice at a time (the
/// lists of [`Assignment::cells_by_uav`]).
#[derive(Debug, Clone)]
pub struct Listing {
    slice: crate::step::Sliced,
    cells: Vec<Vec<CellId>>,
    wanted: Vec<bool>,
    /// Cells per UAV, while the first pass counts them (the lists are then
    /// made at their size: growing one would copy it whole in one step).
    counts: Option<Vec<usize>>,
}

impl Listing {
    /// Lists the cells of the UAVs `wanted[u]` (the others' lists stay
    /// empty) among `cells` cells.
    pub fn new(cells: usize, wanted: Vec<bool>) -> Listing {
        Listing {
            slice: crate::step::Sliced::new(cells),
            cells: vec![Vec::new(); wanted.len()],
            counts: Some(vec![0; wanted.len()]),
            wanted,
        }
    }

    /// Counts, then lists, cells of `owner` until the meter's budget is
    /// spent; returns whether the lists are complete.
    pub fn advance(&mut self, owner: &[Option<UavId>], meter: &mut crate::step::Meter) -> bool {
        let wanted = &self.wanted;
        if let Some(counts) = &mut self.counts {
            let over = self.slice.run(meter, 1, |c| {
                if let Some(u) = owner[c]
                    && wanted[u as usize]
                {
                    counts[u as usize] += 1;
                }
            });
            if !over {
                return false;
            }
            for (list, &count) in self.cells.iter_mut().zip(counts.iter()) {
                *list = Vec::with_capacity(count);
            }
            self.counts = None;
            self.slice = crate::step::Sliced::new(self.slice.total);
        }
        let cells = &mut self.cells;
        self.slice.run(meter, 1, |c| {
            if let Some(u) = owner[c]
                && wanted[u as usize]
            {
                cells[u as usize].push(c as CellId);
            }
        })
    }

    /// The lists (complete once [`Listing::advance`] said so).
    pub fn into_lists(self) -> Vec<Vec<CellId>> {
        self.cells
    }
}

/// A step machine that assigns cells to UAVs.
pub trait Assigner: StepMachine<Output = Assignment> {
    /// The assignment as it stands now (partial while running).
    fn assignment(&self) -> &Assignment;

    /// Whether the work is over: the step that ends it returns `Running`
    /// (its progress complete), and [`Assigner::take_assignment`] then
    /// hands the result over without a copy (a further step returns it in
    /// `Done`, copied). Machines without this say `false` and end on `Done`.
    fn is_finished(&self) -> bool {
        false
    }

    /// Hands the finished assignment over, leaving an empty one (the
    /// machine is spent); a copy where the machine does not hand over.
    fn take_assignment(&mut self) -> Assignment {
        self.assignment().clone()
    }
}
