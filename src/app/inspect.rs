//! What the tests, the command line and the browser page read of the app,
//! and the few things they drive directly.

use crate::files::FileStatus;
use crate::settings::Settings;
use crate::tiles::Background;
use crate::tiles::layer::Drawn;
use crate::ui::image_export::{self};
use crate::ui::map_view::{self};
use crate::worker::CompareRow;
use glam::DVec2;
use hexfleet_core::Plan;
use hexfleet_core::Scenario;
use hexfleet_core::grid::CellId;
use web_time::Duration;

use super::HexfleetApp;

impl HexfleetApp {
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

    /// Whether there is an edit to undo.
    pub fn can_undo(&self) -> bool {
        self.history.can_undo()
    }
}
