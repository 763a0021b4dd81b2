//! One CSV row per waypoint of every sortie of every UAV.
//!
//! Columns: `uav,sortie,seq,cell,x_m,y_m,lat,lon,alt_m,eta_s,kind`. Each
//! sortie (1-based) starts and ends at the sink (altitude 0 there); `seq`
//! counts within the sortie; `eta_s` is the estimated arrival time from the
//! sortie's take-off (flying at cruise speed, hovering over each
//! cell); `kind` is `takeoff`, `cell`, `detour` (a turn point around a no-fly
//! zone on the way to `cell`) or `land`.

use std::fmt::Write as _;

use super::{ExportFile, Waypoints};

/// The fleet's `waypoints.csv`.
pub fn file(w: &Waypoints<'_>) -> ExportFile {
    let mut text = String::from("uav,sortie,seq,cell,x_m,y_m,lat,lon,alt_m,eta_s,kind\n");
    for f in &w.flights {
        let (uav, sortie, flight) = (f.uav, f.sortie, &f.waypoints);
        let last = flight.len() - 1;
        for (seq, wp) in flight.iter().enumerate() {
            let alt = if seq == 0 || seq == last { 0.0 } else { w.mission.altitude_m };
            let kind = match seq {
                0 => "takeoff",
                _ if seq == last => "land",
                _ if wp.detour => "detour",
                _ => "cell",
            };
            let _ = writeln!(
                text,
                "{uav},{sortie},{seq},{},{:.2},{:.2},{:.7},{:.7},{alt:.2},{:.1},{kind}",
                wp.cell, wp.local_m.x, wp.local_m.y, wp.geo.lat_deg, wp.geo.lon_deg, wp.eta_s
            );
        }
    }
    ExportFile { name: "waypoints.csv".into(), contents: text }
}
