//! The result of every assigner: which UAV visits which cell, from which
//! start, and the counters of the run that made it.

use serde::{Deserialize, Serialize};

use crate::depots::Depots;
use crate::grid::CellId;
use crate::tour::Tour;

/// Index of a UAV (0-based; UAV `i` starts at `starts[i]`).
pub type UavId = u16;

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
    /// Each UAV's depot and the cells bases occupy (never assigned).
    pub depots: Depots,
    /// Start cell of each UAV.
    pub starts: Vec<CellId>,
    /// Owner of every cell; `None` for the bases' cells and for cells not assigned yet.
    pub owner: Vec<Option<UavId>>,
    /// The assigner's counters.
    pub stats: AssignStats,
    /// Tours the assigner already built (the balanced method), as starting
    /// orders for the tour planner.
    pub tours_hint: Option<Vec<Tour>>,
}

impl Assignment {
    /// An assignment where only the start cells are owned.
    pub fn with_starts(cells: usize, depots: &Depots, starts: &[CellId]) -> Assignment {
        let mut owner = vec![None; cells];
        // A points mission's starts are the UAVs' depots, past the cells.
        for (uav, &cell) in starts.iter().enumerate().filter(|&(_, &c)| (c as usize) < cells) {
            owner[cell as usize] = Some(uav as UavId);
        }
        Assignment {
            depots: depots.clone(),
            starts: starts.to_vec(),
            owner,
            stats: AssignStats::default(),
            tours_hint: None,
        }
    }

    /// An assignment of no cell to no UAV (what a spent assigner leaves).
    pub fn empty() -> Assignment {
        Assignment::with_starts(0, &Depots::default(), &[])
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
