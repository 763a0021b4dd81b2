//! Where each UAV takes off and lands: the depot of every UAV, and the
//! cells that bases occupy.
//!
//! A depot is named by an id like a cell's: a base inside the area is its
//! cell (the paper's sink), a base outside the area an id past the last cell
//! ([`crate::grid::Grid::add_depot`]), whose point the grid knows. Every
//! tour and sortie starts with its UAV's depot; no UAV visits a base's cell.

use crate::cells::CellId;

/// The depot of every UAV and the cells the bases occupy.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Depots {
    /// Per UAV, the id of its base's depot.
    home: Vec<CellId>,
    /// The cells that bases inside the area occupy, ascending.
    occupied: Vec<CellId>,
}

impl Depots {
    /// Every UAV of `uavs` flying from one base at cell `sink` (the paper's case).
    pub fn single(sink: CellId, uavs: usize) -> Depots {
        Depots { home: vec![sink; uavs], occupied: vec![sink] }
    }

    /// UAV `k` flies from depot `home[k]`; `occupied` are the bases' cells
    /// inside the area (any order).
    pub fn new(home: Vec<CellId>, mut occupied: Vec<CellId>) -> Depots {
        occupied.sort_unstable();
        occupied.dedup();
        Depots { home, occupied }
    }

    /// The depot of UAV `uav` (the first base's for a UAV past the fleet's
    /// end, which no planner asks for).
    pub fn home(&self, uav: usize) -> CellId {
        self.home.get(uav).or_else(|| self.home.first()).copied().unwrap_or(0)
    }

    /// Every UAV's depot.
    pub fn homes(&self) -> &[CellId] {
        &self.home
    }

    /// Number of UAVs.
    pub fn uavs(&self) -> usize {
        self.home.len()
    }

    /// The cells bases occupy, ascending.
    pub fn occupied(&self) -> &[CellId] {
        &self.occupied
    }

    /// Whether a base occupies `cell` (it is never visited).
    pub fn occupies(&self, cell: CellId) -> bool {
        match self.occupied.as_slice() {
            [] => false,
            [only] => *only == cell,
            many => many.binary_search(&cell).is_ok(),
        }
    }

    /// Whether `id` is a depot (a base's cell or a base outside the area).
    pub fn is_depot(&self, id: CellId) -> bool {
        self.occupies(id) || self.home.contains(&id)
    }

    /// Every depot once, ascending (the bases' cells and the depots outside the area).
    pub fn ids(&self) -> Vec<CellId> {
        let mut ids: Vec<CellId> = self.occupied.iter().chain(&self.home).copied().collect();
        ids.sort_unstable();
        ids.dedup();
        ids
    }

    /// The first UAV's depot: the paper's sink for one base.
    pub fn first(&self) -> CellId {
        self.home(0)
    }

    /// Whether every UAV flies from one depot.
    pub fn is_single(&self) -> bool {
        self.home.windows(2).all(|w| w[0] == w[1])
    }

    /// The same depots for the first `uavs` UAVs.
    #[must_use]
    pub fn truncated(&self, uavs: usize) -> Depots {
        Depots { home: self.home[..uavs.min(self.home.len())].to_vec(), occupied: self.occupied.clone() }
    }
}
