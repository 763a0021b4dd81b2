//! Places tiles in the plan's local frame and draws them as textured egui
//! meshes, under the map's cells.
//!
//! A tile's square in Web Mercator is not a square in the plan's frame (an
//! azimuthal equidistant frame at the area's corner, turned by its heading),
//! so each tile is drawn as a grid of small quads whose corners are exact:
//! tile coordinates → latitude and longitude → local metres
//! (`GeoFrame::to_local`) → screen. Those corners are cached per tile until
//! the plan's origin or heading changes. While a tile loads, the part of a
//! coarser tile that covers it is drawn instead.

use std::collections::HashMap;

use glam::DVec2;
use hexfleet_core::geo::{GeoFrame, LatLon};
use hexfleet_core::mission::Mission;
use hexfleet_core::tiles::{self, TileKey};

use super::TileStore;
use crate::render::scene::MapView;

/// Coarsest zoom level drawn: coarser tiles span continents, far beyond
/// where a plan's local frame means anything.
pub const MIN_ZOOM: u8 = 3;
/// Most tiles drawn at once in a view of up to 1280 × 800 pixels (the zoom
/// level coarsens beyond it); larger pictures may take more, up to
/// [`MAX_VISIBLE_LARGE`].
pub const MAX_VISIBLE: usize = 80;
/// Most tiles of any view: at most half of what the store keeps in memory,
/// so the screen and a picture being made fit together.
pub const MAX_VISIBLE_LARGE: usize = 144;
const _: () = assert!(2 * MAX_VISIBLE_LARGE <= super::MEMORY_TILES);

/// `lon_deg` moved by whole turns to within half a turn of `around_deg`
/// (so views across the antimeridian have one continuous longitude range).
pub fn unwrap_lon(lon_deg: f64, around_deg: f64) -> f64 {
    around_deg + (lon_deg - around_deg + 180.0).rem_euclid(360.0) - 180.0
}

/// Most tiles a view of `size_px` pixels draws.
pub fn max_visible(size_px: DVec2) -> usize {
    let share = size_px.x * size_px.y / (1280.0 * 800.0);
    ((MAX_VISIBLE as f64 * share) as usize).clamp(MAX_VISIBLE, MAX_VISIBLE_LARGE)
}
/// No tiles where the view's centre is farther than this from the plan's
/// origin (metres).
const MAX_REACH_M: f64 = 2_000_000.0;
/// Coarser levels tried while a tile loads.
const FALLBACK_LEVELS: u8 = 6;

/// The tiles a view shows: their zoom level and keys, nearest the centre first.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Visible {
    /// The zoom level.
    pub zoom: u8,
    /// The tiles.
    pub keys: Vec<TileKey>,
}

/// Where a view of `size_pt` points at `pixels_per_point` lies in tiles.
pub fn visible_tiles(view: &MapView, size_pt: DVec2, pixels_per_point: f32, frame: &GeoFrame, max_zoom: u8) -> Visible {
    if view.centre_m.length() > MAX_REACH_M || size_pt.min_element() <= 0.0 {
        return Visible::default();
    }
    let centre = frame.to_wgs84(view.centre_m);
    let metres_per_px = 1.0 / (view.points_per_m * f64::from(pixels_per_point));
    let mut zoom = tiles::zoom_for(centre.lat_deg, metres_per_px, max_zoom);
    if zoom < MIN_ZOOM {
        return Visible::default();
    }
    let cap = max_visible(size_pt * f64::from(pixels_per_point)) as f64;
    let half = size_pt / 2.0;
    let samples: Vec<LatLon> = [-1.0, 0.0, 1.0]
        .into_iter()
        .flat_map(|sx| [-1.0, 0.0, 1.0].map(|sy| DVec2::new(sx * half.x, sy * half.y)))
        .map(|offset| frame.to_wgs84(view.world_from_screen(offset)))
        .map(|at| LatLon { lon_deg: unwrap_lon(at.lon_deg, centre.lon_deg), ..at })
        .collect();
    loop {
        let n = f64::from(TileKey::tiles_per_side(zoom));
        let mut min = DVec2::splat(f64::INFINITY);
        let mut max = DVec2::splat(f64::NEG_INFINITY);
        for &at in &samples {
            let t = tiles::tile_of(at, zoom);
            min = min.min(t);
            max = max.max(t);
        }
        // Columns wrap around the antimeridian (at most once round); rows stop at the poles.
        let lo = DVec2::new(min.x.floor(), min.y.floor().clamp(0.0, n - 1.0));
        let hi = DVec2::new(max.x.floor().min(min.x.floor() + n - 1.0), max.y.floor().clamp(0.0, n - 1.0));
        let count = (hi.x - lo.x + 1.0) * (hi.y - lo.y + 1.0);
        if count > cap && zoom > MIN_ZOOM {
            zoom -= 1;
            continue;
        }
        if count > cap {
            return Visible::default();
        }
        let centre_tile = tiles::tile_of(centre, zoom);
        let mut placed: Vec<(f64, TileKey)> = (lo.y as i64..=hi.y as i64)
            .flat_map(|y| (lo.x as i64..=hi.x as i64).map(move |x| (x, y)))
            .map(|(x, y)| {
                let distance = (DVec2::new(x as f64, y as f64) + 0.5).distance_squared(centre_tile);
                let key = TileKey { z: zoom, x: x.rem_euclid(n as i64) as u32, y: y as u32 };
                (distance, key)
            })
            .collect();
        placed.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        return Visible { zoom, keys: placed.into_iter().map(|(_, k)| k).collect() };
    }
}

/// The parents of those of `keys` that failed (a server without their
/// level, say): asked for so they stand in.
pub fn parents_of_failed(keys: &[TileKey], store: &TileStore) -> Vec<TileKey> {
    let mut parents: Vec<TileKey> =
        keys.iter().filter(|&&k| store.is_failed(k)).filter_map(|k| Some(k.ancestor(1)?.0)).collect();
    parents.sort_unstable();
    parents.dedup();
    parents
}

/// Quads per tile side: more for coarse tiles, which bend more in the frame.
fn subdivisions(zoom: u8) -> u32 {
    if zoom >= 12 { 4 } else { 8 }
}

/// The textures of the tiles, per egui context, and the tiles' corners.
#[derive(Default)]
pub struct TileLayer {
    /// Corners of each tile in local metres, row by row.
    corners: HashMap<TileKey, Vec<DVec2>>,
    /// The frame the corners are in: origin latitude, longitude and heading bits.
    frame_of_corners: Option<[u64; 3]>,
    textures: HashMap<TileKey, egui::TextureHandle>,
}

/// What a draw showed.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Drawn {
    /// The zoom level drawn.
    pub zoom: u8,
    /// Tiles drawn at their own level.
    pub exact: usize,
    /// Tiles drawn from a coarser one while they load.
    pub coarser: usize,
    /// Tiles not drawn at all yet.
    pub missing: usize,
}

impl TileLayer {
    fn corners_of(&mut self, key: TileKey, frame: &GeoFrame) -> &[DVec2] {
        self.corners.entry(key).or_insert_with(|| {
            let n = subdivisions(key.z);
            let mut out = Vec::with_capacity(((n + 1) * (n + 1)) as usize);
            for j in 0..=n {
                for i in 0..=n {
                    let t = DVec2::new(f64::from(key.x), f64::from(key.y))
                        + DVec2::new(f64::from(i), f64::from(j)) / f64::from(n);
                    out.push(frame.to_local(tiles::lat_lon_of(t, key.z)));
                }
            }
            out
        })
    }

    fn texture(&mut self, ctx: &egui::Context, store: &mut TileStore, key: TileKey) -> Option<egui::TextureId> {
        if let Some(handle) = self.textures.get(&key) {
            if store.is_ready(key) {
                store.image(key);
                return Some(handle.id());
            }
            self.textures.remove(&key);
        }
        let image = store.image(key)?;
        let handle = ctx.load_texture(format!("tile {key}"), (*image).clone(), egui::TextureOptions::LINEAR);
        let id = handle.id();
        self.textures.insert(key, handle);
        Some(id)
    }

    /// Draws the tiles under `view` in `rect` (asking `store` for the missing
    /// ones), `opacity` from 0 to 1.
    pub fn paint(
        &mut self,
        painter: &egui::Painter,
        rect: egui::Rect,
        view: &MapView,
        mission: &Mission,
        store: &mut TileStore,
    ) -> Drawn {
        let frame_bits = [mission.origin_lat_deg, mission.origin_lon_deg, mission.heading_deg].map(f64::to_bits);
        if self.frame_of_corners != Some(frame_bits) || self.corners.len() > 4 * super::MEMORY_TILES {
            self.corners.clear();
            self.frame_of_corners = Some(frame_bits);
        }
        self.textures.retain(|key, _| store.is_ready(*key));
        let frame = GeoFrame::new(mission);
        let size = DVec2::new(f64::from(rect.width()), f64::from(rect.height()));
        let ppp = painter.ctx().pixels_per_point();
        let visible = visible_tiles(view, size, ppp, &frame, store.source().max_zoom);
        store.request(&visible.keys);
        store.request(&parents_of_failed(&visible.keys, store));
        let mut drawn = Drawn { zoom: visible.zoom, ..Drawn::default() };
        // Coarsest first, so finer tiles cover the stand-ins of their neighbours.
        let mut quads: Vec<(u8, TileKey, egui::TextureId, DVec2, f64)> = Vec::new();
        for &key in &visible.keys {
            let found = (0..=FALLBACK_LEVELS.min(key.z)).find_map(|levels| {
                let (source, offset, scale) = key.ancestor(levels)?;
                let texture = self.texture(painter.ctx(), store, source)?;
                Some((levels, texture, offset, scale))
            });
            match found {
                Some((0, texture, offset, scale)) => {
                    drawn.exact += 1;
                    quads.push((0, key, texture, offset, scale));
                }
                Some((levels, texture, offset, scale)) => {
                    drawn.coarser += 1;
                    quads.push((levels, key, texture, offset, scale));
                }
                None => drawn.missing += 1,
            }
        }
        quads.sort_by_key(|q| std::cmp::Reverse(q.0));
        for (_, key, texture, offset, scale) in quads {
            let n = subdivisions(key.z);
            let corners = self.corners_of(key, &frame);
            let mut mesh = egui::Mesh::with_texture(texture);
            for (index, &p) in corners.iter().enumerate() {
                let (i, j) = (index as u32 % (n + 1), index as u32 / (n + 1));
                let s = view.screen_from_world(p);
                let uv = offset + DVec2::new(f64::from(i), f64::from(j)) / f64::from(n) * scale;
                mesh.vertices.push(egui::epaint::Vertex {
                    pos: rect.center() + egui::vec2(s.x as f32, s.y as f32),
                    uv: egui::pos2(uv.x as f32, uv.y as f32),
                    color: egui::Color32::WHITE,
                });
            }
            for j in 0..n {
                for i in 0..n {
                    let a = j * (n + 1) + i;
                    let (b, c, d) = (a + 1, a + n + 1, a + n + 2);
                    mesh.add_triangle(a, b, d);
                    mesh.add_triangle(a, d, c);
                }
            }
            painter.add(egui::Shape::mesh(mesh));
        }
        drawn
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_view_across_the_antimeridian_takes_the_tiles_on_both_sides() {
        // A plan on Taveuni (Fiji), on the 180th meridian.
        let mission = Mission { origin_lat_deg: -16.8, origin_lon_deg: 179.995, ..Mission::default() };
        let frame = GeoFrame::new(&mission);
        let view = MapView { centre_m: DVec2::new(300.0, 0.0), points_per_m: 0.5, rotation_rad: 0.0 };
        let visible = visible_tiles(&view, DVec2::new(800.0, 600.0), 1.0, &frame, 19);
        assert!(visible.zoom >= 15, "zoom {}", visible.zoom);
        let n = TileKey::tiles_per_side(visible.zoom);
        assert!(
            visible.keys.iter().any(|k| k.x == n - 1) && visible.keys.iter().any(|k| k.x == 0),
            "{:?}",
            visible.keys
        );
        assert!(visible.keys.len() <= 30, "{}", visible.keys.len());
        assert!((unwrap_lon(-179.9, 179.9) - 180.1).abs() < 1e-9);
        assert!((unwrap_lon(10.0, -100.0) - 10.0).abs() < 1e-9);
        assert!((unwrap_lon(350.0, 0.0) + 10.0).abs() < 1e-9);
    }

    #[test]
    fn a_view_of_the_papers_area_needs_few_tiles_at_street_zoom() {
        let mission = Mission::default();
        let frame = GeoFrame::new(&mission);
        let view = MapView { centre_m: DVec2::new(150.0, 150.0), points_per_m: 2.0, rotation_rad: 0.0 };
        let visible = visible_tiles(&view, DVec2::new(800.0, 600.0), 1.0, &frame, 19);
        // Half a metre a pixel at 48.86° N: zoom 18 (0.39 m) or 17 (0.79 m).
        assert_eq!(visible.zoom, 18);
        assert!((4..=30).contains(&visible.keys.len()), "{}", visible.keys.len());
        // The area's centre is in the first tile.
        let first = visible.keys[0];
        let t = tiles::tile_of(frame.to_wgs84(view.centre_m), visible.zoom);
        assert_eq!((first.x, first.y), (t.x.floor() as u32, t.y.floor() as u32));
        // Capped by the source's deepest level, and nothing at continental zoom.
        assert_eq!(visible_tiles(&view, DVec2::new(800.0, 600.0), 1.0, &frame, 16).zoom, 16);
        let far = MapView { points_per_m: 1e-6, ..view };
        assert!(visible_tiles(&far, DVec2::new(800.0, 600.0), 1.0, &frame, 19).keys.is_empty());
    }
}
