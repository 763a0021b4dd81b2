//! Web Mercator raster tiles (the `{z}/{x}/{y}` scheme of slippy maps):
//! which tile holds a latitude and longitude, where a tile's corners lie, how
//! many metres a tile pixel spans, and tile URLs from a template.
//!
//! Tile `(x, y)` at zoom `z` covers `1/2^z` of the Mercator square, x from
//! the antimeridian eastwards and y from the north edge (85.0511° N)
//! southwards. Positions here are fractional tile coordinates: the integer
//! part names the tile, the fraction is the place inside it.
//!
//! With [`crate::geo::GeoFrame`] this places tiles in a plan's local frame
//! (metres): tile coordinates → [`lat_lon_of`] → `GeoFrame::to_local`.

use std::fmt;

use glam::DVec2;

use crate::geo::LatLon;

/// The WGS84 equatorial radius, metres (the sphere of Web Mercator).
pub const EARTH_RADIUS_M: f64 = 6_378_137.0;
/// Pixels along a tile's side.
pub const TILE_PX: f64 = 256.0;
/// The Mercator square's latitude limit, degrees.
pub const MAX_LAT_DEG: f64 = 85.051_128_779_806_59;
/// The deepest zoom level a template may name.
pub const MAX_ZOOM: u8 = 22;

/// One tile.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct TileKey {
    /// Zoom level (0: one tile for the world).
    pub z: u8,
    /// Column, from the antimeridian eastwards.
    pub x: u32,
    /// Row, from the north edge southwards.
    pub y: u32,
}

impl TileKey {
    /// Tiles per side at zoom `z`.
    pub fn tiles_per_side(z: u8) -> u32 {
        1u32 << z.min(31)
    }

    /// The tile `levels` zoom levels up that contains this one, and where this
    /// one lies in it: the offset and size of its square in the parent's unit
    /// square (for drawing part of a coarser tile while a finer one loads).
    pub fn ancestor(self, levels: u8) -> Option<(TileKey, DVec2, f64)> {
        if levels > self.z {
            return None;
        }
        let parent = TileKey { z: self.z - levels, x: self.x >> levels, y: self.y >> levels };
        let scale = 1.0 / f64::from(1u32 << levels);
        let offset = DVec2::new(
            f64::from(self.x - (parent.x << levels)) * scale,
            f64::from(self.y - (parent.y << levels)) * scale,
        );
        Some((parent, offset, scale))
    }
}

impl fmt::Display for TileKey {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}/{}", self.z, self.x, self.y)
    }
}

/// Fractional tile coordinates of `at` at zoom `z` (latitude clamped to the
/// Mercator square).
///
/// ```
/// use hexfleet_core::geo::LatLon;
/// use hexfleet_core::tiles::tile_of;
/// // Berlin's centre lies in tile 10/550/335.
/// let t = tile_of(LatLon { lat_deg: 52.52, lon_deg: 13.405 }, 10);
/// assert_eq!((t.x.floor(), t.y.floor()), (550.0, 335.0));
/// ```
pub fn tile_of(at: LatLon, z: u8) -> DVec2 {
    let n = f64::from(TileKey::tiles_per_side(z));
    let lat = at.lat_deg.clamp(-MAX_LAT_DEG, MAX_LAT_DEG).to_radians();
    let x = (at.lon_deg + 180.0) / 360.0 * n;
    let y = (1.0 - lat.tan().asinh() / std::f64::consts::PI) / 2.0 * n;
    DVec2::new(x, y)
}

/// Latitude and longitude of fractional tile coordinates `t` at zoom `z`
/// (the inverse of [`tile_of`]).
pub fn lat_lon_of(t: DVec2, z: u8) -> LatLon {
    let n = f64::from(TileKey::tiles_per_side(z));
    let lon_deg = t.x / n * 360.0 - 180.0;
    let lat_deg = (std::f64::consts::PI * (1.0 - 2.0 * t.y / n)).sinh().atan().to_degrees();
    LatLon { lat_deg, lon_deg }
}

/// Ground metres one tile pixel spans at latitude `lat_deg` and zoom `z`.
pub fn metres_per_pixel(lat_deg: f64, z: u8) -> f64 {
    2.0 * std::f64::consts::PI * EARTH_RADIUS_M * lat_deg.to_radians().cos()
        / (TILE_PX * f64::from(TileKey::tiles_per_side(z)))
}

/// The zoom level whose tile pixels are closest in size to screen pixels of
/// `metres_per_screen_px` at latitude `lat_deg`, at most `max_zoom`.
pub fn zoom_for(lat_deg: f64, metres_per_screen_px: f64, max_zoom: u8) -> u8 {
    let at_zero = metres_per_pixel(lat_deg, 0);
    let z = (at_zero / metres_per_screen_px.max(1e-9)).log2().round();
    z.clamp(0.0, f64::from(max_zoom.min(MAX_ZOOM))) as u8
}

/// What is wrong with a tile URL template.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TemplateError(pub String);

impl fmt::Display for TemplateError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for TemplateError {}

/// A tile URL template: `http(s)://…{z}…{x}…{y}…`, optionally with `{s}`
/// (one of the subdomains `a`, `b`, `c`, spread over the tiles).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UrlTemplate(String);

impl UrlTemplate {
    /// Checks `template`.
    ///
    /// ```
    /// use hexfleet_core::tiles::{TileKey, UrlTemplate};
    /// let t = UrlTemplate::parse("http://127.0.0.1:8080/{z}/{x}/{y}.png").unwrap();
    /// assert_eq!(t.url(TileKey { z: 3, x: 4, y: 2 }), "http://127.0.0.1:8080/3/4/2.png");
    /// assert!(UrlTemplate::parse("http://example.test/{z}/{x}.png").is_err());
    /// ```
    pub fn parse(template: &str) -> Result<UrlTemplate, TemplateError> {
        let template = template.trim();
        if !(template.starts_with("http://") || template.starts_with("https://")) {
            return Err(TemplateError(format!("tile URL {template:?} must start with http:// or https://")));
        }
        let missing: Vec<&str> = ["{z}", "{x}", "{y}"].into_iter().filter(|p| !template.contains(p)).collect();
        if !missing.is_empty() {
            return Err(TemplateError(format!("tile URL {template:?} lacks {}", missing.join(" and "))));
        }
        if template.chars().any(char::is_whitespace) {
            return Err(TemplateError(format!("tile URL {template:?} contains a space")));
        }
        Ok(UrlTemplate(template.to_owned()))
    }

    /// The template as given.
    pub fn as_str(&self) -> &str {
        &self.0
    }

    /// The URL of `key`.
    pub fn url(&self, key: TileKey) -> String {
        let sub = ["a", "b", "c"][((key.x + key.y) % 3) as usize];
        self.0
            .replace("{z}", &key.z.to_string())
            .replace("{x}", &key.x.to_string())
            .replace("{y}", &key.y.to_string())
            .replace("{s}", sub)
    }
}

#[cfg(test)]
mod tests {
    use glam::DVec2;

    use super::*;
    use crate::geo::GeoFrame;
    use crate::mission::Mission;

    // Expected tiles computed independently (Python, the slippy-map formulas).
    #[test]
    fn known_places_fall_in_their_tiles() {
        let cases = [
            (52.52, 13.405, 10, 550, 335),          // Berlin
            (48.8566, 2.3522, 12, 2074, 1409),      // Paris
            (-33.8568, 151.2153, 15, 30147, 19662), // Sydney Opera House
            (0.0001, 0.0001, 1, 1, 0),              // just north-east of (0, 0)
        ];
        for (lat_deg, lon_deg, z, x, y) in cases {
            let t = tile_of(LatLon { lat_deg, lon_deg }, z);
            assert_eq!((t.x.floor() as u32, t.y.floor() as u32), (x, y), "{lat_deg}, {lon_deg} at {z}");
        }
        let paris = tile_of(LatLon { lat_deg: 48.8566, lon_deg: 2.3522 }, 12);
        assert!((paris.x - 2_074.762_808_888_889).abs() < 1e-9 && (paris.y - 1_409.140_338_964_800_3).abs() < 1e-9);
    }

    #[test]
    fn tile_coordinates_round_trip_and_corners_are_shared() {
        for z in [0u8, 5, 12, 19] {
            for at in [LatLon { lat_deg: 48.8566, lon_deg: 2.3522 }, LatLon { lat_deg: -60.0, lon_deg: -179.0 }] {
                let back = lat_lon_of(tile_of(at, z), z);
                assert!((back.lat_deg - at.lat_deg).abs() < 1e-9 && (back.lon_deg - at.lon_deg).abs() < 1e-9);
            }
        }
        // The world's corners.
        let nw = lat_lon_of(DVec2::ZERO, 0);
        assert!((nw.lat_deg - MAX_LAT_DEG).abs() < 1e-9 && (nw.lon_deg + 180.0).abs() < 1e-12);
        let se = lat_lon_of(DVec2::ONE, 0);
        assert!((se.lat_deg + MAX_LAT_DEG).abs() < 1e-9 && (se.lon_deg - 180.0).abs() < 1e-12);
    }

    #[test]
    fn a_pixel_spans_the_known_ground_distance() {
        // 156 543.03 m a pixel at the equator at zoom 0 (the sphere's
        // circumference over 256), halving with each level.
        assert!((metres_per_pixel(0.0, 0) - 156_543.033_928).abs() < 1e-3);
        assert!((metres_per_pixel(60.0, 1) - 156_543.033_928 / 4.0).abs() < 1e-3);
        assert_eq!(zoom_for(48.8566, 0.7858, 19), 17);
        assert_eq!(zoom_for(48.8566, 0.7858, 16), 16);
        assert_eq!(zoom_for(0.0, 1e9, 19), 0);
    }

    #[test]
    fn a_tile_lies_in_the_local_frame_where_its_corners_are() {
        // The tile holding a plan's origin, placed in the plan's frame: its
        // north-west corner is north-west of the origin, at the ground
        // distance one tile spans at most.
        let mission = Mission { heading_deg: 0.0, ..Mission::default() };
        let frame = GeoFrame::new(&mission);
        let origin = LatLon { lat_deg: mission.origin_lat_deg, lon_deg: mission.origin_lon_deg };
        let z = 16;
        let t = tile_of(origin, z);
        let nw = frame.to_local(lat_lon_of(t.floor(), z));
        let se = frame.to_local(lat_lon_of(t.floor() + DVec2::ONE, z));
        let side = metres_per_pixel(origin.lat_deg, z) * TILE_PX;
        assert!(nw.x <= 0.0 && nw.y >= 0.0 && se.x >= 0.0 && se.y <= 0.0, "{nw:?} {se:?}");
        assert!(((se.x - nw.x) - side).abs() < 0.01 * side, "{} vs {side}", se.x - nw.x);
        assert!(((nw.y - se.y) - side).abs() < 0.01 * side, "{} vs {side}", nw.y - se.y);
        // Turned 90°: north is local −x.
        let turned = GeoFrame::new(&Mission { heading_deg: 90.0, ..mission });
        let nw_turned = turned.to_local(lat_lon_of(t.floor(), z));
        assert!((nw_turned - DVec2::new(-nw.y, nw.x)).length() < 1e-6, "{nw_turned:?}");
    }

    #[test]
    fn ancestors_hold_their_descendants() {
        let key = TileKey { z: 12, x: 2074, y: 1409 };
        let (parent, offset, scale) = key.ancestor(2).unwrap();
        assert_eq!(parent, TileKey { z: 10, x: 518, y: 352 });
        assert_eq!((offset, scale), (DVec2::new(0.5, 0.25), 0.25));
        assert_eq!(key.ancestor(0).unwrap().0, key);
        assert!(key.ancestor(13).is_none());
    }

    #[test]
    fn templates_name_what_they_lack() {
        let err = UrlTemplate::parse("ftp://x/{z}/{x}/{y}").unwrap_err();
        assert!(err.0.contains("http"), "{err}");
        let err = UrlTemplate::parse("https://x/{z}/{y}.png").unwrap_err();
        assert!(err.0.contains("{x}"), "{err}");
        let t = UrlTemplate::parse("https://{s}.tiles.test/{z}/{x}/{y}.png").unwrap();
        assert_eq!(t.url(TileKey { z: 1, x: 1, y: 1 }), "https://c.tiles.test/1/1/1.png");
    }
}
