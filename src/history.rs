//! Undo / redo of scenario edits and re-plans.
//!
//! The history keeps the document as it was after each committed edit: the
//! scenario and, after a re-plan from a moment of the mission, the plan it
//! gave (a [`State`]). An
//! edit is committed when the scenario differs from the last committed one
//! and no pointer button is held: a slider or value dragged over hundreds of
//! frames is one step, a click on the map (the sink) another. The history is
//! bounded ([`LIMIT`] steps); opening a file starts a new one.

use std::sync::Arc;

use hexfleet_core::{Plan, Scenario};

/// Most undo steps kept.
pub const LIMIT: usize = 200;

/// What one step of the history holds: the scenario, and the re-planned
/// plan shown over it (`None`: the scenario's own plan, planned again or
/// taken from the app's cache on undo).
#[derive(Debug, Clone)]
pub struct State {
    /// The scenario.
    pub scenario: Scenario,
    /// The plan a re-plan from a moment gave, shown instead of the scenario's.
    pub replanned: Option<Arc<Plan>>,
}

impl PartialEq for State {
    /// Same scenario and the same re-planned plan (the same one, not an equal one).
    fn eq(&self, other: &State) -> bool {
        self.scenario == other.scenario
            && match (&self.replanned, &other.replanned) {
                (None, None) => true,
                (Some(a), Some(b)) => Arc::ptr_eq(a, b),
                _ => false,
            }
    }
}

/// Committed states before and after the current one.
#[derive(Debug, Clone)]
pub struct History<T = State> {
    committed: T,
    undo: Vec<T>,
    redo: Vec<T>,
}

impl<T: Clone + PartialEq> History<T> {
    /// A history whose only state is `state`.
    pub fn new(state: &T) -> History<T> {
        History { committed: state.clone(), undo: Vec::new(), redo: Vec::new() }
    }

    /// Records `current` as one step if it differs from the last committed
    /// state; returns whether it did.
    pub fn commit(&mut self, current: &T) -> bool {
        if *current == self.committed {
            return false;
        }
        let before = std::mem::replace(&mut self.committed, current.clone());
        self.undo.push(before);
        if self.undo.len() > LIMIT {
            self.undo.remove(0);
        }
        self.redo.clear();
        true
    }

    /// Whether there is a step to undo.
    pub fn can_undo(&self) -> bool {
        !self.undo.is_empty()
    }

    /// Whether there is a step to redo.
    pub fn can_redo(&self) -> bool {
        !self.redo.is_empty()
    }

    /// The state before the last step (`current` is committed first, so an
    /// edit still in progress is undone as a whole).
    pub fn undo(&mut self, current: &T) -> Option<T> {
        self.commit(current);
        let previous = self.undo.pop()?;
        self.redo.push(std::mem::replace(&mut self.committed, previous.clone()));
        Some(previous)
    }

    /// The state the last undo left.
    pub fn redo(&mut self, current: &T) -> Option<T> {
        if self.commit(current) {
            return None; // a new edit ends the redo branch
        }
        let next = self.redo.pop()?;
        self.undo.push(std::mem::replace(&mut self.committed, next.clone()));
        Some(next)
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use hexfleet_core::Method;

    use super::*;

    fn with_uavs(uavs: usize) -> Scenario {
        Scenario { uavs, ..Scenario::default() }
    }

    #[test]
    fn undo_and_redo_walk_the_committed_steps() {
        let mut h: History<Scenario> = History::new(&with_uavs(4));
        assert!(!h.commit(&with_uavs(4)));
        assert!(h.commit(&with_uavs(5)));
        assert!(h.commit(&with_uavs(6)));
        assert_eq!(h.undo(&with_uavs(6)), Some(with_uavs(5)));
        assert_eq!(h.undo(&with_uavs(5)), Some(with_uavs(4)));
        assert_eq!(h.undo(&with_uavs(4)), None);
        assert_eq!(h.redo(&with_uavs(4)), Some(with_uavs(5)));
        // A new edit drops what could be redone.
        let coalition = Scenario { method: Method::Coalition, ..with_uavs(5) };
        assert!(h.commit(&coalition));
        assert!(!h.can_redo());
        assert_eq!(h.undo(&coalition), Some(with_uavs(5)));
    }

    #[test]
    fn an_uncommitted_edit_is_undone_whole_and_the_history_is_bounded() {
        let mut h: History<Scenario> = History::new(&with_uavs(1));
        assert_eq!(h.undo(&with_uavs(9)), Some(with_uavs(1)));
        assert_eq!(h.redo(&with_uavs(1)), Some(with_uavs(9)));
        for uavs in 10..10 + 2 * LIMIT {
            h.commit(&with_uavs(uavs));
        }
        let mut steps = 0;
        let mut current = with_uavs(9 + 2 * LIMIT);
        while let Some(previous) = h.undo(&current) {
            current = previous;
            steps += 1;
        }
        assert_eq!(steps, LIMIT);
    }

    #[test]
    fn a_replanned_step_is_its_own_plan_not_an_equal_one() {
        let scenario = with_uavs(4);
        let plan = Arc::new(hexfleet_core::plan(&scenario).unwrap());
        let plain = State { scenario: scenario.clone(), replanned: None };
        let replanned = State { scenario: scenario.clone(), replanned: Some(Arc::clone(&plan)) };
        let again = State { scenario, replanned: Some(Arc::new(Plan::clone(&plan))) };
        assert_ne!(plain, replanned);
        assert_eq!(replanned, replanned.clone());
        assert_ne!(replanned, again, "an equal plan from another re-plan is another step");
        let mut h = History::new(&plain);
        assert!(h.commit(&replanned));
        assert!(h.commit(&again));
        assert_eq!(h.undo(&again), Some(replanned.clone()));
        assert_eq!(h.undo(&replanned), Some(plain));
    }
}
