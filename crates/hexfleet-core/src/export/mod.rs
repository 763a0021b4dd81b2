//! Exports of a plan for ground-control software and GIS tools.
//!
//! Every format is built from [`Waypoints`]: each sortie of each UAV as
//! geo-referenced waypoints (take-off at the sink, one waypoint per cell in
//! flying order, back to the sink). Coordinates are written with 7 decimals
//! (about 1 cm).
//!
//! | format | files | content |
//! | --- | --- | --- |
//! | [`Format::Qgc`] | `uav-NN.plan` per UAV, or `uav-NN-sKK.plan` per sortie | QGroundControl mission (JSON) |
//! | [`Format::Wpl`] | `uav-NN.waypoints`, or `uav-NN-sKK.waypoints` | QGC WPL 110 text (Mission Planner) |
//! | [`Format::Kml`] | `plan.kml` | cells as coloured polygons, sorties as line strings |
//! | [`Format::GeoJson`] | `plan.geojson` | RFC 7946 features: cells and sorties |
//! | [`Format::Csv`] | `waypoints.csv` | one row per waypoint |
//!
//! When the fleet has an endurance, every mission file is one sortie (one
//! battery), named `uav-NN-sKK` with `KK` counting from 01; otherwise each
//! UAV flies one sortie, named `uav-NN`.

mod csv;
mod geojson;
mod kml;
mod qgc;
mod wpl;

use glam::DVec2;
use serde::{Deserialize, Serialize};

use crate::error::LoadError;
use crate::geo::{GeoFrame, LatLon};
use crate::grid::{CellId, Grid};
use crate::mission::Mission;
use crate::plan::Plan;

/// The export formats.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum Format {
    /// QGroundControl `.plan` (one file per UAV).
    Qgc,
    /// QGC WPL 110 waypoint text (one file per UAV).
    Wpl,
    /// KML for Google Earth and GIS tools.
    Kml,
    /// GeoJSON (RFC 7946).
    #[cfg_attr(feature = "clap", value(name = "geojson"))]
    GeoJson,
    /// CSV of every waypoint.
    Csv,
}

impl Format {
    /// Every format, in display order.
    pub const ALL: [Format; 5] = [Format::Qgc, Format::Wpl, Format::Kml, Format::GeoJson, Format::Csv];

    /// The format's name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Format::Qgc => "qgc",
            Format::Wpl => "wpl",
            Format::Kml => "kml",
            Format::GeoJson => "geojson",
            Format::Csv => "csv",
        }
    }

    /// A short description for menus.
    pub fn label(self) -> &'static str {
        match self {
            Format::Qgc => "QGroundControl .plan (per UAV)",
            Format::Wpl => "QGC WPL 110 waypoints (per UAV)",
            Format::Kml => "KML (cells and tours)",
            Format::GeoJson => "GeoJSON (cells and tours)",
            Format::Csv => "CSV of waypoints",
        }
    }
}

/// One exported file: its name (no folder) and contents.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ExportFile {
    /// File name, e.g. `uav-00.plan`.
    pub name: String,
    /// File contents (UTF-8 text).
    pub contents: String,
}

/// A point of a UAV's flight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Waypoint {
    /// The cell flown over (the sink at the ends).
    pub cell: CellId,
    /// Local position, metres.
    pub local_m: DVec2,
    /// WGS84 position.
    pub geo: LatLon,
    /// Estimated arrival time from take-off, seconds.
    pub eta_s: f64,
    /// A turn point around a no-fly zone on the way to `cell` (no hover).
    pub detour: bool,
}

/// One sortie of one UAV as waypoints: sink, its cells in flying order with
/// the turn points around no-fly zones between them, sink again (the flown
/// polyline).
#[derive(Debug, Clone, PartialEq)]
pub struct Flight {
    /// The UAV (0-based).
    pub uav: usize,
    /// The sortie (1-based, in flying order).
    pub sortie: usize,
    /// The UAV's cruise speed, m/s.
    pub speed_mps: f64,
    /// The UAV's hover time over each cell, s.
    pub hover_s: f64,
    /// The waypoints; `eta_s` counts from this sortie's take-off.
    pub waypoints: Vec<Waypoint>,
}

/// Every sortie's flight as waypoints, and what the formats need besides.
pub struct Waypoints<'a> {
    /// The plan.
    pub plan: &'a Plan,
    /// Its mission parameters.
    pub mission: Mission,
    /// Its grid.
    pub grid: Grid,
    /// Local → WGS84.
    pub frame: GeoFrame,
    /// Every sortie, UAV by UAV.
    pub flights: Vec<Flight>,
    /// Whether mission files are named per sortie (`uav-NN-sKK`): the fleet has an endurance.
    pub per_sortie: bool,
}

impl<'a> Waypoints<'a> {
    /// The bases to mark as points (name, position, UAVs): every base
    /// where there are several or one lies outside the area; none for one
    /// base at a cell (the paper's sink, marked as its cell).
    pub fn base_points(&self) -> Vec<(&'a str, crate::geo::LatLon, &'a [usize])> {
        let bases = &self.plan.bases;
        if bases.len() < 2 && bases.iter().all(|b| b.cell.is_some()) {
            return Vec::new();
        }
        bases.iter().map(|b| (b.name.as_str(), self.frame.to_wgs84(b.point()), b.uavs.as_slice())).collect()
    }

    /// Geo-references `plan`. The plan is checked first ([`Plan::check`]): a
    /// plan whose cells, owners or tours do not fit its scenario is refused
    /// with an error naming the field, never a panic.
    pub fn new(plan: &'a Plan) -> Result<Waypoints<'a>, ExportError> {
        plan.check()?;
        let mission = plan.scenario.mission;
        let flown = plan.flown()?;
        let grid = flown.prepare_with(plan.area.as_ref()).map_err(LoadError::from)?.grid;
        let grid = Grid::clone(&grid);
        let frame = GeoFrame::new(&mission);
        let uavs = flown.fleet.resolve(flown.uavs, &mission).map_err(LoadError::from)?;
        let mut flights = Vec::new();
        for (uav, (list, spec)) in plan.sorties.iter().zip(&uavs).enumerate() {
            for (k, sortie) in list.iter().enumerate() {
                let mut eta = 0.0;
                let mut flight: Vec<Waypoint> = Vec::with_capacity(sortie.len() + 1);
                let mut stops: Vec<CellId> = sortie.clone();
                stops.extend(sortie.first().copied());
                for (j, &cell) in stops.iter().enumerate() {
                    let bends = if j == 0 { Vec::new() } else { grid.leg_bends(stops[j - 1], cell) };
                    let points = bends.into_iter().map(|p| (p, true)).chain([(grid.point(cell), false)]);
                    for (p, detour) in points {
                        if let Some(q) = flight.last() {
                            // Arrival after hovering over the previous cell and flying from it.
                            let hovered = if flight.len() >= 2 && !q.detour { spec.hover_s } else { 0.0 };
                            eta += hovered + q.local_m.distance(p) / spec.speed_mps;
                        }
                        flight.push(Waypoint { cell, local_m: p, geo: frame.to_wgs84(p), eta_s: eta, detour });
                    }
                }
                flights.push(Flight {
                    uav,
                    sortie: k + 1,
                    speed_mps: spec.speed_mps,
                    hover_s: spec.hover_s,
                    waypoints: flight,
                });
            }
        }
        let per_sortie = plan.scenario.fleet.has_endurance();
        Ok(Waypoints { plan, mission, grid, frame, flights, per_sortie })
    }

    /// The file stem of a flight's mission: `uav-NN`, or `uav-NN-sKK` per sortie.
    pub fn stem(&self, flight: &Flight) -> String {
        if self.per_sortie { format!("{}-s{:02}", uav_name(flight.uav), flight.sortie) } else { uav_name(flight.uav) }
    }

    /// The no-fly zones (as flown around) as WGS84 rings, outer ring first.
    pub fn zone_rings(&self) -> Vec<Vec<Vec<LatLon>>> {
        let Some(area) = &self.plan.area else { return Vec::new() };
        let to = |&[x, y]: &[f64; 2]| self.frame.to_wgs84(DVec2::new(x, y));
        area.no_fly_m.iter().map(|rings| rings.iter().map(|r| r.iter().map(to).collect()).collect()).collect()
    }

    /// The hexagon of `cell` as a closed counter-clockwise ring of WGS84 points.
    pub fn cell_ring(&self, cell: CellId) -> Vec<LatLon> {
        let mut ring: Vec<LatLon> = self.grid.hexagon(cell).iter().map(|&p| self.frame.to_wgs84(p)).collect();
        ring.push(ring[0]);
        ring
    }
}

/// Rounds to 7 decimals (about 1 cm in latitude).
pub(crate) fn deg7(x: f64) -> f64 {
    (x * 1e7).round() / 1e7
}

/// `uav-NN` with at least two digits.
pub(crate) fn uav_name(uav: usize) -> String {
    format!("uav-{uav:02}")
}

/// Why a plan cannot be exported.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExportError {
    /// The plan does not fit its own scenario (an edited or unchecked plan).
    #[error("the plan cannot be exported: {0}")]
    InvalidPlan(#[from] LoadError),
}

/// Whether `name` is a file name that some export writes (`uav-NN.plan`,
/// `uav-NN-sKK.plan`, the same with `.waypoints`, `plan.kml`,
/// `plan.geojson`, `waypoints.csv`): the files an export folder may hold
/// and a new export may replace.
pub fn is_export_file_name(name: &str) -> bool {
    let number = |n: &str| n.len() >= 2 && n.bytes().all(|b| b.is_ascii_digit());
    let per_uav = |ext: &str| {
        name.strip_prefix("uav-").and_then(|rest| rest.strip_suffix(ext)).is_some_and(|n| match n.split_once("-s") {
            Some((uav, sortie)) => number(uav) && number(sortie),
            None => number(n),
        })
    };
    matches!(name, "plan.kml" | "plan.geojson" | "waypoints.csv") || per_uav(".plan") || per_uav(".waypoints")
}

/// Writes `plan` in `format`.
pub fn export(plan: &Plan, format: Format) -> Result<Vec<ExportFile>, ExportError> {
    let w = Waypoints::new(plan)?;
    Ok(match format {
        Format::Qgc => qgc::files(&w),
        Format::Wpl => wpl::files(&w),
        Format::Kml => vec![kml::file(&w)],
        Format::GeoJson => vec![geojson::file(&w)],
        Format::Csv => vec![csv::file(&w)],
    })
}
