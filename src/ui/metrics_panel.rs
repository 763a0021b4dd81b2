//! The right panel: per-UAV table, fleet metrics and bar charts.

use hexfleet_core::Plan;
use hexfleet_core::metrics::{clock, human_duration};

use crate::render::palette;
use crate::worker::{CompareRow, Timings};

fn color(c: palette::Rgba8) -> egui::Color32 {
    egui::Color32::from_rgba_unmultiplied(c[0], c[1], c[2], c[3])
}

/// The colour of UAV `uav` as egui knows it.
pub fn uav_color32(uav: usize) -> egui::Color32 {
    color(palette::uav_color(uav))
}

/// Metrics of `plan`; `timings` from the run that made it (none for a loaded file).
pub fn metrics_ui(ui: &mut egui::Ui, plan: &Plan, timings: Option<&Timings>) {
    let m = &plan.metrics;
    ui.heading("Fleet");
    egui::Grid::new("fleet_metrics").num_columns(2).striped(true).show(ui, |ui| {
        let mut row = |name: &str, value: String| {
            ui.label(name);
            ui.label(value);
            ui.end_row();
        };
        let bases = match plan.bases.as_slice() {
            [one] if one.cell.is_some() => format!("sink {}", plan.sink),
            [_] => "1 base".to_string(),
            many => format!("{} bases", many.len()),
        };
        let what = if plan.scenario.points.is_some() { "Points" } else { "Cells" };
        row(what, format!("{} ({bases})", plan.cells.len()));
        if plan.scenario.fleet.only_needed {
            let (flying, fleet) = (plan.starts.len(), plan.scenario.uavs);
            row("UAVs flying", format!("{flying} of {fleet} ({} stay at the base)", fleet - flying.min(fleet)));
        }
        row("Jain (cells)", format!("{:.4}", m.jain_cells));
        row("Jain (distance)", format!("{:.4}", m.jain_distance));
        row("Average tour", distance(m.average_distance_m));
        row("Longest tour", distance(m.max_distance_m));
        if m.longest_lower_bound_m > 0.0 {
            let gap = 100.0 * (m.max_distance_m / m.longest_lower_bound_m - 1.0);
            row("Longest bound", format!("{} (gap {gap:.1} %)", distance(m.longest_lower_bound_m)));
        }
        row("Sorties", m.sorties.to_string());
        row("Makespan", clock(m.makespan_s));
        row("Makespan bound", clock(m.makespan_lower_bound_s));
        row("Jain (mission time)", format!("{:.4}", m.jain_mission_time));
        row(if plan.bases.len() > 1 { "Idle at the bases" } else { "Idle at the sink" }, clock(m.idle_s));
        if m.reassigned > 0 {
            row("Reassigned cells", m.reassigned.to_string());
        }
        row("Total", distance(m.total_distance_m));
        row("Lower bound", distance(m.lower_bound_m));
        row("Efficiency", format!("{:.1} %", 100.0 * m.efficiency));
        if let Some(t) = &plan.terrain {
            row("Altitude", format!("{:.0} m {}", t.agl_m, t.mode.label()));
            row("Terrain", format!("{:.0} to {:.0} m", t.range_m[0], t.range_m[1]));
            let climbed: f64 = m.per_uav.iter().map(|u| u.climb_m).sum();
            let points = t
                .flights
                .iter()
                .flatten()
                .flatten()
                .filter(|p| p.kind == hexfleet_core::terrain::PointKind::Climb)
                .count();
            row("Climb", format!("{climbed:.0} m ({points} climb points)"));
            row("Lowest clearance", format!("{:.1} m (floor {:.1} m)", t.lowest_clearance_m, t.agl_m - t.tolerance_m));
        }
        photo_rows(&mut row, plan);
        row("Rounds", m.rounds.to_string());
        row("Switches", m.switches.to_string());
        if let Some(t) = timings {
            row("Assignment time", human_duration(t.assign));
            row("Tour and sortie time", human_duration(t.tours));
        }
    });
    ui.add_space(8.0);
    ui.heading("UAVs");
    egui::ScrollArea::vertical().id_salt("uav_table").max_height(220.0).show(ui, |ui| {
        egui::Grid::new("uav_table_grid").num_columns(6).striped(true).show(ui, |ui| {
            ui.strong("");
            ui.strong("UAV");
            ui.strong("cells");
            ui.strong("distance");
            ui.strong("sorties");
            ui.strong("mission");
            ui.end_row();
            for (uav, u) in m.per_uav.iter().enumerate() {
                let (rect, _) = ui.allocate_exact_size(egui::vec2(14.0, 14.0), egui::Sense::hover());
                ui.painter().rect_filled(rect, 2.0, uav_color32(uav));
                ui.label(uav.to_string()).on_hover_text(&u.name);
                ui.label(u.cells.to_string());
                let share = if m.total_distance_m > 0.0 { 100.0 * u.distance_m / m.total_distance_m } else { 0.0 };
                ui.label(short_distance(u.distance_m))
                    .on_hover_text(format!("{:.0} m, {share:.1} % of the fleet's", u.distance_m));
                ui.label(u.sorties.len().to_string());
                ui.label(clock(u.mission_time_s)).on_hover_text(format!(
                    "flying {}, idle {} after landing",
                    clock(u.flight_time_s),
                    clock(u.idle_s)
                ));
                ui.end_row();
            }
        });
    });
    ui.add_space(8.0);
    let cells: Vec<f64> = m.per_uav.iter().map(|u| u.cells as f64).collect();
    bar_chart_ui(ui, "cells_chart", "Cells per UAV", "cells", &cells);
    let lengths: Vec<f64> = m.per_uav.iter().map(|u| u.distance_m).collect();
    bar_chart_ui(ui, "distance_chart", "Tour length per UAV", "m", &lengths);
}

/// The photo rows of a plan made with a camera.
fn photo_rows(row: &mut impl FnMut(&str, String), plan: &Plan) {
    if let Some(p) = hexfleet_core::photos::photos(plan) {
        row("Camera", p.camera.clone());
        row("GSD", format!("{:.2} cm/px at {:.1} m", p.gsd_cm, p.altitude_m));
        row("Footprint", format!("{:.1} × {:.1} m, heading {:.0}°", p.footprint_m[0], p.footprint_m[1], p.yaw_deg));
        row("Overlap", format!("side {:.0} %, front {:.0} %", 100.0 * p.overlap[0], 100.0 * p.overlap[1]));
        if p.short_of_overlap() {
            let (side, front) = (100.0 * p.lowest_overlap[0], 100.0 * p.lowest_overlap[1]);
            row("Lowest overlap", format!("side {side:.0} %, front {front:.0} % (below the asked: fly agl)"));
        }
        let per_uav = p.per_uav.iter().map(usize::to_string).collect::<Vec<_>>().join(" / ");
        row("Photos", format!("{} ({per_uav})", p.photos));
        let most = p.per_sortie.iter().flatten().max().copied().unwrap_or(0);
        if p.per_sortie.iter().any(|s| s.len() > 1) {
            row("Photos per sortie", format!("at most {most}"));
        }
        if p.storage_mb > 0.0 {
            row("Storage", format!("{:.1} GB", p.storage_mb / 1000.0));
        }
    }
}

/// The comparison table (or the button that asks for it); returns whether it was clicked.
pub fn comparison_ui(ui: &mut egui::Ui, rows: Option<&[CompareRow]>, running: bool) -> bool {
    let clicked = ui
        .add_enabled(!running, egui::Button::new(if running { "Comparing…" } else { "Compare methods" }))
        .on_hover_text("Plan the current scenario with every method")
        .clicked();
    if let Some(rows) = rows {
        egui::Grid::new("comparison_grid").num_columns(5).striped(true).show(ui, |ui| {
            for head in ["method", "J(cells)", "J(dist)", "makespan", "eff"] {
                ui.strong(head);
            }
            ui.end_row();
            for row in rows {
                let m = &row.metrics;
                ui.label(row.method.name())
                    .on_hover_text(format!("planned in {}", human_duration(row.timings.assign + row.timings.tours)));
                ui.label(format!("{:.3}", m.jain_cells));
                ui.label(format!("{:.3}", m.jain_distance));
                ui.label(clock(m.makespan_s)).on_hover_text(format!("longest distance {:.0} m", m.max_distance_m));
                ui.label(format!("{:.1}%", 100.0 * m.efficiency));
                ui.end_row();
            }
        });
    }
    clicked
}

/// Where the x axis of a per-UAV chart has a mark: every UAV up to 16,
/// every k-th beyond (so the labels never collide).
fn uav_marks(uavs: usize) -> Vec<egui_plot::GridMark> {
    let step = uavs.div_ceil(16).max(1);
    (0..uavs).step_by(step).map(|uav| egui_plot::GridMark { value: uav as f64, step_size: step as f64 }).collect()
}

/// A per-UAV bar chart: every UAV labelled on the x axis, the y axis from 0
/// with its unit, the value on hover.
fn bar_chart_ui(ui: &mut egui::Ui, id: &str, title: &str, unit: &'static str, values: &[f64]) {
    use egui_plot::{Bar, BarChart, Plot};
    ui.label(title);
    let bars: Vec<Bar> = values
        .iter()
        .enumerate()
        .map(|(uav, &v)| Bar::new(uav as f64, v).width(0.7).fill(uav_color32(uav)).name(format!("UAV {uav}")))
        .collect();
    let uavs = values.len();
    let chart = BarChart::new(title, bars)
        .element_formatter(Box::new(move |bar, _| format!("{}: {:.0} {unit}", bar.name, bar.value)));
    Plot::new(id)
        .height(120.0)
        .allow_drag(false)
        .allow_zoom(false)
        .allow_scroll(false)
        .show_grid(false)
        .include_y(0.0)
        .include_x(-0.5)
        .include_x(uavs as f64 - 0.5)
        .x_grid_spacer(move |_| uav_marks(uavs))
        .custom_x_axes(vec![
            egui_plot::AxisHints::new_x()
                .label("UAV")
                .formatter(|mark, _| format!("{}", mark.value.round()))
                // Label every mark that fits (the default wants 60 pt between labels).
                .label_spacing(12.0..=14.0),
        ])
        .y_axis_label(unit)
        .y_axis_min_width(28.0)
        .show(ui, |plot_ui| plot_ui.bar_chart(chart));
}

/// The run in progress: its phase and the cells each UAV holds so far.
pub fn running_ui(ui: &mut egui::Ui, status: &str, counts: &[usize]) {
    ui.heading("Running plan");
    ui.label(status);
    egui::ScrollArea::vertical().id_salt("running_table").max_height(160.0).show(ui, |ui| {
        egui::Grid::new("running_grid").num_columns(3).striped(true).show(ui, |ui| {
            ui.strong("");
            ui.strong("UAV");
            ui.strong("cells so far");
            ui.end_row();
            for (uav, &cells) in counts.iter().enumerate() {
                let (rect, _) = ui.allocate_exact_size(egui::vec2(14.0, 14.0), egui::Sense::hover());
                ui.painter().rect_filled(rect, 2.0, uav_color32(uav));
                ui.label(uav.to_string());
                ui.label(cells.to_string());
                ui.end_row();
            }
        });
    });
}

/// A distance for the fleet's figures: metres to a decimetre below 100 km,
/// else kilometres (the panel's column keeps its width on large areas).
fn distance(m: f64) -> String {
    if m < 100_000.0 { format!("{m:.1} m") } else { format!("{:.2} km", m / 1000.0) }
}

/// A distance for the UAV table: whole metres below 100 km, else kilometres.
fn short_distance(m: f64) -> String {
    if m < 100_000.0 { format!("{m:.0} m") } else { format!("{:.1} km", m / 1000.0) }
}
