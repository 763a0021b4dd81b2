//! Terrain: flying a plan over a digital elevation model.
//!
//! - [`read_dem`] reads a tile: a GeoTIFF (one band, any integer or float
//!   sample type, its nodata value; EPSG:4326 or a WGS84 UTM zone) or an
//!   SRTM `.hgt` (1″ or 3″); [`Dem`] stitches tiles, heights bilinear.
//! - [`TerrainSpec`] (in the scenario) says which files, the altitude mode
//!   and the clearance tolerance; the mission's `altitude_m` is the AGL.
//! - [`fly`] turns a plan into its flight over the model: each waypoint's
//!   altitude (terrain + AGL above the ground, or the base's terrain +
//!   altitude above the base), climb points where a leg would come closer
//!   to the ground than `AGL − tolerance` (module `profile`), flight times
//!   with the climbs and descents at each UAV's vertical speeds, sorties
//!   split again where a battery no longer holds them, and a
//!   [`TerrainRecord`] in the plan.
//!
//! Heights are the DEM's: orthometric (above the EGM96 geoid for SRTM and
//! most models); the plan states the datum.

mod dem;
mod flight;
mod geotiff;
mod hgt;
mod profile;

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

pub use dem::{Crs, Dem, DemInfo, DemTile, Missing};
pub(crate) use flight::check_record;
pub use flight::{PathPoint, PointKind, TerrainRecord, check_against, fly, sortie_vertical};

use crate::error::TerrainError;

/// Where the waypoints' altitudes are measured from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[cfg_attr(feature = "clap", derive(clap::ValueEnum))]
#[serde(rename_all = "lowercase")]
pub enum AltitudeMode {
    /// Above the ground under each waypoint (terrain + AGL).
    #[default]
    Agl,
    /// Above the UAV's base (one altitude for all its waypoints).
    Base,
}

impl AltitudeMode {
    /// Both modes, in display order.
    pub const ALL: [AltitudeMode; 2] = [AltitudeMode::Agl, AltitudeMode::Base];

    /// The mode's name.
    pub fn label(self) -> &'static str {
        match self {
            AltitudeMode::Agl => "above the ground",
            AltitudeMode::Base => "above the base",
        }
    }
}

/// A scenario's terrain: the elevation model's files, the altitude mode and
/// the clearance tolerance.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TerrainSpec {
    /// The DEM tiles' file names, in the order they answer.
    pub dems: Vec<String>,
    /// How altitudes are measured.
    #[serde(default)]
    pub mode: AltitudeMode,
    /// How much closer than the AGL a leg may come to the ground, metres;
    /// `None`: 10 % of the AGL.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tolerance_m: Option<f64>,
}

impl TerrainSpec {
    /// The clearance tolerance for `agl_m`, checked: at least 0 and less
    /// than the AGL.
    pub fn tolerance(&self, agl_m: f64) -> Result<f64, TerrainError> {
        if !(agl_m.is_finite() && agl_m > 0.0) {
            return Err(TerrainError::Setting(format!("the AGL must be above 0 m, not {agl_m} m")));
        }
        let tolerance = self.tolerance_m.unwrap_or(0.1 * agl_m);
        if !(tolerance.is_finite() && (0.0..agl_m).contains(&tolerance)) {
            return Err(TerrainError::Setting(format!(
                "the clearance tolerance must be at least 0 m and less than the AGL ({agl_m} m), not {tolerance} m"
            )));
        }
        Ok(tolerance)
    }
}

/// Reads one DEM tile named `file` (its name: `.hgt` tiles are located by
/// it) from `bytes`: a GeoTIFF (by its TIFF header) or an SRTM `.hgt`.
pub fn read_dem(file: &str, bytes: &[u8]) -> Result<DemTile, TerrainError> {
    let sha256 = hex(&Sha256::digest(bytes));
    let open = || Ok(std::io::Cursor::new(bytes));
    read_tile(file, bytes.get(..4).unwrap_or_default(), &open, &|| Ok(bytes.to_vec()), sha256)
}

/// Reads one DEM tile from the file at `path`, never holding a GeoTIFF's
/// bytes and its samples at once (the SHA-256 streamed beforehand).
#[cfg(not(target_arch = "wasm32"))]
pub fn read_dem_file(path: &std::path::Path) -> Result<DemTile, TerrainError> {
    use std::io::Read as _;
    let name = path.file_name().map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into_owned());
    let bad = |e: std::io::Error| TerrainError::File { file: name.clone(), reason: format!("cannot be read ({e})") };
    let open = || std::fs::File::open(path).map(std::io::BufReader::new);
    let mut hasher = Sha256::new();
    let mut head = Vec::new();
    let mut reader = open().map_err(bad)?;
    let mut chunk = vec![0u8; 1 << 20];
    loop {
        let n = reader.read(&mut chunk).map_err(bad)?;
        if n == 0 {
            break;
        }
        if head.len() < 4 {
            head.extend_from_slice(&chunk[..n.min(4)]);
        }
        hasher.update(&chunk[..n]);
    }
    head.truncate(4);
    read_tile(&name, &head, &open, &|| std::fs::read(path), hex(&hasher.finalize()))
}

/// Lower-case hexadecimal of `bytes`.
fn hex(bytes: &[u8]) -> String {
    use std::fmt::Write as _;
    bytes.iter().fold(String::with_capacity(2 * bytes.len()), |mut out, b| {
        let _ = write!(out, "{b:02x}");
        out
    })
}

/// Reads a tile named `file` whose first bytes are `head`: a GeoTIFF from
/// `open`, an SRTM tile from `all`.
fn read_tile<R: std::io::Read + std::io::Seek>(
    file: &str,
    head: &[u8],
    open: &dyn Fn() -> std::io::Result<R>,
    all: &dyn Fn() -> std::io::Result<Vec<u8>>,
    sha256: String,
) -> Result<DemTile, TerrainError> {
    let name = file.rsplit(['/', '\\']).next().unwrap_or(file);
    let info = DemInfo {
        file: name.to_owned(),
        format: String::new(),
        crs: String::new(),
        columns: 0,
        rows: 0,
        extent_deg: [0.0; 4],
        resolution_m: 0.0,
        nodata: None,
        datum: String::new(),
        sha256,
    };
    let tiff = head.starts_with(b"II*\0") || head.starts_with(b"MM\0*") || head.starts_with(b"II+\0");
    if tiff {
        geotiff::read(name, open, info)
    } else if name.to_ascii_lowercase().ends_with(".hgt") {
        let bytes =
            all().map_err(|e| TerrainError::File { file: name.to_owned(), reason: format!("cannot be read ({e})") })?;
        hgt::read(name, &bytes, info)
    } else {
        Err(TerrainError::File {
            file: name.to_owned(),
            reason: "neither a GeoTIFF (no TIFF header) nor an SRTM tile (.hgt)".into(),
        })
    }
}
