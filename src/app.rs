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

use hexfleet_core::area::AreaSpec;

use crate::files::{FileStatus, Files, OpenKind, Opened};
use crate::history::History;
use crate::page::PageState;
use crate::render::scene::{MapView, Scene, SceneDelta, SceneInput};
use crate::settings::Settings;
use crate::shortcuts::{self, Action, take_shortcut};
use crate::tiles::Background;
use crate::tiles::layer::Drawn;
use crate::ui::area_editor::{self, AreaEditor};
use crate::ui::background::MapBackground;
use crate::ui::image_export::{self, ImageExport};
use crate::ui::map_view::{self, MapInput};
use crate::ui::{metrics_panel, probe, scenario_panel};
use crate::worker::{Command, CompareRow, PhaseKind, Timings, Update, Worker, WorkerGone};

/// Longest time a frame spends taking updates from the worker.
const DRAIN_BUDGET: Duration = Duration::from_millis(4);
/// Longest time a frame gives the web worker's time slice.
const WORKER_SLICE: Duration = Duration::from_millis(6);

/// What waits for the user's answer about unsaved changes.
#[derive(Debug, Clone, PartialEq, Eq)]
enum Pending {
    /// Open a file (the dialog, or this path).
    Open(Option<String>),
    /// Close the window.
    Close,
}

/// What the map shows: the latest run's (partial) state.
#[derive(Default)]
struct Live {
    grid: Option<Arc<Grid>>,
    sink: CellId,
    starts: Vec<CellId>,
    owner: Vec<Option<UavId>>,
    tours: Vec<Tour>,
    /// Sorties of the UAVs split so far (all of them in a finished plan).
    sorties: Vec<Vec<Tour>>,
    phase: Option<PhaseKind>,
    assigned: usize,
    to_assign: usize,
    running: bool,
    /// Cells each UAV holds in `owner` (kept up to date with it).
    counts: Vec<usize>,
    /// Where only the UAVs needed fly: the search over fleet sizes so far.
    sizes: Option<hexfleet_core::sizes::SizeSearch>,
}

impl Live {
    /// What the map's scene is built from (none before the first run).
    fn scene_input(&self) -> Option<SceneInput<'_>> {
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
    fn recount(&mut self) {
        self.counts = vec![0; self.starts.len()];
        for uav in self.owner.iter().flatten() {
            if let Some(c) = self.counts.get_mut(*uav as usize) {
                *c += 1;
            }
        }
    }

    /// Gives `cell` to `owner`, keeping the counts.
    fn set_owner(&mut self, cell: CellId, owner: Option<UavId>) -> bool {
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
    /// The scene must be built whole (a new run or plan).
    scene_dirty: bool,
    /// Cells and UAV tours changed by updates since the scene was last brought up to date.
    pending_cells: Vec<CellId>,
    pending_tours: Vec<usize>,
    scene_version: u64,
    gpu: bool,
    fit_requested: bool,
    map_rect: Option<egui::Rect>,
    /// Every method's metrics on the current scenario, once asked for.
    comparison: Option<Vec<CompareRow>>,
    comparing: bool,
    /// Undo / redo of scenario edits.
    history: History,
    /// Drawing and editing the polygon area on the map.
    editor: AreaEditor,
    /// Area files asked for (unit tests only: no dialogs there).
    #[cfg(test)]
    opened_kinds: Vec<OpenKind>,
    /// The scenario as last opened or saved (or as the app started): the
    /// scenario has unsaved edits while it differs from this.
    saved: Scenario,
    /// The plan file's name, once opened or saved.
    document: Option<String>,
    /// The window title last sent.
    title: String,
    /// The format Ctrl+E exports in (the one used last).
    last_export: Format,
    /// An action waiting for "discard unsaved changes?".
    pending: Option<Pending>,
    /// The user agreed to close with unsaved changes.
    close_confirmed: bool,
    /// What the page's UI state says over frames (the browser build).
    page: PageState,
    /// How long each frame spent in the app's own code (`logic` and `ui`).
    frame_log: FrameLog,
    /// Tests only: the file actions asked for (no dialog opens in tests).
    #[cfg(test)]
    performed: Vec<Action>,
    /// The map's tiles.
    background: MapBackground,
    /// What the map's tile layer drew last frame.
    tiles_drawn: Option<Drawn>,
    /// The background the command line or page address asked for (not saved;
    /// a choice in View → Background replaces it).
    background_override: Option<Background>,
    /// File → Export image…
    image_export: ImageExport,
    /// The GPU, for exported images.
    render_state: Option<egui_wgpu::RenderState>,
}

/// How the app starts: what the command line (natively) or the page's
/// address (in the browser) asks for beyond the stored settings.
#[derive(Debug, Clone, Default)]
pub struct Startup {
    /// The map background to use instead of the stored one.
    pub background: Option<Background>,
    /// Where tiles are cached on disk (default: the platform's cache folder).
    pub tile_cache_dir: Option<std::path::PathBuf>,
}

impl Startup {
    /// No map background (tests, which must not reach for a network).
    pub fn offline() -> Startup {
        Startup { background: Some(Background::off()), tile_cache_dir: None }
    }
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
        HexfleetApp::with_startup(cc, Startup::default())
    }

    /// [`HexfleetApp::new`] with `startup`'s choices over the stored settings.
    pub fn with_startup(cc: &eframe::CreationContext<'_>, startup: Startup) -> HexfleetApp {
        let gpu = cc.wgpu_render_state.as_ref().is_some_and(|rs| {
            crate::render::egui_bridge::install(rs);
            true
        });
        let stored: Option<Settings> = cc.storage.and_then(|s| eframe::get_value(s, eframe::APP_KEY));
        let fit_requested = stored.is_none();
        let settings = stored.unwrap_or_default();
        let cache_dir = startup.tile_cache_dir.or_else(crate::tiles::default_cache_dir);
        let mut app = HexfleetApp::with_settings(&cc.egui_ctx, settings, gpu, fit_requested, cache_dir.clone());
        app.render_state.clone_from(&cc.wgpu_render_state);
        // For this run only: the stored choice comes back on the next start.
        app.background_override = startup.background;
        app.background = MapBackground::new(cache_dir, app.background_setting());
        app
    }

    fn with_settings(
        ctx: &egui::Context,
        settings: Settings,
        gpu: bool,
        fit_requested: bool,
        tile_cache_dir: Option<std::path::PathBuf>,
    ) -> HexfleetApp {
        crate::input::configure(ctx);
        let background = MapBackground::new(tile_cache_dir, &settings.background);
        let settings_scenario = settings.scenario.clone();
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
            pending_cells: Vec::new(),
            pending_tours: Vec::new(),
            scene_version: 0,
            gpu,
            fit_requested,
            map_rect: None,
            comparison: None,
            comparing: false,
            history: History::new(&settings_scenario),
            editor: AreaEditor::default(),
            #[cfg(test)]
            opened_kinds: Vec::new(),
            saved: settings_scenario.clone(),
            document: None,
            title: String::new(),
            last_export: Format::Qgc,
            pending: None,
            close_confirmed: false,
            page: PageState::default(),
            frame_log: FrameLog::default(),
            #[cfg(test)]
            performed: Vec::new(),
            background,
            tiles_drawn: None,
            background_override: None,
            image_export: ImageExport::default(),
            render_state: None,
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

    /// The map background in use: the start-up choice, else the saved one.
    pub fn background_setting(&self) -> &Background {
        self.background_override.as_ref().unwrap_or(&self.settings.background)
    }

    /// The map's tile store, while a background is on.
    pub fn tile_store(&self) -> Option<&crate::tiles::TileStore> {
        self.background.store()
    }

    /// Exports the map as shown as a PNG of `size` to `path` (what File →
    /// Export image… does after its dialogs); the outcome arrives in
    /// [`HexfleetApp::file_status`] a few frames later.
    pub fn export_image_to(&mut self, path: &std::path::Path, size: [u32; 2]) {
        if let Some(rect) = self.map_rect {
            let map_pt = DVec2::new(f64::from(rect.width()), f64::from(rect.height()));
            self.image_export.start(&self.settings.view, map_pt, size, image_export::Target::File(path.to_owned()));
        }
    }

    /// What the map's tile layer drew last frame (`None` with no background).
    pub fn tiles_drawn(&self) -> Option<Drawn> {
        self.tiles_drawn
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

    /// Where the local point `p_m` (metres) is drawn on screen, if the map is shown.
    pub fn world_screen_pos(&self, p_m: DVec2) -> Option<egui::Pos2> {
        Some(map_view::screen_pos(&self.settings.view, self.map_rect?, p_m))
    }

    /// Why the polygon being drawn or edited cannot be used, if it cannot.
    pub fn area_problem(&self) -> Option<&str> {
        self.editor.problem.as_deref()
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

    /// How long each of the latest frames spent in the app's own code
    /// (`logic` and `ui`: the worker's updates, the scene, the panels; not
    /// egui's tessellation or the GPU), oldest first; emptied by
    /// [`HexfleetApp::clear_frame_times`].
    pub fn frame_times(&self) -> Vec<Duration> {
        self.frame_log.times.iter().copied().collect()
    }

    /// Empties the frame-time log.
    pub fn clear_frame_times(&mut self) {
        self.frame_log.times.clear();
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
            let prepared = plan.scenario.prepare_with(plan.area.as_ref()).map_err(|e| e.to_string())?;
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
                    sorties: plan.sorties.clone(),
                    phase: None,
                    assigned: plan.cells.len().saturating_sub(1),
                    to_assign: plan.cells.len().saturating_sub(1),
                    running: false,
                    counts: Vec::new(),
                    sizes: None,
                };
                self.live.recount();
                self.plan = Some(Arc::new(plan));
                self.timings = None;
                self.error = None;
                self.scene_dirty = true;
                self.fit_requested = true;
                self.history = History::new(&self.settings.scenario);
                self.editor.reset();
                self.saved = self.settings.scenario.clone();
                self.document = Some(name.to_owned());
                self.file_status = Some(FileStatus::Done(format!("opened {name}")));
            }
            Err(err) => self.file_status = Some(FileStatus::Failed(format!("{name}: {err}"))),
        }
    }

    /// Reads an area file (GeoJSON or KML) as the new boundary
    /// ([`OpenKind::Area`]) or as more no-fly zones ([`OpenKind::NoFly`]);
    /// an edit like any other (undoable, re-planned). On error the scenario
    /// and the plan stay as they are and the status says why.
    pub fn load_area_text(&mut self, kind: OpenKind, name: &str, text: &str) {
        let result = hexfleet_core::area::file::read_polygons(name, text.as_bytes())
            .map_err(|e| e.to_string())
            .and_then(|polygons| {
                let mut scenario = self.settings.scenario.clone();
                match (kind, &mut scenario.area) {
                    (OpenKind::NoFly, Some(area)) => {
                        area.no_fly.extend(polygons.iter().map(hexfleet_core::area::rings_of));
                        scenario.sink = None; // the cells are numbered anew
                    }
                    (OpenKind::NoFly, None) => return Err("open or draw an area first: no-fly zones need one".into()),
                    _ => {
                        let margin = scenario.area.as_ref().map_or(0.0, |a| a.no_fly_margin_m);
                        let area = AreaSpec::from_polygons(&polygons, &[], margin);
                        area.validate().map_err(|e| e.to_string())?;
                        let corner = area.south_west();
                        scenario.mission.origin_lat_deg = corner.lat_deg;
                        scenario.mission.origin_lon_deg = corner.lon_deg;
                        scenario.area = Some(area);
                        scenario.sink = None;
                    }
                }
                scenario.fit_extent().map_err(|e| e.to_string())?;
                Ok(scenario)
            });
        match result {
            Ok(scenario) => {
                let what = if kind == OpenKind::NoFly { "no-fly zones" } else { "area" };
                self.file_status = Some(FileStatus::Done(format!("opened {what} {name}")));
                self.fit_requested = true;
                self.settings.scenario = scenario;
                self.editor.reset();
                self.replan();
            }
            Err(err) => self.file_status = Some(FileStatus::Failed(format!("{name}: {err}"))),
        }
    }

    /// Loads a file the user picked (or says why it could not be read).
    fn load_opened(&mut self, opened: Opened) {
        if opened.kind != OpenKind::Plan {
            match &opened.text {
                Ok(text) => self.load_area_text(opened.kind, &opened.name, text),
                Err(err) => self.file_status = Some(FileStatus::Failed(format!("{}: {err}", opened.name))),
            }
            return;
        }
        match opened.text {
            Ok(text) => {
                self.load_plan_text(&opened.name, &text);
                if !cfg!(target_arch = "wasm32") && self.file_status.as_ref().is_some_and(FileStatus::is_ok) {
                    self.settings.remember_file(&opened.name);
                }
            }
            Err(err) => self.file_status = Some(FileStatus::Failed(format!("{}: {err}", opened.name))),
        }
    }

    /// Opens the plan file at `path`; on error keeps the current plan and says why.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn open_path(&mut self, path: &std::path::Path) {
        self.load_opened(crate::files::read(path, OpenKind::Plan));
    }

    /// Writes the current plan in `format` as the folder `folder`, whole or not at all.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn export_to(&mut self, format: Format, folder: &std::path::Path) {
        if !self.check_current() {
            return;
        }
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

    #[cfg_attr(test, allow(dead_code))] // tests record the action instead of opening a dialog
    fn save_dialog(&mut self) {
        if !self.check_current() {
            return;
        }
        if let Some(text) = self.plan_text()
            && let Some(saved) = self.files.save_plan(&text)
        {
            self.on_saved(saved);
        }
    }

    /// Saves the current plan to `path` (atomically), as File → Save does.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn save_to(&mut self, path: &std::path::Path) {
        if !self.check_current() {
            return;
        }
        if let Some(text) = self.plan_text() {
            let saved = crate::files::save_to(path, &text);
            self.on_saved(saved);
        }
    }

    fn on_saved(&mut self, saved: Result<String, String>) {
        self.file_status = Some(match saved {
            Ok(name) => {
                // A browser download cannot tell whether it was kept: the edits
                // stay marked (and the leave-page prompt armed) there.
                if !cfg!(target_arch = "wasm32") {
                    if let Some(plan) = &self.plan {
                        self.saved = plan.scenario.clone();
                    }
                    self.settings.remember_file(&name);
                }
                let status = FileStatus::Done(format!("saved {name}"));
                self.document = Some(name);
                status
            }
            Err(message) => FileStatus::Failed(message),
        });
    }

    /// The window title: the file's name, with "•" while there are unsaved edits.
    pub fn window_title(&self) -> String {
        let name = self.document.as_deref().map_or("untitled", |d| d.rsplit(['/', '\\']).next().unwrap_or(d));
        format!("{}{name} — hexfleet", if self.has_unsaved_changes() { "• " } else { "" })
    }

    /// Whether the scenario was edited since the plan was last opened or saved.
    pub fn has_unsaved_changes(&self) -> bool {
        self.settings.scenario != self.saved
    }

    /// Whether the plan shown is the current scenario's, finished: what Save
    /// and Export write (not a previous plan while a run is going or after an
    /// edit that was not planned).
    pub fn plan_is_current(&self) -> bool {
        !self.live.running && self.plan.as_ref().is_some_and(|p| p.scenario == self.settings.scenario)
    }

    /// Says why there is nothing to save or export yet; true when there is.
    fn check_current(&mut self) -> bool {
        let current = self.plan_is_current();
        if !current {
            self.file_status = Some(FileStatus::Failed(
                "the plan is not ready: wait for the run of the current scenario to finish".into(),
            ));
        }
        current
    }

    /// Whether there is an edit to undo.
    pub fn can_undo(&self) -> bool {
        self.history.can_undo()
    }

    /// Does what a menu entry or shortcut asked.
    /// Asks for an area file (the boundary, or more no-fly zones); unit
    /// tests record the request instead of opening a dialog.
    fn open_area(&mut self, kind: OpenKind) {
        #[cfg(not(test))]
        self.files.open_dialog(kind, &self.ctx.clone());
        #[cfg(test)]
        self.opened_kinds.push(kind);
    }

    fn perform(&mut self, action: Action) {
        let dragging = self.ctx.input(|i| i.pointer.any_down());
        match action {
            Action::Undo | Action::Redo if dragging => {} // the drag is not over: nothing to undo yet
            Action::Undo => {
                if let Some(previous) = self.history.undo(&self.settings.scenario) {
                    self.set_scenario(previous);
                }
            }
            Action::Redo => {
                if let Some(next) = self.history.redo(&self.settings.scenario) {
                    self.set_scenario(next);
                }
            }
            Action::Fit => self.fit_requested = true,
            Action::Open => self.ask_before(Pending::Open(None)),
            Action::Save | Action::Export => {
                #[cfg(test)]
                self.performed.push(action);
                #[cfg(not(test))]
                if action == Action::Save {
                    self.save_dialog();
                } else {
                    self.export_dialog(self.last_export);
                }
            }
        }
    }

    /// Puts `scenario` in place (an undo or redo) and re-plans like any edit.
    fn set_scenario(&mut self, scenario: Scenario) {
        let area_changed =
            scenario.grid_spec() != self.settings.scenario.grid_spec() || scenario.area != self.settings.scenario.area;
        self.settings.scenario = scenario;
        self.fit_requested |= area_changed;
        if area_changed {
            self.editor.reset();
        }
        if self.settings.auto_replan {
            self.replan();
        }
    }

    /// Runs `pending` now, or asks first when there are unsaved edits.
    fn ask_before(&mut self, pending: Pending) {
        if self.has_unsaved_changes() {
            self.pending = Some(pending);
        } else {
            self.run_pending(pending);
        }
    }

    #[cfg_attr(target_arch = "wasm32", allow(clippy::needless_pass_by_value))] // no paths to open there
    fn run_pending(&mut self, pending: Pending) {
        match pending {
            Pending::Open(None) => {
                #[cfg(test)]
                self.performed.push(Action::Open);
                #[cfg(not(test))]
                self.files.open_dialog(OpenKind::Plan, &self.ctx.clone());
            }
            #[cfg(not(target_arch = "wasm32"))]
            Pending::Open(Some(path)) => self.open_path(std::path::Path::new(&path)),
            #[cfg(target_arch = "wasm32")]
            Pending::Open(Some(_)) => {}
            Pending::Close => {
                self.close_confirmed = true;
                self.ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            }
        }
    }

    /// The "unsaved changes" question, while one is pending.
    fn confirm_ui(&mut self, ctx: &egui::Context) {
        let Some(pending) = self.pending.clone() else { return };
        let what = match pending {
            Pending::Open(_) => "Open another plan",
            Pending::Close => "Close the planner",
        };
        let mut answer = None;
        egui::Modal::new(egui::Id::unique("unsaved_changes")).show(ctx, |ui| {
            ui.heading("Unsaved changes");
            ui.label(format!("The scenario was edited since it was last saved. {what} and lose the edits?"));
            ui.horizontal(|ui| {
                if ui.button("Discard edits").clicked() {
                    answer = Some(true);
                }
                if ui.button("Cancel").clicked() {
                    answer = Some(false);
                }
            });
        });
        match answer {
            Some(true) => {
                self.pending = None;
                self.run_pending(pending);
            }
            Some(false) => self.pending = None,
            None => {}
        }
    }

    /// Keeps the window title (and the browser's leave-page prompt) in step with the document.
    fn update_title(&mut self, ctx: &egui::Context) {
        let title = self.window_title();
        if title != self.title {
            ctx.send_viewport_cmd(egui::ViewportCommand::Title(title.clone()));
            self.files.document_changed(&title, self.has_unsaved_changes());
            self.title = title;
        }
    }

    fn export_dialog(&mut self, format: Format) {
        self.last_export = format;
        if !self.check_current() {
            return;
        }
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
            Update::Started { grid, sink, starts, owner, mut scene, .. } => {
                let cells = grid.len();
                let counts = (0..starts.len())
                    .map(|u| usize::from(starts.get(u).and_then(|&s| owner.get(s as usize)) == Some(&Some(u as UavId))))
                    .collect();
                // A new area (an edit, not the first plan) is shown whole.
                let area_changed = self.live.grid.as_ref().is_some_and(|g| g.spec() != grid.spec());
                self.live = Live {
                    grid: Some(grid),
                    sink,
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

    /// Brings the scene up to the live state: whole after a new run or
    /// plan, else just what the updates since the last frame changed.
    fn rebuild_scene(&mut self) {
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

    /// The View menu.
    fn view_menu(
        &mut self,
        ui: &mut egui::Ui,
        action: &mut Option<Action>,
        with_key: &dyn Fn(&str, &egui::KeyboardShortcut) -> egui::Button<'static>,
    ) {
        if ui.add(with_key("Fit to area", &shortcuts::FIT)).clicked() {
            *action = Some(Action::Fit);
            ui.close();
        }
        ui.checkbox(&mut self.settings.show_timings, "Show planning times");
        ui.checkbox(&mut self.settings.show_legend, "Show the legend");
        ui.checkbox(&mut self.settings.show_timeline, "Show the timeline");
        if ui
            .checkbox(&mut self.settings.north_up, "North up")
            .on_hover_text("Turn the map so north is up (else the area's x axis runs across)")
            .changed()
        {
            self.fit_requested = true;
        }
        ui.menu_button("Background", |ui| {
            let mut chosen = self.background_setting().clone();
            if self.background.menu_ui(ui, &mut chosen) {
                self.settings.background = chosen;
                self.background_override = None;
            }
        });
    }

    fn menu_ui(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        let with_key = |text: &str, shortcut: &egui::KeyboardShortcut| {
            egui::Button::new(text.to_owned()).shortcut_text(ctx.format_shortcut(shortcut))
        };
        let mut action = None;
        egui::MenuBar::new().ui(ui, |ui| {
            let file = ui.menu_button("File", |ui| {
                if ui.add(with_key("Open plan…", &shortcuts::OPEN)).clicked() {
                    action = Some(Action::Open);
                    ui.close();
                }
                let open_area = ui.button("Open area…").on_hover_text("A GeoJSON or KML polygon: the new boundary");
                probe::mark(ui, "file.open_area", &open_area);
                if open_area.clicked() {
                    self.open_area(OpenKind::Area);
                    ui.close();
                }
                if ui
                    .add_enabled(self.settings.scenario.area.is_some(), egui::Button::new("Open no-fly zones…"))
                    .on_hover_text("A GeoJSON or KML file whose every polygon is a no-fly zone")
                    .clicked()
                {
                    self.open_area(OpenKind::NoFly);
                    ui.close();
                }
                if !cfg!(target_arch = "wasm32") {
                    ui.add_enabled_ui(!self.settings.recent_files.is_empty(), |ui| {
                        ui.menu_button("Open recent", |ui| {
                            for path in self.settings.recent_files.clone() {
                                if ui.button(&path).clicked() {
                                    self.ask_before(Pending::Open(Some(path)));
                                    ui.close();
                                }
                            }
                        });
                    });
                }
                let current = self.plan_is_current();
                if ui.add_enabled(current, with_key("Save plan…", &shortcuts::SAVE)).clicked() {
                    action = Some(Action::Save);
                    ui.close();
                }
                let image = ui
                    .add_enabled(
                        self.live.grid.is_some() && !self.image_export.busy(),
                        egui::Button::new("Export image…"),
                    )
                    .on_hover_text("The map as shown, as a PNG picture at a size of your choice");
                probe::mark(ui, "file.export_image", &image);
                if image.clicked() {
                    self.image_export.open_dialog();
                    ui.close();
                }
                ui.add_enabled_ui(current, |ui| {
                    ui.menu_button("Export", |ui| {
                        for format in Format::ALL {
                            let button = if format == self.last_export {
                                with_key(format.label(), &shortcuts::EXPORT)
                            } else {
                                egui::Button::new(format.label())
                            };
                            if ui.add(button).clicked() {
                                self.export_dialog(format);
                                ui.close();
                            }
                        }
                    });
                });
            });
            probe::mark(ui, "menu.file", &file.response);
            ui.menu_button("Edit", |ui| {
                if ui.add_enabled(self.history.can_undo(), with_key("Undo", &shortcuts::UNDO)).clicked() {
                    action = Some(Action::Undo);
                    ui.close();
                }
                if ui.add_enabled(self.history.can_redo(), with_key("Redo", &shortcuts::REDO)).clicked() {
                    action = Some(Action::Redo);
                    ui.close();
                }
            });
            ui.menu_button("View", |ui| self.view_menu(ui, &mut action, &with_key));
            ui.menu_button("Scenario", |ui| {
                if ui.button("Reset to the paper's 300 m × 300 m").clicked() {
                    self.settings.scenario = Scenario::default();
                    self.fit_requested = true;
                    if self.settings.auto_replan {
                        self.replan();
                    }
                    ui.close();
                }
            });
        });
        if let Some(action) = action {
            self.perform(action);
        }
    }

    fn left_panel_ui(&mut self, ui: &mut egui::Ui) {
        ui.heading("Scenario");
        let area_before = self.settings.scenario.area.is_some();
        let mut changed = area_editor::panel_ui(ui, &mut self.settings.scenario, &mut self.editor);
        changed |= scenario_panel::scenario_ui(ui, &mut self.settings.scenario);
        self.fit_requested |= area_before != self.settings.scenario.area.is_some();
        if changed && self.settings.auto_replan {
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

    /// The run's progress: the fraction done and what it is doing.
    /// The run's progress (0 to 1) and what it is doing. Where only the
    /// UAVs needed fly, one progress over the whole search of fleet sizes:
    /// each size's plan is a share of it.
    fn progress(&self) -> (f32, String) {
        let live = &self.live;
        let uavs = live.sizes.map_or(self.settings.scenario.uavs, |s| s.planning).max(1);
        let (fraction, text) = if live.phase == Some(PhaseKind::Splitting) {
            let done = live.sorties.len().min(uavs);
            (0.9 + 0.1 * done as f32 / uavs as f32, format!("splitting sorties {done}/{uavs}"))
        } else if live.phase == Some(PhaseKind::Touring) {
            let done = live.tours.len().saturating_sub(1).min(uavs);
            (0.5 + 0.4 * done as f32 / uavs as f32, format!("optimising tours {done}/{uavs}"))
        } else {
            let total = live.to_assign.max(1);
            (0.5 * live.assigned as f32 / total as f32, format!("assigning cells {}/{}", live.assigned, live.to_assign))
        };
        match live.sizes {
            Some(s) => (
                s.fraction(f64::from(fraction)) as f32,
                format!(
                    "{} UAVs (fleet size {} of at most {}): {text}",
                    s.planning,
                    s.planned + 1,
                    s.planned + 1 + s.left_at_most
                ),
            ),
            None => (fraction, text),
        }
    }

    /// Cells each UAV holds in what the map shows (the run so far, or the plan).
    fn live_counts(&self) -> Vec<usize> {
        self.live.counts.clone()
    }

    /// The right panel: the comparison, the run in progress and the plan's metrics.
    fn metrics_panel(&mut self, ui: &mut egui::Ui) {
        egui::Panel::right("metrics").resizable(false).exact_size(320.0).show(ui, |ui| {
            egui::ScrollArea::both().show(ui, |ui| {
                if metrics_panel::comparison_ui(ui, self.comparison.as_deref(), self.comparing) {
                    self.compare_methods();
                }
                ui.add_space(4.0);
                if self.live.running {
                    let (_, status) = self.progress();
                    metrics_panel::running_ui(ui, &status, &self.live_counts());
                    ui.add_space(6.0);
                }
                match &self.plan {
                    Some(plan) if self.live.running => {
                        ui.label(
                            egui::RichText::new("Previous plan (replaced when the new one is ready)").italics().weak(),
                        );
                        ui.scope(|ui| {
                            ui.multiply_opacity(0.45);
                            metrics_panel::metrics_ui(ui, plan, None);
                        });
                    }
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
    }

    /// The timeline below the map (dimmed while a new plan runs).
    fn timeline_panel(&self, ui: &mut egui::Ui) {
        if self.settings.show_timeline
            && let Some(plan) = &self.plan
        {
            let height = crate::ui::timeline::panel_height(plan.metrics.per_uav.len(), ui.available_height());
            egui::Panel::bottom("timeline").resizable(false).exact_size(height).show(ui, |ui| {
                if self.live.running {
                    ui.multiply_opacity(0.45);
                }
                crate::ui::timeline::timeline_ui(ui, plan);
            });
        }
    }

    fn progress_ui(&self, ui: &mut egui::Ui) {
        if !self.live.running {
            let text = if self.error.is_some() || self.worker_gone.is_some() { "stopped" } else { "plan ready" };
            ui.add(egui::ProgressBar::new(1.0).text(text));
            return;
        }
        let (fraction, text) = self.progress();
        let paused = if self.settings.paused { " (paused)" } else { "" };
        ui.add(egui::ProgressBar::new(fraction).text(format!("{text}{paused}")));
    }
}

impl eframe::App for HexfleetApp {
    fn logic(&mut self, _ctx: &egui::Context, _frame: &mut eframe::Frame) {
        let started = web_time::Instant::now();
        self.logic_frame();
        self.frame_log.pending += started.elapsed();
    }

    fn ui(&mut self, ui: &mut egui::Ui, frame: &mut eframe::Frame) {
        let started = web_time::Instant::now();
        self.ui_frame(ui, frame);
        let spent = self.frame_log.pending + started.elapsed();
        self.frame_log.record(spent);
    }

    fn save(&mut self, storage: &mut dyn eframe::Storage) {
        eframe::set_value(storage, eframe::APP_KEY, &self.settings);
    }
}

impl HexfleetApp {
    /// A frame's logic: files, the worker's updates, the scene.
    fn logic_frame(&mut self) {
        if let Some(opened) = self.files.take_opened() {
            self.load_opened(opened);
        }
        self.worker.tick(WORKER_SLICE);
        self.drain_updates();
        self.rebuild_scene();
        if self.image_export.busy() {
            let legend = self.settings.show_legend.then(|| (self.live_counts(), self.live.sink));
            let source = image_export::Source {
                scene: &self.scene,
                mission: &self.settings.scenario.mission,
                legend,
                tiles: self.background.store_mut(),
            };
            if let Some(status) = self.image_export.advance(self.render_state.as_ref(), source) {
                self.file_status = Some(status);
            }
            self.ctx.request_repaint_after(Duration::from_millis(30));
        }
    }

    /// A frame's UI.
    fn ui_frame(&mut self, ui: &mut egui::Ui, _frame: &mut eframe::Frame) {
        let ctx = ui.ctx().clone();
        if ctx.input(|i| i.viewport().close_requested()) && self.has_unsaved_changes() && !self.close_confirmed {
            ctx.send_viewport_cmd(egui::ViewportCommand::CancelClose);
            self.pending = Some(Pending::Close);
        }
        if self.pending.is_none()
            && let Some(action) = take_shortcut(&ctx)
        {
            self.perform(action);
        }
        let background = self.background_setting().clone();
        self.background.sync(&background, &ctx);
        egui::Panel::top("menu").show(ui, |ui| self.menu_ui(ui));
        egui::Panel::left("scenario").resizable(false).exact_size(300.0).show(ui, |ui| {
            egui::ScrollArea::vertical().show(ui, |ui| self.left_panel_ui(ui));
        });
        self.metrics_panel(ui);
        self.timeline_panel(ui);
        egui::CentralPanel::no_frame().show(ui, |ui| {
            let press = ui.input(|i| i.pointer.press_origin());
            let grabs = self
                .map_rect
                .is_some_and(|rect| self.editor.grabs(&self.settings.scenario, &self.settings.view, rect, press));
            let input = MapInput {
                grid: self.live.grid.as_ref(),
                owner: &self.live.owner,
                sink: self.live.sink,
                scene: &self.scene,
                gpu: self.gpu,
                pan: !grabs,
                click_sets_sink: !self.editor.takes_clicks(),
                mission: &self.settings.scenario.mission,
            };
            self.settings.view.rotation_rad =
                if self.settings.north_up { -self.settings.scenario.mission.heading_deg.to_radians() } else { 0.0 };
            let response = map_view::map_ui(ui, &mut self.settings.view, &input, self.background.tiles());
            self.map_rect = response.rect;
            self.tiles_drawn = response.tiles;
            if let (Some(map), Some(rect)) = (&response.response, response.rect)
                && self.editor.ui(ui, map, &self.settings.view, rect, &mut self.settings.scenario)
                && self.settings.auto_replan
            {
                self.replan();
            }
            if self.settings.show_legend
                && let Some(rect) = response.rect
                && self.live.grid.is_some()
            {
                crate::ui::legend::legend_ui(ui.ctx(), rect, &self.live_counts(), self.live.sink);
            }
            if let Some(cell) = response.clicked
                && cell != self.live.sink
            {
                self.settings.scenario.sink = Some(cell);
                if self.settings.auto_replan {
                    self.replan();
                }
            }
        });
        if self.fit_requested
            && let (Some(rect), Some(grid)) = (self.map_rect, &self.live.grid)
        {
            let size = DVec2::new(f64::from(rect.width()), f64::from(rect.height()));
            self.settings.view = MapView::fit_grid_turned(grid, size, self.settings.view.rotation_rad);
            self.fit_requested = false;
            ui.ctx().request_repaint();
        }
        // On the web the worker runs inside frames, so frames must keep coming.
        if self.live.running && cfg!(target_arch = "wasm32") {
            ui.ctx().request_repaint();
        }
        // An edit is one undo step once no pointer button is held (a drag is one edit).
        if !ctx.input(|i| i.pointer.any_down()) {
            self.history.commit(&self.settings.scenario);
        }
        let map_pt = self.map_rect.map(|r| DVec2::new(f64::from(r.width()), f64::from(r.height())));
        self.image_export.dialog_ui(&ctx, &self.settings.view, map_pt);
        self.confirm_ui(&ctx);
        self.update_title(&ctx);
        let status = crate::page::Status {
            running: self.live.running,
            cells: self.live.grid.as_ref().map_or(0, |g| g.len()),
            ready: self.plan.is_some() && !self.live.running && self.pending.is_none() && !self.image_export.busy(),
            zoom: ctx.zoom_factor(),
            tiles: self.tiles_drawn,
        };
        let marks = probe::take(&ctx);
        self.page.end_frame(&ctx, self.settings.scenario.uavs, status, &marks);
    }
}

/// The time each frame spent in the app's own code, the latest
/// [`FRAME_LOG_LEN`] frames.
#[derive(Debug, Default)]
struct FrameLog {
    /// This frame's time so far (its `logic`).
    pending: Duration,
    times: std::collections::VecDeque<Duration>,
}

/// Frames a [`FrameLog`] keeps.
pub const FRAME_LOG_LEN: usize = 100_000;

impl FrameLog {
    fn record(&mut self, spent: Duration) {
        if self.times.len() == FRAME_LOG_LEN {
            self.times.pop_front();
        }
        self.times.push_back(spent);
        self.pending = Duration::ZERO;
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
        Harness::builder()
            .with_size([1280.0, 800.0])
            .build_eframe(|cc| HexfleetApp::with_startup(cc, Startup::offline()))
    }

    /// Steps until `done` holds (a minute at most).
    fn step_until(h: &mut Harness<'static, HexfleetApp>, what: &str, done: impl Fn(&HexfleetApp) -> bool) {
        let deadline = Instant::now() + Duration::from_mins(3);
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

#[cfg(test)]
mod file_action_tests {
    #![allow(clippy::unwrap_used)]

    use std::time::{Duration, Instant};

    use egui_kittest::Harness;
    use egui_kittest::kittest::Queryable as _;

    use super::*;

    #[test]
    fn file_shortcuts_reach_the_app_and_opening_over_unsaved_edits_asks_first() {
        let mut h = Harness::builder()
            .with_size([1280.0, 800.0])
            .build_eframe(|cc| HexfleetApp::with_startup(cc, Startup::offline()));
        let deadline = Instant::now() + Duration::from_mins(3);
        while h.state().plan.is_none() {
            h.step();
            assert!(Instant::now() < deadline);
            std::thread::sleep(Duration::from_millis(2));
        }
        h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::S);
        h.step();
        h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::E);
        h.step();
        h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::O);
        h.step();
        assert_eq!(h.state().performed, vec![Action::Save, Action::Export, Action::Open]);
        // An edit, then Open: the question comes first; Cancel keeps everything.
        h.get_by_label("+").click();
        h.run_steps(3);
        assert!(h.state().has_unsaved_changes());
        h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::O);
        h.run_steps(3);
        assert!(h.query_by_label("Unsaved changes").is_some());
        h.get_by_label("Cancel").click();
        h.run_steps(3);
        assert!(h.query_by_label("Unsaved changes").is_none());
        assert_eq!(h.state().performed.len(), 3);
        h.key_press_modifiers(egui::Modifiers::COMMAND, egui::Key::O);
        h.run_steps(3);
        h.get_by_label("Discard edits").click();
        h.run_steps(3);
        assert_eq!(h.state().performed.last(), Some(&Action::Open));
        // Closing the window with unsaved edits asks too, and "Discard edits" closes.
        h.get_by_label("+").click();
        h.run_steps(3);
        assert!(h.state().has_unsaved_changes());
        h.input_mut().viewports.entry(egui::ViewportId::ROOT).or_default().events.push(egui::ViewportEvent::Close);
        h.step();
        let commands = |h: &Harness<'static, HexfleetApp>| {
            h.output().viewport_output.get(&egui::ViewportId::ROOT).map(|v| v.commands.clone()).unwrap_or_default()
        };
        assert!(commands(&h).contains(&egui::ViewportCommand::CancelClose), "the close was not held back");
        h.run_steps(2);
        assert!(h.query_by_label_contains("Close the planner").is_some());
        h.get_by_label("Discard edits").click();
        h.step();
        assert!(commands(&h).contains(&egui::ViewportCommand::Close), "Discard edits did not close");
        h.input_mut().viewports.entry(egui::ViewportId::ROOT).or_default().events.push(egui::ViewportEvent::Close);
        h.step();
        assert!(!commands(&h).contains(&egui::ViewportCommand::CancelClose), "the confirmed close was held back");
    }
}

/// Resizes `list` to `len` entries (new ones empty), marking every index
/// that appears or disappears.
fn resize_marking<T: Clone + Default>(list: &mut Vec<T>, len: usize, marked: &mut Vec<usize>) {
    let before = list.len();
    marked.extend(len.min(before)..len.max(before));
    list.resize(len, T::default());
}
