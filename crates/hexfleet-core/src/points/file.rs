//! Points files: GeoJSON (`Point` and `MultiPoint` features with optional
//! `name` and `hover_s` properties), KML (Placemarks with a Point; a
//! `hover_s` in their `ExtendedData`) and CSV (`lat,lon` or `x_m,y_m`
//! columns, optionally `name` and `hover_s`, in any order).
//!
//! Unlike a bases file, a points file may hold nothing but points: any
//! other geometry is refused, naming its feature or Placemark.

use geojson::{GeoJson, GeometryValue};
use glam::DVec2;
use kml::Kml;
use kml::types::Geometry as KmlGeometry;

use super::PointOfInterest;
use crate::area::file::{Format, MAX_FILE_BYTES, decode, detect_format, json_error, precheck_kml, syntax};
use crate::error::PointsError;
use crate::geo::{GeoFrame, LatLon};
use crate::mission::Mission;

/// Where a file's point is: geographic or in the local frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FileAt {
    /// WGS84 degrees.
    LatLon(LatLon),
    /// Local metres.
    Local(DVec2),
}

/// A point as a file gives it.
#[derive(Debug, Clone, PartialEq)]
pub struct FilePoint {
    /// Its name, if any.
    pub name: Option<String>,
    /// Where it is.
    pub at: FileAt,
    /// Its hover, seconds, if given.
    pub hover_s: Option<f64>,
}

/// The points of a file, in document order.
#[derive(Debug, Clone, PartialEq)]
pub struct PointsFile {
    /// The points.
    pub points: Vec<FilePoint>,
}

impl PointsFile {
    /// Whether the points are geographic (they then need a frame's origin).
    pub fn is_geographic(&self) -> bool {
        self.points.iter().any(|p| matches!(p.at, FileAt::LatLon(_)))
    }

    /// The south-west corner of the geographic points' bounding box.
    pub fn south_west(&self) -> Option<LatLon> {
        let mut corner: Option<LatLon> = None;
        for p in &self.points {
            if let FileAt::LatLon(at) = p.at {
                corner = Some(match corner {
                    None => at,
                    Some(c) => LatLon { lat_deg: c.lat_deg.min(at.lat_deg), lon_deg: c.lon_deg.min(at.lon_deg) },
                });
            }
        }
        corner
    }

    /// The points in `mission`'s local frame (rounded to the millimetre,
    /// so that a file read twice gives the same plan), checked.
    pub fn to_local(&self, mission: &Mission) -> Result<Vec<PointOfInterest>, PointsError> {
        let frame = GeoFrame::new(mission);
        let round = |v: f64| (v * 1000.0).round() / 1000.0;
        let points: Vec<PointOfInterest> = self
            .points
            .iter()
            .map(|p| {
                let local = match p.at {
                    FileAt::LatLon(at) => frame.to_local(at),
                    FileAt::Local(xy) => xy,
                };
                PointOfInterest { x_m: round(local.x), y_m: round(local.y), name: p.name.clone(), hover_s: p.hover_s }
            })
            .collect();
        super::validate(&points)?;
        Ok(points)
    }
}

/// Reads a points file. `file` is its name as the user gave it: messages
/// start with it, and its extension picks the format (`.csv`, `.geojson`
/// or `.json`, `.kml`); without one the content does.
pub fn read_points_file(file: &str, bytes: &[u8]) -> Result<PointsFile, PointsError> {
    if bytes.len() > MAX_FILE_BYTES {
        return Err(PointsError::File(format!(
            "{file}: {} bytes, more than the limit of {MAX_FILE_BYTES} bytes",
            bytes.len()
        )));
    }
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    if bytes.iter().all(u8::is_ascii_whitespace) {
        return Err(PointsError::Empty { file: file.to_owned() });
    }
    let text = decode(file, bytes).map_err(|e| PointsError::File(e.to_string()))?;
    let first = text.trim_start().as_bytes().first().copied();
    let csv = file.to_ascii_lowercase().ends_with(".csv") || !matches!(first, Some(b'{' | b'<'));
    let points = if csv {
        read_csv(file, text)?
    } else {
        match detect_format(file, bytes).map_err(|e| PointsError::File(e.to_string()))? {
            Format::GeoJson => read_geojson(file, text)?,
            Format::Kml => read_kml(file, text)?,
        }
    };
    if points.is_empty() {
        return Err(PointsError::Empty { file: file.to_owned() });
    }
    Ok(PointsFile { points })
}

/// The columns of a CSV points file.
struct Columns {
    lat_lon: Option<(usize, usize)>,
    x_y: Option<(usize, usize)>,
    name: Option<usize>,
    hover: Option<usize>,
}

fn columns(file: &str, header: &csv::StringRecord) -> Result<Columns, PointsError> {
    let unknown =
        || PointsError::UnknownHeader { file: file.to_owned(), header: header.iter().collect::<Vec<_>>().join(",") };
    let mut found: [Option<usize>; 6] = [None; 6];
    for (k, field) in header.iter().enumerate() {
        let slot = match field.trim().to_ascii_lowercase().as_str() {
            "lat" | "latitude" => 0,
            "lon" | "lng" | "longitude" => 1,
            "x_m" => 2,
            "y_m" => 3,
            "name" => 4,
            "hover_s" => 5,
            _ => return Err(unknown()),
        };
        if found[slot].replace(k).is_some() {
            return Err(unknown());
        }
    }
    let pair = |a: Option<usize>, b: Option<usize>| a.zip(b);
    let columns =
        Columns { lat_lon: pair(found[0], found[1]), x_y: pair(found[2], found[3]), name: found[4], hover: found[5] };
    let half = |a: Option<usize>, b: Option<usize>| a.is_some() != b.is_some();
    if columns.lat_lon.is_some() == columns.x_y.is_some() || half(found[0], found[1]) || half(found[2], found[3]) {
        return Err(unknown());
    }
    Ok(columns)
}

fn read_csv(file: &str, text: &str) -> Result<Vec<FilePoint>, PointsError> {
    let mut reader = csv::ReaderBuilder::new().has_headers(true).flexible(true).from_reader(text.as_bytes());
    let header = reader.headers().map_err(|e| PointsError::File(format!("{file}: {e}")))?.clone();
    let columns = columns(file, &header)?;
    let mut points = Vec::new();
    for record in reader.records() {
        let record = record.map_err(|e| PointsError::File(format!("{file}: {e}")))?;
        let line = record.position().map_or(points.len() + 2, |p| p.line() as usize);
        if record.iter().all(|f| f.trim().is_empty()) {
            continue;
        }
        let place = format!("line {line}");
        let bad = |reason: String| PointsError::Value { file: file.to_owned(), place: place.clone(), reason };
        let number = |k: usize, what: &str| -> Result<f64, PointsError> {
            let field = record.get(k).unwrap_or("").trim();
            field
                .parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| bad(format!("{what} {field:?} is not a number")))
        };
        let at = if let Some((lat, lon)) = columns.lat_lon {
            let at = LatLon { lat_deg: number(lat, "lat")?, lon_deg: number(lon, "lon")? };
            check_lat_lon(at).map_err(bad)?;
            FileAt::LatLon(at)
        } else if let Some((x, y)) = columns.x_y {
            FileAt::Local(DVec2::new(number(x, "x_m")?, number(y, "y_m")?))
        } else {
            return Err(PointsError::UnknownHeader { file: file.to_owned(), header: String::new() });
        };
        let name = columns.name.and_then(|k| record.get(k)).map(str::trim).filter(|s| !s.is_empty()).map(str::to_owned);
        let hover_s = match columns.hover.map(|k| record.get(k).unwrap_or("").trim()) {
            None | Some("") => None,
            Some(_) => Some(number(columns.hover.unwrap_or_default(), "hover_s")?),
        };
        points.push(FilePoint { name, at, hover_s });
    }
    Ok(points)
}

fn check_lat_lon(at: LatLon) -> Result<(), String> {
    if at.lat_deg.abs() > 90.0 {
        return Err(format!("latitude {} is outside -90 to 90", at.lat_deg));
    }
    if at.lon_deg.abs() > 180.0 {
        return Err(format!("longitude {} is outside -180 to 180", at.lon_deg));
    }
    Ok(())
}

fn read_geojson(file: &str, text: &str) -> Result<Vec<FilePoint>, PointsError> {
    let document: GeoJson =
        serde_json::from_str(text).map_err(|e| PointsError::File(json_error(file, text, &e).to_string()))?;
    let mut points = Vec::new();
    match &document {
        GeoJson::Geometry(g) => geojson_points(file, "the geometry", &g.value, (None, None), &mut points)?,
        GeoJson::Feature(f) => feature_points(file, 0, f, &mut points)?,
        GeoJson::FeatureCollection(c) => {
            for (k, f) in c.features.iter().enumerate() {
                feature_points(file, k, f, &mut points)?;
            }
        }
    }
    Ok(points)
}

fn feature_points(
    file: &str,
    index: usize,
    feature: &geojson::Feature,
    out: &mut Vec<FilePoint>,
) -> Result<(), PointsError> {
    let name = feature.property("name").and_then(serde_json::Value::as_str).map(str::to_owned);
    let place = match &name {
        Some(n) => format!("feature {} ({n:?})", index + 1),
        None => format!("feature {}", index + 1),
    };
    let hover_s = match feature.property("hover_s") {
        None | Some(serde_json::Value::Null) => None,
        Some(v) => Some(v.as_f64().ok_or_else(|| PointsError::Value {
            file: file.to_owned(),
            place: place.clone(),
            reason: format!("hover_s {v} is not a number"),
        })?),
    };
    let Some(g) = &feature.geometry else {
        return Err(PointsError::NotAPoint { file: file.to_owned(), place, kind: "null geometry".into() });
    };
    geojson_points(file, &place, &g.value, (name, hover_s), out)
}

fn geojson_points(
    file: &str,
    place: &str,
    value: &GeometryValue,
    (name, hover_s): (Option<String>, Option<f64>),
    out: &mut Vec<FilePoint>,
) -> Result<(), PointsError> {
    let point = |p: &geojson::Position| -> Result<LatLon, PointsError> {
        let bad = |reason: String| PointsError::Value { file: file.to_owned(), place: place.to_owned(), reason };
        match p.as_slice() {
            &[lon_deg, lat_deg, ..] if lon_deg.is_finite() && lat_deg.is_finite() => {
                let at = LatLon { lat_deg, lon_deg };
                check_lat_lon(at).map_err(bad)?;
                Ok(at)
            }
            _ => Err(bad("a position needs a longitude and a latitude".into())),
        }
    };
    match value {
        GeometryValue::Point { coordinates } => {
            out.push(FilePoint { name, at: FileAt::LatLon(point(coordinates)?), hover_s });
        }
        GeometryValue::MultiPoint { coordinates } => {
            let many = coordinates.len() > 1;
            for (k, p) in coordinates.iter().enumerate() {
                let name = name.as_ref().map(|n| if many { format!("{n} {}", k + 1) } else { n.clone() });
                out.push(FilePoint { name, at: FileAt::LatLon(point(p)?), hover_s });
            }
        }
        GeometryValue::GeometryCollection { geometries } => {
            for g in geometries {
                geojson_points(file, place, &g.value, (name.clone(), hover_s), out)?;
            }
        }
        other => {
            return Err(PointsError::NotAPoint {
                file: file.to_owned(),
                place: place.to_owned(),
                kind: other.type_name().to_owned(),
            });
        }
    }
    Ok(())
}

fn read_kml(file: &str, text: &str) -> Result<Vec<FilePoint>, PointsError> {
    let mut points = Vec::new();
    if precheck_kml(file, text).map_err(|e| PointsError::File(e.to_string()))? {
        let mut rest = text.as_bytes();
        match kml::KmlReader::<_, f64>::from_reader(&mut rest).read() {
            Ok(document) => kml_points(file, &document, &mut 0, &mut points)?,
            Err(kml::Error::NoElements) => {}
            Err(error) => {
                return Err(PointsError::File(
                    syntax(file, text, text.len() - rest.len(), error.to_string()).to_string(),
                ));
            }
        }
    }
    Ok(points)
}

fn kml_points(
    file: &str,
    element: &Kml<f64>,
    placemarks: &mut usize,
    out: &mut Vec<FilePoint>,
) -> Result<(), PointsError> {
    match element {
        Kml::KmlDocument(d) => d.elements.iter().try_for_each(|e| kml_points(file, e, placemarks, out)),
        Kml::Document { elements, .. } => elements.iter().try_for_each(|e| kml_points(file, e, placemarks, out)),
        Kml::Folder(f) => f.elements.iter().try_for_each(|e| kml_points(file, e, placemarks, out)),
        Kml::Placemark(p) => {
            *placemarks += 1;
            let place = match &p.name {
                Some(n) => format!("Placemark {} ({n:?})", *placemarks),
                None => format!("Placemark {}", *placemarks),
            };
            let hover_s = kml_hover(file, &place, &p.children)?;
            match &p.geometry {
                Some(g) => kml_geometry(file, &place, g, (p.name.clone(), hover_s), out),
                None => Err(PointsError::NotAPoint {
                    file: file.to_owned(),
                    place,
                    kind: "Placemark without a geometry".into(),
                }),
            }
        }
        Kml::Point(p) => {
            *placemarks += 1;
            let place = format!("Point {}", *placemarks);
            kml_geometry(file, &place, &KmlGeometry::Point(p.clone()), (None, None), out)
        }
        Kml::LineString(_) | Kml::LinearRing(_) | Kml::Polygon(_) | Kml::MultiGeometry(_) => {
            Err(PointsError::NotAPoint {
                file: file.to_owned(),
                place: "a loose geometry".into(),
                kind: "non-point geometry".into(),
            })
        }
        _ => Ok(()),
    }
}

/// The `hover_s` of a Placemark's `<ExtendedData><Data name="hover_s"><value>`.
fn kml_hover(file: &str, place: &str, children: &[kml::types::Element]) -> Result<Option<f64>, PointsError> {
    for extended in children.iter().filter(|e| e.name == "ExtendedData") {
        for data in extended.children.iter().filter(|d| d.name == "Data") {
            if data.attrs.get("name").map(String::as_str) != Some("hover_s") {
                continue;
            }
            let value =
                data.children.iter().find(|v| v.name == "value").and_then(|v| v.content.clone()).unwrap_or_default();
            return value.trim().parse::<f64>().ok().filter(|v| v.is_finite()).map(Some).ok_or_else(|| {
                PointsError::Value {
                    file: file.to_owned(),
                    place: place.to_owned(),
                    reason: format!("hover_s {value:?} is not a number"),
                }
            });
        }
    }
    Ok(None)
}

fn kml_geometry(
    file: &str,
    place: &str,
    geometry: &KmlGeometry<f64>,
    (name, hover_s): (Option<String>, Option<f64>),
    out: &mut Vec<FilePoint>,
) -> Result<(), PointsError> {
    match geometry {
        KmlGeometry::Point(p) => {
            let at = LatLon { lat_deg: p.coord.y, lon_deg: p.coord.x };
            check_lat_lon(at).map_err(|reason| PointsError::Value {
                file: file.to_owned(),
                place: place.to_owned(),
                reason,
            })?;
            out.push(FilePoint { name, at: FileAt::LatLon(at), hover_s });
            Ok(())
        }
        KmlGeometry::MultiGeometry(m) => {
            m.geometries.iter().try_for_each(|g| kml_geometry(file, place, g, (name.clone(), hover_s), out))
        }
        other => {
            let kind = match other {
                KmlGeometry::LineString(_) => "LineString",
                KmlGeometry::LinearRing(_) => "LinearRing",
                KmlGeometry::Polygon(_) => "Polygon",
                _ => "non-point geometry",
            };
            Err(PointsError::NotAPoint { file: file.to_owned(), place: place.to_owned(), kind: kind.into() })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn error(file: &str, text: &str) -> String {
        read_points_file(file, text.as_bytes()).unwrap_err().to_string()
    }

    #[test]
    fn csv_in_both_frames_with_names_and_hovers() {
        let f = read_points_file("a.csv", b"x_m,y_m,name,hover_s\n10,20,Pump,4\n30,40,,\n").unwrap();
        assert_eq!(f.points.len(), 2);
        assert_eq!(f.points[0].name.as_deref(), Some("Pump"));
        assert_eq!(f.points[0].hover_s, Some(4.0));
        assert_eq!(f.points[1].at, FileAt::Local(DVec2::new(30.0, 40.0)));
        assert!(!f.is_geographic());
        let g = read_points_file("b.csv", b"name,lon,lat\nA,2.35,48.85\n").unwrap();
        assert_eq!(g.points[0].at, FileAt::LatLon(LatLon { lat_deg: 48.85, lon_deg: 2.35 }));
    }

    #[test]
    fn bad_files_get_one_clear_error_each() {
        assert!(error("e.csv", "  \n").contains("no point found"));
        assert!(error("e.csv", "x_m,y_m\n").contains("no point found"));
        assert!(error("h.csv", "east,north\n1,2\n").contains("unknown CSV header \"east,north\""));
        assert!(error("h.csv", "lat,lon,x_m,y_m\n1,2,3,4\n").contains("unknown CSV header"));
        assert!(error("n.csv", "x_m,y_m\n1,2\n3,NaN\n").contains("line 3: y_m \"NaN\" is not a number"));
        assert!(error("r.csv", "lat,lon\n91,2\n").contains("line 2: latitude 91 is outside -90 to 90"));
        let line = r#"{"type":"FeatureCollection","features":[
            {"type":"Feature","properties":{"name":"A"},"geometry":{"type":"Point","coordinates":[2,48]}},
            {"type":"Feature","properties":{"name":"Road"},"geometry":{"type":"LineString","coordinates":[[2,48],[3,48]]}}]}"#;
        let text = error("p.geojson", line);
        assert!(text.contains("feature 2 (\"Road\") is a LineString"), "{text}");
        let kml = r"<kml><Document><Placemark><name>Field</name><Polygon><outerBoundaryIs><LinearRing>
            <coordinates>0,0 1,0 1,1 0,0</coordinates></LinearRing></outerBoundaryIs></Polygon></Placemark></Document></kml>";
        assert!(error("p.kml", kml).contains("Placemark 1 (\"Field\") is a Polygon"));
    }

    #[test]
    fn geojson_and_kml_give_names_and_hovers() {
        let json = r#"{"type":"FeatureCollection","features":[
            {"type":"Feature","properties":{"name":"T1","hover_s":8},"geometry":{"type":"Point","coordinates":[2.1,48.2]}},
            {"type":"Feature","properties":{"name":"T"},"geometry":{"type":"MultiPoint","coordinates":[[2.2,48.2],[2.3,48.2]]}}]}"#;
        let f = read_points_file("t.geojson", json.as_bytes()).unwrap();
        let names: Vec<_> = f.points.iter().map(|p| p.name.clone().unwrap_or_default()).collect();
        assert_eq!(names, ["T1", "T 1", "T 2"]);
        assert_eq!(f.points[0].hover_s, Some(8.0));
        let kml = r#"<kml><Document><Placemark><name>Pole</name><ExtendedData><Data name="hover_s"><value>3</value></Data></ExtendedData>
            <Point><coordinates>2.1,48.2</coordinates></Point></Placemark></Document></kml>"#;
        let k = read_points_file("p.kml", kml.as_bytes()).unwrap();
        assert_eq!(k.points[0].name.as_deref(), Some("Pole"));
        assert_eq!(k.points[0].hover_s, Some(3.0));
    }
}
