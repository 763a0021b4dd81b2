//! The hexfleet planner app: an egui/eframe editor over `hexfleet-core`, with
//! a background worker and a custom wgpu map renderer.

pub mod app;
pub mod files;
pub mod history;
pub mod render;
pub mod settings;
pub mod shortcuts;
pub mod ui;
pub mod worker;

pub use app::HexfleetApp;
