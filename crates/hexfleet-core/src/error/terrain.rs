//! Why an elevation model cannot be read or flown over.

/// A DEM that cannot be read, does not cover the mission, or a terrain
/// setting out of range: each names what is wrong and where.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TerrainError {
    /// The file is not a DEM this build reads, or is damaged.
    #[error("{file}: {reason}")]
    File {
        /// The file's name.
        file: String,
        /// What is wrong with it.
        reason: String,
    },
    /// Points of the mission lie outside every DEM tile.
    #[error(
        "the elevation model does not cover {what}: latitudes {south:.5}° to {north:.5}°, longitudes {west:.5}° to {east:.5}° are missing (the model covers {covered})"
    )]
    NotCovered {
        /// What is not covered ("cell 12 and 40 more cells", "base depot").
        what: String,
        /// The missing extent's southern edge, degrees.
        south: f64,
        /// Its northern edge, degrees.
        north: f64,
        /// Its western edge, degrees.
        west: f64,
        /// Its eastern edge, degrees.
        east: f64,
        /// What the tiles cover, in words.
        covered: String,
    },
    /// A sample under a waypoint or a leg is the DEM's nodata value.
    #[error("the elevation model has no height (nodata) under {what} at {lat:.6}°, {lon:.6}°")]
    NoData {
        /// The waypoint or leg ("cell 12", "the leg from cell 3 to cell 4 of UAV 1").
        what: String,
        /// Latitude of the first such point, degrees.
        lat: f64,
        /// Its longitude, degrees.
        lon: f64,
    },
    /// A terrain setting is out of range or contradicts another.
    #[error("{0}")]
    Setting(String),
    /// Flying above the base, a waypoint would be too close to the ground.
    #[error(
        "cell {cell}: flying {altitude_m:.1} m above its base puts it {clearance_m:.1} m above the ground there, less than the {needed_m:.1} m the clearance rule asks (fly above the ground instead: altitude mode agl)"
    )]
    BelowClearance {
        /// The cell.
        cell: u32,
        /// The flight altitude above the base, metres.
        altitude_m: f64,
        /// Its height above the terrain, metres.
        clearance_m: f64,
        /// AGL − tolerance, metres.
        needed_m: f64,
    },
    /// A cell that no sortie can fly once its climbs are counted.
    #[error(
        "cell {cell} cannot be flown by {uav} within its usable endurance once the climbs are counted: {time_s:.1} s for a sortie to it alone, {usable_s:.1} s usable"
    )]
    OutOfEndurance {
        /// The cell.
        cell: u32,
        /// The UAV's name.
        uav: String,
        /// The flight time of a sortie to that cell alone, seconds.
        time_s: f64,
        /// The usable endurance, seconds.
        usable_s: f64,
    },
}
