//! Reading a plan file: the schema version, the migration of older
//! versions to this one, and the check that the metrics match the tours.

use super::{OLDEST_SCHEMA_VERSION, Plan, SCHEMA_VERSION};
use crate::assign::Method;
use crate::error::LoadError;

impl Plan {
    /// Parses and checks a plan file.
    pub fn from_json(text: &str) -> Result<Plan, LoadError> {
        let value: serde_json::Value = serde_json::from_str(text).map_err(|e| syntax(&e))?;
        let version = value.get("schema_version").and_then(serde_json::Value::as_u64);
        match version {
            Some(v) if (u64::from(OLDEST_SCHEMA_VERSION)..=u64::from(SCHEMA_VERSION)).contains(&v) => {}
            Some(v) => return Err(LoadError::Version { found: v, supported: SCHEMA_VERSION }),
            None => {
                return Err(LoadError::Field {
                    field: "schema_version".into(),
                    reason: "missing or not a whole number".into(),
                });
            }
        }
        let mut plan: Plan = serde_json::from_str(text).map_err(|e| syntax(&e))?;
        refuse_newer_features(&plan, version)?;
        let legacy = version.is_some_and(|v| v < 3);
        if legacy {
            if plan.scenario.fleet != crate::fleet::Fleet::default() || !plan.sorties.is_empty() {
                let reason = "fleets and sorties need schema_version 3".into();
                return Err(LoadError::Field { field: "sorties".into(), reason });
            }
            plan.sorties = plan.tours.iter().map(|t| vec![t.clone()]).collect();
        }
        plan.schema_version = SCHEMA_VERSION;
        if version.is_some_and(|v| v < 4) && plan.scenario.method == Method::Coalition {
            // Before version 4, "coalition" was the game with every cell playing.
            plan.scenario.method = Method::CoalitionAll;
        }
        if version.is_some_and(|v| v < 9)
            && (plan.replan.is_some() || plan.scenario.pads.is_some() || plan.scenario.fleet.batteries.is_some())
        {
            let reason = "pads, batteries and re-plans need schema_version 9".into();
            return Err(LoadError::Field { field: "replan".into(), reason });
        }
        let super::verify::Expected { metrics: expected, bases, schedule } = plan.verify()?;
        if version.is_some_and(|v| v < 9) {
            // Older files have no schedule: their sorties fly back to back.
            plan.schedule = schedule;
        } else if plan.schedule != schedule {
            let reason = "does not match the sorties, pads and batteries (edited by hand?)".into();
            return Err(LoadError::Field { field: "schedule".into(), reason });
        }
        if version.is_some_and(|v| v < 6) {
            // Older files have one base, at their sink.
            plan.bases = bases;
        } else if plan.bases != bases {
            let reason = "do not match the scenario's bases".into();
            return Err(LoadError::Field { field: "bases".into(), reason });
        }
        // The makespan's lower bound is a property of the scenario, not of
        // the plan, and may get tighter from one release to the next: it is
        // taken as this build computes it.
        plan.metrics.makespan_lower_bound_s = expected.makespan_lower_bound_s;
        plan.metrics.longest_lower_bound_m = expected.longest_lower_bound_m;
        for (have, want) in plan.metrics.per_base.iter_mut().zip(&expected.per_base) {
            have.alone_lower_bound_s = want.alone_lower_bound_s;
        }
        if legacy {
            // Older files lack the mission-time metrics: they are taken as
            // computed (whatever such fields an old file holds); the fields
            // of their schema must still match.
            let m = &mut plan.metrics;
            for (have, want) in m.per_uav.iter_mut().zip(&expected.per_uav) {
                have.name.clone_from(&want.name);
                have.sorties.clone_from(&want.sorties);
                have.mission_time_s = want.mission_time_s;
                have.idle_s = want.idle_s;
            }
            m.reassigned = expected.reassigned;
            m.sorties = expected.sorties;
            m.makespan_s = expected.makespan_s;
            m.makespan_lower_bound_s = expected.makespan_lower_bound_s;
            m.jain_mission_time = expected.jain_mission_time;
            m.idle_s = expected.idle_s;
        }
        if plan.metrics != expected {
            return Err(LoadError::Field {
                field: "metrics".into(),
                reason: "do not match the tours (edited by hand?)".into(),
            });
        }
        Ok(plan)
    }
}

fn syntax(e: &serde_json::Error) -> LoadError {
    LoadError::Syntax { line: e.line(), column: e.column(), message: e.to_string() }
}

/// Refuses a file whose `version` (none: the current one) predates a
/// feature it claims, naming the field and the version it needs.
fn refuse_newer_features(plan: &Plan, version: Option<u64>) -> Result<(), LoadError> {
    if version == Some(1) && (plan.area.is_some() || plan.scenario.area.is_some()) {
        let reason = "polygon areas need schema_version 2".into();
        return Err(LoadError::Field { field: "area".into(), reason });
    }
    if version.is_some_and(|v| v < 5) && plan.scenario.fleet.only_needed {
        let reason = "only_needed needs schema_version 5".into();
        return Err(LoadError::Field { field: "scenario.fleet.only_needed".into(), reason });
    }
    if version.is_some_and(|v| v < 6) && (!plan.scenario.bases.is_empty() || !plan.bases.is_empty()) {
        let reason = "several bases need schema_version 6".into();
        return Err(LoadError::Field { field: "scenario.bases".into(), reason });
    }
    if version.is_some_and(|v| v < 7) && (plan.scenario.terrain.is_some() || plan.terrain.is_some()) {
        let reason = "terrain needs schema_version 7".into();
        return Err(LoadError::Field { field: "scenario.terrain".into(), reason });
    }
    if version.is_some_and(|v| v < 8) && plan.scenario.camera.is_some() {
        let reason = "cameras need schema_version 8".into();
        return Err(LoadError::Field { field: "scenario.camera".into(), reason });
    }
    if version.is_some_and(|v| v < 10) && plan.scenario.points.is_some() {
        let reason = "points missions need schema_version 10".into();
        return Err(LoadError::Field { field: "scenario.points".into(), reason });
    }
    let fleet = &plan.scenario.fleet;
    let max_wind = fleet.max_wind_mps.is_some() || fleet.uavs.iter().any(|u| u.max_wind_mps.is_some());
    if version.is_some_and(|v| v < 11) && (plan.scenario.mission.wind.is_some() || max_wind) {
        let reason = "wind needs schema_version 11".into();
        return Err(LoadError::Field { field: "scenario.mission.wind".into(), reason });
    }
    Ok(())
}
