//! The native back-end: a named thread that owns the [`Engine`].
//!
//! Commands are coalesced in a [`Mailbox`] (a newer plan replaces a pending one),
//! so nothing the UI sends can pile up; updates come back through a bounded
//! channel. Snapshots are dropped when the channel is full; results are not.
//! Dropping the [`Worker`] signals the thread and returns at once.
//!
//! A thread that could not start, or that ended, is reported by
//! [`Worker::try_recv`] as [`WorkerGone`] instead of silence.

use std::sync::mpsc::{self, Receiver, SyncSender, TryRecvError, TrySendError};
use std::sync::{Arc, Condvar, Mutex, PoisonError};

use web_time::Duration;

use super::engine::Engine;
use super::mailbox::Mailbox;
use super::{Command, Snapshot, Update, WorkerGone};

/// Capacity of the update channel.
const UPDATE_CAPACITY: usize = 64;
/// Longest slice of work between two looks at the mailbox.
const SLICE: Duration = Duration::from_millis(8);

#[derive(Default)]
struct Inbox {
    mailbox: Mailbox,
    shutdown: bool,
}

struct Shared {
    mailbox: Mutex<Inbox>,
    wake: Condvar,
}

/// Handle to the planning thread.
pub struct Worker {
    shared: Arc<Shared>,
    updates: Receiver<Update>,
    /// Why the thread could not start, if it could not.
    failed_start: Option<String>,
}

impl Worker {
    /// Starts the thread; `repaint` is called after every update it sends.
    pub fn new(repaint: impl Fn() + Send + 'static) -> Worker {
        Worker::with_engine(Engine::default(), repaint)
    }

    /// Starts the thread around `engine`.
    pub(crate) fn with_engine(engine: Engine, repaint: impl Fn() + Send + 'static) -> Worker {
        let shared = Arc::new(Shared { mailbox: Mutex::new(Inbox::default()), wake: Condvar::new() });
        let (sender, updates) = mpsc::sync_channel(UPDATE_CAPACITY);
        let thread_shared = Arc::clone(&shared);
        let spawned = std::thread::Builder::new()
            .name("hexfleet-worker".into())
            .spawn(move || run(engine, &thread_shared, &sender, &repaint));
        let failed_start = spawned.err().map(|err| {
            log::error!("cannot start the planning thread: {err}");
            format!("the planning thread could not start: {err}")
        });
        Worker { shared, updates, failed_start }
    }

    /// Sends a command; never blocks on the worker's work.
    pub fn send(&self, command: Command) {
        self.shared.mailbox.lock().unwrap_or_else(PoisonError::into_inner).mailbox.post(command);
        self.shared.wake.notify_one();
    }

    /// The next update, if one is waiting; an error once the thread is gone.
    pub fn try_recv(&self) -> Result<Option<Update>, WorkerGone> {
        if let Some(reason) = &self.failed_start {
            return Err(WorkerGone { reason: reason.clone() });
        }
        match self.updates.try_recv() {
            Ok(update) => Ok(Some(update)),
            Err(TryRecvError::Empty) => Ok(None),
            Err(TryRecvError::Disconnected) => Err(WorkerGone { reason: "the planning thread stopped".into() }),
        }
    }

    /// Tests only: ends the thread as a crash would, keeping this handle.
    #[cfg(test)]
    pub(crate) fn stop_thread_for_test(&self) {
        self.shared.mailbox.lock().unwrap_or_else(PoisonError::into_inner).shutdown = true;
        self.shared.wake.notify_one();
    }

    /// Nothing to do on native: the thread works on its own.
    pub fn tick(&self, _budget: Duration) {}

    /// Whether a run needs frames to go on (never: it has its thread).
    pub fn works_in_frames(&self) -> bool {
        false
    }

    /// How the app plans, in a few words.
    pub fn planner(&self) -> String {
        "a planning thread".to_owned()
    }
}

impl Drop for Worker {
    fn drop(&mut self) {
        self.shared.mailbox.lock().unwrap_or_else(PoisonError::into_inner).shutdown = true;
        self.shared.wake.notify_one();
    }
}

/// Sends `update`. A snapshot is sent only if there is room; otherwise it
/// is held, and the next snapshots fold into it (they carry changes, none
/// may be lost) until there is room or another update must go, which
/// first sends the held one. Returns false when the UI is gone.
fn deliver(sender: &SyncSender<Update>, held: &mut Option<Snapshot>, update: Update, repaint: &dyn Fn()) -> bool {
    let alive = if let Update::Snapshot(newer) = update {
        let snapshot = match held.take() {
            Some(mut older) => {
                older.merge(newer);
                older
            }
            None => newer,
        };
        match sender.try_send(Update::Snapshot(snapshot)) {
            Err(TrySendError::Full(Update::Snapshot(s))) => {
                *held = Some(s);
                true
            }
            Ok(()) | Err(TrySendError::Full(_)) => true,
            Err(TrySendError::Disconnected(_)) => false,
        }
    } else {
        let flushed = held.take().is_none_or(|s| sender.send(Update::Snapshot(s)).is_ok());
        flushed && sender.send(update).is_ok()
    };
    repaint();
    alive
}

/// How soon an idle worker tries again to send a held snapshot.
const HELD_RETRY: Duration = Duration::from_millis(5);

fn run(mut engine: Engine, shared: &Shared, sender: &SyncSender<Update>, repaint: &dyn Fn()) {
    let mut alive = true;
    let mut held: Option<Snapshot> = None;
    while alive {
        let taken = {
            let mut inbox = shared.mailbox.lock().unwrap_or_else(PoisonError::into_inner);
            loop {
                if inbox.shutdown {
                    return;
                }
                let pending = inbox.mailbox.is_pending();
                if pending || engine.can_advance() {
                    if let Some(wait) = engine.next_wake().filter(|w| !pending && !w.is_zero()) {
                        // An animation between two steps: sleep, but wake for commands.
                        inbox = shared.wake.wait_timeout(inbox, wait).unwrap_or_else(PoisonError::into_inner).0;
                    }
                    break;
                }
                if held.is_some() {
                    // A snapshot waits for room in the channel: look again soon.
                    inbox = shared.wake.wait_timeout(inbox, HELD_RETRY).unwrap_or_else(PoisonError::into_inner).0;
                    break;
                }
                inbox = shared.wake.wait(inbox).unwrap_or_else(PoisonError::into_inner);
            }
            inbox.mailbox.take()
        };
        if let Some(snapshot) = held.take() {
            // Room again for a held snapshot? (Else it stays held.)
            alive &= deliver(sender, &mut held, Update::Snapshot(snapshot), repaint);
        }
        let mut emit = |update: Update| alive &= deliver(sender, &mut held, update, repaint);
        taken.apply_to(&mut engine, &mut emit);
        engine.advance(SLICE, &mut emit);
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use std::time::Instant;

    use hexfleet_core::Scenario;

    use super::*;
    use crate::worker::RunMode;

    /// Waits for the next update of `generation` that `pick` accepts.
    fn wait_for(worker: &Worker, pick: impl Fn(&Update) -> bool) -> Update {
        let deadline = Instant::now() + Duration::from_mins(3);
        loop {
            if let Some(update) = worker.try_recv().unwrap()
                && pick(&update)
            {
                return update;
            }
            assert!(Instant::now() < deadline, "no such update");
            std::thread::sleep(Duration::from_millis(1));
        }
    }

    #[test]
    fn a_panic_in_a_run_is_reported_and_the_thread_goes_on() {
        let engine = Engine::failing_at_step(3);
        let worker = Worker::with_engine(engine, || {});
        worker.send(Command::Plan { generation: 1, scenario: Scenario::default() });
        let Update::Failed { error, .. } = wait_for(&worker, |u| matches!(u, Update::Failed { .. })) else {
            unreachable!()
        };
        assert!(error.contains("internal error") && error.contains("injected failure"), "{error}");
        // The same thread plans the next edit (the injected failure fires once).
        worker.send(Command::Plan { generation: 2, scenario: Scenario::default() });
        let finished = wait_for(&worker, |u| matches!(u, Update::Finished { .. } | Update::Failed { .. }));
        assert!(matches!(finished, Update::Finished { generation: 2, .. }), "{finished:?}");
    }

    #[test]
    fn a_thread_that_ended_is_reported_as_gone() {
        let worker = Worker::new(|| {});
        worker.send(Command::Plan { generation: 1, scenario: Scenario::default() });
        wait_for(&worker, |u| matches!(u, Update::Finished { .. }));
        assert!(matches!(worker.try_recv(), Ok(None)));
        worker.stop_thread_for_test();
        let deadline = Instant::now() + Duration::from_secs(10);
        loop {
            match worker.try_recv() {
                Err(gone) => {
                    assert!(gone.reason.contains("stopped"), "{}", gone.reason);
                    break;
                }
                Ok(_) => assert!(Instant::now() < deadline, "the ended thread went unnoticed"),
            }
            std::thread::sleep(Duration::from_millis(1));
        }
    }

    /// Every update until the first that `last` accepts (that one included).
    fn updates_until(worker: &Worker, last: impl Fn(&Update) -> bool) -> Vec<Update> {
        let deadline = Instant::now() + Duration::from_mins(3);
        let mut seen = Vec::new();
        loop {
            if let Some(update) = worker.try_recv().unwrap() {
                let end = last(&update);
                seen.push(update);
                if end {
                    return seen;
                }
            }
            assert!(Instant::now() < deadline, "no such update");
            std::thread::sleep(Duration::from_millis(1));
        }
    }

    #[test]
    fn a_plan_queued_after_a_comparison_of_the_older_scenario_still_finishes() {
        let worker = Worker::new(|| {});
        let big = Scenario { uavs: 6, ..Scenario::paper(1500.0, hexfleet_core::Method::Balanced) };
        worker.send(Command::Plan { generation: 1, scenario: big.clone() });
        worker.send(Command::Compare { generation: 1, scenario: big });
        worker.send(Command::Step(5));
        worker.send(Command::Plan { generation: 2, scenario: Scenario::default() });
        let seen = updates_until(&worker, |u| matches!(u, Update::Finished { generation: 2, .. }));
        // The plan that finished is the newer scenario's, the very plan the
        // core makes of it.
        let Some(Update::Finished { plan, .. }) = seen.last() else { unreachable!() };
        assert_eq!(plan.scenario, Scenario::default());
        assert_eq!(plan.to_json(), hexfleet_core::plan(&Scenario::default()).unwrap().to_json());
        // Nothing of the older scenario came once the newer one started.
        let started = seen.iter().position(|u| matches!(u, Update::Started { generation: 2, .. }));
        let started = started.expect("the newer scenario's run never started");
        let stale = seen[started..]
            .iter()
            .any(|u| matches!(u, Update::Finished { generation: 1, .. } | Update::Compared { generation: 1, .. }));
        assert!(!stale, "an update of the older scenario came after the newer one started");
    }

    #[test]
    fn cancel_drops_the_pending_and_the_running_plan() {
        let worker = Worker::new(|| {});
        worker.send(Command::SetMode(RunMode::Paused));
        worker.send(Command::Plan { generation: 1, scenario: Scenario::default() });
        wait_for(&worker, |u| matches!(u, Update::Started { generation: 1, .. }));
        worker.send(Command::Cancel);
        worker.send(Command::SetMode(RunMode::Instant));
        // A comparison of a run's own generation keeps the run and waits
        // for it (see `Engine::compare`): had the cancelled run gone on, it
        // would finish before the comparison does.
        let small = Scenario::paper(200.0, hexfleet_core::Method::Cluster);
        worker.send(Command::Compare { generation: 1, scenario: small });
        let seen = updates_until(&worker, |u| matches!(u, Update::Compared { generation: 1, .. }));
        assert!(
            !seen.iter().any(|u| matches!(u, Update::Finished { generation: 1, .. })),
            "the cancelled run finished"
        );
    }
}
