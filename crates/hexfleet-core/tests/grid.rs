//! Tessellation: the paper's cell counts, adjacency, picking and coverage.
#![allow(clippy::unwrap_used, clippy::float_cmp)] // tests compare exact results

use glam::DVec2;
use hexfleet_core::PlanError;
use hexfleet_core::grid::{DEFAULT_MAX_CELLS, Grid, GridSpec, Layout};

fn spec(side_m: f64, layout: Layout) -> GridSpec {
    GridSpec { length_m: side_m, width_m: side_m, radius_m: 20.0, layout }
}

#[test]
fn paper_layout_reproduces_table_one_cell_counts() {
    let counts: Vec<usize> = [200.0, 250.0, 300.0, 350.0, 400.0]
        .iter()
        .map(|&side| Grid::new(&spec(side, Layout::Paper)).unwrap().len())
        .collect();
    assert_eq!(counts, vec![39, 63, 85, 120, 161]);
}

#[test]
fn sink_46_has_the_papers_off_row_neighbours() {
    let grid = Grid::new(&spec(300.0, Layout::Paper)).unwrap();
    assert_eq!(grid.default_sink(), 46);
    let mut neighbours: Vec<u32> = grid.neighbours(46).collect();
    neighbours.sort_unstable();
    assert_eq!(neighbours, vec![37, 38, 45, 47, 54, 55]);
    let row = grid.lattice_pos(46).row;
    let mut off_row: Vec<u32> = neighbours.into_iter().filter(|&c| grid.lattice_pos(c).row != row).collect();
    off_row.sort_unstable();
    assert_eq!(off_row, vec![37, 38, 54, 55]);
}

#[test]
fn adjacent_cells_are_spacing_apart_and_symmetric() {
    for layout in Layout::ALL {
        let grid = Grid::new(&spec(250.0, layout)).unwrap();
        for a in 0..grid.len() as u32 {
            for b in grid.neighbours(a) {
                assert!((grid.distance_m(a, b) - grid.spacing_m()).abs() < 1e-9);
                assert!(grid.neighbours(b).any(|x| x == a), "{a}-{b} not symmetric");
            }
            assert!(grid.neighbours(a).count() <= 6);
        }
    }
}

#[test]
fn locate_finds_each_centre_and_nothing_far_outside() {
    for layout in Layout::ALL {
        let grid = Grid::new(&spec(300.0, layout)).unwrap();
        for id in 0..grid.len() as u32 {
            assert_eq!(grid.locate(grid.centre(id)), Some(id));
            // A point just inside a corner of the hexagon belongs to it too.
            let corner = grid.hexagon(id)[0];
            let inside = grid.centre(id) + (corner - grid.centre(id)) * 0.95;
            assert_eq!(grid.locate(inside), Some(id));
        }
        assert_eq!(grid.locate(DVec2::new(-500.0, -500.0)), None);
        assert_eq!(grid.locate(DVec2::new(f64::NAN, 0.0)), None);
    }
}

#[test]
fn locate_agrees_with_nearest_centre() {
    let grid = Grid::new(&spec(200.0, Layout::Cover)).unwrap();
    let mut x = 0.123_f64;
    for _ in 0..5_000 {
        x = (x * 7919.0 + 0.377).fract();
        let y = (x * 104_729.0 + 0.113).fract();
        let p = DVec2::new(x * 200.0, y * 200.0);
        let nearest = grid.nearest(p);
        let located = grid.locate(p).expect("cover layout covers the area");
        let (dn, dl) = (grid.centre(nearest).distance(p), grid.centre(located).distance(p));
        assert!((dn - dl).abs() < 1e-9, "{p:?}: nearest {nearest} at {dn}, located {located} at {dl}");
    }
}

/// Samples the rectangle densely (edges and corners included) and checks
/// that every sample lies within r of some cell centre.
fn assert_covers(length_m: f64, width_m: f64, radius_m: f64) {
    let grid = Grid::new(&GridSpec { length_m, width_m, radius_m, layout: Layout::Cover }).unwrap();
    let steps = 120;
    for i in 0..=steps {
        for j in 0..=steps {
            let p = DVec2::new(length_m * f64::from(i) / f64::from(steps), width_m * f64::from(j) / f64::from(steps));
            let nearest = grid.nearest(p);
            let d = grid.centre(nearest).distance(p);
            assert!(d <= radius_m + 1e-9, "{length_m}x{width_m} r={radius_m}: {p:?} is {d} m from cell {nearest}");
        }
    }
}

#[test]
fn cover_layout_covers_every_point() {
    for (l, w, r) in
        [(300.0, 300.0, 20.0), (200.0, 50.0, 20.0), (10.0, 10.0, 20.0), (123.4, 456.7, 13.0), (1000.0, 30.0, 40.0)]
    {
        assert_covers(l, w, r);
    }
}

#[test]
fn cover_layout_needs_the_area_bound_and_at_least_the_paper_count() {
    for side in [200.0, 300.0, 400.0] {
        let paper = Grid::new(&spec(side, Layout::Paper)).unwrap().len();
        let cover = Grid::new(&spec(side, Layout::Cover)).unwrap().len();
        // Coverage needs at least area / hexagon area cells.
        let hex_area = 1.5 * 3f64.sqrt() * 400.0;
        assert!(cover as f64 >= side * side / hex_area);
        assert!(cover >= paper, "{side}: cover {cover} < paper {paper}");
    }
}

#[test]
fn absurd_inputs_are_refused_with_the_field_named() {
    let bad = [
        (GridSpec { radius_m: 0.0, ..spec(300.0, Layout::Paper) }, "radius_m"),
        (GridSpec { radius_m: -1.0, ..spec(300.0, Layout::Paper) }, "radius_m"),
        (GridSpec { length_m: f64::NAN, ..spec(300.0, Layout::Paper) }, "length_m"),
        (GridSpec { width_m: f64::INFINITY, ..spec(300.0, Layout::Paper) }, "width_m"),
    ];
    for (spec, field) in bad {
        let err = Grid::new(&spec).unwrap_err();
        assert!(err.to_string().contains(field), "{err}");
    }
    let huge = GridSpec { length_m: 1e6, width_m: 1e6, radius_m: 1.0, layout: Layout::Cover };
    assert!(matches!(Grid::new(&huge), Err(PlanError::TooManyCells { max_cells: DEFAULT_MAX_CELLS, .. })));
    let capped = Grid::with_max_cells(&spec(400.0, Layout::Paper), 100);
    assert!(matches!(capped, Err(PlanError::TooManyCells { max_cells: 100, .. })));
    let tiny = GridSpec { length_m: 1.0, width_m: 1.0, radius_m: 20.0, layout: Layout::Paper };
    assert!(matches!(Grid::new(&tiny), Err(PlanError::EmptyGrid { .. })));
}
