//! Exact tours for a handful of points: Held–Karp dynamic programming.
//!
//! O(2ⁿ·n²) time and O(2ⁿ·n) memory, so only for `n ≤` [`MAX_POINTS`]; the
//! balanced method uses it for its small tours, where a local search can
//! still miss the optimum by a few percent.

use glam::DVec2;

/// Most points (the sink included) solved exactly.
pub const MAX_POINTS: usize = 12;

/// The optimal closed tour through `points`, starting at point 0, as an
/// order of indices; `None` when there are more than [`MAX_POINTS`] points.
/// Ties go to the first tour found (lowest indices first), so the result is
/// deterministic.
pub fn optimal_order(points: &[DVec2]) -> Option<Vec<u32>> {
    optimal_order_by(points.len(), |a, b| points[a].distance(points[b]))
}

/// Like [`optimal_order`] for `n` points whose distances `d(a, b)` are given
/// (flown distances around no-fly zones, say).
pub fn optimal_order_by(n: usize, d: impl Fn(usize, usize) -> f64) -> Option<Vec<u32>> {
    if n > MAX_POINTS {
        return None;
    }
    if n <= 3 {
        return Some((0..n as u32).collect());
    }
    let full = 1usize << (n - 1);
    // Cache the n² distances (flown ones cost more than a subtraction).
    let table: Vec<f64> = (0..n * n).map(|k| d(k / n, k % n)).collect();
    let d = |a: usize, b: usize| table[a * n + b];
    // cost[set][j]: shortest path from 0 through the points of `set` (bit k-1
    // stands for point k), ending at j; parent[set][j]: the point before j.
    let mut cost = vec![f64::INFINITY; full * n];
    let mut parent = vec![u8::MAX; full * n];
    for j in 1..n {
        cost[(1 << (j - 1)) * n + j] = d(0, j);
        parent[(1 << (j - 1)) * n + j] = 0;
    }
    for set in 1..full {
        for j in 1..n {
            let here = cost[set * n + j];
            if set & (1 << (j - 1)) == 0 || !here.is_finite() {
                continue;
            }
            for k in 1..n {
                if set & (1 << (k - 1)) != 0 {
                    continue;
                }
                let next = (set | (1 << (k - 1))) * n + k;
                let candidate = here + d(j, k);
                if candidate < cost[next] {
                    cost[next] = candidate;
                    parent[next] = j as u8;
                }
            }
        }
    }
    let last_set = full - 1;
    let mut last = 1;
    for j in 2..n {
        if cost[last_set * n + j] + d(j, 0) < cost[last_set * n + last] + d(last, 0) {
            last = j;
        }
    }
    let mut order = Vec::with_capacity(n);
    let (mut set, mut j) = (last_set, last);
    while j != 0 {
        order.push(j as u32);
        let p = parent[set * n + j] as usize;
        set &= !(1 << (j - 1));
        j = p;
    }
    order.push(0);
    order.reverse();
    Some(order)
}
