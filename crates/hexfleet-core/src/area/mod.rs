//! Polygon areas: a boundary in longitude/latitude with no-fly zones.
//!
//! A scenario's area is either the paper's rectangle (length × width) or an
//! [`AreaSpec`]: one or more boundary polygons (concave allowed; their holes
//! are no-fly zones too) and any number of no-fly zones, which may lie inside
//! the boundary or cross it, with a clearance margin. The spec is kept as
//! given (WGS84 degrees) and turned into the plan's local metric frame by
//! [`AreaSpec::to_local`]: the zones are inflated by the margin (`geo`'s
//! buffer with mitred corners) and merged where they overlap, and the
//! *allowed region* is the boundary minus the zones (`geo` boolean
//! operations). The [`LocalArea`] is stored in the plan file beside the spec.
//!
//! - [`file`](mod@file) reads GeoJSON and KML, [`validate`] checks rings;
//! - [`tessellate`] lays the hexagonal lattice over the allowed region;
//! - [`route`] finds the shortest legs around the zones;

pub mod file;
pub mod flown;
pub mod points;
pub mod route;
pub mod tessellate;
pub mod validate;

use geo::algorithm::buffer::{BufferStyle, LineJoin};
use geo::{Area, BooleanOps, Buffer, Coord, LineString, MultiPolygon, Orient, Polygon, orient::Direction};
use glam::DVec2;
use serde::{Deserialize, Serialize};

pub use crate::error::AreaError;
pub use route::Router;

use crate::geo::{GeoFrame, LatLon};
use crate::limits;
use crate::mission::Mission;

/// A closed ring of `[x, y]` points (first = last): `[longitude, latitude]`
/// degrees in an [`AreaSpec`], metres in a [`LocalArea`].
pub type Ring = Vec<[f64; 2]>;
/// A polygon as rings: the outer ring first, then its holes.
pub type Rings = Vec<Ring>;

/// Smallest interior angle (radians) the margin's corners are mitred at;
/// sharper corners are bevelled.
const MITRE_MIN_ANGLE_RAD: f64 = 0.2;
/// Zone corners that deviate less than this many metres from a straight
/// edge are dropped (the buffer splits edges into nearly collinear pieces).
const ZONE_SIMPLIFY_M: f64 = 1e-3;
/// Local coordinates are rounded to this many metres (a micrometre), so that
/// the rings and everything built on them are the same on every platform.
const LOCAL_RESOLUTION_M: f64 = 1e-6;
/// Stored and recomputed local rings may differ by this much (trigonometry
/// differs in the last bits between platforms).
pub const LOCAL_TOLERANCE_M: f64 = 1e-3;

/// A polygon area as the user gave it, in WGS84 degrees.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AreaSpec {
    /// The boundary's polygons; their holes are no-fly zones.
    pub boundary: Vec<Rings>,
    /// The no-fly zones (inside the boundary or crossing it).
    #[serde(default)]
    pub no_fly: Vec<Rings>,
    /// Clearance kept around every no-fly zone, metres.
    #[serde(default)]
    pub no_fly_margin_m: f64,
}

/// The area in the plan's local frame (metres), as the plan used it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LocalArea {
    /// The boundary's polygons (holes included).
    pub boundary_m: Vec<Rings>,
    /// The no-fly zones as flown around: inflated by the margin and merged
    /// where they overlap (the boundary's holes included).
    pub no_fly_m: Vec<Rings>,
    /// The allowed region: the boundary minus the zones.
    pub allowed_m: Vec<Rings>,
}

/// Rings of a geo polygon.
pub fn rings_of(polygon: &Polygon<f64>) -> Rings {
    std::iter::once(polygon.exterior())
        .chain(polygon.interiors())
        .map(|ring| ring.coords().map(|c| [c.x, c.y]).collect())
        .collect()
}

/// A geo polygon from rings (outer first).
pub fn polygon_of(rings: &Rings) -> Polygon<f64> {
    let mut rings = rings.iter().map(|r| LineString::new(r.iter().map(|&[x, y]| Coord { x, y }).collect()));
    let exterior = rings.next().unwrap_or_else(|| LineString::new(Vec::new()));
    Polygon::new(exterior, rings.collect())
}

fn multi(polygons: &[Rings]) -> MultiPolygon<f64> {
    MultiPolygon::new(polygons.iter().map(polygon_of).collect())
}

fn round_local(x: f64) -> f64 {
    (x / LOCAL_RESOLUTION_M).round() * LOCAL_RESOLUTION_M
}

impl AreaSpec {
    /// A spec from geo polygons (x = longitude, y = latitude).
    pub fn from_polygons(boundary: &[Polygon<f64>], no_fly: &[Polygon<f64>], no_fly_margin_m: f64) -> AreaSpec {
        AreaSpec {
            boundary: boundary.iter().map(rings_of).collect(),
            no_fly: no_fly.iter().map(rings_of).collect(),
            no_fly_margin_m,
        }
    }

    /// A spec from polygons given in `mission`'s local frame (metres; each
    /// an outer ring, first point not repeated), placed on the globe by
    /// that frame.
    pub fn from_local(
        boundary: &[Vec<DVec2>],
        no_fly: &[Vec<DVec2>],
        no_fly_margin_m: f64,
        mission: &Mission,
    ) -> AreaSpec {
        let frame = GeoFrame::new(mission);
        let rings = |polygon: &Vec<DVec2>| -> Rings {
            let mut ring: Ring = polygon
                .iter()
                .map(|&p| {
                    let g = frame.to_wgs84(p);
                    [g.lon_deg, g.lat_deg]
                })
                .collect();
            if let Some(&first) = ring.first() {
                ring.push(first);
            }
            vec![ring]
        };
        AreaSpec {
            boundary: boundary.iter().map(rings).collect(),
            no_fly: no_fly.iter().map(rings).collect(),
            no_fly_margin_m,
        }
    }

    /// Checks every ring and the margin, naming the first problem.
    pub fn validate(&self) -> Result<(), AreaError> {
        if self.boundary.is_empty() {
            return Err(AreaError::Ring { place: "the area".into(), reason: "has no boundary polygon".into() });
        }
        limits::check("no_fly_margin_m", self.no_fly_margin_m, &limits::NO_FLY_MARGIN_M, " m")
            .map_err(|e| AreaError::Ring { place: "the no-fly margin".into(), reason: e.to_string() })?;
        let all =
            self.boundary.iter().map(|p| ("boundary polygon", p)).chain(self.no_fly.iter().map(|p| ("no-fly zone", p)));
        let mut counts = [0usize; 2];
        for (role, rings) in all {
            let k = usize::from(role == "no-fly zone");
            counts[k] += 1;
            let place = format!("{role} {}", counts[k]);
            for (r, ring) in rings.iter().enumerate() {
                let name = if r == 0 { format!("{place}, outer ring") } else { format!("{place}, hole {r}") };
                if ring.len() < 4 {
                    let reason = format!("has {} points; a closed ring needs at least 4", ring.len());
                    return Err(AreaError::Ring { place: name, reason });
                }
                if ring.first() != ring.last() {
                    let reason = "is not closed (its last point must repeat the first)".into();
                    return Err(AreaError::Ring { place: name, reason });
                }
            }
            if rings.is_empty() {
                return Err(AreaError::Ring { place, reason: "has no ring".into() });
            }
            validate::check_polygon(&place, &polygon_of(rings))?;
        }
        Ok(())
    }

    /// The south-west corner of the boundary's bounding box: the default
    /// origin of the local frame.
    pub fn south_west(&self) -> LatLon {
        let points = self.boundary.iter().flatten().flatten();
        let (mut lat, mut lon) = (f64::INFINITY, f64::INFINITY);
        for &[x, y] in points {
            lon = lon.min(x);
            lat = lat.min(y);
        }
        LatLon { lat_deg: lat, lon_deg: lon }
    }

    /// The area in `mission`'s local frame: rings converted, zones inflated
    /// by the margin and merged, the allowed region computed.
    pub fn to_local(&self, mission: &Mission) -> Result<LocalArea, AreaError> {
        self.validate()?;
        let frame = GeoFrame::new(mission);
        let local = |rings: &Rings| -> Polygon<f64> {
            let rings: Rings = rings
                .iter()
                .map(|ring| {
                    ring.iter()
                        .map(|&[lon_deg, lat_deg]| {
                            let p = frame.to_local(LatLon { lat_deg, lon_deg });
                            [round_local(p.x), round_local(p.y)]
                        })
                        .collect()
                })
                .collect();
            polygon_of(&rings).orient(Direction::Default)
        };
        let boundary: Vec<Polygon<f64>> = self.boundary.iter().map(local).collect();
        let mut zones: Vec<Polygon<f64>> = self.no_fly.iter().map(local).collect();
        // The boundary's holes are no-fly zones.
        for part in &boundary {
            for hole in part.interiors() {
                zones.push(Polygon::new(hole.clone(), Vec::new()).orient(Direction::Default));
            }
        }
        // Overlapping boundary parts are merged (taken as one multipolygon,
        // geo's even-odd rule would leave their overlap out).
        let outline = boundary
            .iter()
            .map(|p| Polygon::new(p.exterior().clone(), Vec::new()))
            .fold(MultiPolygon::new(Vec::new()), |acc, part| acc.union(&part));
        let zones = merge_zones(&zones, self.no_fly_margin_m);
        let allowed = outline.difference(&zones);
        let allowed = MultiPolygon::new(allowed.into_iter().map(|p| p.orient(Direction::Default)).collect());
        if allowed.unsigned_area() <= 1e-6 {
            return Err(AreaError::AllNoFly);
        }
        let extent = geo::BoundingRect::bounding_rect(&allowed).map_or(0.0, |r| r.width().max(r.height()));
        if extent > *limits::SIDE_M.end() {
            let reason = format!(
                "spans {:.0} km, more than the {:.0} km a plan may span",
                extent / 1e3,
                limits::SIDE_M.end() / 1e3
            );
            return Err(AreaError::Ring { place: "the area".into(), reason });
        }
        let rounded = |m: &MultiPolygon<f64>| -> Vec<Rings> {
            m.iter()
                .map(|p| {
                    rings_of(p)
                        .into_iter()
                        .map(|r| r.into_iter().map(|[x, y]| [round_local(x), round_local(y)]).collect())
                        .collect()
                })
                .collect()
        };
        Ok(LocalArea {
            boundary_m: boundary.iter().map(rings_of).collect(),
            no_fly_m: rounded(&zones),
            allowed_m: rounded(&allowed),
        })
    }
}

/// The zones inflated by `margin_m` and merged where they overlap.
fn merge_zones(zones: &[Polygon<f64>], margin_m: f64) -> MultiPolygon<f64> {
    if zones.is_empty() {
        return MultiPolygon::new(Vec::new());
    }
    let all = MultiPolygon::new(zones.to_vec());
    let merged = if margin_m > 0.0 {
        all.buffer_with_style(BufferStyle::new(margin_m).line_join(LineJoin::Miter(MITRE_MIN_ANGLE_RAD)))
    } else {
        geo::algorithm::bool_ops::unary_union(zones.iter())
    };
    let simplified = merged.into_iter().map(|p| {
        let exterior = drop_collinear(p.exterior());
        let holes = p.interiors().iter().map(drop_collinear).collect();
        Polygon::new(exterior, holes).orient(Direction::Default)
    });
    MultiPolygon::new(simplified.collect())
}

/// `ring` without the corners closer than [`ZONE_SIMPLIFY_M`] to the line
/// through their neighbours (the ring is cyclic: its first corner too).
fn drop_collinear(ring: &LineString<f64>) -> LineString<f64> {
    let mut pts: Vec<DVec2> = ring.coords().map(|c| DVec2::new(c.x, c.y)).collect();
    pts.pop(); // the closing point
    let mut k = 0;
    let mut kept_in_a_row = 0;
    while pts.len() > 3 && kept_in_a_row < pts.len() {
        let n = pts.len();
        let (a, b, c) = (pts[(k + n - 1) % n], pts[k % n], pts[(k + 1) % n]);
        let base = c - a;
        let deviation = if base.length() > 0.0 { (base.perp_dot(b - a) / base.length()).abs() } else { b.distance(a) };
        if deviation < ZONE_SIMPLIFY_M {
            pts.remove(k % n);
            kept_in_a_row = 0;
        } else {
            kept_in_a_row += 1;
            k = (k % n) + 1;
        }
    }
    let mut coords: Vec<Coord<f64>> = pts.iter().map(|p| Coord { x: p.x, y: p.y }).collect();
    if let Some(&first) = coords.first() {
        coords.push(first);
    }
    LineString::new(coords)
}

impl LocalArea {
    /// The allowed region as geo polygons.
    pub fn allowed(&self) -> MultiPolygon<f64> {
        multi(&self.allowed_m)
    }

    /// The no-fly zones (as flown around) as geo polygons.
    pub fn zones(&self) -> Vec<Polygon<f64>> {
        self.no_fly_m.iter().map(polygon_of).collect()
    }

    /// The bounding box of the allowed region, `(min, max)`.
    pub fn bounds(&self) -> (DVec2, DVec2) {
        let mut lo = DVec2::splat(f64::INFINITY);
        let mut hi = DVec2::splat(f64::NEG_INFINITY);
        for &[x, y] in self.allowed_m.iter().flatten().flatten() {
            lo = lo.min(DVec2::new(x, y));
            hi = hi.max(DVec2::new(x, y));
        }
        (lo, hi)
    }

    /// Whether `other` has the same rings within [`LOCAL_TOLERANCE_M`].
    pub fn matches(&self, other: &LocalArea) -> bool {
        let same = |a: &[Rings], b: &[Rings]| {
            a.len() == b.len()
                && a.iter().zip(b).all(|(p, q)| {
                    p.len() == q.len()
                        && p.iter().zip(q).all(|(r, s)| {
                            r.len() == s.len()
                                && r.iter().zip(s).all(|(u, v)| {
                                    (u[0] - v[0]).abs() <= LOCAL_TOLERANCE_M && (u[1] - v[1]).abs() <= LOCAL_TOLERANCE_M
                                })
                        })
                })
        };
        same(&self.boundary_m, &other.boundary_m)
            && same(&self.no_fly_m, &other.no_fly_m)
            && same(&self.allowed_m, &other.allowed_m)
    }
}
