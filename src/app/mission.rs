//! The mission in time in the app: the clock over the plan shown, a
//! re-plan from its moment when a UAV is lost or comes back (one undo
//! step), and the history's states (the scenario, and the re-planned plan
//! shown over it).

use std::sync::Arc;

use hexfleet_core::Plan;
use hexfleet_core::grid::Grid;
use hexfleet_core::metrics::clock;
use hexfleet_core::replan::{self, Request};

use crate::files::FileStatus;
use crate::history::State;
use crate::ui::mission_clock::MissionClock;
use crate::ui::uav_menu::{Asked, MissionEvent};

use super::HexfleetApp;

impl HexfleetApp {
    /// The document as the history keeps it (a re-planned plan shown while
    /// its scenario is planned again is on its way out: not part of it).
    pub(super) fn state(&self) -> State {
        let replanned = self
            .plan
            .as_ref()
            .filter(|p| !self.live.running && p.replan.is_some() && p.scenario == self.settings.scenario)
            .map(Arc::clone);
        State { scenario: self.settings.scenario.clone(), replanned }
    }

    /// Puts `state` in place (an undo or redo): a re-planned plan is shown
    /// as it was; a scenario is planned again, or its plan taken back from
    /// before the re-plan where it is still the one planned last.
    pub(super) fn set_state(&mut self, state: State) {
        let replanned_shown = self.plan.as_ref().is_some_and(|p| p.replan.is_some());
        let plan = state
            .replanned
            .or_else(|| self.planned.clone().filter(|p| replanned_shown && p.scenario == state.scenario));
        match plan.map(|p| self.grid_for(&p).map(|g| (p, g))) {
            Some(Ok((plan, grid))) => {
                let area_changed = plan.scenario.grid_spec() != self.settings.scenario.grid_spec()
                    || plan.scenario.area != self.settings.scenario.area;
                self.fit_requested |= area_changed;
                if area_changed {
                    self.editor.reset();
                }
                self.settings.scenario = state.scenario;
                self.show_plan(plan, grid);
            }
            Some(Err(err)) => self.file_status = Some(FileStatus::Failed(err)),
            None => {
                self.set_scenario(state.scenario);
                if replanned_shown && !self.settings.auto_replan {
                    self.replan(); // the re-planned plan is not the scenario's
                }
            }
        }
    }

    /// The grid of `plan`'s scenario: the one shown where it is that one
    /// (the same lattice, area and bases).
    fn grid_for(&self, plan: &Plan) -> Result<Arc<Grid>, String> {
        if let Some(grid) = &self.live.grid
            && !self.live.running
            && *grid.spec() == plan.scenario.grid_spec()
            && grid.len() == plan.owner.len()
            && self.live.bases == plan.bases
            && self.plan.as_ref().is_some_and(|shown| shown.area == plan.area && shown.owner.len() == grid.len())
        {
            return Ok(Arc::clone(grid));
        }
        plan.scenario.prepare_with(plan.area.as_ref()).map(|p| p.grid).map_err(|e| e.to_string())
    }

    /// Re-plans the plan shown from the clock's moment after what `asked`
    /// says happened; the new plan is one undo step. A refused re-plan
    /// keeps the plan and says why.
    pub(super) fn on_asked(&mut self, asked: Asked) {
        if !self.plan_is_current() {
            self.file_status = Some(FileStatus::Failed(
                "the plan is not ready: wait for the run of the current scenario to finish".into(),
            ));
            return;
        }
        let Some(plan) = self.plan.clone() else { return };
        let at_s = asked.at_s;
        let request = match asked.event {
            MissionEvent::Lost => Request { at_s, lost: vec![asked.uav], ..Request::default() },
            MissionEvent::Back => Request { at_s, back: vec![asked.uav], ..Request::default() },
        };
        let name = plan.metrics.per_uav.get(asked.uav).map_or_else(|| format!("UAV {}", asked.uav), |u| u.name.clone());
        let what = match asked.event {
            MissionEvent::Lost => "lost",
            MissionEvent::Back => "back",
        };
        match replan::replan(&plan, &request) {
            Ok(new) => {
                self.history.commit(&self.state());
                let grid = match self.grid_for(&new) {
                    Ok(grid) => grid,
                    Err(err) => {
                        self.file_status = Some(FileStatus::Failed(err));
                        return;
                    }
                };
                let open = new.replan.as_ref().map_or(0, |r| r.open_cells);
                let end = clock(new.metrics.makespan_s);
                self.settings.scenario = new.scenario.clone();
                self.show_plan(Arc::new(new), grid);
                self.history.commit(&self.state());
                self.clock = MissionClock { t_s: at_s, shown: true, playing: false, ..self.clock.clone() };
                self.file_status = Some(FileStatus::Done(format!(
                    "{name} {what} at {}: {open} cells re-planned; the mission ends at {end}",
                    clock(at_s)
                )));
            }
            Err(err) => {
                self.file_status = Some(FileStatus::Failed(format!("re-plan refused ({name} {what}): {err}")));
            }
        }
    }

    /// Moves the clock on while it plays, and keeps it within the plan shown.
    pub(super) fn tick_clock(&mut self) {
        if !self.settings.show_timeline {
            // Its controls are on the timeline: with it hidden, the plan as planned.
            self.clock.shown = false;
            self.clock.playing = false;
        }
        let Some(end) = self.plan.as_ref().map(|p| p.metrics.makespan_s) else { return };
        self.clock.clamp_to(end);
        if self.clock.playing {
            let dt = self.ctx.input(|i| f64::from(i.stable_dt));
            self.clock.advance(dt, end);
            self.ctx.request_repaint();
        }
    }

    /// The moment the map shows, while it shows one (else the plan as planned).
    pub fn mission_time(&self) -> Option<f64> {
        self.clock.shown.then_some(self.clock.t_s)
    }
}
