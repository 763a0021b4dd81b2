//! One CSV row per waypoint of every sortie of every UAV.
//!
//! Columns: `uav,sortie,seq,cell,x_m,y_m,lat,lon,alt_m,eta_s,kind`. Each
//! sortie (1-based) starts and ends at the sink (altitude 0 there); `seq`
//! counts within the sortie; `eta_s` is the estimated arrival time from the
//! sortie's take-off (flying at cruise speed, in a wind at each leg's
//! ground speed, hovering over each cell); `kind` is `takeoff`, `cell`, `detour` (a turn point around a no-fly
//! zone on the way to `cell`), `climb` (a climb point over terrain) or
//! `land`. A plan flown over terrain adds `terrain_m`, `alt_amsl_m` and
//! `alt_agl_m` (the ground under each point, its altitude above mean sea
//! level and above the ground); its `alt_m` is above the base's ground.
//! The last column, `flown`, is left empty: a crew fills in `1` for each
//! cell flown, and the file then tells a re-plan what was flown
//! ([`crate::replan::read_csv_log`]).

use std::fmt::Write as _;

use super::{ExportFile, Waypoints};

/// The fleet's `waypoints.csv`.
pub fn file(w: &Waypoints<'_>) -> ExportFile {
    let terrain = w.plan.terrain.is_some();
    let mut text = String::from("uav,sortie,seq,cell,x_m,y_m,lat,lon,alt_m,eta_s,kind");
    text.push_str(if terrain { ",terrain_m,alt_amsl_m,alt_agl_m,flown\n" } else { ",flown\n" });
    for f in &w.flights {
        let (uav, sortie, flight) = (f.uav, f.sortie, &f.waypoints);
        let last = flight.len() - 1;
        for (seq, wp) in flight.iter().enumerate() {
            let ends = seq == 0 || seq == last;
            let home = f.home_amsl_m.unwrap_or(0.0);
            let alt = match wp.alt_amsl_m {
                _ if ends => 0.0,
                Some(amsl) => amsl - home,
                None => w.mission.altitude_m,
            };
            let kind = match seq {
                0 => "takeoff",
                _ if seq == last => "land",
                _ if wp.climb => "climb",
                _ if wp.detour => "detour",
                _ => "cell",
            };
            let _ = write!(
                text,
                "{uav},{sortie},{seq},{},{:.2},{:.2},{:.7},{:.7},{alt:.2},{:.1},{kind}",
                wp.cell, wp.local_m.x, wp.local_m.y, wp.geo.lat_deg, wp.geo.lon_deg, wp.eta_s
            );
            if let (Some(ground), Some(amsl)) = (wp.terrain_m, wp.alt_amsl_m) {
                // On the ground at take-off and landing.
                let amsl = if ends { ground } else { amsl };
                let _ = write!(text, ",{ground:.2},{amsl:.2},{:.2}", amsl - ground);
            }
            text.push_str(",\n");
        }
    }
    ExportFile::text_file("waypoints.csv".into(), text)
}
