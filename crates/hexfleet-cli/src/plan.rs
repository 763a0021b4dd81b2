//! `hexfleet plan`: plans one scenario; prints the per-UAV table and fleet
//! metrics (or the plan as JSON) and can save the plan file.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use hexfleet_core::area::points::read_points;
use hexfleet_core::area::{AreaSpec, file};
use hexfleet_core::base::{BaseSpec, Pads, Place, default_name, parse_base};
use hexfleet_core::fleet::{Batteries, Fleet, parse_fleet};
use hexfleet_core::geo::{GeoFrame, LatLon};
use hexfleet_core::io::write_atomic;
use hexfleet_core::metrics::clock;
use hexfleet_core::mission::{Firmware, Mission};
use hexfleet_core::wind::Wind;
use hexfleet_core::{Layout, Method, Plan, PlanError, Scenario, Tours};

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
    /// Number of UAVs [default: 4, or the length of --fleet's list].
    #[arg(long)]
    pub uavs: Option<usize>,
    /// Sink: a cell id, or `LAT,LON` (the cell containing that point);
    /// default: the cell nearest to the centre of the area's bounding box.
    #[arg(long, value_parser = parse_sink, allow_hyphen_values = true, conflicts_with_all = ["base", "bases"])]
    pub sink: Option<Sink>,
    /// A base (launch site), repeatable: `CELL[@NAME]`, `LAT,LON[@NAME]` or
    /// `xy:X,Y[@NAME]` (local metres), inside the area (it occupies its
    /// cell) or outside it [default: one base, at --sink].
    #[arg(long, value_name = "PLACE[@NAME]", allow_hyphen_values = true)]
    pub base: Vec<String>,
    /// Bases from a GeoJSON or KML file of points, each with a `name`
    /// (after any --base).
    #[arg(long, value_name = "FILE")]
    pub bases: Option<PathBuf>,
    /// UAVs of a uniform fleet per base, in the bases' order, e.g. 4,4,8
    /// [default: as evenly as possible, the first bases one more].
    #[arg(long, value_name = "N,N,...", value_delimiter = ',')]
    pub uavs_per_base: Vec<usize>,
    /// Landing pads at every base: `COUNT` or `COUNT:INTERVAL_S` (`1:30`:
    /// one pad, a take-off or landing on it at most every 30 s; a count
    /// alone: 30 s) [default: unlimited].
    #[arg(long, value_name = "N[:S]")]
    pub pads: Option<String>,
    /// A polygon area instead of --area: GeoJSON (a polygon or multipolygon,
    /// bare or in features) or KML (polygons with inner boundaries); holes
    /// are no-fly zones. The local frame's origin defaults to the
    /// south-west corner of its bounding box.
    #[arg(long, value_name = "FILE")]
    pub area_file: Option<PathBuf>,
    /// Points of interest to visit instead of an area's cells: GeoJSON
    /// (`Point` and `MultiPoint` features, optional `name` and `hover_s`
    /// properties), KML (Placemarks with a Point) or CSV (`lat,lon` or
    /// `x_m,y_m` columns, optionally `name` and `hover_s`). Geographic
    /// points put the local origin at the south-west of their bounding box
    /// (of --area-file's, given one: the points must then lie in it, and
    /// the legs fly around its no-fly zones).
    #[arg(long, value_name = "FILE", conflicts_with_all = ["sink"])]
    pub points: Option<PathBuf>,
    /// A GeoJSON or KML file whose every polygon is a no-fly zone
    /// (repeatable; needs --area-file).
    #[arg(long, value_name = "FILE")]
    pub no_fly: Vec<PathBuf>,
    /// Clearance kept around every no-fly zone, metres.
    #[arg(long, value_name = "M", default_value_t = 0.0)]
    pub no_fly_margin: f64,
    /// Cell assignment method.
    #[arg(long, value_enum, default_value_t = Method::Cluster)]
    pub method: Method,
    /// Tessellation layout.
    #[arg(long, value_enum, default_value_t = Layout::Paper)]
    pub layout: Layout,
    /// Tour optimisation: `best` (2-opt + Or-opt + iterated local search,
    /// every method) or `paper` (the paper's plain 2-opt; the balanced
    /// method keeps its 2-opt + Or-opt).
    #[arg(long, value_enum, default_value_t = Tours::Best)]
    pub tours: Tours,
    /// Write the plan as JSON to this file (atomically).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Print the plan as JSON to stdout instead of the tables.
    #[arg(long)]
    pub json: bool,
    /// Geo-reference and flight parameters.
    #[command(flatten)]
    pub mission: MissionArgs,
    /// Fleet: endurance, battery swaps, mixed UAV types.
    #[command(flatten)]
    pub fleet: FleetArgs,
    #[allow(missing_docs)]
    #[command(flatten)]
    pub terrain: crate::terrain::TerrainArgs,
    #[allow(missing_docs)]
    #[command(flatten)]
    pub camera: crate::camera::CameraArgs,
}

/// Fleet arguments of `hexfleet plan`.
#[derive(Debug, clap::Args)]
pub struct FleetArgs {
    /// Endurance of every UAV: seconds of flight per battery, hover
    /// included. Each UAV then flies sorties from the sink, each within
    /// (1 − reserve) × endurance [default: unlimited, one sortie].
    #[arg(long, value_name = "S", conflicts_with = "fleet")]
    pub endurance: Option<f64>,
    /// Time at the sink between two sorties of a UAV (battery swap), seconds.
    #[arg(long, value_name = "S", default_value_t = Fleet::default().turnaround_s)]
    pub turnaround: f64,
    /// Fraction of the endurance kept unused.
    #[arg(long, value_name = "F", default_value_t = Fleet::default().reserve)]
    pub reserve: f64,
    /// A fleet file: a JSON list of objects with a name, a speed in m/s, a
    /// hover time and an endurance in s, one per UAV (see docs/fleets.md);
    /// --speed and --hover then do not apply.
    #[arg(long, value_name = "FILE.json")]
    pub fleet: Option<PathBuf>,
    /// Fly only the UAVs the mission needs (balanced method, uniform fleet):
    /// plans every fleet size that could match the shortest mission time
    /// and keeps the one with the shortest mission time, then the shortest
    /// total distance; the other UAVs stay at the base.
    #[arg(long)]
    pub only_needed: bool,
    /// Batteries of every UAV: `COUNT` or `COUNT:CHARGE_S` (`3:1800`: three
    /// batteries, 30 min to charge one); a swap waits for a charged one
    /// [default: a charged battery is always at hand]. A fleet file gives
    /// each UAV's `batteries` instead.
    #[arg(long, value_name = "N[:S]", conflicts_with = "fleet")]
    pub batteries: Option<String>,
    /// The strongest wind, gusts included, every UAV may fly in, m/s (a
    /// fleet file gives each UAV's `max_wind_mps` instead) [default: no
    /// limit but --min-ground-speed].
    #[arg(long, value_name = "M/S", conflicts_with = "fleet")]
    pub max_wind: Option<f64>,
}

/// Largest fleet file read, bytes.
const MAX_FLEET_FILE_BYTES: u64 = 1 << 20;

impl FleetArgs {
    /// The fleet these arguments describe (reading the fleet file).
    pub fn fleet(&self) -> Result<Fleet> {
        let uavs = match &self.fleet {
            None => Vec::new(),
            Some(path) => {
                let name = path.display();
                let size = std::fs::metadata(path).with_context(|| format!("--fleet: cannot read {name}"))?.len();
                if size > MAX_FLEET_FILE_BYTES {
                    bail!("--fleet: {name}: {size} bytes, more than the limit of {MAX_FLEET_FILE_BYTES} bytes");
                }
                let text = std::fs::read_to_string(path)
                    .with_context(|| format!("--fleet: cannot read {name} as UTF-8 text"))?;
                parse_fleet(&text).map_err(|e| anyhow::anyhow!("--fleet: {name}: {e}"))?
            }
        };
        let batteries = match &self.batteries {
            None => None,
            Some(text) => Some(Batteries::parse(text).map_err(|e| anyhow::anyhow!("--batteries: {e}"))?),
        };
        Ok(Fleet {
            uavs,
            endurance_s: self.endurance,
            turnaround_s: self.turnaround,
            reserve: self.reserve,
            only_needed: self.only_needed,
            batteries,
            max_wind_mps: self.max_wind,
        })
    }
}

/// Mission (geo-reference and flight) arguments of `hexfleet plan`.
#[derive(Debug, clap::Args)]
pub struct MissionArgs {
    /// Latitude of the local origin (the area's south-west corner), degrees
    /// [default: 48.8566, or the south-west of --area-file's bounding box].
    #[arg(long)]
    pub lat: Option<f64>,
    /// Longitude of the local origin, degrees [default: 2.3522, or as --lat].
    #[arg(long)]
    pub lon: Option<f64>,
    /// Rotation of the area, degrees clockwise from "x points east".
    #[arg(long, default_value_t = 0.0)]
    pub heading: f64,
    /// Flight altitude above the sink, metres (above the ground with
    /// --dem: see --agl).
    #[arg(long, default_value_t = Mission::default().altitude_m)]
    pub altitude: f64,
    /// Climb speed of a uniform fleet, metres per second.
    #[arg(long, value_name = "M/S", default_value_t = Mission::default().climb_mps)]
    pub climb: f64,
    /// Descent speed of a uniform fleet, metres per second.
    #[arg(long, value_name = "M/S", default_value_t = Mission::default().descent_mps)]
    pub descent: f64,
    /// Cruise speed, metres per second.
    #[arg(long, default_value_t = Mission::default().speed_mps)]
    pub speed: f64,
    /// Hover time over each cell, seconds.
    #[arg(long, default_value_t = Mission::default().hover_s)]
    pub hover: f64,
    /// Autopilot firmware.
    #[arg(long, value_enum, default_value_t = Firmware::Px4)]
    pub firmware: Firmware,
    /// A steady wind: its speed in m/s and the direction it blows from in
    /// degrees clockwise from true north (`8@270`: 8 m/s from the west).
    /// Every leg then flies at its ground speed; --speed is the airspeed.
    #[arg(long, value_name = "SPEED@FROM_DEG", value_parser = parse_wind)]
    pub wind: Option<Wind>,
    /// Gust factor of the wind (gusts reach speed × F), for the safety
    /// check only: the UAVs' max wind and --min-ground-speed.
    #[arg(long, value_name = "F", default_value_t = 1.0, requires = "wind")]
    pub gust: f64,
    /// The lowest ground speed a leg may have into the gusts, m/s; a UAV
    /// type that would fly slower is refused.
    #[arg(long, value_name = "M/S", default_value_t = hexfleet_core::wind::DEFAULT_MIN_GROUND_MPS, requires = "wind")]
    pub min_ground_speed: f64,
}

/// Parses `--wind SPEED@FROM_DEG`.
fn parse_wind(text: &str) -> std::result::Result<Wind, String> {
    Wind::parse(text).map_err(|e| e.to_string())
}

impl MissionArgs {
    /// The mission these arguments describe, its origin at `origin` unless
    /// --lat/--lon are given.
    pub fn mission(&self, origin: LatLon) -> Mission {
        Mission {
            origin_lat_deg: self.lat.unwrap_or(origin.lat_deg),
            origin_lon_deg: self.lon.unwrap_or(origin.lon_deg),
            heading_deg: self.heading,
            altitude_m: self.altitude,
            speed_mps: self.speed,
            climb_mps: self.climb,
            descent_mps: self.descent,
            hover_s: self.hover,
            firmware: self.firmware,
            wind: self.wind.map(|w| Wind { gust: self.gust, min_ground_mps: self.min_ground_speed, ..w }),
        }
    }
}

/// A sink given on the command line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Sink {
    /// A cell id.
    Cell(u32),
    /// The cell containing this point.
    At(LatLon),
}

/// Parses `46` (a cell id) or `48.857,2.352` (latitude, longitude).
fn parse_sink(text: &str) -> Result<Sink> {
    if let Some((lat, lon)) = text.split_once(',') {
        let lat_deg: f64 = lat.trim().parse().with_context(|| format!("latitude '{lat}' is not a number"))?;
        let lon_deg: f64 = lon.trim().parse().with_context(|| format!("longitude '{lon}' is not a number"))?;
        if !(-90.0..=90.0).contains(&lat_deg) || !(-180.0..=180.0).contains(&lon_deg) {
            bail!("LAT,LON out of range: latitude within ±90, longitude within ±180 (swapped?)");
        }
        return Ok(Sink::At(LatLon { lat_deg, lon_deg }));
    }
    let cell: u32 = text.trim().parse().with_context(|| format!("'{text}' is neither a cell id nor LAT,LON"))?;
    Ok(Sink::Cell(cell))
}

/// Reads a points file, naming the file in every error.
fn read_points_file(path: &Path) -> Result<hexfleet_core::points::file::PointsFile> {
    let name = path.display().to_string();
    let size = std::fs::metadata(path).with_context(|| format!("--points: cannot read {name}"))?.len();
    if size > file::MAX_FILE_BYTES as u64 {
        bail!("--points: {name}: {size} bytes, more than the limit of {} bytes", file::MAX_FILE_BYTES);
    }
    let bytes = std::fs::read(path).with_context(|| format!("--points: cannot read {name}"))?;
    hexfleet_core::points::file::read_points_file(&name, &bytes).map_err(|e| anyhow::anyhow!("--points: {e}"))
}

/// Reads the polygons of an area file, naming the file in every error.
fn read_polygons(path: &Path) -> Result<Vec<geo_types::Polygon<f64>>> {
    let name = path.display().to_string();
    let size = std::fs::metadata(path).with_context(|| format!("cannot read {name}"))?.len();
    if size > file::MAX_FILE_BYTES as u64 {
        bail!("{name}: {size} bytes, more than the limit of {} bytes", file::MAX_FILE_BYTES);
    }
    let bytes = std::fs::read(path).with_context(|| format!("cannot read {name}"))?;
    Ok(file::read_polygons(&name, &bytes)?)
}

impl Args {
    /// The scenario these arguments describe (reading the area files).
    pub fn scenario(&self) -> Result<Scenario> {
        let default = Mission::default();
        let fleet = self.fleet.fleet()?;
        let uavs = match (self.uavs, fleet.uavs.len()) {
            (None, 0) => 4,
            (None, n) => n,
            (Some(u), 0) => u,
            (Some(u), n) if u == n => u,
            (Some(u), n) => bail!("--uavs {u}: the --fleet file lists {n} UAVs"),
        };
        let mut scenario = Scenario {
            length_m: self.area.0,
            width_m: self.area.1,
            radius_m: self.radius,
            layout: self.layout,
            uavs,
            sink: None,
            bases: self.bases()?,
            uavs_per_base: self.uavs_per_base.clone(),
            method: self.method,
            tours: self.tours,
            mission: self.mission.mission(LatLon { lat_deg: default.origin_lat_deg, lon_deg: default.origin_lon_deg }),
            area: None,
            fleet,
            terrain: self.terrain.spec(),
            camera: self.camera.setting()?,
            pads: match &self.pads {
                None => None,
                Some(text) => Some(Pads::parse(text).map_err(|e| anyhow::anyhow!("--pads: {e}"))?),
            },
            points: None,
        };
        if let Some(agl) = self.terrain.agl {
            if !(agl.is_finite() && agl > 0.0) {
                bail!("--agl {agl}: the altitude above the ground must be above 0 m");
            }
            scenario.mission.altitude_m = agl;
        }
        scenario.apply_camera().map_err(|e| anyhow::anyhow!("{}: {e}", flag_for(&e)))?;
        if let Some(path) = &self.area_file {
            let boundary = read_polygons(path)?;
            let mut zones = Vec::new();
            for path in &self.no_fly {
                zones.extend(read_polygons(path)?);
            }
            let area = AreaSpec::from_polygons(&boundary, &zones, self.no_fly_margin);
            area.validate().map_err(|e| anyhow::anyhow!("--area-file/--no-fly: {e}"))?;
            scenario.mission =
                Mission { altitude_m: scenario.mission.altitude_m, ..self.mission.mission(area.south_west()) };
            scenario.area = Some(area);
            scenario.fit_extent().map_err(|e| anyhow::anyhow!("{}: {e}", flag_for(&e)))?;
        } else if !self.no_fly.is_empty() {
            bail!("--no-fly needs a polygon area (--area-file)");
        }
        if let Some(path) = &self.points {
            let file = read_points_file(path)?;
            if let (Some(corner), None) = (file.south_west(), &scenario.area) {
                scenario.mission = Mission { altitude_m: scenario.mission.altitude_m, ..self.mission.mission(corner) };
            }
            let points = file.to_local(&scenario.mission).map_err(|e| anyhow::anyhow!("--points: {e}"))?;
            if scenario.area.is_none() {
                let xs = points
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| (lo.min(p.x_m), hi.max(p.x_m)));
                let ys = points
                    .iter()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| (lo.min(p.y_m), hi.max(p.y_m)));
                scenario.length_m = xs.1 - xs.0;
                scenario.width_m = ys.1 - ys.0;
            }
            scenario.points = Some(points);
        }
        scenario.sink = match self.sink {
            None => None,
            Some(Sink::Cell(cell)) => Some(cell),
            Some(Sink::At(at)) => Some(sink_at(&scenario, at)?),
        };
        Ok(scenario)
    }
}

impl Args {
    /// The bases of --base and --bases, in that order (unnamed ones
    /// numbered by their place in the list).
    fn bases(&self) -> Result<Vec<BaseSpec>> {
        let mut bases = Vec::new();
        for text in &self.base {
            bases.push(parse_base(text, bases.len()).map_err(|e| anyhow::anyhow!("--base {text}: {e}"))?);
        }
        if let Some(path) = &self.bases {
            let name = path.display().to_string();
            let size = std::fs::metadata(path).with_context(|| format!("--bases: cannot read {name}"))?.len();
            if size > file::MAX_FILE_BYTES as u64 {
                bail!("--bases: {name}: {size} bytes, more than the limit of {} bytes", file::MAX_FILE_BYTES);
            }
            let bytes = std::fs::read(path).with_context(|| format!("--bases: cannot read {name}"))?;
            for point in read_points(&name, &bytes).map_err(|e| anyhow::anyhow!("--bases: {e}"))? {
                let spec = BaseSpec {
                    name: point.name.unwrap_or_else(|| default_name(bases.len())),
                    at: Place::LatLon { lat_deg: point.at.lat_deg, lon_deg: point.at.lon_deg },
                    pads: None,
                };
                spec.validate().map_err(|e| anyhow::anyhow!("--bases: {name}: {e}"))?;
                bases.push(spec);
            }
        }
        if !self.uavs_per_base.is_empty() && bases.is_empty() && self.uavs_per_base.len() != 1 {
            bail!("--uavs-per-base gives {} counts for one base", self.uavs_per_base.len());
        }
        Ok(bases)
    }
}

/// The cell of `scenario` whose hexagon contains `at`.
fn sink_at(scenario: &Scenario, at: LatLon) -> Result<u32> {
    let local = scenario.local_area().map_err(|e| anyhow::anyhow!("{}: {e}", flag_for(&e)))?;
    let grid = scenario.prepare_with(local.as_ref()).map_err(|e| anyhow::anyhow!("{}: {e}", flag_for(&e)))?.grid;
    let p = GeoFrame::new(&scenario.mission).to_local(at);
    if grid.area().is_some_and(|a| a.router().inside(p)) {
        bail!("--sink: {},{} lies in a no-fly zone", at.lat_deg, at.lon_deg);
    }
    grid.locate(p).with_context(|| format!("--sink: {},{} lies in no cell of the area", at.lat_deg, at.lon_deg))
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
    let scenario = args.scenario()?;
    // The model is read before planning: a bad file fails at once.
    let dem = if args.terrain.dem.is_empty() { None } else { Some(crate::terrain::read_dems(&args.terrain.dem)?) };
    // The altitude is --agl's where given.
    let flag = |e: &PlanError| match flag_for(e) {
        "--altitude" if args.terrain.agl.is_some() => "--agl",
        flag => flag,
    };
    let (mut plan, mut timings) = timed::plan(&scenario).map_err(|e| anyhow::anyhow!("{}: {e}", flag(&e)))?;
    if let Some(dem) = &dem {
        let started = std::time::Instant::now();
        plan = hexfleet_core::terrain::fly(&plan, dem).map_err(|e| anyhow::anyhow!("{}: {e}", flag(&e)))?;
        timings.terrain = started.elapsed();
    }
    let json = plan.to_json();
    if let Some(path) = &args.out {
        write_atomic(path, json.as_bytes()).with_context(|| format!("cannot write --out {}", path.display()))?;
    }
    if args.json {
        out!("{json}");
    } else {
        out!("{}", render(&plan, &timings));
        if let Some(path) = &args.out {
            outln!("plan written to {}", path.display());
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
        PlanError::InvalidValue { field: "endurance_s", .. } => "--endurance",
        PlanError::InvalidValue { field: "turnaround_s", .. } => "--turnaround",
        PlanError::InvalidValue { field: "reserve", .. } => "--reserve",
        PlanError::InvalidValue { field: "wind.speed_mps" | "wind.from_deg", .. } => "--wind",
        PlanError::InvalidValue { field: "wind.gust", .. } => "--gust",
        PlanError::InvalidValue { field: "wind.min_ground_mps", .. } => "--min-ground-speed",
        PlanError::InvalidValue { field: "max_wind_mps", .. } => "--max-wind",
        PlanError::Fleet(_) => "--fleet",
        PlanError::OutOfEndurance { .. } | PlanError::StartOutOfReach(_) => "--endurance/--fleet",
        PlanError::InvalidValue { .. } | PlanError::EmptyGrid { .. } => "--area",
        PlanError::TooManyCells { .. } | PlanError::EmptyArea { .. } => "--area/--radius",
        PlanError::Area(_) => "--area-file/--no-fly",
        PlanError::NoSuchSink { .. } | PlanError::SinkInNoFly(_) => "--sink",
        PlanError::InvalidUavCount { .. } => "--uavs/--uavs-per-base",
        PlanError::Base { .. } => "--base/--bases",
        PlanError::Terrain(_) => "--dem",
        PlanError::Camera(e) => crate::camera::flag_for(e),
        PlanError::Points(_) => "--points",
        PlanError::Wind(_) => "--wind/--fleet",
    }
}

/// The bases of a plan, one line each: where, its UAVs, their cells, distance and mission times.
fn base_table(plan: &Plan) -> String {
    use std::fmt::Write as _;
    let m = &plan.metrics;
    let width = plan.bases.iter().map(|b| b.name.chars().count()).max().unwrap_or(4).max(4);
    let mut out = String::new();
    let _ = writeln!(out);
    let _ = writeln!(
        out,
        "{:<width$} {:>22} {:>6} {:>6} {:>12} {:>9} {:>9}  missions (UAV: time)",
        "base", "at", "UAVs", "cells", "distance_m", "longest", "alone >="
    );
    for base in &plan.bases {
        let at = match base.cell {
            Some(cell) => format!("cell {cell}"),
            None => format!("outside ({:.0}, {:.0})", base.x_m, base.y_m),
        };
        let of = |f: &dyn Fn(&hexfleet_core::metrics::UavMetrics) -> f64| -> f64 {
            base.uavs.iter().filter_map(|&u| m.per_uav.get(u)).map(f).sum()
        };
        let cells: usize = base.uavs.iter().filter_map(|&u| m.per_uav.get(u)).map(|u| u.cells).sum();
        let longest = base.uavs.iter().filter_map(|&u| m.per_uav.get(u)).map(|u| u.mission_time_s).fold(0.0, f64::max);
        let missions: Vec<String> = base
            .uavs
            .iter()
            .filter_map(|&u| m.per_uav.get(u).map(|x| format!("{u}: {}", clock(x.mission_time_s))))
            .collect();
        let alone = m.per_base.iter().find(|b| b.name == base.name).map_or(0.0, |b| b.alone_lower_bound_s);
        let _ = writeln!(
            out,
            "{:<width$} {at:>22} {:>6} {cells:>6} {:>12.1} {:>9} {:>9}  {}",
            base.name,
            base.uavs.len(),
            of(&|u| u.distance_m),
            clock(longest),
            clock(alone),
            missions.join(", ")
        );
    }
    let _ = writeln!(out, "(alone >=: no plan flying the whole fleet from that base alone lands before it)");
    out
}

/// Most sorties the report lists one by one.
const LISTED_SORTIES: usize = 64;

/// The human-readable report of a plan.
#[allow(clippy::too_many_lines)] // one table after the other, in the order printed
pub fn render(plan: &Plan, timings: &Timings) -> String {
    use std::fmt::Write as _;
    let s = &plan.scenario;
    let m = &plan.metrics;
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{} {} m x {} m, r = {} m, {} layout, {}, {}, {}, method {}, tours {}",
        if s.points.is_some() {
            "points mission,".into()
        } else if s.area.is_some() {
            format!("polygon area ({} no-fly zones),", plan.area.as_ref().map_or(0, |a| a.no_fly_m.len()))
        } else {
            "area".into()
        },
        s.length_m.round(),
        s.width_m.round(),
        s.radius_m,
        s.layout.name(),
        if s.points.is_some() { format!("{} points", plan.cells.len()) } else { format!("{} cells", plan.cells.len()) },
        if plan.bases.len() > 1 {
            format!("{} bases", plan.bases.len())
        } else if s.points.is_some() {
            plan.bases.first().map_or_else(String::new, |b| format!("base at ({:.1}, {:.1}) m", b.x_m, b.y_m))
        } else {
            format!("sink {}", plan.sink)
        },
        if s.fleet.only_needed {
            format!("{} of {} UAVs fly (only those needed)", plan.starts.len(), s.uavs)
        } else {
            format!("{} UAVs", s.uavs)
        },
        s.method.name(),
        s.tours.name()
    );
    let _ = writeln!(out, "fleet: {}", fleet_line(s));
    let _ = writeln!(out);
    // Names only for a mixed fleet (a uniform one's are "UAV k").
    let named = !s.fleet.uavs.is_empty();
    let width = if named { m.per_uav.iter().map(|u| u.name.chars().count() + 1).max().unwrap_or(5).max(5) } else { 0 };
    let name_of = |name: &str| if named { format!("{name:<width$}") } else { String::new() };
    let windy = m.wind.is_some();
    // In a wind, each UAV's mission time in calm air too.
    let calm_of = |t: Option<f64>| if windy { format!(" {:>9}", clock(t.unwrap_or(f64::NAN))) } else { String::new() };
    let _ = writeln!(
        out,
        "{:>4} {}{:>6} {:>6} {:>12} {:>7} {:>7} {:>9} {:>9} {:>9}{}",
        "UAV",
        name_of("name"),
        "start",
        "cells",
        "distance_m",
        "share",
        "sorties",
        "flight",
        "mission",
        "idle",
        if windy { format!(" {:>9}", "calm b2b") } else { String::new() }
    );
    for (uav, u) in m.per_uav.iter().enumerate() {
        let share = if m.total_distance_m > 0.0 { 100.0 * u.distance_m / m.total_distance_m } else { 0.0 };
        let _ = writeln!(
            out,
            "{uav:>4} {}{:>6} {:>6} {:>12.1} {share:>6.1}% {:>7} {:>9} {:>9} {:>9}{}",
            name_of(&u.name),
            if s.points.is_some() { "base".to_string() } else { plan.starts[uav].to_string() },
            u.cells,
            u.distance_m,
            u.sorties.len(),
            clock(u.flight_time_s),
            clock(u.mission_time_s),
            clock(u.idle_s),
            calm_of(u.calm_mission_time_s)
        );
    }
    if plan.bases.len() > 1 {
        out.push_str(&base_table(plan));
    }
    if let Some(points) = &s.points {
        out.push_str(&points_table(plan, points));
    }
    if s.fleet.has_endurance() {
        out.push_str(&sortie_table(plan));
    }
    let _ = writeln!(out);
    let _ = writeln!(out, "Jain (cells)        {:.4}", m.jain_cells);
    let _ = writeln!(out, "Jain (distance)     {:.4}", m.jain_distance);
    let _ = writeln!(out, "Jain (mission time) {:.4}", m.jain_mission_time);
    let _ = writeln!(out, "average distance    {:.1} m", m.average_distance_m);
    let _ = writeln!(
        out,
        "longest distance    {:.1} m (lower bound {:.1} m, gap {})",
        m.max_distance_m,
        m.longest_lower_bound_m,
        gap(m.max_distance_m, m.longest_lower_bound_m)
    );
    let _ = writeln!(out, "total distance      {:.1} m", m.total_distance_m);
    let bound_name = if s.points.is_some() { "spanning bound     " } else { "lattice lower bound" };
    let _ = writeln!(out, "{bound_name} {:.1} m (efficiency {:.3})", m.lower_bound_m, m.efficiency);
    let _ = writeln!(out, "sorties             {}", m.sorties);
    let _ = writeln!(
        out,
        "makespan            {} (last landing; lower bound {}, ratio {:.3})",
        clock(m.makespan_s),
        clock(m.makespan_lower_bound_s),
        if m.makespan_lower_bound_s > 0.0 { m.makespan_s / m.makespan_lower_bound_s } else { 1.0 }
    );
    let _ = writeln!(out, "idle at the sink    {} in all", clock(m.idle_s));
    out.push_str(&wind_lines(plan));
    out.push_str(&(crate::terrain::render(plan, timings.terrain) + &crate::camera::render(plan)));
    if m.reassigned > 0 {
        let _ = writeln!(out, "reassigned          {} cells their owner could not reach", m.reassigned);
    }
    let _ = writeln!(out, "rounds {}, switches {}", m.rounds, m.switches);
    let _ = writeln!(out, "assignment time     {}", human(timings.assign));
    let _ = writeln!(out, "tour time           {}", human(timings.tours));
    if s.fleet.has_endurance() {
        let _ = writeln!(out, "sortie time         {}", human(timings.sorties));
    }
    out
}

/// In a wind: the makespan in calm air and the slowest leg over the ground.
fn wind_lines(plan: &Plan) -> String {
    use std::fmt::Write as _;
    let (Some(w), Some(wind)) = (&plan.metrics.wind, &plan.scenario.mission.wind) else { return String::new() };
    let mut out = String::new();
    let gusts = if wind.gust > 1.0 { format!(", gusts {:.1} m/s", wind.gust_mps()) } else { String::new() };
    let _ = writeln!(
        out,
        "wind                {:.1} m/s from {:.0}°{gusts} (speeds are airspeeds)",
        wind.speed_mps, wind.from_deg
    );
    let more = if w.calm_makespan_s > 0.0 { 100.0 * (w.back_to_back_s / w.calm_makespan_s - 1.0) } else { 0.0 };
    let _ = writeln!(
        out,
        "makespan in calm    {} (the same sorties back to back without wind, {} in it: the wind adds {more:.1} %)",
        clock(w.calm_makespan_s),
        clock(w.back_to_back_s)
    );
    if let Some(leg) = &w.slowest {
        let name =
            |c: u32| plan.bases.iter().find(|b| b.id == c).map_or_else(|| format!("cell {c}"), |b| b.name.clone());
        let _ = writeln!(
            out,
            "slowest leg         {:.1} m/s over the ground, UAV {} sortie {}: {} → {} (track {:.0}°)",
            leg.ground_speed_mps,
            leg.uav,
            leg.sortie,
            name(leg.from),
            name(leg.to),
            leg.track_deg
        );
    }
    out
}

/// The sorties of a plan, one line each (takeoff and landing from the
/// mission's start, as scheduled), or their count when there are many.
fn sortie_table(plan: &Plan) -> String {
    use std::fmt::Write as _;
    let m = &plan.metrics;
    let mut out = String::new();
    let _ = writeln!(out);
    if m.sorties <= LISTED_SORTIES {
        let windy = m.wind.is_some();
        let _ = writeln!(
            out,
            "{:>4} {:>6} {:>6} {:>12} {:>9} {:>9} {:>9}{}",
            "UAV",
            "sortie",
            "cells",
            "distance_m",
            "flight",
            "takeoff",
            "landing",
            if windy { format!(" {:>9}", "calm") } else { String::new() }
        );
        for (uav, u) in m.per_uav.iter().enumerate() {
            for (k, sortie) in u.sorties.iter().enumerate() {
                let slot = plan.schedule.uavs.get(uav).and_then(|l| l.get(k));
                let (takeoff, landing) = slot.map_or((f64::NAN, f64::NAN), |s| (s.takeoff_s, s.landing_s));
                let _ = writeln!(
                    out,
                    "{uav:>4} {:>6} {:>6} {:>12.1} {:>9} {:>9} {:>9}{}",
                    k + 1,
                    sortie.cells,
                    sortie.distance_m,
                    clock(sortie.flight_time_s),
                    clock(takeoff),
                    clock(landing),
                    sortie.calm_flight_time_s.map(|t| format!(" {:>9}", clock(t))).unwrap_or_default()
                );
            }
        }
    } else {
        let _ = writeln!(out, "{} sorties in all (--json or --out lists each one)", m.sorties);
    }
    out
}

/// Most points the report lists per UAV.
const LISTED_POINTS: usize = 40;

/// Each UAV's points in flying order (their names, else their numbers from 1).
fn points_table(plan: &Plan, points: &[hexfleet_core::points::PointOfInterest]) -> String {
    use std::fmt::Write as _;
    let mut out = String::new();
    let _ = writeln!(out);
    let _ = writeln!(out, "points in flying order (names, or numbers from 1):");
    for (uav, tour) in plan.tours.iter().enumerate() {
        let names: Vec<String> = tour
            .iter()
            .skip(1)
            .filter_map(|&c| points.get(c as usize).map(|p| p.name.clone().unwrap_or_else(|| (c + 1).to_string())))
            .collect();
        let shown = names.iter().take(LISTED_POINTS).cloned().collect::<Vec<_>>().join(", ");
        let more = if names.len() > LISTED_POINTS {
            format!(", … ({} more)", names.len() - LISTED_POINTS)
        } else {
            String::new()
        };
        let _ = writeln!(out, "{uav:>4}: {shown}{more}");
    }
    out
}

/// One line about the fleet: uniform or mixed, speeds, endurance, swaps.
fn fleet_line(s: &Scenario) -> String {
    let f = &s.fleet;
    let endurance =
        |e: Option<f64>| e.map_or_else(|| "unlimited endurance".to_string(), |e| format!("{e} s endurance"));
    let mut line = if f.uavs.is_empty() {
        format!(
            "{} × {} m/s, {} s hover a cell, {}",
            s.uavs,
            s.mission.speed_mps,
            s.mission.hover_s,
            endurance(f.endurance_s)
        )
    } else {
        let kinds: Vec<String> = f
            .uavs
            .iter()
            .map(|u| format!("{} ({} m/s, {} s hover, {})", u.name, u.speed_mps, u.hover_s, endurance(u.endurance_s)))
            .collect();
        kinds.join("; ")
    };
    if f.has_endurance() {
        let _ = std::fmt::Write::write_fmt(
            &mut line,
            format_args!("; {} s turnaround, {:.0} % reserve", f.turnaround_s, f.reserve * 100.0),
        );
    }
    line
}

/// How far `value` lies above its lower bound `bound`, as a percentage.
fn gap(value: f64, bound: f64) -> String {
    if bound > 0.0 { format!("{:.1} %", 100.0 * (value / bound - 1.0)) } else { "-".into() }
}
