//! A digital elevation model: one or more raster tiles of heights, each in
//! its coordinate reference system, sampled bilinearly between the sample
//! points.
//!
//! A tile's samples sit on a regular grid: sample `(col, row)` at
//! `x0 + col·dx`, `y0 − row·dy` in the tile's CRS (rows run south).
//! Between four samples the height is bilinear; within half a sample of
//! the tile's edge the edge samples stand (no extrapolation). A point is
//! answered by the first tile, in the order given, that covers it: tiles
//! are stitched. A nodata sample among the four is an error, never a zero.

use glam::DVec2;
use serde::{Deserialize, Serialize};

use crate::error::TerrainError;
use crate::geo::LatLon;

/// The coordinate reference system of a tile.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Crs {
    /// Longitude and latitude in degrees on WGS84 (EPSG:4326).
    Geographic,
    /// A WGS84 UTM zone (EPSG:326zz north, 327zz south), metres.
    Utm {
        /// The zone, 1 to 60.
        zone: u8,
        /// Northern hemisphere.
        north: bool,
    },
}

impl Crs {
    /// The EPSG code.
    pub fn epsg(self) -> u32 {
        match self {
            Crs::Geographic => 4326,
            Crs::Utm { zone, north: true } => 32600 + u32::from(zone),
            Crs::Utm { zone, north: false } => 32700 + u32::from(zone),
        }
    }

    /// The CRS an EPSG code names, if this build supports it.
    pub fn from_epsg(code: u32) -> Option<Crs> {
        match code {
            4326 => Some(Crs::Geographic),
            32601..=32660 => Some(Crs::Utm { zone: (code - 32600) as u8, north: true }),
            32701..=32760 => Some(Crs::Utm { zone: (code - 32700) as u8, north: false }),
            _ => None,
        }
    }
}

/// What a plan records of one DEM tile.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DemInfo {
    /// The file's name (no folder).
    pub file: String,
    /// `GeoTIFF` or `SRTM HGT`.
    pub format: String,
    /// `EPSG:4326`, `EPSG:32633`, …
    pub crs: String,
    /// Samples per row.
    pub columns: usize,
    /// Rows.
    pub rows: usize,
    /// The extent of the samples, degrees: west, south, east, north.
    pub extent_deg: [f64; 4],
    /// The spacing of the samples, metres (the larger of the two axes).
    pub resolution_m: f64,
    /// The nodata value, if the file has one.
    pub nodata: Option<f64>,
    /// The vertical datum of the heights.
    pub datum: String,
    /// SHA-256 of the file, hexadecimal.
    pub sha256: String,
}

/// The heights of a tile, as the file stores them.
pub(crate) enum Samples {
    /// A GeoTIFF's raster, read through georust's `geotiff`.
    Tiff(Box<geotiff::GeoTiff>),
    /// Signed 16-bit heights, row by row (SRTM).
    I16(Vec<i16>),
}

/// One tile: its description, CRS and samples.
pub struct DemTile {
    /// What a plan records of it.
    pub info: DemInfo,
    crs: Crs,
    utm: Option<(proj4rs::Proj, proj4rs::Proj)>,
    cols: usize,
    rows: usize,
    /// The CRS position of sample (0, 0).
    x0: f64,
    y0: f64,
    /// Sample spacing along x and (southwards) along y, CRS units.
    dx: f64,
    dy: f64,
    samples: Samples,
    nodata: Option<f64>,
}

/// Which tile covers a point, and where in it (continuous sample indices).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Spot {
    pub tile: usize,
    pub u: f64,
    pub v: f64,
}

impl DemTile {
    /// A tile whose sample `(0, 0)` lies at `(x0, y0)` in `crs`, spaced
    /// `dx`, `dy` (rows southwards).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn new(
        mut info: DemInfo,
        crs: Crs,
        (cols, rows): (usize, usize),
        (x0, y0): (f64, f64),
        (dx, dy): (f64, f64),
        samples: Samples,
        nodata: Option<f64>,
    ) -> Result<DemTile, TerrainError> {
        let bad = |reason: String| TerrainError::File { file: info.file.clone(), reason };
        if cols < 2 || rows < 2 {
            return Err(bad(format!("{cols} × {rows} samples: a DEM needs at least 2 × 2")));
        }
        if !(dx.is_finite() && dy.is_finite() && dx > 0.0 && dy > 0.0 && x0.is_finite() && y0.is_finite()) {
            return Err(bad("the sample spacing or origin is not a positive finite number".into()));
        }
        let utm = match crs {
            Crs::Geographic => None,
            Crs::Utm { zone, north } => {
                let south = if north { "" } else { " +south" };
                let text = format!("+proj=utm +zone={zone}{south} +datum=WGS84 +units=m +no_defs");
                let proj = proj4rs::Proj::from_proj_string(&text).map_err(|e| bad(format!("{text}: {e}")))?;
                let wgs = proj4rs::Proj::from_proj_string("+proj=longlat +datum=WGS84 +no_defs")
                    .map_err(|e| bad(e.to_string()))?;
                Some((wgs, proj))
            }
        };
        let mut tile = DemTile { info: info.clone(), crs, utm, cols, rows, x0, y0, dx, dy, samples, nodata };
        // The extent in degrees, from the corner samples (and edge middles for UTM).
        let mut lats = Vec::new();
        let mut lons = Vec::new();
        for (fu, fv) in [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0), (0.5, 0.0), (0.5, 1.0), (0.0, 0.5), (1.0, 0.5)]
        {
            let x = x0 + fu * (cols - 1) as f64 * dx;
            let y = y0 - fv * (rows - 1) as f64 * dy;
            let at = tile.to_wgs84(x, y).ok_or_else(|| bad("the tile's corners are not on Earth".into()))?;
            lats.push(at.lat_deg);
            lons.push(at.lon_deg);
        }
        let fold = |v: &[f64], f: fn(f64, f64) -> f64, init| v.iter().copied().fold(init, f);
        info.extent_deg = [
            fold(&lons, f64::min, 180.0),
            fold(&lats, f64::min, 90.0),
            fold(&lons, f64::max, -180.0),
            fold(&lats, f64::max, -90.0),
        ];
        info.crs = format!("EPSG:{}", crs.epsg());
        info.columns = cols;
        info.rows = rows;
        info.nodata = nodata;
        info.resolution_m = tile.spacing_m();
        tile.info = info;
        Ok(tile)
    }

    /// The spacing of the samples in metres (the larger axis).
    fn spacing_m(&self) -> f64 {
        match self.crs {
            Crs::Geographic => {
                let lat = (self.y0 - 0.5 * (self.rows - 1) as f64 * self.dy).to_radians();
                let metres_per_degree = 111_320.0;
                (self.dx * metres_per_degree * lat.cos()).max(self.dy * metres_per_degree)
            }
            Crs::Utm { .. } => self.dx.max(self.dy),
        }
    }

    /// The tile's CRS.
    pub fn crs(&self) -> Crs {
        self.crs
    }

    /// CRS coordinates of `at`.
    fn crs_of(&self, at: LatLon) -> Option<(f64, f64)> {
        match &self.utm {
            None => Some((at.lon_deg, at.lat_deg)),
            Some((wgs, utm)) => {
                let mut p = (at.lon_deg.to_radians(), at.lat_deg.to_radians(), 0.0);
                proj4rs::transform::transform(wgs, utm, &mut p).ok()?;
                (p.0.is_finite() && p.1.is_finite()).then_some((p.0, p.1))
            }
        }
    }

    /// WGS84 position of CRS coordinates `(x, y)`.
    fn to_wgs84(&self, x: f64, y: f64) -> Option<LatLon> {
        match &self.utm {
            None => Some(LatLon { lat_deg: y, lon_deg: x }),
            Some((wgs, utm)) => {
                let mut p = (x, y, 0.0);
                proj4rs::transform::transform(utm, wgs, &mut p).ok()?;
                let at = LatLon { lat_deg: p.1.to_degrees(), lon_deg: p.0.to_degrees() };
                (at.lat_deg.is_finite() && at.lon_deg.is_finite()).then_some(at)
            }
        }
    }

    /// Continuous sample indices of `at`, if the tile covers it.
    fn spot(&self, at: LatLon) -> Option<(f64, f64)> {
        let (x, y) = self.crs_of(at)?;
        let u = (x - self.x0) / self.dx;
        let v = (self.y0 - y) / self.dy;
        let inside = |w: f64, n: usize| (-0.5..=(n as f64 - 0.5)).contains(&w);
        (inside(u, self.cols) && inside(v, self.rows)).then_some((u, v))
    }

    /// The height of sample `(col, row)`, `None` for nodata.
    fn sample(&self, col: usize, row: usize) -> Option<f64> {
        let value = match &self.samples {
            Samples::I16(values) => f64::from(values[row * self.cols + col]),
            Samples::Tiff(tiff) => {
                // The sample's own point in model space (the middle of its pixel).
                let coord = geo_types::Coord { x: self.x0 + col as f64 * self.dx, y: self.y0 - row as f64 * self.dy };
                tiff.get_value_at::<f64>(&coord, 0)?
            }
        };
        // Nodata is one exact value, compared at the samples' 32-bit
        // precision (a file may write a float's nodata with fewer digits).
        let same = |n: f64| (value as f32).to_bits() == (n as f32).to_bits();
        let missing = !value.is_finite() || self.nodata.is_some_and(same);
        (!missing).then_some(value)
    }

    /// The square of four samples whose bilinear patch holds continuous
    /// indices `(u, v)` (clamped to the samples): its north-west sample.
    pub(crate) fn square_of(&self, u: f64, v: f64) -> (usize, usize) {
        let u = u.clamp(0.0, (self.cols - 1) as f64);
        let v = v.clamp(0.0, (self.rows - 1) as f64);
        ((u.floor() as usize).min(self.cols - 2), (v.floor() as usize).min(self.rows - 2))
    }

    /// The four samples of the square at `(i, j)`: north-west, north-east,
    /// south-west, south-east; `None` where one is nodata.
    pub(crate) fn square(&self, (i, j): (usize, usize)) -> Option<[f64; 4]> {
        Some([self.sample(i, j)?, self.sample(i + 1, j)?, self.sample(i, j + 1)?, self.sample(i + 1, j + 1)?])
    }

    /// The bilinear height at continuous indices `(u, v)` over the square
    /// `(i, j)` with samples `h` (indices clamped to the samples).
    pub(crate) fn bilinear(&self, (i, j): (usize, usize), h: [f64; 4], u: f64, v: f64) -> f64 {
        let fu = u.clamp(0.0, (self.cols - 1) as f64) - i as f64;
        let fv = v.clamp(0.0, (self.rows - 1) as f64) - j as f64;
        let top = h[0] + (h[1] - h[0]) * fu;
        let bottom = h[2] + (h[3] - h[2]) * fu;
        top + (bottom - top) * fv
    }

    /// The bilinear height at continuous indices `(u, v)` (clamped to the
    /// samples), `None` where a sample needed is nodata.
    pub(crate) fn height_at(&self, u: f64, v: f64) -> Option<f64> {
        let square = self.square_of(u, v);
        Some(self.bilinear(square, self.square(square)?, u, v))
    }
}

/// Several tiles stitched into one model.
pub struct Dem {
    tiles: Vec<DemTile>,
}

/// Why a height is not known.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Missing {
    /// No tile covers the point.
    NotCovered,
    /// A sample needed is nodata.
    NoData,
}

impl Dem {
    /// A model of `tiles` (at least one), answered in their order.
    pub fn new(tiles: Vec<DemTile>) -> Result<Dem, TerrainError> {
        if tiles.is_empty() {
            return Err(TerrainError::Setting("no elevation model given".into()));
        }
        Ok(Dem { tiles })
    }

    /// Each tile's description.
    pub fn infos(&self) -> Vec<DemInfo> {
        self.tiles.iter().map(|t| t.info.clone()).collect()
    }

    /// The finest sample spacing of the tiles, metres.
    pub fn resolution_m(&self) -> f64 {
        self.tiles.iter().map(|t| t.info.resolution_m).fold(f64::INFINITY, f64::min)
    }

    /// What the tiles cover, in words.
    pub fn coverage(&self) -> String {
        let parts: Vec<String> = self
            .tiles
            .iter()
            .map(|t| {
                let [w, s, e, n] = t.info.extent_deg;
                format!("{}: latitudes {s:.5}° to {n:.5}°, longitudes {w:.5}° to {e:.5}°", t.info.file)
            })
            .collect();
        parts.join("; ")
    }

    /// Which tile covers `at`, and where.
    pub(crate) fn spot(&self, at: LatLon) -> Option<Spot> {
        self.tiles.iter().enumerate().find_map(|(tile, t)| t.spot(at).map(|(u, v)| Spot { tile, u, v }))
    }

    /// The tile `k`.
    pub(crate) fn tile(&self, k: usize) -> &DemTile {
        &self.tiles[k]
    }

    /// The continuous indices of `at` in tile `k` (even outside it).
    pub(crate) fn indices_in(&self, k: usize, at: LatLon) -> Option<DVec2> {
        let t = &self.tiles[k];
        let (x, y) = t.crs_of(at)?;
        Some(DVec2::new((x - t.x0) / t.dx, (t.y0 - y) / t.dy))
    }

    /// Whether tile `k` covers continuous indices `p`.
    pub(crate) fn within(&self, k: usize, p: DVec2) -> bool {
        let t = &self.tiles[k];
        (-0.5..=(t.cols as f64 - 0.5)).contains(&p.x) && (-0.5..=(t.rows as f64 - 0.5)).contains(&p.y)
    }

    /// The height at `at`, metres (bilinear).
    ///
    /// ```
    /// # use hexfleet_core::terrain::{Dem, read_dem};
    /// # use hexfleet_core::geo::LatLon;
    /// // A 3″ SRTM tile of zeros.
    /// let bytes = vec![0u8; 1201 * 1201 * 2];
    /// let dem = Dem::new(vec![read_dem("N48E002.hgt", &bytes).unwrap()]).unwrap();
    /// assert_eq!(dem.height(LatLon { lat_deg: 48.5, lon_deg: 2.5 }), Ok(0.0));
    /// ```
    pub fn height(&self, at: LatLon) -> Result<f64, Missing> {
        let spot = self.spot(at).ok_or(Missing::NotCovered)?;
        self.tiles[spot.tile].height_at(spot.u, spot.v).ok_or(Missing::NoData)
    }
}
