//! Opening, saving and exporting plans: native file dialogs and atomic writes
//! ([`native`]), or the browser's file picker and downloads ([`web`]). Both
//! back-ends offer the same [`Files`] interface to the app.

#[cfg(target_arch = "wasm32")]
mod file_system;
#[cfg(not(target_arch = "wasm32"))]
mod native;
#[cfg(target_arch = "wasm32")]
mod web;

#[cfg(not(target_arch = "wasm32"))]
pub use native::{Files, export_into, export_zip_into, read, save_to};

/// Largest file the app reads, bytes: the core's limit for plan files (a
/// plan of 2,000,000 cells must open; area files are far smaller).
pub const MAX_FILE_BYTES: usize = hexfleet_core::plan::MAX_PLAN_FILE_BYTES;
#[cfg(target_arch = "wasm32")]
pub use web::{Files, download_bytes};

/// The outcome of the last file action, shown under the run controls.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum FileStatus {
    /// It worked: what was done.
    Done(String),
    /// It failed: what and why. The current plan is kept.
    Failed(String),
}

impl FileStatus {
    /// The message.
    pub fn text(&self) -> &str {
        match self {
            FileStatus::Done(text) | FileStatus::Failed(text) => text,
        }
    }

    /// Whether the action worked.
    pub fn is_ok(&self) -> bool {
        matches!(self, FileStatus::Done(_))
    }
}

/// A save that worked.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Saved {
    /// Where it went (a path natively, a file or download name in the browser).
    pub name: String,
    /// Whether the file is known to hold the plan now (a write the app
    /// made), rather than offered as a download the user may not keep.
    pub confirmed: bool,
}

/// What a save writes, carried with the write until it is confirmed (a
/// browser writes later): the plan's scenario, and the re-planned plan
/// itself if it is one. The edits up to it count as saved then.
#[derive(Debug, Clone)]
pub struct SavePoint {
    /// The scenario of the plan written.
    pub scenario: hexfleet_core::Scenario,
    /// The plan written, when it is a re-plan (compared by identity).
    pub replan: Option<std::sync::Arc<hexfleet_core::Plan>>,
}

/// What a picked file is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum OpenKind {
    /// A plan file (JSON).
    #[default]
    Plan,
    /// A polygon area (GeoJSON or KML): the new boundary.
    Area,
    /// No-fly zones (GeoJSON or KML), added to the area's.
    NoFly,
    /// An elevation model (GeoTIFF or SRTM `.hgt`): the plan flies over it.
    Elevation,
    /// Points of interest (CSV, GeoJSON or KML): a points mission.
    Points,
}

impl OpenKind {
    /// The picker's filter: a name and the extensions.
    pub fn filter(self) -> (&'static str, &'static [&'static str]) {
        match self {
            OpenKind::Plan => ("hexfleet plan", &["json"]),
            OpenKind::Area | OpenKind::NoFly => ("GeoJSON or KML", &["geojson", "json", "kml"]),
            OpenKind::Elevation => ("Elevation model (GeoTIFF or SRTM)", &["tif", "tiff", "hgt"]),
            OpenKind::Points => ("Points (CSV, GeoJSON or KML)", &["csv", "geojson", "json", "kml"]),
        }
    }

    /// Whether its files are text (all but elevation models).
    pub fn is_text(self) -> bool {
        self != OpenKind::Elevation
    }
}

/// A file the user picked: its name and contents, or why it could not be read.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Opened {
    /// What it was picked for.
    pub kind: OpenKind,
    /// The file's name (a path natively).
    pub name: String,
    /// Its bytes, or the read error.
    pub data: Result<Vec<u8>, String>,
}

impl Opened {
    /// A file of `kind` named `name` with `data` (refused over [`MAX_FILE_BYTES`]).
    pub fn new(kind: OpenKind, name: String, data: Result<Vec<u8>, String>) -> Opened {
        let data = data.and_then(|bytes| {
            if bytes.len() > MAX_FILE_BYTES {
                Err(format!("{} bytes, more than the limit of {MAX_FILE_BYTES} bytes", bytes.len()))
            } else {
                Ok(bytes)
            }
        });
        Opened { kind, name, data }
    }

    /// Its text (UTF-8), or why there is none.
    pub fn text(&self) -> Result<&str, String> {
        match &self.data {
            Ok(bytes) => std::str::from_utf8(bytes).map_err(|_| "not UTF-8 text".to_owned()),
            Err(err) => Err(err.clone()),
        }
    }
}
