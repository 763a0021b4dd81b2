//! The Wind section of the scenario panel: on or off, its speed, a dial for
//! the direction it blows from, the gust factor and the ground-speed floor.

use hexfleet_core::limits;
use hexfleet_core::wind::Wind;

use crate::ui::drag::drag;
use crate::ui::probe;

/// Side of the direction dial, points.
const DIAL: f32 = 72.0;

/// The wind of the mission; returns whether it changed.
pub fn wind_ui(ui: &mut egui::Ui, wind: &mut Option<Wind>) -> bool {
    let before = *wind;
    let mut on = wind.is_some();
    let toggle = ui.checkbox(&mut on, "Plan in a wind").on_hover_text(
        "Every leg then flies at its ground speed from the wind triangle; the cruise speeds are airspeeds",
    );
    probe::mark(ui, "wind.on", &toggle);
    if on != wind.is_some() {
        *wind = on.then(|| Wind::new(5.0, 270.0));
    }
    let Some(w) = wind.as_mut() else { return before != *wind };
    ui.horizontal(|ui| {
        dial(ui, &mut w.from_deg);
        egui::Grid::new("wind_grid").num_columns(2).spacing([8.0, 4.0]).show(ui, |ui| {
            let label = ui.label("Speed");
            let speed = ui.add(value(&mut w.speed_mps, limits::WIND_MPS, 0.1, " m/s")).labelled_by(label.id);
            probe::mark(ui, "wind.speed", &speed);
            ui.end_row();
            let label = ui.label("From");
            ui.add(value(&mut w.from_deg, limits::WIND_FROM_DEG, 1.0, "°").max_decimals(0))
                .labelled_by(label.id)
                .on_hover_text("The direction it blows from, clockwise from north (270: a westerly)");
            ui.end_row();
            let label = ui.label("Gusts ×");
            ui.add(value(&mut w.gust, limits::GUST, 0.01, ""))
                .labelled_by(label.id)
                .on_hover_text("Gust factor: checked against each UAV type's max wind and the ground-speed floor");
            ui.end_row();
            let label = ui.label("Min ground speed");
            ui.add(value(&mut w.min_ground_mps, limits::MIN_GROUND_MPS, 0.1, " m/s"))
                .labelled_by(label.id)
                .on_hover_text("A UAV type flying slower than this into the gusts is refused");
            ui.end_row();
        });
    });
    before != *wind
}

/// A drag value over `range` (two decimals at most).
fn value<'a>(
    value: &'a mut f64,
    range: std::ops::RangeInclusive<f64>,
    speed: f64,
    suffix: &str,
) -> egui::DragValue<'a> {
    drag(value, range, speed, suffix).max_decimals(2)
}

/// The direction dial: a compass rose with the wind's arrow blowing from
/// `from_deg`; a click or drag on it sets the direction (whole degrees).
fn dial(ui: &mut egui::Ui, from_deg: &mut f64) {
    let (rect, response) = ui.allocate_exact_size(egui::vec2(DIAL, DIAL), egui::Sense::click_and_drag());
    let response = response.on_hover_text("Click or drag to set where the wind blows from");
    response.widget_info(|| egui::WidgetInfo::labeled(egui::Role::Slider, true, "Wind direction"));
    probe::mark(ui, "wind.dial", &response);
    let centre = rect.center();
    let radius = DIAL * 0.5 - 12.0;
    if let Some(p) = response.interact_pointer_pos().filter(|_| response.clicked() || response.dragged()) {
        let d = p - centre;
        if d.length() > 2.0 {
            // Screen y points down: north is up.
            let bearing = f64::from(d.x).atan2(f64::from(-d.y)).to_degrees().rem_euclid(360.0);
            *from_deg = bearing.round() % 360.0;
        }
    }
    let visuals = ui.visuals();
    let painter = ui.painter_at(rect.expand(1.0));
    painter.circle_stroke(centre, radius, egui::Stroke::new(1.0, visuals.weak_text_color()));
    let font = egui::FontId::proportional(10.0);
    for (text, deg) in [("N", 0.0_f32), ("E", 90.0), ("S", 180.0), ("W", 270.0)] {
        let (s, c) = deg.to_radians().sin_cos();
        let at = centre + egui::vec2(s, -c) * (radius + 5.0);
        painter.text(at, egui::Align2::CENTER_CENTER, text, font.clone(), visuals.weak_text_color());
    }
    // The arrow blows from the rim at `from_deg` through the centre.
    let (s, c) = (*from_deg as f32).to_radians().sin_cos();
    let tail = centre + egui::vec2(s, -c) * radius;
    let head = centre - egui::vec2(s, -c) * (radius * 0.6);
    let colour = visuals.strong_text_color();
    painter.arrow(tail, head - tail, egui::Stroke::new(2.0, colour));
}
