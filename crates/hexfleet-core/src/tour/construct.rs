//! Tour construction: nearest neighbour from the sink.

use glam::DVec2;

use crate::spatial::BucketGrid;

/// Nearest-neighbour tour over `points`, starting at point 0.
///
/// Ties go to the lowest index. With a bucket grid each step looks only at
/// nearby buckets, widening while nothing is left there: near-linear on
/// lattice points, O(n²) at worst.
pub fn nearest_neighbour(points: &[DVec2], bucket_m: f64) -> Vec<u32> {
    let mut order = Vec::with_capacity(points.len());
    if points.is_empty() {
        return order;
    }
    let mut buckets = BucketGrid::new(points, bucket_m);
    let mut current = 0u32;
    buckets.remove(current, points[0]);
    order.push(current);
    while order.len() < points.len() {
        let Some(next) = buckets.nearest(points, points[current as usize]) else {
            break;
        };
        buckets.remove(next, points[next as usize]);
        order.push(next);
        current = next;
    }
    order
}
