//! The bases editor: the Bases section of the scenario panel (each base
//! renamed or removed there) and the bases on the map (a click adds one
//! after *Add a base*, a drag moves one, Delete removes the selected one,
//! a double-click renames it). Every change is a scenario edit, so undo
//! and redo cover it.

use glam::DVec2;
use hexfleet_core::Scenario;
use hexfleet_core::base::{Base, BaseSpec, Place, default_name};
use hexfleet_core::grid::CellId;

use crate::render::scene::MapView;
use crate::ui::map_view::{MapFrame, screen_pos};

/// How near a base's marker a press picks it, points.
const PICK_PT: f32 = 14.0;

/// What the bases editor holds between frames.
#[derive(Debug, Clone, Default)]
pub struct BasesEditor {
    /// Whether the next click on the map adds a base.
    pub adding: bool,
    /// The base selected on the map (an index into the scenario's bases).
    pub selected: Option<usize>,
    /// The base being dragged, and where it is now (local metres).
    dragging: Option<(usize, DVec2)>,
    /// The base whose name field takes the keyboard next frame.
    focus_name: Option<usize>,
}

/// Where a base is, in words.
fn place_label(place: &Place) -> String {
    match *place {
        Place::Cell(cell) => format!("cell {cell}"),
        Place::LatLon { lat_deg, lon_deg } => format!("{lat_deg:.5}, {lon_deg:.5}"),
        Place::Local { x_m, y_m } => format!("x {x_m:.0} m, y {y_m:.0} m"),
    }
}

/// Removes base `k`; one base left at a cell is the sink again.
fn remove_base(scenario: &mut Scenario, k: usize) {
    if k >= scenario.bases.len() {
        return;
    }
    scenario.bases.remove(k);
    if let [only] = scenario.bases.as_slice()
        && let Place::Cell(cell) = only.at
    {
        scenario.sink = Some(cell);
        scenario.bases.clear();
    }
    scenario.uavs_per_base.clear();
}

/// Adds a base at local point `at` of `scenario` (the sink, at `sink`,
/// becomes the first base where there was only the sink).
pub fn add_base(scenario: &mut Scenario, sink: CellId, at: DVec2) {
    if scenario.bases.is_empty() {
        scenario.bases.push(BaseSpec {
            name: default_name(0),
            at: Place::Cell(scenario.sink.unwrap_or(sink)),
            pads: None,
        });
    }
    let mut k = scenario.bases.len();
    while scenario.bases.iter().any(|b| b.name == default_name(k)) {
        k += 1;
    }
    scenario.bases.push(BaseSpec { name: default_name(k), at: Place::Local { x_m: at.x, y_m: at.y }, pads: None });
    scenario.uavs_per_base.clear();
}

impl BasesEditor {
    /// The Bases section. Returns whether the scenario changed.
    pub fn panel_ui(&mut self, ui: &mut egui::Ui, scenario: &mut Scenario) -> bool {
        let before = scenario.bases.clone();
        egui::CollapsingHeader::new("Bases").id_salt("bases").default_open(true).show(ui, |ui| {
            if scenario.bases.is_empty() {
                ui.label("One base, at the sink.");
            }
            let mut remove = None;
            for (k, base) in scenario.bases.iter_mut().enumerate() {
                ui.horizontal(|ui| {
                    let name = ui
                        .add(egui::TextEdit::singleline(&mut base.name).desired_width(150.0).id_salt(("base_name", k)))
                        .on_hover_text("The base's name");
                    if self.focus_name == Some(k) {
                        name.request_focus();
                        self.focus_name = None;
                    }
                    if ui.small_button("Remove").on_hover_text(format!("Remove {}", base.name)).clicked() {
                        remove = Some(k);
                    }
                });
                let place = egui::RichText::new(place_label(&base.at)).small();
                ui.label(if self.selected == Some(k) { place.strong() } else { place.weak() });
            }
            if let Some(k) = remove {
                remove_base(scenario, k);
                self.selected = None;
            }
            let label = if self.adding { "Click the map to place it…" } else { "Add a base" };
            let hint = "Then click the map, inside the area or beside it; drag a base to move it, Delete removes the selected one, a double-click renames it";
            if ui.selectable_label(self.adding, label).on_hover_text(hint).clicked() {
                self.adding = !self.adding;
            }
        });
        scenario.bases != before
    }

    /// The base whose marker is under `pos`, if any.
    fn base_at(bases: &[Base], view: &MapView, rect: egui::Rect, pos: egui::Pos2) -> Option<usize> {
        let mut best: Option<(f32, usize)> = None;
        for (k, b) in bases.iter().enumerate() {
            let d = screen_pos(view, rect, b.point()).distance(pos);
            if d <= PICK_PT && best.is_none_or(|(e, _)| d < e) {
                best = Some((d, k));
            }
        }
        best.map(|(_, k)| k)
    }

    /// Whether a press at `press` grabs a base (the map does not pan then).
    pub fn grabs(&self, bases: &[Base], view: &MapView, rect: egui::Rect, press: Option<egui::Pos2>) -> bool {
        self.dragging.is_some()
            || (crate::ui::map_overlay::marks_bases(bases)
                && press.is_some_and(|p| BasesEditor::base_at(bases, view, rect, p).is_some()))
    }

    /// Whether clicks belong to the editor (not to the sink).
    pub fn takes_clicks(&self, scenario: &Scenario) -> bool {
        self.adding || !scenario.bases.is_empty()
    }

    /// Handles the map's input on the bases (`shown`: as the plan resolved
    /// them) and draws them; returns whether the scenario changed.
    pub fn map_ui(
        &mut self,
        ui: &egui::Ui,
        map: MapFrame<'_>,
        scenario: &mut Scenario,
        (shown, sink): (&[Base], CellId),
    ) -> bool {
        let MapFrame { response, view, rect } = map;
        let to_world = |pos: egui::Pos2| crate::ui::map_view::world_at(view, rect, pos);
        let before = scenario.bases.clone();
        let marked = crate::ui::map_overlay::marks_bases(shown) && shown.len() == scenario.bases.len();
        let pointer = response.interact_pointer_pos();
        if self.adding {
            if response.clicked()
                && let Some(pos) = pointer
            {
                add_base(scenario, sink, to_world(pos));
                self.adding = false;
                self.selected = Some(scenario.bases.len() - 1);
            }
        } else if marked {
            let origin = ui.input(|i| i.pointer.press_origin());
            if response.drag_started()
                && let Some(k) = origin.and_then(|p| BasesEditor::base_at(shown, view, rect, p))
            {
                self.dragging = Some((k, shown[k].point()));
                self.selected = Some(k);
            }
            if let Some((k, _)) = self.dragging {
                if let Some(pos) = pointer {
                    self.dragging = Some((k, to_world(pos)));
                }
                if response.drag_stopped() {
                    if let (Some((_, at)), Some(base)) = (self.dragging, scenario.bases.get_mut(k)) {
                        base.at = Place::Local { x_m: at.x, y_m: at.y };
                    }
                    self.dragging = None;
                }
            }
            if response.clicked() {
                self.selected = pointer.and_then(|p| BasesEditor::base_at(shown, view, rect, p));
            }
            if response.double_clicked()
                && let Some(k) = pointer.and_then(|p| BasesEditor::base_at(shown, view, rect, p))
            {
                self.selected = Some(k);
                self.focus_name = Some(k);
            }
            let typing = ui.ctx().egui_wants_keyboard_input();
            if !typing
                && ui.input(|i| i.key_pressed(egui::Key::Delete) || i.key_pressed(egui::Key::Backspace))
                && let Some(k) = self.selected.take()
            {
                remove_base(scenario, k);
            }
        }
        if self.selected.is_some_and(|k| k >= scenario.bases.len()) {
            self.selected = None;
        }
        // The markers: where the plan has them, the dragged one under the pointer.
        let mut drawn = shown.to_vec();
        if let Some((k, at)) = self.dragging
            && let Some(b) = drawn.get_mut(k)
        {
            (b.x_m, b.y_m) = (at.x, at.y);
        }
        crate::ui::map_overlay::bases(&ui.painter_at(rect), rect, view, &drawn, self.selected);
        scenario.bases != before
    }
}
