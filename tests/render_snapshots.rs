//! The map renderer, offscreen through the app's own wgpu pipelines, against
//! golden PNGs in tests/snapshots/ (`UPDATE_SNAPSHOTS=1` refreshes them).
#![allow(clippy::unwrap_used)]

mod common;

use glam::DVec2;
use hexfleet_app::render::offscreen::Offscreen;
use hexfleet_app::render::palette;
use hexfleet_app::render::pipeline::MapRenderer;
use hexfleet_app::render::scene::{MapView, Scene, SceneInput};
use hexfleet_core::{Method, Plan, Scenario};

fn scene_of(plan: &Plan) -> Scene {
    let grid = plan.scenario.prepare_with(plan.area.as_ref()).unwrap().grid;
    let s = &plan.scenario;
    Scene::build(
        &SceneInput {
            centres: grid.centres(),
            owner: &plan.owner,
            sink: plan.sink,
            starts: &plan.starts,
            tours: &plan.tours,
            sorties: &plan.sorties,
            area_m: DVec2::new(s.length_m, s.width_m),
            radius_m: s.radius_m,
            grid: Some(&grid),
        },
        1,
    )
}

fn render(plan: &Plan, size: u32) -> image::RgbaImage {
    let gpu = common::gpu();
    let mut renderer = MapRenderer::new(&gpu.device, hexfleet_app::render::offscreen::FORMAT, 1);
    let target = Offscreen::new(&gpu.device, size, size);
    let scene = scene_of(plan);
    let grid = plan.scenario.prepare_with(plan.area.as_ref()).unwrap().grid;
    let size_pt = DVec2::splat(f64::from(size));
    let view = MapView::fit_grid(&grid, size_pt).uniform(size_pt, 1.0, scene.hex_radius_m);
    let rgba = target.render_to_rgba(&gpu.device, &gpu.queue, &mut renderer, &scene, &view).unwrap();
    image::RgbaImage::from_raw(size, size, rgba).unwrap()
}

fn check(name: &str, image: &image::RgbaImage) {
    egui_kittest::image_snapshot_options(image, name, &common::snapshot_options());
}

/// Counts pixels of exactly `color`.
fn count(image: &image::RgbaImage, color: palette::Rgba8) -> usize {
    image.pixels().filter(|p| p.0 == color).count()
}

#[test]
fn paper_200m_cluster_plan() {
    let plan = common::plan(&Scenario::paper(200.0, Method::Cluster));
    let image = render(&plan, 320);
    // Every UAV's colour and the sink show; the background frames the area.
    for uav in 0..4 {
        assert!(count(&image, palette::uav_color(uav)) > 500, "UAV {uav} not drawn");
    }
    assert!(count(&image, palette::SINK) > 50);
    assert!(count(&image, palette::BACKGROUND) > 1000);
    // The area outline: four sides of about 295 px at 1.5 px.
    assert!(count(&image, palette::OUTLINE) > 800, "outline: {}", count(&image, palette::OUTLINE));
    check("render_200m_cluster", &image);
}

#[test]
fn paper_300m_coalition_plan() {
    let plan = common::plan(&Scenario::paper(300.0, Method::Coalition));
    let image = render(&plan, 320);
    // Every UAV's colour shows in proportion to its cells (35/26/22/1 here: a
    // UAV with a single cell must still be drawn), and so do the sink and outline.
    let per_cell: Vec<f64> = (0..4)
        .map(|uav| count(&image, palette::uav_color(uav)) as f64 / plan.metrics.per_uav[uav].cells as f64)
        .collect();
    println!("pixels per cell of each UAV: {per_cell:?}");
    for (uav, &px) in per_cell.iter().enumerate() {
        assert!((400.0..=1100.0).contains(&px), "UAV {uav}: {px} px a cell");
    }
    assert!(count(&image, palette::SINK) > 50);
    assert!(count(&image, palette::OUTLINE) > 800);
    check("render_300m_coalition", &image);
}

#[test]
fn ten_thousand_cell_plan() {
    let plan = common::plan(&Scenario { uavs: 8, ..Scenario::paper(3225.0, Method::Cluster) });
    assert!(plan.cells.len() >= 10_000);
    let image = render(&plan, 400);
    for uav in 0..8 {
        assert!(count(&image, palette::uav_color(uav)) > 300, "UAV {uav} not drawn");
    }
    check("render_10k_cluster", &image);
}

#[test]
fn instance_buffers_are_rewritten_only_when_the_scene_changes() {
    let gpu = common::gpu();
    let mut renderer = MapRenderer::new(&gpu.device, hexfleet_app::render::offscreen::FORMAT, 1);
    let plan = common::plan(&Scenario::paper(200.0, Method::Cluster));
    let mut scene = scene_of(&plan);
    assert!(renderer.upload_scene(&gpu.device, &gpu.queue, &scene));
    assert!(!renderer.upload_scene(&gpu.device, &gpu.queue, &scene));
    scene.version += 1;
    assert!(renderer.upload_scene(&gpu.device, &gpu.queue, &scene));
}

/// The example field (assets/examples) at r = 40 m, with its two no-fly zones
/// and a 10 m margin.
fn example_field_plan() -> Plan {
    let read = |name: &str| {
        let path = format!("{}/assets/examples/{name}", env!("CARGO_MANIFEST_DIR"));
        hexfleet_core::area::file::read_polygons(name, &std::fs::read(path).unwrap()).unwrap()
    };
    let area = hexfleet_core::area::AreaSpec::from_polygons(&read("field.geojson"), &read("no-fly.geojson"), 10.0);
    let mut scenario = Scenario::polygon(area).unwrap();
    scenario.radius_m = 40.0;
    scenario.method = Method::Balanced;
    common::plan(&scenario)
}

#[test]
fn polygon_area_with_no_fly_zones_and_detours() {
    let plan = example_field_plan();
    let image = render(&plan, 400);
    for uav in 0..4 {
        assert!(count(&image, palette::uav_color(uav)) > 300, "UAV {uav} not drawn");
    }
    // The zones' crimson outlines (three: the road, the buildings, the pond).
    let zone_px = count(&image, palette::NO_FLY);
    assert!(zone_px > 400, "no-fly outlines: {zone_px} px");
    // The field's outline, not a rectangle's.
    assert!(count(&image, palette::OUTLINE) > 300);
    check("render_field_no_fly", &image);
}

#[test]
fn sorties_are_drawn_in_alternating_shades() {
    let mut scenario = Scenario::paper(400.0, Method::Balanced);
    scenario.fleet.endurance_s = Some(200.0);
    let plan = common::plan(&scenario);
    assert!(plan.sorties.iter().all(|s| s.len() >= 3), "every UAV flies three sorties or more");
    let image = render(&plan, 400);
    // Each UAV's first three sorties, each in its own shade.
    for uav in 0..4 {
        for sortie in 0..3 {
            let px = count(&image, palette::sortie_color(uav, sortie));
            assert!(px > 40, "UAV {uav} sortie {sortie}: {px} px");
        }
    }
    check("render_400m_sorties", &image);
}
