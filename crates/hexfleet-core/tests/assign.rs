//! Start cells, cluster formation and coalition formation.
#![allow(clippy::unwrap_used, clippy::float_cmp)] // tests compare exact results

mod common;

use std::sync::Arc;

use common::{assign, connected, paper_grid};
use hexfleet_core::starts::start_cells;
use hexfleet_core::step::Step;
use hexfleet_core::{Method, PlanError};

#[test]
fn four_uavs_start_at_the_papers_cells() {
    let grid = paper_grid(300.0);
    assert_eq!(start_cells(&grid, 46, 4).unwrap(), vec![37, 38, 54, 55]);
}

#[test]
fn starts_are_distinct_near_the_sink_and_spread() {
    let grid = paper_grid(1200.0);
    let sink = grid.default_sink();
    for uavs in 1..=64 {
        let starts = start_cells(&grid, sink, uavs).unwrap();
        assert_eq!(starts.len(), uavs);
        let mut dedup = starts.clone();
        dedup.dedup();
        assert_eq!(dedup.len(), uavs, "{uavs}: {starts:?}");
        assert!(!starts.contains(&sink));
        let sink_pos = grid.lattice_pos(sink);
        // All on ring k, the first ring of 6k cells that holds them.
        let needed = (uavs as u32).div_ceil(6);
        for &c in &starts {
            assert_eq!(grid.lattice_pos(c).hex_distance(sink_pos), needed, "{uavs} UAVs");
        }
    }
    // Three UAVs in ring one are spread around the sink, never side by side.
    let starts = start_cells(&grid, sink, 3).unwrap();
    for (i, &a) in starts.iter().enumerate() {
        for &b in &starts[i + 1..] {
            assert!(!grid.adjacent(a, b), "{starts:?}");
        }
    }
}

#[test]
fn no_uav_is_walled_in_by_the_others() {
    // 16 UAVs: with starts on two rings the inner ones kept a single cell.
    let grid = paper_grid(1000.0);
    let a = assign(&grid, Method::Cluster, 16);
    let counts = a.counts();
    let fair = (grid.len() - 1) / 16;
    assert!(counts.iter().all(|&c| c > fair / 2), "{counts:?}");
}

#[test]
fn start_cells_refuse_bad_fleets() {
    let grid = paper_grid(200.0);
    assert!(matches!(start_cells(&grid, 17, 0), Err(PlanError::InvalidUavCount { uavs: 0, .. })));
    assert!(matches!(start_cells(&grid, 17, 39), Err(PlanError::InvalidUavCount { uavs: 39, .. })));
    assert!(matches!(start_cells(&grid, 39, 4), Err(PlanError::NoSuchSink { sink: 39, last: 38 })));
    // A corner sink still finds starts (rings filled from the inside out).
    let corner = start_cells(&grid, 0, 10).unwrap();
    assert_eq!(corner.len(), 10);
    assert!(!corner.contains(&0));
}

#[test]
fn cluster_formation_gives_connected_balanced_clusters() {
    for side in [200.0, 250.0, 300.0, 350.0, 400.0] {
        let grid = paper_grid(side);
        for uavs in [1, 2, 4, 7] {
            let a = assign(&grid, Method::Cluster, uavs);
            assert_eq!(a.assigned(), grid.len() - 1);
            let counts = a.counts();
            let (min, max) = (counts.iter().min().unwrap(), counts.iter().max().unwrap());
            for cells in a.cells_by_uav() {
                assert!(connected(&grid, &cells), "{side} m, {uavs} UAVs: cluster not connected");
            }
            if uavs == 4 {
                // Every UAV picks once a round: counts differ by at most a couple of cells.
                assert!(max - min <= 3, "{side}: {counts:?}");
            }
        }
    }
}

#[test]
fn cluster_formation_picks_the_cell_farthest_from_the_others() {
    // First pick of UAV 0 (start 37) in the 300 m example, by brute force.
    let grid = paper_grid(300.0);
    let starts = start_cells(&grid, 46, 4).unwrap();
    let mut machine =
        Method::Cluster.assigner(Arc::clone(&grid), &hexfleet_core::depots::Depots::single(46, starts.len()), &starts);
    let before = machine.assignment().clone();
    let _ = machine.step();
    let after = machine.assignment();
    let picked: Vec<u32> = (0..grid.len() as u32)
        .filter(|&c| before.owner[c as usize].is_none() && after.owner[c as usize].is_some())
        .collect();
    assert_eq!(picked.len(), 1);
    let score = |c: u32| starts[1..].iter().map(|&s| grid.lattice_dist2(c, s)).min().unwrap();
    let candidates: Vec<u32> = grid.neighbours(37).filter(|&c| c != 46 && !starts.contains(&c)).collect();
    let best = candidates.iter().map(|&c| score(c)).max().unwrap();
    let expected = candidates.iter().copied().filter(|&c| score(c) == best).min().unwrap();
    assert_eq!(picked[0], expected);
    assert_eq!(after.owner[expected as usize], Some(0));
}

#[test]
fn coalition_formation_assigns_every_cell_and_reports_counters() {
    let expected_iterations = [4, 5, 6, 8, 9];
    for (side, paper_it) in [200.0, 250.0, 300.0, 350.0, 400.0].into_iter().zip(expected_iterations) {
        let grid = paper_grid(side);
        let a = assign(&grid, Method::Coalition, 4);
        assert_eq!(a.assigned(), grid.len() - 1, "{side}");
        // Every free cell switches at least once (out of its singleton).
        assert!(a.stats.switches >= grid.len() - 5, "{side}: {:?}", a.stats);
        // Iterations are of the paper's order (4-9); within a couple of rounds.
        assert!(a.stats.rounds.abs_diff(paper_it) <= 2, "{side}: {} rounds vs {paper_it}", a.stats.rounds);
        for (uav, &s) in a.starts.iter().enumerate() {
            assert_eq!(a.owner[s as usize], Some(uav as u16), "start cells never move");
        }
    }
}

#[test]
fn partial_assignments_grow_step_by_step() {
    for method in Method::ALL {
        let grid = paper_grid(250.0);
        let starts = start_cells(&grid, grid.default_sink(), 4).unwrap();
        let mut machine = method.assigner(
            Arc::clone(&grid),
            &hexfleet_core::depots::Depots::single(grid.default_sink(), starts.len()),
            &starts,
        );
        let mut last_done = 0;
        let mut steps = 0;
        loop {
            match machine.step() {
                Step::Running(p) => {
                    assert!(p.done >= last_done || method == Method::Coalition);
                    assert!(p.done <= p.total);
                    assert_eq!(p.done + 4, machine.assignment().assigned());
                    last_done = p.done;
                }
                Step::Done(a) => {
                    assert_eq!(&a, machine.assignment());
                    break;
                }
            }
            steps += 1;
            assert!(steps < 100_000);
        }
        assert!(steps > 10, "{method:?} should take many bounded steps, took {steps}");
        // Stepping a finished machine gives the same result again.
        let again = machine.step();
        assert!(matches!(again, Step::Done(ref a) if a == machine.assignment()));
    }
}

#[test]
fn one_row_area_reaches_cells_on_both_sides_of_the_sink() {
    // A single row of cells: the sink splits it; one UAV must still get every cell.
    let grid = Arc::new(
        hexfleet_core::Grid::new(&hexfleet_core::GridSpec {
            length_m: 300.0,
            width_m: 15.0,
            radius_m: 20.0,
            layout: hexfleet_core::Layout::Paper,
        })
        .unwrap(),
    );
    assert_eq!(grid.row_count(), 1);
    for method in Method::ALL {
        let a = assign(&grid, method, 1);
        assert_eq!(a.assigned(), grid.len() - 1, "{method:?}");
    }
}
