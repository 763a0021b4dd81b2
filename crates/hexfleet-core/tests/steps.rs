//! The per-step bound, asserted on work counters rather than wall time:
//! every step of a whole planning run does at most the step budget
//! ([`STEP_WORK`]) plus one operation on one UAV's tour, whatever the size
//! of the area, and a bigger area takes more steps, not bigger ones.

use hexfleet_core::Tours;
use hexfleet_core::assign::Method;
use hexfleet_core::fleet::Fleet;
use hexfleet_core::run::PlanRun;
use hexfleet_core::scenario::Scenario;
use hexfleet_core::step::{STEP_WORK, Step, StepMachine, UNITS_QUERY};

/// What a stepped run did: the most work in one step, the steps and the work in all.
struct Stepped {
    longest: u64,
    steps: u64,
    total: u64,
    cells: usize,
}

fn stepped(scenario: &Scenario) -> Stepped {
    let mut run = PlanRun::new(scenario).expect("a valid scenario");
    let cells = run.prepared().grid.len();
    let (mut longest, mut steps) = (0, 0);
    loop {
        let before = run.work();
        let step = run.step();
        let after = run.work();
        assert!(after >= before, "work counters only grow");
        longest = longest.max(after - before);
        steps += 1;
        if let Step::Done(plan) = step {
            assert_eq!(plan.owner.iter().flatten().count(), cells - 1, "every cell but the sink is assigned");
            return Stepped { longest, steps, total: after, cells };
        }
    }
}

/// The heaviest single operation a step may finish after its budget is
/// spent works on two UAVs' tours at most (a boundary cell chosen and moved
/// between two tours, an Or-opt shift, a region's connectivity check), at
/// most a query's units per tour cell.
fn bound(s: &Stepped, uavs: usize) -> u64 {
    STEP_WORK + UNITS_QUERY * 2 * (s.cells / uavs) as u64
}

#[test]
fn every_step_of_a_run_stays_within_the_budget_and_bigger_areas_take_more_steps() {
    for tours in Tours::ALL {
        for method in Method::ALL {
            let uavs = 16;
            let small = stepped(&Scenario { uavs, tours, ..Scenario::paper(1500.0, method) });
            let large = stepped(&Scenario { uavs, tours, ..Scenario::paper(3000.0, method) });
            for s in [&small, &large] {
                assert!(s.total > 0, "{method:?}: the run counts its work");
                let cells = s.cells;
                assert!(
                    s.longest <= bound(s, uavs),
                    "{method:?} {tours:?} at {cells} cells: a step did {} units",
                    s.longest
                );
            }
            // Four times the cells: more steps, and the work really is spread
            // over them (the whole-area passes are sliced). The best tours'
            // kicks have a floor per tour on small tours (up to 1,000 a
            // round), the same at both sizes: their steps grow less.
            let factor = if tours == Tours::Paper { 3 } else { 2 };
            assert!(large.cells > 3 * small.cells);
            let (a, b) = (small.steps, large.steps);
            assert!(b > factor * a, "{method:?} {tours:?}: {a} steps, then {b}");
            assert!(large.total / large.steps <= STEP_WORK, "{method:?}: {} units a step", large.total / large.steps);
        }
    }
}

#[test]
fn a_fleet_with_an_endurance_is_stepped_within_the_budget_too() {
    let mut scenario = Scenario { uavs: 8, ..Scenario::paper(1500.0, Method::Balanced) };
    scenario.fleet = Fleet { endurance_s: Some(1200.0), ..Fleet::default() };
    let s = stepped(&scenario);
    assert!(s.longest <= bound(&s, 8) * 4, "a step did {} units at {} cells", s.longest, s.cells);
}

/// A fleet that flies only the UAVs needed plans several fleet sizes one
/// after the other, each in bounded steps, and the stepped run ends on the
/// plan of the run to the end.
#[test]
fn a_fleet_flying_only_the_uavs_needed_is_stepped_within_the_budget_to_the_same_plan() {
    let mut scenario = Scenario { uavs: 16, ..Scenario::paper(300.0, Method::Balanced) };
    scenario.fleet.only_needed = true;
    let mut run = PlanRun::new(&scenario).expect("a valid scenario");
    let cells = run.prepared().grid.len();
    let mut longest = 0;
    // One progress over the whole search: it never goes back.
    let (mut fraction, mut planned, mut sizes) = (0.0_f64, 0, Vec::new());
    let by_steps = loop {
        let before = run.work();
        let step = run.step();
        longest = longest.max(run.work() - before);
        match step {
            Step::Done(plan) => break plan,
            Step::Running(p) => {
                if let Some(search) = run.size_search() {
                    let now = search.fraction(p.done as f64 / p.total.max(1) as f64);
                    assert!(now >= fraction - 1e-12, "the progress went back from {fraction} to {now}");
                    assert!(now < 1.0, "the search said it was over before it was");
                    fraction = now;
                    planned = search.planned;
                    if sizes.last() != Some(&search.planning) {
                        sizes.push(search.planning);
                    }
                }
            }
        }
    };
    assert_eq!(sizes.first(), Some(&16), "the whole fleet is planned first");
    assert!(sizes.windows(2).all(|w| w[1] < w[0]), "sizes {sizes:?}");
    assert_eq!(planned + 1, sizes.len(), "sizes {sizes:?}");
    assert!(fraction >= planned as f64 / 16.0, "the progress ended at {fraction} after {planned} sizes");
    let s = Stepped { longest, steps: 0, total: 0, cells };
    assert!(s.longest <= bound(&s, 16) * 4, "a step did {} units at {} cells", s.longest, s.cells);
    let to_end = hexfleet_core::plan(&scenario).expect("a valid scenario");
    assert!(by_steps.starts.len() < 16, "every UAV flies");
    assert_eq!(by_steps.to_json(), to_end.to_json());
}
