//! Errors of the planning core.

use thiserror::Error;

mod area;
mod camera;
mod points;
mod replan;
mod terrain;
pub use area::AreaError;
pub use camera::CameraError;
pub use points::PointsError;
pub use replan::ReplanError;
pub use terrain::TerrainError;

/// Everything that can go wrong when a scenario is turned into a plan.
///
/// Each variant names the input that is wrong, so that a front end can show
/// one clear line to the user.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum PlanError {
    /// A numeric input is not a finite number or is out of its range.
    #[error("invalid {field}: {value} ({reason})")]
    InvalidValue {
        /// The name of the input, as the user knows it (`radius_m`, `length_m`, ...).
        field: &'static str,
        /// The value as given.
        value: f64,
        /// Why it is refused.
        reason: String,
    },
    /// The tessellation would hold more cells than allowed.
    #[error(
        "the area would hold about {estimated} cells, more than the limit of {max_cells}; use a larger radius or a smaller area"
    )]
    TooManyCells {
        /// Estimated number of cells.
        estimated: u64,
        /// The configured cap.
        max_cells: usize,
    },
    /// The area holds no cell at all.
    #[error("the area {length_m} m × {width_m} m holds no cell of radius {radius_m} m")]
    EmptyGrid {
        /// Area length (x) in metres.
        length_m: f64,
        /// Area width (y) in metres.
        width_m: f64,
        /// Cell radius in metres.
        radius_m: f64,
    },
    /// A polygon area holds no cell at all.
    #[error("the area holds no cell of radius {radius_m} m (is it smaller than one cell?)")]
    EmptyArea {
        /// Cell radius in metres.
        radius_m: f64,
    },
    /// A polygon area or its no-fly zones are unusable.
    #[error("invalid area: {0}")]
    Area(#[from] AreaError),
    /// The elevation model cannot be read or flown over.
    #[error("terrain: {0}")]
    Terrain(#[from] TerrainError),
    /// A points mission's points are unusable.
    #[error("{0}")]
    Points(#[from] PointsError),
    /// The camera or the survey setting is unusable.
    #[error("camera: {0}")]
    Camera(#[from] CameraError),
    /// A base (launch site) is unusable: it names the base.
    #[error("invalid base {name}: {reason}")]
    Base {
        /// The base's name.
        name: String,
        /// Why it is refused.
        reason: String,
    },
    /// The sink lies in a no-fly zone.
    #[error("invalid sink: {0}")]
    SinkInNoFly(String),
    /// The sink cell id does not exist.
    #[error("invalid sink: cell {sink} does not exist (the grid has cells 0 to {last})")]
    NoSuchSink {
        /// The requested sink.
        sink: u32,
        /// The highest cell id of the grid.
        last: u32,
    },
    /// A UAV cannot reach even its start cell within its usable endurance.
    #[error("invalid endurance: {0}")]
    StartOutOfReach(String),
    /// The fleet (a fleet file, or a UAV of the fleet table) is unusable.
    #[error("invalid fleet: {0}")]
    Fleet(String),
    /// The wind is unusable, or a UAV cannot fly in it.
    #[error("wind: {0}")]
    Wind(String),
    /// No UAV of the fleet can reach a cell and come back within its usable endurance.
    #[error(
        "cell {cell} is {distance_m:.0} m from the sink: a sortie to it takes at least {needed_s:.0} s, more than any UAV's usable endurance (at best {usable_s:.0} s); it needs an endurance of at least {endurance_s:.0} s"
    )]
    OutOfEndurance {
        /// The cell no UAV reaches.
        cell: u32,
        /// Its flown distance from the sink, metres.
        distance_m: f64,
        /// The shortest sortie to it (out, hover, back) over the fleet, seconds.
        needed_s: f64,
        /// The largest usable endurance of the fleet, seconds.
        usable_s: f64,
        /// The endurance (before the reserve) the quickest UAV would need, seconds.
        endurance_s: f64,
    },
    /// The number of UAVs is out of range.
    #[error("invalid uavs: {uavs} ({reason})")]
    InvalidUavCount {
        /// The requested number of UAVs.
        uavs: usize,
        /// Why it is refused.
        reason: String,
    },
}

/// Why a plan file could not be loaded.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum LoadError {
    /// The text is not valid JSON for a plan.
    #[error("line {line}, column {column}: {message}")]
    Syntax {
        /// 1-based line of the error.
        line: usize,
        /// 1-based column of the error.
        column: usize,
        /// What the parser expected.
        message: String,
    },
    /// The file was written by an unknown schema version.
    #[error("unsupported schema_version {found} (this build reads versions 1 to {supported})")]
    Version {
        /// The version in the file.
        found: u64,
        /// The version this build reads.
        supported: u32,
    },
    /// The scenario in the file is invalid.
    #[error("scenario: {0}")]
    Scenario(#[from] PlanError),
    /// A field holds a value that does not fit the rest of the plan.
    #[error("{field}: {reason}")]
    Field {
        /// The JSON path of the field.
        field: String,
        /// What is wrong with it.
        reason: String,
    },
}
