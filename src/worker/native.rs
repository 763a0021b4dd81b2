//! The native back-end: a named thread that owns the [`Engine`].
//!
//! Commands are coalesced in a mailbox (a newer plan replaces a pending one),
//! so nothing the UI sends can pile up; updates come back through a bounded
//! channel. Snapshots are dropped when the channel is full; results are not.
//! Dropping the [`Worker`] signals the thread and returns at once.

use std::sync::mpsc::{self, Receiver, SyncSender, TrySendError};
use std::sync::{Arc, Condvar, Mutex, PoisonError};

use hexfleet_core::Scenario;
use web_time::Duration;

use super::engine::Engine;
use super::{Command, RunMode, Update};

/// Capacity of the update channel.
const UPDATE_CAPACITY: usize = 64;
/// Longest slice of work between two looks at the mailbox.
const SLICE: Duration = Duration::from_millis(8);

#[derive(Default)]
struct Mailbox {
    plan: Option<(u64, Scenario)>,
    compare: Option<(u64, Scenario)>,
    mode: Option<RunMode>,
    steps: usize,
    shutdown: bool,
}

struct Shared {
    mailbox: Mutex<Mailbox>,
    wake: Condvar,
}

/// Handle to the planning thread.
pub struct Worker {
    shared: Arc<Shared>,
    updates: Receiver<Update>,
}

impl Worker {
    /// Starts the thread; `repaint` is called after every update it sends.
    pub fn new(repaint: impl Fn() + Send + 'static) -> Worker {
        let shared = Arc::new(Shared { mailbox: Mutex::new(Mailbox::default()), wake: Condvar::new() });
        let (sender, updates) = mpsc::sync_channel(UPDATE_CAPACITY);
        let thread_shared = Arc::clone(&shared);
        let spawned = std::thread::Builder::new()
            .name("hexfleet-worker".into())
            .spawn(move || run(&thread_shared, &sender, &repaint));
        if let Err(err) = spawned {
            log::error!("cannot start the planning thread: {err}");
        }
        Worker { shared, updates }
    }

    /// Sends a command; never blocks on the worker's work.
    pub fn send(&self, command: Command) {
        {
            let mut mailbox = self.shared.mailbox.lock().unwrap_or_else(PoisonError::into_inner);
            match command {
                Command::Plan { generation, scenario } => mailbox.plan = Some((generation, scenario)),
                Command::SetMode(mode) => mailbox.mode = Some(mode),
                Command::Step(n) => mailbox.steps = mailbox.steps.saturating_add(n),
                Command::Compare { generation, scenario } => mailbox.compare = Some((generation, scenario)),
            }
        }
        self.shared.wake.notify_one();
    }

    /// The next update, if one is waiting.
    pub fn try_recv(&self) -> Option<Update> {
        self.updates.try_recv().ok()
    }

    /// Nothing to do on native: the thread works on its own.
    pub fn tick(&self, _budget: Duration) {}
}

impl Drop for Worker {
    fn drop(&mut self) {
        self.shared.mailbox.lock().unwrap_or_else(PoisonError::into_inner).shutdown = true;
        self.shared.wake.notify_one();
    }
}

/// Sends `update`: snapshots only if there is room, everything else always.
/// Returns false when the UI is gone.
fn deliver(sender: &SyncSender<Update>, update: Update, repaint: &dyn Fn()) -> bool {
    let alive = match update {
        Update::Snapshot(_) => match sender.try_send(update) {
            Ok(()) | Err(TrySendError::Full(_)) => true,
            Err(TrySendError::Disconnected(_)) => false,
        },
        _ => sender.send(update).is_ok(),
    };
    repaint();
    alive
}

fn run(shared: &Shared, sender: &SyncSender<Update>, repaint: &dyn Fn()) {
    let mut engine = Engine::default();
    let mut alive = true;
    while alive {
        let (plan, compare, mode, steps) = {
            let mut mailbox = shared.mailbox.lock().unwrap_or_else(PoisonError::into_inner);
            loop {
                if mailbox.shutdown {
                    return;
                }
                let pending =
                    mailbox.plan.is_some() || mailbox.compare.is_some() || mailbox.mode.is_some() || mailbox.steps > 0;
                if pending || engine.can_advance() {
                    if let Some(wait) = engine.next_wake().filter(|w| !pending && !w.is_zero()) {
                        // An animation between two steps: sleep, but wake for commands.
                        mailbox = shared.wake.wait_timeout(mailbox, wait).unwrap_or_else(PoisonError::into_inner).0;
                    }
                    break;
                }
                mailbox = shared.wake.wait(mailbox).unwrap_or_else(PoisonError::into_inner);
            }
            (mailbox.plan.take(), mailbox.compare.take(), mailbox.mode.take(), std::mem::take(&mut mailbox.steps))
        };
        let mut emit = |update: Update| alive &= deliver(sender, update, repaint);
        if let Some(mode) = mode {
            engine.set_mode(mode);
        }
        if let Some((generation, scenario)) = plan {
            engine.start(generation, &scenario, &mut emit);
        }
        if let Some((generation, scenario)) = compare {
            engine.compare(generation, &scenario);
        }
        if steps > 0 {
            engine.add_steps(steps);
        }
        engine.advance(SLICE, &mut emit);
    }
}
