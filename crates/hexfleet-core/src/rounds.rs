//! Repeated monitoring: the plan flown in rounds until a moment, and how
//! often each cell is seen and how soon its data reaches the ground.
//!
//! Every UAV flies its sorties again and again, in the plan's order, by
//! the rules of the [`crate::schedule`] (turnarounds, pads, batteries);
//! a sortie flies if it takes off by the end. A cell's *revisit
//! interval* is the time between two of its visits (a visit: the end of
//! its hover); its *data latency* the time from a visit to the landing of
//! that sortie at its base, when the data reaches the ground.

use crate::cells::CellId;
use crate::error::PlanError;
use crate::metrics::FleetMetrics;
use crate::motion::Motion;
use crate::plan::Plan;
use crate::schedule::{Demand, Schedule, schedule};

/// Most sorties a repetition may schedule.
pub const MAX_SORTIES: usize = 1_000_000;

/// One cell over the rounds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CellRounds {
    /// How often it is visited by the end.
    pub visits: usize,
    /// The longest time between two visits, seconds (`None`: seen once).
    pub max_revisit_s: Option<f64>,
    /// The mean time between two visits, seconds.
    pub mean_revisit_s: Option<f64>,
    /// The longest time from a visit to its sortie's landing, seconds.
    pub max_latency_s: f64,
}

/// The plan flown in rounds until `until_s`.
#[derive(Debug, Clone, PartialEq)]
pub struct Rounds {
    /// The end, seconds from the start.
    pub until_s: f64,
    /// Every sortie that takes off by the end, UAV by UAV.
    pub schedule: Schedule,
    /// Whole rounds every UAV has flown by the end.
    pub rounds: usize,
    /// Per cell (`None`: a base's cell, or one not reached by the end).
    pub cells: Vec<Option<CellRounds>>,
    /// The longest revisit interval of any cell (`None`: no cell seen twice).
    pub worst_revisit_s: Option<f64>,
    /// The mean of the cells' mean revisit intervals.
    pub mean_revisit_s: Option<f64>,
    /// The longest data latency of any cell.
    pub worst_latency_s: f64,
}

/// `plan` (its tracks `motion`) flown in rounds until `until_s`. A
/// re-planned plan is refused (repeat the plan it resumes), as is an end
/// before the first landing or one that would take more than
/// [`MAX_SORTIES`] sorties.
pub fn repeat(plan: &Plan, motion: &Motion, until_s: f64) -> Result<Rounds, PlanError> {
    crate::limits::check("repeat_until_s", until_s, &crate::limits::MISSION_TIME_S, " s")?;
    if plan.replan.is_some() {
        return Err(PlanError::InvalidValue {
            field: "repeat_until_s",
            value: until_s,
            reason: "a re-planned plan is flown once: repeat the plan it resumes".into(),
        });
    }
    let metrics: &FleetMetrics = &plan.metrics;
    let once: Vec<Vec<f64>> =
        metrics.per_uav.iter().map(|u| u.sorties.iter().map(|s| s.flight_time_s).collect()).collect();
    let shortest = metrics
        .per_uav
        .iter()
        .filter(|u| !u.sorties.is_empty())
        .map(|u| u.mission_time_s + plan.scenario.fleet.turnaround_s)
        .fold(f64::INFINITY, f64::min);
    if !shortest.is_finite() || shortest <= 0.0 {
        return Err(PlanError::InvalidValue {
            field: "repeat_until_s",
            value: until_s,
            reason: "the plan flies no sortie".into(),
        });
    }
    let rounds_needed = (until_s / shortest).ceil() as usize + 1;
    let per_round: usize = once.iter().map(Vec::len).sum();
    if rounds_needed.saturating_mul(per_round) > MAX_SORTIES {
        let reason =
            format!("{rounds_needed} rounds of {per_round} sorties, more than {MAX_SORTIES}: give an earlier end");
        return Err(PlanError::InvalidValue { field: "repeat_until_s", value: until_s, reason });
    }
    let flights: Vec<Vec<f64>> = once.iter().map(|f| f.repeat(rounds_needed)).collect();
    let flown = plan.flown().map_err(|e| PlanError::Fleet(e.to_string()))?;
    let uavs = flown.fleet.resolve(flown.uavs, &flown.mission)?;
    let (base_of, pads) = crate::schedule::bases_of(&plan.bases, uavs.len());
    let mut all = schedule(&Demand {
        flights: &flights,
        base_of: &base_of,
        pads: &pads,
        uavs: &uavs,
        turnaround_s: plan.scenario.fleet.turnaround_s,
        fixed: &[],
        not_before_s: 0.0,
    });
    for list in &mut all.uavs {
        list.retain(|s| s.takeoff_s <= until_s);
    }
    let rounds =
        all.uavs.iter().zip(&once).filter(|(_, o)| !o.is_empty()).map(|(s, o)| s.len() / o.len()).min().unwrap_or(0);
    // Each cell's visits (time, latency).
    let mut visits: Vec<Vec<(f64, f64)>> = vec![Vec::new(); plan.cells.len()];
    for (u, list) in all.uavs.iter().enumerate() {
        let per = once[u].len().max(1);
        for (j, slot) in list.iter().enumerate() {
            for p in motion.track(u, j % per) {
                if let Some(c) = p.cell {
                    let t = slot.takeoff_s + p.leave_s;
                    if let Some(v) = visits.get_mut(c as usize) {
                        v.push((t, slot.landing_s - t));
                    }
                }
            }
        }
    }
    let cells: Vec<Option<CellRounds>> = visits
        .iter_mut()
        .map(|v| {
            if v.is_empty() {
                return None;
            }
            v.sort_by(|a, b| a.0.total_cmp(&b.0));
            let gaps: Vec<f64> = v.windows(2).map(|w| w[1].0 - w[0].0).collect();
            Some(CellRounds {
                visits: v.len(),
                max_revisit_s: gaps.iter().copied().reduce(f64::max),
                mean_revisit_s: (!gaps.is_empty()).then(|| gaps.iter().sum::<f64>() / gaps.len() as f64),
                max_latency_s: v.iter().map(|x| x.1).fold(0.0, f64::max),
            })
        })
        .collect();
    let seen: Vec<&CellRounds> = cells.iter().flatten().collect();
    let means: Vec<f64> = seen.iter().filter_map(|c| c.mean_revisit_s).collect();
    Ok(Rounds {
        until_s,
        rounds,
        worst_revisit_s: seen.iter().filter_map(|c| c.max_revisit_s).reduce(f64::max),
        mean_revisit_s: (!means.is_empty()).then(|| means.iter().sum::<f64>() / means.len() as f64),
        worst_latency_s: seen.iter().map(|c| c.max_latency_s).fold(0.0, f64::max),
        cells,
        schedule: all,
    })
}

/// The cells of `rounds` never visited by its end (the bases' not counted).
pub fn unseen(rounds: &Rounds, plan: &Plan) -> Vec<CellId> {
    let base: Vec<CellId> = plan.bases.iter().filter_map(|b| b.cell).collect();
    (0..rounds.cells.len() as CellId).filter(|c| rounds.cells[*c as usize].is_none() && !base.contains(c)).collect()
}
