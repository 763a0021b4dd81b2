//! A UAV's context menu at the moment shown (on the timeline and on the
//! map): *Lost here* and *Back now*, each a re-plan from that moment.

use hexfleet_core::metrics::clock;
use hexfleet_core::motion::{Activity, UavState};

/// What the person at the base says happened to a UAV.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MissionEvent {
    /// The UAV is lost: its cells not flown yet go to the others.
    Lost,
    /// The UAV comes back at once: the rest of its sortie goes to the others.
    Back,
}

/// A UAV and what happened to it, asked for in the menu.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Asked {
    /// The UAV.
    pub uav: usize,
    /// What happened.
    pub event: MissionEvent,
    /// The moment the menu showed, seconds from the mission's start.
    pub at_s: f64,
}

/// The menu's entries for UAV `uav` named `name` in `state` at `t_s`.
pub fn entries_ui(ui: &mut egui::Ui, (uav, name): (usize, &str), state: &UavState, t_s: f64) -> Option<Asked> {
    ui.label(egui::RichText::new(format!("{name} at {}", clock(t_s))).strong());
    let lost = state.activity == Activity::Lost;
    let flying = matches!(state.activity, Activity::Flying { .. });
    let mut asked = None;
    if ui
        .add_enabled(!lost, egui::Button::new("Lost here"))
        .on_hover_text("Its cells not flown yet go to the UAVs left, re-planned from this moment (undoable)")
        .on_disabled_hover_text("Already lost")
        .clicked()
    {
        asked = Some(Asked { uav, event: MissionEvent::Lost, at_s: t_s });
        ui.close();
    }
    if ui
        .add_enabled(flying, egui::Button::new("Back now"))
        .on_hover_text("It returns to its base at once; the rest of its sortie is re-planned (undoable)")
        .on_disabled_hover_text("Only a UAV in the air can come back early")
        .clicked()
    {
        asked = Some(Asked { uav, event: MissionEvent::Back, at_s: t_s });
        ui.close();
    }
    asked
}

/// The UAV menu of `response`: a secondary click over a UAV (`pick` says
/// which UAV is at a position, if any) opens it, and it shows while open;
/// `entries` fills it for the UAV picked.
pub fn context_menu(
    response: &egui::Response,
    pick: impl Fn(egui::Pos2) -> Option<usize>,
    entries: impl FnOnce(&mut egui::Ui, usize) -> Option<Asked>,
) -> Option<Asked> {
    let id = response.id.with("uav_menu");
    if response.secondary_clicked() {
        let picked = response.interact_pointer_pos().and_then(&pick);
        response.ctx.data_mut(|d| d.insert_temp(id, picked));
    }
    let uav: usize = response.ctx.data(|d| d.get_temp::<Option<usize>>(id)).flatten()?;
    let mut asked = None;
    response.context_menu(|ui| asked = entries(ui, uav));
    asked
}
