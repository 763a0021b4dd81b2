//! Fleet metrics: fairness, distances and the lattice lower bound.

use glam::DVec2;
use serde::{Deserialize, Serialize};

use crate::assign::{AssignStats, Assignment};
use crate::depots::Depots;
use crate::fleet::Uav;
use crate::grid::{CellId, Grid};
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

/// Metrics of one sortie.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SortieMetrics {
    /// Cells it visits (the sink not counted).
    pub cells: usize,
    /// Flown length of the closed sortie, metres.
    pub distance_m: f64,
    /// Flight time: distance / speed + hover × cells (+ climb / climb
    /// speed + descent / descent speed over terrain), seconds; in a wind,
    /// each leg at its ground speed ([`crate::wind`]).
    pub flight_time_s: f64,
    /// In a wind, the flight time the same sortie would take in calm air.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub calm_flight_time_s: Option<f64>,
    /// Metres climbed over the terrain (0 without an elevation model).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub climb_m: f64,
    /// Metres descended over the terrain.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub descent_m: f64,
}

/// Whether `x` is 0 (a field left out of the file).
#[allow(clippy::trivially_copy_pass_by_ref)]
fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

/// Metrics of one UAV.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UavMetrics {
    /// The UAV's name.
    #[serde(default)]
    pub name: String,
    /// Cells the UAV visits (its start cell included, the sink not).
    pub cells: usize,
    /// Flown length of all its sorties, in metres.
    pub distance_m: f64,
    /// Flight time of all its sorties (no turnarounds), seconds.
    pub flight_time_s: f64,
    /// Metres climbed over the terrain in all its sorties.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub climb_m: f64,
    /// Each sortie, in flying order.
    #[serde(default)]
    pub sorties: Vec<SortieMetrics>,
    /// Mission time: flight times plus a turnaround between each two sorties, seconds.
    #[serde(default)]
    pub mission_time_s: f64,
    /// In a wind, the mission time of the same sorties in calm air.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub calm_mission_time_s: Option<f64>,
    /// Time spent waiting at the sink after its last sortie until the
    /// fleet's last UAV lands (makespan − mission time), seconds.
    #[serde(default)]
    pub idle_s: f64,
}

/// Metrics of the whole fleet. Deterministic: no timings (see the CLI for those).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FleetMetrics {
    /// One entry per UAV.
    pub per_uav: Vec<UavMetrics>,
    /// Jain's index of the cells per UAV.
    pub jain_cells: f64,
    /// Jain's index of the flown distances.
    pub jain_distance: f64,
    /// Mean flown distance per UAV in metres.
    pub average_distance_m: f64,
    /// Longest flown distance of a UAV in metres.
    pub max_distance_m: f64,
    /// Longest flight time of a UAV (no turnarounds), seconds.
    pub max_flight_time_s: f64,
    /// Sum of all flown distances in metres.
    pub total_distance_m: f64,
    /// Lattice lower bound on the total, `(cells to visit + UAVs)·d`, in metres.
    pub lower_bound_m: f64,
    /// `lower_bound_m / total_distance_m` (1 = as short as the lattice allows).
    pub efficiency: f64,
    /// Rounds (iterations) the assigner played.
    pub rounds: usize,
    /// Coalition switches (0 for other methods).
    pub switches: usize,
    /// Cells given to another UAV because their owner could not reach them.
    #[serde(default)]
    pub reassigned: usize,
    /// Sorties of the whole fleet.
    #[serde(default)]
    pub sorties: usize,
    /// The largest mission time: when the last UAV lands, seconds.
    #[serde(default)]
    pub makespan_s: f64,
    /// A lower bound on any plan's makespan ([`makespan_lower_bound_s`]), seconds.
    #[serde(default)]
    pub makespan_lower_bound_s: f64,
    /// A lower bound on any plan's longest flown distance, metres: the
    /// larger of the lattice bound split evenly (`lower_bound_m / UAVs`)
    /// and twice the straight distance to the cell farthest from the sink.
    #[serde(default)]
    pub longest_lower_bound_m: f64,
    /// Jain's index of the mission times.
    #[serde(default)]
    pub jain_mission_time: f64,
    /// Idle time of all UAVs at the sink (Σ makespan − mission time), seconds.
    #[serde(default)]
    pub idle_s: f64,
    /// With several bases, one entry per base, in the bases' order (empty
    /// with one base).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub per_base: Vec<BaseMetrics>,
    /// In a wind, what it costs: the makespan in calm air and the slowest leg.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub wind: Option<WindMetrics>,
}

/// What the wind does to a plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WindMetrics {
    /// The makespan of the same sorties in calm air, flown back to back
    /// (a turnaround between two, no waits for pads or batteries), seconds.
    pub calm_makespan_s: f64,
    /// The makespan of the sorties in the wind, flown back to back as
    /// [`WindMetrics::calm_makespan_s`] (the two compare), seconds.
    pub back_to_back_s: f64,
    /// The leg flown slowest over the ground.
    pub slowest: Option<SlowLeg>,
}

/// One leg (or stretch of a leg around a no-fly zone) of a sortie.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SlowLeg {
    /// The UAV (0-based).
    pub uav: usize,
    /// The sortie (1-based).
    pub sortie: usize,
    /// The cell (or base) it leaves.
    pub from: CellId,
    /// The cell (or base) it reaches.
    pub to: CellId,
    /// Its ground speed, metres per second.
    pub ground_speed_mps: f64,
    /// Its track, degrees clockwise from true north.
    pub track_deg: f64,
}

/// The slowest leg over the ground of `sorties` flown by `uavs` (each
/// stretch around a no-fly zone its own), if any UAV flies in a wind.
fn slowest_leg(grid: &Grid, sorties: &[Vec<Tour>], uavs: &[Uav]) -> Option<SlowLeg> {
    let mut slowest: Option<SlowLeg> = None;
    for (u, list) in sorties.iter().enumerate() {
        let Some(air) = uavs.get(u).and_then(|v| v.wind) else { continue };
        for (k, sortie) in list.iter().enumerate() {
            let n = sortie.len();
            let legs = if n < 2 { 0 } else { n };
            for i in 0..legs {
                let (a, b) = (sortie[i % n], sortie[(i + 1) % n]);
                let mut path = vec![grid.point(a)];
                path.extend(grid.leg_bends(a, b));
                path.push(grid.point(b));
                for w in path.windows(2) {
                    let d = w[1] - w[0];
                    if d.length() <= 0.0 {
                        continue;
                    }
                    let speed = air.ground_speed_mps(d);
                    if slowest.as_ref().is_none_or(|s| speed < s.ground_speed_mps) {
                        let (s, c) = air.heading_deg.to_radians().sin_cos();
                        let east = d.x * c + d.y * s;
                        let north = -d.x * s + d.y * c;
                        let track = east.atan2(north).to_degrees().rem_euclid(360.0);
                        slowest = Some(SlowLeg {
                            uav: u,
                            sortie: k + 1,
                            from: a,
                            to: b,
                            ground_speed_mps: speed,
                            track_deg: track,
                        });
                    }
                }
            }
        }
    }
    slowest
}

/// Metrics of one base's UAVs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BaseMetrics {
    /// The base's name.
    pub name: String,
    /// Its UAVs.
    pub uavs: usize,
    /// The cells they visit.
    pub cells: usize,
    /// The distance they fly, metres.
    pub distance_m: f64,
    /// The longest mission time among them, seconds.
    pub makespan_s: f64,
    /// A lower bound on the makespan of any plan in which the whole fleet
    /// flies from this base alone ([`makespan_lower_bound_s`] from it): what
    /// this base by itself could do at best, to compare the bases with.
    pub alone_lower_bound_s: f64,
}

/// The [`BaseMetrics`] of `metrics` (a plan's, flown by `uavs` from
/// `bases` over `grid` with `turnaround_s` between sorties): one entry per
/// base where there are several, none with one.
pub fn per_base(
    grid: &Grid,
    bases: &[crate::base::Base],
    metrics: &FleetMetrics,
    uavs: &[Uav],
    turnaround_s: f64,
) -> Vec<BaseMetrics> {
    if bases.len() < 2 {
        return Vec::new();
    }
    let occupied: Vec<CellId> = bases.iter().filter_map(|b| b.cell).collect();
    bases
        .iter()
        .map(|b| {
            let own = || b.uavs.iter().filter_map(|&u| metrics.per_uav.get(u));
            let alone = Depots::new(vec![b.id; uavs.len()], occupied.clone());
            BaseMetrics {
                name: b.name.clone(),
                uavs: b.uavs.len(),
                cells: own().map(|u| u.cells).sum(),
                distance_m: own().map(|u| u.distance_m).sum(),
                makespan_s: own().map(|u| u.mission_time_s).fold(0.0, f64::max),
                alone_lower_bound_s: makespan_lower_bound_s(grid, &alone, uavs, turnaround_s),
            }
        })
        .collect()
}

/// What [`FleetMetrics::from_measured`] starts from.
#[derive(Debug, Clone, Copy)]
pub struct Measured<'a> {
    /// Cells of each UAV.
    pub counts: &'a [usize],
    /// Per UAV, its sorties.
    pub sorties: &'a [Vec<Tour>],
    /// Per UAV, each sortie's flown length ([`tour_length_m`]), metres.
    pub lengths: &'a [Vec<f64>],
    /// The area's [`makespan_lower_bound_s`] for this fleet.
    pub makespan_lower_bound_s: f64,
    /// The area's bound on the longest tour from its far cells
    /// ([`AreaBounds::far_longest_m`]), metres.
    pub far_longest_m: f64,
    /// Per UAV, each sortie's metres climbed and descended over the
    /// terrain (empty: flat, no elevation model).
    pub vertical: &'a [Vec<(f64, f64)>],
}

/// What every plan of an area and fleet is bounded by, measured once.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct AreaBounds {
    /// [`makespan_lower_bound_s`], seconds.
    pub makespan_s: f64,
    /// Distance from the sink to the farthest cell, metres (flown: around
    /// the no-fly zones).
    pub farthest_m: f64,
    /// A lower bound on the longest tour's distance from the far cells:
    /// for a distance `ρ` with `F` cells at least `ρ` (flown) from the sink,
    /// a tour that visits `f` of them flies at least `2ρ + (f − 1)·d`, and
    /// some UAV visits `⌈F / UAVs⌉`; the largest over 64 quantiles of `ρ`
    /// (with `F = 1`, twice the farthest cell's distance), metres.
    pub far_longest_m: f64,
}

impl FleetMetrics {
    /// Computes the metrics of `sorties` (per UAV, each sortie starting at
    /// the sink) over `grid`, flown by `uavs` with `turnaround_s` between
    /// two sorties.
    pub fn compute(
        grid: &Grid,
        assignment: &Assignment,
        sorties: &[Vec<Tour>],
        uavs: &[Uav],
        turnaround_s: f64,
    ) -> FleetMetrics {
        let lengths: Vec<Vec<f64>> =
            sorties.iter().map(|list| list.iter().map(|s| tour_length_m(grid, s)).collect()).collect();
        let bounds = area_bounds(grid, &assignment.depots, uavs, turnaround_s);
        let parts = Measured {
            counts: &assignment.counts(),
            sorties,
            lengths: &lengths,
            makespan_lower_bound_s: bounds.makespan_s,
            far_longest_m: bounds.far_longest_m,
            vertical: &[],
        };
        FleetMetrics::from_measured(grid, assignment, parts, uavs, turnaround_s)
    }

    /// Like [`FleetMetrics::compute`], from cell counts and sortie lengths
    /// already measured.
    pub fn from_measured(
        grid: &Grid,
        assignment: &Assignment,
        measured: Measured<'_>,
        uavs: &[Uav],
        turnaround_s: f64,
    ) -> FleetMetrics {
        let Measured { counts, sorties, lengths, makespan_lower_bound_s, far_longest_m, vertical } = measured;
        let mut per_uav: Vec<UavMetrics> = counts
            .iter()
            .enumerate()
            .map(|(k, &cells)| {
                let uav = &uavs[k];
                let list: Vec<SortieMetrics> = sorties
                    .get(k)
                    .map(Vec::as_slice)
                    .unwrap_or_default()
                    .iter()
                    .enumerate()
                    .map(|(j, s)| {
                        let distance_m = lengths.get(k).and_then(|l| l.get(j)).copied().unwrap_or(0.0);
                        let cells = s.len().saturating_sub(1);
                        let (climb_m, descent_m) = vertical.get(k).and_then(|v| v.get(j)).copied().unwrap_or_default();
                        let flown = s.get(1..).unwrap_or_default();
                        let vertical_s = uav.vertical_s(climb_m, descent_m);
                        let flight_time_s = uav.sortie_time_s(grid, s, distance_m) + vertical_s;
                        let calm_flight_time_s =
                            uav.wind.map(|_| uav.flight_time_over_s(grid, distance_m, flown) + vertical_s);
                        SortieMetrics { cells, distance_m, flight_time_s, calm_flight_time_s, climb_m, descent_m }
                    })
                    .collect();
                let distance_m = list.iter().map(|s| s.distance_m).sum();
                let climb_m = list.iter().map(|s| s.climb_m).sum();
                let flight_time_s: f64 = list.iter().map(|s| s.flight_time_s).sum();
                let turnarounds_s = turnaround_s * list.len().saturating_sub(1) as f64;
                let mission_time_s = flight_time_s + turnarounds_s;
                let calm_mission_time_s = uav.wind.map(|_| {
                    list.iter().map(|s| s.calm_flight_time_s.unwrap_or(s.flight_time_s)).sum::<f64>() + turnarounds_s
                });
                UavMetrics {
                    calm_mission_time_s,
                    name: uav.name.clone(),
                    cells,
                    distance_m,
                    flight_time_s,
                    climb_m,
                    sorties: list,
                    mission_time_s,
                    idle_s: 0.0,
                }
            })
            .collect();
        let makespan_s = per_uav.iter().map(|u| u.mission_time_s).fold(0.0, f64::max);
        let wind = uavs.iter().any(|u| u.wind.is_some()).then(|| WindMetrics {
            calm_makespan_s: per_uav
                .iter()
                .map(|u| u.calm_mission_time_s.unwrap_or(u.mission_time_s))
                .fold(0.0, f64::max),
            back_to_back_s: makespan_s,
            slowest: slowest_leg(grid, sorties, uavs),
        });
        for u in &mut per_uav {
            u.idle_s = makespan_s - u.mission_time_s;
        }
        let cells: Vec<f64> = per_uav.iter().map(|m| m.cells as f64).collect();
        let distances: Vec<f64> = per_uav.iter().map(|m| m.distance_m).collect();
        let times: Vec<f64> = per_uav.iter().map(|m| m.mission_time_s).collect();
        let total_distance_m: f64 = distances.iter().sum();
        let n_uavs = per_uav.len();
        let tasks: usize = counts.iter().sum();
        let lower_bound_m = grid.lattice_lower_bound_for(&assignment.depots, tasks, n_uavs);
        let longest_lower_bound_m =
            if tasks == 0 { 0.0 } else { (lower_bound_m / n_uavs.max(1) as f64).max(far_longest_m) };
        let AssignStats { rounds, switches, reassigned } = assignment.stats;
        FleetMetrics {
            jain_cells: jain(&cells),
            jain_distance: jain(&distances),
            average_distance_m: if n_uavs == 0 { 0.0 } else { total_distance_m / n_uavs as f64 },
            max_distance_m: distances.iter().copied().fold(0.0, f64::max),
            max_flight_time_s: per_uav.iter().map(|u| u.flight_time_s).fold(0.0, f64::max),
            total_distance_m,
            lower_bound_m,
            efficiency: if total_distance_m > 0.0 { lower_bound_m / total_distance_m } else { 1.0 },
            rounds,
            switches,
            reassigned,
            sorties: per_uav.iter().map(|u| u.sorties.len()).sum(),
            makespan_s,
            makespan_lower_bound_s,
            longest_lower_bound_m,
            jain_mission_time: jain(&times),
            idle_s: per_uav.iter().map(|u| u.idle_s).sum(),
            wind,
            per_uav,
            per_base: Vec::new(),
        }
    }
}

/// A lower bound on the makespan of any plan that visits every cell of
/// `grid` but `sink` from `sink` with `uavs` (`turnaround_s` between two
/// sorties), the largest of three bounds:
///
/// - **Work.** Any two flown points are at least `d` apart
///   ([`Grid::min_leg_m`]), so a sortie over `k` cells flies at least
///   `(k + 1)·d`, and holds at most `K = ⌊(usable − d/v) / (d/v + h)⌋`
///   cells. A UAV flying `n` cells thus needs at least
///   `f(n) = (n + s)·d/v + n·h + (s − 1)·T` with `s = max(1, ⌈n/K⌉)`
///   sorties. In a time `M` it flies at most the largest `n` with
///   `f(n) ≤ M`; the bound is the least `M` (by bisection) at which the
///   fleet's capacities add up to `tasks`.
/// - **Reach.** The cell farthest from the sink (straight-line distance
///   `D` between flown points) is flown by some UAV: at least `min over UAVs of 2·D/v + h`.
/// - **Far cells.** For a distance `ρ`, let `F` cells lie at least `ρ`
///   from the sink. A sortie that visits `f ≥ 1` of them flies at least
///   `2ρ + (f − 1)·d` (out to the first, between them, back from the
///   last), so it holds at most `K = ⌊(usable − (2ρ − d)/v) / (d/v + h)⌋`
///   of them, and at least `⌈F/K⌉` sorties go that far. Adding their
///   flights, `d/v` for each far cell, every cell's hover and a
///   turnaround per sortie, the fleet's mission times plus one turnaround
///   each sum to at least `W = ⌈F/K⌉·((2ρ − d)/v + T) + F·d/v + N·h`, so
///   the makespan is at least `W / UAVs − T`. (The fleet's fastest speed,
///   shortest hover and longest usable endurance stand for every UAV;
///   `ρ` takes 64 quantiles of the distances; only with endurances.)
///
/// With several bases each cell's distance is the one to its nearest base
/// (a sortie to it flies at least that far out and back, whichever base it
/// flies from), so every bound holds fleet-wide as it stands; the
/// farthest cell is the one whose nearest base is farthest.
pub fn makespan_lower_bound_s(grid: &Grid, depots: &Depots, uavs: &[Uav], turnaround_s: f64) -> f64 {
    area_bounds(grid, depots, uavs, turnaround_s).makespan_s
}

/// The [`AreaBounds`] of `grid` from the `depots` for `uavs`: O(cells log cells) a base.
///
/// A points mission adds the spanning bound ([`Grid::lattice_lower_bound_for`]):
/// the tours' summed length is at least `L`, so the longest tour is at
/// least `L / UAVs`, and the makespan at least `(L / v + N·h) / UAVs`
/// with the fleet's fastest speed `v` and shortest hover `h`.
pub fn area_bounds(grid: &Grid, depots: &Depots, uavs: &[Uav], turnaround_s: f64) -> AreaBounds {
    area_bounds_from(&BaseDistances::new(grid, depots), uavs, turnaround_s)
}

/// What the area's bounds read of its grid, for any fleet: every cell's
/// distance from its nearest base, farthest first, and the shortest leg.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BaseDistances {
    /// Distance from the nearest base of every cell but the bases', farthest first.
    radii: Vec<f64>,
    /// The shortest leg between two flown points ([`Grid::min_leg_m`]).
    min_leg_m: f64,
    /// A points mission's spanning tree and shortest depot distance
    /// ([`crate::points::graph::PointGraph::total_bound_m`]); zero on a lattice.
    spanning: (f64, f64),
    /// The shortest hover a point asks for itself, if any does: the
    /// bounds then take no UAV's hover above it.
    hover_floor_s: Option<f64>,
}

impl BaseDistances {
    /// Measures `grid` from the bases of `depots`: O(cells log cells), and
    /// around no-fly zones each cell's distance is the flown one (the
    /// shortest way around them: every sortie to the cell flies at least
    /// that, out and back), which a field with a zone in the way makes larger.
    pub fn new(grid: &Grid, depots: &Depots) -> BaseDistances {
        BaseDistances::among(grid, depots, |c| !depots.occupies(c))
    }

    /// Like [`BaseDistances::new`], over the cells `keep` takes only (a
    /// re-plan's open cells).
    pub fn among(grid: &Grid, depots: &Depots, keep: impl Fn(CellId) -> bool) -> BaseDistances {
        let homes = depots.ids();
        let zoned = grid.area().is_some_and(|a| !a.router().is_empty());
        let mut nearest = vec![f64::INFINITY; grid.len()];
        for &home in &homes {
            let here = grid.point(home);
            let flown = grid.area().filter(|_| zoned).map(|a| a.distances_from(home));
            for (c, best) in nearest.iter_mut().enumerate() {
                let d = flown.as_ref().map_or_else(|| grid.point(c as CellId).distance(here), |f| f[c]);
                if d < *best {
                    *best = d;
                }
            }
        }
        let mut radii: Vec<f64> = (0..grid.len() as CellId).filter(|&c| keep(c)).map(|c| nearest[c as usize]).collect();
        radii.sort_unstable_by(|a, b| b.total_cmp(a));
        let spanning = grid.point_graph().map_or((0.0, 0.0), |graph| {
            let points: Vec<DVec2> = homes.iter().map(|&h| grid.point(h)).collect();
            graph.total_bound_m(grid.centres(), &points, &|p| keep(p) && !depots.occupies(p))
        });
        BaseDistances { radii, min_leg_m: grid.min_leg_m(), spanning, hover_floor_s: grid.shortest_own_hover_s() }
    }

    /// The farthest cell's distance from its nearest base (0 without cells; flown
    /// around the no-fly zones).
    pub fn farthest_m(&self) -> f64 {
        self.radii.first().copied().unwrap_or(0.0)
    }

    /// Cells to visit (every cell but the bases').
    pub fn tasks(&self) -> usize {
        self.radii.len()
    }

    /// The shortest leg between two flown points.
    pub fn min_leg_m(&self) -> f64 {
        self.min_leg_m
    }

    /// `uavs` as the bounds take them: no hover above the shortest a
    /// point asks for itself (the same UAVs where none asks).
    pub fn bounded_uavs<'u>(&self, uavs: &'u [Uav]) -> std::borrow::Cow<'u, [Uav]> {
        // In a wind, at the speed no closed tour beats per metre ([`Uav::bounding`]).
        let windy = uavs.iter().any(|u| u.wind.is_some());
        match self.hover_floor_s {
            Some(floor) => uavs.iter().map(|u| Uav { hover_s: u.hover_s.min(floor), ..u.bounding() }).collect(),
            None if windy => uavs.iter().map(Uav::bounding).collect(),
            None => std::borrow::Cow::Borrowed(uavs),
        }
    }
}

/// The [`AreaBounds`] for `uavs` of an area measured as `area`: O(cells)
/// at most, most of it independent of the cells' number.
pub fn area_bounds_from(area: &BaseDistances, uavs: &[Uav], turnaround_s: f64) -> AreaBounds {
    let uavs = &*area.bounded_uavs(uavs);
    let tasks = area.tasks();
    if tasks == 0 || uavs.is_empty() {
        return AreaBounds::default();
    }
    let d = area.min_leg_m;
    let lo = work_bound_s(area, uavs, turnaround_s, &[]);
    let farthest = area.farthest_m();
    let reach = uavs.iter().map(|u| 2.0 * farthest / u.speed_mps + u.hover_s).fold(f64::INFINITY, f64::min);
    let mut makespan_s = lo.max(reach).max(far_cells_bound_s(&area.radii, d, uavs, turnaround_s));
    let mut far_longest = far_longest_m(&area.radii, d, uavs.len());
    let (tree_m, delta_m) = area.spanning;
    if tree_m > 0.0 {
        // A points mission: the `k ≤ UAVs` tours flown sum to at least
        // `T + k·δ`, so the longest is at least `T/k + δ ≥ T/UAVs + δ`, and
        // the makespan at least `(T/v + N·h)/UAVs + δ/v` (fastest speed,
        // shortest hover).
        let fleet = uavs.len() as f64;
        let speed = uavs.iter().map(|u| u.speed_mps).fold(0.0, f64::max);
        let hover = uavs.iter().map(|u| u.hover_s).fold(f64::INFINITY, f64::min);
        far_longest = far_longest.max(tree_m / fleet + delta_m);
        makespan_s = makespan_s.max((tree_m / speed + tasks as f64 * hover) / fleet + delta_m / speed);
    }
    AreaBounds { makespan_s, farthest_m: farthest, far_longest_m: far_longest }
}

/// The work bound of [`makespan_lower_bound_s`] for UAVs that are free
/// only `ready_s[i]` seconds after the start (none given: all at once):
/// the least `M` at which the cells each UAV can fly in `M − ready_s[i]`
/// add up to the area's cells.
pub fn work_bound_s(area: &BaseDistances, uavs: &[Uav], turnaround_s: f64, ready_s: &[f64]) -> f64 {
    let uavs = &*area.bounded_uavs(uavs);
    let tasks = area.tasks();
    if tasks == 0 || uavs.is_empty() {
        return 0.0;
    }
    let d = area.min_leg_m;
    let per_sortie = |u: &Uav| -> f64 {
        let leg = d / u.speed_mps;
        if !u.limited() || leg + u.hover_s <= 0.0 {
            return f64::INFINITY;
        }
        // (With the tolerance a sortie is allowed, [`crate::fleet::fits`].)
        ((u.usable_s * (1.0 + 1e-9) - leg) / (leg + u.hover_s)).floor().max(1.0)
    };
    let work = |u: &Uav, n: f64, k: f64| {
        let s = if k.is_finite() { (n / k).ceil().max(1.0) } else { 1.0 };
        (n + s) * d / u.speed_mps + n * u.hover_s + (s - 1.0) * turnaround_s
    };
    let caps: Vec<f64> = uavs.iter().map(per_sortie).collect();
    let ready = |i: usize| ready_s.get(i).copied().unwrap_or(0.0).max(0.0);
    let total = tasks as f64;
    // The largest n ≤ tasks with work(n) ≤ m, by bisection on the integer n.
    let capacity = |u: &Uav, k: f64, m: f64| -> f64 {
        if work(u, 1.0, k) > m {
            return 0.0;
        }
        let (mut lo, mut hi) = (1.0_f64, total);
        while hi - lo > 0.5 {
            let mid = f64::midpoint(lo, hi).ceil();
            if work(u, mid, k) <= m { lo = mid } else { hi = mid - 1.0 }
        }
        lo
    };
    let enough = |m: f64| {
        uavs.iter().zip(&caps).enumerate().map(|(i, (u, &k))| capacity(u, k, m - ready(i))).sum::<f64>() >= total
    };
    let (mut lo, mut hi) = (
        0.0_f64,
        uavs.iter()
            .zip(&caps)
            .enumerate()
            .map(|(i, (u, &k))| ready(i) + work(u, total, k))
            .fold(f64::INFINITY, f64::min),
    );
    for _ in 0..100 {
        let mid = f64::midpoint(lo, hi);
        if enough(mid) {
            hi = mid;
        } else {
            lo = mid;
        }
        if hi - lo <= 1e-9 * hi.max(1.0) {
            break;
        }
    }
    lo
}

/// [`AreaBounds::far_longest_m`] over cells at distances `radii`
/// (descending) from the sink, for `uavs` UAVs.
fn far_longest_m(radii: &[f64], d: f64, uavs: usize) -> f64 {
    let Some(&farthest) = radii.first() else { return 0.0 };
    let mut best = 2.0 * farthest;
    for q in 1..=64 {
        let far = (radii.len() * q).div_ceil(64).max(1);
        let rho = radii[far - 1];
        best = best.max(2.0 * rho + (far.div_ceil(uavs.max(1)) as f64 - 1.0) * d);
    }
    best
}

/// The far-cells bound of [`makespan_lower_bound_s`] over cells at
/// straight-line distances `radii` (descending) from the sink.
fn far_cells_bound_s(radii: &[f64], d: f64, uavs: &[Uav], turnaround_s: f64) -> f64 {
    // The fleet's best figures: every UAV does no better.
    let speed = uavs.iter().map(|u| u.speed_mps).fold(0.0, f64::max);
    let hover = uavs.iter().map(|u| u.hover_s).fold(f64::INFINITY, f64::min);
    let usable = uavs.iter().map(|u| u.usable_s * (1.0 + 1e-9)).fold(0.0, f64::max);
    if radii.is_empty() || !usable.is_finite() || speed <= 0.0 {
        return 0.0;
    }
    let n = radii.len() as f64;
    let fleet = uavs.len() as f64;
    let mut best = 0.0_f64;
    // ρ at 64 quantiles of the distances.
    for q in 1..=64 {
        let far = (radii.len() * q).div_ceil(64).max(1);
        let rho = radii[far - 1];
        let per_sortie = ((usable - (2.0 * rho - d) / speed) / (d / speed + hover)).floor();
        if per_sortie < 1.0 {
            continue;
        }
        let sorties = (far as f64 / per_sortie).ceil();
        let work = sorties * ((2.0 * rho - d) / speed + turnaround_s) + far as f64 * d / speed + n * hover;
        best = best.max(work / fleet - turnaround_s);
    }
    best
}
