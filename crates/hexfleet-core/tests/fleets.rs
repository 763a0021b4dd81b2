//! Fleets: battery-bound sorties, mixed UAV types, balancing on mission
//! time, per-sortie exports and the errors of unusable fleets. The plan
//! files are read back as plain JSON and checked here from the cell centres
//! and the fleet's figures, not with the planner's own code.
#![allow(clippy::unwrap_used)] // tests

use hexfleet_core::export::{Format, export};
use hexfleet_core::fleet::{Fleet, UavType};
use hexfleet_core::{Method, Plan, PlanError, Scenario, plan};
use serde_json::Value;

/// The paper's square of `side` metres, its UAVs with `endurance_s`.
fn with_endurance(side: f64, method: Method, endurance_s: f64) -> Scenario {
    let mut s = Scenario::paper(side, method);
    s.fleet = Fleet { endurance_s: Some(endurance_s), ..Fleet::default() };
    s
}

/// Two fast long-endurance UAVs and two slow short-endurance ones.
fn mixed(side: f64, method: Method) -> Scenario {
    let kind = |name: &str, speed_mps, endurance_s| UavType {
        name: name.into(),
        speed_mps,
        hover_s: 5.0,
        max_wind_mps: None,
        endurance_s: Some(endurance_s),
        climb_mps: hexfleet_core::mission::DEFAULT_CLIMB_MPS,
        descent_mps: hexfleet_core::mission::DEFAULT_DESCENT_MPS,
        base: None,
        batteries: None,
    };
    let mut s = Scenario::paper(side, method);
    s.fleet.uavs = vec![
        kind("fast A", 16.0, 900.0),
        kind("slow B", 6.0, 400.0),
        kind("fast C", 16.0, 900.0),
        kind("slow D", 6.0, 400.0),
    ];
    s
}

/// Checks a plan file from first principles: every sortie starts at the
/// sink and fits its UAV's usable endurance (distance / speed + hover ×
/// cells, distances between cell centres); every cell but the sink is
/// flown exactly once, by its owner; the metrics agree. Returns the mission
/// times.
fn check_file(text: &str) -> Vec<f64> {
    let v: Value = serde_json::from_str(text).unwrap();
    let centres: Vec<(f64, f64)> = v["cells"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| (c["x_m"].as_f64().unwrap(), c["y_m"].as_f64().unwrap()))
        .collect();
    let dist = |a: usize, b: usize| (centres[a].0 - centres[b].0).hypot(centres[a].1 - centres[b].1);
    let sink = v["sink"].as_u64().unwrap() as usize;
    let scenario = &v["scenario"];
    let fleet = &scenario["fleet"];
    let reserve = fleet["reserve"].as_f64().unwrap();
    let turnaround = fleet["turnaround_s"].as_f64().unwrap();
    let uavs = scenario["uavs"].as_u64().unwrap() as usize;
    let kinds = fleet["uavs"].as_array().unwrap();
    let spec = |u: usize| -> (f64, f64, Option<f64>) {
        if kinds.is_empty() {
            let m = &scenario["mission"];
            (m["speed_mps"].as_f64().unwrap(), m["hover_s"].as_f64().unwrap(), fleet["endurance_s"].as_f64())
        } else {
            let k = &kinds[u];
            (k["speed_mps"].as_f64().unwrap(), k["hover_s"].as_f64().unwrap(), k["endurance_s"].as_f64())
        }
    };
    let mut flown = vec![0; centres.len()];
    let mut missions = Vec::new();
    for u in 0..uavs {
        let (speed, hover, endurance) = spec(u);
        let usable = endurance.map_or(f64::INFINITY, |e| e * (1.0 - reserve));
        let sorties = v["sorties"][u].as_array().unwrap();
        assert!(!sorties.is_empty());
        if endurance.is_none() {
            assert_eq!(sorties.len(), 1, "UAV {u}: one sortie without an endurance");
        }
        let mut mission = turnaround * (sorties.len() - 1) as f64;
        let mut in_order = Vec::new();
        for (k, sortie) in sorties.iter().enumerate() {
            let cells: Vec<usize> = sortie.as_array().unwrap().iter().map(|c| c.as_u64().unwrap() as usize).collect();
            assert_eq!(cells[0], sink, "UAV {u} sortie {k} starts at the sink");
            assert!(cells.len() >= 2);
            let length: f64 = (0..cells.len()).map(|i| dist(cells[i], cells[(i + 1) % cells.len()])).sum();
            let time = length / speed + hover * (cells.len() - 1) as f64;
            assert!(time <= usable * (1.0 + 1e-9), "UAV {u} sortie {k}: {time} s, usable {usable} s");
            let recorded = &v["metrics"]["per_uav"][u]["sorties"][k];
            assert!((recorded["flight_time_s"].as_f64().unwrap() - time).abs() < 1e-6);
            assert_eq!(recorded["cells"].as_u64().unwrap() as usize, cells.len() - 1);
            for &c in &cells[1..] {
                flown[c] += 1;
                assert_eq!(v["owner"][c].as_u64(), Some(u as u64), "cell {c} flown by UAV {u}, not its owner");
                in_order.push(c as u64);
            }
            mission += time;
        }
        let tour: Vec<u64> = v["tours"][u].as_array().unwrap()[1..].iter().map(|c| c.as_u64().unwrap()).collect();
        assert_eq!(in_order, tour, "UAV {u}: the tour is its sorties' cells in flying order");
        let recorded = v["metrics"]["per_uav"][u]["mission_time_s"].as_f64().unwrap();
        assert!((recorded - mission).abs() < 1e-6, "UAV {u}: mission {recorded} s, recomputed {mission} s");
        missions.push(mission);
    }
    for (c, &n) in flown.iter().enumerate() {
        assert_eq!(n, usize::from(c != sink), "cell {c} flown {n} times");
    }
    let makespan = missions.iter().copied().fold(0.0, f64::max);
    let m = &v["metrics"];
    assert!((m["makespan_s"].as_f64().unwrap() - makespan).abs() < 1e-6);
    let bound = m["makespan_lower_bound_s"].as_f64().unwrap();
    assert!(bound > 0.0 && bound <= makespan + 1e-9, "lower bound {bound} s, makespan {makespan} s");
    missions
}

#[test]
fn sorties_fit_the_endurance_and_fly_every_cell_once() {
    for method in Method::ALL {
        for (side, endurance) in [(400.0, 300.0), (300.0, 120.0), (600.0, 900.0), (250.0, 60.0)] {
            let s = with_endurance(side, method, endurance);
            let p = plan(&s).unwrap();
            let text = p.to_json();
            let missions = check_file(&text);
            assert_eq!(missions.len(), 4);
            assert!(p.metrics.sorties > 4, "{side} m, {endurance} s: a short endurance needs several sorties");
            // Loads back to the same bytes, and plans the same again.
            assert_eq!(Plan::from_json(&text).unwrap().to_json(), text);
            assert_eq!(plan(&s).unwrap().to_json(), text, "the same inputs give the same plan");
        }
        let text = plan(&mixed(400.0, method)).unwrap().to_json();
        check_file(&text);
    }
}

#[test]
fn the_paper_methods_keep_their_assignment_and_sorties_only_cost_returns() {
    for method in [Method::Cluster, Method::Coalition] {
        let free = plan(&Scenario::paper(400.0, method)).unwrap();
        // 250 s (200 s usable): more than the smallest region's tour takes.
        let bound = plan(&with_endurance(400.0, method, 250.0)).unwrap();
        assert_eq!(free.owner, bound.owner, "{method:?}: the assignment is the paper's");
        for (a, b) in free.metrics.per_uav.iter().zip(&bound.metrics.per_uav) {
            assert_eq!(a.cells, b.cells);
            assert!(b.sorties.len() >= 2);
            // Each sortie returns to the sink and swaps batteries.
            assert!(b.mission_time_s > a.mission_time_s);
        }
        // Without an endurance: one sortie, the tour itself.
        for (tour, sorties) in free.tours.iter().zip(&free.sorties) {
            assert_eq!(sorties, &vec![tour.clone()]);
        }
        assert!((free.metrics.makespan_s - free.metrics.max_flight_time_s).abs() < 1e-9);
    }
}

#[test]
fn a_mixed_fleet_gives_the_fast_uavs_more_work_and_balanced_is_never_worse() {
    for side in [300.0, 400.0, 500.0, 700.0] {
        let b = plan(&mixed(side, Method::Balanced)).unwrap().metrics;
        let per = &b.per_uav;
        assert_eq!(per[0].name, "fast A");
        for (fast, slow) in [(0, 1), (2, 3), (0, 3), (2, 1)] {
            assert!(
                per[fast].cells > per[slow].cells,
                "{side} m: UAV {fast} {} cells, UAV {slow} {}",
                per[fast].cells,
                per[slow].cells
            );
        }
        for method in [Method::Cluster, Method::Coalition] {
            let paper = plan(&mixed(side, method)).unwrap().metrics;
            assert!(
                b.makespan_s <= paper.makespan_s + 1e-9,
                "{side} m: balanced {} s, {method:?} {} s",
                b.makespan_s,
                paper.makespan_s
            );
        }
        assert!(b.jain_mission_time > 0.97, "{side} m: Jain on mission time {}", b.jain_mission_time);
    }
    // A uniform fleet with an endurance, too.
    for side in [300.0, 500.0] {
        let b = plan(&with_endurance(side, Method::Balanced, 300.0)).unwrap().metrics;
        for method in [Method::Cluster, Method::Coalition] {
            let paper = plan(&with_endurance(side, method, 300.0)).unwrap().metrics;
            assert!(
                b.makespan_s <= paper.makespan_s + 1e-9,
                "{side} m: balanced {} s, {method:?} {} s",
                b.makespan_s,
                paper.makespan_s
            );
        }
    }
}

#[test]
fn every_sortie_is_its_own_mission_file_in_flying_order() {
    let p = plan(&with_endurance(400.0, Method::Balanced, 300.0)).unwrap();
    let sorties: Vec<(usize, usize, &Vec<u32>)> = p
        .sorties
        .iter()
        .enumerate()
        .flat_map(|(u, list)| list.iter().enumerate().map(move |(k, s)| (u, k + 1, s)))
        .collect();
    assert!(sorties.len() >= 8);
    let qgc = export(&p, Format::Qgc).unwrap();
    let wpl = export(&p, Format::Wpl).unwrap();
    assert_eq!(qgc.len(), sorties.len());
    assert_eq!(wpl.len(), sorties.len());
    let centre = |c: u32| &p.cells[c as usize];
    for ((u, k, sortie), (q, w)) in sorties.iter().zip(qgc.iter().zip(&wpl)) {
        assert_eq!(q.name, format!("uav-{u:02}-s{k:02}.plan"));
        assert_eq!(w.name, format!("uav-{u:02}-s{k:02}.waypoints"));
        assert!(hexfleet_core::export::is_export_file_name(&q.name));
        // QGroundControl: take-off, one waypoint per cell in the sortie's order, return.
        let v: Value = serde_json::from_str(q.text()).unwrap();
        let items = v["mission"]["items"].as_array().unwrap();
        assert_eq!(items.len(), sortie.len() + 1);
        assert_eq!(items[0]["command"], 22);
        assert_eq!(items[items.len() - 1]["command"], 20);
        let frame = hexfleet_core::geo::GeoFrame::new(&p.scenario.mission);
        for (item, &cell) in items[1..items.len() - 1].iter().zip(&sortie[1..]) {
            let c = centre(cell);
            let geo = frame.to_wgs84(glam::DVec2::new(c.x_m, c.y_m));
            let (lat, lon) = (item["params"][4].as_f64().unwrap(), item["params"][5].as_f64().unwrap());
            assert!(
                (lat - geo.lat_deg).abs() < 1e-7 && (lon - geo.lon_deg).abs() < 1e-7,
                "UAV {u} sortie {k}: cell {cell}"
            );
        }
        // WPL: home, take-off, the cells, return.
        assert_eq!(w.text().lines().count(), 1 + sortie.len() + 2);
    }
    // CSV and GeoJSON carry the sortie.
    let csv = &export(&p, Format::Csv).unwrap()[0].text().to_owned();
    let mut rows: std::collections::BTreeMap<(usize, usize), Vec<u32>> = std::collections::BTreeMap::new();
    for line in csv.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        if f[10] == "cell" {
            rows.entry((f[0].parse().unwrap(), f[1].parse().unwrap())).or_default().push(f[3].parse().unwrap());
        }
    }
    for (u, k, sortie) in &sorties {
        assert_eq!(rows[&(*u, *k)], sortie[1..].to_vec(), "CSV of UAV {u} sortie {k}");
    }
    let geojson: Value = serde_json::from_str(export(&p, Format::GeoJson).unwrap()[0].text()).unwrap();
    let lines = geojson["features"].as_array().unwrap().iter().filter(|f| f["properties"]["kind"] == "tour").count();
    assert_eq!(lines, sorties.len());
    let kml = &export(&p, Format::Kml).unwrap()[0].text().to_owned();
    assert_eq!(kml.matches("<LineString>").count(), sorties.len());
    assert!(kml.contains("<name>UAV 0, sortie 2</name>"));
}

#[test]
fn cells_out_of_reach_and_bad_fleets_are_refused_by_name() {
    // 25 s usable: a cell farther than about 100 m cannot be reached.
    let err = plan(&with_endurance(400.0, Method::Cluster, 31.25)).unwrap_err();
    match &err {
        PlanError::OutOfEndurance { distance_m, needed_s, usable_s, endurance_s, .. } => {
            assert!(*needed_s > *usable_s && (*usable_s - 25.0).abs() < 1e-9);
            assert!((*needed_s - (2.0 * distance_m / 10.0 + 5.0)).abs() < 1e-9);
            assert!((*endurance_s - needed_s / 0.8).abs() < 1e-9);
        }
        other => panic!("{other:?}"),
    }
    let text = err.to_string();
    assert!(
        text.starts_with("cell ") && text.contains("m from the sink") && text.contains("endurance of at least"),
        "{text}"
    );
    // A UAV that cannot reach even its start cell.
    let err = plan(&with_endurance(400.0, Method::Cluster, 5.0)).unwrap_err().to_string();
    assert!(err.contains("start cell"), "{err}");
    // Out-of-range values, each named.
    for (fleet, name) in [
        (Fleet { endurance_s: Some(0.0), ..Fleet::default() }, "endurance_s"),
        (Fleet { endurance_s: Some(-60.0), ..Fleet::default() }, "endurance_s"),
        (Fleet { endurance_s: Some(f64::NAN), ..Fleet::default() }, "endurance_s"),
        (Fleet { turnaround_s: f64::INFINITY, ..Fleet::default() }, "turnaround_s"),
        (Fleet { reserve: -0.1, ..Fleet::default() }, "reserve"),
    ] {
        let s = Scenario { fleet, ..Scenario::default() };
        let err = plan(&s).unwrap_err().to_string();
        assert!(err.contains(name), "{err}");
    }
    let mut s = mixed(300.0, Method::Balanced);
    s.fleet.uavs[2].speed_mps = 0.0;
    let err = plan(&s).unwrap_err().to_string();
    assert!(err.starts_with("invalid fleet: UAV 2 (fast C): invalid speed_mps"), "{err}");
    assert_eq!(err.matches("invalid fleet").count(), 1, "{err}");
    s.fleet.uavs[2].speed_mps = 16.0;
    s.fleet.endurance_s = Some(600.0);
    let err = plan(&s).unwrap_err().to_string();
    assert!(err.contains("endurance_s is the uniform fleet's"), "a list with a uniform endurance: {err}");
    s.fleet.endurance_s = None;
    s.fleet.uavs.pop();
    assert!(plan(&s).unwrap_err().to_string().contains("the fleet lists 3 UAVs"));
}

#[test]
fn a_short_range_uav_hands_far_cells_to_one_that_reaches_them() {
    // UAV 1 reaches about 110 m from the sink; the paper's methods give it
    // farther cells, which go to the long-range UAVs instead.
    for method in Method::ALL {
        let mut s = mixed(500.0, method);
        s.fleet.uavs[1].endurance_s = Some(50.0);
        let p = plan(&s).unwrap();
        check_file(&p.to_json());
        if method != Method::Balanced {
            assert!(p.metrics.reassigned > 0, "{method:?}");
        }
        let reach = 0.8 * 50.0;
        for sortie in &p.sorties[1] {
            let t = p.metrics.per_uav[1].sorties.iter().map(|m| m.flight_time_s).fold(0.0, f64::max);
            assert!(t <= reach + 1e-9 && sortie.len() >= 2);
        }
    }
}

/// A mixed fleet whose short-range UAV is numbered where the start cells
/// (sorted by id) put a far one: the UAVs are paired with start cells they
/// reach, and where no pairing exists the error says so.
#[test]
fn short_range_uavs_get_start_cells_they_reach() {
    use hexfleet_core::starts::start_cells;
    let kind = |name: &str, endurance_s: Option<f64>| UavType {
        name: name.into(),
        speed_mps: 10.0,
        hover_s: 5.0,
        max_wind_mps: None,
        endurance_s,
        climb_mps: hexfleet_core::mission::DEFAULT_CLIMB_MPS,
        descent_mps: hexfleet_core::mission::DEFAULT_DESCENT_MPS,
        base: None,
        batteries: None,
    };
    // The sink in the south-west corner: ring 1 has too few cells for 4
    // UAVs, so the starts lie on ring 2, some straight out (two spacings),
    // some between (√3 spacings).
    let mut s = Scenario::paper(300.0, Method::Balanced);
    s.sink = Some(0);
    let grid = hexfleet_core::Grid::new(&s.grid_spec()).unwrap();
    let starts = start_cells(&grid, 0, 4).unwrap();
    let dist: Vec<f64> = starts.iter().map(|&c| grid.distance_m(0, c)).collect();
    let near_m = dist.iter().copied().fold(f64::INFINITY, f64::min);
    let far: Vec<usize> = (0..4).filter(|&k| dist[k] > near_m + 1.0).collect();
    let near = 4 - far.len();
    assert!(!far.is_empty() && near >= 1, "{starts:?} at {dist:?}");
    let far_m = far.iter().map(|&k| dist[k]).fold(f64::INFINITY, f64::min);
    // A short-range UAV reaches the near starts (out, hover, back), not the
    // far ones: its usable time lies halfway between; it is numbered at a
    // far start.
    let trip = |m: f64| 2.0 * m / 10.0 + 5.0;
    let usable_s = f64::midpoint(trip(near_m), trip(far_m));
    let short = kind("short", Some(usable_s / (1.0 - s.fleet.reserve)));
    let mut fleet = vec![kind("long", None); 4];
    fleet[far[0]] = short.clone();
    s.fleet.uavs = fleet;
    let p = plan(&s).unwrap();
    let at = p.starts[far[0]];
    assert!(grid.distance_m(0, at) < near_m + 1.0, "the short-range UAV starts at {at}");
    let mut sorted = p.starts.clone();
    sorted.sort_unstable();
    assert_eq!(sorted, starts, "the start cells are the rule's, only paired otherwise");
    check_file(&p.to_json());
    // A uniform-range fleet keeps UAV i at start i.
    s.fleet.uavs = vec![kind("long", None); 4];
    assert_eq!(plan(&s).unwrap().starts, starts);
    // More short-range UAVs than near start cells: no pairing works.
    s.fleet.uavs = vec![short; 4];
    let err = plan(&s).unwrap_err();
    assert!(matches!(err, PlanError::StartOutOfReach(_)), "{err:?}");
    assert!(err.to_string().contains("no pairing"), "{err}");
}
