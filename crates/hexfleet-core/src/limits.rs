//! The limits of every scenario input, in one place.
//!
//! The core's validation ([`crate::Scenario::prepare`], [`crate::mission::Mission::validate`],
//! [`crate::starts::start_cells`]) refuses what lies outside these ranges, and the
//! app's widgets offer exactly these ranges, so that a value the core accepts
//! (from a file, say) is never changed by merely being shown.

use std::ops::RangeInclusive;

use crate::error::PlanError;

/// Most cells a grid may hold.
pub const MAX_CELLS: usize = 2_000_000;
/// Most UAVs a scenario may have.
pub const MAX_UAVS: usize = 256;
/// How far from the local origin a base may lie, metres (either axis).
pub const MAX_BASE_OFFSET_M: f64 = 1_000_000.0;
/// Number of UAVs.
pub const UAVS: RangeInclusive<usize> = 1..=MAX_UAVS;
/// Area length and width, metres.
pub const SIDE_M: RangeInclusive<f64> = 0.1..=1_000_000.0;
/// Hexagon circumradius (sensing range), metres.
pub const RADIUS_M: RangeInclusive<f64> = 0.01..=100_000.0;
/// Latitude of the local origin, degrees.
pub const LATITUDE_DEG: RangeInclusive<f64> = -89.0..=89.0;
/// Longitude of the local origin, degrees.
pub const LONGITUDE_DEG: RangeInclusive<f64> = -180.0..=180.0;
/// Heading of the area, degrees clockwise from "x points east".
pub const HEADING_DEG: RangeInclusive<f64> = -360.0..=360.0;
/// Flight altitude above the sink, metres.
pub const ALTITUDE_M: RangeInclusive<f64> = 0.1..=10_000.0;
/// Cruise speed, metres per second.
pub const SPEED_MPS: RangeInclusive<f64> = 0.1..=200.0;
/// Climb and descent speeds, metres per second.
pub const VERTICAL_MPS: RangeInclusive<f64> = 0.1..=50.0;
/// Hover time over each cell, seconds.
pub const HOVER_S: RangeInclusive<f64> = 0.0..=3600.0;

/// Endurance of a UAV (seconds of flight per battery, hover included).
pub const ENDURANCE_S: RangeInclusive<f64> = 1.0..=86_400.0;
/// Time at the sink between two sorties (battery swap), seconds.
pub const TURNAROUND_S: RangeInclusive<f64> = 0.0..=86_400.0;
/// Fraction of the endurance kept unused.
pub const RESERVE: RangeInclusive<f64> = 0.0..=0.9;

/// Most batteries a UAV may have.
pub const MAX_BATTERIES: u32 = 1000;
/// Time to charge a battery, seconds.
pub const CHARGE_S: RangeInclusive<f64> = 0.0..=604_800.0;
/// Most landing pads at a base.
pub const MAX_PADS: u32 = 256;
/// Minimum interval between two movements on one pad, seconds.
pub const PAD_INTERVAL_S: RangeInclusive<f64> = 0.0..=86_400.0;
/// The latest moment of a mission, seconds from its start (30 days).
pub const MISSION_TIME_S: RangeInclusive<f64> = 0.0..=2_592_000.0;

/// Clearance kept around no-fly zones, metres.
pub const NO_FLY_MARGIN_M: RangeInclusive<f64> = 0.0..=10_000.0;

/// Wind speed, metres per second.
pub const WIND_MPS: RangeInclusive<f64> = 0.0..=100.0;
/// The direction the wind blows from, degrees clockwise from north.
pub const WIND_FROM_DEG: RangeInclusive<f64> = 0.0..=360.0;
/// Gust factor of the wind.
pub const GUST: RangeInclusive<f64> = 1.0..=3.0;
/// The floor on a leg's ground speed, metres per second.
pub const MIN_GROUND_MPS: RangeInclusive<f64> = 0.1..=100.0;
/// The most wind a UAV type may fly in, metres per second.
pub const MAX_WIND_MPS: RangeInclusive<f64> = 0.1..=100.0;

/// Returns `value` if it is finite and within `range`, else an error naming `field`.
pub fn check(field: &'static str, value: f64, range: &RangeInclusive<f64>, unit: &str) -> Result<f64, PlanError> {
    if !value.is_finite() {
        return Err(PlanError::InvalidValue { field, value, reason: "must be a finite number".into() });
    }
    if !range.contains(&value) {
        let reason = format!("must be within {} to {}{unit}", range.start(), range.end());
        return Err(PlanError::InvalidValue { field, value, reason });
    }
    Ok(value)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_outside_a_range_name_the_field_and_the_range() {
        assert_eq!(check("radius_m", 20.0, &RADIUS_M, " m"), Ok(20.0));
        assert_eq!(check("radius_m", 0.01, &RADIUS_M, " m"), Ok(0.01));
        let Err(PlanError::InvalidValue { field, reason, .. }) = check("radius_m", 0.0, &RADIUS_M, " m") else {
            panic!("0 m accepted");
        };
        assert_eq!((field, reason.as_str()), ("radius_m", "must be within 0.01 to 100000 m"));
        assert!(check("hover_s", f64::NAN, &HOVER_S, " s").is_err());
        assert!(check("hover_s", f64::INFINITY, &HOVER_S, " s").is_err());
    }
}
