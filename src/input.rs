//! How the app reads the pointer: clicks that survive slow frames.
//!
//! egui times a press by the frame that saw it, not by the event: a press
//! and its release seen in two frames more than `max_click_duration` apart
//! (0.8 s by default) make no click. A page planning 100,000 cells in the
//! browser, or any slow machine, draws a frame a second or fewer, so a
//! quick click could be lost there. The app allows a press this long.

/// The longest press, in seconds, that still counts as a click.
pub const MAX_CLICK_S: f64 = 4.0;

/// Sets `ctx`'s input options for the app (see the module documentation).
pub fn configure(ctx: &egui::Context) {
    ctx.options_mut(|o| o.input_options.max_click_duration = MAX_CLICK_S);
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A click whose press and release come in frames 2.5 s apart clicks
    /// the button (and would not with egui's default).
    #[test]
    fn a_click_spread_over_slow_frames_still_clicks() {
        let clicked = |configured: bool| {
            let ctx = egui::Context::default();
            if configured {
                configure(&ctx);
            }
            let mut rect = egui::Rect::NOTHING;
            let mut clicked = false;
            let pos = |r: egui::Rect| r.center();
            for (time, event) in [(0.0, None), (0.1, Some(0)), (0.2, Some(1)), (2.7, Some(2)), (2.8, None)] {
                let events = match event {
                    Some(0) => vec![egui::Event::PointerMoved(pos(rect))],
                    Some(k) => vec![egui::Event::PointerButton {
                        pos: pos(rect),
                        button: egui::PointerButton::Primary,
                        pressed: k == 1,
                        modifiers: egui::Modifiers::NONE,
                    }],
                    None => Vec::new(),
                };
                let input = egui::RawInput { time: Some(time), events, ..Default::default() };
                let mut output = ctx.run_ui(input, |ui| {
                    let response = ui.button("button");
                    rect = response.rect;
                    clicked |= response.clicked();
                });
                output.textures_delta.clear();
            }
            clicked
        };
        assert!(clicked(true), "the slow click was lost");
        assert!(!clicked(false), "egui's default counts it: the test shows nothing");
    }
}
