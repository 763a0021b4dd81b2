//! Errors of polygon areas (temporary; replaced by the parser's version).
#![allow(missing_docs)]

/// Why an area (boundary or no-fly zones) is refused. Every message names what is wrong and where.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum AreaError {
    #[error("{file}: {size} bytes, more than the limit of {limit} bytes")]
    TooLarge { file: String, size: usize, limit: usize },
    #[error("{file}: not a GeoJSON or KML file ({reason})")]
    UnknownFormat { file: String, reason: String },
    #[error("{file}: line {line}, column {column}: {message}")]
    Syntax { file: String, line: usize, column: usize, message: String },
    #[error("{file}: {place} is a {kind}; only Polygon and MultiPolygon areas are supported")]
    UnsupportedGeometry { file: String, place: String, kind: String },
    #[error("{file}: no polygon found")]
    NoPolygon { file: String },
    #[error("{place} {reason}")]
    Ring { place: String, reason: String },
    #[error("the boundary lies entirely inside no-fly zones")]
    AllNoFly,
}
