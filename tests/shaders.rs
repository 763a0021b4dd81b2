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

/// The naga type a vertex attribute's format arrives as in the shader.
fn shader_type(format: wgpu::VertexFormat) -> (Option<naga::VectorSize>, naga::ScalarKind) {
    use naga::{ScalarKind::Float, VectorSize::*};
    use wgpu::VertexFormat as F;
    match format {
        F::Float32 => (None, Float),
        F::Float32x2 => (Some(Bi), Float),
        F::Float32x3 => (Some(Tri), Float),
        F::Float32x4 | F::Unorm8x4 => (Some(Quad), Float),
        other => panic!("no shader type for {other:?} in this test"),
    }
}

/// The shader as the app ships it (its compiled-in text, not the file),
/// declaring the entry points the pipelines use, each vertex stage reading
/// exactly the instance attributes its pipeline feeds it (locations and
/// types), the attributes laid out inside the instance struct.
#[test]
fn the_pipelines_and_the_shipped_shader_agree() {
    use hexfleet_app::render::pipeline as p;
    use hexfleet_app::render::scene::{CellInstance, SegmentInstance};
    let source = p::MAP_WGSL;
    let module = naga::front::wgsl::parse_str(source).unwrap_or_else(|e| panic!("{}", e.emit_to_string(source)));
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::empty())
        .validate(&module)
        .unwrap();
    let entry = |name: &str, stage: naga::ShaderStage| {
        module
            .entry_points
            .iter()
            .find(|e| e.name == name && e.stage == stage)
            .unwrap_or_else(|| panic!("the shader has no {stage:?} entry point {name}"))
    };
    entry(p::INSTANCED_FRAGMENT, naga::ShaderStage::Fragment);
    entry(p::LATTICE_ENTRIES.0, naga::ShaderStage::Vertex);
    entry(p::LATTICE_ENTRIES.1, naga::ShaderStage::Fragment);
    let stages: [(&str, &[wgpu::VertexAttribute], usize); 2] = [
        (p::CELL_VERTEX, &p::CELL_ATTRIBUTES, std::mem::size_of::<CellInstance>()),
        (p::SEGMENT_VERTEX, &p::SEGMENT_ATTRIBUTES, std::mem::size_of::<SegmentInstance>()),
    ];
    for (name, attributes, stride) in stages {
        let function = &entry(name, naga::ShaderStage::Vertex).function;
        let mut inputs: Vec<(u32, (Option<naga::VectorSize>, naga::ScalarKind))> = function
            .arguments
            .iter()
            .filter_map(|arg| match arg.binding {
                Some(naga::Binding::Location { location, .. }) => {
                    let ty = match module.types[arg.ty].inner {
                        naga::TypeInner::Scalar(s) => (None, s.kind),
                        naga::TypeInner::Vector { size, scalar } => (Some(size), scalar.kind),
                        ref other => panic!("{name}: input {location} is a {other:?}"),
                    };
                    Some((location, ty))
                }
                _ => None,
            })
            .collect();
        inputs.sort_by_key(|i| i.0);
        let fed: Vec<_> = attributes.iter().map(|a| (a.shader_location, shader_type(a.format))).collect();
        assert_eq!(inputs, fed, "{name}: the shader's inputs and the pipeline's attributes differ");
        for a in attributes {
            assert!(
                a.offset + a.format.size() <= stride as u64,
                "{name}: attribute {} past the instance",
                a.shader_location
            );
        }
    }
}
