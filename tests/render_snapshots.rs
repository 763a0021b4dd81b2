//! The map renderer, offscreen through the app's own wgpu pipelines, against
//! golden PNGs in tests/snapshots/ (`UPDATE_SNAPSHOTS=1` refreshes them).
#![allow(clippy::unwrap_used)]

mod common;

use glam::DVec2;
use hexfleet_app::render::offscreen::Offscreen;
use hexfleet_app::render::palette;
use hexfleet_app::render::pipeline::{MapRenderer, TourMode};
use hexfleet_app::render::scene::{CellMode, MapView, Scene, SceneDelta, SceneInput};
use hexfleet_core::{Method, Plan, Scenario};

fn scene_of(plan: &Plan) -> Scene {
    scene_with(plan, CellMode::Auto)
}

fn scene_with(plan: &Plan, mode: CellMode) -> Scene {
    let grid = plan.scenario.prepare_with(plan.area.as_ref()).unwrap().grid;
    let s = &plan.scenario;
    Scene::build_with(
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
        mode,
    )
}

fn render(plan: &Plan, size: u32) -> image::RgbaImage {
    render_scene(plan, &scene_of(plan), size)
}

fn render_scene(plan: &Plan, scene: &Scene, size: u32) -> image::RgbaImage {
    let gpu = common::gpu();
    let mut renderer = MapRenderer::new(&gpu.device, hexfleet_app::render::offscreen::FORMAT, 1);
    let target = Offscreen::new(&gpu.device, size, size);
    let grid = plan.scenario.prepare_with(plan.area.as_ref()).unwrap().grid;
    let size_pt = DVec2::splat(f64::from(size));
    let view = MapView::fit_grid(&grid, size_pt).uniform(size_pt, 1.0, scene.hex_radius_m);
    let rgba = target.render_to_rgba(&gpu.device, &gpu.queue, &mut renderer, scene, &view).unwrap();
    image::RgbaImage::from_raw(size, size, rgba).unwrap()
}

/// Pixels that differ between two pictures of the same size.
fn differing(a: &image::RgbaImage, b: &image::RgbaImage) -> usize {
    a.pixels().zip(b.pixels()).filter(|(p, q)| p != q).count()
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

/// The lattice pass (one fragment pass, each pixel's cell by hexagon
/// rounding, its owner from the owner texture) draws the same cells as the
/// instanced hexagons: with gaps (the 300 m plan up close) and without (10k
/// cells far away, as solid regions), in a polygon area with zones, and in
/// a turned view. (The tours are drawn as segments in both.)
#[test]
fn the_lattice_pass_draws_what_the_instanced_cells_draw() {
    let cases = [
        ("300 m", common::plan(&Scenario::paper(300.0, Method::Coalition)), 320, 0.0),
        ("10k", common::plan(&Scenario { uavs: 8, ..Scenario::paper(3225.0, Method::Cluster) }), 400, 0.0),
        ("field", example_field_plan(), 400, 0.0),
        ("300 m turned", common::plan(&Scenario::paper(300.0, Method::Cluster)), 320, 0.6),
    ];
    for (name, plan, size, turn) in cases {
        let lattice_scene = scene_with(&plan, CellMode::Lattice);
        assert!(lattice_scene.lattice.is_some() && !lattice_scene.instanced_cells, "{name}: no lattice");
        let instanced_scene = scene_with(&plan, CellMode::Instanced);
        let gpu = common::gpu();
        let grid = plan.scenario.prepare_with(plan.area.as_ref()).unwrap().grid;
        let size_pt = DVec2::splat(f64::from(size));
        let mut view = MapView::fit_grid_turned(&grid, size_pt, turn);
        if name == "10k" {
            view.points_per_m *= 0.9; // far: cells 2 px across, no gaps
        }
        let uniform = view.uniform(size_pt, 1.0, lattice_scene.hex_radius_m);
        let draw = |scene: &Scene| {
            let mut renderer = MapRenderer::new(&gpu.device, hexfleet_app::render::offscreen::FORMAT, 1);
            renderer.set_tour_mode(&gpu.queue, TourMode::Segments);
            let target = Offscreen::new(&gpu.device, size, size);
            let rgba = target.render_to_rgba(&gpu.device, &gpu.queue, &mut renderer, scene, &uniform).unwrap();
            image::RgbaImage::from_raw(size, size, rgba).unwrap()
        };
        let (lattice, instanced) = (draw(&lattice_scene), draw(&instanced_scene));
        let uav0 = count(&lattice, palette::uav_color(0));
        assert!(uav0 > 200, "{name}: UAV 0 has {uav0} px");
        let diff = differing(&lattice, &instanced);
        let total = (size * size) as usize;
        println!("{name}: {diff} of {total} pixels differ");
        // Far views draw bricks instanced and hexagons in the lattice pass:
        // they differ along region borders only.
        let allowed = if name == "10k" { total / 20 } else { total / 400 };
        assert!(diff <= allowed, "{name}: {diff} pixels differ (at most {allowed})");
    }
}

/// In far views of a lattice scene the lattice pass draws the tours' legs
/// between neighbouring cells, and the segments only the other legs: the
/// same lines as every leg drawn as a segment, in the same colours, for a
/// tour and for sorties in their shades.
#[test]
fn the_lattice_pass_draws_the_tours_legs_between_neighbours() {
    let tours = common::plan(&Scenario { uavs: 8, ..Scenario::paper(3225.0, Method::Cluster) });
    let mut sorties = common::plan(&Scenario { uavs: 3, ..Scenario::paper(1600.0, Method::Balanced) });
    assert!(sorties.sorties.iter().all(|s| s.is_empty() || s.len() == 1));
    // Three sorties each (the shades), cut at thirds of the tour.
    sorties.sorties = sorties
        .tours
        .iter()
        .map(|t| {
            let third = t.len() / 3;
            (0..3).map(|k| [&t[..1], &t[1 + k * third..(1 + (k + 1) * third).min(t.len())]].concat()).collect()
        })
        .collect();
    for (name, plan, zoom) in [("10k", &tours, 1.6), ("sorties", &sorties, 1.0)] {
        let gpu = common::gpu();
        let grid = plan.scenario.prepare_with(plan.area.as_ref()).unwrap().grid;
        let size = 400;
        let size_pt = DVec2::splat(f64::from(size));
        let mut view = MapView::fit_grid(&grid, size_pt);
        view.points_per_m *= zoom;
        let lattice_scene = scene_with(plan, CellMode::Lattice);
        let instanced_scene = scene_with(plan, CellMode::Instanced);
        let uniform = view.uniform(size_pt, 1.0, lattice_scene.hex_radius_m);
        let draw = |scene: &Scene, mode: TourMode| {
            let mut renderer = MapRenderer::new(&gpu.device, hexfleet_app::render::offscreen::FORMAT, 1);
            renderer.set_tour_mode(&gpu.queue, mode);
            let target = Offscreen::new(&gpu.device, size, size);
            let rgba = target.render_to_rgba(&gpu.device, &gpu.queue, &mut renderer, scene, &uniform).unwrap();
            let drawn = renderer.tour_segments_drawn();
            (image::RgbaImage::from_raw(size, size, rgba).unwrap(), drawn, renderer.tour_links())
        };
        let (linked, linked_segments, links) = draw(&lattice_scene, TourMode::Links);
        let (segments, all_segments, no_links) = draw(&instanced_scene, TourMode::Segments);
        assert!(links && !no_links, "{name}: links drawn {links}, {no_links}");
        assert!(linked_segments * 20 < all_segments, "{name}: {linked_segments} of {all_segments} segments drawn");
        if let Ok(dir) = std::env::var("HEXFLEET_SAVE_DIR") {
            linked.save(format!("{dir}/{name}-links.png")).unwrap();
            segments.save(format!("{dir}/{name}-segments.png")).unwrap();
        }
        let shades: Vec<palette::Rgba8> = if name == "sorties" {
            (0..3).flat_map(|u| (0..3).map(move |k| palette::sortie_color(u, k))).collect()
        } else {
            (0..8).map(palette::tour_color).collect()
        };
        for colour in shades {
            let (a, b) = (count(&linked, colour), count(&segments, colour));
            println!("{name} {colour:?}: {a} px as links, {b} px as segments");
            assert!(b > 300, "{name} {colour:?}: {b} px");
            assert!(a.abs_diff(b) * 10 < b, "{name} {colour:?}: {a} px as links, {b} px as segments");
        }
        let diff = differing(&linked, &segments);
        println!("{name}: {diff} pixels differ");
        assert!(diff * 50 < (size * size) as usize, "{name}: {diff} pixels differ");
    }
}

/// A scene brought up to date by changes, uploaded in part, draws exactly
/// what a scene built whole from the final state draws (instanced and
/// lattice alike), and the partial upload writes far less than a full one.
#[test]
fn partial_uploads_draw_what_a_full_upload_draws() {
    let plan = common::plan(&Scenario { uavs: 8, ..Scenario::paper(3225.0, Method::Cluster) });
    let grid = plan.scenario.prepare_with(plan.area.as_ref()).unwrap().grid;
    for mode in [CellMode::Instanced, CellMode::Lattice] {
        let gpu = common::gpu();
        let size = 300;
        let size_pt = DVec2::splat(f64::from(size));
        let target = Offscreen::new(&gpu.device, size, size);
        let mut renderer = MapRenderer::new(&gpu.device, hexfleet_app::render::offscreen::FORMAT, 1);
        // Start from the plan with every other UAV's cells unassigned and no tours.
        let mut owner = plan.owner.clone();
        for o in &mut owner {
            if o.is_some_and(|u| u % 2 == 1) {
                *o = None;
            }
        }
        let mut tours: Vec<Vec<u32>> = Vec::new();
        let mut scene = Scene::build_with(&input_of(&grid, &plan, &owner, &tours), 1, mode);
        let view = MapView::fit_grid(&grid, size_pt).uniform(size_pt, 1.0, scene.hex_radius_m);
        target.render_to_rgba(&gpu.device, &gpu.queue, &mut renderer, &scene, &view).unwrap();
        let full_bytes = renderer.last_upload().bytes;
        // Then, in three updates, the missing cells and the tours.
        let missing: Vec<u32> =
            (0..owner.len() as u32).filter(|&c| owner[c as usize] != plan.owner[c as usize]).collect();
        for (k, chunk) in missing.chunks(missing.len().div_ceil(3)).enumerate() {
            for &c in chunk {
                owner[c as usize] = plan.owner[c as usize];
            }
            let changed_tours: Vec<usize> = if k == 2 { (0..plan.tours.len()).collect() } else { Vec::new() };
            if k == 2 {
                tours.clone_from(&plan.tours);
            }
            scene.update(
                &input_of(&grid, &plan, &owner, &tours),
                SceneDelta { cells: chunk, tours: &changed_tours },
                2 + k as u64,
            );
            target.render_to_rgba(&gpu.device, &gpu.queue, &mut renderer, &scene, &view).unwrap();
            let upload = renderer.last_upload();
            assert!(!upload.full, "{mode:?}: update {k} uploaded everything");
            if k < 2 {
                // Instances: a third of half the cells; texture rows: the rows
                // holding them (this small grid's texture has only 5 rows).
                let factor = if mode == CellMode::Instanced { 2 } else { 1 };
                assert!(upload.bytes * factor < full_bytes, "{mode:?}: {} bytes of {full_bytes}", upload.bytes);
            }
        }
        let updated = target.render_to_rgba(&gpu.device, &gpu.queue, &mut renderer, &scene, &view).unwrap();
        let whole = Scene::build_with(&input_of(&grid, &plan, &plan.owner, &plan.tours), 9, mode);
        let mut fresh = MapRenderer::new(&gpu.device, hexfleet_app::render::offscreen::FORMAT, 1);
        let expected = target.render_to_rgba(&gpu.device, &gpu.queue, &mut fresh, &whole, &view).unwrap();
        assert!(updated == expected, "{mode:?}: the updated scene draws differently");
    }
}

/// The scene input of `plan`'s grid with these owners and tours.
fn input_of<'a>(
    grid: &'a hexfleet_core::Grid,
    plan: &'a Plan,
    owner: &'a [Option<u16>],
    tours: &'a [Vec<u32>],
) -> SceneInput<'a> {
    let s = &plan.scenario;
    SceneInput {
        centres: grid.centres(),
        owner,
        sink: plan.sink,
        starts: &plan.starts,
        tours,
        sorties: &[],
        area_m: DVec2::new(s.length_m, s.width_m),
        radius_m: s.radius_m,
        grid: Some(grid),
    }
}
