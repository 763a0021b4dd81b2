//! The MAVLink mission items of one part of a flight, shared by the
//! QGroundControl `.plan` and WPL writers.

use super::{Flight, Part, Waypoints};
use crate::mission::Firmware;

pub(crate) const MAV_CMD_NAV_WAYPOINT: u16 = 16;
const MAV_CMD_NAV_LOITER_TIME: u16 = 19;
pub(crate) const MAV_CMD_NAV_RETURN_TO_LAUNCH: u16 = 20;
pub(crate) const MAV_CMD_NAV_TAKEOFF: u16 = 22;
const MAV_CMD_CONDITION_YAW: u16 = 115;
const MAV_CMD_DO_CHANGE_SPEED: u16 = 178;
const MAV_CMD_DO_DIGICAM_CONTROL: u16 = 203;
const MAV_CMD_DO_MOUNT_CONTROL: u16 = 205;
const MAV_CMD_DO_GIMBAL_MANAGER_PITCHYAW: u16 = 1000;
const MAV_CMD_IMAGE_START_CAPTURE: u16 = 2000;
/// `MAV_FRAME_MISSION`: the frame of commands without a position.
const MAV_FRAME_MISSION: u32 = 2;
/// `MAV_MOUNT_MODE_MAVLINK_TARGETING`.
const MAV_MOUNT_MODE_MAVLINK_TARGETING: f64 = 2.0;

/// One mission item: its command, frame and 7 params (NaN: unset).
pub(crate) struct Item {
    /// The `MAV_CMD`.
    pub command: u16,
    /// The `MAV_FRAME`.
    pub frame: u32,
    /// Params 1–7 (5–7 latitude, longitude, altitude for positions).
    pub params: [f64; 7],
    /// The cell whose hover ends when this item is done: a cell's
    /// waypoint, or with ArduPilot's camera items its loiter (for reading
    /// a flight log back, [`crate::replan`]).
    pub cell: Option<crate::cells::CellId>,
}

impl Item {
    /// Whether params 5–7 are a position.
    pub fn positional(&self) -> bool {
        matches!(self.command, MAV_CMD_NAV_WAYPOINT | MAV_CMD_NAV_TAKEOFF | MAV_CMD_NAV_LOITER_TIME)
    }
}

/// The items of `part` of `f`: take-off (first part), in a wind the
/// cruise airspeed (`DO_CHANGE_SPEED`, speed type airspeed), the gimbal's pitch
/// (with a camera), one waypoint per point holding the hover time over a
/// cell, a capture after each photo waypoint, return to launch (last part).
///
/// PX4 runs the capture after the waypoint's hold, still over the cell.
/// ArduPilot starts the commands after a waypoint only once its hold is
/// over, flying on at the same moment: there a photo waypoint holds 0 s,
/// then `CONDITION_YAW` turns to the photos' heading, `DO_DIGICAM_CONTROL`
/// shoots, and a `NAV_LOITER_TIME` at the same point holds the hover time
/// (the commands run while the UAV stays there).
pub(crate) fn items(w: &Waypoints<'_>, f: &Flight, part: &Part<'_>) -> Vec<Item> {
    let frame = w.frame_alt.mav_frame();
    let ardupilot = w.mission.firmware == Firmware::ArduPilot;
    let mut out = Vec::with_capacity(part.waypoints.len() * 3 + 3);
    let nan = f64::NAN;
    if part.first() {
        let home = f.waypoints[0];
        let alt = w.altitude_m(f, &home);
        out.push(Item {
            command: MAV_CMD_NAV_TAKEOFF,
            frame,
            params: [0.0, 0.0, 0.0, nan, home.geo.lat_deg, home.geo.lon_deg, alt],
            cell: None,
        });
    }
    if windy(w) {
        // In a wind the planned speed is the airspeed (speed type 0), the
        // ground speed each leg then makes is the wind's.
        let params = [0.0, f.speed_mps, -1.0, 0.0, 0.0, 0.0, 0.0];
        out.push(Item { command: MAV_CMD_DO_CHANGE_SPEED, frame: MAV_FRAME_MISSION, params, cell: None });
    }
    if let Some(shot) = w.shot {
        let (command, params) = if ardupilot {
            (MAV_CMD_DO_MOUNT_CONTROL, [shot.pitch_deg, 0.0, 0.0, 0.0, 0.0, 0.0, MAV_MOUNT_MODE_MAVLINK_TARGETING])
        } else {
            (MAV_CMD_DO_GIMBAL_MANAGER_PITCHYAW, [shot.pitch_deg, 0.0, nan, nan, 0.0, 0.0, 0.0])
        };
        out.push(Item { command, frame: MAV_FRAME_MISSION, params, cell: None });
    }
    let mut shots = 0.0;
    for wp in part.waypoints {
        let hold = if wp.detour || (ardupilot && wp.photo) { 0.0 } else { wp.hover_s };
        // With a camera every point keeps the photos' heading.
        let yaw = w.shot.map_or(nan, |shot| shot.yaw_deg);
        let alt = w.altitude_m(f, wp);
        let cell = (!wp.detour).then_some(wp.cell);
        out.push(Item {
            command: MAV_CMD_NAV_WAYPOINT,
            frame,
            params: [hold, 0.0, 0.0, yaw, wp.geo.lat_deg, wp.geo.lon_deg, alt],
            cell: cell.filter(|_| !(ardupilot && wp.photo)),
        });
        if !wp.photo {
            continue;
        }
        shots += 1.0;
        if ardupilot {
            let heading = yaw.rem_euclid(360.0);
            let (yaw_item, digicam) = ([heading, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0]);
            out.push(Item { command: MAV_CMD_CONDITION_YAW, frame: MAV_FRAME_MISSION, params: yaw_item, cell: None });
            out.push(Item {
                command: MAV_CMD_DO_DIGICAM_CONTROL,
                frame: MAV_FRAME_MISSION,
                params: digicam,
                cell: None,
            });
            // Loiter turns 0 (a copter), heading 0 (hold), no exit radius.
            let params = [wp.hover_s, 0.0, 0.0, 0.0, wp.geo.lat_deg, wp.geo.lon_deg, alt];
            out.push(Item { command: MAV_CMD_NAV_LOITER_TIME, frame, params, cell });
        } else {
            let params = [0.0, 0.0, 1.0, shots, 0.0, 0.0, 0.0];
            out.push(Item { command: MAV_CMD_IMAGE_START_CAPTURE, frame: MAV_FRAME_MISSION, params, cell: None });
        }
    }
    if part.last() {
        out.push(Item { command: MAV_CMD_NAV_RETURN_TO_LAUNCH, frame, params: [0.0; 7], cell: None });
    }
    out
}

/// Waypoints per mission file within `cap` items: each point takes one
/// item, two with a PX4 capture, four with ArduPilot's yaw, capture and loiter;
/// take-off, gimbal and return take at most three (four with a wind's speed item).
pub(crate) fn per_part(w: &Waypoints<'_>, cap: usize) -> usize {
    let per_point = match (w.shot, w.mission.firmware) {
        (None, _) => 1,
        (Some(_), Firmware::Px4) => 2,
        (Some(_), Firmware::ArduPilot) => 4,
    };
    (cap.saturating_sub(if windy(w) { 4 } else { 3 }) / per_point).max(1)
}

/// Whether the missions fly in a wind (and say their speed is an airspeed).
fn windy(w: &Waypoints<'_>) -> bool {
    w.mission.wind.is_some_and(|wind| !wind.is_calm())
}

/// One item of a MAVLink mission as the vehicle numbers it (the home
/// position is item 0, so the file's first item is 1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MissionItem {
    /// Its sequence number on the vehicle.
    pub seq: u16,
    /// The `MAV_CMD`.
    pub command: u16,
    /// Latitude and longitude of a positional item, degrees.
    pub position: Option<(f64, f64)>,
    /// The cell whose hover is over once this item is done.
    pub cell: Option<crate::cells::CellId>,
}

/// One mission file's items: UAV, sortie (1-based), part (1-based).
#[derive(Debug, Clone, PartialEq)]
pub struct MavMission {
    /// The UAV.
    pub uav: usize,
    /// The sortie, 1-based.
    pub sortie: usize,
    /// The part of the sortie, 1-based.
    pub part: usize,
    /// Its items, home (0) not included.
    pub items: Vec<MissionItem>,
}

/// The MAVLink missions that the `.plan` and WPL exports of `w` hold, in
/// flying order for each UAV (the same items and numbering in both).
pub fn missions(w: &Waypoints<'_>) -> Vec<MavMission> {
    let cap = super::Format::Qgc.cap(w.mission.firmware).unwrap_or(usize::MAX);
    let mut out = Vec::new();
    for f in &w.flights {
        for part in w.parts(f, per_part(w, cap)) {
            let items = items(w, f, &part)
                .iter()
                .enumerate()
                .map(|(i, item)| MissionItem {
                    seq: u16::try_from(i + 1).unwrap_or(u16::MAX),
                    command: item.command,
                    position: item.positional().then_some((item.params[4], item.params[5])),
                    cell: item.cell,
                })
                .collect();
            out.push(MavMission { uav: f.uav, sortie: f.sortie, part: part.index, items });
        }
    }
    out
}
