//! Errors of points files and point lists.

/// Why a list of points of interest is refused. Every message names the
/// row, feature or point that is wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PointsError {
    /// The file (or the scenario's list) holds no point.
    #[error(
        "{}no point found (a points file holds GeoJSON Points, KML Placemarks with a Point, or CSV rows)",
        file_prefix(file)
    )]
    Empty {
        /// The file's name as the user gave it (empty for a scenario's list).
        file: String,
    },
    /// A geometry that is not a point.
    #[error("{file}: {place} is a {kind}; a points file holds only Point and MultiPoint geometries")]
    NotAPoint {
        /// The file's name as the user gave it.
        file: String,
        /// Where it is, e.g. `feature 3 ("Pump")`.
        place: String,
        /// What it is, e.g. `LineString`.
        kind: String,
    },
    /// A CSV file whose header is none of the known ones.
    #[error(
        "{file}: unknown CSV header {header:?}; the first line must be `lat,lon` or `x_m,y_m`, optionally followed by `name` and `hover_s`"
    )]
    UnknownHeader {
        /// The file's name as the user gave it.
        file: String,
        /// The header as found.
        header: String,
    },
    /// A row, feature or point with an unusable value.
    #[error("{}{place}: {reason}", file_prefix(file))]
    Value {
        /// The file's name (empty for a scenario's list).
        file: String,
        /// Where, e.g. `row 4` or `feature 2`.
        place: String,
        /// What is wrong.
        reason: String,
    },
    /// Two points at the same position.
    #[error("{first} and {second} are at the same position ({x_m:.2}, {y_m:.2}) m; remove one of them")]
    Duplicate {
        /// The first point, e.g. `point 3 ("Pump A")`.
        first: String,
        /// The second point.
        second: String,
        /// Where, local x (metres).
        x_m: f64,
        /// Where, local y (metres).
        y_m: f64,
    },
    /// More points than the planner takes.
    #[error("{count} points, more than the limit of {limit}")]
    TooMany {
        /// Points given.
        count: usize,
        /// The largest number accepted.
        limit: usize,
    },
    /// A point lies in a no-fly zone.
    #[error("{point} lies in a no-fly zone")]
    InNoFly {
        /// The point, e.g. `point 3 ("Pump A")`.
        point: String,
    },
    /// The file cannot be read as text or parsed at all.
    #[error("{0}")]
    File(String),
}

/// `"FILE: "`, or nothing for a scenario's own list.
fn file_prefix(file: &str) -> String {
    if file.is_empty() { String::new() } else { format!("{file}: ") }
}
