//! Wind: ground speeds from the wind triangle, flight times recomputed
//! from plan files with this file's own wind triangle, the symmetry of
//! closed tours, the limits, and plans that really use the wind.
#![allow(clippy::unwrap_used)]

use glam::DVec2;
use hexfleet_core::fleet::{Fleet, Uav, UavType};
use hexfleet_core::mission::Mission;
use hexfleet_core::wind::Wind;
use hexfleet_core::{Method, Plan, PlanError, Scenario, plan};
use serde_json::Value;

/// The ground speed along the unit track `u` of a UAV of airspeed `v` in the
/// wind `w`, solved here as the positive root of `|g·u − w|² = v²`:
/// `g² − 2g(w·u) + |w|² − v² = 0`.
fn ground_speed(v: f64, w: DVec2, u: DVec2) -> f64 {
    let b = w.dot(u);
    b + (b * b - w.length_squared() + v * v).sqrt()
}

/// The wind vector (where it blows to, east and north) of `speed` from `from_deg`.
fn blowing(speed: f64, from_deg: f64) -> DVec2 {
    let to = (from_deg + 180.0).to_radians();
    speed * DVec2::new(to.sin(), to.cos())
}

/// One UAV of `airspeed` in `wind` over an area turned by `heading_deg`.
fn uav(airspeed: f64, wind: Wind, heading_deg: f64) -> Uav {
    let mission = Mission { speed_mps: airspeed, wind: Some(wind), heading_deg, ..Mission::default() };
    Fleet::default().resolve(1, &mission).unwrap().remove(0)
}

#[test]
fn ground_speeds_match_the_wind_triangle_in_every_quadrant_and_across_the_wind() {
    let (v, speed, from) = (12.0, 6.0, 200.0);
    let u = uav(v, Wind::new(speed, from), 0.0);
    let w = blowing(speed, from);
    // A track in each quadrant, straight across the wind (110° and 290°), into and with it.
    for track_deg in [30.0, 120.0, 210.0, 300.0, 110.0, 290.0, 200.0, 20.0] {
        let t: f64 = f64::to_radians(track_deg);
        let dir = DVec2::new(t.sin(), t.cos());
        let expected = ground_speed(v, w, dir);
        let leg = 500.0 * dir;
        let time = u.straight_s(DVec2::ZERO, leg);
        assert!((500.0 / time - expected).abs() < 1e-9, "track {track_deg}°: {} vs {expected}", 500.0 / time);
    }
    // By hand: into the wind 12 − 6, with it 12 + 6, across √(12² − 6²).
    let along = |deg: f64| {
        let t = f64::to_radians(deg);
        500.0 / u.straight_s(DVec2::ZERO, 500.0 * DVec2::new(t.sin(), t.cos()))
    };
    assert!((along(200.0) - 6.0).abs() < 1e-9);
    assert!((along(20.0) - 18.0).abs() < 1e-9);
    assert!((along(110.0) - 108.0_f64.sqrt()).abs() < 1e-9);
    // In an area turned by 30°, a local track is turned too: local x points to 120° true.
    let turned = uav(v, Wind::new(speed, from), 30.0);
    let local = turned.straight_s(DVec2::ZERO, DVec2::new(500.0, 0.0));
    assert!(
        (500.0 / local - ground_speed(v, w, DVec2::new(120f64.to_radians().sin(), 120f64.to_radians().cos()))).abs()
            < 1e-9
    );
}

/// The paper's 400 m square, balanced, 4 UAVs of 300 s endurance, in `wind`.
fn field(wind: Option<Wind>) -> Scenario {
    let mut s = Scenario::paper(400.0, Method::Balanced);
    s.fleet = Fleet { endurance_s: Some(300.0), ..Fleet::default() };
    s.mission.wind = wind;
    s
}

/// The points of a plan file's cells, by id.
fn centres(file: &Value) -> Vec<DVec2> {
    file["cells"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| DVec2::new(c["x_m"].as_f64().unwrap(), c["y_m"].as_f64().unwrap()))
        .collect()
}

#[test]
fn every_sortie_time_recomputed_from_the_plan_file_matches_and_fits_the_endurance() {
    for from in [270.0, 0.0, 135.0] {
        let p = plan(&field(Some(Wind::new(8.0, from)))).unwrap();
        let file: Value = serde_json::from_str(&p.to_json()).unwrap();
        let mission = &file["scenario"]["mission"];
        assert_eq!(mission["wind"]["speed_mps"].as_f64(), Some(8.0));
        let (v, hover) = (mission["speed_mps"].as_f64().unwrap(), mission["hover_s"].as_f64().unwrap());
        let usable = 300.0 * (1.0 - file["scenario"]["fleet"]["reserve"].as_f64().unwrap());
        let w = blowing(8.0, from);
        let at = centres(&file);
        let mut sorties = 0;
        for (u, list) in file["sorties"].as_array().unwrap().iter().enumerate() {
            for (k, sortie) in list.as_array().unwrap().iter().enumerate() {
                let ids: Vec<usize> = sortie.as_array().unwrap().iter().map(|c| c.as_u64().unwrap() as usize).collect();
                let mut time = hover * (ids.len() - 1) as f64;
                for j in 0..ids.len() {
                    let (a, b) = (at[ids[j]], at[ids[(j + 1) % ids.len()]]);
                    time += a.distance(b) / ground_speed(v, w, (b - a).normalize());
                }
                let planned = file["metrics"]["per_uav"][u]["sorties"][k]["flight_time_s"].as_f64().unwrap();
                assert!((time - planned).abs() < 1e-6, "UAV {u} sortie {k}: {time} vs {planned}");
                assert!(time <= usable * (1.0 + 1e-9), "UAV {u} sortie {k}: {time} s over {usable} s");
                sorties += 1;
            }
        }
        assert!(sorties >= 8, "{sorties} sorties");
        // The file loads back, its times checked against the wind.
        assert!(Plan::from_json(&p.to_json()).is_ok());
    }
}

#[test]
fn legs_are_asymmetric_but_a_closed_tour_and_its_reversal_take_the_same_time() {
    let u = uav(10.0, Wind::new(7.0, 250.0), 15.0);
    let tour = [DVec2::ZERO, DVec2::new(240.0, 30.0), DVec2::new(300.0, 210.0), DVec2::new(40.0, 160.0)];
    let legs = |order: &[DVec2]| -> Vec<f64> {
        (0..order.len()).map(|k| u.straight_s(order[k], order[(k + 1) % order.len()])).collect()
    };
    let forward = legs(&tour);
    let mut back = tour;
    back[1..].reverse();
    let backward = legs(&back);
    // The reversal's legs and arrival times differ ...
    assert!((forward[0] - backward[backward.len() - 1]).abs() > 1.0, "{forward:?} {backward:?}");
    assert!((forward[0] - backward[0]).abs() > 1.0);
    // ... but not its total: over a closed tour the along-wind parts cancel.
    let (f, b): (f64, f64) = (forward.iter().sum(), backward.iter().sum());
    assert!((f - b).abs() < 1e-9 * f, "{f} vs {b}");
    // And no planned sortie is slower than its reversal (by the identity
    // above: equal); each takes its length in the plane stretched along
    // the wind by V/S, over S, plus its hovers (the check that can fail).
    let p = plan(&field(Some(Wind::new(8.0, 300.0)))).unwrap();
    let prepared = p.scenario.prepare().unwrap();
    let uavs = p.scenario.fleet.resolve(p.scenario.uavs, &p.scenario.mission).unwrap();
    let (v, w) = (10.0, blowing(8.0, 300.0));
    let s = (v * v - w.length_squared()).sqrt();
    let stretch = |q: DVec2| q + (v / s - 1.0) * q.dot(w.normalize()) * w.normalize();
    for (list, u) in p.sorties.iter().zip(&uavs) {
        for sortie in list {
            let mut r = sortie.clone();
            r[1..].reverse();
            let (t, tr) = (u.sortie_time_s(&prepared.grid, sortie, 0.0), u.sortie_time_s(&prepared.grid, &r, 0.0));
            assert!(t <= tr + 1e-9 * t, "{t} vs reversed {tr}");
            let n = sortie.len();
            let at = |k: usize| stretch(prepared.grid.point(sortie[k % n]));
            let stretched: f64 = (0..n).map(|k| at(k).distance(at(k + 1))).sum();
            assert!((stretched / s + 5.0 * (n - 1) as f64 - t).abs() < 1e-6 * t, "{t} vs {}", stretched / s);
        }
    }
}

/// The makespan of `plan`'s routes flown in `scenario`'s air: each UAV's
/// cells in the plan's flying order, cut anew into the sorties that fit
/// its battery there (the optimal split); and how many of the plan's own
/// sorties would overrun the usable endurance in that air.
fn flown_in(plan: &Plan, scenario: &Scenario) -> (f64, usize) {
    let prepared = scenario.prepare().unwrap();
    let grid = &prepared.grid;
    let uavs = scenario.fleet.resolve(scenario.uavs, &scenario.mission).unwrap();
    let turnaround = scenario.fleet.turnaround_s;
    let mut makespan = 0.0_f64;
    let mut over = 0;
    for (list, u) in plan.sorties.iter().zip(&uavs) {
        over += list.iter().filter(|s| u.sortie_time_s(grid, s, 0.0) > u.usable_s * (1.0 + 1e-9)).count();
        let home = list[0][0];
        let order: Vec<u32> = list.iter().flat_map(|s| s[1..].iter().copied()).collect();
        let sorties = hexfleet_core::sortie::split(grid, home, &order, u, turnaround).unwrap();
        makespan = makespan.max(hexfleet_core::sortie::mission_time_s(grid, &sorties, u, turnaround));
    }
    (makespan, over)
}

#[test]
fn in_a_strong_wind_planning_for_it_beats_planning_calm_and_flying_in_it() {
    let calm = plan(&field(None)).unwrap();
    for from in [270.0, 0.0, 45.0, 160.0] {
        let windy = field(Some(Wind::new(8.0, from)));
        let p = plan(&windy).unwrap();
        let (calm_in_wind, overruns) = flown_in(&calm, &windy);
        let makespan = p.metrics.makespan_s;
        assert!(
            makespan <= calm_in_wind + 1e-6,
            "from {from}°: planned in the wind {makespan:.1} s, the calm plan's routes in it {calm_in_wind:.1} s"
        );
        // The calm plan's sorties do not even fit the batteries in this wind.
        assert!(overruns > 0, "from {from}°: every calm sortie fits");
        // The plan's own metrics: the same sorties back to back in calm air
        // and in the wind, and the slowest leg, recomputed here.
        let w = p.metrics.wind.as_ref().unwrap();
        let prepared = windy.prepare().unwrap();
        let (v, hover, turnaround) = (10.0, 5.0, windy.fleet.turnaround_s);
        let wv = blowing(8.0, from);
        let (mut calm_b2b, mut wind_b2b, mut slowest) = (0.0_f64, 0.0_f64, f64::INFINITY);
        for list in &p.sorties {
            let (mut calm_t, mut wind_t) = (turnaround * (list.len() - 1) as f64, turnaround * (list.len() - 1) as f64);
            for s in list {
                let n = s.len();
                for k in 0..n {
                    let (a, b) = (prepared.grid.point(s[k]), prepared.grid.point(s[(k + 1) % n]));
                    let g = ground_speed(v, wv, (b - a).normalize());
                    calm_t += a.distance(b) / v;
                    wind_t += a.distance(b) / g;
                    slowest = slowest.min(g);
                }
                calm_t += hover * (n - 1) as f64;
                wind_t += hover * (n - 1) as f64;
            }
            calm_b2b = calm_b2b.max(calm_t);
            wind_b2b = wind_b2b.max(wind_t);
        }
        assert!((w.calm_makespan_s - calm_b2b).abs() < 1e-6, "{} vs {calm_b2b}", w.calm_makespan_s);
        assert!((w.back_to_back_s - wind_b2b).abs() < 1e-6, "{} vs {wind_b2b}", w.back_to_back_s);
        assert!((w.slowest.as_ref().unwrap().ground_speed_mps - slowest).abs() < 1e-9);
        assert!(p.metrics.makespan_lower_bound_s <= makespan);
    }
}

#[test]
fn without_wind_a_plan_is_unchanged_and_a_calm_wind_is_no_wind() {
    let plain = plan(&field(None)).unwrap();
    let calm = plan(&field(Some(Wind::new(0.0, 90.0)))).unwrap();
    assert_eq!(plain.sorties, calm.sorties);
    assert_eq!(plain.metrics.makespan_s.to_bits(), calm.metrics.makespan_s.to_bits());
    assert!(plain.metrics.wind.is_none() && calm.metrics.wind.is_none());
    assert!(!plain.to_json().contains("\"wind\""));
}

#[test]
fn a_wind_too_strong_for_a_uav_type_is_refused_with_the_reason() {
    let listed = |max_wind_mps: Option<f64>, speed_mps: f64| UavType {
        name: "Quad".into(),
        speed_mps,
        hover_s: 5.0,
        max_wind_mps,
        endurance_s: Some(1200.0),
        climb_mps: 3.0,
        descent_mps: 1.5,
        base: None,
        batteries: None,
    };
    let with = |uavs: Vec<UavType>, wind: Wind| {
        let mut s = Scenario::paper(300.0, Method::Balanced);
        s.uavs = uavs.len();
        s.fleet = Fleet { uavs, ..Fleet::default() };
        s.mission.wind = Some(wind);
        plan(&s)
    };
    let gusty = Wind { gust: 1.5, ..Wind::new(8.0, 90.0) };
    let msg = |r: Result<Plan, PlanError>| r.err().map(|e| e.to_string()).unwrap_or_default();
    let over = msg(with(vec![listed(Some(15.0), 15.0), listed(Some(10.0), 15.0)], gusty));
    assert!(over.contains("UAV 1 (Quad)") && over.contains("above its limit of 10 m/s"), "{over}");
    let slow = msg(with(vec![listed(None, 13.0)], gusty));
    assert!(slow.contains("ground speed falls to 1.0 m/s"), "{slow}");
    assert!(with(vec![listed(Some(12.0), 15.0)], gusty).is_ok());
    // A uniform fleet's limit, and a raised floor.
    let mut s = field(Some(Wind { min_ground_mps: 5.0, ..Wind::new(6.0, 0.0) }));
    assert!(msg(plan(&s)).contains("below the floor of 5 m/s"));
    s.mission.wind = Some(Wind::new(6.0, 0.0));
    s.fleet.max_wind_mps = Some(5.0);
    assert!(msg(plan(&s)).contains("the fleet (10 m/s)"));
}

#[test]
fn an_older_plan_file_loads_and_one_claiming_a_wind_is_refused() {
    let p = plan(&field(Some(Wind::new(5.0, 90.0)))).unwrap();
    let mut file: Value = serde_json::from_str(&p.to_json()).unwrap();
    assert_eq!(file["schema_version"].as_u64(), Some(11));
    file["schema_version"] = 10.into();
    let err = Plan::from_json(&file.to_string()).unwrap_err().to_string();
    assert!(err.contains("wind needs schema_version 11"), "{err}");
    let calm = plan(&field(None)).unwrap();
    let mut old: Value = serde_json::from_str(&calm.to_json()).unwrap();
    old["schema_version"] = 10.into();
    assert_eq!(Plan::from_json(&old.to_string()).unwrap().sorties, calm.sorties);
}

#[test]
fn the_tour_search_in_a_wind_finds_faster_tours_than_the_shortest() {
    use hexfleet_core::choices::TourOptions;
    use hexfleet_core::tour::{optimise_tour_in, optimise_tour_with};
    let s = Scenario::paper(400.0, Method::Balanced);
    let prepared = s.prepare().unwrap();
    let grid = &prepared.grid;
    let sink = prepared.depots.home(0);
    let cells: Vec<u32> = (0..grid.len() as u32).filter(|&c| c != sink).collect();
    let options = TourOptions { or_opt: true, kicks: false };
    for from in [270.0, 30.0] {
        let u = uav(10.0, Wind::new(8.0, from), 0.0);
        let shortest = optimise_tour_with(grid, sink, &cells, options, None);
        let quickest = optimise_tour_in(grid, sink, &cells, (options, u.stretch()), None);
        let (ts, tq) = (u.sortie_time_s(grid, &shortest, 0.0), u.sortie_time_s(grid, &quickest, 0.0));
        // Quicker in the wind: legs turned across it.
        assert!(tq < 0.98 * ts, "from {from}°: {tq:.1} s vs the shortest tour's {ts:.1} s");
    }
}
