//! QGroundControl `.plan` files (JSON), one per sortie (one per UAV without an endurance).
//!
//! Layout as QGroundControl's plan file format documents it: `fileType`
//! "Plan", `version` 1, `groundStation`, a `mission` (version 2) of
//! SimpleItems only (no survey complex items, so that any MAVLink stack
//! imports it), and `geoFence` / `rallyPoints` (version 2, empty), which
//! QGroundControl's loader requires. Items: TAKEOFF (22) over the sink, one
//! WAYPOINT (16) per cell holding for the hover time (and one, holding 0 s,
//! per bend around a no-fly zone or climb point over terrain), RTL (20);
//! with a camera, the gimbal command after take-off and a capture after
//! each cell's waypoint, whose yaw (param 4) is the photo's heading
//! (the `mavlink` items). Every positional item has the waypoints' frame
//! (3, altitude relative to home, without terrain; over terrain 0, above
//! mean sea level, by default, or 3, or 10, above the terrain), the others
//! frame 2; params 5–7 hold latitude, longitude and altitude; unset params
//! are `null`. The planned home position has the base's terrain height. A
//! sortie over the format's cap is cut into parts (`…-pMM.plan`).

use serde_json::{Value, json};

use super::mavlink::{self, Item, MAV_CMD_NAV_WAYPOINT};
use super::{ExportFile, Format, Waypoints, deg7};

/// `MAV_TYPE_QUADROTOR`.
const VEHICLE_QUADROTOR: u32 = 2;

/// A param as QGroundControl writes it: `null` when unset, positions
/// rounded (7 decimals, altitude to the centimetre), whole numbers as integers.
fn param(item: &Item, i: usize) -> Value {
    let x = item.params[i];
    if x.is_nan() {
        return Value::Null;
    }
    match i {
        4 | 5 if item.positional() => json!(deg7(x)),
        6 if item.positional() => json!((x * 100.0).round() / 100.0),
        0 if item.command == MAV_CMD_NAV_WAYPOINT => json!(x),
        _ if x.fract() == 0.0 && x.abs() < 1e15 => json!(x as i64),
        _ => json!(x),
    }
}

/// One `.plan` per sortie (or part of one).
pub fn files(w: &Waypoints<'_>) -> Vec<ExportFile> {
    let m = &w.mission;
    let cap = Format::Qgc.cap(m.firmware).unwrap_or(usize::MAX);
    let mut files = Vec::new();
    for f in &w.flights {
        let home = f.waypoints[0].geo;
        let (lat, lon) = (deg7(home.lat_deg), deg7(home.lon_deg));
        for part in w.parts(f, mavlink::per_part(w, cap)) {
            let items: Vec<Value> = mavlink::items(w, f, &part)
                .iter()
                .enumerate()
                .map(|(k, item)| {
                    json!({
                        "type": "SimpleItem",
                        "autoContinue": true,
                        "command": item.command,
                        "doJumpId": k + 1,
                        "frame": item.frame,
                        "params": (0..7).map(|i| param(item, i)).collect::<Vec<_>>(),
                    })
                })
                .collect();
            let plan = json!({
                "fileType": "Plan",
                "version": 1,
                "groundStation": "QGroundControl",
                "mission": {
                    "version": 2,
                    "firmwareType": m.firmware.mav_autopilot(),
                    "vehicleType": VEHICLE_QUADROTOR,
                    "cruiseSpeed": f.speed_mps,
                    "hoverSpeed": f.speed_mps,
                    "plannedHomePosition": [lat, lon, f.home_amsl_m.map_or(json!(0), |h| json!(h))],
                    "items": items,
                },
                "geoFence": { "version": 2, "circles": [], "polygons": [] },
                "rallyPoints": { "version": 2, "points": [] },
            });
            let mut contents = serde_json::to_string_pretty(&plan).unwrap_or_default();
            contents.push('\n');
            files.push(ExportFile::text_file(w.part_name(f, &part, "plan"), contents));
        }
    }
    files
}
