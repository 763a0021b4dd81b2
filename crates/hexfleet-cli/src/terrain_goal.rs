//! The terrain row of `hexfleet bench --goals`: 100,000 cells over a
//! 5,000 × 5,000-sample elevation model, what the terrain adds to the
//! whole `hexfleet plan` in time and peak memory.

use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use hexfleet_core::terrain::{AltitudeMode, TerrainSpec};
use hexfleet_core::{Method, Scenario};
use tiff::encoder::{TiffEncoder, colortype};
use tiff::tags::Tag;

use crate::timed::{self, human};

/// Samples per side of the model.
const SAMPLES: u32 = 5000;
/// The goal: what terrain may add to the plan.
const BUDGET: Duration = Duration::from_secs(1);
const BUDGET_MIB: f64 = 200.0;

/// Writes a synthetic model (rolling hills, 32-bit floats, EPSG:4326) of
/// `SAMPLES`² samples over `scenario`'s square and a margin, strip by strip
/// (little memory).
fn write_model(path: &std::path::Path, scenario: &Scenario) -> Result<()> {
    let m = &scenario.mission;
    let metres_lat = 111_132.0;
    let metres_lon = 111_320.0 * m.origin_lat_deg.to_radians().cos();
    let margin = 200.0;
    let (west, south) = (m.origin_lon_deg - margin / metres_lon, m.origin_lat_deg - margin / metres_lat);
    let east = m.origin_lon_deg + (scenario.length_m + margin) / metres_lon;
    let north = m.origin_lat_deg + (scenario.width_m + margin) / metres_lat;
    let (dx, dy) = ((east - west) / f64::from(SAMPLES), (north - south) / f64::from(SAMPLES));
    let file = std::fs::File::create(path).with_context(|| format!("cannot write {}", path.display()))?;
    let mut encoder = TiffEncoder::new(std::io::BufWriter::new(file))?;
    let mut image = encoder.new_image::<colortype::Gray32Float>(SAMPLES, SAMPLES)?;
    image.encoder().write_tag(Tag::ModelPixelScaleTag, &[dx, dy, 0.0][..])?;
    image.encoder().write_tag(Tag::ModelTiepointTag, &[0.0, 0.0, 0.0, west, north, 0.0][..])?;
    image
        .encoder()
        .write_tag(Tag::GeoKeyDirectoryTag, &[1u16, 1, 0, 3, 1024, 0, 1, 2, 1025, 0, 1, 1, 2048, 0, 1, 4326][..])?;
    image.rows_per_strip(16)?;
    let mut row = 0u32;
    while image.next_strip_sample_count() > 0 {
        let count = image.next_strip_sample_count() as usize;
        let mut strip = Vec::with_capacity(count);
        for k in 0..count {
            let (r, c) = (row + (k as u32) / SAMPLES, (k as u32) % SAMPLES);
            let x = f64::from(c) * dx * metres_lon;
            let y = f64::from(r) * dy * metres_lat;
            let h = 300.0 + 40.0 * (x / 900.0).sin() * (y / 1300.0).cos() + 15.0 * (x / 170.0 + y / 230.0).sin();
            strip.push(h as f32);
        }
        row += (count as u32) / SAMPLES;
        image.write_strip(&strip)?;
    }
    image.finish()?;
    Ok(())
}

/// The terrain row: the median of three whole plans of about 100,000
/// cells (balanced, 16 UAVs) with and without the model; the time reading
/// the model and flying the plan over it adds, and the peak memory it adds.
pub fn terrain_row(json: bool) -> Result<()> {
    let mut scenario = Scenario { uavs: 16, ..Scenario::paper(10_200.0, Method::Balanced) };
    let path = std::env::temp_dir().join(format!("hexfleet-bench-dem-{}.tif", std::process::id()));
    write_model(&path, &scenario)?;
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let runs = 3;
    let mut plain = Vec::new();
    let mut added = Vec::new();
    let mut peak_plain = 0.0f64;
    let mut peak_terrain = 0.0f64;
    let mut cells = 0;
    let mut climbs = 0.0;
    for _ in 0..runs {
        scenario.terrain = None;
        crate::memory::reset_peak();
        let (_, t) = timed::plan(&scenario)?;
        plain.push(t.prepare + t.assign + t.tours + t.sorties);
        peak_plain = peak_plain.max(crate::memory::peak_mib().unwrap_or(0.0));
        scenario.terrain = Some(TerrainSpec { dems: vec![name.clone()], mode: AltitudeMode::Agl, tolerance_m: None });
        crate::memory::reset_peak();
        let (plan, _) = timed::plan(&scenario)?;
        let started = Instant::now();
        let dem = crate::terrain::read_dems(std::slice::from_ref(&path))?;
        let flown = hexfleet_core::terrain::fly(&plan, &dem)?;
        added.push(started.elapsed());
        peak_terrain = peak_terrain.max(crate::memory::peak_mib().unwrap_or(0.0));
        cells = flown.cells.len();
        climbs = flown.metrics.per_uav.iter().map(|u| u.climb_m).sum();
    }
    let _ = std::fs::remove_file(&path);
    plain.sort_unstable();
    added.sort_unstable();
    let (plain, added) = (plain[runs / 2], added[runs / 2]);
    let extra_mib = peak_terrain - peak_plain;
    let met = added <= BUDGET && extra_mib <= BUDGET_MIB;
    if json {
        let row = serde_json::json!({
            "table": "terrain",
            "cells": cells,
            "uavs": 16,
            "dem_samples": SAMPLES * SAMPLES,
            "plan_s": plain.as_secs_f64(),
            "terrain_s": added.as_secs_f64(),
            "added_mib": extra_mib,
            "budget_s": BUDGET.as_secs_f64(),
            "budget_mib": BUDGET_MIB,
            "met": met,
            "climb_m": climbs,
        });
        outln!("{row}");
    } else {
        outln!(
            "\nterrain: the same plan over a {SAMPLES} x {SAMPLES}-sample DEM (read, altitudes, leg clearance), median of {runs}\n{:>8} {:>10} {:>10} {:>10} {:>10} {:>8} {:>5}",
            "cells",
            "plan",
            "terrain",
            "budget",
            "added MiB",
            "budget",
            "met"
        );
        outln!(
            "{cells:>8} {:>10} {:>10} {:>10} {extra_mib:>10.0} {BUDGET_MIB:>8.0} {:>5}",
            human(plain),
            human(added),
            human(BUDGET),
            if met { "yes" } else { "NO" }
        );
    }
    Ok(())
}
