//! Points missions: every point visited once, sorties within the
//! endurance (recomputed here from the plan file's JSON with this test's
//! own distances), a min-max mTSP benchmark instance against its
//! published best-known value, and the bad inputs.
#![allow(clippy::unwrap_used, clippy::float_cmp)] // exact holds as written

use hexfleet_core::base::{BaseSpec, Place};
use hexfleet_core::fleet::Fleet;
use hexfleet_core::points::PointOfInterest;
use hexfleet_core::{Method, Plan, Scenario, plan};
use serde_json::Value;

fn points_scenario(points: Vec<PointOfInterest>, base: (f64, f64), uavs: usize, method: Method) -> Scenario {
    Scenario {
        uavs,
        bases: vec![BaseSpec { name: "base".into(), at: Place::Local { x_m: base.0, y_m: base.1 }, pads: None }],
        points: Some(points),
        ..Scenario::paper(100.0, method)
    }
}

fn scattered(count: usize) -> Vec<PointOfInterest> {
    (0..count)
        .map(|i| PointOfInterest {
            x_m: f64::from((i as u32 * 7919) % 1201),
            y_m: f64::from((i as u32 * 6271) % 997),
            name: Some(format!("node {i}")),
            hover_s: None,
        })
        .collect()
}

/// Checks a plan file as a reader would: every point in exactly one
/// sortie, each sortie from its UAV's base, and each sortie's flight time
/// (this test's own Euclidean distances, the file's speed and hover)
/// within the usable endurance.
fn check_file(json: &str, usable_s: f64) {
    let v: Value = serde_json::from_str(json).unwrap();
    assert_eq!(v["schema_version"], 11);
    let points: Vec<(f64, f64)> = v["scenario"]["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| (p["x_m"].as_f64().unwrap(), p["y_m"].as_f64().unwrap()))
        .collect();
    let bases: Vec<(f64, f64)> = v["bases"]
        .as_array()
        .unwrap()
        .iter()
        .map(|b| (b["x_m"].as_f64().unwrap(), b["y_m"].as_f64().unwrap()))
        .collect();
    let speed = v["scenario"]["mission"]["speed_mps"].as_f64().unwrap();
    let hover = v["scenario"]["mission"]["hover_s"].as_f64().unwrap();
    let at = |id: u64| -> (f64, f64) {
        let id = id as usize;
        if id < points.len() { points[id] } else { bases[0] }
    };
    let mut seen = vec![0; points.len()];
    for sorties in v["sorties"].as_array().unwrap() {
        for sortie in sorties.as_array().unwrap() {
            let ids: Vec<u64> = sortie.as_array().unwrap().iter().map(|x| x.as_u64().unwrap()).collect();
            assert_eq!(at(ids[0]), bases[0], "a sortie starts at the base");
            let mut length = 0.0;
            for k in 0..ids.len() {
                let (a, b) = (at(ids[k]), at(ids[(k + 1) % ids.len()]));
                length += ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt();
            }
            for &id in &ids[1..] {
                seen[id as usize] += 1;
            }
            let time = length / speed + hover * (ids.len() - 1) as f64;
            assert!(time <= usable_s * (1.0 + 1e-9), "sortie of {time} s over {usable_s} s");
        }
    }
    assert!(seen.iter().all(|&n| n == 1), "every point once: {seen:?}");
}

/// Asserts two plan texts are equal, naming the first line that differs.
fn same(a: &str, b: &str, what: &str) {
    if let Some((k, (x, y))) = a.lines().zip(b.lines()).enumerate().find(|(_, (x, y))| x != y) {
        panic!("{what}: line {} differs: {x} / {y}", k + 1);
    }
    assert_eq!(a.len(), b.len(), "{what}");
}

#[test]
fn every_point_is_flown_once_within_the_endurance_read_back_from_the_file() {
    for method in [Method::Balanced, Method::Cluster] {
        let mut s = points_scenario(scattered(240), (600.0, 500.0), 5, method);
        s.fleet = Fleet { endurance_s: Some(600.0), ..Fleet::default() };
        let p = plan(&s).unwrap();
        let json = p.to_json();
        check_file(&json, 600.0 * (1.0 - s.fleet.reserve));
        assert!(p.metrics.sorties > 5, "the endurance splits the tours: {} sorties", p.metrics.sorties);
        // The file loads back to the same plan, and the same inputs give the same bytes.
        same(&Plan::from_json(&json).unwrap().to_json(), &json, "loaded back");
        same(&plan(&s).unwrap().to_json(), &json, "planned again");
    }
}

#[test]
fn the_longest_tour_of_eil51_with_three_uavs_is_within_5_percent_of_the_best_known() {
    let text = include_str!("../../../benches/data/mtsplib/eil51.csv");
    let rows: Vec<(f64, f64)> = text
        .lines()
        .skip(1)
        .map(|l| {
            let (x, y) = l.split_once(',').unwrap();
            (x.trim().parse().unwrap(), y.trim().parse().unwrap())
        })
        .collect();
    let points: Vec<PointOfInterest> =
        rows[1..].iter().map(|&(x, y)| PointOfInterest { x_m: x, y_m: y, name: None, hover_s: None }).collect();
    let mut s = points_scenario(points, rows[0], 3, Method::Balanced);
    s.mission.hover_s = 0.0;
    let p = plan(&s).unwrap();
    // mTSPLib MinMaxMTSP, eil51, m = 3, unrounded Euclidean distances.
    let best_known = 159.5715;
    let longest = p.metrics.max_distance_m;
    assert!(longest <= best_known * 1.05, "longest tour {longest:.4}, best known {best_known}");
    assert!(longest >= p.metrics.longest_lower_bound_m, "the bound holds");
    assert_eq!(p.cells.len(), 50);
}

#[test]
fn a_point_out_of_reach_and_coalition_formation_are_refused_with_reasons() {
    let mut pts = scattered(20);
    pts.push(PointOfInterest { x_m: 9000.0, y_m: 0.0, name: Some("Far pump".into()), hover_s: None });
    let mut s = points_scenario(pts, (600.0, 500.0), 2, Method::Balanced);
    s.fleet = Fleet { endurance_s: Some(600.0), ..Fleet::default() };
    let text = plan(&s).unwrap_err().to_string();
    assert!(text.contains("point 21 (\"Far pump\")") && text.contains("m from the nearest base"), "{text}");
    let s = points_scenario(scattered(20), (600.0, 500.0), 2, Method::Coalition);
    assert!(plan(&s).unwrap_err().to_string().contains("coalition formation needs start cells"));
    let cell_base = Scenario {
        bases: vec![BaseSpec { name: "b".into(), at: Place::Cell(3), pads: None }],
        ..points_scenario(scattered(20), (0.0, 0.0), 2, Method::Cluster)
    };
    assert!(plan(&cell_base).unwrap_err().to_string().contains("not a cell"));
}

#[test]
fn a_version_9_file_cannot_claim_points() {
    let p = plan(&points_scenario(scattered(30), (600.0, 500.0), 2, Method::Cluster)).unwrap();
    let old = p.to_json().replacen("\"schema_version\": 11", "\"schema_version\": 9", 1);
    let text = Plan::from_json(&old).unwrap_err().to_string();
    assert!(text.contains("points missions need schema_version 10"), "{text}");
}

#[test]
fn a_points_own_hover_replaces_the_uavs_in_times_sorties_and_exports() {
    let mut pts = scattered(60);
    for (i, p) in pts.iter_mut().enumerate() {
        p.hover_s = (i % 3 == 0).then_some(40.0);
    }
    let mut s = points_scenario(pts.clone(), (600.0, 500.0), 3, Method::Balanced);
    s.fleet = Fleet { endurance_s: Some(900.0), ..Fleet::default() };
    let p = plan(&s).unwrap();
    let usable = 900.0 * (1.0 - s.fleet.reserve);
    // Each sortie's time from the file: distance at the speed, each point's own hover or the UAV's.
    let v: Value = serde_json::from_str(&p.to_json()).unwrap();
    let speed = v["scenario"]["mission"]["speed_mps"].as_f64().unwrap();
    let hover = v["scenario"]["mission"]["hover_s"].as_f64().unwrap();
    for (u, list) in v["sorties"].as_array().unwrap().iter().enumerate() {
        for (k, sortie) in list.as_array().unwrap().iter().enumerate() {
            let ids: Vec<usize> = sortie.as_array().unwrap().iter().map(|x| x.as_u64().unwrap() as usize).collect();
            let held: f64 = ids[1..].iter().map(|&c| pts[c].hover_s.unwrap_or(hover)).sum();
            let distance = v["metrics"]["per_uav"][u]["sorties"][k]["distance_m"].as_f64().unwrap();
            let time = distance / speed + held;
            let recorded = v["metrics"]["per_uav"][u]["sorties"][k]["flight_time_s"].as_f64().unwrap();
            assert!((time - recorded).abs() < 1e-6, "UAV {u} sortie {k}: {time} against {recorded}");
            assert!(time <= usable * (1.0 + 1e-9), "within the endurance");
        }
    }
    // QGroundControl holds 40 s at those points and the UAV's 5 s elsewhere.
    let files = hexfleet_core::export::export(&p, hexfleet_core::export::Format::Qgc).unwrap();
    let mut holds: Vec<f64> = Vec::new();
    for file in &files {
        let q: Value = serde_json::from_slice(&file.contents).unwrap();
        for item in q["mission"]["items"].as_array().unwrap() {
            if item["command"] == 16 && item["params"][0].as_f64().unwrap() > 0.0 {
                holds.push(item["params"][0].as_f64().unwrap());
            }
        }
    }
    assert_eq!(holds.iter().filter(|&&h| h == 40.0).count(), 20, "{holds:?}");
    assert_eq!(holds.iter().filter(|&&h| h == 5.0).count(), 40, "{holds:?}");
}

#[test]
fn points_in_a_field_fly_around_its_no_fly_zones_and_points_in_a_zone_are_refused() {
    use glam::DVec2;
    use hexfleet_core::area::AreaSpec;
    let square = |x0: f64, y0: f64, x1: f64, y1: f64| {
        vec![DVec2::new(x0, y0), DVec2::new(x1, y0), DVec2::new(x1, y1), DVec2::new(x0, y1)]
    };
    let mission = hexfleet_core::mission::Mission::default();
    // A wall across the middle of the field; points on both sides of it.
    let area = AreaSpec::from_local(
        &[square(0.0, 0.0, 1000.0, 1000.0)],
        &[square(480.0, 100.0, 520.0, 1000.0)],
        0.0,
        &mission,
    );
    let pts: Vec<PointOfInterest> = (0..40)
        .map(|i| PointOfInterest {
            x_m: if i % 2 == 0 { 100.0 + f64::from(i) * 5.0 } else { 900.0 - f64::from(i) * 5.0 },
            y_m: 300.0 + f64::from(i) * 15.0,
            name: None,
            hover_s: None,
        })
        .collect();
    let mut s = points_scenario(pts.clone(), (200.0, 50.0), 2, Method::Balanced);
    s.area = Some(area.clone());
    let p = plan(&s).unwrap();
    let grid = s.prepare().unwrap().grid;
    let bends: usize = p.tours.iter().flat_map(|t| t.windows(2)).map(|w| grid.leg_bends(w[0], w[1]).len()).sum();
    assert!(bends > 0, "some legs bend around the wall");
    // Every flown leg keeps out of the zone (sampled every metre along the flown path).
    let zone = geo::Rect::new(geo::coord! { x: 480.0, y: 100.0 }, geo::coord! { x: 520.0, y: 1000.0 });
    for tour in &p.tours {
        let path = hexfleet_core::tour::flown_path(&grid, tour);
        for w in path.windows(2) {
            let steps = (w[0].distance(w[1]).ceil() as usize).max(1);
            for k in 0..=steps {
                let q = w[0].lerp(w[1], k as f64 / steps as f64);
                let inside = q.x > zone.min().x + 1e-6 && q.x < zone.max().x - 1e-6 && q.y > zone.min().y + 1e-6;
                assert!(!inside, "a leg crosses the zone at {q:?}");
            }
        }
    }
    let json = p.to_json();
    assert_eq!(Plan::from_json(&json).unwrap().to_json(), json, "loads back the same");
    let mut inside = pts.clone();
    inside.push(PointOfInterest { x_m: 500.0, y_m: 500.0, name: Some("Wall pump".into()), hover_s: None });
    let s2 = Scenario { points: Some(inside), ..s.clone() };
    let text = plan(&s2).unwrap_err().to_string();
    assert!(text.contains("point 41 (\"Wall pump\") lies in a no-fly zone"), "{text}");
    let mut outside = pts;
    outside.push(PointOfInterest { x_m: 1500.0, y_m: 500.0, name: None, hover_s: None });
    let text = plan(&Scenario { points: Some(outside), ..s }).unwrap_err().to_string();
    assert!(text.contains("point 41") && text.contains("outside the area's boundary"), "{text}");
}

#[test]
fn a_uav_lost_over_a_points_mission_leaves_every_point_flown_once() {
    use hexfleet_core::replan::{Request, replan};
    let mut s = points_scenario(scattered(120), (600.0, 500.0), 4, Method::Balanced);
    s.fleet = Fleet { endurance_s: Some(600.0), ..Fleet::default() };
    let p = plan(&s).unwrap();
    let at_s = p.metrics.makespan_s / 2.0;
    let new = replan(&p, &Request { at_s, lost: vec![1], ..Request::default() }).unwrap();
    let loaded = Plan::from_json(&new.to_json()).unwrap();
    check_file(&loaded.to_json(), 600.0 * (1.0 - s.fleet.reserve));
}
