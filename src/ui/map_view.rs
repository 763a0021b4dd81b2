//! The map: pan (drag), zoom (wheel or pinch, around the cursor), hover
//! tooltip, click to move the sink. The drawing itself is the wgpu renderer's.

use std::sync::Arc;

use glam::DVec2;
use hexfleet_core::assign::UavId;
use hexfleet_core::grid::{CellId, Grid};

use crate::render::egui_bridge;
use crate::render::palette;
use crate::render::scene::{MapView, Scene};

/// What the map reads.
pub struct MapInput<'a> {
    /// The grid shown, if any.
    pub grid: Option<&'a Arc<Grid>>,
    /// Owners as shown.
    pub owner: &'a [Option<UavId>],
    /// The sink shown.
    pub sink: CellId,
    /// The instances to draw.
    pub scene: &'a Arc<Scene>,
    /// Whether a wgpu renderer is there to draw them.
    pub gpu: bool,
    /// Whether a drag pans the map (not while the area editor holds a vertex).
    pub pan: bool,
    /// Whether a click picks the sink (not while an area tool takes clicks).
    pub click_sets_sink: bool,
    /// The geo-reference, for the cursor's latitude and longitude.
    pub mission: &'a hexfleet_core::mission::Mission,
}

/// What happened on the map this frame.
#[derive(Debug, Default, Clone)]
pub struct MapResponse {
    /// A cell was clicked (make it the sink).
    pub clicked: Option<CellId>,
    /// The map's rectangle, in points.
    pub rect: Option<egui::Rect>,
    /// The map's response, for the area editor.
    pub response: Option<egui::Response>,
}

fn dvec(v: egui::Vec2) -> DVec2 {
    DVec2::new(f64::from(v.x), f64::from(v.y))
}

/// Screen position of world point `p` in `rect` under `view`.
pub fn screen_pos(view: &MapView, rect: egui::Rect, p: DVec2) -> egui::Pos2 {
    let s = view.screen_from_world(p);
    rect.center() + egui::vec2(s.x as f32, s.y as f32)
}

/// Shows the map filling `ui`'s remaining space.
pub fn map_ui(ui: &mut egui::Ui, view: &mut MapView, input: &MapInput<'_>) -> MapResponse {
    let rect = ui.available_rect_before_wrap();
    let response = ui.allocate_rect(rect, egui::Sense::click_and_drag());
    let painter = ui.painter_at(rect);
    let [r, g, b, _] = palette::BACKGROUND;
    painter.rect_filled(rect, 0.0, egui::Color32::from_rgb(r, g, b));

    if response.dragged() && input.pan {
        view.pan(dvec(response.drag_delta()));
    }
    if response.hovered() {
        let (scroll, zoom) = ui.input(|i| (i.smooth_scroll_delta.y, i.zoom_delta()));
        let factor = f64::from(zoom) * (f64::from(scroll) * 0.002).exp();
        if (factor - 1.0).abs() > 1e-6
            && let Some(pointer) = response.hover_pos()
        {
            view.zoom_around(dvec(pointer - rect.center()), factor);
        }
    }

    let size_pt = dvec(rect.size());
    let uniform = view.uniform(size_pt, ui.ctx().pixels_per_point(), input.scene.hex_radius_m);
    if input.gpu {
        egui_bridge::paint_map(&painter, rect, Arc::clone(input.scene), uniform);
    } else {
        painter.text(
            rect.center(),
            egui::Align2::CENTER_CENTER,
            "No GPU renderer: the map needs wgpu.",
            egui::FontId::proportional(16.0),
            egui::Color32::DARK_RED,
        );
    }

    let mut out = MapResponse { clicked: None, rect: Some(rect), response: Some(response.clone()) };
    let Some(grid) = input.grid else { return out };
    let cell_under = |pos: egui::Pos2| grid.locate(view.world_from_screen(dvec(pos - rect.center())));
    if response.clicked()
        && input.click_sets_sink
        && let Some(cell) = response.interact_pointer_pos().and_then(cell_under)
    {
        out.clicked = Some(cell);
    }
    let frame = hexfleet_core::geo::GeoFrame::new(input.mission);
    let lat_lon = |pos: egui::Pos2| {
        let g = frame.to_wgs84(view.world_from_screen(dvec(pos - rect.center())));
        format!("{:.6}, {:.6}", g.lat_deg, g.lon_deg)
    };
    if let Some(pos) = response.hover_pos().filter(|_| !input.click_sets_sink) {
        response.clone().on_hover_ui_at_pointer(|ui| {
            ui.label(lat_lon(pos));
        });
        return out;
    }
    if let Some(pos) = response.hover_pos()
        && let Some(cell) = cell_under(pos)
    {
        let c = grid.centre(cell);
        let owner = if cell == input.sink {
            "sink".to_string()
        } else {
            match input.owner.get(cell as usize).copied().flatten() {
                Some(uav) => format!("UAV {uav}"),
                None => "not assigned yet".to_string(),
            }
        };
        response.on_hover_ui_at_pointer(|ui| {
            ui.label(format!("cell {cell}"));
            ui.label(format!("x {:.1} m, y {:.1} m", c.x, c.y));
            ui.label(format!("lat, lon {}", lat_lon(pos)));
            ui.label(owner);
        });
    }
    out
}
