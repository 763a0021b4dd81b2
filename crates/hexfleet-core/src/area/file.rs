//! Reads the polygons of a GeoJSON or KML area file. Takes the file's bytes, so it has no filesystem
//! access and builds for `wasm32`.

use geo_types::{Coord, LineString, Polygon};
use geojson::{GeoJson, Geometry, GeometryValue, Position};
use kml::Kml;
use kml::types::{Geometry as KmlGeometry, LinearRing, Placemark, Polygon as KmlPolygon};
use quick_xml::events::Event;

use super::AreaError;
use super::validate::check_polygon;

/// Largest area file read, bytes.
pub const MAX_FILE_BYTES: usize = 32 * 1024 * 1024;

/// The byte order mark some editors put at the start of UTF-8 text.
const UTF8_BOM: &[u8] = b"\xEF\xBB\xBF";

/// The `type` values of RFC 7946.
const GEOJSON_TYPES: [&str; 9] = [
    "Feature",
    "FeatureCollection",
    "Point",
    "MultiPoint",
    "LineString",
    "MultiLineString",
    "Polygon",
    "MultiPolygon",
    "GeometryCollection",
];

/// The KML elements accepted as a document's root element.
const KML_ROOTS: [&[u8]; 9] = [
    b"kml",
    b"Document",
    b"Folder",
    b"Placemark",
    b"Polygon",
    b"MultiGeometry",
    b"Point",
    b"LineString",
    b"LinearRing",
];

/// Longest feature or placemark name quoted in messages, characters.
const MAX_NAME_CHARS: usize = 60;

/// An area file's format.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Format {
    /// RFC 7946 GeoJSON.
    GeoJson,
    /// OGC KML 2.2 or 2.3.
    Kml,
}

/// The polygons of a GeoJSON or KML file, each checked with `check_polygon`.
///
/// `file` is the file's name as the user gave it: messages start with it, and its extension
/// (`.geojson` or `.json`, `.kml`; any case) picks the format. Without one of those the content
/// does: `{` first is GeoJSON, `<` first is KML. The text must be UTF-8 (a byte order mark is
/// skipped).
///
/// GeoJSON may be a `Polygon` or `MultiPolygon` geometry, a `GeometryCollection` of them, a `Feature`
/// or a `FeatureCollection`. KML may hold `Polygon`s in `Placemark`s, `MultiGeometry`s, `Folder`s and
/// `Document`s at any depth. Any other geometry is refused ([`AreaError::UnsupportedGeometry`]), as
/// are a GeoJSON feature with a null geometry and a placemark without one. Every ring must be closed
/// (its last position repeats its first) and have at least 4 positions; altitudes are ignored.
///
/// Polygons come back in document order. Each is checked with [`check_polygon`] under the place
/// `"<file>: feature N, polygon M"` (GeoJSON; `"<file>: polygon M"` for a bare geometry) or
/// `"<file>: placemark N, polygon M"` (KML; `"<file>: polygon M"` outside any placemark), numbered
/// from 1, with the feature's `name` property or the placemark's name quoted after its number if
/// it has one, e.g. `area.kml: placemark 2 ("Airfield"), polygon 1`.
///
/// # Errors
///
/// The first problem found, in document order: [`AreaError::TooLarge`] over [`MAX_FILE_BYTES`],
/// [`AreaError::UnknownFormat`] for neither GeoJSON nor KML (or JSON that is not GeoJSON, or XML whose
/// root is not KML), [`AreaError::Syntax`] with the line and column of text that does not parse,
/// [`AreaError::UnsupportedGeometry`], [`AreaError::Ring`] for an unusable ring and
/// [`AreaError::NoPolygon`] when there is no polygon at all.
pub fn read_polygons(file: &str, bytes: &[u8]) -> Result<Vec<Polygon<f64>>, AreaError> {
    if bytes.len() > MAX_FILE_BYTES {
        return Err(AreaError::TooLarge { file: file.to_owned(), size: bytes.len(), limit: MAX_FILE_BYTES });
    }
    let bytes = bytes.strip_prefix(UTF8_BOM).unwrap_or(bytes);
    let format = detect_format(file, bytes)?;
    let text = decode(file, bytes)?;
    let polygons = match format {
        Format::GeoJson => geojson_polygons(file, text)?,
        Format::Kml => kml_polygons(file, text)?,
    };
    if polygons.is_empty() {
        return Err(AreaError::NoPolygon { file: file.to_owned() });
    }
    Ok(polygons)
}

/// The format, by the name's extension, else by the first non-blank byte.
pub(crate) fn detect_format(file: &str, bytes: &[u8]) -> Result<Format, AreaError> {
    let unknown = |reason: String| AreaError::UnknownFormat { file: file.to_owned(), reason };
    let Some(first) = bytes.iter().position(|b| !b.is_ascii_whitespace()) else {
        return Err(unknown("the file is empty".to_owned()));
    };
    if bytes.starts_with(b"PK\x03\x04") || has_extension(file, ".kmz") {
        return Err(unknown("a zip archive, such as KMZ, is not read; extract the .kml file inside it".to_owned()));
    }
    if bytes.starts_with(b"\xFF\xFE") || bytes.starts_with(b"\xFE\xFF") {
        return Err(unknown("UTF-16 text; save the file as UTF-8".to_owned()));
    }
    if has_extension(file, ".geojson") || has_extension(file, ".json") {
        return Ok(Format::GeoJson);
    }
    if has_extension(file, ".kml") {
        return Ok(Format::Kml);
    }
    match bytes[first] {
        b'{' => Ok(Format::GeoJson),
        b'<' => Ok(Format::Kml),
        _ => {
            let start: String =
                String::from_utf8_lossy(&bytes[first..bytes.len().min(first + 40)]).chars().take(12).collect();
            Err(unknown(format!("it starts with {start:?}, neither `{{` (GeoJSON) nor `<` (KML)")))
        }
    }
}

/// Whether the file name ends with `extension` (given in lower case), in any case.
fn has_extension(file: &str, extension: &str) -> bool {
    file.len() >= extension.len()
        && file.is_char_boundary(file.len() - extension.len())
        && file[file.len() - extension.len()..].eq_ignore_ascii_case(extension)
}

/// The bytes as UTF-8 text, or where they stop being UTF-8.
pub(crate) fn decode<'a>(file: &str, bytes: &'a [u8]) -> Result<&'a str, AreaError> {
    std::str::from_utf8(bytes).map_err(|error| {
        let valid = error.valid_up_to();
        // The prefix is valid UTF-8 by definition; the fallback is never taken.
        let prefix = std::str::from_utf8(&bytes[..valid]).unwrap_or_default();
        syntax(file, prefix, valid, "this is not UTF-8 text; save the file as UTF-8".to_owned())
    })
}

/// A syntax error at a byte offset of `text`.
pub(crate) fn syntax(file: &str, text: &str, offset: usize, message: String) -> AreaError {
    let (line, column) = line_column(text, offset);
    AreaError::Syntax { file: file.to_owned(), line, column, message }
}

/// The 1-based line and column (in characters) of a byte offset.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..text.floor_char_boundary(offset)];
    let line_start = before.rfind('\n').map_or(0, |newline| newline + 1);
    let line = before.bytes().filter(|&b| b == b'\n').count() + 1;
    (line, before[line_start..].chars().count() + 1)
}

/// A name for messages: trimmed, shortened, quoted; `None` if blank.
fn quoted_name(name: &str) -> Option<String> {
    let name = name.trim();
    if name.is_empty() {
        return None;
    }
    if name.chars().count() > MAX_NAME_CHARS {
        let short: String = name.chars().take(MAX_NAME_CHARS - 1).collect();
        return Some(format!("{:?}", format!("{short}…")));
    }
    Some(format!("{name:?}"))
}

/// `label` followed by ` ("name")` if there is a name.
fn with_name(label: String, name: Option<&str>) -> String {
    match name.and_then(quoted_name) {
        Some(name) => format!("{label} ({name})"),
        None => label,
    }
}

/// Checks a ring's raw points (before [`geo_types`] closes it) and makes it a line string.
fn closed_ring(place: &str, points: Vec<Coord<f64>>) -> Result<LineString<f64>, AreaError> {
    let fail = |reason: String| AreaError::Ring { place: place.to_owned(), reason };
    // A non-finite end is reported by `check_polygon`, with its number.
    let finite = |c: &Coord<f64>| c.x.is_finite() && c.y.is_finite();
    if let (Some(first), Some(last)) = (points.first(), points.last())
        && first != last
        && finite(first)
        && finite(last)
    {
        return Err(fail("is not closed (its last point must repeat the first)".to_owned()));
    }
    if points.len() < 4 {
        let noun = if points.len() == 1 { "point" } else { "points" };
        return Err(fail(format!("has {} {noun}; a closed ring needs at least 4", points.len())));
    }
    Ok(LineString::new(points))
}

/// "outer ring" for ring 0, else "hole K".
fn ring_name(ring: usize) -> String {
    if ring == 0 { "outer ring".to_owned() } else { format!("hole {ring}") }
}

// ---------------------------------------------------------------------------------------------
// GeoJSON

/// The polygons of a GeoJSON text, in document order.
fn geojson_polygons(file: &str, text: &str) -> Result<Vec<Polygon<f64>>, AreaError> {
    let document: GeoJson = serde_json::from_str(text).map_err(|error| json_error(file, text, &error))?;
    let mut polygons = Vec::new();
    match &document {
        GeoJson::Geometry(geometry) => {
            let mut owner = GeoJsonOwner { file, label: None, polygons: 0 };
            // A bare collection's members are named by their number alone.
            let place =
                if matches!(geometry.value, GeometryValue::GeometryCollection { .. }) { "" } else { "the geometry" };
            owner.geometry(geometry, place, &mut polygons)?;
        }
        GeoJson::Feature(feature) => feature_polygons(file, 1, feature, &mut polygons)?,
        GeoJson::FeatureCollection(collection) => {
            for (index, feature) in collection.features.iter().enumerate() {
                feature_polygons(file, index + 1, feature, &mut polygons)?;
            }
        }
    }
    Ok(polygons)
}

/// A feature's polygons, appended to `polygons`.
fn feature_polygons(
    file: &str,
    number: usize,
    feature: &geojson::Feature,
    polygons: &mut Vec<Polygon<f64>>,
) -> Result<(), AreaError> {
    let name = feature.property("name").and_then(serde_json::Value::as_str);
    let label = with_name(format!("feature {number}"), name);
    let Some(geometry) = &feature.geometry else {
        return Err(AreaError::UnsupportedGeometry {
            file: file.to_owned(),
            place: label,
            kind: "null geometry".to_owned(),
        });
    };
    let mut owner = GeoJsonOwner { file, label: Some(label.clone()), polygons: 0 };
    owner.geometry(geometry, &label, polygons)
}

/// Where a GeoJSON geometry's polygons belong: a feature, or none for a bare geometry.
struct GeoJsonOwner<'a> {
    /// The file's name.
    file: &'a str,
    /// `feature N ("name")`, or `None` for a bare geometry.
    label: Option<String>,
    /// Polygons of this owner so far.
    polygons: usize,
}

impl GeoJsonOwner<'_> {
    /// Appends a geometry's polygons; `place` names it for [`AreaError::UnsupportedGeometry`] (empty
    /// for a bare `GeometryCollection`).
    fn geometry(&mut self, geometry: &Geometry, place: &str, out: &mut Vec<Polygon<f64>>) -> Result<(), AreaError> {
        match &geometry.value {
            GeometryValue::Polygon { coordinates } => out.push(self.polygon(coordinates)?),
            GeometryValue::MultiPolygon { coordinates } => {
                for polygon in coordinates {
                    out.push(self.polygon(polygon)?);
                }
            }
            GeometryValue::GeometryCollection { geometries } => {
                for (index, member) in geometries.iter().enumerate() {
                    let member_place = if place.is_empty() {
                        format!("geometry {} of the collection", index + 1)
                    } else {
                        format!("{place}, geometry {} of the collection", index + 1)
                    };
                    self.geometry(member, &member_place, out)?;
                }
            }
            other => {
                return Err(AreaError::UnsupportedGeometry {
                    file: self.file.to_owned(),
                    place: place.to_owned(),
                    kind: other.type_name().to_owned(),
                });
            }
        }
        Ok(())
    }

    /// The next polygon of this owner, from its raw rings.
    fn polygon(&mut self, rings: &[Vec<Position>]) -> Result<Polygon<f64>, AreaError> {
        self.polygons += 1;
        let place = match &self.label {
            Some(label) => format!("{}: {label}, polygon {}", self.file, self.polygons),
            None => format!("{}: polygon {}", self.file, self.polygons),
        };
        if rings.is_empty() {
            return Err(AreaError::Ring { place, reason: "has no rings".to_owned() });
        }
        let mut lines = Vec::with_capacity(rings.len());
        for (index, ring) in rings.iter().enumerate() {
            let ring_place = format!("{place}, {}", ring_name(index));
            let mut points = Vec::with_capacity(ring.len());
            for (number, position) in (1..).zip(ring) {
                let &[x, y, ..] = position.as_slice() else {
                    let count = position.len();
                    let noun = if count == 1 { "number" } else { "numbers" };
                    return Err(AreaError::Ring {
                        place: ring_place,
                        reason: format!("point {number} has {count} {noun}; a position needs longitude and latitude"),
                    });
                };
                points.push(Coord { x, y });
            }
            lines.push(closed_ring(&ring_place, points)?);
        }
        let exterior = lines.remove(0);
        let polygon = Polygon::new(exterior, lines);
        check_polygon(&place, &polygon)?;
        Ok(polygon)
    }
}

/// A JSON error: a syntax error where `serde_json` says, or not GeoJSON at all.
pub(crate) fn json_error(file: &str, text: &str, error: &serde_json::Error) -> AreaError {
    let full = error.to_string();
    let suffix = format!(" at line {} column {}", error.line(), error.column());
    let message = full.strip_suffix(&suffix).unwrap_or(&full).to_owned();
    if error.classify() == serde_json::error::Category::Data {
        match geojson_type(text) {
            None => return AreaError::UnknownFormat { file: file.to_owned(), reason: format!("JSON, but {message}") },
            Some(kind) if !GEOJSON_TYPES.contains(&kind.as_str()) => {
                return AreaError::UnknownFormat {
                    file: file.to_owned(),
                    reason: format!("JSON whose \"type\" is {kind:?}, not a GeoJSON type"),
                };
            }
            Some(_) => {}
        }
    }
    // serde_json counts lines from 1 and bytes from 1 (0 at a line's start); columns here are characters.
    let line_start = if error.line() <= 1 {
        0
    } else {
        text.match_indices('\n').nth(error.line() - 2).map_or(text.len(), |(newline, _)| newline + 1)
    };
    syntax(file, text, line_start + error.column().saturating_sub(1), message)
}

/// The top-level `type` member of a JSON object, if it has a string one.
fn geojson_type(text: &str) -> Option<String> {
    #[derive(serde::Deserialize)]
    struct Probe {
        /// The object's `type` member.
        #[serde(rename = "type")]
        kind: Option<String>,
    }
    serde_json::from_str::<Probe>(text).ok()?.kind
}

// ---------------------------------------------------------------------------------------------
// KML

/// The polygons of a KML text, in document order.
fn kml_polygons(file: &str, text: &str) -> Result<Vec<Polygon<f64>>, AreaError> {
    if !precheck_kml(file, text)? {
        return Ok(Vec::new());
    }
    let mut rest = text.as_bytes();
    let parsed = kml::KmlReader::<_, f64>::from_reader(&mut rest).read();
    let document = match parsed {
        Ok(document) => document,
        Err(kml::Error::NoElements) => return Ok(Vec::new()),
        // The reader stops just after the event it could not use.
        Err(error) => return Err(syntax(file, text, text.len() - rest.len(), error.to_string())),
    };
    let mut walk = KmlWalk { file, placemarks: 0, loose_geometries: 0, loose_polygons: 0, polygons: Vec::new() };
    walk.element(&document)?;
    Ok(walk.polygons)
}

/// Checks what the `kml` crate does not report with a position, or would panic or loop on: that
/// the XML is well formed with every element closed, that the root element is a KML one, that every
/// `<coordinates>` tuple is `lon,lat[,alt]` and that every `<Point>` has one. Returns whether the
/// text has a root element at all.
pub(crate) fn precheck_kml(file: &str, text: &str) -> Result<bool, AreaError> {
    let mut reader = quick_xml::Reader::from_str(text);
    let mut open: Vec<(String, usize)> = Vec::new();
    let mut has_root = false;
    let mut coordinates: Option<CoordinateText> = None;
    let mut point: Option<(usize, usize)> = None;
    loop {
        let start = offset(reader.buffer_position());
        let event = reader
            .read_event()
            .map_err(|error| syntax(file, text, offset(reader.error_position()), format!("malformed XML: {error}")))?;
        let end = offset(reader.buffer_position());
        match event {
            Event::Start(element) => {
                if !has_root {
                    has_root = true;
                    check_kml_root(file, &element)?;
                }
                match element.local_name().as_ref() {
                    b"coordinates" => coordinates = Some(CoordinateText::default()),
                    b"Point" => point = Some((start, 0)),
                    _ => {}
                }
                open.push((String::from_utf8_lossy(element.name().as_ref()).into_owned(), start));
            }
            Event::Empty(element) if !has_root => {
                has_root = true;
                check_kml_root(file, &element)?;
            }
            Event::End(element) => {
                open.pop();
                match element.local_name().as_ref() {
                    b"coordinates" => {
                        if let Some(found) = coordinates.take() {
                            let tuples = found.check(file, text)?;
                            if let Some((_, count)) = point.as_mut() {
                                *count += tuples;
                            }
                        }
                    }
                    b"Point" => {
                        if let Some((at, 0)) = point.take() {
                            return Err(syntax(file, text, at, "<Point> without coordinates".to_owned()));
                        }
                    }
                    _ => {}
                }
            }
            Event::Text(_) => {
                let piece = &text[start..end];
                if let Some(found) = coordinates.as_mut() {
                    found.push(piece, start);
                } else if open.is_empty()
                    && let Some(first) = piece.find(|c: char| !c.is_whitespace())
                {
                    return Err(syntax(
                        file,
                        text,
                        start + first,
                        "text outside the root element; is this KML?".to_owned(),
                    ));
                }
            }
            Event::CData(_) => {
                // `<![CDATA[` … `]]>`
                if let Some(found) = coordinates.as_mut()
                    && end >= start + 12
                {
                    found.push(&text[start + 9..end - 3], start + 9);
                }
            }
            Event::GeneralRef(reference) => {
                if let Some(found) = coordinates.as_mut() {
                    let name = String::from_utf8_lossy(&reference).into_owned();
                    let resolved = match reference.resolve_char_ref() {
                        Ok(Some(character)) => Some(character.to_string()),
                        Ok(None) => quick_xml::escape::resolve_xml_entity(&name).map(str::to_owned),
                        Err(_) => None,
                    };
                    let Some(resolved) = resolved else {
                        return Err(syntax(file, text, start, format!("unknown entity &{name};")));
                    };
                    found.push_resolved(&resolved, start);
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    if let Some((name, at)) = open.last() {
        let (line, _) = line_column(text, *at);
        return Err(syntax(file, text, text.len(), format!("the file ends before <{name}> of line {line} is closed")));
    }
    Ok(has_root)
}

/// Refuses XML whose root element is not a KML one.
fn check_kml_root(file: &str, root: &quick_xml::events::BytesStart<'_>) -> Result<(), AreaError> {
    if KML_ROOTS.contains(&root.local_name().as_ref()) {
        return Ok(());
    }
    let name = String::from_utf8_lossy(root.name().as_ref()).into_owned();
    Err(AreaError::UnknownFormat {
        file: file.to_owned(),
        reason: format!("the XML root element is <{name}>, not <kml>"),
    })
}

/// A reader position as an index.
fn offset(position: u64) -> usize {
    usize::try_from(position).unwrap_or(usize::MAX)
}

/// The text of a `<coordinates>` element, with where each piece of it is in the file.
#[derive(Default)]
struct CoordinateText {
    /// The text, entities resolved.
    text: String,
    /// (start in `text`, offset in the file, whether the piece is the file's text verbatim).
    pieces: Vec<(usize, usize, bool)>,
}

impl CoordinateText {
    /// Appends text found verbatim at `at`.
    fn push(&mut self, piece: &str, at: usize) {
        self.pieces.push((self.text.len(), at, true));
        self.text.push_str(piece);
    }

    /// Appends a resolved entity found at `at`.
    fn push_resolved(&mut self, piece: &str, at: usize) {
        self.pieces.push((self.text.len(), at, false));
        self.text.push_str(piece);
    }

    /// Where in the file a byte of `text` comes from.
    fn file_offset(&self, index: usize) -> usize {
        let piece = self.pieces.partition_point(|&(start, _, _)| start <= index).saturating_sub(1);
        match self.pieces.get(piece) {
            Some(&(start, at, true)) => at + (index - start),
            Some(&(_, at, false)) => at,
            None => 0,
        }
    }

    /// Checks every tuple as the `kml` crate reads them; returns how many there are.
    fn check(&self, file: &str, text: &str) -> Result<usize, AreaError> {
        let mut count = 0;
        for tuple in self.text.split_whitespace() {
            let mut parts = tuple.split(',');
            let x = parts.next().map(str::parse::<f64>);
            let y = parts.next().map(str::parse::<f64>);
            let z = parts.next().map(str::parse::<f64>);
            if !matches!((x, y), (Some(Ok(_)), Some(Ok(_)))) || matches!(z, Some(Err(_))) {
                let index = tuple.as_ptr().addr() - self.text.as_ptr().addr();
                let hint = if tuple.starts_with(',') || tuple.ends_with(',') {
                    " (a coordinate must not contain spaces)"
                } else {
                    ""
                };
                let message = format!("coordinate {tuple:?} is not longitude,latitude[,altitude]{hint}");
                return Err(syntax(file, text, self.file_offset(index), message));
            }
            count += 1;
        }
        Ok(count)
    }
}

/// Walks a parsed KML document in order, numbering placemarks and collecting polygons.
struct KmlWalk<'a> {
    /// The file's name.
    file: &'a str,
    /// Placemarks so far.
    placemarks: usize,
    /// Geometries outside any placemark so far.
    loose_geometries: usize,
    /// Polygons outside any placemark so far.
    loose_polygons: usize,
    /// The polygons found.
    polygons: Vec<Polygon<f64>>,
}

impl KmlWalk<'_> {
    /// Visits an element and what it contains.
    fn element(&mut self, element: &Kml<f64>) -> Result<(), AreaError> {
        match element {
            Kml::KmlDocument(document) => self.elements(&document.elements),
            Kml::Document { elements, .. } => self.elements(elements),
            Kml::Folder(folder) => self.elements(&folder.elements),
            Kml::Placemark(placemark) => self.placemark(placemark),
            Kml::Polygon(polygon) => self.loose(&KmlGeometry::Polygon(polygon.clone())),
            Kml::MultiGeometry(multi) => self.loose(&KmlGeometry::MultiGeometry(multi.clone())),
            Kml::Point(point) => self.loose(&KmlGeometry::Point(point.clone())),
            Kml::LineString(line) => self.loose(&KmlGeometry::LineString(line.clone())),
            Kml::LinearRing(ring) => self.loose(&KmlGeometry::LinearRing(ring.clone())),
            _ => Ok(()),
        }
    }

    /// Visits elements in order.
    fn elements(&mut self, elements: &[Kml<f64>]) -> Result<(), AreaError> {
        elements.iter().try_for_each(|element| self.element(element))
    }

    /// A geometry outside any placemark.
    fn loose(&mut self, geometry: &KmlGeometry<f64>) -> Result<(), AreaError> {
        self.loose_geometries += 1;
        let place = format!("geometry {} outside any placemark", self.loose_geometries);
        let mut count = std::mem::take(&mut self.loose_polygons);
        let result = self.geometry(geometry, None, &place, &mut count);
        self.loose_polygons = count;
        result
    }

    /// A placemark, which must have a polygon geometry.
    fn placemark(&mut self, placemark: &Placemark<f64>) -> Result<(), AreaError> {
        self.placemarks += 1;
        let label = with_name(format!("placemark {}", self.placemarks), placemark.name.as_deref());
        let Some(geometry) = &placemark.geometry else {
            // The `kml` crate keeps geometries it does not model (gx:Track, Model) as children.
            let kind = placemark
                .children
                .iter()
                .find(|child| matches!(child.name.as_str(), "Track" | "MultiTrack" | "Model"))
                .map_or_else(|| "placemark without a geometry".to_owned(), |child| child.name.clone());
            return Err(AreaError::UnsupportedGeometry { file: self.file.to_owned(), place: label, kind });
        };
        let mut count = 0;
        self.geometry(geometry, Some(&label), &label, &mut count)
    }

    /// A geometry of `owner` (a placemark's label, or `None` outside any); `place` names it.
    fn geometry(
        &mut self,
        geometry: &KmlGeometry<f64>,
        owner: Option<&str>,
        place: &str,
        count: &mut usize,
    ) -> Result<(), AreaError> {
        let kind = match geometry {
            KmlGeometry::Polygon(polygon) => {
                *count += 1;
                let polygon_place = match owner {
                    Some(owner) => format!("{}: {owner}, polygon {count}", self.file),
                    None => format!("{}: polygon {count}", self.file),
                };
                self.polygons.push(kml_polygon(&polygon_place, polygon)?);
                return Ok(());
            }
            KmlGeometry::MultiGeometry(multi) => {
                for (index, member) in multi.geometries.iter().enumerate() {
                    let member_place = format!("{place}, geometry {} of the MultiGeometry", index + 1);
                    self.geometry(member, owner, &member_place, count)?;
                }
                return Ok(());
            }
            KmlGeometry::Point(_) => "Point".to_owned(),
            KmlGeometry::LineString(_) => "LineString".to_owned(),
            KmlGeometry::LinearRing(_) => "LinearRing".to_owned(),
            KmlGeometry::Element(element) => element.name.clone(),
            _ => "geometry of an unknown kind".to_owned(),
        };
        Err(AreaError::UnsupportedGeometry { file: self.file.to_owned(), place: place.to_owned(), kind })
    }
}

/// A KML polygon from its raw rings, checked.
fn kml_polygon(place: &str, polygon: &KmlPolygon<f64>) -> Result<Polygon<f64>, AreaError> {
    let ring = |index: usize, ring: &LinearRing<f64>| {
        let points = ring.coords.iter().map(|c| Coord { x: c.x, y: c.y }).collect();
        closed_ring(&format!("{place}, {}", ring_name(index)), points)
    };
    let exterior = ring(0, &polygon.outer)?;
    let interiors = (1..).zip(&polygon.inner).map(|(index, inner)| ring(index, inner)).collect::<Result<_, _>>()?;
    let polygon = Polygon::new(exterior, interiors);
    check_polygon(place, &polygon)?;
    Ok(polygon)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn read(file: &str, text: &str) -> Result<Vec<Polygon<f64>>, AreaError> {
        read_polygons(file, text.as_bytes())
    }

    fn message(file: &str, text: &str) -> String {
        match read(file, text) {
            Ok(polygons) => format!("ok: {} polygons", polygons.len()),
            Err(error) => error.to_string(),
        }
    }

    fn coords(ring: &LineString<f64>) -> Vec<(f64, f64)> {
        ring.0.iter().map(|c| (c.x, c.y)).collect()
    }

    /// A GeoJSON Polygon geometry from ring texts.
    fn polygon_json(rings: &[&str]) -> String {
        format!(r#"{{"type": "Polygon", "coordinates": [{}]}}"#, rings.join(", "))
    }

    /// A GeoJSON Feature with a name and a geometry text.
    fn feature_json(name: &str, geometry: &str) -> String {
        format!(r#"{{"type": "Feature", "properties": {{"name": "{name}"}}, "geometry": {geometry}}}"#)
    }

    fn collection_json(features: &[String]) -> String {
        format!(r#"{{"type": "FeatureCollection", "features": [{}]}}"#, features.join(",\n"))
    }

    const SQUARE: &str = "[[2.0, 48.0], [3.0, 48.0], [3.0, 49.0], [2.0, 49.0], [2.0, 48.0]]";
    const HOLE: &str = "[[2.2, 48.2], [2.2, 48.4], [2.4, 48.4], [2.2, 48.2]]";
    const SMALL: &str = "[[4.0, 48.0], [4.5, 48.0], [4.5, 48.5], [4.0, 48.0]]";

    #[test]
    fn geojson_polygon_with_a_hole() {
        let polygons = read("area.geojson", &polygon_json(&[SQUARE, HOLE])).expect("valid");
        assert_eq!(polygons.len(), 1);
        assert_eq!(coords(polygons[0].exterior()), [(2.0, 48.0), (3.0, 48.0), (3.0, 49.0), (2.0, 49.0), (2.0, 48.0)]);
        assert_eq!(polygons[0].interiors().len(), 1);
        assert_eq!(coords(&polygons[0].interiors()[0]), [(2.2, 48.2), (2.2, 48.4), (2.4, 48.4), (2.2, 48.2)]);
    }

    #[test]
    fn geojson_positions_with_altitude_are_read() {
        let ring = "[[2.0, 48.0, 35.5], [3.0, 48.0, 36], [3.0, 49.0, 37], [2.0, 48.0, 35.5]]";
        let polygons = read("area.geojson", &polygon_json(&[ring])).expect("valid");
        assert_eq!(coords(polygons[0].exterior()), [(2.0, 48.0), (3.0, 48.0), (3.0, 49.0), (2.0, 48.0)]);
    }

    #[test]
    fn geojson_multipolygon() {
        let text = format!(r#"{{"type": "MultiPolygon", "coordinates": [[{SQUARE}, {HOLE}], [{SMALL}]]}}"#);
        let polygons = read("zones.json", &text).expect("valid");
        assert_eq!(polygons.len(), 2);
        assert_eq!(polygons[0].interiors().len(), 1);
        assert_eq!(polygons[1].exterior().0[1], Coord { x: 4.5, y: 48.0 });
    }

    #[test]
    fn geojson_feature_collection_of_two_features_in_order() {
        let text = collection_json(&[
            feature_json("Field", &polygon_json(&[SQUARE])),
            feature_json("Pond", &format!(r#"{{"type": "MultiPolygon", "coordinates": [[{SMALL}]]}}"#)),
        ]);
        let polygons = read("area.geojson", &text).expect("valid");
        assert_eq!(polygons.len(), 2);
        assert_eq!(polygons[0].exterior().0[0], Coord { x: 2.0, y: 48.0 });
        assert_eq!(polygons[1].exterior().0[0], Coord { x: 4.0, y: 48.0 });
        // A lone feature, too.
        let lone = read("area.geojson", &feature_json("Field", &polygon_json(&[SQUARE]))).expect("valid");
        assert_eq!(lone.len(), 1);
    }

    #[test]
    fn geojson_geometry_collection() {
        let text = format!(
            r#"{{"type": "GeometryCollection", "geometries": [{}, {}]}}"#,
            polygon_json(&[SQUARE]),
            polygon_json(&[SMALL])
        );
        assert_eq!(read("area.geojson", &text).expect("valid").len(), 2);
        let with_point = format!(
            r#"{{"type": "GeometryCollection", "geometries": [{}, {{"type": "Point", "coordinates": [2.5, 48.5]}}]}}"#,
            polygon_json(&[SQUARE])
        );
        assert_eq!(
            message("area.geojson", &with_point),
            "area.geojson: geometry 2 of the collection is a Point; only Polygon and MultiPolygon areas are supported"
        );
    }

    #[test]
    fn geojson_point_is_refused() {
        let text = collection_json(&[
            feature_json("Field", &polygon_json(&[SQUARE])),
            feature_json("Tower", r#"{"type": "Point", "coordinates": [2.5, 48.5]}"#),
        ]);
        assert_eq!(
            read("area.geojson", &text),
            Err(AreaError::UnsupportedGeometry {
                file: "area.geojson".to_owned(),
                place: "feature 2 (\"Tower\")".to_owned(),
                kind: "Point".to_owned(),
            })
        );
        assert_eq!(
            message("area.geojson", &text),
            "area.geojson: feature 2 (\"Tower\") is a Point; only Polygon and MultiPolygon areas are supported"
        );
        let line = r#"{"type": "LineString", "coordinates": [[2.5, 48.5], [2.6, 48.6]]}"#;
        assert_eq!(
            message("track.geojson", line),
            "track.geojson: the geometry is a LineString; only Polygon and MultiPolygon areas are supported"
        );
        let nested = feature_json(
            "Mixed",
            &format!(r#"{{"type": "GeometryCollection", "geometries": [{}, {line}]}}"#, polygon_json(&[SQUARE])),
        );
        assert_eq!(
            message("area.geojson", &nested),
            "area.geojson: feature 1 (\"Mixed\"), geometry 2 of the collection is a LineString; only Polygon and \
             MultiPolygon areas are supported"
        );
    }

    #[test]
    fn geojson_null_geometry_is_refused() {
        let text =
            r#"{"type": "FeatureCollection", "features": [{"type": "Feature", "properties": {}, "geometry": null}]}"#;
        assert_eq!(
            message("area.geojson", text),
            "area.geojson: feature 1 is a null geometry; only Polygon and MultiPolygon areas are supported"
        );
    }

    #[test]
    fn geojson_unclosed_ring_is_refused() {
        let open = "[[2.0, 48.0], [3.0, 48.0], [3.0, 49.0], [2.0, 49.0]]";
        let text = collection_json(&[feature_json("", &polygon_json(&[open]))]);
        assert_eq!(
            read("area.geojson", &text),
            Err(AreaError::Ring {
                place: "area.geojson: feature 1, polygon 1, outer ring".to_owned(),
                reason: "is not closed (its last point must repeat the first)".to_owned(),
            })
        );
        let open_hole = "[[2.2, 48.2], [2.2, 48.4], [2.4, 48.4]]";
        assert_eq!(
            message("area.geojson", &polygon_json(&[SQUARE, open_hole])),
            "area.geojson: polygon 1, hole 1 is not closed (its last point must repeat the first)"
        );
    }

    #[test]
    fn geojson_short_rings_and_positions_are_refused() {
        let short = "[[2.0, 48.0], [3.0, 48.0], [2.0, 48.0]]";
        assert_eq!(
            message("area.geojson", &polygon_json(&[short])),
            "area.geojson: polygon 1, outer ring has 3 points; a closed ring needs at least 4"
        );
        assert_eq!(
            message("area.geojson", &polygon_json(&["[]"])),
            "area.geojson: polygon 1, outer ring has 0 points; a closed ring needs at least 4"
        );
        assert_eq!(message("area.geojson", &polygon_json(&[])), "area.geojson: polygon 1 has no rings");
        let one_number = "[[2.0, 48.0], [3.0], [3.0, 49.0], [2.0, 48.0]]";
        assert_eq!(
            message("area.geojson", &polygon_json(&[one_number])),
            "area.geojson: polygon 1, outer ring point 2 has 1 number; a position needs longitude and latitude"
        );
    }

    #[test]
    fn geojson_rings_are_checked_with_their_place() {
        let bowtie = "[[2.0, 48.0], [3.0, 49.0], [3.0, 48.0], [2.0, 49.0], [2.0, 48.0]]";
        let text = collection_json(&[
            feature_json("Field", &polygon_json(&[SQUARE])),
            feature_json("Bow", &format!(r#"{{"type": "MultiPolygon", "coordinates": [[{SMALL}], [{bowtie}]]}}"#)),
        ]);
        assert_eq!(
            message("area.geojson", &text),
            "area.geojson: feature 2 (\"Bow\"), polygon 2, outer ring crosses itself near 2.50000, 48.50000"
        );
        let swapped = "[[48.0, 2.0], [48.0, 3.0], [49.0, 3.0], [48.5, 120.0], [48.0, 2.0]]";
        assert_eq!(
            message("area.geojson", &polygon_json(&[swapped])),
            "area.geojson: polygon 1, outer ring point 4: latitude 120 is outside −90…90 (are longitude and latitude \
             swapped?)"
        );
        let collinear = "[[2.0, 48.0], [2.5, 48.5], [3.0, 49.0], [2.0, 48.0]]";
        assert_eq!(
            message("area.geojson", &polygon_json(&[collinear])),
            "area.geojson: polygon 1, outer ring has zero area"
        );
        let crossing_hole = "[[2.5, 48.5], [3.5, 48.5], [3.5, 48.7], [2.5, 48.5]]";
        assert_eq!(
            message("area.geojson", &polygon_json(&[SQUARE, HOLE, crossing_hole])),
            "area.geojson: polygon 1, hole 2 crosses the outer ring near 3.00000, 48.50000"
        );
    }

    #[test]
    fn file_over_the_limit_is_refused() {
        let big = vec![b' '; MAX_FILE_BYTES + 1];
        assert_eq!(
            read_polygons("big.geojson", &big),
            Err(AreaError::TooLarge {
                file: "big.geojson".to_owned(),
                size: MAX_FILE_BYTES + 1,
                limit: MAX_FILE_BYTES
            })
        );
        assert_eq!(
            read_polygons("big.geojson", &big).map_err(|e| e.to_string()),
            Err("big.geojson: 33554433 bytes, more than the limit of 33554432 bytes".to_owned())
        );
        // At the limit, the file is read (and here found empty).
        assert!(matches!(read_polygons("big.geojson", &big[1..]), Err(AreaError::UnknownFormat { .. })));
    }

    #[test]
    fn json_syntax_error_has_line_and_column() {
        let text = "{\n  \"type\": \"Polygon\",\n  \"coordinates\": [[[2, 48], [3, 48] [3, 49], [2, 48]]]\n}\n";
        assert_eq!(
            read("area.geojson", text),
            Err(AreaError::Syntax {
                file: "area.geojson".to_owned(),
                line: 3,
                column: 37,
                message: "expected `,` or `]`".to_owned(),
            })
        );
        assert_eq!(message("area.geojson", text), "area.geojson: line 3, column 37: expected `,` or `]`");
        // Columns count characters, not bytes.
        let accented = "{\"name\": \"Île-de-France\" \"type\": 1}";
        assert_eq!(message("area.geojson", accented), "area.geojson: line 1, column 26: expected `,` or `}`");
        // Unfinished text.
        assert_eq!(
            message("area.geojson", "{\"type\": \"Polygon\",\n"),
            "area.geojson: line 2, column 1: EOF while parsing a value"
        );
    }

    #[test]
    fn json_that_is_not_geojson_is_refused() {
        assert_eq!(
            read("data.json", r#"{"a": 1}"#),
            Err(AreaError::UnknownFormat {
                file: "data.json".to_owned(),
                reason: "JSON, but missing field `type`".to_owned()
            })
        );
        assert_eq!(
            message("data.json", r#"{"type": "Topology", "objects": {}}"#),
            "data.json: not a GeoJSON or KML file (JSON whose \"type\" is \"Topology\", not a GeoJSON type)"
        );
        // GeoJSON with a wrong member is a syntax error where the crate notices it.
        let text = "{\"type\": \"Polygon\",\n \"coordinates\": [[[2, 48], [3, \"x\"]]]}";
        assert_eq!(
            message("area.geojson", text),
            "area.geojson: line 2, column 34: invalid type: string \"x\", expected f64"
        );
    }

    #[test]
    fn format_is_chosen_by_extension_then_content() {
        let json = polygon_json(&[SQUARE]);
        assert_eq!(message("AREA.GeoJSON", &json), "ok: 1 polygons");
        assert_eq!(message("area.JSON", &json), "ok: 1 polygons");
        assert_eq!(message("area", &format!("\n  {json}")), "ok: 1 polygons");
        assert_eq!(
            message("area.txt", &kml_document(&placemark("Field", &kml_polygon_text(SQUARE_KML, &[])))),
            "ok: 1 polygons"
        );
        // The extension wins over the content, in any case.
        assert_eq!(
            message("Area.Kml", &json),
            "Area.Kml: line 1, column 1: text outside the root element; is this KML?"
        );
        let kml = kml_document(&placemark("Field", &kml_polygon_text(SQUARE_KML, &[])));
        assert_eq!(message("AREA.GEOJSON", &kml), "AREA.GEOJSON: line 1, column 1: expected value");
        assert_eq!(
            message("area.txt", "lon,lat\n2,48\n"),
            "area.txt: not a GeoJSON or KML file (it starts with \"lon,lat\\n2,48\", neither `{` (GeoJSON) nor `<` (KML))"
        );
        assert_eq!(message("area.geojson", " \n\t"), "area.geojson: not a GeoJSON or KML file (the file is empty)");
        assert_eq!(
            read_polygons("area.kmz", b"PK\x03\x04\x14\x00").map_err(|e| e.to_string()),
            Err("area.kmz: not a GeoJSON or KML file (a zip archive, such as KMZ, is not read; extract the .kml file \
                 inside it)"
                .to_owned())
        );
    }

    #[test]
    fn text_must_be_utf8_and_may_start_with_a_bom() {
        let mut bytes = b"\xEF\xBB\xBF".to_vec();
        bytes.extend_from_slice(polygon_json(&[SQUARE]).as_bytes());
        assert_eq!(read_polygons("area.geojson", &bytes).map(|p| p.len()), Ok(1));
        let latin1 = b"{\"type\": \"Polygon\",\n \"name\": \"\xC9vry\"}";
        assert_eq!(
            read_polygons("area.geojson", latin1),
            Err(AreaError::Syntax {
                file: "area.geojson".to_owned(),
                line: 2,
                column: 11,
                message: "this is not UTF-8 text; save the file as UTF-8".to_owned(),
            })
        );
        assert_eq!(
            read_polygons("area.kml", b"\xFF\xFE<\x00k\x00").map_err(|e| e.to_string()),
            Err("area.kml: not a GeoJSON or KML file (UTF-16 text; save the file as UTF-8)".to_owned())
        );
    }

    #[test]
    fn no_polygon_is_refused() {
        assert_eq!(
            read("area.geojson", r#"{"type": "FeatureCollection", "features": []}"#),
            Err(AreaError::NoPolygon { file: "area.geojson".to_owned() })
        );
        assert_eq!(
            message("area.geojson", r#"{"type": "MultiPolygon", "coordinates": []}"#),
            "area.geojson: no polygon found"
        );
        assert_eq!(message("area.kml", &kml_document("<name>Empty</name>")), "area.kml: no polygon found");
        assert_eq!(message("area.kml", "<?xml version=\"1.0\"?>\n<!-- nothing -->\n"), "area.kml: no polygon found");
    }

    // KML

    const SQUARE_KML: &str = "2,48,0 3,48,0 3,49,0 2,49,0 2,48,0";
    const HOLE_KML: &str = "2.2,48.2 2.2,48.4 2.4,48.4 2.2,48.2";

    fn kml_polygon_text(outer: &str, inner: &[&str]) -> String {
        let inner = inner
            .iter()
            .map(|ring| {
                format!("<innerBoundaryIs><LinearRing><coordinates>{ring}</coordinates></LinearRing></innerBoundaryIs>")
            })
            .collect::<Vec<_>>()
            .concat();
        format!(
            "<Polygon>\n  <outerBoundaryIs>\n    <LinearRing>\n      <coordinates>\n        {outer}\n      </coordinates>\n    \
             </LinearRing>\n  </outerBoundaryIs>{inner}\n</Polygon>"
        )
    }

    fn placemark(name: &str, geometry: &str) -> String {
        format!("<Placemark>\n<name>{name}</name>\n{geometry}\n</Placemark>")
    }

    fn kml_document(body: &str) -> String {
        format!(
            "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<kml xmlns=\"http://www.opengis.net/kml/2.2\">\n<Document>\n{body}\n\
             </Document>\n</kml>\n"
        )
    }

    #[test]
    fn kml_document_folder_placemark_polygon_with_inner_boundary() {
        let body = format!(
            "<name>Survey</name><Style id=\"s\"><PolyStyle><color>7f00ff00</color></PolyStyle></Style>\n<Folder><name>Areas</name>\n{}\n</Folder>\n{}",
            placemark("Field", &kml_polygon_text(SQUARE_KML, &[HOLE_KML])),
            placemark("Pond", &kml_polygon_text("4,48 4.5,48 4.5,48.5 4,48", &[])),
        );
        let polygons = read("area.kml", &kml_document(&body)).expect("valid");
        assert_eq!(polygons.len(), 2);
        assert_eq!(coords(polygons[0].exterior()), [(2.0, 48.0), (3.0, 48.0), (3.0, 49.0), (2.0, 49.0), (2.0, 48.0)]);
        assert_eq!(coords(&polygons[0].interiors()[0]), [(2.2, 48.2), (2.2, 48.4), (2.4, 48.4), (2.2, 48.2)]);
        assert_eq!(polygons[1].exterior().0[1], Coord { x: 4.5, y: 48.0 });
    }

    #[test]
    fn kml_multigeometry() {
        let multi = format!(
            "<MultiGeometry>{}{}</MultiGeometry>",
            kml_polygon_text(SQUARE_KML, &[HOLE_KML]),
            kml_polygon_text("4,48 4.5,48 4.5,48.5 4,48", &[])
        );
        let polygons = read("area.kml", &kml_document(&placemark("Both", &multi))).expect("valid");
        assert_eq!(polygons.len(), 2);
        assert_eq!(polygons[0].interiors().len(), 1);
        assert_eq!(polygons[1].exterior().0[0], Coord { x: 4.0, y: 48.0 });
        // The second polygon's place is counted within the placemark.
        let bowtie = "4,48 4.5,48.5 4.5,48 4,48.5 4,48";
        let multi = format!(
            "<MultiGeometry>{}<MultiGeometry>{}</MultiGeometry></MultiGeometry>",
            kml_polygon_text(SQUARE_KML, &[]),
            kml_polygon_text(bowtie, &[])
        );
        assert_eq!(
            message("area.kml", &kml_document(&placemark("Both", &multi))),
            "area.kml: placemark 1 (\"Both\"), polygon 2, outer ring crosses itself near 4.25000, 48.25000"
        );
    }

    #[test]
    fn kml_point_and_line_are_refused() {
        let point = "<Point><coordinates>2.5,48.5,0</coordinates></Point>";
        let body = format!("{}\n{}", placemark("Field", &kml_polygon_text(SQUARE_KML, &[])), placemark("Tower", point));
        assert_eq!(
            read("area.kml", &kml_document(&body)),
            Err(AreaError::UnsupportedGeometry {
                file: "area.kml".to_owned(),
                place: "placemark 2 (\"Tower\")".to_owned(),
                kind: "Point".to_owned(),
            })
        );
        let multi = format!(
            "<MultiGeometry>{}<LineString><coordinates>2,48 3,49</coordinates></LineString></MultiGeometry>",
            kml_polygon_text(SQUARE_KML, &[])
        );
        assert_eq!(
            message("area.kml", &kml_document(&placemark("Road", &multi))),
            "area.kml: placemark 1 (\"Road\"), geometry 2 of the MultiGeometry is a LineString; only Polygon and \
             MultiPolygon areas are supported"
        );
        assert_eq!(
            message("area.kml", &kml_document("<Placemark><name>Note</name></Placemark>")),
            "area.kml: placemark 1 (\"Note\") is a placemark without a geometry; only Polygon and MultiPolygon areas \
             are supported"
        );
    }

    #[test]
    fn kml_rings_are_checked_raw() {
        let open = "2,48 3,48 3,49 2,49";
        assert_eq!(
            read("area.kml", &kml_document(&placemark("Field", &kml_polygon_text(open, &[])))),
            Err(AreaError::Ring {
                place: "area.kml: placemark 1 (\"Field\"), polygon 1, outer ring".to_owned(),
                reason: "is not closed (its last point must repeat the first)".to_owned(),
            })
        );
        assert_eq!(
            message(
                "area.kml",
                &kml_document(&placemark("", &kml_polygon_text(SQUARE_KML, &["2.2,48.2 2.4,48.4 2.2,48.2"])))
            ),
            "area.kml: placemark 1, polygon 1, hole 1 has 3 points; a closed ring needs at least 4"
        );
        let swapped = "48,2 48,3 49,3 48.5,120 48,2";
        assert_eq!(
            message("area.kml", &kml_document(&placemark("Swap", &kml_polygon_text(swapped, &[])))),
            "area.kml: placemark 1 (\"Swap\"), polygon 1, outer ring point 4: latitude 120 is outside −90…90 (are \
             longitude and latitude swapped?)"
        );
    }

    #[test]
    fn kml_syntax_error_has_line_and_column() {
        let text = "<kml>\n  <Placemark>\n    <name>Field</nam>\n  </Placemark>\n</kml>\n";
        assert_eq!(
            read("area.kml", text),
            Err(AreaError::Syntax {
                file: "area.kml".to_owned(),
                line: 3,
                column: 16,
                message: "malformed XML: ill-formed document: expected `</name>`, but `</nam>` was found".to_owned(),
            })
        );
        let unfinished = "<kml>\n  <Document>\n    <Placemark>\n";
        assert_eq!(
            message("area.kml", unfinished),
            "area.kml: line 4, column 1: the file ends before <Placemark> of line 3 is closed"
        );
        let spaced = kml_polygon_text("2,48 3,48 3, 49 2,48", &[]);
        assert_eq!(
            message("area.kml", &spaced),
            "area.kml: line 5, column 19: coordinate \"3,\" is not longitude,latitude[,altitude] (a coordinate must \
             not contain spaces)"
        );
        assert_eq!(
            message("area.kml", &kml_polygon_text("2,48 3,48 x3,49 2,48", &[])),
            "area.kml: line 5, column 19: coordinate \"x3,49\" is not longitude,latitude[,altitude]"
        );
        // Errors the kml crate finds are placed just after the element it stopped at.
        let mode = "<Placemark>\n<Polygon><altitudeMode>high</altitudeMode></Polygon>\n</Placemark>";
        assert_eq!(message("area.kml", mode), "area.kml: line 2, column 43: Invalid altitude mode: high");
    }

    #[test]
    fn kml_point_without_coordinates_is_a_syntax_error() {
        // The kml crate would panic on this.
        let text = kml_document("<Placemark>\n  <Point></Point>\n</Placemark>");
        assert_eq!(message("area.kml", &text), "area.kml: line 5, column 3: <Point> without coordinates");
    }

    #[test]
    fn xml_that_is_not_kml_is_refused() {
        assert_eq!(
            read("drawing.kml", "<?xml version=\"1.0\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\"></svg>"),
            Err(AreaError::UnknownFormat {
                file: "drawing.kml".to_owned(),
                reason: "the XML root element is <svg>, not <kml>".to_owned(),
            })
        );
    }

    #[test]
    fn kml_polygon_outside_a_placemark_and_names() {
        let text = kml_polygon_text(SQUARE_KML, &[]);
        assert_eq!(read("area.kml", &text).map(|p| p.len()), Ok(1));
        let bowtie = kml_polygon_text("4,48 4.5,48.5 4.5,48 4,48.5 4,48", &[]);
        assert_eq!(
            message("area.kml", &bowtie),
            "area.kml: polygon 1, outer ring crosses itself near 4.25000, 48.25000"
        );
        let long = "A".repeat(100);
        assert_eq!(
            message("area.kml", &kml_document(&placemark(&long, "<Point><coordinates>1,2</coordinates></Point>"))),
            format!(
                "area.kml: placemark 1 (\"{}…\") is a Point; only Polygon and MultiPolygon areas are supported",
                "A".repeat(59)
            )
        );
    }
}
