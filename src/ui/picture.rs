//! Pictures of a plan for reports: the map as the app draws it (tiles,
//! cells, tours, area, zones) with its legend, scale bar, north arrow and
//! attribution, at any size, rendered offscreen.
//!
//! The picture is laid out by its own egui context (two passes, so the
//! legend sizes itself), with the app's own drawing code
//! ([`super::map_view::paint_picture`], [`super::legend`]), and
//! rendered by egui-wgpu with the map's pipelines into an [`Offscreen`]
//! target. Natively [`render_rgba`] waits for the GPU; in the browser a
//! [`PendingPicture`] is polled frame by frame.

use std::sync::{Arc, mpsc};

use hexfleet_core::grid::CellId;
use hexfleet_core::mission::Mission;

use crate::render::offscreen::{FORMAT, Offscreen, RenderError};
use crate::render::pipeline::MapRenderer;
use crate::render::scene::{MapView, Scene};
use crate::tiles::TileStore;
use crate::tiles::layer::TileLayer;

/// Largest picture side, pixels (less in the browser, where the picture and
/// its PNG are made on the page's one thread and in its memory).
#[cfg(not(target_arch = "wasm32"))]
pub const MAX_SIDE: u32 = 8192;
/// Largest picture side, pixels (less in the browser, where the picture and
/// its PNG are made on the page's one thread and in its memory).
#[cfg(target_arch = "wasm32")]
pub const MAX_SIDE: u32 = 4096;

/// What a picture shows.
pub struct PictureInput<'a> {
    /// Width and height in pixels.
    pub size: [u32; 2],
    /// The view (centre, rotation, and the zoom in pixels a metre).
    pub view: MapView,
    /// The map's instances.
    pub scene: Arc<Scene>,
    /// The geo-reference.
    pub mission: &'a Mission,
    /// The legend: cells per UAV and the sink; `None` for no legend.
    pub legend: Option<(Vec<usize>, CellId)>,
    /// The tiles to draw under the plan (what the store holds: ask for them first).
    pub tiles: Option<&'a mut TileStore>,
}

/// Checks a picture size.
pub fn check_size(size: [u32; 2]) -> Result<(), RenderError> {
    if size.iter().any(|&s| s == 0 || s > MAX_SIDE) {
        return Err(RenderError(format!(
            "picture size {}×{} is not between 1 and {MAX_SIDE} pixels a side",
            size[0], size[1]
        )));
    }
    Ok(())
}

/// Pixels a point in a picture of `size`: 1 up to 1920 × 1200, more for
/// larger pictures, so the legend, scale bar and texts keep their share.
pub fn pixels_per_point(size: [u32; 2]) -> f32 {
    (size[0] as f32 / 1920.0).min(size[1] as f32 / 1200.0).max(1.0)
}

/// Lays the picture out: its primitives and the textures they need.
fn layout(input: PictureInput<'_>) -> (Vec<egui::ClippedPrimitive>, Vec<egui::TexturesDelta>, f32) {
    let ctx = egui::Context::default();
    // No fade-in: the picture is one frame, not an animation.
    ctx.all_styles_mut(|style| style.animation_time = 0.0);
    let [w, h] = input.size;
    let ppp = pixels_per_point(input.size);
    let rect = egui::Rect::from_min_size(egui::Pos2::ZERO, egui::vec2(w as f32, h as f32) / ppp);
    let mut raw = egui::RawInput { screen_rect: Some(rect), ..Default::default() };
    raw.viewports.entry(egui::ViewportId::ROOT).or_default().native_pixels_per_point = Some(ppp);
    let view = MapView { points_per_m: input.view.points_per_m / f64::from(ppp), ..input.view };
    let mut layer = TileLayer::default();
    let mut tiles = input.tiles;
    let mut deltas = Vec::new();
    let mut shapes = Vec::new();
    // The first pass sizes the legend; the second is drawn.
    for _ in 0..2 {
        let output = ctx.run_ui(raw.clone(), |ui| {
            let painter = ui.painter_at(rect);
            let layers = tiles.as_deref_mut().map(|store| (&mut layer, store));
            super::map_view::paint_picture(&painter, rect, &view, &input.scene, input.mission, layers, None);
            if let Some((counts, sink)) = &input.legend {
                super::legend::legend_ui(ui.ctx(), rect, counts, *sink, &[]);
            }
        });
        deltas.push(output.textures_delta);
        shapes = output.shapes;
    }
    (ctx.tessellate(shapes, ppp), deltas, ppp)
}

/// A picture on its way back from the GPU.
pub struct PendingPicture {
    target: Offscreen,
    mapped: mpsc::Receiver<Result<(), wgpu::BufferAsyncError>>,
}

impl PendingPicture {
    /// The picture as RGBA rows once the GPU has it, `None` before.
    pub fn poll(&self, device: &wgpu::Device) -> Option<Result<Vec<u8>, RenderError>> {
        // WebGL and native backends map buffers when polled (WebGPU by itself).
        drop(device.poll(wgpu::PollType::Poll));
        match self.mapped.try_recv() {
            Ok(Ok(())) => Some(self.target.read_mapped()),
            Ok(Err(err)) => Some(Err(RenderError(format!("readback failed: {err}")))),
            Err(mpsc::TryRecvError::Empty) => None,
            Err(mpsc::TryRecvError::Disconnected) => Some(Err(RenderError("readback lost".into()))),
        }
    }

    /// Natively: waits for the picture.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn wait(self, device: &wgpu::Device, index: wgpu::SubmissionIndex) -> Result<Vec<u8>, RenderError> {
        crate::render::offscreen::wait(device, index)?;
        self.mapped
            .recv()
            .map_err(|e| RenderError(format!("readback lost: {e}")))?
            .map_err(|e| RenderError(format!("readback failed: {e}")))?;
        self.target.read_mapped()
    }
}

/// Starts rendering the picture: poll the result, or wait for it natively.
pub fn submit(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    input: PictureInput<'_>,
) -> Result<(PendingPicture, wgpu::SubmissionIndex), RenderError> {
    check_size(input.size)?;
    let [w, h] = input.size;
    let (primitives, deltas, ppp) = layout(input);
    let mut renderer = egui_wgpu::Renderer::new(device, FORMAT, egui_wgpu::RendererOptions::PREDICTABLE);
    renderer.callback_resources.insert(MapRenderer::new(device, FORMAT, 1));
    for mut delta in deltas {
        for (id, images) in std::mem::take(&mut delta.set) {
            for image in &images {
                renderer.update_texture(device, queue, id, image);
            }
        }
        // The renderer is dropped with the picture: nothing to free.
        delta.clear();
    }
    let target = Offscreen::new(device, w, h);
    let screen = egui_wgpu::ScreenDescriptor { size_in_pixels: [w, h], pixels_per_point: ppp };
    let mut encoder =
        device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("hexfleet picture encoder") });
    let first = renderer.update_buffers(device, queue, &mut encoder, &primitives, &screen);
    {
        let mut pass = target.cleared_pass(&mut encoder, "hexfleet picture pass").forget_lifetime();
        renderer.render(&mut pass, &primitives, &screen);
    }
    let (index, mapped) = target.submit_readback(queue, first, encoder);
    Ok((PendingPicture { target, mapped }, index))
}

/// Natively: renders the picture and waits for it (RGBA rows).
#[cfg(not(target_arch = "wasm32"))]
pub fn render_rgba(
    device: &wgpu::Device,
    queue: &wgpu::Queue,
    input: PictureInput<'_>,
) -> Result<Vec<u8>, RenderError> {
    let (pending, index) = submit(device, queue, input)?;
    pending.wait(device, index)
}

/// Encodes RGBA rows of `size` as a PNG file.
pub fn encode_png(rgba: Vec<u8>, size: [u32; 2]) -> Result<Vec<u8>, RenderError> {
    let image = image::RgbaImage::from_raw(size[0], size[1], rgba)
        .ok_or_else(|| RenderError("picture has the wrong number of pixels".into()))?;
    let mut png = std::io::Cursor::new(Vec::new());
    image.write_to(&mut png, image::ImageFormat::Png).map_err(|e| RenderError(format!("PNG encoding failed: {e}")))?;
    Ok(png.into_inner())
}
