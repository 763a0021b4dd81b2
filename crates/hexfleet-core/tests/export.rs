//! Exports: golden text snapshots (insta) of every format for the paper's
//! 200 m × 200 m plan at a fixed geo-reference, coordinate order in each
//! format, ring orientation, the local → WGS84 conversion, waypoints on their
//! cells' centres (turned areas included), arrival times against the plan's
//! flight times, and edited plans refused without a panic.
#![allow(clippy::unwrap_used, clippy::float_cmp)] // tests compare exact results

use std::panic::{AssertUnwindSafe, catch_unwind};

use geographiclib_rs::{Geodesic, InverseGeodesic};
use glam::DVec2;
use hexfleet_core::assign::{AssignStats, Assignment};
use hexfleet_core::export::{Format, Waypoints, export};
use hexfleet_core::geo::GeoFrame;
use hexfleet_core::mission::Mission;
use hexfleet_core::{Grid, Method, Plan, Scenario, plan};

fn paper_200() -> Plan {
    // Mission::default(): the area's south-west corner at 48.8566 N, 2.3522 E.
    plan(&Scenario::paper(200.0, Method::Cluster)).unwrap()
}

/// The paper's 100 m square photographed by the Mavic 3 Enterprise at 4 cm/px.
fn paper_camera() -> Plan {
    let mut s = Scenario::paper(100.0, Method::Cluster);
    let mut setting = hexfleet_core::camera::CameraSetting::new(hexfleet_core::camera::preset("m3e").unwrap());
    setting.gsd_cm = Some(4.0);
    s.camera = Some(setting);
    s.apply_camera().unwrap();
    plan(&s).unwrap()
}

#[test]
fn every_export_matches_its_golden_text() {
    let p = paper_200();
    for format in Format::ALL {
        if format == Format::Dji {
            // DJI missions need a DJI camera.
            assert!(matches!(export(&p, format), Err(hexfleet_core::export::ExportError::NoDjiCamera { .. })));
            continue;
        }
        for file in export(&p, format).unwrap() {
            insta::assert_snapshot!(format!("{}__{}", format.name(), file.name), file.text());
        }
    }
    // With a camera: the photo items, and the DJI archives' two files.
    let p = paper_camera();
    for format in [Format::Qgc, Format::Wpl, Format::Litchi] {
        for file in export(&p, format).unwrap() {
            insta::assert_snapshot!(format!("camera__{}__{}", format.name(), file.name), file.text());
        }
    }
    for file in export(&p, Format::Dji).unwrap() {
        let mut archive = zip::ZipArchive::new(std::io::Cursor::new(&file.contents)).unwrap();
        for i in 0..archive.len() {
            let mut entry = archive.by_index(i).unwrap();
            let mut text = String::new();
            std::io::Read::read_to_string(&mut entry, &mut text).unwrap();
            let name = entry.name().unwrap().replace('/', "_");
            insta::assert_snapshot!(format!("camera__dji__{}__{name}", file.name), text);
        }
    }
}

#[test]
fn qgc_plan_has_the_fields_qgroundcontrol_requires() {
    let p = paper_200();
    let files = export(&p, Format::Qgc).unwrap();
    assert_eq!(files.len(), 4);
    for (uav, file) in files.iter().enumerate() {
        let v: serde_json::Value = serde_json::from_str(file.text()).unwrap();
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
    let wpl = &export(&p, Format::Wpl).unwrap()[0].text().to_owned();
    let mut lines = wpl.lines();
    assert_eq!(lines.next(), Some("QGC WPL 110"));
    for line in lines.clone() {
        assert_eq!(line.split('\t').count(), 12, "{line}");
    }
    let home: Vec<&str> = lines.next().unwrap().split('\t').collect();
    assert_eq!(&home[..4], ["0", "1", "0", "16"]);
    assert!(is_lat(home[8].parse().unwrap()) && is_lon(home[9].parse().unwrap()));
    // KML: lon,lat,alt.
    let kml = &export(&p, Format::Kml).unwrap()[0].text().to_owned();
    let first = kml.split("<coordinates>").nth(1).unwrap().split_whitespace().next().unwrap();
    let xyz: Vec<f64> = first.split(',').map(|v| v.parse().unwrap()).collect();
    assert!(is_lon(xyz[0]) && is_lat(xyz[1]) && xyz.len() == 3, "{first}");
    // GeoJSON: [lon, lat]; rings closed and counter-clockwise.
    let geojson: serde_json::Value = serde_json::from_str(export(&p, Format::GeoJson).unwrap()[0].text()).unwrap();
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
    let csv = &export(&p, Format::Csv).unwrap()[0].text().to_owned();
    let mut rows = csv.lines();
    assert_eq!(rows.next(), Some("uav,sortie,seq,cell,x_m,y_m,lat,lon,alt_m,eta_s,kind,flown"));
    let row: Vec<&str> = rows.next().unwrap().split(',').collect();
    assert!(is_lat(row[6].parse().unwrap()) && is_lon(row[7].parse().unwrap()));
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

/// The paper's 200 m plan of `method`, its area turned by `heading_deg`.
fn turned(method: Method, heading_deg: f64) -> Plan {
    let mut scenario = Scenario::paper(200.0, method);
    scenario.mission.heading_deg = heading_deg;
    plan(&scenario).unwrap()
}

/// The cells each UAV flies over, in order: its tour, then back to the sink.
fn stops(p: &Plan, uav: usize) -> Vec<u32> {
    let mut cells = p.tours[uav].clone();
    cells.push(p.sink);
    cells
}

#[test]
fn waypoints_lie_on_their_cells_centres() {
    for method in Method::ALL {
        for heading in [0.0, 30.0] {
            let p = turned(method, heading);
            let grid = Grid::new(&p.scenario.grid_spec()).unwrap();
            let frame = GeoFrame::new(&p.scenario.mission);
            let w = Waypoints::new(&p).unwrap();
            assert_eq!(w.flights.len(), p.tours.len());
            for (uav, flight) in w.flights.iter().enumerate() {
                assert_eq!((flight.uav, flight.sortie), (uav, 1), "one sortie per UAV without an endurance");
                let cells: Vec<u32> = flight.waypoints.iter().map(|wp| wp.cell).collect();
                assert_eq!(cells, stops(&p, uav), "{method:?} heading {heading}: UAV {uav}");
                for wp in &flight.waypoints {
                    let centre = grid.centre(wp.cell);
                    assert_eq!(grid.nearest(wp.local_m), wp.cell);
                    assert_eq!(wp.local_m, centre, "{method:?} heading {heading}: cell {}", wp.cell);
                    assert_eq!(wp.geo, frame.to_wgs84(centre), "{method:?} heading {heading}: cell {}", wp.cell);
                }
            }
        }
    }
}

#[test]
fn csv_waypoints_lie_on_their_cells_centres() {
    for heading in [0.0, 30.0] {
        let p = turned(Method::Cluster, heading);
        let grid = Grid::new(&p.scenario.grid_spec()).unwrap();
        let frame = GeoFrame::new(&p.scenario.mission);
        let csv = &export(&p, Format::Csv).unwrap()[0].text().to_owned();
        let mut lines = csv.lines();
        assert_eq!(lines.next(), Some("uav,sortie,seq,cell,x_m,y_m,lat,lon,alt_m,eta_s,kind,flown"));
        let mut rows_of = vec![Vec::new(); p.tours.len()];
        for line in lines {
            let f: Vec<&str> = line.split(',').collect();
            assert_eq!(f.len(), 12, "{line}");
            assert_eq!(f[11], "", "flown is left empty: {line}");
            assert_eq!(f[1], "1", "one sortie: {line}");
            let (uav, seq, cell): (usize, usize, u32) =
                (f[0].parse().unwrap(), f[2].parse().unwrap(), f[3].parse().unwrap());
            let v: Vec<f64> = f[4..10].iter().map(|x| x.parse().unwrap()).collect();
            let (local, lat, lon) = (DVec2::new(v[0], v[1]), v[2], v[3]);
            assert_eq!(seq, rows_of[uav].len(), "{line}");
            rows_of[uav].push(cell);
            // x, y (2 decimals) map back to the cell, on its centre.
            assert_eq!(grid.nearest(local), cell, "heading {heading}: {line}");
            let centre = grid.centre(cell);
            assert!((local - centre).abs().max_element() <= 0.005 + 1e-9, "heading {heading}: {line} vs {centre}");
            // lat, lon (7 decimals) are the centre's.
            let geo = frame.to_wgs84(centre);
            assert!(
                (lat - geo.lat_deg).abs() <= 0.5e-7 + 1e-12 && (lon - geo.lon_deg).abs() <= 0.5e-7 + 1e-12,
                "heading {heading}: {line} vs {geo:?}"
            );
        }
        for (uav, cells) in rows_of.iter().enumerate() {
            assert_eq!(cells, &stops(&p, uav), "heading {heading}: UAV {uav}");
        }
    }
}

/// Difference of two azimuths in degrees, in (−180, 180].
fn turn_deg(from: f64, to: f64) -> f64 {
    let d = (to - from).rem_euclid(360.0);
    if d > 180.0 { d - 360.0 } else { d }
}

#[test]
fn a_heading_turns_the_bearings_between_waypoints() {
    let g = Geodesic::wgs84();
    let (north, turned_30) = (turned(Method::Cluster, 0.0), turned(Method::Cluster, 30.0));
    assert_eq!(north.tours, turned_30.tours);
    let (a, b) = (Waypoints::new(&north).unwrap(), Waypoints::new(&turned_30).unwrap());
    let mut legs = 0;
    for (fa, fb) in a.flights.iter().zip(&b.flights) {
        let (fa, fb) = (&fa.waypoints, &fb.waypoints);
        for k in 1..fa.len() {
            let (p0, p1, q0, q1) = (fa[k - 1], fa[k], fb[k - 1], fb[k]);
            if p0.cell == p1.cell {
                continue;
            }
            let (s0, az0, _, _): (f64, f64, f64, f64) =
                g.inverse(p0.geo.lat_deg, p0.geo.lon_deg, p1.geo.lat_deg, p1.geo.lon_deg);
            let (s1, az1, _, _): (f64, f64, f64, f64) =
                g.inverse(q0.geo.lat_deg, q0.geo.lon_deg, q1.geo.lat_deg, q1.geo.lon_deg);
            let local = p1.local_m - p0.local_m;
            // Heading 0: x east, y north, so the bearing is that of the local vector.
            let expected = local.x.atan2(local.y).to_degrees();
            assert!(turn_deg(expected, az0).abs() < 0.01, "leg {k}: bearing {az0}, local {expected}");
            // Heading 30: the same leg, turned 30° clockwise, as long.
            assert!((turn_deg(az0, az1) - 30.0).abs() < 0.01, "leg {k}: {az0} then {az1}");
            assert!((s0 - local.length()).abs() < 0.01 && (s1 - local.length()).abs() < 0.01, "leg {k}: {s0} {s1}");
            legs += 1;
        }
    }
    assert!(legs > 30, "{legs} legs");
}

#[test]
fn the_last_arrival_is_the_plans_flight_time() {
    let missions = [
        Mission::default(),
        Mission { speed_mps: 3.7, hover_s: 0.0, heading_deg: 30.0, ..Mission::default() },
        Mission { speed_mps: 17.0, hover_s: 42.5, ..Mission::default() },
    ];
    for method in Method::ALL {
        for mission in missions {
            let p = plan(&Scenario { mission, ..Scenario::paper(250.0, method) }).unwrap();
            let w = Waypoints::new(&p).unwrap();
            let csv = &export(&p, Format::Csv).unwrap()[0].text().to_owned();
            let mut last_csv = vec![f64::NAN; p.tours.len()];
            for line in csv.lines().skip(1) {
                let f: Vec<&str> = line.split(',').collect();
                last_csv[f[0].parse::<usize>().unwrap()] = f[9].parse().unwrap();
            }
            for (uav, flight) in w.flights.iter().enumerate() {
                let flight = &flight.waypoints;
                let flight_time = p.metrics.per_uav[uav].flight_time_s;
                let eta = flight.last().unwrap().eta_s;
                assert!(
                    (eta - flight_time).abs() < 1e-6,
                    "{method:?} {mission:?}: UAV {uav} lands at {eta} s, the plan says {flight_time} s"
                );
                assert!((last_csv[uav] - flight_time).abs() <= 0.05 + 1e-9, "{method:?}: UAV {uav}: {}", last_csv[uav]);
                // Arrivals never go back in time.
                assert!(flight.windows(2).all(|w| w[0].eta_s <= w[1].eta_s));
            }
            let latest = w.flights.iter().map(|f| f.waypoints.last().unwrap().eta_s).fold(0.0, f64::max);
            assert!((latest - p.metrics.max_flight_time_s).abs() < 1e-6);
        }
    }
}

/// `p` with its start cell of UAV 0 moved to UAV 1 (owner, tours and metrics
/// otherwise consistent): an assignment the assigners never make.
fn start_given_away(p: &Plan) -> Plan {
    let prepared = p.scenario.prepare().unwrap();
    let start = p.starts[0];
    let mut owner = p.owner.clone();
    owner[start as usize] = Some(1);
    let mut tours = p.tours.clone();
    tours[0].retain(|&c| c != start);
    tours[1].push(start);
    let assignment = Assignment {
        depots: prepared.depots.clone(),
        starts: p.starts.clone(),
        owner,
        stats: AssignStats { rounds: p.metrics.rounds, switches: p.metrics.switches, reassigned: 0 },
        tours_hint: None,
    };
    Plan::assemble(&p.scenario, &prepared, assignment, tours.into_iter().map(|t| vec![t]).collect())
}

/// An edit of a plan, as a user's editor or a bug could make it.
type Edit = fn(&mut Plan);

#[test]
fn edited_plans_are_refused_by_every_format_without_a_panic() {
    let good = paper_200();
    let edits: [(&str, Edit); 20] = [
        ("a tour truncated to nothing", |p| p.tours[0].clear()),
        ("a tour without the sink", |p| {
            p.tours[1].remove(0);
        }),
        ("a tour cell out of range", |p| p.tours[0].push(1_000_000)),
        ("a tour cell u32::MAX", |p| p.tours[2][1] = u32::MAX),
        ("no tours", |p| p.tours.clear()),
        ("one tour too many", |p| p.tours.push(vec![p.sink])),
        ("a cell visited twice", |p| {
            let again = p.tours[0][1];
            p.tours[0].push(again);
        }),
        ("a cell dropped", |p| {
            p.tours[3].pop();
        }),
        ("no cells", |p| p.cells.clear()),
        ("no owners", |p| p.owner.clear()),
        ("an owner out of range", |p| p.owner[0] = Some(200)),
        ("the sink out of range", |p| p.sink = 1_000_000),
        ("no starts", |p| p.starts.clear()),
        ("no UAVs", |p| p.scenario.uavs = 0),
        ("a zero speed", |p| p.scenario.mission.speed_mps = 0.0),
        ("a NaN radius", |p| p.scenario.radius_m = f64::NAN),
        ("a smaller area", |p| p.scenario.length_m = 100.0),
        ("metrics edited", |p| p.metrics.per_uav[0].distance_m += 1.0),
        ("metrics of too few UAVs", |p| {
            p.metrics.per_uav.pop();
        }),
        ("a start given away", |p| *p = start_given_away(p)),
    ];
    for format in Format::ALL {
        // DJI missions need a DJI camera, which the paper's plan has not.
        assert_eq!(export(&good, format).is_ok(), format != Format::Dji, "{format:?}");
    }
    for (what, edit) in &edits {
        let mut p = good.clone();
        edit(&mut p);
        assert_ne!(p, good, "{what}: no edit");
        let waypoints = catch_unwind(AssertUnwindSafe(|| Waypoints::new(&p).err()));
        assert!(matches!(waypoints, Ok(Some(_))), "{what}: Waypoints::new did not refuse the plan");
        for format in Format::ALL {
            match catch_unwind(AssertUnwindSafe(|| export(&p, format))) {
                Ok(Err(err)) => assert!(!err.to_string().is_empty(), "{what}, {format:?}"),
                Ok(Ok(_)) => panic!("{what}: {format:?} exported an edited plan"),
                Err(panic) => panic!("{what}: {format:?} panicked: {:?}", panic.downcast_ref::<String>()),
            }
        }
    }
}
