//! Cameras: the radius from the camera against hand computations, every
//! photo's footprint checked geometrically against its hexagon and its
//! neighbours, the photo actions of every mission format, and sorties cut
//! at a format's waypoint cap.
#![allow(clippy::unwrap_used)]

use std::io::Read as _;

use hexfleet_core::area::{AreaSpec, file};
use hexfleet_core::camera::{Camera, CameraSetting, Orientation, footprint, preset};
use hexfleet_core::error::CameraError;
use hexfleet_core::export::{AltitudeFrame, Format, Waypoints, export, export_in};
use hexfleet_core::mission::Firmware;
use hexfleet_core::{Method, Plan, PlanError, Scenario, plan};

/// A 600 m × 400 m field turned 30°, photographed by `camera` at `gsd` cm/px.
fn surveyed(camera: &str, gsd: f64, uavs: usize) -> Scenario {
    let mut s = Scenario::paper(100.0, Method::Balanced);
    (s.length_m, s.width_m, s.uavs) = (600.0, 400.0, uavs);
    s.mission.heading_deg = 30.0;
    let mut setting = CameraSetting::new(preset(camera).unwrap());
    setting.gsd_cm = Some(gsd);
    s.camera = Some(setting);
    s.apply_camera().unwrap();
    s
}

/// The example field and its no-fly zones, photographed by the Mavic 3 Enterprise.
fn field() -> Scenario {
    let read = |name: &str| {
        let path = format!("{}/../../assets/examples/{name}", env!("CARGO_MANIFEST_DIR"));
        file::read_polygons(name, &std::fs::read(path).unwrap()).unwrap()
    };
    let area = AreaSpec::from_polygons(&read("field.geojson"), &read("no-fly.geojson"), 5.0);
    let mut s = Scenario::polygon(area).unwrap();
    s.method = Method::Balanced;
    s.uavs = 3;
    let mut setting = CameraSetting::new(preset("m3e").unwrap());
    setting.gsd_cm = Some(4.0);
    s.camera = Some(setting);
    s.apply_camera().unwrap();
    s
}

#[test]
fn the_radius_is_the_hand_computed_one_for_two_presets_and_a_portrait_camera() {
    // Mavic 3E at 100 m: footprint 100·17.3/12.29 × 100·13/12.29 = 140.765 × 105.777 m;
    // shrunk by 70 % / 80 %: 42.229 × 21.155 m. Width along x: min(42.229/√3, 21.155/2)
    // = 10.578 m; width along y: min(42.229/2, 21.155/√3) = 12.214 m, the larger.
    let mut m3e = CameraSetting::new(preset("m3e").unwrap());
    (m3e.side_overlap, m3e.front_overlap) = (0.7, 0.8);
    let fit = m3e.fit(100.0);
    assert!((fit.radius_m - 12.214_082).abs() < 1e-5, "{}", fit.radius_m);
    assert_eq!(fit.orientation, Orientation::WidthAlongY);
    // P1 35 mm at 120 m, 60 % both ways: 123.086 × 82.286 m, shrunk 49.234 × 32.914 m;
    // along x min(28.425, 16.457), along y min(24.617, 19.003): 19.003 m.
    let mut p1 = CameraSetting::new(preset("p1-35").unwrap());
    (p1.side_overlap, p1.front_overlap) = (0.6, 0.6);
    let fit = p1.fit(120.0);
    assert!((fit.radius_m - 19.003_072).abs() < 1e-5, "{}", fit.radius_m);
    assert_eq!(fit.orientation, Orientation::WidthAlongY);
    // A portrait sensor (13 × 17.3 mm) fits the larger hexagon with its width along x.
    let portrait = Camera {
        name: "portrait".into(),
        sensor_width_mm: 13.0,
        sensor_height_mm: 17.3,
        image_width_px: 3956,
        image_height_px: 5280,
        ..preset("m3e").unwrap()
    };
    let mut setting = CameraSetting::new(portrait);
    (setting.side_overlap, setting.front_overlap) = (0.8, 0.7);
    let fit = setting.fit(100.0);
    assert_eq!(fit.orientation, Orientation::WidthAlongX);
    assert!((fit.radius_m - 12.214_082).abs() < 1e-5, "{}", fit.radius_m);
    // GSD 2.5 cm/px with the Mavic 3E: 0.025 / (max(17.3/5280, 13/3956) / 12.29) = 93.4985 m.
    let mut gsd = CameraSetting::new(preset("m3e").unwrap());
    gsd.gsd_cm = Some(2.5);
    assert!((gsd.altitude_m(30.0) - 93.498_538).abs() < 1e-5, "{}", gsd.altitude_m(30.0));
}

#[test]
fn every_photo_covers_its_hexagon_and_overlaps_its_neighbours_as_asked() {
    for scenario in [surveyed("m3e", 3.0, 2), surveyed("p1-35", 1.5, 2), field()] {
        let p = plan(&scenario).unwrap();
        let setting = scenario.camera.as_ref().unwrap();
        let altitude = scenario.mission.altitude_m;
        let orientation = setting.fit(altitude).orientation;
        let r = scenario.radius_m;
        // The overlaps asked for along local x and y.
        let asked = match orientation {
            Orientation::WidthAlongX => [setting.side_overlap, setting.front_overlap],
            Orientation::WidthAlongY => [setting.front_overlap, setting.side_overlap],
        };
        let photos = hexfleet_core::photos::photos(&p).unwrap();
        assert_eq!(photos.photos, p.owner.iter().filter(|o| o.is_some()).count());
        assert_eq!(photos.per_uav.iter().sum::<usize>(), photos.photos);
        let centres: Vec<glam::DVec2> = p.cells.iter().map(|c| glam::DVec2::new(c.x_m, c.y_m)).collect();
        for (c, owner) in centres.iter().zip(&p.owner) {
            if owner.is_none() {
                continue;
            }
            let f = footprint(setting, orientation, *c, altitude);
            let (lo, hi) = (f[0], f[2]);
            let extent = hi - lo;
            // The hexagon (pointy-top, circumradius r) inside the footprint shrunk by the overlaps.
            let margin = glam::DVec2::new(extent.x * asked[0], extent.y * asked[1]) / 2.0;
            for k in 0..6 {
                let a = (30.0 + 60.0 * f64::from(k)).to_radians();
                let v = *c + r * glam::DVec2::new(a.cos(), a.sin());
                assert!(v.cmpge(lo + margin - 1e-6).all() && v.cmple(hi - margin + 1e-6).all(), "vertex {v} outside");
            }
            // Every neighbour's photo overlaps this one by the fractions asked, along x and y.
            for d in centres.iter().filter(|d| (c.distance(**d) - 3f64.sqrt() * r).abs() < 1e-6) {
                let gap = (*d - *c).abs();
                assert!(1.0 - gap.x / extent.x >= asked[0] - 1e-9, "x overlap {}", 1.0 - gap.x / extent.x);
                assert!(1.0 - gap.y / extent.y >= asked[1] - 1e-9, "y overlap {}", 1.0 - gap.y / extent.y);
            }
        }
    }
}

#[test]
fn bad_camera_settings_get_one_clear_error_each() {
    let camera = || preset("m3e").unwrap();
    let err = |setting: CameraSetting| {
        let mut s = Scenario::paper(300.0, Method::Cluster);
        s.camera = Some(setting);
        s.apply_camera().unwrap_err()
    };
    let overlap = err(CameraSetting { side_overlap: 0.95, ..CameraSetting::new(camera()) });
    assert!(matches!(overlap, PlanError::Camera(CameraError::Overlap { which: "side", .. })), "{overlap}");
    let overlap = err(CameraSetting { front_overlap: -0.1, ..CameraSetting::new(camera()) });
    assert!(overlap.to_string().contains("front overlap -0.1"), "{overlap}");
    let focal = err(CameraSetting::new(Camera { focal_length_mm: 0.0, ..camera() }));
    assert!(focal.to_string().contains("focal_length_mm must be a positive number"), "{focal}");
    let sensor = err(CameraSetting::new(Camera { sensor_height_mm: -1.0, ..camera() }));
    assert!(sensor.to_string().contains("sensor_height_mm"), "{sensor}");
    let gsd = err(CameraSetting { gsd_cm: Some(500.0), ..CameraSetting::new(camera()) });
    assert!(gsd.to_string().contains("needs the DJI Mavic 3 Enterprise (wide camera) at 18699.71 m"), "{gsd}");
    let unknown = preset("mavic9").unwrap_err().to_string();
    assert!(unknown.contains("unknown camera \"mavic9\"") && unknown.contains("m3e, m3t"), "{unknown}");
    // A hover shorter than the camera's interval.
    let mut s = surveyed("phantom4rtk", 3.0, 2);
    s.mission.hover_s = 1.5;
    let hover = plan(&s).unwrap_err().to_string();
    assert!(hover.contains("hovers 1.5 s over a cell, less than the DJI Phantom 4 RTK's 2 s"), "{hover}");
    // What DJI and Litchi cannot fly: too fast, or a hover longer than Litchi's stays.
    let mut fast = plan(&surveyed("m3e", 3.0, 2)).unwrap();
    fast.scenario.mission.speed_mps = 20.0;
    let fast = plan(&fast.scenario).unwrap();
    for format in [Format::Dji, Format::Litchi] {
        let e = export(&fast, format).unwrap_err().to_string();
        assert!(e.contains("at most 15 m/s; UAV 0 cruises at 20 m/s"), "{e}");
    }
    let mut long = surveyed("m3e", 3.0, 2);
    long.mission.hover_s = 500.0;
    let e = export(&plan(&long).unwrap(), Format::Litchi).unwrap_err().to_string();
    assert!(e.contains("stays at most 426.0 s; UAV 0 hovers 500 s"), "{e}");
    // A radius that is not the camera's.
    let mut s = surveyed("m3e", 3.0, 2);
    s.radius_m += 1.0;
    let radius = plan(&s).unwrap_err().to_string();
    assert!(radius.contains("is not the") && radius.contains("the camera gives"), "{radius}");
}

#[test]
fn plan_files_keep_the_camera_and_older_files_load() {
    let p = plan(&surveyed("m3e", 3.0, 2)).unwrap();
    let json = p.to_json();
    assert!(json.contains("\"camera\"") && json.contains("\"gsd_cm\": 3.0"), "no camera in the file");
    let back = Plan::from_json(&json).unwrap();
    assert_eq!(back.scenario.camera, p.scenario.camera);
    assert_eq!(back.to_json(), json, "not byte for byte");
    // A camera in a file that says it is older is refused, naming the field.
    let claimed = json.replace("\"schema_version\": 11", "\"schema_version\": 7");
    assert!(Plan::from_json(&claimed).unwrap_err().to_string().contains("scenario.camera"));
    // An edited camera no longer gives the file's radius: refused on load.
    let edited = json.replace("\"focal_length_mm\": 12.29", "\"focal_length_mm\": 10.0");
    let edited = Plan::from_json(&edited).map(|_| ()).unwrap_err().to_string();
    assert!(edited.contains("altitude_m") && edited.contains("target GSD"), "{edited}");
    // A schema-7 file (no camera) still loads.
    let old = plan(&Scenario::default()).unwrap().to_json().replace("\"schema_version\": 11", "\"schema_version\": 7");
    assert!(Plan::from_json(&old).unwrap().scenario.camera.is_none());
}

/// The files inside a `.kmz`.
fn unzip(bytes: &[u8]) -> Vec<(String, String)> {
    let mut archive = zip::ZipArchive::new(std::io::Cursor::new(bytes)).unwrap();
    (0..archive.len())
        .map(|i| {
            let mut entry = archive.by_index(i).unwrap();
            let mut text = String::new();
            entry.read_to_string(&mut text).unwrap();
            (entry.name().unwrap().to_string(), text)
        })
        .collect()
}

/// A placemark of a WPML file: its coordinates, height, and whether it takes a photo.
#[derive(Debug, PartialEq)]
struct Placemark {
    lon: f64,
    lat: f64,
    height: f64,
    photo: bool,
}

/// Every placemark of a WPML document, parsed as XML; `height` is the element holding the height.
fn placemarks(xml: &str, height: &str) -> Vec<Placemark> {
    use quick_xml::events::Event;
    let mut reader = quick_xml::Reader::from_str(xml);
    let (mut out, mut path, mut current) = (Vec::new(), Vec::<String>::new(), None::<Placemark>);
    loop {
        match reader.read_event().unwrap() {
            Event::Start(e) => {
                let name = String::from_utf8(e.name().as_ref().to_vec()).unwrap();
                if name == "Placemark" {
                    current = Some(Placemark { lon: f64::NAN, lat: f64::NAN, height: f64::NAN, photo: false });
                }
                path.push(name);
            }
            Event::End(_) => {
                let closed = path.pop();
                if closed.as_deref() == Some("Placemark") {
                    out.push(current.take().unwrap());
                }
            }
            Event::Text(t) => {
                let text = t.decode().unwrap().into_owned();
                let (Some(p), Some(tag)) = (current.as_mut(), path.last()) else { continue };
                match tag.as_str() {
                    "coordinates" => {
                        let (lon, lat) = text.split_once(',').unwrap();
                        (p.lon, p.lat) = (lon.parse().unwrap(), lat.parse().unwrap());
                    }
                    t if t == height => p.height = text.parse().unwrap(),
                    "wpml:actionActuatorFunc" if text == "takePhoto" => p.photo = true,
                    _ => {}
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    out
}

#[test]
fn dji_litchi_and_mavlink_files_carry_every_waypoint_and_a_photo_at_every_cell() {
    let p = plan(&field()).unwrap();
    let w = Waypoints::new(&p).unwrap();
    let detours = w.flights.iter().flat_map(|f| &f.waypoints).filter(|wp| wp.detour).count();
    assert!(detours > 0, "the field's no-fly zones give bends");
    let dji = export(&p, Format::Dji).unwrap();
    let litchi = export(&p, Format::Litchi).unwrap();
    let qgc = export(&p, Format::Qgc).unwrap();
    assert_eq!(dji.len(), w.flights.len());
    let mut litchi_rows = Vec::new();
    for file in &litchi {
        let mut lines = file.text().lines();
        let header: Vec<&str> = lines.next().unwrap().split(',').collect();
        assert_eq!(header.len(), 8 + 30 + 8);
        assert_eq!(&header[..4], ["latitude", "longitude", "altitude(m)", "heading(deg)"]);
        litchi_rows.extend(lines.map(|l| l.split(',').map(str::to_string).collect::<Vec<_>>()));
    }
    let mut row = 0;
    for (f, file) in w.flights.iter().zip(&dji) {
        let entries = unzip(&file.contents);
        let names: Vec<&str> = entries.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["wpmz/template.kml", "wpmz/waylines.wpml"], "{}", file.name);
        let inner = &f.waypoints[1..f.waypoints.len() - 1];
        for (doc, height) in [(&entries[0].1, "wpml:height"), (&entries[1].1, "wpml:executeHeight")] {
            assert!(doc.contains("<wpml:droneEnumValue>77</wpml:droneEnumValue>"));
            assert!(doc.contains("<wpml:payloadEnumValue>66</wpml:payloadEnumValue>"));
            assert!(doc.contains("<wpml:finishAction>goHome</wpml:finishAction>"));
            let marks = placemarks(doc, height);
            assert_eq!(marks.len(), inner.len(), "{}: one placemark per cell and bend", file.name);
            for (m, wp) in marks.iter().zip(inner) {
                assert!((m.lat - wp.geo.lat_deg).abs() < 1e-7 && (m.lon - wp.geo.lon_deg).abs() < 1e-7);
                assert!((m.height - p.scenario.mission.altitude_m).abs() < 0.006, "{}", m.height);
                assert_eq!(m.photo, !wp.detour, "a photo at each cell, none at a bend");
            }
        }
        for wp in inner {
            let cells = &litchi_rows[row];
            row += 1;
            let (lat, lon): (f64, f64) = (cells[0].parse().unwrap(), cells[1].parse().unwrap());
            assert!((lat - wp.geo.lat_deg).abs() < 1e-7 && (lon - wp.geo.lon_deg).abs() < 1e-7);
            let actions: Vec<&str> = cells[8..38].iter().step_by(2).map(String::as_str).collect();
            assert_eq!(actions.contains(&"1"), !wp.detour, "Litchi's photo action at each cell");
            assert_eq!(cells[7], "-90", "gimbal pitch");
        }
    }
    assert_eq!(row, litchi_rows.len());
    // Export folders hold these names (and only such names are replaced).
    for name in ["uav-00.kmz", "uav-02-s03.kmz", "uav-00-p01.csv", "uav-01-s02-p10.plan", "uav-00-p02.waypoints"] {
        assert!(hexfleet_core::export::is_export_file_name(name), "{name}");
    }
    for name in ["uav-0.kmz", "uav-00-p1.csv", "notes.csv", "uav-00-px.kmz", "uav-00.kmz.bak"] {
        assert!(!hexfleet_core::export::is_export_file_name(name), "{name}");
    }
    let cells = p.owner.iter().filter(|o| o.is_some()).count();
    let captures: usize = qgc
        .iter()
        .map(|f| {
            let v: serde_json::Value = serde_json::from_str(f.text()).unwrap();
            v["mission"]["items"].as_array().unwrap().iter().filter(|i| i["command"] == 2000).count()
        })
        .sum();
    assert_eq!(captures, cells, "one MAV_CMD_IMAGE_START_CAPTURE per cell");
    // ArduPilot: a digicam shot per cell; WPL carries them too.
    let mut ardupilot = p.clone();
    ardupilot.scenario.mission.firmware = Firmware::ArduPilot;
    let wpl = export(&ardupilot, Format::Wpl).unwrap();
    let shots: usize =
        wpl.iter().map(|f| f.text().lines().filter(|l| l.split('\t').nth(3) == Some("203")).count()).sum();
    assert_eq!(shots, cells, "one MAV_CMD_DO_DIGICAM_CONTROL per cell");
    // ArduPilot runs a waypoint's commands once its hold is over: the photo waypoint holds 0 s,
    // turns, shoots, and a loiter at the same point holds the hover.
    for file in &wpl {
        let lines: Vec<Vec<&str>> = file.text().lines().skip(1).map(|l| l.split('\t').collect()).collect();
        for k in (0..lines.len()).filter(|&k| lines[k][3] == "203") {
            let (at, yaw, loiter) = (&lines[k - 2], &lines[k - 1], &lines[k + 1]);
            assert_eq!((at[3], at[4], yaw[3], loiter[3]), ("16", "0", "115", "19"), "{}: {k}", file.name);
            assert_eq!((loiter[4], &loiter[8..11]), ("5", &at[8..11]), "the loiter holds the hover over the cell");
        }
    }
    // The same plan gives the same bytes.
    assert_eq!(export(&p, Format::Dji).unwrap(), dji);
}

#[test]
fn a_sortie_over_a_formats_cap_is_cut_into_consecutive_missions() {
    let mut s = surveyed("m3e", 2.0, 2);
    s.mission.firmware = Firmware::ArduPilot;
    let p = plan(&s).unwrap();
    let w = Waypoints::new(&p).unwrap();
    let longest = w.flights.iter().map(|f| f.waypoints.len() - 2).max().unwrap();
    assert!(longest > 300, "{longest} waypoints: not enough to cut");
    for format in [Format::Litchi, Format::Qgc, Format::Wpl] {
        let files = export_in(&p, format, AltitudeFrame::Relative).unwrap();
        for f in &w.flights {
            let stem = w.stem(f);
            let parts: Vec<_> = files.iter().filter(|x| x.name.starts_with(&format!("{stem}-p"))).collect();
            assert!(parts.len() > 1, "{format:?}: {stem} not cut");
            for (k, part) in parts.iter().enumerate() {
                assert!(part.name.starts_with(&format!("{stem}-p{:02}.", k + 1)), "{}", part.name);
            }
            // The parts' points, one after the other, are the sortie's.
            let mut points: Vec<(f64, f64)> = Vec::new();
            for part in &parts {
                match format {
                    Format::Litchi => points.extend(part.text().lines().skip(1).map(|l| {
                        let c: Vec<&str> = l.split(',').collect();
                        (c[0].parse().unwrap(), c[1].parse().unwrap())
                    })),
                    Format::Qgc => {
                        let v: serde_json::Value = serde_json::from_str(part.text()).unwrap();
                        let items = v["mission"]["items"].as_array().unwrap();
                        assert!(items.len() <= 700, "{} items", items.len());
                        points.extend(
                            items
                                .iter()
                                .filter(|i| i["command"] == 16)
                                .map(|i| (i["params"][4].as_f64().unwrap(), i["params"][5].as_f64().unwrap())),
                        );
                    }
                    Format::Wpl => points.extend(part.text().lines().skip(2).filter_map(|l| {
                        let c: Vec<&str> = l.split('\t').collect();
                        (c[3] == "16").then(|| (c[8].parse().unwrap(), c[9].parse().unwrap()))
                    })),
                    _ => unreachable!(),
                }
            }
            let sortie: Vec<(f64, f64)> =
                f.waypoints[1..f.waypoints.len() - 1].iter().map(|wp| (wp.geo.lat_deg, wp.geo.lon_deg)).collect();
            assert_eq!(points.len(), sortie.len(), "{format:?} {stem}");
            for (a, b) in points.iter().zip(&sortie) {
                assert!((a.0 - b.0).abs() < 1e-7 && (a.1 - b.1).abs() < 1e-7, "{format:?}: {a:?} vs {b:?}");
            }
        }
    }
}
