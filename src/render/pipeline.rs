//! The wgpu side of the map: pipelines, the view uniform, instance buffers
//! and the lattice pass's textures.
//!
//! Everything is created once; buffers are written only when the scene's
//! version changes, and then only what changed (the changed cell instances,
//! owner-texture rows and tour layers) when the scene's change log covers
//! the versions since the last upload. Buffers are reallocated only when
//! they must grow.

use wgpu::util::DeviceExt as _;

use super::scene::{
    CellInstance, CellLattice, LatticeUniform, Scene, SegmentInstance, TOUR_SEGMENT_BUDGET, ViewUniform, level_for,
};

/// The map shader, validated by a test.
pub const MAP_WGSL: &str = include_str!("../../assets/shaders/map.wgsl");

/// The vertex entry point of the instanced hexagons in [`MAP_WGSL`].
pub const CELL_VERTEX: &str = "vs_cell";
/// The per-instance inputs of [`CELL_VERTEX`]: a [`CellInstance`]'s fields.
pub const CELL_ATTRIBUTES: [wgpu::VertexAttribute; 3] =
    wgpu::vertex_attr_array![0 => Float32x2, 1 => Float32, 2 => Unorm8x4];
/// The vertex entry point of the thick line segments in [`MAP_WGSL`].
pub const SEGMENT_VERTEX: &str = "vs_segment";
/// The per-instance inputs of [`SEGMENT_VERTEX`]: a [`SegmentInstance`]'s
/// fields (width and arrow size as one pair).
pub const SEGMENT_ATTRIBUTES: [wgpu::VertexAttribute; 4] =
    wgpu::vertex_attr_array![0 => Float32x2, 1 => Float32x2, 2 => Unorm8x4, 3 => Float32x2];
/// The fragment entry point of the hexagons and segments.
pub const INSTANCED_FRAGMENT: &str = "fs_main";
/// The entry points of the lattice pass (one full-screen triangle; no
/// vertex buffer).
pub const LATTICE_ENTRIES: (&str, &str) = ("vs_lattice", "fs_lattice");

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

    /// Rewrites the instances `first..` with `bytes` (within the count).
    fn write_at(&self, queue: &wgpu::Queue, offset_bytes: u64, bytes: &[u8]) {
        if !bytes.is_empty() && offset_bytes + bytes.len() as u64 <= self.capacity_bytes {
            queue.write_buffer(&self.buffer, offset_bytes, bytes);
        }
    }
}

/// One UAV's tour layer on the GPU: its segments of every level of detail.
struct TourSlot {
    version: u64,
    buffer: InstanceBuffer,
    levels: Vec<(u32, u32)>,
    far: (u32, u32),
}

/// How the tours are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TourMode {
    /// As the view needs: each layer's level of detail, or, where that
    /// would be coarser than every leg (a far view) and the scene has a
    /// lattice, the lattice's tour links plus the other legs.
    #[default]
    Auto,
    /// Every leg as a segment (level 0), whatever the view.
    Segments,
    /// The lattice's tour links plus the other legs, whenever the scene has
    /// a lattice.
    Links,
}

/// The lattice pass's resources for one lattice layout.
struct LatticeGpu {
    uniform: LatticeUniform,
    texture_rows: u32,
    palette_len: usize,
    owners: wgpu::Texture,
    links: wgpu::Texture,
    colours: wgpu::Texture,
    uniform_buffer: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
}

/// What must match for a partial upload: the cell layout of the scene last
/// uploaded in full.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Layout {
    instanced_cells: bool,
    cell_instances: usize,
    lattice: Option<(LatticeUniform, u32)>,
}

impl Layout {
    fn of(scene: &Scene) -> Layout {
        Layout {
            instanced_cells: scene.instanced_cells,
            cell_instances: scene.cells.len(),
            lattice: scene.lattice.as_ref().map(|l| (l.uniform, l.texture_rows)),
        }
    }
}

/// Runs of sorted indices: `(first, last)` of each run, merging gaps of at
/// most `gap` (rewriting a few unchanged items is cheaper than another copy).
fn runs(sorted: &[u32], gap: u32) -> Vec<(u32, u32)> {
    let mut out: Vec<(u32, u32)> = Vec::new();
    for &i in sorted {
        match out.last_mut() {
            Some((_, last)) if i <= *last + gap + 1 => *last = (*last).max(i),
            _ => out.push((i, i)),
        }
    }
    out
}

/// What one upload wrote, for tests and benchmarks.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct UploadStats {
    /// Whether everything was written.
    pub full: bool,
    /// Bytes written to buffers and textures.
    pub bytes: u64,
}

/// Pipelines and buffers that draw a [`Scene`].
pub struct MapRenderer {
    cell_pipeline: wgpu::RenderPipeline,
    segment_pipeline: wgpu::RenderPipeline,
    lattice_pipeline: wgpu::RenderPipeline,
    lattice_layout: wgpu::BindGroupLayout,
    view_buffer: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
    cells: InstanceBuffer,
    segments: InstanceBuffer,
    tours: Vec<TourSlot>,
    lattice: Option<LatticeGpu>,
    layout: Option<Layout>,
    scene_version: Option<u64>,
    /// Vertices per cell and per segment instance for the current view.
    vertices: (u32, u32),
    /// Length in pixels of a leg between neighbouring cells in the current view.
    leg_px: f32,
    /// What the last upload wrote.
    last_upload: UploadStats,
    /// The view last set (written again when the tour mode it implies changes).
    view: ViewUniform,
    /// How the tours are drawn.
    tour_mode: TourMode,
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
                visibility: wgpu::ShaderStages::VERTEX_FRAGMENT,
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
        let (lattice_layout, lattice_pipeline) = lattice_pipeline(device, &shader, &bind_group_layout, format, samples);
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
                    entry_point: Some(INSTANCED_FRAGMENT),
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
            pipeline("hexfleet cell pipeline", CELL_VERTEX, std::mem::size_of::<CellInstance>(), &CELL_ATTRIBUTES);
        let segment_pipeline = pipeline(
            "hexfleet segment pipeline",
            SEGMENT_VERTEX,
            std::mem::size_of::<SegmentInstance>(),
            &SEGMENT_ATTRIBUTES,
        );
        MapRenderer {
            cell_pipeline,
            segment_pipeline,
            lattice_pipeline,
            lattice_layout,
            view_buffer,
            bind_group,
            cells: InstanceBuffer::new(device, "hexfleet cell instances"),
            segments: InstanceBuffer::new(device, "hexfleet segment instances"),
            tours: Vec::new(),
            lattice: None,
            layout: None,
            scene_version: None,
            vertices: (12, 9),
            leg_px: f32::INFINITY,
            last_upload: UploadStats::default(),
            view: ViewUniform::zeroed_view(),
            tour_mode: TourMode::Auto,
        }
    }

    /// Uploads `scene` unless it is the one already uploaded; returns whether it uploaded.
    ///
    /// Only what changed is written when the scene's change log covers the
    /// versions since the last upload and its cell layout is the same.
    pub fn upload_scene(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, scene: &Scene) -> bool {
        if self.scene_version == Some(scene.version) {
            return false;
        }
        let layout = Layout::of(scene);
        let changes = self.scene_version.filter(|_| self.layout == Some(layout)).and_then(|v| scene.changes_since(v));
        let mut stats = UploadStats { full: changes.is_none(), bytes: 0 };
        if let Some(changes) = changes {
            {
                let mut instances: Vec<u32> = changes.iter().flat_map(|c| c.instances.iter().copied()).collect();
                instances.sort_unstable();
                instances.dedup();
                let size = std::mem::size_of::<CellInstance>() as u64;
                for (first, last) in runs(&instances, 16) {
                    let slice = &scene.cells[first as usize..=(last as usize).min(scene.cells.len() - 1)];
                    let bytes: &[u8] = bytemuck::cast_slice(slice);
                    self.cells.write_at(queue, u64::from(first) * size, bytes);
                    stats.bytes += bytes.len() as u64;
                }
                if let (Some(gpu), Some(lattice)) = (&self.lattice, &scene.lattice) {
                    let mut rows: Vec<u32> = changes.iter().flat_map(|c| c.texture_rows.iter().copied()).collect();
                    rows.sort_unstable();
                    rows.dedup();
                    for (first, last) in runs(&rows, 0) {
                        stats.bytes += write_owner_rows(queue, gpu, lattice, first, last);
                    }
                }
            }
        } else {
            {
                self.cells.write(device, queue, bytemuck::cast_slice(&scene.cells), scene.cells.len());
                self.segments.write(device, queue, bytemuck::cast_slice(&scene.segments), scene.segments.len());
                stats.bytes += (std::mem::size_of_val(scene.cells.as_slice())
                    + std::mem::size_of_val(scene.segments.as_slice())) as u64;
                self.lattice = scene.lattice.as_ref().map(|l| self.lattice_gpu(device, queue, l));
                if let Some(l) = &scene.lattice {
                    stats.bytes += (l.codes.len() * 2 + l.links.len()) as u64;
                }
                self.tours.clear();
            }
        }
        self.tours.truncate(scene.tours.len());
        for (uav, layer) in scene.tours.iter().enumerate() {
            if self.tours.get(uav).is_some_and(|slot| slot.version == layer.version) {
                continue;
            }
            if uav == self.tours.len() {
                let buffer = InstanceBuffer::new(device, "hexfleet tour instances");
                self.tours.push(TourSlot { version: u64::MAX, buffer, levels: Vec::new(), far: (0, 0) });
            }
            let slot = &mut self.tours[uav];
            slot.buffer.write(device, queue, bytemuck::cast_slice(&layer.segments), layer.segments.len());
            slot.levels.clone_from(&layer.levels);
            slot.far = layer.far;
            slot.version = layer.version;
            stats.bytes += std::mem::size_of_val(layer.segments.as_slice()) as u64;
        }
        self.layout = Some(layout);
        self.scene_version = Some(scene.version);
        self.last_upload = stats;
        self.write_view(queue);
        true
    }

    /// What the last upload wrote.
    pub fn last_upload(&self) -> UploadStats {
        self.last_upload
    }

    /// Creates the owner and colour textures of `lattice` (or reuses them
    /// when the layout is the same) and writes them whole.
    fn lattice_gpu(&mut self, device: &wgpu::Device, queue: &wgpu::Queue, lattice: &CellLattice) -> LatticeGpu {
        let reuse = self.lattice.take().filter(|g| {
            g.uniform == lattice.uniform
                && g.texture_rows == lattice.texture_rows
                && g.palette_len == lattice.palette.len()
        });
        let gpu = if let Some(gpu) = reuse {
            gpu
        } else {
            {
                let texture = |label: &str, width: u32, height: u32, format: wgpu::TextureFormat| {
                    device.create_texture(&wgpu::TextureDescriptor {
                        label: Some(label),
                        size: wgpu::Extent3d { width, height, depth_or_array_layers: 1 },
                        mip_level_count: 1,
                        sample_count: 1,
                        dimension: wgpu::TextureDimension::D2,
                        format,
                        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
                        view_formats: &[],
                    })
                };
                let u = &lattice.uniform;
                let owners =
                    texture("hexfleet owners", u.texture_width, lattice.texture_rows, wgpu::TextureFormat::R16Uint);
                let links =
                    texture("hexfleet tour links", u.texture_width, lattice.texture_rows, wgpu::TextureFormat::R8Uint);
                let colours =
                    texture("hexfleet owner colours", lattice.palette.len() as u32, 1, wgpu::TextureFormat::Rgba8Unorm);
                let uniform_buffer = device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                    label: Some("hexfleet lattice uniform"),
                    contents: bytemuck::bytes_of(u),
                    usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
                });
                let owners_view = owners.create_view(&wgpu::TextureViewDescriptor::default());
                let colours_view = colours.create_view(&wgpu::TextureViewDescriptor::default());
                let links_view = links.create_view(&wgpu::TextureViewDescriptor::default());
                let bind_group = device.create_bind_group(&wgpu::BindGroupDescriptor {
                    label: Some("hexfleet lattice bind group"),
                    layout: &self.lattice_layout,
                    entries: &[
                        wgpu::BindGroupEntry { binding: 0, resource: uniform_buffer.as_entire_binding() },
                        wgpu::BindGroupEntry { binding: 1, resource: wgpu::BindingResource::TextureView(&owners_view) },
                        wgpu::BindGroupEntry {
                            binding: 2,
                            resource: wgpu::BindingResource::TextureView(&colours_view),
                        },
                        wgpu::BindGroupEntry { binding: 3, resource: wgpu::BindingResource::TextureView(&links_view) },
                    ],
                });
                LatticeGpu {
                    uniform: *u,
                    texture_rows: lattice.texture_rows,
                    palette_len: lattice.palette.len(),
                    owners,
                    links,
                    colours,
                    uniform_buffer,
                    bind_group,
                }
            }
        };
        queue.write_buffer(&gpu.uniform_buffer, 0, bytemuck::bytes_of(&lattice.uniform));
        let palette: Vec<u8> = lattice.palette.iter().flatten().copied().collect();
        queue.write_texture(
            gpu.colours.as_image_copy(),
            &palette,
            wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(palette.len() as u32), rows_per_image: None },
            wgpu::Extent3d { width: lattice.palette.len() as u32, height: 1, depth_or_array_layers: 1 },
        );
        write_owner_rows(queue, &gpu, lattice, 0, lattice.texture_rows.saturating_sub(1));
        gpu
    }

    /// Sets the view for the next draw (and the level of detail it implies).
    pub fn set_view(&mut self, queue: &wgpu::Queue, view: &ViewUniform) {
        self.view = *view;
        self.vertices = (view.cell_vertices(), view.segment_vertices());
        self.leg_px = view.leg_px();
        self.write_view(queue);
    }

    /// Sets how the tours are drawn (the app leaves it at [`TourMode::Auto`]).
    pub fn set_tour_mode(&mut self, queue: &wgpu::Queue, mode: TourMode) {
        self.tour_mode = mode;
        self.write_view(queue);
    }

    /// Writes the view uniform, with the tour links on when they are drawn.
    fn write_view(&self, queue: &wgpu::Queue) {
        let view = ViewUniform { tour_links: u32::from(self.tour_links()), ..self.view };
        queue.write_buffer(&self.view_buffer, 0, bytemuck::bytes_of(&view));
    }

    /// Whether the lattice pass draws the tours' legs between neighbouring
    /// cells (and the layers only their other legs): with a lattice, when
    /// some layer's level of detail for this view is coarser than its legs.
    pub fn tour_links(&self) -> bool {
        self.lattice.is_some()
            && match self.tour_mode {
                TourMode::Auto => {
                    self.tours.iter().any(|t| level_for(&t.levels, self.leg_px, self.tour_budget()).0 != 0)
                }
                TourMode::Segments => false,
                TourMode::Links => true,
            }
    }

    /// The segments of `slot` this view draws: its far legs (with the
    /// lattice's links), else its level of detail.
    fn tour_range(&self, slot: &TourSlot, links: bool) -> (u32, u32) {
        match (links, self.tour_mode) {
            (true, _) => slot.far,
            (false, TourMode::Segments) => slot.levels.first().copied().unwrap_or((0, 0)),
            (false, _) => level_for(&slot.levels, self.leg_px, self.tour_budget()),
        }
    }

    /// Most segments of one tour layer a frame draws (its share of the budget).
    fn tour_budget(&self) -> u32 {
        TOUR_SEGMENT_BUDGET / self.tours.len().max(1) as u32
    }

    /// Tour segments drawn with the current view (at its level of detail).
    pub fn tour_segments_drawn(&self) -> u64 {
        let links = self.tour_links();
        self.tours.iter().map(|t| u64::from(self.tour_range(t, links).1)).sum()
    }

    /// Draws the uploaded scene: the lattice pass, cell instances (every
    /// cell, or the markers), the outline and zones, then the tours.
    pub fn draw(&self, pass: &mut wgpu::RenderPass<'_>) {
        let (cell_vertices, segment_vertices) = self.vertices;
        pass.set_bind_group(0, &self.bind_group, &[]);
        if let Some(lattice) = &self.lattice {
            pass.set_pipeline(&self.lattice_pipeline);
            pass.set_bind_group(1, &lattice.bind_group, &[]);
            pass.draw(0..3, 0..1);
        }
        if self.cells.count > 0 {
            pass.set_pipeline(&self.cell_pipeline);
            pass.set_vertex_buffer(0, self.cells.buffer.slice(..));
            pass.draw(0..cell_vertices, 0..self.cells.count);
        }
        pass.set_pipeline(&self.segment_pipeline);
        if self.segments.count > 0 {
            pass.set_vertex_buffer(0, self.segments.buffer.slice(..));
            pass.draw(0..segment_vertices, 0..self.segments.count);
        }
        let size = std::mem::size_of::<SegmentInstance>() as u64;
        let links = self.tour_links();
        for slot in &self.tours {
            let (first, count) = self.tour_range(slot, links);
            if count == 0 || first + count > slot.buffer.count {
                continue;
            }
            let bytes = u64::from(first) * size..u64::from(first + count) * size;
            pass.set_vertex_buffer(0, slot.buffer.buffer.slice(bytes));
            pass.draw(0..segment_vertices, 0..count);
        }
    }
}

/// The lattice pass's bind group layout (its uniform, the owner and colour
/// textures) and pipeline (a triangle over the viewport, `fs_lattice`).
fn lattice_pipeline(
    device: &wgpu::Device,
    shader: &wgpu::ShaderModule,
    view_layout: &wgpu::BindGroupLayout,
    format: wgpu::TextureFormat,
    samples: u32,
) -> (wgpu::BindGroupLayout, wgpu::RenderPipeline) {
    let texture_entry = |binding: u32, sample_type: wgpu::TextureSampleType| wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::FRAGMENT,
        ty: wgpu::BindingType::Texture {
            sample_type,
            view_dimension: wgpu::TextureViewDimension::D2,
            multisampled: false,
        },
        count: None,
    };
    let lattice_layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("hexfleet lattice layout"),
        entries: &[
            wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::FRAGMENT,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            },
            texture_entry(1, wgpu::TextureSampleType::Uint),
            texture_entry(2, wgpu::TextureSampleType::Float { filterable: false }),
            texture_entry(3, wgpu::TextureSampleType::Uint),
        ],
    });
    let lattice_pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("hexfleet lattice pipeline layout"),
        bind_group_layouts: &[Some(view_layout), Some(&lattice_layout)],
        immediate_size: 0,
    });
    let target = |fragment: &'static str| {
        (
            fragment,
            [Some(wgpu::ColorTargetState {
                format,
                blend: Some(wgpu::BlendState::ALPHA_BLENDING),
                write_mask: wgpu::ColorWrites::ALL,
            })],
        )
    };
    let lattice_target = target(LATTICE_ENTRIES.1);
    let lattice_pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("hexfleet lattice pipeline"),
        layout: Some(&lattice_pipeline_layout),
        vertex: wgpu::VertexState {
            module: shader,
            entry_point: Some(LATTICE_ENTRIES.0),
            compilation_options: wgpu::PipelineCompilationOptions::default(),
            buffers: &[],
        },
        primitive: wgpu::PrimitiveState {
            topology: wgpu::PrimitiveTopology::TriangleList,
            cull_mode: None,
            ..Default::default()
        },
        depth_stencil: None,
        multisample: wgpu::MultisampleState { count: samples, ..Default::default() },
        fragment: Some(wgpu::FragmentState {
            module: shader,
            entry_point: Some(lattice_target.0),
            compilation_options: wgpu::PipelineCompilationOptions::default(),
            targets: &lattice_target.1,
        }),
        multiview_mask: None,
        cache: None,
    });
    (lattice_layout, lattice_pipeline)
}

/// Writes rows `first..=last` of the owner and tour-link textures; returns
/// the bytes written.
fn write_owner_rows(queue: &wgpu::Queue, gpu: &LatticeGpu, lattice: &CellLattice, first: u32, last: u32) -> u64 {
    let width = lattice.uniform.texture_width;
    let last = last.min(lattice.texture_rows.saturating_sub(1));
    if first > last {
        return 0;
    }
    let texels = (first * width) as usize..((last + 1) * width) as usize;
    let write = |texture: &wgpu::Texture, bytes: &[u8], texel_bytes: u32| {
        queue.write_texture(
            wgpu::TexelCopyTextureInfo {
                texture,
                mip_level: 0,
                origin: wgpu::Origin3d { x: 0, y: first, z: 0 },
                aspect: wgpu::TextureAspect::All,
            },
            bytes,
            wgpu::TexelCopyBufferLayout { offset: 0, bytes_per_row: Some(width * texel_bytes), rows_per_image: None },
            wgpu::Extent3d { width, height: last - first + 1, depth_or_array_layers: 1 },
        );
        bytes.len() as u64
    };
    write(&gpu.owners, bytemuck::cast_slice(&lattice.codes[texels.clone()]), 2)
        + write(&gpu.links, &lattice.links[texels], 1)
}

impl ViewUniform {
    /// A view that maps everything to the origin (before the first frame).
    fn zeroed_view() -> ViewUniform {
        bytemuck::Zeroable::zeroed()
    }
}
