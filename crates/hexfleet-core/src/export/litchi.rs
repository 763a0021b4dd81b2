//! Litchi mission CSV files (Litchi's Mission Hub import), one per sortie
//! (one per UAV without an endurance).
//!
//! Litchi's columns: `latitude,longitude,altitude(m),heading(deg),
//! curvesize(m),rotationdir,gimbalmode,gimbalpitchangle`, fifteen
//! `actiontypeN,actionparamN` pairs, `altitudemode,speed(m/s),
//! poi_latitude,poi_longitude,poi_altitude(m),poi_altitudemode,
//! photo_timeinterval,photo_distinterval`. One row per cell, bend around a
//! no-fly zone and climb point, in flying order (Litchi takes off from the
//! base itself; its mission setting "finish action" should be "return to
//! home"). Action types: `-1` none, `0` stay for N ms (at most 32,767 ms
//! each: a longer hover takes several), `1` take a photo, `5` tilt the
//! camera to N°. With a camera each cell's row tilts the camera to the
//! setting's pitch, stays for the hover time and takes a photo; its
//! heading is the photos' (`0`–`360`°) and the gimbal mode "interpolate"
//! (2). Without one, a cell's row stays for the hover time, and the
//! heading points along the next leg. Altitudes are above the take-off
//! point (`altitudemode` 0), or above the ground (1) in the terrain
//! altitude frame. A sortie over 99 waypoints is cut into parts
//! (`…-pMM.csv`). A speed above Litchi's 15 m/s, or a hover longer than
//! the stays a row holds (13 × 32.767 s with a camera), is refused.

use std::fmt::Write as _;

use super::{AltitudeFrame, ExportError, ExportFile, Flight, Format, Waypoint, Waypoints};

/// Litchi's fastest speed, m/s.
const MAX_SPEED_MPS: f64 = 15.0;

/// The longest single "stay" action, milliseconds.
const MAX_STAY_MS: u32 = 32_767;
/// Actions a waypoint holds.
const ACTIONS: usize = 15;

/// One `.csv` per sortie (or part of one).
pub fn files(w: &Waypoints<'_>) -> Result<Vec<ExportFile>, ExportError> {
    // Stays fill the actions a tilt and a photo leave.
    let stays = if w.shot.is_some() { ACTIONS - 2 } else { ACTIONS };
    let longest_s = stays as f64 * f64::from(MAX_STAY_MS) / 1000.0;
    for f in &w.flights {
        if f.speed_mps > MAX_SPEED_MPS {
            return Err(ExportError::Speed {
                format: "Litchi",
                uav: f.uav,
                speed_mps: f.speed_mps,
                max_mps: MAX_SPEED_MPS,
            });
        }
        let hover_s = f.waypoints.iter().map(|wp| wp.hover_s).fold(f.hover_s, f64::max);
        if hover_s > longest_s {
            return Err(ExportError::LitchiHover { uav: f.uav, hover_s, longest_s });
        }
    }
    let mut header = String::from(
        "latitude,longitude,altitude(m),heading(deg),curvesize(m),rotationdir,gimbalmode,gimbalpitchangle",
    );
    for k in 1..=ACTIONS {
        let _ = write!(header, ",actiontype{k},actionparam{k}");
    }
    header.push_str(",altitudemode,speed(m/s),poi_latitude,poi_longitude,poi_altitude(m),poi_altitudemode,photo_timeinterval,photo_distinterval\n");
    let cap = Format::Litchi.cap(w.mission.firmware).unwrap_or(usize::MAX);
    let mut files = Vec::new();
    for f in &w.flights {
        for part in w.parts(f, cap) {
            let mut text = header.clone();
            for (k, wp) in part.waypoints.iter().enumerate() {
                // The next point flown, in this part or the next (or the landing).
                row(&mut text, w, f, wp, f.waypoints.get(part.start + k + 1));
            }
            files.push(ExportFile::text_file(w.part_name(f, &part, "csv"), text));
        }
    }
    Ok(files)
}

/// One waypoint's row.
fn row(text: &mut String, w: &Waypoints<'_>, f: &Flight, wp: &Waypoint, next: Option<&Waypoint>) {
    let (altitude, mode) = match w.frame_alt {
        AltitudeFrame::Terrain => (w.agl_m(wp), 1),
        AltitudeFrame::Relative | AltitudeFrame::Amsl => (w.relative_m(f, wp), 0),
    };
    let heading = match (w.shot, next) {
        (Some(shot), _) => shot.yaw_deg.rem_euclid(360.0),
        (None, Some(n)) if n.local_m != wp.local_m => {
            let d = n.local_m - wp.local_m;
            // Local x points 90° + heading from north, local y heading.
            (w.mission.heading_deg + 90.0 - d.y.atan2(d.x).to_degrees()).rem_euclid(360.0)
        }
        _ => 0.0,
    };
    let (gimbal_mode, pitch) = w.shot.map_or((0, 0.0), |s| (2, s.pitch_deg));
    let mut actions: Vec<(i32, f64)> = Vec::new();
    if !wp.detour {
        if w.shot.is_some() {
            actions.push((5, pitch));
        }
        let mut stay_ms = (wp.hover_s * 1000.0).round() as u32;
        while stay_ms > 0 && actions.len() < ACTIONS - usize::from(wp.photo) {
            let ms = stay_ms.min(MAX_STAY_MS);
            actions.push((0, f64::from(ms)));
            stay_ms -= ms;
        }
        if wp.photo {
            actions.push((1, 0.0));
        }
    }
    actions.resize(ACTIONS, (-1, 0.0));
    let _ = write!(
        text,
        "{:.7},{:.7},{altitude:.2},{heading:.1},0,0,{gimbal_mode},{pitch}",
        wp.geo.lat_deg, wp.geo.lon_deg
    );
    for (kind, param) in actions {
        let _ = write!(text, ",{kind},{param}");
    }
    let _ = writeln!(text, ",{mode},{},0,0,0,0,-1,-1", f.speed_mps);
}
