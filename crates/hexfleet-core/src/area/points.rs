//! Named points of a GeoJSON or KML file: the bases of a bases file.

use geojson::{GeoJson, GeometryValue};
use kml::Kml;
use kml::types::Geometry as KmlGeometry;

use super::AreaError;
use super::file::{Format, MAX_FILE_BYTES, decode, detect_format, json_error, precheck_kml, syntax};
use crate::geo::LatLon;

/// A point of a file with the name it carries (`name` property, or a
/// Placemark's `<name>`), if any.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedPoint {
    /// Its name, if the file gives one.
    pub name: Option<String>,
    /// Where it is.
    pub at: LatLon,
}

/// The points of a GeoJSON file (`Point` and `MultiPoint` geometries, bare or
/// in features) or a KML file (Points, in Placemarks or loose), in document
/// order; other geometries are skipped. A file without points is an error.
pub fn read_points(file: &str, bytes: &[u8]) -> Result<Vec<NamedPoint>, AreaError> {
    if bytes.len() > MAX_FILE_BYTES {
        return Err(AreaError::TooLarge { file: file.to_owned(), size: bytes.len(), limit: MAX_FILE_BYTES });
    }
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    let format = detect_format(file, bytes)?;
    let text = decode(file, bytes)?;
    let mut points = Vec::new();
    match format {
        Format::GeoJson => {
            let document: GeoJson = serde_json::from_str(text).map_err(|e| json_error(file, text, &e))?;
            match &document {
                GeoJson::Geometry(g) => geojson_points(&g.value, None, &mut points),
                GeoJson::Feature(f) => feature_points(f, &mut points),
                GeoJson::FeatureCollection(c) => c.features.iter().for_each(|f| feature_points(f, &mut points)),
            }
        }
        Format::Kml => {
            if precheck_kml(file, text)? {
                let mut rest = text.as_bytes();
                match kml::KmlReader::<_, f64>::from_reader(&mut rest).read() {
                    Ok(document) => kml_points(&document, None, &mut points),
                    Err(kml::Error::NoElements) => {}
                    Err(error) => return Err(syntax(file, text, text.len() - rest.len(), error.to_string())),
                }
            }
        }
    }
    if points.is_empty() {
        return Err(AreaError::NoPoint { file: file.to_owned() });
    }
    Ok(points)
}

fn feature_points(feature: &geojson::Feature, out: &mut Vec<NamedPoint>) {
    let name = feature.property("name").and_then(serde_json::Value::as_str).map(str::to_owned);
    if let Some(g) = &feature.geometry {
        geojson_points(&g.value, name, out);
    }
}

fn geojson_points(value: &GeometryValue, name: Option<String>, out: &mut Vec<NamedPoint>) {
    let point = |p: &geojson::Position| match p.as_slice() {
        &[lon_deg, lat_deg, ..] => Some(LatLon { lat_deg, lon_deg }),
        _ => None,
    };
    match value {
        GeometryValue::Point { coordinates } => {
            out.extend(point(coordinates).map(|at| NamedPoint { name, at }));
        }
        GeometryValue::MultiPoint { coordinates } => {
            let many = coordinates.len() > 1;
            for (k, p) in coordinates.iter().enumerate() {
                let name = name.as_ref().map(|n| if many { format!("{n} {}", k + 1) } else { n.clone() });
                out.extend(point(p).map(|at| NamedPoint { name, at }));
            }
        }
        GeometryValue::GeometryCollection { geometries } => {
            for g in geometries {
                geojson_points(&g.value, name.clone(), out);
            }
        }
        _ => {}
    }
}

fn kml_points(element: &Kml<f64>, name: Option<String>, out: &mut Vec<NamedPoint>) {
    match element {
        Kml::KmlDocument(d) => d.elements.iter().for_each(|e| kml_points(e, None, out)),
        Kml::Document { elements, .. } => elements.iter().for_each(|e| kml_points(e, None, out)),
        Kml::Folder(f) => f.elements.iter().for_each(|e| kml_points(e, None, out)),
        Kml::Placemark(p) => {
            if let Some(g) = &p.geometry {
                kml_geometry(g, p.name.clone(), out);
            }
        }
        Kml::Point(p) => kml_geometry(&KmlGeometry::Point(p.clone()), name, out),
        _ => {}
    }
}

fn kml_geometry(geometry: &KmlGeometry<f64>, name: Option<String>, out: &mut Vec<NamedPoint>) {
    match geometry {
        KmlGeometry::Point(p) => out.push(NamedPoint { name, at: LatLon { lat_deg: p.coord.y, lon_deg: p.coord.x } }),
        KmlGeometry::MultiGeometry(m) => m.geometries.iter().for_each(|g| kml_geometry(g, name.clone(), out)),
        _ => {}
    }
}
