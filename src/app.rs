//! The coordinator: the planner's state, its panels, the worker's updates
//! and persistence. Settings live in [`crate::settings`], file I/O in
//! [`crate::files`], the panels in [`crate::ui`].

use std::sync::Arc;

use glam::DVec2;
use hexfleet_core::Plan;
use hexfleet_core::Scenario;
use hexfleet_core::assign::UavId;
use hexfleet_core::export::Format;
use hexfleet_core::grid::{CellId, Grid};
use hexfleet_core::tour::Tour;
use web_time::Duration;

use crate::files::{FileStatus, Files, Opened};
use crate::render::scene::{MapView, Scene, SceneInput};
use crate::settings::Settings;
use crate::ui::map_view::{self, MapInput};
use crate::ui::{metrics_panel, scenario_panel};
use crate::worker::{Command, CompareRow, PhaseKind, Timings, Update, Worker, WorkerGone};

/// Longest time a frame spends taking updates from the worker.
const DRAIN_BUDGET: Duration = Duration::from_millis(4);
/// Longest time a frame gives the web worker's time slice.
const WORKER_SLICE: Duration = Duration::from_millis(6);

/// What the map shows: the latest run's (partial) state.
#[derive(Default)]
struct Live {
    grid: Option<Arc<Grid>>,
    sink: CellId,
    starts: Vec<CellId>,
    owner: Vec<Option<UavId>>,
    tours: Vec<Tour>,
    phase: Option<PhaseKind>,
    assigned: usize,
    to_assign: usize,
    running: bool,
}

/// The hexfleet planner.
pub struct HexfleetApp {
    settings: Settings,
    ctx: egui::Context,
    worker: Worker,
    /// Why the worker is gone, once it is (a new one starts on the next edit).
    worker_gone: Option<String>,
    generation: u64,
    live: Live,
    plan: Option<Arc<Plan>>,
    timings: Option<Timings>,
    error: Option<String>,
    files: Files,
    file_status: Option<FileStatus>,
    scene: Arc<Scene>,
    scene_dirty: bool,
    scene_version: u64,
    gpu: bool,
    fit_requested: bool,
    map_rect: Option<egui::Rect>,
    /// Every method's metrics on the current scenario, once asked for.
    comparison: Option<Vec<CompareRow>>,
    comparing: bool,
}

/// A worker that asks `ctx` for a repaint after each update.
fn new_worker(ctx: &egui::Context) -> Worker {
    let repaint_ctx = ctx.clone();
    Worker::new(move || repaint_ctx.request_repaint())
}

impl HexfleetApp {
    /// Creates the app: installs the map renderer, restores the last settings
    /// (or the paper's 300 m × 300 m scenario) and starts planning.
    pub fn new(cc: &eframe::CreationContext<'_>) -> HexfleetApp {
        let gpu = cc.wgpu_render_state.as_ref().is_some_and(|rs| {
            crate::render::egui_bridge::install(rs);
            true
        });
        let stored: Option<Settings> = cc.storage.and_then(|s| eframe::get_value(s, eframe::APP_KEY));
        let fit_requested = stored.is_none();
        HexfleetApp::with_settings(&cc.egui_ctx, stored.unwrap_or_default(), gpu, fit_requested)
    }

    fn with_settings(ctx: &egui::Context, settings: Settings, gpu: bool, fit_requested: bool) -> HexfleetApp {
        let mut app = HexfleetApp {
            settings,
            ctx: ctx.clone(),
            worker: new_worker(ctx),
            worker_gone: None,
            generation: 0,
            live: Live::default(),
            plan: None,
            timings: None,
            error: None,
            files: Files::default(),
            file_status: None,
            scene: Arc::new(Scene::default()),
            scene_dirty: false,
            scene_version: 0,
            gpu,
            fit_requested,
            map_rect: None,
            comparison: None,
            comparing: false,
        };
        app.worker.send(Command::SetMode(app.settings.mode()));
        app.replan();
        app
    }

    /// What is saved for the next start.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// The scenario being edited.
    pub fn scenario(&self) -> &Scenario {
        &self.settings.scenario
    }

    /// The last finished plan of the current scenario (or the loaded file).
    pub fn plan(&self) -> Option<&Plan> {
        self.plan.as_deref()
    }

    /// The scenario's error, if the worker refused it or its run failed.
    pub fn error(&self) -> Option<&str> {
        self.error.as_deref()
    }

    /// Why the planning worker is gone, if it is (it restarts on the next edit).
    pub fn worker_gone(&self) -> Option<&str> {
        self.worker_gone.as_deref()
    }

    /// The outcome of the last file action.
    pub fn file_status(&self) -> Option<&FileStatus> {
        self.file_status.as_ref()
    }

    /// Whether no run is in progress.
    pub fn is_idle(&self) -> bool {
        !self.live.running
    }

    /// Whether a comparison of the methods is in progress.
    pub fn is_comparing(&self) -> bool {
        self.comparing
    }

    /// Where cell `cell` is drawn on screen, if it is shown.
    pub fn cell_screen_pos(&self, cell: CellId) -> Option<egui::Pos2> {
        let grid = self.live.grid.as_ref()?;
        let rect = self.map_rect?;
        ((cell as usize) < grid.len()).then(|| map_view::screen_pos(&self.settings.view, rect, grid.centre(cell)))
    }

    /// The side-by-side metrics of every method, once computed.
    pub fn comparison(&self) -> Option<&[CompareRow]> {
        self.comparison.as_deref()
    }

    /// Starts a new worker if the last one is gone (on the next edit).
    fn ensure_worker(&mut self) {
        if self.worker_gone.take().is_some() {
            self.worker = new_worker(&self.ctx);
            self.worker.send(Command::SetMode(self.settings.mode()));
        }
    }

    /// Plans the current scenario with every method, for the comparison table.
    fn compare_methods(&mut self) {
        self.ensure_worker();
        self.comparing = true;
        self.comparison = None;
        self.worker.send(Command::Compare { generation: self.generation, scenario: self.settings.scenario.clone() });
    }

    /// Plans the current scenario again.
    fn replan(&mut self) {
        self.ensure_worker();
        self.generation += 1;
        self.live.running = true;
        self.comparison = None;
        self.comparing = false;
        self.worker.send(Command::Plan { generation: self.generation, scenario: self.settings.scenario.clone() });
    }

    /// Loads a plan file's text; on error keeps the current plan and says why.
    /// A loaded plan is shown as it is (never re-planned) until the next edit.
    pub fn load_plan_text(&mut self, name: &str, text: &str) {
        match Plan::from_json(text).map_err(|e| e.to_string()).and_then(|plan| {
            let prepared = plan.scenario.prepare().map_err(|e| e.to_string())?;
            Ok((plan, prepared))
        }) {
            Ok((plan, prepared)) => {
                // Anything running or compared belongs to the old scenario.
                self.generation += 1;
                self.worker.send(Command::Cancel);
                self.comparison = None;
                self.comparing = false;
                self.settings.scenario = plan.scenario.clone();
                self.live = Live {
                    grid: Some(prepared.grid),
                    sink: plan.sink,
                    starts: plan.starts.clone(),
                    owner: plan.owner.clone(),
                    tours: plan.tours.clone(),
                    phase: None,
                    assigned: plan.cells.len().saturating_sub(1),
                    to_assign: plan.cells.len().saturating_sub(1),
                    running: false,
                };
                self.plan = Some(Arc::new(plan));
                self.timings = None;
                self.error = None;
                self.scene_dirty = true;
                self.fit_requested = true;
                self.file_status = Some(FileStatus::Done(format!("opened {name}")));
            }
            Err(err) => self.file_status = Some(FileStatus::Failed(format!("{name}: {err}"))),
        }
    }

    /// Loads a file the user picked (or says why it could not be read).
    fn load_opened(&mut self, opened: Opened) {
        match opened.text {
            Ok(text) => self.load_plan_text(&opened.name, &text),
            Err(err) => self.file_status = Some(FileStatus::Failed(format!("{}: {err}", opened.name))),
        }
    }

    /// Opens the plan file at `path`; on error keeps the current plan and says why.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn open_path(&mut self, path: &std::path::Path) {
        self.load_opened(crate::files::read(path));
    }

    /// Writes the current plan in `format` as the folder `folder`, whole or not at all.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn export_to(&mut self, format: Format, folder: &std::path::Path) {
        let Some(plan) = &self.plan else { return };
        self.file_status = Some(match hexfleet_core::export::export(plan, format) {
            Ok(files) => crate::files::export_into(folder, format, &files),
            Err(err) => FileStatus::Failed(format!("export failed: {err}")),
        });
    }

    /// The current plan as file text, if there is one.
    pub fn plan_text(&self) -> Option<String> {
        self.plan.as_ref().map(|p| p.to_json())
    }

    fn save_dialog(&mut self) {
        if let Some(text) = self.plan_text()
            && let Some(status) = self.files.save_plan(&text)
        {
            self.file_status = Some(status);
        }
    }

    fn export_dialog(&mut self, format: Format) {
        let Some(plan) = &self.plan else { return };
        match hexfleet_core::export::export(plan, format) {
            Ok(files) => {
                if let Some(status) = self.files.export(format, &files) {
                    self.file_status = Some(status);
                }
            }
            Err(err) => self.file_status = Some(FileStatus::Failed(format!("export failed: {err}"))),
        }
    }

    fn drain_updates(&mut self) {
        let started = web_time::Instant::now();
        while started.elapsed() < DRAIN_BUDGET {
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

    fn on_worker_gone(&mut self, gone: WorkerGone) {
        if self.worker_gone.is_none() {
            log::error!("{}", gone.reason);
            self.worker_gone = Some(gone.reason);
            self.live.running = false;
            self.comparing = false;
        }
    }

    fn apply(&mut self, update: Update) {
        match update {
            Update::Started { grid, sink, starts, .. } => {
                let cells = grid.len();
                let mut owner = vec![None; cells];
                for (uav, &s) in starts.iter().enumerate() {
                    owner[s as usize] = Some(uav as UavId);
                }
                // A new area (an edit, not the first plan) is shown whole.
                let area_changed = self.live.grid.as_ref().is_some_and(|g| g.spec() != grid.spec());
                self.live = Live {
                    grid: Some(grid),
                    sink,
                    starts,
                    owner,
                    tours: Vec::new(),
                    phase: Some(PhaseKind::Assigning),
                    assigned: 0,
                    to_assign: cells.saturating_sub(1),
                    running: true,
                };
                self.error = None;
                self.fit_requested |= area_changed;
                self.scene_dirty = true;
            }
            Update::Snapshot(s) => {
                self.live.owner = s.owner;
                self.live.tours = s.tours;
                self.live.phase = Some(s.phase);
                self.live.assigned = s.assigned;
                self.live.to_assign = s.to_assign;
                self.scene_dirty = true;
            }
            Update::Finished { plan, timings, .. } => {
                self.live.owner.clone_from(&plan.owner);
                self.live.tours.clone_from(&plan.tours);
                self.live.assigned = self.live.to_assign;
                self.live.phase = None;
                self.live.running = false;
                publish_summary(&plan);
                self.plan = Some(plan);
                self.timings = Some(timings);
                self.scene_dirty = true;
            }
            Update::Compared { rows, .. } => {
                self.comparison = Some(rows);
                self.comparing = false;
            }
            Update::Failed { error, .. } => {
                self.error = Some(error);
                self.live.running = false;
                self.comparing = false;
            }
        }
    }

    fn rebuild_scene(&mut self) {
        if !self.scene_dirty {
            return;
        }
        self.scene_dirty = false;
        let Some(grid) = &self.live.grid else { return };
        self.scene_version += 1;
        let spec = grid.spec();
        let input = SceneInput {
            centres: grid.centres(),
            owner: &self.live.owner,
            sink: self.live.sink,
            starts: &self.live.starts,
            tours: &self.live.tours,
            area_m: DVec2::new(spec.length_m, spec.width_m),
            radius_m: spec.radius_m,
        };
        self.scene = Arc::new(Scene::build(&input, self.scene_version));
    }

    fn menu_ui(&mut self, ui: &mut egui::Ui) {
        egui::MenuBar::new().ui(ui, |ui| {
            ui.menu_button("File", |ui| {
                if ui.button("Open plan…").clicked() {
                    self.files.open_dialog();
                    ui.close();
                }
                if ui.add_enabled(self.plan.is_some(), egui::Button::new("Save plan…")).clicked() {
                    self.save_dialog();
                    ui.close();
                }
                ui.add_enabled_ui(self.plan.is_some(), |ui| {
                    ui.menu_button("Export", |ui| {
                        for format in Format::ALL {
                            if ui.button(format.label()).clicked() {
                                self.export_dialog(format);
                                ui.close();
                            }
                        }
                    });
                });
            });
            ui.menu_button("View", |ui| {
                if ui.button("Fit to area").clicked() {
                    self.fit_requested = true;
                    ui.close();
                }
                ui.checkbox(&mut self.settings.show_timings, "Show planning times");
            });
            ui.menu_button("Scenario", |ui| {
                if ui.button("Reset to the paper's 300 m × 300 m").clicked() {
                    self.settings.scenario = Scenario::default();
                    self.fit_requested = true;
                    self.replan();
                    ui.close();
                }
            });
        });
    }

    fn left_panel_ui(&mut self, ui: &mut egui::Ui) {
        ui.heading("Scenario");
        if scenario_panel::scenario_ui(ui, &mut self.settings.scenario) && self.settings.auto_replan {
            self.replan();
        }
        ui.separator();
        ui.heading("Run");
        let actions = scenario_panel::run_controls_ui(ui, &mut self.settings);
        if actions.mode_changed {
            self.worker.send(Command::SetMode(self.settings.mode()));
        }
        if actions.step {
            self.worker.send(Command::Step(1));
        }
        if actions.replan {
            self.replan();
        }
        self.progress_ui(ui);
        if let Some(error) = &self.error {
            ui.colored_label(egui::Color32::from_rgb(190, 30, 30), format!("Error: {error}"));
        }
        if let Some(reason) = &self.worker_gone {
            ui.colored_label(
                egui::Color32::from_rgb(190, 30, 30),
                format!("The planner stopped: {reason}. It restarts on the next edit or Re-plan."),
            );
        }
        if let Some(status) = &self.file_status {
            let color = if status.is_ok() {
                egui::Color32::from_rgb(30, 120, 50)
            } else {
                egui::Color32::from_rgb(190, 30, 30)
            };
            ui.colored_label(color, status.text());
        }
    }

    fn progress_ui(&self, ui: &mut egui::Ui) {
        let live = &self.live;
        if !live.running {
            let text = if self.error.is_some() || self.worker_gone.is_some() { "stopped" } else { "plan ready" };
            ui.add(egui::ProgressBar::new(1.0).text(text));
            return;
        }
        let (fraction, text) = if live.phase == Some(PhaseKind::Touring) {
            let uavs = self.settings.scenario.uavs.max(1);
            let done = live.tours.len().saturating_sub(1).min(uavs);
            (0.5 + 0.5 * done as f32 / uavs as f32, format!("optimising tours {done}/{uavs}"))
        } else {
            let total = live.to_assign.max(1);
            (0.5 * live.assigned as f32 / total as f32, format!("assigning cells {}/{}", live.assigned, live.to_assign))
        };
        let paused = if self.settings.paused { " (paused)" } else { "" };
        ui.add(egui::ProgressBar::new(fraction).text(format!("{text}{paused}")));
    }
}

/// A finished plan's key figures, as the app publishes them: fleet size,
/// cells, sink and metrics. The browser's end-to-end test compares the
/// browser's summary with the desktop app's.
pub fn plan_summary(plan: &Plan) -> serde_json::Value {
    serde_json::json!({
        "uavs": plan.scenario.uavs,
        "cells": plan.cells.len(),
        "sink": plan.sink,
        "metrics": plan.metrics,
    })
}

/// On the web, writes the finished plan's key figures into the page
/// (`<pre id="plan_summary">`), so tests and scripts can read what the canvas shows.
#[cfg(target_arch = "wasm32")]
fn publish_summary(plan: &Plan) {
    let summary = plan_summary(plan);
    if let Some(element) =
        eframe::web_sys::window().and_then(|w| w.document()).and_then(|d| d.get_element_by_id("plan_summary"))
    {
        element.set_text_content(Some(&summary.to_string()));
    }
}

#[cfg(not(target_arch = "wasm32"))]
fn publish_summary(_plan: &Plan) {}

impl eframe::App for HexfleetApp {
    fn logic(&mut self, _ctx: &egui::Context, _frame: &mut eframe::Frame) {
        if let Some(opened) = self.files.take_opened() {
            self.load_opened(opened);
        }
        self.worker.tick(WORKER_SLICE);
        self.drain_updates();
        self.rebuild_scene();
    }

    fn ui(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        egui::Panel::top("menu").show(ui, |ui| self.menu_ui(ui));
        egui::Panel::left("scenario").resizable(false).exact_size(300.0).show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| self.left_panel_ui(ui));
        });
        egui::Panel::right("metrics").resizable(false).exact_size(320.0).show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| {
                if metrics_panel::comparison_ui(ui, self.comparison.as_deref(), self.comparing) {
                    self.compare_methods();
                }
                ui.add_space(4.0);
                match &self.plan {
                    Some(plan) => metrics_panel::metrics_ui(
                        ui,
                        plan,
                        self.timings.as_ref().filter(|_| self.settings.show_timings),
                    ),
                    None => {
                        ui.label("No plan yet.");
                    }
                }
            });
        });
        egui::CentralPanel::no_frame().show(ui, |ui| {
            let input = MapInput {
                grid: self.live.grid.as_ref(),
                owner: &self.live.owner,
                sink: self.live.sink,
                scene: &self.scene,
                gpu: self.gpu,
            };
            let response = map_view::map_ui(ui, &mut self.settings.view, &input);
            self.map_rect = response.rect;
            if let Some(cell) = response.clicked
                && self.settings.scenario.sink != Some(cell)
            {
                self.settings.scenario.sink = Some(cell);
                self.replan();
            }
        });
        if self.fit_requested
            && let (Some(rect), Some(grid)) = (self.map_rect, &self.live.grid)
        {
            let size = DVec2::new(f64::from(rect.width()), f64::from(rect.height()));
            self.settings.view = MapView::fit_grid(grid, size);
            self.fit_requested = false;
            ui.ctx().request_repaint();
        }
        // On the web the worker runs inside frames, so frames must keep coming.
        if self.live.running && cfg!(target_arch = "wasm32") {
            ui.ctx().request_repaint();
        }
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        eframe::set_value(storage, eframe::APP_KEY, &self.settings);
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use std::time::{Duration, Instant};

    use egui_kittest::Harness;
    use egui_kittest::kittest::Queryable as _;

    use super::*;
    use crate::worker::engine::Engine;

    fn harness() -> Harness<'static, HexfleetApp> {
        Harness::builder().with_size([1280.0, 800.0]).build_eframe(|cc| HexfleetApp::new(cc))
    }

    /// Steps until `done` holds (a minute at most).
    fn step_until(h: &mut Harness<'static, HexfleetApp>, what: &str, done: impl Fn(&HexfleetApp) -> bool) {
        let deadline = Instant::now() + Duration::from_mins(1);
        while !done(h.state()) {
            h.step();
            assert!(Instant::now() < deadline, "timed out waiting for {what}");
            std::thread::sleep(Duration::from_millis(2));
        }
        h.run_steps(2);
    }

    fn plan_of(app: &HexfleetApp, uavs: usize) -> bool {
        app.is_idle() && app.plan().is_some_and(|p| p.scenario.uavs == uavs)
    }

    #[test]
    fn a_run_that_panics_shows_the_error_and_the_next_edit_plans_again() {
        let mut h = harness();
        step_until(&mut h, "the first plan", |a| plan_of(a, 4));
        let ctx = h.state().ctx.clone();
        h.state_mut().worker = Worker::with_engine(Engine::failing_at_step(1), move || ctx.request_repaint());
        h.get_by_label("+").click();
        step_until(&mut h, "the failure", |a| a.error().is_some());
        assert!(h.state().error().unwrap().contains("internal error"), "{:?}", h.state().error());
        assert!(h.state().is_idle(), "a failed run still shows as running");
        let _ = h.get_by_label_contains("planning failed");
        // The failure fired once: the next edit plans.
        h.get_by_label("+").click();
        step_until(&mut h, "the plan after the failure", |a| plan_of(a, 6));
        assert!(h.state().error().is_none());
    }

    #[test]
    fn a_worker_that_is_gone_is_shown_and_restarted_on_the_next_edit() {
        let mut h = harness();
        step_until(&mut h, "the first plan", |a| plan_of(a, 4));
        h.state().worker.stop_thread_for_test();
        step_until(&mut h, "the lost worker", |a| a.worker_gone().is_some());
        assert!(h.state().worker_gone().unwrap().contains("stopped"));
        let _ = h.get_by_label_contains("The planner stopped");
        h.get_by_label("+").click();
        step_until(&mut h, "a plan from the new worker", |a| plan_of(a, 5));
        assert!(h.state().worker_gone().is_none());
        assert!(h.query_by_label_contains("The planner stopped").is_none());
    }
}
