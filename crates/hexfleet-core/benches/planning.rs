//! Criterion benchmarks: both assigners and the tours on the paper's five
//! configurations and on a 10,000-cell area.
//!
//! Targets at 161 cells (400 m × 400 m): cluster formation < 1 ms, coalition
//! formation < 5 ms, all tours < 5 ms. The `scale` group runs every method on
//! 1k, 10k and 100k cells with 4 and 16 UAVs (assignment, then tours).

use std::hint::black_box;
use std::sync::Arc;
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use hexfleet_core::scenario::Prepared;
use hexfleet_core::step::StepMachine;
use hexfleet_core::tour::TourPlanner;
use hexfleet_core::{Method, Scenario};

/// Side of a square holding about 10,000 paper-layout cells at r = 20 m.
const SIDE_10K_M: f64 = 3225.0;

fn prepared(side_m: f64) -> Prepared {
    Scenario::paper(side_m, Method::Cluster).prepare().expect("valid benchmark scenario")
}

fn bench_config(c: &mut Criterion, group_name: &str, sides: &[f64], samples: usize) {
    let mut group = c.benchmark_group(group_name);
    group.sample_size(samples);
    group.warm_up_time(Duration::from_millis(500));
    for &side in sides {
        let p = prepared(side);
        let label = format!("{side}m/{}cells", p.grid.len());
        for method in Method::ALL {
            group.bench_with_input(BenchmarkId::new(method.name(), &label), &p, |b, p| {
                b.iter(|| method.assigner(Arc::clone(&p.grid), &p.depots, &p.starts).run_to_end());
            });
        }
        let assignment = Method::Cluster.assigner(Arc::clone(&p.grid), &p.depots, &p.starts).run_to_end();
        let cells = assignment.cells_by_uav();
        group.bench_with_input(BenchmarkId::new("tours", &label), &cells, |b, cells| {
            b.iter(|| {
                TourPlanner::new(Arc::clone(&p.grid), p.depots.homes().to_vec(), black_box(cells.clone())).run_to_end()
            });
        });
    }
    group.finish();
}

fn paper_configs(c: &mut Criterion) {
    bench_config(c, "paper", &[200.0, 250.0, 300.0, 350.0, 400.0], 50);
}

fn ten_thousand_cells(c: &mut Criterion) {
    bench_config(c, "10k", &[SIDE_10K_M], 10);
}

/// Area of one paper-layout cell at r = 20 m: d × 1.5 r.
const CELL_AREA_M2: f64 = 34.641_016_151_377_55 * 30.0;

fn scale(c: &mut Criterion) {
    let mut group = c.benchmark_group("scale");
    group.sample_size(10);
    group.warm_up_time(Duration::from_millis(200));
    for cells in [1_000usize, 10_000, 100_000] {
        let side = (cells as f64 * CELL_AREA_M2).sqrt().round();
        for uavs in [4, 16] {
            for method in Method::ALL {
                let scenario = Scenario { uavs, ..Scenario::paper(side, method) };
                let p = scenario.prepare().expect("valid benchmark scenario");
                let label = format!("{cells}cells/{uavs}uavs");
                group.bench_with_input(BenchmarkId::new(format!("{}_assign", method.name()), &label), &p, |b, p| {
                    b.iter(|| method.assigner(Arc::clone(&p.grid), &p.depots, &p.starts).run_to_end());
                });
                let assignment = method.assigner(Arc::clone(&p.grid), &p.depots, &p.starts).run_to_end();
                group.bench_with_input(
                    BenchmarkId::new(format!("{}_tours", method.name()), &label),
                    &assignment,
                    |b, a| {
                        b.iter(|| hexfleet_core::run::tour_planner(&scenario, &p, a).finish());
                    },
                );
            }
        }
    }
    group.finish();
}

criterion_group!(benches, paper_configs, ten_thousand_cells, scale);
criterion_main!(benches);
