//! Points of interest: a mission over a list of points (sensor nodes,
//! turbines, poles, well heads) instead of an area's cells.
//!
//! Each point is visited exactly once, as a cell is: the grid of a points
//! mission ([`crate::grid::Grid::from_points`]) holds the points as its
//! "cells", so bases, fleets, endurance, sorties, schedules and exports
//! work unchanged. What differs:
//! - **Neighbourhood**: the paper's methods grow regions over neighbouring
//!   cells; between points the neighbours are the Gabriel graph of the
//!   points' Delaunay triangulation ([`graph`], triangulated by the `spade`
//!   crate): two points are neighbours when no other point lies in the
//!   circle whose diameter joins them. On a hexagonal lattice it is exactly
//!   the hexagonal adjacency (the lattice's triangles are equilateral; the
//!   long hull edges of its ragged sides are not Gabriel edges), so the
//!   methods are the same there.
//! - **No start cells**: each UAV starts from its base
//!   ([`crate::assign::points_cluster`]).
//! - **The balanced method** solves the min-max multiple TSP over the
//!   points ([`minmax`], run by [`crate::assign::points_balanced`]).
//! - **Lower bound**: the lattice bound does not hold; [`graph::PointGraph::total_bound_m`]
//!   gives the one used (a minimum spanning tree bound) and the plan
//!   reports the gap to it.

pub mod file;
pub mod graph;
pub mod minmax;

use glam::DVec2;
use serde::{Deserialize, Serialize};

use crate::error::PointsError;

/// Most points a mission may hold.
pub const MAX_POINTS: usize = 200_000;

/// Largest distance of a point from the local frame's origin, metres.
pub const MAX_OFFSET_M: f64 = 1_000_000.0;

/// Two points closer than this are the same position, metres.
pub const SAME_POSITION_M: f64 = 0.01;

/// One point of interest, in the local frame.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PointOfInterest {
    /// Local x (east before the heading), metres.
    pub x_m: f64,
    /// Local y (north before the heading), metres.
    pub y_m: f64,
    /// Its name, if the file gives one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// How long to hover there, seconds (the UAV type's hover where not given).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hover_s: Option<f64>,
}

impl PointOfInterest {
    /// Where it is.
    pub fn position(&self) -> DVec2 {
        DVec2::new(self.x_m, self.y_m)
    }
}

/// How a point is named in messages: `point 3 ("Pump A")`, 1-based.
pub fn label(index: usize, name: Option<&str>) -> String {
    match name {
        Some(name) => format!("point {} ({name:?})", index + 1),
        None => format!("point {}", index + 1),
    }
}

/// Checks a list of points: one at least, at most [`MAX_POINTS`], finite
/// coordinates within [`MAX_OFFSET_M`], hovers within their limits, and no
/// two at the same position (the error names both).
pub fn validate(points: &[PointOfInterest]) -> Result<(), PointsError> {
    if points.is_empty() {
        return Err(PointsError::Empty { file: String::new() });
    }
    if points.len() > MAX_POINTS {
        return Err(PointsError::TooMany { count: points.len(), limit: MAX_POINTS });
    }
    for (i, p) in points.iter().enumerate() {
        let place = || label(i, p.name.as_deref());
        for (axis, v) in [("x_m", p.x_m), ("y_m", p.y_m)] {
            if !v.is_finite() || v.abs() > MAX_OFFSET_M {
                return Err(PointsError::Value {
                    file: String::new(),
                    place: place(),
                    reason: format!("{axis} {v} is not a number within ±{MAX_OFFSET_M} m"),
                });
            }
        }
        if let Some(h) = p.hover_s
            && !(h.is_finite() && crate::limits::HOVER_S.contains(&h))
        {
            return Err(PointsError::Value {
                file: String::new(),
                place: place(),
                reason: format!(
                    "hover_s {h} is not within {} to {} s",
                    crate::limits::HOVER_S.start(),
                    crate::limits::HOVER_S.end()
                ),
            });
        }
    }
    check_duplicates(points)
}

/// Refuses two points closer than [`SAME_POSITION_M`], naming both.
fn check_duplicates(points: &[PointOfInterest]) -> Result<(), PointsError> {
    let mut order: Vec<usize> = (0..points.len()).collect();
    order.sort_by(|&a, &b| points[a].x_m.total_cmp(&points[b].x_m).then(a.cmp(&b)));
    for (k, &a) in order.iter().enumerate() {
        for &b in &order[k + 1..] {
            if points[b].x_m - points[a].x_m >= SAME_POSITION_M {
                break;
            }
            if points[a].position().distance(points[b].position()) < SAME_POSITION_M {
                let (first, second) = (a.min(b), a.max(b));
                return Err(PointsError::Duplicate {
                    first: label(first, points[first].name.as_deref()),
                    second: label(second, points[second].name.as_deref()),
                    x_m: points[first].x_m,
                    y_m: points[first].y_m,
                });
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(x: f64, y: f64, name: &str) -> PointOfInterest {
        PointOfInterest { x_m: x, y_m: y, name: Some(name.into()), hover_s: None }
    }

    #[test]
    fn duplicates_name_both_points() {
        let error = validate(&[at(0.0, 0.0, "A"), at(5.0, 1.0, "B"), at(0.001, 0.0, "C")]).unwrap_err();
        let text = error.to_string();
        assert!(text.contains("point 1 (\"A\")") && text.contains("point 3 (\"C\")"), "{text}");
        assert!(validate(&[at(0.0, 0.0, "A"), at(0.02, 0.0, "B")]).is_ok());
    }

    #[test]
    fn bad_values_are_named() {
        let text = validate(&[at(0.0, 0.0, "A"), at(f64::NAN, 0.0, "B")]).unwrap_err().to_string();
        assert!(text.contains("point 2 (\"B\")") && text.contains("x_m NaN"), "{text}");
        let text = validate(&[at(0.0, 2e6, "A")]).unwrap_err().to_string();
        assert!(text.contains("y_m 2000000"), "{text}");
        let hover = PointOfInterest { hover_s: Some(-1.0), ..at(0.0, 0.0, "H") };
        assert!(validate(&[hover]).unwrap_err().to_string().contains("hover_s -1"));
        assert!(matches!(validate(&[]), Err(PointsError::Empty { .. })));
    }
}
