//! The wgpu side of the map: pipelines, the view uniform and instance buffers.
//!
//! Everything is created once; instance buffers are rewritten only when the
//! scene's version changes (and reallocated only when they must grow).

use wgpu::util::DeviceExt as _;

use super::scene::{CellInstance, Scene, SegmentInstance, ViewUniform};

/// The map shader, validated by a test.
pub const MAP_WGSL: &str = include_str!("../../assets/shaders/map.wgsl");

/// A grow-only instance buffer.
struct InstanceBuffer {
    label: &'static str,
    buffer: wgpu::Buffer,
    capacity_bytes: u64,
    count: u32,
}

impl InstanceBuffer {
    fn new(device: &wgpu::Device, label: &'static str) -> InstanceBuffer {
        let capacity_bytes = 4096;
        let buffer = device.create_buffer(&wgpu::BufferDescriptor {
            label: Some(label),
            size: capacity_bytes,
            usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        InstanceBuffer { label, buffer, capacity_bytes, count: 0 }
    }

    fn write(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, bytes: &[u8], count: usize) {
        let needed = bytes.len() as u64;
        if needed > self.capacity_bytes {
            let capacity_bytes = needed.next_power_of_two();
            self.buffer = device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(self.label),
                size: capacity_bytes,
                usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
                mapped_at_creation: false,
            });
            self.capacity_bytes = capacity_bytes;
        }
        if !bytes.is_empty() {
            queue.write_buffer(&self.buffer, 0, bytes);
        }
        self.count = count as u32;
    }
}

/// Pipelines and buffers that draw a [`Scene`].
pub struct MapRenderer {
    cell_pipeline: wgpu::RenderPipeline,
    segment_pipeline: wgpu::RenderPipeline,
    view_buffer: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    cells: InstanceBuffer,
    segments: InstanceBuffer,
    scene_version: Option<u64>,
    /// Vertices per cell and per segment instance for the current view.
    vertices: (u32, u32),
}

impl MapRenderer {
    /// Creates the pipelines for a colour target of `format` with `samples` MSAA samples.
    pub fn new(device: &wgpu::Device, format: wgpu::TextureFormat, samples: u32) -> MapRenderer {
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("hexfleet map shader"),
            source: wgpu::ShaderSource::Wgsl(MAP_WGSL.into()),
        });
        let bind_group_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("hexfleet map view layout"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::VERTEX,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            }],
        });
        let layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("hexfleet map pipeline layout"),
            bind_group_layouts: &[Some(&bind_group_layout)],
            immediate_size: 0,
        });
        let view_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
            label: Some("hexfleet map view uniform"),
            contents: bytemuck::bytes_of(&ViewUniform::zeroed_view()),
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        });
        let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("hexfleet map view bind group"),
            layout: &bind_group_layout,
            entries: &[wgpu::BindGroupEntry { binding: 0, resource: view_buffer.as_entire_binding() }],
        });
        let cell_attributes = wgpu::vertex_attr_array![0 => Float32x2, 1 => Float32, 2 => Unorm8x4];
        let segment_attributes =
            wgpu::vertex_attr_array![0 => Float32x2, 1 => Float32x2, 2 => Unorm8x4, 3 => Float32x2];
        let pipeline = |label: &str, entry: &str, stride: usize, attributes: &[wgpu::VertexAttribute]| {
            device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
                label: Some(label),
                layout: Some(&layout),
                vertex: wgpu::VertexState {
                    module: &shader,
                    entry_point: Some(entry),
                    compilation_options: wgpu::PipelineCompilationOptions::default(),
                    buffers: &[Some(wgpu::VertexBufferLayout {
                        array_stride: stride as u64,
                        step_mode: wgpu::VertexStepMode::Instance,
                        attributes,
                    })],
                },
                primitive: wgpu::PrimitiveState {
                    topology: wgpu::PrimitiveTopology::TriangleList,
                    cull_mode: None,
                    ..Default::default()
                },
                depth_stencil: None,
                multisample: wgpu::MultisampleState { count: samples, ..Default::default() },
                fragment: Some(wgpu::FragmentState {
                    module: &shader,
                    entry_point: Some("fs_main"),
                    compilation_options: wgpu::PipelineCompilationOptions::default(),
                    targets: &[Some(wgpu::ColorTargetState {
                        format,
                        blend: Some(wgpu::BlendState::ALPHA_BLENDING),
                        write_mask: wgpu::ColorWrites::ALL,
                    })],
                }),
                multiview_mask: None,
                cache: None,
            })
        };
        let cell_pipeline =
            pipeline("hexfleet cell pipeline", "vs_cell", std::mem::size_of::<CellInstance>(), &cell_attributes);
        let segment_pipeline = pipeline(
            "hexfleet segment pipeline",
            "vs_segment",
            std::mem::size_of::<SegmentInstance>(),
            &segment_attributes,
        );
        MapRenderer {
            cell_pipeline,
            segment_pipeline,
            view_buffer,
            bind_group,
            cells: InstanceBuffer::new(device, "hexfleet cell instances"),
            segments: InstanceBuffer::new(device, "hexfleet segment instances"),
            scene_version: None,
            vertices: (12, 9),
        }
    }

    /// Uploads `scene` unless it is the one already uploaded; returns whether it uploaded.
    pub fn upload_scene(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, scene: &Scene) -> bool {
        if self.scene_version == Some(scene.version) {
            return false;
        }
        self.cells.write(device, queue, bytemuck::cast_slice(&scene.cells), scene.cells.len());
        self.segments.write(device, queue, bytemuck::cast_slice(&scene.segments), scene.segments.len());
        self.scene_version = Some(scene.version);
        true
    }

    /// Sets the view for the next draw (and the level of detail it implies).
    pub fn set_view(&mut self, queue: &wgpu::Queue, view: &ViewUniform) {
        queue.write_buffer(&self.view_buffer, 0, bytemuck::bytes_of(view));
        self.vertices = (view.cell_vertices(), view.segment_vertices());
    }

    /// Draws the uploaded scene: cells first, then segments.
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>) {
        let (cell_vertices, segment_vertices) = self.vertices;
        pass.set_bind_group(0, &self.bind_group, &[]);
        if self.cells.count > 0 {
            pass.set_pipeline(&self.cell_pipeline);
            pass.set_vertex_buffer(0, self.cells.buffer.slice(..));
            pass.draw(0..cell_vertices, 0..self.cells.count);
        }
        if self.segments.count > 0 {
            pass.set_pipeline(&self.segment_pipeline);
            pass.set_vertex_buffer(0, self.segments.buffer.slice(..));
            pass.draw(0..segment_vertices, 0..self.segments.count);
        }
    }
}

impl ViewUniform {
    /// A view that maps everything to the origin (before the first frame).
    fn zeroed_view() -> ViewUniform {
        bytemuck::Zeroable::zeroed()
    }
}
