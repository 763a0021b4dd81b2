//! Tessellation of a rectangular area into hexagonal cells.
//!
//! Cells are pointy-top hexagons of circumradius `r` whose centres lie on a
//! triangular lattice with neighbour spacing `d = √3·r`. Rows run along x with
//! a pitch of `1.5·r`; odd rows are shifted by `d/2`. Every cell has integer
//! *doubled* lattice coordinates `(hx, row)` with `hx ≡ row (mod 2)`: its
//! centre is `origin + (hx·d/2, row·1.5·r)`. Exact integer arithmetic on those
//! coordinates gives exact distance comparisons and ties (see
//! [`Grid::lattice_dist2`]), which keeps every algorithm deterministic.
//!
//! Two layouts exist ([`Layout`]):
//! - [`Layout::Paper`] reproduces the paper's numbering: the lattice is anchored
//!   at `(d/2, r/2)` (the first hexagon's left side lies on `x = 0`) and a cell
//!   exists when its centre lies in the closed rectangle. For squares of
//!   200…400 m at `r = 20 m` this gives 39, 63, 85, 120 and 161 cells.
//! - [`Layout::Cover`] keeps every hexagon that meets the rectangle with a
//!   positive area, so every point of the rectangle lies in a kept hexagon and
//!   hence within `r` of its centre. The lattice offset is searched on a
//!   16 × 16 grid of phases and the offset with the fewest cells wins.
//!
//! Cells are numbered row-major from the southernmost row, west to east.

use std::sync::Arc;

use glam::DVec2;
use serde::{Deserialize, Serialize};

use crate::area::flown::AreaGrid;
use crate::area::tessellate::{Lattice, tessellate};
use crate::area::{AreaError, LocalArea, Router};
pub use crate::cells::{CellId, Layout};
use crate::depots::Depots;
use crate::error::PlanError;
use crate::limits;
use crate::points::graph::PointGraph;

/// Default cap on the number of cells a grid may hold ([`crate::limits::MAX_CELLS`]).
pub const DEFAULT_MAX_CELLS: usize = crate::limits::MAX_CELLS;

/// Number of lattice phases tried per axis by the cover layout.
const COVER_PHASES: u32 = 16;

/// The inputs of a tessellation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GridSpec {
    /// Extent of the area along x (east), in metres.
    pub length_m: f64,
    /// Extent of the area along y (north), in metres.
    pub width_m: f64,
    /// Hexagon circumradius (the sensing range), in metres.
    pub radius_m: f64,
    /// Lattice layout.
    pub layout: Layout,
}

/// Doubled lattice coordinates of a cell: centre = origin + (hx·d/2, row·1.5·r).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct LatticePos {
    /// Doubled column: even on even rows, odd on odd rows.
    pub hx: i32,
    /// Lattice row.
    pub row: i32,
}

impl LatticePos {
    /// The six neighbour offsets, counter-clockwise from east.
    pub const NEIGHBOUR_OFFSETS: [(i32, i32); 6] = [(2, 0), (1, 1), (-1, 1), (-2, 0), (-1, -1), (1, -1)];

    /// Squared distance to `other` in units of `(d/2)²`: `Δhx² + 3·Δrow²`.
    pub fn dist2(self, other: LatticePos) -> i64 {
        let dx = i64::from(self.hx - other.hx);
        let dy = i64::from(self.row - other.row);
        dx * dx + 3 * dy * dy
    }

    /// Hexagonal (step) distance to `other`.
    pub fn hex_distance(self, other: LatticePos) -> u32 {
        let dcol = (self.hx - other.hx).unsigned_abs();
        let drow = (self.row - other.row).unsigned_abs();
        drow + dcol.saturating_sub(drow) / 2
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Row {
    /// Doubled column of the row's first cell.
    hx_first: i32,
    /// Number of cells in the row.
    len: u32,
    /// Id of the row's first cell.
    first: CellId,
    /// Whether the row's cells are consecutive lattice positions (no gaps).
    dense: bool,
}

/// A tessellated area: cell centres, lattice coordinates, adjacency and picking.
#[derive(Debug, Clone, PartialEq)]
pub struct Grid {
    spec: GridSpec,
    spacing_m: f64,
    origin: DVec2,
    row_first: i32,
    rows: Vec<Row>,
    lattice: Vec<LatticePos>,
    /// Every cell's centre, then the points of the depots outside the area.
    centres: Vec<DVec2>,
    /// Number of cells (the depots outside the area follow them in `centres`).
    cells: usize,
    area: Option<Arc<AreaGrid>>,
    /// South-west corner of the area's bounding box (zero for a rectangle).
    origin_of_bounds: DVec2,
    /// The largest distance between a cell's centre and its point (zero
    /// for a rectangle; see [`Grid::min_leg_m`]).
    leg_shift_m: f64,
    /// The sum of those distances over every cell (zero for a rectangle;
    /// see [`Grid::lattice_lower_bound_m`]).
    shift_total_m: f64,
    /// A points mission's neighbourhood ([`Grid::from_points`]); `None` on a lattice.
    graph: Option<Arc<PointGraph>>,
    /// A points mission's own hover at each point (NaN: the UAV's), where
    /// any point gives one ([`Grid::with_hovers`]).
    hovers: Option<Arc<[f64]>>,
}

impl Grid {
    /// Tessellates the area with the default cap of [`DEFAULT_MAX_CELLS`] cells.
    ///
    /// ```
    /// use hexfleet_core::grid::{Grid, GridSpec, Layout};
    /// let spec = GridSpec { length_m: 300.0, width_m: 300.0, radius_m: 20.0, layout: Layout::Paper };
    /// let grid = Grid::new(&spec).unwrap();
    /// assert_eq!(grid.len(), 85);
    /// ```
    pub fn new(spec: &GridSpec) -> Result<Grid, PlanError> {
        Grid::with_max_cells(spec, DEFAULT_MAX_CELLS)
    }

    /// Tessellates the area, refusing to hold more than `max_cells` cells.
    ///
    /// Runs in O(cells + rows); the cover layout adds O(256 · rows) for its
    /// phase search.
    pub fn with_max_cells(spec: &GridSpec, max_cells: usize) -> Result<Grid, PlanError> {
        let length_m = limits::check("length_m", spec.length_m, &limits::SIDE_M, " m")?;
        let width_m = limits::check("width_m", spec.width_m, &limits::SIDE_M, " m")?;
        let radius_m = limits::check("radius_m", spec.radius_m, &limits::RADIUS_M, " m")?;
        let spacing_m = 3f64.sqrt() * radius_m;
        let pitch_m = 1.5 * radius_m;
        let estimated = (length_m / spacing_m + 2.0) * (width_m / pitch_m + 2.0);
        if !estimated.is_finite() || estimated > max_cells as f64 {
            return Err(PlanError::TooManyCells {
                estimated: if estimated.is_finite() { estimated as u64 } else { u64::MAX },
                max_cells,
            });
        }
        let geometry = Geometry { length_m, width_m, radius_m, spacing_m, pitch_m };
        let (origin, row_first, counts) = match spec.layout {
            Layout::Paper => geometry.paper_rows(),
            Layout::Cover => geometry.cover_rows(),
        };
        let total: u64 = counts.iter().map(|&(_, len)| u64::from(len)).sum();
        if total == 0 {
            return Err(PlanError::EmptyGrid { length_m, width_m, radius_m });
        }
        if total > max_cells as u64 {
            return Err(PlanError::TooManyCells { estimated: total, max_cells });
        }
        let rows: Vec<Vec<i32>> =
            counts.iter().map(|&(hx_first, len)| (0..len as i32).map(|k| hx_first + 2 * k).collect()).collect();
        Ok(Grid::from_lattice(*spec, &Lattice { origin, row_first, rows }))
    }

    fn from_lattice(spec: GridSpec, lattice_rows: &Lattice) -> Grid {
        let spacing_m = 3f64.sqrt() * spec.radius_m;
        let pitch_m = 1.5 * spec.radius_m;
        let total: usize = lattice_rows.rows.iter().map(Vec::len).sum();
        let mut rows = Vec::with_capacity(lattice_rows.rows.len());
        let mut lattice = Vec::with_capacity(total);
        let mut centres = Vec::with_capacity(total);
        let origin = lattice_rows.origin;
        for (index, hxs) in lattice_rows.rows.iter().enumerate() {
            let row = lattice_rows.row_first + index as i32;
            let hx_first = hxs.first().copied().unwrap_or(row.rem_euclid(2));
            let dense = hxs.last().is_none_or(|&last| last - hx_first == 2 * (hxs.len() as i32 - 1));
            rows.push(Row { hx_first, len: hxs.len() as u32, first: lattice.len() as CellId, dense });
            for &hx in hxs {
                let pos = LatticePos { hx, row };
                lattice.push(pos);
                centres.push(origin + DVec2::new(f64::from(hx) * (spacing_m / 2.0), f64::from(row) * pitch_m));
            }
        }
        Grid {
            spec,
            spacing_m,
            origin,
            row_first: lattice_rows.row_first,
            rows,
            lattice,
            cells: centres.len(),
            centres,
            area: None,
            origin_of_bounds: DVec2::ZERO,
            leg_shift_m: 0.0,
            shift_total_m: 0.0,
            graph: None,
            hovers: None,
        }
    }

    /// The grid of a points mission: each point is a "cell" (its id its
    /// index), visited over its position; the neighbours are the points'
    /// Gabriel graph ([`crate::points::graph`]), there are no lattice rows,
    /// and `radius_m` is the sensing range drawn around each point. The
    /// points must be valid ([`crate::points::validate`]).
    pub fn from_points(points: &[DVec2], radius_m: f64) -> Result<Grid, PlanError> {
        Grid::from_points_in(points, radius_m, None)
    }

    /// Like [`Grid::from_points`], within a polygon area whose no-fly
    /// zones the legs fly around (`local`; the points must lie outside the
    /// zones: [`crate::scenario::Scenario::prepare`] checks).
    pub fn from_points_in(points: &[DVec2], radius_m: f64, local: Option<&LocalArea>) -> Result<Grid, PlanError> {
        let radius_m = limits::check("radius_m", radius_m, &limits::RADIUS_M, " m")?;
        if points.is_empty() {
            return Err(PlanError::Points(crate::error::PointsError::Empty { file: String::new() }));
        }
        let graph = PointGraph::new(points)?;
        let (lo, hi) =
            points.iter().fold((DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)), |(lo, hi), &p| {
                (lo.min(p), hi.max(p))
            });
        let extent = hi - lo;
        let spec = GridSpec { length_m: extent.x, width_m: extent.y, radius_m, layout: Layout::Paper };
        // The typical distance between neighbouring points (the tours' bucket size).
        let typical = (extent.x.max(radius_m) * extent.y.max(radius_m) / points.len() as f64).sqrt();
        let mut grid = Grid {
            spec,
            spacing_m: typical.max(1e-3),
            origin: DVec2::ZERO,
            row_first: 0,
            rows: Vec::new(),
            lattice: Vec::with_capacity(points.len()),
            centres: points.to_vec(),
            cells: points.len(),
            area: None,
            origin_of_bounds: lo,
            leg_shift_m: 0.0,
            shift_total_m: 0.0,
            graph: Some(Arc::new(graph)),
            hovers: None,
        };
        grid.lattice = points.iter().map(|&p| grid.lattice_of(p)).collect();
        if let Some(local) = local {
            let router = Router::new(local.zones())?;
            let clearance = if router.is_empty() {
                vec![f64::INFINITY; points.len()]
            } else {
                points.iter().map(|&p| router.clearance(p)).collect()
            };
            grid.area = Some(Arc::new(AreaGrid::new(local.clone(), router, points.to_vec(), clearance)));
        }
        Ok(grid)
    }

    /// This grid with each cell's own hover, seconds (`None`: the UAV's);
    /// nothing changes where none is given.
    #[must_use]
    pub fn with_hovers(mut self, hovers: &[Option<f64>]) -> Grid {
        if hovers.iter().any(Option::is_some) {
            self.hovers = Some(hovers.iter().map(|h| h.unwrap_or(f64::NAN)).collect());
        }
        self
    }

    /// The hover `cell` asks for itself (a point's `hover_s`), if any:
    /// it replaces the UAV's hover there.
    pub fn own_hover_s(&self, cell: CellId) -> Option<f64> {
        self.hovers.as_ref().and_then(|h| h.get(cell as usize).copied()).filter(|h| !h.is_nan())
    }

    /// Whether some cell asks for a hover of its own.
    pub fn has_own_hovers(&self) -> bool {
        self.hovers.is_some()
    }

    /// The shortest hover any cell asks for itself, if any does.
    pub fn shortest_own_hover_s(&self) -> Option<f64> {
        let h = self.hovers.as_ref()?;
        h.iter().copied().filter(|h| !h.is_nan()).reduce(f64::min)
    }

    /// Whether this is a points mission's grid ([`Grid::from_points`]).
    pub fn is_points(&self) -> bool {
        self.graph.is_some()
    }

    /// A points mission's neighbourhood graph.
    pub fn point_graph(&self) -> Option<&PointGraph> {
        self.graph.as_deref()
    }

    /// Tessellates a polygon area's allowed region (see
    /// [`crate::area::tessellate`]), refusing more than `max_cells` cells.
    ///
    /// The grid's [`GridSpec`] holds the region's bounding-box extents.
    pub fn from_area(local: &LocalArea, radius_m: f64, layout: Layout, max_cells: usize) -> Result<Grid, PlanError> {
        let radius_m = limits::check("radius_m", radius_m, &limits::RADIUS_M, " m")?;
        let allowed = local.allowed();
        let lattice = tessellate(&allowed, radius_m, layout, max_cells)?;
        let (lo, hi) = local.bounds();
        let spec = GridSpec { length_m: hi.x - lo.x, width_m: hi.y - lo.y, radius_m, layout };
        let mut grid = Grid::from_lattice(spec, &lattice);
        if grid.is_empty() {
            return Err(PlanError::EmptyArea { radius_m });
        }
        grid.origin_of_bounds = lo;
        let router = Router::new(local.zones())?;
        let points: Vec<DVec2> = grid
            .centres
            .iter()
            .map(|&c| {
                if !router.inside(c) {
                    return c;
                }
                router.just_outside(c)
            })
            .collect();
        let clearance = if router.is_empty() {
            vec![f64::INFINITY; points.len()]
        } else {
            points.iter().map(|&p| router.clearance(p)).collect()
        };
        grid.area = Some(Arc::new(AreaGrid::new(local.clone(), router, points, clearance)));
        let shifts: Vec<f64> = (0..grid.len() as CellId).map(|c| grid.shift_m(c)).collect();
        grid.leg_shift_m = shifts.iter().copied().fold(0.0, f64::max);
        grid.shift_total_m = shifts.iter().sum();
        Ok(grid)
    }

    /// The polygon area of this grid, if it is not a rectangle.
    pub fn area(&self) -> Option<&AreaGrid> {
        self.area.as_deref()
    }

    /// Where the UAV flies over `cell`: its centre, except for a cover cell
    /// whose centre lies in a no-fly zone (the nearest point of the zone's edge).
    pub fn point(&self, cell: CellId) -> DVec2 {
        match &self.area {
            Some(area) => area.point(cell),
            None => self.centres[cell as usize],
        }
    }

    /// The points where the flown leg from `a` to `b` bends around no-fly
    /// zones (empty when it is straight).
    pub fn leg_bends(&self, a: CellId, b: CellId) -> Vec<DVec2> {
        self.area.as_ref().map_or_else(Vec::new, |area| area.leg_bends(a, b))
    }

    /// The polygon area of this grid, shared.
    pub fn area_shared(&self) -> Option<Arc<AreaGrid>> {
        self.area.clone()
    }

    /// Checks that every cell can be reached from `sink` around the zones
    /// (a cell enclosed by a no-fly zone cannot).
    pub fn check_reachable(&self, sink: CellId) -> Result<(), PlanError> {
        let Some(area) = &self.area else { return Ok(()) };
        if area.router().is_empty() {
            return Ok(());
        }
        // Enclosed points lie in a zone's hole; only cells there need a test.
        let holes: Vec<geo::Polygon<f64>> = area
            .router()
            .zones()
            .iter()
            .flat_map(|z| z.interiors().iter().map(|h| geo::Polygon::new(h.clone(), Vec::new())))
            .collect();
        if holes.is_empty() {
            return Ok(());
        }
        // Two points can reach each other iff the same holes contain them
        // (holes of nested ring-shaped zones nest too).
        let holes_of = |p: DVec2| -> Vec<usize> {
            let point = geo::Point::new(p.x, p.y);
            (0..holes.len()).filter(|&h| geo::Contains::contains(&holes[h], &point)).collect()
        };
        let sink_holes = holes_of(self.point(sink));
        for cell in 0..self.len() as CellId {
            if holes_of(self.point(cell)) != sink_holes {
                return Err(PlanError::Area(AreaError::Ring {
                    place: format!("cell {cell}"),
                    reason: "cannot be reached from the sink: a no-fly zone encloses one of them".into(),
                }));
            }
        }
        Ok(())
    }

    /// The inputs this grid was built from.
    pub fn spec(&self) -> &GridSpec {
        &self.spec
    }

    /// Number of cells.
    pub fn len(&self) -> usize {
        self.cells
    }

    /// Whether the grid has no cell (never true for a built grid).
    pub fn is_empty(&self) -> bool {
        self.cells == 0
    }

    /// Adds the depot of a base outside the area at `point` and gives its
    /// id, past the last cell: [`Grid::point`], [`Grid::centre`] and
    /// [`Grid::distance_m`] (around the no-fly zones) answer for it as for
    /// a cell; it has no hexagon and no neighbours, and [`Grid::len`]
    /// still counts only the cells.
    pub fn add_depot(&mut self, point: DVec2) -> CellId {
        let id = self.centres.len() as CellId;
        self.centres.push(point);
        self.lattice.push(self.lattice_of(point));
        if let Some(area) = &mut self.area {
            Arc::make_mut(area).push_point(point);
        }
        id
    }

    /// Number of ids: the cells, then the depots outside the area.
    pub fn id_count(&self) -> usize {
        self.centres.len()
    }

    /// Whether `id` names a depot outside the area rather than a cell.
    pub fn is_outside_depot(&self, id: CellId) -> bool {
        id as usize >= self.cells
    }

    /// The depots outside the area, by id.
    pub fn depots(&self) -> impl Iterator<Item = (CellId, DVec2)> + '_ {
        self.centres[self.cells..].iter().enumerate().map(|(k, &p)| ((self.cells + k) as CellId, p))
    }

    /// Distance between adjacent centres, `d = √3·r`, in metres.
    pub fn spacing_m(&self) -> f64 {
        self.spacing_m
    }

    /// A lower bound on the length of any leg between two distinct cells'
    /// flown points: the spacing, less twice the largest distance between a
    /// cell's flown point and its centre (cover-layout cells of a polygon
    /// area fly a point inside the area).
    pub fn min_leg_m(&self) -> f64 {
        if self.is_points() {
            return 0.0;
        }
        (self.spacing_m - 2.0 * self.leg_shift_m).max(0.0)
    }

    /// How far `cell`'s point lies from its lattice centre (moved out of a
    /// no-fly zone; zero for a rectangle).
    pub fn shift_m(&self, cell: CellId) -> f64 {
        self.point(cell).distance(self.centres[cell as usize])
    }

    /// A lower bound on the whole length of `uavs` closed tours from `sink`
    /// through `tasks` other cells: each of the `tasks + uavs` legs joins
    /// two lattice centres at least a spacing apart, less the shifts of its
    /// two ends, and each cell ends two legs (the sink two per tour).
    pub fn lattice_lower_bound_m(&self, sink: CellId, tasks: usize, uavs: usize) -> f64 {
        if self.is_points() {
            return self.lattice_lower_bound_for(&Depots::single(sink, uavs), tasks, uavs);
        }
        let sink_shift = if (sink as usize) < self.len() { self.shift_m(sink) } else { 0.0 };
        let others = (self.shift_total_m - sink_shift).max(0.0);
        ((tasks + uavs) as f64 * self.spacing_m - 2.0 * others - 2.0 * uavs as f64 * sink_shift).max(0.0)
    }

    /// The lattice bound ([`Grid::lattice_lower_bound_m`]) for UAVs flying
    /// from `depots`. With one base inside the area it is that bound from
    /// its cell. Otherwise each of the `uavs` tours of `k ≥ 1` cells flies
    /// `k − 1` legs between cells, each at least the spacing less the
    /// shifts of its ends (each cell ends at most two), and two legs from
    /// and to its depot, each at least `δ`, the shortest distance from any
    /// depot to any cell's point: `(tasks − uavs)·d − 2·Σ shifts + 2·uavs·δ`.
    ///
    /// For a points mission it is the spanning bound of
    /// [`PointGraph::total_bound_m`]: `T + δ` (at least one tour flies;
    /// a UAV may stay on the ground).
    pub fn lattice_lower_bound_for(&self, depots: &Depots, tasks: usize, uavs: usize) -> f64 {
        let ids = depots.ids();
        if let Some(graph) = &self.graph {
            let homes: Vec<DVec2> = ids.iter().map(|&h| self.point(h)).collect();
            let (tree, delta) = graph.total_bound_m(self.centres(), &homes, &|p| !depots.occupies(p));
            return if tasks == 0 || uavs == 0 { 0.0 } else { tree + delta };
        }
        if let [only] = ids.as_slice()
            && (*only as usize) < self.len()
        {
            return self.lattice_lower_bound_m(*only, tasks, uavs);
        }
        let uavs = uavs.min(tasks);
        let delta = ids
            .iter()
            .map(|&h| {
                let p = self.point(h);
                (0..self.len() as CellId)
                    .filter(|&c| !depots.occupies(c))
                    .map(|c| self.point(c).distance(p))
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(f64::INFINITY, f64::min);
        let delta = if delta.is_finite() { delta } else { 0.0 };
        ((tasks - uavs) as f64 * self.spacing_m - 2.0 * self.shift_total_m + 2.0 * uavs as f64 * delta).max(0.0)
    }

    /// Hexagon circumradius in metres.
    pub fn radius_m(&self) -> f64 {
        self.spec.radius_m
    }

    /// Every cell centre, indexed by cell id.
    pub fn centres(&self) -> &[DVec2] {
        &self.centres[..self.cells]
    }

    /// Centre of `cell` in the area's frame (metres; x east, y north).
    pub fn centre(&self, cell: CellId) -> DVec2 {
        self.centres[cell as usize]
    }

    /// Lattice coordinates of `cell`.
    pub fn lattice_pos(&self, cell: CellId) -> LatticePos {
        self.lattice[cell as usize]
    }

    /// Flown distance between two cells in metres: the straight distance
    /// between their points, or around the no-fly zones where a straight leg
    /// would cross one (infinite when no leg exists).
    pub fn distance_m(&self, a: CellId, b: CellId) -> f64 {
        match &self.area {
            Some(area) => area.distance_m(a, b),
            None => self.centres[a as usize].distance(self.centres[b as usize]),
        }
    }

    /// Exact squared distance between two centres in units of `(d/2)²`.
    pub fn lattice_dist2(&self, a: CellId, b: CellId) -> i64 {
        self.lattice_pos(a).dist2(self.lattice_pos(b))
    }

    /// Number of lattice rows (some may be empty in narrow areas).
    pub fn row_count(&self) -> usize {
        self.rows.len()
    }

    /// The ids of the cells in lattice row `row` (west to east; empty if none).
    pub fn row_cells(&self, row: i32) -> std::ops::Range<CellId> {
        let Some(r) = usize::try_from(row - self.row_first).ok().and_then(|i| self.rows.get(i)) else {
            return 0..0;
        };
        r.first..r.first + r.len
    }

    /// World position of lattice position `(0, 0)`: the centre of the cell
    /// at `(hx, row)` is this plus `(hx·d/2, row·1.5·r)`.
    pub fn lattice_origin(&self) -> DVec2 {
        self.origin
    }

    /// The lowest lattice row of the grid.
    pub fn first_row(&self) -> i32 {
        self.row_first
    }

    /// The cell at lattice position `pos`, if the grid holds it.
    pub fn cell_at(&self, pos: LatticePos) -> Option<CellId> {
        let index = usize::try_from(pos.row - self.row_first).ok()?;
        let row = self.rows.get(index)?;
        let k = pos.hx - row.hx_first;
        if k < 0 || k % 2 != 0 {
            return None;
        }
        if row.dense {
            return (((k / 2) as u32) < row.len).then_some(row.first + (k / 2) as CellId);
        }
        let cells = &self.lattice[row.first as usize..(row.first + row.len) as usize];
        cells.binary_search_by_key(&pos.hx, |p| p.hx).ok().map(|i| row.first + i as CellId)
    }

    /// The cells adjacent to `cell` (centres `d` apart), counter-clockwise from east.
    /// Between points: their Gabriel neighbours, ascending.
    pub fn neighbours(&self, cell: CellId) -> impl Iterator<Item = CellId> + '_ {
        let pos = self.lattice_pos(cell);
        let (list, lattice): (&[CellId], bool) = match &self.graph {
            Some(graph) => (graph.neighbours(cell), false),
            None => (&[], true),
        };
        list.iter().copied().chain(
            LatticePos::NEIGHBOUR_OFFSETS
                .iter()
                .take(if lattice { 6 } else { 0 })
                .filter_map(move |&(dx, dy)| self.cell_at(LatticePos { hx: pos.hx + dx, row: pos.row + dy })),
        )
    }

    /// Whether two cells are adjacent (two points: Gabriel neighbours).
    pub fn adjacent(&self, a: CellId, b: CellId) -> bool {
        match &self.graph {
            Some(graph) => graph.adjacent(a, b),
            None => self.lattice_dist2(a, b) == 4,
        }
    }

    /// The cell whose hexagon contains `pos_in_world`, if the grid holds it.
    ///
    /// Runs in O(1) (cube rounding of the fractional axial coordinates).
    /// Between points: the nearest point within the radius (O(points)).
    pub fn locate(&self, pos_in_world: DVec2) -> Option<CellId> {
        if !pos_in_world.is_finite() {
            return None;
        }
        if self.is_points() {
            let near = self.nearest(pos_in_world);
            return (self.centre(near).distance(pos_in_world) <= self.spec.radius_m).then_some(near);
        }
        let pos = self.lattice_of(pos_in_world);
        if pos.hx.abs() > i32::MAX / 2 || pos.row.abs() > i32::MAX / 4 {
            return None;
        }
        self.cell_at(pos)
    }

    /// The lattice position whose hexagon contains `pos_in_world` (cube
    /// rounding of the fractional axial coordinates; saturating far away).
    fn lattice_of(&self, pos_in_world: DVec2) -> LatticePos {
        let radius = self.spec.radius_m;
        let rel = pos_in_world - self.origin;
        // Fractional cube coordinates (q, s, t) with q + s + t = 0.
        let frac_q = (3f64.sqrt() / 3.0 * rel.x - rel.y / 3.0) / radius;
        let frac_s = 2.0 / 3.0 * rel.y / radius;
        let frac_t = -frac_q - frac_s;
        let (mut rq, mut rs, rt) = (frac_q.round(), frac_s.round(), frac_t.round());
        let (dq, ds, dt) = ((rq - frac_q).abs(), (rs - frac_s).abs(), (rt - frac_t).abs());
        if dq > ds && dq > dt {
            rq = -rs - rt;
        } else if ds > dt {
            rs = -rq - rt;
        }
        let limit = f64::from(i32::MAX / 4);
        let (rq, rs) = (rq.clamp(-limit, limit), rs.clamp(-limit, limit));
        let row = rs as i32;
        LatticePos { hx: 2 * rq as i32 + row, row }
    }

    /// The cell whose centre is nearest to `pos_in_world` (ties: lowest id).
    pub fn nearest(&self, pos_in_world: DVec2) -> CellId {
        let mut best = 0;
        let mut best_d2 = f64::INFINITY;
        for (id, c) in self.centres().iter().enumerate() {
            let d2 = c.distance_squared(pos_in_world);
            if d2 < best_d2 {
                best_d2 = d2;
                best = id as CellId;
            }
        }
        best
    }

    /// The default sink: the cell nearest to the centre of the area's
    /// bounding box (of a polygon area, among the cells whose centre lies
    /// outside every no-fly zone).
    pub fn default_sink(&self) -> CellId {
        let target = self.origin_of_bounds + DVec2::new(self.spec.length_m / 2.0, self.spec.width_m / 2.0);
        let Some(area) = &self.area else { return self.nearest(target) };
        let mut best: Option<(f64, CellId)> = None;
        for (id, (c, p)) in self.centres().iter().zip(area.points()).enumerate() {
            let d2 = c.distance_squared(target);
            if c == p && best.is_none_or(|(b, _)| d2 < b) {
                best = Some((d2, id as CellId));
            }
        }
        best.map_or_else(|| self.nearest(target), |(_, id)| id)
    }

    /// The six corners of `cell`'s hexagon, counter-clockwise from the top.
    pub fn hexagon(&self, cell: CellId) -> [DVec2; 6] {
        let c = self.centre(cell);
        let r = self.spec.radius_m;
        // (A points grid's spacing is the points' typical one, not the hexagon's.)
        let h = if self.is_points() { 3f64.sqrt() * r / 2.0 } else { self.spacing_m / 2.0 };
        [
            c + DVec2::new(0.0, r),
            c + DVec2::new(-h, r / 2.0),
            c + DVec2::new(-h, -r / 2.0),
            c + DVec2::new(0.0, -r),
            c + DVec2::new(h, -r / 2.0),
            c + DVec2::new(h, r / 2.0),
        ]
    }
}

/// The measures shared by both layouts.
struct Geometry {
    length_m: f64,
    width_m: f64,
    radius_m: f64,
    spacing_m: f64,
    pitch_m: f64,
}

/// Lattice origin, first row index, and `(hx_first, len)` per row.
type RowPlan = (DVec2, i32, Vec<(i32, u32)>);

impl Geometry {
    fn eps(&self) -> f64 {
        1e-9 * self.length_m.max(self.width_m).max(self.radius_m)
    }

    /// Centres in the closed rectangle, lattice anchored at `(d/2, r/2)`, columns from 0.
    fn paper_rows(&self) -> RowPlan {
        let origin = DVec2::new(self.spacing_m / 2.0, self.radius_m / 2.0);
        let eps = self.eps();
        let mut rows = Vec::new();
        let mut row = 0;
        while origin.y + f64::from(row) * self.pitch_m <= self.width_m + eps {
            let parity = row % 2;
            let x_first = origin.x + f64::from(parity) * self.spacing_m / 2.0;
            let len = if x_first <= self.length_m + eps {
                ((self.length_m + eps - x_first) / self.spacing_m).floor() as u32 + 1
            } else {
                0
            };
            rows.push((parity, len));
            row += 1;
        }
        (origin, 0, rows)
    }

    /// Every hexagon meeting the rectangle with a positive area, for the best phase.
    fn cover_rows(&self) -> RowPlan {
        let mut best: Option<(u64, RowPlan)> = None;
        for a in 0..COVER_PHASES {
            for b in 0..COVER_PHASES {
                let origin = DVec2::new(
                    self.spacing_m * f64::from(a) / f64::from(COVER_PHASES),
                    self.pitch_m * f64::from(b) / f64::from(COVER_PHASES),
                );
                let plan = self.cover_rows_at(origin);
                let count: u64 = plan.2.iter().map(|&(_, len)| u64::from(len)).sum();
                if best.as_ref().is_none_or(|(c, _)| count < *c) {
                    best = Some((count, plan));
                }
            }
        }
        best.map_or_else(|| self.cover_rows_at(DVec2::ZERO), |(_, plan)| plan)
    }

    fn cover_rows_at(&self, origin: DVec2) -> RowPlan {
        let (r, d) = (self.radius_m, self.spacing_m);
        // First row whose hexagon reaches above y = 0: cy + r > 0.
        let mut row = ((-r - origin.y) / self.pitch_m).floor() as i32;
        while origin.y + f64::from(row) * self.pitch_m + r <= 0.0 {
            row += 1;
        }
        let row_first = row;
        let mut rows = Vec::new();
        loop {
            let cy = origin.y + f64::from(row) * self.pitch_m;
            if cy - r >= self.width_m {
                break;
            }
            // Widest half-width of the hexagon inside the band [0, W].
            let (ya, yb) = ((cy - r).max(0.0), (cy + r).min(self.width_m));
            let t = if cy < ya {
                ya - cy
            } else if cy > yb {
                cy - yb
            } else {
                0.0
            };
            let half_width = if t <= r / 2.0 { d / 2.0 } else { d * (r - t) / r };
            let parity = row.rem_euclid(2);
            let shift = origin.x + f64::from(parity) * d / 2.0;
            // Strictly inside (-hw, L + hw): q_min..=q_max.
            let q_min = ((-half_width - shift) / d).floor() as i32 + 1;
            let q_max = ((self.length_m + half_width - shift) / d).ceil() as i32 - 1;
            let len = if q_max >= q_min { (q_max - q_min + 1) as u32 } else { 0 };
            rows.push((2 * q_min + parity, len));
            row += 1;
        }
        (origin, row_first, rows)
    }
}
