//! Checking a plan against its own scenario: cells, owners, tours, starts
//! and sorties as the scenario gives them, and the metrics they give.

use super::Plan;
use crate::assign::{AssignStats, Assignment, UavId};
use crate::base::Base;
use crate::error::LoadError;
use crate::events::Replanned;
use crate::fleet::fits;
use crate::grid::CellId;
use crate::metrics::FleetMetrics;
use crate::scenario::{Prepared, Scenario};
use crate::schedule::{Schedule, SortieSlot};
use crate::sortie::sortie_time_s;

/// What a plan's derived parts should be, from its scenario and sorties.
pub(super) struct Expected {
    /// The metrics.
    pub metrics: FleetMetrics,
    /// The bases, resolved.
    pub bases: Vec<Base>,
    /// The schedule.
    pub schedule: Schedule,
}

impl Plan {
    /// Checks that the plan is consistent with its own scenario.
    /// (The makespan's lower bound is not compared: see [`Plan::from_json`].)
    pub fn check(&self) -> Result<(), LoadError> {
        let Expected { metrics: mut expected, bases, schedule } = self.verify()?;
        if self.bases != bases {
            return Err(LoadError::Field { field: "bases".into(), reason: "do not match the scenario's bases".into() });
        }
        if self.schedule != schedule {
            let reason = "does not match the sorties, pads and batteries (edited by hand?)".into();
            return Err(LoadError::Field { field: "schedule".into(), reason });
        }
        expected.makespan_lower_bound_s = self.metrics.makespan_lower_bound_s;
        expected.longest_lower_bound_m = self.metrics.longest_lower_bound_m;
        for (want, have) in expected.per_base.iter_mut().zip(&self.metrics.per_base) {
            want.alone_lower_bound_s = have.alone_lower_bound_s;
        }
        if self.metrics != expected {
            return Err(LoadError::Field {
                field: "metrics".into(),
                reason: "do not match the tours (edited by hand?)".into(),
            });
        }
        Ok(())
    }

    /// Checks everything but the metrics, the bases and the schedule, and
    /// returns those the plan should have.
    pub(super) fn verify(&self) -> Result<Expected, LoadError> {
        self.check_area()?;
        let flown = self.flown()?;
        let prepared = flown.prepare_with(self.area.as_ref())?;
        let grid = &prepared.grid;
        let field = |field: &str, reason: String| LoadError::Field { field: field.into(), reason };
        if self.cells.len() != grid.len() {
            return Err(field("cells", format!("{} cells, the scenario gives {}", self.cells.len(), grid.len())));
        }
        if self.owner.len() != grid.len() {
            return Err(field("owner", format!("{} entries for {} cells", self.owner.len(), grid.len())));
        }
        if self.sink != prepared.sink() {
            return Err(field("sink", format!("cell {}, the scenario gives {}", self.sink, prepared.sink())));
        }
        let depots = &prepared.depots;
        let uavs = flown.uavs;
        if self.tours.len() != uavs {
            return Err(field("tours", format!("{} tours for {uavs} UAVs", self.tours.len())));
        }
        for (cell, owner) in self.owner.iter().enumerate() {
            match owner {
                None if !depots.occupies(cell as CellId) => {
                    return Err(field(&format!("owner[{cell}]"), "cell has no UAV".into()));
                }
                Some(_) if depots.occupies(cell as CellId) => {
                    return Err(field(&format!("owner[{cell}]"), "a base's cell is not assigned".into()));
                }
                Some(uav) if *uav as usize >= uavs => {
                    return Err(field(&format!("owner[{cell}]"), format!("UAV {uav} does not exist")));
                }
                _ => {}
            }
        }
        let mut seen = vec![false; grid.len()];
        for (uav, tour) in self.tours.iter().enumerate() {
            if tour.first() != Some(&depots.home(uav)) {
                return Err(field(&format!("tours[{uav}]"), "must start at its UAV's base".into()));
            }
            for &cell in &tour[1..] {
                let name = format!("tours[{uav}]");
                if cell as usize >= grid.len() {
                    return Err(field(&name, format!("cell {cell} does not exist")));
                }
                if seen[cell as usize] || depots.occupies(cell) {
                    return Err(field(&name, format!("cell {cell} is visited twice")));
                }
                seen[cell as usize] = true;
                if self.owner[cell as usize] != Some(uav as UavId) {
                    return Err(field(&name, format!("cell {cell} belongs to another UAV")));
                }
            }
        }
        if let Some(cell) = (0..grid.len()).find(|&c| !seen[c] && !depots.occupies(c as CellId)) {
            return Err(field("tours", format!("cell {cell} is skipped")));
        }
        // A re-plan's UAVs keep the starts they had; the open cells went to
        // whoever could fly them.
        if let Some(replan) = &self.replan {
            self.check_replan(replan, uavs)?;
        } else if self.starts != prepared.starts {
            return Err(field("starts", format!("{:?}, the scenario gives {:?}", self.starts, prepared.starts)));
        }
        for (uav, &start) in
            self.starts.iter().enumerate().filter(|&(_, &s)| self.replan.is_none() && (s as usize) < grid.len())
        {
            if self.owner[start as usize] != Some(uav as UavId) {
                return Err(field(
                    &format!("owner[{start}]"),
                    format!("start cell of UAV {uav} belongs to another UAV"),
                ));
            }
        }
        crate::terrain::check_record(self, &prepared)?;
        let vertical = self.terrain.as_ref().map(crate::terrain::sortie_vertical).unwrap_or_default();
        self.check_sorties(&prepared, &vertical)?;
        // Derived data must be what the scenario, owners and sorties give.
        let assignment = Assignment {
            depots: depots.clone(),
            starts: self.starts.clone(),
            owner: self.owner.clone(),
            stats: AssignStats {
                rounds: self.metrics.rounds,
                switches: self.metrics.switches,
                reassigned: self.metrics.reassigned,
            },
            tours_hint: None,
        };
        let expected =
            Plan::assemble_over_terrain(&self.scenario, &prepared, assignment, self.sorties.clone(), &vertical);
        if let Some(i) = (0..grid.len()).find(|&i| self.cells[i] != expected.cells[i]) {
            return Err(field(&format!("cells[{i}]"), "does not match the scenario's tessellation".into()));
        }
        let Plan { mut metrics, bases, mut schedule, .. } = expected;
        if let Some(replan) = &self.replan {
            schedule = self.replan_schedule(replan, &prepared, &mut metrics);
        }
        Ok(Expected { metrics, bases, schedule })
    }

    /// Checks the stored polygon area against the scenario's.
    fn check_area(&self) -> Result<(), LoadError> {
        let local = self.scenario.local_area()?;
        match (&local, &self.area) {
            (Some(_), None) => Err(LoadError::Field { field: "area".into(), reason: "missing".into() }),
            (None, Some(_)) => {
                let reason = "given, but the scenario has no polygon area".into();
                Err(LoadError::Field { field: "area".into(), reason })
            }
            (Some(computed), Some(stored)) if !computed.matches(stored) => {
                let reason = "does not match the scenario's area and geo-reference".into();
                Err(LoadError::Field { field: "area".into(), reason })
            }
            _ => Ok(()),
        }
    }

    /// The schedule of a re-planned plan: its flown part as the file has
    /// it, the rest from the re-plan's moment (the mission times of
    /// `metrics` set from it).
    fn replan_schedule(&self, replan: &Replanned, prepared: &Prepared, metrics: &mut FleetMetrics) -> Schedule {
        let fixed: Vec<Vec<SortieSlot>> = self
            .schedule
            .uavs
            .iter()
            .zip(&replan.resume)
            .map(|(slots, &from)| slots.get(..from).map(<[SortieSlot]>::to_vec).unwrap_or_default())
            .collect();
        crate::assembly::scheduled(metrics, prepared, &fixed, replan.at_s)
    }

    /// Checks a re-plan's record against the plan: one resume index per
    /// UAV within its sorties, the flown part's slots in the schedule.
    fn check_replan(&self, replan: &Replanned, uavs: usize) -> Result<(), LoadError> {
        let field = |field: &str, reason: String| LoadError::Field { field: field.into(), reason };
        crate::limits::check("replan.at_s", replan.at_s, &crate::limits::MISSION_TIME_S, " s")?;
        if replan.resume.len() != uavs || self.starts.len() != uavs {
            let reason =
                format!("{} resume entries and {} starts for {uavs} UAVs", replan.resume.len(), self.starts.len());
            return Err(field("replan.resume", reason));
        }
        for (u, &from) in replan.resume.iter().enumerate() {
            let sorties = self.sorties.get(u).map_or(0, Vec::len);
            let slots = self.schedule.uavs.get(u).map_or(0, Vec::len);
            if from > sorties || from > slots {
                let reason = format!("{from}, but UAV {u} has {sorties} sorties and {slots} scheduled");
                return Err(field(&format!("replan.resume[{u}]"), reason));
            }
        }
        Ok(())
    }

    /// The scenario as flown: the plan's scenario, or, where only the
    /// UAVs needed fly, that scenario with as many UAVs as the plan has
    /// start cells (at least one, at most the fleet's).
    pub fn flown(&self) -> Result<Scenario, LoadError> {
        let uavs = self.scenario.uavs;
        if !self.scenario.fleet.only_needed {
            return Ok(self.scenario.clone());
        }
        self.scenario.check_only_needed()?;
        let flying = self.starts.len();
        if flying == 0 || flying > uavs {
            let reason = format!("{flying} start cells for a fleet of {uavs} UAVs that flies only those needed");
            return Err(LoadError::Field { field: "starts".into(), reason });
        }
        Ok(self.scenario.flying(flying))
    }

    /// Checks the sorties: one list per UAV, each sortie from its UAV's base,
    /// flying its tour's cells in order, within the UAV's usable endurance
    /// (with each sortie's climb and descent, `vertical`, over terrain).
    /// (The tours are checked first, so the sorties' cells exist.)
    fn check_sorties(&self, prepared: &Prepared, vertical: &[Vec<(f64, f64)>]) -> Result<(), LoadError> {
        let field = |field: &str, reason: String| LoadError::Field { field: field.into(), reason };
        let grid = &prepared.grid;
        let uavs = prepared.uavs.len();
        if self.sorties.len() != uavs {
            return Err(field("sorties", format!("{} entries for {uavs} UAVs", self.sorties.len())));
        }
        for (k, (list, tour)) in self.sorties.iter().zip(&self.tours).enumerate() {
            let uav = &prepared.uavs[k];
            let name = format!("sorties[{k}]");
            // After a re-plan a UAV lost before its first cell has none,
            // and one without an endurance may fly a second.
            if list.is_empty() && self.replan.is_none() {
                return Err(field(&name, "no sortie".into()));
            }
            if !uav.limited() && list.len() != 1 && self.replan.is_none() {
                return Err(field(&name, format!("{} sorties for a UAV without an endurance", list.len())));
            }
            // A UAV a re-plan called back before its sortie's first cell
            // keeps that sortie as its base alone (for the landing's slot).
            let least = if self.replan.is_some() { 1 } else { 2 };
            for (j, sortie) in list.iter().enumerate() {
                if sortie.first() != Some(&prepared.depots.home(k)) || sortie.len() < least {
                    let reason = "must start at its UAV's base and visit a cell".into();
                    return Err(field(&format!("{name}[{j}]"), reason));
                }
            }
            let flown = list.iter().flat_map(|s| s[1..].iter());
            if !flown.eq(tour[1..].iter()) {
                return Err(field(&name, format!("do not fly the cells of tours[{k}] in its order")));
            }
            for (j, sortie) in list.iter().enumerate() {
                let (up, down) = vertical.get(k).and_then(|v| v.get(j)).copied().unwrap_or_default();
                let time = sortie_time_s(grid, sortie, uav) + uav.vertical_s(up, down);
                if !fits(time, uav.usable_s) {
                    let reason = format!("takes {time:.1} s, more than the usable {:.1} s", uav.usable_s);
                    return Err(field(&format!("{name}[{j}]"), reason));
                }
            }
        }
        Ok(())
    }
}
