//! Shared helpers of the app's tests: one GPU, one snapshot tolerance.
#![allow(dead_code, clippy::unwrap_used)]

pub mod tiles;

use std::sync::OnceLock;

use egui_kittest::SnapshotOptions;
use hexfleet_core::{Plan, Scenario};

/// The tolerance of every image snapshot, set here once: `egui_kittest`'s
/// default per-pixel threshold (0.6) and no pixel off. Lavapipe renders the
/// same scene to the same bytes run after run, so nothing looser is needed.
pub fn snapshot_options() -> SnapshotOptions {
    SnapshotOptions::new().threshold(0.6).max_failed_pixels(0)
}

/// The test GPU (lavapipe on a machine without one). Panics, failing the test,
/// when no adapter exists: render tests never skip.
pub fn gpu() -> &'static egui_wgpu::RenderState {
    static STATE: OnceLock<egui_wgpu::RenderState> = OnceLock::new();
    STATE.get_or_init(|| {
        egui_kittest::wgpu::create_render_state(
            egui_kittest::wgpu::default_wgpu_setup(),
            egui_wgpu::RendererOptions::PREDICTABLE,
        )
    })
}

/// Plans `scenario` (which must be valid).
pub fn plan(scenario: &Scenario) -> Plan {
    hexfleet_core::plan(scenario).unwrap()
}
