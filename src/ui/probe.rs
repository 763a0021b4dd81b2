//! Named places of the UI: the widgets that scripts drive, and where each
//! one was drawn this frame.
//!
//! A widget that a script clicks (a menu entry, "+", a value) is marked by
//! name as it is drawn; the marks of a frame are read once at its end
//! ([`take`]). The browser build publishes them in the page's UI state, so
//! the end-to-end test clicks an entry only once the app says that it is
//! shown and where, instead of guessing a position and waiting. Only what
//! can be clicked now is marked: nothing during a popup's sizing pass (drawn
//! invisibly to measure it) and nothing clipped away.

use egui::{Id, Rect};

/// One marked widget.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Mark {
    /// The widget's name (stable: scripts use it).
    pub name: &'static str,
    /// Where it was drawn, in points.
    pub rect: Rect,
    /// Whether it takes input (not greyed out).
    pub enabled: bool,
    /// Whether it has the keyboard focus (a value being typed into).
    pub focused: bool,
}

/// Where a frame's marks are kept until [`take`].
fn key() -> Id {
    Id::unique("hexfleet.probe.marks")
}

/// Marks `response`'s widget as `name` for this frame, if it can be
/// clicked now: drawn for real (not a sizing pass) and not clipped away.
pub fn mark(ui: &egui::Ui, name: &'static str, response: &egui::Response) {
    if ui.is_sizing_pass() || !ui.is_visible() {
        return;
    }
    let rect = response.rect.intersect(ui.clip_rect());
    if !rect.is_positive() {
        return;
    }
    let mark = Mark { name, rect, enabled: response.enabled(), focused: response.has_focus() };
    ui.ctx().data_mut(|d| d.get_temp_mut_or_default::<Vec<Mark>>(key()).push(mark));
}

/// The marks of this frame, in the order they were drawn (the frame's list
/// is emptied: the next frame starts anew).
pub fn take(ctx: &egui::Context) -> Vec<Mark> {
    ctx.data_mut(|d| d.get_temp_mut_or_default::<Vec<Mark>>(key()).drain(..).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn marks_name_the_widgets_drawn_this_frame_only() {
        let ctx = egui::Context::default();
        let frame = |show_second: bool| {
            let mut marks = Vec::new();
            let mut output = ctx.run_ui(egui::RawInput::default(), |ui| {
                let first = ui.button("first");
                mark(ui, "first", &first);
                if show_second {
                    let second = ui.add_enabled(false, egui::Button::new("second"));
                    mark(ui, "second", &second);
                }
                marks = take(ui.ctx());
            });
            output.textures_delta.clear();
            marks
        };
        let marks = frame(true);
        let names: Vec<_> = marks.iter().map(|m| (m.name, m.enabled)).collect();
        assert_eq!(names, [("first", true), ("second", false)]);
        assert!(marks[0].rect.max.y <= marks[1].rect.min.y, "{marks:?}");
        // The next frame holds only what it drew.
        let names: Vec<_> = frame(false).iter().map(|m| m.name).collect();
        assert_eq!(names, ["first"]);
    }
}
