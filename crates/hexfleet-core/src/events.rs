//! What happens to a mission in the field, and the record a re-planned
//! plan keeps of it ([`crate::replan`] makes one).

use serde::{Deserialize, Serialize};

use crate::cells::CellId;

/// One thing that happened by the moment of a re-plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", tag = "event")]
pub enum Event {
    /// The UAV is lost: the cells it has not flown are open again, and it
    /// flies no more sorties.
    Lost {
        /// The UAV, by index.
        uav: usize,
        /// When, seconds from the mission's start.
        at_s: f64,
        /// Where it was then, local metres (x).
        x_m: f64,
        /// Where it was then, local metres (y).
        y_m: f64,
    },
    /// The UAV comes back at once: the rest of its current sortie is open
    /// again; it may fly new sorties after a turnaround.
    Back {
        /// The UAV, by index.
        uav: usize,
        /// When it turned back, seconds from the mission's start.
        at_s: f64,
        /// Where it was then, local metres (x).
        x_m: f64,
        /// Where it was then, local metres (y).
        y_m: f64,
    },
    /// A UAV joins the fleet at a base (a copy of UAV `like`'s type).
    Added {
        /// Its name.
        name: String,
        /// The UAV whose type it has, by index.
        like: usize,
        /// The base it flies from, by index.
        base: usize,
    },
    /// Cells a flight log shows as flown by the moment of the re-plan
    /// (whatever the schedule expected).
    Flown {
        /// Where it comes from (a file name).
        source: String,
        /// The cells it shows as flown, ascending.
        cells: Vec<CellId>,
    },
}

/// What a re-planned plan records of the re-plan that made it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Replanned {
    /// When it was made, seconds from the mission's start.
    pub at_s: f64,
    /// What had happened (with every earlier re-plan's events before).
    pub events: Vec<Event>,
    /// Whether the UAVs in the air came back at once (else each finished
    /// its current sortie).
    pub return_now: bool,
    /// Per UAV, the index of its first sortie planned at `at_s` (its
    /// sorties before are the flown part): the resume missions are
    /// `sorties[u][resume[u]..]`.
    pub resume: Vec<usize>,
    /// Cells that were open at `at_s` (flown by the new sorties).
    pub open_cells: usize,
    /// The makespan from `at_s`: the last landing minus `at_s`, seconds.
    pub makespan_from_s: f64,
    /// A lower bound on it (the open cells flown by the UAVs left, each
    /// from the moment it is ready; pads not counted), seconds.
    pub lower_bound_from_s: f64,
}

impl Replanned {
    /// The UAVs lost by the moment of the re-plan: `(uav, when, where)`.
    pub fn lost(&self) -> Vec<(usize, f64, [f64; 2])> {
        self.events
            .iter()
            .filter_map(|e| match *e {
                Event::Lost { uav, at_s, x_m, y_m } => Some((uav, at_s, [x_m, y_m])),
                _ => None,
            })
            .collect()
    }
}
