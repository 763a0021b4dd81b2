//! GeoJSON (RFC 7946): a FeatureCollection of the cells (polygons, with
//! their UAV, sortie and visit index) and the sorties (one LineString per
//! sortie of each UAV, `kind` "tour"). Positions are `[longitude, latitude]`;
//! rings are closed and counter-clockwise, as RFC 7946 asks of exterior rings.
//! Over terrain the tours' positions are 3-D, `[longitude, latitude,
//! altitude]`, the altitude the elevation model's (orthometric, named by
//! the `altitude_datum` property: RFC 7946 means the ellipsoid, and the
//! geoid lies up to about 100 m from it).

use serde_json::{Value, json};

use super::{ExportFile, Waypoints, deg7};
use crate::grid::CellId;

/// The fleet's `plan.geojson`.
pub fn file(w: &Waypoints<'_>) -> ExportFile {
    let plan = w.plan;
    // Visit index of each cell in its UAV's tour (the sink: 0), and its sortie (1-based).
    let mut index = vec![0usize; plan.cells.len()];
    for tour in &plan.tours {
        for (k, &c) in tour.iter().enumerate().skip(1) {
            index[c as usize] = k;
        }
    }
    let mut sortie_of = vec![0usize; plan.cells.len()];
    for list in &plan.sorties {
        for (k, sortie) in list.iter().enumerate() {
            for &c in &sortie[1..] {
                sortie_of[c as usize] = k + 1;
            }
        }
    }
    let mut features: Vec<Value> = (0..plan.cells.len() as CellId)
        .map(|cell| {
            let ring: Vec<Value> =
                w.cell_ring(cell).iter().map(|p| json!([deg7(p.lon_deg), deg7(p.lat_deg)])).collect();
            json!({
                "type": "Feature",
                "geometry": { "type": "Polygon", "coordinates": [ring] },
                "properties": {
                    "kind": if plan.owner[cell as usize].is_none() { "sink" } else { "cell" },
                    "cell": cell,
                    "owner": plan.owner[cell as usize],
                    "index": index[cell as usize],
                    "sortie": sortie_of[cell as usize],
                },
            })
        })
        .collect();
    for (zone, rings) in w.zone_rings().iter().enumerate() {
        let rings: Vec<Vec<Value>> =
            rings.iter().map(|r| r.iter().map(|p| json!([deg7(p.lon_deg), deg7(p.lat_deg)])).collect()).collect();
        features.push(json!({
            "type": "Feature",
            "geometry": { "type": "Polygon", "coordinates": rings },
            "properties": { "kind": "no-fly", "zone": zone },
        }));
    }
    for (name, at, uavs) in w.base_points() {
        features.push(json!({
            "type": "Feature",
            "geometry": { "type": "Point", "coordinates": [deg7(at.lon_deg), deg7(at.lat_deg)] },
            "properties": { "kind": "base", "name": name, "uavs": uavs },
        }));
    }
    for f in &w.flights {
        let (uav, sortie) = (f.uav, f.sortie);
        let stats = plan.metrics.per_uav.get(uav).and_then(|u| u.sorties.get(sortie - 1));
        let line: Vec<Value> = f
            .waypoints
            .iter()
            .map(|wp| match wp.alt_amsl_m {
                Some(alt) => json!([deg7(wp.geo.lon_deg), deg7(wp.geo.lat_deg), (alt * 100.0).round() / 100.0]),
                None => json!([deg7(wp.geo.lon_deg), deg7(wp.geo.lat_deg)]),
            })
            .collect();
        let mut properties = json!({
            "kind": "tour",
            "uav": uav,
            "sortie": sortie,
            "length_m": stats.map_or(0.0, |s| s.distance_m),
            "flight_time_s": stats.map_or(0.0, |s| s.flight_time_s),
        });
        if let Some(record) = &plan.terrain {
            properties["altitude_datum"] = json!(record.datum);
            properties["climb_m"] = json!(stats.map_or(0.0, |s| s.climb_m));
        }
        features.push(json!({
            "type": "Feature",
            "geometry": { "type": "LineString", "coordinates": line },
            "properties": properties,
        }));
    }
    let collection = json!({ "type": "FeatureCollection", "features": features });
    let mut contents = serde_json::to_string(&collection).unwrap_or_default();
    contents.push('\n');
    ExportFile::text_file("plan.geojson".into(), contents)
}
