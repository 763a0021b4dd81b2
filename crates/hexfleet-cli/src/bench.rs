//! `hexfleet bench`: how the methods scale (1k, 10k, 100k cells; 4 and 16
//! UAVs; with the longest single step of a run stepped as the app steps
//! it), how polygon areas with no-fly zones do (about 100k cells, 16
//! UAVs, balanced; 0 to 64 zones), how fields with a zone beside the sink
//! do, and how battery-bound fleets do (about 100k cells, 16 UAVs, sorties
//! within an endurance; uniform and mixed). `--goals` times the whole plans
//! that the planner's budgets are set for ([`crate::targets`]).

use std::fmt::Write as _;
use std::time::{Duration, Instant};

use anyhow::Result;
use hexfleet_core::{Layout, Method, Scenario, Tours};

use crate::timed::{self, human};

/// Arguments of `hexfleet bench`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Approximate cell counts (square areas at r = 20 m).
    #[arg(long, value_delimiter = ',', default_values_t = [1_000, 10_000, 100_000])]
    pub cells: Vec<usize>,
    /// Fleet sizes.
    #[arg(long, value_delimiter = ',', default_values_t = [4, 16])]
    pub uavs: Vec<usize>,
    /// Only these methods (default: all).
    #[arg(long, value_enum, value_delimiter = ',')]
    pub methods: Option<Vec<Method>>,
    /// Tour optimisation of the scale rows (as `hexfleet plan --tours`).
    #[arg(long, value_enum, default_value_t = Tours::Best)]
    pub tours: Tours,
    /// Numbers of no-fly zones of the polygon-area rows (about 100k cells,
    /// 16 UAVs, balanced, 10 m margin); `--zones` alone skips them and the
    /// rows of fields with a zone beside the sink.
    #[arg(long, value_delimiter = ',', num_args = 0.., default_values_t = [0, 1, 4, 20, 64])]
    pub zones: Vec<usize>,
    /// Cells of the polygon-area rows (approximately).
    #[arg(long, default_value_t = 100_000)]
    pub polygon_cells: usize,
    /// Also write each polygon-area row's field and zones as GeoJSON into
    /// this folder (`field.geojson`, `no-fly-N.geojson`), to time
    /// `hexfleet plan --area-file … --no-fly …` on them, and the plans of
    /// the fields with a zone beside the sink (`zone-NAME-UAVS.json`).
    #[arg(long, value_name = "DIR")]
    pub save_areas: Option<std::path::PathBuf>,
    /// Endurances (s) of the fleet rows (about --fleet-cells cells, 16
    /// UAVs, 120 s turnaround, 20 % reserve); `--endurances` alone skips them.
    #[arg(long, value_delimiter = ',', num_args = 0.., default_values_t = [2400.0])]
    pub endurances: Vec<f64>,
    /// Cells of the fleet rows (approximately; square areas at r = 20 m).
    #[arg(long, default_value_t = 100_000)]
    pub fleet_cells: usize,
    /// Print one JSON object per row (every table) instead of the tables.
    #[arg(long)]
    pub json: bool,
    /// Only the goal rows: whole plans of about 1,000,000 cells (each
    /// method) and 100,000 (balanced, median of 5) against their budgets,
    /// with their longest tour and total distance.
    #[arg(long)]
    pub goals: bool,
    /// Runs of each goal row (default: 1 at 1M cells, 5 at 100k).
    #[arg(long, requires = "goals")]
    pub runs: Option<usize>,
    /// Only the terrain goal row (the last of --goals): 100,000 cells over
    /// a 5,000 × 5,000-sample elevation model.
    #[arg(long, conflicts_with = "goals")]
    pub terrain: bool,
    /// Only the re-plan goal row: about 100,000 cells, 16 UAVs, one lost
    /// at half time, re-planned (balanced).
    #[arg(long, conflicts_with_all = ["goals", "terrain"])]
    pub replan: bool,
    /// Point counts of the points rows (random points in a square, 16 UAVs,
    /// balanced, from its centre); `--points` alone skips them.
    #[arg(long, value_delimiter = ',', num_args = 0.., default_values_t = [10_000])]
    pub points: Vec<usize>,
    /// Wind speeds (m/s, from 270°) for the wind rows: the fleet rows'
    /// balanced plan of a uniform fleet at each endurance, planned in that
    /// wind, against the same plan without wind (`--winds` alone skips them).
    #[arg(long, value_delimiter = ',', num_args = 0.., default_values_t = [8.0])]
    pub winds: Vec<f64>,
    /// Skip the stepped runs that measure the longest single step (the
    /// `longest step` column), which plan each scale row twice more, one
    /// step at a time as the app's worker does (each step's time is the
    /// smaller of the two runs').
    #[arg(long)]
    pub no_steps: bool,
}

/// The longest single step of each phase of a run stepped as the app's
/// worker steps it ([`hexfleet_core::run::PlanRun`], one `step()` at a
/// time), and how many steps it took.
///
/// The run is stepped twice: a plan is the same step for step, so each
/// step's time is the smaller of its two runs' (a pause of the machine
/// under one step does not count as that step's work), and the longest of
/// those is reported. `first` is the first run's own longest step, page
/// faults of fresh memory and pauses included.
#[derive(Debug, Clone, Copy, Default)]
pub struct Steps {
    /// Assignment (including the switch to tours: reach fix and tour set-up).
    pub assign: Duration,
    /// Tour construction and optimisation (including the switch to sorties).
    pub tours: Duration,
    /// Sortie splitting (including the plan's assembly and metrics).
    pub sorties: Duration,
    /// Steps in all.
    pub count: usize,
    /// The first run's longest step, alone.
    pub first: Duration,
}

impl Steps {
    /// The longest step of the run.
    pub fn longest(&self) -> Duration {
        self.assign.max(self.tours).max(self.sorties)
    }
}

/// Plans `scenario` one step at a time, twice, and times every step
/// ([`Steps`]).
pub fn longest_steps(scenario: &Scenario) -> Result<Steps> {
    let first = timed_steps(scenario)?;
    let second = timed_steps(scenario)?;
    let mut steps = Steps { count: first.len(), ..Steps::default() };
    for (k, &(slot, took)) in first.iter().enumerate() {
        steps.first = steps.first.max(took);
        // The same plan takes the same steps; were they to differ, the
        // first run's time stands.
        let again = second.get(k).filter(|s| s.0 == slot).map_or(took, |s| s.1);
        let longest = match slot {
            0 => &mut steps.assign,
            1 => &mut steps.tours,
            _ => &mut steps.sorties,
        };
        *longest = (*longest).max(took.min(again));
    }
    Ok(steps)
}

/// Each step of a stepped run of `scenario`: its phase (0 assignment,
/// 1 tours, 2 sorties) and how long it took.
fn timed_steps(scenario: &Scenario) -> Result<Vec<(u8, Duration)>> {
    use hexfleet_core::run::{Phase, PlanRun};
    use hexfleet_core::step::StepMachine as _;
    let mut run = PlanRun::new(scenario)?;
    let mut steps = Vec::new();
    loop {
        let slot = match run.phase() {
            Phase::Assigning(_) | Phase::Preparing(..) => 0,
            Phase::Touring(..) => 1,
            Phase::Splitting(..) | Phase::Assembling(_) => 2,
            Phase::Done(_) => return Ok(steps),
        };
        let started = Instant::now();
        drop(run.step());
        steps.push((slot, started.elapsed()));
    }
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// The fleet rows' scenario: a square of about `cells` cells, 16 UAVs,
/// `method`, every UAV with `endurance_s`, or (`mixed`) half of them twice as
/// fast with 1.5 times the endurance.
pub fn fleet_scenario(cells: usize, endurance_s: f64, method: Method, mixed: bool) -> Scenario {
    use hexfleet_core::fleet::{Fleet, UavType};
    let side = (cells as f64 * CELL_AREA_M2).sqrt().round();
    let mut scenario = Scenario { uavs: 16, ..Scenario::paper(side, method) };
    let m = scenario.mission;
    scenario.fleet = Fleet { endurance_s: Some(endurance_s), ..Fleet::default() };
    if mixed {
        scenario.fleet.endurance_s = None;
        scenario.fleet.uavs = (0..16)
            .map(|k| {
                let fast = k % 2 == 0;
                UavType {
                    name: if fast { format!("fast {k}") } else { format!("slow {k}") },
                    speed_mps: if fast { 2.0 * m.speed_mps } else { m.speed_mps },
                    hover_s: m.hover_s,
                    max_wind_mps: None,
                    endurance_s: Some(if fast { 1.5 * endurance_s } else { endurance_s }),
                    climb_mps: m.climb_mps,
                    descent_mps: m.descent_mps,
                    base: None,
                    batteries: None,
                }
            })
            .collect();
    }
    scenario
}

/// Writes `polygons` (WGS84 rings) as a GeoJSON feature collection at `path`.
fn write_geojson(path: &std::path::Path, polygons: &[Vec<Vec<[f64; 2]>>]) -> Result<()> {
    let features: Vec<serde_json::Value> = polygons
        .iter()
        .map(|rings| {
            serde_json::json!({ "type": "Feature", "properties": {}, "geometry": { "type": "Polygon", "coordinates": rings } })
        })
        .collect();
    let text = serde_json::json!({ "type": "FeatureCollection", "features": features }).to_string();
    hexfleet_core::io::write_atomic(path, text.as_bytes())?;
    Ok(())
}

/// A concave field (a square with a notch cut from its north side) of about
/// `cells` cells at r = 20 m, with `zones` small no-fly quadrilaterals spread
/// over it, as a scenario in WGS84 around the default origin
/// ([`hexfleet_core::fields::notched_with_zones`]).
pub fn polygon_scenario(cells: usize, zones: usize) -> Result<Scenario> {
    let side = (cells as f64 * CELL_AREA_M2 / 0.9).sqrt();
    let area = hexfleet_core::fields::notched_with_zones(side, zones);
    let mut scenario = Scenario::polygon(area)?;
    scenario.uavs = 16;
    scenario.method = Method::Balanced;
    Ok(scenario)
}

/// Area of one paper-layout cell at r = 20 m: d × 1.5 r.
const CELL_AREA_M2: f64 = 34.641_016_151_377_55 * 30.0;

/// Runs `hexfleet bench`.
#[allow(clippy::too_many_lines)] // the scale table, then each table's rows in turn
pub fn run(args: &Args) -> Result<()> {
    if args.goals {
        return crate::targets::goal_rows(args.runs, args.json);
    }
    if args.terrain {
        return crate::terrain_goal::terrain_row(args.json);
    }
    if args.replan {
        return crate::replan_goal::replan_row(args.json);
    }
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{:>7} {:>4} {:<13} {:>7} {:>10} {:>10} {:>9} {:>8} {:>8} {:>6} {:>12}",
        "cells", "UAVs", "method", "area m", "assign", "tours", "peak MiB", "J(cell)", "J(dist)", "eff", "longest step"
    );
    if !args.json {
        out!("{out}");
    }
    for &cells in &args.cells {
        let side = (cells as f64 * CELL_AREA_M2).sqrt().round();
        for &uavs in &args.uavs {
            for method in Method::ALL {
                if args.methods.as_ref().is_some_and(|m| !m.contains(&method)) {
                    continue;
                }
                let scenario = Scenario {
                    length_m: side,
                    width_m: side,
                    radius_m: 20.0,
                    layout: Layout::Paper,
                    uavs,
                    sink: None,
                    bases: Vec::new(),
                    uavs_per_base: Vec::new(),
                    method,
                    tours: args.tours,
                    mission: hexfleet_core::mission::Mission::default(),
                    area: None,
                    fleet: hexfleet_core::fleet::Fleet::default(),
                    terrain: None,
                    camera: None,
                    pads: None,
                    points: None,
                };
                let measured = crate::memory::reset_peak();
                let (plan, t) = timed::plan(&scenario)?;
                let peak = if measured { crate::memory::peak_mib() } else { None };
                let steps = if args.no_steps { None } else { Some(longest_steps(&scenario)?) };
                let m = &plan.metrics;
                if args.json {
                    let row = serde_json::json!({
                        "table": "scale",
                        "cells": plan.cells.len(),
                        "uavs": uavs,
                        "method": method.name(),
                        "area_m": side,
                        "prepare_s": t.prepare.as_secs_f64(),
                        "assign_s": t.assign.as_secs_f64(),
                        "tours_s": t.tours.as_secs_f64(),
                        "sorties_s": t.sorties.as_secs_f64(),
                        "longest_step_ms": steps.map(|s| ms(s.longest())),
                        "longest_step_ms_by_phase": steps.map(|s| serde_json::json!({
                            "assign": ms(s.assign), "tours": ms(s.tours), "sorties": ms(s.sorties)
                        })),
                        "steps": steps.map(|s| s.count),
                        "longest_step_first_run_ms": steps.map(|s| ms(s.first)),
                        "peak_mib": peak,
                        "jain_cells": m.jain_cells,
                        "jain_distance": m.jain_distance,
                        "efficiency": m.efficiency,
                    });
                    outln!("{row}");
                    continue;
                }
                outln!(
                    "{:>7} {uavs:>4} {:<13} {side:>7} {:>10} {:>10} {:>9} {:>8.4} {:>8.4} {:>6.3} {:>12}",
                    plan.cells.len(),
                    method.name(),
                    human(t.assign),
                    human(t.tours),
                    peak.map_or_else(|| "n/a".to_string(), |p| format!("{p:.0}")),
                    m.jain_cells,
                    m.jain_distance,
                    m.efficiency,
                    steps.map_or_else(|| "-".to_string(), |s| human(s.longest()))
                );
            }
        }
    }
    polygon_rows(args)?;
    if !args.zones.is_empty() {
        crate::targets::zone_field_rows(args.json, args.save_areas.as_deref())?;
    }
    fleet_rows(args)?;
    wind_rows(args)?;
    points_rows(args)?;
    if args.json {
        return Ok(());
    }
    outln!(
        "\nTimes are wall clock of one run each (release builds give the real figures); peak MiB is the\nprocess's peak resident memory during that run (planning, metrics and the plan in memory).\nlongest step: the run stepped twice as the app's worker steps it, each step timed as the\nsmaller of its two runs (--json adds the first run's own longest step).\n/mix: a mixed fleet, every other UAV twice as fast with 1.5 times the endurance.\nwind: calm plan is the plan made without wind, its routes flown in the wind and cut anew into sorties that fit (overruns: its own sorties then over the usable endurance)."
    );
    Ok(())
}

/// The polygon-area rows of `hexfleet bench`.
fn polygon_rows(args: &Args) -> Result<()> {
    if !args.zones.is_empty() && !args.json {
        outln!(
            "\npolygon area, 16 UAVs, balanced\n{:>7} {:>6} {:>10} {:>10} {:>10} {:>10} {:>9} {:>8}",
            "cells",
            "zones",
            "prepare",
            "assign",
            "tours",
            "total",
            "peak MiB",
            "J(dist)"
        );
    }
    for &zones in &args.zones {
        let scenario = polygon_scenario(args.polygon_cells, zones)?;
        if let (Some(dir), Some(area)) = (&args.save_areas, &scenario.area) {
            std::fs::create_dir_all(dir)?;
            write_geojson(&dir.join("field.geojson"), &area.boundary)?;
            write_geojson(&dir.join(format!("no-fly-{zones}.geojson")), &area.no_fly)?;
        }
        let measured = crate::memory::reset_peak();
        let (plan, t) = timed::plan(&scenario)?;
        let peak = if measured { crate::memory::peak_mib() } else { None };
        if args.json {
            let row = serde_json::json!({
                "table": "polygon",
                "cells": plan.cells.len(),
                "uavs": 16,
                "method": "balanced",
                "zones": zones,
                "prepare_s": t.prepare.as_secs_f64(),
                "assign_s": t.assign.as_secs_f64(),
                "tours_s": t.tours.as_secs_f64(),
                "peak_mib": peak,
                "jain_distance": plan.metrics.jain_distance,
            });
            outln!("{row}");
            continue;
        }
        outln!(
            "{:>7} {zones:>6} {:>10} {:>10} {:>10} {:>10} {:>9} {:>8.4}",
            plan.cells.len(),
            human(t.prepare),
            human(t.assign),
            human(t.tours),
            human(t.prepare + t.assign + t.tours),
            peak.map_or_else(|| "n/a".to_string(), |p| format!("{p:.0}")),
            plan.metrics.jain_distance
        );
    }
    Ok(())
}

/// The scenario of a points row: `count` random points in a square of
/// 50 m² a point, 16 UAVs, balanced, one base at the square's centre.
pub fn points_scenario(count: usize) -> Scenario {
    let side = (count as f64 * 50.0 * 50.0).sqrt().round();
    let points = hexfleet_core::fields::random_points(count, side, 2026);
    let base = hexfleet_core::base::BaseSpec {
        name: hexfleet_core::base::default_name(0),
        at: hexfleet_core::base::Place::Local { x_m: side / 2.0, y_m: side / 2.0 },
        pads: None,
    };
    Scenario {
        length_m: side,
        width_m: side,
        uavs: 16,
        bases: vec![base],
        points: Some(points),
        ..Scenario::paper(side, Method::Balanced)
    }
}

/// The points rows of `hexfleet bench`.
fn points_rows(args: &Args) -> Result<()> {
    if !args.points.is_empty() && !args.json {
        outln!(
            "\npoints, 16 UAVs, balanced (random points, 50 m apart on average)\n{:>7} {:>10} {:>10} {:>10} {:>10} {:>9} {:>10} {:>10} {:>6}",
            "points",
            "prepare",
            "assign",
            "tours",
            "total",
            "peak MiB",
            "longest m",
            "bound m",
            "gap"
        );
    }
    for &count in &args.points {
        let scenario = points_scenario(count);
        let measured = crate::memory::reset_peak();
        let (plan, t) = timed::plan(&scenario)?;
        let peak = if measured { crate::memory::peak_mib() } else { None };
        let m = &plan.metrics;
        let gap = 100.0 * (m.max_distance_m / m.longest_lower_bound_m.max(1e-9) - 1.0);
        if args.json {
            let row = serde_json::json!({
                "table": "points",
                "points": plan.cells.len(),
                "uavs": 16,
                "method": "balanced",
                "prepare_s": t.prepare.as_secs_f64(),
                "assign_s": t.assign.as_secs_f64(),
                "tours_s": t.tours.as_secs_f64(),
                "peak_mib": peak,
                "longest_m": m.max_distance_m,
                "longest_lower_bound_m": m.longest_lower_bound_m,
            });
            outln!("{row}");
            continue;
        }
        outln!(
            "{:>7} {:>10} {:>10} {:>10} {:>10} {:>9} {:>10.0} {:>10.0} {:>5.1}%",
            plan.cells.len(),
            human(t.prepare),
            human(t.assign),
            human(t.tours),
            human(t.prepare + t.assign + t.tours + t.sorties),
            peak.map_or_else(|| "n/a".to_string(), |p| format!("{p:.0}")),
            m.max_distance_m,
            m.longest_lower_bound_m,
            gap
        );
    }
    Ok(())
}

/// `plan`'s routes flown by `uavs` (in whatever air they fly): the
/// makespan with each UAV's cells, in the plan's flying order, cut anew
/// into the sorties that fit its battery there (the optimal split), and
/// how many of the plan's own sorties would overrun the usable endurance.
pub fn makespan_flown_by(plan: &hexfleet_core::Plan, uavs: &[hexfleet_core::fleet::Uav]) -> Result<(f64, usize)> {
    use hexfleet_core::sortie;
    let grid = plan.scenario.prepare()?.grid;
    let turnaround_s = plan.scenario.fleet.turnaround_s;
    let mut makespan = 0.0_f64;
    let mut over = 0;
    for (list, uav) in plan.sorties.iter().zip(uavs) {
        let Some(&home) = list.first().and_then(|s| s.first()) else { continue };
        over +=
            list.iter().filter(|s| !hexfleet_core::fleet::fits(uav.sortie_time_s(&grid, s, 0.0), uav.usable_s)).count();
        let order: Vec<u32> = list.iter().flat_map(|s| s[1..].iter().copied()).collect();
        let sorties = sortie::split(&grid, home, &order, uav, turnaround_s)
            .map_err(|cell| anyhow::anyhow!("cell {cell} is out of reach in the wind"))?;
        makespan = makespan.max(sortie::mission_time_s(&grid, &sorties, uav, turnaround_s));
    }
    Ok((makespan, over))
}

/// The airspeed of the wind rows' UAVs, m/s (an 8 m/s wind is at the
/// limit of the default 10 m/s quadrotor: 2 m/s over the ground into it).
const WIND_AIRSPEED_MPS: f64 = 15.0;

/// The wind rows of `hexfleet bench`: per endurance and wind speed, the
/// balanced plan of 16 uniform UAVs planned in the wind and without it.
fn wind_rows(args: &Args) -> Result<()> {
    if args.winds.is_empty() || args.endurances.is_empty() {
        return Ok(());
    }
    if !args.json {
        outln!(
            "\nwind from 270°, 16 UAVs of {WIND_AIRSPEED_MPS} m/s airspeed, balanced, 120 s turnaround, 20 % reserve\n{:>7} {:>6} {:>5} {:>10} {:>10} {:>6} {:>9} {:>9} {:>9} {:>9}",
            "cells",
            "endur.",
            "wind",
            "total",
            "calm total",
            "×calm",
            "makespan",
            "bound",
            "calm plan",
            "overruns"
        );
    }
    for &endurance in &args.endurances {
        let mut calm = fleet_scenario(args.fleet_cells, endurance, Method::Balanced, false);
        calm.mission.speed_mps = WIND_AIRSPEED_MPS;
        let (calm_plan, calm_t) = timed::plan(&calm)?;
        let calm_total = calm_t.prepare + calm_t.assign + calm_t.tours + calm_t.sorties;
        for &speed in &args.winds {
            let mut windy = calm.clone();
            windy.mission.wind = Some(hexfleet_core::wind::Wind::new(speed, 270.0));
            let (plan, t) = match timed::plan(&windy) {
                Ok(done) => done,
                Err(e) => {
                    // Too strong for the fleet: the row says why.
                    if args.json {
                        let row = serde_json::json!({ "table": "wind", "endurance_s": endurance, "wind_mps": speed, "error": e.to_string() });
                        outln!("{row}");
                    } else {
                        outln!("{:>7} {endurance:>6} {speed:>5} refused: {e}", calm_plan.cells.len());
                    }
                    continue;
                }
            };
            let total = t.prepare + t.assign + t.tours + t.sorties;
            let uavs = windy.fleet.resolve(windy.uavs, &windy.mission)?;
            // The calm plan flown in the wind: its makespan, and its sorties that overrun.
            let (calm_in_wind, overruns) = makespan_flown_by(&calm_plan, &uavs)?;
            let m = &plan.metrics;
            let ratio = total.as_secs_f64() / calm_total.as_secs_f64().max(1e-9);
            if args.json {
                let row = serde_json::json!({
                    "table": "wind",
                    "cells": plan.cells.len(),
                    "uavs": 16,
                    "endurance_s": endurance,
                    "wind_mps": speed,
                    "total_s": total.as_secs_f64(),
                    "calm_total_s": calm_total.as_secs_f64(),
                    "makespan_s": m.makespan_s,
                    "makespan_lower_bound_s": m.makespan_lower_bound_s,
                    "calm_plan_in_wind_makespan_s": calm_in_wind,
                    "calm_plan_overruns": overruns,
                });
                outln!("{row}");
                continue;
            }
            outln!(
                "{:>7} {endurance:>6} {speed:>5} {:>10} {:>10} {ratio:>6.2} {:>9} {:>9} {:>9} {overruns:>9}",
                plan.cells.len(),
                human(total),
                human(calm_total),
                hexfleet_core::metrics::clock(m.makespan_s),
                hexfleet_core::metrics::clock(m.makespan_lower_bound_s),
                hexfleet_core::metrics::clock(calm_in_wind),
            );
        }
    }
    Ok(())
}

/// The fleet rows of `hexfleet bench`.
fn fleet_rows(args: &Args) -> Result<()> {
    if !args.endurances.is_empty() && !args.json {
        outln!(
            "\nfleets, 16 UAVs, 120 s turnaround, 20 % reserve\n{:>7} {:>6} {:<12} {:>10} {:>10} {:>10} {:>10} {:>9} {:>7} {:>9} {:>9} {:>6} {:>7}",
            "cells",
            "endur.",
            "method",
            "assign",
            "tours",
            "sorties",
            "total",
            "peak MiB",
            "sorties",
            "makespan",
            "bound",
            "ratio",
            "J(time)"
        );
    }
    for &endurance in &args.endurances {
        for (method, mixed) in
            [(Method::Cluster, false), (Method::Balanced, false), (Method::Cluster, true), (Method::Balanced, true)]
        {
            let scenario = fleet_scenario(args.fleet_cells, endurance, method, mixed);
            let measured = crate::memory::reset_peak();
            let (plan, t) = timed::plan(&scenario)?;
            let peak = if measured { crate::memory::peak_mib() } else { None };
            let m = &plan.metrics;
            if args.json {
                let row = serde_json::json!({
                    "table": "fleet",
                    "cells": plan.cells.len(),
                    "uavs": 16,
                    "method": format!("{}{}", method.name(), if mixed { "/mix" } else { "" }),
                    "endurance_s": endurance,
                    "assign_s": t.assign.as_secs_f64(),
                    "tours_s": t.tours.as_secs_f64(),
                    "sorties_s": t.sorties.as_secs_f64(),
                    "peak_mib": peak,
                    "sorties": m.sorties,
                    "makespan_s": m.makespan_s,
                    "makespan_lower_bound_s": m.makespan_lower_bound_s,
                    "jain_mission_time": m.jain_mission_time,
                });
                outln!("{row}");
                continue;
            }
            outln!(
                "{:>7} {endurance:>6} {:<12} {:>10} {:>10} {:>10} {:>10} {:>9} {:>7} {:>9} {:>9} {:>6.3} {:>7.4}",
                plan.cells.len(),
                format!("{}{}", method.name(), if mixed { "/mix" } else { "" }),
                human(t.assign),
                human(t.tours),
                human(t.sorties),
                human(t.prepare + t.assign + t.tours + t.sorties),
                peak.map_or_else(|| "n/a".to_string(), |p| format!("{p:.0}")),
                m.sorties,
                hexfleet_core::metrics::clock(m.makespan_s),
                hexfleet_core::metrics::clock(m.makespan_lower_bound_s),
                m.makespan_s / m.makespan_lower_bound_s.max(1e-9),
                m.jain_mission_time
            );
        }
    }
    Ok(())
}
