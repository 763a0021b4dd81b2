//! The platform-independent part of the worker: runs a [`PlanRun`] in
//! bounded slices, paced by a [`RunMode`], and reports [`Update`]s.
//!
//! The native back-end calls [`Engine::advance`] in a loop on its own thread;
//! the web back-end calls it once per frame with a budget of a few ms.

use std::sync::Arc;

use hexfleet_core::plan::{Phase, PlanRun};
use hexfleet_core::step::{Step, StepMachine};
use hexfleet_core::{Method, Scenario};
use web_time::{Duration, Instant};

use super::{CompareRow, PhaseKind, RunMode, Snapshot, Timings, Update};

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
}

/// A comparison of every method, run after the main plan at full speed.
struct Comparison {
    generation: u64,
    scenario: Scenario,
    methods: Vec<Method>,
    run: Option<(PlanRun, Timings)>,
    rows: Vec<CompareRow>,
}

/// Runs one plan at a time; a newer plan replaces the older one.
pub struct Engine {
    job: Option<Job>,
    compare: Option<Comparison>,
    mode: RunMode,
    manual_steps: usize,
}

impl Default for Engine {
    fn default() -> Engine {
        Engine { job: None, compare: None, mode: RunMode::Instant, manual_steps: 0 }
    }
}

impl Engine {
    /// Queues a comparison of every method on `scenario` (replacing an older one).
    pub fn compare(&mut self, generation: u64, scenario: &Scenario) {
        let mut methods = Method::ALL.to_vec();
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
        match PlanRun::new(scenario) {
            Ok(run) => {
                let prepared = run.prepared();
                emit(Update::Started {
                    generation,
                    grid: Arc::clone(&prepared.grid),
                    sink: prepared.sink,
                    starts: prepared.starts.clone(),
                });
                self.job = Some(Job {
                    generation,
                    run,
                    timings: Timings::default(),
                    credit: 0.0,
                    last_paced: Instant::now(),
                    last_snapshot: None,
                    steps: 0,
                });
            }
            Err(error) => emit(Update::Failed { generation, error: error.to_string() }),
        }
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

    /// Whether the engine can make progress without new input (not paused or idle).
    pub fn can_advance(&self) -> bool {
        (self.job.is_some() && (self.mode != RunMode::Paused || self.manual_steps > 0))
            || (self.job.is_none() && self.compare.is_some())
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
                match PlanRun::new(&Scenario { method, ..cmp.scenario.clone() }) {
                    Ok(run) => cmp.run = Some((run, Timings::default())),
                    Err(error) => {
                        let generation = cmp.generation;
                        self.compare = None;
                        emit(Update::Failed { generation, error: error.to_string() });
                        return;
                    }
                }
            }
            if let Some((run, timings)) = &mut cmp.run {
                let assigning = !run.assignment_done();
                let t = Instant::now();
                let step = run.step();
                if assigning {
                    timings.assign += t.elapsed();
                } else {
                    timings.tours += t.elapsed();
                }
                if let Step::Done(plan) = step {
                    let method = plan.scenario.method;
                    cmp.rows.push(CompareRow { method, metrics: plan.metrics, timings: *timings });
                    cmp.run = None;
                }
            }
        }
    }

    /// Works for at most about `budget`, emitting snapshots and the result.
    pub fn advance(&mut self, budget: Duration, emit: &mut dyn FnMut(Update)) {
        if self.job.is_none() {
            self.advance_compare(budget, emit);
            return;
        }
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
            let step = job.run.step();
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
                emit(Update::Finished { generation, plan: Arc::new(plan), timings });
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
            RunMode::Paused => (self.manual_steps > 0).then_some(Duration::ZERO),
            RunMode::Animate { steps_per_second } => {
                let missing = (1.0 - job.credit).max(0.0);
                let secs = missing / steps_per_second.max(1e-3);
                Some(Duration::from_secs_f64(secs.min(1.0)))
            }
        }
    }
}

fn snapshot(job: &Job) -> Snapshot {
    let (owner, tours, phase) = match job.run.phase() {
        Phase::Assigning(assigner) => (assigner.assignment().owner.clone(), Vec::new(), PhaseKind::Assigning),
        Phase::Touring(assignment, tours) => (assignment.owner.clone(), tours.tours(), PhaseKind::Touring),
        Phase::Done(plan) => (plan.owner.clone(), plan.tours.clone(), PhaseKind::Touring),
    };
    let grid_len = job.run.prepared().grid.len();
    let assigned = owner.iter().filter(|o| o.is_some()).count();
    Snapshot {
        generation: job.generation,
        owner,
        tours,
        phase,
        assigned,
        to_assign: grid_len.saturating_sub(1),
        timings: job.timings,
        steps: job.steps,
    }
}
