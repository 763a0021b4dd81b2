//! What the app tells the page it runs in (the browser build): the finished
//! plan's key figures (`<pre id="plan_summary">`) and, every frame, the UI's
//! state (`<pre id="ui_state">`), so that tests and scripts read what the
//! canvas shows and drive it by events rather than by guessed positions and
//! sleeps. Natively nothing is written; the state is still kept, so that it
//! is the same code on both.

use hexfleet_core::Plan;

use crate::tiles::layer::Drawn;
use crate::ui::probe::Mark;

/// A finished plan's key figures, as the app publishes them: fleet size,
/// cells, sink, the fleet and metrics. The browser's end-to-end test compares the
/// browser's summary with the desktop app's.
pub fn plan_summary(plan: &Plan) -> serde_json::Value {
    serde_json::json!({
        "uavs": plan.scenario.uavs,
        "flying": plan.starts.len(),
        "cells": plan.cells.len(),
        "sink": plan.sink,
        "fleet": plan.scenario.fleet,
        "metrics": plan.metrics,
    })
}

/// Writes `text` into the page's element `id` (the browser build only).
#[cfg(target_arch = "wasm32")]
fn write(id: &str, text: &str) {
    if let Some(element) = eframe::web_sys::window().and_then(|w| w.document()).and_then(|d| d.get_element_by_id(id)) {
        element.set_text_content(Some(text));
    }
}

#[cfg(not(target_arch = "wasm32"))]
fn write(_id: &str, _text: &str) {}

/// On the web, writes the finished plan's key figures into the page.
pub fn publish_summary(plan: &Plan) {
    write("plan_summary", &plan_summary(plan).to_string());
}

/// The app's state at the end of a frame, as the page's UI state shows it.
#[derive(Debug, Clone, Copy, Default)]
pub struct Status {
    /// A run is going (assigning, touring or splitting).
    pub running: bool,
    /// Cells of the grid on the map.
    pub cells: usize,
    /// The app is ready for input: a plan is shown, no run is going, no
    /// question waits for an answer and no picture is being exported.
    pub ready: bool,
    /// CSS pixels per point (the page's zoom).
    pub zoom: f32,
    /// The map's tiles this frame: drawn at their level, from a coarser
    /// one while they load, not at all (none without a background).
    pub tiles: Option<Drawn>,
    /// Where the plans are made: `"worker"` (a Web Worker, or natively the
    /// planning thread) or `"in-frame"` (time slices of each frame).
    pub planner: &'static str,
}

/// Frame numbers of input and its effect, kept over frames for the page's
/// UI state.
#[derive(Debug, Default)]
pub struct PageState {
    /// The last frame that saw a pointer button released (a click ends).
    released: u64,
    /// The last frame that saw a pointer button pressed.
    pressed: u64,
    /// The fleet size the panel shows, and the frame it last changed.
    uavs: usize,
    uavs_changed: u64,
}

impl PageState {
    /// Records this frame's input and the fleet size shown, and publishes
    /// the UI state: the frame number, the fleet size and the frame it
    /// changed, the frames of the last pointer press and release, `status`,
    /// and where every marked widget ([`crate::ui::probe`]) was drawn this
    /// frame, in CSS pixels from the canvas's top left corner (with whether
    /// it is enabled and has the keyboard focus).
    pub fn end_frame(&mut self, ctx: &egui::Context, uavs: usize, status: Status, marks: &[Mark]) {
        let frame = ctx.cumulative_frame_nr();
        let (pressed, released) = ctx.input(|i| (i.pointer.any_pressed(), i.pointer.any_released()));
        if pressed {
            self.pressed = frame;
        }
        if released {
            self.released = frame;
        }
        if self.uavs != uavs {
            (self.uavs, self.uavs_changed) = (uavs, frame);
        }
        if cfg!(target_arch = "wasm32") {
            write("ui_state", &self.state(frame, status, marks).to_string());
        }
    }

    /// The UI state as published.
    fn state(&self, frame: u64, status: Status, marks: &[Mark]) -> serde_json::Value {
        let zoom = f64::from(status.zoom);
        let targets: serde_json::Map<String, serde_json::Value> = marks
            .iter()
            .map(|m| {
                let value = serde_json::json!({
                    "x": f64::from(m.rect.min.x) * zoom,
                    "y": f64::from(m.rect.min.y) * zoom,
                    "w": f64::from(m.rect.width()) * zoom,
                    "h": f64::from(m.rect.height()) * zoom,
                    "enabled": m.enabled,
                    "focused": m.focused,
                });
                (m.name.to_owned(), value)
            })
            .collect();
        serde_json::json!({
            "frame": frame,
            "uavs": self.uavs,
            "uavs_changed": self.uavs_changed,
            "pressed": self.pressed,
            "released": self.released,
            "running": status.running,
            "cells": status.cells,
            "ready": status.ready,
            "tiles": status.tiles.map(|t| serde_json::json!({
                "zoom": t.zoom, "exact": t.exact, "coarser": t.coarser, "missing": t.missing,
            })),
            "planner": status.planner,
            "targets": targets,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_state_places_marked_widgets_in_css_pixels() {
        let page = PageState { released: 7, pressed: 6, uavs: 4, uavs_changed: 2 };
        let mark = Mark {
            name: "scenario.uavs_more",
            rect: egui::Rect::from_min_size(egui::pos2(10.0, 20.0), egui::vec2(30.0, 8.0)),
            enabled: true,
            focused: false,
        };
        let status = Status { running: false, cells: 85, ready: true, zoom: 1.5, tiles: None, planner: "worker" };
        let state = page.state(9, status, &[mark]);
        assert_eq!(
            state["targets"]["scenario.uavs_more"],
            serde_json::json!({ "x": 15.0, "y": 30.0, "w": 45.0, "h": 12.0, "enabled": true, "focused": false })
        );
        assert_eq!((state["frame"].as_u64(), state["released"].as_u64()), (Some(9), Some(7)));
        assert_eq!(state["ready"], serde_json::json!(true));
        assert_eq!(state["planner"], serde_json::json!("worker"));
    }
}
