//! The menus and panels around the map: the menu bar and the actions it
//! and the shortcuts perform, the scenario panel, the progress bar, the
//! metrics and the timeline.

use crate::files::OpenKind;
use crate::shortcuts::{self, Action};
use crate::ui::area_editor::{self};
use crate::ui::{metrics_panel, probe, scenario_panel};
use crate::worker::{Command, PhaseKind};
use hexfleet_core::Scenario;
use hexfleet_core::export::Format;

use super::HexfleetApp;
use super::document::Pending;

impl HexfleetApp {
    pub(super) fn perform(&mut self, action: Action) {
        let dragging = self.ctx.input(|i| i.pointer.any_down());
        match action {
            Action::Undo | Action::Redo if dragging => {} // the drag is not over: nothing to undo yet
            Action::Undo => {
                if let Some(previous) = self.history.undo(&self.state()) {
                    self.set_state(previous);
                }
            }
            Action::Redo => {
                if let Some(next) = self.history.redo(&self.state()) {
                    self.set_state(next);
                }
            }
            Action::Fit => self.fit_requested = true,
            Action::Open => self.ask_before(Pending::Open(None)),
            Action::Save | Action::SaveAs | Action::Export => {
                #[cfg(test)]
                self.performed.push(action);
                #[cfg(not(test))]
                if action == Action::Export {
                    self.export_dialog(self.last_export, false);
                } else {
                    self.save_dialog(action == Action::SaveAs);
                }
            }
        }
    }

    /// The View menu.
    pub(super) fn view_menu(
        &mut self,
        ui: &mut egui::Ui,
        action: &mut Option<Action>,
        with_key: &dyn Fn(&str, &egui::KeyboardShortcut) -> egui::Button<'static>,
    ) {
        if ui.add(with_key("Fit to area", &shortcuts::FIT)).clicked() {
            *action = Some(Action::Fit);
            ui.close();
        }
        ui.checkbox(&mut self.settings.show_timings, "Show planning times");
        ui.checkbox(&mut self.settings.show_legend, "Show the legend");
        ui.checkbox(&mut self.settings.show_timeline, "Show the timeline");
        let repeatable = self.plan.clone().filter(|p| p.replan.is_none());
        let heat = egui::Checkbox::new(&mut self.settings.show_revisit, "Revisit-interval heat map");
        let heat = ui
            .add_enabled(repeatable.is_some(), heat)
            .on_hover_text(format!(
                "The plan flown in rounds until {}× its makespan: each cell coloured by its longest revisit interval",
                crate::ui::mission_layer::HEAT_ROUNDS
            ))
            .on_disabled_hover_text("A re-planned mission is flown once: repeat the plan it resumes");
        if heat.changed()
            && self.settings.show_revisit
            && let Some(plan) = &repeatable
            && let Err(err) = self.mission.rounds(plan)
        {
            self.file_status = Some(crate::files::FileStatus::Failed(format!("no heat map: {err}")));
        }
        ui.add_enabled(
            self.terrain.dem().is_some(),
            egui::Checkbox::new(&mut self.settings.show_terrain, "Shade the terrain"),
        )
        .on_hover_text("The elevation model's hillshade, tinted by height, under the cells");
        if ui
            .checkbox(&mut self.settings.north_up, "North up")
            .on_hover_text("Turn the map so north is up (else the area's x axis runs across)")
            .changed()
        {
            self.fit_requested = true;
        }
        ui.menu_button("Background", |ui| {
            let mut chosen = self.background_setting().clone();
            if self.background.menu_ui(ui, &mut chosen) {
                self.settings.background = chosen;
                self.background_override = None;
            }
        });
    }

    /// The File menu's entries that open an area, zones or an elevation model.
    fn open_menu_items(&mut self, ui: &mut egui::Ui) {
        let open_area = ui.button("Open area…").on_hover_text("A GeoJSON or KML polygon: the new boundary");
        probe::mark(ui, "file.open_area", &open_area);
        if open_area.clicked() {
            self.open_area(OpenKind::Area);
            ui.close();
        }
        if ui
            .add_enabled(self.settings.scenario.area.is_some(), egui::Button::new("Open no-fly zones…"))
            .on_hover_text("A GeoJSON or KML file whose every polygon is a no-fly zone")
            .clicked()
        {
            self.open_area(OpenKind::NoFly);
            ui.close();
        }
        let points = ui.button("Open points…").on_hover_text(
            "Points of interest to visit (CSV lat,lon or x_m,y_m; GeoJSON or KML points): a points mission",
        );
        probe::mark(ui, "file.open_points", &points);
        if points.clicked() {
            self.open_area(OpenKind::Points);
            ui.close();
        }
        let elevation = ui
            .button("Open elevation…")
            .on_hover_text("A GeoTIFF or SRTM .hgt elevation model: the plan flies above the ground");
        probe::mark(ui, "file.open_elevation", &elevation);
        if elevation.clicked() {
            self.open_area(OpenKind::Elevation);
            ui.close();
        }
    }

    /// File → Export (and natively Export as .zip), for a `current` plan.
    fn export_menu(
        &mut self,
        ui: &mut egui::Ui,
        current: bool,
        with_key: &dyn Fn(&str, &egui::KeyboardShortcut) -> egui::Button<'static>,
    ) {
        ui.add_enabled_ui(current, |ui| {
            let menu = ui.menu_button("Export", |ui| {
                for format in Format::ALL {
                    let button = if format == self.last_export {
                        with_key(format.label(), &shortcuts::EXPORT)
                    } else {
                        egui::Button::new(format.label())
                    };
                    let entry = ui.add(button);
                    probe::mark(ui, export_target(format), &entry);
                    if entry.clicked() {
                        self.export_dialog(format, false);
                        ui.close();
                    }
                }
            });
            probe::mark(ui, "file.export", &menu.response);
            // The browser's Export is one .zip already.
            if !cfg!(target_arch = "wasm32") {
                ui.menu_button("Export as .zip", |ui| {
                    for format in Format::ALL {
                        if ui.button(format.label()).clicked() {
                            self.export_dialog(format, true);
                            ui.close();
                        }
                    }
                });
            }
        });
    }

    pub(super) fn menu_ui(&mut self, ui: &mut egui::Ui) {
        let ctx = ui.ctx().clone();
        let with_key = |text: &str, shortcut: &egui::KeyboardShortcut| {
            egui::Button::new(text.to_owned()).shortcut_text(ctx.format_shortcut(shortcut))
        };
        let mut action = None;
        egui::MenuBar::new().ui(ui, |ui| {
            let file = ui.menu_button("File", |ui| {
                if ui.add(with_key("Open plan…", &shortcuts::OPEN)).clicked() {
                    action = Some(Action::Open);
                    ui.close();
                }
                self.open_menu_items(ui);
                if !cfg!(target_arch = "wasm32") {
                    ui.add_enabled_ui(!self.settings.recent_files.is_empty(), |ui| {
                        ui.menu_button("Open recent", |ui| {
                            for path in self.settings.recent_files.clone() {
                                if ui.button(&path).clicked() {
                                    self.ask_before(Pending::Open(Some(path)));
                                    ui.close();
                                }
                            }
                        });
                    });
                }
                let current = self.plan_is_current();
                let save = ui.add_enabled(current, with_key("Save plan", &shortcuts::SAVE));
                probe::mark(ui, "file.save", &save);
                if save.clicked() {
                    action = Some(Action::Save);
                    ui.close();
                }
                let save_as = ui.add_enabled(current, with_key("Save plan as…", &shortcuts::SAVE_AS));
                probe::mark(ui, "file.save_as", &save_as);
                if save_as.clicked() {
                    action = Some(Action::SaveAs);
                    ui.close();
                }
                let image = ui
                    .add_enabled(
                        self.live.grid.is_some() && !self.image_export.busy(),
                        egui::Button::new("Export image…"),
                    )
                    .on_hover_text("The map as shown, as a PNG picture at a size of your choice");
                probe::mark(ui, "file.export_image", &image);
                if image.clicked() {
                    self.image_export.open_dialog();
                    ui.close();
                }
                self.export_menu(ui, current, &with_key);
            });
            probe::mark(ui, "menu.file", &file.response);
            ui.menu_button("Edit", |ui| {
                if ui.add_enabled(self.history.can_undo(), with_key("Undo", &shortcuts::UNDO)).clicked() {
                    action = Some(Action::Undo);
                    ui.close();
                }
                if ui.add_enabled(self.history.can_redo(), with_key("Redo", &shortcuts::REDO)).clicked() {
                    action = Some(Action::Redo);
                    ui.close();
                }
            });
            ui.menu_button("View", |ui| self.view_menu(ui, &mut action, &with_key));
            ui.menu_button("Scenario", |ui| {
                if ui.button("Reset to the paper's 300 m × 300 m").clicked() {
                    self.settings.scenario = Scenario::default();
                    self.fit_requested = true;
                    if self.settings.auto_replan {
                        self.replan();
                    }
                    ui.close();
                }
            });
        });
        if let Some(action) = action {
            self.perform(action);
        }
    }

    pub(super) fn left_panel_ui(&mut self, ui: &mut egui::Ui) {
        ui.heading("Scenario");
        let area_before = self.settings.scenario.area.is_some();
        let mut changed = area_editor::panel_ui(ui, &mut self.settings.scenario, &mut self.editor);
        changed |= scenario_panel::scenario_ui(ui, &mut self.settings.scenario);
        changed |= self.bases_editor.panel_ui(ui, &mut self.settings.scenario);
        self.fit_requested |= area_before != self.settings.scenario.area.is_some();
        if changed && self.settings.auto_replan {
            self.replan();
        }
        ui.separator();
        ui.heading("Run");
        let actions = scenario_panel::run_controls_ui(ui, &mut self.settings);
        if actions.mode_changed {
            self.worker.send(Command::SetMode(self.settings.mode()));
        }
        if actions.step {
            self.worker.send(Command::Step(1));
        }
        if actions.replan {
            self.replan();
        }
        self.progress_ui(ui);
        if cfg!(target_arch = "wasm32") {
            // The browser says where it plans (a worker, or frames as the fallback).
            ui.weak(format!("Planning in {}", self.worker.planner()));
        }
        if let Some(error) = &self.error {
            ui.colored_label(egui::Color32::from_rgb(190, 30, 30), format!("Error: {error}"));
        }
        if let Some(reason) = &self.worker_gone {
            ui.colored_label(
                egui::Color32::from_rgb(190, 30, 30),
                format!("The planner stopped: {reason}. It restarts on the next edit or Re-plan."),
            );
        }
        if let Some(status) = &self.file_status {
            let color = if status.is_ok() {
                egui::Color32::from_rgb(30, 120, 50)
            } else {
                egui::Color32::from_rgb(190, 30, 30)
            };
            ui.colored_label(color, status.text());
        }
    }

    /// The run's progress: the fraction done and what it is doing.
    /// The run's progress (0 to 1) and what it is doing. Where only the
    /// UAVs needed fly, one progress over the whole search of fleet sizes:
    /// each size's plan is a share of it.
    pub(super) fn progress(&self) -> (f32, String) {
        let live = &self.live;
        let uavs = live.sizes.map_or(self.settings.scenario.uavs, |s| s.planning).max(1);
        let (fraction, text) = if live.phase == Some(PhaseKind::Splitting) {
            let done = live.sorties.len().min(uavs);
            (0.9 + 0.1 * done as f32 / uavs as f32, format!("splitting sorties {done}/{uavs}"))
        } else if live.phase == Some(PhaseKind::Touring) {
            let done = live.tours.len().saturating_sub(1).min(uavs);
            (0.5 + 0.4 * done as f32 / uavs as f32, format!("optimising tours {done}/{uavs}"))
        } else {
            let total = live.to_assign.max(1);
            (0.5 * live.assigned as f32 / total as f32, format!("assigning cells {}/{}", live.assigned, live.to_assign))
        };
        match live.sizes {
            Some(s) => (
                s.fraction(f64::from(fraction)) as f32,
                format!(
                    "{} UAVs (fleet size {} of at most {}): {text}",
                    s.planning,
                    s.planned + 1,
                    s.planned + 1 + s.left_at_most
                ),
            ),
            None => (fraction, text),
        }
    }

    /// Cells each UAV holds in what the map shows (the run so far, or the plan).
    pub(super) fn live_counts(&self) -> Vec<usize> {
        self.live.counts.clone()
    }

    /// The right panel: the comparison, the run in progress and the plan's metrics.
    pub(super) fn metrics_panel(&mut self, ui: &mut egui::Ui) {
        egui::Panel::right("metrics").resizable(false).exact_size(320.0).show(ui, |ui| {
            egui::ScrollArea::both().show(ui, |ui| {
                if metrics_panel::comparison_ui(ui, self.comparison.as_deref(), self.comparing) {
                    self.compare_methods();
                }
                ui.add_space(4.0);
                if self.live.running {
                    let (_, status) = self.progress();
                    metrics_panel::running_ui(ui, &status, &self.live_counts());
                    ui.add_space(6.0);
                }
                match &self.plan {
                    Some(plan) if self.live.running => {
                        ui.label(
                            egui::RichText::new("Previous plan (replaced when the new one is ready)").italics().weak(),
                        );
                        ui.scope(|ui| {
                            ui.multiply_opacity(0.45);
                            metrics_panel::metrics_ui(ui, plan, None);
                        });
                    }
                    Some(plan) => metrics_panel::metrics_ui(
                        ui,
                        plan,
                        self.timings.as_ref().filter(|_| self.settings.show_timings),
                    ),
                    None => {
                        ui.label("No plan yet.");
                    }
                }
            });
        });
    }

    /// The timeline below the map (dimmed while a new plan runs), with the
    /// mission clock; a UAV's menu on it re-plans from the clock's moment.
    pub(super) fn timeline_panel(&mut self, ui: &mut egui::Ui) {
        if self.settings.show_timeline
            && let Some(plan) = self.plan.clone()
        {
            let height =
                crate::ui::timeline::panel_height(crate::ui::timeline::rows(&plan).0.len(), ui.available_height());
            let dem = self.terrain.dem().cloned();
            // The UAVs' menu acts at the moment shown: only while one is.
            let motion = (!self.live.running && self.clock.shown).then(|| self.mission.motion(&plan).ok()).flatten();
            let asked = egui::Panel::bottom("timeline")
                .resizable(false)
                .exact_size(height)
                .show(ui, |ui| {
                    if self.live.running {
                        ui.multiply_opacity(0.45);
                    }
                    let moment = crate::ui::timeline::Moment { clock: &mut self.clock, motion: motion.as_deref() };
                    crate::ui::timeline::timeline_ui(ui, &plan, dem.as_deref(), moment)
                })
                .inner;
            if let Some(asked) = asked {
                self.on_asked(asked);
            }
        }
    }

    pub(super) fn progress_ui(&self, ui: &mut egui::Ui) {
        if !self.live.running {
            let text = if self.error.is_some() || self.worker_gone.is_some() { "stopped" } else { "plan ready" };
            ui.add(egui::ProgressBar::new(1.0).text(text));
            return;
        }
        let (fraction, text) = self.progress();
        let paused = if self.settings.paused { " (paused)" } else { "" };
        ui.add(egui::ProgressBar::new(fraction).text(format!("{text}{paused}")));
    }
}

/// The name scripts find File → Export → `format` by (see [`probe`]).
fn export_target(format: Format) -> &'static str {
    match format {
        Format::Qgc => "export.qgc",
        Format::Wpl => "export.wpl",
        Format::Kml => "export.kml",
        Format::GeoJson => "export.geojson",
        Format::Csv => "export.csv",
        Format::Dji => "export.dji",
        Format::Litchi => "export.litchi",
    }
}
