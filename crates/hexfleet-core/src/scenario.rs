//! The inputs of a plan.

use std::sync::Arc;

use glam::DVec2;
use serde::{Deserialize, Serialize};

use crate::area::{AreaSpec, LocalArea};
use crate::base::{Base, BaseSpec, MAX_BASES, Pads, Place, default_name};
use crate::camera::CameraSetting;
use crate::choices::Method;
use crate::depots::Depots;
use crate::error::PlanError;
use crate::fleet::{Fleet, Uav};
use crate::grid::{CellId, Grid, GridSpec, Layout};
use crate::mission::Mission;
use crate::points::PointOfInterest;
#[cfg(doc)]
use crate::starts::pair_with_fleet;
use crate::tour::Tours;

/// Everything a user chooses: area, radius, layout, fleet, sink and method.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scenario {
    /// Extent of the area along x (east), in metres.
    pub length_m: f64,
    /// Extent of the area along y (north), in metres.
    pub width_m: f64,
    /// Hexagon circumradius (the sensing range), in metres.
    pub radius_m: f64,
    /// Lattice layout.
    pub layout: Layout,
    /// Number of UAVs.
    pub uavs: usize,
    /// The sink cell of a one-base scenario; `None` picks the cell nearest
    /// to the area's centre. Ignored when `bases` is given.
    pub sink: Option<CellId>,
    /// The bases (launch sites), each with its name and place; empty: one
    /// base, `base 1`, at `sink`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub bases: Vec<BaseSpec>,
    /// UAVs of a uniform fleet per base, in the bases' order; empty: the
    /// UAVs spread as evenly as possible over the bases in order.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub uavs_per_base: Vec<usize>,
    /// Cell assignment method.
    pub method: Method,
    /// How hard the tours are optimised (the paper's way when absent from
    /// a file: files from before this setting were made that way).
    #[serde(default = "Tours::earlier")]
    pub tours: Tours,
    /// Geo-reference and flight parameters (defaults when absent from a file).
    #[serde(default)]
    pub mission: Mission,
    /// A polygon area with no-fly zones instead of the `length_m` ×
    /// `width_m` rectangle (which then holds the area's extent, for display).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub area: Option<AreaSpec>,
    /// The fleet: UAV types, endurance, turnaround and reserve (a uniform
    /// fleet without endurance when absent from a file).
    #[serde(default)]
    pub fleet: Fleet,
    /// Flying over an elevation model: its files, the altitude mode and the
    /// clearance tolerance (absent: altitudes above the base, no terrain).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub terrain: Option<crate::terrain::TerrainSpec>,
    /// The camera that takes a photo at every cell: with it the radius
    /// (and, with a target GSD, the altitude) follow from the camera
    /// ([`Scenario::apply_camera`]); absent: `radius_m` is a sensing range.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub camera: Option<CameraSetting>,
    /// The landing pads of every base that gives none of its own (the
    /// paper's sink's); `None`: unlimited.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pads: Option<Pads>,
    /// A points mission's points (sensor nodes, assets) in the local frame:
    /// visited instead of an area's cells ([`crate::points`]); `None` for an area.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub points: Option<Vec<PointOfInterest>>,
}

impl Default for Scenario {
    /// The paper's 300 m × 300 m example: r = 20 m, 4 UAVs, sink 46, cluster formation.
    fn default() -> Scenario {
        Scenario::paper(300.0, Method::Cluster)
    }
}

impl Scenario {
    /// The paper's configuration for a square of `side_m` metres: r = 20 m,
    /// 4 UAVs, paper layout, the sink nearest to the centre.
    pub fn paper(side_m: f64, method: Method) -> Scenario {
        Scenario {
            length_m: side_m,
            width_m: side_m,
            radius_m: 20.0,
            layout: Layout::Paper,
            uavs: 4,
            sink: None,
            bases: Vec::new(),
            uavs_per_base: Vec::new(),
            method,
            tours: Tours::Best,
            mission: Mission::default(),
            area: None,
            fleet: Fleet::default(),
            terrain: None,
            camera: None,
            pads: None,
            points: None,
        }
    }

    /// A polygon-area scenario over `area` (r = 20 m, 4 UAVs, cluster
    /// formation), its local frame's origin at the south-west corner of the
    /// boundary's bounding box and `length_m` × `width_m` its extent.
    pub fn polygon(area: AreaSpec) -> Result<Scenario, PlanError> {
        area.validate()?;
        let corner = area.south_west();
        let mission = Mission { origin_lat_deg: corner.lat_deg, origin_lon_deg: corner.lon_deg, ..Mission::default() };
        let mut scenario = Scenario { area: Some(area), mission, ..Scenario::paper(100.0, Method::Cluster) };
        scenario.fit_extent()?;
        Ok(scenario)
    }

    /// Sets `length_m` × `width_m` to a polygon area's extent (nothing for a rectangle).
    pub fn fit_extent(&mut self) -> Result<(), PlanError> {
        if let Some(local) = self.local_area()? {
            let (lo, hi) = local.bounds();
            self.length_m = hi.x - lo.x;
            self.width_m = hi.y - lo.y;
        }
        Ok(())
    }

    /// The polygon area in the local frame (`None` for a rectangle).
    pub fn local_area(&self) -> Result<Option<LocalArea>, PlanError> {
        self.mission.validate()?;
        match &self.area {
            Some(area) => Ok(Some(area.to_local(&self.mission)?)),
            None => Ok(None),
        }
    }

    /// Sets the altitude (from a target GSD) and the radius from the
    /// scenario's camera; nothing without one. Errors name the camera
    /// setting that is wrong.
    pub fn apply_camera(&mut self) -> Result<(), PlanError> {
        if let Some(setting) = &self.camera {
            let (altitude_m, radius_m) = crate::camera::derive(setting, self.mission.altitude_m)?;
            self.mission.altitude_m = altitude_m;
            self.radius_m = radius_m;
        }
        Ok(())
    }

    /// The tessellation inputs.
    pub fn grid_spec(&self) -> GridSpec {
        GridSpec { length_m: self.length_m, width_m: self.width_m, radius_m: self.radius_m, layout: self.layout }
    }

    /// Checks that a fleet flying only the UAVs needed is one that can:
    /// the balanced method's, uniform.
    pub fn check_only_needed(&self) -> Result<(), PlanError> {
        if self.fleet.only_needed && (self.method != Method::Balanced || !self.fleet.uavs.is_empty()) {
            return Err(PlanError::Fleet(
                "only_needed (fly only the UAVs needed) applies to the balanced method with a uniform fleet".into(),
            ));
        }
        Ok(())
    }

    /// The scenario flown by `uavs` of its UAVs (every one of them flies).
    #[must_use]
    pub fn flying(&self, uavs: usize) -> Scenario {
        let mut flown = self.clone();
        flown.uavs = uavs;
        flown.fleet.only_needed = false;
        flown
    }

    /// Builds the grid, resolves the bases and chooses the start cells.
    pub fn prepare(&self) -> Result<Prepared, PlanError> {
        let local = self.local_area()?;
        self.prepare_with(local.as_ref())
    }

    /// The bases as given, or the one base at `sink` (the default sink
    /// when none is set) of a scenario without `bases`.
    pub fn base_specs(&self, grid: &Grid) -> Result<Vec<BaseSpec>, PlanError> {
        if self.bases.len() > MAX_BASES {
            return Err(PlanError::Base {
                name: self.bases[MAX_BASES].name.clone(),
                reason: format!("a scenario has at most {MAX_BASES} bases"),
            });
        }
        if !self.bases.is_empty() {
            return Ok(self.bases.clone());
        }
        if grid.is_points() {
            // The centre of the points' bounding box.
            let (lo, hi) = grid
                .centres()
                .iter()
                .fold((DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)), |(lo, hi), &p| {
                    (lo.min(p), hi.max(p))
                });
            let c = (lo + hi) / 2.0;
            return Ok(vec![BaseSpec { name: default_name(0), at: Place::Local { x_m: c.x, y_m: c.y }, pads: None }]);
        }
        let sink = match self.sink {
            Some(sink) if sink as usize >= grid.len() => {
                return Err(PlanError::NoSuchSink { sink, last: grid.len() as CellId - 1 });
            }
            Some(sink) => sink,
            None => grid.default_sink(),
        };
        Ok(vec![BaseSpec { name: default_name(0), at: Place::Cell(sink), pads: None }])
    }

    /// Like [`Scenario::prepare`], with a polygon area's local rings given
    /// (those a plan file stores) rather than computed.
    pub fn prepare_with(&self, local: Option<&LocalArea>) -> Result<Prepared, PlanError> {
        self.mission.validate()?;
        if let Some(setting) = &self.camera {
            crate::camera::check(setting, self.mission.altitude_m, self.radius_m)?;
        }
        let mut grid = match (&self.points, local) {
            (Some(points), _) => {
                crate::points::validate(points)?;
                if self.terrain.is_some() || self.camera.is_some() {
                    return Err(PlanError::Points(crate::error::PointsError::File(
                        "a points mission takes no terrain or camera (yet): plan them as an area mission".into(),
                    )));
                }
                if let Some(local) = local {
                    check_points_in(points, local)?;
                }
                if matches!(self.method, Method::Coalition | Method::CoalitionAll) {
                    return Err(PlanError::Points(crate::error::PointsError::File(
                        "the coalition formation needs start cells, which a points mission does not have: plan it with cluster or balanced".into(),
                    )));
                }
                let positions: Vec<DVec2> = points.iter().map(PointOfInterest::position).collect();
                let hovers: Vec<Option<f64>> = points.iter().map(|p| p.hover_s).collect();
                Grid::from_points_in(&positions, self.radius_m, local)?.with_hovers(&hovers)
            }
            (None, Some(local)) => Grid::from_area(local, self.radius_m, self.layout, crate::limits::MAX_CELLS)?,
            (None, None) => Grid::new(&self.grid_spec())?,
        };
        // The count first: the fleet is resolved at its size.
        crate::starts::check_uav_count(self.uavs)?;
        let specs = self.base_specs(&grid)?;
        if self.bases.is_empty()
            && let Some(area) = grid.area()
            && let Some(Place::Cell(sink)) = specs.first().map(|b| b.at)
            && area.router().inside(grid.centre(sink))
        {
            return Err(PlanError::SinkInNoFly(format!("the centre of cell {sink} lies in a no-fly zone")));
        }
        self.check_only_needed()?;
        let uavs = self.fleet.resolve(self.uavs, &self.mission)?;
        if let Some(setting) = &self.camera {
            setting.check_hover(&uavs)?;
        }
        let names: Vec<&str> = specs.iter().map(|b| b.name.as_str()).collect();
        let base_of = self.base_of_uavs(&names, uavs.len())?;
        if let Some(pads) = &self.pads {
            pads.validate()?;
        }
        let bases = crate::base::resolve(&specs, &mut grid, &self.mission, &base_of, self.pads)?;
        for base in &bases {
            grid.check_reachable(base.id).map_err(|e| match e {
                PlanError::Area(_) if self.bases.is_empty() => e,
                other => PlanError::Base { name: base.name.clone(), reason: other.to_string() },
            })?;
        }
        Prepared::place(Arc::new(grid), bases, uavs, self.fleet.turnaround_s).map_err(|e| match (e, &self.points) {
            (PlanError::OutOfEndurance { cell, distance_m, needed_s, usable_s, endurance_s }, Some(points)) => {
                let name = points.get(cell as usize).and_then(|p| p.name.as_deref());
                PlanError::Points(crate::error::PointsError::Value {
                    file: String::new(),
                    place: crate::points::label(cell as usize, name),
                    reason: format!(
                        "{distance_m:.0} m from the nearest base: a sortie to it takes at least {needed_s:.0} s, more than any UAV's usable endurance (at best {usable_s:.0} s); it needs an endurance of at least {endurance_s:.0} s"
                    ),
                })
            }
            (e, _) => e,
        })
    }

    /// The base of each of `count` UAVs of this scenario's fleet.
    fn base_of_uavs(&self, names: &[&str], count: usize) -> Result<Vec<usize>, PlanError> {
        let named: Vec<Option<String>> = self.fleet.uavs.iter().map(|u| u.base.clone()).collect();
        let per_base = if self.fleet.uavs.is_empty() { self.uavs_per_base.as_slice() } else { &[] };
        if !self.uavs_per_base.is_empty() && !self.fleet.uavs.is_empty() {
            return Err(PlanError::Fleet(
                "uavs_per_base applies to a uniform fleet; a fleet file names each UAV's base".into(),
            ));
        }
        crate::base::base_of_uavs(names, count, &named, per_base)
    }
}

/// Checks that every point of a points mission lies in the area's
/// boundary and outside its no-fly zones (margins included), naming the
/// first that does not.
fn check_points_in(points: &[PointOfInterest], local: &LocalArea) -> Result<(), PlanError> {
    use geo::Contains as _;
    let boundary = geo::MultiPolygon::new(local.boundary_m.iter().map(crate::area::polygon_of).collect());
    let zones = crate::area::Router::new(local.zones())?;
    for (i, p) in points.iter().enumerate() {
        let point = crate::points::label(i, p.name.as_deref());
        if zones.inside(p.position()) {
            return Err(PlanError::Points(crate::error::PointsError::InNoFly { point }));
        }
        let at = geo::Point::new(p.x_m, p.y_m);
        if !boundary.contains(&at) && !geo::Intersects::intersects(&boundary, &at) {
            return Err(PlanError::Points(crate::error::PointsError::Value {
                file: String::new(),
                place: point,
                reason: format!("({:.1}, {:.1}) m lies outside the area's boundary", p.x_m, p.y_m),
            }));
        }
    }
    Ok(())
}

/// A scenario made concrete: its grid, bases, depots and start cells.
#[derive(Debug, Clone)]
pub struct Prepared {
    /// The tessellation (with the depots of the bases outside the area).
    pub grid: Arc<Grid>,
    /// The bases, each with its UAVs.
    pub bases: Vec<Base>,
    /// Each UAV's depot, and the cells the bases occupy.
    pub depots: Depots,
    /// One start cell per UAV (`starts[i]` is UAV `i`'s, one it reaches
    /// from its base: [`pair_with_fleet`]); in a points mission, each
    /// UAV's depot (it has no start cell).
    pub starts: Vec<CellId>,
    /// Every UAV as the fleet gives it (`uavs[i]` flies from `starts[i]`).
    pub uavs: Vec<Uav>,
    /// Time at a base between two sorties, seconds.
    pub turnaround_s: f64,
}

impl Prepared {
    /// Places `uavs` at `bases` (each base's `uavs` listing its own) over
    /// `grid`: the start cells around each base, paired with its UAVs so
    /// that each reaches its own, and every cell checked to be in reach.
    pub fn place(grid: Arc<Grid>, bases: Vec<Base>, uavs: Vec<Uav>, turnaround_s: f64) -> Result<Prepared, PlanError> {
        Prepared::place_closing(grid, bases, uavs, turnaround_s, &[])
    }

    /// Like [`Prepared::place`], the cells of `closed` not to be visited
    /// either (a re-plan's cells already flown): the planners then plan the
    /// other cells only, as they leave out the bases' cells.
    pub fn place_closing(
        grid: Arc<Grid>,
        bases: Vec<Base>,
        uavs: Vec<Uav>,
        turnaround_s: f64,
        closed: &[CellId],
    ) -> Result<Prepared, PlanError> {
        let mut home = vec![0; uavs.len()];
        for base in &bases {
            for &u in &base.uavs {
                if let Some(h) = home.get_mut(u) {
                    *h = base.id;
                }
            }
        }
        let occupied = bases.iter().filter_map(|b| b.cell).chain(closed.iter().copied()).collect();
        let depots = Depots::new(home, occupied);
        crate::sortie::check_bases_reach(&grid, &bases, &uavs)?;
        // A points mission has no start cells: each UAV starts from its base.
        let starts = if grid.is_points() {
            depots.homes().to_vec()
        } else {
            crate::starts::starts_at_bases(&grid, &bases, &depots, &uavs)?
        };
        crate::sortie::check_reachable(&grid, &depots, &starts, &uavs)?;
        Ok(Prepared { grid, bases, depots, starts, uavs, turnaround_s })
    }

    /// The first base's depot: the paper's sink for one base.
    pub fn sink(&self) -> CellId {
        self.depots.first()
    }

    /// The same grid and bases flown by `uavs` UAVs of `scenario`'s fleet
    /// (their bases and start cells chosen again).
    pub fn flying(&self, scenario: &Scenario, uavs: usize) -> Result<Prepared, PlanError> {
        crate::starts::check_uav_count(uavs)?;
        let fleet = scenario.fleet.resolve(uavs, &scenario.mission)?;
        let names: Vec<&str> = self.bases.iter().map(|b| b.name.as_str()).collect();
        // A smaller fleet than the scenario's spreads evenly (its counts per base are for all UAVs).
        let base_of = if uavs == scenario.uavs {
            scenario.base_of_uavs(&names, fleet.len())?
        } else {
            crate::base::base_of_uavs(&names, fleet.len(), &[], &[])?
        };
        let mut bases = self.bases.clone();
        for (k, base) in bases.iter_mut().enumerate() {
            base.uavs = base_of.iter().enumerate().filter(|&(_, &b)| b == k).map(|(u, _)| u).collect();
        }
        Prepared::place(Arc::clone(&self.grid), bases, fleet, self.turnaround_s)
    }
}
