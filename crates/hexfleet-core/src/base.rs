//! Bases: the launch sites the UAVs take off from and land at.
//!
//! A base has a name and a place: a cell id (the paper's sink), a WGS84
//! `LAT,LON`, or local `x,y` metres. A base whose place lies in a cell of
//! the area occupies that cell: the UAVs take off from the cell's point and
//! never visit the cell, as the paper's sink. A base outside the area
//! occupies none: its depot is an id past the last cell
//! ([`crate::grid::Grid::add_depot`]) at the base's own point.

use glam::DVec2;
use serde::{Deserialize, Serialize};

use crate::cells::CellId;
use crate::error::PlanError;
use crate::geo::{GeoFrame, LatLon};
use crate::grid::Grid;
use crate::mission::Mission;

/// Most bases a scenario may have.
pub const MAX_BASES: usize = 64;

/// Where a base is, as the user gives it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Place {
    /// A cell of the area, by id.
    Cell(CellId),
    /// A WGS84 position, degrees.
    LatLon {
        /// Latitude, degrees north.
        lat_deg: f64,
        /// Longitude, degrees east.
        lon_deg: f64,
    },
    /// A point of the local frame, metres (x east, y north before the heading).
    Local {
        /// x, metres.
        x_m: f64,
        /// y, metres.
        y_m: f64,
    },
}

/// The interval between two movements on a pad where none is given, seconds.
pub const DEFAULT_PAD_INTERVAL_S: f64 = 30.0;

/// A base's landing pads: how many UAVs may take off or land at once.
///
/// Each take-off and each landing holds one pad for `interval_s`: two
/// movements on one pad (take-off or landing) are at least that far
/// apart, and at most `count` happen within any such stretch. The battery
/// swap is made beside the pads.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pads {
    /// Number of pads (1 or more).
    pub count: u32,
    /// Minimum interval between two movements on one pad, seconds.
    pub interval_s: f64,
}

impl Pads {
    /// Checks the count and the interval.
    pub fn validate(&self) -> Result<(), PlanError> {
        if !(1..=crate::limits::MAX_PADS).contains(&self.count) {
            return Err(PlanError::InvalidValue {
                field: "pads.count",
                value: f64::from(self.count),
                reason: format!("must be within 1 to {}", crate::limits::MAX_PADS),
            });
        }
        crate::limits::check("pads.interval_s", self.interval_s, &crate::limits::PAD_INTERVAL_S, " s")?;
        Ok(())
    }

    /// Parses `COUNT` or `COUNT:INTERVAL_S` (`1:30`: one pad, 30 s between
    /// two movements on it; a count alone takes 30 s).
    pub fn parse(text: &str) -> Result<Pads, PlanError> {
        let bad = || PlanError::InvalidValue {
            field: "pads",
            value: f64::NAN,
            reason: format!("{text:?} is not COUNT or COUNT:INTERVAL_S"),
        };
        let (count, interval) = text.split_once(':').map_or((text, None), |(c, i)| (c, Some(i)));
        let count = count.trim().parse::<u32>().map_err(|_| bad())?;
        let interval_s = interval.map_or(Ok(DEFAULT_PAD_INTERVAL_S), |i| i.trim().parse::<f64>()).map_err(|_| bad())?;
        let pads = Pads { count, interval_s };
        pads.validate()?;
        Ok(pads)
    }
}

/// A base as the user gives it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BaseSpec {
    /// What the team calls it (unique in a scenario).
    pub name: String,
    /// Where it is.
    pub at: Place,
    /// Its landing pads; `None`: the scenario's ([`crate::Scenario::pads`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pads: Option<Pads>,
}

/// A base resolved against a grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Base {
    /// Its name.
    pub name: String,
    /// The id tours and sorties start with: the base's cell inside the
    /// area; past the last cell (`cells + k` for the `k`-th base outside)
    /// outside it.
    pub id: CellId,
    /// The cell it occupies (`None` outside the area).
    pub cell: Option<CellId>,
    /// Where the UAVs take off, local metres (x).
    pub x_m: f64,
    /// Where the UAVs take off, local metres (y).
    pub y_m: f64,
    /// The UAVs that fly from it, by index.
    pub uavs: Vec<usize>,
    /// Its landing pads (`None`: as many UAVs as need to take off or land
    /// at once).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pads: Option<Pads>,
}

impl Base {
    /// The take-off point, local metres.
    pub fn point(&self) -> DVec2 {
        DVec2::new(self.x_m, self.y_m)
    }
}

/// The name a base gets when none is given: `base 1`, `base 2`, ...
pub fn default_name(index: usize) -> String {
    format!("base {}", index + 1)
}

/// Reads a base from `CELL[@NAME]`, `LAT,LON[@NAME]` or `xy:X,Y[@NAME]`;
/// `index` numbers an unnamed one.
///
/// ```
/// use hexfleet_core::base::{parse_base, Place};
/// assert_eq!(parse_base("46@north", 0).unwrap().at, Place::Cell(46));
/// assert_eq!(parse_base("xy:-50,20", 1).unwrap().name, "base 2");
/// assert!(parse_base("91,10", 0).is_err());
/// ```
pub fn parse_base(text: &str, index: usize) -> Result<BaseSpec, PlanError> {
    let (place, name) = match text.rsplit_once('@') {
        Some((place, name)) => (place.trim(), name.trim().to_string()),
        None => (text.trim(), default_name(index)),
    };
    let bad = |reason: String| PlanError::Base { name: name.clone(), reason };
    if name.is_empty() || name.chars().count() > crate::fleet::MAX_NAME_CHARS {
        return Err(bad(format!("a name has 1 to {} characters", crate::fleet::MAX_NAME_CHARS)));
    }
    let pair = |s: &str| -> Result<(f64, f64), PlanError> {
        let (a, b) = s.split_once(',').ok_or_else(|| bad(format!("{s:?} is not two numbers A,B")))?;
        let number = |v: &str| v.trim().parse::<f64>().ok().filter(|x| x.is_finite());
        match (number(a), number(b)) {
            (Some(a), Some(b)) => Ok((a, b)),
            _ => Err(bad(format!("{s:?} is not two numbers A,B"))),
        }
    };
    let at = if let Some(xy) = place.strip_prefix("xy:") {
        let (x_m, y_m) = pair(xy)?;
        Place::Local { x_m, y_m }
    } else if place.contains(',') {
        let (lat_deg, lon_deg) = pair(place)?;
        Place::LatLon { lat_deg, lon_deg }
    } else {
        let cell =
            place.parse::<CellId>().map_err(|_| bad(format!("{place:?} is not a cell id, LAT,LON or xy:X,Y")))?;
        Place::Cell(cell)
    };
    let spec = BaseSpec { name, at, pads: None };
    spec.validate()?;
    Ok(spec)
}

impl BaseSpec {
    /// Checks the name and the numbers (not the place against an area).
    pub fn validate(&self) -> Result<(), PlanError> {
        let bad = |reason: &str| PlanError::Base { name: self.name.clone(), reason: reason.into() };
        if self.name.trim().is_empty() || self.name.chars().count() > crate::fleet::MAX_NAME_CHARS {
            return Err(bad("a name has 1 to 64 characters"));
        }
        if let Some(pads) = &self.pads {
            pads.validate().map_err(|e| bad(&e.to_string()))?;
        }
        match self.at {
            Place::Cell(_) => Ok(()),
            Place::LatLon { lat_deg, lon_deg } => {
                if !(lat_deg.is_finite() && (-90.0..=90.0).contains(&lat_deg)) {
                    return Err(bad("its latitude lies outside −90° to 90°"));
                }
                if !(lon_deg.is_finite() && (-180.0..=180.0).contains(&lon_deg)) {
                    return Err(bad("its longitude lies outside −180° to 180°"));
                }
                Ok(())
            }
            Place::Local { x_m, y_m } => {
                let far = crate::limits::MAX_BASE_OFFSET_M;
                if !(x_m.is_finite() && y_m.is_finite()) || x_m.abs() > far || y_m.abs() > far {
                    return Err(bad("its local x and y must be numbers within 1,000 km of the origin"));
                }
                Ok(())
            }
        }
    }

    /// The base's point in the local frame of `mission`, and the cell of
    /// `grid` it lies in, if any.
    fn locate(&self, grid: &Grid, mission: &Mission) -> Result<(DVec2, Option<CellId>), PlanError> {
        // A points mission's base never takes a point's place: it is a depot of its own.
        let inside = |p: DVec2| if grid.is_points() { None } else { grid.locate(p) };
        match self.at {
            Place::Cell(_) if grid.is_points() => Err(PlanError::Base {
                name: self.name.clone(),
                reason: "a points mission's base is a LAT,LON or xy:X,Y place, not a cell".into(),
            }),
            Place::Cell(cell) => {
                if cell as usize >= grid.len() {
                    return Err(PlanError::Base {
                        name: self.name.clone(),
                        reason: format!("cell {cell} does not exist (the grid has cells 0 to {})", grid.len() - 1),
                    });
                }
                Ok((grid.point(cell), Some(cell)))
            }
            Place::LatLon { lat_deg, lon_deg } => {
                let p = GeoFrame::new(mission).to_local(LatLon { lat_deg, lon_deg });
                Ok((p, inside(p)))
            }
            Place::Local { x_m, y_m } => {
                let p = DVec2::new(x_m, y_m);
                Ok((p, inside(p)))
            }
        }
    }
}

/// The bases of a scenario resolved against `grid` (whose depots outside
/// the area it adds): each base inside the area at its cell's point, each
/// outside at its own; `uavs` assigned in order by [`base_of_uavs`]. A base
/// in a no-fly zone, two bases at one place or in one cell are refused.
/// A base without pads of its own gets `pads`.
pub fn resolve(
    specs: &[BaseSpec],
    grid: &mut Grid,
    mission: &Mission,
    base_of_uav: &[usize],
    pads: Option<Pads>,
) -> Result<Vec<Base>, PlanError> {
    let mut bases: Vec<Base> = Vec::with_capacity(specs.len());
    for (k, spec) in specs.iter().enumerate() {
        spec.validate()?;
        let bad = |reason: String| PlanError::Base { name: spec.name.clone(), reason };
        if specs[..k].iter().any(|s| s.name == spec.name) {
            return Err(bad("two bases have this name".into()));
        }
        let (point, cell) = spec.locate(grid, mission)?;
        let point = cell.map_or(point, |c| grid.point(c));
        if let Some(area) = grid.area()
            && area.router().inside(point)
        {
            return Err(bad("it lies in a no-fly zone".into()));
        }
        if let Some(other) =
            bases.iter().find(|b| (cell.is_some() && b.cell == cell) || b.point().distance(point) < 1e-6)
        {
            let place = cell.map_or_else(|| "the same place".to_string(), |c| format!("cell {c}"));
            return Err(bad(format!("it is at {place} as base {}", other.name)));
        }
        let uavs = base_of_uav.iter().enumerate().filter(|&(_, &b)| b == k).map(|(u, _)| u).collect();
        bases.push(Base {
            name: spec.name.clone(),
            id: cell.unwrap_or(0),
            cell,
            x_m: point.x,
            y_m: point.y,
            uavs,
            pads: spec.pads.or(pads),
        });
    }
    for base in bases.iter_mut().filter(|b| b.cell.is_none()) {
        base.id = grid.add_depot(base.point());
    }
    Ok(bases)
}

/// The base (an index into `names`) of each of `count` UAVs: a fleet
/// file's entries name theirs (`named[k]`); the others, and a uniform fleet's, spread as evenly as
/// possible over the bases in order (`per_base` fixes the counts of a
/// uniform fleet instead: UAVs 0 to `per_base[0] − 1` fly from the first
/// base, and so on).
pub fn base_of_uavs(
    names: &[&str],
    count: usize,
    named: &[Option<String>],
    per_base: &[usize],
) -> Result<Vec<usize>, PlanError> {
    let n = names.len().max(1);
    if !per_base.is_empty() {
        if per_base.len() != n {
            return Err(PlanError::Base {
                name: names.first().map_or_else(|| default_name(0), |b| (*b).to_string()),
                reason: format!("uavs_per_base gives {} counts for {n} bases", per_base.len()),
            });
        }
        let sum: usize = per_base.iter().sum();
        if sum != count {
            return Err(PlanError::InvalidUavCount {
                uavs: count,
                reason: format!("uavs_per_base {per_base:?} adds up to {sum} UAVs, the fleet has {count}"),
            });
        }
        return Ok(per_base.iter().enumerate().flat_map(|(b, &k)| std::iter::repeat_n(b, k)).collect());
    }
    let mut base: Vec<Option<usize>> = vec![None; count];
    for (k, name) in named.iter().enumerate().take(count) {
        if let Some(name) = name {
            let Some(b) = names.iter().position(|s| s == name) else {
                return Err(PlanError::Fleet(format!("UAV {k} names base {name:?}, which is not one of {names:?}")));
            };
            base[k] = Some(b);
        }
    }
    let free = base.iter().filter(|b| b.is_none()).count();
    // The unnamed UAVs in consecutive blocks: the first bases take one more.
    let mut quota: Vec<usize> = (0..n).map(|b| free / n + usize::from(b < free % n)).collect();
    let mut next = 0;
    Ok(base
        .into_iter()
        .map(|b| {
            b.unwrap_or_else(|| {
                while next + 1 < n && quota[next] == 0 {
                    next += 1;
                }
                quota[next] = quota[next].saturating_sub(1);
                next
            })
        })
        .collect())
}
