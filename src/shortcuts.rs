//! The app's actions and their keyboard shortcuts (Ctrl on Linux and
//! Windows, Cmd on macOS). The menus show the same shortcuts.

use egui::{Key, KeyboardShortcut, Modifiers};

/// File → Open plan.
pub const OPEN: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::O);
/// File → Save plan.
pub const SAVE: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::S);
/// File → Save plan as.
pub const SAVE_AS: KeyboardShortcut = KeyboardShortcut::new(Modifiers { shift: true, ..Modifiers::COMMAND }, Key::S);
/// File → Export, in the format used last (QGroundControl at first).
pub const EXPORT: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::E);
/// Edit → Undo.
pub const UNDO: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::Z);
/// Edit → Redo.
pub const REDO: KeyboardShortcut = KeyboardShortcut::new(Modifiers { shift: true, ..Modifiers::COMMAND }, Key::Z);
/// Edit → Redo, the other common binding.
pub const REDO_Y: KeyboardShortcut = KeyboardShortcut::new(Modifiers::COMMAND, Key::Y);
/// View → Fit to area.
pub const FIT: KeyboardShortcut = KeyboardShortcut::new(Modifiers::NONE, Key::F);

/// What menus and shortcuts ask of the app.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Action {
    /// Open a plan file.
    Open,
    /// Save the plan (to its file, once it has one).
    Save,
    /// Save the plan to a file of the user's choice.
    SaveAs,
    /// Export the plan in the format used last.
    Export,
    /// Undo the last scenario edit.
    Undo,
    /// Redo what was undone.
    Redo,
    /// Fit the map to the area.
    Fit,
}

/// The action of a shortcut pressed this frame, if any (consumed). Undo,
/// redo and fit are left to a text field that has the keyboard.
pub fn take_shortcut(ctx: &egui::Context) -> Option<Action> {
    let typing = ctx.egui_wants_keyboard_input();
    ctx.input_mut(|i| {
        if i.consume_shortcut(&OPEN) {
            Some(Action::Open)
        } else if i.consume_shortcut(&SAVE_AS) {
            Some(Action::SaveAs)
        } else if i.consume_shortcut(&SAVE) {
            Some(Action::Save)
        } else if i.consume_shortcut(&EXPORT) {
            Some(Action::Export)
        } else if typing {
            None
        } else if i.consume_shortcut(&REDO) || i.consume_shortcut(&REDO_Y) {
            Some(Action::Redo)
        } else if i.consume_shortcut(&UNDO) {
            Some(Action::Undo)
        } else if i.consume_shortcut(&FIT) {
            Some(Action::Fit)
        } else {
            None
        }
    })
}

#[cfg(test)]
mod tests {
    use egui_kittest::Harness;

    use super::*;

    #[test]
    fn each_shortcut_gives_its_action() {
        let mut h = Harness::new_ui_state(
            |ui, seen: &mut Vec<Action>| {
                if let Some(action) = take_shortcut(ui.ctx()) {
                    seen.push(action);
                }
            },
            Vec::new(),
        );
        let shift = egui::Modifiers { shift: true, ..egui::Modifiers::COMMAND };
        for (modifiers, key) in [
            (egui::Modifiers::COMMAND, egui::Key::O),
            (egui::Modifiers::COMMAND, egui::Key::S),
            (shift, egui::Key::S),
            (egui::Modifiers::COMMAND, egui::Key::E),
            (egui::Modifiers::COMMAND, egui::Key::Z),
            (shift, egui::Key::Z),
            (egui::Modifiers::COMMAND, egui::Key::Y),
            (egui::Modifiers::NONE, egui::Key::F),
            (egui::Modifiers::NONE, egui::Key::G),
        ] {
            h.key_press_modifiers(modifiers, key);
            h.step();
        }
        let expected = [
            Action::Open,
            Action::Save,
            Action::SaveAs,
            Action::Export,
            Action::Undo,
            Action::Redo,
            Action::Redo,
            Action::Fit,
        ];
        assert_eq!(h.state().as_slice(), expected.as_slice());
    }
}
