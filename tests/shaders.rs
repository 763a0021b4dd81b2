//! Every WGSL shader in assets/ parses and validates with naga.
#![allow(clippy::unwrap_used)]

use std::path::Path;

fn validate(path: &Path) {
    let source = std::fs::read_to_string(path).unwrap();
    let module = naga::front::wgsl::parse_str(&source)
        .unwrap_or_else(|e| panic!("{}: {}", path.display(), e.emit_to_string(&source)));
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::empty())
        .validate(&module)
        .unwrap_or_else(|e| panic!("{}: {e:?}", path.display()));
}

#[test]
fn every_wgsl_shader_validates() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/shaders");
    let mut count = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_some_and(|e| e == "wgsl") {
            validate(&path);
            count += 1;
        }
    }
    assert!(count >= 1, "no shader found in {}", dir.display());
}

#[test]
fn the_shipped_shader_is_the_file_on_disk() {
    let on_disk =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/shaders/map.wgsl")).unwrap();
    assert_eq!(hexfleet_app::render::pipeline::MAP_WGSL, on_disk);
}
