//! The only file of the renderer that knows egui: installs the
//! [`MapRenderer`] into egui-wgpu's callback resources and draws it inside an
//! egui paint callback.

use std::sync::Arc;

use super::pipeline::MapRenderer;
use super::scene::{Scene, ViewUniform};

/// Creates the map's pipelines once and stores them with egui-wgpu.
pub fn install(render_state: &egui_wgpu::RenderState) {
    let renderer = MapRenderer::new(&render_state.device, render_state.target_format, 1);
    render_state.renderer.write().callback_resources.insert(renderer);
}

/// One frame's draw of the map: the scene (shared, uploaded only when its
/// version changes) and the view.
struct MapCallback {
    scene: Arc<Scene>,
    view: ViewUniform,
}

impl egui_wgpu::CallbackTrait for MapCallback {
    fn prepare(
        &self,
        device: &wgpu::Device,
        queue: &wgpu::Queue,
        _screen_descriptor: &egui_wgpu::ScreenDescriptor,
        _egui_encoder: &mut wgpu::CommandEncoder,
        resources: &mut egui_wgpu::CallbackResources,
    ) -> Vec<wgpu::CommandBuffer> {
        if let Some(renderer) = resources.get_mut::<MapRenderer>() {
            renderer.upload_scene(device, queue, &self.scene);
            renderer.set_view(queue, &self.view);
        }
        Vec::new()
    }

    fn paint(
        &self,
        _info: egui::PaintCallbackInfo,
        render_pass: &mut wgpu::RenderPass<'static>,
        resources: &egui_wgpu::CallbackResources,
    ) {
        if let Some(renderer) = resources.get::<MapRenderer>() {
            renderer.draw(render_pass);
        }
    }
}

/// Adds the map's paint callback for `rect` to `painter`.
pub fn paint_map(painter: &egui::Painter, rect: egui::Rect, scene: Arc<Scene>, view: ViewUniform) {
    painter.add(egui_wgpu::Callback::new_paint_callback(rect, MapCallback { scene, view }));
}
