//! The search over fleet sizes of a fleet that flies only the UAVs needed:
//! one whole plan per size, from the whole fleet down, until a size's lower
//! bound is past the best plan.

use std::sync::Arc;

use crate::fleet::Uav;
use crate::plan::Plan;
use crate::scenario::{Prepared, Scenario};

/// The search over fleet sizes of a fleet that flies only the UAVs needed
/// ([`crate::fleet::Fleet::only_needed`]): from the whole fleet down, one
/// whole plan per size, until a size's lower bound on the mission time is
/// past the best plan's. Every way of planning (the stepped run, the CLI's
/// timed one) offers its plans to it in turn.
pub struct Sizes {
    scenario: Scenario,
    /// The next number of UAVs to plan for (0: none left).
    next: usize,
    /// The best plan so far: the shortest mission time (the longest tour,
    /// for a fleet without an endurance), then the shortest total distance.
    best: Option<Arc<Plan>>,
    /// The whole fleet's preparation (the grid the sizes share).
    whole: Prepared,
    /// Whether the fleet has an endurance (and balances mission times).
    timed: bool,
    /// The area as its bounds read it (the same for every size).
    area: crate::metrics::BaseDistances,
    /// Sizes planned so far, and the size being planned.
    planned: usize,
    planning: usize,
    /// At most how many sizes are left after the one being planned.
    left_at_most: usize,
}

/// How far a search over fleet sizes has come ([`crate::run::PlanRun::size_search`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub struct SizeSearch {
    /// Fleet sizes planned so far (whole plans finished).
    pub planned: usize,
    /// The number of UAVs of the plan being made now.
    pub planning: usize,
    /// At most how many sizes are left after it: the smaller fleets whose
    /// lower bound is not past the best plan so far (the search may stop
    /// sooner, never later).
    pub left_at_most: usize,
}

impl SizeSearch {
    /// The share of the search done, counting the plan being made as
    /// `current` (0 to 1) done: never less than before, whichever way the
    /// search goes on.
    pub fn fraction(&self, current: f64) -> f64 {
        (self.planned as f64 + current.clamp(0.0, 1.0)) / (self.planned + 1 + self.left_at_most) as f64
    }
}

/// What [`Sizes::offer`] says to do next.
pub enum SizeStep {
    /// Plan this preparation (a smaller fleet), with its bounds.
    Next(Prepared, crate::metrics::AreaBounds),
    /// The search is over: the best plan.
    Done(Arc<Plan>),
}

/// Relative difference below which two mission times count as equal.
const SIZE_TIE: f64 = 1e-9;

impl Sizes {
    /// The search for `scenario` (prepared for its whole fleet as `whole`),
    /// or `None` when every UAV flies.
    pub fn new(scenario: &Scenario, whole: &Prepared) -> Option<Sizes> {
        Sizes::measured(scenario, whole, crate::metrics::BaseDistances::new(&whole.grid, &whole.depots))
    }

    /// Like [`Sizes::new`], with the area already measured from the bases.
    pub(crate) fn measured(
        scenario: &Scenario,
        whole: &Prepared,
        area: crate::metrics::BaseDistances,
    ) -> Option<Sizes> {
        let next = scenario.uavs.saturating_sub(1);
        scenario.fleet.only_needed.then(|| Sizes {
            scenario: scenario.clone(),
            next,
            best: None,
            whole: whole.clone(),
            timed: whole.uavs.iter().any(Uav::limited),
            area,
            planned: 0,
            planning: scenario.uavs,
            left_at_most: next,
        })
    }

    /// How far the search has come.
    pub fn progress(&self) -> SizeSearch {
        SizeSearch { planned: self.planned, planning: self.planning, left_at_most: self.left_at_most }
    }

    /// The bounds of a fleet of `uavs` of the scenario's UAVs, and the lower
    /// bound of the key its plan is chosen by; `None` where that fleet
    /// cannot be had.
    fn bound(&self, uavs: usize) -> Option<(crate::metrics::AreaBounds, f64)> {
        let fleet = self.scenario.fleet.resolve(uavs, &self.scenario.mission).ok()?;
        let bounds = crate::metrics::area_bounds_from(&self.area, &fleet, self.whole.turnaround_s);
        let key = if self.timed {
            bounds.makespan_s
        } else {
            let tasks = self.area.tasks();
            (self.whole.grid.lattice_lower_bound_for(&self.whole.depots, tasks, uavs) / uavs as f64)
                .max(bounds.far_longest_m)
        };
        Some((bounds, key))
    }

    /// What a plan's fleet size is chosen by.
    fn key(&self, plan: &Plan) -> f64 {
        if self.timed { plan.metrics.makespan_s } else { plan.metrics.max_distance_m }
    }

    /// Takes the finished plan of the size last asked for (the whole fleet
    /// first): the next size to plan, or the end of the search.
    pub fn offer(&mut self, plan: Arc<Plan>) -> SizeStep {
        let tie = |k: f64| SIZE_TIE * k.abs().max(1.0);
        let best = match self.best.take() {
            Some(best) => {
                let (new, old) = (self.key(&plan), self.key(&best));
                let worse = new > old + tie(old)
                    || (new > old - tie(old)
                        && plan.metrics.total_distance_m > best.metrics.total_distance_m + tie(old));
                if worse { best } else { plan }
            }
            None => plan,
        };
        let best_key = self.key(&best);
        self.best = Some(Arc::clone(&best));
        self.planned += 1;
        let within = |bound: f64| bound <= best_key + tie(best_key);
        while self.next > 0 {
            let k = self.next;
            self.next -= 1;
            let Ok(prepared) = self.whole.flying(&self.scenario, k) else { continue };
            let Some((bounds, bound)) = self.bound(k) else { continue };
            if !within(bound) {
                // Fewer UAVs only raise the bound.
                break;
            }
            self.planning = k;
            // The bound only rises as the fleet shrinks: the sizes left
            // within it are `j_min..=next`, for the least such `j_min`.
            let (mut lo, mut hi) = (1, self.next + 1);
            while lo < hi {
                let mid = lo + (hi - lo) / 2;
                if self.bound(mid).is_some_and(|(_, b)| within(b)) { hi = mid } else { lo = mid + 1 }
            }
            self.left_at_most = self.next + 1 - lo;
            return SizeStep::Next(prepared, bounds);
        }
        self.next = 0;
        self.left_at_most = 0;
        SizeStep::Done(best)
    }
}
