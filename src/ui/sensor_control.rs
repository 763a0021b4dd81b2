//! The *Sensor* control: a sensing radius, or a camera preset with its
//! altitude or target GSD and its overlaps, from which the radius follows.

use hexfleet_core::Scenario;
use hexfleet_core::camera::{CameraSetting, NADIR_DEG, presets};
use hexfleet_core::limits;

use crate::ui::drag::drag;
use crate::ui::probe;

/// The overlaps a widget offers: the core's `[0, 0.95)`.
const OVERLAP: std::ops::RangeInclusive<f64> = 0.0..=0.949;

/// The sensor rows of the scenario grid (two columns); the radius and, at
/// a target GSD, the altitude follow the camera, and a camera setting that
/// cannot be used is shown in red under them.
pub fn sensor_ui(ui: &mut egui::Ui, scenario: &mut Scenario) {
    let label = ui.label("Sensor");
    let cameras = presets();
    let current = scenario.camera.as_ref().map(|c| c.camera.display_name().to_string());
    let combo = egui::ComboBox::from_id_salt("sensor")
        .width(170.0)
        .selected_text(current.as_deref().unwrap_or("None (sensing radius)"))
        .show_ui(ui, |ui| {
            if ui.selectable_label(scenario.camera.is_none(), "None (sensing radius)").clicked() {
                scenario.camera = None;
            }
            for camera in &cameras {
                let chosen = current.as_deref() == Some(camera.display_name());
                if ui.selectable_label(chosen, camera.display_name()).clicked() && !chosen {
                    let kept = scenario.camera.take();
                    let mut setting = CameraSetting::new(camera.clone());
                    if let Some(kept) = kept {
                        (setting.side_overlap, setting.front_overlap) = (kept.side_overlap, kept.front_overlap);
                        (setting.gsd_cm, setting.gimbal_pitch_deg) = (kept.gsd_cm, kept.gimbal_pitch_deg);
                    }
                    scenario.camera = Some(setting);
                }
            }
        })
        .response
        .labelled_by(label.id);
    probe::mark(ui, "scenario.sensor", &combo);
    ui.end_row();
    let Some(setting) = scenario.camera.as_mut() else {
        let label = ui.label("Sensing radius");
        ui.add(drag(&mut scenario.radius_m, limits::RADIUS_M, 0.2, " m")).labelled_by(label.id);
        ui.end_row();
        return;
    };
    let label = ui.label("Height from");
    ui.horizontal(|ui| {
        let mut by_gsd = setting.gsd_cm.is_some();
        ui.radio_value(&mut by_gsd, false, "altitude");
        ui.radio_value(&mut by_gsd, true, "GSD");
        match (by_gsd, setting.gsd_cm) {
            (true, None) => setting.gsd_cm = Some(setting.camera.gsd_cm(scenario.mission.altitude_m)),
            (false, Some(_)) => setting.gsd_cm = None,
            _ => {}
        }
    })
    .response
    .labelled_by(label.id);
    ui.end_row();
    if let Some(gsd) = setting.gsd_cm.as_mut() {
        let label = ui.label("GSD");
        let gsd = ui.add(drag(gsd, 0.01..=1000.0, 0.05, " cm/px").max_decimals(2)).labelled_by(label.id);
        probe::mark(ui, "scenario.gsd", &gsd);
    } else {
        let label = ui.label("Altitude");
        ui.add(drag(&mut scenario.mission.altitude_m, limits::ALTITUDE_M, 0.5, " m")).labelled_by(label.id);
    }
    ui.end_row();
    let label = ui.label("Overlap");
    ui.horizontal(|ui| {
        ui.add(drag(&mut setting.side_overlap, OVERLAP, 0.01, "").prefix("side ").max_decimals(2));
        ui.add(drag(&mut setting.front_overlap, OVERLAP, 0.01, "").prefix("front ").max_decimals(2));
    })
    .response
    .labelled_by(label.id);
    ui.end_row();
    let label = ui.label("Gimbal pitch");
    ui.add(drag(&mut setting.gimbal_pitch_deg, -90.0..=30.0, 0.5, "°")).labelled_by(label.id);
    if setting.gimbal_pitch_deg != NADIR_DEG {
        ui.end_row();
        ui.label("");
        ui.small("not nadir: footprints assume straight down");
    }
    ui.end_row();
    let error = scenario.apply_camera().err().map(|e| e.to_string());
    let label = ui.label("Cell radius");
    let derived = match (&error, &scenario.camera) {
        (None, Some(setting)) => format!(
            "{:.2} m (GSD {:.2} cm/px at {:.1} m)",
            scenario.radius_m,
            setting.camera.gsd_cm(scenario.mission.altitude_m),
            scenario.mission.altitude_m
        ),
        _ => "—".to_string(),
    };
    ui.label(derived).labelled_by(label.id);
    ui.end_row();
    if let Some(error) = error {
        ui.label("");
        ui.colored_label(ui.visuals().error_fg_color, error);
        ui.end_row();
    }
}
