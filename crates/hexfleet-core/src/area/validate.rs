//! Ring checks (temporary stub; replaced by the parser's version).
use super::AreaError;
/// Checks a polygon (stub).
pub fn check_polygon(_place: &str, _polygon: &geo_types::Polygon<f64>) -> Result<(), AreaError> { Ok(()) }
