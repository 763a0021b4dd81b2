//! The mission at a moment on the map: the cells flown by then dimmed, each
//! sortie in progress (its flown part solid, the rest dashed), every UAV
//! as a numbered marker where it is; and the revisit-interval heat map of
//! the plan flown in rounds. [`MissionCache`] keeps the plan's tracks and
//! rounds, computed once per plan.

use std::sync::Arc;

use hexfleet_core::Plan;
use hexfleet_core::grid::Grid;
use hexfleet_core::metrics::clock;
use hexfleet_core::motion::{Activity, Motion, UavState};
use hexfleet_core::palette;
use hexfleet_core::rounds::{self, Rounds};

use crate::render::scene::MapView;

/// Rounds the heat map flies the plan in: until this many times its makespan.
pub const HEAT_ROUNDS: f64 = 3.0;
/// A marker's radius, points.
pub const MARKER_PT: f32 = 8.0;
/// How far from a marker a click still picks it, points.
pub const PICK_PT: f32 = 12.0;

const INK: egui::Color32 = egui::Color32::from_rgb(20, 20, 20);

/// Where the local point `p` is drawn in `rect` under `view`.
fn screen_pos(view: &MapView, rect: egui::Rect, p: glam::DVec2) -> egui::Pos2 {
    let s = view.screen_from_world(p);
    rect.center() + egui::vec2(s.x as f32, s.y as f32)
}

fn color32(c: palette::Rgba8) -> egui::Color32 {
    egui::Color32::from_rgba_unmultiplied(c[0], c[1], c[2], c[3])
}

/// The tracks and rounds of the plan shown, computed once for it.
#[derive(Default)]
pub struct MissionCache {
    plan: Option<Arc<Plan>>,
    motion: Option<Result<Arc<Motion>, String>>,
    rounds: Option<Result<Arc<Rounds>, String>>,
}

impl MissionCache {
    /// Forgets what belongs to another plan than `plan`.
    fn sync(&mut self, plan: &Arc<Plan>) {
        if !self.plan.as_ref().is_some_and(|p| Arc::ptr_eq(p, plan)) {
            *self = MissionCache { plan: Some(Arc::clone(plan)), motion: None, rounds: None };
        }
    }

    /// `plan`'s tracks in time (or why there are none).
    pub fn motion(&mut self, plan: &Arc<Plan>) -> Result<Arc<Motion>, String> {
        self.sync(plan);
        self.motion
            .get_or_insert_with(|| Motion::new(plan).map(Arc::new).map_err(|e| format!("no tracks: {e}")))
            .clone()
    }

    /// `plan` flown in rounds until [`HEAT_ROUNDS`] times its makespan (or
    /// why it cannot be: a re-planned plan, say).
    pub fn rounds(&mut self, plan: &Arc<Plan>) -> Result<Arc<Rounds>, String> {
        let motion = self.motion(plan)?;
        self.rounds
            .get_or_insert_with(|| {
                let until = HEAT_ROUNDS * motion.span_s().1.max(1.0);
                rounds::repeat(plan, &motion, until).map(Arc::new).map_err(|e| e.to_string())
            })
            .clone()
    }
}

/// A UAV's marker as drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Marker {
    /// The UAV.
    pub uav: usize,
    /// Where it is drawn.
    pub at: egui::Pos2,
    /// Its state at the moment.
    pub state: UavState,
}

/// The marker nearest `pos` within [`PICK_PT`], if any.
pub fn marker_at(markers: &[Marker], pos: egui::Pos2) -> Option<Marker> {
    markers
        .iter()
        .filter(|m| m.at.distance(pos) <= PICK_PT)
        .min_by(|a, b| a.at.distance(pos).total_cmp(&b.at.distance(pos)))
        .copied()
}

/// Adds cell `corners` (on screen) to `mesh` in `color`.
fn add_hexagon(mesh: &mut egui::Mesh, corners: &[egui::Pos2; 6], color: egui::Color32) {
    let first = mesh.vertices.len() as u32;
    for &p in corners {
        mesh.colored_vertex(p, color);
    }
    for k in 1..5 {
        mesh.add_triangle(first, first + k, first + k + 1);
    }
}

/// Fills every cell `color_of` gives a colour, as one mesh (cells off the
/// screen left out).
fn fill_cells(
    painter: &egui::Painter,
    rect: egui::Rect,
    view: &MapView,
    grid: &Grid,
    color_of: impl Fn(usize) -> Option<egui::Color32>,
) {
    let reach = (grid.radius_m() * view.points_per_m) as f32 + 2.0;
    let visible = rect.expand(reach);
    let mut mesh = egui::Mesh::default();
    for cell in 0..grid.len() {
        let Some(color) = color_of(cell) else { continue };
        let id = cell as hexfleet_core::grid::CellId;
        if !visible.contains(screen_pos(view, rect, grid.centre(id))) {
            continue;
        }
        let corners = grid.hexagon(id).map(|p| screen_pos(view, rect, p));
        add_hexagon(&mut mesh, &corners, color);
    }
    painter.add(egui::Shape::mesh(mesh));
}

/// Draws the mission at `t_s` over the map in `rect`: the cells flown
/// dimmed, the sorties in progress and the UAVs; returns the markers drawn.
pub fn paint(
    painter: &egui::Painter,
    rect: egui::Rect,
    view: &MapView,
    grid: &Grid,
    motion: &Motion,
    t_s: f64,
) -> Vec<Marker> {
    let [r, g, b, _] = palette::BACKGROUND;
    let dim = egui::Color32::from_rgba_unmultiplied(r, g, b, 170);
    let visits = motion.visit_s();
    fill_cells(painter, rect, view, grid, |c| visits.get(c).is_some_and(|&v| v <= t_s).then_some(dim));
    let state = motion.at(t_s);
    let mut markers = Vec::with_capacity(state.uavs.len());
    for (uav, s) in state.uavs.iter().enumerate() {
        if let Activity::Flying { sortie, .. } = s.activity {
            sortie_in_progress(painter, rect, view, motion, (uav, sortie), s, t_s);
        }
        markers.push(Marker { uav, at: screen_pos(view, rect, s.at), state: *s });
    }
    spread(&mut markers);
    for m in &markers {
        marker(painter, m);
    }
    markers
}

/// Markers on one spot (UAVs at their base, say) fanned out around it, so
/// each shows.
fn spread(markers: &mut [Marker]) {
    let spots: Vec<egui::Pos2> = markers.iter().map(|m| m.at).collect();
    for (i, m) in markers.iter_mut().enumerate() {
        let same: Vec<usize> = (0..spots.len()).filter(|&j| spots[j].distance(spots[i]) < MARKER_PT).collect();
        if same.len() > 1 {
            let k = same.iter().position(|&j| j == i).unwrap_or(0);
            let angle = std::f32::consts::TAU * k as f32 / same.len() as f32;
            m.at = spots[i] + MARKER_PT * 1.1 * egui::vec2(angle.cos(), angle.sin());
        }
    }
}

/// The sortie `sortie` of `uav` at `t_s`: flown so far solid, the rest dashed.
fn sortie_in_progress(
    painter: &egui::Painter,
    rect: egui::Rect,
    view: &MapView,
    motion: &Motion,
    (uav, sortie): (usize, usize),
    s: &UavState,
    t_s: f64,
) {
    let Some(slot) = motion.schedule().uavs.get(uav).and_then(|l| l.get(sortie)) else { return };
    let elapsed = t_s - slot.takeoff_s;
    let track = motion.track(uav, sortie);
    let split = track.partition_point(|p| p.arrive_s <= elapsed);
    let here = screen_pos(view, rect, s.at);
    let mut done: Vec<egui::Pos2> = track[..split].iter().map(|p| screen_pos(view, rect, p.at)).collect();
    done.push(here);
    let mut rest = vec![here];
    rest.extend(track[split..].iter().map(|p| screen_pos(view, rect, p.at)));
    let color = color32(palette::uav_color(uav));
    painter.add(egui::Shape::line(done.clone(), egui::Stroke::new(3.5, INK)));
    painter.add(egui::Shape::line(done, egui::Stroke::new(2.0, color)));
    painter.extend(egui::Shape::dashed_line(&rest, egui::Stroke::new(1.5, INK), 6.0, 4.0));
}

/// One UAV's marker: filled in the air, a ring on the ground, crossed out
/// once lost; its number inside.
fn marker(painter: &egui::Painter, m: &Marker) {
    let color = color32(palette::uav_color(m.uav));
    let ink = egui::Stroke::new(1.5, INK);
    match m.state.activity {
        Activity::Flying { .. } => {
            painter.circle(m.at, MARKER_PT, color, ink);
        }
        Activity::Waiting { .. } | Activity::Done => {
            painter.circle(m.at, MARKER_PT, egui::Color32::WHITE, egui::Stroke::new(2.5, color));
        }
        Activity::Lost => {
            painter.circle(m.at, MARKER_PT, egui::Color32::from_gray(200), ink);
            let d = MARKER_PT * 0.9;
            let red = egui::Stroke::new(2.5, color32(palette::NO_FLY));
            painter.line_segment([m.at + egui::vec2(-d, -d), m.at + egui::vec2(d, d)], red);
            painter.line_segment([m.at + egui::vec2(-d, d), m.at + egui::vec2(d, -d)], red);
        }
    }
    painter.text(m.at, egui::Align2::CENTER_CENTER, m.uav.to_string(), egui::FontId::proportional(10.0), INK);
}

/// What a marker's tooltip says of `s`, UAV `uav` (named `name`).
pub fn describe(name: &str, s: &UavState) -> String {
    let what = match s.activity {
        Activity::Waiting { next: 0 } => "on the ground before its first sortie".to_string(),
        Activity::Waiting { next } => format!("on the ground before sortie {}", next + 1),
        Activity::Flying { sortie, hovering: Some(cell) } => format!("sortie {}, over cell {cell}", sortie + 1),
        Activity::Flying { sortie, hovering: None } => format!("sortie {}, flying", sortie + 1),
        Activity::Done => "back at its base, done".to_string(),
        Activity::Lost => "lost".to_string(),
    };
    let battery =
        if s.battery_used > 0.0 { format!(", battery {:.0} % used", 100.0 * s.battery_used) } else { String::new() };
    format!("{name}: {what}{battery}, {} cells flown", s.cells_flown)
}

/// The heat map's colour for `f` in 0..=1 (short intervals light, long dark red).
fn heat_color(f: f64) -> egui::Color32 {
    const STOPS: [[f32; 3]; 4] =
        [[255.0, 245.0, 200.0], [253.0, 190.0, 90.0], [235.0, 95.0, 50.0], [150.0, 20.0, 40.0]];
    let x = (f.clamp(0.0, 1.0) as f32) * (STOPS.len() - 1) as f32;
    let i = (x.floor() as usize).min(STOPS.len() - 2);
    let w = x - i as f32;
    let [a, b] = [STOPS[i], STOPS[i + 1]];
    let mix = |k: usize| (a[k] + (b[k] - a[k]) * w).round() as u8;
    egui::Color32::from_rgb(mix(0), mix(1), mix(2))
}

/// The range of the cells' longest revisit intervals, seconds.
pub fn revisit_range(rounds: &Rounds) -> Option<(f64, f64)> {
    let mut range: Option<(f64, f64)> = None;
    for v in rounds.cells.iter().flatten().filter_map(|c| c.max_revisit_s) {
        range = Some(range.map_or((v, v), |(lo, hi)| (lo.min(v), hi.max(v))));
    }
    range
}

/// Colours every cell by its longest revisit interval over `rounds`
/// (opaque: the UAVs' colours would tint it), with the scale at the
/// bottom-right corner of `rect`.
pub fn paint_heat(painter: &egui::Painter, rect: egui::Rect, view: &MapView, grid: &Grid, rounds: &Rounds) {
    let Some((lo, hi)) = revisit_range(rounds) else { return };
    let span = (hi - lo).max(1e-9);
    fill_cells(painter, rect, view, grid, |c| {
        let v = rounds.cells.get(c).copied().flatten()?.max_revisit_s?;
        Some(heat_color((v - lo) / span))
    });
    // The scale: a gradient bar from the shortest to the longest interval,
    // over the attribution.
    let (w, h) = (160.0, 10.0);
    let bar = egui::Rect::from_min_size(rect.right_bottom() + egui::vec2(-14.0 - w, -56.0), egui::vec2(w, h));
    let back = bar.expand2(egui::vec2(8.0, 6.0)).union(egui::Rect::from_min_max(
        bar.left_top() + egui::vec2(-8.0, -20.0),
        bar.right_bottom() + egui::vec2(8.0, 18.0),
    ));
    painter.rect_filled(back, 3.0, egui::Color32::from_rgba_unmultiplied(235, 235, 235, 225));
    let steps = 32;
    for k in 0..steps {
        let x0 = bar.left() + w * k as f32 / steps as f32;
        let slice =
            egui::Rect::from_min_max(egui::pos2(x0, bar.top()), egui::pos2(x0 + w / steps as f32 + 0.5, bar.bottom()));
        painter.rect_filled(slice, 0.0, heat_color(f64::from(k) / f64::from(steps - 1)));
    }
    let font = egui::FontId::proportional(11.0);
    painter.text(
        bar.left_top() + egui::vec2(0.0, -3.0),
        egui::Align2::LEFT_BOTTOM,
        "Longest revisit interval",
        font.clone(),
        INK,
    );
    painter.text(bar.left_bottom() + egui::vec2(0.0, 2.0), egui::Align2::LEFT_TOP, clock(lo), font.clone(), INK);
    painter.text(bar.right_bottom() + egui::vec2(0.0, 2.0), egui::Align2::RIGHT_TOP, clock(hi), font, INK);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_heat_ramp_runs_from_light_to_dark_and_clamps() {
        let light = heat_color(0.0);
        let dark = heat_color(1.0);
        assert_eq!(light, egui::Color32::from_rgb(255, 245, 200));
        assert_eq!(dark, egui::Color32::from_rgb(150, 20, 40));
        assert_eq!(heat_color(-1.0), light);
        assert_eq!(heat_color(2.0), dark);
        let sum = |c: egui::Color32| u32::from(c.r()) + u32::from(c.g()) + u32::from(c.b());
        let mut last = u32::MAX;
        for k in 0..=10 {
            let s = sum(heat_color(f64::from(k) / 10.0));
            assert!(s <= last, "darker along the ramp");
            last = s;
        }
    }

    /// A UAV back at its base.
    fn done() -> UavState {
        UavState { at: glam::DVec2::ZERO, activity: Activity::Done, flown_s: 0.0, battery_used: 0.0, cells_flown: 0 }
    }

    #[test]
    fn a_pick_takes_the_nearest_marker_within_reach() {
        let state = done();
        let markers = [
            Marker { uav: 0, at: egui::pos2(10.0, 10.0), state },
            Marker { uav: 1, at: egui::pos2(18.0, 10.0), state },
        ];
        assert_eq!(marker_at(&markers, egui::pos2(16.0, 10.0)).map(|m| m.uav), Some(1));
        assert_eq!(marker_at(&markers, egui::pos2(11.0, 12.0)).map(|m| m.uav), Some(0));
        assert_eq!(marker_at(&markers, egui::pos2(60.0, 10.0)), None);
    }

    #[test]
    fn markers_on_one_spot_are_fanned_out_and_others_stay() {
        let state = done();
        let spot = egui::pos2(100.0, 100.0);
        let mut markers = [
            Marker { uav: 0, at: spot, state },
            Marker { uav: 1, at: spot, state },
            Marker { uav: 2, at: egui::pos2(200.0, 100.0), state },
        ];
        spread(&mut markers);
        assert!(markers[0].at.distance(markers[1].at) > MARKER_PT, "{markers:?}");
        assert!(markers[..2].iter().all(|m| (m.at.distance(spot) - 1.1 * MARKER_PT).abs() < 1e-3));
        assert_eq!(markers[2].at, egui::pos2(200.0, 100.0));
    }
}
