//! Fleet metrics: fairness, distances and the lattice lower bound.

use serde::{Deserialize, Serialize};

use crate::assign::{AssignStats, Assignment};
use crate::grid::Grid;
use crate::mission::Mission;
use crate::tour::{Tour, tour_length_m};

/// Jain's fairness index `(Σx)² / (n·Σx²)`: 1 when all values are equal, `1/n`
/// when one value holds everything. An empty or all-zero vector is perfectly
/// fair (1).
///
/// ```
/// use hexfleet_core::metrics::jain;
/// assert_eq!(jain(&[3.0, 3.0, 3.0]), 1.0);
/// assert_eq!(jain(&[1.0, 0.0, 0.0, 0.0]), 0.25);
/// ```
pub fn jain(values: &[f64]) -> f64 {
    let sum: f64 = values.iter().sum();
    let sum_sq: f64 = values.iter().map(|x| x * x).sum();
    if values.is_empty() || sum_sq == 0.0 {
        return 1.0;
    }
    sum * sum / (values.len() as f64 * sum_sq)
}

/// A duration as people read it: µs, ms or s with a few digits.
///
/// ```
/// use std::time::Duration;
/// use hexfleet_core::metrics::human_duration;
/// assert_eq!(human_duration(Duration::from_micros(250)), "250.0 µs");
/// assert_eq!(human_duration(Duration::from_millis(12)), "12.00 ms");
/// ```
pub fn human_duration(d: std::time::Duration) -> String {
    let s = d.as_secs_f64();
    if s < 1e-3 {
        format!("{:.1} µs", s * 1e6)
    } else if s < 1.0 {
        format!("{:.2} ms", s * 1e3)
    } else {
        format!("{s:.2} s")
    }
}

/// Seconds as a clock reading, `h:mm:ss`.
///
/// ```
/// assert_eq!(hexfleet_core::metrics::clock(3725.4), "1:02:05");
/// ```
pub fn clock(seconds: f64) -> String {
    let s = seconds.max(0.0).round() as u64;
    format!("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60)
}

/// Metrics of one UAV.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UavMetrics {
    /// Cells the UAV visits (its start cell included, the sink not).
    pub cells: usize,
    /// Length of its closed tour from the sink, in metres.
    pub distance_m: f64,
    /// Estimated flight time: distance / speed + hover × cells, seconds.
    pub flight_time_s: f64,
}

/// Metrics of the whole fleet. Deterministic: no timings (see the CLI for those).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FleetMetrics {
    /// One entry per UAV.
    pub per_uav: Vec<UavMetrics>,
    /// Jain's index of the cells per UAV.
    pub jain_cells: f64,
    /// Jain's index of the tour lengths.
    pub jain_distance: f64,
    /// Mean tour length in metres.
    pub average_distance_m: f64,
    /// Longest tour in metres.
    pub max_distance_m: f64,
    /// Longest estimated flight time (the mission's duration), seconds.
    pub max_flight_time_s: f64,
    /// Sum of all tour lengths in metres.
    pub total_distance_m: f64,
    /// Lattice lower bound on the total, `(cells to visit + UAVs)·d`, in metres.
    pub lower_bound_m: f64,
    /// `lower_bound_m / total_distance_m` (1 = as short as the lattice allows).
    pub efficiency: f64,
    /// Rounds (iterations) the assigner played.
    pub rounds: usize,
    /// Coalition switches (0 for other methods).
    pub switches: usize,
}

impl FleetMetrics {
    /// Computes the metrics of `tours` (one per UAV) over `grid`, with flight
    /// times for `mission`.
    pub fn compute(grid: &Grid, assignment: &Assignment, tours: &[Tour], mission: &Mission) -> FleetMetrics {
        let counts = assignment.counts();
        let per_uav: Vec<UavMetrics> = counts
            .iter()
            .enumerate()
            .map(|(uav, &cells)| {
                let distance_m = tours.get(uav).map_or(0.0, |t| tour_length_m(grid, t));
                UavMetrics { cells, distance_m, flight_time_s: mission.flight_time_s(distance_m, cells) }
            })
            .collect();
        let cells: Vec<f64> = per_uav.iter().map(|m| m.cells as f64).collect();
        let distances: Vec<f64> = per_uav.iter().map(|m| m.distance_m).collect();
        let total_distance_m: f64 = distances.iter().sum();
        let uavs = per_uav.len();
        let tasks: usize = counts.iter().sum();
        let lower_bound_m = (tasks + uavs) as f64 * grid.spacing_m();
        let AssignStats { rounds, switches } = assignment.stats;
        FleetMetrics {
            jain_cells: jain(&cells),
            jain_distance: jain(&distances),
            average_distance_m: if uavs == 0 { 0.0 } else { total_distance_m / uavs as f64 },
            max_distance_m: distances.iter().copied().fold(0.0, f64::max),
            max_flight_time_s: per_uav.iter().map(|u| u.flight_time_s).fold(0.0, f64::max),
            total_distance_m,
            lower_bound_m,
            efficiency: if total_distance_m > 0.0 { lower_bound_m / total_distance_m } else { 1.0 },
            rounds,
            switches,
            per_uav,
        }
    }
}
