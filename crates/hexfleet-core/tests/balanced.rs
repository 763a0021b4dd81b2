//! The balanced assigner: every cell once, connected regions (without the
//! route search, which may split them), determinism, and its quality on the
//! paper's configurations.
#![allow(clippy::unwrap_used)] // tests

mod common;

use common::connected;
use hexfleet_core::{Grid, Method, Scenario, Tours, plan};

/// Every UAV flies cells; with `--tours paper` (no route search) each
/// region is connected; with `--tours best` the route search may let a tour
/// reach through a neighbour's region (the module docs say so).
#[test]
fn balanced_plans_are_complete_deterministic_and_connected_without_the_route_search() {
    for side in [200.0, 300.0, 450.0] {
        for uavs in [2, 4, 7] {
            for tours in [Tours::Best, Tours::Paper] {
                let scenario = Scenario { uavs, tours, ..Scenario::paper(side, Method::Balanced) };
                let p = plan(&scenario).unwrap();
                assert!(p.check().is_ok());
                let grid = Grid::new(&scenario.grid_spec()).unwrap();
                for uav in 0..uavs {
                    let cells: Vec<u32> =
                        (0..grid.len() as u32).filter(|&c| p.owner[c as usize] == Some(uav as u16)).collect();
                    assert!(!cells.is_empty(), "{side} m, {uavs} UAVs, {tours:?}: UAV {uav} has no cell");
                    if tours == Tours::Paper {
                        assert!(connected(&grid, &cells), "{side} m, {uavs} UAVs: UAV {uav} not connected");
                    }
                }
                assert!(plan(&scenario).unwrap().to_json() == p.to_json(), "not deterministic");
            }
        }
    }
}

#[test]
fn balanced_meets_its_targets_on_the_paper_configurations() {
    println!("side  J(cells)  J(dist)  eff    longest  (cluster longest)");
    for side in [200.0, 250.0, 300.0, 350.0, 400.0] {
        let b = plan(&Scenario::paper(side, Method::Balanced)).unwrap().metrics;
        let c = plan(&Scenario::paper(side, Method::Cluster)).unwrap().metrics;
        println!(
            "{side:>4}  {:.4}    {:.4}   {:.3}  {:>7.1}  ({:.1})",
            b.jain_cells, b.jain_distance, b.efficiency, b.max_distance_m, c.max_distance_m
        );
        // The targets: fair on cells and distance, no longer than
        // cluster formation's longest tour, within 5% of the lattice bound.
        assert!(b.jain_cells >= 0.99, "{side}: Jain(cells) {}", b.jain_cells);
        assert!(b.jain_distance >= 0.995, "{side}: Jain(distance) {}", b.jain_distance);
        assert!(b.max_distance_m <= c.max_distance_m + 1e-9, "{side}: longest tour");
        assert!(b.efficiency >= 0.95, "{side}: efficiency {}", b.efficiency);
    }
}

#[test]
fn start_cells_stay_with_their_uav() {
    // Areas and fleets where the balancing moves reach the start cells (the
    // first version gave some of them away).
    let mut checked = 0;
    for side in [200.0, 250.0, 300.0, 400.0, 600.0] {
        for uavs in [2, 3, 4, 5, 6, 8, 12] {
            for layout in hexfleet_core::Layout::ALL {
                let scenario = Scenario { uavs, layout, ..Scenario::paper(side, Method::Balanced) };
                let p = plan(&scenario).unwrap();
                for (uav, &start) in p.starts.iter().enumerate() {
                    assert_eq!(
                        p.owner[start as usize],
                        Some(uav as u16),
                        "{side} m, {uavs} UAVs, {layout:?}: start {start} of UAV {uav} given away"
                    );
                }
                checked += 1;
            }
        }
    }
    assert_eq!(checked, 70);
}
