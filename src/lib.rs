//! The hexfleet planner app: an egui/eframe editor over `hexfleet-core`, with
//! a background worker and a custom wgpu map renderer.

pub mod app;
pub mod files;
#[cfg(not(target_arch = "wasm32"))]
pub mod headless;
pub mod history;
pub mod input;
#[cfg(not(target_arch = "wasm32"))]
pub mod launch;
pub mod page;
pub mod render;
pub mod settings;
pub mod shortcuts;
pub mod tiles;
pub mod ui;
pub mod worker;

pub use app::HexfleetApp;
