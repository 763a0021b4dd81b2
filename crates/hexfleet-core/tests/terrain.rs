//! Terrain: DEMs read as written, altitudes above the ground, legs that
//! keep their clearance, climbs in the flight times, and bad input refused.
//!
//! The DEMs here are written by the test's own GeoTIFF writer (the `tiff`
//! encoder with the GeoTIFF tags set by hand) from height functions the test
//! knows; the checks read the exported CSV (latitude, longitude, altitude)
//! and compare with the test's own bilinear interpolation of the values it
//! wrote, not with the planner's reader.
#![allow(clippy::unwrap_used, clippy::float_cmp)] // tests compare exact results

use std::io::Cursor;

use hexfleet_core::export::{AltitudeFrame, Format, export, export_in};
use hexfleet_core::fleet::Fleet;
use hexfleet_core::mission::Mission;
use hexfleet_core::terrain::{AltitudeMode, Dem, Missing, PointKind, TerrainSpec, check_against, fly, read_dem};
use hexfleet_core::{Method, Plan, Scenario, plan};
use tiff::encoder::{TiffEncoder, colortype};
use tiff::tags::Tag;

const LAT: f64 = 45.0;
const LON: f64 = 6.0;
const AGL: f64 = 30.0;

/// A raster the test wrote: geographic, sample (0, 0) in the middle of the
/// north-west pixel whose corner is (`west`, `north`).
struct Raster {
    west: f64,
    north: f64,
    step: f64,
    cols: usize,
    rows: usize,
    values: Vec<f32>,
}

impl Raster {
    /// Samples `h(lat, lon)` over the box around the test area.
    fn geographic(step: f64, h: impl Fn(f64, f64) -> f64) -> Raster {
        let (west, north) = (LON - 0.005, LAT + 0.006);
        let cols = (0.016 / step).round() as usize;
        let rows = (0.009 / step).round() as usize;
        let mut values = Vec::with_capacity(cols * rows);
        for row in 0..rows {
            for col in 0..cols {
                let lat = north - (row as f64 + 0.5) * step;
                let lon = west + (col as f64 + 0.5) * step;
                values.push(h(lat, lon) as f32);
            }
        }
        Raster { west, north, step, cols, rows, values }
    }

    /// The test's own bilinear height at (`lat`, `lon`).
    fn height(&self, lat: f64, lon: f64) -> f64 {
        let u = ((lon - self.west) / self.step - 0.5).clamp(0.0, (self.cols - 1) as f64);
        let v = ((self.north - lat) / self.step - 0.5).clamp(0.0, (self.rows - 1) as f64);
        let (i, j) = ((u.floor() as usize).min(self.cols - 2), (v.floor() as usize).min(self.rows - 2));
        let (fu, fv) = (u - i as f64, v - j as f64);
        let at = |c: usize, r: usize| f64::from(self.values[r * self.cols + c]);
        let top = at(i, j) * (1.0 - fu) + at(i + 1, j) * fu;
        let bottom = at(i, j + 1) * (1.0 - fu) + at(i + 1, j + 1) * fu;
        top * (1.0 - fv) + bottom * fv
    }

    /// As a float GeoTIFF (EPSG:4326, or `keys` given).
    fn tiff(&self, nodata: Option<&str>) -> Vec<u8> {
        geotiff_f32(
            self.cols,
            self.rows,
            (self.west, self.north),
            (self.step, self.step),
            &self.values,
            nodata,
            &GEOGRAPHIC,
        )
    }
}

/// GeoKeys: version 1.1.0, 3 keys: geographic model, `PixelIsArea`, EPSG:4326.
const GEOGRAPHIC: [u16; 16] = [1, 1, 0, 3, 1024, 0, 1, 2, 1025, 0, 1, 1, 2048, 0, 1, 4326];

/// GeoKeys of a projected model in `epsg`.
fn projected(epsg: u16) -> [u16; 16] {
    [1, 1, 0, 3, 1024, 0, 1, 1, 1025, 0, 1, 1, 3072, 0, 1, epsg]
}

/// The test's GeoTIFF writer: 32-bit floats, a tie point at the north-west
/// corner and a pixel scale.
fn geotiff_f32(
    cols: usize,
    rows: usize,
    (x0, y0): (f64, f64),
    (dx, dy): (f64, f64),
    values: &[f32],
    nodata: Option<&str>,
    keys: &[u16],
) -> Vec<u8> {
    let mut bytes = Vec::new();
    let mut encoder = TiffEncoder::new(Cursor::new(&mut bytes)).unwrap();
    let mut image = encoder.new_image::<colortype::Gray32Float>(cols as u32, rows as u32).unwrap();
    image.encoder().write_tag(Tag::ModelPixelScaleTag, &[dx, dy, 0.0][..]).unwrap();
    image.encoder().write_tag(Tag::ModelTiepointTag, &[0.0, 0.0, 0.0, x0, y0, 0.0][..]).unwrap();
    image.encoder().write_tag(Tag::GeoKeyDirectoryTag, keys).unwrap();
    if let Some(text) = nodata {
        image.encoder().write_tag(Tag::GdalNodata, text).unwrap();
    }
    image.write_data(values).unwrap();
    bytes
}

/// The local frame's metres east and north of the area's corner (a plane
/// approximation, good to a few centimetres over the test area).
fn local(lat: f64, lon: f64) -> (f64, f64) {
    ((lon - LON) * 111_320.0 * LAT.to_radians().cos(), (lat - LAT) * 111_132.0)
}

/// A hill in the middle of the area and a ridge crossing it north-south.
fn hill(lat: f64, lon: f64) -> f64 {
    let (x, y) = local(lat, lon);
    let hill = 40.0 * (-((x - 250.0).powi(2) + (y - 150.0).powi(2)) / (2.0 * 120.0f64.powi(2))).exp();
    let ridge = 15.0 * (-(x - 130.0).powi(2) / (2.0 * 20.0f64.powi(2))).exp();
    500.0 + hill + ridge
}

/// The test area: 400 m × 300 m at (45° N, 6° E), 3 UAVs, over `dem` files.
fn scenario(method: Method) -> Scenario {
    let mut s = Scenario { length_m: 400.0, width_m: 300.0, uavs: 3, ..Scenario::paper(400.0, method) };
    s.mission = Mission { origin_lat_deg: LAT, origin_lon_deg: LON, altitude_m: AGL, ..Mission::default() };
    s.terrain = Some(TerrainSpec { dems: vec!["hill.tif".into()], mode: AltitudeMode::Agl, tolerance_m: None });
    s
}

fn dem_of(bytes: &[u8]) -> Dem {
    Dem::new(vec![read_dem("hill.tif", bytes).unwrap()]).unwrap()
}

/// One CSV row: what the test needs of it.
#[derive(Debug, Clone)]
struct Row {
    uav: usize,
    sortie: usize,
    lat: f64,
    lon: f64,
    alt_amsl: f64,
    kind: String,
    eta_s: f64,
}

fn csv_rows(plan: &Plan) -> Vec<Row> {
    let csv = &export(plan, Format::Csv).unwrap()[0].text().to_owned();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap_or_else(|| panic!("no column {name}"));
    let (u, s, la, lo, alt, kind, eta) =
        (col("uav"), col("sortie"), col("lat"), col("lon"), col("alt_amsl_m"), col("kind"), col("eta_s"));
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            Row {
                uav: f[u].parse().unwrap(),
                sortie: f[s].parse().unwrap(),
                lat: f[la].parse().unwrap(),
                lon: f[lo].parse().unwrap(),
                alt_amsl: f[alt].parse().unwrap(),
                kind: f[kind].to_string(),
                eta_s: f[eta].parse().unwrap(),
            }
        })
        .collect()
}

/// Every sortie's flown points (the take-off and landing rows at the
/// cruise altitude over the base, where the legs begin and end).
fn sorties(rows: &[Row], raster: &Raster) -> Vec<Vec<Row>> {
    let mut out: Vec<Vec<Row>> = Vec::new();
    for r in rows {
        let mut r = r.clone();
        if r.kind == "takeoff" || r.kind == "land" {
            r.alt_amsl = raster.height(r.lat, r.lon) + AGL;
        }
        match out.last_mut() {
            Some(list) if list[0].uav == r.uav && list[0].sortie == r.sortie => list.push(r),
            _ => out.push(vec![r]),
        }
    }
    out
}

/// The lowest clearance over every leg, sampled every metre with the
/// test's own heights.
fn lowest_clearance(flights: &[Vec<Row>], raster: &Raster) -> f64 {
    let mut lowest = f64::INFINITY;
    for list in flights {
        for w in list.windows(2) {
            let (a, b) = (&w[0], &w[1]);
            let (ax, ay) = local(a.lat, a.lon);
            let (bx, by) = local(b.lat, b.lon);
            let n = ((bx - ax).hypot(by - ay)).ceil().max(1.0) as usize;
            for k in 0..=n {
                let t = k as f64 / n as f64;
                let (lat, lon) = (a.lat + (b.lat - a.lat) * t, a.lon + (b.lon - a.lon) * t);
                let alt = a.alt_amsl + (b.alt_amsl - a.alt_amsl) * t;
                lowest = lowest.min(alt - raster.height(lat, lon));
            }
        }
    }
    lowest
}

#[test]
fn a_geotiff_is_read_as_its_writer_wrote_it() {
    let raster = Raster::geographic(0.0001, hill);
    let dem = dem_of(&raster.tiff(Some("-9999")));
    // At samples, between them, and near the edges (half a sample inside).
    for (lat, lon) in [(45.001_05, 6.000_05), (45.0013, 6.0021), (45.0027, 6.0049), (LAT + 0.0059, LON - 0.0049)] {
        let h = dem.height(hexfleet_core::geo::LatLon { lat_deg: lat, lon_deg: lon }).unwrap();
        assert!((h - raster.height(lat, lon)).abs() < 1e-3, "{lat}, {lon}: {h} vs {}", raster.height(lat, lon));
    }
    let info = &dem.infos()[0];
    assert_eq!((info.columns, info.rows, info.crs.as_str()), (raster.cols, raster.rows, "EPSG:4326"));
    assert_eq!(info.nodata, Some(-9999.0));
    assert!((info.resolution_m - 11.1).abs() < 0.1, "{}", info.resolution_m);
    assert_eq!(info.sha256.len(), 64);
    let outside = dem.height(hexfleet_core::geo::LatLon { lat_deg: 46.0, lon_deg: 6.0 });
    assert_eq!(outside, Err(Missing::NotCovered));
    // A nodata sample is never a height.
    let mut holed = Raster::geographic(0.0001, hill);
    holed.values[10 * holed.cols + 10] = -9999.0;
    let dem = dem_of(&holed.tiff(Some("-9999")));
    let (lat, lon) = (holed.north - 10.5 * holed.step, holed.west + 10.7 * holed.step);
    assert_eq!(dem.height(hexfleet_core::geo::LatLon { lat_deg: lat, lon_deg: lon }), Err(Missing::NoData));
}

#[test]
fn waypoints_fly_the_agl_above_the_terrain_and_every_leg_keeps_its_clearance() {
    let raster = Raster::geographic(0.00005, hill);
    let dem = dem_of(&raster.tiff(None));
    for method in [Method::Cluster, Method::Balanced] {
        let level = plan(&scenario(method)).unwrap();
        let flown = fly(&level, &dem).unwrap();
        // Through the file: what a reader loads is what is checked.
        let flown = Plan::from_json(&flown.to_json()).unwrap();
        let rows = csv_rows(&flown);
        let cells: Vec<&Row> = rows.iter().filter(|r| r.kind == "cell").collect();
        assert_eq!(cells.len(), level.cells.len() - 1, "{method:?}: every cell once");
        for r in &cells {
            let agl = r.alt_amsl - raster.height(r.lat, r.lon);
            assert!((agl - AGL).abs() < 0.1, "{method:?}: a cell flown {agl:.3} m above the ground");
        }
        let flights = sorties(&rows, &raster);
        let lowest = lowest_clearance(&flights, &raster);
        let record = flown.terrain.as_ref().unwrap();
        assert!(lowest >= AGL - record.tolerance_m - 0.05, "{method:?}: {lowest:.2} m at the lowest");
        assert!((record.tolerance_m - 3.0).abs() < 1e-12, "10 % of the AGL by default");
        // The ridge needs climb points, and the planner's lowest clearance is the test's (within the sampling).
        assert!(rows.iter().any(|r| r.kind == "climb"), "{method:?}: the ridge gets climb points");
        assert!((record.lowest_clearance_m - lowest).abs() < 0.3, "{} vs {lowest}", record.lowest_clearance_m);
        // Flight times count the climbs: the metrics' climb is the altitude
        // gained along the CSV's points.
        let climbed: f64 =
            flights.iter().flat_map(|l| l.windows(2)).map(|w| (w[1].alt_amsl - w[0].alt_amsl).max(0.0)).sum();
        let metric: f64 = flown.metrics.per_uav.iter().map(|u| u.climb_m).sum();
        assert!((climbed - metric).abs() < 0.05 * flights.len() as f64, "{climbed} vs {metric}");
        assert!(flown.metrics.makespan_s > level.metrics.makespan_s, "climbs take time");
        assert_eq!(flown.tours, level.tours, "{method:?}: the same tours without endurance");
    }
}

#[test]
fn a_ridge_between_two_cells_gets_a_climb_point_and_a_flat_model_changes_only_the_altitudes() {
    // A flat valley at 300 m and a wall 25 m high north-south at x = 60 m,
    // between cell columns: every leg across it climbs.
    let wall = |lat: f64, lon: f64| {
        let (x, _) = local(lat, lon);
        300.0 + 25.0 * (-(x - 60.0).powi(2) / (2.0 * 6.0f64.powi(2))).exp()
    };
    let raster = Raster::geographic(0.00004, wall);
    let dem = dem_of(&raster.tiff(None));
    let s = scenario(Method::Cluster);
    let level = plan(&s).unwrap();
    let flown = fly(&level, &dem).unwrap();
    let record = flown.terrain.as_ref().unwrap();
    let climbs: Vec<_> = record.flights.iter().flatten().flatten().filter(|p| p.kind == PointKind::Climb).collect();
    assert!(!climbs.is_empty());
    for p in &climbs {
        assert!(p.terrain_m > 310.0, "a climb point sits over the wall: {p:?}");
        assert!(p.alt_m >= p.terrain_m + AGL - 0.01, "at the AGL above it: {p:?}");
        assert!((p.x_m - 60.0).abs() < 15.0, "near the wall: {p:?}");
    }
    let flights = sorties(&csv_rows(&flown), &raster);
    assert!(lowest_clearance(&flights, &raster) >= AGL - record.tolerance_m - 0.05);

    // Flat: the same plan, metres and times; only altitudes differ.
    let flat = Raster::geographic(0.0001, |_, _| 250.0);
    let flat_plan = fly(&level, &dem_of(&flat.tiff(None))).unwrap();
    assert_eq!((&flat_plan.owner, &flat_plan.tours, &flat_plan.sorties), (&level.owner, &level.tours, &level.sorties));
    for (a, b) in flat_plan.metrics.per_uav.iter().zip(&level.metrics.per_uav) {
        assert_eq!((a.distance_m, a.flight_time_s, a.climb_m), (b.distance_m, b.flight_time_s, 0.0));
    }
    assert!(flat_plan.terrain.as_ref().unwrap().flights.iter().flatten().flatten().all(|p| p.kind != PointKind::Climb));
    let level_files = export(&plan(&Scenario { terrain: None, ..s.clone() }).unwrap(), Format::Qgc).unwrap();
    let amsl = export(&flat_plan, Format::Qgc).unwrap();
    let relative = export_in(&flat_plan, Format::Qgc, AltitudeFrame::Relative).unwrap();
    for ((l, a), r) in level_files.iter().zip(&amsl).zip(&relative) {
        let items = |text: &str| {
            let v: serde_json::Value = serde_json::from_str(text).unwrap();
            v["mission"]["items"].as_array().unwrap().clone()
        };
        let (l, a, r) = (items(l.text()), items(a.text()), items(r.text()));
        assert_eq!(l, r, "relative to home, a flat model's mission is today's");
        for (li, ai) in l.iter().zip(&a) {
            assert_eq!(li["params"][4], ai["params"][4]);
            assert_eq!(li["params"][5], ai["params"][5]);
            if li["command"] != 20 {
                assert_eq!(ai["frame"], 0, "above mean sea level");
                assert_eq!(ai["params"][6].as_f64().unwrap(), 250.0 + AGL);
            }
        }
    }
}

#[test]
fn a_utm_model_and_a_geographic_model_of_one_hill_give_the_same_altitudes() {
    let geographic = Raster::geographic(0.00005, hill);
    // The same hill sampled every 4 m in UTM zone 32 N (6° E is its central meridian).
    let wgs = proj4rs::Proj::from_proj_string("+proj=longlat +datum=WGS84 +no_defs").unwrap();
    let utm = proj4rs::Proj::from_proj_string("+proj=utm +zone=32 +datum=WGS84 +units=m +no_defs").unwrap();
    let to_utm = |lat: f64, lon: f64| {
        let mut p = (lon.to_radians(), lat.to_radians(), 0.0);
        proj4rs::transform::transform(&wgs, &utm, &mut p).unwrap();
        (p.0, p.1)
    };
    let (w, n) = to_utm(LAT + 0.006, LON - 0.005);
    let (x0, y0) = (w.floor(), n.ceil());
    let (cols, rows, step) = (320, 260, 4.0);
    let mut values = Vec::new();
    for row in 0..rows {
        for col in 0..cols {
            let mut p = (x0 + (f64::from(col) + 0.5) * step, y0 - (f64::from(row) + 0.5) * step, 0.0);
            proj4rs::transform::transform(&utm, &wgs, &mut p).unwrap();
            values.push(hill(p.1.to_degrees(), p.0.to_degrees()) as f32);
        }
    }
    let bytes = geotiff_f32(cols as usize, rows as usize, (x0, y0), (step, step), &values, None, &projected(32632));
    let utm_dem = Dem::new(vec![read_dem("hill-utm.tif", &bytes).unwrap()]).unwrap();
    assert_eq!(utm_dem.infos()[0].crs, "EPSG:32632");
    let level = plan(&scenario(Method::Cluster)).unwrap();
    let a = fly(&level, &dem_of(&geographic.tiff(None))).unwrap();
    let b = fly(&level, &utm_dem).unwrap();
    let (ra, rb) = (a.terrain.unwrap(), b.terrain.unwrap());
    let worst = ra.cell_terrain_m.iter().zip(&rb.cell_terrain_m).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    assert!(worst < 0.25, "the two models differ by {worst:.3} m under a cell");
}

#[test]
fn sorties_stay_within_endurance_with_their_climbs() {
    // A steep hill: climbs cost a third of the flight.
    let steep = |lat: f64, lon: f64| {
        let (x, y) = local(lat, lon);
        400.0 + 120.0 * (-((x - 200.0).powi(2) + (y - 150.0).powi(2)) / (2.0 * 90.0f64.powi(2))).exp()
    };
    let raster = Raster::geographic(0.00005, steep);
    let dem = dem_of(&raster.tiff(None));
    let mut s = scenario(Method::Balanced);
    s.fleet = Fleet { endurance_s: Some(300.0), turnaround_s: 60.0, ..Fleet::default() };
    let level = plan(&s).unwrap();
    let flown = Plan::from_json(&fly(&level, &dem).unwrap().to_json()).unwrap();
    let usable = 300.0 * (1.0 - s.fleet.reserve);
    let uav = &s.fleet.resolve(3, &s.mission).unwrap()[0];
    let flights = sorties(&csv_rows(&flown), &raster);
    let mut counted = 0;
    for f in &flights {
        // The CSV's arrival at the last point (landing back over the base)
        // is the sortie's flight time; recompute it from its points.
        let mut t = 0.0;
        for (k, w) in f.windows(2).enumerate() {
            let (ax, ay) = local(w[0].lat, w[0].lon);
            let (bx, by) = local(w[1].lat, w[1].lon);
            let dz = w[1].alt_amsl - w[0].alt_amsl;
            let hover = if k > 0 && w[0].kind == "cell" { uav.hover_s } else { 0.0 };
            t += hover
                + (bx - ax).hypot(by - ay) / uav.speed_mps
                + dz.max(0.0) / uav.climb_mps
                + (-dz).max(0.0) / uav.descent_mps;
        }
        assert!(t <= usable + 0.5, "a sortie of {t:.1} s, {usable} s usable");
        assert!((t - f.last().unwrap().eta_s).abs() < 0.5, "{t} vs the CSV's {}", f.last().unwrap().eta_s);
        counted += 1;
    }
    assert_eq!(counted, flown.metrics.sorties);
    for u in &flown.metrics.per_uav {
        for s in &u.sorties {
            assert!(s.flight_time_s <= usable * (1.0 + 1e-9), "{s:?}");
        }
    }
    assert!(flown.metrics.sorties >= level.metrics.sorties);
}

#[test]
fn a_plan_file_keeps_its_flight_loads_without_the_model_and_is_checked_with_it() {
    let raster = Raster::geographic(0.00005, hill);
    let bytes = raster.tiff(None);
    let dem = dem_of(&bytes);
    let flown = fly(&plan(&scenario(Method::Cluster)).unwrap(), &dem).unwrap();
    let json = flown.to_json();
    let loaded = Plan::from_json(&json).unwrap();
    assert_eq!(loaded, flown);
    check_against(&loaded, &dem).unwrap();
    // Another model: refused by its hash.
    let other = dem_of(&Raster::geographic(0.00005, |lat, lon| hill(lat, lon) + 1.0).tiff(None));
    assert!(check_against(&loaded, &other).unwrap_err().to_string().contains("SHA-256"));
    // A waypoint's altitude edited by hand: refused by name.
    let mut value: serde_json::Value = serde_json::from_str(&json).unwrap();
    let point = &mut value["terrain"]["flights"][0][0][1]["alt_m"];
    *point = serde_json::json!(point.as_f64().unwrap() + 5.0);
    let err = Plan::from_json(&value.to_string()).unwrap_err().to_string();
    assert!(err.contains("terrain.flights[0][0]"), "{err}");
    // Without its record the scenario's terrain is missing.
    let mut value: serde_json::Value = serde_json::from_str(&json).unwrap();
    value.as_object_mut().unwrap().remove("terrain");
    assert!(Plan::from_json(&value.to_string()).unwrap_err().to_string().contains("terrain"));
    // A schema 6 file cannot hold terrain.
    let mut value: serde_json::Value = serde_json::from_str(&json).unwrap();
    value["schema_version"] = serde_json::json!(6);
    assert!(Plan::from_json(&value.to_string()).unwrap_err().to_string().contains("schema_version 7"));
}

#[test]
fn exports_give_absolute_altitudes_and_each_frame_what_it_means() {
    let raster = Raster::geographic(0.00005, hill);
    let flown = fly(&plan(&scenario(Method::Cluster)).unwrap(), &dem_of(&raster.tiff(None))).unwrap();
    let rows = csv_rows(&flown);
    let w = hexfleet_core::export::Waypoints::new(&flown).unwrap();
    let home = w.flights[0].home_amsl_m.unwrap();
    assert!((home - raster.height(rows[0].lat, rows[0].lon)).abs() < 0.01);
    for (frame, code) in [(AltitudeFrame::Amsl, 0), (AltitudeFrame::Relative, 3), (AltitudeFrame::Terrain, 10)] {
        let files = export_in(&flown, Format::Wpl, frame).unwrap();
        let lines: Vec<Vec<&str>> = files[0].text().lines().skip(1).map(|l| l.split('\t').collect()).collect();
        assert_eq!(lines[0][2], "0", "home is absolute");
        assert!((lines[0][10].parse::<f64>().unwrap() - home).abs() < 0.01, "home at its terrain height");
        for l in &lines[1..] {
            assert_eq!(l[2], code.to_string());
        }
        // The first cell's altitude in each frame.
        let first = rows.iter().find(|r| r.kind == "cell" && r.uav == 0).unwrap();
        let ground = raster.height(first.lat, first.lon);
        let alt: f64 = lines[2..].iter().find(|l| l[3] == "16").unwrap()[10].parse().unwrap();
        let want = match frame {
            AltitudeFrame::Amsl => ground + AGL,
            AltitudeFrame::Relative => ground + AGL - home,
            AltitudeFrame::Terrain => AGL,
        };
        assert!((alt - want).abs() < 0.1, "{frame:?}: {alt} vs {want}");
    }
    let kml = &export(&flown, Format::Kml).unwrap()[0].text().to_owned();
    assert!(kml.contains("<altitudeMode>absolute</altitudeMode>") && !kml.contains("relativeToGround"));
    let geojson: serde_json::Value = serde_json::from_str(export(&flown, Format::GeoJson).unwrap()[0].text()).unwrap();
    let tour = geojson["features"].as_array().unwrap().iter().find(|f| f["properties"]["kind"] == "tour").unwrap();
    let first = &tour["geometry"]["coordinates"][1];
    assert_eq!(first.as_array().unwrap().len(), 3, "3-D positions");
    assert!(tour["properties"]["altitude_datum"].is_string());
    // A plan without terrain has no absolute altitudes to give.
    let level = plan(&Scenario { terrain: None, ..scenario(Method::Cluster) }).unwrap();
    assert!(export_in(&level, Format::Qgc, AltitudeFrame::Amsl).unwrap_err().to_string().contains("elevation model"));
}

#[test]
fn bad_models_and_settings_get_one_clear_error_each() {
    let raster = Raster::geographic(0.0001, hill);
    let good = raster.tiff(Some("-9999"));
    let msg = |name: &str, bytes: &[u8]| read_dem(name, bytes).err().map(|e| e.to_string()).unwrap_or_default();
    // Truncated and corrupt files: an error, never a panic.
    for cut in [0, 4, 8, 20, 100, good.len() / 2, good.len() - 1] {
        assert!(read_dem("hill.tif", &good[..cut]).is_err(), "cut at {cut}");
    }
    let mut flipped = good.clone();
    for k in (8..flipped.len()).step_by(97) {
        flipped[k] ^= 0x5a;
    }
    let _ = read_dem("hill.tif", &flipped);
    assert!(msg("notes.txt", b"hello").contains("neither a GeoTIFF"));
    // An unsupported CRS is named.
    let mercator = geotiff_f32(4, 4, (0.0, 0.0), (10.0, 10.0), &[0.0; 16], None, &projected(3857));
    assert!(msg("m.tif", &mercator).contains("EPSG:3857"), "{}", msg("m.tif", &mercator));
    // A plain TIFF has no place on Earth.
    let mut plain = Vec::new();
    TiffEncoder::new(Cursor::new(&mut plain)).unwrap().write_image::<colortype::Gray32Float>(2, 2, &[0.0; 4]).unwrap();
    assert!(msg("plain.tif", &plain).contains("GeoTIFF keys"));
    // SRTM: the wrong size, and a name without its corner.
    assert!(msg("N45E006.hgt", &[0u8; 1000]).contains("1201 × 1201"));
    assert!(msg("tile.hgt", &vec![0u8; 1201 * 1201 * 2]).contains("south-west corner"));
    let srtm = read_dem("N45E006.hgt", &vec![0u8; 1201 * 1201 * 2]).unwrap();
    assert_eq!(srtm.info.resolution_m.round(), 93.0, "3″ at 45° N: 92.8 m east-west, 92.7 m north-south");

    let level = plan(&scenario(Method::Cluster)).unwrap();
    // A model that misses the area names the missing extent.
    let small =
        Raster { cols: 20, rows: 20, values: raster.values[..400].to_vec(), ..Raster::geographic(0.0001, hill) };
    let err = fly(&level, &dem_of(&small.tiff(None))).unwrap_err().to_string();
    assert!(err.contains("does not cover") && err.contains("latitudes 45.0") && err.contains("more points"), "{err}");
    // Nodata under a waypoint names the cell.
    let mut holed = Raster::geographic(0.0001, hill);
    for v in &mut holed.values {
        *v = -9999.0;
    }
    let err = fly(&level, &dem_of(&holed.tiff(Some("-9999")))).unwrap_err().to_string();
    assert!(err.contains("nodata") && err.contains("cell 0"), "{err}");
    // AGL ≤ 0 and a tolerance as large as the AGL.
    let dem = dem_of(&good);
    let mut bad = level.clone();
    bad.scenario.mission.altitude_m = 0.0;
    assert!(fly(&bad, &dem).is_err());
    let mut bad = level.clone();
    bad.scenario.terrain.as_mut().unwrap().tolerance_m = Some(30.0);
    assert!(fly(&bad, &dem).unwrap_err().to_string().contains("tolerance"));
    // Above a base in the valley: a waypoint on the hill too close to the
    // ground is refused by name.
    let mut s = scenario(Method::Cluster);
    s.sink = Some(0);
    s.terrain.as_mut().unwrap().mode = AltitudeMode::Base;
    let err = fly(&plan(&s).unwrap(), &dem).unwrap_err().to_string();
    assert!(err.contains("above its base") && err.contains("altitude mode agl"), "{err}");
}
