//! Flying around no-fly zones: the shortest leg between two points that never
//! enters a zone's interior.
//!
//! A shortest obstacle-avoiding path bends only at zone vertices that are
//! convex towards free space ("bends"), and each of its segments is tangent
//! to the zone at the bends it touches. So the [`Router`] keeps a reduced
//! visibility graph: bends joined by free, doubly tangent segments, with the
//! shortest distance (and first hop) between every pair of bends precomputed
//! by Dijkstra from each bend. A leg `p → q` is straight when the segment is
//! free; otherwise it is `p → bend i ⇝ bend j → q` for the best pair of bends
//! tangent to and visible from `p` and `q`.
//!
//! Zone edges are held in an R-tree (`rstar`), and a segment query descends
//! only into boxes the segment meets, so a free-segment test costs
//! O(log edges + edges near the segment) whatever the number of zones.
//! Building costs O(bends² · segment test) plus O(bends · graph · log); the
//! graph is capped at [`MAX_BENDS`] bends.

use std::cmp::Ordering;
use std::collections::BinaryHeap;

use geo::{BoundingRect, Contains, Point, Polygon};
use glam::DVec2;
use rstar::{AABB, PointDistance, RTree, RTreeObject, SelectionFunction};

use super::AreaError;

/// Most bend vertices (convex zone corners) the router accepts.
pub const MAX_BENDS: usize = 3000;

/// Distances below this many metres count as touching.
const EPS_M: f64 = 1e-6;

/// One edge of a zone ring.
#[derive(Debug, Clone, Copy)]
struct Edge {
    a: DVec2,
    b: DVec2,
}

impl RTreeObject for Edge {
    type Envelope = AABB<[f64; 2]>;

    fn envelope(&self) -> Self::Envelope {
        AABB::from_corners(self.a.min(self.b).to_array(), self.a.max(self.b).to_array())
    }
}

impl PointDistance for Edge {
    fn distance_2(&self, point: &[f64; 2]) -> f64 {
        segment_distance2(self.a, self.b, DVec2::from_array(*point))
    }
}

/// Selects the edges whose boxes the segment `a → b` meets.
struct AlongSegment {
    a: DVec2,
    b: DVec2,
}

impl AlongSegment {
    fn meets(&self, envelope: &AABB<[f64; 2]>) -> bool {
        let (lo, hi) = (DVec2::from_array(envelope.lower()), DVec2::from_array(envelope.upper()));
        // Slab test of the segment against the box (widened by EPS_M).
        let (lo, hi) = (lo - EPS_M, hi + EPS_M);
        let d = self.b - self.a;
        let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
        for axis in 0..2 {
            let (start, delta, min, max) = (self.a[axis], d[axis], lo[axis], hi[axis]);
            if delta.abs() < f64::MIN_POSITIVE {
                if start < min || start > max {
                    return false;
                }
                continue;
            }
            let (mut ta, mut tb) = ((min - start) / delta, (max - start) / delta);
            if ta > tb {
                std::mem::swap(&mut ta, &mut tb);
            }
            t0 = t0.max(ta);
            t1 = t1.min(tb);
            if t0 > t1 {
                return false;
            }
        }
        true
    }
}

impl SelectionFunction<Edge> for AlongSegment {
    fn should_unpack_parent(&self, envelope: &AABB<[f64; 2]>) -> bool {
        self.meets(envelope)
    }

    fn should_unpack_leaf(&self, leaf: &Edge) -> bool {
        self.meets(&leaf.envelope())
    }
}

/// A convex zone corner where shortest legs may bend, with its ring neighbours.
#[derive(Debug, Clone, Copy)]
struct Bend {
    p: DVec2,
    prev: DVec2,
    next: DVec2,
}

/// Shortest legs around a set of disjoint no-fly zones (local metres).
#[derive(Debug, Clone)]
pub struct Router {
    zones: Vec<Polygon<f64>>,
    boxes: Vec<(DVec2, DVec2)>,
    edges: RTree<Edge>,
    bends: Vec<Bend>,
    /// Shortest distance between bends `i` and `j` at `i · n + j`.
    dist: Vec<f64>,
    /// The bend after `i` on the shortest path from `i` to `j`.
    via: Vec<u32>,
}

impl PartialEq for Router {
    fn eq(&self, other: &Router) -> bool {
        self.zones == other.zones
    }
}

fn cross(u: DVec2, v: DVec2) -> f64 {
    u.x * v.y - u.y * v.x
}

fn segment_distance2(a: DVec2, b: DVec2, p: DVec2) -> f64 {
    let d = b - a;
    let len2 = d.length_squared();
    let t = if len2 > 0.0 { ((p - a).dot(d) / len2).clamp(0.0, 1.0) } else { 0.0 };
    (a + d * t).distance_squared(p)
}

/// Parameters `t` along `a → b` where it meets segment `c → d`: where
/// they cross, and where an end of `c → d` lies on `a → b` (within the
/// touching tolerance, so nearly collinear edges split the segment too).
fn meeting_params(a: DVec2, b: DVec2, c: DVec2, d: DVec2, out: &mut Vec<f64>) {
    let r = b - a;
    let len2 = r.length_squared();
    if len2 == 0.0 {
        return;
    }
    for e in [c, d] {
        if segment_distance2(a, b, e) <= EPS_M * EPS_M {
            out.push(((e - a).dot(r) / len2).clamp(0.0, 1.0));
        }
    }
    let s = d - c;
    let denom = cross(r, s);
    if denom.abs() <= 1e-12 * r.length() * s.length() {
        return; // parallel: only the ends found above
    }
    let qp = c - a;
    let t = cross(qp, s) / denom;
    let u = cross(qp, r) / denom;
    if (0.0..=1.0).contains(&t) && (0.0..=1.0).contains(&u) {
        out.push(t);
    }
}

#[derive(PartialEq)]
struct Queued(f64, u32);

impl Eq for Queued {}

impl PartialOrd for Queued {
    fn partial_cmp(&self, other: &Queued) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Queued {
    fn cmp(&self, other: &Queued) -> Ordering {
        // A min-heap on distance, then on the lowest bend.
        other.0.total_cmp(&self.0).then_with(|| other.1.cmp(&self.1))
    }
}

impl Router {
    /// Prepares the legs around `zones` (disjoint polygons, local metres,
    /// exterior counter-clockwise, holes clockwise).
    pub fn new(zones: Vec<Polygon<f64>>) -> Result<Router, AreaError> {
        let mut edges = Vec::new();
        let mut bends = Vec::new();
        let mut boxes = Vec::new();
        for zone in &zones {
            let (lo, hi) = zone.bounding_rect().map_or((DVec2::ZERO, DVec2::ZERO), |r| {
                (DVec2::new(r.min().x, r.min().y), DVec2::new(r.max().x, r.max().y))
            });
            boxes.push((lo, hi));
            for ring in std::iter::once(zone.exterior()).chain(zone.interiors()) {
                let pts: Vec<DVec2> = ring.coords().map(|c| DVec2::new(c.x, c.y)).collect();
                let n = pts.len().saturating_sub(1); // closed ring: last = first
                for k in 0..n {
                    edges.push(Edge { a: pts[k], b: pts[k + 1] });
                    let prev = pts[(k + n - 1) % n];
                    let next = pts[k + 1];
                    // The zone lies to the left: a left turn is a convex corner.
                    if cross(pts[k] - prev, next - pts[k]) > 0.0 {
                        bends.push(Bend { p: pts[k], prev, next });
                    }
                }
            }
        }
        if bends.len() > MAX_BENDS {
            return Err(AreaError::Ring {
                place: "the no-fly zones".into(),
                reason: format!(
                    "have {} convex corners, more than the {MAX_BENDS} the router supports; simplify them",
                    bends.len()
                ),
            });
        }
        let mut router =
            Router { zones, boxes, edges: RTree::bulk_load(edges), bends, dist: Vec::new(), via: Vec::new() };
        router.shortest_paths();
        Ok(router)
    }

    /// The zones legs fly around.
    pub fn zones(&self) -> &[Polygon<f64>] {
        &self.zones
    }

    /// Whether there is no zone at all.
    pub fn is_empty(&self) -> bool {
        self.zones.is_empty()
    }

    fn shortest_paths(&mut self) {
        let n = self.bends.len();
        let mut adjacent: Vec<Vec<(u32, f64)>> = vec![Vec::new(); n];
        for i in 0..n {
            for j in i + 1..n {
                let (a, b) = (self.bends[i].p, self.bends[j].p);
                if self.tangent(a, j) && self.tangent(b, i) && !self.blocked(a, b) {
                    let d = a.distance(b);
                    adjacent[i].push((j as u32, d));
                    adjacent[j].push((i as u32, d));
                }
            }
        }
        self.dist = vec![f64::INFINITY; n * n];
        self.via = vec![u32::MAX; n * n];
        let mut heap = BinaryHeap::new();
        for target in 0..n {
            // Dijkstra from `target`: the predecessor of `i` is `i`'s first hop towards `target`.
            let mut best = vec![f64::INFINITY; n];
            best[target] = 0.0;
            heap.push(Queued(0.0, target as u32));
            while let Some(Queued(d, i)) = heap.pop() {
                if d > best[i as usize] {
                    continue;
                }
                for &(j, w) in &adjacent[i as usize] {
                    let nd = d + w;
                    if nd < best[j as usize] {
                        best[j as usize] = nd;
                        self.via[j as usize * n + target] = i;
                        heap.push(Queued(nd, j));
                    }
                }
            }
            for (i, d) in best.into_iter().enumerate() {
                self.dist[i * n + target] = d;
            }
        }
    }

    /// Whether the line from `p` touches bend `i` tangentially (both ring
    /// neighbours on one side), so a shortest leg may bend there.
    fn tangent(&self, p: DVec2, i: usize) -> bool {
        let bend = &self.bends[i];
        let dir = bend.p - p;
        let len = dir.length();
        if len <= EPS_M {
            return true;
        }
        let side = |q: DVec2| {
            let c = cross(dir, q - p) / len;
            if c.abs() <= EPS_M { 0 } else { c.signum() as i32 }
        };
        side(bend.prev) * side(bend.next) >= 0
    }

    /// Whether `p` lies in the interior of a zone, farther than the touching
    /// tolerance from its boundary.
    pub fn inside(&self, p: DVec2) -> bool {
        let point = Point::new(p.x, p.y);
        let in_zone = self
            .zones
            .iter()
            .zip(&self.boxes)
            .any(|(zone, (lo, hi))| p.x > lo.x && p.x < hi.x && p.y > lo.y && p.y < hi.y && zone.contains(&point));
        in_zone && self.clearance(p) > EPS_M
    }

    /// Distance from `p` to the nearest zone edge (infinite without zones).
    pub fn clearance(&self, p: DVec2) -> f64 {
        self.edges.nearest_neighbor(p.to_array()).map_or(f64::INFINITY, |e| e.distance_2(&p.to_array()).sqrt())
    }

    /// The point of a zone boundary nearest to `p`.
    pub fn nearest_boundary_point(&self, p: DVec2) -> DVec2 {
        let Some(e) = self.edges.nearest_neighbor(p.to_array()) else { return p };
        let d = e.b - e.a;
        let len2 = d.length_squared();
        let t = if len2 > 0.0 { ((p - e.a).dot(d) / len2).clamp(0.0, 1.0) } else { 0.0 };
        e.a + d * t
    }

    /// A point just outside the zone nearest to `p` (a point inside it): on
    /// the zone's nearest edge, a millimetre out (farther where a corner
    /// needs it).
    pub fn just_outside(&self, p: DVec2) -> DVec2 {
        let Some(e) = self.edges.nearest_neighbor(p.to_array()) else { return p };
        let d = e.b - e.a;
        let len = d.length();
        if len == 0.0 {
            return e.a;
        }
        let t = ((p - e.a).dot(d) / (len * len)).clamp(0.0, 1.0);
        let q = e.a + d * t;
        // The zone lies to the left of its edges: outwards is to the right.
        let normal = DVec2::new(d.y, -d.x) / len;
        let towards_middle = e.a + d * (t + (0.5 - t).clamp(-0.01 / len, 0.01 / len));
        for step in [1e-3, 1e-2, 1e-1] {
            for candidate in [q + (q - p).normalize_or_zero() * step, q + normal * step, towards_middle + normal * step]
            {
                if !self.inside(candidate) && self.clearance(candidate) > 0.5 * step {
                    return candidate;
                }
            }
        }
        q
    }

    /// Whether the straight segment `a → b` enters the interior of a zone
    /// (the same answer both ways: the ends are put in a fixed order first).
    pub fn blocked(&self, a: DVec2, b: DVec2) -> bool {
        let (a, b, _) = ordered(a, b);
        let mut params = vec![0.0, 1.0];
        for e in self.edges.locate_with_selection_function(AlongSegment { a, b }) {
            meeting_params(a, b, e.a, e.b, &mut params);
        }
        if params.len() == 2 {
            return self.inside(a.midpoint(b));
        }
        params.sort_by(f64::total_cmp);
        let length = a.distance(b);
        params.windows(2).any(|w| (w[1] - w[0]) * length > EPS_M && self.inside(a.lerp(b, 0.5 * (w[0] + w[1]))))
    }

    /// The shortest blocked leg `p → q` as its length and its first and last
    /// bends, if one exists.
    ///
    /// Exact without testing every bend's visibility: for each bend `i`
    /// tangent from `p`, `|p − i| + |i − q|` is a lower bound of every leg
    /// through `i` first; bends are tried in the order of that bound, and
    /// within one, the last bends `j` tangent from `q` in the order of
    /// `|p − i| + D[i][j] + |j − q|`, testing visibility only until the bound
    /// reaches the best leg found. Typically a handful of segment tests and
    /// rows instead of one per bend.
    fn detour(&self, p: DVec2, q: DVec2) -> Option<(f64, u32, u32)> {
        let n = self.bends.len();
        let from_p: Vec<usize> = (0..n).filter(|&i| self.tangent(p, i)).collect();
        let from_q: Vec<usize> = (0..n).filter(|&j| self.tangent(q, j)).collect();
        let tail: Vec<f64> = from_q.iter().map(|&j| self.bends[j].p.distance(q)).collect();
        // |p − i| + |i − q| bounds every leg through first bend i from below.
        let mut firsts: Vec<(f64, usize)> =
            from_p.iter().map(|&i| (p.distance(self.bends[i].p) + self.bends[i].p.distance(q), i)).collect();
        firsts.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let mut seen_from_q: Vec<Option<bool>> = vec![None; from_q.len()];
        let mut best: Option<(f64, u32, u32)> = None;
        for (bound, i) in firsts {
            if best.is_some_and(|(b, _, _)| bound >= b) {
                break;
            }
            if self.blocked(p, self.bends[i].p) {
                continue;
            }
            let head = p.distance(self.bends[i].p);
            let row = &self.dist[i * n..(i + 1) * n];
            let mut lasts: Vec<(f64, usize)> = (0..from_q.len())
                .map(|k| (head + row[from_q[k]] + tail[k], k))
                .filter(|(t, _)| t.is_finite())
                .collect();
            lasts.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
            for (total, k) in lasts {
                if best.is_some_and(|(b, _, _)| total >= b) {
                    break;
                }
                let j = from_q[k];
                let visible = *seen_from_q[k].get_or_insert_with(|| !self.blocked(q, self.bends[j].p));
                if visible {
                    best = Some((total, i as u32, j as u32));
                    break;
                }
            }
        }
        best
    }

    /// Length of the shortest leg `p → q` around the zones; infinite when no
    /// leg exists (an end enclosed by a zone).
    pub fn leg_m(&self, p: DVec2, q: DVec2) -> f64 {
        let (p, q, _) = ordered(p, q);
        if !self.blocked(p, q) {
            return p.distance(q);
        }
        self.detour_m(p, q)
    }

    /// Length of the shortest leg `p → q` when the straight one is blocked
    /// (the same both ways, to the last bit).
    pub fn detour_m(&self, p: DVec2, q: DVec2) -> f64 {
        let (p, q, _) = ordered(p, q);
        self.detour(p, q).map_or(f64::INFINITY, |(d, _, _)| d)
    }

    /// The points where the shortest leg `p → q` bends (empty when straight
    /// or impossible).
    pub fn leg_bends(&self, p: DVec2, q: DVec2) -> Vec<DVec2> {
        let (p, q, swapped) = ordered(p, q);
        if !self.blocked(p, q) {
            return Vec::new();
        }
        let Some((_, mut i, j)) = self.detour(p, q) else { return Vec::new() };
        let n = self.bends.len();
        let mut out = vec![self.bends[i as usize].p];
        while i != j {
            i = self.via[i as usize * n + j as usize];
            if i == u32::MAX {
                break;
            }
            out.push(self.bends[i as usize].p);
        }
        if swapped {
            out.reverse();
        }
        out
    }
}

/// `(p, q)` in a fixed order (by x, then y), and whether they were swapped:
/// floating-point sums then do not depend on the direction of a leg.
fn ordered(p: DVec2, q: DVec2) -> (DVec2, DVec2, bool) {
    if p.x.total_cmp(&q.x).then(p.y.total_cmp(&q.y)).is_gt() { (q, p, true) } else { (p, q, false) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use geo::polygon;

    fn square(x0: f64, y0: f64, side: f64) -> Polygon<f64> {
        polygon![(x: x0, y: y0), (x: x0 + side, y: y0), (x: x0 + side, y: y0 + side), (x: x0, y: y0 + side)]
    }

    #[test]
    fn a_leg_through_a_square_goes_round_two_corners() {
        let router = Router::new(vec![square(0.0, 0.0, 10.0)]).unwrap();
        let (p, q) = (DVec2::new(-5.0, 4.0), DVec2::new(15.0, 4.0));
        assert!(router.blocked(p, q));
        let d = router.leg_m(p, q);
        // Round the bottom: (-5,4) → (0,0) → (10,0) → (15,4).
        let expected = 2.0 * (25.0f64 + 16.0).sqrt() + 10.0;
        assert!((d - expected).abs() < 1e-9, "{d} vs {expected}");
        let bends = router.leg_bends(p, q);
        assert_eq!(bends, vec![DVec2::new(0.0, 0.0), DVec2::new(10.0, 0.0)]);
    }

    #[test]
    fn a_leg_is_as_long_both_ways_to_the_last_bit_and_bends_at_the_same_corners() {
        let router = Router::new(vec![square(0.0, 0.0, 10.0)]).unwrap();
        let (p, q) = (
            DVec2::new(-10.270_550_393_206_761, 4.097_774_129_046_511),
            DVec2::new(40.718_122_586_883_4, 1.630_750_111_932_934_4),
        );
        assert!(router.blocked(p, q) && router.blocked(q, p));
        assert_eq!(router.leg_m(p, q).to_bits(), router.leg_m(q, p).to_bits());
        let mut back = router.leg_bends(q, p);
        back.reverse();
        assert_eq!(router.leg_bends(p, q), back);
    }

    #[test]
    fn legs_along_an_edge_or_touching_a_corner_are_free() {
        let router = Router::new(vec![square(0.0, 0.0, 10.0)]).unwrap();
        assert!(!router.blocked(DVec2::new(-5.0, 0.0), DVec2::new(15.0, 0.0)));
        assert!(!router.blocked(DVec2::new(-5.0, -5.0), DVec2::new(0.0, 0.0)));
        assert!(!router.blocked(DVec2::new(-1.0, 1.0), DVec2::new(1.0, -1.0)));
        assert!(router.blocked(DVec2::new(-1.0, 1.5), DVec2::new(1.5, -1.0)));
        assert!(!router.inside(DVec2::new(10.0, 5.0)));
        assert!(router.inside(DVec2::new(5.0, 5.0)));
    }

    #[test]
    fn a_point_enclosed_by_a_ring_zone_cannot_be_reached() {
        let outer = square(0.0, 0.0, 30.0);
        let hole = square(10.0, 10.0, 10.0);
        let mut ring_zone = outer;
        ring_zone.interiors_push(hole.exterior().clone().into_inner().into_iter().rev().collect::<Vec<_>>());
        let router = Router::new(vec![ring_zone]).unwrap();
        let (p, q) = (DVec2::new(15.0, 15.0), DVec2::new(-10.0, 15.0));
        let d = router.leg_m(p, q);
        assert!(d.is_infinite());
    }
}
