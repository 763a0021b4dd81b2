//! Tours: 2-opt optimality, crossings, convex position and brute force.
#![allow(clippy::unwrap_used, clippy::float_cmp)] // tests compare exact results

mod common;

use std::f64::consts::TAU;

use common::{assign, paper_grid};
use glam::DVec2;
use hexfleet_core::tour::construct::nearest_neighbour;
use hexfleet_core::tour::exact::{MAX_POINTS, optimal_order};
use hexfleet_core::tour::two_opt::{MIN_GAIN_M, TwoOpt, best_exhaustive_gain, closed_length};
use hexfleet_core::tour::{optimise_tour, tour_length_m};
use hexfleet_core::{Method, Scenario, plan};

/// A deterministic pseudo-random sequence in [0, 1).
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self.0.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn two_opt(points: &[DVec2]) -> Vec<u32> {
    let order = nearest_neighbour(points, 1.0);
    let mut run = TwoOpt::new(points.to_vec(), order, 1.0);
    run.run();
    run.into_order()
}

/// Whether segments ab and cd cross properly (not at shared endpoints).
fn cross(a: DVec2, b: DVec2, c: DVec2, d: DVec2) -> bool {
    let orient = |p: DVec2, q: DVec2, r: DVec2| (q - p).perp_dot(r - p);
    let (o1, o2, o3, o4) = (orient(a, b, c), orient(a, b, d), orient(c, d, a), orient(c, d, b));
    o1 * o2 < -1e-9 && o3 * o4 < -1e-9
}

fn assert_no_crossing(points: &[DVec2], order: &[u32]) {
    let n = order.len();
    let p = |i: usize| points[order[i % n] as usize];
    for i in 0..n {
        for j in i + 2..n {
            if i == 0 && j == n - 1 {
                continue;
            }
            assert!(!cross(p(i), p(i + 1), p(j), p(j + 1)), "edges {i} and {j} cross");
        }
    }
}

#[test]
fn finished_tours_have_no_improving_move_and_no_crossing() {
    let mut rng = Lcg(7);
    for n in [5, 10, 40, 200, 600] {
        for _ in 0..3 {
            let points: Vec<DVec2> = (0..n).map(|_| DVec2::new(rng.next() * 100.0, rng.next() * 100.0)).collect();
            let order = two_opt(&points);
            let mut sorted = order.clone();
            sorted.sort_unstable();
            assert_eq!(sorted, (0..n as u32).collect::<Vec<_>>());
            assert!(best_exhaustive_gain(&points, &order) <= MIN_GAIN_M, "n = {n}");
            assert_no_crossing(&points, &order);
        }
    }
}

#[test]
fn lattice_tours_are_two_opt_optimal() {
    for method in Method::ALL {
        let grid = paper_grid(400.0);
        let a = assign(&grid, method, 4);
        for cells in a.cells_by_uav() {
            let tour = optimise_tour(&grid, a.depots.first(), &cells);
            let points: Vec<DVec2> = tour.iter().map(|&c| grid.centre(c)).collect();
            let order: Vec<u32> = (0..tour.len() as u32).collect();
            assert!(best_exhaustive_gain(&points, &order) <= MIN_GAIN_M);
            assert_no_crossing(&points, &order);
            assert!((closed_length(&points, &order) - tour_length_m(&grid, &tour)).abs() < 1e-9);
        }
    }
}

#[test]
fn points_in_convex_position_get_the_hull_order() {
    let mut rng = Lcg(11);
    for n in [6, 13, 50, 257] {
        // Points on a circle at random distinct angles: the optimum visits them by angle.
        let mut angles: Vec<f64> = (0..n).map(|_| rng.next() * TAU).collect();
        let points: Vec<DVec2> = angles.iter().map(|a| DVec2::new(a.cos(), a.sin()) * 50.0).collect();
        let order = two_opt(&points);
        let mut by_angle: Vec<u32> = (0..n as u32).collect();
        by_angle.sort_by(|&a, &b| angles[a as usize].total_cmp(&angles[b as usize]));
        angles.sort_by(f64::total_cmp);
        let hull = closed_length(&points, &by_angle);
        assert!((closed_length(&points, &order) - hull).abs() < 1e-6, "n = {n}");
        // Same cycle, in one direction or the other.
        let start = order.iter().position(|&p| p == by_angle[0]).unwrap();
        let forward = (0..n).all(|k| order[(start + k) % n] == by_angle[k]);
        let backward = (0..n).all(|k| order[(start + n - k) % n] == by_angle[k]);
        assert!(forward || backward, "n = {n}: not the hull order");
    }
}

/// Asserts that `order` visits each of the points `0..n` exactly once.
fn assert_permutation(order: &[u32], n: usize, what: &str) {
    let mut sorted = order.to_vec();
    sorted.sort_unstable();
    assert_eq!(sorted, (0..n as u32).collect::<Vec<_>>(), "{what}: not a permutation of the {n} points: {order:?}");
}

/// The optimal closed tour length by brute force over permutations of 1..n.
fn brute_force(points: &[DVec2]) -> f64 {
    fn permute(rest: &mut Vec<u32>, k: usize, points: &[DVec2], best: &mut f64) {
        if k == rest.len() {
            let mut order = vec![0];
            order.extend_from_slice(rest);
            *best = best.min(closed_length(points, &order));
            return;
        }
        for i in k..rest.len() {
            rest.swap(k, i);
            permute(rest, k + 1, points, best);
            rest.swap(k, i);
        }
    }
    let mut rest: Vec<u32> = (1..points.len() as u32).collect();
    let mut best = f64::INFINITY;
    permute(&mut rest, 0, points, &mut best);
    best
}

#[test]
fn two_opt_against_brute_force_on_small_instances() {
    let mut rng = Lcg(2016);
    let mut gaps = Vec::new();
    for trial in 0..300 {
        let n = 4 + trial % 6; // 4..=9 points (the sink and up to 8 cells)
        let points: Vec<DVec2> = (0..n).map(|_| DVec2::new(rng.next() * 100.0, rng.next() * 100.0)).collect();
        let optimum = brute_force(&points);
        let order = two_opt(&points);
        assert_permutation(&order, n, "2-opt");
        let found = closed_length(&points, &order);
        // A local search is never better than the optimum.
        assert!(found >= optimum - 1e-9);
        gaps.push(found / optimum - 1.0);
    }
    let mean = gaps.iter().sum::<f64>() / gaps.len() as f64;
    let worst = gaps.iter().copied().fold(0.0, f64::max);
    let optimal = gaps.iter().filter(|&&g| g < 1e-12).count();
    println!(
        "2-opt vs brute force, {} instances of 4-9 points: mean gap {:.3}%, worst {:.3}%, optimal in {optimal}",
        gaps.len(),
        100.0 * mean,
        100.0 * worst
    );
    // A sanity bound, not an optimality claim: 2-opt stays within a few percent on average.
    assert!(mean < 0.05, "mean gap {mean}");
}

#[test]
fn two_thousand_cell_tour_is_optimised() {
    // One UAV over a 2,000-cell area (a performance target lives in the benchmarks).
    let grid = std::sync::Arc::new(
        hexfleet_core::Grid::new(&hexfleet_core::GridSpec {
            length_m: 1560.0,
            width_m: 1560.0,
            radius_m: 20.0,
            layout: hexfleet_core::Layout::Paper,
        })
        .unwrap(),
    );
    assert!(grid.len() >= 2000, "{}", grid.len());
    let cells: Vec<u32> = (0..grid.len() as u32).filter(|&c| c != 0).collect();
    let tour = optimise_tour(&grid, 0, &cells);
    assert_eq!(tour.len(), grid.len());
    let length = tour_length_m(&grid, &tour);
    // Within 10% of the lattice lower bound n·d.
    assert!(length <= 1.10 * grid.len() as f64 * grid.spacing_m(), "{length}");
}

#[test]
fn or_opt_tours_against_brute_force() {
    let mut rng = Lcg(1958);
    let (mut gaps_2, mut gaps_or) = (Vec::new(), Vec::new());
    for trial in 0..200 {
        let n = 6 + trial % 5; // 6..=10 points
        let points: Vec<DVec2> = (0..n).map(|_| DVec2::new(rng.next() * 100.0, rng.next() * 100.0)).collect();
        let optimum = brute_force(&points);
        let start = nearest_neighbour(&points, 1.0);
        let mut plain = TwoOpt::new(points.clone(), start.clone(), 1.0);
        plain.run();
        let mut strong = TwoOpt::with_or_opt(points.clone(), start, 1.0);
        strong.run();
        // Every point is still visited once (a tour that dropped one could
        // beat the optimum, and the next check would not see it).
        assert_permutation(plain.order(), n, "2-opt");
        assert_permutation(strong.order(), n, "2-opt + Or-opt");
        let (l2, lo) = (closed_length(&points, plain.order()), closed_length(&points, strong.order()));
        // Never shorter than the optimum: checks the lengths and the local search.
        assert!(l2 >= optimum - 1e-9 && lo >= optimum - 1e-9, "trial {trial}");
        // Still a 2-opt local optimum.
        assert!(best_exhaustive_gain(&points, strong.order()) <= MIN_GAIN_M);
        gaps_2.push(l2 / optimum - 1.0);
        gaps_or.push(lo / optimum - 1.0);
    }
    let stats =
        |g: &[f64]| (100.0 * g.iter().sum::<f64>() / g.len() as f64, 100.0 * g.iter().copied().fold(0.0, f64::max));
    let ((m2, w2), (mo, wo)) = (stats(&gaps_2), stats(&gaps_or));
    println!(
        "brute-force gap over 200 instances of 6-10 points: 2-opt mean {m2:.3}% worst {w2:.3}%; 2-opt+Or-opt mean {mo:.3}% worst {wo:.3}%"
    );
    assert!(mo <= m2 + 1e-9, "Or-opt made tours worse on average");
}

/// The exact solver's order for `points`, checked to be a tour from point 0
/// through every point once.
fn exact(points: &[DVec2]) -> Vec<u32> {
    let order = optimal_order(points).unwrap();
    assert_permutation(&order, points.len(), "exact");
    assert_eq!(order[0], 0, "the exact tour must start at point 0");
    order
}

#[test]
fn the_exact_solver_matches_brute_force_and_visits_every_point() {
    let mut rng = Lcg(12);
    for n in 1..=10 {
        let instances = if n <= 8 { 25 } else { 4 };
        for k in 0..instances {
            let mut points: Vec<DVec2> = (0..n).map(|_| DVec2::new(rng.next() * 100.0, rng.next() * 100.0)).collect();
            if k % 5 == 4 && n >= 3 {
                // Degenerate input: repeated and collinear points.
                points[1] = points[0];
                points[2] = DVec2::new(points[0].x, 0.0);
            }
            let found = closed_length(&points, &exact(&points));
            let optimum = brute_force(&points);
            assert!((found - optimum).abs() < 1e-9, "n = {n}, instance {k}: {found} vs the optimum {optimum}");
        }
    }
    // Beyond brute force: never longer than the best local search finds.
    for n in 11..=MAX_POINTS {
        for _ in 0..3 {
            let points: Vec<DVec2> = (0..n).map(|_| DVec2::new(rng.next() * 100.0, rng.next() * 100.0)).collect();
            let found = closed_length(&points, &exact(&points));
            let mut strong = TwoOpt::with_or_opt(points.clone(), nearest_neighbour(&points, 1.0), 1.0);
            strong.run();
            assert!(found <= closed_length(&points, strong.order()) + 1e-9, "n = {n}");
        }
    }
    let too_many = vec![DVec2::ZERO; MAX_POINTS + 1];
    assert!(optimal_order(&too_many).is_none());
}

#[test]
fn kicked_tours_reach_the_exact_optimum_on_small_instances() {
    // Iterated local search alone (no exact solver behind it) on 150 random
    // instances of 8-12 points, against Held-Karp: every tour optimal.
    let mut rng = Lcg(2016);
    let mut plain_misses = 0;
    for trial in 0..150 {
        let n = 8 + trial % 5;
        let points: Vec<DVec2> = (0..n).map(|_| DVec2::new(rng.next() * 100.0, rng.next() * 100.0)).collect();
        let optimum = closed_length(&points, &exact(&points));
        let start = nearest_neighbour(&points, 1.0);
        let mut plain = TwoOpt::with_or_opt(points.clone(), start.clone(), 1.0);
        plain.run();
        let mut kicked = TwoOpt::with_or_opt(points.clone(), start, 1.0).with_kicks(trial as u64);
        kicked.run();
        assert_permutation(kicked.order(), n, "kicked");
        let found = closed_length(&points, kicked.order());
        assert!((found - optimum).abs() < 1e-7, "trial {trial}: {found} vs the optimum {optimum}");
        plain_misses += usize::from(closed_length(&points, plain.order()) > optimum + 1e-7);
    }
    // The local search alone misses the optimum on some (4 of them).
    assert!(plain_misses > 0, "{plain_misses}");
}

#[test]
fn best_tours_are_never_longer_than_the_papers_on_its_configurations() {
    use hexfleet_core::Tours;
    for side in [200.0, 250.0, 300.0, 350.0, 400.0] {
        for method in Method::ALL {
            let best = plan(&Scenario::paper(side, method)).unwrap();
            let paper = plan(&Scenario { tours: Tours::Paper, ..Scenario::paper(side, method) }).unwrap();
            if method == Method::Balanced {
                // Best tours add the route search, which may hand cells
                // over: the longest tour no longer, and no longer in total
                // unless the longest got shorter.
                let (b, p) = (&best.metrics, &paper.metrics);
                assert!(b.max_distance_m <= p.max_distance_m + 1e-9, "{side}: longest");
                assert!(
                    b.max_distance_m < p.max_distance_m - 1e-9 || b.total_distance_m <= p.total_distance_m + 1e-9,
                    "{side}: total"
                );
                continue;
            }
            assert_eq!(best.owner, paper.owner, "{side} {method:?}: the tours setting changed the assignment");
            for (uav, (b, p)) in best.metrics.per_uav.iter().zip(&paper.metrics.per_uav).enumerate() {
                assert!(b.distance_m <= p.distance_m + 1e-9, "{side} {method:?} UAV {uav}");
            }
            assert!(best.metrics.total_distance_m < paper.metrics.total_distance_m, "{side} {method:?}");
        }
    }
}
