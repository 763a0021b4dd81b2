//! QGC WPL 110 waypoint files (Mission Planner, QGroundControl), one per
//! sortie (one per UAV without an endurance).
//!
//! A `QGC WPL 110` header, then one line per item with 12 tab-separated
//! fields: index, current, frame, command, param1–4, x = latitude,
//! y = longitude, z = altitude, autocontinue. Line 0 is the home position
//! (frame 0, absolute: the base's terrain height over terrain, else 0); the
//! mission follows (the `mavlink` items, as in the `.plan` files) in the
//! waypoints' frame (3 relative to home, 0 above mean sea level, 10 above
//! the terrain): take-off, one waypoint per cell holding for the hover time
//! (0 s at a bend or climb point), return to launch; with a camera the
//! gimbal and capture commands (frame 2). Unset params are written 0. A
//! sortie over the format's cap is cut into parts (`…-pMM.waypoints`).

use std::fmt::Write as _;

use super::mavlink::{self, Item};
use super::{ExportFile, Format, Waypoints};

/// One `.waypoints` file per sortie (or part of one).
pub fn files(w: &Waypoints<'_>) -> Vec<ExportFile> {
    let cap = Format::Wpl.cap(w.mission.firmware).unwrap_or(usize::MAX);
    let mut files = Vec::new();
    for f in &w.flights {
        let home = f.waypoints[0].geo;
        for part in w.parts(f, mavlink::per_part(w, cap)) {
            let mut text = String::from("QGC WPL 110\n");
            let mut line = |index: usize, current: u8, item: &Item| {
                let p = item.params.map(|x| if x.is_nan() { 0.0 } else { x });
                let _ = writeln!(
                    text,
                    "{index}\t{current}\t{}\t{}\t{}\t{}\t{}\t{}\t{:.7}\t{:.7}\t{:.2}\t1",
                    item.frame, item.command, p[0], p[1], p[2], p[3], p[4], p[5], p[6]
                );
            };
            let params = [0.0, 0.0, 0.0, 0.0, home.lat_deg, home.lon_deg, w.home_altitude_m(f)];
            line(0, 1, &Item { command: mavlink::MAV_CMD_NAV_WAYPOINT, frame: 0, params, cell: None });
            for (k, item) in mavlink::items(w, f, &part).iter().enumerate() {
                line(k + 1, 0, item);
            }
            files.push(ExportFile::text_file(w.part_name(f, &part, "waypoints"), text));
        }
    }
    files
}
