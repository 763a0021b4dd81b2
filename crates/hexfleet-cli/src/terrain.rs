//! The terrain flags of `hexfleet plan` and `hexfleet export`: reading the
//! elevation model's tiles, and the terrain lines of the plan's report.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::{Context, Result, bail};
use hexfleet_core::Plan;
use hexfleet_core::terrain::{AltitudeMode, Dem, PointKind, TerrainSpec, read_dem_file};

/// Largest DEM tile read, bytes.
pub const MAX_DEM_BYTES: u64 = 1 << 30;

/// Terrain arguments of `hexfleet plan`.
#[derive(Debug, clap::Args)]
pub struct TerrainArgs {
    /// An elevation model tile: GeoTIFF (EPSG:4326 or a WGS84 UTM zone) or
    /// SRTM `.hgt`; repeatable, the tiles are stitched (the first that
    /// covers a point answers).
    #[arg(long, value_name = "FILE")]
    pub dem: Vec<PathBuf>,
    /// Flight altitude above the ground, metres (with --dem; the same as
    /// --altitude, which it replaces).
    #[arg(long, value_name = "M", conflicts_with = "altitude")]
    pub agl: Option<f64>,
    /// How altitudes are measured over the terrain [default: agl].
    #[arg(long, value_enum, requires = "dem")]
    pub altitude_mode: Option<AltitudeMode>,
    /// How much closer than the AGL a leg may come to the ground, metres
    /// [default: 10 % of the AGL].
    #[arg(long, value_name = "M", requires = "dem")]
    pub clearance_tolerance: Option<f64>,
}

impl TerrainArgs {
    /// The scenario's terrain, if --dem is given.
    pub fn spec(&self) -> Option<TerrainSpec> {
        if self.dem.is_empty() {
            return None;
        }
        let dems = self.dem.iter().map(|p| file_name(p)).collect();
        Some(TerrainSpec { dems, mode: self.altitude_mode.unwrap_or_default(), tolerance_m: self.clearance_tolerance })
    }
}

/// A path's file name (the whole path when it has none).
fn file_name(path: &std::path::Path) -> String {
    path.file_name().map_or_else(|| path.display().to_string(), |n| n.to_string_lossy().into_owned())
}

/// Reads the tiles `paths` into one model.
pub fn read_dems(paths: &[PathBuf]) -> Result<Dem> {
    let mut tiles = Vec::with_capacity(paths.len());
    for path in paths {
        let name = path.display();
        let size = std::fs::metadata(path).with_context(|| format!("--dem: cannot read {name}"))?.len();
        if size > MAX_DEM_BYTES {
            bail!("--dem: {name}: {size} bytes, more than the limit of {MAX_DEM_BYTES} bytes");
        }
        tiles.push(read_dem_file(path).map_err(|e| anyhow::anyhow!("--dem: {e}"))?);
    }
    Dem::new(tiles).map_err(|e| anyhow::anyhow!("--dem: {e}"))
}

/// The report's terrain lines: the model, the altitudes, the terrain
/// range, the climbs, the lowest clearance and the time `took` flying
/// over the model.
pub fn render(plan: &Plan, took: std::time::Duration) -> String {
    let Some(t) = &plan.terrain else { return String::new() };
    let mut out = String::new();
    for d in &t.dems {
        let [w, s, e, n] = d.extent_deg;
        let _ = writeln!(
            out,
            "DEM {}: {}, {}, {} x {} samples at {:.1} m, latitudes {s:.4} to {n:.4}, longitudes {w:.4} to {e:.4}",
            d.file, d.format, d.crs, d.columns, d.rows, d.resolution_m
        );
    }
    let _ = writeln!(out, "heights             {}", t.datum);
    let _ = writeln!(
        out,
        "altitude            {:.1} m {} (legs keep at least {:.1} m: tolerance {:.1} m)",
        t.agl_m,
        t.mode.label(),
        t.agl_m - t.tolerance_m,
        t.tolerance_m
    );
    let _ = writeln!(out, "terrain under cells {:.1} m to {:.1} m", t.range_m[0], t.range_m[1]);
    let climbs: usize = t.flights.iter().flatten().flatten().filter(|p| p.kind == PointKind::Climb).count();
    let m = &plan.metrics;
    let climbed: f64 = m.per_uav.iter().map(|u| u.climb_m).sum();
    let per_uav: Vec<String> = m.per_uav.iter().map(|u| format!("{:.0}", u.climb_m)).collect();
    let _ = writeln!(
        out,
        "climb               {climbed:.1} m in all (per UAV: {} m), {climbs} climb points",
        per_uav.join(", ")
    );
    let _ = writeln!(out, "lowest clearance    {:.1} m above the ground on any leg", t.lowest_clearance_m);
    let _ = writeln!(out, "terrain time        {}", crate::timed::human(took));
    out
}

/// Checks that --dem of `hexfleet export` is the model `plan` was flown over.
pub fn check(plan: &Plan, paths: &[PathBuf]) -> Result<()> {
    if paths.is_empty() {
        return Ok(());
    }
    let dem = read_dems(paths)?;
    hexfleet_core::terrain::check_against(plan, &dem).map_err(|e| anyhow::anyhow!("--dem: {e}"))
}
