//! What the map draws, as GPU instance data: one instance per cell (plus
//! markers) and one per line segment. Built on the CPU from a (partial) plan,
//! only when the plan changes.

use std::sync::Arc;

use bytemuck::{Pod, Zeroable};
use glam::DVec2;
use hexfleet_core::area::Rings;
use hexfleet_core::assign::UavId;
use hexfleet_core::grid::{CellId, Grid};

use super::palette::{self, Rgba8};

/// Scale of a cell's hexagon (the border between cells is the view's gap).
const CELL_SCALE: f32 = 1.0;
/// Gap between cells in points, once a cell is large enough on screen.
const GAP_PT: f64 = 1.5;
/// Below this radius in pixels cells are drawn as bricks (6 vertices, not 12).
const BRICK_BELOW_PX: f64 = 3.0;
/// Scale of the marker on the sink.
const SINK_MARK_SCALE: f32 = 0.42;
/// Scale of the marker on each start cell.
const START_MARK_SCALE: f32 = 0.26;
/// Tour line width in points.
pub const TOUR_WIDTH_PT: f32 = 2.0;
/// Arrow head size in points.
pub const ARROW_PT: f32 = 8.0;
/// Area outline width in points.
pub const OUTLINE_WIDTH_PT: f32 = 1.5;
/// No-fly zone outline width in points.
pub const ZONE_WIDTH_PT: f32 = 2.0;
/// No-fly zone hatching width in points.
pub const HATCH_WIDTH_PT: f32 = 1.0;

/// One hexagon to draw.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct CellInstance {
    /// Centre in metres.
    pub centre_m: [f32; 2],
    /// Size relative to the cell's radius.
    pub scale: f32,
    /// Fill colour (sRGB bytes).
    pub color: Rgba8,
}
const _: () = assert!(std::mem::size_of::<CellInstance>() == 16);

/// One line segment to draw.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct SegmentInstance {
    /// Start in metres.
    pub a_m: [f32; 2],
    /// End in metres.
    pub b_m: [f32; 2],
    /// Colour (sRGB bytes).
    pub color: Rgba8,
    /// Width in points (scaled to pixels when drawn).
    pub width_pt: f32,
    /// Arrow head size in points; 0 for none.
    pub arrow_pt: f32,
    /// Padding to 32 bytes.
    pub pad: f32,
}
const _: () = assert!(std::mem::size_of::<SegmentInstance>() == 32);

/// The data of one plan as it stands: what [`Scene::build`] reads.
#[derive(Debug, Clone, Copy)]
pub struct SceneInput<'a> {
    /// Cell centres in metres.
    pub centres: &'a [DVec2],
    /// Owner of each cell (`None`: sink or not assigned yet).
    pub owner: &'a [Option<UavId>],
    /// The sink.
    pub sink: CellId,
    /// Start cell of each UAV.
    pub starts: &'a [CellId],
    /// Tours (finished or partial), one per UAV, each from the sink.
    pub tours: &'a [Vec<CellId>],
    /// The sorties of the first UAVs (all of them once a plan is done): a
    /// UAV with sorties is drawn sortie by sortie, each closed at the sink,
    /// in alternating shades ([`palette::sortie_color`]), instead of its tour.
    pub sorties: &'a [Vec<Vec<CellId>>],
    /// Area size in metres (length, width).
    pub area_m: DVec2,
    /// Cell radius in metres.
    pub radius_m: f64,
    /// The grid, for a polygon area: its outline and no-fly zones are drawn
    /// instead of the rectangle, and tours follow the flown legs around the
    /// zones.
    pub grid: Option<&'a Grid>,
}

/// Grids of at least this many cells draw their cells with the lattice pass
/// (one fragment pass over the viewport, O(pixels)); smaller ones as
/// instanced hexagons. Measured with `benches/render.rs` on lavapipe at
/// 1280 × 800: the instanced path is cheaper for small grids, the lattice
/// pass from about this size on.
pub const LATTICE_FROM_CELLS: usize = 20_000;
/// Texels per row of the owner texture (WebGL2 guarantees 2048).
pub const OWNER_TEXTURE_WIDTH: u32 = 2048;
/// Most rows of the owner texture (WebGL2 guarantees 2048): lattices larger
/// than 2048 × 2048 positions (very sparse polygon areas) stay instanced.
pub const OWNER_TEXTURE_MAX_ROWS: u32 = 2048;
/// How many recent versions' changes a scene keeps for partial uploads.
const CHANGE_LOG: usize = 8;

/// Owner code of a lattice position without a cell (drawn transparent).
pub const CODE_NONE: u16 = 0;
/// Owner code of a cell not assigned yet.
pub const CODE_UNASSIGNED: u16 = 1;
/// Owner code of the sink.
pub const CODE_SINK: u16 = 2;
/// Owner code of UAV 0's cells (UAV `u`: `CODE_UAV0 + u`).
pub const CODE_UAV0: u16 = 3;

/// How the cells are drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum CellMode {
    /// The lattice pass from [`LATTICE_FROM_CELLS`] cells on, else instanced.
    #[default]
    Auto,
    /// Instanced hexagons whatever the size.
    Instanced,
    /// The lattice pass whenever the lattice fits the owner texture.
    Lattice,
}

/// Bit `k` of a cell's tour-link byte: the cell's tour runs to its
/// neighbour in direction `k` ([`LatticePos::NEIGHBOUR_OFFSETS`], east then
/// counter-clockwise); bits 6–7 hold the sortie's shade (sortie mod 3).
///
/// [`LatticePos::NEIGHBOUR_OFFSETS`]: hexfleet_core::grid::LatticePos::NEIGHBOUR_OFFSETS
pub const LINK_DIRECTIONS: u32 = 6;

/// The lattice pass's uniform: where the lattice lies and how positions
/// map to texels of the owner texture.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct LatticeUniform {
    /// World position (metres) of lattice position (0, 0).
    pub origin_m: [f32; 2],
    /// Hexagon circumradius in metres.
    pub radius_m: f32,
    /// Lowest doubled column `hx` of any cell.
    pub hx_first: i32,
    /// Lowest row of any cell.
    pub row_first: i32,
    /// Columns (`hx` steps of 2) per lattice row.
    pub columns: u32,
    /// Lattice rows.
    pub rows: u32,
    /// Texels per row of the owner texture.
    pub texture_width: u32,
    /// Palette index of UAV 0's first tour shade (UAV `u`, shade `s`:
    /// `tour_palette_first + 3u + s`).
    pub tour_palette_first: u32,
    /// Padding to 48 bytes.
    pub pad: [u32; 3],
}
const _: () = assert!(std::mem::size_of::<LatticeUniform>() == 48);

/// The cells as owner codes on the lattice, for the lattice pass.
#[derive(Debug, Clone, PartialEq)]
pub struct CellLattice {
    /// Placement and texture layout.
    pub uniform: LatticeUniform,
    /// Owner code of every texel (`texture_width × texture_rows`), row-major
    /// by lattice row then column.
    pub codes: Vec<u16>,
    /// Tour-link byte of every texel ([`LINK_DIRECTIONS`]): the legs of its
    /// owner's tour to neighbouring cells, which the lattice pass draws in
    /// far views instead of the tours' segments.
    pub links: Vec<u8>,
    /// Rows of the owner texture.
    pub texture_rows: u32,
    /// Colour of each owner code, then three tour shades per UAV.
    pub palette: Vec<Rgba8>,
}

impl CellLattice {
    /// The lattice of `grid` for `uavs` UAVs, if it fits the owner texture.
    fn of_grid(grid: &Grid, uavs: usize) -> Option<CellLattice> {
        // A points mission has no lattice rows: its points are drawn one by one.
        if grid.is_empty() || grid.is_points() || grid.row_count() == 0 {
            return None;
        }
        if 4 * uavs + usize::from(CODE_UAV0) > OWNER_TEXTURE_WIDTH as usize {
            return None;
        }
        // A row's cells run west to east: its ends bound its columns.
        let (mut hx_first, mut hx_last) = (i32::MAX, i32::MIN);
        for cells in row_ranges(grid) {
            hx_first = hx_first.min(grid.lattice_pos(cells.start).hx);
            hx_last = hx_last.max(grid.lattice_pos(cells.end - 1).hx);
        }
        let columns = ((hx_last - hx_first) / 2 + 1) as u64;
        let rows = grid.row_count() as u64;
        let width = u64::from(OWNER_TEXTURE_WIDTH).min(columns * rows);
        let texture_rows = (columns * rows).div_ceil(width);
        if texture_rows > u64::from(OWNER_TEXTURE_MAX_ROWS) {
            return None;
        }
        let row_first = grid.first_row();
        let origin = grid.lattice_origin();
        let mut palette = vec![[0, 0, 0, 0], palette::UNASSIGNED, palette::SINK];
        palette.extend((0..uavs).map(palette::uav_color));
        let tour_palette_first = palette.len() as u32;
        palette.extend((0..uavs).flat_map(|u| (0..3).map(move |s| palette::sortie_color(u, s))));
        Some(CellLattice {
            uniform: LatticeUniform {
                origin_m: point(origin),
                radius_m: grid.radius_m() as f32,
                hx_first,
                row_first,
                columns: columns as u32,
                rows: rows as u32,
                texture_width: width as u32,
                tour_palette_first,
                pad: [0; 3],
            },
            codes: vec![CODE_NONE; (width * texture_rows) as usize],
            links: vec![0; (width * texture_rows) as usize],
            texture_rows: texture_rows as u32,
            palette,
        })
    }

    /// The texel of `cell` of the grid the lattice was made of.
    fn texel(&self, grid: &Grid, cell: CellId) -> usize {
        let p = grid.lattice_pos(cell);
        let u = &self.uniform;
        (p.row - u.row_first) as usize * u.columns as usize + ((p.hx - u.hx_first) / 2) as usize
    }
}

/// The tour-link byte of `cell`: its legs to neighbours in its owner's tour
/// layer (none for the sink or an unassigned cell, or a cell its owner's
/// tour does not visit yet).
fn link_byte(cell: CellId, input: &SceneInput<'_>, tours: &[Arc<TourLayer>]) -> u8 {
    let layer = input.owner.get(cell as usize).copied().flatten().and_then(|u| tours.get(usize::from(u)));
    layer.and_then(|l| l.links.binary_search_by_key(&cell, |&(c, _)| c).ok().map(|k| l.links[k].1)).unwrap_or(0)
}

/// The cell ranges of `grid`'s non-empty lattice rows, south to north.
fn row_ranges(grid: &Grid) -> impl Iterator<Item = std::ops::Range<CellId>> + '_ {
    (0..grid.row_count() as i32).map(move |k| grid.row_cells(grid.first_row() + k)).filter(|r| !r.is_empty())
}

/// The owner code of a cell.
fn code(cell: usize, input: &SceneInput<'_>) -> u16 {
    if cell == input.sink as usize {
        return CODE_SINK;
    }
    input.owner.get(cell).copied().flatten().map_or(CODE_UNASSIGNED, |u| CODE_UAV0 + u)
}

/// The fill colour of a cell.
fn cell_color(cell: usize, input: &SceneInput<'_>) -> Rgba8 {
    match code(cell, input) {
        CODE_SINK => palette::SINK,
        CODE_UNASSIGNED => palette::UNASSIGNED,
        c => palette::uav_color(usize::from(c - CODE_UAV0)),
    }
}

/// One UAV's tour (or sorties) as segments, with coarser levels of detail
/// for far views.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct TourLayer {
    /// Changes whenever the layer's content changes.
    pub version: u64,
    /// Every level's segments, one after the other.
    pub segments: Vec<SegmentInstance>,
    /// Per level (0: every leg and bend, with arrows), its first segment
    /// and count; level `k` joins every `2ᵏ`-th point of the flown path.
    pub levels: Vec<(u32, u32)>,
    /// First segment and count of the legs the lattice pass cannot draw (to
    /// or from the sink, between cells that are not neighbours, or bent
    /// around a zone), drawn with the lattice's tour links in far views.
    pub far: (u32, u32),
    /// The tour links of the cells this layer visits, sorted by cell, one
    /// entry per cell ([`LINK_DIRECTIONS`]); empty unless the scene has a
    /// lattice.
    pub links: Vec<(CellId, u8)>,
}

/// Coarser levels stop once a level has at most this many segments.
const COARSEST_SEGMENTS: usize = 64;

impl TourLayer {
    /// The layer of `paths` (closed polylines with their colours; each
    /// point flagged when it is a cell's, where a leg's arrow head points),
    /// tagged with `version`.
    fn build(paths: &[(Rgba8, Vec<(DVec2, bool)>)], linked: Linked, version: u64) -> TourLayer {
        let mut segments = Vec::new();
        let mut levels = Vec::new();
        let mut stride = 1;
        loop {
            let first = segments.len();
            for (color, path) in paths {
                let kept: Vec<(DVec2, bool)> = path.iter().step_by(stride).copied().collect();
                let n = kept.len();
                if n < 2 {
                    continue;
                }
                for k in 0..n {
                    let ((a, _), (b, at_cell)) = (kept[k], kept[(k + 1) % n]);
                    let arrow = if stride == 1 && at_cell { ARROW_PT } else { 0.0 };
                    segments.push(segment(a, b, *color, TOUR_WIDTH_PT, arrow));
                }
            }
            let count = segments.len() - first;
            levels.push((first as u32, count as u32));
            let longest = paths.iter().map(|(_, p)| p.len()).max().unwrap_or(0);
            if count <= COARSEST_SEGMENTS || longest / stride < 8 {
                break;
            }
            stride *= 2;
        }
        let far = (segments.len() as u32, linked.far.len() as u32);
        segments.extend(linked.far);
        TourLayer { version, segments, levels, far, links: linked.links }
    }

    /// The first segment and count of the level for legs of `leg_px`
    /// pixels at level 0, with at most `max_segments` ([`level_for`]).
    pub fn level_for(&self, leg_px: f32, max_segments: u32) -> (u32, u32) {
        level_for(&self.levels, leg_px, max_segments)
    }
}

/// Of `levels` (first segment and count per level, each level's legs twice
/// as long as the one before), the finest whose legs are at least
/// [`MIN_LEG_PX`] long when level 0's legs are `leg_px` pixels long, and
/// which has at most `max_segments` segments (or the coarsest).
pub fn level_for(levels: &[(u32, u32)], leg_px: f32, max_segments: u32) -> (u32, u32) {
    let mut k = 0;
    let mut px = leg_px.max(1e-6);
    while (px < MIN_LEG_PX || levels.get(k).is_some_and(|l| l.1 > max_segments)) && k + 1 < levels.len() {
        px *= 2.0;
        k += 1;
    }
    levels.get(k).copied().unwrap_or((0, 0))
}

/// Most tour segments a frame draws, over all UAVs: far views of large
/// plans take coarser levels (their legs are below a pixel anyway).
pub const TOUR_SEGMENT_BUDGET: u32 = 32_768;

/// Tours are drawn at the finest level whose legs span at least this many pixels.
pub const MIN_LEG_PX: f32 = 4.0;

fn segment(a: DVec2, b: DVec2, color: Rgba8, width_pt: f32, arrow_pt: f32) -> SegmentInstance {
    SegmentInstance { a_m: point(a), b_m: point(b), color, width_pt, arrow_pt, pad: 0.0 }
}

/// What changed in one version of a scene: the instances and owner-texture
/// rows to upload again.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SceneChange {
    /// The version these changes lead to.
    pub version: u64,
    /// Changed cell instances (sorted, distinct).
    pub instances: Vec<u32>,
    /// Changed rows of the owner texture (sorted, distinct).
    pub texture_rows: Vec<u32>,
}

/// What a scene update changes: cells whose owner changed and UAVs whose
/// tour or sorties changed.
#[derive(Debug, Clone, Copy, Default)]
pub struct SceneDelta<'a> {
    /// Cells whose owner changed.
    pub cells: &'a [CellId],
    /// UAVs whose tour or sorties changed.
    pub tours: &'a [usize],
}

/// Instance data of the whole map.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Scene {
    /// Changes whenever the content changes, so uploads happen only then.
    pub version: u64,
    /// Cell radius in metres.
    pub hex_radius_m: f32,
    /// Cell instances: every cell (unless the lattice pass draws them), then markers.
    pub cells: Vec<CellInstance>,
    /// Whether `cells` starts with one instance per cell.
    pub instanced_cells: bool,
    /// The cells for the lattice pass (when it draws them).
    pub lattice: Option<CellLattice>,
    /// The area outline and the no-fly zones.
    pub segments: Vec<SegmentInstance>,
    /// One layer per UAV: its tour, or its sorties.
    pub tours: Vec<Arc<TourLayer>>,
    /// The changes of the latest versions (oldest first), for partial uploads.
    pub changes: Vec<SceneChange>,
}

fn point(p: DVec2) -> [f32; 2] {
    [p.x as f32, p.y as f32]
}

impl Scene {
    /// The instances of a finished `plan` on its `grid`, tagged with `version`.
    pub fn of_plan(plan: &hexfleet_core::Plan, grid: &Grid, version: u64) -> Scene {
        let spec = grid.spec();
        Scene::build(
            &SceneInput {
                centres: grid.centres(),
                owner: &plan.owner,
                sink: plan.sink,
                starts: &plan.starts,
                tours: &plan.tours,
                sorties: &plan.sorties,
                area_m: DVec2::new(spec.length_m, spec.width_m),
                radius_m: spec.radius_m,
                grid: Some(grid),
            },
            version,
        )
    }

    /// The scene of a run that just started on `grid`: `owner` gives each
    /// UAV its start cell, no tour yet (version 0).
    pub fn opening(grid: &Grid, sink: CellId, starts: &[CellId], owner: &[Option<UavId>]) -> Scene {
        let spec = grid.spec();
        Scene::build(
            &SceneInput {
                centres: grid.centres(),
                owner,
                sink,
                starts,
                tours: &[],
                sorties: &[],
                area_m: DVec2::new(spec.length_m, spec.width_m),
                radius_m: spec.radius_m,
                grid: Some(grid),
            },
            0,
        )
    }

    /// Builds the scene of `input`, tagged with `version` (cells drawn as
    /// [`CellMode::Auto`] picks).
    ///
    /// O(cells + tour legs).
    pub fn build(input: &SceneInput<'_>, version: u64) -> Scene {
        Scene::build_with(input, version, CellMode::Auto)
    }

    /// [`Scene::build`] with the cells drawn as `mode` says.
    pub fn build_with(input: &SceneInput<'_>, version: u64, mode: CellMode) -> Scene {
        let wants_lattice = match mode {
            CellMode::Auto => input.centres.len() >= LATTICE_FROM_CELLS,
            CellMode::Instanced => false,
            CellMode::Lattice => true,
        };
        let mut lattice =
            if wants_lattice { input.grid.and_then(|g| CellLattice::of_grid(g, input.starts.len())) } else { None };
        let instanced_cells = lattice.is_none();
        let mut cells =
            Vec::with_capacity(if instanced_cells { input.centres.len() } else { 0 } + input.starts.len() + 1);
        if let (Some(lattice), Some(grid)) = (&mut lattice, input.grid) {
            for cell in 0..input.centres.len() {
                let texel = lattice.texel(grid, cell as CellId);
                lattice.codes[texel] = code(cell, input);
            }
        } else {
            for (id, c) in input.centres.iter().enumerate() {
                cells.push(CellInstance { centre_m: point(*c), scale: CELL_SCALE, color: cell_color(id, input) });
            }
        }
        for &s in input.starts {
            if let Some(c) = input.centres.get(s as usize) {
                cells.push(CellInstance { centre_m: point(*c), scale: START_MARK_SCALE, color: palette::START_MARK });
            }
        }
        if let Some(c) = input.centres.get(input.sink as usize) {
            cells.push(CellInstance { centre_m: point(*c), scale: SINK_MARK_SCALE, color: palette::SINK_MARK });
        }

        let mut segments = Vec::new();
        let line = segment;
        match input.grid.and_then(Grid::area) {
            // A points mission outlines no area (unless it flies in one).
            None if input.grid.is_some_and(Grid::is_points) => {}
            None => {
                let (l, w) = (input.area_m.x, input.area_m.y);
                let corners = [DVec2::ZERO, DVec2::new(l, 0.0), DVec2::new(l, w), DVec2::new(0.0, w)];
                for k in 0..4 {
                    segments.push(line(corners[k], corners[(k + 1) % 4], palette::OUTLINE, OUTLINE_WIDTH_PT, 0.0));
                }
            }
            Some(area) => {
                let local = area.local();
                for rings in &local.boundary_m {
                    push_rings(&mut segments, rings, palette::OUTLINE, OUTLINE_WIDTH_PT);
                }
                for rings in &local.no_fly_m {
                    for (a, b) in hatch(rings, input.radius_m.max(1e-3)) {
                        segments.push(line(a, b, palette::NO_FLY_HATCH, HATCH_WIDTH_PT, 0.0));
                    }
                    push_rings(&mut segments, rings, palette::NO_FLY, ZONE_WIDTH_PT);
                }
            }
        }
        let links = lattice.is_some();
        let tours: Vec<Arc<TourLayer>> =
            (0..input.tours.len()).map(|uav| Arc::new(tour_layer(input, uav, links, version))).collect();
        if let (Some(lattice), Some(grid)) = (&mut lattice, input.grid) {
            // Each layer's entries are distinct cells: a cell's byte is the
            // one of its owner's layer ([`link_byte`]).
            for (uav, layer) in tours.iter().enumerate() {
                for &(cell, byte) in &layer.links {
                    if input.owner.get(cell as usize).copied().flatten().map(usize::from) == Some(uav) {
                        let texel = lattice.texel(grid, cell);
                        lattice.links[texel] = byte;
                    }
                }
            }
        }
        Scene {
            version,
            hex_radius_m: input.radius_m as f32,
            cells,
            instanced_cells,
            lattice,
            segments,
            tours,
            changes: Vec::new(),
        }
    }

    /// Brings the scene up to `input` after `delta`, as `version`: only the
    /// changed cells and tours are rebuilt (O(changes)), and the change is
    /// logged for partial uploads. `input` must be of the grid, sink and
    /// starts the scene was built from.
    pub fn update(&mut self, input: &SceneInput<'_>, delta: SceneDelta<'_>, version: u64) {
        let mut change = SceneChange { version, ..SceneChange::default() };
        for &cell in delta.cells {
            let cell = cell as usize;
            if cell >= input.centres.len() {
                continue;
            }
            if let (Some(lattice), Some(grid)) = (&mut self.lattice, input.grid) {
                let texel = lattice.texel(grid, cell as CellId);
                lattice.codes[texel] = code(cell, input);
                change.texture_rows.push(texel as u32 / lattice.uniform.texture_width);
            } else if self.instanced_cells {
                self.cells[cell].color = cell_color(cell, input);
                change.instances.push(cell as u32);
            }
        }
        let links = self.lattice.is_some();
        // Cells whose tour links may have changed: those of the layers that
        // go, change or come, before and after.
        let mut relinked: Vec<CellId> = Vec::new();
        let mut note = |layer: &TourLayer| relinked.extend(layer.links.iter().map(|&(c, _)| c));
        for layer in self.tours.iter().skip(input.tours.len()) {
            note(layer);
        }
        self.tours.truncate(input.tours.len());
        for uav in self.tours.len()..input.tours.len() {
            self.tours.push(Arc::new(tour_layer(input, uav, links, version)));
            note(&self.tours[uav]);
        }
        for &uav in delta.tours {
            if uav < self.tours.len() {
                note(&self.tours[uav]);
                self.tours[uav] = Arc::new(tour_layer(input, uav, links, version));
                note(&self.tours[uav]);
            }
        }
        if let (Some(lattice), Some(grid)) = (&mut self.lattice, input.grid) {
            for cell in relinked.into_iter().chain(delta.cells.iter().copied()) {
                if cell as usize >= input.centres.len() {
                    continue;
                }
                let texel = lattice.texel(grid, cell);
                let byte = link_byte(cell, input, &self.tours);
                if lattice.links[texel] != byte {
                    lattice.links[texel] = byte;
                    change.texture_rows.push(texel as u32 / lattice.uniform.texture_width);
                }
            }
        }
        change.instances.sort_unstable();
        change.instances.dedup();
        change.texture_rows.sort_unstable();
        change.texture_rows.dedup();
        self.version = version;
        self.changes.push(change);
        if self.changes.len() > CHANGE_LOG {
            self.changes.remove(0);
        }
    }

    /// Whether this scene draws what `other` draws: the same instances,
    /// lattice and tour layers, whatever their versions and change logs.
    pub fn same_content(&self, other: &Scene) -> bool {
        let layers = |s: &Scene| -> Vec<TourLayer> {
            s.tours.iter().map(|t| TourLayer { version: 0, ..TourLayer::clone(t) }).collect()
        };
        self.hex_radius_m.to_bits() == other.hex_radius_m.to_bits()
            && self.cells == other.cells
            && self.instanced_cells == other.instanced_cells
            && self.lattice == other.lattice
            && self.segments == other.segments
            && layers(self) == layers(other)
    }

    /// The changes from `from` (exclusive) up to this version, if the log
    /// still holds every one of them (none for a scene built whole since).
    pub fn changes_since(&self, from: u64) -> Option<&[SceneChange]> {
        if from >= self.version {
            return None;
        }
        let start = self.changes.iter().position(|c| c.version == from + 1)?;
        let logged = &self.changes[start..];
        let contiguous = logged.windows(2).all(|w| w[1].version == w[0].version + 1)
            && logged.last().map(|c| c.version) == Some(self.version);
        contiguous.then_some(logged)
    }
}

/// A layer's legs split for the lattice pass: the links between
/// neighbouring cells, and the other legs as segments.
#[derive(Debug, Default)]
struct Linked {
    far: Vec<SegmentInstance>,
    links: Vec<(CellId, u8)>,
}

impl Linked {
    /// Adds the closed `tour` drawn in `color` (its sortie's `shade`).
    fn add(&mut self, grid: &Grid, sink: CellId, tour: &[CellId], color: Rgba8, shade: u8) {
        let n = tour.len();
        let mut bits = vec![0u8; n];
        for k in 0..n {
            let (a, b) = (tour[k], tour[(k + 1) % n]);
            if let Some(d) = link_direction(grid, sink, a, b) {
                bits[k] |= 1 << d;
                bits[(k + 1) % n] |= 1 << ((d + 3) % 6);
            } else {
                let mut from = grid.point(a);
                for p in grid.leg_bends(a, b).into_iter().chain([grid.point(b)]) {
                    self.far.push(segment(from, p, color, TOUR_WIDTH_PT, NO_ARROW));
                    from = p;
                }
            }
        }
        for (k, &c) in tour.iter().enumerate() {
            if bits[k] != 0 {
                self.links.push((c, bits[k] | (shade << LINK_DIRECTIONS)));
            }
        }
    }

    /// Sorts the links by cell, one entry per cell (a cell visited twice
    /// keeps the union of its links).
    fn finish(mut self) -> Linked {
        self.links.sort_unstable_by_key(|&(c, _)| c);
        self.links.dedup_by(|later, kept| {
            let same = later.0 == kept.0;
            if same {
                kept.1 |= later.1;
            }
            same
        });
        self
    }
}

/// The direction (bit of [`LINK_DIRECTIONS`]) of the straight leg from `a`
/// to its neighbour `b`, flown over both centres; `None` for any other leg
/// (or one that touches the sink, whose legs are drawn as segments).
fn link_direction(grid: &Grid, sink: CellId, a: CellId, b: CellId) -> Option<u32> {
    // A points mission has no lattice: its legs are segments.
    if grid.is_points() || a == sink || b == sink || a as usize >= grid.len() || b as usize >= grid.len() {
        return None;
    }
    let (pa, pb) = (grid.lattice_pos(a), grid.lattice_pos(b));
    let d = hexfleet_core::grid::LatticePos::NEIGHBOUR_OFFSETS
        .iter()
        .position(|&o| o == (pb.hx - pa.hx, pb.row - pa.row))?;
    let straight =
        grid.point(a) == grid.centre(a) && grid.point(b) == grid.centre(b) && grid.leg_bends(a, b).is_empty();
    straight.then_some(d as u32)
}

/// Arrow size of a tour segment that is never drawn with an arrow head.
const NO_ARROW: f32 = -1.0;

/// The tour layer of `uav`: its sorties when it has them (each closed at
/// the sink, in alternating shades), else its tour; legs follow the flown
/// path around no-fly zones. With `links` (a scene with a lattice), also
/// its links for the lattice pass.
fn tour_layer(input: &SceneInput<'_>, uav: usize, links: bool, version: u64) -> TourLayer {
    let routed = input.grid.filter(|g| g.area().is_some());
    let drawn: Vec<(Rgba8, u8, &Vec<CellId>)> = match input.sorties.get(uav) {
        Some(list) => list.iter().enumerate().map(|(k, s)| (palette::sortie_color(uav, k), (k % 3) as u8, s)).collect(),
        None => input.tours.get(uav).map(|t| vec![(palette::tour_color(uav), 0, t)]).unwrap_or_default(),
    };
    let mut paths = Vec::with_capacity(drawn.len());
    let mut linked = Linked::default();
    for (color, shade, tour) in drawn {
        // A depot outside the area (every base of a points mission) has an id past the cells.
        let ids = input.grid.map_or(input.centres.len(), Grid::id_count);
        if tour.len() < 2 || tour.iter().any(|&c| c as usize >= ids) {
            continue;
        }
        if let (true, Some(grid)) = (links, input.grid) {
            linked.add(grid, input.sink, tour, color, shade);
        }
        let path = match routed {
            Some(grid) => {
                let mut path = Vec::with_capacity(tour.len() + 1);
                for k in 0..tour.len() {
                    path.push((grid.point(tour[k]), true));
                    path.extend(grid.leg_bends(tour[k], tour[(k + 1) % tour.len()]).into_iter().map(|b| (b, false)));
                }
                path
            }
            None => tour
                .iter()
                .map(|&c| (input.grid.map_or_else(|| input.centres[c as usize], |g| g.point(c)), true))
                .collect(),
        };
        paths.push((color, path));
    }
    TourLayer::build(&paths, linked.finish(), version)
}

/// Pushes the edges of `rings` (closed) as segments.
fn push_rings(segments: &mut Vec<SegmentInstance>, rings: &Rings, color: Rgba8, width_pt: f32) {
    for ring in rings {
        for w in ring.windows(2) {
            segments.push(SegmentInstance {
                a_m: [w[0][0] as f32, w[0][1] as f32],
                b_m: [w[1][0] as f32, w[1][1] as f32],
                color,
                width_pt,
                arrow_pt: 0.0,
                pad: 0.0,
            });
        }
    }
}

/// Diagonal hatching of the polygon `rings` (even-odd rule), lines
/// `spacing_m` apart: each line along `x + y = c` is cut where it crosses
/// the rings.
pub fn hatch(rings: &Rings, spacing_m: f64) -> Vec<(DVec2, DVec2)> {
    // In the frame u = (x + y)/√2, v = (y − x)/√2, hatch lines are u = const.
    let to = |p: &[f64; 2]| DVec2::new(p[0] + p[1], p[1] - p[0]) / 2f64.sqrt();
    let from = |q: DVec2| DVec2::new(q.x - q.y, q.x + q.y) / 2f64.sqrt();
    let edges: Vec<(DVec2, DVec2)> = rings.iter().flat_map(|r| r.windows(2).map(|w| (to(&w[0]), to(&w[1])))).collect();
    let (lo, hi) = edges.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (a, _)| (lo.min(a.x), hi.max(a.x)));
    let mut out = Vec::new();
    if !lo.is_finite() || (hi - lo) / spacing_m > 10_000.0 {
        return out;
    }
    let mut u = (lo / spacing_m).ceil() * spacing_m;
    let mut crossings = Vec::new();
    while u <= hi {
        crossings.clear();
        for &(a, b) in &edges {
            if (a.x <= u) != (b.x <= u) {
                crossings.push(a.y + (u - a.x) * (b.y - a.y) / (b.x - a.x));
            }
        }
        crossings.sort_by(f64::total_cmp);
        for pair in crossings.chunks_exact(2) {
            out.push((from(DVec2::new(u, pair[0])), from(DVec2::new(u, pair[1]))));
        }
        u += spacing_m;
    }
    out
}

/// The map's view: which world point sits at the viewport's centre and how
/// many points a metre spans.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct MapView {
    /// World point (metres) at the centre of the viewport.
    #[serde(alias = "center_m")] // the name settings files of 0.1 used
    pub centre_m: DVec2,
    /// Zoom: points per metre.
    pub points_per_m: f64,
    /// Rotation of the map on screen, radians counter-clockwise: 0 shows the
    /// area's x axis to the right; minus the heading shows north up.
    #[serde(default)]
    pub rotation_rad: f64,
}

impl Default for MapView {
    fn default() -> MapView {
        MapView { centre_m: DVec2::new(150.0, 150.0), points_per_m: 2.0, rotation_rad: 0.0 }
    }
}

impl MapView {
    /// The view that shows the rectangle `min_m`..`max_m` with a margin in a viewport of `size_pt`.
    pub fn fit(min_m: DVec2, max_m: DVec2, size_pt: DVec2) -> MapView {
        let margin = 0.94;
        let extent = (max_m - min_m).max(DVec2::splat(1e-9));
        let zoom = (size_pt.x / extent.x).min(size_pt.y / extent.y) * margin;
        MapView { centre_m: (min_m + max_m) / 2.0, points_per_m: zoom.max(1e-9), rotation_rad: 0.0 }
    }

    /// The view that shows the whole area and every hexagon of `grid`.
    pub fn fit_grid(grid: &hexfleet_core::Grid, size_pt: DVec2) -> MapView {
        MapView::fit_grid_turned(grid, size_pt, 0.0)
    }

    /// [`MapView::fit_grid`] for a view turned by `rotation_rad`.
    pub fn fit_grid_turned(grid: &hexfleet_core::Grid, size_pt: DVec2, rotation_rad: f64) -> MapView {
        let turn = DVec2::from_angle(rotation_rad);
        let spec = grid.spec();
        let mut min = DVec2::splat(f64::INFINITY);
        let mut max = DVec2::splat(f64::NEG_INFINITY);
        let mut add = |p: DVec2| {
            let q = turn.rotate(p);
            min = min.min(q);
            max = max.max(q);
        };
        if let Some(area) = grid.area() {
            // A polygon area: its rings and zones (legs fly around zones that
            // reach beyond the boundary), not the origin.
            let local = area.local();
            for &[x, y] in local.boundary_m.iter().chain(&local.no_fly_m).flatten().flatten() {
                add(DVec2::new(x, y));
            }
        } else if grid.is_points() {
            // Every point and base, wherever the local frame's origin is.
            for id in 0..grid.id_count() as CellId {
                add(grid.point(id));
            }
        } else {
            for corner in [DVec2::ZERO, DVec2::new(spec.length_m, 0.0), DVec2::new(0.0, spec.width_m)] {
                add(corner);
            }
            add(DVec2::new(spec.length_m, spec.width_m));
        }
        let half = if rotation_rad == 0.0 {
            DVec2::new(grid.spacing_m() / 2.0, grid.radius_m())
        } else {
            DVec2::splat(grid.radius_m())
        };
        // Along a row the turned centres move linearly: its ends are its extremes.
        for cells in row_ranges(grid) {
            for c in [cells.start, cells.end - 1] {
                let q = turn.rotate(grid.centre(c));
                min = min.min(q - half);
                max = max.max(q + half);
            }
        }
        // The bases outside the area, with room for their names.
        for (_, p) in grid.depots() {
            let q = turn.rotate(p);
            let room = DVec2::new(8.0, 3.0) * grid.radius_m();
            min = min.min(q - room);
            max = max.max(q + room);
        }
        let mut view = MapView::fit(min, max, size_pt);
        view.centre_m = DVec2::new(turn.x, -turn.y).rotate(view.centre_m);
        view.rotation_rad = rotation_rad;
        view
    }

    /// The screen rotation as a unit vector (cos, sin).
    fn turn(&self) -> DVec2 {
        let (s, c) = self.rotation_rad.sin_cos();
        DVec2::new(c, s)
    }

    /// Point offset from the viewport's centre (y down) of world point `p`.
    pub fn screen_from_world(&self, p: DVec2) -> DVec2 {
        let d = self.turn().rotate(p - self.centre_m) * self.points_per_m;
        DVec2::new(d.x, -d.y)
    }

    /// The world vector (metres) a screen offset of `offset_pt` (y down) spans.
    fn world_vector(&self, offset_pt: DVec2) -> DVec2 {
        let t = self.turn();
        DVec2::new(t.x, -t.y).rotate(DVec2::new(offset_pt.x, -offset_pt.y)) / self.points_per_m
    }

    /// World point of a point offset from the viewport's centre (y down).
    pub fn world_from_screen(&self, offset_pt: DVec2) -> DVec2 {
        self.centre_m + self.world_vector(offset_pt)
    }

    /// Zooms by `factor` keeping the world point under `offset_pt` in place.
    pub fn zoom_around(&mut self, offset_pt: DVec2, factor: f64) {
        let anchor = self.world_from_screen(offset_pt);
        self.points_per_m = (self.points_per_m * factor).clamp(1e-6, 1e4);
        self.centre_m = anchor - self.world_vector(offset_pt);
    }

    /// Moves the view by a drag of `delta_pt` (the content follows the pointer).
    pub fn pan(&mut self, delta_pt: DVec2) {
        self.centre_m -= self.world_vector(delta_pt);
    }

    /// The GPU uniform for a viewport of `size_pt` points at `pixels_per_point`.
    ///
    /// Cells are drawn with a thin gap between them once they are at least
    /// 8 points across; below 4 points the gap fades out, so far views show
    /// solid regions instead of moiré.
    pub fn uniform(&self, size_pt: DVec2, pixels_per_point: f32, hex_radius_m: f32) -> ViewUniform {
        self.uniform_with(size_pt, pixels_per_point, hex_radius_m, 1.0)
    }

    /// [`MapView::uniform`] with cells drawn at `cell_alpha` opacity (below 1
    /// over a map background, so the map shows through).
    pub fn uniform_with(
        &self,
        size_pt: DVec2,
        pixels_per_point: f32,
        hex_radius_m: f32,
        cell_alpha: f32,
    ) -> ViewUniform {
        let sx = (2.0 * self.points_per_m / size_pt.x.max(1e-9)) as f32;
        let sy = (2.0 * self.points_per_m / size_pt.y.max(1e-9)) as f32;
        let radius_pt = f64::from(hex_radius_m) * self.points_per_m;
        let fade = ((radius_pt - 4.0) / 4.0).clamp(0.0, 1.0);
        let turned_centre = self.turn().rotate(self.centre_m);
        ViewUniform {
            clip_per_m: [sx, sy],
            clip_offset: [-(turned_centre.x as f32) * sx, -(turned_centre.y as f32) * sy],
            viewport_px: [(size_pt.x as f32) * pixels_per_point, (size_pt.y as f32) * pixels_per_point],
            hex_radius_m,
            pixels_per_point,
            gap_m: (fade * GAP_PT / self.points_per_m) as f32,
            cell_mode: u32::from(radius_pt * f64::from(pixels_per_point) < BRICK_BELOW_PX),
            rotation: [self.rotation_rad.cos() as f32, self.rotation_rad.sin() as f32],
            cell_alpha,
            tour_links: 0,
            tour_width_pt: TOUR_WIDTH_PT,
            pad: 0.0,
        }
    }
}

/// The view uniform of `map.wgsl`.
#[repr(C)]
#[derive(Debug, Clone, Copy, PartialEq, Pod, Zeroable)]
pub struct ViewUniform {
    /// Clip units per metre.
    pub clip_per_m: [f32; 2],
    /// Clip position of the world origin.
    pub clip_offset: [f32; 2],
    /// Viewport size in physical pixels.
    pub viewport_px: [f32; 2],
    /// Hexagon circumradius in metres.
    pub hex_radius_m: f32,
    /// Physical pixels per point.
    pub pixels_per_point: f32,
    /// Gap between neighbouring cells in metres.
    pub gap_m: f32,
    /// 0: hexagons; 1: cells so small on screen that they are drawn as bricks.
    pub cell_mode: u32,
    /// The view's rotation: cosine and sine.
    pub rotation: [f32; 2],
    /// Opacity of the cells (not of the markers).
    pub cell_alpha: f32,
    /// 1 when the lattice pass draws the tours' legs between neighbouring
    /// cells (far views of a lattice scene; the renderer sets it).
    pub tour_links: u32,
    /// Tour line width in points.
    pub tour_width_pt: f32,
    /// Padding to 64 bytes.
    pub pad: f32,
}

impl ViewUniform {
    /// Vertices per cell instance for this view (a hexagon fan or a brick).
    pub fn cell_vertices(&self) -> u32 {
        if self.cell_mode == 1 { 6 } else { 12 }
    }

    /// Vertices per segment instance: with arrow heads only when legs of
    /// about one cell are long enough on screen to show them.
    pub fn segment_vertices(&self) -> u32 {
        if self.leg_px() > ARROW_PT * self.pixels_per_point * 2.5 { 9 } else { 6 }
    }

    /// Pixels between the centres of neighbouring cells in this view.
    pub fn leg_px(&self) -> f32 {
        3f32.sqrt() * self.hex_radius_m * self.clip_per_m[0] * self.viewport_px[0] / 2.0
    }
}
const _: () = assert!(std::mem::size_of::<ViewUniform>() == 64);

#[cfg(test)]
mod tests {
    use super::*;

    /// A scene with its per-version bookkeeping taken out, to compare content.
    fn content(scene: &Scene) -> (Vec<CellInstance>, Option<CellLattice>, Vec<SegmentInstance>, Vec<TourLayer>) {
        (
            scene.cells.clone(),
            scene.lattice.clone(),
            scene.segments.clone(),
            scene.tours.iter().map(|t| TourLayer { version: 0, ..TourLayer::clone(t) }).collect(),
        )
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(24))]

        /// After every update of a random run (owners changing, tours
        /// growing, changing, appearing and going), the scene updated in
        /// place equals a scene built whole from the same state, for both
        /// cell modes, on a rectangle and on a polygon area with a zone.
        #[test]
        fn the_updated_scene_equals_a_full_rebuild(
            seed in 0u64..u64::MAX,
            lattice in proptest::bool::ANY,
            polygon in proptest::bool::ANY,
        ) {
            let grid = if polygon {
                let read = |name: &str| {
                    let path = format!("{}/assets/examples/{name}", env!("CARGO_MANIFEST_DIR"));
                    let bytes = std::fs::read(path).expect("example file");
                    hexfleet_core::area::file::read_polygons(name, &bytes).expect("example polygons")
                };
                let area = hexfleet_core::area::AreaSpec::from_polygons(&read("field.geojson"), &read("no-fly.geojson"), 10.0);
                let mut scenario = hexfleet_core::Scenario::polygon(area).expect("example scenario");
                scenario.radius_m = 40.0;
                std::sync::Arc::unwrap_or_clone(scenario.prepare().expect("example grid").grid)
            } else {
                Grid::new(&hexfleet_core::GridSpec {
                    length_m: 400.0,
                    width_m: 300.0,
                    radius_m: 20.0,
                    layout: hexfleet_core::grid::Layout::Paper,
                })
                .expect("grid")
            };
            let mode = if lattice { CellMode::Lattice } else { CellMode::Instanced };
            let n = grid.len() as u32;
            let uavs = 4usize;
            let sink = grid.default_sink();
            let starts: Vec<CellId> = (0..n).filter(|&c| c != sink).take(uavs).collect();
            let mut owner: Vec<Option<UavId>> = vec![None; n as usize];
            let mut tours: Vec<Vec<CellId>> = Vec::new();
            let mut rng = seed | 1;
            let mut next = move |m: u64| {
                rng ^= rng << 13;
                rng ^= rng >> 7;
                rng ^= rng << 17;
                rng % m.max(1)
            };
            let spec = grid.spec();
            let make = |owner: &[Option<UavId>], tours: &[Vec<CellId>], version: u64| {
                Scene::build_with(&SceneInput {
                    centres: grid.centres(),
                    owner,
                    sink,
                    starts: &starts,
                    tours,
                    sorties: &[],
                    area_m: DVec2::new(spec.length_m, spec.width_m),
                    radius_m: spec.radius_m,
                    grid: Some(&grid),
                }, version, mode)
            };
            let mut scene = make(&owner, &tours, 1);
            for version in 2..14u64 {
                let mut cells: Vec<CellId> = (0..next(40)).map(|_| next(u64::from(n)) as CellId).collect();
                for &c in &cells {
                    owner[c as usize] = if next(5) == 0 { None } else { Some(next(uavs as u64) as UavId) };
                }
                let mut changed = Vec::new();
                match next(4) {
                    0 if tours.len() < uavs => {
                        tours.push(vec![sink]);
                    }
                    1 if !tours.is_empty() => {
                        tours.pop();
                    }
                    _ if !tours.is_empty() => {
                        // Cut or turned round in part (links go), then mostly
                        // steps to a neighbour (links come), some jumps.
                        let u = next(tours.len() as u64) as usize;
                        let len = tours[u].len() as u64;
                        match next(3) {
                            0 => tours[u].truncate(1 + next(len) as usize),
                            1 => {
                                let (i, j) = (next(len) as usize, next(len) as usize);
                                tours[u][i.min(j)..=i.max(j)].reverse();
                            }
                            _ => {}
                        }
                        for _ in 0..next(30) {
                            let last = tours[u].last().copied().unwrap_or(sink);
                            let near: Vec<CellId> = grid.neighbours(last).collect();
                            let cell = if next(4) == 0 || near.is_empty() {
                                next(u64::from(n)) as CellId
                            } else {
                                near[next(near.len() as u64) as usize]
                            };
                            tours[u].push(cell);
                            if next(3) == 0 {
                                owner[cell as usize] = Some(u as UavId);
                                cells.push(cell);
                            }
                        }
                        changed.push(u);
                    }
                    _ => {}
                }
                let input = SceneInput {
                    centres: grid.centres(),
                    owner: &owner,
                    sink,
                    starts: &starts,
                    tours: &tours,
                    sorties: &[],
                    area_m: DVec2::new(spec.length_m, spec.width_m),
                    radius_m: spec.radius_m,
                    grid: Some(&grid),
                };
                scene.update(&input, SceneDelta { cells: &cells, tours: &changed }, version);
                let whole = make(&owner, &tours, version);
                proptest::prop_assert_eq!(content(&scene), content(&whole), "after version {}", version);
                proptest::prop_assert!(scene.changes_since(version - 1).is_some());
            }
        }
    }

    #[test]
    fn zooming_keeps_the_point_under_the_cursor() {
        let mut view = MapView { centre_m: DVec2::new(100.0, 50.0), points_per_m: 2.0, rotation_rad: 0.0 };
        let cursor = DVec2::new(37.0, -12.0);
        let before = view.world_from_screen(cursor);
        view.zoom_around(cursor, 1.7);
        let after = view.world_from_screen(cursor);
        assert!((before - after).length() < 1e-9);
        assert!((view.screen_from_world(before) - cursor).length() < 1e-9);
    }

    #[test]
    fn a_turned_view_maps_screen_and_world_both_ways() {
        let mut view = MapView { centre_m: DVec2::new(100.0, 50.0), points_per_m: 2.0, rotation_rad: 0.5 };
        let p = DVec2::new(130.0, 20.0);
        let s = view.screen_from_world(p);
        assert!((view.world_from_screen(s) - p).length() < 1e-9);
        // A quarter turn: world +x points up on screen (y down).
        view.rotation_rad = std::f64::consts::FRAC_PI_2;
        let up = view.screen_from_world(view.centre_m + DVec2::X);
        assert!((up - DVec2::new(0.0, -2.0)).length() < 1e-9, "{up:?}");
        // Panning follows the pointer whatever the rotation.
        let before = view.screen_from_world(p);
        view.pan(DVec2::new(7.0, -3.0));
        assert!((view.screen_from_world(p) - before - DVec2::new(7.0, -3.0)).length() < 1e-9);
        // The uniform agrees with screen_from_world.
        let size = DVec2::new(400.0, 300.0);
        let u = view.uniform(size, 1.0, 5.0);
        let (c, s) = (f64::from(u.rotation[0]), f64::from(u.rotation[1]));
        let turned = DVec2::new(c * p.x - s * p.y, s * p.x + c * p.y);
        let clip = turned * DVec2::new(f64::from(u.clip_per_m[0]), f64::from(u.clip_per_m[1]))
            + DVec2::new(f64::from(u.clip_offset[0]), f64::from(u.clip_offset[1]));
        let screen = view.screen_from_world(p);
        let expect = DVec2::new(screen.x / (size.x / 2.0), -screen.y / (size.y / 2.0));
        assert!((clip - expect).length() < 1e-4, "{clip:?} vs {expect:?}");
    }

    #[test]
    fn fit_shows_the_whole_area() {
        let view = MapView::fit(DVec2::ZERO, DVec2::new(300.0, 200.0), DVec2::new(600.0, 600.0));
        for corner in [DVec2::ZERO, DVec2::new(300.0, 200.0)] {
            let s = view.screen_from_world(corner);
            assert!(s.x.abs() <= 300.0 && s.y.abs() <= 300.0, "{s:?}");
        }
    }
}
