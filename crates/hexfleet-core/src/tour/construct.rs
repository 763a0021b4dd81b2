//! Tour construction: nearest neighbour from the sink.

use glam::DVec2;

use crate::spatial::{BucketGrid, NearScan};
use crate::step::{Meter, UNITS_QUERY};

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
    let mut run = NearestNeighbour::new(BucketGrid::new(points, bucket_m), points);
    let mut meter = Meter { done: 0, until: u64::MAX };
    run.extend(points, flown, &mut meter);
    run.into_order()
}

/// A nearest-neighbour construction that advances a few points at a time
/// (the same tour as [`nearest_neighbour_by`], however it is sliced).
#[derive(Debug, Clone)]
pub struct NearestNeighbour {
    buckets: BucketGrid,
    order: Vec<u32>,
    /// The search for the last point's successor, when it goes on over
    /// steps (late in the tour it opens many empty buckets).
    scan: Option<NearScan>,
}

impl NearestNeighbour {
    /// Starts at point 0 of `points`, all of them in `buckets`.
    pub fn new(mut buckets: BucketGrid, points: &[DVec2]) -> NearestNeighbour {
        let mut order = Vec::with_capacity(points.len());
        if let Some(&first) = points.first() {
            buckets.remove(0, first);
            order.push(0);
        }
        NearestNeighbour { buckets, order, scan: None }
    }

    /// Appends points until the meter's budget is spent or every point is
    /// placed ([`UNITS_QUERY`] units each, plus the buckets and points its
    /// search opened); returns whether the tour is complete.
    pub fn extend(&mut self, points: &[DVec2], flown: Option<&dyn Fn(u32, u32) -> f64>, meter: &mut Meter) -> bool {
        while self.order.len() < points.len() && !meter.spent() {
            let Some(&current) = self.order.last() else { break };
            // A placed point costs a query, plus the buckets and points the
            // search for its successor opened (late in the tour, many).
            let mut scan = self.scan.take().unwrap_or_else(|| {
                meter.add(UNITS_QUERY);
                NearScan::default()
            });
            let (work, over) = self.buckets.nearest_scan(points, points[current as usize], &mut scan, meter.left());
            meter.add(work);
            if !over {
                self.scan = Some(scan);
                continue;
            }
            let Some(mut next) = scan.nearest() else {
                // Nothing left to find (never with a grid holding the points).
                self.order.extend(self.missing(points.len()));
                break;
            };
            if let Some(flown) = flown {
                let here = points[current as usize];
                let straight = here.distance(points[next as usize]);
                let mut best = flown(current, next);
                if best > straight + 1e-9 {
                    let work = self.buckets.for_each_near(here, best, |c| {
                        if here.distance(points[c as usize]) < best {
                            let d = flown(current, c);
                            if d < best || (d <= best && c < next) {
                                best = d;
                                next = c;
                            }
                        }
                    });
                    meter.add(work);
                }
            }
            self.buckets.remove(next, points[next as usize]);
            self.order.push(next);
        }
        self.order.len() >= points.len()
    }

    /// Points not yet in the order, ascending.
    fn missing(&self, count: usize) -> Vec<u32> {
        let mut placed = vec![false; count];
        self.order.iter().for_each(|&p| placed[p as usize] = true);
        (0..count as u32).filter(|&p| !placed[p as usize]).collect()
    }

    /// The points placed so far, in order.
    pub fn order(&self) -> &[u32] {
        &self.order
    }

    /// The finished order.
    pub fn into_order(self) -> Vec<u32> {
        self.order
    }
}
