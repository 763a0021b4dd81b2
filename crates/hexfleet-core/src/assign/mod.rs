//! Cell assignment: which UAV visits which cell.
//!
//! Each assigner is a [`StepMachine`] whose partial [`Assignment`] can be read
//! between steps. [`Method`] lists them and builds them.

pub mod balanced;
mod candidates;
pub mod cluster;
pub mod coalition;
pub mod owner_index;
pub mod readings;
#[cfg(test)]
mod reference;
pub mod routes;

use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::grid::{CellId, Grid};
use crate::step::StepMachine;
use crate::tour::{Tour, TourOptions};

/// Index of a UAV (0-based; UAV `i` starts at `starts[i]`).
pub type UavId = u16;

/// The cell assignment methods.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// The paper's cluster formation (Algorithm 1).
    #[default]
    Cluster,
    /// The paper's coalition formation, a hedonic game (Algorithm 2), read
    /// as only cells still in their singleton coalition playing, ties to
    /// the smallest coalition: the reading nearest to the paper's figures
    /// ([`readings::Reading::COALITION`]).
    Coalition,
    /// Coalition formation with every cell playing in every round (this
    /// project's first reading of Algorithm 2).
    #[serde(rename = "coalition-all")]
    #[cfg_attr(feature = "clap", value(name = "coalition-all"))]
    CoalitionAll,
    /// Beyond the paper: regions balanced on mission time (min-max), with
    /// 2-opt + Or-opt tours.
    Balanced,
}

impl Method {
    /// Every method, in display order.
    pub const ALL: [Method; 4] = [Method::Cluster, Method::Coalition, Method::CoalitionAll, Method::Balanced];

    /// The method's name as used on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            Method::Cluster => "cluster",
            Method::Coalition => "coalition",
            Method::CoalitionAll => "coalition-all",
            Method::Balanced => "balanced",
        }
    }

    /// The tour local search this method's plans use with
    /// [`Tours::Paper`](crate::tour::Tours::Paper): the paper's methods keep
    /// plain 2-opt, the balanced method adds Or-opt.
    pub fn tour_options(self) -> TourOptions {
        TourOptions { or_opt: self == Method::Balanced, kicks: false }
    }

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
        match self {
            Method::Balanced => Box::new(
                balanced::BalancedFleet::new(
                    &grid,
                    prepared.sink,
                    &prepared.starts,
                    &prepared.uavs,
                    prepared.turnaround_s,
                )
                .with_routes(tours == crate::tour::Tours::Best),
            ),
            _ => self.assigner(grid, prepared.sink, &prepared.starts),
        }
    }

    /// Builds the method's step machine for `grid`, `sink` and the given
    /// start cells (the balanced method for a uniform fleet without endurance).
    pub fn assigner(self, grid: Arc<Grid>, sink: CellId, starts: &[CellId]) -> Box<dyn Assigner + Send> {
        match self {
            Method::Cluster => Box::new(cluster::ClusterFormation::new(grid, sink, starts)),
            Method::Coalition => Box::new(coalition::CoalitionFormation::new(grid, sink, starts)),
            Method::CoalitionAll => {
                let all = readings::Reading::ALL_PLAYERS;
                Box::new(coalition::CoalitionFormation::with_rules(grid, sink, starts, all.players, all.tie))
            }
            Method::Balanced => Box::new(balanced::Balanced::new(grid, sink, starts)),
        }
    }
}

/// Counters an assigner reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct AssignStats {
    /// Rounds played (cluster formation: picking rounds; coalition formation:
    /// iterations; balanced: tour re-optimisation passes).
    pub rounds: usize,
    /// Coalition switches (cluster formation: 0; balanced: cells moved).
    pub switches: usize,
    /// Cells given to another UAV after the assignment because their owner
    /// could not reach them within its endurance.
    #[serde(default)]
    pub reassigned: usize,
}

/// A (possibly partial) assignment of cells to UAVs.
#[derive(Debug, Clone, PartialEq)]
pub struct Assignment {
    /// The sink cell (never assigned).
    pub sink: CellId,
    /// Start cell of each UAV.
    pub starts: Vec<CellId>,
    /// Owner of every cell; `None` for the sink and for cells not assigned yet.
    pub owner: Vec<Option<UavId>>,
    /// The assigner's counters.
    pub stats: AssignStats,
    /// Tours the assigner already built (the balanced method), as starting
    /// orders for the tour planner.
    pub tours_hint: Option<Vec<Tour>>,
}

impl Assignment {
    /// An assignment where only the start cells are owned.
    pub fn with_starts(cells: usize, sink: CellId, starts: &[CellId]) -> Assignment {
        let mut owner = vec![None; cells];
        for (uav, &cell) in starts.iter().enumerate() {
            owner[cell as usize] = Some(uav as UavId);
        }
        Assignment { sink, starts: starts.to_vec(), owner, stats: AssignStats::default(), tours_hint: None }
    }

    /// Number of UAVs.
    pub fn uavs(&self) -> usize {
        self.starts.len()
    }

    /// The cells of each UAV, in increasing id order.
    pub fn cells_by_uav(&self) -> Vec<Vec<CellId>> {
        let mut cells = vec![Vec::new(); self.uavs()];
        for (cell, owner) in self.owner.iter().enumerate() {
            if let Some(uav) = owner {
                cells[*uav as usize].push(cell as CellId);
            }
        }
        cells
    }

    /// Number of cells owned by each UAV.
    pub fn counts(&self) -> Vec<usize> {
        let mut counts = vec![0; self.uavs()];
        for uav in self.owner.iter().flatten() {
            counts[*uav as usize] += 1;
        }
        counts
    }

    /// Number of cells owned by some UAV.
    pub fn assigned(&self) -> usize {
        self.owner.iter().filter(|o| o.is_some()).count()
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
