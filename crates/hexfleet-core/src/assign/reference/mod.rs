//! Straightforward versions of the paper's assigners: the oracles that the
//! indexed [`super::cluster`] and [`super::coalition`] are tested against
//! (coalition formation's is [`super::readings`], shipped for `hexfleet
//! paper --readings`)
//! (same inputs, same assignment, same counters). Built for the unit tests
//! only; not part of the crate's API.

pub mod cluster;

#[cfg(test)] // the whole module is test-only; this keeps the tests so if it ever is not
mod tests {
    //! The indexed assigners make exactly the choices of the
    //! straightforward reference versions (same owners, same counters) on
    //! small inputs.
    #![allow(clippy::unwrap_used)] // tests

    use std::sync::Arc;

    use proptest::prelude::*;

    use crate::assign::readings::{self, Reading};
    use crate::assign::{Assigner, Assignment, Method};
    use crate::error::PlanError;
    use crate::grid::{Grid, GridSpec, Layout};
    use crate::starts::start_cells;

    fn run(assigner: &mut dyn Assigner) -> Assignment {
        assigner.run_to_end()
    }

    /// (fast, reference) runs of cluster and of coalition formation on one
    /// setup; `Err` when the setup itself is refused (no grid, too many UAVs).
    fn both(spec: &GridSpec, uavs: usize, sink_seed: u32) -> Result<[(Assignment, Assignment); 3], PlanError> {
        let grid = Arc::new(Grid::new(spec)?);
        let sink = sink_seed % grid.len() as u32;
        let starts = start_cells(&grid, sink, uavs)?;
        let fast_cluster = run(&mut *Method::Cluster.assigner(
            Arc::clone(&grid),
            &crate::depots::Depots::single(sink, starts.len()),
            &starts,
        ));
        let slow_cluster = run(&mut super::cluster::ClusterFormation::new(
            Arc::clone(&grid),
            &crate::depots::Depots::single(sink, starts.len()),
            &starts,
        ));
        let fast_coalition = run(&mut *Method::CoalitionAll.assigner(
            Arc::clone(&grid),
            &crate::depots::Depots::single(sink, starts.len()),
            &starts,
        ));
        let slow_coalition = run(&mut readings::CoalitionFormation::new(
            Arc::clone(&grid),
            &crate::depots::Depots::single(sink, starts.len()),
            &starts,
        ));
        let fast_singletons = run(&mut *Method::Coalition.assigner(
            Arc::clone(&grid),
            &crate::depots::Depots::single(sink, starts.len()),
            &starts,
        ));
        let slow_singletons = run(&mut readings::CoalitionFormation::with_reading(
            Arc::clone(&grid),
            &crate::depots::Depots::single(sink, starts.len()),
            &starts,
            Reading::COALITION,
        ));
        Ok([(fast_cluster, slow_cluster), (fast_coalition, slow_coalition), (fast_singletons, slow_singletons)])
    }

    #[test]
    fn paper_configurations_match_the_reference() {
        for side in [200.0, 250.0, 300.0, 350.0, 400.0, 700.0] {
            for uavs in [1, 4, 9] {
                let spec = GridSpec { length_m: side, width_m: side, radius_m: 20.0, layout: Layout::Paper };
                let grid = Grid::new(&spec).unwrap();
                let [cluster, coalition, singletons] = both(&spec, uavs, grid.default_sink()).unwrap();
                assert_eq!(cluster.0, cluster.1, "cluster {side} m, {uavs} UAVs");
                assert_eq!(coalition.0, coalition.1, "coalition-all {side} m, {uavs} UAVs");
                assert_eq!(singletons.0, singletons.1, "coalition {side} m, {uavs} UAVs");
            }
        }
    }

    #[test]
    fn a_one_row_area_widens_the_reach_alike() {
        // One row of cells: the grid minus an inner sink falls apart, so both
        // assigners must widen their reach (via the sink) to finish.
        let spec = GridSpec { length_m: 400.0, width_m: 10.0, radius_m: 20.0, layout: Layout::Paper };
        let grid = Grid::new(&spec).unwrap();
        assert_eq!(grid.row_count(), 1);
        for uavs in [1, 2, 3] {
            let [cluster, coalition, singletons] = both(&spec, uavs, grid.default_sink()).unwrap();
            assert_eq!(cluster.0, cluster.1, "cluster, {uavs} UAVs");
            assert_eq!(coalition.0, coalition.1, "coalition-all, {uavs} UAVs");
            assert_eq!(singletons.0, singletons.1, "coalition, {uavs} UAVs");
            for (fast, _) in [&cluster, &coalition, &singletons] {
                assert_eq!(fast.assigned(), grid.len() - 1, "{uavs} UAVs: cells left unassigned");
            }
        }
    }

    proptest! {
        // 64 cases that really compare: a setup the core refuses must be
        // refused for an expected reason, and is then rejected, not counted as
        // a pass. About one setup in ten is refused; more rejections than
        // comparisons fail the run.
        #![proptest_config(ProptestConfig {
            cases: 64,
            max_global_rejects: 64,
            failure_persistence: None,
            ..ProptestConfig::default()
        })]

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
            match both(&spec, uavs, sink_seed) {
                Ok([cluster, coalition, singletons]) => {
                    prop_assert_eq!(&cluster.0, &cluster.1);
                    prop_assert_eq!(&coalition.0, &coalition.1);
                    prop_assert_eq!(&singletons.0, &singletons.1);
                }
                Err(err) => {
                    prop_assert!(
                        matches!(err, PlanError::InvalidUavCount { .. } | PlanError::EmptyGrid { .. }),
                        "unexpected setup failure: {}", err
                    );
                    prop_assume!(false, "setup refused: {}", err);
                }
            }
        }
    }
}
