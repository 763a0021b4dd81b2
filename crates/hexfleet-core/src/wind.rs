//! Wind: a steady wind over the field, the ground speed of every leg from
//! the wind triangle, and why tours stay exact under it.
//!
//! **The wind triangle.** A UAV of airspeed `V` flying the track `û` (a
//! unit vector: it holds its track, crabbing into the wind) in a wind of
//! velocity `w` has the ground velocity `g·û = a + w` with `|a| = V`. Split
//! the wind into its along-track part `w_t = w·û` and its crosswind part
//! `w_c = w × û`; the air velocity cancels the crosswind, so
//!
//! ```text
//! g(û) = √(V² − w_c²) + w_t
//! ```
//!
//! A leg `d` (a vector, `û = d/|d|`) then takes `|d| / g(û)` seconds, and
//! A→B and B→A differ: upwind is slow, downwind fast.
//!
//! **Why closed tours stay symmetric.** Multiplying by the conjugate,
//!
//! ```text
//! |d| / g = (|d|·√(V² − w_c²) − w·d) / (V² − |w|²)
//! ```
//!
//! The second term is a potential difference: summed over a closed tour it
//! is `w·Σd = 0`, over an open path from P to Q it is `w·(Q − P)`, fixed by
//! the ends. So the time of every closed tour (and of every path between
//! two given points) is the sum of the symmetric leg costs
//! `|d|·√(V² − w_c²) / (V² − |w|²)`, and a tour and its reversal take the
//! same time. With the wind along the axis `ŵ`, that cost is
//! `√(V²·d∥² + S²·d⊥²) / S²` with `S = √(V² − |w|²)`: the Euclidean length
//! after stretching the along-wind axis by `V/S` ([`Stretch`]), over `S`.
//! The tour search, the Or-opt moves and the nearest-neighbour lists run
//! unchanged on the stretched points, and are exact in time.
//!
//! **Bounds.** Per metre a closed tour takes at least `1/S` (crosswind legs,
//! `w_c = |w|`), so every bound of the calm fleet holds with the speed `S`
//! ([`Airflow::crosswind_speed_mps`]).

use glam::DVec2;
use serde::{Deserialize, Serialize};

use crate::error::PlanError;
use crate::limits;

/// The default lowest ground speed a leg may have, metres per second.
pub const DEFAULT_MIN_GROUND_MPS: f64 = 2.0;

/// A steady wind over the field.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Wind {
    /// Wind speed, metres per second.
    pub speed_mps: f64,
    /// The direction it blows from, degrees clockwise from true north
    /// (the meteorological convention: 270 is a westerly, blowing east).
    pub from_deg: f64,
    /// Gust factor: gusts reach `speed × gust`. Used by the safety check
    /// only (the UAV types' limits and the ground-speed floor); flight
    /// times use the mean wind.
    #[serde(default = "one")]
    pub gust: f64,
    /// The lowest ground speed a leg may have in the gusts, metres per second.
    #[serde(default = "default_min_ground")]
    pub min_ground_mps: f64,
}

fn one() -> f64 {
    1.0
}

fn default_min_ground() -> f64 {
    DEFAULT_MIN_GROUND_MPS
}

impl Wind {
    /// A wind of `speed_mps` from `from_deg`, no gusts, the default floor.
    pub fn new(speed_mps: f64, from_deg: f64) -> Wind {
        Wind { speed_mps, from_deg, gust: 1.0, min_ground_mps: DEFAULT_MIN_GROUND_MPS }
    }

    /// Parses `SPEED@FROM_DEG` (`8@270`: 8 m/s from the west).
    pub fn parse(text: &str) -> Result<Wind, PlanError> {
        let bad = || PlanError::Wind(format!("{text:?} is not SPEED@FROM_DEG (for instance 8@270)"));
        let (speed, from) = text.split_once('@').ok_or_else(bad)?;
        let speed_mps = speed.trim().parse::<f64>().map_err(|_| bad())?;
        let from_deg = from.trim().parse::<f64>().map_err(|_| bad())?;
        let wind = Wind::new(speed_mps, from_deg);
        wind.validate()?;
        Ok(wind)
    }

    /// Checks speed, direction, gust factor and floor.
    pub fn validate(&self) -> Result<(), PlanError> {
        limits::check("wind.speed_mps", self.speed_mps, &limits::WIND_MPS, " m/s")?;
        limits::check("wind.from_deg", self.from_deg, &limits::WIND_FROM_DEG, "°")?;
        limits::check("wind.gust", self.gust, &limits::GUST, "")?;
        limits::check("wind.min_ground_mps", self.min_ground_mps, &limits::MIN_GROUND_MPS, " m/s")?;
        Ok(())
    }

    /// Whether it blows at all.
    pub fn is_calm(&self) -> bool {
        self.speed_mps <= 0.0
    }

    /// The gusts' speed, metres per second.
    pub fn gust_mps(&self) -> f64 {
        self.speed_mps * self.gust
    }

    /// The wind's velocity (where it blows to) in east and north components.
    pub fn east_north(&self) -> DVec2 {
        let (s, c) = self.from_deg.to_radians().sin_cos();
        -self.speed_mps * DVec2::new(s, c)
    }

    /// The wind's velocity in the local frame of an area turned by
    /// `heading_deg` ([`crate::geo::GeoFrame`]'s convention).
    pub fn local(&self, heading_deg: f64) -> DVec2 {
        let en = self.east_north();
        let (s, c) = heading_deg.to_radians().sin_cos();
        DVec2::new(en.x * c - en.y * s, en.x * s + en.y * c)
    }

    /// Why a UAV of `airspeed_mps` that may fly in winds up to
    /// `max_wind_mps` cannot fly in this wind, if it cannot: the gusts above
    /// its limit, or the ground speed of a leg into the gusts below the floor.
    pub fn refusal(&self, airspeed_mps: f64, max_wind_mps: Option<f64>) -> Option<String> {
        let gusts = self.gust_mps();
        let with_gusts = if self.gust > 1.0 { format!(" (gusts {gusts:.1} m/s)") } else { String::new() };
        if let Some(max) = max_wind_mps.filter(|&m| gusts > m) {
            return Some(format!(
                "the wind of {:.1} m/s{with_gusts} is above its limit of {max} m/s (max_wind_mps)",
                self.speed_mps
            ));
        }
        let upwind = airspeed_mps - gusts;
        if upwind.is_nan() || upwind < self.min_ground_mps {
            return Some(format!(
                "into the wind of {:.1} m/s{with_gusts} its ground speed falls to {upwind:.1} m/s at {airspeed_mps} m/s \
                 of airspeed, below the floor of {} m/s (--min-ground-speed)",
                self.speed_mps, self.min_ground_mps
            ));
        }
        None
    }
}

/// The air a UAV flies in: its airspeed and the wind in the area's frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Airflow {
    /// Airspeed, metres per second.
    pub airspeed_mps: f64,
    /// The wind's velocity in the local frame, metres per second (`|w| < V`).
    pub wind: DVec2,
    /// The local frame's heading ([`crate::mission::Mission::heading_deg`]), for true tracks.
    pub heading_deg: f64,
    /// Seconds a metre of closed tour takes on average over all directions
    /// ([`Airflow::mean_s_per_m`], computed once).
    mean_s_per_m: f64,
    /// `1 / (V² − |w|²)`.
    inv_s2: f64,
}

impl Airflow {
    /// A UAV of `airspeed_mps` in the local `wind` of an area turned by `heading_deg`.
    pub fn new(airspeed_mps: f64, wind: DVec2, heading_deg: f64) -> Airflow {
        let (v, w) = (airspeed_mps, wind.length());
        let s2 = (v * v - w * w).max(f64::MIN_POSITIVE);
        let steps = 360;
        let sum: f64 = (0..steps)
            .map(|k| {
                let sin = (std::f64::consts::PI * (f64::from(k) + 0.5) / f64::from(steps)).sin();
                (v * v - w * w * sin * sin).max(0.0).sqrt()
            })
            .sum();
        Airflow { airspeed_mps, wind, heading_deg, mean_s_per_m: sum / f64::from(steps) / s2, inv_s2: 1.0 / s2 }
    }

    /// Seconds a metre of closed tour takes on average over all directions:
    /// the mean of the symmetric leg cost `√(V² − w_c²) / (V² − |w|²)`
    /// (module documentation), for estimates made before a tour is measured.
    pub fn mean_s_per_m(&self) -> f64 {
        self.mean_s_per_m
    }

    /// Ground speed along the track `dir` (any non-zero vector), metres per
    /// second: `√(V² − w_c²) + w_t` (see the module documentation).
    pub fn ground_speed_mps(&self, dir: DVec2) -> f64 {
        let u = dir.normalize_or_zero();
        let along = self.wind.dot(u);
        let cross = self.wind.perp_dot(u);
        (self.airspeed_mps * self.airspeed_mps - cross * cross).max(0.0).sqrt() + along
    }

    /// Seconds to fly straight from `a` to `b`: `|d| / g(û)`, computed as
    /// `(√(V²·|d|² − (w × d)²) − w·d) / (V² − |w|²)` (one square root).
    pub fn leg_s(&self, a: DVec2, b: DVec2) -> f64 {
        let d = b - a;
        let cross = self.wind.perp_dot(d);
        let v2 = self.airspeed_mps * self.airspeed_mps;
        ((v2 * d.length_squared() - cross * cross).max(0.0).sqrt() - self.wind.dot(d)) * self.inv_s2
    }

    /// `S = √(V² − |w|²)`: a closed tour takes at least its length over `S`.
    pub fn crosswind_speed_mps(&self) -> f64 {
        (self.airspeed_mps * self.airspeed_mps - self.wind.length_squared()).max(0.0).sqrt()
    }

    /// The stretch under which a closed tour's length is `S` times its time.
    pub fn stretch(&self) -> Stretch {
        let s = self.crosswind_speed_mps();
        Stretch { axis: self.wind.normalize_or_zero(), factor: if s > 0.0 { self.airspeed_mps / s } else { 1.0 } }
    }
}

/// A stretch of the plane along one axis (the wind's) by `factor ≥ 1`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stretch {
    /// The unit axis stretched.
    pub axis: DVec2,
    /// The factor, `V/S`.
    pub factor: f64,
}

impl Stretch {
    /// Point `p` stretched.
    pub fn apply(&self, p: DVec2) -> DVec2 {
        p + (self.factor - 1.0) * p.dot(self.axis) * self.axis
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_closed_tour_takes_its_stretched_length_over_the_crosswind_speed_both_ways() {
        let air = Airflow::new(12.0, Wind::new(7.0, 200.0).local(25.0), 25.0);
        let tour = [DVec2::ZERO, DVec2::new(300.0, 40.0), DVec2::new(120.0, 260.0), DVec2::new(-90.0, 110.0)];
        let time = |order: &[DVec2]| (0..order.len()).map(|k| air.leg_s(order[k], order[(k + 1) % order.len()])).sum();
        let forward: f64 = time(&tour);
        let mut back = tour;
        back.reverse();
        let stretch = air.stretch();
        let stretched: f64 =
            (0..4).map(|k| stretch.apply(tour[k]).distance(stretch.apply(tour[(k + 1) % 4]))).sum::<f64>();
        assert!((forward - time(&back)).abs() < 1e-9 * forward, "{forward} vs {}", time(&back));
        assert!((forward - stretched / air.crosswind_speed_mps()).abs() < 1e-9 * forward);
        // But each leg is asymmetric.
        assert!((air.leg_s(tour[0], tour[1]) - air.leg_s(tour[1], tour[0])).abs() > 1.0);
    }

    #[test]
    fn winds_parse_and_limits_refuse_with_the_reason() {
        let w = Wind::parse("8@270").unwrap();
        assert!((w.speed_mps - 8.0).abs() < 1e-12 && (w.from_deg - 270.0).abs() < 1e-12);
        // A westerly blows east.
        assert!((w.east_north() - DVec2::new(8.0, 0.0)).length() < 1e-12);
        for bad in ["8", "x@2", "8@400", "-1@0", "8@nan"] {
            assert!(Wind::parse(bad).is_err(), "{bad}");
        }
        let gusty = Wind { gust: 1.5, ..w };
        assert!(gusty.refusal(20.0, Some(10.0)).unwrap().contains("above its limit of 10 m/s"));
        assert!(gusty.refusal(13.0, None).unwrap().contains("falls to 1.0 m/s"));
        assert_eq!(gusty.refusal(20.0, Some(15.0)), None);
    }
}
