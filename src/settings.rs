//! What the planner restores on the next start.

use hexfleet_core::Scenario;
use serde::{Deserialize, Serialize};

use crate::render::scene::MapView;
use crate::tiles::Background;
use crate::worker::RunMode;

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
    /// Show the map legend.
    pub show_legend: bool,
    /// Show the timeline of sorties below the map.
    pub show_timeline: bool,
    /// Plan files opened or saved lately, newest first (desktop).
    pub recent_files: Vec<String>,
    /// The map's background.
    pub background: Background,
    /// Show the map north up (else turned so the area's x axis is across).
    pub north_up: bool,
    /// Shade the terrain under the cells (with an elevation model open).
    pub show_terrain: bool,
    /// Colour the cells by their longest revisit interval (the plan flown in rounds).
    pub show_revisit: bool,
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
            show_legend: true,
            show_timeline: true,
            recent_files: Vec::new(),
            background: Background::default(),
            north_up: false,
            show_terrain: true,
            show_revisit: false,
        }
    }
}

/// Most recent files remembered.
pub const RECENT_FILES: usize = 8;

impl Settings {
    /// Puts `path` first in the recent files (once, at most [`RECENT_FILES`]).
    pub fn remember_file(&mut self, path: &str) {
        self.recent_files.retain(|p| p != path);
        self.recent_files.insert(0, path.to_owned());
        self.recent_files.truncate(RECENT_FILES);
    }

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
