//! The terrain under a leg, and the climb points that keep the leg's
//! clearance.
//!
//! **Sampling.** A leg's horizontal path (the straight line between two
//! waypoints, or its bends around no-fly zones) is cut wherever it crosses
//! a row or column of DEM samples. Between two such cuts it stays within
//! one square of four samples, where the bilinear height along a straight
//! line is exactly a quadratic in the distance: each piece keeps that
//! quadratic, so its highest point (and the lowest clearance over it) is
//! exact, not a sample.
//!
//! **Clearance.** A leg flies straight (in distance and altitude) between
//! its waypoints. It must keep at least `AGL − tolerance` above the
//! ground: at every cut the altitude must clear the highest terrain of the
//! two pieces around it by that much (the altitude is linear over a piece,
//! so the rule then holds all along it). Where the straight leg breaks the
//! rule, a climb point is put at the cut where it breaks it most, at `AGL`
//! above the highest terrain there, and both halves are checked again:
//! points only where the rule needs them, each at its worst place (climb
//! before a ridge, descend after it). Within the first and last piece of a
//! leg, the clearance is its waypoint's own (a waypoint cannot move).

use glam::DVec2;

use super::dem::{Dem, Missing, Spot};
use crate::geo::GeoFrame;

/// One piece of a leg: the height `f0 + b·x + c·x²` for `x` from 0 to 1
/// over its length.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Piece {
    f0: f64,
    b: f64,
    c: f64,
}

impl Piece {
    fn at(self, x: f64) -> f64 {
        self.f0 + x * (self.b + x * self.c)
    }

    /// The highest terrain over the piece.
    fn top(self) -> f64 {
        let mut top = self.at(0.0).max(self.at(1.0));
        if self.c < 0.0 {
            let x = -self.b / (2.0 * self.c);
            if (0.0..=1.0).contains(&x) {
                top = top.max(self.at(x));
            }
        }
        top
    }

    /// The lowest of `z(x) − height(x)` over the piece, `z` linear from `za` to `zb`.
    fn lowest_clearance(self, za: f64, zb: f64) -> f64 {
        // g(x) = za + (zb − za)·x − f(x): convex where the terrain is concave (c < 0).
        let g = |x: f64| za + (zb - za) * x - self.at(x);
        let mut low = g(0.0).min(g(1.0));
        if self.c < 0.0 {
            let x = (zb - za - self.b) / (2.0 * self.c);
            if (0.0..=1.0).contains(&x) {
                low = low.min(g(x));
            }
        }
        low
    }
}

/// The terrain along a leg's horizontal path.
#[derive(Debug, Clone, Default)]
pub(crate) struct Profile {
    /// Distance of each cut from the leg's start, metres.
    s: Vec<f64>,
    /// Local position of each cut.
    pos: Vec<DVec2>,
    /// Each piece between two cuts.
    pieces: Vec<Piece>,
    /// The index of the cut at each vertex of the path (its bends).
    vertices: Vec<usize>,
}

/// Where the terrain is unknown along a leg.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Gap {
    /// Why.
    pub missing: Missing,
    /// The first such point, local.
    pub at: DVec2,
}

impl Profile {
    /// The terrain along `path` (local points; at least two), where the
    /// model has its first and last point when `known` gives them.
    pub(crate) fn along(
        dem: &Dem,
        frame: &GeoFrame,
        path: &[DVec2],
        known: (Option<Spot>, Option<Spot>),
    ) -> Result<Profile, Gap> {
        let mut profile = Profile::default();
        profile.s.push(0.0);
        profile.pos.push(path[0]);
        profile.vertices.push(0);
        let last = path.len() - 2;
        for (k, w) in path.windows(2).enumerate() {
            let ends = (if k == 0 { known.0 } else { None }, if k == last { known.1 } else { None });
            profile.segment(dem, frame, (w[0], w[1]), ends, 0)?;
            profile.vertices.push(profile.s.len() - 1);
        }
        Ok(profile)
    }

    /// Adds the pieces from `p` (the last cut) to `q`, split where a part
    /// leaves the tile that covers its start (`known`: where the model has
    /// `p` and `q`, if given).
    fn segment(
        &mut self,
        dem: &Dem,
        frame: &GeoFrame,
        (p, q): (DVec2, DVec2),
        known: (Option<Spot>, Option<Spot>),
        depth: u32,
    ) -> Result<(), Gap> {
        let spot = match known.0 {
            Some(spot) => spot,
            None => dem.spot(frame.to_wgs84(p)).ok_or(Gap { missing: Missing::NotCovered, at: p })?,
        };
        let tile = spot.tile;
        let a = DVec2::new(spot.u, spot.v);
        let b = match known.1 {
            Some(end) if end.tile == tile => Some(DVec2::new(end.u, end.v)),
            _ => dem.indices_in(tile, frame.to_wgs84(q)).filter(|&b| dem.within(tile, b)),
        };
        match b {
            Some(b) => self.pieces_in(dem, tile, (p, q), (a, b)),
            None if depth >= 40 || p.distance(q) < 1e-3 => {
                // A sliver at a tile's edge: its far end's tile answers.
                let at = dem.spot(frame.to_wgs84(q)).ok_or(Gap { missing: Missing::NotCovered, at: q })?;
                let b = DVec2::new(at.u, at.v);
                self.pieces_in(dem, at.tile, (p, q), (b, b))
            }
            None => {
                let mid = 0.5 * (p + q);
                self.segment(dem, frame, (p, mid), (Some(spot), None), depth + 1)?;
                self.segment(dem, frame, (mid, q), (None, known.1), depth + 1)
            }
        }
    }

    /// The pieces of the straight part `p → q` whose sample indices run
    /// from `a` to `b` in `tile`.
    fn pieces_in(&mut self, dem: &Dem, tile: usize, (p, q): (DVec2, DVec2), (a, b): (DVec2, DVec2)) -> Result<(), Gap> {
        let t = dem.tile(tile);
        let mut cuts = vec![0.0, 1.0];
        for axis in 0..2 {
            let (from, to) = if axis == 0 { (a.x, b.x) } else { (a.y, b.y) };
            if (to - from).abs() > 1e-12 {
                let (lo, hi) = (from.min(to), from.max(to));
                let mut k = lo.floor() + 1.0;
                while k < hi {
                    cuts.push((k - from) / (to - from));
                    k += 1.0;
                }
            }
        }
        cuts.sort_by(f64::total_cmp);
        cuts.dedup_by(|x, y| (*x - *y).abs() < 1e-12);
        let length = p.distance(q);
        let start = *self.s.last().unwrap_or(&0.0);
        let gap = |tau: f64| Gap { missing: Missing::NoData, at: p + (q - p) * tau };
        let mut f_prev = t.height_at(a.x, a.y).ok_or_else(|| gap(0.0))?;
        for w in cuts.windows(2) {
            let (ta, tb) = (w[0], w[1]);
            // One square of samples holds the whole piece: read it once.
            let mid = a + (b - a) * (0.5 * (ta + tb));
            let square = t.square_of(mid.x, mid.y);
            let h = t.square(square).ok_or_else(|| gap(ta))?;
            let end = a + (b - a) * tb;
            let f1 = t.bilinear(square, h, end.x, end.y);
            let fm = t.bilinear(square, h, mid.x, mid.y);
            let c = 2.0 * (f_prev + f1 - 2.0 * fm);
            let piece = Piece { f0: f_prev, b: f1 - f_prev - c, c };
            self.pieces.push(piece);
            self.s.push(start + length * tb);
            self.pos.push(p + (q - p) * tb);
            f_prev = f1;
        }
        Ok(())
    }

    /// The terrain at cut `k`.
    fn ground(&self, k: usize) -> f64 {
        if k < self.pieces.len() { self.pieces[k].f0 } else { self.pieces.last().map_or(0.0, |p| p.at(1.0)) }
    }

    /// The highest terrain of the pieces around cut `k`.
    fn top_at(&self, k: usize) -> f64 {
        let left = k.checked_sub(1).map_or(f64::NEG_INFINITY, |j| self.pieces[j].top());
        let right = self.pieces.get(k).map_or(f64::NEG_INFINITY, |p| p.top());
        left.max(right)
    }

    /// The leg flown from altitude `za` to `zb` (metres, the DEM's datum)
    /// keeping `floor_m` (AGL − tolerance) above the ground, with climb
    /// points at `agl_m` above the highest terrain where needed.
    pub(crate) fn fly(&self, za: f64, zb: f64, agl_m: f64, floor_m: f64) -> Flown {
        let n = self.s.len();
        // Anchors: cuts with a fixed altitude, in order.
        let mut z: Vec<Option<f64>> = vec![None; n];
        z[0] = Some(za);
        z[n - 1] = Some(zb);
        let mut stack = vec![(0usize, n - 1)];
        while let Some((i, j)) = stack.pop() {
            let (zi, zj) = (z[i].unwrap_or(za), z[j].unwrap_or(zb));
            let span = self.s[j] - self.s[i];
            let mut worst: Option<(f64, usize)> = None;
            for k in i + 1..j {
                let line = if span > 0.0 { zi + (zj - zi) * (self.s[k] - self.s[i]) / span } else { zi };
                let deficit = self.top_at(k) + floor_m - line;
                if deficit > 1e-6 && worst.is_none_or(|(d, _)| deficit > d) {
                    worst = Some((deficit, k));
                }
            }
            if let Some((_, k)) = worst {
                z[k] = Some(self.top_at(k) + agl_m);
                stack.push((k, j));
                stack.push((i, k));
            }
        }
        // The altitude at every cut (linear between anchors).
        let mut alt = vec![0.0; n];
        let mut last = 0;
        for k in 1..n {
            if let Some(zk) = z[k] {
                let (z0, s0, span) = (z[last].unwrap_or(za), self.s[last], self.s[k] - self.s[last]);
                for (m, a) in alt.iter_mut().enumerate().take(k + 1).skip(last) {
                    *a = if span > 0.0 { z0 + (zk - z0) * (self.s[m] - s0) / span } else { zk };
                }
                last = k;
            }
        }
        let lowest_clearance_m = self
            .pieces
            .iter()
            .enumerate()
            .map(|(k, p)| p.lowest_clearance(alt[k], alt[k + 1]))
            .fold(f64::INFINITY, f64::min);
        // The points to fly through: climb points and the path's bends, in order.
        let bends = &self.vertices[1..self.vertices.len() - 1];
        let mut points = Vec::new();
        for k in 1..n - 1 {
            let climb = z[k].is_some();
            if climb || bends.contains(&k) {
                points.push(LegPoint { at: self.pos[k], terrain_m: self.ground(k), alt_m: alt[k], climb });
            }
        }
        let mut climb_m = 0.0;
        let mut descent_m = 0.0;
        let mut prev = za;
        for a in points.iter().map(|p| p.alt_m).chain([zb]) {
            if a > prev {
                climb_m += a - prev;
            } else {
                descent_m += prev - a;
            }
            prev = a;
        }
        Flown { points, climb_m, descent_m, lowest_clearance_m }
    }
}

/// A point a leg flies through between its waypoints.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LegPoint {
    /// Local position.
    pub at: DVec2,
    /// The terrain under it, metres.
    pub terrain_m: f64,
    /// Its altitude, metres (the DEM's datum).
    pub alt_m: f64,
    /// A climb point (else a bend around a no-fly zone).
    pub climb: bool,
}

/// A leg as flown over the terrain.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Flown {
    /// The points between its waypoints, in order.
    pub points: Vec<LegPoint>,
    /// Metres climbed.
    pub climb_m: f64,
    /// Metres descended.
    pub descent_m: f64,
    /// The lowest height above the terrain along it, metres.
    pub lowest_clearance_m: f64,
}

#[cfg(test)]
mod tests {
    use super::Piece;

    #[test]
    fn a_piece_finds_its_top_and_lowest_clearance_inside() {
        // f(x) = 10 + 4x − 4x²: top 11 at x = 0.5.
        let p = Piece { f0: 10.0, b: 4.0, c: -4.0 };
        assert!((p.top() - 11.0).abs() < 1e-12);
        // z = 12 flat: the lowest clearance is 1 at the top.
        assert!((p.lowest_clearance(12.0, 12.0) - 1.0).abs() < 1e-12);
        // Rising from 10 to 14: z − f = 4x² is least at the start.
        assert!(p.lowest_clearance(10.0, 14.0).abs() < 1e-12);
        // A convex piece: top at an end.
        let q = Piece { f0: 0.0, b: -1.0, c: 2.0 };
        assert!((q.top() - 1.0).abs() < 1e-12);
    }
}
