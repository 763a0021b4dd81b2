//! KML 2.2: cells as polygons coloured per UAV, sorties as line strings.
//! Coordinates are `longitude,latitude,altitude` as KML requires: the
//! sorties `relativeToGround` at the mission's altitude without terrain,
//! `absolute` (above mean sea level, climb points included) over terrain;
//! a sortie's line starts and ends on the ground at its base.

use std::fmt::Write as _;

use super::{ExportFile, Waypoints};
use crate::grid::CellId;
use crate::palette;

/// KML colours are `aabbggrr` hexadecimal.
fn kml_color([r, g, b, _]: palette::Rgba8, alpha: u8) -> String {
    format!("{alpha:02x}{b:02x}{g:02x}{r:02x}")
}

/// The fleet's `plan.kml`.
pub fn file(w: &Waypoints<'_>) -> ExportFile {
    let plan = w.plan;
    let mut k = String::new();
    k.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    k.push_str("<kml xmlns=\"http://www.opengis.net/kml/2.2\">\n<Document>\n<name>hexfleet plan</name>\n");
    let uavs = plan.tours.len();
    for uav in 0..uavs {
        let _ = writeln!(
            k,
            "<Style id=\"uav{uav}\"><LineStyle><color>{}</color><width>3</width></LineStyle><PolyStyle><color>{}</color></PolyStyle></Style>",
            kml_color(palette::tour_color(uav), 0xff),
            kml_color(palette::uav_color(uav), 0x99),
        );
    }
    let _ = writeln!(
        k,
        "<Style id=\"sink\"><PolyStyle><color>{}</color></PolyStyle></Style>",
        kml_color(palette::SINK, 0xcc)
    );
    if plan.area.is_some() {
        k.push_str("<Style id=\"nofly\"><LineStyle><color>ff2020d0</color><width>2</width></LineStyle><PolyStyle><color>552020d0</color></PolyStyle></Style>\n");
    }
    k.push_str("<Folder><name>Cells</name>\n");
    for cell in 0..plan.cells.len() as CellId {
        let style = match plan.owner[cell as usize] {
            Some(uav) => format!("uav{uav}"),
            None => "sink".into(),
        };
        let coords: Vec<String> =
            w.cell_ring(cell).iter().map(|p| format!("{:.7},{:.7},0", p.lon_deg, p.lat_deg)).collect();
        let _ = writeln!(
            k,
            "<Placemark><name>cell {cell}</name><styleUrl>#{style}</styleUrl><Polygon><outerBoundaryIs><LinearRing><coordinates>{}</coordinates></LinearRing></outerBoundaryIs></Polygon></Placemark>",
            coords.join(" ")
        );
    }
    k.push_str("</Folder>\n");
    let zones = w.zone_rings();
    if !zones.is_empty() {
        k.push_str("<Folder><name>No-fly zones</name>\n");
        let ring = |r: &[crate::geo::LatLon]| {
            r.iter().map(|p| format!("{:.7},{:.7},0", p.lon_deg, p.lat_deg)).collect::<Vec<_>>().join(" ")
        };
        for (zone, rings) in zones.iter().enumerate() {
            let mut body = format!(
                "<outerBoundaryIs><LinearRing><coordinates>{}</coordinates></LinearRing></outerBoundaryIs>",
                ring(&rings[0])
            );
            for hole in &rings[1..] {
                let _ = write!(
                    body,
                    "<innerBoundaryIs><LinearRing><coordinates>{}</coordinates></LinearRing></innerBoundaryIs>",
                    ring(hole)
                );
            }
            let _ = writeln!(
                k,
                "<Placemark><name>no-fly zone {zone}</name><styleUrl>#nofly</styleUrl><Polygon>{body}</Polygon></Placemark>"
            );
        }
        k.push_str("</Folder>\n");
    }
    let bases = w.base_points();
    if !bases.is_empty() {
        k.push_str("<Folder><name>Bases</name>\n");
        for (name, at, uavs) in bases {
            let uavs: Vec<String> = uavs.iter().map(ToString::to_string).collect();
            let _ = writeln!(
                k,
                "<Placemark><name>{}</name><ExtendedData><Data name=\"uavs\"><value>{}</value></Data></ExtendedData><Point><coordinates>{:.7},{:.7},0</coordinates></Point></Placemark>",
                xml_text(name),
                uavs.join(" "),
                at.lon_deg,
                at.lat_deg
            );
        }
        k.push_str("</Folder>\n");
    }
    tours_folder(w, &mut k);
    k.push_str("</Document>\n</kml>\n");
    ExportFile::text_file("plan.kml".into(), k)
}

/// `text` with the characters XML gives a meaning escaped.
fn xml_text(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// The Tours folder: one line string per sortie (see the module documentation for its altitudes).
fn tours_folder(w: &Waypoints<'_>, k: &mut String) {
    let alt = w.mission.altitude_m;
    let mode = if w.plan.terrain.is_some() { "absolute" } else { "relativeToGround" };
    k.push_str("<Folder><name>Tours</name>\n");
    for f in &w.flights {
        let (uav, flight) = (f.uav, &f.waypoints);
        let last = flight.len() - 1;
        let coords: Vec<String> = flight
            .iter()
            .enumerate()
            .map(|(i, wp)| {
                let ends = i == 0 || i == last;
                let a = match (wp.alt_amsl_m, wp.terrain_m) {
                    (Some(_), Some(ground)) if ends => ground,
                    (Some(amsl), _) => amsl,
                    _ if ends => 0.0,
                    _ => alt,
                };
                format!("{:.7},{:.7},{a:.2}", wp.geo.lon_deg, wp.geo.lat_deg)
            })
            .collect();
        let _ = writeln!(
            k,
            "<Placemark><name>UAV {uav}, sortie {}</name><styleUrl>#uav{uav}</styleUrl><ExtendedData><Data name=\"uav\"><value>{uav}</value></Data><Data name=\"sortie\"><value>{}</value></Data></ExtendedData><LineString><altitudeMode>{mode}</altitudeMode><coordinates>{}</coordinates></LineString></Placemark>",
            f.sortie,
            f.sortie,
            coords.join(" ")
        );
    }
    k.push_str("</Folder>\n");
}
