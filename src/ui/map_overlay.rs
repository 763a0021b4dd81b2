//! What the map always shows over the plan, with or without tiles: a scale
//! bar, a north arrow (and the wind's arrow in a wind), a light graticule at far zoom, the cursor's latitude
//! and longitude, the hovered cell's photo footprint, and the background's attribution (with a quiet notice
//! while tiles are unavailable).

use glam::DVec2;
use hexfleet_core::base::Base;
use hexfleet_core::geo::{GeoFrame, LatLon};
use hexfleet_core::wind::Wind;

use crate::render::scene::MapView;

/// The scale bar's longest length on screen, points.
const SCALE_BAR_MAX_PT: f64 = 120.0;
/// Views at least this wide (metres) show the graticule.
pub const GRATICULE_FROM_M: f64 = 1500.0;
/// Graticule spacings, degrees.
const GRATICULE_STEPS: [f64; 14] = [0.0005, 0.001, 0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5, 1.0, 2.0, 5.0, 10.0];

const INK: egui::Color32 = egui::Color32::from_rgb(20, 20, 20);
/// The fill of a base's marker.
pub const BASE_FILL: egui::Color32 = egui::Color32::from_rgb(250, 210, 60);
const PAPER: egui::Color32 = egui::Color32::from_rgba_premultiplied(235, 235, 235, 215);

fn pos(rect: egui::Rect, view: &MapView, p: DVec2) -> egui::Pos2 {
    let s = view.screen_from_world(p);
    rect.center() + egui::vec2(s.x as f32, s.y as f32)
}

/// The longest "round" length (1, 2 or 5 × 10ⁿ metres) at most `max_m`.
pub fn round_length_m(max_m: f64) -> f64 {
    let exp = max_m.max(1e-9).log10().floor();
    let base = 10f64.powf(exp);
    [5.0, 2.0, 1.0].into_iter().map(|k| k * base).find(|&l| l <= max_m).unwrap_or(base)
}

/// `metres` as the scale bar says it.
pub fn length_label(metres: f64) -> String {
    if metres >= 1000.0 { format!("{} km", metres / 1000.0) } else { format!("{metres} m") }
}

/// A text with a light box behind it, anchored at `at`.
fn label(painter: &egui::Painter, at: egui::Pos2, anchor: egui::Align2, text: &str, size: f32) -> egui::Rect {
    let galley = painter.layout_no_wrap(text.to_owned(), egui::FontId::proportional(size), INK);
    let rect = anchor.anchor_size(at, galley.size()).expand2(egui::vec2(4.0, 1.5));
    painter.rect_filled(rect, 3.0, PAPER);
    painter.galley(rect.min + egui::vec2(4.0, 1.5), galley, INK);
    rect
}

/// Whether `bases` are drawn as markers: several, or one outside the area
/// (the one base at a cell, the paper's sink, is drawn as its cell).
pub fn marks_bases(bases: &[Base]) -> bool {
    bases.len() > 1 || bases.iter().any(|b| b.cell.is_none())
}

/// Each base as a triangle at its take-off point, with its name and the
/// number of its UAVs; `selected` (an index) ringed.
pub fn bases(painter: &egui::Painter, rect: egui::Rect, view: &MapView, bases: &[Base], selected: Option<usize>) {
    if !marks_bases(bases) {
        return;
    }
    for (k, base) in bases.iter().enumerate() {
        let at = pos(rect, view, base.point());
        if !rect.expand(40.0).contains(at) {
            continue;
        }
        let s = 9.0;
        let triangle =
            vec![at + egui::vec2(0.0, -s), at + egui::vec2(s * 0.87, s * 0.5), at + egui::vec2(-s * 0.87, s * 0.5)];
        painter.add(egui::Shape::convex_polygon(triangle, BASE_FILL, egui::Stroke::new(1.5, INK)));
        if selected == Some(k) {
            painter.circle_stroke(at, s + 4.0, egui::Stroke::new(2.0, INK));
        }
        let uavs = match base.uavs.len() {
            1 => "1 UAV".to_string(),
            n => format!("{n} UAVs"),
        };
        label(
            painter,
            at + egui::vec2(0.0, s + 3.0),
            egui::Align2::CENTER_TOP,
            &format!("{} · {uavs}", base.name),
            12.0,
        );
    }
}

/// The scale bar at the bottom-left corner of `rect`.
pub fn scale_bar(painter: &egui::Painter, rect: egui::Rect, view: &MapView) {
    let metres = round_length_m(SCALE_BAR_MAX_PT / view.points_per_m);
    let length = (metres * view.points_per_m) as f32;
    let left = rect.left_bottom() + egui::vec2(14.0, -16.0);
    let right = left + egui::vec2(length, 0.0);
    let back = egui::Rect::from_min_max(left + egui::vec2(-6.0, -22.0), right + egui::vec2(6.0, 6.0));
    painter.rect_filled(back, 3.0, PAPER);
    let stroke = egui::Stroke::new(2.0, INK);
    painter.line_segment([left, right], stroke);
    for x in [left, right] {
        painter.line_segment([x, x + egui::vec2(0.0, -6.0)], stroke);
    }
    painter.text(
        (left + right.to_vec2()) / 2.0 + egui::vec2(0.0, -5.0),
        egui::Align2::CENTER_BOTTOM,
        length_label(metres),
        egui::FontId::proportional(12.0),
        INK,
    );
}

/// The screen direction (y down, unit) of north at the view's centre.
pub fn north_on_screen(view: &MapView, frame: &GeoFrame) -> DVec2 {
    // Along the meridian through the view's centre (it turns away from the
    // frame's north far from the origin).
    let at = frame.to_wgs84(view.centre_m);
    let step = if at.lat_deg > 89.0 { -1e-4 } else { 1e-4 };
    let beside = frame.to_local(LatLon { lat_deg: at.lat_deg + step, ..at });
    let north = (beside - view.centre_m) * step.signum();
    let a = view.screen_from_world(view.centre_m);
    let b = view.screen_from_world(view.centre_m + north.normalize_or(DVec2::Y));
    (b - a).normalize_or(DVec2::new(0.0, -1.0))
}

/// The north arrow near the top-left corner of `rect`.
pub fn north_arrow(painter: &egui::Painter, rect: egui::Rect, view: &MapView, frame: &GeoFrame) {
    let centre = rect.left_top() + egui::vec2(30.0, 30.0);
    painter.circle_filled(centre, 19.0, PAPER);
    let up = north_on_screen(view, frame);
    let up = egui::vec2(up.x as f32, up.y as f32);
    let side = egui::vec2(-up.y, up.x);
    let tip = centre + up * 15.0;
    let tail = centre - up * 11.0;
    painter.add(egui::Shape::convex_polygon(
        vec![tip, centre + side * 7.0 - up * 2.0, centre],
        egui::Color32::from_rgb(200, 30, 30),
        egui::Stroke::NONE,
    ));
    painter.add(egui::Shape::convex_polygon(
        vec![tip, centre, centre - side * 7.0 - up * 2.0],
        egui::Color32::from_rgb(140, 10, 10),
        egui::Stroke::NONE,
    ));
    painter.add(egui::Shape::convex_polygon(
        vec![tail, centre - side * 7.0 - up * 2.0, centre, centre + side * 7.0 - up * 2.0],
        egui::Color32::from_gray(90),
        egui::Stroke::NONE,
    ));
    painter.text(tip + up * 2.0, egui::Align2::CENTER_CENTER, "N", egui::FontId::proportional(11.0), INK);
}

/// The wind's badge under the north arrow: an arrow blowing the way the
/// wind blows (from `from_deg` towards the opposite side) and its speed.
pub fn wind_arrow(painter: &egui::Painter, rect: egui::Rect, view: &MapView, frame: &GeoFrame, wind: &Wind) {
    let centre = rect.left_top() + egui::vec2(30.0, 78.0);
    painter.circle_filled(centre, 19.0, PAPER);
    let north = north_on_screen(view, frame);
    let east = DVec2::new(-north.y, north.x);
    // Where it blows to, on screen.
    let (s, c) = (wind.from_deg + 180.0).to_radians().sin_cos();
    let to = north * c + east * s;
    let to = egui::vec2(to.x as f32, to.y as f32);
    let colour = egui::Color32::from_rgb(20, 90, 170);
    let tail = centre - to * 14.0;
    let tip = centre + to * 14.0;
    let side = egui::vec2(-to.y, to.x);
    painter.line_segment([tail, centre + to * 6.0], egui::Stroke::new(3.0, colour));
    painter.add(egui::Shape::convex_polygon(
        vec![tip, centre + to * 4.0 + side * 6.0, centre + to * 4.0 - side * 6.0],
        colour,
        egui::Stroke::NONE,
    ));
    let text = format!("{:.1} m/s from {:.0}°", wind.speed_mps, wind.from_deg);
    label(painter, egui::pos2(rect.left() + 8.0, centre.y + 22.0), egui::Align2::LEFT_TOP, &text, 11.0);
}

/// The spacing (degrees) of a graticule over `span_deg` degrees: 3 to 8 lines.
pub fn graticule_step(span_deg: f64) -> f64 {
    GRATICULE_STEPS.into_iter().find(|&s| span_deg / s <= 8.0).unwrap_or(10.0)
}

/// Where the polyline `line` first crosses the level `side(p) = 0`: the
/// `coordinate` there, interpolated between the samples around it.
fn crossing(
    line: &[egui::Pos2],
    side: impl Fn(egui::Pos2) -> f32,
    coordinate: impl Fn(egui::Pos2) -> f32,
) -> Option<f32> {
    line.windows(2).find_map(|w| {
        let (a, b) = (side(w[0]), side(w[1]));
        ((a <= 0.0) != (b <= 0.0)).then(|| {
            let t = a / (a - b);
            coordinate(w[0]) + (coordinate(w[1]) - coordinate(w[0])) * t
        })
    })
}

/// `value` degrees as a graticule label (`N`/`S` or `E`/`W`).
fn degrees(value: f64, step: f64, positive: char, negative: char) -> String {
    let decimals = (-step.log10()).ceil().max(0.0) as usize;
    let hemisphere = if value < 0.0 { negative } else { positive };
    format!("{:.*}° {hemisphere}", decimals, value.abs())
}

/// A light graticule of latitude and longitude lines once the view is at
/// least [`GRATICULE_FROM_M`] wide, labelled at the map's edges.
pub fn graticule(painter: &egui::Painter, rect: egui::Rect, view: &MapView, frame: &GeoFrame) {
    let width_m = f64::from(rect.width()) / view.points_per_m;
    if !(GRATICULE_FROM_M..=3_000_000.0).contains(&width_m) {
        return;
    }
    let half = DVec2::new(f64::from(rect.width()), f64::from(rect.height())) / 2.0;
    let corners: Vec<LatLon> =
        [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0), (0.0, -1.0), (0.0, 1.0), (-1.0, 0.0), (1.0, 0.0)]
            .into_iter()
            .map(|(x, y)| frame.to_wgs84(view.world_from_screen(DVec2::new(x * half.x, y * half.y))))
            .collect();
    // Longitudes continuous across the antimeridian, around the view's centre.
    let around = frame.to_wgs84(view.centre_m).lon_deg;
    let corners: Vec<LatLon> = corners
        .into_iter()
        .map(|c| LatLon { lon_deg: crate::tiles::layer::unwrap_lon(c.lon_deg, around), ..c })
        .collect();
    let (mut lat0, mut lat1, mut lon0, mut lon1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for c in &corners {
        lat0 = lat0.min(c.lat_deg);
        lat1 = lat1.max(c.lat_deg);
        lon0 = lon0.min(c.lon_deg);
        lon1 = lon1.max(c.lon_deg);
    }
    let step = graticule_step((lat1 - lat0).max(lon1 - lon0));
    let stroke = egui::Stroke::new(1.0, egui::Color32::from_rgba_unmultiplied(40, 60, 90, 110));
    let samples = 24;
    let to_screen = |lat: f64, lon: f64| pos(rect, view, frame.to_local(LatLon { lat_deg: lat, lon_deg: lon }));
    let mut lon = (lon0 / step).ceil() * step;
    while lon <= lon1 {
        let line: Vec<egui::Pos2> =
            (0..=samples).map(|i| to_screen(lat0 + (lat1 - lat0) * f64::from(i) / f64::from(samples), lon)).collect();
        painter.add(egui::Shape::line(line.clone(), stroke));
        let y = rect.bottom() - 40.0;
        if let Some(x) =
            crossing(&line, |p| p.y - y, |p| p.x).filter(|x| (rect.left() + 40.0..=rect.right() - 40.0).contains(x))
        {
            label(
                painter,
                egui::pos2(x, y),
                egui::Align2::CENTER_BOTTOM,
                &degrees(crate::tiles::layer::unwrap_lon(lon, 0.0), step, 'E', 'W'),
                10.0,
            );
        }
        lon += step;
    }
    let mut lat = (lat0 / step).ceil() * step;
    while lat <= lat1 {
        let line: Vec<egui::Pos2> =
            (0..=samples).map(|i| to_screen(lat, lon0 + (lon1 - lon0) * f64::from(i) / f64::from(samples))).collect();
        painter.add(egui::Shape::line(line.clone(), stroke));
        let x = rect.right() - 6.0;
        if let Some(y) =
            crossing(&line, |p| p.x - x, |p| p.y).filter(|y| (rect.top() + 20.0..=rect.bottom() - 60.0).contains(y))
        {
            label(painter, egui::pos2(x, y), egui::Align2::RIGHT_CENTER, &degrees(lat, step, 'N', 'S'), 10.0);
        }
        lat += step;
    }
}

/// `at` as the map's status line shows it.
pub fn lat_lon_label(at: LatLon) -> String {
    let ns = if at.lat_deg < 0.0 { 'S' } else { 'N' };
    let ew = if at.lon_deg < 0.0 { 'W' } else { 'E' };
    format!("{:.6}° {ns}  {:.6}° {ew}", at.lat_deg.abs(), at.lon_deg.abs())
}

/// The cursor's latitude and longitude at the bottom centre of `rect`.
pub fn cursor_position(painter: &egui::Painter, rect: egui::Rect, at: LatLon) {
    label(painter, rect.center_bottom() + egui::vec2(0.0, -6.0), egui::Align2::CENTER_BOTTOM, &lat_lon_label(at), 12.0);
}

/// The ground footprint of the photo taken over a cell (`footprint`, four
/// local corners), filled lightly, with its neighbours' footprints
/// outlined (`neighbours`) so that the overlap shows.
pub fn photo_footprints(
    painter: &egui::Painter,
    rect: egui::Rect,
    view: &MapView,
    footprint: &[DVec2; 4],
    neighbours: &[[DVec2; 4]],
) {
    let ring = |corners: &[DVec2; 4]| corners.iter().map(|&p| pos(rect, view, p)).collect::<Vec<_>>();
    for other in neighbours {
        let stroke = egui::Stroke::new(1.0, egui::Color32::from_rgba_unmultiplied(255, 255, 255, 150));
        painter.add(egui::Shape::closed_line(ring(other), stroke));
    }
    let fill = egui::Color32::from_rgba_unmultiplied(255, 255, 255, 50);
    let stroke = egui::Stroke::new(2.0, egui::Color32::from_rgb(255, 235, 80));
    painter.add(egui::Shape::convex_polygon(ring(footprint), fill, stroke));
}

/// The attribution at the bottom-right corner, and the notice before it.
pub fn attribution(painter: &egui::Painter, rect: egui::Rect, text: Option<&str>, notice: Option<&str>) {
    let mut right = rect.right_bottom() + egui::vec2(-4.0, -4.0);
    if let Some(text) = text {
        let r = label(painter, right, egui::Align2::RIGHT_BOTTOM, text, 11.0);
        right.x = r.left() - 6.0;
    }
    if let Some(notice) = notice {
        label(painter, right, egui::Align2::RIGHT_BOTTOM, notice, 11.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[allow(clippy::float_cmp)] // round numbers, exactly
    fn round_lengths_and_labels() {
        assert_eq!(round_length_m(60.0), 50.0);
        assert_eq!(round_length_m(199.0), 100.0);
        assert_eq!(round_length_m(2500.0), 2000.0);
        assert_eq!(round_length_m(1.0), 1.0);
        assert_eq!(length_label(2000.0), "2 km");
        assert_eq!(length_label(50.0), "50 m");
        assert_eq!(graticule_step(0.03), 0.005);
        assert_eq!(degrees(2.35, 0.05, 'E', 'W'), "2.35° E");
        assert_eq!(lat_lon_label(LatLon { lat_deg: -33.5, lon_deg: -70.25 }), "33.500000° S  70.250000° W");
    }

    #[test]
    fn north_points_up_unless_the_view_turns() {
        use hexfleet_core::mission::Mission;
        let view = MapView { centre_m: DVec2::ZERO, points_per_m: 1.0, rotation_rad: 0.0 };
        let flat = GeoFrame::new(&Mission::default());
        assert!((north_on_screen(&view, &flat) - DVec2::new(0.0, -1.0)).length() < 1e-6);
        // An area turned 90° clockwise: north is the area's −x, on screen left.
        let turned = GeoFrame::new(&Mission { heading_deg: 90.0, ..Mission::default() });
        assert!((north_on_screen(&view, &turned) - DVec2::new(-1.0, 0.0)).length() < 1e-6);
        // Turning the view by minus the heading brings north up again.
        let north_up = MapView { rotation_rad: -std::f64::consts::FRAC_PI_2, ..view };
        assert!((north_on_screen(&north_up, &turned) - DVec2::new(0.0, -1.0)).length() < 1e-6);
    }
}
