//! A plan flown over an elevation model: every waypoint's altitude, the
//! climb points that keep each leg's clearance, the flight times with the
//! climbs, and what the plan file records of it.
//!
//! **Altitudes.** Above the ground (`agl`), a cell's waypoint flies at the
//! terrain under its centre + AGL; above the base (`base`), every waypoint
//! of a UAV flies at its base's terrain + the altitude, and a waypoint
//! closer to the ground than `AGL − tolerance` is refused. A UAV takes off
//! straight up to its base's terrain + AGL and lands straight down: those
//! climbs are not counted, as without terrain (the flight time counts from
//! and to the cruise altitude over the base); every climb and descent
//! between them is.
//!
//! **Times.** A leg takes `horizontal / speed + climb / climb speed +
//! descent / descent speed` (a conservative sum: an autopilot that climbs
//! while it flies forward arrives sooner, never later).
//!
//! **Sorties.** The sorties planned on the level are kept where each still
//! fits its battery with its climbs; a UAV with one that does not has its
//! cells, in their flying order, split again with the climbs counted (the
//! optimal split of the sortie module, with a greedy split as the
//! fallback).

use glam::DVec2;
use serde::{Deserialize, Serialize};

use super::dem::{Dem, DemInfo, Missing, Spot};
use super::profile::{Flown, Gap, Profile};
use super::{AltitudeMode, TerrainSpec};
use crate::assign::Assignment;
use crate::error::{LoadError, PlanError, TerrainError};
use crate::fleet::{Uav, fits};
use crate::geo::{GeoFrame, LatLon};
use crate::grid::{CellId, Grid};
use crate::plan::Plan;
use crate::scenario::Prepared;
use crate::tour::Tour;

/// What a point of a flight is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PointKind {
    /// Over the base: the first and last point of a sortie.
    Base,
    /// Over a cell (the UAV hovers there).
    Cell,
    /// A bend around a no-fly zone.
    Detour,
    /// A climb point: where the terrain needs the leg higher.
    Climb,
}

/// One point of a sortie's flight.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PathPoint {
    /// What it is.
    pub kind: PointKind,
    /// The cell (over a cell) or the base's depot id (over the base).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cell: Option<CellId>,
    /// Local position, metres (x east).
    pub x_m: f64,
    /// Local position, metres (y north).
    pub y_m: f64,
    /// The terrain under it, metres (the DEM's datum).
    pub terrain_m: f64,
    /// Its flight altitude, metres (the DEM's datum: above mean sea level).
    pub alt_m: f64,
}

impl PathPoint {
    /// Its local position.
    pub fn point(&self) -> DVec2 {
        DVec2::new(self.x_m, self.y_m)
    }

    /// Its height above the ground, metres.
    pub fn agl_m(&self) -> f64 {
        self.alt_m - self.terrain_m
    }
}

/// What a plan records of its flight over the terrain.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TerrainRecord {
    /// The DEM tiles, as read.
    pub dems: Vec<DemInfo>,
    /// How the altitudes are measured.
    pub mode: AltitudeMode,
    /// The altitude: above the ground (`agl`) or above the base, metres.
    pub agl_m: f64,
    /// The clearance tolerance, metres: legs keep `agl_m − tolerance_m`.
    pub tolerance_m: f64,
    /// The vertical datum of every height.
    pub datum: String,
    /// The lowest and highest terrain under the cells, metres.
    pub range_m: [f64; 2],
    /// The lowest height above the ground on any leg, metres.
    pub lowest_clearance_m: f64,
    /// The terrain at each base (its take-off point), metres.
    pub bases_m: Vec<f64>,
    /// The terrain under each cell's centre, metres.
    pub cell_terrain_m: Vec<f64>,
    /// Each cell's waypoint height above the ground, metres (for the
    /// sensing footprint).
    pub cell_agl_m: Vec<f64>,
    /// Per UAV, per sortie, every point it flies through.
    pub flights: Vec<Vec<Vec<PathPoint>>>,
}

/// Per UAV, each sortie's metres climbed and descended, from its points.
pub fn sortie_vertical(record: &TerrainRecord) -> Vec<Vec<(f64, f64)>> {
    record
        .flights
        .iter()
        .map(|list| {
            list.iter()
                .map(|path| {
                    path.windows(2).fold((0.0, 0.0), |(up, down), w| {
                        let dz = w[1].alt_m - w[0].alt_m;
                        if dz > 0.0 { (up + dz, down) } else { (up, down - dz) }
                    })
                })
                .collect()
        })
        .collect()
}

/// Rounds to a millimetre (the file's values, the same on every platform).
fn mm(x: f64) -> f64 {
    (x * 1000.0).round() / 1000.0
}

/// The terrain under each cell and base; every point not covered is
/// named in one error, with the extent missing.
fn ground(dem: &Dem, frame: &GeoFrame, grid: &Grid, prepared: &Prepared) -> Result<Ground, TerrainError> {
    let mut missing: Vec<(String, LatLon)> = Vec::new();
    let mut spots = vec![None; grid.id_count()];
    let mut height = |what: &dyn Fn() -> String, id: Option<CellId>, p: DVec2| {
        let at = frame.to_wgs84(p);
        let Some(spot) = dem.spot(at) else {
            missing.push((what(), at));
            return Ok(0.0);
        };
        if let Some(id) = id {
            spots[id as usize] = Some(spot);
        }
        dem.tile(spot.tile).height_at(spot.u, spot.v).ok_or_else(|| TerrainError::NoData {
            what: what(),
            lat: at.lat_deg,
            lon: at.lon_deg,
        })
    };
    let mut cells = Vec::with_capacity(grid.len());
    for c in 0..grid.len() as CellId {
        cells.push(height(&|| format!("cell {c}"), Some(c), grid.centre(c))?);
    }
    let mut bases = Vec::with_capacity(prepared.bases.len());
    for b in &prepared.bases {
        bases.push(height(&|| format!("base {}", b.name), Some(b.id), b.point())?);
    }
    if let Some((first, _)) = missing.first() {
        let what = match missing.len() {
            1 => first.clone(),
            n => format!("{first} and {} more points", n - 1),
        };
        let fold =
            |f: fn(&LatLon) -> f64, g: fn(f64, f64) -> f64, init| missing.iter().map(|(_, a)| f(a)).fold(init, g);
        return Err(TerrainError::NotCovered {
            what,
            south: fold(|a| a.lat_deg, f64::min, 90.0),
            north: fold(|a| a.lat_deg, f64::max, -90.0),
            west: fold(|a| a.lon_deg, f64::min, 180.0),
            east: fold(|a| a.lon_deg, f64::max, -180.0),
            covered: dem.coverage(),
        });
    }
    Ok(Ground { cells, bases, spots })
}

/// The terrain under each cell and base, and where each cell and depot
/// lies in the model.
struct Ground {
    cells: Vec<f64>,
    bases: Vec<f64>,
    spots: Vec<Option<Spot>>,
}

/// One UAV flown over the terrain.
struct UavFlight {
    sorties: Vec<Tour>,
    paths: Vec<Vec<PathPoint>>,
    lowest_m: f64,
}

/// Everything a leg needs: the model, frame, grid and altitudes.
struct Legs<'a> {
    dem: &'a Dem,
    frame: GeoFrame,
    grid: &'a Grid,
    prepared: &'a Prepared,
    cell_m: &'a [f64],
    base_m: &'a [f64],
    spots: &'a [Option<Spot>],
    mode: AltitudeMode,
    agl_m: f64,
    floor_m: f64,
}

impl Legs<'_> {
    /// The base (index) whose depot is `id`.
    fn base_of(&self, id: CellId) -> Option<usize> {
        self.prepared.bases.iter().position(|b| b.id == id)
    }

    /// The terrain under `id` (a cell or a depot).
    fn terrain(&self, id: CellId) -> f64 {
        match self.base_of(id) {
            Some(k) => self.base_m[k],
            None => self.cell_m[id as usize],
        }
    }

    /// The flight altitude of UAV `uav` over `id`.
    fn altitude(&self, uav: usize, id: CellId) -> f64 {
        let home = self.prepared.depots.home(uav);
        if id == home || self.mode == AltitudeMode::Base {
            self.terrain(home) + self.agl_m
        } else {
            self.terrain(id) + self.agl_m
        }
    }

    /// A name for `id` in messages.
    fn name(&self, id: CellId) -> String {
        match self.base_of(id) {
            Some(k) => format!("base {}", self.prepared.bases[k].name),
            None => format!("cell {id}"),
        }
    }

    /// UAV `uav`'s leg from `a` to `b`.
    fn leg(&self, uav: usize, a: CellId, b: CellId) -> Result<Flown, TerrainError> {
        let mut path = vec![self.grid.point(a)];
        path.extend(self.grid.leg_bends(a, b));
        path.push(self.grid.point(b));
        let known = (self.spots[a as usize], self.spots[b as usize]);
        let profile = Profile::along(self.dem, &self.frame, &path, known).map_err(|Gap { missing, at }| {
            let at = self.frame.to_wgs84(at);
            let what = format!("the leg from {} to {} of UAV {uav}", self.name(a), self.name(b));
            match missing {
                Missing::NoData => TerrainError::NoData { what, lat: at.lat_deg, lon: at.lon_deg },
                Missing::NotCovered => TerrainError::NotCovered {
                    what,
                    south: at.lat_deg,
                    north: at.lat_deg,
                    west: at.lon_deg,
                    east: at.lon_deg,
                    covered: self.dem.coverage(),
                },
            }
        })?;
        Ok(profile.fly(self.altitude(uav, a), self.altitude(uav, b), self.agl_m, self.floor_m))
    }

    /// The flight time of a leg of `horizontal_m` by `uav`.
    fn time_s(&self, uav: &Uav, (a, b): (CellId, CellId), horizontal_m: f64, leg: &Flown) -> f64 {
        let level = if uav.wind.is_some() { uav.leg_s(self.grid, a, b) } else { horizontal_m / uav.speed_mps };
        level + uav.vertical_s(leg.climb_m, leg.descent_m)
    }

    /// The flight time of `sortie` (closed) by `uav`, from its legs.
    fn sortie_time_s(&self, sortie: &[CellId], legs: &[Flown], uav: &Uav) -> f64 {
        let horizontal = crate::tour::tour_length_m(self.grid, sortie);
        let vertical: f64 = legs.iter().map(|l| uav.vertical_s(l.climb_m, l.descent_m)).sum();
        let level = if uav.wind.is_some() {
            uav.sortie_time_s(self.grid, sortie, horizontal)
        } else {
            uav.flight_time_s(horizontal, sortie.len() - 1)
        };
        level + vertical
    }

    /// Each leg of `sortie` (closed back to its base) by UAV `k`.
    fn sortie_legs(&self, k: usize, sortie: &[CellId]) -> Result<Vec<Flown>, TerrainError> {
        (0..sortie.len()).map(|j| self.leg(k, sortie[j], sortie[(j + 1) % sortie.len()])).collect()
    }

    /// UAV `k`'s sorties `list` flown over the terrain: split again with
    /// the climbs where one no longer fits, and every point of each.
    fn fly_uav(&self, k: usize, list: &[Tour], uav: &Uav, turnaround_s: f64) -> Result<UavFlight, TerrainError> {
        let mut legs_of: Vec<Vec<Flown>> = list.iter().map(|s| self.sortie_legs(k, s)).collect::<Result<_, _>>()?;
        let mut list = list.to_vec();
        let over = list.iter().zip(&legs_of).any(|(s, l)| !fits(self.sortie_time_s(s, l, uav), uav.usable_s));
        if uav.limited() && over {
            let order: Vec<CellId> = list.iter().flat_map(|s| s[1..].iter().copied()).collect();
            list = self.split(k, &order, uav, turnaround_s)?;
            legs_of = list.iter().map(|s| self.sortie_legs(k, s)).collect::<Result<_, _>>()?;
        }
        let mut lowest_m = f64::INFINITY;
        let mut paths = Vec::with_capacity(list.len());
        for (sortie, sortie_legs) in list.iter().zip(&legs_of) {
            let point = |kind, cell: CellId| {
                let p = self.grid.point(cell);
                PathPoint {
                    kind,
                    cell: Some(cell),
                    x_m: mm(p.x),
                    y_m: mm(p.y),
                    terrain_m: mm(self.terrain(cell)),
                    alt_m: mm(self.altitude(k, cell)),
                }
            };
            let mut path = Vec::with_capacity(sortie.len() + 1);
            path.push(point(PointKind::Base, sortie[0]));
            for (j, leg) in sortie_legs.iter().enumerate() {
                lowest_m = lowest_m.min(leg.lowest_clearance_m);
                for p in &leg.points {
                    path.push(PathPoint {
                        kind: if p.climb { PointKind::Climb } else { PointKind::Detour },
                        cell: None,
                        x_m: mm(p.at.x),
                        y_m: mm(p.at.y),
                        terrain_m: mm(p.terrain_m),
                        alt_m: mm(p.alt_m),
                    });
                }
                let next = sortie[(j + 1) % sortie.len()];
                path.push(point(if j + 1 == sortie.len() { PointKind::Base } else { PointKind::Cell }, next));
            }
            paths.push(path);
        }
        Ok(UavFlight { sorties: list, paths, lowest_m })
    }

    /// UAV `k`'s cells `order` (flying order) split into sorties within
    /// its usable endurance, the climbs counted.
    fn split(&self, k: usize, order: &[CellId], uav: &Uav, turnaround_s: f64) -> Result<Vec<Tour>, TerrainError> {
        let home = self.prepared.depots.home(k);
        let n = order.len();
        let d = |a, b| self.grid.distance_m(a, b);
        let mut out = Vec::with_capacity(n);
        let mut back = Vec::with_capacity(n);
        let mut prefix = vec![0.0; n];
        for (i, &c) in order.iter().enumerate() {
            out.push(self.time_s(uav, (home, c), d(home, c), &self.leg(k, home, c)?));
            back.push(self.time_s(uav, (c, home), d(c, home), &self.leg(k, c, home)?));
            let t = out[i] + back[i] + uav.hover_s;
            if !fits(t, uav.usable_s) {
                return Err(TerrainError::OutOfEndurance {
                    cell: c,
                    uav: uav.name.clone(),
                    time_s: t,
                    usable_s: uav.usable_s,
                });
            }
            if i > 0 {
                prefix[i] = prefix[i - 1]
                    + self.time_s(uav, (order[i - 1], c), d(order[i - 1], c), &self.leg(k, order[i - 1], c)?);
            }
        }
        let time = |i: usize, j: usize| out[i] + (prefix[j] - prefix[i]) + back[j] + uav.hover_s * (j - i + 1) as f64;
        let key = |value: &[f64], i: usize| value[i] + out[i] - prefix[i] - uav.hover_s * i as f64;
        let cuts = crate::sortie::split_by(n, time, key, uav.usable_s, turnaround_s)
            .ok()
            .filter(|cuts| cuts.windows(2).all(|w| fits(time(w[0], w[1] - 1), uav.usable_s)))
            .unwrap_or_else(|| {
                // Greedy: a new sortie where the next cell no longer fits.
                let mut cuts = vec![0];
                for j in 1..n {
                    let start = *cuts.last().unwrap_or(&0);
                    if !fits(time(start, j), uav.usable_s) {
                        cuts.push(j);
                    }
                }
                cuts.push(n);
                cuts
            });
        Ok(cuts
            .windows(2)
            .map(|w| {
                let mut sortie = vec![home];
                sortie.extend_from_slice(&order[w[0]..w[1]]);
                sortie
            })
            .collect())
    }
}

/// `plan` flown over `dem` as its scenario's terrain asks (see the module
/// documentation): the same cells and order, each waypoint's altitude,
/// the climb points, the flight times with climbs, and the sorties split
/// again where a battery no longer holds them.
pub fn fly(plan: &Plan, dem: &Dem) -> Result<Plan, PlanError> {
    let spec: &TerrainSpec = plan
        .scenario
        .terrain
        .as_ref()
        .ok_or_else(|| TerrainError::Setting("the scenario names no elevation model".into()))?;
    let mission = plan.scenario.mission;
    let agl_m = mission.altitude_m;
    let tolerance_m = spec.tolerance(agl_m)?;
    let flown = plan.flown().map_err(|e| match e {
        LoadError::Scenario(e) => e,
        other => TerrainError::Setting(other.to_string()).into(),
    })?;
    let prepared = flown.prepare_with(plan.area.as_ref())?;
    let grid = &prepared.grid;
    let frame = GeoFrame::new(&mission);
    let Ground { cells: cell_m, bases: base_m, spots } = ground(dem, &frame, grid, &prepared)?;
    let legs = Legs {
        dem,
        frame,
        grid,
        prepared: &prepared,
        cell_m: &cell_m,
        base_m: &base_m,
        spots: &spots,
        mode: spec.mode,
        agl_m,
        floor_m: agl_m - tolerance_m,
    };
    let cells = plan.cells.len();
    let mut cell_agl_m = vec![agl_m; cells];
    for (k, tour) in plan.tours.iter().enumerate() {
        for &c in &tour[1..] {
            let above = legs.altitude(k, c) - cell_m[c as usize];
            cell_agl_m[c as usize] = mm(above);
            if above < legs.floor_m - 1e-9 {
                return Err(TerrainError::BelowClearance {
                    cell: c,
                    altitude_m: agl_m,
                    clearance_m: above,
                    needed_m: legs.floor_m,
                }
                .into());
            }
        }
    }
    let fly_one = |k: usize| legs.fly_uav(k, &plan.sorties[k], &prepared.uavs[k], prepared.turnaround_s);
    #[cfg(not(target_arch = "wasm32"))]
    let flown: Vec<UavFlight> = {
        use rayon::prelude::*;
        (0..plan.sorties.len()).into_par_iter().map(fly_one).collect::<Result<_, _>>()?
    };
    #[cfg(target_arch = "wasm32")]
    let flown: Vec<UavFlight> = (0..plan.sorties.len()).map(fly_one).collect::<Result<_, _>>()?;
    let lowest = flown.iter().map(|f| f.lowest_m).fold(f64::INFINITY, f64::min);
    let (sorties, flights): (Vec<Vec<Tour>>, Vec<Vec<Vec<PathPoint>>>) =
        flown.into_iter().map(|f| (f.sorties, f.paths)).unzip();
    let range = cell_m
        .iter()
        .enumerate()
        .filter(|&(c, _)| !prepared.depots.occupies(c as CellId))
        .fold([f64::INFINITY, f64::NEG_INFINITY], |[lo, hi], (_, &h)| [lo.min(h), hi.max(h)]);
    let record = TerrainRecord {
        dems: dem.infos(),
        mode: spec.mode,
        agl_m,
        tolerance_m,
        datum: dem.infos().first().map(|d| d.datum.clone()).unwrap_or_default(),
        range_m: [mm(range[0]), mm(range[1])],
        lowest_clearance_m: if lowest.is_finite() { mm(lowest) } else { agl_m },
        bases_m: base_m.iter().map(|&h| mm(h)).collect(),
        cell_terrain_m: cell_m.iter().map(|&h| mm(h)).collect(),
        cell_agl_m,
        flights,
    };
    let vertical = sortie_vertical(&record);
    let assignment = Assignment {
        depots: prepared.depots.clone(),
        starts: plan.starts.clone(),
        owner: plan.owner.clone(),
        stats: crate::assign::AssignStats {
            rounds: plan.metrics.rounds,
            switches: plan.metrics.switches,
            reassigned: plan.metrics.reassigned,
        },
        tours_hint: None,
    };
    let mut out = Plan::assemble_over_terrain(&plan.scenario, &prepared, assignment, sorties, &vertical);
    out.terrain = Some(record);
    Ok(out)
}

/// Checks `plan`'s recorded flight against `dem`: the same tiles (by
/// their SHA-256), and the recorded terrain under every point within 5 cm
/// of the model's.
pub fn check_against(plan: &Plan, dem: &Dem) -> Result<(), TerrainError> {
    let Some(record) = &plan.terrain else {
        return Err(TerrainError::Setting("the plan was not flown over an elevation model".into()));
    };
    let infos = dem.infos();
    let have: Vec<&str> = infos.iter().map(|d| d.sha256.as_str()).collect();
    let want: Vec<&str> = record.dems.iter().map(|d| d.sha256.as_str()).collect();
    if have != want {
        let names: Vec<&str> = record.dems.iter().map(|d| d.file.as_str()).collect();
        return Err(TerrainError::Setting(format!(
            "these elevation files are not the ones the plan was made over ({}: their SHA-256 differ)",
            names.join(", ")
        )));
    }
    let frame = GeoFrame::new(&plan.scenario.mission);
    for (k, list) in record.flights.iter().enumerate() {
        for (j, path) in list.iter().enumerate() {
            for (i, p) in path.iter().enumerate() {
                let at = frame.to_wgs84(p.point());
                let what = format!("point {i} of UAV {k}'s sortie {}", j + 1);
                let h = dem.height(at).map_err(|_| TerrainError::NoData {
                    what: what.clone(),
                    lat: at.lat_deg,
                    lon: at.lon_deg,
                })?;
                if (h - p.terrain_m).abs() > 0.05 {
                    return Err(TerrainError::Setting(format!(
                        "{what}: the plan records the terrain at {:.2} m, the model gives {h:.2} m",
                        p.terrain_m
                    )));
                }
            }
        }
    }
    Ok(())
}

/// Checks a plan's recorded flight against its own scenario and sorties:
/// every sortie's points from and to its base, over its cells in order at
/// their centres, and the altitudes the mode gives (within a centimetre).
pub(crate) fn check_record(plan: &Plan, prepared: &Prepared) -> Result<(), LoadError> {
    let field = |name: &str, reason: String| LoadError::Field { field: name.into(), reason };
    let (spec, record) = match (&plan.scenario.terrain, &plan.terrain) {
        (None, None) => return Ok(()),
        (Some(_), None) => return Err(field("terrain", "missing: the scenario flies over an elevation model".into())),
        (None, Some(_)) => return Err(field("terrain", "given, but the scenario has no elevation model".into())),
        (Some(spec), Some(record)) => (spec, record),
    };
    let agl = plan.scenario.mission.altitude_m;
    let tolerance = spec.tolerance(agl).map_err(|e| field("scenario.terrain", e.to_string()))?;
    if record.mode != spec.mode || (record.agl_m - agl).abs() > 1e-9 || (record.tolerance_m - tolerance).abs() > 1e-9 {
        return Err(field("terrain", "its mode, AGL or tolerance do not match the scenario's".into()));
    }
    let grid = &prepared.grid;
    if record.cell_terrain_m.len() != grid.len() || record.cell_agl_m.len() != grid.len() {
        return Err(field("terrain", format!("the cells' heights are not {} entries", grid.len())));
    }
    if record.bases_m.len() != prepared.bases.len() {
        return Err(field("terrain.bases_m", format!("not {} entries", prepared.bases.len())));
    }
    if record.flights.len() != plan.sorties.len() {
        return Err(field(
            "terrain.flights",
            format!("{} entries for {} UAVs", record.flights.len(), plan.sorties.len()),
        ));
    }
    let near = |a: f64, b: f64, eps: f64| a.is_finite() && b.is_finite() && (a - b).abs() <= eps;
    for (k, (paths, list)) in record.flights.iter().zip(&plan.sorties).enumerate() {
        let home = prepared.depots.home(k);
        let Some(b) = prepared.bases.iter().position(|b| b.id == home) else {
            return Err(field("bases", format!("UAV {k} has no base")));
        };
        let base_alt = record.bases_m[b] + agl;
        if paths.len() != list.len() {
            return Err(field(
                &format!("terrain.flights[{k}]"),
                format!("{} sorties, the plan has {}", paths.len(), list.len()),
            ));
        }
        for (j, (path, sortie)) in paths.iter().zip(list).enumerate() {
            let name = format!("terrain.flights[{k}][{j}]");
            let ends = [path.first(), path.last()];
            if path.len() < 3
                || ends.iter().any(|p| {
                    p.is_none_or(|p| {
                        p.kind != PointKind::Base || p.cell != Some(home) || !near(p.alt_m, base_alt, 0.01)
                    })
                })
            {
                return Err(field(&name, "must start and end over its UAV's base at its take-off altitude".into()));
            }
            let cells: Vec<&PathPoint> = path.iter().filter(|p| p.kind == PointKind::Cell).collect();
            if cells.len() + 1 != sortie.len() || cells.iter().zip(&sortie[1..]).any(|(p, &c)| p.cell != Some(c)) {
                return Err(field(&name, "does not fly its sortie's cells in order".into()));
            }
            for p in path {
                if !(p.x_m.is_finite() && p.y_m.is_finite() && p.terrain_m.is_finite() && p.alt_m.is_finite()) {
                    return Err(field(&name, "a point is not a finite number".into()));
                }
                if let (PointKind::Cell | PointKind::Base, Some(c)) = (p.kind, p.cell)
                    && (c as usize) < grid.id_count()
                    && grid.point(c).distance(p.point()) > 0.002
                {
                    return Err(field(&name, format!("the point over {c} is not at its centre")));
                }
                let want = match (spec.mode, p.kind) {
                    (AltitudeMode::Agl, PointKind::Cell) => Some(p.terrain_m + agl),
                    (AltitudeMode::Base, PointKind::Cell) => Some(base_alt),
                    _ => None,
                };
                if want.is_some_and(|w| !near(p.alt_m, w, 0.01)) {
                    return Err(field(
                        &name,
                        format!("a waypoint's altitude {:.2} m is not what the altitude mode gives", p.alt_m),
                    ));
                }
            }
        }
    }
    Ok(())
}
