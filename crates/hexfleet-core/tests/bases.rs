//! Several bases: each UAV flies from its own. The plan files are read back
//! as plain JSON and checked here from the bases' points, the cell centres
//! and the fleet's figures, not with the planner's own code.
#![allow(clippy::unwrap_used, clippy::float_cmp)] // tests compare exact results

use hexfleet_core::base::{BaseSpec, Place, parse_base};
use hexfleet_core::fleet::{Fleet, UavType};
use hexfleet_core::{Method, Plan, PlanError, Scenario, plan};
use proptest::prelude::*;
use serde_json::Value;

fn base(name: &str, at: Place) -> BaseSpec {
    BaseSpec { name: name.into(), at, pads: None }
}

fn xy(x_m: f64, y_m: f64) -> Place {
    Place::Local { x_m, y_m }
}

/// Checks a plan file from first principles: every cell but the bases'
/// flown once; every tour and sortie starts at its UAV's base (the base
/// listing the UAV), whose point is where the leg begins; every sortie
/// fits its UAV's usable endurance, recomputed from the points.
fn check_file(json: &str, usable_s: f64, speed: f64, hover: f64) {
    let v: Value = serde_json::from_str(json).unwrap();
    assert_eq!(v["schema_version"], 11);
    let cells = v["cells"].as_array().unwrap();
    let n = cells.len() as u64;
    let bases = v["bases"].as_array().unwrap();
    let point = |id: u64| -> (f64, f64) {
        if let Some(b) = bases.iter().find(|b| b["id"] == id) {
            return (b["x_m"].as_f64().unwrap(), b["y_m"].as_f64().unwrap());
        }
        assert!(id < n, "id {id} is neither a cell nor a base");
        let c = &cells[id as usize];
        (c["x_m"].as_f64().unwrap(), c["y_m"].as_f64().unwrap())
    };
    let occupied: Vec<u64> = bases.iter().filter_map(|b| b["cell"].as_u64()).collect();
    for b in bases {
        match b["cell"].as_u64() {
            Some(cell) => assert_eq!(b["id"], cell, "a base inside the area is its cell"),
            None => assert!(b["id"].as_u64().unwrap() >= n, "a base outside the area is no cell"),
        }
    }
    let mut seen = vec![0u32; n as usize];
    let sorties = v["sorties"].as_array().unwrap();
    for (u, list) in sorties.iter().enumerate() {
        let home = bases.iter().find(|b| b["uavs"].as_array().unwrap().iter().any(|x| x == u)).unwrap();
        let home = home["id"].as_u64().unwrap();
        assert_eq!(v["tours"][u][0].as_u64().unwrap(), home, "tour {u} starts at its base");
        for s in list.as_array().unwrap() {
            let ids: Vec<u64> = s.as_array().unwrap().iter().map(|x| x.as_u64().unwrap()).collect();
            assert_eq!(ids[0], home, "a sortie of UAV {u} starts at its base");
            let mut length = 0.0;
            for k in 0..ids.len() {
                let (a, b) = (point(ids[k]), point(ids[(k + 1) % ids.len()]));
                length += ((a.0 - b.0).powi(2) + (a.1 - b.1).powi(2)).sqrt();
            }
            for &c in &ids[1..] {
                assert!(c < n && !occupied.contains(&c), "UAV {u} visits {c}");
                seen[c as usize] += 1;
            }
            let time = length / speed + hover * (ids.len() - 1) as f64;
            assert!(time <= usable_s * (1.0 + 1e-9), "a sortie of UAV {u} takes {time} s of {usable_s}");
        }
    }
    for (c, &k) in seen.iter().enumerate() {
        let expected = u32::from(!occupied.contains(&(c as u64)));
        assert_eq!(k, expected, "cell {c} flown {k} times");
    }
}

#[test]
fn one_base_at_the_sink_is_the_paper_plan() {
    for method in [Method::Cluster, Method::Coalition, Method::CoalitionAll, Method::Balanced] {
        let paper = plan(&Scenario::paper(300.0, method)).unwrap();
        let mut one = Scenario::paper(300.0, method);
        one.bases = vec![base("base 1", Place::Cell(46))];
        let based = plan(&one).unwrap();
        assert_eq!(paper.sink, 46);
        assert_eq!(paper.bases, based.bases);
        assert_eq!((&paper.tours, &paper.sorties, &paper.metrics), (&based.tours, &based.sorties, &based.metrics));
        assert_eq!(paper.starts, vec![37, 38, 54, 55]);
        assert_eq!(paper.bases.len(), 1);
        assert_eq!(paper.bases[0].uavs, vec![0, 1, 2, 3]);
    }
}

#[test]
fn uavs_spread_over_the_bases_in_order_or_as_counted() {
    let mut s = Scenario::paper(400.0, Method::Balanced);
    s.uavs = 7;
    s.bases = vec![base("a", xy(-40.0, 0.0)), base("b", Place::Cell(10)), base("c", xy(440.0, 400.0))];
    let p = plan(&s).unwrap();
    let per: Vec<Vec<usize>> = p.bases.iter().map(|b| b.uavs.clone()).collect();
    assert_eq!(per, vec![vec![0, 1, 2], vec![3, 4], vec![5, 6]]);
    s.uavs_per_base = vec![1, 1, 5];
    let p = plan(&s).unwrap();
    let per: Vec<Vec<usize>> = p.bases.iter().map(|b| b.uavs.clone()).collect();
    assert_eq!(per, vec![vec![0], vec![1], vec![2, 3, 4, 5, 6]]);
    assert_eq!(p.bases[0].cell, None);
    assert_eq!(p.bases[1].cell, Some(10));
    check_file(&p.to_json(), f64::INFINITY, 10.0, 5.0);
    // The file reads back.
    assert_eq!(Plan::from_json(&p.to_json()).unwrap(), p);
}

#[test]
fn a_fleet_file_names_each_uavs_base() {
    let kind = |name: &str, base: Option<&str>| UavType {
        name: name.into(),
        speed_mps: 12.0,
        hover_s: 4.0,
        max_wind_mps: None,
        endurance_s: Some(600.0),
        climb_mps: hexfleet_core::mission::DEFAULT_CLIMB_MPS,
        descent_mps: hexfleet_core::mission::DEFAULT_DESCENT_MPS,
        base: base.map(str::to_owned),
        batteries: None,
    };
    let mut s = Scenario::paper(500.0, Method::Balanced);
    s.bases = vec![base("north", xy(250.0, 520.0)), base("south", xy(250.0, -20.0))];
    s.fleet = Fleet {
        uavs: vec![kind("A", Some("south")), kind("B", Some("south")), kind("C", None), kind("D", Some("south"))],
        ..Fleet::default()
    };
    s.uavs = 4;
    let p = plan(&s).unwrap();
    assert_eq!(p.bases[0].uavs, vec![2]);
    assert_eq!(p.bases[1].uavs, vec![0, 1, 3]);
    check_file(&p.to_json(), 0.8 * 600.0, 12.0, 4.0);
    s.fleet.uavs[1].base = Some("east".into());
    let err = plan(&s).unwrap_err().to_string();
    assert!(err.contains("\"east\"") && err.contains("north"), "{err}");
}

#[test]
fn two_bases_at_the_ends_of_a_long_field_beat_either_alone() {
    let long = |bases: Vec<BaseSpec>| {
        let mut s = Scenario::paper(300.0, Method::Balanced);
        s.length_m = 1800.0;
        s.uavs = 6;
        s.fleet.endurance_s = Some(900.0);
        s.bases = bases;
        plan(&s).unwrap()
    };
    let both = long(vec![base("west", xy(-20.0, 150.0)), base("east", xy(1820.0, 150.0))]);
    check_file(&both.to_json(), 0.8 * 900.0, 10.0, 5.0);
    // The same sites, one at a time (the field has no access in between);
    // each base's bound alone is the bound of the plan from it.
    let mut best_single = f64::INFINITY;
    assert_eq!(both.metrics.per_base.len(), 2);
    for (k, x) in [-20.0, 1820.0].into_iter().enumerate() {
        let single = long(vec![base("one", xy(x, 150.0))]);
        assert!(single.metrics.per_base.is_empty());
        assert_eq!(both.metrics.per_base[k].alone_lower_bound_s, single.metrics.makespan_lower_bound_s);
        best_single = best_single.min(single.metrics.makespan_s);
    }
    let per_base = &both.metrics.per_base;
    assert_eq!(per_base.iter().map(|b| b.cells).sum::<usize>(), both.cells.len());
    assert_eq!(per_base.iter().map(|b| b.makespan_s).fold(0.0, f64::max), both.metrics.makespan_s);
    assert!(
        both.metrics.makespan_s < best_single,
        "two bases {} s, the best single base {best_single} s",
        both.metrics.makespan_s
    );
    // No UAV flies to the far end: each UAV's cells lie in its base's half
    // (with a margin of a tenth of the field).
    for b in &both.bases {
        for &u in &b.uavs {
            for &c in &both.tours[u][1..] {
                let x = both.cells[c as usize].x_m;
                assert!((x - b.x_m).abs() < 0.6 * 1800.0, "UAV {u} of {} flies to x = {x}", b.name);
            }
        }
    }
}

#[test]
fn bad_bases_are_refused_naming_the_base() {
    let with = |bases: Vec<BaseSpec>| {
        let mut s = Scenario::paper(300.0, Method::Cluster);
        s.bases = bases;
        s
    };
    let named = |s: &Scenario, name: &str| {
        let err = plan(s).unwrap_err();
        assert!(matches!(err, PlanError::Base { .. }), "{err}");
        let text = err.to_string();
        assert!(text.contains(name), "{text}");
        text
    };
    let text = named(&with(vec![base("a", Place::Cell(46)), base("b", Place::Cell(46))]), "b");
    assert!(text.contains("cell 46"), "{text}");
    named(&with(vec![base("a", xy(-50.0, -50.0)), base("b", xy(-50.0, -50.0))]), "b");
    named(&with(vec![base("a", Place::Cell(9999))]), "a");
    let mut far = with(vec![base("near", Place::Cell(46)), base("far", xy(5000.0, 5000.0))]);
    far.fleet.endurance_s = Some(300.0);
    let text = named(&far, "far");
    assert!(text.contains("reach no cell"), "{text}");
    let mut counts = with(vec![base("a", Place::Cell(46)), base("b", Place::Cell(3))]);
    counts.uavs_per_base = vec![3, 3];
    let text = plan(&counts).unwrap_err().to_string();
    assert!(text.contains("adds up to 6") && text.contains("has 4"), "{text}");
    assert!(parse_base("1,2,3@x", 0).is_err());
    assert!(parse_base("xy:1@x", 0).is_err());
    assert!(parse_base("@x", 0).is_err());
    assert!(parse_base("46@", 0).is_err());
}

#[test]
fn a_base_in_a_no_fly_zone_is_refused() {
    let field = include_str!("../../../assets/examples/field.geojson");
    let zones = include_str!("../../../assets/examples/no-fly.geojson");
    let boundary = hexfleet_core::area::file::read_polygons("field.geojson", field.as_bytes()).unwrap();
    let zone = hexfleet_core::area::file::read_polygons("no-fly.geojson", zones.as_bytes()).unwrap();
    let area = hexfleet_core::area::AreaSpec::from_polygons(&boundary, &zone, 0.0);
    let mut s = Scenario::polygon(area).unwrap();
    let inside = zone[0].exterior().0.iter().fold((0.0, 0.0), |a, c| (a.0 + c.x, a.1 + c.y));
    let k = zone[0].exterior().0.len() as f64;
    s.bases = vec![base("in the zone", Place::LatLon { lat_deg: inside.1 / k, lon_deg: inside.0 / k })];
    let err = plan(&s).unwrap_err().to_string();
    assert!(err.contains("in the zone") && err.contains("no-fly"), "{err}");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]
    /// Random fields with one to four bases inside and outside, every method.
    #[test]
    fn random_bases_fly_every_cell_once_from_their_own_base(
        length in 200.0f64..600.0,
        width in 150.0f64..400.0,
        uavs in 1usize..9,
        places in prop::collection::vec((any::<bool>(), -0.2f64..1.2, -0.2f64..1.2), 1..5),
        method in prop::sample::select(vec![Method::Cluster, Method::Coalition, Method::CoalitionAll, Method::Balanced]),
        endurance in prop::option::of(900.0f64..2000.0),
    ) {
        let mut s = Scenario::paper(300.0, method);
        s.length_m = length;
        s.width_m = width;
        s.uavs = uavs.max(places.len());
        s.fleet.endurance_s = endurance;
        s.bases = places
            .iter()
            .enumerate()
            .map(|(k, &(cell, fx, fy))| {
                let at = if cell { Place::Cell((k * 7) as u32) } else { xy(fx * length, fy * width) };
                base(&format!("b{k}"), at)
            })
            .collect();
        match plan(&s) {
            Ok(p) => {
                check_file(&p.to_json(), endurance.map_or(f64::INFINITY, |e| 0.8 * e), 10.0, 5.0);
                prop_assert_eq!(Plan::from_json(&p.to_json()).unwrap(), p);
            }
            // Two random places may coincide in a cell: refused, naming a base.
            Err(PlanError::Base { reason, .. }) => prop_assert!(reason.contains("as base"), "{}", reason),
            Err(e) => prop_assert!(false, "{}", e),
        }
    }
}

#[test]
fn exports_take_each_uav_off_from_its_own_base() {
    use hexfleet_core::export::{Format, export};
    use hexfleet_core::geo::GeoFrame;
    let mut s = Scenario::paper(400.0, Method::Balanced);
    s.fleet.endurance_s = Some(900.0);
    s.bases = vec![base("west", xy(-30.0, 200.0)), base("mid", Place::Cell(40))];
    let p = plan(&s).unwrap();
    let frame = GeoFrame::new(&s.mission);
    let home = |u: usize| {
        let b = p.bases.iter().find(|b| b.uavs.contains(&u)).unwrap();
        frame.to_wgs84(b.point())
    };
    let near = |a: f64, b: f64| (a - b).abs() < 1e-6;
    // QGroundControl: the planned home and the take-off at the UAV's base.
    for f in export(&p, Format::Qgc).unwrap() {
        let u: usize = f.name[4..6].parse().unwrap();
        let v: Value = serde_json::from_str(f.text()).unwrap();
        let at = &v["mission"]["plannedHomePosition"];
        let h = home(u);
        assert!(near(at[0].as_f64().unwrap(), h.lat_deg) && near(at[1].as_f64().unwrap(), h.lon_deg), "{}", f.name);
    }
    // CSV: every take-off and landing row at the UAV's base.
    let csv = &export(&p, Format::Csv).unwrap()[0].text().to_owned();
    let mut rows = 0;
    for line in csv.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        if f[10] == "takeoff" || f[10] == "land" {
            let h = home(f[0].parse().unwrap());
            assert!(near(f[6].parse().unwrap(), h.lat_deg) && near(f[7].parse().unwrap(), h.lon_deg), "{line}");
            rows += 1;
        }
    }
    assert_eq!(rows, 2 * p.metrics.sorties);
    // GeoJSON and KML: a point for each base.
    let geojson: Value = serde_json::from_str(export(&p, Format::GeoJson).unwrap()[0].text()).unwrap();
    let points: Vec<&Value> =
        geojson["features"].as_array().unwrap().iter().filter(|f| f["properties"]["kind"] == "base").collect();
    assert_eq!(points.len(), 2);
    assert_eq!(points[0]["properties"]["name"], "west");
    let kml = &export(&p, Format::Kml).unwrap()[0].text().to_owned();
    assert!(
        kml.contains("<name>Bases</name>") && kml.contains("<name>west</name>") && kml.contains("<name>mid</name>")
    );
}
