//! The document: opening plans and areas, saving, exporting, the window
//! title, and the question asked before unsaved edits are lost.

use crate::files::{FileStatus, OpenKind, Opened, SavePoint, Saved};
use crate::history::History;
use hexfleet_core::area::AreaSpec;
use hexfleet_core::export::Format;
use hexfleet_core::{Method, Plan};
use std::sync::Arc;

use super::HexfleetApp;
#[cfg(test)]
use crate::shortcuts::Action;

/// What waits for the user's answer about unsaved changes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) enum Pending {
    /// Open a file (the dialog, or this path).
    Open(Option<String>),
    /// Close the window.
    Close,
}

impl HexfleetApp {
    /// Loads a plan file's text; on error keeps the current plan and says why.
    /// A loaded plan is shown as it is (never re-planned) until the next edit.
    pub fn load_plan_text(&mut self, name: &str, text: &str) {
        match Plan::from_json(text).map_err(|e| e.to_string()).and_then(|plan| {
            let prepared = plan.scenario.prepare_with(plan.area.as_ref()).map_err(|e| e.to_string())?;
            Ok((plan, prepared))
        }) {
            Ok((plan, prepared)) => {
                self.settings.scenario = plan.scenario.clone();
                let plan = Arc::new(plan);
                self.planned = plan.replan.is_none().then(|| Arc::clone(&plan));
                self.saved_replan = plan.replan.is_some().then(|| Arc::clone(&plan));
                self.show_plan(plan, prepared.grid);
                self.clock = crate::ui::mission_clock::MissionClock::default();
                self.fit_requested = true;
                self.history = History::new(&self.state());
                self.editor.reset();
                self.saved = self.settings.scenario.clone();
                self.document = Some(name.to_owned());
                // A file saved to before is not this document's: Save asks again.
                self.files.forget_saved_file();
                self.file_status = Some(match (self.plan.as_deref(), self.terrain.dem()) {
                    // With the model it was made over open, its altitudes are checked.
                    (Some(p), Some(dem))
                        if p.terrain
                            .as_ref()
                            .is_some_and(|t| t.dems.iter().map(|d| &d.file).eq(self.terrain.names().iter())) =>
                    {
                        match hexfleet_core::terrain::check_against(p, dem) {
                            Ok(()) => FileStatus::Done(format!(
                                "opened {name} (altitudes checked against the elevation model)"
                            )),
                            Err(err) => FileStatus::Failed(format!("opened {name}, but {err}")),
                        }
                    }
                    _ => FileStatus::Done(format!("opened {name}")),
                });
            }
            Err(err) => self.file_status = Some(FileStatus::Failed(format!("{name}: {err}"))),
        }
    }

    /// Reads an area file (GeoJSON or KML) as the new boundary
    /// ([`OpenKind::Area`]) or as more no-fly zones ([`OpenKind::NoFly`]);
    /// an edit like any other (undoable, re-planned). On error the scenario
    /// and the plan stay as they are and the status says why.
    pub fn load_area_text(&mut self, kind: OpenKind, name: &str, text: &str) {
        let result = hexfleet_core::area::file::read_polygons(name, text.as_bytes())
            .map_err(|e| e.to_string())
            .and_then(|polygons| {
                let mut scenario = self.settings.scenario.clone();
                match (kind, &mut scenario.area) {
                    (OpenKind::NoFly, Some(area)) => {
                        area.no_fly.extend(polygons.iter().map(hexfleet_core::area::rings_of));
                        scenario.sink = None; // the cells are numbered anew
                    }
                    (OpenKind::NoFly, None) => return Err("open or draw an area first: no-fly zones need one".into()),
                    _ => {
                        let margin = scenario.area.as_ref().map_or(0.0, |a| a.no_fly_margin_m);
                        let area = AreaSpec::from_polygons(&polygons, &[], margin);
                        area.validate().map_err(|e| e.to_string())?;
                        let corner = area.south_west();
                        scenario.mission.origin_lat_deg = corner.lat_deg;
                        scenario.mission.origin_lon_deg = corner.lon_deg;
                        scenario.area = Some(area);
                        scenario.points = None; // an area mission again
                        scenario.sink = None;
                    }
                }
                scenario.fit_extent().map_err(|e| e.to_string())?;
                Ok(scenario)
            });
        match result {
            Ok(scenario) => {
                let what = if kind == OpenKind::NoFly { "no-fly zones" } else { "area" };
                self.file_status = Some(FileStatus::Done(format!("opened {what} {name}")));
                self.fit_requested = true;
                self.settings.scenario = scenario;
                self.editor.reset();
                self.replan();
            }
            Err(err) => self.file_status = Some(FileStatus::Failed(format!("{name}: {err}"))),
        }
    }

    /// Reads a points file (CSV, GeoJSON or KML) as a points mission: the
    /// points replace the area (its polygon, terrain and camera go; bases
    /// given as cells go too, so one base stands at the points' centre
    /// unless others are placed), the coalition formation, which needs start
    /// cells, gives way to cluster formation. An edit like any other
    /// (undoable, re-planned); on error nothing changes and the status says why.
    pub fn load_points(&mut self, name: &str, bytes: &[u8]) {
        let short = name.rsplit(['/', '\\']).next().unwrap_or(name).to_owned();
        let result = hexfleet_core::points::file::read_points_file(&short, bytes).and_then(|file| {
            let mut scenario = self.settings.scenario.clone();
            if let Some(corner) = file.south_west() {
                scenario.mission.origin_lat_deg = corner.lat_deg;
                scenario.mission.origin_lon_deg = corner.lon_deg;
            }
            let points = file.to_local(&scenario.mission)?;
            let (lo, hi) = points
                .iter()
                .fold((glam::DVec2::splat(f64::INFINITY), glam::DVec2::splat(f64::NEG_INFINITY)), |(lo, hi), p| {
                    (lo.min(p.position()), hi.max(p.position()))
                });
            scenario.length_m = hi.x - lo.x;
            scenario.width_m = hi.y - lo.y;
            scenario.area = None;
            scenario.terrain = None;
            scenario.camera = None;
            scenario.sink = None;
            scenario.bases.retain(|b| !matches!(b.at, hexfleet_core::base::Place::Cell(_)));
            if matches!(scenario.method, Method::Coalition | Method::CoalitionAll) {
                scenario.method = Method::Cluster;
            }
            scenario.points = Some(points);
            Ok(scenario)
        });
        match result {
            Ok(scenario) => {
                let count = scenario.points.as_ref().map_or(0, Vec::len);
                self.file_status = Some(FileStatus::Done(format!("opened {count} points from {short}")));
                self.fit_requested = true;
                self.settings.scenario = scenario;
                self.editor.reset();
                self.replan();
            }
            Err(err) => self.file_status = Some(FileStatus::Failed(err.to_string())),
        }
    }

    /// Loads a file the user picked (or says why it could not be read).
    pub(super) fn load_opened(&mut self, opened: &Opened) {
        if opened.kind == OpenKind::Elevation {
            match &opened.data {
                Ok(bytes) => self.load_elevation(&opened.name, bytes),
                Err(err) => self.file_status = Some(FileStatus::Failed(format!("{}: {err}", opened.name))),
            }
            return;
        }
        if opened.kind == OpenKind::Points {
            match &opened.data {
                Ok(bytes) => self.load_points(&opened.name, bytes),
                Err(err) => self.file_status = Some(FileStatus::Failed(format!("{}: {err}", opened.name))),
            }
            return;
        }
        if opened.kind != OpenKind::Plan {
            match opened.text() {
                Ok(text) => self.load_area_text(opened.kind, &opened.name, text),
                Err(err) => self.file_status = Some(FileStatus::Failed(format!("{}: {err}", opened.name))),
            }
            return;
        }
        match opened.text() {
            Ok(text) => {
                let text = text.to_owned();
                self.load_plan_text(&opened.name, &text);
                if !cfg!(target_arch = "wasm32") && self.file_status.as_ref().is_some_and(FileStatus::is_ok) {
                    self.settings.remember_file(&opened.name);
                }
            }
            Err(err) => self.file_status = Some(FileStatus::Failed(format!("{}: {err}", opened.name))),
        }
    }

    /// Opens an elevation model (GeoTIFF or SRTM tile) named `name`: the
    /// plan is flown over it (above the ground, the scenario's altitude as
    /// the AGL), an edit like any other. A file that cannot be read, or a
    /// model that misses the area, changes nothing and the status says why.
    pub fn load_elevation(&mut self, name: &str, bytes: &[u8]) {
        let short = name.rsplit(['/', '\\']).next().unwrap_or(name).to_owned();
        let dem = match crate::ui::terrain_layer::TerrainLayer::read(&short, bytes) {
            Ok(dem) => dem,
            Err(err) => {
                self.file_status = Some(FileStatus::Failed(err));
                return;
            }
        };
        let mut scenario = self.settings.scenario.clone();
        let mode = scenario.terrain.as_ref().map(|t| t.mode).unwrap_or_default();
        let tolerance_m = scenario.terrain.as_ref().and_then(|t| t.tolerance_m);
        scenario.terrain = Some(hexfleet_core::terrain::TerrainSpec { dems: vec![short.clone()], mode, tolerance_m });
        // The model must cover the area: checked on the plan shown, if any.
        if let Some(plan) = &self.plan {
            let mut trial = Plan::clone(plan);
            trial.scenario.terrain.clone_from(&scenario.terrain);
            trial.terrain = None;
            if let Err(err) = hexfleet_core::terrain::fly(&trial, &dem) {
                self.file_status = Some(FileStatus::Failed(format!("{short}: {err}")));
                return;
            }
        }
        self.terrain.set(dem);
        self.file_status = Some(FileStatus::Done(format!("opened elevation model {short}")));
        self.settings.scenario = scenario;
        self.replan();
    }

    /// A finished plan as shown: flown over the open model where its
    /// scenario has terrain. Without the model (or where it cannot be
    /// flown) the plan is shown level, its scenario without terrain (so it
    /// is not saved as the scenario's), and the status says why.
    pub(super) fn over_terrain(&mut self, plan: Arc<Plan>) -> Arc<Plan> {
        let Some(spec) = &plan.scenario.terrain else { return plan };
        let open = self.terrain.names();
        let failed = match self.terrain.dem() {
            Some(dem) if open == spec.dems => match hexfleet_core::terrain::fly(&plan, dem) {
                Ok(flown) => return Arc::new(flown),
                Err(err) => err.to_string(),
            },
            _ => format!(
                "open the elevation model {} (File → Open elevation…) to fly this plan over it; shown above the base",
                spec.dems.join(", ")
            ),
        };
        self.file_status = Some(FileStatus::Failed(failed));
        let mut level = Plan::clone(&plan);
        level.scenario.terrain = None;
        Arc::new(level)
    }

    /// Opens the elevation model at `path`, as File → Open elevation… does.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn open_elevation_path(&mut self, path: &std::path::Path) {
        self.load_opened(&crate::files::read(path, OpenKind::Elevation));
    }

    /// Opens the plan file at `path`; on error keeps the current plan and says why.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn open_path(&mut self, path: &std::path::Path) {
        self.load_opened(&crate::files::read(path, OpenKind::Plan));
    }

    /// Writes the current plan in `format` as the folder `folder`, whole or not at all.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn export_to(&mut self, format: Format, folder: &std::path::Path) {
        if !self.check_current() {
            return;
        }
        let Some(plan) = &self.plan else { return };
        self.file_status = Some(match hexfleet_core::export::export(plan, format) {
            Ok(files) => crate::files::export_into(folder, format, &files),
            Err(err) => FileStatus::Failed(format!("export failed: {err}")),
        });
    }

    /// Writes the current plan in `format` as the zip archive `path`, as
    /// File → Export as .zip does.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn export_zip_to(&mut self, format: Format, path: &std::path::Path) {
        if !self.check_current() {
            return;
        }
        let Some(plan) = &self.plan else { return };
        self.file_status = Some(match hexfleet_core::export::export(plan, format) {
            Ok(files) => crate::files::export_zip_into(path, format, &files),
            Err(err) => FileStatus::Failed(format!("export failed: {err}")),
        });
    }

    /// The current plan as file text, if there is one.
    pub fn plan_text(&self) -> Option<String> {
        self.plan.as_ref().map(|p| p.to_json())
    }

    /// What a save now would mark as saved: the plan's scenario, and the
    /// re-planned plan itself if it is one.
    fn save_point(&self) -> Option<SavePoint> {
        self.plan.as_ref().map(|plan| SavePoint {
            scenario: plan.scenario.clone(),
            replan: plan.replan.is_some().then(|| Arc::clone(plan)),
        })
    }

    /// File → Save (`ask` false: to the file the plan came from or was last
    /// saved to, asking only when there is none) or Save as (`ask`).
    #[cfg_attr(test, allow(dead_code))] // tests record the action instead of opening a dialog
    pub(super) fn save_dialog(&mut self, ask: bool) {
        if !self.check_current() {
            return;
        }
        let Some(text) = self.plan_text() else { return };
        let Some(point) = self.save_point() else { return };
        #[cfg(not(target_arch = "wasm32"))]
        let target = if ask { None } else { self.document.as_deref().map(std::path::Path::new) };
        #[cfg(target_arch = "wasm32")]
        let target = !ask;
        // The browser's file system writes later, and hands the point back
        // with the outcome (`take_saved`).
        if let Some((saved, point)) = self.files.save_plan(&text, target, &self.ctx, point) {
            self.on_saved(saved, Some(point));
        }
    }

    /// Saves the current plan to `path` (atomically), as File → Save does.
    #[cfg(not(target_arch = "wasm32"))]
    pub fn save_to(&mut self, path: &std::path::Path) {
        if !self.check_current() {
            return;
        }
        if let Some(text) = self.plan_text() {
            let saved = crate::files::save_to(path, &text);
            let point = self.save_point();
            self.on_saved(saved, point);
        }
    }

    /// A save's outcome; `point` is what it wrote. Only a write the app
    /// could confirm marks the edits saved: a browser download cannot tell
    /// whether it was kept, so there the edits stay marked (and the
    /// leave-page prompt armed).
    pub(super) fn on_saved(&mut self, saved: Result<Saved, String>, point: Option<SavePoint>) {
        self.file_status = Some(match saved {
            Ok(Saved { name, confirmed }) => {
                if confirmed {
                    if let Some(point) = point {
                        self.saved = point.scenario;
                        self.saved_replan = point.replan;
                    }
                    // Recent files are paths to open again: the desktop's.
                    if !cfg!(target_arch = "wasm32") {
                        self.settings.remember_file(&name);
                    }
                }
                let status = FileStatus::Done(format!("saved {name}"));
                self.document = Some(name);
                status
            }
            Err(message) => FileStatus::Failed(message),
        });
    }

    /// The window title: the file's name, with "•" while there are unsaved edits.
    pub fn window_title(&self) -> String {
        let name = self.document.as_deref().map_or("untitled", |d| d.rsplit(['/', '\\']).next().unwrap_or(d));
        format!("{}{name} — hexfleet", if self.has_unsaved_changes() { "• " } else { "" })
    }

    /// Whether the scenario was edited, or the plan re-planned from a
    /// moment, since the plan was last opened or saved.
    pub fn has_unsaved_changes(&self) -> bool {
        let replanned = self.state().replanned;
        self.settings.scenario != self.saved
            || match (&replanned, &self.saved_replan) {
                (None, None) => false,
                (Some(a), Some(b)) => !Arc::ptr_eq(a, b),
                _ => true,
            }
    }

    /// Whether the plan shown is the current scenario's, finished: what Save
    /// and Export write (not a previous plan while a run is going or after an
    /// edit that was not planned).
    pub fn plan_is_current(&self) -> bool {
        !self.live.running && self.plan.as_ref().is_some_and(|p| p.scenario == self.settings.scenario)
    }

    /// Says why there is nothing to save or export yet; true when there is.
    pub(super) fn check_current(&mut self) -> bool {
        let current = self.plan_is_current();
        if !current {
            self.file_status = Some(FileStatus::Failed(
                "the plan is not ready: wait for the run of the current scenario to finish".into(),
            ));
        }
        current
    }

    /// Does what a menu entry or shortcut asked.
    /// Asks for a file of `kind`: an area (the boundary, or more no-fly
    /// zones) or an elevation model; unit tests record the request instead
    /// of opening a dialog.
    pub(super) fn open_area(&mut self, kind: OpenKind) {
        #[cfg(not(test))]
        self.files.open_dialog(kind, &self.ctx.clone());
        #[cfg(test)]
        self.opened_kinds.push(kind);
    }

    /// Runs `pending` now, or asks first when there are unsaved edits.
    pub(super) fn ask_before(&mut self, pending: Pending) {
        if self.has_unsaved_changes() {
            self.pending = Some(pending);
        } else {
            self.run_pending(pending);
        }
    }

    #[cfg_attr(target_arch = "wasm32", allow(clippy::needless_pass_by_value))] // no paths to open there
    pub(super) fn run_pending(&mut self, pending: Pending) {
        match pending {
            Pending::Open(None) => {
                #[cfg(test)]
                self.performed.push(Action::Open);
                #[cfg(not(test))]
                self.files.open_dialog(OpenKind::Plan, &self.ctx.clone());
            }
            #[cfg(not(target_arch = "wasm32"))]
            Pending::Open(Some(path)) => self.open_path(std::path::Path::new(&path)),
            #[cfg(target_arch = "wasm32")]
            Pending::Open(Some(_)) => {}
            Pending::Close => {
                self.close_confirmed = true;
                self.ctx.send_viewport_cmd(egui::ViewportCommand::Close);
            }
        }
    }

    /// The "unsaved changes" question, while one is pending.
    pub(super) fn confirm_ui(&mut self, ctx: &egui::Context) {
        let Some(pending) = self.pending.clone() else { return };
        let what = match pending {
            Pending::Open(_) => "Open another plan",
            Pending::Close => "Close the planner",
        };
        let mut answer = None;
        egui::Modal::new(egui::Id::unique("unsaved_changes")).show(ctx, |ui| {
            ui.heading("Unsaved changes");
            ui.label(format!("The scenario was edited since it was last saved. {what} and lose the edits?"));
            ui.horizontal(|ui| {
                if ui.button("Discard edits").clicked() {
                    answer = Some(true);
                }
                if ui.button("Cancel").clicked() {
                    answer = Some(false);
                }
            });
        });
        match answer {
            Some(true) => {
                self.pending = None;
                self.run_pending(pending);
            }
            Some(false) => self.pending = None,
            None => {}
        }
    }

    /// Keeps the window title (and the browser's leave-page prompt) in step with the document.
    pub(super) fn update_title(&mut self, ctx: &egui::Context) {
        let title = self.window_title();
        if title != self.title {
            ctx.send_viewport_cmd(egui::ViewportCommand::Title(title.clone()));
            self.files.document_changed(&title, self.has_unsaved_changes());
            self.title = title;
        }
    }

    /// File → Export: asks where and writes the export folder (in the
    /// browser: downloads it as one zip archive); with `zip`, natively, one
    /// zip archive instead of the folder.
    pub(super) fn export_dialog(&mut self, format: Format, zip: bool) {
        self.last_export = format;
        if !self.check_current() {
            return;
        }
        let Some(plan) = &self.plan else { return };
        match hexfleet_core::export::export(plan, format) {
            Ok(files) => {
                #[cfg(not(target_arch = "wasm32"))]
                let status =
                    if zip { self.files.export_zip(format, &files) } else { self.files.export(format, &files) };
                #[cfg(target_arch = "wasm32")]
                let status = {
                    let _ = zip; // the browser's export is always one archive
                    self.files.export(format, &files)
                };
                if let Some(status) = status {
                    self.file_status = Some(status);
                }
            }
            Err(err) => self.file_status = Some(FileStatus::Failed(format!("export failed: {err}"))),
        }
    }
}
