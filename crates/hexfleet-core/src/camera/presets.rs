//! The camera presets (`assets/cameras.json`, built in) and camera files.

use serde::Deserialize;

use super::Camera;
use crate::error::CameraError;

/// The presets file, as built into the core.
pub const PRESETS_JSON: &str = include_str!("../../../../assets/cameras.json");

#[derive(Deserialize)]
struct PresetsFile {
    cameras: Vec<Camera>,
}

/// The presets, parsed once.
static PRESETS: std::sync::LazyLock<Vec<Camera>> = std::sync::LazyLock::new(|| {
    serde_json::from_str::<PresetsFile>(PRESETS_JSON).map(|f| f.cameras).unwrap_or_default()
});

/// Every preset, in the file's order.
pub fn presets() -> Vec<Camera> {
    PRESETS.clone()
}

/// The preset named `name` (case-insensitive), or an error listing them all.
pub fn preset(name: &str) -> Result<Camera, CameraError> {
    let all = presets();
    let known = all.iter().map(|c| c.name.as_str()).collect::<Vec<_>>().join(", ");
    all.iter()
        .find(|c| c.name.eq_ignore_ascii_case(name))
        .cloned()
        .ok_or_else(|| CameraError::UnknownPreset { name: name.to_string(), known })
}

/// A camera from a JSON file's text (one camera object, the presets'
/// fields), checked; `file` names it in errors.
pub fn parse_camera(file: &str, text: &str) -> Result<Camera, CameraError> {
    let camera: Camera =
        serde_json::from_str(text).map_err(|e| CameraError::File { file: file.to_string(), reason: e.to_string() })?;
    camera.validate()?;
    Ok(camera)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_preset_is_valid_and_named_once_with_its_source() {
        let all = presets();
        assert!(all.len() >= 6, "{} presets", all.len());
        for (i, c) in all.iter().enumerate() {
            c.validate().unwrap();
            assert!(!c.source.is_empty(), "{} has no source", c.name);
            assert!(all[..i].iter().all(|d| d.name != c.name), "{} twice", c.name);
        }
        let Err(CameraError::UnknownPreset { known, .. }) = preset("nope") else { panic!("an unknown preset found") };
        assert!(known.contains("m3e") && known.contains("p1-35"), "{known}");
        assert_eq!(preset("M3E").unwrap().name, "m3e");
    }
}
