//! The map renderer: instanced hexagons and thick line segments drawn by a
//! custom wgpu pipeline. [`scene`] builds instance data, [`pipeline`] owns the
//! GPU objects, [`egui_bridge`] (the only file that knows egui) draws inside an
//! egui paint callback, and [`offscreen`] renders to an image for tests,
//! benchmarks and the exported pictures that the panels lay out. The renderer
//! knows nothing of the panels: `ui` draws with it, never the other way.

pub mod egui_bridge;
pub mod offscreen;
pub mod palette;
pub mod pipeline;
pub mod scene;
