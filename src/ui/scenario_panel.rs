//! The left panel: scenario inputs and run controls.

//!
//! Every numeric input offers exactly the core's range ([`hexfleet_core::limits`])
//! and never clamps a value it merely shows: a plan loaded from a file stays
//! as it is until the user edits it.

use hexfleet_core::limits::{self, MAX_UAVS};
use hexfleet_core::mission::{Firmware, Mission};
use hexfleet_core::{Layout, Method, Scenario};

use crate::settings::Settings;

/// A drag value over `range` that leaves a shown value alone.
fn drag<'a>(value: &'a mut f64, range: std::ops::RangeInclusive<f64>, speed: f64, suffix: &str) -> egui::DragValue<'a> {
    egui::DragValue::new(value)
        .range(range)
        .clamp_existing_to_range(false)
        .update_while_editing(false)
        .speed(speed)
        .suffix(suffix)
}

/// Scenario inputs; returns whether any changed.
pub fn scenario_ui(ui: &mut egui::Ui, scenario: &mut Scenario) -> bool {
    let before = scenario.clone();
    egui::Grid::new("scenario_grid").num_columns(2).spacing([8.0, 6.0]).show(ui, |ui| {
        // A polygon area's extent follows its rings: nothing to edit here.
        if scenario.area.is_none() {
            let label = ui.label("Length (x)");
            ui.add(drag(&mut scenario.length_m, limits::SIDE_M, 2.0, " m")).labelled_by(label.id);
            ui.end_row();
            let label = ui.label("Width (y)");
            ui.add(drag(&mut scenario.width_m, limits::SIDE_M, 2.0, " m")).labelled_by(label.id);
            ui.end_row();
        }
        let label = ui.label("Sensing radius");
        ui.add(drag(&mut scenario.radius_m, limits::RADIUS_M, 0.2, " m")).labelled_by(label.id);
        ui.end_row();
        let label = ui.label("Layout");
        egui::ComboBox::from_id_salt("layout")
            .selected_text(scenario.layout.name())
            .show_ui(ui, |ui| {
                for layout in Layout::ALL {
                    ui.selectable_value(&mut scenario.layout, layout, layout.name());
                }
            })
            .response
            .labelled_by(label.id);
        ui.end_row();
        let label = ui.label("UAVs");
        ui.horizontal(|ui| {
            ui.spacing_mut().slider_width = 80.0;
            ui.add(
                egui::Slider::new(&mut scenario.uavs, limits::UAVS)
                    .logarithmic(true)
                    .clamping(egui::SliderClamping::Edits),
            )
            .labelled_by(label.id);
            if ui.small_button("-").on_hover_text("One UAV fewer").clicked() {
                scenario.uavs = scenario.uavs.saturating_sub(1).max(*limits::UAVS.start());
            }
            if ui.small_button("+").on_hover_text("One UAV more").clicked() {
                scenario.uavs = (scenario.uavs + 1).min(MAX_UAVS);
            }
        });
        ui.end_row();
        let label = ui.label("Method");
        egui::ComboBox::from_id_salt("method")
            .selected_text(method_label(scenario.method))
            .show_ui(ui, |ui| {
                for method in Method::ALL {
                    ui.selectable_value(&mut scenario.method, method, method_label(method));
                }
            })
            .response
            .labelled_by(label.id);
        ui.end_row();
        ui.label("Sink");
        ui.horizontal(|ui| {
            match scenario.sink {
                Some(cell) => ui.label(format!("cell {cell}")),
                None => ui.label("centre"),
            };
            if scenario.sink.is_some()
                && ui.small_button("centre").on_hover_text("Put the sink back at the centre").clicked()
            {
                scenario.sink = None;
            }
        });
        ui.end_row();
    });
    ui.label(egui::RichText::new("Click a cell on the map to make it the sink.").small().weak());
    egui::CollapsingHeader::new("Mission").id_salt("mission").show(ui, |ui| mission_ui(ui, &mut scenario.mission));
    *scenario != before
}

/// Geo-reference and flight parameters.
fn mission_ui(ui: &mut egui::Ui, m: &mut Mission) {
    egui::Grid::new("mission_grid").num_columns(2).spacing([8.0, 6.0]).show(ui, |ui| {
        let row = |ui: &mut egui::Ui,
                   name: &str,
                   value: &mut f64,
                   range: std::ops::RangeInclusive<f64>,
                   speed: f64,
                   suffix: &str,
                   decimals: usize| {
            let label = ui.label(name);
            ui.add(drag(value, range, speed, suffix).max_decimals(decimals)).labelled_by(label.id);
            ui.end_row();
        };
        row(ui, "Latitude (SW corner)", &mut m.origin_lat_deg, limits::LATITUDE_DEG, 0.0001, "°", 7);
        row(ui, "Longitude (SW corner)", &mut m.origin_lon_deg, limits::LONGITUDE_DEG, 0.0001, "°", 7);
        row(ui, "Heading", &mut m.heading_deg, limits::HEADING_DEG, 0.5, "°", 2);
        row(ui, "Altitude", &mut m.altitude_m, limits::ALTITUDE_M, 0.5, " m", 1);
        row(ui, "Cruise speed", &mut m.speed_mps, limits::SPEED_MPS, 0.1, " m/s", 1);
        row(ui, "Hover per cell", &mut m.hover_s, limits::HOVER_S, 0.1, " s", 1);
        let label = ui.label("Firmware");
        egui::ComboBox::from_id_salt("firmware")
            .selected_text(m.firmware.name())
            .show_ui(ui, |ui| {
                for f in Firmware::ALL {
                    ui.selectable_value(&mut m.firmware, f, f.name());
                }
            })
            .response
            .labelled_by(label.id);
        ui.end_row();
    });
}

/// A method's name in the editor.
pub fn method_label(method: Method) -> &'static str {
    match method {
        Method::Cluster => "cluster formation",
        Method::Coalition => "coalition formation",
        Method::Balanced => "balanced (min-max distance)",
    }
}

/// What the run controls asked for.
#[derive(Debug, Default, Clone, Copy, PartialEq, Eq)]
pub struct RunActions {
    /// Plan again now.
    pub replan: bool,
    /// The pacing changed.
    pub mode_changed: bool,
    /// Take one step (while paused).
    pub step: bool,
}

/// Re-plan, animation and Pause/Step/Run controls.
pub fn run_controls_ui(ui: &mut egui::Ui, settings: &mut Settings) -> RunActions {
    let mut actions = RunActions::default();
    ui.checkbox(&mut settings.auto_replan, "Re-plan on every change");
    let animate_before = settings.animate;
    ui.checkbox(&mut settings.animate, "Animate the assigners");
    ui.add_enabled_ui(settings.animate, |ui| {
        let speed = ui.add(
            egui::Slider::new(&mut settings.steps_per_second, 1.0..=5000.0)
                .logarithmic(true)
                .text("steps/s")
                .max_decimals(0),
        );
        actions.mode_changed |= speed.changed();
    });
    actions.mode_changed |= settings.animate != animate_before;
    ui.horizontal(|ui| {
        if settings.paused {
            if ui.button("Run").on_hover_text("Resume the run").clicked() {
                settings.paused = false;
                actions.mode_changed = true;
            }
            if ui.button("Step").on_hover_text("One step of the assigner or the tours").clicked() {
                actions.step = true;
            }
        } else if ui.button("Pause").on_hover_text("Stop between two steps").clicked() {
            settings.paused = true;
            actions.mode_changed = true;
        }
        if ui.button("Re-plan").clicked() {
            actions.replan = true;
        }
    });
    actions
}
