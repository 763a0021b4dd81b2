//! The map renderer: instanced hexagons and thick line segments drawn by a
//! custom wgpu pipeline. [`scene`] builds instance data, [`pipeline`] owns the
//! GPU objects, [`egui_bridge`] (the only file that knows egui) draws inside an
//! egui paint callback, and [`offscreen`] renders to an image for tests and
//! benchmarks.

pub mod egui_bridge;
#[cfg(not(target_arch = "wasm32"))]
pub mod offscreen;
pub mod palette;
pub mod pipeline;
pub mod scene;
