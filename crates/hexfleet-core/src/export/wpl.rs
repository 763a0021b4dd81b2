//! QGC WPL 110 waypoint files (Mission Planner, QGroundControl), one per
//! sortie (one per UAV without an endurance).
//!
//! A `QGC WPL 110` header, then one line per item with 12 tab-separated
//! fields: index, current, frame, command, param1–4, x = latitude,
//! y = longitude, z = altitude, autocontinue. Line 0 is the home position
//! (frame 0, absolute); the mission follows: take-off, one waypoint per cell
//! holding for the hover time, return to launch.

use std::fmt::Write as _;

use super::{ExportFile, Waypoints};

/// One `.waypoints` file per sortie.
pub fn files(w: &Waypoints<'_>) -> Vec<ExportFile> {
    let m = &w.mission;
    w.flights
        .iter()
        .map(|f| {
            let flight = &f.waypoints;
            let mut text = String::from("QGC WPL 110\n");
            let mut line =
                |index: usize, current: u8, frame: u8, command: u16, p1: f64, lat: f64, lon: f64, alt: f64| {
                    let _ = writeln!(
                        text,
                        "{index}\t{current}\t{frame}\t{command}\t{p1}\t0\t0\t0\t{lat:.7}\t{lon:.7}\t{alt:.2}\t1"
                    );
                };
            let home = flight[0].geo;
            line(0, 1, 0, 16, 0.0, home.lat_deg, home.lon_deg, 0.0);
            line(1, 0, 3, 22, 0.0, home.lat_deg, home.lon_deg, m.altitude_m);
            let cells = &flight[1..flight.len() - 1];
            for (k, wp) in cells.iter().enumerate() {
                let hold = if wp.detour { 0.0 } else { f.hover_s };
                line(k + 2, 0, 3, 16, hold, wp.geo.lat_deg, wp.geo.lon_deg, m.altitude_m);
            }
            line(cells.len() + 2, 0, 3, 20, 0.0, 0.0, 0.0, 0.0);
            ExportFile { name: format!("{}.waypoints", w.stem(f)), contents: text }
        })
        .collect()
}
