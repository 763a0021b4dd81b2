//! The web fallback where the page cannot start a Web Worker: the
//! [`Engine`] runs in time slices inside each frame ([`Worker::tick`], a few
//! ms per frame). Same commands, same updates as the native thread.

use std::cell::RefCell;
use std::collections::VecDeque;

use web_time::Duration;

use super::engine::Engine;
use super::{Command, Update, WorkerGone};

/// The in-frame planner.
pub struct Worker {
    engine: RefCell<Engine>,
    updates: RefCell<VecDeque<Update>>,
    repaint: Box<dyn Fn()>,
}

/// Queues `update`, keeping at most one pending snapshot: a newer one is
/// folded into it (snapshots carry changes, none may be lost).
fn push(queue: &mut VecDeque<Update>, update: Update) {
    if let Update::Snapshot(newer) = update {
        if let Some(Update::Snapshot(pending)) = queue.back_mut() {
            pending.merge(newer);
        } else {
            queue.push_back(Update::Snapshot(newer));
        }
        return;
    }
    queue.push_back(update);
}

impl Worker {
    /// Creates the worker; `repaint` is called whenever there is news.
    pub fn new(repaint: impl Fn() + 'static) -> Worker {
        Worker {
            engine: RefCell::new(Engine::default()),
            updates: RefCell::new(VecDeque::new()),
            repaint: Box::new(repaint),
        }
    }

    /// Takes a command (applied at once; the work happens in [`Worker::tick`]).
    pub fn send(&self, command: Command) {
        let mut engine = self.engine.borrow_mut();
        let mut updates = self.updates.borrow_mut();
        match command {
            Command::Plan { generation, scenario } => {
                engine.start(generation, &scenario, &mut |u| push(&mut updates, u));
            }
            Command::SetMode(mode) => engine.set_mode(mode),
            Command::Cancel => {
                engine.cancel();
                updates.clear();
            }
            Command::Step(n) => engine.add_steps(n),
            Command::Compare { generation, scenario } => engine.compare(generation, &scenario),
        }
        (self.repaint)();
    }

    /// The next update, if one is waiting. (In-frame work cannot outlive the
    /// page, so this worker is never gone.)
    #[allow(clippy::unnecessary_wraps)] // the native worker's signature
    pub fn try_recv(&self) -> Result<Option<Update>, WorkerGone> {
        Ok(self.updates.borrow_mut().pop_front())
    }

    /// Works for about `budget` of this frame.
    pub fn tick(&self, budget: Duration) {
        let mut engine = self.engine.borrow_mut();
        if !engine.can_advance() {
            return;
        }
        let mut updates = self.updates.borrow_mut();
        engine.advance(budget, &mut |u| push(&mut updates, u));
        (self.repaint)();
    }
}
