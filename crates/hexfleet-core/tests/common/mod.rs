//! Helpers shared by the integration tests.
#![allow(dead_code)]

use std::sync::Arc;

use hexfleet_core::Method;
use hexfleet_core::assign::Assignment;
use hexfleet_core::grid::{CellId, Grid, GridSpec, Layout};
use hexfleet_core::starts::start_cells;

/// The paper's square of `side_m` at r = 20 m.
pub fn paper_grid(side_m: f64) -> Arc<Grid> {
    Arc::new(Grid::new(&GridSpec { length_m: side_m, width_m: side_m, radius_m: 20.0, layout: Layout::Paper }).unwrap())
}

/// Runs `method` on `grid` with `uavs` UAVs around the default sink.
pub fn assign(grid: &Arc<Grid>, method: Method, uavs: usize) -> Assignment {
    let sink = grid.default_sink();
    let starts = start_cells(grid, sink, uavs).unwrap();
    method.assigner(Arc::clone(grid), &hexfleet_core::depots::Depots::single(sink, starts.len()), &starts).run_to_end()
}

/// Whether `cells` form one connected piece in the grid's adjacency.
pub fn connected(grid: &Grid, cells: &[CellId]) -> bool {
    let Some(&first) = cells.first() else { return true };
    let mut inside = vec![false; grid.len()];
    for &c in cells {
        inside[c as usize] = true;
    }
    let mut seen = vec![false; grid.len()];
    let mut stack = vec![first];
    seen[first as usize] = true;
    let mut count = 0;
    while let Some(c) = stack.pop() {
        count += 1;
        for nb in grid.neighbours(c) {
            if inside[nb as usize] && !seen[nb as usize] {
                seen[nb as usize] = true;
                stack.push(nb);
            }
        }
    }
    count == cells.len()
}
