//! Rendering the map into an offscreen texture and reading it back: the
//! snapshot tests and the frame-time benchmark use it, through the same
//! pipelines as the app.

use std::sync::mpsc;
#[cfg(not(target_arch = "wasm32"))]
use std::time::Duration;

use super::palette::BACKGROUND;
#[cfg(not(target_arch = "wasm32"))]
use super::pipeline::MapRenderer;
#[cfg(not(target_arch = "wasm32"))]
use super::scene::{Scene, ViewUniform};

/// The colour format of offscreen targets (egui's own choice of a non-sRGB target).
pub const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;

/// An offscreen colour target of a fixed size.
pub struct Offscreen {
    texture: wgpu::Texture,
    view: wgpu::TextureView,
    readback: wgpu::Buffer,
    width: u32,
    height: u32,
    padded_row: u32,
}

/// Why an offscreen render failed.
#[derive(Debug)]
pub struct RenderError(pub String);

impl std::fmt::Display for RenderError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for RenderError {}

/// Waits (30 s at most) until the GPU has finished submission `index`.
#[cfg(not(target_arch = "wasm32"))]
pub fn wait(device: &wgpu::Device, index: wgpu::SubmissionIndex) -> Result<(), RenderError> {
    device
        .poll(wgpu::PollType::Wait { submission_index: Some(index), timeout: Some(Duration::from_secs(30)) })
        .map(drop)
        .map_err(|e| RenderError(format!("GPU did not finish: {e}")))
}

impl Offscreen {
    /// Creates a `width` × `height` target.
    pub fn new(device: &wgpu::Device, width: u32, height: u32) -> Offscreen {
        let texture = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("hexfleet offscreen target"),
            size: wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT | wgpu::TextureUsages::COPY_SRC,
            view_formats: &[],
        });
        let view = texture.create_view(&wgpu::TextureViewDescriptor::default());
        let align = wgpu::COPY_BYTES_PER_ROW_ALIGNMENT;
        let padded_row = (width * 4).div_ceil(align) * align;
        let readback = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("hexfleet offscreen readback"),
            size: u64::from(padded_row) * u64::from(height),
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        Offscreen { texture, view, readback, width, height, padded_row }
    }

    /// Draws `scene` with `view` and waits for the GPU (no readback).
    #[cfg(not(target_arch = "wasm32"))]
    pub fn render(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        renderer: &mut MapRenderer,
        scene: &Scene,
        view: &ViewUniform,
    ) -> Result<(), RenderError> {
        let encoder = self.encode(device, queue, renderer, scene, view);
        let index = queue.submit([encoder.finish()]);
        wait(device, index)
    }

    /// Draws `scene` and returns the image as tightly packed RGBA rows.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn render_to_rgba(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        renderer: &mut MapRenderer,
        scene: &Scene,
        view: &ViewUniform,
    ) -> Result<Vec<u8>, RenderError> {
        let encoder = self.encode(device, queue, renderer, scene, view);
        let (index, receiver) = self.submit_readback(queue, Vec::new(), encoder);
        wait(device, index)?;
        receiver
            .recv()
            .map_err(|e| RenderError(format!("readback lost: {e}")))?
            .map_err(|e| RenderError(format!("readback failed: {e}")))?;
        self.read_mapped()
    }

    /// The target's view, to render into.
    pub fn view(&self) -> &wgpu::TextureView {
        &self.view
    }

    /// The target's size in pixels.
    pub fn size(&self) -> [u32; 2] {
        [self.width, self.height]
    }

    /// Copies the target into the readback buffer at the end of `encoder`,
    /// submits `first` and then `encoder`, and starts mapping the buffer: the
    /// receiver answers once it is mapped (then call [`Offscreen::read_mapped`]).
    pub fn submit_readback(
        &self,
        queue: &wgpu::Queue,
        first: Vec<wgpu::CommandBuffer>,
        mut encoder: wgpu::CommandEncoder,
    ) -> (wgpu::SubmissionIndex, mpsc::Receiver<Result<(), wgpu::BufferAsyncError>>) {
        encoder.copy_texture_to_buffer(
            self.texture.as_image_copy(),
            wgpu::TexelCopyBufferInfo {
                buffer: &self.readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(self.padded_row),
                    rows_per_image: None,
                },
            },
            wgpu::Extent3d { width: self.width, height: self.height, depth_or_array_layers: 1 },
        );
        let index = queue.submit(first.into_iter().chain(std::iter::once(encoder.finish())));
        let (sender, receiver) = mpsc::channel();
        self.readback.slice(..).map_async(wgpu::MapMode::Read, move |r| drop(sender.send(r)));
        (index, receiver)
    }

    /// The mapped readback buffer as tightly packed RGBA rows (unmaps it).
    pub fn read_mapped(&self) -> Result<Vec<u8>, RenderError> {
        let slice = self.readback.slice(..);
        let mut rgba = Vec::with_capacity((self.width * self.height * 4) as usize);
        {
            let data = slice.get_mapped_range().map_err(|e| RenderError(format!("readback range: {e}")))?;
            for row in data.chunks_exact(self.padded_row as usize) {
                rgba.extend_from_slice(&row[..(self.width * 4) as usize]);
            }
        }
        self.readback.unmap();
        Ok(rgba)
    }

    #[cfg(not(target_arch = "wasm32"))]
    fn encode(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        renderer: &mut MapRenderer,
        scene: &Scene,
        view: &ViewUniform,
    ) -> wgpu::CommandEncoder {
        renderer.upload_scene(device, queue, scene);
        renderer.set_view(queue, view);
        let mut encoder = device
            .create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("hexfleet offscreen encoder") });
        {
            let mut pass = self.cleared_pass(&mut encoder, "hexfleet offscreen pass");
            renderer.draw(&mut pass);
        }
        encoder
    }

    /// A render pass into the target, cleared to the map's background.
    pub fn cleared_pass<'e>(&self, encoder: &'e mut wgpu::CommandEncoder, label: &str) -> wgpu::RenderPass<'e> {
        let [r, g, b, a] = BACKGROUND.map(|c| f64::from(c) / 255.0);
        encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
            label: Some(label),
            color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                view: &self.view,
                depth_slice: None,
                resolve_target: None,
                ops: wgpu::Operations {
                    load: wgpu::LoadOp::Clear(wgpu::Color { r, g, b, a }),
                    store: wgpu::StoreOp::Store,
                },
            })],
            depth_stencil_attachment: None,
            timestamp_writes: None,
            occlusion_query_set: None,
            multiview_mask: None,
        })
    }
}
