//! Metrics, the plan model and its JSON.
#![allow(clippy::unwrap_used, clippy::float_cmp)] // tests compare exact results

use hexfleet_core::metrics::jain;
use hexfleet_core::plan::SCHEMA_VERSION;
use hexfleet_core::tour::tour_length_m;
use hexfleet_core::{LoadError, Method, Plan, Scenario, plan};

#[test]
fn jain_on_known_vectors() {
    assert!((jain(&[1.0, 1.0, 1.0, 1.0]) - 1.0).abs() < 1e-15);
    assert!((jain(&[5.0, 0.0, 0.0, 0.0]) - 0.25).abs() < 1e-15);
    // (1+2+3+4)² / (4·30) = 100/120
    assert!((jain(&[1.0, 2.0, 3.0, 4.0]) - 100.0 / 120.0).abs() < 1e-15);
    // (10+10+20)² / (3·600) = 1600/1800
    assert!((jain(&[10.0, 10.0, 20.0]) - 1600.0 / 1800.0).abs() < 1e-15);
    assert_eq!(jain(&[]), 1.0);
    assert_eq!(jain(&[0.0, 0.0]), 1.0);
    // Scale invariant.
    assert!((jain(&[2.0, 4.0, 6.0]) - jain(&[1.0, 2.0, 3.0])).abs() < 1e-15);
}

#[test]
fn paper_scenario_metrics_are_consistent() {
    let p = plan(&Scenario::default()).unwrap();
    assert_eq!(p.sink, 46);
    assert_eq!(p.starts, vec![37, 38, 54, 55]);
    assert_eq!(p.cells.len(), 85);
    let m = &p.metrics;
    assert_eq!(m.per_uav.iter().map(|u| u.cells).sum::<usize>(), 84);
    for (uav, tour) in p.tours.iter().enumerate() {
        assert_eq!(
            m.per_uav[uav].distance_m,
            tour_length_m(&hexfleet_core::Grid::new(&p.scenario.grid_spec()).unwrap(), tour)
        );
        assert_eq!(tour.len(), m.per_uav[uav].cells + 1);
    }
    let d = 3f64.sqrt() * 20.0;
    assert!((m.lower_bound_m - (84.0 + 4.0) * d).abs() < 1e-9);
    assert!(m.efficiency > 0.8 && m.efficiency <= 1.0, "{}", m.efficiency);
    assert!((m.average_distance_m * 4.0 - m.total_distance_m).abs() < 1e-9);
    assert!(m.jain_cells > 0.99);
}

#[test]
fn same_scenario_gives_the_same_bytes() {
    for method in Method::ALL {
        let scenario = Scenario::paper(350.0, method);
        assert_eq!(plan(&scenario).unwrap().to_json(), plan(&scenario).unwrap().to_json());
    }
}

#[test]
fn json_round_trip_is_byte_identical() {
    let text = plan(&Scenario::paper(200.0, Method::Coalition)).unwrap().to_json();
    let loaded = Plan::from_json(&text).unwrap();
    assert!(loaded.to_json() == text, "round trip changed the bytes");
    assert!(text.contains(&format!("\"schema_version\": {SCHEMA_VERSION}")));
}

/// Plan files the previous release (schema version 2) wrote.
const VERSION_2_FILES: [(&str, &str); 4] = [
    ("cluster", include_str!("data/v2-250m-cluster.json")),
    ("coalition", include_str!("data/v2-250m-coalition.json")),
    ("balanced", include_str!("data/v2-250m-balanced.json")),
    ("polygon", include_str!("data/v2-field-balanced.json")),
];

#[test]
fn version_1_and_2_files_load_with_one_sortie_per_uav() {
    for (name, v2) in VERSION_2_FILES {
        let old: serde_json::Value = serde_json::from_str(v2).unwrap();
        let loaded = Plan::from_json(v2).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(loaded.schema_version, SCHEMA_VERSION);
        // The file's plan, unchanged: its tours, each flown as one sortie.
        assert_eq!(serde_json::to_value(&loaded.tours).unwrap(), old["tours"], "{name}");
        assert_eq!(serde_json::to_value(&loaded.owner).unwrap(), old["owner"], "{name}");
        let one_each: Vec<Vec<Vec<u32>>> = loaded.tours.iter().map(|t| vec![t.clone()]).collect();
        assert_eq!(loaded.sorties, one_each, "{name}");
        let m = &loaded.metrics;
        assert_eq!(serde_json::to_value(m.total_distance_m).unwrap(), old["metrics"]["total_distance_m"]);
        let longest = m.per_uav.iter().map(|u| u.flight_time_s).fold(0.0, f64::max);
        assert!(
            (m.makespan_s - longest).abs() < 1e-9,
            "{name}: one sortie each, so the makespan is the longest flight"
        );
        // Saved again, it is a version-3 file that loads to the same plan.
        let again = Plan::from_json(&loaded.to_json()).unwrap();
        assert_eq!(again, loaded, "{name}");
        // The paper's methods plan the same today.
        // (Their tours the paper's way; "coalition" was then the game with
        // every cell playing, coalition-all today.)
        if name == "cluster" || name == "coalition" {
            let method = if name == "cluster" { Method::Cluster } else { Method::CoalitionAll };
            assert_eq!(loaded.scenario.method, method, "{name}");
            let today = Scenario { tours: hexfleet_core::Tours::Paper, ..Scenario::paper(250.0, method) };
            assert_eq!(plan(&today).unwrap(), loaded, "{name}");
        }
        // A version-1 file is a version-2 file of a rectangle.
        if name != "polygon" {
            let v1 = v2.replacen("\"schema_version\": 2", "\"schema_version\": 1", 1);
            assert_ne!(v1, v2);
            assert_eq!(Plan::from_json(&v1).unwrap(), loaded, "{name}");
        }
        // Edited metrics of an old file are still refused.
        let edited = v2.replacen("\"total_distance_m\": ", "\"total_distance_m\": 1", 1);
        assert!(Plan::from_json(&edited).unwrap_err().to_string().contains("metrics"), "{name}");
    }
}

#[test]
fn broken_files_name_what_is_wrong() {
    let text = plan(&Scenario::paper(200.0, Method::Cluster)).unwrap().to_json();
    let err = Plan::from_json("{\n  \"schema_version\": 1,\n  oops").unwrap_err();
    assert!(matches!(err, LoadError::Syntax { line: 3, .. }), "{err}");
    let err = Plan::from_json(&text.replacen("\"schema_version\": 11", "\"schema_version\": 99", 1)).unwrap_err();
    assert!(matches!(err, LoadError::Version { found: 99, .. }), "{err}");
    let err = Plan::from_json(&text.replacen("\"radius_m\": 20.0", "\"radius_m\": -3.0", 1)).unwrap_err();
    assert!(err.to_string().contains("radius_m"), "{err}");
    let mut p = Plan::from_json(&text).unwrap();
    let cell = p.tours[0].pop().unwrap();
    p.tours[1].push(cell);
    let err = Plan::from_json(&p.to_json()).unwrap_err();
    assert!(err.to_string().contains("tours[1]"), "{err}");
}

#[test]
fn out_of_range_values_name_their_field() {
    let text = plan(&Scenario::paper(200.0, Method::Cluster)).unwrap().to_json();
    let cases = [
        ("\"length_m\": 200.0", "\"length_m\": -200.0", "length_m"),
        ("\"radius_m\": 20.0", "\"radius_m\": 0.0", "radius_m"),
        ("\"uavs\": 4", "\"uavs\": 0", "uavs"),
        ("\"uavs\": 4", "\"uavs\": 400", "uavs"),
        ("\"speed_mps\": 10.0", "\"speed_mps\": 0.0", "speed_mps"),
        ("\"origin_lat_deg\": 48.8566", "\"origin_lat_deg\": 123.0", "origin_lat_deg"),
        ("\"sink\": 19", "\"sink\": 20", "sink"),
        ("\"distance_m\": ", "\"distance_m\": 1", "metrics"),
        ("\"x_m\": 17.32050807568877", "\"x_m\": 17.4", "cells[0]"),
    ];
    for (from, to, field) in cases {
        assert!(text.contains(from), "{from}");
        let err = Plan::from_json(&text.replacen(from, to, 1)).unwrap_err();
        assert!(err.to_string().contains(field), "{to}: {err}");
    }
    // NaN is not JSON: a syntax error with its position.
    let err = Plan::from_json(&text.replacen("\"radius_m\": 20.0", "\"radius_m\": NaN", 1)).unwrap_err();
    assert!(matches!(err, LoadError::Syntax { .. }), "{err}");
    // A tour that repeats a cell.
    let mut p = Plan::from_json(&text).unwrap();
    let again = p.tours[0][1];
    p.tours[0].push(again);
    assert!(Plan::from_json(&p.to_json()).unwrap_err().to_string().contains("twice"));
}

#[test]
fn a_plan_whose_start_cell_belongs_to_another_uav_is_refused() {
    use hexfleet_core::assign::{AssignStats, Assignment};
    let original = plan(&Scenario::default()).unwrap();
    let prepared = original.scenario.prepare().unwrap();
    // Hand UAV 0's start cell to UAV 1, tours and metrics kept consistent.
    let start = original.starts[0];
    let mut owner = original.owner.clone();
    owner[start as usize] = Some(1);
    let mut tours = original.tours.clone();
    tours[0].retain(|&c| c != start);
    tours[1].push(start);
    let assignment = Assignment {
        depots: prepared.depots.clone(),
        starts: original.starts.clone(),
        owner,
        stats: AssignStats { rounds: original.metrics.rounds, switches: original.metrics.switches, reassigned: 0 },
        tours_hint: None,
    };
    let sorties = tours.into_iter().map(|t| vec![t]).collect();
    let edited = Plan::assemble(&original.scenario, &prepared, assignment, sorties);
    match edited.check() {
        Err(LoadError::Field { field, reason }) => {
            assert_eq!(field, format!("owner[{start}]"));
            assert!(reason.contains("start cell of UAV 0"), "{reason}");
        }
        other => panic!("accepted: {other:?}"),
    }
    assert!(Plan::from_json(&edited.to_json()).is_err());
}

#[test]
fn the_makespan_bound_of_a_file_is_recomputed_not_compared() {
    let mut s = Scenario::paper(300.0, Method::Balanced);
    s.fleet.endurance_s = Some(200.0);
    let text = plan(&s).unwrap().to_json();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let bound = v["metrics"]["makespan_lower_bound_s"].as_f64().unwrap();
    assert!(bound > 0.0);
    // A file from a build whose bound was weaker still loads, with this build's bound.
    let weaker = text.replacen(&format!("\"makespan_lower_bound_s\": {bound}"), "\"makespan_lower_bound_s\": 1.0", 1);
    assert_ne!(weaker, text);
    let loaded = Plan::from_json(&weaker).unwrap();
    assert_eq!(loaded.metrics.makespan_lower_bound_s, bound);
    assert_eq!(loaded.to_json(), text);
    // The makespan itself is still checked.
    let makespan = v["metrics"]["makespan_s"].as_f64().unwrap();
    let edited = text.replacen(&format!("\"makespan_s\": {makespan}"), "\"makespan_s\": 1.0", 1);
    assert_ne!(edited, text);
    assert!(Plan::from_json(&edited).unwrap_err().to_string().contains("metrics"));
}

#[test]
fn the_plan_file_records_how_its_tours_were_optimised() {
    use hexfleet_core::Tours;
    let best = plan(&Scenario::paper(300.0, Method::Cluster)).unwrap();
    assert_eq!(best.scenario.tours, Tours::Best);
    let text = best.to_json();
    assert!(text.contains("\"tours\": \"best\""), "{text}");
    let paper = plan(&Scenario { tours: Tours::Paper, ..Scenario::paper(300.0, Method::Cluster) }).unwrap();
    assert!(paper.to_json().contains("\"tours\": \"paper\""));
    // The paper's 2-opt is a different (longer) plan than the best tours.
    assert!(best.metrics.total_distance_m < paper.metrics.total_distance_m - 1.0);
    // A file from before the setting existed was made the paper's way: it
    // loads as such (and its metrics still check against its tours).
    let old = paper.to_json().replacen("    \"tours\": \"paper\",\n", "", 1);
    assert!(!old.contains("\"tours\": \"paper\""));
    assert_eq!(Plan::from_json(&old).unwrap().scenario.tours, Tours::Paper);
}

#[test]
fn the_longest_tour_is_never_below_its_lower_bound() {
    for side in [200.0, 300.0, 700.0, 1500.0] {
        for method in Method::ALL {
            for uavs in [1, 4, 9] {
                let p = plan(&Scenario { uavs, ..Scenario::paper(side, method) }).unwrap();
                let m = &p.metrics;
                let grid = hexfleet_core::Grid::new(&p.scenario.grid_spec()).unwrap();
                let sink = grid.point(p.sink);
                let mut radii: Vec<f64> =
                    (0..grid.len() as u32).filter(|&c| c != p.sink).map(|c| grid.point(c).distance(sink)).collect();
                radii.sort_by(|a, b| b.total_cmp(a));
                let simple = (m.lower_bound_m / uavs as f64).max(2.0 * radii[0]);
                // The far-cells argument at its strongest: some UAV gets a
                // k-th of the k farthest cells, flies out past the k-th radius
                // and back, and a spacing between two of its cells.
                let far_cells = (1..=radii.len())
                    .map(|k| 2.0 * radii[k - 1] + (k.div_ceil(uavs) as f64 - 1.0) * grid.spacing_m())
                    .fold(0.0, f64::max);
                let strongest = simple.max(far_cells);
                let bound = m.longest_lower_bound_m;
                assert!(bound >= simple - 1e-9, "{side} {method:?} {uavs}: {bound} below {simple}");
                assert!(bound <= strongest + 1e-9, "{side} {method:?} {uavs}: {bound} above {strongest}");
                assert!(m.max_distance_m >= m.longest_lower_bound_m - 1e-9, "{side} {method:?} {uavs}");
                // Better than the fleet bound split evenly wherever the far cell decides.
                assert!(m.longest_lower_bound_m >= m.lower_bound_m / uavs as f64);
            }
        }
    }
}

#[test]
fn a_file_with_billions_of_uavs_is_refused_before_any_uav_is_made() {
    let text = plan(&Scenario::default()).unwrap().to_json().replacen("\"uavs\": 4,", "\"uavs\": 4000000000,", 1);
    assert!(text.contains("4000000000"));
    let err = Plan::from_json(&text).unwrap_err().to_string();
    assert!(err.contains("uavs") && err.contains("at most 256"), "{err}");
}
