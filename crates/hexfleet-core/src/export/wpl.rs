//! QGC WPL 110 waypoint files (Mission Planner, QGroundControl), one per
//! sortie (one per UAV without an endurance).
//!
//! A `QGC WPL 110` header, then one line per item with 12 tab-separated
//! fields: index, current, frame, command, param1–4, x = latitude,
//! y = longitude, z = altitude, autocontinue. Line 0 is the home position
//! (frame 0, absolute: the base's terrain height over terrain, else 0); the
//! mission follows in the waypoints' frame (3 relative to home, 0 above
//! mean sea level, 10 above the terrain): take-off, one waypoint per cell
//! holding for the hover time (0 s at a bend or climb point), return to
//! launch.

use std::fmt::Write as _;

use super::{ExportFile, Waypoints};

/// One `.waypoints` file per sortie.
pub fn files(w: &Waypoints<'_>) -> Vec<ExportFile> {
    let frame = w.frame_alt.mav_frame() as u8;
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
            line(0, 1, 0, 16, 0.0, home.lat_deg, home.lon_deg, w.home_altitude_m(f));
            line(1, 0, frame, 22, 0.0, home.lat_deg, home.lon_deg, w.altitude_m(f, &flight[0]));
            let cells = &flight[1..flight.len() - 1];
            for (k, wp) in cells.iter().enumerate() {
                let hold = if wp.detour { 0.0 } else { f.hover_s };
                line(k + 2, 0, frame, 16, hold, wp.geo.lat_deg, wp.geo.lon_deg, w.altitude_m(f, wp));
            }
            line(cells.len() + 2, 0, frame, 20, 0.0, 0.0, 0.0, 0.0);
            ExportFile { name: format!("{}.waypoints", w.stem(f)), contents: text }
        })
        .collect()
}
