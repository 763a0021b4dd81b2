//! QGroundControl `.plan` files (JSON), one per sortie (one per UAV without an endurance).
//!
//! Layout as QGroundControl's plan file format documents it: `fileType`
//! "Plan", `version` 1, `groundStation`, a `mission` (version 2) of
//! SimpleItems, and `geoFence` / `rallyPoints` (version 2, empty), which
//! QGroundControl's loader requires. Items: TAKEOFF (22) over the sink, one
//! WAYPOINT (16) per cell holding for the hover time (and one, holding 0 s,
//! per bend around a no-fly zone or climb point over terrain), RTL (20).
//! Every item has the waypoints' frame (3, altitude relative to home,
//! without terrain; over terrain 0, above mean sea level, by default, or 3,
//! or 10, above the terrain) and 7 params with latitude, longitude and
//! altitude in params 5–7; the planned home position has the base's
//! terrain height.

use serde_json::{Value, json};

use super::{ExportFile, Waypoints, deg7};

const MAV_CMD_NAV_WAYPOINT: u32 = 16;
const MAV_CMD_NAV_RETURN_TO_LAUNCH: u32 = 20;
const MAV_CMD_NAV_TAKEOFF: u32 = 22;
/// `MAV_TYPE_QUADROTOR`.
const VEHICLE_QUADROTOR: u32 = 2;

fn item(jump_id: usize, command: u32, frame: u32, params: [Value; 7]) -> Value {
    json!({
        "type": "SimpleItem",
        "autoContinue": true,
        "command": command,
        "doJumpId": jump_id,
        "frame": frame,
        "params": Value::Array(params.into()),
    })
}

/// One `.plan` per sortie.
pub fn files(w: &Waypoints<'_>) -> Vec<ExportFile> {
    let m = &w.mission;
    let frame = w.frame_alt.mav_frame();
    w.flights
        .iter()
        .map(|f| {
            let flight = &f.waypoints;
            let home = flight[0].geo;
            let (lat, lon) = (deg7(home.lat_deg), deg7(home.lon_deg));
            let alt = |wp| json!((w.altitude_m(f, wp) * 100.0).round() / 100.0);
            let mut items = vec![item(
                1,
                MAV_CMD_NAV_TAKEOFF,
                frame,
                [json!(0), json!(0), json!(0), Value::Null, json!(lat), json!(lon), alt(&flight[0])],
            )];
            for wp in &flight[1..flight.len() - 1] {
                items.push(item(
                    items.len() + 1,
                    MAV_CMD_NAV_WAYPOINT,
                    frame,
                    [
                        json!(if wp.detour { 0.0 } else { f.hover_s }),
                        json!(0),
                        json!(0),
                        Value::Null,
                        json!(deg7(wp.geo.lat_deg)),
                        json!(deg7(wp.geo.lon_deg)),
                        alt(wp),
                    ],
                ));
            }
            items.push(item(items.len() + 1, MAV_CMD_NAV_RETURN_TO_LAUNCH, frame, std::array::from_fn(|_| json!(0))));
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
            ExportFile { name: format!("{}.plan", w.stem(f)), contents }
        })
        .collect()
}
