//! The platform-independent part of the worker: runs a [`PlanRun`] in
//! bounded slices, paced by a [`RunMode`], and reports [`Update`]s.
//!
//! The native back-end calls [`Engine::advance`] in a loop on its own thread;
//! the web back-end calls it once per frame with a budget of a few ms.
//!
//! A panic inside a step machine is caught ([`std::panic::catch_unwind`]):
//! the run is dropped and reported as [`Update::Failed`], and the engine
//! takes the next command as if nothing happened. (In the browser, where
//! wasm32 cannot unwind, a panic ends the page and `index.html` says so.)

use std::panic::AssertUnwindSafe;
use std::sync::Arc;

use hexfleet_core::assign::UavId;
use hexfleet_core::grid::CellId;
use hexfleet_core::run::{Phase, PlanRun};
use hexfleet_core::scenario::Prepared;
use hexfleet_core::step::{Step, StepMachine};
use hexfleet_core::tour::Tour;
use hexfleet_core::{Method, Scenario};
use web_time::{Duration, Instant};

use crate::render::scene::Scene;

use super::{CompareRow, PhaseKind, RunMode, Snapshot, Timings, Update, panic_message};

/// Minimum time between two snapshots of a run in [`RunMode::Instant`].
const SNAPSHOT_EVERY: Duration = Duration::from_millis(33);

/// The run in progress.
struct Job {
    generation: u64,
    run: PlanRun,
    timings: Timings,
    /// Fractional steps owed by an animation.
    credit: f64,
    last_paced: Instant,
    last_snapshot: Option<Instant>,
    steps: u64,
    /// What the snapshots sent so far add up to (the baseline of the next one's changes).
    sent: Sent,
}

/// The state the UI has from a run's snapshots.
#[derive(Default)]
struct Sent {
    owner: Vec<Option<UavId>>,
    /// The cells `owner` gives a UAV (start cells included). A fleet-size
    /// search's smaller fleets leave some of the whole fleet's start cells
    /// free again, so this counts what is assigned now, not what was added.
    assigned: usize,
    tours: Vec<Tour>,
    sorties: Vec<Vec<Tour>>,
}

/// A comparison of every method, run after the main plan at full speed.
struct Comparison {
    generation: u64,
    scenario: Scenario,
    methods: Vec<Method>,
    run: Option<(PlanRun, Timings)>,
    rows: Vec<CompareRow>,
}

/// Runs `f`, turning a panic into its message.
fn guarded<T>(f: impl FnOnce() -> T) -> Result<T, String> {
    std::panic::catch_unwind(AssertUnwindSafe(f)).map_err(|payload| panic_message(&*payload))
}

/// The user's line for a run that panicked.
fn internal_error(message: &str) -> String {
    format!("planning failed (internal error: {message}); edit the scenario to try again")
}

/// The owners a run starts from: each UAV its start cell, no other.
pub(crate) fn opening_owner(prepared: &Prepared) -> Vec<Option<UavId>> {
    let mut owner = vec![None; prepared.grid.len()];
    for (uav, &cell) in prepared.starts.iter().enumerate() {
        if let Some(o) = owner.get_mut(cell as usize) {
            *o = Some(uav as UavId);
        }
    }
    owner
}

/// The update that opens a run of `prepared` as `generation`, from
/// `owner` (see [`opening_owner`]), with the scene of that state built
/// here: off the UI's thread where the engine runs on its own.
pub(crate) fn started(generation: u64, prepared: &Prepared, owner: Vec<Option<UavId>>) -> Update {
    // The UI starts from the start cells (see the app's `Started`).
    let scene = Arc::new(Scene::opening(&prepared.grid, prepared.sink(), &prepared.starts, &owner));
    Update::Started {
        generation,
        grid: Arc::clone(&prepared.grid),
        sink: prepared.sink(),
        bases: prepared.bases.clone(),
        starts: prepared.starts.clone(),
        owner,
        scene,
    }
}

/// Runs one plan at a time; a newer plan replaces the older one.
pub struct Engine {
    job: Option<Job>,
    compare: Option<Comparison>,
    mode: RunMode,
    manual_steps: usize,
    /// Tests only: panic when the run reaches this many steps.
    #[cfg(test)]
    pub(crate) panic_at_step: Option<u64>,
}

impl Default for Engine {
    fn default() -> Engine {
        Engine {
            job: None,
            compare: None,
            mode: RunMode::Instant,
            manual_steps: 0,
            #[cfg(test)]
            panic_at_step: None,
        }
    }
}

impl Engine {
    /// Tests only: an engine whose next run panics at its `step`-th step (once).
    #[cfg(test)]
    pub(crate) fn failing_at_step(step: u64) -> Engine {
        Engine { panic_at_step: Some(step), ..Engine::default() }
    }

    /// Drops the run and the comparison in progress.
    pub fn cancel(&mut self) {
        self.job = None;
        self.compare = None;
        self.manual_steps = 0;
    }

    /// Whether a run is in progress.
    pub fn is_running(&self) -> bool {
        self.job.is_some()
    }

    /// Whether a comparison is in progress.
    pub fn is_comparing(&self) -> bool {
        self.compare.is_some()
    }

    /// Queues a comparison of every method on `scenario` (replacing an older
    /// one). A run of an older generation is stale and is dropped; a
    /// comparison older than the run is itself stale and ignored.
    pub fn compare(&mut self, generation: u64, scenario: &Scenario) {
        match self.job.as_ref().map(|j| j.generation) {
            Some(running) if running > generation => return,
            Some(running) if running < generation => self.job = None,
            _ => {}
        }
        let mut methods = Method::ALL.to_vec();
        if scenario.points.is_some() {
            // The coalition game needs start cells, which points do not have.
            methods.retain(|m| !matches!(m, Method::Coalition | Method::CoalitionAll));
        }
        methods.reverse(); // popped from the back: display order
        self.compare =
            Some(Comparison { generation, scenario: scenario.clone(), methods, run: None, rows: Vec::new() });
    }

    /// Starts planning `scenario` as `generation`, dropping any older run.
    pub fn start(&mut self, generation: u64, scenario: &Scenario, emit: &mut dyn FnMut(Update)) {
        self.job = None;
        if self.compare.as_ref().is_some_and(|c| c.generation != generation) {
            self.compare = None;
        }
        self.manual_steps = 0;
        let run = match guarded(|| PlanRun::new(scenario)) {
            Ok(Ok(run)) => run,
            Ok(Err(error)) => return emit(Update::Failed { generation, error: error.to_string() }),
            Err(message) => return emit(Update::Failed { generation, error: internal_error(&message) }),
        };
        let owner = opening_owner(run.prepared());
        emit(started(generation, run.prepared(), owner.clone()));
        let assigned = owner.iter().filter(|o| o.is_some()).count();
        let sent = Sent { owner, assigned, tours: Vec::new(), sorties: Vec::new() };
        self.job = Some(Job {
            generation,
            run,
            timings: Timings::default(),
            credit: 0.0,
            last_paced: Instant::now(),
            last_snapshot: None,
            steps: 0,
            sent,
        });
    }

    /// Changes how the run is paced.
    pub fn set_mode(&mut self, mode: RunMode) {
        self.mode = mode;
        if let Some(job) = &mut self.job {
            job.credit = 0.0;
            job.last_paced = Instant::now();
        }
    }

    /// Allows `n` more steps while paused.
    pub fn add_steps(&mut self, n: usize) {
        self.manual_steps = self.manual_steps.saturating_add(n);
    }

    /// Whether the run may take steps now (it is not paused, or steps were asked for).
    fn job_may_step(&self) -> bool {
        self.job.is_some() && (self.mode != RunMode::Paused || self.manual_steps > 0)
    }

    /// Whether the engine can make progress without new input: a run that is
    /// not paused, or a comparison (which runs while the run is paused).
    pub fn can_advance(&self) -> bool {
        self.job_may_step() || self.compare.is_some()
    }

    /// Works on the comparison for at most about `budget`.
    fn advance_compare(&mut self, budget: Duration, emit: &mut dyn FnMut(Update)) {
        let Some(cmp) = &mut self.compare else { return };
        let started = Instant::now();
        while started.elapsed() < budget {
            if cmp.run.is_none() {
                let Some(method) = cmp.methods.pop() else {
                    let (generation, rows) = (cmp.generation, std::mem::take(&mut cmp.rows));
                    self.compare = None;
                    emit(Update::Compared { generation, rows });
                    return;
                };
                let scenario = Scenario { method, ..cmp.scenario.clone() };
                let error = match guarded(|| PlanRun::new(&scenario)) {
                    Ok(Ok(run)) => {
                        cmp.run = Some((run, Timings::default()));
                        None
                    }
                    Ok(Err(error)) => Some(error.to_string()),
                    Err(message) => Some(internal_error(&message)),
                };
                if let Some(error) = error {
                    let generation = cmp.generation;
                    self.compare = None;
                    emit(Update::CompareFailed { generation, error });
                    return;
                }
            }
            if let Some((run, timings)) = &mut cmp.run {
                let assigning = !run.assignment_done();
                let t = Instant::now();
                let step = match guarded(|| run.step()) {
                    Ok(step) => step,
                    Err(message) => {
                        let generation = cmp.generation;
                        self.compare = None;
                        emit(Update::CompareFailed { generation, error: internal_error(&message) });
                        return;
                    }
                };
                if assigning {
                    timings.assign += t.elapsed();
                } else {
                    timings.tours += t.elapsed();
                }
                if let Step::Done(plan) = step {
                    let method = plan.scenario.method;
                    cmp.rows.push(CompareRow { method, metrics: plan.metrics.clone(), timings: *timings });
                    cmp.run = None;
                }
            }
        }
    }

    /// Works for at most about `budget`, emitting snapshots and the result.
    pub fn advance(&mut self, budget: Duration, emit: &mut dyn FnMut(Update)) {
        if !self.job_may_step() {
            self.advance_compare(budget, emit);
            return;
        }
        #[cfg(test)]
        let panic_at_step = self.panic_at_step;
        let Some(job) = &mut self.job else { return };
        let started = Instant::now();
        let allowed = match self.mode {
            RunMode::Instant => u64::MAX,
            RunMode::Paused => std::mem::take(&mut self.manual_steps) as u64,
            RunMode::Animate { steps_per_second } => {
                let now = Instant::now();
                job.credit += now.duration_since(job.last_paced).as_secs_f64() * steps_per_second.max(0.0);
                job.last_paced = now;
                // Never owe more than a second's worth (after a stall).
                job.credit = job.credit.min(steps_per_second.max(1.0));
                let whole = job.credit.floor();
                job.credit -= whole;
                whole as u64
            }
        };
        let mut done = 0;
        while done < allowed {
            let assigning = !job.run.assignment_done();
            let step_started = Instant::now();
            let stepped = guarded(|| {
                #[cfg(test)]
                assert!(panic_at_step != Some(job.steps), "injected failure at step {}", job.steps);
                job.run.step()
            });
            let step = match stepped {
                Ok(step) => step,
                Err(message) => {
                    let generation = job.generation;
                    self.job = None;
                    #[cfg(test)]
                    {
                        self.panic_at_step = None;
                    }
                    emit(Update::Failed { generation, error: internal_error(&message) });
                    return;
                }
            };
            let spent = step_started.elapsed();
            if assigning {
                job.timings.assign += spent;
            } else {
                job.timings.tours += spent;
            }
            done += 1;
            job.steps += 1;
            if let Step::Done(plan) = step {
                let generation = job.generation;
                let timings = job.timings;
                self.job = None;
                emit(Update::Finished { generation, plan, timings });
                return;
            }
            if started.elapsed() >= budget {
                break;
            }
        }
        let due = match self.mode {
            RunMode::Instant => job.last_snapshot.is_none_or(|t| t.elapsed() >= SNAPSHOT_EVERY),
            RunMode::Animate { .. } | RunMode::Paused => done > 0,
        };
        if due {
            job.last_snapshot = Some(Instant::now());
            emit(Update::Snapshot(snapshot(job)));
        }
    }

    /// How long until the paced run can take its next step (for sleeping).
    pub fn next_wake(&self) -> Option<Duration> {
        let Some(job) = self.job.as_ref() else {
            return self.compare.as_ref().map(|_| Duration::ZERO);
        };
        match self.mode {
            RunMode::Instant => Some(Duration::ZERO),
            RunMode::Paused => (self.manual_steps > 0 || self.compare.is_some()).then_some(Duration::ZERO),
            RunMode::Animate { steps_per_second } => {
                let missing = (1.0 - job.credit).max(0.0);
                let secs = missing / steps_per_second.max(1e-3);
                Some(Duration::from_secs_f64(secs.min(1.0)))
            }
        }
    }
}

/// A run's owners, tours, sorties and phase as they stand.
type Parts<'a> = (&'a [Option<UavId>], Vec<Tour>, &'a [Vec<Tour>], PhaseKind);

/// The run's state as a snapshot of what changed since the last one sent
/// (O(cells + tour legs) to compare, here on the worker's side; the UI
/// applies just the changes).
fn snapshot(job: &mut Job) -> Snapshot {
    let (owner, tours, sorties, phase): Parts<'_> = match job.run.phase() {
        Phase::Assigning(assigner) => (&assigner.assignment().owner, Vec::new(), &[], PhaseKind::Assigning),
        Phase::Preparing(assignment, _) => (&assignment.owner, Vec::new(), &[], PhaseKind::Assigning),
        Phase::Touring(assignment, tours) => (&assignment.owner, tours.tours(), &[], PhaseKind::Touring),
        Phase::Splitting(assignment, planner) => {
            (&assignment.owner, planner.tours().to_vec(), planner.sorties(), PhaseKind::Splitting)
        }
        Phase::Assembling(assembly) => {
            (&assembly.assignment().owner, assembly.tours(), assembly.sorties(), PhaseKind::Splitting)
        }
        Phase::Done(plan) => (&plan.owner, plan.tours.clone(), &plan.sorties, PhaseKind::Splitting),
    };
    let sent = &mut job.sent;
    let mut owner_changes = Vec::new();
    for (cell, (now, was)) in owner.iter().zip(sent.owner.iter_mut()).enumerate() {
        if now != was {
            match (was.is_some(), now.is_some()) {
                (false, true) => sent.assigned += 1,
                (true, false) => sent.assigned -= 1,
                _ => {}
            }
            *was = *now;
            owner_changes.push((cell as CellId, *now));
        }
    }
    let tour_changes = changed(&mut sent.tours, tours);
    let sortie_changes = changed(&mut sent.sorties, sorties.to_vec());
    let grid_len = job.run.prepared().grid.len();
    Snapshot {
        generation: job.generation,
        owner_changes,
        tour_changes,
        tour_count: sent.tours.len(),
        sortie_changes,
        sortie_count: sent.sorties.len(),
        phase,
        assigned: sent.assigned,
        to_assign: grid_len.saturating_sub(1),
        timings: job.timings,
        steps: job.steps,
        sizes: job.run.size_search(),
    }
}

/// The entries of `now` that differ from `sent` (or are new), with their
/// index; `sent` becomes `now`.
fn changed<T: PartialEq + Clone>(sent: &mut Vec<T>, now: Vec<T>) -> Vec<(usize, T)> {
    let out = now.iter().enumerate().filter(|(k, t)| sent.get(*k) != Some(t)).map(|(k, t)| (k, t.clone())).collect();
    *sent = now;
    out
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]

    use hexfleet_core::Scenario;

    use super::*;

    /// Advances `engine` once with `budget`, returning what it emitted.
    fn advance(engine: &mut Engine, budget: Duration) -> Vec<Update> {
        let mut out = Vec::new();
        engine.advance(budget, &mut |u| out.push(u));
        out
    }

    fn start(engine: &mut Engine, generation: u64, scenario: &Scenario) -> Vec<Update> {
        let mut out = Vec::new();
        engine.start(generation, scenario, &mut |u| out.push(u));
        out
    }

    /// Runs `engine` until it stops emitting, returning everything.
    fn drain(engine: &mut Engine) -> Vec<Update> {
        let mut out = Vec::new();
        for _ in 0..100_000 {
            if !engine.can_advance() {
                break;
            }
            out.extend(advance(engine, Duration::from_millis(50)));
        }
        out
    }

    fn finished(updates: &[Update]) -> Vec<(u64, Arc<hexfleet_core::Plan>)> {
        updates
            .iter()
            .filter_map(|u| match u {
                Update::Finished { generation, plan, .. } => Some((*generation, Arc::clone(plan))),
                _ => None,
            })
            .collect()
    }

    fn steps_of(updates: &[Update]) -> Option<u64> {
        updates.iter().rev().find_map(|u| match u {
            Update::Snapshot(s) => Some(s.steps),
            _ => None,
        })
    }

    #[test]
    fn a_newer_plan_supersedes_the_run_and_cancel_stops_it() {
        let mut engine = Engine::default();
        let big = Scenario { uavs: 6, ..Scenario::paper(1500.0, Method::Balanced) };
        assert!(matches!(start(&mut engine, 1, &big)[..], [Update::Started { generation: 1, .. }]));
        engine.set_mode(RunMode::Paused);
        engine.add_steps(2);
        let _ = advance(&mut engine, Duration::from_secs(1));
        assert!(engine.is_running());
        // A newer plan: nothing of generation 1 comes any more.
        let _ = start(&mut engine, 2, &Scenario::default());
        engine.set_mode(RunMode::Instant);
        let updates = drain(&mut engine);
        assert!(updates.iter().all(|u| u.generation() == 2));
        let done = finished(&updates);
        assert_eq!(done.len(), 1);
        assert_eq!(done[0].1.to_json(), hexfleet_core::plan(&Scenario::default()).unwrap().to_json());
        // Cancel: the run stops where it is and never finishes.
        let _ = start(&mut engine, 3, &big);
        let _ = advance(&mut engine, Duration::from_millis(1));
        engine.cancel();
        assert!(!engine.is_running() && !engine.can_advance());
        assert!(drain(&mut engine).is_empty());
    }

    #[test]
    fn paused_runs_take_exactly_the_steps_asked_for_and_step_to_the_same_plan() {
        let scenario = Scenario::paper(250.0, Method::Balanced);
        let mut engine = Engine::default();
        engine.set_mode(RunMode::Paused);
        let _ = start(&mut engine, 1, &scenario);
        assert!(!engine.can_advance());
        assert!(advance(&mut engine, Duration::from_secs(1)).is_empty(), "a paused run moved");
        engine.add_steps(3);
        let updates = advance(&mut engine, Duration::from_secs(1));
        assert_eq!(steps_of(&updates), Some(3));
        assert!(!engine.can_advance());
        // Step by step to the end: the same plan as planning at once.
        let mut all = Vec::new();
        while engine.is_running() {
            engine.add_steps(1);
            all.extend(advance(&mut engine, Duration::from_secs(1)));
        }
        let done = finished(&all);
        assert_eq!(done.len(), 1);
        assert_eq!(done[0].1.to_json(), hexfleet_core::plan(&scenario).unwrap().to_json());
    }

    /// A fleet-size search (*only the UAVs needed*) tries smaller fleets,
    /// whose owners leave some of the whole fleet's start cells free: every
    /// step's snapshot still counts the cells its owners assign.
    #[test]
    fn a_size_search_counts_what_is_assigned_at_every_step() {
        let mut scenario = Scenario { uavs: 16, ..Scenario::paper(300.0, Method::Balanced) };
        scenario.fleet.only_needed = true;
        let mut engine = Engine::default();
        engine.set_mode(RunMode::Paused);
        let mut owner = match &start(&mut engine, 1, &scenario)[..] {
            [Update::Started { owner, .. }] => owner.clone(),
            other => panic!("no start: {} updates", other.len()),
        };
        let (mut snapshots, mut freed, mut all) = (0, 0, Vec::new());
        while engine.is_running() {
            engine.add_steps(1);
            for update in advance(&mut engine, Duration::from_secs(1)) {
                if let Update::Snapshot(s) = &update {
                    for &(cell, now) in &s.owner_changes {
                        freed += usize::from(now.is_none() && owner[cell as usize].is_some());
                        owner[cell as usize] = now;
                    }
                    assert_eq!(s.assigned, owner.iter().filter(|o| o.is_some()).count(), "step {}", s.steps);
                    snapshots += 1;
                }
                all.push(update);
            }
        }
        assert!(snapshots > 100 && freed > 0, "{snapshots} snapshots, {freed} cells freed");
        let done = finished(&all);
        assert_eq!(done.len(), 1);
        assert!(done[0].1.starts.len() < 16, "all 16 fly");
    }

    #[test]
    fn animation_takes_steps_at_the_chosen_rate() {
        let mut engine = Engine::default();
        let _ = start(&mut engine, 1, &Scenario::paper(1000.0, Method::Cluster));
        engine.set_mode(RunMode::Animate { steps_per_second: 100.0 });
        // Right after a change of pace nothing is owed yet.
        assert!(engine.next_wake().unwrap() > Duration::ZERO);
        std::thread::sleep(Duration::from_millis(60));
        let steps = steps_of(&advance(&mut engine, Duration::from_secs(1))).unwrap();
        // About 6 steps are owed; never more than one second's worth (100).
        assert!((1..=100).contains(&steps), "{steps} steps");
        assert!(engine.is_running(), "an animated run went at full speed");
    }

    #[test]
    fn a_panicking_run_is_reported_and_the_engine_plans_the_next_edit() {
        let mut engine = Engine::failing_at_step(2);
        let _ = start(&mut engine, 1, &Scenario::default());
        let updates = drain(&mut engine);
        let failed: Vec<&String> = updates
            .iter()
            .filter_map(|u| match u {
                Update::Failed { generation: 1, error } => Some(error),
                _ => None,
            })
            .collect();
        assert_eq!(failed.len(), 1, "{updates:?}");
        assert!(failed[0].contains("internal error") && failed[0].contains("injected failure"), "{}", failed[0]);
        assert!(finished(&updates).is_empty() && !engine.is_running());
        let _ = start(&mut engine, 2, &Scenario::default());
        assert_eq!(finished(&drain(&mut engine)).len(), 1);
    }

    #[test]
    fn comparisons_run_while_the_run_is_paused_and_drop_a_stale_run() {
        let mut engine = Engine::default();
        engine.set_mode(RunMode::Paused);
        let _ = start(&mut engine, 1, &Scenario::default());
        // Same generation: the paused run stays, the comparison still runs.
        engine.compare(1, &Scenario::default());
        let updates = drain(&mut engine);
        assert!(
            updates
                .iter()
                .any(|u| matches!(u, Update::Compared { generation: 1, rows } if rows.len() == Method::ALL.len()))
        );
        assert!(engine.is_running(), "the paused run was dropped");
        // A newer generation (a loaded file): the paused run is stale and goes.
        engine.compare(2, &Scenario::paper(200.0, Method::Cluster));
        assert!(!engine.is_running());
        let updates = drain(&mut engine);
        assert!(updates.iter().any(|u| matches!(u, Update::Compared { generation: 2, .. })));
        assert!(!engine.is_comparing());
        // A comparison older than the run is stale itself: the run stays.
        let _ = start(&mut engine, 4, &Scenario::default());
        engine.compare(3, &Scenario::default());
        assert!(engine.is_running() && !engine.is_comparing());
        engine.set_mode(RunMode::Instant);
        assert_eq!(finished(&drain(&mut engine))[0].0, 4);
    }

    #[test]
    fn a_newer_plan_drops_the_comparison_of_an_older_scenario() {
        let mut engine = Engine::default();
        engine.set_mode(RunMode::Paused);
        let _ = start(&mut engine, 1, &Scenario::default());
        engine.compare(1, &Scenario::default());
        // The same generation again (a re-plan of the same scenario) keeps it.
        let _ = start(&mut engine, 1, &Scenario::default());
        assert!(engine.is_comparing(), "a comparison of the scenario being planned was dropped");
        let _ = start(&mut engine, 2, &Scenario::paper(200.0, Method::Cluster));
        assert!(!engine.is_comparing(), "the older scenario's comparison goes on");
        engine.set_mode(RunMode::Instant);
        let updates = drain(&mut engine);
        assert!(!updates.iter().any(|u| matches!(u, Update::Compared { .. })), "a stale comparison was reported");
        assert_eq!(finished(&updates).iter().map(|(g, _)| *g).collect::<Vec<_>>(), vec![2]);
    }
}
