//! What the map draws, as GPU instance data: one instance per cell (plus
//! markers) and one per line segment. Built on the CPU from a (partial) plan,
//! only when the plan changes.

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

/// Instance data of the whole map.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Scene {
    /// Changes whenever the content changes, so uploads happen only then.
    pub version: u64,
    /// Cell radius in metres.
    pub hex_radius_m: f32,
    /// Cells, then markers.
    pub cells: Vec<CellInstance>,
    /// The area outline, then tour segments.
    pub segments: Vec<SegmentInstance>,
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

    /// Builds the instances of `input`, tagged with `version`.
    ///
    /// O(cells + tour legs).
    pub fn build(input: &SceneInput<'_>, version: u64) -> Scene {
        let mut cells = Vec::with_capacity(input.centres.len() + input.starts.len() + 1);
        for (id, c) in input.centres.iter().enumerate() {
            let color = if id == input.sink as usize {
                palette::SINK
            } else {
                input.owner.get(id).copied().flatten().map_or(palette::UNASSIGNED, |u| palette::uav_color(u as usize))
            };
            cells.push(CellInstance { centre_m: point(*c), scale: CELL_SCALE, color });
        }
        for &s in input.starts {
            if let Some(c) = input.centres.get(s as usize) {
                cells.push(CellInstance { centre_m: point(*c), scale: START_MARK_SCALE, color: palette::START_MARK });
            }
        }
        if let Some(c) = input.centres.get(input.sink as usize) {
            cells.push(CellInstance { centre_m: point(*c), scale: SINK_MARK_SCALE, color: palette::SINK_MARK });
        }

        let legs: usize =
            input.tours.iter().map(Vec::len).sum::<usize>() + input.sorties.iter().map(Vec::len).sum::<usize>();
        let mut segments = Vec::with_capacity(4 + legs);
        let line = |a: DVec2, b: DVec2, color: Rgba8, width_pt: f32, arrow_pt: f32| SegmentInstance {
            a_m: point(a),
            b_m: point(b),
            color,
            width_pt,
            arrow_pt,
            pad: 0.0,
        };
        match input.grid.and_then(Grid::area) {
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
        let routed = input.grid.filter(|g| g.area().is_some());
        let drawn: Vec<(usize, Rgba8, &Vec<CellId>)> = input
            .tours
            .iter()
            .enumerate()
            .flat_map(|(uav, tour)| match input.sorties.get(uav) {
                Some(list) => {
                    list.iter().enumerate().map(|(k, s)| (uav, palette::sortie_color(uav, k), s)).collect::<Vec<_>>()
                }
                None => vec![(uav, palette::tour_color(uav), tour)],
            })
            .collect();
        for (_, color, tour) in drawn {
            let n = tour.len();
            if n < 2 {
                continue;
            }
            for k in 0..n {
                let (a, b) = (tour[k], tour[(k + 1) % n]);
                let (Some(pa), Some(pb)) = (input.centres.get(a as usize), input.centres.get(b as usize)) else {
                    continue;
                };
                match routed {
                    Some(grid) => {
                        let mut from = grid.point(a);
                        for bend in grid.leg_bends(a, b) {
                            segments.push(line(from, bend, color, TOUR_WIDTH_PT, 0.0));
                            from = bend;
                        }
                        segments.push(line(from, grid.point(b), color, TOUR_WIDTH_PT, ARROW_PT));
                    }
                    None => segments.push(line(*pa, *pb, color, TOUR_WIDTH_PT, ARROW_PT)),
                }
            }
        }
        Scene { version, hex_radius_m: input.radius_m as f32, cells, segments }
    }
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
        for c in grid.centres() {
            let q = turn.rotate(*c);
            min = min.min(q - half);
            max = max.max(q + half);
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
            pad: [0.0; 3],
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
    /// Padding to 64 bytes.
    pub pad: [f32; 3],
}

impl ViewUniform {
    /// Vertices per cell instance for this view (a hexagon fan or a brick).
    pub fn cell_vertices(&self) -> u32 {
        if self.cell_mode == 1 { 6 } else { 12 }
    }

    /// Vertices per segment instance: with arrow heads only when legs of
    /// about one cell are long enough on screen to show them.
    pub fn segment_vertices(&self) -> u32 {
        let leg_px = 3f32.sqrt() * self.hex_radius_m * self.clip_per_m[0] * self.viewport_px[0] / 2.0;
        if leg_px > ARROW_PT * self.pixels_per_point * 2.5 { 9 } else { 6 }
    }
}
const _: () = assert!(std::mem::size_of::<ViewUniform>() == 64);

#[cfg(test)]
mod tests {
    use super::*;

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
