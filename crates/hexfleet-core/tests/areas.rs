//! Polygon areas with no-fly zones, checked independently of the router:
//! every cell once, every centre in the allowed region, no flown segment
//! through a zone (geo's DE-9IM `relate`), exports equal to the flown path.
#![allow(clippy::unwrap_used)]

use geo::{Contains, Distance, Euclidean, Intersects, Line, LineString, Point, Polygon, Relate, coord};
use glam::DVec2;
use hexfleet_core::area::{AreaSpec, Rings, polygon_of};
use hexfleet_core::export::{Format, Waypoints, export};
use hexfleet_core::geo::GeoFrame;
use hexfleet_core::mission::Mission;
use hexfleet_core::tour::flown_path;
use hexfleet_core::{Layout, Method, Plan, PlanError, Scenario, plan};
use proptest::prelude::*;

/// Local metres → a WGS84 ring around Paris (x east, y north).
fn ring(points: &[(f64, f64)]) -> Rings {
    let frame = GeoFrame::new(&Mission::default());
    let mut ring: Vec<[f64; 2]> = points
        .iter()
        .map(|&(x, y)| {
            let p = frame.to_wgs84(DVec2::new(x, y));
            [p.lon_deg, p.lat_deg]
        })
        .collect();
    ring.push(ring[0]);
    vec![ring]
}

fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Rings {
    ring(&[(x0, y0), (x1, y0), (x1, y1), (x0, y1)])
}

fn scenario(boundary: Vec<Rings>, no_fly: Vec<Rings>, margin: f64, method: Method, layout: Layout) -> Scenario {
    let area = AreaSpec { boundary, no_fly, no_fly_margin_m: margin };
    let mut s = Scenario::polygon(area).unwrap();
    s.method = method;
    s.layout = layout;
    s
}

fn l_shape() -> Vec<Rings> {
    vec![ring(&[(0.0, 0.0), (600.0, 0.0), (600.0, 250.0), (250.0, 250.0), (250.0, 600.0), (0.0, 600.0)])]
}

/// Every check of a polygon plan, against geo predicates only.
fn check(plan: &Plan, margin: f64, raw_zones: &[Polygon<f64>]) {
    plan.check().unwrap();
    // The lower bounds (flown around the zones) are below what the plan flies.
    let m = &plan.metrics;
    assert!(m.longest_lower_bound_m <= m.max_distance_m + 1e-6, "{} > {}", m.longest_lower_bound_m, m.max_distance_m);
    assert!(m.makespan_lower_bound_s <= m.makespan_s + 1e-6, "{} > {}", m.makespan_lower_bound_s, m.makespan_s);
    let area = plan.area.as_ref().expect("a polygon plan stores its local area");
    let allowed = polygon_multi(&area.allowed_m);
    let zones: Vec<Polygon<f64>> = area.no_fly_m.iter().map(polygon_of).collect();
    let prepared = plan.scenario.prepare_with(Some(area)).unwrap();
    let grid = &prepared.grid;
    if plan.scenario.layout == Layout::Paper {
        for c in &plan.cells {
            let p = Point::new(c.x_m, c.y_m);
            assert!(allowed.intersects(&p), "cell {} centre outside the allowed region", c.id);
        }
    }
    for (uav, tour) in plan.tours.iter().enumerate() {
        let path = flown_path(grid, tour);
        for w in path.windows(2) {
            let line = Line::new(coord! { x: w[0].x, y: w[0].y }, coord! { x: w[1].x, y: w[1].y });
            for (z, zone) in zones.iter().enumerate() {
                let crosses = line.relate(zone).matches("T********").unwrap();
                assert!(!crosses, "UAV {uav}: leg {:?} → {:?} crosses no-fly zone {z}", w[0], w[1]);
            }
            if margin > 0.0 {
                for zone in raw_zones {
                    let d = Euclidean.distance(&line, zone);
                    assert!(d >= margin * 0.98, "UAV {uav}: leg {:?} → {:?} only {d} m from a zone", w[0], w[1]);
                }
            }
        }
        // The tour's length is the flown polyline's.
        let polyline: f64 = path.windows(2).map(|w| w[0].distance(w[1])).sum();
        let stored = plan.metrics.per_uav[uav].distance_m;
        assert!((polyline - stored).abs() < 1e-6 * stored.max(1.0), "UAV {uav}: {polyline} vs {stored}");
    }
    // Exports hold the flown polyline, waypoint for waypoint.
    let w = Waypoints::new(plan).unwrap();
    let frame = GeoFrame::new(&plan.scenario.mission);
    let csv = &export(plan, Format::Csv).unwrap()[0].text().to_owned();
    for (uav, tour) in plan.tours.iter().enumerate() {
        let path = flown_path(grid, tour);
        let flight: Vec<DVec2> = w.flights[uav].waypoints.iter().map(|wp| wp.local_m).collect();
        assert_eq!(flight, path, "UAV {uav}: exported waypoints differ from the flown path");
        let rows: Vec<(f64, f64)> = csv
            .lines()
            .skip(1)
            .filter(|l| l.split(',').next() == Some(&uav.to_string()))
            .map(|l| {
                let f: Vec<&str> = l.split(',').collect();
                (f[6].parse().unwrap(), f[7].parse().unwrap())
            })
            .collect();
        assert_eq!(rows.len(), path.len());
        for (row, p) in rows.iter().zip(&path) {
            let g = frame.to_wgs84(*p);
            assert!((row.0 - g.lat_deg).abs() < 1e-6 && (row.1 - g.lon_deg).abs() < 1e-6);
        }
    }
}

fn polygon_multi(rings: &[Rings]) -> geo::MultiPolygon<f64> {
    geo::MultiPolygon::new(rings.iter().map(polygon_of).collect())
}

fn local(rings: &Rings, s: &Scenario) -> Polygon<f64> {
    let frame = GeoFrame::new(&s.mission);
    let pts: Vec<_> = rings[0]
        .iter()
        .map(|&[lon_deg, lat_deg]| {
            let p = frame.to_local(hexfleet_core::geo::LatLon { lat_deg, lon_deg });
            coord! { x: p.x, y: p.y }
        })
        .collect();
    Polygon::new(LineString::new(pts), Vec::new())
}

#[test]
fn a_concave_field_is_covered_once_by_every_method_without_zones() {
    for method in Method::ALL {
        for layout in Layout::ALL {
            let s = scenario(l_shape(), Vec::new(), 0.0, method, layout);
            let p = plan(&s).unwrap();
            check(&p, 0.0, &[]);
            // No cell in the L's missing square (cover cells reach r past the edge).
            let reach = if layout == Layout::Cover { 20.0 } else { 0.0 };
            for c in &p.cells {
                assert!(!(c.x_m > 250.0 + reach && c.y_m > 250.0 + reach), "{method:?} {layout:?}: cell {}", c.id);
            }
        }
    }
}

#[test]
fn a_zone_that_splits_the_field_is_flown_around_by_every_method() {
    // A band across the whole field, wider than it: two pieces.
    let zones = vec![rect(-50.0, 280.0, 650.0, 330.0)];
    for method in Method::ALL {
        let s = scenario(vec![rect(0.0, 0.0, 600.0, 600.0)], zones.clone(), 0.0, method, Layout::Paper);
        let p = plan(&s).unwrap();
        check(&p, 0.0, &[]);
        let north = p.cells.iter().filter(|c| c.y_m >= 329.9).count();
        let south = p.cells.iter().filter(|c| c.y_m <= 280.1).count();
        assert!(north > 50 && south > 50 && north + south == p.cells.len(), "{north} + {south} of {}", p.cells.len());
        // Some tour crosses from one piece to the other, around the band.
        let grid = p.scenario.prepare_with(p.area.as_ref()).unwrap().grid;
        let bends: usize = p.tours.iter().map(|t| flown_path(&grid, t).len() - t.len() - 1).sum();
        assert!(bends > 0, "{method:?}: no leg bends around the band");
    }
}

#[test]
fn twenty_small_zones_with_a_margin_are_never_entered() {
    let mut zones = Vec::new();
    for i in 0..5 {
        for j in 0..4 {
            let (x, y) = (80.0 + 110.0 * f64::from(i), 90.0 + 130.0 * f64::from(j));
            zones.push(ring(&[(x, y), (x + 30.0, y + 5.0), (x + 25.0, y + 35.0), (x - 5.0, y + 20.0)]));
        }
    }
    for method in Method::ALL {
        for layout in Layout::ALL {
            let s = scenario(vec![rect(0.0, 0.0, 600.0, 600.0)], zones.clone(), 10.0, method, layout);
            let raw: Vec<Polygon<f64>> = zones.iter().map(|z| local(z, &s)).collect();
            let p = plan(&s).unwrap();
            check(&p, 10.0, &raw);
            if layout == Layout::Paper {
                for c in &p.cells {
                    let centre = Point::new(c.x_m, c.y_m);
                    assert!(raw.iter().all(|z| Euclidean.distance(&centre, z) >= 9.99), "cell {} too close", c.id);
                }
            } else {
                // Cover: every allowed point lies in some cell's hexagon (sampled).
                let grid = p.scenario.prepare_with(p.area.as_ref()).unwrap().grid;
                let allowed = polygon_multi(&p.area.as_ref().unwrap().allowed_m);
                for k in 0..2000 {
                    let q = DVec2::new(f64::from(k % 50) * 12.1 + 1.0, f64::from(k / 50) * 14.7 + 1.0);
                    if allowed.contains(&Point::new(q.x, q.y)) {
                        assert!(grid.locate(q).is_some(), "{method:?}: allowed point {q} in no cell");
                    }
                }
            }
        }
    }
}

#[test]
fn polygon_plans_round_trip_through_their_file_byte_for_byte() {
    let s = scenario(l_shape(), vec![rect(100.0, 100.0, 150.0, 180.0)], 5.0, Method::Balanced, Layout::Cover);
    let p = plan(&s).unwrap();
    let text = p.to_json();
    assert!(text.contains("\"schema_version\": 11"));
    let back = Plan::from_json(&text).unwrap();
    assert_eq!(back.to_json(), text);
    assert_eq!(plan(&s).unwrap().to_json(), text, "the same inputs give the same bytes");
    // An edited local ring is refused.
    let edited = text.replacen(
        "\"allowed_m\": [",
        "\"allowed_m\": [[[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [0.0, 0.0]]]], \"x\": [",
        1,
    );
    assert!(Plan::from_json(&edited).is_err());
}

#[test]
fn bad_areas_get_one_clear_error() {
    let field = vec![rect(0.0, 0.0, 300.0, 300.0)];
    let all_no_fly =
        AreaSpec { boundary: field.clone(), no_fly: vec![rect(-10.0, -10.0, 310.0, 310.0)], no_fly_margin_m: 0.0 };
    let err = Scenario::polygon(all_no_fly).and_then(|s| plan(&s).map(|_| ())).unwrap_err();
    assert_eq!(err.to_string(), "invalid area: the boundary lies entirely inside no-fly zones");

    // A ring-shaped zone encloses part of the field, away from the sink.
    let mut ring_zone = rect(20.0, 20.0, 120.0, 120.0);
    let hole = rect(50.0, 50.0, 90.0, 90.0).remove(0);
    ring_zone.push(hole.into_iter().rev().collect());
    let s = scenario(field.clone(), vec![ring_zone], 0.0, Method::Cluster, Layout::Paper);
    let err = plan(&s).unwrap_err();
    assert!(err.to_string().contains("cannot be reached from the sink"), "{err}");

    // The sink's centre in a zone (cover layout keeps such cells).
    let s = scenario(field.clone(), vec![rect(130.0, 130.0, 170.0, 170.0)], 0.0, Method::Cluster, Layout::Cover);
    let prepared = s.prepare().unwrap();
    let inside = (0..prepared.grid.len() as u32)
        .find(|&c| {
            let p = prepared.grid.centre(c);
            p.x > 135.0 && p.x < 165.0 && p.y > 135.0 && p.y < 165.0
        })
        .unwrap();
    let err = plan(&Scenario { sink: Some(inside), ..s }).unwrap_err();
    assert!(matches!(err, PlanError::SinkInNoFly(_)), "{err}");

    let margin = AreaSpec { boundary: field, no_fly: Vec::new(), no_fly_margin_m: -1.0 };
    let err = Scenario::polygon(margin).unwrap_err().to_string();
    assert!(err.contains("no-fly margin") && err.contains("0 to 10000"), "{err}");
}

#[test]
fn nested_ring_zones_enclosing_the_sink_are_refused_not_planned_with_endless_legs() {
    // Zone A rings the whole field; zone B, a ring inside it, encloses the sink.
    let mut a = rect(-100.0, -100.0, 700.0, 700.0);
    a.push(rect(20.0, 20.0, 580.0, 580.0).remove(0).into_iter().rev().collect());
    let mut b = rect(200.0, 200.0, 400.0, 400.0);
    b.push(rect(250.0, 250.0, 350.0, 350.0).remove(0).into_iter().rev().collect());
    for zones in [vec![a.clone(), b.clone()], vec![b, a]] {
        let s = scenario(vec![rect(0.0, 0.0, 600.0, 600.0)], zones, 0.0, Method::Cluster, Layout::Paper);
        let err = plan(&s).unwrap_err();
        assert!(err.to_string().contains("cannot be reached from the sink"), "{err}");
    }
}

#[test]
fn overlapping_boundary_parts_are_merged() {
    let s = scenario(
        vec![rect(0.0, 0.0, 200.0, 200.0), rect(100.0, 0.0, 300.0, 200.0)],
        Vec::new(),
        0.0,
        Method::Cluster,
        Layout::Paper,
    );
    let p = plan(&s).unwrap();
    p.check().unwrap();
    let overlap = p.cells.iter().filter(|c| c.x_m > 110.0 && c.x_m < 190.0).count();
    assert!(overlap > 10, "the overlap of the two parts holds {overlap} cells");
}

#[test]
fn areas_too_far_apart_or_with_too_many_rows_are_refused_before_tessellating() {
    // Two 10 m squares 1,200 km apart: few cells, but wider than a plan may span.
    let far = AreaSpec {
        boundary: vec![rect(0.0, 0.0, 10.0, 10.0), rect(0.0, 1.2e6, 10.0, 1.2e6 + 10.0)],
        no_fly: Vec::new(),
        no_fly_margin_m: 0.0,
    };
    let err = Scenario::polygon(far).unwrap_err().to_string();
    assert!(err.contains("spans 1200 km"), "{err}");
    // 500 km apart at r = 1 cm: 200 m² of cells, but 33 million lattice rows.
    let tall = AreaSpec {
        boundary: vec![rect(0.0, 0.0, 10.0, 10.0), rect(0.0, 5e5, 10.0, 5e5 + 10.0)],
        no_fly: Vec::new(),
        no_fly_margin_m: 0.0,
    };
    let mut s = Scenario::polygon(tall).unwrap();
    s.radius_m = 0.01;
    let err = plan(&s).unwrap_err();
    assert!(matches!(err, PlanError::TooManyCells { .. }), "{err}");
}

/// A random star-shaped (hence simple) polygon around `centre`.
fn star(centre: (f64, f64), radii: &[f64]) -> Vec<(f64, f64)> {
    let n = radii.len();
    (0..n)
        .map(|k| {
            let a = std::f64::consts::TAU * k as f64 / n as f64;
            (centre.0 + radii[k] * a.cos(), centre.1 + radii[k] * a.sin())
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// Random simple fields with random holes and zones: every method plans
    /// them, every cell once, no leg through a zone.
    #[test]
    fn random_fields_with_holes_are_planned_around_their_zones(
        radii in prop::collection::vec(150.0..400.0f64, 5..12),
        zones in prop::collection::vec((-200.0..200.0f64, -200.0..200.0f64, prop::collection::vec(15.0..50.0f64, 3..7)), 0..5),
        hole in prop::option::of(prop::collection::vec(20.0..60.0f64, 3..6)),
        method in prop::sample::select(Method::ALL.to_vec()),
        cover in any::<bool>(),
        margin in prop::sample::select(vec![0.0, 4.0]),
    ) {
        let mut boundary = ring(&star((500.0, 500.0), &radii));
        if let Some(h) = hole {
            let mut r = ring(&star((500.0, 500.0), &h)).remove(0);
            r.reverse();
            boundary.push(r);
        }
        let zones: Vec<Rings> = zones.iter().map(|(x, y, r)| ring(&star((500.0 + x, 500.0 + y), r))).collect();
        let layout = if cover { Layout::Cover } else { Layout::Paper };
        let area = AreaSpec { boundary: vec![boundary], no_fly: zones, no_fly_margin_m: margin };
        let Ok(mut s) = Scenario::polygon(area) else { return Ok(()) };
        s.method = method;
        s.layout = layout;
        s.radius_m = 25.0;
        match plan(&s) {
            Ok(p) => check(&p, 0.0, &[]),
            // A zone may enclose cells or swallow the sink's neighbourhood: a clear error, never a panic.
            Err(e) => prop_assert!(matches!(e, PlanError::Area(_) | PlanError::SinkInNoFly(_) | PlanError::InvalidUavCount { .. }), "{e}"),
        }
    }
}

/// A small polygon plan's file (an L with one zone, r = 40 m), once.
fn polygon_plan_text() -> &'static str {
    static TEXT: std::sync::OnceLock<String> = std::sync::OnceLock::new();
    TEXT.get_or_init(|| {
        let mut s = scenario(l_shape(), vec![rect(100.0, 100.0, 160.0, 170.0)], 5.0, Method::Balanced, Layout::Cover);
        s.radius_m = 40.0;
        plan(&s).unwrap().to_json()
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    /// An edited polygon plan file (digits changed, bytes cut or dropped, in
    /// its area's rings as anywhere) is refused with an error or loads to a
    /// plan that passes its check; it never panics.
    #[test]
    fn edited_polygon_plan_files_are_refused_or_consistent(
        edits in prop::collection::vec((any::<prop::sample::Index>(), 0u8..3, 0u8..10), 1..4),
    ) {
        let mut bytes = polygon_plan_text().as_bytes().to_vec();
        for (at, kind, digit) in edits {
            if bytes.is_empty() {
                break;
            }
            let i = at.index(bytes.len());
            match kind {
                0 if bytes[i].is_ascii_digit() => bytes[i] = b'0' + digit,
                0 | 1 => { bytes.remove(i); }
                _ => bytes.truncate(i),
            }
        }
        let text = String::from_utf8_lossy(&bytes);
        if let Ok(loaded) = Plan::from_json(&text) {
            prop_assert!(loaded.check().is_ok());
            prop_assert_eq!(Plan::from_json(&loaded.to_json()).unwrap(), loaded);
        }
    }
}

/// A rectangle `along` metres deep and `across` wide, its near edge
/// `offset` metres from `centre` in direction `angle` (radians), turned
/// with it.
fn zone_beside(centre: (f64, f64), angle: f64, offset: f64, along: f64, across: f64) -> Rings {
    let (s, c) = angle.sin_cos();
    let at = |a: f64, b: f64| (centre.0 + a * c - b * s, centre.1 + a * s + b * c);
    ring(&[
        at(offset, -across / 2.0),
        at(offset + along, -across / 2.0),
        at(offset + along, across / 2.0),
        at(offset, across / 2.0),
    ])
}

proptest! {
    // A fixed seed: a quality property (not an invariant) runs on the same
    // fields every time. Other seeds were tried by hand (PROPTEST_RNG_SEED).
    #![proptest_config(ProptestConfig {
        cases: 24,
        rng_seed: prop::test_runner::RngSeed::Fixed(29),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    /// A no-fly zone beside the sink (a wall across a UAV's way out, or a
    /// block; on any side, at any angle) is balanced as the open field is:
    /// Jain on distance at least 0.98, and every cell once, no leg through
    /// the zone. The zone leaves a way round it at both ends.
    #[test]
    fn a_zone_beside_the_sink_is_balanced_as_an_open_field_is(
        side in 800.0..1200.0f64,
        wall in any::<bool>(),
        angle in 0.0..std::f64::consts::TAU,
        offset in 40.0..80.0f64,
        depth in 30.0..60.0f64,
        extent in 0.3..0.7f64,
        uavs in 4usize..9,
    ) {
        let centre = (side / 2.0, side / 2.0);
        let (along, across) = if wall { (depth, extent * side) } else { (extent * side / 2.0, extent * side / 2.0) };
        let zone = zone_beside(centre, angle, offset, along, across);
        // The field a metre off the frame's axes: the paper layout's odd rows
        // start at x = 0, a centre on the boundary line (see `check`).
        let mut s = scenario(vec![rect(1.0, 1.0, side, side)], vec![zone], 0.0, Method::Balanced, Layout::Paper);
        s.uavs = uavs;
        let p = plan(&s).unwrap();
        check(&p, 0.0, &[]);
        let m = &p.metrics;
        if let Some(dir) = std::env::var_os("ZONE_FIELDS_OUT") {
            std::fs::write(std::path::Path::new(&dir).join(format!("zone-{uavs}-{:.0}-{:.0}.json", angle * 100.0, extent * 100.0)), p.to_json()).unwrap();
        }
        if std::env::var_os("ZONE_FIELDS").is_some() {
            eprintln!("zone field: side {side:.0} wall {wall} angle {angle:.2} offset {offset:.0} extent {extent:.2} uavs {uavs}: J {:.4} gap {:.4}", m.jain_distance, m.max_distance_m / m.longest_lower_bound_m);
        }
        prop_assert!(m.jain_distance >= 0.98, "Jain on distance {:.4}", m.jain_distance);
        // The longest tour within 8 % of its lower bound (which counts the
        // detours round the zone; an open field of this size is within 2-4 %).
        prop_assert!(m.max_distance_m <= 1.08 * m.longest_lower_bound_m, "longest {:.1} m, bound {:.1} m", m.max_distance_m, m.longest_lower_bound_m);
    }
}
