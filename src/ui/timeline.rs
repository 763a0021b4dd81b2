//! The timeline (a Gantt chart) of a plan: one row per UAV, its sorties as
//! bars in their map shades, the turnarounds (battery swaps) between them,
//! and the makespan marked; the mission clock's controls over it and its
//! moment as a line across the rows (a click on the rows moves it there),
//! and each UAV's context menu on its row.

use hexfleet_core::Plan;
use hexfleet_core::metrics::clock;
use hexfleet_core::motion::Motion;

use crate::render::palette;
use crate::ui::mission_clock::MissionClock;
use crate::ui::uav_menu::{self, Asked};

/// What a UAV does over one stretch of the mission.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Activity {
    /// Flying sortie `k` (0-based) over `cells` cells.
    Sortie {
        /// Sortie index in flying order.
        k: usize,
        /// Cells it visits.
        cells: usize,
        /// The UAV was lost in this sortie (at the bar's end).
        lost: bool,
    },
    /// At the base between two sorties: the battery swap.
    Turnaround,
    /// On the ground beyond the swap: waiting for a pad or a charged battery.
    Wait,
}

/// One stretch of one UAV's mission.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bar {
    /// The UAV.
    pub uav: usize,
    /// When it starts, seconds from the mission's start.
    pub start_s: f64,
    /// When it ends.
    pub end_s: f64,
    /// What it is.
    pub activity: Activity,
}

/// Every UAV's sorties, swaps and waits, in order, as the plan's schedule
/// has them.
pub fn bars(plan: &Plan) -> Vec<Bar> {
    let turnaround = plan.scenario.fleet.turnaround_s;
    let mut out = Vec::new();
    for (uav, slots) in plan.schedule.uavs.iter().enumerate() {
        let mut ground: Option<f64> = Some(0.0);
        for (k, s) in slots.iter().enumerate() {
            if let Some(from) = ground {
                let swap_end = if k == 0 { from } else { (from + turnaround).min(s.takeoff_s) };
                if k > 0 && swap_end > from {
                    out.push(Bar { uav, start_s: from, end_s: swap_end, activity: Activity::Turnaround });
                }
                if s.takeoff_s > swap_end + 1e-9 {
                    out.push(Bar { uav, start_s: swap_end, end_s: s.takeoff_s, activity: Activity::Wait });
                }
            }
            let cells = plan.sorties.get(uav).and_then(|l| l.get(k)).map_or(0, |t| t.len().saturating_sub(1));
            out.push(Bar {
                uav,
                start_s: s.takeoff_s,
                end_s: s.landing_s,
                activity: Activity::Sortie { k, cells, lost: s.lost },
            });
            ground = (!s.lost).then_some(s.landing_s);
        }
    }
    out
}

fn color32(c: palette::Rgba8) -> egui::Color32 {
    egui::Color32::from_rgba_unmultiplied(c[0], c[1], c[2], c[3])
}

/// A row of the timeline: a base's name, or a UAV's bars.
#[derive(Debug, Clone, PartialEq)]
pub enum Row {
    /// The name of the base whose UAVs follow.
    Base(String),
    /// A UAV.
    Uav(usize),
}

/// The rows of `plan`'s timeline, and each UAV's row: one a UAV, grouped
/// under its base's name where there are several bases.
pub fn rows(plan: &Plan) -> (Vec<Row>, Vec<usize>) {
    let uavs = plan.metrics.per_uav.len();
    if plan.bases.len() < 2 {
        return ((0..uavs).map(Row::Uav).collect(), (0..uavs).collect());
    }
    let mut rows = Vec::with_capacity(uavs + plan.bases.len());
    let mut row_of = vec![0; uavs];
    for base in &plan.bases {
        rows.push(Row::Base(base.name.clone()));
        for &u in base.uavs.iter().filter(|&&u| u < uavs) {
            row_of[u] = rows.len();
            rows.push(Row::Uav(u));
        }
    }
    (rows, row_of)
}

/// The names of the bases over their UAVs' rows.
fn base_labels(painter: &egui::Painter, rect: egui::Rect, labels: &[Row], color: egui::Color32) {
    for (row, label) in labels.iter().enumerate() {
        let Row::Base(name) = label else { continue };
        let y = rect.top() + ROW_PT * row as f32 + ROW_PT / 2.0;
        let font = egui::FontId::proportional(12.0);
        painter.text(egui::pos2(rect.left() + 2.0, y), egui::Align2::LEFT_CENTER, name, font, color);
    }
}

/// Height of one UAV's row, points.
const ROW_PT: f32 = 16.0;
/// Width of the UAV labels, points.
const LABEL_PT: f32 = 100.0;

/// The mission clock and the plan's tracks the timeline works with.
pub struct Moment<'a> {
    /// The clock (its controls are in the timeline's header).
    pub clock: &'a mut MissionClock,
    /// The plan's tracks (`None`: none to show, no UAV menu).
    pub motion: Option<&'a Motion>,
}

/// The timeline of `plan`: header, clock, rows, time axis; a sortie's
/// tooltip over terrain holds its altitude profile (the terrain between its
/// points from `dem`, where given). Returns what a UAV's menu asked for.
pub fn timeline_ui(
    ui: &mut egui::Ui,
    plan: &Plan,
    dem: Option<&hexfleet_core::terrain::Dem>,
    moment: Moment<'_>,
) -> Option<Asked> {
    let m = &plan.metrics;
    ui.horizontal(|ui| {
        ui.strong("Timeline");
        ui.label(format!(
            "makespan {} (lower bound {}), {} sorties, {} idle at the {}",
            clock(m.makespan_s),
            clock(m.makespan_lower_bound_s),
            m.sorties,
            clock(m.idle_s),
            if plan.bases.len() > 1 { "bases" } else { "sink" }
        ));
    });
    let Moment { clock: mission_clock, motion } = moment;
    mission_clock.controls_ui(ui, m.makespan_s);
    let (labels, row_of) = rows(plan);
    let all = bars(plan);
    let span = m.makespan_s.max(1.0);
    egui::ScrollArea::vertical()
        .id_salt("timeline_rows")
        .show(ui, |ui| {
            let width = ui.available_width().max(LABEL_PT + 40.0);
            let height = ROW_PT * labels.len() as f32 + 18.0;
            let (rect, response) = ui.allocate_exact_size(egui::vec2(width, height), egui::Sense::click());
            let painter = ui.painter_at(rect);
            let visuals = ui.visuals();
            let left = rect.left() + LABEL_PT;
            let right = rect.right() - 28.0;
            let x = |t: f64| left + (right - left) * (t / span) as f32;
            let row_top = |uav: usize| rect.top() + ROW_PT * row_of.get(uav).copied().unwrap_or(uav) as f32;
            let font = egui::FontId::proportional(11.0);
            base_labels(&painter, rect, &labels, visuals.strong_text_color());
            for (uav, u) in m.per_uav.iter().enumerate() {
                let y = row_top(uav) + ROW_PT / 2.0;
                // "UAV 3", the default name, already says which UAV it is.
                let full = if u.name == format!("UAV {uav}") { u.name.clone() } else { format!("{uav} {}", u.name) };
                let name: String =
                    if full.chars().count() > 16 { full.chars().take(15).chain(['…']).collect() } else { full };
                painter.text(
                    egui::pos2(rect.left() + 2.0, y),
                    egui::Align2::LEFT_CENTER,
                    name,
                    font.clone(),
                    visuals.text_color(),
                );
            }
            let mut hovered = None;
            for bar in &all {
                let top = row_top(bar.uav) + 2.0;
                let r = egui::Rect::from_min_max(
                    egui::pos2(x(bar.start_s), top),
                    egui::pos2(x(bar.end_s).max(x(bar.start_s) + 1.0), top + ROW_PT - 4.0),
                );
                draw_bar(&painter, r, bar, visuals.weak_text_color());
                if response.hover_pos().is_some_and(|p| r.expand2(egui::vec2(0.0, 2.0)).contains(p)) {
                    hovered = Some(*bar);
                }
            }
            // The makespan and the time axis.
            let axis_y = rect.top() + ROW_PT * labels.len() as f32 + 2.0;
            let stroke = egui::Stroke::new(1.0, visuals.weak_text_color());
            painter.line_segment([egui::pos2(left, axis_y), egui::pos2(right, axis_y)], stroke);
            for k in 0..=4 {
                let t = span * f64::from(k) / 4.0;
                painter.text(
                    egui::pos2(x(t), axis_y + 2.0),
                    egui::Align2::CENTER_TOP,
                    clock(t),
                    font.clone(),
                    visuals.weak_text_color(),
                );
            }
            let end = x(m.makespan_s);
            painter.line_segment(
                [egui::pos2(end, rect.top()), egui::pos2(end, axis_y)],
                egui::Stroke::new(1.5, color32(palette::NO_FLY)),
            );
            let rows_area = RowsArea { rect, left, right, axis_y, span };
            let asked = moment_ui(&painter, &response, rows_area, (plan, &labels), (mission_clock, motion));
            if let Some(bar) = hovered {
                let text = describe(plan, &bar);
                response.on_hover_ui_at_pointer(|ui| {
                    ui.label(text);
                    if let (Activity::Sortie { k, .. }, Some(_)) = (bar.activity, &plan.terrain) {
                        crate::ui::terrain_layer::profile_ui(ui, plan, bar.uav, k, dem);
                    }
                });
            }
            asked
        })
        .inner
}

/// Where the timeline's rows are drawn.
#[derive(Clone, Copy)]
struct RowsArea {
    /// The rows' rectangle (labels included).
    rect: egui::Rect,
    /// Where time 0 and the end of the span are drawn.
    left: f32,
    right: f32,
    /// The time axis.
    axis_y: f32,
    /// The time the rows span, seconds.
    span: f64,
}

/// The clock's moment on the rows (a click moves it there) and the UAVs'
/// menu on their rows; returns what the menu asked for.
fn moment_ui(
    painter: &egui::Painter,
    response: &egui::Response,
    area: RowsArea,
    (plan, labels): (&Plan, &[Row]),
    (mission_clock, motion): (&mut MissionClock, Option<&Motion>),
) -> Option<Asked> {
    let RowsArea { rect, left, right, axis_y, span } = area;
    let end = plan.metrics.makespan_s;
    if let Some(p) = response.interact_pointer_pos().filter(|_| response.clicked())
        && p.x >= left
    {
        mission_clock.t_s = (f64::from((p.x - left) / (right - left)) * span).clamp(0.0, end);
        mission_clock.shown = true;
    }
    if mission_clock.shown {
        let at = left + (right - left) * (mission_clock.t_s.min(span) / span) as f32;
        painter.line_segment(
            [egui::pos2(at, rect.top()), egui::pos2(at, axis_y)],
            egui::Stroke::new(2.0, egui::Color32::from_rgb(30, 90, 200)),
        );
    }
    let t_s = mission_clock.t_s;
    let pick = |p: egui::Pos2| match labels.get(((p.y - rect.top()) / ROW_PT).floor().max(0.0) as usize) {
        Some(Row::Uav(u)) if p.y >= rect.top() => Some(*u),
        _ => None,
    };
    let motion = motion?;
    uav_menu::context_menu(response, pick, |ui, u| {
        let name = plan.metrics.per_uav.get(u).map_or_else(|| format!("UAV {u}"), |p| p.name.clone());
        uav_menu::entries_ui(ui, (u, &name), &motion.uav_at(u, t_s), t_s)
    })
}

/// Draws one bar in `r`: a sortie in its UAV's colours (a cross where
/// the UAV was lost), a swap or a wait as a line (`ground` its colour).
fn draw_bar(painter: &egui::Painter, r: egui::Rect, bar: &Bar, ground: egui::Color32) {
    match bar.activity {
        Activity::Sortie { k, lost, .. } => {
            painter.rect_filled(r, 2.0, color32(palette::uav_color(bar.uav)));
            painter.rect_stroke(
                r,
                2.0,
                egui::Stroke::new(1.5, color32(palette::sortie_color(bar.uav, k))),
                egui::StrokeKind::Inside,
            );
            if lost {
                // A cross where the UAV was lost.
                let (c, d) = (egui::pos2(r.right(), r.center().y), 4.0);
                let cross = egui::Stroke::new(2.0, color32(palette::NO_FLY));
                painter.line_segment([c + egui::vec2(-d, -d), c + egui::vec2(d, d)], cross);
                painter.line_segment([c + egui::vec2(-d, d), c + egui::vec2(d, -d)], cross);
            }
        }
        Activity::Turnaround | Activity::Wait => {
            let mid = r.center().y;
            let width = if bar.activity == Activity::Wait { 1.0 } else { 2.0 };
            painter.line_segment(
                [egui::pos2(r.left(), mid), egui::pos2(r.right(), mid)],
                egui::Stroke::new(width, ground),
            );
        }
    }
}

/// What a bar is, for its tooltip.
fn describe(plan: &Plan, bar: &Bar) -> String {
    let name = &plan.metrics.per_uav[bar.uav].name;
    match bar.activity {
        Activity::Sortie { k, cells, lost } => format!(
            "{name}, sortie {}: {cells} cells, {} to {} ({}){}",
            k + 1,
            clock(bar.start_s),
            clock(bar.end_s),
            clock(bar.end_s - bar.start_s),
            if lost { ", lost" } else { "" }
        ),
        Activity::Turnaround => format!("{name}: battery swap, {} to {}", clock(bar.start_s), clock(bar.end_s)),
        Activity::Wait => {
            format!("{name}: waits for a pad or a charged battery, {} to {}", clock(bar.start_s), clock(bar.end_s))
        }
    }
}

/// Height the timeline panel wants for `uavs` UAVs (at most 40 % of `available`).
pub fn panel_height(uavs: usize, available: f32) -> f32 {
    (ROW_PT * uavs as f32 + 76.0).min(0.4 * available).max(88.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use hexfleet_core::{Method, Scenario, plan};

    #[test]
    fn bars_follow_each_uav_from_takeoff_to_its_last_landing() {
        let mut s = Scenario::paper(400.0, Method::Balanced);
        s.fleet.endurance_s = Some(300.0);
        let p = plan(&s).unwrap();
        let all = bars(&p);
        for (uav, u) in p.metrics.per_uav.iter().enumerate() {
            let mine: Vec<&Bar> = all.iter().filter(|b| b.uav == uav).collect();
            let sorties = mine.iter().filter(|b| matches!(b.activity, Activity::Sortie { .. })).count();
            assert_eq!(sorties, u.sorties.len());
            assert_eq!(mine.len(), 2 * sorties - 1, "a swap between each two sorties");
            assert!(mine[0].start_s == 0.0);
            assert!(mine.windows(2).all(|w| (w[0].end_s - w[1].start_s).abs() < 1e-9), "no gaps");
            let last = mine.last().unwrap().end_s;
            assert!((last - u.mission_time_s).abs() < 1e-6, "UAV {uav} lands at {last}, mission {}", u.mission_time_s);
            for b in mine.iter().filter(|b| b.activity == Activity::Turnaround) {
                assert!((b.end_s - b.start_s - s.fleet.turnaround_s).abs() < 1e-9);
            }
        }
        let latest = all.iter().map(|b| b.end_s).fold(0.0, f64::max);
        assert!((latest - p.metrics.makespan_s).abs() < 1e-6);
    }
}
