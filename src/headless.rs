//! `hexfleet-app --render PLAN.json --out map.png`: a picture of a plan file
//! without a window, for scripts and CI: the same picture File → Export
//! image… writes (see [`crate::ui::picture`]).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::DVec2;
use hexfleet_core::Plan;
use web_time::Duration;

use crate::render::scene::{MapView, Scene};
use crate::tiles::layer::visible_tiles;
use crate::tiles::{Background, TileStore};
use crate::ui::picture::{self, PictureInput};

/// How long a headless render waits for its tiles.
pub const TILE_WAIT: Duration = Duration::from_secs(20);

/// What `--render` was asked for.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderJob {
    /// The plan file.
    pub plan: PathBuf,
    /// The PNG to write.
    pub out: PathBuf,
    /// Width and height in pixels.
    pub size: [u32; 2],
    /// The map background.
    pub background: Background,
    /// The tile disk cache.
    pub tile_cache_dir: Option<PathBuf>,
    /// Turn the map north up.
    pub north_up: bool,
    /// Draw the legend.
    pub legend: bool,
}

/// A wgpu device without a window (lavapipe on a machine without a GPU).
pub fn headless_device() -> Result<(wgpu::Device, wgpu::Queue), String> {
    let instance = wgpu::Instance::new(wgpu::InstanceDescriptor::new_without_display_handle_from_env());
    let adapter = pollster::block_on(instance.request_adapter(&wgpu::RequestAdapterOptions::default()))
        .map_err(|e| format!("no GPU adapter (install a Vulkan driver, e.g. Mesa's lavapipe): {e}"))?;
    pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor::default()))
        .map_err(|e| format!("the GPU adapter gave no device: {e}"))
}

/// Renders `job` and writes the PNG atomically; returns what was written.
pub fn render(job: &RenderJob) -> Result<String, String> {
    picture::check_size(job.size).map_err(|e| e.to_string())?;
    let text = read_plan(&job.plan)?;
    let plan = Plan::from_json(&text).map_err(|e| format!("{}: {e}", job.plan.display()))?;
    let grid = plan.scenario.prepare_with(plan.area.as_ref()).map_err(|e| format!("{}: {e}", job.plan.display()))?.grid;
    let scene = Arc::new(Scene::of_plan(&plan, &grid, 1));
    let size_pt = DVec2::new(f64::from(job.size[0]), f64::from(job.size[1]));
    let rotation = if job.north_up { -plan.scenario.mission.heading_deg.to_radians() } else { 0.0 };
    let view = MapView::fit_grid_turned(&grid, size_pt, rotation);
    let mut store = job
        .background
        .source()
        .map_err(|e| e.to_string())?
        .map(|source| TileStore::new(source, job.tile_cache_dir.clone(), Arc::new(|| {})));
    let mut note = String::new();
    if let Some(store) = &mut store {
        let frame = hexfleet_core::geo::GeoFrame::new(&plan.scenario.mission);
        let visible = visible_tiles(&view, size_pt, 1.0, &frame, store.source().max_zoom);
        store.wait_for(&visible.keys, TILE_WAIT);
        let parents = crate::tiles::layer::parents_of_failed(&visible.keys, store);
        store.wait_for(&parents, TILE_WAIT / 2);
        let ready = visible.keys.iter().filter(|&&k| store.is_ready(k)).count();
        note = format!(", {ready} of {} tiles at zoom {}", visible.keys.len(), visible.zoom);
        if let Some(why) = store.unavailable() {
            note = format!("{note} (tiles unavailable: {why})");
        }
    }
    let legend = job.legend.then(|| (plan.metrics.per_uav.iter().map(|m| m.cells).collect(), plan.sink));
    let (device, queue) = headless_device()?;
    let input =
        PictureInput { size: job.size, view, scene, mission: &plan.scenario.mission, legend, tiles: store.as_mut() };
    let rgba = picture::render_rgba(&device, &queue, input).map_err(|e| e.to_string())?;
    let png = picture::encode_png(rgba, job.size).map_err(|e| e.to_string())?;
    hexfleet_core::io::write_atomic(&job.out, &png).map_err(|e| format!("cannot write {}: {e}", job.out.display()))?;
    Ok(format!("wrote {} ({}×{}{note})", job.out.display(), job.size[0], job.size[1]))
}

fn read_plan(path: &Path) -> Result<String, String> {
    let limit = crate::files::MAX_FILE_BYTES as u64;
    match std::fs::metadata(path) {
        Ok(meta) if meta.len() > limit => {
            Err(format!("{}: {} bytes, more than the limit of {limit} bytes", path.display(), meta.len()))
        }
        _ => std::fs::read_to_string(path).map_err(|e| format!("cannot read {}: {e}", path.display())),
    }
}
