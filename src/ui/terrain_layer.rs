//! The terrain in the app: the elevation model plans are flown over, its
//! hillshade (with an elevation tint) under the cells, the height under
//! the cursor, and the altitude profile of a sortie.
//!
//! The shading is computed once per model and area: a picture of at most
//! [`SHADE_PX`] pixels a side over the area's extent (and a margin), each
//! pixel's height bilinear from the model, lit from the north-west at 45°
//! and tinted from green (the lowest) to brown (the highest). It is drawn
//! as a textured quad in the map's frame, so it turns with the map.

use std::sync::Arc;

use glam::DVec2;
use hexfleet_core::Plan;
use hexfleet_core::geo::{GeoFrame, LatLon};
use hexfleet_core::mission::Mission;
use hexfleet_core::terrain::{Dem, PointKind, read_dem};

use crate::render::scene::MapView;

/// Pixels of the shading along the area's longer side.
pub const SHADE_PX: usize = 384;

/// What the shading was computed for.
#[derive(Debug, Clone, PartialEq)]
struct ShadeKey {
    origin: [u64; 3],
    lo: [u64; 2],
    hi: [u64; 2],
    model: Vec<String>,
}

/// The shading's texture and where it lies (local metres).
struct Shade {
    key: ShadeKey,
    texture: Option<egui::TextureHandle>,
    lo: DVec2,
    hi: DVec2,
}

/// The open elevation model and its shading.
#[derive(Default)]
pub struct TerrainLayer {
    dem: Option<Arc<Dem>>,
    shade: Option<Shade>,
}

impl TerrainLayer {
    /// The open model, if any.
    pub fn dem(&self) -> Option<&Arc<Dem>> {
        self.dem.as_ref()
    }

    /// The open model's file names.
    pub fn names(&self) -> Vec<String> {
        self.dem.as_ref().map(|d| d.infos().into_iter().map(|i| i.file).collect()).unwrap_or_default()
    }

    /// Reads the model in `bytes` (named `name`); the one open stays on an error.
    pub fn read(name: &str, bytes: &[u8]) -> Result<Arc<Dem>, String> {
        let tile = read_dem(name, bytes).map_err(|e| e.to_string())?;
        Dem::new(vec![tile]).map(Arc::new).map_err(|e| e.to_string())
    }

    /// Makes `dem` the open model.
    pub fn set(&mut self, dem: Arc<Dem>) {
        self.dem = Some(dem);
        self.shade = None;
    }

    /// The height under `at`, metres, where the model has one.
    pub fn height_at(&self, at: LatLon) -> Option<f64> {
        self.dem.as_ref()?.height(at).ok()
    }

    /// Paints the shading of the area `lo`..`hi` (local metres) under
    /// `mission` in `rect` as `view` shows it; whether anything was drawn.
    pub fn paint(
        &mut self,
        painter: &egui::Painter,
        rect: egui::Rect,
        view: &MapView,
        mission: &Mission,
        (lo, hi): (DVec2, DVec2),
    ) -> bool {
        let Some(dem) = &self.dem else { return false };
        let margin = 0.08 * (hi - lo).max_element();
        let (lo, hi) = (lo - DVec2::splat(margin), hi + DVec2::splat(margin));
        let key = ShadeKey {
            origin: [mission.origin_lat_deg.to_bits(), mission.origin_lon_deg.to_bits(), mission.heading_deg.to_bits()],
            lo: [lo.x.to_bits(), lo.y.to_bits()],
            hi: [hi.x.to_bits(), hi.y.to_bits()],
            model: dem.infos().into_iter().map(|i| i.sha256).collect(),
        };
        if self.shade.as_ref().is_none_or(|s| s.key != key) {
            let texture = shade_image(dem, mission, lo, hi)
                .map(|image| painter.ctx().load_texture("terrain-shade", image, egui::TextureOptions::LINEAR));
            self.shade = Some(Shade { key, texture, lo, hi });
        }
        let Some(Shade { texture: Some(texture), lo, hi, .. }) = &self.shade else { return false };
        let corner = |x: f64, y: f64| {
            let s = view.screen_from_world(DVec2::new(x, y));
            rect.center() + egui::vec2(s.x as f32, s.y as f32)
        };
        let mut mesh = egui::Mesh::with_texture(texture.id());
        let white = egui::Color32::WHITE;
        for (p, uv) in [
            (corner(lo.x, hi.y), egui::pos2(0.0, 0.0)),
            (corner(hi.x, hi.y), egui::pos2(1.0, 0.0)),
            (corner(hi.x, lo.y), egui::pos2(1.0, 1.0)),
            (corner(lo.x, lo.y), egui::pos2(0.0, 1.0)),
        ] {
            mesh.vertices.push(egui::epaint::Vertex { pos: p, uv, color: white });
        }
        mesh.indices.extend([0, 1, 2, 0, 2, 3]);
        painter.add(egui::Shape::mesh(mesh));
        true
    }
}

/// The shaded, tinted picture of the model over `lo`..`hi`; `None` where
/// the model covers none of it.
fn shade_image(dem: &Dem, mission: &Mission, lo: DVec2, hi: DVec2) -> Option<egui::ColorImage> {
    let frame = GeoFrame::new(mission);
    let size = hi - lo;
    let step = size.max_element() / SHADE_PX as f64;
    let (w, h) = (((size.x / step).ceil() as usize).max(2), ((size.y / step).ceil() as usize).max(2));
    // Row 0 is the north edge (y = hi.y).
    let heights: Vec<Option<f64>> = (0..w * h)
        .map(|k| {
            let (i, j) = (k % w, k / w);
            let p = DVec2::new(lo.x + (i as f64 + 0.5) * step, hi.y - (j as f64 + 0.5) * step);
            dem.height(frame.to_wgs84(p)).ok()
        })
        .collect();
    let known: Vec<f64> = heights.iter().flatten().copied().collect();
    if known.is_empty() {
        return None;
    }
    let low = known.iter().copied().fold(f64::INFINITY, f64::min);
    let high = known.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let at = |i: usize, j: usize| heights[j.min(h - 1) * w + i.min(w - 1)];
    // Light from the north-west, 45° up: its direction (east, north, up).
    let sun = glam::DVec3::new(-1.0, 1.0, std::f64::consts::SQRT_2).normalize();
    let mut pixels = Vec::with_capacity(w * h);
    for j in 0..h {
        for i in 0..w {
            let Some(z) = at(i, j) else {
                pixels.push(egui::Color32::TRANSPARENT);
                continue;
            };
            let e = at(i + 1, j).unwrap_or(z);
            let west = at(i.saturating_sub(1), j).unwrap_or(z);
            let s = at(i, j + 1).unwrap_or(z);
            let n = at(i, j.saturating_sub(1)).unwrap_or(z);
            // Slopes exaggerated three times: gentle fields still show their relief.
            let normal =
                glam::DVec3::new(-3.0 * (e - west) / (2.0 * step), -3.0 * (n - s) / (2.0 * step), 1.0).normalize();
            let light = normal.dot(sun).clamp(0.0, 1.0);
            let t = if high > low { (z - low) / (high - low) } else { 0.5 };
            let tint = |a: f64, b: f64| a + (b - a) * t;
            let shade = 0.35 + 0.75 * light;
            let c = |x: f64| (x * shade).round().clamp(0.0, 255.0) as u8;
            pixels.push(egui::Color32::from_rgb(c(tint(110.0, 200.0)), c(tint(165.0, 150.0)), c(tint(100.0, 105.0))));
        }
    }
    Some(egui::ColorImage { size: [w, h], source_size: egui::vec2(w as f32, h as f32), pixels })
}

/// One point of a sortie's profile: distance flown (horizontal), the
/// terrain and the flight altitude there, metres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ProfilePoint {
    /// Horizontal distance from take-off, metres.
    pub distance_m: f64,
    /// The terrain, metres.
    pub terrain_m: f64,
    /// The flight altitude, metres.
    pub alt_m: f64,
    /// A waypoint (cell, base, climb or bend point), not a terrain sample between them.
    pub waypoint: bool,
}

/// The profile of UAV `uav`'s sortie `sortie` (0-based) of `plan`: its
/// points, and the terrain every few metres between them where `dem` is
/// given (else the recorded terrain at the points only).
pub fn profile(plan: &Plan, uav: usize, sortie: usize, dem: Option<&Dem>) -> Vec<ProfilePoint> {
    let Some(path) = plan.terrain.as_ref().and_then(|t| t.flights.get(uav)).and_then(|l| l.get(sortie)) else {
        return Vec::new();
    };
    let frame = GeoFrame::new(&plan.scenario.mission);
    let mut out = Vec::new();
    let mut distance = 0.0;
    for (k, p) in path.iter().enumerate() {
        if k > 0 {
            let q = &path[k - 1];
            let leg = q.point().distance(p.point());
            if let Some(dem) = dem {
                let steps = (leg / 4.0).ceil() as usize;
                for s in 1..steps {
                    let t = s as f64 / steps as f64;
                    let at = frame.to_wgs84(q.point().lerp(p.point(), t));
                    if let Ok(ground) = dem.height(at) {
                        out.push(ProfilePoint {
                            distance_m: distance + leg * t,
                            terrain_m: ground,
                            alt_m: q.alt_m + (p.alt_m - q.alt_m) * t,
                            waypoint: false,
                        });
                    }
                }
            }
            distance += leg;
        }
        out.push(ProfilePoint { distance_m: distance, terrain_m: p.terrain_m, alt_m: p.alt_m, waypoint: true });
    }
    out
}

/// Draws a sortie's profile (terrain filled, the flight altitude as a
/// line, the clearance floor dashed, the lowest clearance marked) in a
/// `size` box.
pub fn profile_ui(ui: &mut egui::Ui, plan: &Plan, uav: usize, sortie: usize, dem: Option<&Dem>) {
    let points = profile(plan, uav, sortie, dem);
    let Some(record) = &plan.terrain else { return };
    if points.len() < 2 {
        return;
    }
    let climbs = record.flights[uav][sortie].iter().filter(|p| p.kind == PointKind::Climb).count();
    let (rect, _) = ui.allocate_exact_size(egui::vec2(340.0, 140.0), egui::Sense::hover());
    let painter = ui.painter_at(rect);
    let plot = rect.shrink2(egui::vec2(34.0, 14.0));
    let length = points.last().map_or(1.0, |p| p.distance_m).max(1.0);
    let low = points.iter().map(|p| p.terrain_m).fold(f64::INFINITY, f64::min);
    let high = points.iter().map(|p| p.alt_m.max(p.terrain_m)).fold(f64::NEG_INFINITY, f64::max);
    let (low, high) = (low - 5.0, high + 5.0);
    let x = |d: f64| plot.left() + plot.width() * (d / length) as f32;
    let y = |z: f64| plot.bottom() - plot.height() * ((z - low) / (high - low)) as f32;
    let ground = egui::Color32::from_rgb(150, 120, 80);
    let mut fill: Vec<egui::Pos2> = points.iter().map(|p| egui::pos2(x(p.distance_m), y(p.terrain_m))).collect();
    let floor: Vec<egui::Pos2> = points
        .iter()
        .map(|p| egui::pos2(x(p.distance_m), y(p.terrain_m + record.agl_m - record.tolerance_m)))
        .collect();
    let flight: Vec<egui::Pos2> =
        points.iter().filter(|p| p.waypoint).map(|p| egui::pos2(x(p.distance_m), y(p.alt_m))).collect();
    // The terrain filled down to the box's floor: one mesh of columns (a
    // concave outline is not one convex shape, and meshes have no seams).
    let mut mesh = egui::Mesh::default();
    let soil = egui::Color32::from_rgb(112, 92, 64);
    for w in fill.windows(2) {
        let base = mesh.vertices.len() as u32;
        for p in [w[0], w[1], egui::pos2(w[1].x, plot.bottom()), egui::pos2(w[0].x, plot.bottom())] {
            mesh.colored_vertex(p, soil);
        }
        mesh.add_triangle(base, base + 1, base + 2);
        mesh.add_triangle(base, base + 2, base + 3);
    }
    painter.add(egui::Shape::mesh(mesh));
    fill.dedup();
    painter.add(egui::Shape::line(fill, egui::Stroke::new(1.5, ground)));
    painter.add(egui::Shape::dashed_line(
        &floor,
        egui::Stroke::new(1.0, egui::Color32::from_rgb(200, 60, 40)),
        4.0,
        3.0,
    ));
    painter.add(egui::Shape::line(flight.clone(), egui::Stroke::new(2.0, egui::Color32::from_rgb(40, 90, 200))));
    for p in &flight {
        painter.circle_filled(*p, 2.0, egui::Color32::from_rgb(40, 90, 200));
    }
    let lowest = points.iter().min_by(|a, b| (a.alt_m - a.terrain_m).total_cmp(&(b.alt_m - b.terrain_m)));
    let text = ui.visuals().text_color();
    let font = egui::FontId::proportional(10.0);
    if let Some(p) = lowest {
        let at = egui::pos2(x(p.distance_m), y(p.terrain_m));
        painter.line_segment([at, egui::pos2(at.x, y(p.alt_m))], egui::Stroke::new(1.0, text));
        painter.text(
            egui::pos2(at.x + 3.0, y(p.alt_m) + 2.0),
            egui::Align2::LEFT_TOP,
            format!("lowest {:.1} m", p.alt_m - p.terrain_m),
            font.clone(),
            text,
        );
    }
    painter.text(
        plot.left_top() - egui::vec2(2.0, 0.0),
        egui::Align2::RIGHT_TOP,
        format!("{high:.0} m"),
        font.clone(),
        text,
    );
    painter.text(
        plot.left_bottom() - egui::vec2(2.0, 0.0),
        egui::Align2::RIGHT_BOTTOM,
        format!("{low:.0} m"),
        font.clone(),
        text,
    );
    painter.text(
        plot.right_bottom() + egui::vec2(0.0, 2.0),
        egui::Align2::RIGHT_TOP,
        format!("{length:.0} m"),
        font,
        text,
    );
    ui.label(format!(
        "flight (blue) {:.0} m {}, terrain (brown), floor {:.0} m above it (dashed); {climbs} climb points",
        record.agl_m,
        record.mode.label(),
        record.agl_m - record.tolerance_m
    ));
}
