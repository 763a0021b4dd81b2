//! Runs the core's step machines off the UI's critical path.
//!
//! One interface, two back-ends: natively a named thread ([`native`]); on the
//! web a dedicated Web Worker running a second instance of the same wasm
//! bundle ([`web`], [`scope`]), or time slices inside each frame where the
//! page cannot have a worker ([`in_frame`]). All drive the same
//! [`engine::Engine`]. Commands go in, [`Update`]s come out, each tagged with
//! the generation of the scenario it belongs to, so the UI drops stale ones.

pub mod engine;
#[cfg(target_arch = "wasm32")]
mod in_frame;
mod mailbox;
#[cfg(not(target_arch = "wasm32"))]
mod native;
#[cfg(target_arch = "wasm32")]
pub mod scope;
#[cfg(target_arch = "wasm32")]
mod web;
pub mod wire;

use std::sync::Arc;

use hexfleet_core::assign::UavId;
use hexfleet_core::grid::{CellId, Grid};
use hexfleet_core::tour::Tour;
use hexfleet_core::{Plan, Scenario};

use crate::render::scene::Scene;
use web_time::Duration;

#[cfg(not(target_arch = "wasm32"))]
pub use native::Worker;
#[cfg(target_arch = "wasm32")]
pub use web::Worker;

/// How a run is paced.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum RunMode {
    /// As fast as possible.
    Instant,
    /// A chosen number of steps (cells assigned, 2-opt slices) per second.
    Animate {
        /// Steps per second.
        steps_per_second: f64,
    },
    /// Only when asked to step.
    Paused,
}

/// What the UI asks of the worker.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub enum Command {
    /// Plan `scenario`; supersedes every older plan.
    Plan {
        /// Generation of this scenario.
        generation: u64,
        /// What to plan.
        scenario: Scenario,
    },
    /// Change the pacing.
    SetMode(RunMode),
    /// Take this many steps while paused.
    Step(usize),
    /// Drop the run and the comparison in progress (a plan file replaced them).
    Cancel,
    /// Plan `scenario` with every method, after the main plan, for a side-by-side table.
    Compare {
        /// Generation of this scenario.
        generation: u64,
        /// What to plan (its method is ignored).
        scenario: Scenario,
    },
}

/// One method's result in a comparison.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct CompareRow {
    /// The method.
    pub method: hexfleet_core::Method,
    /// Its plan's metrics.
    pub metrics: hexfleet_core::metrics::FleetMetrics,
    /// Its planning time.
    pub timings: Timings,
}

/// Time spent in each phase (running steps only, pauses excluded).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Timings {
    /// Cell assignment.
    pub assign: Duration,
    /// Tours.
    pub tours: Duration,
}

/// Which phase a run is in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum PhaseKind {
    /// Assigning cells.
    Assigning,
    /// Optimising tours.
    Touring,
    /// Splitting tours into sorties.
    Splitting,
}

/// A run's partial state, for animation and progress.
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub struct Snapshot {
    /// The scenario's generation.
    pub generation: u64,
    /// Cells whose owner changed since the run's previous snapshot (since
    /// the start cells, for the first one), with their new owner, in the
    /// order to apply them.
    pub owner_changes: Vec<(CellId, Option<UavId>)>,
    /// Tours that changed since the previous snapshot (UAV, its tour so far).
    pub tour_changes: Vec<(usize, Tour)>,
    /// Tours so far (finished ones and the one in progress).
    pub tour_count: usize,
    /// Sorties that changed since the previous snapshot (UAV, its sorties).
    pub sortie_changes: Vec<(usize, Vec<Tour>)>,
    /// UAVs split into sorties so far.
    pub sortie_count: usize,
    /// Current phase.
    pub phase: PhaseKind,
    /// Cells assigned (start cells included).
    pub assigned: usize,
    /// Cells to assign in all (every cell but the sink).
    pub to_assign: usize,
    /// Time spent so far.
    pub timings: Timings,
    /// Steps taken so far.
    pub steps: u64,
    /// Where only the UAVs needed fly: the search over fleet sizes so far.
    pub sizes: Option<hexfleet_core::sizes::SizeSearch>,
}

impl Snapshot {
    /// Folds `newer`, the next snapshot, into this one (a snapshot that
    /// could not be delivered yet): of the same run, the changes of both, in
    /// order, and the newer counters; of a newer run, just `newer`.
    pub fn merge(&mut self, newer: Snapshot) {
        if newer.generation != self.generation {
            // A newer run: the older one's changes are stale.
            *self = newer;
            return;
        }
        self.owner_changes.extend(newer.owner_changes);
        self.tour_changes.extend(newer.tour_changes);
        self.sortie_changes.extend(newer.sortie_changes);
        self.tour_count = newer.tour_count;
        self.sortie_count = newer.sortie_count;
        self.phase = newer.phase;
        self.assigned = newer.assigned;
        self.to_assign = newer.to_assign;
        self.timings = newer.timings;
        self.steps = newer.steps;
        self.sizes = newer.sizes;
    }
}

/// What the worker reports. (Serialised for the browser's worker, all but
/// [`Update::Started`], whose opening state the page rebuilds: see [`wire`].)
#[derive(Debug, Clone, serde::Serialize, serde::Deserialize)]
pub enum Update {
    /// A run started: its grid, sink and start cells, and the opening
    /// state the map shows (built here, so that the UI thread does not
    /// spend O(cells) on it).
    #[serde(skip)]
    Started {
        /// The scenario's generation.
        generation: u64,
        /// The tessellation.
        grid: Arc<Grid>,
        /// The sink (the first base's depot).
        sink: CellId,
        /// The bases, each with its UAVs.
        bases: Vec<hexfleet_core::base::Base>,
        /// Start cells.
        starts: Vec<CellId>,
        /// Owner of each cell: each UAV its start cell, no other.
        owner: Vec<Option<UavId>>,
        /// The scene of that state (its version is the UI's to set).
        scene: Arc<Scene>,
    },
    /// Partial state.
    Snapshot(Snapshot),
    /// The finished plan.
    Finished {
        /// The scenario's generation.
        generation: u64,
        /// The plan.
        plan: Arc<Plan>,
        /// Time spent in each phase.
        timings: Timings,
    },
    /// Every method's metrics on the scenario.
    Compared {
        /// The scenario's generation.
        generation: u64,
        /// One row per method.
        rows: Vec<CompareRow>,
    },
    /// The comparison could not be made (the run itself goes on).
    CompareFailed {
        /// The scenario's generation.
        generation: u64,
        /// Why, in one line.
        error: String,
    },
    /// The scenario was refused.
    Failed {
        /// The scenario's generation.
        generation: u64,
        /// Why, in one line.
        error: String,
    },
}

/// The worker is gone (it could not start, or its thread ended): nothing it
/// was asked will be answered. The app shows why and starts a new worker on
/// the next edit.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct WorkerGone {
    /// Why, in one line.
    pub reason: String,
}

/// The message of a caught panic, for the user.
pub(crate) fn panic_message(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| (*s).to_owned())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown error".into())
}

impl Update {
    /// The generation this update belongs to.
    pub fn generation(&self) -> u64 {
        match self {
            Update::Started { generation, .. }
            | Update::Finished { generation, .. }
            | Update::Compared { generation, .. }
            | Update::CompareFailed { generation, .. }
            | Update::Failed { generation, .. } => *generation,
            Update::Snapshot(s) => s.generation,
        }
    }
}
