//! The map legend: UAV colours with their cell counts, the sink and the
//! start cells, in a collapsible box over the map's top-right corner.

use hexfleet_core::base::Base;

use crate::render::palette;
use crate::ui::map_overlay::{BASE_FILL, marks_bases};
use crate::ui::metrics_panel::uav_color32;

/// Fleets up to this size get every row without a scroll bar.
const SHOWN_WHOLE: usize = 12;

fn color(c: palette::Rgba8) -> egui::Color32 {
    egui::Color32::from_rgba_unmultiplied(c[0], c[1], c[2], c[3])
}

/// A swatch: a cell of `fill` with an optional mark of `mark` in its middle.
fn swatch(ui: &mut egui::Ui, fill: egui::Color32, mark: Option<egui::Color32>) {
    let (rect, _) = ui.allocate_exact_size(egui::vec2(14.0, 14.0), egui::Sense::hover());
    ui.painter().rect_filled(rect, 2.0, fill);
    if let Some(mark) = mark {
        ui.painter().circle_filled(rect.center(), 3.5, mark);
    }
}

/// A base's mark: the map's triangle.
fn base_mark(ui: &mut egui::Ui) {
    let (rect, _) = ui.allocate_exact_size(egui::vec2(14.0, 14.0), egui::Sense::hover());
    let (c, s) = (rect.center(), 6.0);
    let corners = vec![c + egui::vec2(0.0, -s), c + egui::vec2(s * 0.87, s * 0.5), c + egui::vec2(-s * 0.87, s * 0.5)];
    ui.painter().add(egui::Shape::convex_polygon(corners, BASE_FILL, egui::Stroke::new(1.0, egui::Color32::BLACK)));
}

/// Draws the legend at the top-right corner of `map`: one row per UAV
/// (`counts[uav]` cells), the sink (`sink`) and the start cells; with
/// several `bases`, the UAVs grouped under their base's name.
pub fn legend_ui(ctx: &egui::Context, map: egui::Rect, counts: &[usize], sink: u32, bases: &[Base]) {
    // A scroll area sizes itself from the last frame: when the fleet changes
    // size, draw once more so the legend fits at once (a paused run sends no
    // further frames by itself).
    let rows_id = egui::Id::unique("map_legend_rows");
    if ctx.data(|d| d.get_temp::<usize>(rows_id)) != Some(counts.len()) {
        ctx.data_mut(|d| d.insert_temp(rows_id, counts.len()));
        ctx.request_repaint();
    }
    egui::Area::new(egui::Id::unique("map_legend"))
        .pivot(egui::Align2::RIGHT_TOP)
        .fixed_pos(map.right_top() + egui::vec2(-8.0, 8.0))
        .order(egui::Order::Middle)
        .show(ctx, |ui| {
            egui::Frame::popup(ui.style()).show(ui, |ui| {
                egui::CollapsingHeader::new("Legend").id_salt("legend").default_open(true).show(ui, |ui| {
                    let rows = |ui: &mut egui::Ui| {
                        egui::Grid::new("legend_grid").num_columns(2).min_col_width(14.0).spacing([6.0, 3.0]).show(
                            ui,
                            |ui| {
                                let uav_row = |ui: &mut egui::Ui, uav: usize| {
                                    let cells = counts.get(uav).copied().unwrap_or(0);
                                    swatch(ui, uav_color32(uav), None);
                                    ui.label(format!("UAV {uav} · {cells} cells"));
                                    ui.end_row();
                                };
                                if marks_bases(bases) {
                                    for base in bases {
                                        base_mark(ui);
                                        ui.strong(base.name.as_str());
                                        ui.end_row();
                                        for &uav in base.uavs.iter().filter(|&&u| u < counts.len()) {
                                            uav_row(ui, uav);
                                        }
                                    }
                                } else {
                                    for uav in 0..counts.len() {
                                        uav_row(ui, uav);
                                    }
                                    swatch(ui, color(palette::SINK), Some(color(palette::SINK_MARK)));
                                    ui.label(format!("Sink (cell {sink})"));
                                    ui.end_row();
                                }
                                swatch(ui, color(palette::UNASSIGNED), Some(color(palette::START_MARK)));
                                ui.label("Start cell of a UAV");
                                ui.end_row();
                            },
                        );
                    };
                    // A long fleet scrolls; a short one is shown whole (sized this frame).
                    if counts.len() > SHOWN_WHOLE {
                        egui::ScrollArea::vertical().id_salt("legend_rows").max_height(260.0).show(ui, rows);
                    } else {
                        rows(ui);
                    }
                });
            });
        });
}
