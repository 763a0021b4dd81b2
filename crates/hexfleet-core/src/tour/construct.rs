//! Tour construction: nearest neighbour from the sink.

use glam::DVec2;

use crate::spatial::BucketGrid;

/// Nearest-neighbour tour over `points`, starting at point 0.
///
/// Ties go to the lowest index. With a bucket grid each step looks only at
/// nearby buckets, widening while nothing is left there: near-linear on
/// lattice points, O(n²) at worst.
pub fn nearest_neighbour(points: &[DVec2], bucket_m: f64) -> Vec<u32> {
    nearest_neighbour_by(points, bucket_m, None)
}

/// Like [`nearest_neighbour`], nearest by the flown distance `flown(a, b)`
/// when given (never shorter than the straight one): where the straight
/// nearest point lies behind a no-fly zone, every remaining point within its
/// flown distance is compared by flown distance.
pub fn nearest_neighbour_by(points: &[DVec2], bucket_m: f64, flown: Option<&dyn Fn(u32, u32) -> f64>) -> Vec<u32> {
    let mut order = Vec::with_capacity(points.len());
    if points.is_empty() {
        return order;
    }
    let mut buckets = BucketGrid::new(points, bucket_m);
    let mut current = 0u32;
    buckets.remove(current, points[0]);
    order.push(current);
    while order.len() < points.len() {
        let Some(mut next) = buckets.nearest(points, points[current as usize]) else {
            break;
        };
        if let Some(flown) = flown {
            let here = points[current as usize];
            let straight = here.distance(points[next as usize]);
            let mut best = flown(current, next);
            if best > straight + 1e-9 {
                buckets.for_each_near(here, best, |c| {
                    if here.distance(points[c as usize]) < best {
                        let d = flown(current, c);
                        if d < best || (d <= best && c < next) {
                            best = d;
                            next = c;
                        }
                    }
                });
            }
        }
        buckets.remove(next, points[next as usize]);
        order.push(next);
        current = next;
    }
    order
}
