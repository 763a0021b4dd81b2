//! `hexfleet plan`: plans one scenario; prints the per-UAV table and fleet
//! metrics (or the plan as JSON) and can save the plan file.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use hexfleet_core::io::write_atomic;
use hexfleet_core::metrics::clock;
use hexfleet_core::mission::{Firmware, Mission};
use hexfleet_core::{Layout, Method, Plan, PlanError, Scenario};

use crate::timed::{self, Timings, human};

/// Arguments of `hexfleet plan`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Area in metres, length (x, east) by width (y, north), e.g. 300x300.
    #[arg(long, default_value = "300x300", value_parser = parse_area)]
    pub area: (f64, f64),
    /// Hexagon radius (sensing range) in metres.
    #[arg(long, default_value_t = 20.0)]
    pub radius: f64,
    /// Number of UAVs.
    #[arg(long, default_value_t = 4)]
    pub uavs: usize,
    /// Sink cell id (default: the cell nearest to the area's centre).
    #[arg(long)]
    pub sink: Option<u32>,
    /// Cell assignment method.
    #[arg(long, value_enum, default_value_t = Method::Cluster)]
    pub method: Method,
    /// Tessellation layout.
    #[arg(long, value_enum, default_value_t = Layout::Paper)]
    pub layout: Layout,
    /// Write the plan as JSON to this file (atomically).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the plan as JSON to stdout instead of the tables.
    #[arg(long)]
    pub json: bool,
    /// Geo-reference and flight parameters.
    #[command(flatten)]
    pub mission: MissionArgs,
}

/// Mission (geo-reference and flight) arguments of `hexfleet plan`.
#[derive(Debug, clap::Args)]
pub struct MissionArgs {
    /// Latitude of the area's south-west corner, degrees.
    #[arg(long, default_value_t = Mission::default().origin_lat_deg)]
    pub lat: f64,
    /// Longitude of the area's south-west corner, degrees.
    #[arg(long, default_value_t = Mission::default().origin_lon_deg)]
    pub lon: f64,
    /// Rotation of the area, degrees clockwise from "x points east".
    #[arg(long, default_value_t = 0.0)]
    pub heading: f64,
    /// Flight altitude above the sink, metres.
    #[arg(long, default_value_t = Mission::default().altitude_m)]
    pub altitude: f64,
    /// Cruise speed, metres per second.
    #[arg(long, default_value_t = Mission::default().speed_mps)]
    pub speed: f64,
    /// Hover time over each cell, seconds.
    #[arg(long, default_value_t = Mission::default().hover_s)]
    pub hover: f64,
    /// Autopilot firmware.
    #[arg(long, value_enum, default_value_t = Firmware::Px4)]
    pub firmware: Firmware,
}

impl MissionArgs {
    /// The mission these arguments describe.
    pub fn mission(&self) -> Mission {
        Mission {
            origin_lat_deg: self.lat,
            origin_lon_deg: self.lon,
            heading_deg: self.heading,
            altitude_m: self.altitude,
            speed_mps: self.speed,
            hover_s: self.hover,
            firmware: self.firmware,
        }
    }
}

impl Args {
    /// The scenario these arguments describe.
    pub fn scenario(&self) -> Scenario {
        Scenario {
            length_m: self.area.0,
            width_m: self.area.1,
            radius_m: self.radius,
            layout: self.layout,
            uavs: self.uavs,
            sink: self.sink,
            method: self.method,
            mission: self.mission.mission(),
        }
    }
}

/// Parses `300x300` (also `300X300`, `300*300`) into metres.
fn parse_area(text: &str) -> Result<(f64, f64)> {
    let Some((l, w)) = text.split_once(['x', 'X', '*']) else {
        bail!("expected LENGTHxWIDTH in metres, e.g. 300x300");
    };
    let length: f64 = l.trim().parse().with_context(|| format!("length '{l}' is not a number"))?;
    let width: f64 = w.trim().parse().with_context(|| format!("width '{w}' is not a number"))?;
    Ok((length, width))
}

/// Runs `hexfleet plan`.
pub fn run(args: &Args) -> Result<()> {
    let scenario = args.scenario();
    let (plan, timings) = timed::plan(&scenario).map_err(|e| anyhow::anyhow!("{}: {e}", flag_for(&e)))?;
    let json = plan.to_json();
    if let Some(path) = &args.out {
        write_atomic(path, json.as_bytes()).with_context(|| format!("cannot write --out {}", path.display()))?;
    }
    if args.json {
        print!("{json}");
    } else {
        print!("{}", render(&plan, &timings));
        if let Some(path) = &args.out {
            println!("plan written to {}", path.display());
        }
    }
    Ok(())
}

/// The command-line flag behind a core error.
fn flag_for(err: &PlanError) -> &'static str {
    match err {
        PlanError::InvalidValue { field: "radius_m", .. } => "--radius",
        PlanError::InvalidValue { field: "origin_lat_deg", .. } => "--lat",
        PlanError::InvalidValue { field: "origin_lon_deg", .. } => "--lon",
        PlanError::InvalidValue { field: "heading_deg", .. } => "--heading",
        PlanError::InvalidValue { field: "altitude_m", .. } => "--altitude",
        PlanError::InvalidValue { field: "speed_mps", .. } => "--speed",
        PlanError::InvalidValue { field: "hover_s", .. } => "--hover",
        PlanError::InvalidValue { .. } | PlanError::EmptyGrid { .. } => "--area",
        PlanError::TooManyCells { .. } => "--area/--radius",
        PlanError::NoSuchSink { .. } => "--sink",
        PlanError::InvalidUavCount { .. } => "--uavs",
    }
}

/// The human-readable report of a plan.
pub fn render(plan: &Plan, timings: &Timings) -> String {
    use std::fmt::Write as _;
    let s = &plan.scenario;
    let m = &plan.metrics;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "area {} m x {} m, r = {} m, {} layout, {} cells, sink {}, {} UAVs, {} formation",
        s.length_m,
        s.width_m,
        s.radius_m,
        s.layout.name(),
        plan.cells.len(),
        plan.sink,
        s.uavs,
        s.method.name()
    );
    let _ = writeln!(out);
    let _ = writeln!(
        out,
        "{:>4} {:>6} {:>6} {:>12} {:>7} {:>10}",
        "UAV", "start", "cells", "distance_m", "share", "flight"
    );
    for (uav, u) in m.per_uav.iter().enumerate() {
        let share = if m.total_distance_m > 0.0 { 100.0 * u.distance_m / m.total_distance_m } else { 0.0 };
        let _ = writeln!(
            out,
            "{uav:>4} {:>6} {:>6} {:>12.1} {share:>6.1}% {:>10}",
            plan.starts[uav],
            u.cells,
            u.distance_m,
            clock(u.flight_time_s)
        );
    }
    let _ = writeln!(out);
    let _ = writeln!(out, "Jain (cells)        {:.4}", m.jain_cells);
    let _ = writeln!(out, "Jain (distance)     {:.4}", m.jain_distance);
    let _ = writeln!(out, "average distance    {:.1} m", m.average_distance_m);
    let _ = writeln!(out, "longest tour        {:.1} m", m.max_distance_m);
    let _ = writeln!(out, "total distance      {:.1} m", m.total_distance_m);
    let _ = writeln!(out, "lattice lower bound {:.1} m (efficiency {:.3})", m.lower_bound_m, m.efficiency);
    let _ = writeln!(
        out,
        "mission time        {} (longest flight; {} m/s, {} s hover a cell)",
        clock(m.max_flight_time_s),
        s.mission.speed_mps,
        s.mission.hover_s
    );
    let _ = writeln!(out, "rounds {}, switches {}", m.rounds, m.switches);
    let _ = writeln!(out, "assignment time     {}", human(timings.assign));
    let _ = writeln!(out, "tour time           {}", human(timings.tours));
    out
}
