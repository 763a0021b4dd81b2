//! Property tests over random areas, radii, fleets and sinks.
#![allow(clippy::unwrap_used, clippy::float_cmp)] // tests compare exact results

use glam::DVec2;
use hexfleet_core::run::PlanRun;
use hexfleet_core::step::{Step, StepMachine};
use hexfleet_core::tour::construct::nearest_neighbour;
use hexfleet_core::tour::tour_length_m;
use hexfleet_core::tour::two_opt::{TwoOpt, closed_length};
use hexfleet_core::{Layout, Method, Plan, PlanError, Scenario, plan};
use proptest::prelude::*;

/// A random scenario of any method (`Method::ALL`): areas of 40 m to 420 m a
/// side at r = 8 m to 40 m, up to a few hundred cells. 256 cases of each
/// property run in about a second in the debug build.
fn scenario() -> impl Strategy<Value = Scenario> {
    (
        prop::sample::select(Method::ALL.to_vec()),
        40.0..420.0f64,
        40.0..420.0f64,
        8.0..40.0f64,
        any::<bool>(),
        1usize..9,
        any::<u32>(),
    )
        .prop_map(|(method, length_m, width_m, radius_m, cover, uavs, sink_seed)| {
            let layout = if cover { Layout::Cover } else { Layout::Paper };
            let mut s =
                Scenario { length_m, width_m, radius_m, layout, uavs, sink: None, method, ..Scenario::default() };
            if let Ok(prepared) = s.prepare() {
                s.sink = Some(sink_seed % prepared.grid.len() as u32);
            }
            s
        })
}

/// Runs `s` the way the app does: `StepMachine::step` on a [`PlanRun`] until
/// it reports `Step::Done` (never `run_to_end`, which `plan` uses).
fn stepped_plan(s: &Scenario) -> Result<Plan, PlanError> {
    let mut run = PlanRun::new(s)?;
    for _ in 0..10_000_000u32 {
        match run.step() {
            Step::Done(plan) => {
                // A finished run keeps answering the same plan.
                assert_eq!(run.step(), Step::Done(plan.clone()));
                return Ok(std::sync::Arc::unwrap_or_clone(plan));
            }
            Step::Running(progress) => assert!(progress.done <= progress.total, "{progress:?}"),
        }
    }
    panic!("the stepped run did not finish in 10,000,000 steps");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn every_cell_is_assigned_once_and_toured(s in scenario()) {
        let prepared = match s.prepare() {
            Ok(prepared) => prepared,
            Err(err) => {
                // Too few cells for the fleet: refused with an error, never a panic.
                prop_assert!(matches!(err, PlanError::InvalidUavCount { .. } | PlanError::EmptyGrid { .. }), "{}", err);
                return Ok(());
            }
        };
        let p = plan(&s).unwrap();
        let grid = &prepared.grid;
        prop_assert_eq!(p.owner.len(), grid.len());
        let mut visits = vec![0u32; grid.len()];
        for (uav, tour) in p.tours.iter().enumerate() {
            prop_assert_eq!(tour[0], p.sink);
            for &c in &tour[1..] {
                visits[c as usize] += 1;
                prop_assert_eq!(p.owner[c as usize], Some(uav as u16));
            }
            // Each tour is exactly its UAV's cells plus the sink.
            prop_assert_eq!(tour.len() - 1, p.owner.iter().filter(|o| **o == Some(uav as u16)).count());
            // Reported lengths equal recomputed ones.
            prop_assert!((p.metrics.per_uav[uav].distance_m - tour_length_m(grid, tour)).abs() < 1e-9);
        }
        // Every UAV owns its start cell.
        for (uav, &start) in p.starts.iter().enumerate() {
            prop_assert_eq!(p.owner[start as usize], Some(uav as u16), "start of UAV {}", uav);
        }
        for (c, &v) in visits.iter().enumerate() {
            prop_assert_eq!(v, u32::from(c as u32 != p.sink), "cell {}", c);
        }
        prop_assert!(p.check().is_ok());
        // Determinism: the same scenario gives the same bytes.
        prop_assert_eq!(plan(&s).unwrap().to_json(), p.to_json());
        let total = p.metrics.total_distance_m;
        prop_assert!(p.metrics.lower_bound_m <= total + 1e-6);
        prop_assert!(p.metrics.longest_lower_bound_m <= p.metrics.max_distance_m + 1e-6);
        prop_assert!(p.metrics.makespan_lower_bound_s <= p.metrics.makespan_s + 1e-6);
    }

    #[test]
    fn two_opt_never_lengthens_a_tour(coords in prop::collection::vec((0.0..500.0f64, 0.0..500.0f64), 1..120), shuffle in any::<u64>()) {
        let points: Vec<DVec2> = coords.iter().map(|&(x, y)| DVec2::new(x, y)).collect();
        // Start from an arbitrary permutation and from nearest neighbour.
        let mut order: Vec<u32> = (0..points.len() as u32).collect();
        let mut state = shuffle | 1;
        for i in (1..order.len()).rev() {
            state ^= state << 13; state ^= state >> 7; state ^= state << 17;
            order.swap(i, (state % (i as u64 + 1)) as usize);
        }
        for start in [order, nearest_neighbour(&points, 10.0)] {
            let before = closed_length(&points, &start);
            let mut run = TwoOpt::new(points.clone(), start, 10.0);
            let mut last = before;
            while !run.step(7) {
                let now = closed_length(&points, run.order());
                prop_assert!(now <= last + 1e-9);
                last = now;
            }
            prop_assert!(closed_length(&points, run.order()) <= before + 1e-9);
        }
    }

    #[test]
    fn step_runs_equal_whole_runs(s in scenario()) {
        let whole = plan(&s);
        let stepped = stepped_plan(&s);
        match (stepped, whole) {
            // Same owners, tours, metrics and counters: the same bytes.
            (Ok(stepped), Ok(whole)) => {
                // Owners, tours and metrics first (short messages), then every byte.
                prop_assert_eq!(&stepped.owner, &whole.owner, "{:?}: owners differ", s.method);
                prop_assert_eq!(&stepped.tours, &whole.tours, "{:?}: tours differ", s.method);
                prop_assert_eq!(&stepped.metrics, &whole.metrics, "{:?}: metrics differ", s.method);
                prop_assert!(stepped.to_json() == whole.to_json(), "{:?}: the JSON differs", s.method);
            }
            (Err(a), Err(b)) => prop_assert_eq!(a, b),
            (a, b) => prop_assert!(false, "stepped {:?} but whole {:?}", a.map(|_| ()), b.map(|_| ())),
        }
    }
}
