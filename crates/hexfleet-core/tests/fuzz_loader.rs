//! A bounded fuzz run of the plan loader: a mutated plan file is either
//! refused with an error that names what is wrong (a field, or a line and
//! column), or it loads to a plan that passes a consistency check written
//! here, independently of the loader's own (`Plan::check`). (Property-based:
//! proptest generates and shrinks the mutations; the case count bounds the
//! time.)
#![allow(clippy::unwrap_used, clippy::float_cmp)] // tests; centres must be exact

use std::sync::OnceLock;

use hexfleet_core::metrics::jain;
use hexfleet_core::starts::start_cells;
use hexfleet_core::{Grid, LoadError, Method, Plan, PlanError, Scenario, plan};
use proptest::prelude::*;

/// One valid plan file per method, then one whose UAVs fly battery-bound sorties.
fn valid(method: usize) -> &'static str {
    static TEXTS: OnceLock<Vec<String>> = OnceLock::new();
    &TEXTS.get_or_init(|| {
        let mut texts: Vec<String> =
            Method::ALL.iter().map(|&m| plan(&Scenario::paper(200.0, m)).unwrap().to_json()).collect();
        let mut sorties = Scenario::paper(200.0, Method::Balanced);
        sorties.fleet.endurance_s = Some(150.0);
        texts.push(plan(&sorties).unwrap().to_json());
        texts
    })[method]
}

/// How many valid files [`valid`] has.
const VALID: usize = Method::ALL.len() + 1;

/// The top-level fields of a plan file.
const PLAN_FIELDS: [&str; 13] = [
    "schema_version",
    "scenario",
    "sink",
    "starts",
    "cells",
    "owner",
    "tours",
    "sorties",
    "metrics",
    "bases",
    "terrain",
    "schedule",
    "replan",
];

/// The inputs of a scenario (its mission's included), as named in a file.
const SCENARIO_FIELDS: [&str; 29] = [
    "wind.speed_mps",
    "wind.from_deg",
    "wind.gust",
    "wind.min_ground_mps",
    "max_wind_mps",
    "endurance_s",
    "turnaround_s",
    "reserve",
    "length_m",
    "width_m",
    "radius_m",
    "layout",
    "uavs",
    "sink",
    "method",
    "origin_lat_deg",
    "origin_lon_deg",
    "heading_deg",
    "altitude_m",
    "speed_mps",
    "hover_s",
    "firmware",
    "climb_mps",
    "descent_mps",
    "pads.count",
    "pads.interval_s",
    "batteries.count",
    "batteries.charge_s",
    "replan.at_s",
];

/// A refusal must say what is wrong: a position in the text, the version, or
/// the field (or scenario input) at fault.
fn assert_names_what_is_wrong(err: &LoadError) -> Result<(), TestCaseError> {
    let message = err.to_string();
    prop_assert!(!message.trim().is_empty(), "empty message for {:?}", err);
    match err {
        LoadError::Syntax { line, message: detail, .. } => {
            prop_assert!(*line >= 1, "no line in {:?}", err);
            prop_assert!(!detail.trim().is_empty() && message.contains("line"), "{}", message);
        }
        LoadError::Version { .. } => prop_assert!(message.contains("schema_version"), "{}", message),
        LoadError::Field { field, reason } => {
            let root = field.split('[').next().unwrap_or_default();
            prop_assert!(PLAN_FIELDS.contains(&root), "field {:?} is not a plan field ({})", field, message);
            prop_assert!(!reason.trim().is_empty() && message.contains(field.as_str()), "{}", message);
        }
        LoadError::Scenario(e) => {
            let names = match e {
                PlanError::InvalidValue { field, .. } => SCENARIO_FIELDS.contains(field) && message.contains(field),
                PlanError::TooManyCells { .. } | PlanError::EmptyGrid { .. } | PlanError::EmptyArea { .. } => {
                    message.contains("radius")
                }
                PlanError::Area(_) => message.contains("area"),
                PlanError::NoSuchSink { .. } | PlanError::SinkInNoFly(_) => message.contains("sink"),
                PlanError::InvalidUavCount { .. } => message.contains("uavs"),
                PlanError::Base { name, .. } => message.contains("base") && message.contains(name.as_str()),
                PlanError::Fleet(_) => message.contains("fleet") || message.contains("UAV"),
                PlanError::OutOfEndurance { .. } | PlanError::StartOutOfReach(_) => message.contains("endurance"),
                PlanError::Terrain(_) => message.contains("terrain"),
                PlanError::Camera(_) => message.contains("camera"),
                PlanError::Points(_) => message.contains("point"),
                PlanError::Wind(_) => message.contains("wind"),
            };
            prop_assert!(names, "the message names no scenario input: {}", message);
        }
    }
    Ok(())
}

/// Checks a loaded plan against its scenario from first principles: the
/// tessellation, the tours, the owners and every metric recomputed here.
fn assert_consistent(p: &Plan) -> Result<(), TestCaseError> {
    let s = &p.scenario;
    let grid = Grid::new(&s.grid_spec());
    prop_assert!(grid.is_ok(), "a loaded plan whose grid cannot be built: {:?}", grid.err());
    let grid = grid.unwrap();
    let n = grid.len();
    let uavs = s.uavs;
    // Cells: the grid's, in order, at the grid's centres.
    prop_assert_eq!(p.cells.len(), n);
    for (i, c) in p.cells.iter().enumerate() {
        prop_assert_eq!(c.id as usize, i);
        prop_assert!(c.x_m == grid.centre(c.id).x && c.y_m == grid.centre(c.id).y, "cells[{}] moved", i);
    }
    // The sink the scenario names (or the default one) and the scenario's starts.
    prop_assert_eq!(p.sink, s.sink.unwrap_or_else(|| grid.default_sink()));
    prop_assert!((p.sink as usize) < n);
    prop_assert_eq!(&p.starts, &start_cells(&grid, p.sink, uavs).unwrap());
    // Owners: everyone but the sink, by an existing UAV; each UAV owns its start.
    prop_assert_eq!(p.owner.len(), n);
    prop_assert_eq!(p.owner[p.sink as usize], None);
    for (uav, &start) in p.starts.iter().enumerate() {
        prop_assert_eq!(p.owner[start as usize], Some(uav as u16), "start of UAV {}", uav);
    }
    // Tours: one per UAV from the sink; every other cell exactly once, by its owner.
    prop_assert_eq!(p.tours.len(), uavs);
    let mut visits = vec![0u32; n];
    for (uav, tour) in p.tours.iter().enumerate() {
        prop_assert_eq!(tour.first(), Some(&p.sink), "tours[{}] does not start at the sink", uav);
        for &c in &tour[1..] {
            prop_assert!((c as usize) < n, "tours[{}]: cell {} does not exist", uav, c);
            visits[c as usize] += 1;
            prop_assert_eq!(p.owner[c as usize], Some(uav as u16), "tours[{}]: cell {}", uav, c);
        }
    }
    for (c, &v) in visits.iter().enumerate() {
        prop_assert_eq!(v, u32::from(c != p.sink as usize), "cell {} visited {} times", c, v);
    }
    // Metrics, recomputed from the centres.
    let m = &p.metrics;
    prop_assert_eq!(m.per_uav.len(), uavs);
    prop_assert!(s.fleet.uavs.is_empty(), "the fuzzed files have uniform fleets");
    prop_assert_eq!(p.sorties.len(), uavs);
    let mut distances = Vec::new();
    let mut missions = Vec::new();
    for uav in 0..uavs {
        let (length, mission_time) = sortie_figures(p, &grid, uav)?;
        distances.push(length);
        missions.push(mission_time);
    }
    let makespan = missions.iter().copied().fold(0.0, f64::max);
    prop_assert!((m.makespan_s - makespan).abs() < 1e-6, "makespan {} vs {}", m.makespan_s, makespan);
    prop_assert!(
        m.makespan_lower_bound_s <= makespan + 1e-6,
        "lower bound {} above {}",
        m.makespan_lower_bound_s,
        makespan
    );
    prop_assert!((m.jain_mission_time - jain(&missions)).abs() < 1e-6);
    let total: f64 = distances.iter().sum();
    let max = distances.iter().copied().fold(0.0, f64::max);
    let max_time = m.per_uav.iter().map(|u| u.flight_time_s).fold(0.0, f64::max);
    let cells: Vec<f64> = m.per_uav.iter().map(|u| u.cells as f64).collect();
    let lower_bound = (n - 1 + uavs) as f64 * grid.spacing_m();
    let close = |a: f64, b: f64| (a - b).abs() < 1e-6;
    prop_assert!(close(m.total_distance_m, total), "total {} vs {}", m.total_distance_m, total);
    prop_assert!(close(m.max_distance_m, max), "max {} vs {}", m.max_distance_m, max);
    prop_assert!(close(m.average_distance_m, total / uavs as f64), "average {}", m.average_distance_m);
    prop_assert!(close(m.max_flight_time_s, max_time), "max flight time {}", m.max_flight_time_s);
    prop_assert!(close(m.lower_bound_m, lower_bound), "lower bound {} vs {}", m.lower_bound_m, lower_bound);
    prop_assert!(close(m.efficiency, lower_bound / total), "efficiency {}", m.efficiency);
    prop_assert!(close(m.jain_cells, jain(&cells)), "jain_cells {}", m.jain_cells);
    prop_assert!(close(m.jain_distance, jain(&distances)), "jain_distance {}", m.jain_distance);
    Ok(())
}

/// Checks UAV `uav`'s sorties (from the sink, within the usable endurance,
/// flying its tour's cells in order) and its metrics; returns its flown
/// length and mission time.
fn sortie_figures(p: &Plan, grid: &Grid, uav: usize) -> Result<(f64, f64), TestCaseError> {
    let (mission, fleet, m, tour) = (&p.scenario.mission, &p.scenario.fleet, &p.metrics, &p.tours[uav]);
    let usable = fleet.endurance_s.map_or(f64::INFINITY, |e| e * (1.0 - fleet.reserve));
    let closed = |t: &[u32]| -> f64 {
        (0..t.len()).map(|k| grid.centre(t[k]).distance(grid.centre(t[(k + 1) % t.len()]))).sum()
    };
    let list = &p.sorties[uav];
    prop_assert!(!list.is_empty() && (fleet.endurance_s.is_some() || list.len() == 1), "UAV {} sorties", uav);
    let mut flown = Vec::new();
    let mut length = 0.0;
    let mut flying = 0.0;
    for sortie in list {
        prop_assert_eq!(sortie.first(), Some(&p.sink));
        prop_assert!(sortie.len() >= 2, "an empty sortie");
        let d = closed(sortie);
        let t = d / mission.speed_mps + mission.hover_s * (sortie.len() - 1) as f64;
        prop_assert!(t <= usable * (1.0 + 1e-9), "UAV {}: a sortie of {} s, usable {} s", uav, t, usable);
        flown.extend_from_slice(&sortie[1..]);
        length += d;
        flying += t;
    }
    prop_assert_eq!(&flown[..], &tour[1..], "UAV {}: sorties and tour differ", uav);
    let u = &m.per_uav[uav];
    prop_assert!((u.distance_m - length).abs() < 1e-6, "UAV {}: {} m, the sorties are {} m", uav, u.distance_m, length);
    prop_assert_eq!(u.cells, tour.len() - 1);
    prop_assert_eq!(u.sorties.len(), list.len());
    prop_assert!((u.flight_time_s - flying).abs() < 1e-6, "UAV {}: {} s, expected {} s", uav, u.flight_time_s, flying);
    let mission_time = flying + fleet.turnaround_s * (list.len() - 1) as f64;
    prop_assert!((u.mission_time_s - mission_time).abs() < 1e-6, "UAV {}: mission {} s", uav, u.mission_time_s);
    Ok((length, mission_time))
}

#[derive(Debug, Clone)]
enum Mutation {
    /// Replace the byte at a position.
    Byte(usize, u8),
    /// Cut the file at a position.
    Truncate(usize),
    /// Remove a range.
    Delete(usize, usize),
    /// Insert text at a position.
    Insert(usize, String),
    /// Replace the n-th number with another.
    Number(usize, String),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        (any::<usize>(), any::<u8>()).prop_map(|(p, b)| Mutation::Byte(p, b)),
        any::<usize>().prop_map(Mutation::Truncate),
        (any::<usize>(), 1usize..64).prop_map(|(p, n)| Mutation::Delete(p, n)),
        (any::<usize>(), "[\\[\\]{}\",:0-9a-z.eE+-]{1,12}").prop_map(|(p, s)| Mutation::Insert(p, s)),
        (
            any::<usize>(),
            prop_oneof![
                Just("-1".to_string()),
                Just("0".to_string()),
                Just("1e308".to_string()),
                Just("-0.0".to_string()),
                Just("4294967296".to_string()),
                Just("null".to_string()),
                Just("\"x\"".to_string()),
                (-1e6..1e6f64).prop_map(|x| x.to_string()),
            ]
        )
            .prop_map(|(n, v)| Mutation::Number(n, v)),
    ]
}

fn apply(text: &str, mutations: &[Mutation]) -> Vec<u8> {
    let mut bytes = text.as_bytes().to_vec();
    for m in mutations {
        let len = bytes.len().max(1);
        match m {
            Mutation::Byte(p, b) => {
                let i = p % len;
                if i < bytes.len() {
                    bytes[i] = *b;
                }
            }
            Mutation::Truncate(p) => bytes.truncate(p % len),
            Mutation::Delete(p, n) => {
                let i = p % len;
                let j = (i + n).min(bytes.len());
                if i < j {
                    bytes.drain(i..j);
                }
            }
            Mutation::Insert(p, s) => {
                let i = (p % len).min(bytes.len());
                bytes.splice(i..i, s.bytes());
            }
            Mutation::Number(n, v) => {
                let s = String::from_utf8_lossy(&bytes).into_owned();
                let starts: Vec<usize> = s
                    .char_indices()
                    .filter(|&(i, c)| {
                        c.is_ascii_digit()
                            && (i == 0 || !s.as_bytes()[i - 1].is_ascii_alphanumeric() && s.as_bytes()[i - 1] != b'.')
                    })
                    .map(|(i, _)| i)
                    .collect();
                if !starts.is_empty() {
                    let i = starts[n % starts.len()];
                    let j = s[i..]
                        .find(|c: char| !(c.is_ascii_digit() || c == '.' || c == 'e' || c == '-'))
                        .map_or(s.len(), |k| i + k);
                    bytes = format!("{}{}{}", &s[..i], v, &s[j..]).into_bytes();
                }
            }
        }
    }
    bytes
}

#[test]
fn the_unmutated_files_pass_the_independent_check() {
    for method in 0..VALID {
        let p = Plan::from_json(valid(method)).unwrap();
        assert_consistent(&p).unwrap();
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 20_000, failure_persistence: None, ..ProptestConfig::default() })]

    #[test]
    fn mutated_plans_are_refused_by_name_or_consistent(
        method in 0..VALID,
        mutations in prop::collection::vec(mutation(), 1..4),
    ) {
        let bytes = apply(valid(method), &mutations);
        let text = String::from_utf8_lossy(&bytes);
        // Never a panic: either an error naming what is wrong, or a plan that
        // passes the independent check.
        match Plan::from_json(&text) {
            Ok(plan) => assert_consistent(&plan)?,
            Err(err) => assert_names_what_is_wrong(&err)?,
        }
    }
}
