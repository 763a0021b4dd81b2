//! From the area's local frame (metres; x, y) to WGS84 latitude and longitude.
//!
//! The local frame is an azimuthal equidistant frame at the area's
//! south-west corner: a point `(x, y)` lies at the geodesic distance
//! `√(x²+y²)` from the corner, in the direction of the vector `(x, y)`
//! turned by the area's heading. That position is computed on the WGS84
//! ellipsoid with the direct geodesic problem (`geographiclib-rs`, a port of
//! Karney's GeographicLib, accurate to nanometres), so distances and
//! directions from the corner are exact; over a 20 km area the frame differs
//! from a local tangent plane by less than a few centimetres.

use geographiclib_rs::{DirectGeodesic, Geodesic, InverseGeodesic};
use glam::DVec2;

use crate::mission::Mission;

/// A geographic position in degrees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LatLon {
    /// Latitude, degrees north.
    pub lat_deg: f64,
    /// Longitude, degrees east.
    pub lon_deg: f64,
}

/// Converts local points of one mission to WGS84.
pub struct GeoFrame {
    geodesic: Geodesic,
    origin: LatLon,
    heading_rad: f64,
}

impl GeoFrame {
    /// The frame of `mission` (its origin and heading).
    pub fn new(mission: &Mission) -> GeoFrame {
        GeoFrame {
            geodesic: Geodesic::wgs84(),
            origin: LatLon { lat_deg: mission.origin_lat_deg, lon_deg: mission.origin_lon_deg },
            heading_rad: mission.heading_deg.to_radians(),
        }
    }

    /// The east and north components (metres) of local vector `p`.
    pub fn east_north(&self, p: DVec2) -> DVec2 {
        // Heading turns the area clockwise: x from east towards south.
        let (s, c) = self.heading_rad.sin_cos();
        DVec2::new(p.x * c + p.y * s, -p.x * s + p.y * c)
    }

    /// The local vector whose east and north components are `en` (inverse of [`GeoFrame::east_north`]).
    pub fn from_east_north(&self, en: DVec2) -> DVec2 {
        let (s, c) = self.heading_rad.sin_cos();
        DVec2::new(en.x * c - en.y * s, en.x * s + en.y * c)
    }

    /// Local point (metres) of WGS84 position `at`: the inverse of [`GeoFrame::to_wgs84`]
    /// (the inverse geodesic problem from the origin).
    ///
    /// ```
    /// use glam::DVec2;
    /// use hexfleet_core::geo::GeoFrame;
    /// use hexfleet_core::mission::Mission;
    /// let frame = GeoFrame::new(&Mission { heading_deg: 30.0, ..Mission::default() });
    /// let p = DVec2::new(1234.5, -678.9);
    /// assert!(frame.to_local(frame.to_wgs84(p)).distance(p) < 1e-6);
    /// ```
    pub fn to_local(&self, at: LatLon) -> DVec2 {
        let (distance, azimuth_deg, _, _): (f64, f64, f64, f64) =
            self.geodesic.inverse(self.origin.lat_deg, self.origin.lon_deg, at.lat_deg, at.lon_deg);
        if distance == 0.0 {
            return DVec2::ZERO;
        }
        let (s, c) = azimuth_deg.to_radians().sin_cos();
        self.from_east_north(DVec2::new(distance * s, distance * c))
    }

    /// WGS84 position of local point `p` (metres).
    ///
    /// ```
    /// use glam::DVec2;
    /// use hexfleet_core::geo::GeoFrame;
    /// use hexfleet_core::mission::Mission;
    /// let frame = GeoFrame::new(&Mission { origin_lat_deg: 0.0, origin_lon_deg: 0.0, ..Mission::default() });
    /// let north = frame.to_wgs84(DVec2::new(0.0, 1000.0));
    /// assert!(north.lat_deg > 0.0 && north.lon_deg.abs() < 1e-12);
    /// ```
    pub fn to_wgs84(&self, p: DVec2) -> LatLon {
        let en = self.east_north(p);
        let distance = en.length();
        if distance == 0.0 {
            return self.origin;
        }
        let azimuth_deg = en.x.atan2(en.y).to_degrees();
        let (lat_deg, lon_deg) = self.geodesic.direct(self.origin.lat_deg, self.origin.lon_deg, azimuth_deg, distance);
        LatLon { lat_deg, lon_deg }
    }
}

/// The geodesic distance between two WGS84 positions, metres.
///
/// ```
/// use hexfleet_core::geo::distance_m;
/// let d = distance_m(48.0, 2.0, 48.001, 2.0);
/// assert!((d - 111.2).abs() < 0.5, "{d}");
/// ```
pub fn distance_m(lat1_deg: f64, lon1_deg: f64, lat2_deg: f64, lon2_deg: f64) -> f64 {
    Geodesic::wgs84().inverse(lat1_deg, lon1_deg, lat2_deg, lon2_deg)
}
