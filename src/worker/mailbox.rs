//! The commands a worker has not taken yet, coalesced: a newer plan replaces
//! a pending one, steps add up, so nothing the UI sends piles up while a
//! step runs. The native thread keeps one behind a lock; the Web Worker
//! keeps one between its slices, and the page one until the worker is up.

use hexfleet_core::Scenario;

use super::engine::Engine;
use super::{Command, RunMode, Update};

/// Pending commands.
#[derive(Debug, Default)]
pub(crate) struct Mailbox {
    plan: Option<(u64, Scenario)>,
    compare: Option<(u64, Scenario)>,
    mode: Option<RunMode>,
    steps: usize,
    cancel: bool,
}

impl Mailbox {
    /// Takes `command` in, folding it into what is pending.
    pub(crate) fn post(&mut self, command: Command) {
        match command {
            Command::Plan { generation, scenario } => {
                // Steps and comparisons asked for the older scenario are stale.
                self.steps = 0;
                if self.compare.as_ref().is_some_and(|(g, _)| *g != generation) {
                    self.compare = None;
                }
                self.plan = Some((generation, scenario));
            }
            Command::Cancel => {
                self.plan = None;
                self.compare = None;
                self.steps = 0;
                self.cancel = true;
            }
            Command::SetMode(mode) => self.mode = Some(mode),
            Command::Step(n) => self.steps = self.steps.saturating_add(n),
            Command::Compare { generation, scenario } => self.compare = Some((generation, scenario)),
        }
    }

    /// Whether any command waits.
    pub(crate) fn is_pending(&self) -> bool {
        self.cancel || self.plan.is_some() || self.compare.is_some() || self.mode.is_some() || self.steps > 0
    }

    /// Takes everything pending, leaving the mailbox empty.
    pub(crate) fn take(&mut self) -> Mailbox {
        std::mem::take(self)
    }

    /// The pending commands, one of each kind, in the order that gives
    /// the same result as those posted: cancel, pacing, plan, comparison,
    /// steps.
    pub(crate) fn into_commands(self) -> Vec<Command> {
        let mut commands = Vec::new();
        if self.cancel {
            commands.push(Command::Cancel);
        }
        if let Some(mode) = self.mode {
            commands.push(Command::SetMode(mode));
        }
        if let Some((generation, scenario)) = self.plan {
            commands.push(Command::Plan { generation, scenario });
        }
        if let Some((generation, scenario)) = self.compare {
            commands.push(Command::Compare { generation, scenario });
        }
        if self.steps > 0 {
            commands.push(Command::Step(self.steps));
        }
        commands
    }

    /// Hands the pending commands to `engine`, in that order.
    pub(crate) fn apply_to(self, engine: &mut Engine, emit: &mut dyn FnMut(Update)) {
        for command in self.into_commands() {
            match command {
                Command::Cancel => engine.cancel(),
                Command::SetMode(mode) => engine.set_mode(mode),
                Command::Plan { generation, scenario } => engine.start(generation, &scenario, emit),
                Command::Compare { generation, scenario } => engine.compare(generation, &scenario),
                Command::Step(n) => engine.add_steps(n),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_newer_plan_replaces_the_pending_one_and_its_steps() {
        let mut mailbox = Mailbox::default();
        mailbox.post(Command::Plan { generation: 1, scenario: Scenario::default() });
        mailbox.post(Command::Compare { generation: 1, scenario: Scenario::default() });
        mailbox.post(Command::Step(3));
        mailbox.post(Command::Step(2));
        let newer = Scenario { uavs: 6, ..Scenario::default() };
        mailbox.post(Command::Plan { generation: 2, scenario: newer.clone() });
        mailbox.post(Command::Step(4));
        let commands = mailbox.take().into_commands();
        assert!(!mailbox.is_pending());
        assert_eq!(commands.len(), 2, "{commands:?}");
        assert!(matches!(&commands[0], Command::Plan { generation: 2, scenario } if *scenario == newer));
        assert!(matches!(commands[1], Command::Step(4)));
    }

    #[test]
    fn cancel_drops_what_was_pending_before_it_but_not_after() {
        let mut mailbox = Mailbox::default();
        mailbox.post(Command::Plan { generation: 1, scenario: Scenario::default() });
        mailbox.post(Command::Cancel);
        mailbox.post(Command::SetMode(RunMode::Paused));
        let commands = mailbox.into_commands();
        assert!(matches!(commands.as_slice(), [Command::Cancel, Command::SetMode(RunMode::Paused)]), "{commands:?}");
    }
}
