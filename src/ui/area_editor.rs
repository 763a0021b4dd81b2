//! Drawing and editing a polygon area on the map: the boundary and the
//! no-fly zones.
//!
//! - **Draw boundary / Draw no-fly zone**: each click adds a vertex; a click
//!   on the first vertex, Enter or "Finish" closes the polygon; Backspace
//!   removes the last vertex, Escape drops the drawing. A drawing that is not
//!   a valid polygon (fewer than 3 vertices, crossing itself) is shown in
//!   red with the reason and cannot be finished.
//! - **Edit vertices**: drag a vertex to move it, click an edge to insert
//!   one, right-click a vertex (or hover it and press Delete) to remove it.
//!
//! The area is kept in WGS84 (the scenario's [`AreaSpec`]); the map works in
//! the local frame of the scenario's mission. Every edit changes the
//! scenario, so it re-plans live and is one undo step per drag, like any edit.
//! An edit that makes the area invalid leaves the last valid plan on the map;
//! the reason is shown.

use glam::DVec2;
use hexfleet_core::Scenario;
use hexfleet_core::area::{AreaSpec, Ring, validate};
use hexfleet_core::geo::{GeoFrame, LatLon};

use crate::render::scene::MapView;
use crate::ui::map_view::screen_pos;

/// Pick distance for vertices and edges, points.
const PICK_PT: f32 = 8.0;

/// What a click on the map does.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub enum Tool {
    /// Pan and zoom; a click moves the sink.
    #[default]
    Navigate,
    /// Draw a new boundary (replacing the area's).
    DrawBoundary,
    /// Draw a no-fly zone (added to the area's).
    DrawZone,
    /// Move, insert and remove vertices.
    EditVertices,
}

impl Tool {
    /// Every tool, in display order.
    pub const ALL: [Tool; 4] = [Tool::Navigate, Tool::DrawBoundary, Tool::DrawZone, Tool::EditVertices];

    /// The tool's button text.
    pub fn label(self) -> &'static str {
        match self {
            Tool::Navigate => "Navigate",
            Tool::DrawBoundary => "Draw boundary",
            Tool::DrawZone => "Draw no-fly zone",
            Tool::EditVertices => "Edit vertices",
        }
    }
}

/// A vertex of the area: which polygon, which ring, which point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Vertex {
    zone: bool,
    polygon: usize,
    ring: usize,
    index: usize,
}

/// The editor's state (not saved: a drawing is dropped on restart).
#[derive(Debug, Default)]
pub struct AreaEditor {
    /// The active tool.
    pub tool: Tool,
    /// The polygon being drawn, local metres.
    draft: Vec<DVec2>,
    /// The vertex being dragged.
    dragging: Option<Vertex>,
    /// Why the drawing cannot be finished, or why the last finish failed.
    pub problem: Option<String>,
    /// Whether finishing the drawing as it stands was refused.
    refused: bool,
}

/// The rings of `area` as (vertex ref prefix, local points without the closing point).
fn local_rings(area: &AreaSpec, frame: &GeoFrame) -> Vec<(bool, usize, usize, Vec<DVec2>)> {
    let mut out = Vec::new();
    for (zone, polygons) in [(false, &area.boundary), (true, &area.no_fly)] {
        for (p, rings) in polygons.iter().enumerate() {
            for (r, ring) in rings.iter().enumerate() {
                let n = ring.len().saturating_sub(1);
                let points =
                    ring[..n].iter().map(|&[lon_deg, lat_deg]| frame.to_local(LatLon { lat_deg, lon_deg })).collect();
                out.push((zone, p, r, points));
            }
        }
    }
    out
}

fn ring_of(points: &[DVec2], frame: &GeoFrame) -> Ring {
    let mut ring: Ring = points
        .iter()
        .map(|&p| {
            let g = frame.to_wgs84(p);
            [g.lon_deg, g.lat_deg]
        })
        .collect();
    if let Some(&first) = ring.first() {
        ring.push(first);
    }
    ring
}

fn distance_to_segment(p: egui::Pos2, a: egui::Pos2, b: egui::Pos2) -> f32 {
    let ab = b - a;
    let t = if ab.length_sq() > 0.0 { ((p - a).dot(ab) / ab.length_sq()).clamp(0.0, 1.0) } else { 0.0 };
    (a + ab * t).distance(p)
}

impl AreaEditor {
    /// Forgets a drag and a drawing (the area was replaced from outside).
    pub fn reset(&mut self) {
        self.dragging = None;
        self.draft.clear();
        self.refused = false;
        self.problem = None;
    }

    /// Whether a press at `press` would grab a vertex (so the map must not pan).
    pub fn grabs(&self, scenario: &Scenario, view: &MapView, rect: egui::Rect, press: Option<egui::Pos2>) -> bool {
        if self.dragging.is_some() {
            return true;
        }
        self.tool == Tool::EditVertices
            && press.is_some_and(|p| AreaEditor::vertex_at(scenario, view, rect, p).is_some())
    }

    /// Whether clicks belong to the editor (not to the sink).
    pub fn takes_clicks(&self) -> bool {
        self.tool != Tool::Navigate
    }

    fn vertex_at(scenario: &Scenario, view: &MapView, rect: egui::Rect, pos: egui::Pos2) -> Option<Vertex> {
        let area = scenario.area.as_ref()?;
        let frame = GeoFrame::new(&scenario.mission);
        let mut best: Option<(f32, Vertex)> = None;
        for (zone, polygon, ring, points) in local_rings(area, &frame) {
            for (index, &p) in points.iter().enumerate() {
                let d = screen_pos(view, rect, p).distance(pos);
                if d <= PICK_PT && best.is_none_or(|(b, _)| d < b) {
                    best = Some((d, Vertex { zone, polygon, ring, index }));
                }
            }
        }
        best.map(|(_, v)| v)
    }

    fn ring_mut(area: &mut AreaSpec, v: Vertex) -> Option<&mut Ring> {
        let polygons = if v.zone { &mut area.no_fly } else { &mut area.boundary };
        polygons.get_mut(v.polygon)?.get_mut(v.ring)
    }

    /// Handles the map's input and draws the editor's overlay; returns
    /// whether the scenario changed.
    pub fn ui(
        &mut self,
        ui: &egui::Ui,
        response: &egui::Response,
        view: &MapView,
        rect: egui::Rect,
        scenario: &mut Scenario,
    ) -> bool {
        let painter = ui.painter_at(rect);
        let frame = GeoFrame::new(&scenario.mission);
        let to_world = |pos: egui::Pos2| crate::ui::map_view::world_at(view, rect, pos);
        let mut changed = false;
        match self.tool {
            Tool::Navigate => {}
            Tool::DrawBoundary | Tool::DrawZone => {
                changed = self.draw_ui(ui, response, view, rect, scenario, &to_world);
            }
            Tool::EditVertices => changed = self.edit_ui(ui, response, view, rect, scenario, &to_world),
        }
        // The area's rings as they stand (they may be ahead of the plan).
        if self.tool != Tool::Navigate
            && let Some(area) = &scenario.area
        {
            let invalid = area.validate().is_err();
            for (zone, _, _, points) in local_rings(area, &frame) {
                let color = match (invalid, zone) {
                    (true, _) => egui::Color32::from_rgb(220, 30, 30),
                    (false, true) => egui::Color32::from_rgb(150, 0, 40),
                    (false, false) => egui::Color32::from_rgb(40, 44, 52),
                };
                let screen: Vec<egui::Pos2> = points.iter().map(|&p| screen_pos(view, rect, p)).collect();
                painter.add(egui::Shape::closed_line(screen.clone(), egui::Stroke::new(1.0, color)));
                if self.tool == Tool::EditVertices {
                    for s in screen {
                        painter.circle(s, 4.0, egui::Color32::WHITE, egui::Stroke::new(1.5, color));
                    }
                }
            }
        }
        if let Some(problem) = &self.problem {
            painter.text(
                rect.left_bottom() + egui::vec2(12.0, -12.0),
                egui::Align2::LEFT_BOTTOM,
                problem,
                egui::FontId::proportional(14.0),
                egui::Color32::from_rgb(200, 20, 20),
            );
        }
        changed
    }

    fn draw_ui(
        &mut self,
        ui: &egui::Ui,
        response: &egui::Response,
        view: &MapView,
        rect: egui::Rect,
        scenario: &mut Scenario,
        to_world: &dyn Fn(egui::Pos2) -> DVec2,
    ) -> bool {
        let frame = GeoFrame::new(&scenario.mission);
        let mut finish = ui.input(|i| i.key_pressed(egui::Key::Enter));
        if ui.input(|i| i.key_pressed(egui::Key::Escape)) {
            self.draft.clear();
            self.problem = None;
            self.refused = false;
        }
        if ui.input(|i| i.key_pressed(egui::Key::Backspace)) {
            self.draft.pop();
            self.refused = false;
        }
        if response.clicked()
            && let Some(pos) = response.interact_pointer_pos()
        {
            let closes = self.draft.len() >= 3
                && self.draft.first().is_some_and(|&f| screen_pos(view, rect, f).distance(pos) <= PICK_PT);
            if closes {
                finish = true;
            } else {
                self.draft.push(to_world(pos));
                self.refused = false;
            }
        }
        // Validity of the drawing as it stands.
        let ring = ring_of(&self.draft, &frame);
        let check = if self.draft.len() < 3 {
            Err(format!("{} vertices: a polygon needs at least 3", self.draft.len()))
        } else {
            validate::check_polygon("the drawn polygon", &hexfleet_core::area::polygon_of(&vec![ring.clone()]))
                .map_err(|e| e.to_string())
        };
        let painter = ui.painter_at(rect);
        let color =
            if check.is_ok() { egui::Color32::from_rgb(20, 90, 200) } else { egui::Color32::from_rgb(220, 30, 30) };
        let mut screen: Vec<egui::Pos2> = self.draft.iter().map(|&p| screen_pos(view, rect, p)).collect();
        if let Some(hover) = response.hover_pos() {
            screen.push(hover);
        }
        painter.add(egui::Shape::line(screen.clone(), egui::Stroke::new(2.0, color)));
        for s in &screen[..self.draft.len()] {
            painter.circle_filled(*s, 3.5, color);
        }
        self.refused |= finish && check.is_err();
        self.problem = match &check {
            _ if self.draft.is_empty() => None,
            Err(reason) if self.refused => Some(format!("cannot finish: {reason}")),
            Err(reason) => Some(reason.clone()),
            Ok(()) => None,
        };
        if !finish || self.draft.is_empty() || check.is_err() {
            return false;
        }
        if self.tool == Tool::DrawBoundary {
            let area = scenario.area.get_or_insert_with(|| AreaSpec {
                boundary: Vec::new(),
                no_fly: Vec::new(),
                no_fly_margin_m: 0.0,
            });
            area.boundary = vec![vec![ring]];
        } else {
            let Some(area) = scenario.area.as_mut() else {
                self.problem = Some("draw or open a boundary first".into());
                return false;
            };
            area.no_fly.push(vec![ring]);
        }
        scenario.sink = None;
        let _ = scenario.fit_extent();
        self.draft.clear();
        self.problem = None;
        true
    }

    fn edit_ui(
        &mut self,
        ui: &egui::Ui,
        response: &egui::Response,
        view: &MapView,
        rect: egui::Rect,
        scenario: &mut Scenario,
        to_world: &dyn Fn(egui::Pos2) -> DVec2,
    ) -> bool {
        let frame = GeoFrame::new(&scenario.mission);
        let mut changed = false;
        if response.drag_started()
            && let Some(press) = ui.input(|i| i.pointer.press_origin())
        {
            self.dragging = AreaEditor::vertex_at(scenario, view, rect, press);
        }
        if let (Some(v), Some(pos)) = (self.dragging, response.interact_pointer_pos())
            && response.dragged()
            && let Some(area) = scenario.area.as_mut()
            && let Some(ring) = AreaEditor::ring_mut(area, v)
        {
            let g = frame.to_wgs84(to_world(pos));
            let n = ring.len();
            if let Some(vertex) = ring.get_mut(v.index).filter(|_| v.index + 1 < n) {
                *vertex = [g.lon_deg, g.lat_deg];
                if v.index == 0 {
                    ring[n - 1] = ring[0];
                }
                changed = true;
            } else {
                self.dragging = None; // the ring changed under the drag
            }
        }
        if response.drag_stopped() {
            self.dragging = None;
        }
        let hovered = response.hover_pos().and_then(|p| AreaEditor::vertex_at(scenario, view, rect, p));
        let remove = if response.secondary_clicked() {
            response.interact_pointer_pos().and_then(|p| AreaEditor::vertex_at(scenario, view, rect, p))
        } else if ui.input(|i| i.key_pressed(egui::Key::Delete)) {
            hovered
        } else {
            None
        };
        if let Some(v) = remove
            && let Some(area) = scenario.area.as_mut()
            && let Some(ring) = AreaEditor::ring_mut(area, v)
        {
            if ring.len() > 4 && v.index + 1 < ring.len() {
                ring.remove(v.index);
                self.dragging = None;
                if v.index == 0 {
                    let n = ring.len();
                    ring[n - 1] = ring[0];
                }
                changed = true;
            } else {
                self.problem = Some("a polygon keeps at least 3 vertices".into());
            }
        }
        if response.clicked()
            && hovered.is_none()
            && let Some(pos) = response.interact_pointer_pos()
            && let Some(area) = scenario.area.as_mut()
        {
            // Insert a vertex into the nearest edge within reach.
            let mut best: Option<(f32, Vertex)> = None;
            for (zone, polygon, ring, points) in local_rings(area, &frame) {
                let n = points.len();
                for index in 0..n {
                    let (a, b) =
                        (screen_pos(view, rect, points[index]), screen_pos(view, rect, points[(index + 1) % n]));
                    let d = distance_to_segment(pos, a, b);
                    if d <= PICK_PT && best.is_none_or(|(bd, _)| d < bd) {
                        best = Some((d, Vertex { zone, polygon, ring, index }));
                    }
                }
            }
            if let Some((_, v)) = best
                && let Some(ring) = AreaEditor::ring_mut(area, v)
            {
                let g = frame.to_wgs84(to_world(pos));
                ring.insert((v.index + 1).min(ring.len()), [g.lon_deg, g.lat_deg]);
                self.dragging = None;
                changed = true;
            }
        }
        if changed {
            self.problem = scenario.area.as_ref().and_then(|a| a.validate().err()).map(|e| format!("invalid: {e}"));
        }
        changed
    }
}

/// The area section of the scenario panel: the shape, the polygon's
/// summary, the margin and the tools. Returns whether the scenario changed.
pub fn panel_ui(ui: &mut egui::Ui, scenario: &mut Scenario, editor: &mut AreaEditor) -> bool {
    let mut changed = false;
    ui.horizontal(|ui| {
        ui.label("Area");
        let polygon = scenario.area.is_some();
        if ui.selectable_label(!polygon, "Rectangle").clicked() && polygon {
            scenario.area = None;
            scenario.sink = None;
            editor.tool = Tool::Navigate;
            changed = true;
        }
        if ui
            .selectable_label(polygon, "Polygon")
            .on_hover_text("Open a GeoJSON or KML area (File menu) or draw one on the map")
            .clicked()
            && !polygon
        {
            editor.tool = Tool::DrawBoundary;
        }
    });
    if let Some(area) = scenario.area.as_mut() {
        let vertices: usize = area.boundary.iter().flatten().map(|r| r.len().saturating_sub(1)).sum();
        ui.label(format!(
            "{} boundary polygon(s), {vertices} vertices; {} no-fly zone(s)",
            area.boundary.len(),
            area.no_fly.len()
        ));
        ui.horizontal(|ui| {
            let label = ui.label("No-fly margin");
            let margin = egui::DragValue::new(&mut area.no_fly_margin_m)
                .range(hexfleet_core::limits::NO_FLY_MARGIN_M)
                .clamp_existing_to_range(false)
                .update_while_editing(false)
                .speed(0.5)
                .suffix(" m");
            changed |= ui.add(margin).labelled_by(label.id).changed();
        });
        ui.horizontal(|ui| {
            if ui.add_enabled(!area.no_fly.is_empty(), egui::Button::new("Remove zones")).clicked() {
                area.no_fly.clear();
                changed = true;
            }
        });
    }
    ui.horizontal_wrapped(|ui| {
        for tool in Tool::ALL {
            let enabled = match tool {
                Tool::DrawZone | Tool::EditVertices => scenario.area.is_some(),
                _ => true,
            };
            let button = ui.add_enabled(enabled, egui::Button::selectable(editor.tool == tool, tool.label()));
            if button.clicked() {
                // Keys (Enter, Delete, Backspace) belong to the map's editor now.
                button.surrender_focus();
                editor.tool = tool;
                editor.draft.clear();
                editor.problem = None;
            }
        }
    });
    if matches!(editor.tool, Tool::DrawBoundary | Tool::DrawZone) {
        ui.label(egui::RichText::new("Click to add vertices; click the first one or press Enter to finish.").weak());
    } else if editor.tool == Tool::EditVertices {
        ui.label(egui::RichText::new("Drag a vertex; click an edge to insert one; right-click to remove.").weak());
    }
    changed
}
