//! The camera flags of `hexfleet plan` and the photo lines of its report.

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result, bail};
use hexfleet_core::Plan;
use hexfleet_core::camera::{CameraSetting, Orientation, parse_camera, preset};
use hexfleet_core::error::CameraError;

/// Largest camera file read, bytes.
const MAX_CAMERA_BYTES: u64 = 1 << 20;

/// Camera arguments of `hexfleet plan`.
#[derive(Debug, clap::Args)]
pub struct CameraArgs {
    /// Take a photo at every cell with this camera: a preset's name (an
    /// unknown name lists them) or a JSON file with the presets' fields.
    /// The cell radius then follows from the camera, the altitude and the
    /// overlap (it replaces --radius).
    #[arg(long, value_name = "NAME|FILE", conflicts_with = "radius")]
    pub camera: Option<String>,
    /// Target ground sampling distance, cm/px: the altitude follows from it
    /// (it replaces --altitude and --agl).
    #[arg(long, value_name = "CM", requires = "camera", conflicts_with_all = ["altitude", "agl"])]
    pub gsd: Option<f64>,
    /// Side and front overlap of neighbouring photos, fractions in [0, 0.95).
    #[arg(long, value_name = "SIDE,FRONT", requires = "camera", value_parser = parse_overlap)]
    pub overlap: Option<(f64, f64)>,
    /// Gimbal pitch at every photo, degrees (−90: straight down).
    #[arg(long, value_name = "DEG", requires = "camera", allow_hyphen_values = true)]
    pub gimbal_pitch: Option<f64>,
}

/// Parses `0.7,0.8`.
fn parse_overlap(text: &str) -> Result<(f64, f64)> {
    let Some((side, front)) = text.split_once(',') else { bail!("expected SIDE,FRONT, e.g. 0.7,0.8") };
    let side: f64 = side.trim().parse().with_context(|| format!("side overlap '{side}' is not a number"))?;
    let front: f64 = front.trim().parse().with_context(|| format!("front overlap '{front}' is not a number"))?;
    Ok((side, front))
}

impl CameraArgs {
    /// The camera setting, if --camera is given (reading a camera file).
    pub fn setting(&self) -> Result<Option<CameraSetting>> {
        let Some(name) = &self.camera else { return Ok(None) };
        let path = Path::new(name);
        let camera = if path.is_file() {
            let size = std::fs::metadata(path).with_context(|| format!("--camera: cannot read {name}"))?.len();
            if size > MAX_CAMERA_BYTES {
                bail!("--camera: {name}: {size} bytes, more than the limit of {MAX_CAMERA_BYTES} bytes");
            }
            let text = std::fs::read_to_string(path).with_context(|| format!("--camera: cannot read {name}"))?;
            parse_camera(name, &text).map_err(|e| anyhow::anyhow!("--camera: {e}"))?
        } else {
            preset(name).map_err(|e| anyhow::anyhow!("--camera: {e}"))?
        };
        let mut setting = CameraSetting::new(camera);
        setting.gsd_cm = self.gsd;
        if let Some((side, front)) = self.overlap {
            setting.side_overlap = side;
            setting.front_overlap = front;
        }
        if let Some(pitch) = self.gimbal_pitch {
            setting.gimbal_pitch_deg = pitch;
        }
        Ok(Some(setting))
    }
}

/// The command-line flag behind a camera error.
pub fn flag_for(err: &CameraError) -> &'static str {
    match err {
        CameraError::Overlap { .. } => "--overlap",
        CameraError::GsdOutOfReach { .. } | CameraError::NotPositive { field: "gsd_cm", .. } => "--gsd",
        CameraError::GimbalPitch { .. } => "--gimbal-pitch",
        CameraError::HoverBelowInterval { .. } => "--hover/--fleet",
        CameraError::RadiusMismatch { .. } => "--radius",
        CameraError::UnknownPreset { .. } | CameraError::File { .. } | CameraError::NotPositive { .. } => "--camera",
    }
}

/// The photo lines of a plan's report (nothing without a camera).
pub fn render(plan: &Plan) -> String {
    let mut out = String::new();
    let Some(p) = hexfleet_core::photos::photos(plan) else { return out };
    let _ = writeln!(out, "camera              {}", p.camera);
    let range = if (p.gsd_range_cm[1] - p.gsd_range_cm[0]).abs() > 1e-9 {
        format!(" ({:.2} to {:.2} over the terrain)", p.gsd_range_cm[0], p.gsd_range_cm[1])
    } else {
        String::new()
    };
    let _ = writeln!(out, "GSD                 {:.2} cm/px at {:.1} m above the ground{range}", p.gsd_cm, p.altitude_m);
    let along = match p.orientation {
        Orientation::WidthAlongX => "image width along x",
        Orientation::WidthAlongY => "image width along y",
    };
    let _ = writeln!(
        out,
        "footprint           {:.1} m × {:.1} m per photo ({along}, heading {:.1}°, gimbal {:.0}°)",
        p.footprint_m[0], p.footprint_m[1], p.yaw_deg, p.gimbal_pitch_deg
    );
    let _ = writeln!(out, "radius              {:.2} m (from the camera)", p.radius_m);
    let _ = writeln!(
        out,
        "overlap             side {:.1} %, front {:.1} % (lowest {:.1} %, {:.1} %)",
        p.overlap[0] * 100.0,
        p.overlap[1] * 100.0,
        p.lowest_overlap[0] * 100.0,
        p.lowest_overlap[1] * 100.0
    );
    if p.short_of_overlap() {
        let _ = writeln!(
            out,
            "warning             over higher ground the overlap falls below the asked {:.0} %, {:.0} % (altitude mode agl keeps it)",
            p.asked_overlap[0] * 100.0,
            p.asked_overlap[1] * 100.0
        );
    }
    let per_uav = p.per_uav.iter().map(usize::to_string).collect::<Vec<_>>().join(", ");
    let _ = writeln!(out, "photos              {} ({per_uav} per UAV)", p.photos);
    if p.per_sortie.iter().any(|s| s.len() > 1) {
        let most = p.per_sortie.iter().flatten().max().copied().unwrap_or(0);
        let _ = writeln!(out, "photos per sortie   at most {most}");
    }
    if p.storage_mb > 0.0 {
        let _ = writeln!(out, "storage             {:.1} GB estimated", p.storage_mb / 1000.0);
    }
    out
}
