//! Why a camera setting cannot be used.

/// A camera, a survey setting or a preset that cannot be used: each names
/// the value and what would work.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CameraError {
    /// A camera figure is not a positive finite number.
    #[error("camera {camera}: {field} must be a positive number, not {value}")]
    NotPositive {
        /// The camera's name.
        camera: String,
        /// The figure (`focal_length_mm`, `sensor_width_mm`, ...).
        field: &'static str,
        /// The value given.
        value: f64,
    },
    /// An overlap outside `[0, 0.95)`.
    #[error("{which} overlap {value} is outside [0, 0.95): give a fraction such as 0.7")]
    Overlap {
        /// `side` or `front`.
        which: &'static str,
        /// The value given.
        value: f64,
    },
    /// A gimbal pitch outside −90° … +30°.
    #[error("gimbal pitch {value}° is outside -90° to 30° (-90° looks straight down)")]
    GimbalPitch {
        /// The value given, degrees.
        value: f64,
    },
    /// A target GSD the camera reaches only outside the altitude limits.
    #[error(
        "a GSD of {gsd_cm} cm/px needs the {camera} at {needed_m:.2} m above the ground, outside the altitude limits {min_m} to {max_m} m"
    )]
    GsdOutOfReach {
        /// The camera's name.
        camera: String,
        /// The target GSD, cm/px.
        gsd_cm: f64,
        /// The altitude it would need, metres.
        needed_m: f64,
        /// The lowest altitude allowed, metres.
        min_m: f64,
        /// The highest altitude allowed, metres.
        max_m: f64,
    },
    /// A preset name that is not in the list.
    #[error("unknown camera {name:?}; the presets are: {known}")]
    UnknownPreset {
        /// The name given.
        name: String,
        /// Every preset's name, comma-separated.
        known: String,
    },
    /// A hover time too short to take the photo.
    #[error(
        "{who} hovers {hover_s} s over a cell, less than the {camera}'s {interval_s} s between photos: raise the hover time"
    )]
    HoverBelowInterval {
        /// Which UAV or type (`the mission`, `UAV type "fast"`).
        who: String,
        /// Its hover time, seconds.
        hover_s: f64,
        /// The camera's name.
        camera: String,
        /// The camera's minimum interval, seconds.
        interval_s: f64,
    },
    /// The scenario's radius is not the one its camera gives.
    #[error(
        "radius_m {given} m is not the {derived:.4} m the camera gives at {altitude_m} m with its overlap (the radius follows from the camera; leave it out or set it to the derived value)"
    )]
    RadiusMismatch {
        /// The radius in the scenario, metres.
        given: f64,
        /// The radius the camera gives, metres.
        derived: f64,
        /// The altitude above the ground, metres.
        altitude_m: f64,
    },
    /// A camera file that cannot be read.
    #[error("camera file {file}: {reason}")]
    File {
        /// The file's name.
        file: String,
        /// What is wrong with it.
        reason: String,
    },
}
