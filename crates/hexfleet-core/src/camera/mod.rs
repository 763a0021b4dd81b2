//! Cameras: the cell size from a camera, a photo at every cell.
//!
//! A [`Camera`] is a sensor (width × height, mm), a focal length (mm), an
//! image size (px) and the shortest interval between two photos. At a
//! height `h` above the ground its photo covers a ground footprint of
//! `W = h · sensor_w / f` by `H = h · sensor_h / f` metres, and one pixel
//! covers the ground sampling distance `GSD = h · max(sensor_w / image_w,
//! sensor_h / image_h) / f` (the coarser axis for non-square pixels).
//!
//! **The cell radius.** A [`CameraSetting`] asks for a side overlap `s`
//! (between photos side by side across the image's width) and a front
//! overlap `o` (along its height). The hexagon of each cell must fit inside
//! the footprint shrunk to `a = W (1 − s)` by `b = H (1 − o)`; then any two
//! neighbouring photos overlap by at least the requested fractions. The
//! lattice's hexagons are pointy-top (a vertex towards local +y, `2r` tall
//! and `√3 r` wide), so the camera's yaw takes one of two orientations:
//!
//! - [`Orientation::WidthAlongX`]: the image's width along local x (the
//!   nose towards local +y): `r = min(a / √3, b / 2)`;
//! - [`Orientation::WidthAlongY`]: the image's width along local y (the
//!   nose towards local +x): `r = min(a / 2, b / √3)`;
//!
//! and the larger radius is taken (`WidthAlongX` on a tie). A landscape
//! 4:3 sensor at equal overlaps fits the larger hexagon with its width
//! along y: `r = H (1 − o) / √3`.
//!
//! A target GSD gives the height instead: `h = GSD · f / max(sensor_w /
//! image_w, sensor_h / image_h)`, within [`crate::limits::ALTITUDE_M`].
//! Every cell's photo is nadir (gimbal pitch −90° unless set), at the
//! lattice-aligned yaw, and the hover over each cell is at least the
//! camera's interval.

mod presets;

use glam::DVec2;
use serde::{Deserialize, Serialize};

pub use presets::{PRESETS_JSON, parse_camera, preset, presets};

use crate::error::{CameraError, PlanError};
use crate::fleet::Uav;
use crate::limits;

/// The values DJI's WPML gives a drone and its camera (`droneEnumValue`,
/// `droneSubEnumValue`, `payloadEnumValue`, `payloadSubEnumValue`).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct DjiModel {
    /// `wpml:droneEnumValue`.
    pub drone: u32,
    /// `wpml:droneSubEnumValue`.
    pub drone_sub: u32,
    /// `wpml:payloadEnumValue`.
    pub payload: u32,
    /// `wpml:payloadSubEnumValue`.
    pub payload_sub: u32,
    /// The lens each photo is taken with (`wpml:payloadLensIndex`, e.g.
    /// `wide`) on a payload with several; absent: the payload's default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lens: Option<String>,
}

/// A camera's published figures.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Camera {
    /// Its short name (the preset's key on the command line).
    pub name: String,
    /// Its name for people.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub label: String,
    /// Sensor width, millimetres.
    pub sensor_width_mm: f64,
    /// Sensor height, millimetres.
    pub sensor_height_mm: f64,
    /// Focal length (the real one, not the 35 mm equivalent), millimetres.
    pub focal_length_mm: f64,
    /// Image width, pixels.
    pub image_width_px: u32,
    /// Image height, pixels.
    pub image_height_px: u32,
    /// Shortest time between two photos, seconds.
    pub min_interval_s: f64,
    /// Average size of one image, megabytes (for the storage estimate; 0: unknown).
    #[serde(default)]
    pub image_mb: f64,
    /// DJI's WPML values for the drone and camera (DJI payloads only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dji: Option<DjiModel>,
    /// Where the figures come from.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub source: String,
}

impl Camera {
    /// Checks every figure, naming the first that is not positive.
    pub fn validate(&self) -> Result<(), CameraError> {
        let figures = [
            ("sensor_width_mm", self.sensor_width_mm),
            ("sensor_height_mm", self.sensor_height_mm),
            ("focal_length_mm", self.focal_length_mm),
            ("image_width_px", f64::from(self.image_width_px)),
            ("image_height_px", f64::from(self.image_height_px)),
        ];
        for (field, value) in figures {
            if !(value.is_finite() && value > 0.0) {
                return Err(CameraError::NotPositive { camera: self.name.clone(), field, value });
            }
        }
        let checks = [("min_interval_s", self.min_interval_s), ("image_mb", self.image_mb)];
        for (field, value) in checks {
            if !(value.is_finite() && value >= 0.0) {
                return Err(CameraError::NotPositive { camera: self.name.clone(), field, value });
            }
        }
        Ok(())
    }

    /// Metres of ground per pixel per metre of height (the coarser axis).
    fn gsd_per_m(&self) -> f64 {
        let w = self.sensor_width_mm / f64::from(self.image_width_px);
        let h = self.sensor_height_mm / f64::from(self.image_height_px);
        w.max(h) / self.focal_length_mm
    }

    /// The ground sampling distance at `agl_m` above the ground, cm/px.
    pub fn gsd_cm(&self, agl_m: f64) -> f64 {
        self.gsd_per_m() * agl_m * 100.0
    }

    /// The height above the ground that gives `gsd_cm`, metres.
    pub fn altitude_for_gsd(&self, gsd_cm: f64) -> f64 {
        gsd_cm / 100.0 / self.gsd_per_m()
    }

    /// The ground footprint of a nadir photo at `agl_m`: (across the
    /// image's width, along its height), metres.
    pub fn footprint_m(&self, agl_m: f64) -> [f64; 2] {
        [agl_m * self.sensor_width_mm / self.focal_length_mm, agl_m * self.sensor_height_mm / self.focal_length_mm]
    }

    /// Its label, or its name without one.
    pub fn display_name(&self) -> &str {
        if self.label.is_empty() { &self.name } else { &self.label }
    }
}

/// How the camera's image lies on the lattice.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Orientation {
    /// The image's width along local x; the UAV's nose towards local +y.
    WidthAlongX,
    /// The image's width along local y; the UAV's nose towards local +x.
    WidthAlongY,
}

/// The largest hexagon a camera's photo holds at a height with an overlap.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Fit {
    /// The cell radius (circumradius), metres.
    pub radius_m: f64,
    /// The image's orientation on the lattice.
    pub orientation: Orientation,
}

/// The largest hexagon radius whose hexagon fits in the footprint
/// `footprint_m` shrunk by the overlaps, and the orientation that gives it
/// (the module's formula).
pub fn fit(footprint_m: [f64; 2], side: f64, front: f64) -> Fit {
    let sqrt3 = 3f64.sqrt();
    let a = footprint_m[0] * (1.0 - side);
    let b = footprint_m[1] * (1.0 - front);
    let along_x = (a / sqrt3).min(b / 2.0);
    let along_y = (a / 2.0).min(b / sqrt3);
    if along_y > along_x {
        Fit { radius_m: along_y, orientation: Orientation::WidthAlongY }
    } else {
        Fit { radius_m: along_x, orientation: Orientation::WidthAlongX }
    }
}

/// The overlap two neighbouring photos of cells of `radius_m` have, each
/// `footprint_m`: (side, front) fractions.
pub fn achieved_overlap(footprint_m: [f64; 2], radius_m: f64, orientation: Orientation) -> [f64; 2] {
    let (row, column) = (1.5 * radius_m, 3f64.sqrt() * radius_m);
    // Neighbours in a row are √3 r apart along x; rows are 1.5 r apart along y.
    let (across_width, along_height) = match orientation {
        Orientation::WidthAlongX => (column, row),
        Orientation::WidthAlongY => (row, column),
    };
    [1.0 - across_width / footprint_m[0], 1.0 - along_height / footprint_m[1]]
}

/// Gimbal pitch when none is given: straight down.
pub const NADIR_DEG: f64 = -90.0;

fn nadir() -> f64 {
    NADIR_DEG
}

/// A scenario's camera: the camera, a target GSD (or the mission's
/// altitude), the overlaps and the gimbal pitch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CameraSetting {
    /// The camera.
    pub camera: Camera,
    /// Target ground sampling distance, cm/px: the altitude follows from it
    /// (`None`: the mission's altitude gives the GSD).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gsd_cm: Option<f64>,
    /// Overlap of photos side by side (across the image's width), in `[0, 0.95)`.
    pub side_overlap: f64,
    /// Overlap of photos along the image's height, in `[0, 0.95)`.
    pub front_overlap: f64,
    /// Gimbal pitch at every photo, degrees (−90: nadir).
    #[serde(default = "nadir")]
    pub gimbal_pitch_deg: f64,
}

impl CameraSetting {
    /// `camera` at the mission's altitude, 70 % side and 80 % front overlap, nadir.
    pub fn new(camera: Camera) -> CameraSetting {
        CameraSetting { camera, gsd_cm: None, side_overlap: 0.7, front_overlap: 0.8, gimbal_pitch_deg: NADIR_DEG }
    }

    /// Checks the camera, the overlaps, the pitch and the GSD.
    pub fn validate(&self) -> Result<(), CameraError> {
        self.camera.validate()?;
        for (which, value) in [("side", self.side_overlap), ("front", self.front_overlap)] {
            if !(value.is_finite() && (0.0..0.95).contains(&value)) {
                return Err(CameraError::Overlap { which, value });
            }
        }
        if !(self.gimbal_pitch_deg.is_finite() && (-90.0..=30.0).contains(&self.gimbal_pitch_deg)) {
            return Err(CameraError::GimbalPitch { value: self.gimbal_pitch_deg });
        }
        if let Some(gsd_cm) = self.gsd_cm {
            if !(gsd_cm.is_finite() && gsd_cm > 0.0) {
                return Err(CameraError::NotPositive {
                    camera: self.camera.name.clone(),
                    field: "gsd_cm",
                    value: gsd_cm,
                });
            }
            let needed_m = self.camera.altitude_for_gsd(gsd_cm);
            if !limits::ALTITUDE_M.contains(&needed_m) {
                return Err(CameraError::GsdOutOfReach {
                    camera: self.camera.display_name().to_string(),
                    gsd_cm,
                    needed_m,
                    min_m: *limits::ALTITUDE_M.start(),
                    max_m: *limits::ALTITUDE_M.end(),
                });
            }
        }
        Ok(())
    }

    /// The height above the ground to fly: the target GSD's, or `mission_m`.
    pub fn altitude_m(&self, mission_m: f64) -> f64 {
        self.gsd_cm.map_or(mission_m, |gsd| self.camera.altitude_for_gsd(gsd))
    }

    /// The hexagon the camera's photo holds at `agl_m` with the overlaps.
    pub fn fit(&self, agl_m: f64) -> Fit {
        fit(self.camera.footprint_m(agl_m), self.side_overlap, self.front_overlap)
    }

    /// The compass heading of every photo (the UAV's yaw), degrees in
    /// `[-180, 180)` clockwise from north, for an area turned `heading_deg`
    /// (the mission's heading: local x points `90 + heading` from north).
    pub fn yaw_deg(orientation: Orientation, heading_deg: f64) -> f64 {
        let nose = match orientation {
            Orientation::WidthAlongX => heading_deg,
            Orientation::WidthAlongY => heading_deg + 90.0,
        };
        (nose + 180.0).rem_euclid(360.0) - 180.0
    }

    /// Checks that every UAV hovers at least the camera's interval.
    pub fn check_hover(&self, uavs: &[Uav]) -> Result<(), CameraError> {
        let interval_s = self.camera.min_interval_s;
        match uavs.iter().enumerate().find(|(_, u)| u.hover_s < interval_s) {
            Some((i, uav)) => Err(CameraError::HoverBelowInterval {
                who: if uav.name == format!("UAV {i}") { uav.name.clone() } else { format!("UAV {i} ({})", uav.name) },
                hover_s: uav.hover_s,
                camera: self.camera.display_name().to_string(),
                interval_s,
            }),
            None => Ok(()),
        }
    }
}

/// Applies a scenario's camera: the altitude from the target GSD, the
/// radius from the camera at that altitude. Returns `(altitude, radius)`.
pub fn derive(setting: &CameraSetting, mission_altitude_m: f64) -> Result<(f64, f64), PlanError> {
    setting.validate()?;
    let altitude_m = setting.altitude_m(mission_altitude_m);
    limits::check("altitude_m", altitude_m, &limits::ALTITUDE_M, " m")?;
    let radius_m = setting.fit(altitude_m).radius_m;
    limits::check("radius_m", radius_m, &limits::RADIUS_M, " m")?;
    Ok((altitude_m, radius_m))
}

/// Checks a scenario's camera against its altitude and radius: the
/// radius must be the camera's (to a part in a billion).
pub fn check(setting: &CameraSetting, altitude_m: f64, radius_m: f64) -> Result<(), PlanError> {
    let (altitude, derived) = derive(setting, altitude_m)?;
    if (altitude - altitude_m).abs() > 1e-9 * altitude.max(1.0) {
        return Err(PlanError::InvalidValue {
            field: "altitude_m",
            value: altitude_m,
            reason: format!("the camera's target GSD gives {altitude:.4} m"),
        });
    }
    if (derived - radius_m).abs() > 1e-9 * derived.max(1.0) {
        return Err(CameraError::RadiusMismatch { given: radius_m, derived, altitude_m }.into());
    }
    Ok(())
}

/// The ground footprint of a nadir photo taken over `centre` at `agl_m`
/// above the ground, as four corners in the local frame (counter-clockwise).
pub fn footprint(setting: &CameraSetting, orientation: Orientation, centre: DVec2, agl_m: f64) -> [DVec2; 4] {
    let [w, h] = setting.camera.footprint_m(agl_m);
    let half = match orientation {
        Orientation::WidthAlongX => DVec2::new(w, h) / 2.0,
        Orientation::WidthAlongY => DVec2::new(h, w) / 2.0,
    };
    [
        centre + DVec2::new(-half.x, -half.y),
        centre + DVec2::new(half.x, -half.y),
        centre + DVec2::new(half.x, half.y),
        centre + DVec2::new(-half.x, half.y),
    ]
}
