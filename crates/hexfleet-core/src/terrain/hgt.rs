//! SRTM `.hgt` tiles: a square of big-endian signed 16-bit heights, metres
//! above the EGM96 geoid, rows from north to south; 1201 × 1201 samples at
//! 3″ or 3601 × 3601 at 1″, one degree square. The file's name gives the
//! south-west corner (`N48E002.hgt`: 48° N, 2° E), whose sample is the
//! first of the last row; −32768 is nodata.

use super::dem::{Crs, DemInfo, DemTile, Samples};
use crate::error::TerrainError;

/// SRTM's nodata value.
pub const NODATA: i16 = -32768;

/// The south-west corner `(lat, lon)` an `.hgt` file name gives.
fn corner(file: &str) -> Option<(i32, i32)> {
    let stem = file.rsplit(['/', '\\']).next()?.get(..7)?;
    let b = stem.as_bytes();
    let lat: i32 = stem.get(1..3)?.parse().ok()?;
    let lon: i32 = stem.get(4..7)?.parse().ok()?;
    let lat = match b[0].to_ascii_uppercase() {
        b'N' => lat,
        b'S' => -lat,
        _ => return None,
    };
    let lon = match b[3].to_ascii_uppercase() {
        b'E' => lon,
        b'W' => -lon,
        _ => return None,
    };
    ((-90..90).contains(&lat) && (-180..180).contains(&lon)).then_some((lat, lon))
}

/// Reads an SRTM tile named `file` from `bytes`.
pub fn read(file: &str, bytes: &[u8], info: DemInfo) -> Result<DemTile, TerrainError> {
    let bad = |reason: String| TerrainError::File { file: file.to_owned(), reason };
    let (lat, lon) = corner(file)
        .ok_or_else(|| bad("an SRTM tile's name must give its south-west corner, such as N48E002.hgt".into()))?;
    let side = match bytes.len() {
        n if n == 1201 * 1201 * 2 => 1201,
        n if n == 3601 * 3601 * 2 => 3601,
        n => {
            return Err(bad(format!(
                "{n} bytes: an SRTM tile has 1201 × 1201 (3″, 2,884,802 bytes) or 3601 × 3601 (1″, 25,934,402 bytes) samples"
            )));
        }
    };
    let samples: Vec<i16> = bytes.chunks_exact(2).map(|b| i16::from_be_bytes([b[0], b[1]])).collect();
    let step = 1.0 / (side - 1) as f64;
    let info = DemInfo { format: "SRTM HGT".into(), datum: "EGM96 geoid (orthometric heights)".into(), ..info };
    let origin = (f64::from(lon), f64::from(lat) + 1.0);
    DemTile::new(
        info,
        Crs::Geographic,
        (side, side),
        origin,
        (step, step),
        Samples::I16(samples),
        Some(f64::from(NODATA)),
    )
}

#[cfg(test)]
mod tests {
    use super::corner;

    #[test]
    fn tile_names_give_their_corner() {
        assert_eq!(corner("N48E002.hgt"), Some((48, 2)));
        assert_eq!(corner("dir/s12w077.HGT"), Some((-12, -77)));
        assert_eq!(corner("X48E002.hgt"), None);
        assert_eq!(corner("N4"), None);
        assert_eq!(corner("N95E002.hgt"), None);
    }
}
