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
//! | [`Format::Dji`] | `uav-NN.kmz`, or `uav-NN-sKK.kmz` | DJI WPML archive (DJI Pilot 2) |
//! | [`Format::Litchi`] | `uav-NN.csv`, or `uav-NN-sKK.csv` | Litchi mission CSV |
//!
//! When the fleet has an endurance, every mission file is one sortie (one
//! battery), named `uav-NN-sKK` with `KK` counting from 01; otherwise each
//! UAV flies one sortie, named `uav-NN`.
//!
//! **Waypoint caps.** Flight controllers and apps refuse or lag on long
//! missions; a sortie longer than its format's cap ([`Format::cap`]) is cut
//! into consecutive missions `…-p01`, `…-p02`, … whose waypoints, one after
//! the other, are the sortie's. The first part takes off, the last returns
//! home; the others end hovering at their last waypoint, where the next
//! part takes over. The caps: QGroundControl and WPL 2,000 mission items
//! for PX4 (the missions its dataman stores) and 700 for ArduPilot (what a
//! Pixhawk's FRAM holds, with a margin); DJI WPML 65,535 waypoints (the
//! range of `wpml:index`); Litchi 99 waypoints (DJI's waypoint-mission
//! limit, which Litchi's CSV import keeps).
//!
//! **Photos.** A plan made with a camera ([`crate::camera`]) takes one
//! photo at every cell's waypoint, at the lattice-aligned yaw and the
//! camera setting's gimbal pitch: QGroundControl and WPL files set the
//! gimbal once per mission (`MAV_CMD_DO_GIMBAL_MANAGER_PITCHYAW` for PX4,
//! `MAV_CMD_DO_MOUNT_CONTROL` for ArduPilot) and capture after each cell's
//! waypoint (`MAV_CMD_IMAGE_START_CAPTURE`, one image, for PX4;
//! for ArduPilot, which runs a waypoint's commands only as it flies on,
//! a 0 s waypoint, `MAV_CMD_CONDITION_YAW`, `MAV_CMD_DO_DIGICAM_CONTROL`
//! and a `MAV_CMD_NAV_LOITER_TIME` holding the hover at the same point); DJI
//! files rotate the gimbal, hover and take a photo at each cell; Litchi
//! rows tilt the camera, stay and take a photo.
//!
//! **Altitudes.** Without terrain every waypoint flies at the mission's
//! altitude above the base (the mission files' frame: relative to home).
//! A plan flown over an elevation model has each point's altitude and
//! terrain ([`crate::terrain::TerrainRecord`]), climb points included; its
//! mission files are written in an [`AltitudeFrame`]: above mean sea level
//! by default (`MAV_FRAME_GLOBAL`, the home position at its terrain
//! height), relative to home, or above the terrain for autopilots that
//! follow it themselves (`MAV_FRAME_GLOBAL_TERRAIN_ALT`). KML writes
//! `absolute` altitudes, GeoJSON 3-D positions, the CSV `terrain_m`,
//! `alt_amsl_m` and `alt_agl_m` columns. Heights are the elevation
//! model's: orthometric (EGM96 for SRTM), which is what MAVLink's and
//! KML's "above mean sea level" mean; GeoJSON's third coordinate is
//! strictly ellipsoidal, so its features say which datum they use.

pub mod archive;
mod csv;
mod dji;
mod geojson;
mod kml;
mod litchi;
mod mavlink;
mod qgc;
mod wpl;
mod xml;

pub use mavlink::{MavMission, MissionItem, missions};

use glam::DVec2;
use serde::{Deserialize, Serialize};

use crate::error::LoadError;
use crate::geo::{GeoFrame, LatLon};
use crate::grid::{CellId, Grid};
use crate::mission::{Firmware, Mission};
use crate::plan::Plan;
use crate::tour::Tour;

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
    /// DJI WPML `.kmz` (one file per UAV or sortie).
    Dji,
    /// Litchi mission CSV (one file per UAV or sortie).
    Litchi,
}

impl Format {
    /// Every format, in display order.
    pub const ALL: [Format; 7] =
        [Format::Qgc, Format::Wpl, Format::Dji, Format::Litchi, Format::Kml, Format::GeoJson, Format::Csv];

    /// The format's name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Format::Qgc => "qgc",
            Format::Wpl => "wpl",
            Format::Kml => "kml",
            Format::GeoJson => "geojson",
            Format::Csv => "csv",
            Format::Dji => "dji",
            Format::Litchi => "litchi",
        }
    }

    /// The most a mission file of this format holds for `firmware`:
    /// MAVLink mission items for QGroundControl and WPL, waypoints for DJI
    /// and Litchi (`None`: one file for the whole fleet, no cap).
    pub fn cap(self, firmware: Firmware) -> Option<usize> {
        match (self, firmware) {
            (Format::Qgc | Format::Wpl, Firmware::Px4) => Some(2000),
            (Format::Qgc | Format::Wpl, Firmware::ArduPilot) => Some(700),
            (Format::Dji, _) => Some(65_535),
            (Format::Litchi, _) => Some(99),
            (Format::Kml | Format::GeoJson | Format::Csv, _) => None,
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
            Format::Dji => "DJI WPML .kmz (per UAV)",
            Format::Litchi => "Litchi mission CSV (per UAV)",
        }
    }
}

/// How mission files give altitudes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum AltitudeFrame {
    /// Relative to the home (take-off) position: `MAV_FRAME_GLOBAL_RELATIVE_ALT` (3).
    Relative,
    /// Above mean sea level: `MAV_FRAME_GLOBAL` (0).
    Amsl,
    /// Above the terrain: `MAV_FRAME_GLOBAL_TERRAIN_ALT` (10).
    Terrain,
}

impl AltitudeFrame {
    /// The MAVLink `MAV_FRAME` value.
    pub fn mav_frame(self) -> u32 {
        match self {
            AltitudeFrame::Relative => 3,
            AltitudeFrame::Amsl => 0,
            AltitudeFrame::Terrain => 10,
        }
    }
}

/// One exported file: its name (no folder) and contents.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ExportFile {
    /// File name, e.g. `uav-00.plan`.
    pub name: String,
    /// File contents: UTF-8 text, or a zip archive for DJI's `.kmz`.
    pub contents: Vec<u8>,
}

impl ExportFile {
    /// A text file.
    pub fn text_file(name: String, text: String) -> ExportFile {
        ExportFile { name, contents: text.into_bytes() }
    }

    /// The contents as text (empty for a binary file).
    pub fn text(&self) -> &str {
        std::str::from_utf8(&self.contents).unwrap_or_default()
    }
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
    /// A turn point around a no-fly zone, or a climb point over the
    /// terrain, on the way to `cell` (no hover).
    pub detour: bool,
    /// A climb point (with terrain only).
    pub climb: bool,
    /// The terrain under it, metres (with terrain only).
    pub terrain_m: Option<f64>,
    /// Its altitude above mean sea level, metres (with terrain only).
    pub alt_amsl_m: Option<f64>,
    /// A photo is taken here (a cell's waypoint of a plan with a camera).
    pub photo: bool,
    /// How long the UAV hovers here, seconds: its hover, or the point's own
    /// (a points mission's `hover_s`); turn and climb points are flown through.
    pub hover_s: f64,
}

/// How every photo of a plan with a camera is taken.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shot {
    /// The UAV's heading at each photo, degrees clockwise from north, in `[-180, 180)`.
    pub yaw_deg: f64,
    /// The gimbal pitch, degrees (−90: nadir).
    pub pitch_deg: f64,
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
    /// The terrain at its base (home) above mean sea level, metres (with terrain only).
    pub home_amsl_m: Option<f64>,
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
    /// How mission files give altitudes.
    pub frame_alt: AltitudeFrame,
    /// How photos are taken (a plan with a camera only).
    pub shot: Option<Shot>,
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
    /// with an error naming the field, never a panic. Altitudes: above mean
    /// sea level over terrain, else relative to home.
    pub fn new(plan: &'a Plan) -> Result<Waypoints<'a>, ExportError> {
        let frame = if plan.terrain.is_some() { AltitudeFrame::Amsl } else { AltitudeFrame::Relative };
        Waypoints::in_frame(plan, frame)
    }

    /// Like [`Waypoints::new`], mission altitudes in `frame_alt` (above
    /// mean sea level or the terrain only for a plan flown over terrain).
    pub fn in_frame(plan: &'a Plan, frame_alt: AltitudeFrame) -> Result<Waypoints<'a>, ExportError> {
        Waypoints::build(plan, frame_alt, false)
    }

    /// Every sortie of `plan`, a re-planned plan's flown part included (for
    /// following the mission in time, [`crate::motion`]); altitudes as
    /// [`Waypoints::new`] gives them.
    pub fn every_sortie(plan: &'a Plan) -> Result<Waypoints<'a>, ExportError> {
        let frame = if plan.terrain.is_some() { AltitudeFrame::Amsl } else { AltitudeFrame::Relative };
        Waypoints::build(plan, frame, true)
    }

    /// The flights of the sorties to fly (`every`: of all sorties).
    fn build(plan: &'a Plan, frame_alt: AltitudeFrame, every: bool) -> Result<Waypoints<'a>, ExportError> {
        plan.check()?;
        if plan.terrain.is_none() && frame_alt != AltitudeFrame::Relative {
            return Err(ExportError::NoTerrain);
        }
        let mission = plan.scenario.mission;
        let flown = plan.flown()?;
        let grid = flown.prepare_with(plan.area.as_ref()).map_err(LoadError::from)?.grid;
        let grid = Grid::clone(&grid);
        let frame = GeoFrame::new(&mission);
        let uavs = flown.fleet.resolve(flown.uavs, &mission).map_err(LoadError::from)?;
        let mut flights = Vec::new();
        // A re-planned plan's files hold the resume missions only.
        let all = plan.sorties.iter().enumerate().flat_map(|(u, l)| l.iter().enumerate().map(move |(k, s)| (u, k, s)));
        let chosen: Vec<(usize, usize, &Tour)> = if every { all.collect() } else { plan.to_fly().collect() };
        for (uav, k, sortie) in chosen {
            let Some(spec) = uavs.get(uav) else { continue };
            {
                let points = match &plan.terrain {
                    Some(record) => terrain_points(&grid, record, uav, k),
                    None => level_points(&grid, sortie),
                };
                let mut eta = 0.0;
                let mut flight: Vec<Waypoint> = Vec::with_capacity(points.len());
                for mut wp in points {
                    wp.hover_s = if wp.detour { 0.0 } else { spec.hover_at_s(grid.own_hover_s(wp.cell)) };
                    if let Some(q) = flight.last() {
                        // Arrival after hovering over the previous cell and flying from it.
                        let hovered = if flight.len() >= 2 && !q.detour { q.hover_s } else { 0.0 };
                        let dz = wp.alt_amsl_m.zip(q.alt_amsl_m).map_or(0.0, |(b, a)| b - a);
                        let vertical = spec.vertical_s(dz.max(0.0), (-dz).max(0.0));
                        eta += hovered + spec.straight_s(q.local_m, wp.local_m) + vertical;
                    }
                    wp.geo = frame.to_wgs84(wp.local_m);
                    wp.eta_s = eta;
                    flight.push(wp);
                }
                let home_amsl_m = plan.terrain.as_ref().and_then(|r| {
                    let home = sortie.first().copied()?;
                    let b = plan.bases.iter().position(|b| b.id == home)?;
                    r.bases_m.get(b).copied()
                });
                flights.push(Flight {
                    uav,
                    sortie: k + 1,
                    speed_mps: spec.speed_mps,
                    hover_s: spec.hover_s,
                    waypoints: flight,
                    home_amsl_m,
                });
            }
        }
        // A re-plan's files are named by the sortie they resume with.
        let per_sortie = plan.scenario.fleet.has_endurance() || plan.replan.is_some();
        let shot = plan.scenario.camera.as_ref().map(|setting| Shot {
            yaw_deg: crate::camera::CameraSetting::yaw_deg(
                setting.fit(mission.altitude_m).orientation,
                mission.heading_deg,
            ),
            pitch_deg: setting.gimbal_pitch_deg,
        });
        if shot.is_some() {
            for flight in &mut flights {
                let last = flight.waypoints.len().saturating_sub(1);
                for (i, wp) in flight.waypoints.iter_mut().enumerate() {
                    wp.photo = i > 0 && i < last && !wp.detour;
                }
            }
        }
        Ok(Waypoints { plan, mission, grid, frame, flights, per_sortie, frame_alt, shot })
    }

    /// A waypoint's altitude in the mission files' frame, metres.
    pub fn altitude_m(&self, flight: &Flight, wp: &Waypoint) -> f64 {
        match (self.frame_alt, wp.alt_amsl_m, wp.terrain_m, flight.home_amsl_m) {
            (AltitudeFrame::Amsl, Some(alt), _, _) => alt,
            (AltitudeFrame::Terrain, Some(alt), Some(ground), _) => alt - ground,
            (AltitudeFrame::Relative, Some(alt), _, Some(home)) => alt - home,
            _ => self.mission.altitude_m,
        }
    }

    /// A waypoint's altitude above the take-off point, metres.
    pub fn relative_m(&self, flight: &Flight, wp: &Waypoint) -> f64 {
        match (wp.alt_amsl_m, flight.home_amsl_m) {
            (Some(alt), Some(home)) => alt - home,
            _ => self.mission.altitude_m,
        }
    }

    /// A waypoint's height above the ground under it, metres (the
    /// mission's altitude without terrain).
    pub fn agl_m(&self, wp: &Waypoint) -> f64 {
        match (wp.alt_amsl_m, wp.terrain_m) {
            (Some(alt), Some(ground)) => alt - ground,
            _ => self.mission.altitude_m,
        }
    }

    /// The home position's altitude in the mission files: the base's
    /// terrain above mean sea level over terrain, else 0.
    pub fn home_altitude_m(&self, flight: &Flight) -> f64 {
        flight.home_amsl_m.unwrap_or(0.0)
    }

    /// The file stem of a flight's mission: `uav-NN`, or `uav-NN-sKK` per sortie.
    pub fn stem(&self, flight: &Flight) -> String {
        if self.per_sortie { format!("{}-s{:02}", uav_name(flight.uav), flight.sortie) } else { uav_name(flight.uav) }
    }

    /// A flight's waypoints between take-off and landing, cut into
    /// consecutive parts of at most `per_part` (at least one part).
    pub fn parts<'f>(&self, flight: &'f Flight, per_part: usize) -> Vec<Part<'f>> {
        let inner = match flight.waypoints.len() {
            0..=2 => &[][..],
            n => &flight.waypoints[1..n - 1],
        };
        let chunks: Vec<&[Waypoint]> =
            if inner.is_empty() { vec![inner] } else { inner.chunks(per_part.max(1)).collect() };
        let count = chunks.len();
        let mut start = 1;
        let mut parts = Vec::with_capacity(count);
        for (k, waypoints) in chunks.into_iter().enumerate() {
            parts.push(Part { index: k + 1, count, start, waypoints });
            start += waypoints.len();
        }
        parts
    }

    /// The file name of a part of a flight's mission: the stem, `-pMM`
    /// when the sortie is cut, and `ext`.
    pub fn part_name(&self, flight: &Flight, part: &Part<'_>, ext: &str) -> String {
        if part.count > 1 {
            format!("{}-p{:02}.{ext}", self.stem(flight), part.index)
        } else {
            format!("{}.{ext}", self.stem(flight))
        }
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

/// Consecutive waypoints of a flight that one mission file holds.
#[derive(Debug, Clone, Copy)]
pub struct Part<'f> {
    /// Its number, from 1.
    pub index: usize,
    /// How many parts the flight has.
    pub count: usize,
    /// The index of its first waypoint in the flight's waypoints.
    pub start: usize,
    /// Its waypoints (cells, bends and climb points; no take-off or landing).
    pub waypoints: &'f [Waypoint],
}

impl Part<'_> {
    /// Whether it is the flight's first part (it takes off).
    pub fn first(&self) -> bool {
        self.index == 1
    }

    /// Whether it is the flight's last part (it returns home).
    pub fn last(&self) -> bool {
        self.index == self.count
    }
}

/// A level sortie's points: its base, its cells with the bends around
/// no-fly zones between them, its base again (positions local; the rest
/// filled in by [`Waypoints::in_frame`]).
fn level_points(grid: &Grid, sortie: &[CellId]) -> Vec<Waypoint> {
    let mut stops: Vec<CellId> = sortie.to_vec();
    stops.extend(sortie.first().copied());
    let mut out = Vec::with_capacity(stops.len());
    for (j, &cell) in stops.iter().enumerate() {
        let bends = if j == 0 { Vec::new() } else { grid.leg_bends(stops[j - 1], cell) };
        for (p, detour) in bends.into_iter().map(|p| (p, true)).chain([(grid.point(cell), false)]) {
            out.push(Waypoint {
                cell,
                local_m: p,
                geo: LatLon { lat_deg: 0.0, lon_deg: 0.0 },
                eta_s: 0.0,
                detour,
                climb: false,
                terrain_m: None,
                alt_amsl_m: None,
                photo: false,
                hover_s: 0.0,
            });
        }
    }
    out
}

/// A sortie's points over terrain, as the plan records them (those over a
/// cell or base at its exact centre: the file rounds to millimetres).
fn terrain_points(grid: &Grid, record: &crate::terrain::TerrainRecord, uav: usize, sortie: usize) -> Vec<Waypoint> {
    use crate::terrain::PointKind;
    let path = record.flights.get(uav).and_then(|l| l.get(sortie)).map_or(&[][..], Vec::as_slice);
    // Each point is on the way to the next cell (or base) it reaches.
    let mut out = Vec::with_capacity(path.len());
    let mut next_cell = vec![0; path.len()];
    let mut upcoming = path.last().and_then(|p| p.cell).unwrap_or(0);
    for (i, p) in path.iter().enumerate().rev() {
        if let Some(c) = p.cell {
            upcoming = c;
        }
        next_cell[i] = upcoming;
    }
    for (p, &cell) in path.iter().zip(&next_cell) {
        let between = matches!(p.kind, PointKind::Detour | PointKind::Climb);
        let local_m = match p.cell {
            Some(c) if !between && (c as usize) < grid.id_count() => grid.point(c),
            _ => p.point(),
        };
        out.push(Waypoint {
            cell,
            local_m,
            geo: LatLon { lat_deg: 0.0, lon_deg: 0.0 },
            eta_s: 0.0,
            detour: between,
            climb: p.kind == PointKind::Climb,
            terrain_m: Some(p.terrain_m),
            alt_amsl_m: Some(p.alt_m),
            photo: false,
            hover_s: 0.0,
        });
    }
    out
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
    /// Altitudes above sea level or the terrain asked of a plan without one.
    #[error(
        "the plan was not flown over an elevation model: its altitudes are relative to the base only (use the relative altitude frame, or plan with a DEM)"
    )]
    NoTerrain,
    /// A DJI mission asked of a plan without a DJI camera.
    #[error(
        "a DJI WPML mission needs a DJI camera preset (its drone and payload values): plan with one of {known}, or a camera file with a \"dji\" entry"
    )]
    NoDjiCamera {
        /// The presets with DJI values, comma-separated.
        known: String,
    },
    /// A UAV faster than the format allows.
    #[error("{format} missions fly at most {max_mps} m/s; UAV {uav} cruises at {speed_mps} m/s: lower its speed")]
    Speed {
        /// The format.
        format: &'static str,
        /// The UAV (0-based).
        uav: usize,
        /// Its cruise speed, m/s.
        speed_mps: f64,
        /// The format's fastest, m/s.
        max_mps: f64,
    },
    /// A hover longer than a Litchi row's stay actions hold.
    #[error(
        "a Litchi waypoint stays at most {longest_s:.1} s; UAV {uav} hovers {hover_s} s over each cell: shorten the hover"
    )]
    LitchiHover {
        /// The UAV (0-based).
        uav: usize,
        /// Its hover time, seconds.
        hover_s: f64,
        /// The longest stay a row holds, seconds.
        longest_s: f64,
    },
    /// The archive or XML could not be written.
    #[error("the {format} file could not be written: {reason}")]
    Write {
        /// The format.
        format: &'static str,
        /// What failed.
        reason: String,
    },
}

/// Whether `name` is a file name that some export writes (`uav-NN.plan`,
/// `uav-NN-sKK.plan`, the same with `.waypoints`, `plan.kml`,
/// `plan.geojson`, `waypoints.csv`, `.kmz` and Litchi's `.csv` per UAV
/// or sortie, and any of those per part `…-pMM`): the files an export folder may hold
/// and a new export may replace.
pub fn is_export_file_name(name: &str) -> bool {
    let number = |n: &str| n.len() >= 2 && n.bytes().all(|b| b.is_ascii_digit());
    // `uav-NN` or `uav-NN-sKK`.
    let stem = |n: &str| {
        n.strip_prefix("uav-").is_some_and(|n| match n.split_once("-s") {
            Some((uav, sortie)) => number(uav) && number(sortie),
            None => number(n),
        })
    };
    // A stem, or a stem and `-pMM`.
    let mission = |n: &str| stem(n) || n.rsplit_once("-p").is_some_and(|(s, part)| stem(s) && number(part));
    let per_uav = |ext: &str| name.strip_suffix(ext).is_some_and(mission);
    matches!(name, "plan.kml" | "plan.geojson" | "waypoints.csv")
        || [".plan", ".waypoints", ".kmz", ".csv"].into_iter().any(per_uav)
}

/// Writes `plan` in `format` (altitudes as [`Waypoints::new`] gives them).
pub fn export(plan: &Plan, format: Format) -> Result<Vec<ExportFile>, ExportError> {
    let w = Waypoints::new(plan)?;
    write(&w, format)
}

/// Writes `plan` in `format`, mission altitudes in `frame`.
pub fn export_in(plan: &Plan, format: Format, frame: AltitudeFrame) -> Result<Vec<ExportFile>, ExportError> {
    let w = Waypoints::in_frame(plan, frame)?;
    write(&w, format)
}

/// The files of `w` in `format`.
fn write(w: &Waypoints<'_>, format: Format) -> Result<Vec<ExportFile>, ExportError> {
    Ok(match format {
        Format::Qgc => qgc::files(w),
        Format::Wpl => wpl::files(w),
        Format::Kml => vec![kml::file(w)],
        Format::GeoJson => vec![geojson::file(w)],
        Format::Csv => vec![csv::file(w)],
        Format::Dji => dji::files(w)?,
        Format::Litchi => litchi::files(w)?,
    })
}
