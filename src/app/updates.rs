//! The planning worker's side of the app: the commands that start a run,
//! and the worker's updates applied to the live state the map shows.

use crate::files::FileStatus;
use crate::render::scene::{Scene, SceneDelta, SceneInput};
use crate::worker::{Command, PhaseKind, Update, Worker, WorkerGone};
use glam::DVec2;
use hexfleet_core::Scenario;
use hexfleet_core::assign::UavId;
use hexfleet_core::grid::{CellId, Grid};
use hexfleet_core::tour::Tour;
use std::sync::Arc;
use web_time::Duration;

use super::HexfleetApp;

/// Longest time a frame spends taking updates from the worker.
pub(super) const DRAIN_BUDGET: Duration = Duration::from_millis(4);

/// Longest time a frame gives the web worker's time slice.
pub(super) const WORKER_SLICE: Duration = Duration::from_millis(6);

/// What the map shows: the latest run's (partial) state.
#[derive(Default)]
pub(super) struct Live {
    pub(super) grid: Option<Arc<Grid>>,
    pub(super) sink: CellId,
    /// The bases, each with its UAVs.
    pub(super) bases: Vec<hexfleet_core::base::Base>,
    pub(super) starts: Vec<CellId>,
    pub(super) owner: Vec<Option<UavId>>,
    pub(super) tours: Vec<Tour>,
    /// Sorties of the UAVs split so far (all of them in a finished plan).
    pub(super) sorties: Vec<Vec<Tour>>,
    pub(super) phase: Option<PhaseKind>,
    pub(super) assigned: usize,
    pub(super) to_assign: usize,
    pub(super) running: bool,
    /// Cells each UAV holds in `owner` (kept up to date with it).
    pub(super) counts: Vec<usize>,
    /// Where only the UAVs needed fly: the search over fleet sizes so far.
    pub(super) sizes: Option<hexfleet_core::sizes::SizeSearch>,
}

impl Live {
    /// What the map's scene is built from (none before the first run).
    pub(super) fn scene_input(&self) -> Option<SceneInput<'_>> {
        let grid = self.grid.as_deref()?;
        let spec = grid.spec();
        Some(SceneInput {
            centres: grid.centres(),
            owner: &self.owner,
            sink: self.sink,
            starts: &self.starts,
            tours: &self.tours,
            sorties: &self.sorties,
            area_m: DVec2::new(spec.length_m, spec.width_m),
            radius_m: spec.radius_m,
            grid: Some(grid),
        })
    }

    /// Counts every UAV's cells again (after `owner` was replaced whole).
    pub(super) fn recount(&mut self) {
        self.counts = vec![0; self.starts.len()];
        for uav in self.owner.iter().flatten() {
            if let Some(c) = self.counts.get_mut(*uav as usize) {
                *c += 1;
            }
        }
    }

    /// Gives `cell` to `owner`, keeping the counts.
    pub(super) fn set_owner(&mut self, cell: CellId, owner: Option<UavId>) -> bool {
        let Some(slot) = self.owner.get_mut(cell as usize) else { return false };
        let old = std::mem::replace(slot, owner);
        for (uav, delta) in [(old, -1), (owner, 1)] {
            if let Some(c) = uav.and_then(|u| self.counts.get_mut(u as usize)) {
                *c = c.saturating_add_signed(delta);
            }
        }
        true
    }
}

/// A worker that asks `ctx` for a repaint after each update.
pub(super) fn new_worker(ctx: &egui::Context) -> Worker {
    let repaint_ctx = ctx.clone();
    Worker::new(move || repaint_ctx.request_repaint())
}

/// Resizes `list` to `len` entries (new ones empty), marking every index
/// that appears or disappears.
pub(super) fn resize_marking<T: Clone + Default>(list: &mut Vec<T>, len: usize, marked: &mut Vec<usize>) {
    let before = list.len();
    marked.extend(len.min(before)..len.max(before));
    list.resize(len, T::default());
}

impl HexfleetApp {
    /// Starts a new worker if the last one is gone (on the next edit).
    pub(super) fn ensure_worker(&mut self) {
        if self.worker_gone.take().is_some() {
            self.worker = new_worker(&self.ctx);
            self.worker.send(Command::SetMode(self.settings.mode()));
        }
    }

    /// Plans the current scenario with every method, for the comparison table.
    pub(super) fn compare_methods(&mut self) {
        self.ensure_worker();
        self.comparing = true;
        self.comparison = None;
        self.worker.send(Command::Compare { generation: self.generation, scenario: self.settings.scenario.clone() });
    }

    /// Plans `scenario` (as an edit would), animated at `steps_per_second`
    /// if given, else at full speed: for benchmarks and scripts.
    pub fn plan_scenario(&mut self, scenario: Scenario, steps_per_second: Option<f64>) {
        self.settings.animate = steps_per_second.is_some();
        if let Some(rate) = steps_per_second {
            self.settings.steps_per_second = rate;
        }
        self.ensure_worker();
        self.worker.send(Command::SetMode(self.settings.mode()));
        self.settings.scenario = scenario;
        self.fit_requested = true;
        self.replan();
    }

    /// Whether the map's scene, kept up to date update by update, draws
    /// what a scene built whole from the live state draws (O(cells), for
    /// tests).
    pub fn scene_is_current(&self) -> bool {
        let Some(input) = self.live.scene_input() else { return false };
        self.pending_cells.is_empty()
            && self.pending_tours.is_empty()
            && !self.scene_dirty
            && self.scene.same_content(&Scene::build(&input, 0))
    }

    /// Plans the current scenario again.
    pub(super) fn replan(&mut self) {
        self.ensure_worker();
        self.generation += 1;
        self.live.running = true;
        self.comparison = None;
        self.comparing = false;
        self.worker.send(Command::Plan { generation: self.generation, scenario: self.settings.scenario.clone() });
    }

    pub(super) fn drain_updates(&mut self) {
        let started = web_time::Instant::now();
        loop {
            if started.elapsed() >= DRAIN_BUDGET {
                // More may wait, and the worker asks for no frame for updates
                // it sent already: the next frame takes them.
                self.ctx.request_repaint();
                break;
            }
            match self.worker.try_recv() {
                Ok(Some(update)) => {
                    if update.generation() == self.generation {
                        self.apply(update);
                    } // else stale: a newer edit superseded it
                }
                Ok(None) => break,
                Err(gone) => {
                    self.on_worker_gone(gone);
                    break;
                }
            }
        }
    }

    pub(super) fn on_worker_gone(&mut self, gone: WorkerGone) {
        if self.worker_gone.is_none() {
            log::error!("{}", gone.reason);
            self.worker_gone = Some(gone.reason);
            self.live.running = false;
            self.comparing = false;
        }
    }

    pub(super) fn apply(&mut self, update: Update) {
        match update {
            Update::Started { grid, sink, bases, starts, owner, mut scene, .. } => {
                let cells = grid.len();
                let counts = (0..starts.len())
                    .map(|u| usize::from(starts.get(u).and_then(|&s| owner.get(s as usize)) == Some(&Some(u as UavId))))
                    .collect();
                // A new area (an edit, not the first plan) is shown whole.
                let area_changed = self.live.grid.as_ref().is_some_and(|g| g.spec() != grid.spec());
                self.live = Live {
                    grid: Some(grid),
                    sink,
                    bases,
                    starts,
                    owner,
                    tours: Vec::new(),
                    sorties: Vec::new(),
                    phase: Some(PhaseKind::Assigning),
                    assigned: 0,
                    to_assign: cells.saturating_sub(1),
                    running: true,
                    counts,
                    sizes: None,
                };
                self.error = None;
                self.fit_requested |= area_changed;
                // The worker built the opening scene: what a full rebuild of
                // this state gives, O(1) here.
                self.scene_version += 1;
                Arc::make_mut(&mut scene).version = self.scene_version;
                self.scene = scene;
                self.scene_dirty = false;
                self.pending_cells.clear();
                self.pending_tours.clear();
            }
            Update::Snapshot(s) => {
                for (cell, owner) in s.owner_changes {
                    if self.live.set_owner(cell, owner) {
                        self.pending_cells.push(cell);
                    }
                }
                resize_marking(&mut self.live.tours, s.tour_count, &mut self.pending_tours);
                for (uav, tour) in s.tour_changes {
                    if let Some(slot) = self.live.tours.get_mut(uav) {
                        *slot = tour;
                        self.pending_tours.push(uav);
                    }
                }
                resize_marking(&mut self.live.sorties, s.sortie_count, &mut self.pending_tours);
                for (uav, sorties) in s.sortie_changes {
                    if let Some(slot) = self.live.sorties.get_mut(uav) {
                        *slot = sorties;
                        self.pending_tours.push(uav);
                    }
                }
                self.live.phase = Some(s.phase);
                self.live.assigned = s.assigned;
                self.live.to_assign = s.to_assign;
                self.live.sizes = s.sizes;
            }
            Update::Finished { plan, timings, .. } => {
                // Over terrain the sorties may be split again: shown as flown.
                let plan = self.over_terrain(plan);
                // What the last snapshots did not show yet (one comparison, O(cells)).
                for (cell, owner) in plan.owner.iter().enumerate() {
                    if self.live.owner.get(cell) != Some(owner) && self.live.set_owner(cell as CellId, *owner) {
                        self.pending_cells.push(cell as CellId);
                    }
                }
                let uavs = plan.tours.len().max(self.live.tours.len()).max(self.live.sorties.len());
                self.pending_tours.extend((0..uavs).filter(|&u| {
                    self.live.tours.get(u) != plan.tours.get(u) || self.live.sorties.get(u) != plan.sorties.get(u)
                }));
                self.live.tours.clone_from(&plan.tours);
                self.live.sorties.clone_from(&plan.sorties);
                self.live.assigned = self.live.to_assign;
                self.live.phase = None;
                self.live.running = false;
                crate::page::publish_summary(&plan);
                self.planned = Some(Arc::clone(&plan));
                self.plan = Some(plan);
                self.timings = Some(timings);
            }
            Update::Compared { rows, .. } => {
                self.comparison = Some(rows);
                self.comparing = false;
            }
            Update::CompareFailed { error, .. } => {
                self.comparing = false;
                self.file_status = Some(FileStatus::Failed(format!("comparison failed: {error}")));
            }
            Update::Failed { error, .. } => {
                self.error = Some(error);
                self.live.running = false;
            }
        }
    }

    /// Shows `plan` (over `grid`, the grid of its scenario) as it is: the
    /// map, the metrics and the timeline, never re-planned until the next
    /// edit. Anything running or compared belongs to what was shown before.
    pub(super) fn show_plan(&mut self, plan: Arc<hexfleet_core::Plan>, grid: Arc<Grid>) {
        self.generation += 1;
        self.worker.send(Command::Cancel);
        self.comparison = None;
        self.comparing = false;
        self.live = Live {
            grid: Some(grid),
            sink: plan.sink,
            bases: plan.bases.clone(),
            starts: plan.starts.clone(),
            owner: plan.owner.clone(),
            tours: plan.tours.clone(),
            sorties: plan.sorties.clone(),
            phase: None,
            assigned: plan.cells.len().saturating_sub(1),
            to_assign: plan.cells.len().saturating_sub(1),
            running: false,
            counts: Vec::new(),
            sizes: None,
        };
        self.live.recount();
        self.plan = Some(plan);
        self.timings = None;
        self.error = None;
        self.scene_dirty = true;
    }

    /// Brings the scene up to the live state: whole after a new run or
    /// plan, else just what the updates since the last frame changed.
    pub(super) fn rebuild_scene(&mut self) {
        if !self.scene_dirty && self.pending_cells.is_empty() && self.pending_tours.is_empty() {
            return;
        }
        let full = std::mem::take(&mut self.scene_dirty);
        let cells = std::mem::take(&mut self.pending_cells);
        let mut tours = std::mem::take(&mut self.pending_tours);
        let Some(input) = self.live.scene_input() else { return };
        self.scene_version += 1;
        if full {
            self.scene = Arc::new(Scene::build(&input, self.scene_version));
        } else {
            tours.sort_unstable();
            tours.dedup();
            Arc::make_mut(&mut self.scene).update(
                &input,
                SceneDelta { cells: &cells, tours: &tours },
                self.scene_version,
            );
        }
    }
}
