//! Shared helpers of the app's tests: one GPU, one snapshot tolerance.
#![allow(dead_code, clippy::unwrap_used)]

use std::sync::OnceLock;

use egui_kittest::SnapshotOptions;
use hexfleet_core::{Plan, Scenario};

/// The tolerance of every image snapshot, set here once: a per-pixel YIQ
/// distance of 0.6 and at most 0.05 % of the pixels off (anti-aliased edges).
pub fn snapshot_options(width: u32, height: u32) -> SnapshotOptions {
    let max_failed = (u64::from(width) * u64::from(height) / 2000) as usize;
    SnapshotOptions::new().threshold(0.6).max_failed_pixels(max_failed)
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
