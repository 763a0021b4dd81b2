//! Mission parameters: where the area is on Earth and how the UAVs fly it.

use serde::{Deserialize, Serialize};

use crate::wind::Wind;

use crate::error::PlanError;
use crate::limits;

/// The autopilot firmware a mission is written for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Firmware {
    /// PX4 (`MAV_AUTOPILOT_PX4` = 12).
    #[default]
    Px4,
    /// ArduPilot (`MAV_AUTOPILOT_ARDUPILOTMEGA` = 3).
    #[cfg_attr(feature = "clap", value(name = "ardupilot"))]
    ArduPilot,
}

impl Firmware {
    /// Every firmware, in display order.
    pub const ALL: [Firmware; 2] = [Firmware::Px4, Firmware::ArduPilot];

    /// The MAVLink `MAV_AUTOPILOT` value.
    pub fn mav_autopilot(self) -> u32 {
        match self {
            Firmware::Px4 => 12,
            Firmware::ArduPilot => 3,
        }
    }

    /// The firmware's name.
    pub fn name(self) -> &'static str {
        match self {
            Firmware::Px4 => "PX4",
            Firmware::ArduPilot => "ArduPilot",
        }
    }
}

/// Climb speed when none is given, m/s (PX4's default `MPC_Z_VEL_MAX_UP`).
pub const DEFAULT_CLIMB_MPS: f64 = 3.0;
/// Descent speed when none is given, m/s (PX4's default `MPC_Z_VEL_MAX_DN`).
pub const DEFAULT_DESCENT_MPS: f64 = 1.5;

/// Geo-reference and flight parameters of a scenario.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Mission {
    /// Latitude of the area's south-west corner (the local origin), degrees.
    pub origin_lat_deg: f64,
    /// Longitude of the area's south-west corner, degrees.
    pub origin_lon_deg: f64,
    /// Rotation of the area, degrees clockwise from "x points east" (0: x east, y north).
    pub heading_deg: f64,
    /// Flight altitude, metres: above the base (take-off point), or with an
    /// elevation model in altitude mode `agl`, above the ground under each
    /// waypoint (AGL).
    pub altitude_m: f64,
    /// Cruise airspeed of a uniform fleet, metres per second (its speed
    /// over the ground in calm air).
    pub speed_mps: f64,
    /// Climb speed of a uniform fleet, metres per second.
    pub climb_mps: f64,
    /// Descent speed of a uniform fleet, metres per second.
    pub descent_mps: f64,
    /// Hover (data collection) time over each cell, seconds.
    pub hover_s: f64,
    /// The autopilot the exported missions are for.
    pub firmware: Firmware,
    /// The wind over the field during the mission; `None`: calm air.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wind: Option<Wind>,
}

impl Default for Mission {
    /// A plausible small-quadrotor mission at the paper's home, Paris.
    fn default() -> Mission {
        Mission {
            origin_lat_deg: 48.8566,
            origin_lon_deg: 2.3522,
            heading_deg: 0.0,
            altitude_m: 30.0,
            speed_mps: 10.0,
            climb_mps: DEFAULT_CLIMB_MPS,
            descent_mps: DEFAULT_DESCENT_MPS,
            hover_s: 5.0,
            firmware: Firmware::Px4,
            wind: None,
        }
    }
}

impl Mission {
    /// Checks every parameter, naming the first one out of range.
    pub fn validate(&self) -> Result<(), PlanError> {
        let m = self;
        limits::check("origin_lat_deg", m.origin_lat_deg, &limits::LATITUDE_DEG, "°")?;
        limits::check("origin_lon_deg", m.origin_lon_deg, &limits::LONGITUDE_DEG, "°")?;
        limits::check("heading_deg", m.heading_deg, &limits::HEADING_DEG, "°")?;
        limits::check("altitude_m", m.altitude_m, &limits::ALTITUDE_M, " m")?;
        limits::check("speed_mps", m.speed_mps, &limits::SPEED_MPS, " m/s")?;
        limits::check("climb_mps", m.climb_mps, &limits::VERTICAL_MPS, " m/s")?;
        limits::check("descent_mps", m.descent_mps, &limits::VERTICAL_MPS, " m/s")?;
        limits::check("hover_s", m.hover_s, &limits::HOVER_S, " s")?;
        if let Some(w) = &m.wind {
            w.validate()?;
        }
        Ok(())
    }

    /// Estimated flight time of a tour: `distance / speed + hover × cells`, seconds.
    pub fn flight_time_s(&self, distance_m: f64, cells: usize) -> f64 {
        distance_m / self.speed_mps + self.hover_s * cells as f64
    }
}
