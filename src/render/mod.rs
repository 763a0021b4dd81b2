//! The map renderer: instanced hexagons and thick line segments drawn by a
//! custom wgpu pipeline. [`scene`] builds instance data, [`pipeline`] owns the
//! GPU objects, [`egui_bridge`] (the only file that knows egui) draws inside an
//! egui paint callback, [`offscreen`] renders to an image for tests and
//! benchmarks, and [`picture`] renders whole map pictures (exported images).

pub mod egui_bridge;
pub mod offscreen;
pub mod palette;
pub mod picture;
pub mod pipeline;
pub mod scene;
