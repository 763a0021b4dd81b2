//! The hexagonal lattice laid over a polygon area's allowed region.
//!
//! The lattice is the rectangle's: pointy-top hexagons of circumradius `r`,
//! centres at `origin + (hx·d/2, row·1.5·r)` with `d = √3·r`, anchored at
//! `(d/2, r/2)` of the local frame (no phase search, unlike the rectangle's
//! cover layout).
//! - [`Layout::Paper`]: a cell exists where its centre lies in the allowed
//!   region (boundary included). Each lattice row is a scanline: its
//!   crossings with the region's edges give the inside intervals.
//! - [`Layout::Cover`]: also every cell whose hexagon is crossed by an edge
//!   of the allowed region; such an edge has allowed points on one side
//!   inside the hexagon, so the kept hexagons cover the whole region. Each
//!   edge visits only the rows and columns within `r` of it.
//!
//! Cost: O(rows · edges + cells) for the paper layout, plus
//! O(cells near edges) for the cover layout.

use geo::{Area, MultiPolygon};
use glam::DVec2;

use crate::cells::Layout;
use crate::error::PlanError;

/// Rows of a lattice: the origin, the first row and the sorted doubled
/// columns (`hx`) of each row's cells.
pub(crate) struct Lattice {
    pub origin: DVec2,
    pub row_first: i32,
    pub rows: Vec<Vec<i32>>,
}

fn edges_of(region: &MultiPolygon<f64>) -> Vec<(DVec2, DVec2)> {
    let mut edges = Vec::new();
    for polygon in region {
        for ring in std::iter::once(polygon.exterior()).chain(polygon.interiors()) {
            let pts: Vec<DVec2> = ring.coords().map(|c| DVec2::new(c.x, c.y)).collect();
            edges.extend(pts.windows(2).map(|w| (w[0], w[1])));
        }
    }
    edges
}

/// Whether segment `a → b` passes through the interior of the hexagon centred at `c`.
fn crosses_hexagon(a: DVec2, b: DVec2, c: DVec2, radius_m: f64) -> bool {
    let d = 3f64.sqrt() * radius_m;
    let k = radius_m / d;
    let (p, v) = (a - c, b - a);
    // Half-planes n·x ≤ limit of the hexagon {|x| ≤ d/2, |y| + k|x| ≤ r}.
    let planes = [
        (DVec2::new(1.0, 0.0), d / 2.0),
        (DVec2::new(-1.0, 0.0), d / 2.0),
        (DVec2::new(k, 1.0), radius_m),
        (DVec2::new(-k, 1.0), radius_m),
        (DVec2::new(k, -1.0), radius_m),
        (DVec2::new(-k, -1.0), radius_m),
    ];
    let eps = 1e-9 * radius_m;
    let (mut t0, mut t1) = (0.0_f64, 1.0_f64);
    for (n, limit) in planes {
        let start = n.dot(p) - (limit - eps);
        let rate = n.dot(v);
        if rate.abs() < f64::MIN_POSITIVE {
            if start >= 0.0 {
                return false;
            }
            continue;
        }
        let t = -start / rate;
        if rate > 0.0 {
            t1 = t1.min(t);
        } else {
            t0 = t0.max(t);
        }
        if t0 >= t1 {
            return false;
        }
    }
    (t1 - t0) * v.length() > eps
}

/// Lays the lattice over `allowed`, refusing more than `max_cells` cells.
pub(crate) fn tessellate(
    allowed: &MultiPolygon<f64>,
    radius_m: f64,
    layout: Layout,
    max_cells: usize,
) -> Result<Lattice, PlanError> {
    let d = 3f64.sqrt() * radius_m;
    let pitch = 1.5 * radius_m;
    let estimated = allowed.unsigned_area() / (d * pitch);
    if !estimated.is_finite() || estimated > max_cells as f64 {
        let estimated = if estimated.is_finite() { estimated as u64 } else { u64::MAX };
        return Err(PlanError::TooManyCells { estimated, max_cells });
    }
    let edges = edges_of(allowed);
    let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
    for &(a, _) in &edges {
        lo = lo.min(a);
        hi = hi.max(a);
    }
    // The lattice's rows and columns must fit too (an area of two small
    // parts far apart has few cells but a huge extent).
    let (rows_needed, columns_needed) =
        ((hi.y - lo.y) / pitch + 4.0, (hi - lo).x.max(hi.x.abs().max(lo.x.abs())) / (d / 2.0));
    if !(rows_needed.is_finite() && columns_needed.is_finite())
        || rows_needed > max_cells as f64
        || columns_needed > f64::from(i32::MAX / 8)
    {
        let estimated = (rows_needed.max(columns_needed)).min(u64::MAX as f64) as u64;
        return Err(PlanError::TooManyCells { estimated, max_cells });
    }
    let origin = DVec2::new(d / 2.0, radius_m / 2.0);
    let row_first = ((lo.y - radius_m - origin.y) / pitch).floor() as i32;
    let row_last = ((hi.y + radius_m - origin.y) / pitch).ceil() as i32;
    let eps = 1e-9 * (hi - lo).max_element().max(radius_m);
    let mut rows: Vec<Vec<i32>> = vec![Vec::new(); (row_last - row_first + 1).max(0) as usize];
    let mut crossings = Vec::new();
    for (k, cells) in rows.iter_mut().enumerate() {
        let row = row_first + k as i32;
        let cy = origin.y + f64::from(row) * pitch;
        crossings.clear();
        for &(a, b) in &edges {
            if (a.y <= cy) != (b.y <= cy) {
                crossings.push(a.x + (cy - a.y) * (b.x - a.x) / (b.y - a.y));
            }
        }
        crossings.sort_by(f64::total_cmp);
        let parity = row.rem_euclid(2);
        for pair in crossings.chunks_exact(2) {
            // hx ≡ row (mod 2) with x = origin.x + hx·d/2 in [pair[0], pair[1]].
            let first = ((pair[0] - eps - origin.x) / (d / 2.0)).ceil() as i32;
            let last = ((pair[1] + eps - origin.x) / (d / 2.0)).floor() as i32;
            let first = first + (first - parity).rem_euclid(2);
            cells.extend((first..=last).step_by(2));
        }
    }
    if layout == Layout::Cover {
        for &(a, b) in &edges {
            let (y0, y1) = (a.y.min(b.y), a.y.max(b.y));
            let r0 = ((y0 - radius_m - origin.y) / pitch).floor() as i32;
            let r1 = ((y1 + radius_m - origin.y) / pitch).ceil() as i32;
            for row in r0.max(row_first)..=r1.min(row_last) {
                let cy = origin.y + f64::from(row) * pitch;
                // The part of the edge within the row's band [cy − r, cy + r].
                let (mut ta, mut tb) = (0.0_f64, 1.0_f64);
                if (b.y - a.y).abs() > f64::MIN_POSITIVE {
                    let (s, t) = ((cy - radius_m - a.y) / (b.y - a.y), (cy + radius_m - a.y) / (b.y - a.y));
                    ta = ta.max(s.min(t));
                    tb = tb.min(s.max(t));
                } else if (a.y - cy).abs() > radius_m {
                    continue;
                }
                if ta > tb {
                    continue;
                }
                let (xa, xb) = (a.x + (b.x - a.x) * ta, a.x + (b.x - a.x) * tb);
                let (x0, x1) = (xa.min(xb) - d, xa.max(xb) + d);
                let parity = row.rem_euclid(2);
                let first = ((x0 - origin.x) / (d / 2.0)).floor() as i32;
                let first = first + (first - parity).rem_euclid(2);
                let last = ((x1 - origin.x) / (d / 2.0)).ceil() as i32;
                let cells = &mut rows[(row - row_first) as usize];
                for hx in (first..=last).step_by(2) {
                    let c = origin + DVec2::new(f64::from(hx) * d / 2.0, f64::from(row) * pitch);
                    if crosses_hexagon(a, b, c, radius_m) {
                        cells.push(hx);
                    }
                }
                if cells.len() > 2 * max_cells {
                    return Err(PlanError::TooManyCells { estimated: cells.len() as u64, max_cells });
                }
            }
        }
    }
    let mut total = 0usize;
    for cells in &mut rows {
        cells.sort_unstable();
        cells.dedup();
        total += cells.len();
    }
    if total > max_cells {
        return Err(PlanError::TooManyCells { estimated: total as u64, max_cells });
    }
    // Drop empty rows at both ends.
    let first_used = rows.iter().position(|r| !r.is_empty()).unwrap_or(0);
    let last_used = rows.iter().rposition(|r| !r.is_empty()).map_or(0, |p| p + 1);
    let rows: Vec<Vec<i32>> = rows.drain(first_used..last_used.max(first_used)).collect();
    Ok(Lattice { origin, row_first: row_first + first_used as i32, rows })
}

#[cfg(test)]
mod tests {
    use super::*;
    use geo::polygon;

    #[test]
    fn a_segment_through_a_hexagon_crosses_it_and_one_beside_it_does_not() {
        let c = DVec2::ZERO;
        assert!(crosses_hexagon(DVec2::new(-30.0, 0.0), DVec2::new(30.0, 0.0), c, 20.0));
        assert!(crosses_hexagon(DVec2::new(0.0, -30.0), DVec2::new(0.0, 30.0), c, 20.0));
        // Along the flat side x = d/2: touching only.
        let h = 3f64.sqrt() * 10.0;
        assert!(!crosses_hexagon(DVec2::new(h, -30.0), DVec2::new(h, 30.0), c, 20.0));
        assert!(crosses_hexagon(DVec2::new(h - 0.1, -30.0), DVec2::new(h - 0.1, 30.0), c, 20.0));
        assert!(!crosses_hexagon(DVec2::new(-30.0, 21.0), DVec2::new(30.0, 21.0), c, 20.0));
    }

    #[test]
    fn a_square_polygon_keeps_the_centres_in_the_closed_square() {
        // The paper's 300 m square as a polygon: its 85 centres, plus the five
        // odd-row centres on the west edge x = 0 (the rectangle's columns
        // start at x = d/2; a polygon's boundary counts as inside).
        let square = MultiPolygon::new(vec![
            polygon![(x: 0.0, y: 0.0), (x: 300.0, y: 0.0), (x: 300.0, y: 300.0), (x: 0.0, y: 300.0)],
        ]);
        let lattice = tessellate(&square, 20.0, Layout::Paper, 1000).unwrap();
        let total: usize = lattice.rows.iter().map(Vec::len).sum();
        assert_eq!(total, 90);
        assert_eq!(lattice.row_first, 0);
    }
}
