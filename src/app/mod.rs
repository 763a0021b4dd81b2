//! The coordinator: the planner's state and its frame, and nothing else.
//! What a frame calls lives beside it: [`document`] (open, save, export,
//! the questions before edits are lost), [`updates`] (the worker's runs
//! and updates), [`panels`] (the menus, actions and side panels) and
//! [`inspect`] (what tests and the browser page read). Settings live in
//! [`crate::settings`], file I/O in [`crate::files`], the panels' widgets
//! in [`crate::ui`].

use std::sync::Arc;

use glam::DVec2;
use hexfleet_core::Plan;
use hexfleet_core::Scenario;
use hexfleet_core::export::Format;
use hexfleet_core::grid::CellId;
use web_time::Duration;

#[cfg(test)]
use crate::files::OpenKind;
use crate::files::{FileStatus, Files};
use crate::history::History;
use crate::page::PageState;
use crate::render::scene::{MapView, Scene};
use crate::settings::Settings;
#[cfg(test)]
use crate::shortcuts::Action;
use crate::shortcuts::take_shortcut;
use crate::tiles::Background;
use crate::tiles::layer::Drawn;
use crate::ui::area_editor::AreaEditor;
use crate::ui::background::MapBackground;
use crate::ui::image_export::{self, ImageExport};
use crate::ui::map_view::{self, MapInput};
use crate::ui::probe;
use crate::worker::{Command, CompareRow, Timings, Worker};

mod document;
mod inspect;
mod mission;
mod panels;
mod updates;

use document::Pending;
use updates::{Live, WORKER_SLICE, new_worker};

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
    /// The view the last fit gave and the map's size then: while the view
    /// is still that one, a new map size (the timeline appearing, a resized
    /// window) fits again.
    fitted: Option<(MapView, egui::Vec2)>,
    map_rect: Option<egui::Rect>,
    /// Every method's metrics on the current scenario, once asked for.
    comparison: Option<Vec<CompareRow>>,
    comparing: bool,
    /// Undo / redo of scenario edits and re-plans.
    history: History,
    /// The latest plan of a scenario (not a re-plan): what undoing a
    /// re-plan shows again.
    planned: Option<Arc<Plan>>,
    /// The re-planned plan as last opened or saved, if it was one.
    saved_replan: Option<Arc<Plan>>,
    /// The moment of the mission the map shows.
    clock: crate::ui::mission_clock::MissionClock,
    /// The plan's tracks and rounds.
    mission: crate::ui::mission_layer::MissionCache,
    /// Drawing and editing the polygon area on the map.
    editor: AreaEditor,
    /// The bases on the map and in the panel.
    bases_editor: crate::ui::bases_panel::BasesEditor,
    /// The elevation model the plans fly over, and its shading.
    terrain: crate::ui::terrain_layer::TerrainLayer,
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
            fitted: None,
            map_rect: None,
            comparison: None,
            comparing: false,
            history: History::new(&crate::history::State { scenario: settings_scenario.clone(), replanned: None }),
            planned: None,
            saved_replan: None,
            clock: crate::ui::mission_clock::MissionClock::default(),
            mission: crate::ui::mission_layer::MissionCache::default(),
            editor: AreaEditor::default(),
            bases_editor: crate::ui::bases_panel::BasesEditor::default(),
            terrain: crate::ui::terrain_layer::TerrainLayer::default(),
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
            self.load_opened(&opened);
        }
        while let Some((saved, point)) = self.files.take_saved() {
            self.on_saved(saved, Some(point));
        }
        self.worker.tick(WORKER_SLICE);
        self.drain_updates();
        self.rebuild_scene();
        self.tick_clock();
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

    /// The map's editors (area, bases), its legend and the sink click, after the map drew.
    fn map_editors_ui(&mut self, ui: &egui::Ui, response: &map_view::MapResponse) {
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
            crate::ui::legend::legend_ui(ui.ctx(), rect, &self.live_counts(), self.live.sink, &self.live.bases);
        }
        if let (Some(map), Some(rect)) = (&response.response, response.rect)
            && self.bases_editor.map_ui(
                ui,
                map_view::MapFrame { response: map, view: &self.settings.view, rect },
                &mut self.settings.scenario,
                (&self.live.bases, self.live.sink),
            )
            && self.settings.auto_replan
        {
            self.replan();
        }
        if let Some(asked) = response.asked {
            self.on_asked(asked);
        }
        if let Some(cell) = response.clicked
            && cell != self.live.sink
        {
            self.settings.scenario.sink = Some(cell);
            if self.settings.auto_replan {
                self.replan();
            }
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
            let grabs = self.map_rect.is_some_and(|rect| {
                self.editor.grabs(&self.settings.scenario, &self.settings.view, rect, press)
                    || self.bases_editor.grabs(&self.live.bases, &self.settings.view, rect, press)
            });
            let dem = self.terrain.dem().cloned();
            let shown = self.plan.clone().filter(|_| !self.live.running);
            let motion = shown.as_ref().filter(|_| self.clock.shown).and_then(|p| self.mission.motion(p).ok());
            let heat = shown
                .as_ref()
                .filter(|p| self.settings.show_revisit && p.replan.is_none())
                .and_then(|p| self.mission.rounds(p).ok());
            let moment = match (&motion, &shown) {
                (Some(motion), Some(plan)) => Some(map_view::MapMoment { motion, t_s: self.clock.t_s, plan }),
                _ => None,
            };
            let input = MapInput {
                grid: self.live.grid.as_ref(),
                owner: &self.live.owner,
                sink: self.live.sink,
                scene: &self.scene,
                gpu: self.gpu,
                pan: !grabs,
                // (A points mission has no sink to click: its bases are places.)
                click_sets_sink: !self.editor.takes_clicks()
                    && !self.bases_editor.takes_clicks(&self.settings.scenario)
                    && self.settings.scenario.points.is_none(),
                mission: &self.settings.scenario.mission,
                dem: dem.as_deref(),
                camera: self.settings.scenario.camera.as_ref(),
                moment,
                heat: heat.as_deref(),
                points: self.settings.scenario.points.as_deref(),
            };
            self.settings.view.rotation_rad =
                if self.settings.north_up { -self.settings.scenario.mission.heading_deg.to_radians() } else { 0.0 };
            // The area's extent: its local frame starts at the south-west corner.
            let s = &self.settings.scenario;
            let extent = (DVec2::ZERO, DVec2::new(s.length_m, s.width_m));
            let shade = self.settings.show_terrain.then_some((&mut self.terrain, extent));
            let response = map_view::map_ui(ui, &mut self.settings.view, &input, self.background.tiles(), shade);
            self.map_rect = response.rect;
            self.tiles_drawn = response.tiles;
            self.map_editors_ui(ui, &response);
        });
        if let (Some((view, size)), Some(rect)) = (self.fitted, self.map_rect)
            && view == self.settings.view
            && size != rect.size()
        {
            self.fit_requested = true;
        }
        if self.fit_requested
            && let (Some(rect), Some(grid)) = (self.map_rect, &self.live.grid)
        {
            let size = DVec2::new(f64::from(rect.width()), f64::from(rect.height()));
            self.settings.view = MapView::fit_grid_turned(grid, size, self.settings.view.rotation_rad);
            self.fitted = Some((self.settings.view, rect.size()));
            self.fit_requested = false;
            ui.ctx().request_repaint();
        }
        // Where the planner runs inside frames, frames must keep coming.
        if self.live.running && self.worker.works_in_frames() {
            ui.ctx().request_repaint();
        }
        // An edit is one undo step once no pointer button is held (a drag is one edit).
        if !ctx.input(|i| i.pointer.any_down()) {
            self.history.commit(&self.state());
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
            planner: if self.worker.works_in_frames() { "in-frame" } else { "worker" },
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
