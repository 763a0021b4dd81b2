//! Undo / redo of scenario edits.
//!
//! The history keeps the scenario as it was after each committed edit. An
//! edit is committed when the scenario differs from the last committed one
//! and no pointer button is held: a slider or value dragged over hundreds of
//! frames is one step, a click on the map (the sink) another. The history is
//! bounded ([`LIMIT`] steps); opening a file starts a new one.

use hexfleet_core::Scenario;

/// Most undo steps kept.
pub const LIMIT: usize = 200;

/// Committed scenarios before and after the current one.
#[derive(Debug, Clone)]
pub struct History {
    committed: Scenario,
    undo: Vec<Scenario>,
    redo: Vec<Scenario>,
}

impl History {
    /// A history whose only state is `scenario`.
    pub fn new(scenario: &Scenario) -> History {
        History { committed: scenario.clone(), undo: Vec::new(), redo: Vec::new() }
    }

    /// Records `current` as one step if it differs from the last committed
    /// state; returns whether it did.
    pub fn commit(&mut self, current: &Scenario) -> bool {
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

    /// The scenario before the last step (`current` is committed first, so an
    /// edit still in progress is undone as a whole).
    pub fn undo(&mut self, current: &Scenario) -> Option<Scenario> {
        self.commit(current);
        let previous = self.undo.pop()?;
        self.redo.push(std::mem::replace(&mut self.committed, previous.clone()));
        Some(previous)
    }

    /// The scenario the last undo left.
    pub fn redo(&mut self, current: &Scenario) -> Option<Scenario> {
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
    use hexfleet_core::Method;

    use super::*;

    fn with_uavs(uavs: usize) -> Scenario {
        Scenario { uavs, ..Scenario::default() }
    }

    #[test]
    fn undo_and_redo_walk_the_committed_steps() {
        let mut h = History::new(&with_uavs(4));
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
        let mut h = History::new(&with_uavs(1));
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
}
