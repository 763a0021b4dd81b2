//! Checks that an area polygon is usable for planning: finite WGS84 coordinates and simple,
//! non-degenerate rings that neither cross nor touch each other.

use std::cmp::Ordering;
use std::iter;

use geo::coordinate_position::{CoordPos, coord_pos_relative_to_ring};
use geo::line_intersection::{LineIntersection, line_intersection};
use geo_types::{Coord, Line, LineString, Polygon};
use rstar::primitives::{GeomWithData, Rectangle};
use rstar::{RTree, RTreeObject};

use super::AreaError;

/// Perpendicular distance, degrees (about 0.1 mm), within which a ring whose points all lie on one
/// line counts as having zero area.
const COLLINEAR_TOLERANCE_DEG: f64 = 1e-9;

/// A segment of a ring, tagged with its index in the ring.
type Segment = GeomWithData<Line<f64>, usize>;

/// A segment of an already checked ring, tagged with (ring index, segment index); ring 0 is the outer ring.
type RingSegment = GeomWithData<Line<f64>, (usize, usize)>;

/// The bounding box of a checked hole, tagged with the hole's ring index.
type HoleBox = GeomWithData<Rectangle<[f64; 2]>, usize>;

/// Checks a polygon in WGS84 degrees (x = longitude, y = latitude) and returns its first problem.
///
/// The outer ring is checked first, then each hole in order; for each ring, in this order:
/// every point is finite and within −180…180 longitude and −90…90 latitude; the ring has at least
/// 3 distinct points; its points do not all lie on one line (zero area); it does not cross itself,
/// touch itself at a point or run back over one of its own edges; and, for a hole, it neither crosses
/// nor touches the outer ring or an earlier hole, lies inside the outer ring and is not nested in (or
/// around) an earlier hole. Repeated consecutive points are allowed and ignored.
///
/// The problem is an [`AreaError::Ring`] whose place is `"<place>, outer ring"` or `"<place>, hole K"`
/// (K from 1) and whose reason names the point (numbered from 1, as stored in the ring) or a
/// coordinate near the crossing, e.g. `"crosses itself near 2.35210, 48.85660"`.
///
/// Closure is not checked here: [`geo_types`] closes rings itself, so the file readers check it on
/// the raw coordinates.
///
/// Complexity: O(n log n) for n points in all, using R-tree indexes of the segments, for rings whose
/// segments' bounding boxes each overlap only a few others (true of ordinary outlines: a 1 000 000-point
/// circle takes about 0.7 s in a release build); worst case O(n²) when most bounding boxes overlap each
/// other (a star of long spikes that all meet near its centre: 0.3 s for 10 000 points, 35 s for
/// 100 000). Nested-hole checks cost an R-tree query of bounding boxes per hole plus one point-in-ring
/// test, O(ring size), per pair of holes whose boxes overlap.
///
/// # Errors
///
/// [`AreaError::Ring`] with the first problem found.
pub fn check_polygon(place: &str, polygon: &Polygon<f64>) -> Result<(), AreaError> {
    let rings: Vec<&LineString<f64>> = iter::once(polygon.exterior()).chain(polygon.interiors()).collect();
    let mut earlier: RTree<RingSegment> = RTree::new();
    let mut hole_boxes: RTree<HoleBox> = RTree::new();
    for (k, ring) in rings.iter().enumerate() {
        let fail = |reason: String| AreaError::Ring { place: format!("{place}, {}", ring_name(k)), reason };
        check_points(ring).map_err(fail)?;
        let points = without_repeats(ring);
        let distinct = distinct_count(&points);
        if distinct < 3 {
            let noun = if distinct == 1 { "point" } else { "points" };
            return Err(fail(format!("has {distinct} distinct {noun}; a polygon needs at least 3")));
        }
        if is_collinear(&points) {
            return Err(fail("has zero area".to_owned()));
        }
        let segments: Vec<Line<f64>> = points.windows(2).map(|pair| Line::new(pair[0], pair[1])).collect();
        if let Some(at) = self_crossing(&segments) {
            return Err(fail(format!("crosses itself near {}", near(at))));
        }
        if k > 0 {
            if let Some((other, at)) = crossing_with(&earlier, &segments) {
                let other = if other == 0 { "the outer ring".to_owned() } else { ring_name(other) };
                return Err(fail(format!("crosses {other} near {}", near(at))));
            }
            let probe = points[0];
            if coord_pos_relative_to_ring(probe, rings[0]) != CoordPos::Inside {
                return Err(fail("lies outside the outer ring".to_owned()));
            }
            let bounds = bounding_box(&points);
            let mut overlapping: Vec<usize> =
                hole_boxes.locate_in_envelope_intersecting(bounds.envelope()).map(|hole| hole.data).collect();
            overlapping.sort_unstable();
            for other in overlapping {
                if coord_pos_relative_to_ring(probe, rings[other]) == CoordPos::Inside {
                    return Err(fail(format!("lies inside {}", ring_name(other))));
                }
                if let Some(&other_probe) = rings[other].0.first()
                    && coord_pos_relative_to_ring(other_probe, ring) == CoordPos::Inside
                {
                    return Err(fail(format!("encloses {}", ring_name(other))));
                }
            }
            hole_boxes.insert(HoleBox::new(bounds, k));
        }
        if k + 1 < rings.len() {
            for (index, segment) in segments.iter().enumerate() {
                earlier.insert(RingSegment::new(*segment, (k, index)));
            }
        }
    }
    Ok(())
}

/// "outer ring" for ring 0, else "hole K".
fn ring_name(ring: usize) -> String {
    if ring == 0 { "outer ring".to_owned() } else { format!("hole {ring}") }
}

/// `lon, lat` with 5 decimals (about a metre).
fn near(at: Coord<f64>) -> String {
    format!("{:.5}, {:.5}", at.x, at.y)
}

/// Finite numbers, within WGS84 longitude and latitude ranges; points numbered from 1.
fn check_points(ring: &LineString<f64>) -> Result<(), String> {
    for (index, point) in ring.0.iter().enumerate() {
        let number = index + 1;
        if !point.x.is_finite() || !point.y.is_finite() {
            return Err(format!("point {number} is not a finite number"));
        }
        if !(-180.0..=180.0).contains(&point.x) {
            let hint = if point.x.abs() > 1000.0 { " (projected coordinates? the file must use degrees)" } else { "" };
            return Err(format!("point {number}: longitude {} is outside −180…180{hint}", point.x));
        }
        if !(-90.0..=90.0).contains(&point.y) {
            let hint = if point.x.abs() <= 90.0 && point.y.abs() <= 180.0 {
                " (are longitude and latitude swapped?)"
            } else {
                ""
            };
            return Err(format!("point {number}: latitude {} is outside −90…90{hint}", point.y));
        }
    }
    Ok(())
}

/// The ring's points with consecutive repeats removed; still closed if the ring is.
fn without_repeats(ring: &LineString<f64>) -> Vec<Coord<f64>> {
    let mut points = ring.0.clone();
    points.dedup();
    if let (Some(&first), Some(&last)) = (points.first(), points.last())
        && first != last
    {
        points.push(first);
    }
    points
}

/// Number of distinct points (the closing point is the first again).
fn distinct_count(points: &[Coord<f64>]) -> usize {
    let mut sorted = points.to_vec();
    sorted.sort_unstable_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    sorted.dedup();
    sorted.len()
}

/// Whether all points lie within [`COLLINEAR_TOLERANCE_DEG`] of the line through the first point
/// and the point farthest from it.
fn is_collinear(points: &[Coord<f64>]) -> bool {
    let Some(&origin) = points.first() else { return true };
    let squared = |p: &Coord<f64>| (p.x - origin.x).powi(2) + (p.y - origin.y).powi(2);
    let Some(&far) = points.iter().max_by(|a, b| squared(a).total_cmp(&squared(b))) else { return true };
    let direction = far - origin;
    let length = direction.x.hypot(direction.y);
    if length == 0.0 {
        return true;
    }
    points.iter().all(|p| {
        let offset = *p - origin;
        ((direction.x * offset.y - direction.y * offset.x) / length).abs() <= COLLINEAR_TOLERANCE_DEG
    })
}

/// A point where a closed ring's segments (no zero-length ones) meet other than at the vertex two
/// consecutive segments share: a crossing, a touch, or an overlap. The lowest-numbered segment that
/// has one wins, so the answer does not depend on the index's internal order.
fn self_crossing(segments: &[Line<f64>]) -> Option<Coord<f64>> {
    let count = segments.len();
    let tree: RTree<Segment> =
        RTree::bulk_load(segments.iter().enumerate().map(|(index, segment)| Segment::new(*segment, index)).collect());
    for (i, segment) in segments.iter().enumerate() {
        let mut best: Option<(usize, Coord<f64>)> = None;
        for candidate in tree.locate_in_envelope_intersecting(segment.envelope()) {
            let j = candidate.data;
            if j <= i || best.is_some_and(|(found, _)| found <= j) {
                continue;
            }
            let shared = if j == i + 1 {
                Some(segment.end)
            } else if i == 0 && j == count - 1 {
                Some(segment.start)
            } else {
                None
            };
            let at = match line_intersection(*segment, *candidate.geom()) {
                None => continue,
                // Consecutive segments always meet at their shared vertex.
                Some(LineIntersection::SinglePoint { .. }) if shared.is_some() => continue,
                Some(LineIntersection::SinglePoint { intersection, .. }) => intersection,
                // Consecutive segments that overlap: the ring runs back over itself. (The next segment
                // then starts on this one, which is found too; this names the same point.)
                Some(LineIntersection::Collinear { intersection }) => {
                    if shared == Some(intersection.start) {
                        intersection.end
                    } else {
                        intersection.start
                    }
                }
            };
            best = Some((j, at));
        }
        if let Some((_, at)) = best {
            return Some(at);
        }
    }
    None
}

/// The earliest ring in `earlier` that a ring's segments cross or touch, with a point where they meet.
fn crossing_with(earlier: &RTree<RingSegment>, segments: &[Line<f64>]) -> Option<(usize, Coord<f64>)> {
    let mut best: Option<((usize, usize, usize), Coord<f64>)> = None;
    for (mine, segment) in segments.iter().enumerate() {
        for candidate in earlier.locate_in_envelope_intersecting(segment.envelope()) {
            let (ring, theirs) = candidate.data;
            let key = (ring, mine, theirs);
            if best.is_some_and(|(found, _)| found.cmp(&key) != Ordering::Greater) {
                continue;
            }
            let at = match line_intersection(*segment, *candidate.geom()) {
                None => continue,
                Some(LineIntersection::SinglePoint { intersection, .. }) => intersection,
                Some(LineIntersection::Collinear { intersection }) => intersection.start,
            };
            best = Some((key, at));
        }
    }
    best.map(|((ring, _, _), at)| (ring, at))
}

/// The bounding box of some points.
fn bounding_box(points: &[Coord<f64>]) -> Rectangle<[f64; 2]> {
    let (mut low, mut high) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for p in points {
        low = [low[0].min(p.x), low[1].min(p.y)];
        high = [high[0].max(p.x), high[1].max(p.y)];
    }
    Rectangle::from_corners(low, high)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ring(points: &[(f64, f64)]) -> LineString<f64> {
        points.iter().map(|&(x, y)| Coord { x, y }).collect()
    }

    fn poly(outer: &[(f64, f64)], holes: &[&[(f64, f64)]]) -> Polygon<f64> {
        Polygon::new(ring(outer), holes.iter().map(|h| ring(h)).collect())
    }

    fn message(polygon: &Polygon<f64>) -> String {
        match check_polygon("zone 1", polygon) {
            Ok(()) => "ok".to_owned(),
            Err(error) => error.to_string(),
        }
    }

    const SQUARE: &[(f64, f64)] = &[(0.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 10.0), (0.0, 0.0)];

    #[test]
    fn square_with_holes_is_fine() {
        let hole_a: &[(f64, f64)] = &[(1.0, 1.0), (3.0, 1.0), (3.0, 3.0), (1.0, 3.0), (1.0, 1.0)];
        let hole_b: &[(f64, f64)] = &[(5.0, 5.0), (8.0, 5.0), (8.0, 8.0), (5.0, 5.0)];
        assert_eq!(message(&poly(SQUARE, &[hole_a, hole_b])), "ok");
        // A real place, small and off the origin, with a repeated point.
        let paris = [(2.3510, 48.8560), (2.3530, 48.8560), (2.3530, 48.8560), (2.3530, 48.8572), (2.3510, 48.8572)];
        assert_eq!(message(&poly(&paris, &[])), "ok");
        // Collinear consecutive points on an edge are fine.
        let edge = [(0.0, 0.0), (5.0, 0.0), (10.0, 0.0), (10.0, 10.0), (0.0, 0.0)];
        assert_eq!(message(&poly(&edge, &[])), "ok");
    }

    #[test]
    fn error_is_a_ring_error_with_place_and_reason() {
        let error = check_polygon("boundary polygon 1", &poly(&[(0.0, 0.0), (1.0, 1.0), (2.0, 2.0)], &[]));
        assert_eq!(
            error,
            Err(AreaError::Ring {
                place: "boundary polygon 1, outer ring".to_owned(),
                reason: "has zero area".to_owned()
            })
        );
    }

    #[test]
    fn non_finite_point_is_refused() {
        let outer = [(0.0, 0.0), (1.0, 0.0), (1.0, f64::NAN), (0.0, 1.0)];
        assert_eq!(message(&poly(&outer, &[])), "zone 1, outer ring point 3 is not a finite number");
        let outer = [(0.0, 0.0), (f64::INFINITY, 0.0), (0.0, 1.0)];
        assert_eq!(message(&poly(&outer, &[])), "zone 1, outer ring point 2 is not a finite number");
    }

    #[test]
    fn swapped_longitude_and_latitude_are_named() {
        let outer = [(48.85, 2.35), (48.86, 2.35), (48.86, 2.36), (48.85, 120.0)];
        assert_eq!(
            message(&poly(&outer, &[])),
            "zone 1, outer ring point 4: latitude 120 is outside −90…90 (are longitude and latitude swapped?)"
        );
    }

    #[test]
    fn longitude_out_of_range_is_refused() {
        let outer = [(0.0, 0.0), (200.0, 0.0), (0.0, 1.0)];
        assert_eq!(message(&poly(&outer, &[])), "zone 1, outer ring point 2: longitude 200 is outside −180…180");
        let utm = [(500_000.0, 4_649_776.2), (500_100.0, 4_649_776.2), (500_100.0, 4_649_876.2)];
        assert_eq!(
            message(&poly(&utm, &[])),
            "zone 1, outer ring point 1: longitude 500000 is outside −180…180 (projected coordinates? the file must \
             use degrees)"
        );
        // The edges of the ranges are allowed.
        let edges = [(-180.0, -90.0), (180.0, -90.0), (180.0, 90.0), (-180.0, 90.0)];
        assert_eq!(message(&poly(&edges, &[])), "ok");
    }

    #[test]
    fn too_few_distinct_points_are_refused() {
        let outer = [(0.0, 0.0), (1.0, 1.0), (0.0, 0.0), (1.0, 1.0)];
        assert_eq!(message(&poly(&outer, &[])), "zone 1, outer ring has 2 distinct points; a polygon needs at least 3");
        let outer = [(1.0, 1.0), (1.0, 1.0), (1.0, 1.0), (1.0, 1.0)];
        assert_eq!(message(&poly(&outer, &[])), "zone 1, outer ring has 1 distinct point; a polygon needs at least 3");
        assert_eq!(message(&poly(&[], &[])), "zone 1, outer ring has 0 distinct points; a polygon needs at least 3");
    }

    #[test]
    fn collinear_ring_has_zero_area() {
        let outer = [(0.0, 0.0), (1.0, 1.0), (2.0, 2.0), (0.0, 0.0)];
        assert_eq!(message(&poly(&outer, &[])), "zone 1, outer ring has zero area");
        // Decimal degrees that are not exactly collinear in binary still count.
        let outer = [(0.1, 0.1), (0.2, 0.2), (0.3, 0.3), (0.7, 0.7)];
        assert_eq!(message(&poly(&outer, &[])), "zone 1, outer ring has zero area");
    }

    #[test]
    fn bowtie_crosses_itself() {
        let bowtie = [(0.0, 0.0), (1.0, 1.0), (1.0, 0.0), (0.0, 1.0), (0.0, 0.0)];
        assert_eq!(message(&poly(&bowtie, &[])), "zone 1, outer ring crosses itself near 0.50000, 0.50000");
        let paris = [(2.3500, 48.8500), (2.3600, 48.8600), (2.3600, 48.8500), (2.3500, 48.8600)];
        assert_eq!(message(&poly(&paris, &[])), "zone 1, outer ring crosses itself near 2.35500, 48.85500");
    }

    #[test]
    fn touching_itself_at_a_point_counts_as_crossing() {
        // Two triangles joined at (1, 1): a figure eight.
        let eight = [(0.0, 0.0), (2.0, 0.0), (1.0, 1.0), (2.0, 2.0), (0.0, 2.0), (1.0, 1.0), (0.0, 0.0)];
        assert_eq!(message(&poly(&eight, &[])), "zone 1, outer ring crosses itself near 1.00000, 1.00000");
        // A vertex lying on another edge.
        let dent = [(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (2.0, 0.0), (0.0, 4.0)];
        assert_eq!(message(&poly(&dent, &[])), "zone 1, outer ring crosses itself near 2.00000, 0.00000");
    }

    #[test]
    fn running_back_over_an_edge_counts_as_crossing() {
        // The third edge goes back down the second one.
        let spike = [(0.0, 0.0), (4.0, 0.0), (4.0, 2.0), (4.0, 1.0), (0.0, 0.0)];
        assert_eq!(message(&poly(&spike, &[])), "zone 1, outer ring crosses itself near 4.00000, 1.00000");
        // The closing edge overlaps the first edge.
        let back = [(0.0, 0.0), (4.0, 0.0), (4.0, 4.0), (2.0, 0.0)];
        assert_eq!(message(&poly(&back, &[])), "zone 1, outer ring crosses itself near 2.00000, 0.00000");
    }

    #[test]
    fn hole_crossing_the_outer_ring_is_refused() {
        let hole: &[(f64, f64)] = &[(8.0, 4.0), (12.0, 4.0), (12.0, 6.0), (8.0, 6.0)];
        assert_eq!(message(&poly(SQUARE, &[hole])), "zone 1, hole 1 crosses the outer ring near 10.00000, 4.00000");
        // Touching the outer ring at a corner counts too.
        let corner: &[(f64, f64)] = &[(0.0, 0.0), (2.0, 1.0), (1.0, 2.0)];
        assert_eq!(message(&poly(SQUARE, &[corner])), "zone 1, hole 1 crosses the outer ring near 0.00000, 0.00000");
    }

    #[test]
    fn holes_crossing_each_other_are_refused() {
        let first: &[(f64, f64)] = &[(1.0, 1.0), (5.0, 1.0), (5.0, 5.0), (1.0, 5.0)];
        let second: &[(f64, f64)] = &[(4.0, 4.0), (8.0, 4.0), (8.0, 8.0), (4.0, 8.0)];
        let fine: &[(f64, f64)] = &[(6.0, 1.0), (8.0, 1.0), (8.0, 2.0)];
        assert_eq!(
            message(&poly(SQUARE, &[fine, first, second])),
            "zone 1, hole 3 crosses hole 2 near 5.00000, 4.00000"
        );
    }

    #[test]
    fn hole_outside_the_outer_ring_is_refused() {
        let hole: &[(f64, f64)] = &[(11.0, 1.0), (12.0, 1.0), (12.0, 2.0)];
        assert_eq!(message(&poly(SQUARE, &[hole])), "zone 1, hole 1 lies outside the outer ring");
    }

    #[test]
    fn nested_holes_are_refused() {
        let big: &[(f64, f64)] = &[(1.0, 1.0), (9.0, 1.0), (9.0, 9.0), (1.0, 9.0)];
        let small: &[(f64, f64)] = &[(4.0, 4.0), (5.0, 4.0), (5.0, 5.0)];
        assert_eq!(message(&poly(SQUARE, &[big, small])), "zone 1, hole 2 lies inside hole 1");
        assert_eq!(message(&poly(SQUARE, &[small, big])), "zone 1, hole 2 encloses hole 1");
    }

    #[test]
    fn outer_ring_is_reported_before_holes_and_holes_in_order() {
        let bad_hole: &[(f64, f64)] = &[(1.0, 1.0), (2.0, 2.0), (1.0, 1.0)];
        let bowtie = [(0.0, 0.0), (1.0, 1.0), (1.0, 0.0), (0.0, 1.0)];
        assert_eq!(message(&poly(&bowtie, &[bad_hole])), "zone 1, outer ring crosses itself near 0.50000, 0.50000");
        let good_hole: &[(f64, f64)] = &[(6.0, 6.0), (7.0, 6.0), (7.0, 7.0)];
        let nan_hole: &[(f64, f64)] = &[(3.0, 3.0), (f64::NAN, 3.0), (4.0, 4.0)];
        assert_eq!(
            message(&poly(SQUARE, &[good_hole, bad_hole, nan_hole])),
            "zone 1, hole 2 has 2 distinct points; a polygon needs at least 3"
        );
    }

    /// A comb of `teeth` long teeth on a thin spine at x = 0…0.01, 4 points a tooth: every tooth
    /// spans the whole width, the worst case for a sweep along x.
    fn comb(teeth: u32) -> Vec<(f64, f64)> {
        let h = 0.0005;
        let mut points = vec![(0.0, 0.0)];
        let mut top = 0.0;
        for t in 0..teeth {
            let y = 2.0 * f64::from(t) * h;
            if t > 0 {
                points.push((0.01, y));
            }
            top = y + h;
            points.extend([(1.0, y), (1.0, top), (0.01, top)]);
        }
        points.push((0.0, top));
        points
    }

    #[test]
    fn large_rings_are_checked_quickly() {
        let start = std::time::Instant::now();
        let comb = comb(2500);
        assert!(comb.len() > 10_000);
        assert_eq!(message(&poly(&comb, &[])), "ok");
        let circle: Vec<(f64, f64)> = (0..20_000)
            .map(|i| {
                let angle = f64::from(i) / 20_000.0 * std::f64::consts::TAU;
                (2.35 + 0.1 * angle.cos(), 48.85 + 0.1 * angle.sin())
            })
            .collect();
        let holes: Vec<Vec<(f64, f64)>> = (0..400)
            .map(|i| {
                let (x, y) = (2.3 + f64::from(i % 20) * 0.004, 48.81 + f64::from(i / 20) * 0.004);
                vec![(x, y), (x + 0.002, y), (x + 0.002, y + 0.002), (x, y + 0.002)]
            })
            .collect();
        let hole_refs: Vec<&[(f64, f64)]> = holes.iter().map(Vec::as_slice).collect();
        assert_eq!(message(&poly(&circle, &hole_refs)), "ok");
        assert!(start.elapsed().as_secs_f64() < 5.0, "took {:?}", start.elapsed());
        // A comb whose last tooth is too long, reaching back across the spine.
        let mut broken = comb;
        let last = broken.len() - 2;
        broken[last].0 = -0.5;
        assert_eq!(message(&poly(&broken, &[])), "zone 1, outer ring crosses itself near 0.00000, 2.49950");
    }
}
