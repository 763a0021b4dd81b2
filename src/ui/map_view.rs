//! The map: pan (drag), zoom (wheel or pinch, around the cursor), hover
//! tooltip, click to move the sink. The drawing itself is the wgpu renderer's.

use std::sync::Arc;

use glam::DVec2;
use hexfleet_core::assign::UavId;
use hexfleet_core::grid::{CellId, Grid};

use crate::render::egui_bridge;
use crate::render::palette;
use crate::render::scene::{MapView, Scene};
use crate::tiles::TileStore;
use crate::tiles::layer::{Drawn, TileLayer};
use crate::ui::map_overlay;
use crate::ui::terrain_layer::TerrainLayer;
use crate::ui::{mission_layer, uav_menu};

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
    /// The elevation model open, for the height under the cursor.
    pub dem: Option<&'a hexfleet_core::terrain::Dem>,
    /// The scenario's camera, for the hovered cell's photo footprint.
    pub camera: Option<&'a hexfleet_core::camera::CameraSetting>,
    /// The mission at a moment, drawn over the plan (`None`: the plan as planned).
    pub moment: Option<MapMoment<'a>>,
    /// The plan flown in rounds: the cells coloured by their longest revisit interval.
    pub heat: Option<&'a hexfleet_core::rounds::Rounds>,
    /// A points mission's points (their names show on hover).
    pub points: Option<&'a [hexfleet_core::points::PointOfInterest]>,
}

/// The mission at a moment, as the map draws it.
#[derive(Clone, Copy)]
pub struct MapMoment<'a> {
    /// The plan's tracks.
    pub motion: &'a hexfleet_core::motion::Motion,
    /// The moment, seconds from the mission's start.
    pub t_s: f64,
    /// The plan (its UAVs' names).
    pub plan: &'a hexfleet_core::Plan,
}

impl MapMoment<'_> {
    /// UAV `uav`'s name.
    pub fn name(&self, uav: usize) -> String {
        self.plan.metrics.per_uav.get(uav).map_or_else(|| format!("UAV {uav}"), |u| u.name.clone())
    }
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
    /// What the tile layer drew, if it is on.
    pub tiles: Option<Drawn>,
    /// What a UAV's menu on the map asked for.
    pub asked: Option<crate::ui::uav_menu::Asked>,
}

fn dvec(v: egui::Vec2) -> DVec2 {
    DVec2::new(f64::from(v.x), f64::from(v.y))
}

/// The map as a tool on it sees it in a frame: its response, view and rectangle.
#[derive(Clone, Copy)]
pub struct MapFrame<'a> {
    /// The map's response this frame.
    pub response: &'a egui::Response,
    /// How the map is viewed.
    pub view: &'a MapView,
    /// The map's rectangle, in points.
    pub rect: egui::Rect,
}

/// The world point under screen position `pos` in `rect` under `view`.
pub fn world_at(view: &MapView, rect: egui::Rect, pos: egui::Pos2) -> DVec2 {
    view.world_from_screen(dvec(pos - rect.center()))
}

/// Screen position of world point `p` in `rect` under `view`.
pub fn screen_pos(view: &MapView, rect: egui::Rect, p: DVec2) -> egui::Pos2 {
    let s = view.screen_from_world(p);
    rect.center() + egui::vec2(s.x as f32, s.y as f32)
}

/// Opacity of the cells over a map background.
pub const CELL_ALPHA_OVER_TILES: f32 = 0.6;
/// The map's notice while tiles do not come.
pub const TILES_UNAVAILABLE: &str = "tiles unavailable";

/// The map background: the tile layer and the store it draws from.
pub type Tiles<'a> = (&'a mut TileLayer, &'a mut TileStore);

/// The terrain's shading and the extent it covers (local metres).
pub type Shading<'a> = (&'a mut TerrainLayer, (DVec2, DVec2));

/// Paints the map's picture in `rect`: the background (tiles, if any), the
/// terrain's shading (if given), the cells and tours, the graticule, the
/// scale bar, the north arrow and the attribution. The app's map and
/// exported images both draw through here.
pub fn paint_picture(
    painter: &egui::Painter,
    rect: egui::Rect,
    view: &MapView,
    scene: &Arc<Scene>,
    mission: &hexfleet_core::mission::Mission,
    tiles: Option<Tiles<'_>>,
    shading: Option<Shading<'_>>,
) -> Option<Drawn> {
    let [r, g, b, _] = palette::BACKGROUND;
    painter.rect_filled(rect, 0.0, egui::Color32::from_rgb(r, g, b));
    let mut attribution = None;
    let mut notice = None;
    let drawn = tiles.map(|(layer, store)| {
        let drawn = layer.paint(painter, rect, view, mission, store);
        attribution = Some(store.source().attribution.clone());
        notice = store.unavailable().map(|_| TILES_UNAVAILABLE);
        drawn
    });
    let shaded = shading.is_some_and(|(layer, extent)| layer.paint(painter, rect, view, mission, extent));
    // Translucent cells only over tiles or terrain actually drawn: offline the map looks as without tiles.
    let alpha = if shaded || drawn.is_some_and(|d| d.exact + d.coarser > 0) { CELL_ALPHA_OVER_TILES } else { 1.0 };
    let size_pt = dvec(rect.size());
    let uniform = view.uniform_with(size_pt, painter.ctx().pixels_per_point(), scene.hex_radius_m, alpha);
    egui_bridge::paint_map(painter, rect, Arc::clone(scene), uniform);
    let frame = hexfleet_core::geo::GeoFrame::new(mission);
    map_overlay::graticule(painter, rect, view, &frame);
    map_overlay::scale_bar(painter, rect, view);
    map_overlay::north_arrow(painter, rect, view, &frame);
    if let Some(wind) = mission.wind.as_ref().filter(|w| !w.is_calm()) {
        map_overlay::wind_arrow(painter, rect, view, &frame, wind);
    }
    map_overlay::attribution(painter, rect, attribution.as_deref(), notice);
    drawn
}

/// The mission at `moment` over the map: the layer, the UAVs' menu and,
/// over a marker, what its UAV does (`picks`: the markers take clicks).
/// Returns what the menu asked for and
/// whether the pointer is over a marker.
fn moment_ui(
    painter: &egui::Painter,
    map: MapFrame<'_>,
    grid: &Grid,
    moment: &MapMoment<'_>,
    picks: bool,
) -> (Option<uav_menu::Asked>, bool) {
    let markers = mission_layer::paint(painter, map.rect, map.view, grid, moment.motion, moment.t_s);
    if !picks {
        return (None, false); // an editor takes the map's clicks: the UAVs are drawn, not picked
    }
    let pick = |p: egui::Pos2| mission_layer::marker_at(&markers, p).map(|m| m.uav);
    let asked = uav_menu::context_menu(map.response, pick, |ui, u| {
        uav_menu::entries_ui(ui, (u, &moment.name(u)), &moment.motion.uav_at(u, moment.t_s), moment.t_s)
    });
    let Some(m) = map.response.hover_pos().and_then(|p| mission_layer::marker_at(&markers, p)) else {
        return (asked, false);
    };
    let text = mission_layer::describe(&moment.name(m.uav), &m.state);
    map.response.clone().on_hover_ui_at_pointer(|ui| {
        ui.label(text);
        ui.weak("Right-click: lost here, back now");
    });
    (asked, true)
}

/// The height of the ground at `g`, with an elevation model open.
fn ground_text(input: &MapInput<'_>, g: hexfleet_core::geo::LatLon) -> Option<String> {
    input.dem.map(|dem| match dem.height(g) {
        Ok(h) => format!("ground {h:.1} m"),
        Err(_) => "ground: not in the elevation model".to_string(),
    })
}

/// The name and owner of a points mission's point under the pointer.
fn point_ui(ui: &mut egui::Ui, input: &MapInput<'_>, cell: Option<CellId>) {
    let Some((c, p)) = input.points.zip(cell).and_then(|(pts, c)| pts.get(c as usize).map(|p| (c, p))) else {
        return;
    };
    ui.strong(p.name.clone().unwrap_or_else(|| format!("point {}", c + 1)));
    let owner = input.owner.get(c as usize).copied().flatten();
    ui.label(owner.map_or_else(|| "not assigned yet".to_string(), |u| format!("UAV {u}")));
}

/// Shows the map filling `ui`'s remaining space, over `tiles` and the
/// terrain's `shading` if given.
pub fn map_ui(
    ui: &mut egui::Ui,
    view: &mut MapView,
    input: &MapInput<'_>,
    tiles: Option<Tiles<'_>>,
    shading: Option<Shading<'_>>,
) -> MapResponse {
    let rect = ui.available_rect_before_wrap();
    let response = ui.allocate_rect(rect, egui::Sense::click_and_drag());
    let painter = ui.painter_at(rect);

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

    let drawn = paint_picture(&painter, rect, view, input.scene, input.mission, tiles, shading);
    if !input.gpu {
        painter.text(
            rect.center(),
            egui::Align2::CENTER_CENTER,
            "No GPU renderer: the map needs wgpu.",
            egui::FontId::proportional(16.0),
            egui::Color32::DARK_RED,
        );
    }

    let frame = hexfleet_core::geo::GeoFrame::new(input.mission);
    if let Some(pos) = response.hover_pos() {
        map_overlay::cursor_position(&painter, rect, frame.to_wgs84(view.world_from_screen(dvec(pos - rect.center()))));
    }
    let mut out =
        MapResponse { clicked: None, rect: Some(rect), response: Some(response.clone()), tiles: drawn, asked: None };
    let Some(grid) = input.grid else { return out };
    if let Some(heat) = input.heat {
        mission_layer::paint_heat(&painter, rect, view, grid, heat);
    }
    if let Some(moment) = &input.moment {
        let over_marker;
        let map = MapFrame { response: &response, view, rect };
        (out.asked, over_marker) = moment_ui(&painter, map, grid, moment, input.click_sets_sink);
        if over_marker {
            return out; // a click on a marker is not a sink click
        }
    }
    let cell_under = |pos: egui::Pos2| grid.locate(view.world_from_screen(dvec(pos - rect.center())));
    if response.clicked()
        && input.click_sets_sink
        && let Some(cell) = response.interact_pointer_pos().and_then(cell_under)
    {
        out.clicked = Some(cell);
    }
    let lat_lon = |pos: egui::Pos2| {
        let g = frame.to_wgs84(view.world_from_screen(dvec(pos - rect.center())));
        format!("{:.6}, {:.6}", g.lat_deg, g.lon_deg)
    };
    // The height of the ground under the cursor, with a model open.
    let ground =
        |pos: egui::Pos2| ground_text(input, frame.to_wgs84(view.world_from_screen(dvec(pos - rect.center()))));
    if let (Some(setting), Some(cell)) = (input.camera, response.hover_pos().and_then(cell_under)) {
        let altitude = input.mission.altitude_m;
        let orientation = setting.fit(altitude).orientation;
        let photo = |c: CellId| hexfleet_core::camera::footprint(setting, orientation, grid.centre(c), altitude);
        let neighbours: Vec<_> = grid.neighbours(cell).map(photo).collect();
        map_overlay::photo_footprints(&painter, rect, view, &photo(cell), &neighbours);
    }
    if let Some(pos) = response.hover_pos().filter(|_| !input.click_sets_sink) {
        response.clone().on_hover_ui_at_pointer(|ui| {
            point_ui(ui, input, cell_under(pos));
            ui.label(lat_lon(pos));
            if let Some(text) = ground(pos) {
                ui.label(text);
            }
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
            if let Some(text) = ground(pos) {
                ui.label(text);
            }
            ui.label(owner);
        });
    }
    out
}
