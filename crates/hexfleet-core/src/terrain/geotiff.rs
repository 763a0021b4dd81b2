//! GeoTIFF elevation models, read with georust's `geotiff` (its GeoKey
//! directory and raster-to-model transform) and the `tiff` decoder (the
//! `GDAL_NODATA` tag, 42113, ASCII, which `geotiff` leaves out).
//!
//! Supported: one band of any integer or floating-point sample type; the
//! model space geographic (EPSG:4326) or a WGS84 UTM zone (EPSG:326zz,
//! 327zz); grids given by a tie point and pixel scale or by an affine
//! transformation without rotation. Anything else is refused by
//! name.

use std::io::{Read, Seek};

use tiff::decoder::Decoder;
use tiff::tags::Tag;

use super::dem::{Crs, DemInfo, DemTile, Samples};
use crate::error::TerrainError;

/// `ModelTypeGeoKey` values.
const MODEL_PROJECTED: u16 = 1;
const MODEL_GEOGRAPHIC: u16 = 2;

/// Reads a GeoTIFF named `file` from the source `open` gives (twice: the
/// tags, then the raster, so that a file is never held in memory whole).
pub fn read<R: Read + Seek>(
    file: &str,
    open: &dyn Fn() -> std::io::Result<R>,
    info: DemInfo,
) -> Result<DemTile, TerrainError> {
    let bad = |reason: String| TerrainError::File { file: file.to_owned(), reason };
    let tiff_error = |e: tiff::TiffError| bad(format!("not a readable TIFF ({e})"));
    let io_error = |e: std::io::Error| bad(format!("cannot be read ({e})"));
    // Tags first (no raster decoded): the georeferencing and nodata tags.
    let mut decoder = Decoder::new(open().map_err(io_error)?).map_err(tiff_error)?;
    let has = |d: &mut Decoder<R>, tag: Tag| d.find_tag(tag).is_ok_and(|v| v.is_some());
    if !has(&mut decoder, Tag::GeoKeyDirectoryTag) {
        return Err(bad("a plain TIFF without GeoTIFF keys: where it lies on Earth is unknown".into()));
    }
    if !(has(&mut decoder, Tag::ModelTiepointTag) || has(&mut decoder, Tag::ModelTransformationTag)) {
        return Err(bad("no ModelTiepoint or ModelTransformation tag: where it lies on Earth is unknown".into()));
    }
    if let Ok(Some(value)) = decoder.find_tag(Tag::ModelTransformationTag) {
        let m = value.into_f64_vec().map_err(tiff_error)?;
        if m.len() == 16 && (m[1] != 0.0 || m[4] != 0.0) {
            return Err(bad("a rotated raster (ModelTransformation with rotation terms) is not supported".into()));
        }
    }
    let nodata = match decoder.find_tag(Tag::GdalNodata) {
        Ok(Some(value)) => {
            let text = value.into_string().map_err(tiff_error)?;
            let text = text.trim_matches(|c: char| c == '\0' || c.is_whitespace());
            Some(text.parse::<f64>().map_err(|_| bad(format!("the nodata value {text:?} is not a number")))?)
        }
        Ok(None) => None,
        Err(e) => return Err(tiff_error(e)),
    };
    drop(decoder);
    let geo = geotiff::GeoTiff::read(open().map_err(io_error)?).map_err(tiff_error)?;
    if geo.num_samples != 1 {
        return Err(bad(format!("{} bands: an elevation model has one", geo.num_samples)));
    }
    let keys = &geo.geo_key_directory;
    let crs = match keys.model_type {
        Some(MODEL_GEOGRAPHIC) => match keys.geographic_type {
            Some(4326) | None => Crs::Geographic,
            Some(code) => {
                return Err(bad(format!(
                    "geographic CRS EPSG:{code} is not supported (EPSG:4326 and the WGS84 UTM zones are)"
                )));
            }
        },
        Some(MODEL_PROJECTED) => {
            let code = keys.projected_type.map_or(0, u32::from);
            Crs::from_epsg(code).ok_or_else(|| {
                bad(format!("projected CRS EPSG:{code} is not supported (EPSG:4326 and the WGS84 UTM zones are)"))
            })?
        }
        Some(other) => return Err(bad(format!("model type {other} is not supported (geographic or projected)"))),
        None => return Err(bad("no model type in the GeoTIFF keys".into())),
    };
    let (cols, rows) = (geo.raster_width, geo.raster_height);
    let extent = geo.model_extent();
    let (dx, dy) = (extent.width() / cols as f64, extent.height() / rows as f64);
    // Sample (0, 0) in the middle of the north-west pixel.
    let origin = (extent.min().x + 0.5 * dx, extent.max().y - 0.5 * dy);
    let datum = match (&keys.vertical_citation, keys.vertical_datum) {
        (Some(text), _) => text.clone(),
        (None, Some(code)) => format!("vertical datum {code}"),
        (None, None) => "orthometric heights as the file gives them (EGM96 assumed)".into(),
    };
    let info = DemInfo { format: "GeoTIFF".into(), datum, ..info };
    DemTile::new(info, crs, (cols, rows), origin, (dx, dy), Samples::Tiff(Box::new(geo)), nodata)
}
