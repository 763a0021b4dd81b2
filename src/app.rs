//! The planner's state, its panels and its persistence.

use std::sync::Arc;

use glam::DVec2;
use hexfleet_core::assign::UavId;
use hexfleet_core::export::Format;
use hexfleet_core::grid::{CellId, Grid};
use hexfleet_core::tour::Tour;
use hexfleet_core::{Plan, Scenario};
use serde::{Deserialize, Serialize};
use web_time::Duration;

use crate::render::scene::{MapView, Scene, SceneInput};
use crate::ui::map_view::{self, MapInput};
use crate::ui::{metrics_panel, scenario_panel};
use crate::worker::{Command, CompareRow, PhaseKind, RunMode, Timings, Update, Worker};

/// Longest time a frame spends taking updates from the worker.
const DRAIN_BUDGET: Duration = Duration::from_millis(4);
/// Longest time a frame gives the web worker's time slice.
const WORKER_SLICE: Duration = Duration::from_millis(6);

/// What is restored on the next start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Settings {
    /// The scenario being edited.
    pub scenario: Scenario,
    /// The map's view.
    pub view: MapView,
    /// Re-plan on every change.
    pub auto_replan: bool,
    /// Animate runs instead of running them at full speed.
    pub animate: bool,
    /// Animation speed.
    pub steps_per_second: f64,
    /// Runs wait for Step / Run.
    pub paused: bool,
    /// Show planning times in the metrics (off for reproducible screenshots).
    pub show_timings: bool,
}

impl Default for Settings {
    fn default() -> Settings {
        Settings {
            scenario: Scenario::default(),
            view: MapView::default(),
            auto_replan: true,
            animate: false,
            steps_per_second: 60.0,
            paused: false,
            show_timings: true,
        }
    }
}

impl Settings {
    /// The worker's pacing for these settings.
    pub fn mode(&self) -> RunMode {
        if self.paused {
            RunMode::Paused
        } else if self.animate {
            RunMode::Animate { steps_per_second: self.steps_per_second }
        } else {
            RunMode::Instant
        }
    }
}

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
    worker: Worker,
    generation: u64,
    live: Live,
    plan: Option<Arc<Plan>>,
    timings: Option<Timings>,
    error: Option<String>,
    file_status: Option<(bool, String)>,
    scene: Arc<Scene>,
    scene_dirty: bool,
    scene_version: u64,
    gpu: bool,
    fit_requested: bool,
    map_rect: Option<egui::Rect>,
    /// Every method's metrics on the current scenario, once asked for.
    comparison: Option<Vec<CompareRow>>,
    comparing: bool,
    /// A file the browser's picker delivered, waiting to be loaded.
    #[cfg(target_arch = "wasm32")]
    picked: std::rc::Rc<std::cell::RefCell<Option<(String, String)>>>,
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

    /// Creates the app with explicit settings (tests use this through `new`'s parts).
    pub fn with_settings(ctx: &egui::Context, settings: Settings, gpu: bool, fit_requested: bool) -> HexfleetApp {
        let repaint_ctx = ctx.clone();
        let worker = Worker::new(move || repaint_ctx.request_repaint());
        let mut app = HexfleetApp {
            settings,
            worker,
            generation: 0,
            live: Live::default(),
            plan: None,
            timings: None,
            error: None,
            file_status: None,
            scene: Arc::new(Scene::default()),
            scene_dirty: false,
            scene_version: 0,
            gpu,
            fit_requested,
            map_rect: None,
            comparison: None,
            comparing: false,
            #[cfg(target_arch = "wasm32")]
            picked: std::rc::Rc::default(),
        };
        app.worker.send(Command::SetMode(app.settings.mode()));
        app.replan();
        app
    }

    /// What is saved for the next start.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// The settings, to change (tests and tools; the UI edits them itself).
    pub fn settings_mut(&mut self) -> &mut Settings {
        &mut self.settings
    }

    /// The scenario being edited.
    pub fn scenario(&self) -> &Scenario {
        &self.settings.scenario
    }

    /// The last finished plan of the current scenario (or the loaded file).
    pub fn plan(&self) -> Option<&Plan> {
        self.plan.as_deref()
    }

    /// The scenario's error, if the worker refused it.
    pub fn error(&self) -> Option<&str> {
        self.error.as_deref()
    }

    /// The last file message (ok, text).
    pub fn file_status(&self) -> Option<&(bool, String)> {
        self.file_status.as_ref()
    }

    /// Whether no run is in progress.
    pub fn is_idle(&self) -> bool {
        !self.live.running
    }

    /// Where cell `cell` is drawn on screen (for tests and tools), if it is shown.
    pub fn cell_screen_pos(&self, cell: CellId) -> Option<egui::Pos2> {
        let grid = self.live.grid.as_ref()?;
        let rect = self.map_rect?;
        ((cell as usize) < grid.len()).then(|| map_view::screen_pos(&self.settings.view, rect, grid.centre(cell)))
    }

    /// The side-by-side metrics of every method, once computed.
    pub fn comparison(&self) -> Option<&[CompareRow]> {
        self.comparison.as_deref()
    }

    /// Plans the current scenario with every method, for the comparison table.
    pub fn compare_methods(&mut self) {
        self.comparing = true;
        self.comparison = None;
        self.worker.send(Command::Compare { generation: self.generation, scenario: self.settings.scenario.clone() });
    }

    /// Plans the current scenario again.
    pub fn replan(&mut self) {
        self.generation += 1;
        self.live.running = true;
        self.comparison = None;
        self.comparing = false;
        self.worker.send(Command::Plan { generation: self.generation, scenario: self.settings.scenario.clone() });
    }

    /// Loads a plan file's text; on error keeps the current plan and says why.
    pub fn load_plan_text(&mut self, name: &str, text: &str) {
        match Plan::from_json(text).map_err(|e| e.to_string()).and_then(|plan| {
            let prepared = plan.scenario.prepare().map_err(|e| e.to_string())?;
            Ok((plan, prepared))
        }) {
            Ok((plan, prepared)) => {
                // Anything still running belongs to the old scenario.
                self.generation += 1;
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
                self.file_status = Some((true, format!("opened {name}")));
            }
            Err(err) => self.file_status = Some((false, format!("{name}: {err}"))),
        }
    }

    /// The current plan as file text, if there is one.
    pub fn plan_text(&self) -> Option<String> {
        self.plan.as_ref().map(|p| p.to_json())
    }

    fn drain_updates(&mut self) {
        let started = web_time::Instant::now();
        while started.elapsed() < DRAIN_BUDGET {
            let Some(update) = self.worker.try_recv() else { break };
            if update.generation() != self.generation {
                continue; // stale: a newer edit superseded it
            }
            self.apply(update);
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
                    self.open_dialog();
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

    /// Opens the plan file at `path`; on error keeps the current plan and says why.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn open_path(&mut self, path: &std::path::Path) {
        let name = path.display().to_string();
        match std::fs::read_to_string(path) {
            Ok(text) => self.load_plan_text(&name, &text),
            Err(err) => self.file_status = Some((false, format!("{name}: {err}"))),
        }
    }

    #[cfg(not(target_arch = "wasm32"))]
    fn open_dialog(&mut self) {
        if let Some(path) = rfd::FileDialog::new().add_filter("hexfleet plan", &["json"]).pick_file() {
            self.open_path(&path);
        }
    }

    #[cfg(not(target_arch = "wasm32"))]
    fn save_dialog(&mut self) {
        let Some(text) = self.plan_text() else { return };
        let Some(path) =
            rfd::FileDialog::new().add_filter("hexfleet plan", &["json"]).set_file_name("plan.json").save_file()
        else {
            return;
        };
        let name = path.display().to_string();
        self.file_status = Some(match hexfleet_core::io::write_atomic(&path, text.as_bytes()) {
            Ok(()) => (true, format!("saved {name}")),
            Err(err) => (false, format!("cannot save {name}: {err}")),
        });
    }

    /// Writes the current plan in `format` into `folder` (atomically, file by file).
    #[cfg(not(target_arch = "wasm32"))]
    pub fn export_to(&mut self, format: Format, folder: &std::path::Path) {
        let Some(plan) = &self.plan else { return };
        let result = hexfleet_core::export::export(plan, format).map_err(|e| e.to_string()).and_then(|files| {
            for file in &files {
                let path = folder.join(&file.name);
                hexfleet_core::io::write_atomic(&path, file.contents.as_bytes())
                    .map_err(|e| format!("cannot write {}: {e}", path.display()))?;
            }
            Ok(files.len())
        });
        self.file_status = Some(match result {
            Ok(n) => (true, format!("exported {n} {} file(s) to {}", format.name(), folder.display())),
            Err(err) => (false, format!("export failed: {err}")),
        });
    }

    #[cfg(not(target_arch = "wasm32"))]
    fn export_dialog(&mut self, format: Format) {
        if let Some(folder) = rfd::FileDialog::new().set_title("Export into folder").pick_folder() {
            self.export_to(format, &folder);
        }
    }

    /// Offers `files` (name, contents) as downloads.
    #[cfg(target_arch = "wasm32")]
    fn download(files: Vec<(String, String)>) {
        for (name, contents) in files {
            wasm_bindgen_futures::spawn_local(async move {
                if let Some(handle) = rfd::AsyncFileDialog::new().set_file_name(&name).save_file().await
                    && let Err(err) = handle.write(contents.as_bytes()).await
                {
                    log::error!("download of {name} failed: {err}");
                }
            });
        }
    }

    #[cfg(target_arch = "wasm32")]
    fn export_dialog(&mut self, format: Format) {
        let Some(plan) = &self.plan else { return };
        match hexfleet_core::export::export(plan, format) {
            Ok(files) => {
                let n = files.len();
                HexfleetApp::download(files.into_iter().map(|f| (f.name, f.contents)).collect());
                self.file_status = Some((true, format!("exported {n} {} file(s) as downloads", format.name())));
            }
            Err(err) => self.file_status = Some((false, format!("export failed: {err}"))),
        }
    }

    #[cfg(target_arch = "wasm32")]
    fn open_dialog(&mut self) {
        let slot = std::rc::Rc::clone(&self.picked);
        wasm_bindgen_futures::spawn_local(async move {
            if let Some(file) = rfd::AsyncFileDialog::new().add_filter("hexfleet plan", &["json"]).pick_file().await {
                let bytes = file.read().await;
                *slot.borrow_mut() = Some((file.file_name(), String::from_utf8_lossy(&bytes).into_owned()));
            }
        });
    }

    #[cfg(target_arch = "wasm32")]
    fn save_dialog(&mut self) {
        if let Some(text) = self.plan_text() {
            HexfleetApp::download(vec![("plan.json".into(), text)]);
            self.file_status = Some((true, "plan offered as a download".into()));
        }
    }

    /// Loads a file the browser's picker delivered (the web's open is asynchronous).
    #[cfg(target_arch = "wasm32")]
    fn take_picked_file(&mut self) {
        let picked = self.picked.borrow_mut().take();
        if let Some((name, text)) = picked {
            self.load_plan_text(&name, &text);
        }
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
            ui.colored_label(egui::Color32::from_rgb(190, 30, 30), format!("⚠ {error}"));
        }
        if let Some((ok, text)) = &self.file_status {
            let color = if *ok { egui::Color32::from_rgb(30, 120, 50) } else { egui::Color32::from_rgb(190, 30, 30) };
            ui.colored_label(color, text);
        }
    }

    fn progress_ui(&self, ui: &mut egui::Ui) {
        let live = &self.live;
        if !live.running {
            let text = if self.error.is_some() { "stopped" } else { "plan ready" };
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

/// On the web, writes the finished plan's key figures into the page
/// (`<pre id="plan_summary">`), so tests and scripts can read what the canvas shows.
#[cfg(target_arch = "wasm32")]
fn publish_summary(plan: &Plan) {
    let summary = serde_json::json!({
        "uavs": plan.scenario.uavs,
        "cells": plan.cells.len(),
        "sink": plan.sink,
        "metrics": plan.metrics,
    });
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
        #[cfg(target_arch = "wasm32")]
        self.take_picked_file();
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
