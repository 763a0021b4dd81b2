//! Exports: golden text snapshots (insta) of every format for the paper's
//! 200 m × 200 m plan at a fixed geo-reference, coordinate order in each
//! format, ring orientation, and the local → WGS84 conversion.
#![allow(clippy::unwrap_used, clippy::float_cmp)] // tests compare exact results

use geographiclib_rs::{Geodesic, InverseGeodesic};
use glam::DVec2;
use hexfleet_core::export::{Format, export};
use hexfleet_core::geo::GeoFrame;
use hexfleet_core::mission::Mission;
use hexfleet_core::{Method, Plan, Scenario, plan};

fn paper_200() -> Plan {
    // Mission::default(): the area's south-west corner at 48.8566 N, 2.3522 E.
    plan(&Scenario::paper(200.0, Method::Cluster)).unwrap()
}

#[test]
fn every_export_matches_its_golden_text() {
    let p = paper_200();
    for format in Format::ALL {
        for file in export(&p, format).unwrap() {
            insta::assert_snapshot!(format!("{}__{}", format.name(), file.name), file.contents);
        }
    }
}

#[test]
fn qgc_plan_has_the_fields_qgroundcontrol_requires() {
    let p = paper_200();
    let files = export(&p, Format::Qgc).unwrap();
    assert_eq!(files.len(), 4);
    for (uav, file) in files.iter().enumerate() {
        let v: serde_json::Value = serde_json::from_str(&file.contents).unwrap();
        assert_eq!(v["fileType"], "Plan");
        assert_eq!(v["version"], 1);
        assert!(v["groundStation"].is_string());
        let mission = &v["mission"];
        assert_eq!(mission["version"], 2);
        assert_eq!(mission["firmwareType"], 12);
        assert_eq!(mission["plannedHomePosition"].as_array().unwrap().len(), 3);
        for key in ["geoFence", "rallyPoints"] {
            assert_eq!(v[key]["version"], 2, "{key}");
        }
        assert!(v["geoFence"]["circles"].is_array() && v["geoFence"]["polygons"].is_array());
        assert!(v["rallyPoints"]["points"].is_array());
        let items = mission["items"].as_array().unwrap();
        assert_eq!(items.len(), p.metrics.per_uav[uav].cells + 2);
        let commands: Vec<u64> = items.iter().map(|i| i["command"].as_u64().unwrap()).collect();
        assert_eq!(commands[0], 22);
        assert!(commands[1..commands.len() - 1].iter().all(|&c| c == 16));
        assert_eq!(*commands.last().unwrap(), 20);
        for (k, item) in items.iter().enumerate() {
            assert_eq!(item["type"], "SimpleItem");
            assert_eq!(item["frame"], 3);
            assert_eq!(item["doJumpId"], k + 1);
            assert_eq!(item["autoContinue"], true);
            assert_eq!(item["params"].as_array().unwrap().len(), 7);
        }
        // Waypoints hold for the hover time; lat, lon, alt in params 5-7.
        let wp = &items[1]["params"];
        assert_eq!(wp[0], 5.0);
        let (lat, lon) = (wp[4].as_f64().unwrap(), wp[5].as_f64().unwrap());
        assert!((48.85..48.87).contains(&lat) && (2.35..2.36).contains(&lon), "{lat} {lon}");
        assert_eq!(wp[6], 30.0);
    }
}

#[test]
fn each_format_puts_latitude_and_longitude_in_its_own_order() {
    let p = paper_200();
    let is_lat = |x: f64| (48.85..48.87).contains(&x);
    let is_lon = |x: f64| (2.35..2.36).contains(&x);
    // WPL: x = latitude (field 9), y = longitude (field 10).
    let wpl = &export(&p, Format::Wpl).unwrap()[0].contents;
    let mut lines = wpl.lines();
    assert_eq!(lines.next(), Some("QGC WPL 110"));
    for line in lines.clone() {
        assert_eq!(line.split('\t').count(), 12, "{line}");
    }
    let home: Vec<&str> = lines.next().unwrap().split('\t').collect();
    assert_eq!(&home[..4], ["0", "1", "0", "16"]);
    assert!(is_lat(home[8].parse().unwrap()) && is_lon(home[9].parse().unwrap()));
    // KML: lon,lat,alt.
    let kml = &export(&p, Format::Kml).unwrap()[0].contents;
    let first = kml.split("<coordinates>").nth(1).unwrap().split_whitespace().next().unwrap();
    let xyz: Vec<f64> = first.split(',').map(|v| v.parse().unwrap()).collect();
    assert!(is_lon(xyz[0]) && is_lat(xyz[1]) && xyz.len() == 3, "{first}");
    // GeoJSON: [lon, lat]; rings closed and counter-clockwise.
    let geojson: serde_json::Value = serde_json::from_str(&export(&p, Format::GeoJson).unwrap()[0].contents).unwrap();
    let features = geojson["features"].as_array().unwrap();
    assert_eq!(features.len(), p.cells.len() + p.tours.len());
    for f in features.iter().filter(|f| f["geometry"]["type"] == "Polygon") {
        let ring: Vec<(f64, f64)> = f["geometry"]["coordinates"][0]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| (c[0].as_f64().unwrap(), c[1].as_f64().unwrap()))
            .collect();
        assert_eq!(ring.first(), ring.last(), "ring not closed");
        assert!(is_lon(ring[0].0) && is_lat(ring[0].1));
        let area2: f64 = ring.windows(2).map(|w| w[0].0 * w[1].1 - w[1].0 * w[0].1).sum();
        assert!(area2 > 0.0, "ring not counter-clockwise");
        assert!(f["properties"]["cell"].is_u64() && f["properties"].get("owner").is_some());
    }
    assert_eq!(features.iter().filter(|f| f["geometry"]["type"] == "LineString").count(), 4);
    // CSV: lat column before lon column.
    let csv = &export(&p, Format::Csv).unwrap()[0].contents;
    let mut rows = csv.lines();
    assert_eq!(rows.next(), Some("uav,seq,cell,x_m,y_m,lat,lon,alt_m,eta_s"));
    let row: Vec<&str> = rows.next().unwrap().split(',').collect();
    assert!(is_lat(row[5].parse().unwrap()) && is_lon(row[6].parse().unwrap()));
    assert_eq!(csv.lines().count(), 1 + p.tours.iter().map(|t| t.len() + 1).sum::<usize>());
}

#[test]
fn local_to_wgs84_hits_known_geodesic_values() {
    // Along the equator one degree of longitude is a / (180/π) = 111,319.491 m.
    let equator = GeoFrame::new(&Mission { origin_lat_deg: 0.0, origin_lon_deg: 0.0, ..Mission::default() });
    let p = equator.to_wgs84(DVec2::new(111_319.490_793, 0.0));
    assert!((p.lon_deg - 1.0).abs() * 111_319.49 < 0.01 && p.lat_deg.abs() < 1e-9, "{p:?}");
    // A meridian degree centred on 45° N is 111,131.78 m (WGS84 series).
    let mid = GeoFrame::new(&Mission { origin_lat_deg: 44.5, origin_lon_deg: 10.0, ..Mission::default() });
    let q = mid.to_wgs84(DVec2::new(0.0, 111_131.78));
    assert!((q.lat_deg - 45.5).abs() * 111_131.78 < 0.05 && (q.lon_deg - 10.0).abs() < 1e-9, "{q:?}");
    // Heading 90: the area is turned a quarter clockwise, its x axis points south.
    let turned = GeoFrame::new(&Mission { heading_deg: 90.0, ..Mission::default() });
    let south = turned.to_wgs84(DVec2::new(1000.0, 0.0));
    assert!(south.lat_deg < 48.8566 && (south.lon_deg - 2.3522).abs() < 1e-9);
}

#[test]
fn the_local_frame_is_within_half_a_metre_over_20_km() {
    let g = Geodesic::wgs84();
    for lat in [0.0, 48.8566, -33.9, 70.0] {
        let frame = GeoFrame::new(&Mission { origin_lat_deg: lat, ..Mission::default() });
        let points = [
            DVec2::new(20_000.0, 0.0),
            DVec2::new(0.0, 20_000.0),
            DVec2::new(14_142.0, 14_142.0),
            DVec2::new(5_000.0, 19_000.0),
        ];
        for a in points {
            for b in points {
                let (pa, pb) = (frame.to_wgs84(a), frame.to_wgs84(b));
                let s: f64 = g.inverse(pa.lat_deg, pa.lon_deg, pb.lat_deg, pb.lon_deg);
                assert!((s - a.distance(b)).abs() < 0.5, "lat {lat}: {a} {b}: {s} vs {}", a.distance(b));
            }
        }
    }
}
