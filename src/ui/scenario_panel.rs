//! The left panel: scenario inputs and run controls.

//!
//! Every numeric input offers exactly the core's range ([`hexfleet_core::limits`])
//! and never clamps a value it merely shows: a plan loaded from a file stays
//! as it is until the user edits it.

use hexfleet_core::fleet::UavType;
use hexfleet_core::limits::{self, MAX_UAVS};
use hexfleet_core::mission::{Firmware, Mission};
use hexfleet_core::{Layout, Method, Scenario, Tours};

use crate::settings::Settings;
use crate::ui::drag::drag;
use crate::ui::probe;

/// Scenario inputs; returns whether any changed.
pub fn scenario_ui(ui: &mut egui::Ui, scenario: &mut Scenario) -> bool {
    let before = scenario.clone();
    egui::Grid::new("scenario_grid").num_columns(2).spacing([8.0, 6.0]).show(ui, |ui| {
        // A polygon area's extent follows its rings: nothing to edit here.
        if scenario.area.is_none() {
            let label = ui.label("Length (x)");
            let length = ui.add(drag(&mut scenario.length_m, limits::SIDE_M, 2.0, " m")).labelled_by(label.id);
            probe::mark(ui, "scenario.length", &length);
            ui.end_row();
            let label = ui.label("Width (y)");
            let width = ui.add(drag(&mut scenario.width_m, limits::SIDE_M, 2.0, " m")).labelled_by(label.id);
            probe::mark(ui, "scenario.width", &width);
            ui.end_row();
        }
        crate::ui::sensor_control::sensor_ui(ui, scenario);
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
            let more = ui.small_button("+").on_hover_text("One UAV more");
            probe::mark(ui, "scenario.uavs_more", &more);
            if more.clicked() {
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
        let label = ui.label("Tours");
        egui::ComboBox::from_id_salt("tours")
            .selected_text(tours_label(scenario.tours))
            .show_ui(ui, |ui| {
                for tours in Tours::ALL {
                    ui.selectable_value(&mut scenario.tours, tours, tours_label(tours))
                        .on_hover_text(tours_hint(tours));
                }
            })
            .response
            .labelled_by(label.id)
            .on_hover_text(tours_hint(scenario.tours));
        ui.end_row();
        // With several bases the sink is theirs (the Bases section).
        if scenario.bases.is_empty() {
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
        }
    });
    if scenario.bases.is_empty() {
        ui.label(egui::RichText::new("Click a cell on the map to make it the sink.").small().weak());
    }
    mission_sections_ui(ui, scenario);
    // A mixed fleet follows the UAV count (new UAVs copy the last one).
    if !scenario.fleet.uavs.is_empty() && scenario.uavs != scenario.fleet.uavs.len() {
        resize_fleet(&mut scenario.fleet.uavs, scenario.uavs);
    }
    egui::CollapsingHeader::new("Fleet").id_salt("fleet").default_open(true).show(ui, |ui| fleet_ui(ui, scenario));
    if !scenario.fleet.uavs.is_empty() {
        scenario.uavs = scenario.fleet.uavs.len();
    }
    // The radius (and the altitude of a target GSD) follow the camera after every edit;
    // an unusable setting is shown by the Sensor rows and refused by the planner.
    let _ = scenario.apply_camera();
    *scenario != before
}

/// The Mission and Wind sections.
fn mission_sections_ui(ui: &mut egui::Ui, scenario: &mut Scenario) {
    // A target GSD sets the altitude.
    let by_gsd = scenario.camera.as_ref().is_some_and(|c| c.gsd_cm.is_some());
    egui::CollapsingHeader::new("Mission")
        .id_salt("mission")
        .show(ui, |ui| mission_ui(ui, &mut scenario.mission, by_gsd));
    egui::CollapsingHeader::new("Wind")
        .id_salt("wind")
        .default_open(scenario.mission.wind.is_some())
        .show(ui, |ui| crate::ui::wind_control::wind_ui(ui, &mut scenario.mission.wind));
}

/// Grows (copying the last UAV) or shrinks a mixed fleet to `count` UAVs.
fn resize_fleet(uavs: &mut Vec<UavType>, count: usize) {
    uavs.truncate(count);
    while let Some(last) = uavs.last().cloned()
        && uavs.len() < count
    {
        uavs.push(UavType { name: format!("UAV {}", uavs.len()), ..last });
    }
}

/// Endurance (optional), in seconds, with its minutes shown beside it.
fn endurance_ui(ui: &mut egui::Ui, endurance: &mut Option<f64>, label: &str) {
    let mut on = endurance.is_some();
    let toggle = ui.checkbox(&mut on, label).on_hover_text("Seconds of flight per battery, hover included");
    probe::mark(ui, "fleet.endurance", &toggle);
    if toggle.changed() {
        *endurance = on.then_some(1500.0);
    }
    if let Some(e) = endurance {
        let value = ui.add(drag(e, limits::ENDURANCE_S, 5.0, " s").max_decimals(0));
        probe::mark(ui, "fleet.endurance_value", &value);
    }
}

/// The fleet: uniform (the mission's speed and hover, one endurance) or a
/// table of UAVs; battery swaps and the reserve.
fn fleet_ui(ui: &mut egui::Ui, scenario: &mut Scenario) {
    let mission = scenario.mission;
    let mixed = !scenario.fleet.uavs.is_empty();
    ui.horizontal(|ui| {
        if ui.radio(!mixed, "Uniform").on_hover_text("Every UAV flies the mission's speed and hover time").clicked()
            && mixed
        {
            // The first UAV's endurance becomes the fleet's.
            scenario.fleet.endurance_s = scenario.fleet.uavs.first().and_then(|u| u.endurance_s);
            scenario.fleet.batteries = scenario.fleet.uavs.first().and_then(|u| u.batteries);
            scenario.fleet.max_wind_mps = scenario.fleet.uavs.first().and_then(|u| u.max_wind_mps);
            scenario.fleet.uavs.clear();
        }
        if ui.radio(mixed, "Mixed").on_hover_text("A table of UAVs, each with its own figures").clicked() && !mixed {
            scenario.fleet.uavs = (0..scenario.uavs)
                .map(|k| UavType {
                    name: format!("UAV {k}"),
                    speed_mps: mission.speed_mps,
                    hover_s: mission.hover_s,
                    max_wind_mps: scenario.fleet.max_wind_mps,
                    endurance_s: scenario.fleet.endurance_s,
                    climb_mps: hexfleet_core::mission::DEFAULT_CLIMB_MPS,
                    descent_mps: hexfleet_core::mission::DEFAULT_DESCENT_MPS,
                    base: None,
                    batteries: scenario.fleet.batteries,
                })
                .collect();
            // Each row holds its endurance and batteries now.
            scenario.fleet.endurance_s = None;
            scenario.fleet.batteries = None;
            scenario.fleet.max_wind_mps = None;
        }
    });
    let fleet = &mut scenario.fleet;
    if fleet.uavs.is_empty() {
        ui.horizontal(|ui| endurance_ui(ui, &mut fleet.endurance_s, "Endurance"));
        ui.horizontal(|ui| {
            let label = ui.label("Max wind");
            optional_cell_ui(ui, &mut fleet.max_wind_mps, &MAX_WIND).labelled_by(label.id);
        });
        if fleet.has_endurance() {
            crate::ui::schedule_panel::batteries_ui(ui, &mut fleet.batteries);
        }
    } else {
        fleet_table_ui(ui, &mut fleet.uavs);
    }
    crate::ui::schedule_panel::pads_ui(ui, &mut scenario.pads);
    let fleet = &mut scenario.fleet;
    ui.add_enabled_ui(fleet.has_endurance(), |ui| {
        egui::Grid::new("fleet_grid").num_columns(2).spacing([8.0, 6.0]).show(ui, |ui| {
            let label = ui.label("Battery swap");
            ui.add(drag(&mut fleet.turnaround_s, limits::TURNAROUND_S, 1.0, " s").max_decimals(0))
                .on_hover_text("Time at the sink between two sorties")
                .labelled_by(label.id);
            ui.end_row();
            let label = ui.label("Reserve");
            ui.add(
                drag(&mut fleet.reserve, limits::RESERVE, 0.005, "")
                    .custom_formatter(|v, _| format!("{:.0} %", v * 100.0))
                    .custom_parser(|s| s.trim().trim_end_matches('%').trim().parse::<f64>().ok().map(|p| p / 100.0)),
            )
            .on_hover_text("Share of the endurance a sortie leaves unused")
            .labelled_by(label.id);
            ui.end_row();
        });
    });
    // Fleet sizes are searched by the balanced method's goal, with UAVs alike.
    let can = scenario.method == Method::Balanced && scenario.fleet.uavs.is_empty();
    if !can {
        scenario.fleet.only_needed = false;
    }
    ui.add_enabled_ui(can, |ui| {
        ui.checkbox(&mut scenario.fleet.only_needed, "Only the UAVs needed").on_hover_text(
            "Plan every fleet size that could match the shortest mission and keep the one with the \
             shortest mission, then the shortest total distance; the other UAVs stay at the base \
             (balanced method, uniform fleet)",
        );
    });
}

/// What an optional table cell edits: its range, drag speed, decimals and hover text.
struct Optional {
    range: std::ops::RangeInclusive<f64>,
    speed: f64,
    decimals: usize,
    hover: &'static str,
}

/// A UAV's endurance: none is unlimited, one sortie.
const ENDURANCE: Optional = Optional {
    range: limits::ENDURANCE_S,
    speed: 5.0,
    decimals: 0,
    hover: "Seconds of flight per battery; none: one sortie, however long",
};

/// A UAV's strongest wind: none is no limit but the ground-speed floor.
const MAX_WIND: Optional = Optional {
    range: limits::MAX_WIND_MPS,
    speed: 0.1,
    decimals: 1,
    hover: "The strongest wind, gusts included, it may fly in (m/s); none: no limit but the ground-speed floor",
};

/// A table cell's optional value: a drag value from 0 ("none") up; 0
/// means none, never a zero value.
fn endurance_cell_ui(ui: &mut egui::Ui, endurance: &mut Option<f64>) {
    optional_cell_ui(ui, endurance, &ENDURANCE);
}

/// An optional value as [`endurance_cell_ui`] shows one, over `what`'s range.
fn optional_cell_ui(ui: &mut egui::Ui, current: &mut Option<f64>, what: &Optional) -> egui::Response {
    let mut value = current.unwrap_or(0.0);
    let decimals = what.decimals;
    let response = ui
        .add(
            egui::DragValue::new(&mut value)
                .range(0.0..=*what.range.end())
                .clamp_existing_to_range(false)
                .update_while_editing(false)
                .speed(what.speed)
                .max_decimals(decimals)
                .custom_formatter(move |v, _| if v <= 0.0 { "none".into() } else { format!("{v:.decimals$}") })
                .custom_parser(|s| if s.trim() == "none" { Some(0.0) } else { s.trim().parse().ok() }),
        )
        .on_hover_text(what.hover);
    if response.changed() {
        *current = (value > 0.0).then_some(value.max(*what.range.start()));
    }
    response
}

/// The mixed fleet's table: name, speed, hover, endurance per UAV; remove
/// and add (presets of common types).
fn fleet_table_ui(ui: &mut egui::Ui, uavs: &mut Vec<UavType>) {
    let mut remove = None;
    egui::Grid::new("fleet_table").num_columns(7).min_col_width(8.0).spacing([3.0, 4.0]).striped(true).show(ui, |ui| {
        for head in ["", "name", "m/s", "hover s", "endur. s", "wind ≤", ""] {
            ui.label(egui::RichText::new(head).small().weak());
        }
        ui.end_row();
        let count = uavs.len();
        for (k, t) in uavs.iter_mut().enumerate() {
            let (rect, _) = ui.allocate_exact_size(egui::vec2(8.0, 10.0), egui::Sense::hover());
            ui.painter().rect_filled(rect, 2.0, crate::ui::metrics_panel::uav_color32(k));
            let name = egui::TextEdit::singleline(&mut t.name)
                .desired_width(92.0)
                .char_limit(hexfleet_core::fleet::MAX_NAME_CHARS);
            ui.add_sized([92.0, 18.0], name).on_hover_text(format!("UAV {k}: {}", t.name));
            ui.add(drag(&mut t.speed_mps, limits::SPEED_MPS, 0.1, "").max_decimals(1));
            ui.add(drag(&mut t.hover_s, limits::HOVER_S, 0.1, "").max_decimals(1));
            endurance_cell_ui(ui, &mut t.endurance_s);
            optional_cell_ui(ui, &mut t.max_wind_mps, &MAX_WIND);
            let remove_button = egui::Button::new("×").small();
            if ui.add_enabled(count > 1, remove_button).on_hover_text(format!("Remove UAV {k}")).clicked() {
                remove = Some(k);
            }
            ui.end_row();
        }
    });
    if let Some(k) = remove {
        uavs.remove(k);
    }
    ui.horizontal(|ui| {
        let full = uavs.len() >= MAX_UAVS;
        let label = ui.label("Add a UAV");
        ui.add_enabled_ui(!full, |ui| {
            let combo = egui::ComboBox::from_id_salt("add_uav").selected_text("type…").show_ui(ui, |ui| {
                if let Some(last) = uavs.last().cloned()
                    && ui.selectable_label(false, "a copy of the last").clicked()
                {
                    uavs.push(UavType { name: format!("UAV {}", uavs.len()), ..last });
                }
                for preset in UavType::presets() {
                    let text = format!("{}: {} m/s", preset.name, preset.speed_mps);
                    if ui.selectable_label(false, text).clicked() {
                        uavs.push(preset);
                    }
                }
            });
            combo.response.labelled_by(label.id);
        });
    });
}

/// Geo-reference and flight parameters; the altitude is read-only while a
/// camera's target GSD sets it (`by_gsd`).
fn mission_ui(ui: &mut egui::Ui, m: &mut Mission, by_gsd: bool) {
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
        if by_gsd {
            let label = ui.label("Altitude");
            ui.add_enabled(false, drag(&mut m.altitude_m, limits::ALTITUDE_M, 0.5, " m").max_decimals(1))
                .on_disabled_hover_text("Set by the camera's target GSD")
                .labelled_by(label.id);
            ui.end_row();
        } else {
            row(ui, "Altitude", &mut m.altitude_m, limits::ALTITUDE_M, 0.5, " m", 1);
        }
        row(ui, "Cruise airspeed", &mut m.speed_mps, limits::SPEED_MPS, 0.1, " m/s", 1);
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
        Method::CoalitionAll => "coalition (all players)",
        Method::Balanced => "balanced (min-max)",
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

/// How the tour setting reads in the panel.
fn tours_label(tours: Tours) -> &'static str {
    match tours {
        Tours::Best => "best",
        Tours::Paper => "paper (2-opt)",
    }
}

/// What the tour setting does.
fn tours_hint(tours: Tours) -> &'static str {
    match tours {
        Tours::Best => "2-opt, Or-opt and iterated local search: the shortest tours",
        Tours::Paper => "The paper's plain 2-opt (the balanced method keeps its Or-opt)",
    }
}
