//! The mission clock: the moment of the mission the map shows, its slider,
//! and playing it forward at ×1 to ×1000.

use hexfleet_core::metrics::clock;

/// The speeds the clock plays at (mission seconds per second).
pub const SPEEDS: [f64; 4] = [1.0, 10.0, 100.0, 1000.0];

/// The longest real time one frame advances the clock by, seconds (a
/// stalled frame does not jump the mission ahead).
const MAX_FRAME_S: f64 = 0.1;

/// The moment shown and how it moves.
#[derive(Debug, Clone, PartialEq)]
pub struct MissionClock {
    /// The moment, seconds from the mission's start.
    pub t_s: f64,
    /// Whether the map shows the mission at `t_s` (else the plan as planned).
    pub shown: bool,
    /// Whether the clock runs.
    pub playing: bool,
    /// Mission seconds per real second (one of [`SPEEDS`]).
    pub speed: f64,
}

impl Default for MissionClock {
    fn default() -> MissionClock {
        MissionClock { t_s: 0.0, shown: false, playing: false, speed: 100.0 }
    }
}

impl MissionClock {
    /// Moves the clock on by `real_s` seconds of real time (while it
    /// plays), stopping at `end_s`; returns whether it moved.
    pub fn advance(&mut self, real_s: f64, end_s: f64) -> bool {
        if !self.playing {
            return false;
        }
        let before = self.t_s;
        self.t_s = (self.t_s + real_s.clamp(0.0, MAX_FRAME_S) * self.speed).min(end_s);
        if self.t_s >= end_s {
            self.playing = false;
        }
        self.t_s > before
    }

    /// Keeps the moment within the mission `0..=end_s` (after a new plan).
    pub fn clamp_to(&mut self, end_s: f64) {
        self.t_s = self.t_s.clamp(0.0, end_s.max(0.0));
    }

    /// The controls: play or pause, the moment's slider over `0..=end_s`,
    /// the speed, and a button back to the plan as planned. Returns whether
    /// the moment or what is shown changed.
    pub fn controls_ui(&mut self, ui: &mut egui::Ui, end_s: f64) -> bool {
        let before = self.clone();
        let end_s = end_s.max(1.0);
        ui.horizontal(|ui| {
            let play = if self.playing { "Stop" } else { "Play" };
            if ui.button(play).on_hover_text("Fly the mission on the map").clicked() {
                self.playing = !self.playing;
                self.shown = true;
                if self.playing && self.t_s >= end_s {
                    self.t_s = 0.0;
                }
            }
            ui.spacing_mut().slider_width = (ui.available_width() - 330.0).clamp(160.0, 600.0);
            let moved = ui
                .add(
                    egui::Slider::new(&mut self.t_s, 0.0..=end_s)
                        .text("Mission time")
                        .custom_formatter(|t, _| clock(t))
                        .custom_parser(|text| hexfleet_core::replan::parse_time(text).ok()),
                )
                .on_hover_text("The moment the map shows: every UAV where it is, the cells flown dimmed");
            if moved.changed() || moved.dragged() {
                self.shown = true;
            }
            egui::ComboBox::from_id_salt("clock_speed")
                .width(64.0)
                .selected_text(speed_label(self.speed))
                .show_ui(ui, |ui| {
                    for speed in SPEEDS {
                        ui.selectable_value(&mut self.speed, speed, speed_label(speed));
                    }
                })
                .response
                .on_hover_text("Mission seconds per second while playing");
            if ui
                .add_enabled(self.shown, egui::Button::new("Plan view"))
                .on_hover_text("Back to the plan as planned")
                .clicked()
            {
                self.shown = false;
                self.playing = false;
            }
        });
        *self != before
    }
}

/// `speed` as the speed box says it: "×100".
pub fn speed_label(speed: f64) -> String {
    format!("×{speed}")
}

#[cfg(test)]
mod tests {
    #![allow(clippy::float_cmp)] // the clock stops exactly at the end

    use super::*;

    #[test]
    fn the_clock_plays_at_its_speed_and_stops_at_the_end() {
        let mut c = MissionClock { playing: true, speed: 100.0, ..MissionClock::default() };
        assert!(c.advance(0.05, 600.0));
        assert!((c.t_s - 5.0).abs() < 1e-9);
        // A stalled frame moves it at most MAX_FRAME_S of real time.
        c.advance(3.0, 600.0);
        assert!((c.t_s - 15.0).abs() < 1e-9);
        c.speed = 1000.0;
        for _ in 0..10 {
            c.advance(0.1, 600.0);
        }
        assert_eq!(c.t_s, 600.0);
        assert!(!c.playing, "it stops at the end");
        assert!(!c.advance(0.1, 600.0));
        c.clamp_to(300.0);
        assert_eq!(c.t_s, 300.0);
    }
}
