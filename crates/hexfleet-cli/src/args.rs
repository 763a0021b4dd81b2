//! Command-line arguments.

use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand, ValueEnum};
use hexfleet_core::export::Format;
use hexfleet_core::mission::{Firmware, Mission};
use hexfleet_core::{Layout, Method, Scenario};

/// Plans how a fleet of UAVs monitors an area cut into hexagonal cells.
#[derive(Debug, Parser)]
#[command(name = "hexfleet", version, about)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Plans one scenario and prints the per-UAV table and fleet metrics.
    Plan(PlanArgs),
    /// Reproduces the paper's evaluation (Figs. 5-8 and Table I).
    Paper(PaperArgs),
    /// Prints how the methods scale: time, peak memory and quality.
    Bench(BenchArgs),
    /// Writes a plan file as missions for ground control or GIS tools.
    Export(ExportArgs),
}

/// Arguments of `hexfleet export`.
#[derive(Debug, clap::Args)]
pub struct ExportArgs {
    /// The plan file (JSON, from `hexfleet plan --out` or the app).
    #[arg(long)]
    pub plan: PathBuf,
    /// Output format.
    #[arg(long, value_enum)]
    pub format: FormatArg,
    /// Folder for the files (created if missing).
    #[arg(long)]
    pub out: PathBuf,
}

/// Export formats on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FormatArg {
    /// QGroundControl .plan, one per UAV.
    Qgc,
    /// QGC WPL 110 waypoints, one per UAV.
    Wpl,
    /// KML: cells and tours.
    Kml,
    /// GeoJSON: cells and tours.
    Geojson,
    /// CSV of waypoints.
    Csv,
}

impl From<FormatArg> for Format {
    fn from(f: FormatArg) -> Format {
        match f {
            FormatArg::Qgc => Format::Qgc,
            FormatArg::Wpl => Format::Wpl,
            FormatArg::Kml => Format::Kml,
            FormatArg::Geojson => Format::GeoJson,
            FormatArg::Csv => Format::Csv,
        }
    }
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
    #[arg(long, value_enum, default_value_t = FirmwareArg::Px4)]
    pub firmware: FirmwareArg,
}

/// Firmwares on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FirmwareArg {
    /// PX4.
    Px4,
    /// ArduPilot.
    Ardupilot,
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
            firmware: match self.firmware {
                FirmwareArg::Px4 => Firmware::Px4,
                FirmwareArg::Ardupilot => Firmware::ArduPilot,
            },
        }
    }
}

/// Arguments of `hexfleet bench`.
#[derive(Debug, clap::Args)]
pub struct BenchArgs {
    /// Approximate cell counts (square areas at r = 20 m).
    #[arg(long, value_delimiter = ',', default_values_t = [1_000, 10_000, 100_000])]
    pub cells: Vec<usize>,
    /// Fleet sizes.
    #[arg(long, value_delimiter = ',', default_values_t = [4, 16])]
    pub uavs: Vec<usize>,
    /// Only these methods (default: all).
    #[arg(long, value_enum, value_delimiter = ',')]
    pub methods: Option<Vec<MethodArg>>,
}

/// Arguments of `hexfleet plan`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct PlanArgs {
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
    #[arg(long, value_enum, default_value_t = MethodArg::Cluster)]
    pub method: MethodArg,
    /// Tessellation layout.
    #[arg(long, value_enum, default_value_t = LayoutArg::Paper)]
    pub layout: LayoutArg,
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

/// Arguments of `hexfleet paper`.
#[derive(Debug, clap::Args)]
pub struct PaperArgs {
    /// Also write the table as CSV to this file.
    #[arg(long)]
    pub csv: Option<PathBuf>,
}

/// Assignment methods on the command line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    /// The paper's cluster formation.
    Cluster,
    /// The paper's coalition formation (hedonic game).
    Coalition,
    /// Regions balanced on tour distance (min-max), 2-opt + Or-opt tours.
    Balanced,
}

impl From<MethodArg> for Method {
    fn from(m: MethodArg) -> Method {
        match m {
            MethodArg::Cluster => Method::Cluster,
            MethodArg::Coalition => Method::Coalition,
            MethodArg::Balanced => Method::Balanced,
        }
    }
}

/// Layouts on the command line.
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum LayoutArg {
    /// The paper's layout (39…161 cells for 200…400 m squares).
    Paper,
    /// Full coverage of the rectangle.
    Cover,
}

impl From<LayoutArg> for Layout {
    fn from(l: LayoutArg) -> Layout {
        match l {
            LayoutArg::Paper => Layout::Paper,
            LayoutArg::Cover => Layout::Cover,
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

impl PlanArgs {
    /// The scenario these arguments describe.
    pub fn scenario(&self) -> Scenario {
        Scenario {
            length_m: self.area.0,
            width_m: self.area.1,
            radius_m: self.radius,
            layout: self.layout.into(),
            uavs: self.uavs,
            sink: self.sink,
            method: self.method.into(),
            mission: self.mission.mission(),
        }
    }
}

impl Cli {
    /// Runs the chosen command.
    pub fn run(self) -> Result<()> {
        match self.command {
            Command::Plan(args) => crate::report::plan(&args),
            Command::Paper(args) => crate::paper::run(&args),
            Command::Bench(args) => crate::bench::run(&args),
            Command::Export(args) => crate::export::run(&args),
        }
    }
}
