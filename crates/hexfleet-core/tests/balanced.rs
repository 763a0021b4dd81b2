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

/// A fleet larger than the mission needs (16 UAVs for the paper's 84
/// cells): with `only_needed` fewer UAVs fly, for a longest tour no longer
/// than the whole fleet's and a shorter total; the plan file keeps the
/// fleet's size and says which UAVs fly, loads back, and the same inputs
/// give the same plan.
#[test]
fn a_fleet_flying_only_the_uavs_needed_keeps_the_longest_tour_and_shortens_the_total() {
    let whole = Scenario { uavs: 16, ..Scenario::paper(300.0, Method::Balanced) };
    let mut needed = whole.clone();
    needed.fleet.only_needed = true;
    let all = plan(&whole).unwrap();
    let few = plan(&needed).unwrap();
    let flying = few.starts.len();
    assert!(flying < 16, "every UAV flies");
    assert_eq!((few.tours.len(), few.sorties.len(), few.metrics.per_uav.len()), (flying, flying, flying));
    assert_eq!(few.scenario.uavs, 16, "the plan keeps the fleet's size");
    let tie = 1e-9 * all.metrics.max_distance_m;
    assert!(few.metrics.max_distance_m <= all.metrics.max_distance_m + tie, "longer longest tour");
    assert!(
        few.metrics.total_distance_m < all.metrics.total_distance_m - 1.0,
        "total {} vs {} with every UAV",
        few.metrics.total_distance_m,
        all.metrics.total_distance_m
    );
    // The chosen size plans as that many UAVs would.
    let same = plan(&whole.flying(flying)).unwrap();
    assert_eq!((same.owner, same.tours), (few.owner.clone(), few.tours.clone()));
    let text = few.to_json();
    assert_eq!(plan(&needed).unwrap().to_json(), text, "not deterministic");
    let loaded = hexfleet_core::Plan::from_json(&text).unwrap();
    assert_eq!(loaded.to_json(), text);
}

/// Only the balanced method with a uniform fleet flies only the UAVs
/// needed; a plan file whose UAVs flying do not fit its fleet is refused.
#[test]
fn only_the_uavs_needed_is_refused_where_it_does_not_apply() {
    let mut cluster = Scenario { uavs: 8, ..Scenario::paper(300.0, Method::Cluster) };
    cluster.fleet.only_needed = true;
    let error = plan(&cluster).unwrap_err().to_string();
    assert!(error.contains("only_needed") && error.contains("balanced"), "{error}");
    let mut mixed = Scenario { uavs: 2, ..Scenario::paper(300.0, Method::Balanced) };
    mixed.fleet.uavs = hexfleet_core::fleet::UavType::presets().into_iter().take(2).collect();
    mixed.fleet.only_needed = true;
    let error = plan(&mixed).unwrap_err().to_string();
    assert!(error.contains("uniform fleet"), "{error}");
    // A file that names more UAVs flying than its fleet has.
    let mut scenario = Scenario { uavs: 16, ..Scenario::paper(300.0, Method::Balanced) };
    scenario.fleet.only_needed = true;
    let mut p = plan(&scenario).unwrap();
    p.scenario.uavs = p.starts.len() - 1;
    let error = hexfleet_core::Plan::from_json(&p.to_json()).unwrap_err().to_string();
    assert!(error.contains("starts") && error.contains("fleet of"), "{error}");
    // An older schema has no such fleets.
    let old = plan(&scenario).unwrap().to_json().replacen("\"schema_version\": 11", "\"schema_version\": 4", 1);
    assert!(old.contains("\"schema_version\": 4"), "the version was not replaced");
    let error = hexfleet_core::Plan::from_json(&old).unwrap_err().to_string();
    assert!(error.contains("schema_version 5"), "{error}");
}
