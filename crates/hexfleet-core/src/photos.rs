//! A plan's photos: one per cell, what they cover, and how many per UAV
//! and sortie (from its camera, [`crate::camera`]).

use serde::Serialize;

use crate::camera::{CameraSetting, Orientation, achieved_overlap};
use crate::plan::Plan;

/// The photo figures of a plan made with a camera.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Photos {
    /// The camera's name.
    pub camera: String,
    /// The flight height above the ground the radius was derived at, metres.
    pub altitude_m: f64,
    /// The ground sampling distance there, cm/px.
    pub gsd_cm: f64,
    /// The finest and coarsest GSD over every cell (they differ over
    /// terrain in altitude mode `base`), cm/px.
    pub gsd_range_cm: [f64; 2],
    /// A photo's ground footprint at `altitude_m`: across the image's
    /// width, along its height, metres.
    pub footprint_m: [f64; 2],
    /// The cell radius, metres.
    pub radius_m: f64,
    /// The image's orientation on the lattice.
    pub orientation: Orientation,
    /// Every photo's compass heading, degrees.
    pub yaw_deg: f64,
    /// The gimbal pitch, degrees.
    pub gimbal_pitch_deg: f64,
    /// The side and front overlap of neighbouring photos at `altitude_m`.
    pub overlap: [f64; 2],
    /// The lowest side and front overlap over every cell's height above the ground.
    pub lowest_overlap: [f64; 2],
    /// The side and front overlap asked for.
    pub asked_overlap: [f64; 2],
    /// Photos in all (one per cell).
    pub photos: usize,
    /// Photos per UAV.
    pub per_uav: Vec<usize>,
    /// Photos per sortie of each UAV.
    pub per_sortie: Vec<Vec<usize>>,
    /// Estimated storage for every photo, megabytes (0 when the camera gives no image size).
    pub storage_mb: f64,
}

impl Photos {
    /// Whether some photo overlaps its neighbours less than asked: over
    /// ground higher than the base's in altitude mode `base`, where the
    /// photos come closer to the ground than the radius was derived at.
    pub fn short_of_overlap(&self) -> bool {
        self.lowest_overlap.iter().zip(&self.asked_overlap).any(|(low, asked)| *low < asked - 1e-9)
    }
}

/// The photo figures of `plan`, or `None` for a plan without a camera.
pub fn photos(plan: &Plan) -> Option<Photos> {
    let setting = plan.scenario.camera.as_ref()?;
    let camera = &setting.camera;
    let altitude_m = plan.scenario.mission.altitude_m;
    let fit = setting.fit(altitude_m);
    let radius_m = plan.scenario.radius_m;
    let footprint_m = camera.footprint_m(altitude_m);
    let per_sortie: Vec<Vec<usize>> =
        plan.sorties.iter().map(|list| list.iter().map(|s| s.len().saturating_sub(1)).collect()).collect();
    let per_uav: Vec<usize> = per_sortie.iter().map(|l| l.iter().sum()).collect();
    let photos: usize = per_uav.iter().sum();
    let heights: Vec<f64> = match &plan.terrain {
        Some(record) => {
            plan.owner.iter().zip(&record.cell_agl_m).filter(|(o, _)| o.is_some()).map(|(_, &h)| h).collect()
        }
        None => vec![altitude_m],
    };
    let (low, high) = heights.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| (l.min(x), h.max(x)));
    let (low, high) = if low.is_finite() { (low, high) } else { (altitude_m, altitude_m) };
    let lowest_overlap = achieved_overlap(camera.footprint_m(low), radius_m, fit.orientation);
    Some(Photos {
        camera: camera.display_name().to_string(),
        altitude_m,
        gsd_cm: camera.gsd_cm(altitude_m),
        gsd_range_cm: [camera.gsd_cm(low), camera.gsd_cm(high)],
        footprint_m,
        radius_m,
        orientation: fit.orientation,
        yaw_deg: CameraSetting::yaw_deg(fit.orientation, plan.scenario.mission.heading_deg),
        gimbal_pitch_deg: setting.gimbal_pitch_deg,
        overlap: achieved_overlap(footprint_m, radius_m, fit.orientation),
        lowest_overlap,
        asked_overlap: [setting.side_overlap, setting.front_overlap],
        photos,
        per_uav,
        per_sortie,
        storage_mb: camera.image_mb * photos as f64,
    })
}
