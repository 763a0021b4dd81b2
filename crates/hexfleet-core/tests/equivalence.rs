//! The near-linear assigners make exactly the choices of the straightforward
//! reference versions (same owners, same counters) on small inputs.
#![allow(clippy::unwrap_used)] // tests

use std::sync::Arc;

use hexfleet_core::assign::reference;
use hexfleet_core::assign::{Assigner, Assignment, Method};
use hexfleet_core::starts::start_cells;
use hexfleet_core::{Grid, GridSpec, Layout};
use proptest::prelude::*;

fn run(assigner: &mut dyn Assigner) -> Assignment {
    assigner.run_to_end()
}

fn both(spec: &GridSpec, uavs: usize, sink_seed: u32) -> Option<[(Assignment, Assignment); 2]> {
    let grid = Arc::new(Grid::new(spec).ok()?);
    let sink = sink_seed % grid.len() as u32;
    let starts = start_cells(&grid, sink, uavs).ok()?;
    let fast_cluster = run(&mut *Method::Cluster.assigner(Arc::clone(&grid), sink, &starts));
    let slow_cluster = run(&mut reference::cluster::ClusterFormation::new(Arc::clone(&grid), sink, &starts));
    let fast_coalition = run(&mut *Method::Coalition.assigner(Arc::clone(&grid), sink, &starts));
    let slow_coalition = run(&mut reference::coalition::CoalitionFormation::new(Arc::clone(&grid), sink, &starts));
    Some([(fast_cluster, slow_cluster), (fast_coalition, slow_coalition)])
}

#[test]
fn paper_configurations_match_the_reference() {
    for side in [200.0, 250.0, 300.0, 350.0, 400.0, 700.0] {
        for uavs in [1, 4, 9] {
            let spec = GridSpec { length_m: side, width_m: side, radius_m: 20.0, layout: Layout::Paper };
            let grid = Grid::new(&spec).unwrap();
            let [cluster, coalition] = both(&spec, uavs, grid.default_sink()).unwrap();
            assert_eq!(cluster.0, cluster.1, "cluster {side} m, {uavs} UAVs");
            assert_eq!(coalition.0, coalition.1, "coalition {side} m, {uavs} UAVs");
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn random_areas_match_the_reference(
        length_m in 30.0..500.0f64,
        width_m in 30.0..500.0f64,
        radius_m in 10.0..40.0f64,
        cover in any::<bool>(),
        uavs in 1usize..12,
        sink_seed in any::<u32>(),
    ) {
        let layout = if cover { Layout::Cover } else { Layout::Paper };
        let spec = GridSpec { length_m, width_m, radius_m, layout };
        if let Some([cluster, coalition]) = both(&spec, uavs, sink_seed) {
            prop_assert_eq!(&cluster.0, &cluster.1);
            prop_assert_eq!(&coalition.0, &coalition.1);
        }
    }
}
