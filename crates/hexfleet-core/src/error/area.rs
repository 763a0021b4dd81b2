//! Errors of area files and area polygons.

/// Why an area (boundary or no-fly zones) is refused. Every message names what is wrong and where.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AreaError {
    /// The file is bigger than the stated limit.
    #[error("{file}: {size} bytes, more than the limit of {limit} bytes")]
    TooLarge {
        /// The file's name as the user gave it.
        file: String,
        /// The file's size, bytes.
        size: usize,
        /// The largest size accepted, bytes.
        limit: usize,
    },
    /// Neither GeoJSON nor KML.
    #[error("{file}: not a GeoJSON or KML file ({reason})")]
    UnknownFormat {
        /// The file's name as the user gave it.
        file: String,
        /// What was found instead.
        reason: String,
    },
    /// The text does not parse; line and column are 1-based.
    #[error("{file}: line {line}, column {column}: {message}")]
    Syntax {
        /// The file's name as the user gave it.
        file: String,
        /// Line of the problem, from 1.
        line: usize,
        /// Column of the problem in characters, from 1.
        column: usize,
        /// What is wrong there.
        message: String,
    },
    /// A geometry that is not a polygon.
    #[error("{file}: {place} is a {kind}; only Polygon and MultiPolygon areas are supported")]
    UnsupportedGeometry {
        /// The file's name as the user gave it.
        file: String,
        /// Where the geometry is, e.g. `feature 3 ("Road")`.
        place: String,
        /// What it is, e.g. `LineString` or `null geometry`.
        kind: String,
    },
    /// A bases file without a point.
    #[error("{file}: no point found (a bases file holds GeoJSON Points or KML Placemarks with a Point and a name)")]
    NoPoint {
        /// The file's name as the user gave it.
        file: String,
    },
    /// Nothing to plan.
    #[error("{file}: no polygon found")]
    NoPolygon {
        /// The file's name as the user gave it.
        file: String,
    },
    /// A ring is unusable. `place` is e.g. "boundary polygon 1, outer ring" or
    /// "no-fly zone 3, hole 1" or "area.geojson: feature 2, polygon 1, outer ring".
    #[error("{place} {reason}")]
    Ring {
        /// The ring, e.g. `area.geojson: feature 2, polygon 1, outer ring`.
        place: String,
        /// What is wrong with it, e.g. `crosses itself near 2.35210, 48.85660`.
        reason: String,
    },
    /// The allowed region is empty.
    #[error("the boundary lies entirely inside no-fly zones")]
    AllNoFly,
}
